#pragma once
// A Policy served over the network by an openpi-compatible websocket server.

#include <string>
#include <vector>

#include "axisbench/policy/client.hpp"
#include "axisbench/policy/policy.hpp"

namespace axisbench::policy {

class RemotePolicy : public Policy {
 public:
  // Connects to the server at `url` (see PolicyClient for the waiting and what is thrown).
  explicit RemotePolicy(std::string url, ClientOptions options = {});

  // With `batched`, Submit() sends one frame {"batch": [obs, ...]} and expects the reply
  // {"batch": [reply, ...]} with one reply map per observation, in order (DESIGN.md, "Wire
  // protocol"); without, it takes one observation and sends it as Act() does.
  RemotePolicy(std::string url, ClientOptions options, bool batched);

  // Infer() then ParseActionChunk(): throws what each of them throws. Non-finite actions are
  // returned as they are (see ValidateActions).
  ActionChunk Act(const Observation& observation) override;

  // Nothing goes over the wire: the openpi protocol has no reset message (its servers keep no
  // state between requests, or reset it per connection).
  void Reset() override {}

  const Map& metadata() const override { return client_.metadata(); }

  // The request is written in Submit (a failure to send becomes every entry's error), its
  // reply read in Collect. A reply whose "batch" is not an array of as many entries as were
  // sent fails every entry; an entry that is not a valid reply fails that entry alone.
  void Submit(std::vector<Observation> observations) override;
  std::vector<BatchReply> Collect() override;

  PolicyClient& client() { return client_; }

 private:
  PolicyClient client_;
  bool batched_ = false;
  size_t submitted_ = 0;
  std::string failure_;  // why the request in hand could not be sent
};

}  // namespace axisbench::policy
