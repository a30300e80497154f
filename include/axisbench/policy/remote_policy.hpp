#pragma once
// A Policy served over the network by an openpi-compatible websocket server.

#include <string>

#include "axisbench/policy/client.hpp"
#include "axisbench/policy/policy.hpp"

namespace axisbench::policy {

class RemotePolicy : public Policy {
 public:
  // Connects to the server at `url` (see PolicyClient for the waiting and what is thrown).
  explicit RemotePolicy(std::string url, ClientOptions options = {});

  // Infer() then ParseActionChunk(): throws what each of them throws. Non-finite actions are
  // returned as they are (see ValidateActions).
  ActionChunk Act(const Observation& observation) override;

  // Nothing goes over the wire: the openpi protocol has no reset message (its servers keep no
  // state between requests, or reset it per connection).
  void Reset() override {}

  const Map& metadata() const override { return client_.metadata(); }

  PolicyClient& client() { return client_; }

 private:
  PolicyClient client_;
};

}  // namespace axisbench::policy
