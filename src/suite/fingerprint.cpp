#include "axisbench/suite/fingerprint.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <set>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/cue/png.hpp"
#include "axisbench/render/egl_context.hpp"
#include "axisbench/rollout/observer.hpp"
#include "axisbench/rollout/workers.hpp"
#include "axisbench/sim/world.hpp"
#include "axisbench/suite/hash.hpp"
#include "axisbench/task/placement.hpp"

namespace axisbench::suite {

using rollout::EpisodeSetup;
using rollout::Frame;
using rollout::ObservationConfig;
using rollout::Observer;
using rollout::RunWorkers;

namespace {

namespace fs = std::filesystem;
using core::Json;

// The fixed action sequence the physics fingerprint replays: down and across with a slow yaw,
// the gripper closing part-way, then up: contact with the table or an object is likely.
std::vector<sim::Action> FingerprintActions() {
  std::vector<sim::Action> actions;
  constexpr int kSteps = 60;
  for (int i = 0; i < kSteps; ++i) {
    sim::Action a = sim::Action::Zero();
    a << 0.01 * std::sin(0.3 * i), 0.01 * std::cos(0.23 * i), i < 35 ? -0.008 : 0.008, 0.0, 0.0,
        0.02 * std::sin(0.1 * i), i >= 25 ? 1.0 : -1.0;
    actions.push_back(a);
  }
  return actions;
}

std::vector<double> ReplayState(const task::TaskSpec& t, const EpisodeSetup& setup) {
  sim::World world(std::make_shared<const sim::WorldModel>(task::MakeWorldSpec(t)),
                   task::SimPlacement(t, setup.placement));
  for (const auto& a : FingerprintActions()) world.Step(a);
  return world.GetState();
}

// The reference frames: the first frame of each reference episode, both views.
struct RenderedReference {
  std::string id;
  core::Image front, wrist;
};

RenderedReference RenderReference(const SuiteSpec& spec, const task::TaskSpec& t,
                                  const SuiteEpisode& e, const render::RendererOptions& options) {
  const auto model = std::make_shared<const sim::WorldModel>(task::MakeWorldSpec(t));
  sim::World world(model, task::SimPlacement(t, e.setup.placement));
  ObservationConfig c = ProtocolObservation(spec.protocol, t);
  c.front = c.wrist = true;
  c.cues = false;
  Observer observer(t, model->VisualModel(), c, options);
  observer.SetEpisode(e.setup.azimuth_offset_deg, e.setup.camera_errors);
  const Frame& f = observer.Observe(world);
  return {e.id, f.front.rgb, f.wrist.rgb};
}

// Mean absolute difference (levels, over every channel) and the fraction of pixels where some
// channel differs by more than kLargeDiff.
constexpr int kLargeDiff = 16;

std::pair<double, double> ImageDifference(const core::Image& a, const core::Image& b) {
  if (a.width != b.width || a.height != b.height) return {255.0, 1.0};
  double sum = 0;
  size_t large = 0;
  const size_t pixels = static_cast<size_t>(a.width) * a.height;
  for (size_t p = 0; p < pixels; ++p) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(int(a.data[3 * p + c]) - int(b.data[3 * p + c]));
      sum += d;
      worst = std::max(worst, d);
    }
    large += worst > kLargeDiff;
  }
  return {sum / (3.0 * static_cast<double>(pixels)), static_cast<double>(large) / static_cast<double>(pixels)};
}

// The tolerances of the render fingerprint (README "AxisBench-v1" says why these).
constexpr double kMaxMeanDiff = 1.0;        // levels of 255, over the whole frame
constexpr double kMaxLargeFraction = 0.002;  // of the pixels, differing by > kLargeDiff
// Of the physics fingerprint: the largest difference of any state entry (m, rad, m/s).
constexpr double kMaxStateDiff = 1e-4;

