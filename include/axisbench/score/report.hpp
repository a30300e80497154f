#pragma once
// Aggregation of finished episodes into report.json, heatmaps and report.html, for one run,
// merged shards or runs, and the comparison of two runs.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "axisbench/core/json.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::score {

// The 95% Wilson score interval of k successes in n trials ([0, 1] for n = 0).
std::pair<double, double> Wilson95(int k, int n);

// k successes of n episodes as report.json writes every split: {"episodes": n, "successes": k,
// "success_rate": k / n (0 for n = 0), "wilson95": [lo, hi]} (Wilson95).
core::Json RateJson(int k, int n);

// The bounding box (world xy, m) of the training spawn regions of one task object: a novel
// position inside it lies between the regions, one outside it beyond them.
struct RegionBox {
  std::string object;  // the object (or articulated object) whose regions it bounds
  Eigen::Vector2d min = Eigen::Vector2d::Zero(), max = Eigen::Vector2d::Zero();  // m
};

// The box of `object`'s spawn regions in `task`, or nullopt when it has none (or no such thing).
std::optional<RegionBox> TrainingRegionBox(const task::TaskSpec& task, const std::string& object);

// The report of `episodes` (records from episodes.jsonl). Every tally is RateJson plus
// "errors": the episodes of that tally that ended in an error, counted apart and left out of
// its rate. Tallies: "overall"; the splits by where the object stood, "in_distribution" and
// "novel" (the record's in_distribution flag), and of the novel ones "novel_interior" (xy inside
// `box`, both ends included) and "novel_exterior" (outside it), both 0/0 without a box;
// "per_azimuth" (keyed "%+.0f": "+30", "-20", "+0"), "per_perturbation" (a list in level order,
// each with its "level" and "perturbation"), "per_cell". Also "region_box" ({object, min, max}
// or null), the first error messages, timings and policy latency (error-free episodes).
core::Json BuildReport(const std::vector<core::Json>& episodes, const core::Json& config,
                       const std::optional<RegionBox>& box = std::nullopt);

// Merges the episodes of `dirs` (shards or runs of one sweep; one record per episode index,
// an error-free record preferred), writes out/report.json, out/episodes.jsonl when merging
// several dirs, a heatmap_<azimuth>.png per azimuth offset and out/report.html (the same as a
// page, with the failure videos found in the dirs' videos/ linked relative to out). `task`
// (for the training regions) is loaded from the config's task_file when null.
core::Json WriteReport(const std::vector<std::filesystem::path>& dirs,
                       const std::filesystem::path& out, const task::TaskSpec* task = nullptr);

// Pools runs of one sweep (one per training seed, say: their episode indices overlap, unlike
// shards') into the run directory `out`: config.json (the first run's, its policy named
// `policy_label` unless empty, its sweep's repeats times the number of runs, "pooled_runs"),
// episodes.jsonl (each run's episodes as WriteReport merges one dir, run r's indices shifted by
// r times the sweep's episode count) and WriteReport's files over them (the region box from the
// config's task_file). Throws InputError when a run's sweep differs from the first's or `out` is
// one of the runs.
core::Json WritePooledReport(const std::vector<std::filesystem::path>& runs,
                             const std::filesystem::path& out, const std::string& policy_label);

// Writes compare_<azimuth>.png difference heatmaps (B - A), compare.md, a per-azimuth table of
// A vs B, and compare.html (side by side per split, the difference heatmaps) into `out`.
void WriteComparison(const std::filesystem::path& a, const std::filesystem::path& b,
                     const std::filesystem::path& out);

}  // namespace axisbench::score
