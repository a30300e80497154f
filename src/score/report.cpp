#include "axisbench/score/report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numeric>
#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/io/heatmap.hpp"
#include "axisbench/rollout/records.hpp"
#include "axisbench/rollout/sweep.hpp"
#include "axisbench/score/funnel.hpp"
#include "axisbench/score/report_page.hpp"

namespace axisbench::score {

using rollout::EpisodeCount;
using rollout::GridSpec;
using rollout::ParseSweep;
using rollout::Quantile;
using rollout::ReadEpisodes;
using rollout::SweepSpec;

namespace {

namespace fs = std::filesystem;
using core::Json;

// Successes of the error-free episodes, the errors apart, and the stage funnel.
struct Tally {
  int n = 0, k = 0, errors = 0;
  Funnel funnel;
  void Add(const Json& episode) {
    if (!episode["error"].is_null()) {
      ++errors;
      return;
    }
    ++n;
    k += episode["success"].get<bool>();
    funnel.Add(episode);
  }
  // The rate the heatmap of `stage` shows: success for -1, else the stage's unconditional rate.
  double Rate(int stage) const {
    if (n == 0) return 0.0;
    return stage < 0 || funnel.empty() ? double(k) / n : double(funnel.reached(stage)) / n;
  }
  Json ToJson() const {
    Json j = RateJson(k, n);
    j["errors"] = errors;
    if (!funnel.empty()) j["funnel"] = funnel.ToJson();
    return j;
  }
};

// The report's splits by where the object stood, in the order report.json lists them.
enum Split { kInDistribution, kNovel, kNovelInterior, kNovelExterior, kOverall, kSplits };
constexpr const char* kSplitNames[kSplits] = {"in_distribution", "novel", "novel_interior",
                                              "novel_exterior", "overall"};

bool InBox(const RegionBox& box, const Json& xy) {
  for (int i = 0; i < 2; ++i) {
    const double v = xy[i].get<double>();
    if (v < box.min[i] || v > box.max[i]) return false;
  }
  return true;
}

std::string AzimuthName(double a) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.0f", a);
  return buf;
}

}  // namespace