// The reference episodes: the first nominal episode of the first, middle and last nominal
// task, the first viewpoint episode at the largest azimuth offset, the first calibration one.
std::vector<int> ReferenceEpisodes(const std::vector<SuiteEpisode>& episodes) {
  std::vector<int> out;
  std::vector<int> nominal_firsts;
  std::set<std::string> seen;
  for (const auto& e : episodes) {
    if (e.axis == "nominal" && seen.insert(e.task).second) nominal_firsts.push_back(e.index);
  }
  if (!nominal_firsts.empty()) {
    for (size_t k : {size_t{0}, nominal_firsts.size() / 2, nominal_firsts.size() - 1}) {
      if (std::find(out.begin(), out.end(), nominal_firsts[k]) == out.end()) out.push_back(nominal_firsts[k]);
    }
  }
  int view = -1, calib = -1;
  for (const auto& e : episodes) {
    if (e.axis == "viewpoint" &&
        (view < 0 || std::abs(e.setup.azimuth_offset_deg) > std::abs(episodes[view].setup.azimuth_offset_deg))) {
      view = e.index;
    }
    if (e.axis == "calibration" && calib < 0 && !e.level.is_zero()) calib = e.index;
  }
  if (view >= 0) out.push_back(view);
  if (calib >= 0) out.push_back(calib);
  return out;
}

std::string SafeName(const std::string& id) {
  std::string s = id;
  for (char& c : s) {
    if (c == '/') c = '_';
  }
  return s;
}

// Runs `f` in a child process and returns what it returned: the parent must hold no EGL context
// (whose driver threads a fork would break) when it forks the workers.
Json InChildProcess(const std::string& name, const std::function<Json()>& f) {
  char path[] = "/tmp/axisbench-suite-XXXXXX";
  const int fd = ::mkstemp(path);
  if (fd < 0) throw Error("cannot create a temporary file in /tmp");
  ::close(fd);
  std::vector<std::string> errors;
  const std::vector<int> codes = RunWorkers(
      1, name, [&](int) {
        core::WriteJsonFile(path, f());
        return 0;
      },
      [] {}, &errors);
  Json out;
  if (codes[0] == 0) out = core::ReadJsonFile(path);
  fs::remove(path);
  if (codes[0] != 0) throw Error(name + ": " + (errors[0].empty() ? "failed" : errors[0]));
  return out;
}

}  // namespace

Json FreezeFingerprints(const SuiteSpec& spec, const std::vector<SuiteEpisode>& episodes,
                        const std::map<std::string, task::TaskSpec>& tasks) {
  Json render = Json::array();
  fs::create_directories(spec.FingerprintDir());
  for (int index : ReferenceEpisodes(episodes)) {
    const SuiteEpisode& e = episodes[index];
    const RenderedReference r = RenderReference(spec, tasks.at(e.task), e, {});
    Json entry = {{"id", e.id}};
    for (const auto& [view, image] : {std::pair{"front", &r.front}, std::pair{"wrist", &r.wrist}}) {
      const std::string file = SafeName(e.id) + "_" + view + ".png";
      cue::WritePng(*image, spec.FingerprintDir() / file);
      entry[view] = {{"file", file}, {"sha256", FileSha256(spec.FingerprintDir() / file)}};
    }
    render.push_back(entry);
  }
  Json physics = Json::array();
  std::set<std::string> seen;
  for (const auto& e : episodes) {
    if (!seen.insert(e.task).second) continue;
    physics.push_back({{"task", e.task}, {"id", e.id}, {"steps", FingerprintActions().size()},
                       {"state", ReplayState(tasks.at(e.task), e.setup)}});
  }
  return {{"render", render},
          {"render_tolerance", {{"mean_abs_diff", kMaxMeanDiff},
                                {"large_diff_levels", kLargeDiff},
                                {"large_diff_fraction", kMaxLargeFraction}}},
          {"physics", physics},
          {"physics_tolerance", kMaxStateDiff}};
}

