#include "axisbench/score/report_page.hpp"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "axisbench/io/html.hpp"

namespace axisbench::score {
namespace {

using core::Json;

constexpr const char* kColourA = "#5b7fb3";  // the comparison's run A
constexpr const char* kColourB = "#c0703a";  // and B

std::string Format(const char* fmt, double v) { return io::FormatNumber(fmt, v); }
std::string Pct(double v) { return io::Percent(v); }

// "12/16 = 75.0% [47.6, 92.7]" from a tally (episodes, successes, success_rate, wilson95).
std::string Rate(const Json& t) {
  if (!t.is_object() || t.value("episodes", 0) == 0) return "no episodes";
  return std::to_string(t["successes"].get<int>()) + "/" + std::to_string(t["episodes"].get<int>()) +
         " = " + Pct(t["success_rate"].get<double>()) + " [" +
         Format("%.1f", 100 * t["wilson95"][0].get<double>()) + ", " +
         Format("%.1f", 100 * t["wilson95"][1].get<double>()) + "]";
}

io::HtmlBar Bar(std::string label, const Json& t) {
  io::HtmlBar b;
  b.label = std::move(label);
  if (t.is_object() && t.value("episodes", 0) > 0) {
    b.value = t["success_rate"].get<double>();
    b.lo = t["wilson95"][0].get<double>();
    b.hi = t["wilson95"][1].get<double>();
    b.note = std::to_string(t["successes"].get<int>()) + "/" + std::to_string(t["episodes"].get<int>());
  } else {
    b.note = "no episodes";
    b.empty = true;
  }
  return b;
}

std::string Text(const Json& j) { return j.is_string() ? j.get<std::string>() : j.dump(); }

// Per-azimuth names ("+0", "-30") in angle order.
std::vector<std::string> Azimuths(const Json& report) {
  std::vector<std::pair<double, std::string>> a;
  for (const auto& [name, t] : report["per_azimuth"].items()) a.emplace_back(std::stod(name), name);
  std::sort(a.begin(), a.end());
  std::vector<std::string> out;
  for (auto& [_, name] : a) out.push_back(std::move(name));
  return out;
}

std::string PerturbationText(const Json& p) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "rotation %g deg, translation %g cm, focal %g%%, principal %g px",
                p.value("rotation_deg", 0.0), p.value("translation_cm", 0.0),
                p.value("focal_pct", 0.0), p.value("principal_px", 0.0));
  return buf;
}

// The level's tally in a report, or null.
Json Level(const Json& report, int level) {
  for (const auto& l : report["per_perturbation"]) {
    if (l["level"].get<int>() == level) return l;
  }
  return nullptr;
}

// Task, sweep and policy of a run's config.
std::vector<std::pair<std::string, std::string>> Metadata(const Json& report) {
  const Json& c = report["config"];
  const Json& s = c["sweep"];
  std::string azimuths;
  for (const auto& a : s["azimuth_offsets_deg"]) azimuths += (azimuths.empty() ? "" : ", ") + Format("%+g", a.get<double>());
  std::vector<std::pair<std::string, std::string>> kv = {
      {"task", Text(c.value("task", Json("?")))},
      {"task file", Text(c.value("task_file", Json("?")))},
      {"policy", Text(c.value("policy", Json("?")))},
      {"sweep", Text(s.value("name", Json("?")))},
      {"grid", s.contains("grid")
                   ? Text(s["grid"]["object"]) + ": " + std::to_string(s["grid"]["nx"].get<int>()) +
                         " x " + std::to_string(s["grid"]["ny"].get<int>()) + " cells, centre " +
                         s["grid"]["center"].dump() + " m, extent " + s["grid"]["extent"].dump() + " m"
                   : "none: each episode draws the placement from the task's training spawn regions"},
      {"azimuth offsets (deg)", azimuths},
      {"perturbation levels", std::to_string(s["perturbations"].size())},
      {"repeats per cell", std::to_string(s["repeats"].get<int>())},
      {"seed", s["seed"].dump()},
      {"max steps, replan steps", s["max_steps"].dump() + ", " + s["replan_steps"].dump()},
      {"observation", s.value("observation", Json::object()).dump()},
  };
  if (c.contains("shard")) kv.emplace_back("shard of the first run", Text(c["shard"]));
  if (c.contains("workers")) kv.emplace_back("workers", c["workers"].dump());
  return kv;
}

// A tally's funnel, or null.
const Json& FunnelOf(const Json& tally) {
  static const Json kNone;
  return tally.is_object() && tally.contains("funnel") ? tally["funnel"] : kNone;
}

