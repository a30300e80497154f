#pragma once
// Runs scripts/serve_policy.py as a child process on a free loopback port, for benchmarks,
// tests and runs that need a reference policy (zero, noise) without a server of their own.

#include <filesystem>
#include <string>
#include <vector>

namespace axisbench::policy {

struct LocalServerOptions {
  // The interpreter: Debian's, which has numpy, msgpack and websockets.
  std::string python = "/usr/bin/python3";
  // The server script; empty means core::ResolveResource("scripts/serve_policy.py").
  std::filesystem::path script;
  // Arguments after the script, e.g. {"--policy", "zero", "--chunk", "8"}. "--host 127.0.0.1"
  // and "--port 0" (the system picks a free port) are added unless given.
  std::vector<std::string> args;
  // How long to wait for the server to print its address, in seconds.
  double startup_timeout_s = 30.0;
};

// The child runs until Stop(), Kill() or destruction. Its stderr is the caller's; its stdout
// carries only the "serve_policy: listening on ws://HOST:PORT" line read at start-up. The child
// gets SIGTERM if the thread that started it exits (PR_SET_PDEATHSIG), so none is left behind.
class LocalPolicyServer {
 public:
  // Starts the server and waits for its address. Throws Error naming the command if it cannot
  // start, exits, or prints no address within startup_timeout_s.
  explicit LocalPolicyServer(LocalServerOptions options = {});
  ~LocalPolicyServer();  // Stop()
  LocalPolicyServer(const LocalPolicyServer&) = delete;
  LocalPolicyServer& operator=(const LocalPolicyServer&) = delete;

  const std::string& url() const { return url_; }  // "ws://127.0.0.1:PORT"
  int port() const { return port_; }
  int pid() const { return pid_; }
  bool running() const { return pid_ > 0; }

  // SIGTERM, then SIGKILL if the child is still there after `grace_s` seconds; reaps it.
  void Stop(double grace_s = 5.0);
  // Sends `signal` (SIGKILL by default) and reaps the child: an abrupt death, for tests.
  void Kill(int signal = 9);

 private:
  int pid_ = -1;
  int port_ = 0;
  std::string url_;
};

}  // namespace axisbench::policy
