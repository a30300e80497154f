#include "axisbench/suite/suite.hpp"

#include <openssl/evp.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/cue/cue_spec.hpp"
#include "axisbench/cue/png.hpp"
#include "axisbench/render/egl_context.hpp"
#include "axisbench/rollout/episode.hpp"
#include "axisbench/rollout/provenance.hpp"
#include "axisbench/rollout/workers.hpp"
#include "axisbench/score/scorecard.hpp"
#include "axisbench/sim/engine.hpp"
#include "axisbench/task/placement.hpp"

namespace axisbench::suite {

using rollout::DescribeRunHost;
using rollout::EpisodePlan;
using rollout::EpisodeSetup;
using rollout::EvalOptions;
using rollout::FinishedEpisodes;
using rollout::Fnv1a;
using rollout::Frame;
using rollout::HashHex;
using rollout::ObservationConfig;
using rollout::Observer;
using rollout::PlanOutcome;
using rollout::PrepareResume;
using rollout::ProbePolicyServer;
using rollout::ReadEpisodes;
using rollout::RunLock;
using rollout::RunPlan;
using rollout::RunWorkers;
using rollout::ValidateOptions;
namespace {

namespace fs = std::filesystem;
using core::Json;
using core::JsonPath;

const std::set<std::string> kAxisNames = {"nominal", "position", "viewpoint", "calibration"};
constexpr const char* kAxisOrder[] = {"nominal", "position", "viewpoint", "calibration"};

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteBytes(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << bytes;
    if (!out) throw Error(tmp.string() + ": write failed");
  }
  fs::rename(tmp, path);
}

fs::path TaskFileOf(const std::string& task) { return fs::path("tasks") / (task + ".json"); }

Json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Json Vec(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }

Json PerturbationToJson(const cue::Perturbation& p) {
  return {{"rotation_deg", p.rotation_deg}, {"translation_cm", p.translation_cm},
          {"focal_pct", p.focal_pct}, {"principal_px", p.principal_px}};
}

cue::Perturbation ReadPerturbation(const JsonPath& j) {
  j.RequireKeys({"rotation_deg", "translation_cm", "focal_pct", "principal_px"});
  cue::Perturbation p;
  p.rotation_deg = j.NumberOr("rotation_deg", 0.0);
  p.translation_cm = j.NumberOr("translation_cm", 0.0);
  p.focal_pct = j.NumberOr("focal_pct", 0.0);
  p.principal_px = j.NumberOr("principal_px", 0.0);
  return p;
}

Json CameraErrorToJson(const cue::CameraError& e) {
  return {{"rotation_axis", Vec(e.rotation_axis)},
          {"rotation_deg", e.rotation_deg},
          {"translation_direction", Vec(e.translation_direction)},
          {"translation_cm", e.translation_cm},
          {"focal_pct", e.focal_pct},
          {"principal_px", e.principal_px},
          {"principal_angle_rad", e.principal_angle_rad}};
}

Eigen::Vector3d ReadVec3(const JsonPath& j) {
  if (j.size() != 3) j.Fail("expected an array of 3 numbers");
  return {j[0].Number(), j[1].Number(), j[2].Number()};
}

Eigen::Vector2d ReadVec2(const JsonPath& j) {
  if (j.size() != 2) j.Fail("expected an array of 2 numbers");
  return {j[0].Number(), j[1].Number()};
}

cue::CameraError ReadCameraError(const JsonPath& j) {
  j.RequireKeys({"rotation_axis", "rotation_deg", "translation_direction", "translation_cm",
                 "focal_pct", "principal_px", "principal_angle_rad"});
  cue::CameraError e;
  e.rotation_axis = ReadVec3(j["rotation_axis"]);
  e.rotation_deg = j["rotation_deg"].Number();
  e.translation_direction = ReadVec3(j["translation_direction"]);
  e.translation_cm = j["translation_cm"].Number();
  e.focal_pct = j["focal_pct"].Number();
  e.principal_px = j["principal_px"].Number();
  e.principal_angle_rad = j["principal_angle_rad"].Number();
  return e;
}

Json PlacementsToJson(const std::vector<task::Placement>& placements,
                      const std::vector<std::string>& names) {
  Json a = Json::array();
  for (size_t i = 0; i < placements.size(); ++i) {
    a.push_back({{"name", names[i]}, {"xy", Vec(placements[i].xy)}, {"yaw", placements[i].yaw},
                 {"region", placements[i].region}});
  }
  return a;
}

std::vector<task::Placement> ReadPlacements(const JsonPath& j,
                                            const std::vector<std::string>& names) {
  if (j.size() != names.size()) {
    j.Fail("expected " + std::to_string(names.size()) + " entries (the task's), got " +
           std::to_string(j.size()));
  }
  std::vector<task::Placement> out;
  for (size_t i = 0; i < names.size(); ++i) {
    const JsonPath e = j[i];
    e.RequireKeys({"name", "xy", "yaw", "region"});
    if (e["name"].String() != names[i]) e["name"].Fail("expected \"" + names[i] + "\"");
    task::Placement p;
    p.xy = ReadVec2(e["xy"]);
    p.yaw = e["yaw"].Number();
    p.region = e["region"].Int();
    out.push_back(p);
  }
  return out;
}

std::vector<std::string> ObjectNames(const task::TaskSpec& t) {
  std::vector<std::string> n;
  for (const auto& o : t.objects) n.push_back(o.spec.name);
  return n;
}

std::vector<std::string> ArticulatedNames(const task::TaskSpec& t) {
  std::vector<std::string> n;
  for (const auto& a : t.articulated) n.push_back(a.spec.name);
  return n;
}

// ---- the suite file ----

SuiteProtocol ReadProtocol(const JsonPath& j) {
  j.RequireKeys({"control_hz", "image_size", "views", "cues", "cameras", "replan_steps",
                 "max_steps"});
  SuiteProtocol p;
  p.control_hz = j["control_hz"].Number(1e-3, 1e4);
  const JsonPath size = j["image_size"];
  if (size.size() != 2) size.Fail("expected [width, height]");
  p.image_size = {size[0].Int(), size[1].Int()};
  p.front = p.wrist = false;
  const JsonPath views = j["views"];
  for (size_t i = 0; i < views.size(); ++i) {
    const std::string v = views[i].String();
    if (v == "front") {
      p.front = true;
    } else if (v == "wrist") {
      p.wrist = true;
    } else {
      views[i].Fail("unknown view \"" + v + "\" (front, wrist)");
    }
  }
  if (!p.front && !p.wrist) views.Fail("must name at least one view");
  for (size_t i = 0; i < j["cues"].size(); ++i) p.cues.push_back(j["cues"][i].String());
  p.cameras = j["cameras"].Bool();
  p.replan_steps = j["replan_steps"].Int();
  if (p.replan_steps < 0) j["replan_steps"].Fail("must be 0 (the whole chunk) or more");
  const JsonPath max = j["max_steps"];
  for (const auto& [task, v] : max.value().items()) {
    const int n = max[task].Int();
    if (n < 1) max[task].Fail("must be at least 1");
    p.max_steps[task] = n;
  }
  return p;
}

SuiteAxis ReadAxis(const JsonPath& j, const std::string& name) {
  SuiteAxis a;
  a.name = name;
  if (!kAxisNames.count(name)) {
    j.Fail("unknown axis \"" + name + "\" (nominal, position, viewpoint, calibration)");
  }
  if (name == "viewpoint") {
    j.RequireKeys({"tasks", "episodes", "azimuth_offsets_deg"});
  } else if (name == "calibration") {
    j.RequireKeys({"tasks", "episodes", "levels"});
  } else if (name == "position") {
    j.RequireKeys({"tasks", "episodes", "workspace_center", "workspace_extent", "region_margin"});
  } else {
    j.RequireKeys({"tasks", "episodes"});
  }
  const JsonPath tasks = j["tasks"];
  if (tasks.size() == 0) tasks.Fail("must list at least one task");
  for (size_t i = 0; i < tasks.size(); ++i) {
    const std::string t = tasks[i].String();
    if (!fs::exists(TaskFileOf(t)) && !fs::exists(core::ResourceRoot() / TaskFileOf(t))) {
      tasks[i].Fail("unknown task \"" + t + "\" (no " + TaskFileOf(t).string() + ")");
    }
    a.tasks.push_back(t);
  }
  a.episodes = j["episodes"].Int();
  if (a.episodes < 1) j["episodes"].Fail("must be at least 1");
  if (j.Has("azimuth_offsets_deg")) {
    for (size_t i = 0; i < j["azimuth_offsets_deg"].size(); ++i) {
      a.azimuth_offsets_deg.push_back(j["azimuth_offsets_deg"][i].Number(-180, 180));
    }
  }
  if (j.Has("levels")) {
    for (size_t i = 0; i < j["levels"].size(); ++i) a.levels.push_back(ReadPerturbation(j["levels"][i]));
  }
  if (j.Has("workspace_center")) a.workspace_center = ReadVec2(j["workspace_center"]);
  if (j.Has("workspace_extent")) a.workspace_extent = ReadVec2(j["workspace_extent"]);
  if (j.Has("region_margin")) a.region_margin = j["region_margin"].Number(0, 1);
  if (name == "viewpoint" && a.azimuth_offsets_deg.empty()) j.Fail("needs azimuth_offsets_deg");
  if (name == "calibration" && a.levels.empty()) j.Fail("needs levels");
  return a;
}

// ---- freezing ----

// Whether xy lies at least `margin` outside every spawn region of `spawn`.
bool OutsideRegions(const task::Spawn& spawn, const Eigen::Vector2d& xy, double margin) {
  for (const auto& r : spawn.regions) {
    const Eigen::Vector2d d = ((xy - r.center).cwiseAbs() - r.extent / 2).cwiseMax(0.0);
    if (d.norm() < margin) return false;
  }
  return true;
}

// Moves the task's first object (its first articulated object if it has none) to a point of
// the axis's workspace outside its training regions, clear of the other things.
task::InitialPlacement PlaceBeyond(const task::TaskSpec& t, const SuiteAxis& axis,
                                   task::InitialPlacement p, core::Rng& rng,
                                   const std::string& where) {
  const bool object = !t.objects.empty();
  const task::Spawn& spawn = object ? t.objects[0].spawn : t.articulated[0].spawn;
  const double radius = object ? task::FootprintRadius(t.objects[0].spec) : t.articulated[0].footprint_radius;
  task::Placement& moved = object ? p.objects[0] : p.articulated[0];
  constexpr int kTries = 10000;
  for (int k = 0; k < kTries; ++k) {
    const Eigen::Vector2d xy(
        rng.Uniform(axis.workspace_center.x() - axis.workspace_extent.x() / 2,
                    axis.workspace_center.x() + axis.workspace_extent.x() / 2),
        rng.Uniform(axis.workspace_center.y() - axis.workspace_extent.y() / 2,
                    axis.workspace_center.y() + axis.workspace_extent.y() / 2));
    if (!OutsideRegions(spawn, xy, axis.region_margin)) continue;
    bool clear = true;
    for (size_t i = 0; i < t.objects.size() && clear; ++i) {
      if (object && i == 0) continue;
      const double gap = (p.objects[i].xy - xy).norm() - radius - task::FootprintRadius(t.objects[i].spec);
      clear = gap >= t.spawn_clearance;
    }
    for (size_t i = 0; i < t.articulated.size() && clear; ++i) {
      if (!object && i == 0) continue;
      const double gap = (p.articulated[i].xy - xy).norm() - radius - t.articulated[i].footprint_radius;
      clear = gap >= t.spawn_clearance;
    }
    if (!clear) continue;
    moved.xy = xy;
    moved.region = -1;
    return p;
  }
  throw InputError(where + ": no point of the workspace lies outside " + t.name +
                   "'s spawn regions and clear of its other things");
}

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

ObservationConfig ProtocolObservation(const SuiteProtocol& p, const task::TaskSpec& t) {
  ObservationConfig c;
  c.front = p.front;
  c.wrist = p.wrist;
  c.cameras = p.cameras;
  c.cues = !p.cues.empty();
  c.cue_list = cue::SelectCues(p.cues, cue::MergeCueLists({}, t.cues));
  return c;
}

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

SuiteEpisode ParseEpisode(const JsonPath& j, int index,
                          std::map<std::string, task::TaskSpec>& tasks) {
  j.RequireKeys({"id", "axis", "task", "task_file", "task_sha256", "objects", "articulated",
                 "azimuth_offset_deg", "calibration_level", "calibration", "robot_start",
                 "max_steps", "replan_steps", "seed"});
  SuiteEpisode e;
  e.index = index;
  e.line = j.value();
  e.id = j["id"].String();
  e.axis = j["axis"].String();
  e.task = j["task"].String();
  e.task_file = j["task_file"].String();
  e.task_sha256 = j["task_sha256"].String();
  auto it = tasks.find(e.task);
  if (it == tasks.end()) {
    it = tasks.emplace(e.task, task::LoadTask(core::ResolveResource(e.task_file))).first;
  }
  const task::TaskSpec& t = it->second;
  e.setup.placement.objects = ReadPlacements(j["objects"], ObjectNames(t));
  e.setup.placement.articulated = ReadPlacements(j["articulated"], ArticulatedNames(t));
  e.setup.azimuth_offset_deg = j["azimuth_offset_deg"].Number();
  e.level = ReadPerturbation(j["calibration_level"]);
  if (!j["calibration"].value().is_null()) {
    j["calibration"].RequireKeys({"front", "wrist"});
    e.setup.camera_errors.front = ReadCameraError(j["calibration"]["front"]);
    e.setup.camera_errors.wrist = ReadCameraError(j["calibration"]["wrist"]);
  }
  for (size_t i = 0; i < j["robot_start"].size(); ++i) e.robot_start.push_back(j["robot_start"][i].Number());
  e.max_steps = j["max_steps"].Int();
  e.replan_steps = j["replan_steps"].Int();
  e.seed = j["seed"].String();
  e.setup.seed = std::stoull(e.seed, nullptr, 16);
  return e;
}

// The line's seed: FNV-1a 64 of its canonical JSON without the seed.
std::string LineSeed(Json line) {
  line.erase("seed");
  return HashHex(Fnv1a(line.dump()));
}

Json FrozenFingerprint(const SuiteSpec& spec, const std::vector<SuiteEpisode>& episodes,
                       std::map<std::string, task::TaskSpec>& tasks) {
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

std::string Sha256Hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &n, EVP_sha256(), nullptr) != 1) {
    throw InternalError("sha256 failed");
  }
  std::string hex;
  char byte[3];
  for (unsigned int i = 0; i < n; ++i) {
    std::snprintf(byte, sizeof byte, "%02x", digest[i]);
    hex += byte;
  }
  return hex;
}

