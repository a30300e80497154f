#pragma once
// A frozen suite's manifest (S.episodes.jsonl beside the suite file S.json, spec.hpp): one line
// per episode with everything the episode's start depends on written out (object poses, camera
// azimuth, the cues' calibration errors, robot start, step limits, a seed hashed from the
// line), and S.frozen.json, which holds the hashes and the fingerprints (fingerprint.hpp).
// `suite freeze` writes them once; every later use reads them back and checks them.

#include <filesystem>
#include <nlohmann/json.hpp>  // the structs hold JSON (manifest lines, frozen.json)
#include <string>
#include <vector>

#include "axisbench/core/json.hpp"
#include "axisbench/cue/perturb.hpp"
#include "axisbench/rollout/evaluate.hpp"
#include "axisbench/suite/spec.hpp"

namespace axisbench::suite {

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

// One manifest line read as LoadFrozenSuite reads each (its task file loaded to name its objects),
// without the suite's hashes: where a single episode is replayed (the Python environment's
// reset(options={"episode": line})). `where` prefixes messages. Throws InputError naming the
// key at fault.
SuiteEpisode ParseManifestLine(const core::Json& line, const std::string& where);

}  // namespace axisbench::suite
