#pragma once
// `suite run`: one policy server evaluated on a frozen suite's manifest, resumable and
// shardable like `eval`; an episode's outcome is a function of its manifest line only.

#include <filesystem>
#include <string>
#include <vector>

#include "axisbench/render/renderer.hpp"
#include "axisbench/rollout/evaluate.hpp"

namespace axisbench::suite {

struct SuiteRunOptions {
  rollout::EvalOptions eval;          // policy url, out, workers, batch, shard, timeouts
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
// to DIR/episodes.jsonl (records with id, axis and task), then scores it (DIR/scorecard.json,
// score::WriteScorecard). Checks everything and reaches the server before it creates DIR.
SuiteRunSummary RunSuite(const std::filesystem::path& suite_file, const SuiteRunOptions& options);

}  // namespace axisbench::suite