std::pair<double, double> Wilson95(int k, int n) {
  if (n == 0) return {0.0, 1.0};
  constexpr double z = 1.959963984540054;
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / (1 + z2 / n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

Json RateJson(int k, int n) {
  const auto [lo, hi] = Wilson95(k, n);
  return {{"episodes", n}, {"successes", k}, {"success_rate", n ? double(k) / n : 0.0},
          {"wilson95", {lo, hi}}};
}

Json BuildReport(const std::vector<Json>& episodes, const Json& config,
                 const std::optional<RegionBox>& box) {
  Tally splits[kSplits];
  std::map<double, Tally> per_azimuth;
  std::map<int, Tally> per_level;
  std::map<int, Json> level_values;
  std::map<std::pair<int, int>, Tally> per_cell;
  std::map<std::pair<int, int>, Json> cell_xy;
  std::map<std::pair<int, int>, bool> cell_inside;
  std::vector<double> wall, latency, steps;
  Json error_examples = Json::array();
  for (const auto& e : episodes) {
    splits[kOverall].Add(e);
    if (e["in_distribution"].get<bool>()) {
      splits[kInDistribution].Add(e);
    } else {
      splits[kNovel].Add(e);
      if (box) splits[InBox(*box, e["xy"]) ? kNovelInterior : kNovelExterior].Add(e);
    }
    per_azimuth[e["azimuth_offset_deg"].get<double>()].Add(e);
    const int level = e["perturbation_level"].get<int>();
    per_level[level].Add(e);
    level_values[level] = e["perturbation"];
    const std::pair<int, int> cell{e["cell"][0].get<int>(), e["cell"][1].get<int>()};
    per_cell[cell].Add(e);
    cell_xy[cell] = e["xy"];
    cell_inside[cell] = e["in_distribution"].get<bool>();
    if (!e["error"].is_null()) {
      if (error_examples.size() < 5) error_examples.push_back({{"index", e["index"]}, {"error", e["error"]}});
      continue;
    }
    wall.push_back(e["wall_s"].get<double>());
    latency.push_back(e["latency_ms"]["p50"].get<double>());
    steps.push_back(e["steps"].get<double>());
  }
  Json az = Json::object();
  for (const auto& [a, t] : per_azimuth) az[AzimuthName(a)] = t.ToJson();
  Json levels = Json::array();
  for (const auto& [l, t] : per_level) {
    Json j = t.ToJson();
    j["level"] = l;
    j["perturbation"] = level_values[l];
    levels.push_back(j);
  }
  Json cells = Json::array();
  for (const auto& [c, t] : per_cell) {
    Json j = t.ToJson();
    j["cell"] = {c.first, c.second};
    j["xy"] = cell_xy[c];
    j["in_distribution"] = cell_inside[c];
    cells.push_back(j);
  }
  double wall_total = 0;
  for (double w : wall) wall_total += w;
  Json report = {
      {"config", config},
      {"errors", {{"count", splits[kOverall].errors}, {"examples", error_examples}}},
      {"per_azimuth", az},
      {"per_perturbation", levels},
      {"per_cell", cells},
      {"region_box", box ? Json{{"object", box->object},
                                {"min", {box->min.x(), box->min.y()}},
                                {"max", {box->max.x(), box->max.y()}}}
                         : Json(nullptr)},
      {"timings",
           {{"episode_wall_s_total", wall_total},
            {"episode_wall_s_mean", wall.empty() ? 0.0 : wall_total / wall.size()},
            {"steps_mean", steps.empty() ? 0.0 : std::accumulate(steps.begin(), steps.end(), 0.0) / steps.size()},
            {"policy_latency_ms_p50", Quantile(latency, 0.5)},
            {"policy_latency_ms_p95", Quantile(latency, 0.95)},
            {"policy_latency_ms_p99", Quantile(latency, 0.99)}}}};
  for (int s = 0; s < kSplits; ++s) report[kSplitNames[s]] = splits[s].ToJson();
  return report;
}

namespace {

// One record per episode index, an error-free one preferred, in index order, with the
// directory each came from.
struct Merged {
  std::vector<Json> episodes;
  std::vector<fs::path> dirs;
};

Merged MergeEpisodes(const std::vector<fs::path>& dirs) {
  std::map<int, std::pair<Json, fs::path>> by_index;
  for (const auto& d : dirs) {
    if (!fs::exists(d / "episodes.jsonl")) throw InputError(d.string() + ": no episodes.jsonl");
    for (auto& rec : ReadEpisodes(d)) {
      const int i = rec["index"].get<int>();
      auto it = by_index.find(i);
      if (it == by_index.end() || (!it->second.first["error"].is_null() && rec["error"].is_null())) {
        by_index[i] = {std::move(rec), d};
      }
    }
  }
  Merged out;
  for (auto& [i, rec] : by_index) {
    out.episodes.push_back(std::move(rec.first));
    out.dirs.push_back(std::move(rec.second));
  }
  return out;
}

// The recorded videos of failed episodes (errors included), as paths relative to `page_dir`.
std::vector<PageVideo> FailureVideos(const Merged& m, const fs::path& page_dir) {
  std::vector<PageVideo> out;
  for (size_t i = 0; i < m.episodes.size(); ++i) {
    const Json& e = m.episodes[i];
    if (e["error"].is_null() && e["success"].get<bool>()) continue;
    const fs::path file = m.dirs[i] / "videos" / ("episode_" + e["index"].dump() + ".mp4");
    if (!fs::exists(file)) continue;
    out.push_back({&e, fs::relative(file, page_dir).generic_string()});
  }
  return out;
}

// The heatmap cells of one azimuth: each cell's success rate, or with `stage` >= 0 the rate at
// which its episodes reached that stage.
std::vector<io::HeatmapCell> Cells(const SweepSpec& sweep, const std::vector<Json>& episodes,
                                   double azimuth, std::map<std::pair<int, int>, Tally>* tallies,
                                   int stage = -1) {
  std::map<std::pair<int, int>, Tally> t;
  for (const auto& e : episodes) {
    if (!e["error"].is_null() || e["azimuth_offset_deg"].get<double>() != azimuth) continue;
    t[{e["cell"][0].get<int>(), e["cell"][1].get<int>()}].Add(e);
  }
  std::vector<io::HeatmapCell> cells;
  if (tallies) *tallies = t;
  if (!sweep.grid) return cells;  // placements from the training distribution: no map
  const GridSpec& g = *sweep.grid;
  const Eigen::Vector2d size(g.extent.x() / g.nx, g.extent.y() / g.ny);
  const Eigen::Vector2d origin = g.center - g.extent / 2;
  for (int iy = 0; iy < g.ny; ++iy) {
    for (int ix = 0; ix < g.nx; ++ix) {
      io::HeatmapCell c;
      c.min = origin + Eigen::Vector2d(ix * size.x(), iy * size.y());
      c.max = c.min + size;
      const Tally& tally = t[{ix, iy}];
      c.n = tally.n;
      c.value = tally.Rate(stage);
      cells.push_back(c);
    }
  }
  return cells;
}

std::vector<io::HeatmapRegion> Regions(const task::TaskSpec& task, const std::string& object) {
  std::vector<io::HeatmapRegion> out;
  const int i = task.ObjectIndex(object), a = task.ArticulatedIndex(object);
  if (i < 0 && a < 0) return out;
  for (const auto& r : (i >= 0 ? task.objects[i].spawn : task.articulated[a].spawn).regions) {
    out.push_back({r.name, r.center - r.extent / 2, r.center + r.extent / 2});
  }
  return out;
}

Json ReadConfig(const fs::path& dir) { return core::ReadJsonFile(dir / "config.json"); }

void WriteEpisodes(const fs::path& file, const std::vector<Json>& episodes) {
  std::ofstream f(file, std::ios::trunc);
  for (const auto& e : episodes) f << e.dump() << "\n";
}

// The region box the sweep's novel positions are split by: its grid object's, if any.
std::optional<RegionBox> SweepRegionBox(const task::TaskSpec& task, const SweepSpec& sweep) {
  if (!sweep.grid) return std::nullopt;
  return TrainingRegionBox(task, sweep.grid->object);
}

}  // namespace

std::optional<RegionBox> TrainingRegionBox(const task::TaskSpec& task, const std::string& object) {
  const auto regions = Regions(task, object);
  if (regions.empty()) return std::nullopt;
  RegionBox box{object, regions.front().min, regions.front().max};
  for (const auto& r : regions) {
    box.min = box.min.cwiseMin(r.min);
    box.max = box.max.cwiseMax(r.max);
  }
  return box;
}

Json WriteReport(const std::vector<fs::path>& dirs, const fs::path& out,
                 const task::TaskSpec* task) {
  if (dirs.empty()) throw InputError("report: no run directories given");
  const Json config = ReadConfig(dirs.front());
  const SweepSpec sweep = ParseSweep(config["sweep"], (dirs.front() / "config.json").string());
  std::optional<task::TaskSpec> loaded;
  if (!task) {
    loaded = task::LoadTask(config["task_file"].get<std::string>());
    task = &*loaded;
  }
  const Merged merged = MergeEpisodes(dirs);
  const std::vector<Json>& episodes = merged.episodes;
  fs::create_directories(out);
  if (dirs.size() > 1 || dirs.front() != out) WriteEpisodes(out / "episodes.jsonl", episodes);
  Json report = BuildReport(episodes, config, SweepRegionBox(*task, sweep));
  report["expected_episodes"] = EpisodeCount(sweep);
  if (fs::exists(dirs.front() / "policy_metadata.json")) {
    report["policy_metadata"] = core::ReadJsonFile(dirs.front() / "policy_metadata.json");
  }
  core::WriteJsonFile(out / "report.json", report);
  const std::string policy = config.value("policy", std::string("?"));
  std::vector<PageImage> heatmaps, stage_heatmaps;
  for (double a : sweep.azimuth_offsets_deg) {
    if (!sweep.grid) break;  // a heatmap needs a grid
    io::HeatmapSpec h;
    h.cells = Cells(sweep, episodes, a, nullptr);
    h.regions = Regions(*task, sweep.grid->object);
    const Json& t = report["per_azimuth"].contains(AzimuthName(a)) ? report["per_azimuth"][AzimuthName(a)]
                                                                   : Json{{"success_rate", 0.0}};
    char title[256];
    std::snprintf(title, sizeof title, "%s | %s | azimuth %s deg | success %.0f%%",
                  task->name.c_str(), policy.c_str(), AzimuthName(a).c_str(),
                  100 * t["success_rate"].get<double>());
    h.title = title;
    heatmaps.push_back({"azimuth offset " + AzimuthName(a) + " deg",
                        out / ("heatmap_" + AzimuthName(a) + ".png")});
    io::WriteHeatmap(h, heatmaps.back().png);
    // One map per stage before the last (the last is the task's success, the map above): where
    // on the table the policy reached the bowl but did not grasp it, say.
    const Json& funnel = t.contains("funnel") ? t["funnel"] : Json();
    for (size_t k = 0; funnel.is_object() && k + 1 < funnel["stages"].size(); ++k) {
      const Json& st = funnel["stages"][k];
      const std::string name = st["name"].get<std::string>();
      io::HeatmapSpec hs = h;
      hs.cells = Cells(sweep, episodes, a, nullptr, static_cast<int>(k));
      std::snprintf(title, sizeof title, "%s | %s | azimuth %s deg | stage %zu %s %.0f%%",
                    task->name.c_str(), policy.c_str(), AzimuthName(a).c_str(), k + 1,
                    name.c_str(), 100 * st["reached"]["success_rate"].get<double>());
      hs.title = title;
      stage_heatmaps.push_back({"azimuth offset " + AzimuthName(a) + " deg, stage " + name,
                                out / ("heatmap_" + AzimuthName(a) + "_stage_" + name + ".png")});
      io::WriteHeatmap(hs, stage_heatmaps.back().png);
    }
  }
  WriteReportPage(report, heatmaps, stage_heatmaps, FailureVideos(merged, out),
                  out / "report.html");
  return report;
}

Json WritePooledReport(const std::vector<fs::path>& runs, const fs::path& out,
                       const std::string& policy_label) {
  if (runs.empty()) throw InputError("report --pool: no run directories given");
  Json config = ReadConfig(runs.front());
  const SweepSpec sweep = ParseSweep(config["sweep"], (runs.front() / "config.json").string());
  const int per_run = EpisodeCount(sweep);
  std::vector<Json> episodes;
  for (size_t r = 0; r < runs.size(); ++r) {
    std::error_code ec;  // `out` need not exist yet
    if (fs::equivalent(runs[r], out, ec)) {
      throw InputError(out.string() + ": the pooled report would overwrite run " + runs[r].string());
    }
    if (ReadConfig(runs[r])["sweep"] != config["sweep"]) {
      throw InputError((runs[r] / "config.json").string() + ": another sweep than " +
                       (runs.front() / "config.json").string() + "'s (only runs of one sweep pool)");
    }
    for (auto& e : MergeEpisodes({runs[r]}).episodes) {
      e["index"] = static_cast<int>(r) * per_run + e["index"].get<int>();
      episodes.push_back(std::move(e));
    }
  }
  if (!policy_label.empty()) config["policy"] = policy_label;
  config["sweep"]["repeats"] = sweep.repeats * static_cast<int>(runs.size());
  config["pooled_runs"] = runs.size();
  fs::create_directories(out);
  core::WriteJsonFile(out / "config.json", config);
  WriteEpisodes(out / "episodes.jsonl", episodes);
  return WriteReport({out}, out);
}

void WriteComparison(const fs::path& a, const fs::path& b, const fs::path& out) {
  const Json config = ReadConfig(a);
  const SweepSpec sweep = ParseSweep(config["sweep"], (a / "config.json").string());
  const task::TaskSpec task = task::LoadTask(config["task_file"].get<std::string>());
  const auto ea = MergeEpisodes({a}).episodes, eb = MergeEpisodes({b}).episodes;
  fs::create_directories(out);
  std::vector<PageImage> heatmaps;
  std::ofstream md(out / "compare.md");
  md << "| azimuth (deg) | A success | B success | B - A |\n| --- | --- | --- | --- |\n";
  for (double az : sweep.azimuth_offsets_deg) {
    std::map<std::pair<int, int>, Tally> ta, tb;
    auto ca = Cells(sweep, ea, az, &ta);
    const auto cb = Cells(sweep, eb, az, &tb);
    Tally sa, sb;
    for (const auto& [c, t] : ta) { sa.n += t.n; sa.k += t.k; }
    for (const auto& [c, t] : tb) { sb.n += t.n; sb.k += t.k; }
    const double ra = sa.n ? double(sa.k) / sa.n : 0, rb = sb.n ? double(sb.k) / sb.n : 0;
    if (sweep.grid) {
      for (size_t i = 0; i < ca.size(); ++i) {
        ca[i].value = cb[i].value - ca[i].value;
        ca[i].n = std::min(ca[i].n, cb[i].n);
      }
      io::HeatmapSpec h;
      h.cells = ca;
      h.difference = true;
      h.regions = Regions(task, sweep.grid->object);
      char title[256];
      std::snprintf(title, sizeof title, "%s | B - A | azimuth %s deg | %.0f%% -> %.0f%%",
                    task.name.c_str(), AzimuthName(az).c_str(), 100 * ra, 100 * rb);
      h.title = title;
      heatmaps.push_back({"B - A, azimuth offset " + AzimuthName(az) + " deg",
                          out / ("compare_" + AzimuthName(az) + ".png")});
      io::WriteHeatmap(h, heatmaps.back().png);
    }
    char row[160];
    std::snprintf(row, sizeof row, "| %s | %d/%d (%.0f%%) | %d/%d (%.0f%%) | %+.0f pp |\n",
                  AzimuthName(az).c_str(), sa.k, sa.n, 100 * ra, sb.k, sb.n, 100 * rb,
                  100 * (rb - ra));
    md << row;
  }
  // The funnels of both runs, stage by stage (when both carry the same stages).
  const Funnel fa = FunnelOf(ea), fb = FunnelOf(eb);
  if (!fa.empty() && fa.names() == fb.names()) {
    md << "\n| stage | A reached | B reached | B - A | A given the stage before | B given the stage "
          "before |\n| --- | --- | --- | --- | --- | --- |\n";
    const auto pct = [](int k, int n) { return n ? 100.0 * k / n : 0.0; };
    for (size_t k = 0; k < fa.names().size(); ++k) {
      char row[400];
      std::snprintf(row, sizeof row,
                    "| %s | %d/%d (%.0f%%) | %d/%d (%.0f%%) | %+.0f pp | %d/%d | %d/%d |\n",
                    fa.names()[k].c_str(), fa.reached(k), fa.episodes(),
                    pct(fa.reached(k), fa.episodes()), fb.reached(k), fb.episodes(),
                    pct(fb.reached(k), fb.episodes()),
                    pct(fb.reached(k), fb.episodes()) - pct(fa.reached(k), fa.episodes()),
                    fa.reached_after_previous(k), fa.previous(k), fb.reached_after_previous(k),
                    fb.previous(k));
      md << row;
    }
  }
  const auto box = SweepRegionBox(task, sweep);
  const Json ra = BuildReport(ea, config, box), rb = BuildReport(eb, ReadConfig(b), box);
  WriteComparisonPage({a.string(), &ra}, {b.string(), &rb}, heatmaps, out / "compare.html");
}

}  // namespace axisbench::score
