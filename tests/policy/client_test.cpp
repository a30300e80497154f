// Integration tests: the real scripts/serve_policy.py as a child process on a free loopback
// port (LocalPolicyServer stops it when the test ends, pass or fail).
#include "common/errors.hpp"
#include "axisbench/policy/client.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <future>

#include "axisbench/policy/bench.hpp"
#include "axisbench/policy/local_server.hpp"
#include "axisbench/policy/remote_policy.hpp"

namespace axisbench::policy {
namespace {

using axisbench::testing::MessageOf;

using Clock = std::chrono::steady_clock;

// Short timeouts keep the fault tests fast; the slack absorbs a loaded test machine.
constexpr double kRequestTimeoutS = 0.5;
constexpr double kConnectTimeoutS = 0.5;
constexpr double kTimingSlackS = 1.5;
constexpr double kStartupDelayS = 0.7;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// A loopback port nobody listens on (bound, read, released).
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  socklen_t len = sizeof addr;
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  close(fd);
  return ntohs(addr.sin_port);
}

LocalPolicyServer Server(std::vector<std::string> args) {
  LocalServerOptions options;
  options.args = std::move(args);
  return LocalPolicyServer(options);
}

ClientOptions Fast() {
  ClientOptions o;
  o.connect_timeout_s = 10.0;
  o.request_timeout_s = kRequestTimeoutS;
  return o;
}

Observation SmallObservation() {
  return {{"observation/state", NdArray::FromFloat32({8}, std::vector<float>(8, 0.5f))},
          {"prompt", "pick up the bowl"}};
}

TEST(PolicyUrl, ParsesHostPortAndPath) {
  WebsocketUrl u = ParseWebsocketUrl("ws://127.0.0.1:8000");
  EXPECT_EQ(u.host, "127.0.0.1");
  EXPECT_EQ(u.port, "8000");
  EXPECT_EQ(u.target, "/");
  u = ParseWebsocketUrl("ws://localhost/policy/a");
  EXPECT_EQ(u.port, "80");
  EXPECT_EQ(u.target, "/policy/a");
  u = ParseWebsocketUrl("ws://[::1]:9000/x");
  EXPECT_EQ(u.host, "::1");
  EXPECT_EQ(u.port, "9000");
  EXPECT_EQ(MessageOf<InputError>([] { ParseWebsocketUrl("http://x:1"); }),
            "policy url \"http://x:1\": expected ws://host[:port][/path]");
  EXPECT_TRUE(Contains(MessageOf<InputError>([] { ParseWebsocketUrl("wss://x"); }), "TLS"));
  EXPECT_TRUE(Contains(MessageOf<InputError>([] { ParseWebsocketUrl("ws://x:99999"); }),
                       "bad port \"99999\""));
  EXPECT_TRUE(Contains(MessageOf<InputError>([] { ParseWebsocketUrl("ws://:80"); }), "no host"));
}

TEST(PolicyClient, ZeroServerSendsMetadataAndTheZeroAction) {
  LocalPolicyServer server = Server({"--policy", "zero"});
  RemotePolicy policy(server.url(), Fast());
  EXPECT_EQ(policy.metadata().at("policy"), Value("zero"));
  EXPECT_EQ(policy.metadata().at("action_dim"), Value(7));
  const ActionChunk chunk = policy.Act(SmallObservation());
  ASSERT_EQ(chunk.actions.size(), 1u);  // a (7,) reply
  EXPECT_EQ(chunk.actions[0], Action{});
  EXPECT_TRUE(chunk.extra.at("server_timing").AsMap().count("infer_ms"));
  EXPECT_EQ(chunk.extra.at("request_index"), Value(0));
  EXPECT_EQ(policy.Act(SmallObservation()).extra.at("request_index"), Value(1));
  EXPECT_GT(policy.client().last_timing().request_bytes, 0u);
}

TEST(PolicyClient, ChunkedRepliesParseToHRows) {
  LocalPolicyServer server = Server({"--policy", "zero", "--chunk", "5"});
  RemotePolicy policy(server.url(), Fast());
  EXPECT_EQ(policy.metadata().at("action_horizon"), Value(5));
  EXPECT_EQ(policy.Act(SmallObservation()).actions.size(), 5u);
}

TEST(PolicyClient, NoiseIsDeterministicPerSeedAndCarriesAFullObservation) {
  LocalPolicyServer a = Server({"--policy", "noise", "--seed", "3", "--chunk", "4"});
  LocalPolicyServer b = Server({"--policy", "noise", "--seed", "3", "--chunk", "4"});
  RemotePolicy pa(a.url(), Fast());
  RemotePolicy pb(b.url(), Fast());
  // Four 256² images: more than websockets' default 1 MiB frame limit.
  const Observation obs = MakeBenchObservation(256, 2, true);
  const ActionChunk ca = pa.Act(obs);
  const ActionChunk cb = pb.Act(obs);
  ASSERT_EQ(ca.actions.size(), 4u);
  EXPECT_EQ(ca.actions, cb.actions);
  EXPECT_NE(ca.actions[0], Action{});
  for (const Action& action : ca.actions) {
    EXPECT_GE(action[6], -1.0);
    EXPECT_LE(action[6], 1.0);
  }
}

TEST(PolicyClient, TextErrorFrameBecomesAnErrorWithTheServersText) {
  LocalPolicyServer server =
      Server({"--policy", "zero", "--fault", "text-error", "--fault-count", "1"});
  RemotePolicy policy(server.url(), Fast());
  const std::string msg = MessageOf<Error>([&] { policy.Act(SmallObservation()); });
  EXPECT_TRUE(Contains(msg, "policy server at " + server.url() + ": server error: ")) << msg;
  EXPECT_TRUE(Contains(msg, "Traceback")) << msg;
  EXPECT_TRUE(Contains(msg, "injected fault: text-error")) << msg;
  EXPECT_FALSE(policy.client().connected());
  // The next request connects again and is answered.
  EXPECT_EQ(policy.Act(SmallObservation()).actions.size(), 1u);
  EXPECT_TRUE(policy.client().connected());
}

TEST(PolicyClient, NanActionsAreReturnedAndValidateRefusesThem) {
  LocalPolicyServer server = Server({"--policy", "zero", "--chunk", "2", "--fault", "nan"});
  RemotePolicy policy(server.url(), Fast());
  const ActionChunk chunk = policy.Act(SmallObservation());
  EXPECT_TRUE(std::isnan(chunk.actions[0][0]));
  EXPECT_EQ(MessageOf<Error>([&] { ValidateActions(chunk); }),
            "policy reply: NaN in actions[0][0]");
}

TEST(PolicyClient, WrongShapeNamesTheShape) {
  LocalPolicyServer server = Server({"--policy", "zero", "--fault", "bad-shape"});
  RemotePolicy policy(server.url(), Fast());
  EXPECT_EQ(MessageOf<InputError>([&] { policy.Act(SmallObservation()); }),
            "policy reply: actions: expected shape (7,) or (H,7) with H >= 1, got [3,5]");
  EXPECT_TRUE(policy.client().connected()) << "a malformed reply leaves the connection usable";
}

TEST(PolicyClient, HangTimesOutWithinTheRequestTimeout) {
  LocalPolicyServer server = Server({"--policy", "zero", "--fault", "hang"});
  PolicyClient client(server.url(), Fast());
  const Clock::time_point t0 = Clock::now();
  const std::string msg = MessageOf<TimeoutError>([&] { client.Infer(SmallObservation()); });
  const double waited = SecondsSince(t0);
  EXPECT_TRUE(Contains(msg, "no reply within 0.5 s")) << msg;
  EXPECT_GE(waited, kRequestTimeoutS);
  EXPECT_LT(waited, kRequestTimeoutS + kTimingSlackS);
  EXPECT_FALSE(client.connected());
}

TEST(PolicyClient, ALateReplyIsNeverTakenForTheNextOne) {
  // Request 0 is answered after 1.5 s, past the 0.5 s timeout; request 1 at once.
  LocalPolicyServer server = Server(
      {"--policy", "zero", "--fault", "delay", "--fault-delay", "1.5", "--fault-count", "1"});
  PolicyClient client(server.url(), Fast());
  EXPECT_THROW(client.Infer(SmallObservation()), TimeoutError);
  const Map reply = client.Infer(SmallObservation());
  EXPECT_EQ(reply.at("request_index"), Value(1));
}

TEST(PolicyClient, ServerClosingTheConnectionIsAClearError) {
  LocalPolicyServer server = Server({"--policy", "zero", "--fault", "close", "--fault-after", "1"});
  RemotePolicy policy(server.url(), Fast());
  EXPECT_EQ(policy.Act(SmallObservation()).actions.size(), 1u);
  EXPECT_EQ(MessageOf<Error>([&] { policy.Act(SmallObservation()); }),
            "policy server at " + server.url() +
                ": connection closed: the server closed it (code 1000, \"injected fault: close\")");
}

TEST(PolicyClient, KilledServerIsAClearError) {
  LocalPolicyServer server = Server({"--policy", "zero"});
  PolicyClient client(server.url(), Fast());
  client.Infer(SmallObservation());
  server.Kill();
  const std::string msg = MessageOf<Error>([&] { client.Infer(SmallObservation()); });
  EXPECT_TRUE(Contains(msg, "policy server at " + server.url() + ": connection closed: ")) << msg;
  EXPECT_FALSE(client.connected());
}

TEST(PolicyClient, WaitsForAServerThatStartsLate) {
  const int port = FreePort();
  const std::string url = "ws://127.0.0.1:" + std::to_string(port);
  const Clock::time_point t0 = Clock::now();
  auto connecting = std::async(std::launch::async, [&] { return PolicyClient(url, Fast()); });
  LocalPolicyServer server = Server({"--policy", "zero", "--port", std::to_string(port),
                                     "--startup-delay", std::to_string(kStartupDelayS)});
  PolicyClient client = connecting.get();
  EXPECT_GE(SecondsSince(t0), kStartupDelayS);
  EXPECT_EQ(client.metadata().at("policy"), Value("zero"));
  EXPECT_EQ(client.Infer(SmallObservation()).count("actions"), 1u);
}

TEST(PolicyClient, NoServerErrorsAtTheConnectDeadline) {
  const std::string url = "ws://127.0.0.1:" + std::to_string(FreePort());
  ClientOptions options;
  options.connect_timeout_s = kConnectTimeoutS;
  const Clock::time_point t0 = Clock::now();
  const std::string msg = MessageOf<TimeoutError>([&] { PolicyClient client(url, options); });
  const double waited = SecondsSince(t0);
  EXPECT_TRUE(Contains(msg, "policy server at " + url + ": no server answered within 0.5 s"))
      << msg;
  EXPECT_TRUE(Contains(msg, "refused")) << msg;
  EXPECT_GE(waited, kConnectTimeoutS);
  EXPECT_LT(waited, kConnectTimeoutS + kTimingSlackS);
}

TEST(PolicyClient, OversizeReplyIsRefused) {
  LocalPolicyServer server = Server({"--policy", "zero", "--chunk", "50"});
  ClientOptions options = Fast();
  options.max_message_bytes = 1000;  // the metadata fits, 50 x 7 float32 do not
  PolicyClient client(server.url(), options);
  EXPECT_EQ(MessageOf<Error>([&] { client.Infer(SmallObservation()); }),
            "policy server at " + server.url() + ": a message exceeds the maximum of 1000 bytes");
}

TEST(PolicyClient, InvalidObservationIsRefusedBeforeSending) {
  LocalPolicyServer server = Server({"--policy", "zero"});
  PolicyClient client(server.url(), Fast());
  Observation obs = SmallObservation();
  obs["observation/state"] = NdArray{"<f4", {8}, std::vector<uint8_t>(5)};
  EXPECT_EQ(MessageOf<InputError>([&] { client.Infer(obs); }),
            "policy request: observation/state: data holds 5 bytes, shape [8] of <f4 needs 32");
  EXPECT_TRUE(client.connected());
  EXPECT_EQ(client.Infer(SmallObservation()).at("request_index"), Value(0));
}

TEST(PolicyLocalServer, AScriptThatCannotStartIsReported) {
  LocalServerOptions options;
  options.script = "/nonexistent/serve_policy.py";
  options.args = {"--policy", "zero"};
  const std::string msg = MessageOf<Error>([&] { LocalPolicyServer server(options); });
  EXPECT_TRUE(Contains(msg, "/nonexistent/serve_policy.py")) << msg;
  EXPECT_TRUE(Contains(msg, "exited with status 2 before printing its address")) << msg;
}

TEST(PolicyBench, MeasuresAQuery) {
  PolicyBenchOptions options;
  options.warmup = 2;
  options.repeats = 5;
  const PolicyBenchResult r = BenchPolicyQuery(options);
  EXPECT_EQ(r.repeats, 5);
  EXPECT_GT(r.request_bytes, 4u * 256 * 256 * 3);
  EXPECT_GT(r.encode_ms, 0.0);
  EXPECT_GT(r.round_trip_ms, r.server_infer_ms);
  EXPECT_GT(r.query_overhead_ms, 0.0);
}

}  // namespace
}  // namespace axisbench::policy