// One tally's funnel: per stage, its rate and its rate given the stage before.
io::HtmlTable FunnelTable(const Json& funnel) {
  io::HtmlTable t{{"stage", "reached [95% Wilson, %]", "given the stage before [95% Wilson, %]"}, {}};
  for (size_t k = 0; k < funnel["stages"].size(); ++k) {
    const Json& st = funnel["stages"][k];
    t.rows.push_back({std::to_string(k + 1) + ". " + Text(st["name"]), Rate(st["reached"]),
                      k == 0 ? "(first stage)" : Rate(st["given_previous"])});
  }
  return t;
}

// "k/n (p%)" of one stage's unconditional rate.
std::string Short(const Json& rate) {
  if (rate.value("episodes", 0) == 0) return "n/a";
  return std::to_string(rate["successes"].get<int>()) + "/" +
         std::to_string(rate["episodes"].get<int>()) + " (" + Pct(rate["success_rate"].get<double>()) +
         ")";
}

// The stages section: the overall funnel (table and bars), then one row per split, azimuth and
// perturbation level with each stage's rate.
void FunnelSection(io::HtmlPage& page, const Json& report) {
  const Json& overall = FunnelOf(report["overall"]);
  if (overall.is_null()) return;
  page.Heading("Where episodes are lost: stages");
  page.Paragraph(
      "Each stage is a condition of the world state (tasks/stages/), the last one the task's "
      "success. An episode reaches a stage when its condition holds after the stage before it "
      "was reached; a condition that held at reset is not credited. \"Given the stage before\" "
      "is the rate among the episodes that reached the previous stage: where that rate drops, "
      "the policy loses its episodes. Mean progress (furthest stage / number of stages): " +
      Pct(overall["mean_progress"].get<double>()) + ".");
  page.Table(FunnelTable(overall));
  std::vector<io::HtmlBar> bars;
  for (const auto& st : overall["stages"]) bars.push_back(Bar(Text(st["name"]), st["reached"]));
  page.Bars("episodes reaching each stage (whiskers: 95% Wilson interval)", bars);
  std::vector<std::string> header = {"episodes"};
  for (const auto& st : overall["stages"]) header.push_back(Text(st["name"]));
  io::HtmlTable by{header, {}};
  const auto add = [&](const std::string& name, const Json& tally) {
    const Json& f = FunnelOf(tally);
    if (f.is_null()) return;
    std::vector<std::string> row = {name};
    for (const auto& st : f["stages"]) row.push_back(Short(st["reached"]));
    by.rows.push_back(std::move(row));
  };
  add("in the training regions", report["in_distribution"]);
  add("novel", report["novel"]);
  if (report.contains("region_box") && !report["region_box"].is_null()) {
    add("novel, between the regions", report["novel_interior"]);
    add("novel, beyond the regions", report["novel_exterior"]);
  }
  for (const auto& name : Azimuths(report)) add("azimuth " + name + " deg", report["per_azimuth"][name]);
  for (const auto& l : report["per_perturbation"]) add("level " + l["level"].dump(), l);
  page.Heading("Per split, azimuth and level", 3);
  page.Table(by);
}

}  // namespace

