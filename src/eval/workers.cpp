#include "axisbench/eval/workers.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <thread>

#include "axisbench/core/error.hpp"

namespace axisbench::eval {

std::vector<int> RunWorkers(int n, const std::string& name, const std::function<int(int k)>& work,
                            const std::function<void()>& tick) {
  std::vector<pid_t> pids;
  std::fflush(nullptr);
  for (int k = 0; k < n; ++k) {
    const pid_t pid = fork();
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() == 1) _exit(1);  // the parent died before prctl took effect
      int code = 0;
      try {
        code = work(k);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "\n%s worker %d: %s\n", name.c_str(), k, e.what());
        code = 1;
      }
      std::fflush(nullptr);
      _exit(code);
    }
    if (pid < 0) {
      for (pid_t p : pids) kill(p, SIGKILL);
      throw Error(name + ": fork failed");
    }
    pids.push_back(pid);
  }
  std::vector<int> codes(pids.size(), 0);
  for (size_t k = 0; k < pids.size();) {
    int status = 0;
    if (waitpid(pids[k], &status, WNOHANG) == 0) {
      if (tick) tick();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      continue;
    }
    codes[k] = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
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

}  // namespace axisbench::eval
