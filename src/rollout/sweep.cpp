#include "axisbench/rollout/sweep.hpp"

#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/core/rng.hpp"
#include "axisbench/task/placement.hpp"

namespace axisbench::rollout {
namespace {

Eigen::Vector2d Vec2(const core::JsonPath& p) {
  if (p.size() != 2) p.Fail("expected [x, y]");
  return {p[0].Number(), p[1].Number()};
}

}  // namespace

SweepSpec ParseSweep(const core::Json& json, const std::string& source) {
  const core::JsonPath root(json, source);
  root.RequireKeys({"name", "grid", "azimuth_offsets_deg", "perturbations", "repeats", "seed",
                    "max_steps", "replan_steps", "observation", "cues"});
  SweepSpec s;
  s.source = source;
  s.name = root.StringOr("name", "sweep");
  if (root.Has("grid")) {
    const auto g = root["grid"];
    g.RequireKeys({"object", "center", "extent", "nx", "ny", "jitter"});
    GridSpec grid;
    grid.object = g["object"].String();
    if (g.Has("center")) grid.center = Vec2(g["center"]);
    if (g.Has("extent")) grid.extent = Vec2(g["extent"]);
    if (!(grid.extent.minCoeff() >= 0)) g["extent"].Fail("extents must be non-negative");
    grid.nx = g.Has("nx") ? static_cast<int>(g["nx"].Number(1, 1000)) : grid.nx;
    grid.ny = g.Has("ny") ? static_cast<int>(g["ny"].Number(1, 1000)) : grid.ny;
    if (g.Has("nx") && g["nx"].Int() != grid.nx) g["nx"].Fail("expected an integer");
    if (g.Has("ny") && g["ny"].Int() != grid.ny) g["ny"].Fail("expected an integer");
    grid.jitter = g.Has("jitter") ? g["jitter"].Number(0, 1) : 0.0;
    s.grid = grid;
  }
  if (root.Has("azimuth_offsets_deg")) {
    const auto a = root["azimuth_offsets_deg"];
    s.azimuth_offsets_deg.clear();
    for (size_t i = 0; i < a.size(); ++i) s.azimuth_offsets_deg.push_back(a[i].Number(-180, 180));
    if (s.azimuth_offsets_deg.empty()) a.Fail("needs at least one offset");
  }
  if (root.Has("perturbations")) {
    const auto ps = root["perturbations"];
    s.perturbations.clear();
    for (size_t i = 0; i < ps.size(); ++i) {
      const auto p = ps[i];
      p.RequireKeys({"rotation_deg", "translation_cm", "focal_pct", "principal_px"});
      cue::Perturbation c;
      c.rotation_deg = p.Has("rotation_deg") ? p["rotation_deg"].Number(0, 180) : 0.0;
      c.translation_cm = p.Has("translation_cm") ? p["translation_cm"].Number(0, 100) : 0.0;
      c.focal_pct = p.Has("focal_pct") ? p["focal_pct"].Number(0, 99) : 0.0;
      c.principal_px = p.Has("principal_px") ? p["principal_px"].Number(0, 1000) : 0.0;
      s.perturbations.push_back(c);
    }
    if (s.perturbations.empty()) ps.Fail("needs at least one entry ({} for none)");
  }
  s.repeats = root.Has("repeats") ? root["repeats"].Int() : 1;
  if (s.repeats < 1) root["repeats"].Fail("must be at least 1");
  if (root.Has("seed")) s.seed = static_cast<uint64_t>(root["seed"].Number(0, 9.007e15));
  s.max_steps = root.IntOr("max_steps", -1);
  s.replan_steps = root.IntOr("replan_steps", 5);
  if (s.replan_steps < 0) root["replan_steps"].Fail("must be >= 0 (0: the whole chunk)");
  if (root.Has("observation")) {
    const auto o = root["observation"];
    o.RequireKeys({"front", "wrist", "cues", "cameras", "privileged"});
    s.observation.front = o.BoolOr("front", true);
    s.observation.wrist = o.BoolOr("wrist", true);
    s.observation.cues = o.BoolOr("cues", true);
    s.observation.cameras = o.BoolOr("cameras", true);
    s.observation.privileged = o.BoolOr("privileged", false);
  }
  if (root.Has("cues")) s.observation.cue_list = cue::ParseCueList(root["cues"]);
  return s;
}

SweepSpec LoadSweep(const std::filesystem::path& path) {
  const auto resolved = core::ResolveResource(path);
  return ParseSweep(core::ReadJsonFile(resolved), resolved.string());
}

core::Json SweepToJson(const SweepSpec& s) {
  core::Json perts = core::Json::array();
  for (const auto& p : s.perturbations) {
    perts.push_back({{"rotation_deg", p.rotation_deg}, {"translation_cm", p.translation_cm},
                     {"focal_pct", p.focal_pct}, {"principal_px", p.principal_px}});
  }
  core::Json j = {{"name", s.name},
                  {"azimuth_offsets_deg", s.azimuth_offsets_deg},
                  {"perturbations", perts},
                  {"repeats", s.repeats},
                  {"seed", s.seed},
                  {"max_steps", s.max_steps},
                  {"replan_steps", s.replan_steps},
                  {"observation",
                   {{"front", s.observation.front},
                    {"wrist", s.observation.wrist},
                    {"cues", s.observation.cues},
                    {"cameras", s.observation.cameras},
                    {"privileged", s.observation.privileged}}}};
  if (s.grid) {
    j["grid"] = {{"object", s.grid->object},
                 {"center", {s.grid->center.x(), s.grid->center.y()}},
                 {"extent", {s.grid->extent.x(), s.grid->extent.y()}},
                 {"nx", s.grid->nx},
                 {"ny", s.grid->ny},
                 {"jitter", s.grid->jitter}};
  }
  if (s.observation.cue_list) j["cues"] = cue::CueListToJson(*s.observation.cue_list);
  return j;
}

int EpisodeCount(const SweepSpec& s) {
  const int cells = s.grid ? s.grid->nx * s.grid->ny : 1;
  return static_cast<int>(s.azimuth_offsets_deg.size() * s.perturbations.size()) * cells *
         s.repeats;
}

namespace {
// The spawn of the thing grid.object names: an object, or else an articulated object.
const task::Spawn& MovedSpawn(const task::TaskSpec& task, const SweepSpec& s) {
  const int object = task.ObjectIndex(s.grid->object);
  if (object >= 0) return task.objects[object].spawn;
  const int articulated = task.ArticulatedIndex(s.grid->object);
  if (articulated >= 0) return task.articulated[articulated].spawn;
  throw InputError(s.source.string() + ": grid.object: the task has no object or articulated " +
                   "object '" + s.grid->object + "'");
}

// A whole placement drawn from the training distribution. The generator is seeded with the
// episode seed (the first number of the episode's ForEpisode stream), not with the stream
// itself, which is what `demo` draws its placements from: eval episode i with sweep seed S is
// not demo episode i of `demo --seed S`.
task::InitialPlacement TrainingPlacement(const task::TaskSpec& task, uint64_t episode_seed) {
  core::Rng rng(episode_seed);
  return task::SampleInitialPlacement(task, rng);
}
}  // namespace

EpisodeSpec EnumerateEpisode(const task::TaskSpec& task, const SweepSpec& s, int index) {
  if (index < 0 || index >= EpisodeCount(s)) {
    throw InternalError("episode index out of range: " + std::to_string(index));
  }
  const int nx = s.grid ? s.grid->nx : 1, ny = s.grid ? s.grid->ny : 1;
  EpisodeSpec e;
  e.index = index;
  int rest = index;
  e.repeat = rest % s.repeats;
  rest /= s.repeats;
  e.ix = rest % nx;
  rest /= nx;
  e.iy = rest % ny;
  rest /= ny;
  e.perturbation = rest % static_cast<int>(s.perturbations.size());
  e.azimuth = rest / static_cast<int>(s.perturbations.size());
  e.seed = core::Rng::ForEpisode(s.seed, static_cast<uint64_t>(index)).NextU64();
  if (!s.grid) {
    const task::InitialPlacement p = TrainingPlacement(task, e.seed);
    if (p.objects.empty() && p.articulated.empty()) {
      throw InputError(s.source.string() + ": the task has nothing to place (no grid, no objects)");
    }
    e.xy = (p.objects.empty() ? p.articulated : p.objects).front().xy;
    e.in_distribution = true;  // every thing drawn from its regions (or at its default)
    return e;
  }
  const GridSpec& g = *s.grid;
  const Eigen::Vector2d cell(g.extent.x() / g.nx, g.extent.y() / g.ny);
  const Eigen::Vector2d origin = g.center - g.extent / 2;
  e.xy = origin + Eigen::Vector2d((e.ix + 0.5) * cell.x(), (e.iy + 0.5) * cell.y());
  if (g.jitter > 0) {
    core::Rng rng(e.seed);
    e.xy += Eigen::Vector2d(rng.Uniform(-0.5, 0.5) * cell.x(), rng.Uniform(-0.5, 0.5) * cell.y()) *
            g.jitter;
  }
  for (const auto& r : MovedSpawn(task, s).regions) {
    const Eigen::Vector2d d = (e.xy - r.center).cwiseAbs();
    e.in_distribution = e.in_distribution || (d.array() <= r.extent.array() / 2 + 1e-9).all();
  }
  return e;
}

task::InitialPlacement EpisodePlacement(const task::TaskSpec& task, const SweepSpec& s,
                                        const EpisodeSpec& e) {
  if (!s.grid) return TrainingPlacement(task, e.seed);
  task::InitialPlacement p = task::DefaultPlacement(task);
  MovedSpawn(task, s);  // checks the name
  const int object = task.ObjectIndex(s.grid->object);
  auto& moved = object >= 0 ? p.objects.at(object)
                            : p.articulated.at(task.ArticulatedIndex(s.grid->object));
  moved.xy = e.xy;
  moved.region = -1;
  return p;
}

Shard ParseShard(const std::string& text) {
  Shard s;
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    s.index = std::stoi(text.substr(0, slash));
    s.count = std::stoi(text.substr(slash + 1));
  } catch (const std::exception&) {
    throw InputError("--shard: expected i/N, got \"" + text + "\"");
  }
  if (s.count < 1 || s.index < 0 || s.index >= s.count) {
    throw InputError("--shard: need 0 <= i < N, got \"" + text + "\"");
  }
  return s;
}

}  // namespace axisbench::rollout
