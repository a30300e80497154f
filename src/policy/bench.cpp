#include "axisbench/policy/bench.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>

#include "axisbench/core/error.hpp"
#include "axisbench/policy/client.hpp"
#include "axisbench/policy/codec.hpp"
#include "axisbench/policy/local_server.hpp"

namespace axisbench::policy {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double Median(std::vector<double> v) {
  AXB_CHECK(!v.empty(), "median of no samples");
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

NdArray Image(int size, int seed) {
  std::vector<uint8_t> pixels(static_cast<size_t>(size) * size * 3);
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<uint8_t>(i * 31 + seed);
  return NdArray::FromUint8({size, size, 3}, std::move(pixels));
}

// server_timing.<key> in milliseconds, if the reply has it.
std::optional<double> ServerTiming(const Map& reply, std::string_view key) {
  const auto timing = reply.find("server_timing");
  if (timing == reply.end() || !timing->second.is_map()) return std::nullopt;
  const auto it = timing->second.AsMap().find(key);
  if (it == timing->second.AsMap().end()) return std::nullopt;
  return it->second.AsDouble();
}

}  // namespace

Map MakeBenchObservation(int image_size, int views, bool cues) {
  static constexpr const char* kViews[] = {"image", "wrist_image"};
  AXB_CHECK(views >= 1 && views <= 2, "views must be 1 or 2");
  Map obs;
  for (int v = 0; v < views; ++v) {
    const std::string view = kViews[v];
    obs["observation/" + view] = Image(image_size, 2 * v);
    if (cues) obs["observation/" + view + "_axis_cue"] = Image(image_size, 2 * v + 1);
    Eigen::Matrix3d K;
    K << image_size, 0, image_size / 2.0, 0, image_size, image_size / 2.0, 0, 0, 1;
    obs["observation/" + view + "_intrinsics"] = NdArray::FromMatrix(K);
    obs["observation/" + view + "_extrinsics"] = NdArray::FromMatrix(Eigen::Matrix4d::Identity());
  }
  const std::vector<float> state = {0.4f, 0.0f, 0.3f, 3.14f, 0.0f, 0.0f, 0.02f, 0.02f};
  const std::vector<float> joints = {0.0f, -1.57f, 1.57f, -1.57f, -1.57f, 0.0f};
  obs["observation/state"] = NdArray::FromFloat32({8}, state);
  obs["observation/joint_position"] = NdArray::FromFloat32({6}, joints);
  obs["prompt"] = "pick up the bowl";
  return obs;
}

PolicyBenchResult BenchPolicyQuery(const PolicyBenchOptions& options) {
  AXB_CHECK(options.repeats >= 1 && options.warmup >= 0, "bad repeat counts");
  std::unique_ptr<LocalPolicyServer> server;
  std::string url = options.url;
  if (url.empty()) {
    LocalServerOptions server_options;
    server_options.args = {"--policy", "zero", "--chunk", "10"};
    server = std::make_unique<LocalPolicyServer>(server_options);
    url = server->url();
  }
  const Map obs = MakeBenchObservation(options.image_size, options.views, options.cues);
  PolicyClient client(url);

  std::vector<double> encode, obs_decode, reply_decode, round_trip, infer, unpack, overhead;
  Encoder encoder;
  for (int i = 0; i < options.warmup + options.repeats; ++i) {
    const Clock::time_point t0 = Clock::now();
    const std::span<const uint8_t> bytes = encoder.Encode(obs, "bench observation");
    const Clock::time_point t1 = Clock::now();
    const Value decoded = Decode(bytes, "bench observation");
    const Clock::time_point t2 = Clock::now();
    const Map reply = client.Infer(obs);
    if (i < options.warmup) continue;
    const InferTiming& t = client.last_timing();
    encode.push_back(Ms(t0, t1));
    obs_decode.push_back(Ms(t1, t2));
    reply_decode.push_back(t.decode_s * 1e3);
    round_trip.push_back(t.round_trip_s * 1e3);
    const double infer_ms = ServerTiming(reply, "infer_ms").value_or(0.0);
    infer.push_back(infer_ms);
    unpack.push_back(ServerTiming(reply, "unpack_ms").value_or(0.0));
    overhead.push_back((t.encode_s + t.round_trip_s + t.decode_s) * 1e3 - infer_ms);
  }
  PolicyBenchResult r;
  r.encode_ms = Median(encode);
  r.observation_decode_ms = Median(obs_decode);
  r.reply_decode_ms = Median(reply_decode);
  r.round_trip_ms = Median(round_trip);
  r.server_infer_ms = Median(infer);
  r.server_unpack_ms = Median(unpack);
  r.query_overhead_ms = Median(overhead);
  r.request_bytes = client.last_timing().request_bytes;
  r.repeats = options.repeats;
  r.url = url;
  return r;
}

struct NullPolicy::Impl {
  Encoder encoder;
};

NullPolicy::NullPolicy() : impl_(std::make_unique<Impl>()), metadata_{{"policy", "null"}} {}
NullPolicy::~NullPolicy() = default;

ActionChunk NullPolicy::Act(const Observation& observation) {
  last_request_bytes_ = impl_->encoder.Encode(observation, "policy request").size();
  ActionChunk chunk;
  chunk.actions.push_back(Action{});  // all zeros, as the reference server's zero policy
  return chunk;
}

}  // namespace axisbench::policy
