#include "axisbench/suite/manifest.hpp"

#include <Eigen/Geometry>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/core/rng.hpp"
#include "axisbench/rollout/episode.hpp"
#include "axisbench/rollout/observer.hpp"
#include "axisbench/sim/engine.hpp"
#include "axisbench/suite/fingerprint.hpp"
#include "axisbench/suite/hash.hpp"
#include "axisbench/task/placement.hpp"

namespace axisbench::suite {

using rollout::EpisodeSetup;
using rollout::Fnv1a;
using rollout::HashHex;
using rollout::Observer;

namespace {

namespace fs = std::filesystem;
using core::Json;
using core::JsonPath;

void WriteBytes(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << bytes;
    if (!out) throw Error(tmp.string() + ": write failed");
  }
  fs::rename(tmp, path);
}

Json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Json Vec(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }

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

}  // namespace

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
      const fs::path file = core::ResolveResource(SuiteTaskFile(name));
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
              {"task_file", SuiteTaskFile(name).string()},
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
                {"fingerprint", FreezeFingerprints(spec, out.episodes, tasks)}};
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
  const std::string manifest = ReadFileBytes(spec.ManifestPath());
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

SuiteEpisode ParseManifestLine(const Json& line, const std::string& where) {
  std::map<std::string, task::TaskSpec> tasks;
  return ParseEpisode(JsonPath(line, where), 0, tasks);
}

}  // namespace axisbench::suite