std::string FileSha256(const fs::path& path) { return Sha256Hex(ReadBytes(path)); }

fs::path SuiteSpec::ManifestPath() const {
  return file.parent_path() / (file.stem().string() + ".episodes.jsonl");
}
fs::path SuiteSpec::FrozenPath() const {
  return file.parent_path() / (file.stem().string() + ".frozen.json");
}
fs::path SuiteSpec::FingerprintDir() const {
  return file.parent_path() / (file.stem().string() + ".fingerprint");
}

SuiteSpec LoadSuiteSpec(const fs::path& path) {
  if (!fs::exists(path)) throw InputError(path.string() + ": no such suite file");
  const std::string bytes = ReadBytes(path);
  Json json;
  try {
    json = Json::parse(bytes);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path.string() + ": not JSON: " + e.what());
  }
  const JsonPath j(json, path.string());
  j.RequireKeys({"name", "description", "seed", "protocol", "axes", "aggregation"});
  SuiteSpec s;
  s.file = path;
  s.file_sha256 = Sha256Hex(bytes);
  s.name = j["name"].String();
  s.seed = static_cast<uint64_t>(j["seed"].Int());
  s.protocol = ReadProtocol(j["protocol"]);
  const JsonPath axes = j["axes"];
  for (const auto& [name, _] : axes.value().items()) {
    if (!kAxisNames.count(name)) {
      axes[name].Fail("unknown axis (nominal, position, viewpoint, calibration)");
    }
  }
  for (const char* name : kAxisOrder) {  // the manifest's order, whatever the file's
    if (axes.Has(name)) s.axes.push_back(ReadAxis(axes[name], name));
  }
  if (s.axes.empty()) axes.Fail("must hold at least one axis");
  s.aggregation = j["aggregation"].value();
  return s;
}

