#pragma once
// A benchmark suite file (suites/*.json, README "AxisBench-v1"): axes of generalization, the
// tasks of each, how many episodes, and the protocol constants; read strictly. `suite freeze`
// turns it into its manifest (manifest.hpp).
//
// Files of a suite S (suites/S.json, written by hand):
//   suites/S.episodes.jsonl   the manifest
//   suites/S.frozen.json      the suite's sha256 (of the suite file's and the manifest's bytes),
//                             the manifest's, the fingerprints and the reference frames' hashes
//   suites/S.fingerprint/     the reference frames (PNG)
// None is edited in place: a changed suite is a new file (S_v2.json).

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>  // SuiteSpec holds JSON (the aggregation block)
#include <string>
#include <vector>

#include <Eigen/Core>

#include "axisbench/core/json.hpp"
#include "axisbench/cue/perturb.hpp"
#include "axisbench/rollout/observer.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::suite {

// What every episode of the suite shares.
struct SuiteProtocol {
  double control_hz = 10.0;            // checked against every task file
  std::vector<int> image_size = {256, 256};  // [width, height] of both views, checked likewise
  bool front = true, wrist = true;     // the views sent
  std::vector<std::string> cues;       // the cues offered (sent with every observation)
  bool cameras = true;                 // each view's believed intrinsics and extrinsics sent
  int replan_steps = 4;                // actions of a returned chunk executed before asking again
  std::map<std::string, int> max_steps;  // per task; a task not listed: the task file's
};

struct SuiteAxis {
  std::string name;  // nominal | position | viewpoint | calibration
  std::vector<std::string> tasks;
  int episodes = 0;  // per task, and per azimuth (viewpoint) or per level (calibration)
  std::vector<double> azimuth_offsets_deg;       // viewpoint
  std::vector<cue::Perturbation> levels;         // calibration (magnitudes; directions drawn)
  Eigen::Vector2d workspace_center = {0.5, 0.0}; // position: where the moved object may go, m
  Eigen::Vector2d workspace_extent = {0.5, 0.7};
  double region_margin = 0.03;  // position: at least this far outside every spawn region, m
};

struct SuiteSpec {
  std::string name;
  uint64_t seed = 0;
  SuiteProtocol protocol;
  std::vector<SuiteAxis> axes;
  core::Json aggregation;  // {"headline": "mean_of_axes", "axes": [...], "underpowered_halfwidth"}
  std::filesystem::path file;
  std::string file_sha256;
  // Beside `file`: S.episodes.jsonl, S.frozen.json, S.fingerprint/.
  std::filesystem::path ManifestPath() const;
  std::filesystem::path FrozenPath() const;
  std::filesystem::path FingerprintDir() const;
};

// Reads a suite file; InputError names the file and key for unknown keys, unknown axes or
// tasks, and bad values.
SuiteSpec LoadSuiteSpec(const std::filesystem::path& path);

// The task file a suite names by `task`: tasks/<task>.json (relative to the resource root).
std::filesystem::path SuiteTaskFile(const std::string& task);

// What every episode of task `t` observes under `protocol`: its views, cameras and cues.
rollout::ObservationConfig ProtocolObservation(const SuiteProtocol& protocol,
                                               const task::TaskSpec& t);

// A calibration level's magnitudes as suite files and manifests write them: {rotation_deg,
// translation_cm, focal_pct, principal_px}, every key required when read.
core::Json PerturbationToJson(const cue::Perturbation& p);
cue::Perturbation ReadPerturbation(const core::JsonPath& j);

// [x, y] (a position, m), as suite files and manifests write them; Fail()s unless 2 numbers.
Eigen::Vector2d ReadVec2(const core::JsonPath& j);

}  // namespace axisbench::suite
