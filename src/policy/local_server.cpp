#include "axisbench/policy/local_server.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"

namespace axisbench::policy {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::string_view kListening = "serve_policy: listening on ";

bool HasArg(const std::vector<std::string>& args, std::string_view name) {
  return std::any_of(args.begin(), args.end(), [&](const std::string& a) {
    return a == name || a.starts_with(std::string(name) + "=");
  });
}

std::string ExitText(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "was killed by signal " + std::to_string(WTERMSIG(status));
  return "stopped";
}

}  // namespace

LocalPolicyServer::LocalPolicyServer(LocalServerOptions options) {
  const std::filesystem::path script =
      options.script.empty() ? core::ResolveResource("scripts/serve_policy.py") : options.script;
  std::vector<std::string> argv_s = {options.python, script.string()};
  argv_s.insert(argv_s.end(), options.args.begin(), options.args.end());
  if (!HasArg(options.args, "--host")) argv_s.insert(argv_s.end(), {"--host", "127.0.0.1"});
  if (!HasArg(options.args, "--port")) argv_s.insert(argv_s.end(), {"--port", "0"});
  std::string command;
  for (const std::string& a : argv_s) command += (command.empty() ? "" : " ") + a;

  // Everything the child needs is prepared before fork(): after it, only async-signal-safe
  // calls are allowed.
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    throw Error("policy server: pipe failed: " + std::string(std::strerror(errno)));
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    throw Error("policy server: fork failed: " + std::string(std::strerror(errno)));
  }
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);  // the parent died before prctl took effect
    dup2(fds[1], STDOUT_FILENO);        // dup2 clears O_CLOEXEC on the copy
    execv(argv[0], argv.data());
    const char msg[] = "policy server: exec failed\n";
    [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, msg, sizeof msg - 1);
    _exit(127);
  }
  close(fds[1]);
  pid_ = pid;

  // Read stdout until the address line arrives, the child exits, or the time is up.
  const Clock::time_point deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(options.startup_timeout_s));
  std::string out;
  std::string failure;
  while (true) {
    const size_t eol = out.find('\n');
    if (eol != std::string::npos) {
      const std::string line = out.substr(0, eol);
      if (line.starts_with(kListening)) {
        url_ = line.substr(kListening.size());
        const size_t colon = url_.rfind(':');
        port_ = colon == std::string::npos ? 0 : std::atoi(url_.c_str() + colon + 1);
        if (port_ <= 0) failure = "printed a bad address line \"" + line + "\"";
      } else {
        failure = "printed \"" + line + "\" instead of its address";
      }
      break;
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) {
      failure = "printed no address within " + std::to_string(options.startup_timeout_s) + " s";
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = poll(&p, 1, static_cast<int>(left.count()));
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) {
      failure = "poll failed: " + std::string(std::strerror(errno));
      break;
    }
    if (ready == 0) continue;
    char buf[4096];
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {  // end of file: the child exited (or closed stdout)
      int status = 0;
      if (waitpid(pid_, &status, 0) == pid_) {
        pid_ = -1;
        failure = ExitText(status) + " before printing its address";
      } else {
        failure = "closed its stdout before printing its address";
      }
      break;
    }
    out.append(buf, static_cast<size_t>(n));
  }
  close(fds[0]);  // the server writes nothing more to stdout
  if (!failure.empty()) {
    Stop(1.0);
    throw Error("policy server (" + command + ") " + failure);
  }
}

LocalPolicyServer::~LocalPolicyServer() { Stop(); }

void LocalPolicyServer::Stop(double grace_s) {
  if (pid_ <= 0) return;
  kill(pid_, SIGTERM);
  const Clock::time_point deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                        std::chrono::duration<double>(grace_s));
  while (Clock::now() < deadline) {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_ || (r < 0 && errno == ECHILD)) {
      pid_ = -1;
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  Kill(SIGKILL);
}

void LocalPolicyServer::Kill(int signal) {
  if (pid_ <= 0) return;
  kill(pid_, signal);
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
}

}  // namespace axisbench::policy
