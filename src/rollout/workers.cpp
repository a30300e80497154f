#include "axisbench/rollout/workers.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <thread>

#include "axisbench/core/error.hpp"

namespace axisbench::rollout {

namespace {

// A worker's error message fits one pipe buffer, so writing it never blocks the worker.
constexpr size_t kMaxErrorBytes = 4096;

// Reads what a finished worker left in its pipe, without waiting: a grandchild that inherited
// the write end must not stall the parent.
std::string DrainPipe(int fd) {
  std::string text;
  char buf[1024];
  for (ssize_t got; (got = ::read(fd, buf, sizeof buf)) > 0;)
    text.append(buf, static_cast<size_t>(got));
  return text;
}

}  // namespace

std::vector<int> RunWorkers(int n, const std::string& name, const std::function<int(int k)>& work,
                            const std::function<void()>& tick, std::vector<std::string>* errors) {
  std::vector<pid_t> pids;
  std::vector<int> error_fds;  // parent's read end of each worker's error pipe
  const auto cleanup = [&] {
    for (pid_t p : pids) kill(p, SIGKILL);
    for (pid_t p : pids) waitpid(p, nullptr, 0);
    for (int fd : error_fds) ::close(fd);
  };
  std::fflush(nullptr);
  for (int k = 0; k < n; ++k) {
    int pipe_fds[2] = {-1, -1};
    if (errors && ::pipe2(pipe_fds, O_NONBLOCK) != 0) {
      cleanup();
      throw Error(name + ": cannot create a pipe for worker " + std::to_string(k));
    }
    const pid_t pid = fork();
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() == 1) _exit(1);  // the parent died before prctl took effect
      int code = 0;
      try {
        code = work(k);
      } catch (const std::exception& e) {
        code = 1;
        if (errors) {
          const std::string what(e.what(), std::min(std::strlen(e.what()), kMaxErrorBytes));
          // Should the write fail, the parent sees exit code 1 and an empty message.
          [[maybe_unused]] const ssize_t written = ::write(pipe_fds[1], what.data(), what.size());
        } else {
          std::fprintf(stderr, "\n%s worker %d: %s\n", name.c_str(), k, e.what());
        }
      }
      std::fflush(nullptr);
      _exit(code);
    }
    if (errors) ::close(pipe_fds[1]);
    if (pid < 0) {
      if (errors) ::close(pipe_fds[0]);
      cleanup();
      throw Error(name + ": fork failed");
    }
    pids.push_back(pid);
    if (errors) error_fds.push_back(pipe_fds[0]);
  }
  std::vector<int> codes(pids.size(), 0);
  if (errors) errors->assign(pids.size(), "");
  for (size_t k = 0; k < pids.size();) {
    int status = 0;
    if (waitpid(pids[k], &status, WNOHANG) == 0) {
      if (tick) tick();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      continue;
    }
    codes[k] = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (errors) {
      (*errors)[k] = DrainPipe(error_fds[k]);
      ::close(error_fds[k]);
    }
    ++k;
  }
  return codes;
}

ProgressLine::ProgressLine(bool enabled)
    : enabled_(enabled),
      tty_(isatty(2) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_ - std::chrono::hours(1)) {}

void ProgressLine::Print(const std::string& text, bool final) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!tty_ && !final && now - last_ < std::chrono::seconds(10)) return;
  last_ = now;
  std::fprintf(stderr, "%s%s%s", tty_ ? "\r" : "", text.c_str(), tty_ && !final ? "   " : "\n");
}

double ProgressLine::minutes() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() / 60;
}

}  // namespace axisbench::rollout
