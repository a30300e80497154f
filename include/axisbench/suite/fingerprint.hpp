#pragma once
// A frozen suite's fingerprints: the reference episodes' first frames (both views, rendered
// when the suite was frozen) and the end state of a fixed action sequence replayed from each
// task's first episode. A machine that reproduces them renders and simulates as the suite's
// did; one that does not runs the suite unofficially.

#include <map>
#include <string>
#include <vector>

#include "axisbench/core/json.hpp"
#include "axisbench/render/renderer.hpp"
#include "axisbench/suite/manifest.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::suite {

// Renders the reference frames into spec.FingerprintDir() and replays the physics sequence of
// each task: frozen.json's "fingerprint" block (with the tolerances a check applies). `tasks`:
// the suite's tasks by name.
core::Json FreezeFingerprints(const SuiteSpec& spec, const std::vector<SuiteEpisode>& episodes,
                              const std::map<std::string, task::TaskSpec>& tasks);

// The fingerprint check: renders the reference episodes' first frames with `renderer`
// (the harness's defaults unless a test changes them) and replays the physics sequence. Each
// mismatch is one line in the result; empty when everything matches.
struct FingerprintCheck {
  std::vector<std::string> mismatches;
  core::Json details;  // per reference: measured differences
};
FingerprintCheck CheckFingerprints(const FrozenSuite& suite,
                                   const render::RendererOptions& renderer = {});

// CheckFingerprints run in a child process, so that the caller holds no EGL context (whose
// driver threads a fork would break) when it forks its workers; with the description of the
// renderer (EGL device) the child rendered with. Throws Error if the child fails.
struct MachineCheck {
  FingerprintCheck fingerprints;
  core::Json renderer;
};
MachineCheck CheckMachine(const FrozenSuite& suite, const render::RendererOptions& renderer);

}  // namespace axisbench::suite