void WriteReportPage(const Json& report, const std::vector<PageImage>& heatmaps,
                     const std::vector<PageImage>& stage_heatmaps,
                     const std::vector<PageVideo>& videos, const std::filesystem::path& html) {
  const Json& c = report["config"];
  io::HtmlPage page("axisbench report: " + Text(c.value("task", Json("?"))) + " | " +
                    Text(c.value("policy", Json("?"))));
  const Json& all = report["overall"];
  const int expected = report.value("expected_episodes", 0);
  const int recorded = all["episodes"].get<int>() + all["errors"].get<int>();
  page.Headline(all["episodes"].get<int>() > 0 ? Pct(all["success_rate"].get<double>()) : "n/a",
                "success, " + std::to_string(all["successes"].get<int>()) + "/" +
                    std::to_string(all["episodes"].get<int>()) + " episodes; 95% Wilson interval [" +
                    Pct(all["wilson95"][0].get<double>()) + ", " + Pct(all["wilson95"][1].get<double>()) +
                    "]");
  page.Paragraph(std::to_string(recorded) + " of " + std::to_string(expected) +
                 " episodes of the sweep recorded" + (recorded < expected ? " (incomplete)" : "") +
                 "; " + std::to_string(all["errors"].get<int>()) +
                 " ended in an error and are left out of every rate.");

  page.Heading("Run");
  page.KeyValues(Metadata(report));
  if (report.contains("policy_metadata") && !report["policy_metadata"].empty()) {
    page.Heading("Policy server metadata", 3);
    std::vector<std::pair<std::string, std::string>> kv;
    for (const auto& [k, v] : report["policy_metadata"].items()) kv.emplace_back(k, Text(v));
    page.KeyValues(kv);
  }

  page.Heading("In the training regions vs novel positions");
  io::HtmlTable splits{{"positions", "success [95% Wilson, %]"},
                       {{"in the training spawn regions", Rate(report["in_distribution"])},
                        {"novel (outside every region)", Rate(report["novel"])}}};
  std::vector<io::HtmlBar> split_bars = {Bar("in distribution", report["in_distribution"]),
                                         Bar("novel", report["novel"])};
  if (report.contains("region_box") && !report["region_box"].is_null()) {
    const Json& box = report["region_box"];
    const std::string bounds = " the regions' box, x " + Format("%.3f", box["min"][0].get<double>()) +
                               " to " + Format("%.3f", box["max"][0].get<double>()) + " m, y " +
                               Format("%.3f", box["min"][1].get<double>()) + " to " +
                               Format("%.3f", box["max"][1].get<double>()) + " m";
    splits.rows.push_back({"novel, between the regions (inside" + bounds + ")",
                           Rate(report["novel_interior"])});
    splits.rows.push_back({"novel, beyond the regions (outside that box)", Rate(report["novel_exterior"])});
    split_bars.push_back(Bar("novel, between", report["novel_interior"]));
    split_bars.push_back(Bar("novel, beyond", report["novel_exterior"]));
  }
  page.Table(splits);
  page.Bars("success rate, in-distribution vs novel (whiskers: 95% Wilson interval)", split_bars);

  page.Heading("Per camera azimuth");
  io::HtmlTable az{{"azimuth offset (deg)", "success [95% Wilson, %]"}, {}};
  std::vector<io::HtmlBar> az_bars;
  for (const auto& name : Azimuths(report)) {
    az.rows.push_back({name, Rate(report["per_azimuth"][name])});
    az_bars.push_back(Bar(name + " deg", report["per_azimuth"][name]));
  }
  page.Table(az);
  page.Bars("success rate per azimuth offset", az_bars);

  page.Heading("Per calibration perturbation level");
  io::HtmlTable pt{{"level", "perturbation", "success [95% Wilson, %]"}, {}};
  std::vector<io::HtmlBar> pt_bars;
  for (const auto& l : report["per_perturbation"]) {
    const std::string level = std::to_string(l["level"].get<int>());
    pt.rows.push_back({level, PerturbationText(l["perturbation"]), Rate(l)});
    pt_bars.push_back(Bar("level " + level, l));
  }
  page.Table(pt);
  page.Bars("success rate per perturbation level", pt_bars);

  FunnelSection(page, report);

  page.Heading("Heatmaps");
  if (heatmaps.empty()) {
    page.Paragraph("None: the sweep has no position grid.");
  } else {
    page.Paragraph("Success per grid cell over the table seen from above (+x up, +y left), the "
                   "training spawn regions outlined, the robot base marked; grey: no episode.");
  }
  for (const auto& h : heatmaps) page.Image(h.png, h.caption);
  if (!stage_heatmaps.empty()) {
    page.Heading("Stage heatmaps", 3);
    page.Paragraph("The rate at which each cell's episodes reached each stage before the last: "
                   "beside the success map, where on the table the policy reaches but does not "
                   "grasp, or grasps but does not place.");
    for (const auto& h : stage_heatmaps) page.Image(h.png, h.caption);
  }

  page.Heading("Failure videos");
  if (videos.empty()) {
    page.Paragraph("None recorded (eval --video failures records them).");
  } else {
    page.Paragraph("Front | wrist | front cue | wrist cue, one frame per control step.");
    for (const auto& v : videos) {
      const Json& e = *v.episode;
      page.Video(v.src, "video/mp4",
                 "episode " + e["index"].dump() + ", cell " + e["cell"].dump() + ", azimuth " +
                     Format("%+g", e["azimuth_offset_deg"].get<double>()) + " deg, level " +
                     e["perturbation_level"].dump() + ", " + e["steps"].dump() + " steps" +
                     (e["error"].is_null() ? "" : ", error: " + Text(e["error"])));
    }
  }

  page.Heading("Timings and policy latency");
  const Json& t = report["timings"];
  page.Table({{"figure", "value"},
              {{"policy latency p50 (ms, over episode medians)", Format("%.2f", t["policy_latency_ms_p50"].get<double>())},
               {"policy latency p95 (ms)", Format("%.2f", t["policy_latency_ms_p95"].get<double>())},
               {"policy latency p99 (ms)", Format("%.2f", t["policy_latency_ms_p99"].get<double>())},
               {"episode wall time, mean (s)", Format("%.2f", t["episode_wall_s_mean"].get<double>())},
               {"episode wall time, total (s)", Format("%.1f", t["episode_wall_s_total"].get<double>())},
               {"control steps per episode, mean", Format("%.1f", t["steps_mean"].get<double>())}}});

  if (report["errors"]["count"].get<int>() > 0) {
    page.Heading("Errors");
    io::HtmlTable err{{"episode", "error"}, {}};
    for (const auto& e : report["errors"]["examples"]) err.rows.push_back({e["index"].dump(), Text(e["error"])});
    page.Table(err);
  }
  page.Paragraph("Written by axisbench from report.json and episodes.jsonl.");
  page.Write(html);
}

