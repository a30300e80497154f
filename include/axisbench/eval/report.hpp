#pragma once
// Aggregation of finished episodes into report.json, heatmaps and report.html, for one run,
// merged shards or runs, and the comparison of two runs.

#include <filesystem>
#include <optional>
#include <utility>
#include <vector>

#include "axisbench/core/json.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::eval {

// The q-quantile (0..1) of `values` by nearest rank; 0 for none.
double Quantile(std::vector<double> values, double q);

// The 95% Wilson score interval of k successes in n trials ([0, 1] for n = 0).
std::pair<double, double> Wilson95(int k, int n);

// k successes of n episodes as report.json writes every split: {"episodes": n, "successes": k,
// "success_rate": k / n (0 for n = 0), "wilson95": [lo, hi]} (Wilson95).
core::Json RateJson(int k, int n);

// The report of `episodes` (records from episodes.jsonl; errors are counted apart and left out
// of every success rate): overall, per azimuth, per grid cell, per perturbation level, inside
// vs outside the training regions, timings and policy latency.
core::Json BuildReport(const std::vector<core::Json>& episodes, const core::Json& config);

// Merges the episodes of `dirs` (shards or runs of one sweep; one record per episode index,
// an error-free record preferred), writes out/report.json, out/episodes.jsonl when merging
// several dirs, a heatmap_<azimuth>.png per azimuth offset and out/report.html (the same as a
// page, with the failure videos found in the dirs' videos/ linked relative to out). `task`
// (for the training regions) is loaded from the config's task_file when null.
core::Json WriteReport(const std::vector<std::filesystem::path>& dirs,
                       const std::filesystem::path& out, const task::TaskSpec* task = nullptr);

// Writes compare_<azimuth>.png difference heatmaps (B - A), compare.md, a per-azimuth table of
// A vs B, and compare.html (side by side per split, the difference heatmaps) into `out`.
void WriteComparison(const std::filesystem::path& a, const std::filesystem::path& b,
                     const std::filesystem::path& out);

}  // namespace axisbench::eval
