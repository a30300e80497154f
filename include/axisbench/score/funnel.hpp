#pragma once
// Stage funnels: where the episodes of a tally were lost. Of the error-free episodes that carry
// stage records (episodes.jsonl's `stages`, task/stages.hpp), how many reached each stage, and of
// those that reached the stage before it, how many reached this one. Every report tally, every
// scorecard cell and every study table reads its stages through this one class.

#include <string>
#include <vector>

#include "axisbench/core/json.hpp"

namespace axisbench::score {

class Funnel {
 public:
  // Counts one episode record. Records with an error, or without `stages`, are not counted.
  // Throws InputError if its stage names differ from those of the records counted before.
  void Add(const core::Json& episode);

  bool empty() const { return n_ == 0; }
  int episodes() const { return n_; }  // error-free records with stages
  const std::vector<std::string>& names() const { return names_; }
  int reached(size_t k) const { return reached_[k]; }
  // Episodes that reached stage k - 1 (k = 0: every episode), and of them those that reached k.
  int previous(size_t k) const { return k == 0 ? n_ : reached_[k - 1]; }
  int reached_after_previous(size_t k) const { return after_[k]; }
  // The mean over episodes of (furthest stage index + 1) / number of stages: 0 for an episode
  // that reached nothing, 1 for a success reached through every stage.
  double mean_progress() const;

  // {"episodes": n, "mean_progress": p, "stages": [{"name", "reached": RateJson(k, n),
  //   "given_previous": RateJson(k', previous)}, ...]} (score/report.hpp's RateJson: "episodes"
  // and "successes" there count the denominator and the stage's episodes).
  core::Json ToJson() const;

 private:
  std::vector<std::string> names_;
  int n_ = 0;
  std::vector<int> reached_, after_;
  double progress_sum_ = 0.0;
};

// The funnel of `episodes` (records), empty if none carries stages.
Funnel FunnelOf(const std::vector<core::Json>& episodes);

}  // namespace axisbench::score
