#pragma once
// Worker processes: each builds its own world, EGL context and connection, so the parent
// (which only reads files) never holds state a fork could break; and the progress line.

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace axisbench::rollout {

// Forks `n` workers running work(k) for k = 0 .. n-1. A worker exits with work's return code,
// or 1 if it throws, and dies with the parent (PR_SET_PDEATHSIG), so a killed harness leaves no
// orphan. `tick` runs in the parent every 200 ms until all have exited. Returns each worker's
// exit code (-1: killed by a signal).
// What a throwing worker says: with `errors` null, it prints "\n<name> worker <k>: <what>" to
// stderr; otherwise nothing is printed and (*errors)[k] receives what() (at most 4 KiB; empty
// for a worker that did not throw), so the caller can make it the last line the user sees.
std::vector<int> RunWorkers(int n, const std::string& name, const std::function<int(int k)>& work,
                            const std::function<void()>& tick,
                            std::vector<std::string>* errors = nullptr);

// A progress line on stderr: rewritten in place on a terminal, one line every 10 s elsewhere
// (logs, CI). Print() skips calls that come too soon unless `final`.
class ProgressLine {
 public:
  explicit ProgressLine(bool enabled);
  void Print(const std::string& text, bool final = false);
  double minutes() const;  // since construction

 private:
  bool enabled_, tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace axisbench::rollout
