#pragma once
// The harness's own cost of one policy query (`axisbench bench policy`).

#include <cstddef>
#include <memory>
#include <string>

#include "axisbench/policy/policy.hpp"
#include "axisbench/policy/value.hpp"

namespace axisbench::policy {

struct PolicyBenchOptions {
  // Server to query; empty starts scripts/serve_policy.py --policy zero on a free port (a
  // server that answers at once, so the round trip is the harness's and the wire's cost).
  std::string url;
  int image_size = 256;  // square images, pixels per side
  int views = 2;         // front and wrist
  bool cues = true;      // one AxisGuide cue image per view
  int warmup = 20;
  int repeats = 200;
};

// Medians over `repeats` queries, in milliseconds.
struct PolicyBenchResult {
  double encode_ms = 0;              // observation -> msgpack (client)
  double observation_decode_ms = 0;  // msgpack -> observation, the server's share if it were C++
  double reply_decode_ms = 0;        // reply msgpack -> map (client)
  double round_trip_ms = 0;          // request sent -> reply received
  double server_infer_ms = 0;        // server_timing.infer_ms: the policy's own compute
  double server_unpack_ms = 0;       // server_timing.unpack_ms where the server reports it
  // Per query, excluding the policy's compute: encode + round trip + reply decode
  // - server_timing.infer_ms (DESIGN.md's query_overhead_ms).
  double query_overhead_ms = 0;
  size_t request_bytes = 0;
  int repeats = 0;
  std::string url;
};

// A DESIGN.md observation of `views` RGB images (and a cue image each when `cues`) of
// image_size² pixels with a deterministic pattern, state, joint positions, each view's
// intrinsics and extrinsics, and a prompt.
Map MakeBenchObservation(int image_size, int views, bool cues);

// Runs the benchmark. Throws Error when the server cannot be started or reached.
PolicyBenchResult BenchPolicyQuery(const PolicyBenchOptions& options);

// The null policy of the closed-loop benchmark: the harness with no server. Each Act() encodes
// the observation as the websocket client would (so the client's share stays in the loop) and
// answers one zero action; nothing goes over a socket.
class NullPolicy : public Policy {
 public:
  NullPolicy();
  ~NullPolicy() override;
  ActionChunk Act(const Observation& observation) override;
  void Reset() override {}
  const Map& metadata() const override { return metadata_; }
  size_t last_request_bytes() const { return last_request_bytes_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Map metadata_;
  size_t last_request_bytes_ = 0;
};

}  // namespace axisbench::policy