FingerprintCheck CheckFingerprints(const FrozenSuite& suite,
                                   const render::RendererOptions& renderer) {
  FingerprintCheck check;
  check.details = {{"render", Json::array()}, {"physics", Json::array()}};
  const Json& fp = suite.frozen.at("fingerprint");
  std::map<std::string, const SuiteEpisode*> by_id;
  for (const auto& e : suite.episodes) by_id[e.id] = &e;
  std::map<std::string, task::TaskSpec> tasks;
  auto task_of = [&](const SuiteEpisode& e) -> const task::TaskSpec& {
    auto it = tasks.find(e.task);
    if (it == tasks.end()) it = tasks.emplace(e.task, task::LoadTask(core::ResolveResource(e.task_file))).first;
    return it->second;
  };
  for (const auto& ref : fp.at("render")) {
    const SuiteEpisode& e = *by_id.at(ref.at("id").get<std::string>());
    const RenderedReference now = RenderReference(suite.spec, task_of(e), e, renderer);
    for (const auto& [view, image] : {std::pair{"front", &now.front}, std::pair{"wrist", &now.wrist}}) {
      const core::Image expected =
          cue::ReadPng(suite.spec.FingerprintDir() / ref.at(view).at("file").get<std::string>());
      const auto [mean, large] = ImageDifference(*image, expected);
      check.details["render"].push_back(
          {{"id", e.id}, {"view", view}, {"mean_abs_diff", mean}, {"large_diff_fraction", large}});
      if (mean > kMaxMeanDiff || large > kMaxLargeFraction) {
        char text[300];
        std::snprintf(text, sizeof text,
                      "render fingerprint: %s %s view differs from the reference frame (mean "
                      "|diff| %.2f levels, limit %.1f; %.2f%% of pixels off by > %d, limit %.1f%%)",
                      e.id.c_str(), view, mean, kMaxMeanDiff, 100 * large, kLargeDiff,
                      100 * kMaxLargeFraction);
        check.mismatches.push_back(text);
      }
    }
  }
  for (const auto& ref : fp.at("physics")) {
    const SuiteEpisode& e = *by_id.at(ref.at("id").get<std::string>());
    const std::vector<double> now = ReplayState(task_of(e), e.setup);
    const auto expected = ref.at("state").get<std::vector<double>>();
    double worst = now.size() == expected.size() ? 0.0 : INFINITY;
    for (size_t i = 0; i < now.size() && i < expected.size(); ++i) {
      worst = std::max(worst, std::abs(now[i] - expected[i]));
    }
    check.details["physics"].push_back({{"task", e.task}, {"max_abs_diff", worst}});
    if (!(worst <= kMaxStateDiff)) {
      char text[300];
      std::snprintf(text, sizeof text,
                    "physics fingerprint: %s's replayed state differs from the reference by up "
                    "to %.3g (limit %.0e)", e.task.c_str(), worst, kMaxStateDiff);
      check.mismatches.push_back(text);
    }
  }
  return check;
}

MachineCheck CheckMachine(const FrozenSuite& suite, const render::RendererOptions& renderer) {
  const Json checked = InChildProcess("fingerprint check", [&] {
    const FingerprintCheck c = CheckFingerprints(suite, renderer);
    const task::TaskSpec first = task::LoadTask(core::ResolveResource(suite.episodes.front().task_file));
    const sim::WorldModel model(task::MakeWorldSpec(first));
    const Observer probe(first, model.VisualModel(), {});
    return Json{{"mismatches", c.mismatches}, {"details", c.details},
                {"renderer", probe.renderer().context().description()}};
  });
  MachineCheck out;
  out.fingerprints.mismatches = checked.at("mismatches").get<std::vector<std::string>>();
  out.fingerprints.details = checked.at("details");
  out.renderer = checked.at("renderer");
  return out;
}

}  // namespace axisbench::suite
