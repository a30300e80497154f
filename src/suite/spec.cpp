#include "axisbench/suite/spec.hpp"

#include <nlohmann/json.hpp>
#include <set>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/cue/cue_spec.hpp"
#include "axisbench/suite/hash.hpp"

namespace axisbench::suite {
namespace {

namespace fs = std::filesystem;
using core::Json;
using core::JsonPath;

const std::set<std::string> kAxisNames = {"nominal", "position", "viewpoint", "calibration"};
constexpr const char* kAxisOrder[] = {"nominal", "position", "viewpoint", "calibration"};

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
    if (!fs::exists(SuiteTaskFile(t)) && !fs::exists(core::ResourceRoot() / SuiteTaskFile(t))) {
      tasks[i].Fail("unknown task \"" + t + "\" (no " + SuiteTaskFile(t).string() + ")");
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

}  // namespace

fs::path SuiteTaskFile(const std::string& task) { return fs::path("tasks") / (task + ".json"); }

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

Eigen::Vector2d ReadVec2(const JsonPath& j) {
  if (j.size() != 2) j.Fail("expected an array of 2 numbers");
  return {j[0].Number(), j[1].Number()};
}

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
  const std::string bytes = ReadFileBytes(path);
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

rollout::ObservationConfig ProtocolObservation(const SuiteProtocol& p, const task::TaskSpec& t) {
  rollout::ObservationConfig c;
  c.front = p.front;
  c.wrist = p.wrist;
  c.cameras = p.cameras;
  c.cues = !p.cues.empty();
  c.cue_list = cue::SelectCues(p.cues, cue::MergeCueLists({}, t.cues));
  return c;
}

}  // namespace axisbench::suite
