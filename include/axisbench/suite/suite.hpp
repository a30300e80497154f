#pragma once
// A frozen benchmark suite (suites/*.json, README "AxisBench-v1"): axes of generalization, the
// tasks of each, how many episodes, and the protocol constants. `suite freeze` turns the suite
// file into its manifest, one line per episode with everything the episode's start depends on
// written out (object poses, camera azimuth, the cues' calibration errors, robot start, step
// limits, a seed hashed from the line), plus its fingerprints (reference frames, the end state
// of a replayed action sequence). `suite run` evaluates one policy server on the manifest,
// resumable and shardable like `eval`; an episode's outcome is a function of its line only.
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
#include <nlohmann/json.hpp>  // the structs hold JSON (manifest lines, frozen.json)
#include <string>
#include <vector>

#include "axisbench/core/json.hpp"
#include "axisbench/render/renderer.hpp"
#include "axisbench/rollout/evaluate.hpp"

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

// One manifest line.
struct SuiteEpisode {
  int index = 0;  // its line in the manifest, 0-based
  std::string id, axis, task;
  std::filesystem::path task_file;
  std::string task_sha256;
  rollout::EpisodeSetup setup;
  cue::Perturbation level;  // calibration magnitudes (zero elsewhere), for reading
  std::vector<double> robot_start;
  int max_steps = 0, replan_steps = 0;
  std::string seed;  // 16 hex digits: FNV-1a of the line without it
  core::Json line;   // as written
};

struct FrozenSuite {
  SuiteSpec spec;
  std::vector<SuiteEpisode> episodes;
  std::string sha256;  // the suite's identity
  core::Json frozen;   // S.frozen.json
};

// Writes the manifest, the fingerprints and S.frozen.json. Refuses (InputError) when a manifest
// exists already: a frozen suite is never rewritten.
FrozenSuite FreezeSuite(const SuiteSpec& spec);

// The frozen suite of a suite file, checked: the manifest's and the suite file's bytes against
// the hashes frozen.json holds, each line's seed against its content, each task file against
// its hash and its robot start. InputError names what differs ("was the manifest edited?").
FrozenSuite LoadFrozenSuite(const std::filesystem::path& suite_file);

// The fingerprint check: renders the reference episodes' first frames with `renderer`
// (the harness's defaults unless a test changes them) and replays the physics sequence. Each
// mismatch is one line in the result; empty when everything matches.
struct FingerprintCheck {
  std::vector<std::string> mismatches;
  core::Json details;  // per reference: measured differences
};
FingerprintCheck CheckFingerprints(const FrozenSuite& suite,
                                   const render::RendererOptions& renderer = {});

struct SuiteRunOptions {
  rollout::EvalOptions eval;                   // policy url, out, workers, batch, shard, timeouts
  std::vector<std::string> axes;      // empty: all
  bool strict_fingerprints = false;   // stop on a mismatch instead of marking it unofficial
  render::RendererOptions renderer;   // for the fingerprint check (tests perturb it)
};

struct SuiteRunSummary {
  int total = 0, already_done = 0, ran = 0, errors = 0, successes = 0;
  bool official = true;
  std::vector<std::string> unofficial_reasons;
};

// Runs the suite's episodes (of the chosen axes, in the shard) against one policy server; the
// `prompt` of each observation is its task's instruction. Writes DIR/suite_run.json (suite
// identity, counts, provenance, policy metadata, fingerprint results, constants) and appends
// to DIR/episodes.jsonl (records with id, axis and task). Checks everything and reaches the
// server before it creates DIR.
SuiteRunSummary RunSuite(const std::filesystem::path& suite_file, const SuiteRunOptions& options);

// The hex sha256 of `bytes` / of a file's bytes.
std::string Sha256Hex(const std::string& bytes);
std::string FileSha256(const std::filesystem::path& path);

}  // namespace axisbench::suite