void WriteComparisonPage(const ComparedRun& a, const ComparedRun& b,
                         const std::vector<PageImage>& difference_heatmaps,
                         const std::filesystem::path& html) {
  const Json &ra = *a.report, &rb = *b.report;
  io::HtmlPage page("axisbench comparison: B - A");
  page.KeyValues(std::vector<std::pair<std::string, std::string>>{
      {"A", a.label + " (policy " + Text(ra["config"].value("policy", Json("?"))) + ")"},
      {"B", b.label + " (policy " + Text(rb["config"].value("policy", Json("?"))) + ")"},
      {"task", Text(ra["config"].value("task", Json("?")))},
      {"sweep", Text(ra["config"]["sweep"].value("name", Json("?")))}});
  io::HtmlTable table{{"split", "A [95% Wilson, %]", "B [95% Wilson, %]", "B - A"}, {}};
  std::vector<io::HtmlBar> bars;
  auto row = [&](const std::string& name, const Json& ta, const Json& tb) {
    const bool both = ta.is_object() && tb.is_object() && ta.value("episodes", 0) > 0 &&
                      tb.value("episodes", 0) > 0;
    table.rows.push_back({name, Rate(ta), Rate(tb),
                          both ? Format("%+.1f pp", 100 * (tb["success_rate"].get<double>() -
                                                           ta["success_rate"].get<double>()))
                               : "n/a"});
    bars.push_back(Bar("A " + name, ta));
    bars.back().colour = kColourA;
    bars.push_back(Bar("B " + name, tb));
    bars.back().colour = kColourB;
  };
  row("overall", ra["overall"], rb["overall"]);
  row("in distribution", ra["in_distribution"], rb["in_distribution"]);
  row("novel", ra["novel"], rb["novel"]);
  for (const auto& name : Azimuths(ra)) {
    row("azimuth " + name, ra["per_azimuth"][name],
        rb["per_azimuth"].value(name, Json(nullptr)));
  }
  for (const auto& l : ra["per_perturbation"]) {
    const int level = l["level"].get<int>();
    row("level " + std::to_string(level), l, Level(rb, level));
  }
  page.Heading("Side by side");
  page.Table(table);
  page.Bars("A and B per split (whiskers: 95% Wilson interval)", bars);
  const Json &fa = FunnelOf(ra["overall"]), &fb = FunnelOf(rb["overall"]);
  if (!fa.is_null() && !fb.is_null() && fa["stages"].size() == fb["stages"].size()) {
    page.Heading("Stages side by side");
    io::HtmlTable ft{{"stage", "A reached [95% Wilson, %]", "B reached [95% Wilson, %]", "B - A",
                      "A given the stage before", "B given the stage before"},
                     {}};
    std::vector<io::HtmlBar> fbars;
    for (size_t k = 0; k < fa["stages"].size(); ++k) {
      const Json &sa = fa["stages"][k], &sb = fb["stages"][k];
      const Json &a_rate = sa["reached"], &b_rate = sb["reached"];
      const bool both = a_rate.value("episodes", 0) > 0 && b_rate.value("episodes", 0) > 0;
      ft.rows.push_back({std::to_string(k + 1) + ". " + Text(sa["name"]), Rate(a_rate), Rate(b_rate),
                         both ? Format("%+.1f pp", 100 * (b_rate["success_rate"].get<double>() -
                                                          a_rate["success_rate"].get<double>()))
                              : "n/a",
                         k == 0 ? "-" : Short(sa["given_previous"]),
                         k == 0 ? "-" : Short(sb["given_previous"])});
      fbars.push_back(Bar("A " + Text(sa["name"]), a_rate));
      fbars.back().colour = kColourA;
      fbars.push_back(Bar("B " + Text(sb["name"]), b_rate));
      fbars.back().colour = kColourB;
    }
    page.Table(ft);
    page.Bars("A and B per stage (whiskers: 95% Wilson interval)", fbars);
  }
  page.Heading("Difference heatmaps");
  page.Paragraph(difference_heatmaps.empty()
                     ? "None: the sweep has no position grid."
                     : "B - A success per grid cell: red where B does better, blue where A does.");
  for (const auto& h : difference_heatmaps) page.Image(h.png, h.caption);
  page.Write(html);
}

}  // namespace axisbench::score