FrozenSuite FreezeSuite(const SuiteSpec& spec) {
  if (fs::exists(spec.ManifestPath()) || fs::exists(spec.FrozenPath())) {
    throw InputError(spec.ManifestPath().string() +
                     " exists: a frozen suite is never rewritten (a changed suite is a new "
                     "suite file, e.g. " + spec.name + "_v2)");
  }
  std::map<std::string, task::TaskSpec> tasks;
  std::map<std::string, std::string> task_sha;
  for (const auto& axis : spec.axes) {
    for (const auto& name : axis.tasks) {
      if (tasks.count(name)) continue;
      const fs::path file = core::ResolveResource(TaskFileOf(name));
      task::TaskSpec t = task::LoadTask(file);
      const auto& cams = t.cameras;
      for (const auto* k : {&cams.front.intrinsics, &cams.wrist.intrinsics}) {
        if (k->width != spec.protocol.image_size[0] || k->height != spec.protocol.image_size[1]) {
          throw InputError(spec.file.string() + ": protocol.image_size is " +
                           std::to_string(spec.protocol.image_size[0]) + "x" +
                           std::to_string(spec.protocol.image_size[1]) + " but " + name +
                           "'s cameras render " + std::to_string(k->width) + "x" +
                           std::to_string(k->height));
        }
      }
      if (t.physics.control_hz != spec.protocol.control_hz) {
        throw InputError(spec.file.string() + ": protocol.control_hz differs from " + name + "'s");
      }
      task_sha[name] = FileSha256(file);
      tasks.emplace(name, std::move(t));
    }
  }

  std::vector<SuiteEpisode> episodes;
  std::string manifest;
  for (const auto& axis : spec.axes) {
    for (const auto& name : axis.tasks) {
      const task::TaskSpec& t = tasks.at(name);
      const int groups = axis.name == "viewpoint"     ? static_cast<int>(axis.azimuth_offsets_deg.size())
                         : axis.name == "calibration" ? static_cast<int>(axis.levels.size())
                                                      : 1;
      int k = 0;
      for (int g = 0; g < groups; ++g) {
        for (int r = 0; r < axis.episodes; ++r, ++k) {
          char number[16];
          std::snprintf(number, sizeof number, "%04d", k);
          const std::string id = axis.name + "/" + name + "/" + number;
          core::Rng rng = core::Rng::ForEpisode(spec.seed, Fnv1a(id));
          EpisodeSetup setup;
          setup.placement = task::SampleInitialPlacement(t, rng);
          if (axis.name == "position") setup.placement = PlaceBeyond(t, axis, setup.placement, rng, id);
          cue::Perturbation level;
          if (axis.name == "viewpoint") setup.azimuth_offset_deg = axis.azimuth_offsets_deg[g];
          if (axis.name == "calibration") {
            level = axis.levels[g];
            setup.camera_errors = Observer::DrawCameraErrors(level, rng.NextU64());
          }
          const auto mit = spec.protocol.max_steps.find(name);
          Json line = {
              {"id", id},
              {"axis", axis.name},
              {"task", name},
              {"task_file", TaskFileOf(name).string()},
              {"task_sha256", task_sha.at(name)},
              {"objects", PlacementsToJson(setup.placement.objects, ObjectNames(t))},
              {"articulated", PlacementsToJson(setup.placement.articulated, ArticulatedNames(t))},
              {"azimuth_offset_deg", setup.azimuth_offset_deg},
              {"calibration_level", PerturbationToJson(level)},
              {"calibration", level.is_zero() ? Json(nullptr)
                                              : Json{{"front", CameraErrorToJson(setup.camera_errors.front)},
                                                     {"wrist", CameraErrorToJson(setup.camera_errors.wrist)}}},
              {"robot_start", task::MakeWorldSpec(t).control.home_q},
              {"max_steps", mit != spec.protocol.max_steps.end() ? mit->second : t.max_steps},
              {"replan_steps", spec.protocol.replan_steps}};
          line["seed"] = LineSeed(line);
          manifest += line.dump() + "\n";
          // Parsed back, so that what runs is what the file says, to the bit.
          const Json reread = Json::parse(line.dump());
          episodes.push_back(ParseEpisode(JsonPath(reread, spec.ManifestPath().string()),
                                          static_cast<int>(episodes.size()), tasks));
        }
      }
    }
  }
  WriteBytes(spec.ManifestPath(), manifest);
  FrozenSuite out;
  out.spec = spec;
  out.episodes = std::move(episodes);
  out.sha256 = Sha256Hex(spec.file_sha256 + Sha256Hex(manifest));
  out.frozen = {{"suite", spec.name},
                {"sha256", out.sha256},
                {"suite_file_sha256", spec.file_sha256},
                {"manifest_sha256", Sha256Hex(manifest)},
                {"episodes", out.episodes.size()},
                {"frozen_with", {{"harness", core::Version()}, {"physics", sim::PhysicsEngine()}}},
                {"fingerprint", FrozenFingerprint(spec, out.episodes, tasks)}};
  core::WriteJsonFile(spec.FrozenPath(), out.frozen);
  return out;
}

FrozenSuite LoadFrozenSuite(const fs::path& suite_file) {
  FrozenSuite out;
  out.spec = LoadSuiteSpec(suite_file);
  const SuiteSpec& spec = out.spec;
  if (!fs::exists(spec.ManifestPath()) || !fs::exists(spec.FrozenPath())) {
    throw InputError(suite_file.string() + ": not frozen (no " + spec.ManifestPath().string() +
                     "; run `axisbench suite freeze --suite " + suite_file.string() + "`)");
  }
  out.frozen = core::ReadJsonFile(spec.FrozenPath());
  const std::string manifest = ReadBytes(spec.ManifestPath());
  if (out.frozen.value("suite_file_sha256", "") != spec.file_sha256) {
    throw InputError(suite_file.string() + ": its sha256 is not the one it was frozen with (" +
                     spec.FrozenPath().string() + "): was the suite file edited? A changed suite "
                     "is a new suite file");
  }
  if (out.frozen.value("manifest_sha256", "") != Sha256Hex(manifest)) {
    throw InputError(spec.ManifestPath().string() + ": its sha256 is not the one frozen in " +
                     spec.FrozenPath().string() + ": was the manifest edited?");
  }
  out.sha256 = Sha256Hex(spec.file_sha256 + Sha256Hex(manifest));
  std::map<std::string, task::TaskSpec> tasks;
  std::istringstream lines(manifest);
  std::string text;
  for (int n = 0; std::getline(lines, text); ++n) {
    const std::string where = spec.ManifestPath().string() + " line " + std::to_string(n + 1);
    const Json line = Json::parse(text);
    SuiteEpisode e = ParseEpisode(JsonPath(line, where), n, tasks);
    if (LineSeed(line) != e.seed) throw InputError(where + ": its seed is not the hash of its content: edited?");
    out.episodes.push_back(std::move(e));
  }
  std::set<std::string> checked;
  for (const auto& e : out.episodes) {
    if (!checked.insert(e.task).second) continue;
    const fs::path file = core::ResolveResource(e.task_file);
    if (FileSha256(file) != e.task_sha256) {
      throw InputError(file.string() + ": not the task file " + spec.name +
                       " was frozen with (its sha256 differs): the suite's episodes would not "
                       "be the frozen ones");
    }
    if (task::MakeWorldSpec(tasks.at(e.task)).control.home_q != e.robot_start) {
      throw InputError(e.id + ": robot_start is not " + e.task + "'s home pose");
    }
  }
  return out;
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

SuiteRunSummary RunSuite(const fs::path& suite_file, const SuiteRunOptions& options) {
  const EvalOptions& o = options.eval;
  ValidateOptions(o);
  const FrozenSuite suite = LoadFrozenSuite(suite_file);
  std::set<std::string> axes(options.axes.begin(), options.axes.end());
  for (const auto& a : axes) {
    bool known = false;
    for (const auto& s : suite.spec.axes) known = known || s.name == a;
    if (!known) throw InputError("--axes: " + suite.spec.name + " has no axis \"" + a + "\"");
  }

  SuiteRunSummary summary;
  const std::set<int> finished = FinishedEpisodes(o.out);
  std::vector<std::string> task_order;
  std::map<std::string, std::vector<int>> todo;
  Json counts = Json::object();
  for (const auto& e : suite.episodes) {
    Json& n = counts[e.axis][e.task];
    n = n.is_null() ? 1 : n.get<int>() + 1;
    if ((!axes.empty() && !axes.count(e.axis)) || !o.shard.Contains(e.index)) continue;
    ++summary.total;
    if (finished.count(e.index)) {
      ++summary.already_done;
      continue;
    }
    if (!todo.count(e.task)) task_order.push_back(e.task);
    todo[e.task].push_back(e.index);
  }

  if (!todo.empty()) ProbePolicyServer(o);
  // Before the first episode: does this machine render and simulate as the suite's did? (In a
  // child process, as is the renderer's description.)
  const Json checked = InChildProcess("fingerprint check", [&] {
    const FingerprintCheck c = CheckFingerprints(suite, options.renderer);
    const task::TaskSpec first = task::LoadTask(core::ResolveResource(suite.episodes.front().task_file));
    const sim::WorldModel model(task::MakeWorldSpec(first));
    const Observer probe(first, model.VisualModel(), {});
    return Json{{"mismatches", c.mismatches}, {"details", c.details},
                {"renderer", probe.renderer().context().description()}};
  });
  FingerprintCheck fp;
  fp.mismatches = checked.at("mismatches").get<std::vector<std::string>>();
  fp.details = checked.at("details");
  if (!fp.mismatches.empty()) {
    if (options.strict_fingerprints) {
      throw InputError(fp.mismatches.front() + (fp.mismatches.size() > 1
                                                     ? " (and " + std::to_string(fp.mismatches.size() - 1) + " more)"
                                                     : "") +
                       "; --strict-fingerprints: not run");
    }
    summary.official = false;
    summary.unofficial_reasons = fp.mismatches;
  }
  const RunLock lock(o.out);
  const std::set<int> done = PrepareResume(o.out);

  // The policy's metadata (the first worker records it) and the renderer's description.
  std::map<std::string, task::TaskSpec> tasks;
  for (const auto& e : suite.episodes) {
    if (!tasks.count(e.task)) tasks.emplace(e.task, task::LoadTask(core::ResolveResource(e.task_file)));
  }
  Json provenance = DescribeRunHost();
  provenance["renderer"] = checked.at("renderer");
  provenance["commit"] = core::SourceCommit();
  const Json spec_json = core::ReadJsonFile(suite_file);
  Json run = {{"suite", {{"name", suite.spec.name}, {"sha256", suite.sha256}, {"file", suite_file.string()}}},
              {"counts", counts},
              {"axes_run", axes.empty() ? Json(nullptr) : Json(options.axes)},
              {"shard", std::to_string(o.shard.index) + "/" + std::to_string(o.shard.count)},
              {"official", summary.official},
              {"unofficial_reasons", summary.unofficial_reasons},
              {"fingerprints", fp.details},
              {"policy", {{"url", o.in_process_policy || o.episode_policy ? "in-process" : o.policy_url}}},
              {"provenance", provenance},
              {"constants", spec_json.at("protocol")},
              {"aggregation", suite.spec.aggregation},
              {"workers", o.workers},
              {"batch", o.batch}};
  core::WriteJsonFile(o.out / "suite_run.json", run);

  PlanOutcome outcome;
  for (const auto& name : task_order) {
    const task::TaskSpec& t = tasks.at(name);
    std::map<int, const SuiteEpisode*> by_index;
    for (int i : todo.at(name)) by_index[i] = &suite.episodes[i];
    EpisodePlan plan;
    plan.task = &t;
    plan.label = "suite " + name;
    plan.observation = ProtocolObservation(suite.spec.protocol, t);
    const SuiteEpisode& first = *by_index.begin()->second;
    plan.max_steps = first.max_steps;
    plan.replan_steps = first.replan_steps;
    plan.setup = [&suite](int index) { return suite.episodes[index].setup; };
    plan.describe = [&suite](int index) {
      const SuiteEpisode& e = suite.episodes[index];
      return Json{{"index", e.index}, {"id", e.id}, {"axis", e.axis}, {"task", e.task},
                  {"seed", e.seed}};
    };
    for (const auto& [i, e] : by_index) {
      if (e->max_steps != plan.max_steps || e->replan_steps != plan.replan_steps) {
        throw InputError(e->id + ": max_steps and replan_steps must be the same for every "
                         "episode of a task");
      }
    }
    outcome = RunPlan(o, plan, todo.at(name), 0, static_cast<int>(todo.at(name).size()));
    if (outcome.stopped) break;
  }
  if (fs::exists(o.out / "policy_metadata.json")) {  // what the first worker to connect saw
    run["policy"]["metadata"] = core::ReadJsonFile(o.out / "policy_metadata.json");
    core::WriteJsonFile(o.out / "suite_run.json", run);
  }
  for (const auto& rec : ReadEpisodes(o.out)) {
    summary.successes += rec["success"].get<bool>();
    if (!done.count(rec["index"].get<int>())) {
      ++summary.ran;
      summary.errors += !rec["error"].is_null();
    }
  }
  if (fs::exists(o.out / "episodes.jsonl")) score::WriteScorecard({o.out}, std::nullopt);
  if (outcome.stopped) {
    throw Error("suite run stopped early: " + outcome.reason + "; " +
                std::to_string(summary.ran) + " episodes recorded; rerun with the same --out to finish");
  }
  return summary;
}

}  // namespace axisbench::suite
