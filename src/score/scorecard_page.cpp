// The pages and Markdown of scorecards: scorecard.html, compare.md, leaderboard.md/.html.
// Every figure is read from the cards (BuildScorecard, CompareScorecards); nothing here
// recomputes a rate or an interval.
#include <algorithm>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "axisbench/core/error.hpp"
#include "axisbench/io/html.hpp"
#include "axisbench/score/scorecard.hpp"

namespace axisbench::score {
namespace {

using core::Json;

constexpr const char* kRankedColour = "#4c8c4a";
constexpr const char* kUnrankedColour = "#9a9a9a";

std::string Format(const char* fmt, double v) { return io::FormatNumber(fmt, v); }
std::string Pct(double v) { return io::Percent(v); }

// "41.7% [19.3, 68.0]" of a {rate, wilson95} or "n/a" without episodes.
std::string RateCell(const Json& t) {
  if (t["n"].get<int>() == 0) return "n/a";
  return Pct(t["rate"].get<double>()) + " [" + Format("%.1f", 100 * t["wilson95"][0].get<double>()) +
         ", " + Format("%.1f", 100 * t["wilson95"][1].get<double>()) + "]";
}

std::string Interval(const Json& pair, const char* fmt) {
  return "[" + Format(fmt, 100 * pair[0].get<double>()) + ", " +
         Format(fmt, 100 * pair[1].get<double>()) + "]";
}

std::string Count(const Json& t) {
  return std::to_string(t["k"].get<int>()) + "/" + std::to_string(t["n"].get<int>());
}

std::string Text(const Json& j) { return j.is_string() ? j.get<std::string>() : j.dump(); }

std::string Join(const Json& list, const std::string& sep) {
  std::string out;
  for (const auto& s : list) out += (out.empty() ? "" : sep) + Text(s);
  return out;
}

std::string EpisodesText(const Json& card) {
  return std::to_string(card["episodes"]["done"].get<int>()) + " of " +
         std::to_string(card["episodes"]["total"].get<int>()) + " episodes";
}

std::string HeadlineText(const Json& card) {
  const Json& r = card["headline"]["rate"];
  return r.is_null() ? "n/a" : Pct(r.get<double>());
}

// A table cell of Markdown: the pipe splits cells, so it must not appear inside one.
std::string MdCell(std::string s) {
  std::replace(s.begin(), s.end(), '|', '/');
  return s;
}

std::string MdRow(const std::vector<std::string>& cells) {
  std::string row = "|";
  for (const auto& c : cells) row.append(" ").append(MdCell(c)).append(" |");
  return row + "\n";
}

std::string MdSeparator(size_t columns) {
  std::string row = "|";
  for (size_t i = 0; i < columns; ++i) row += " --- |";
  return row + "\n";
}

std::string Signed(const Json& v, const char* fmt) {
  return v.is_null() ? "n/a" : Format(fmt, 100 * v.get<double>());
}

// Ranked cards by headline (highest first), then the others by headline; ties keep the given
// order. Throws InputError when the suites differ.
std::vector<const Json*> LeaderboardOrder(const std::vector<Json>& cards) {
  AXB_CHECK(!cards.empty(), "leaderboard: no card");
  std::vector<const Json*> order;
  for (const auto& c : cards) order.push_back(&c);
  RequireSameSuite(order);
  auto headline = [](const Json* c) {
    const Json& r = (*c)["headline"]["rate"];
    return r.is_null() ? -1.0 : r.get<double>();
  };
  std::stable_sort(order.begin(), order.end(), [&](const Json* x, const Json* y) {
    const bool rx = (*x)["ranked"].get<bool>(), ry = (*y)["ranked"].get<bool>();
    if (rx != ry) return rx;
    return headline(x) > headline(y);
  });
  return order;
}

}  // namespace

void WriteScorecardPage(const Json& card, const std::filesystem::path& html) {
  const std::string suite = card["suite"]["name"].get<std::string>();
  io::HtmlPage page(suite + " scorecard: " + card["label"].get<std::string>());
  const bool official = card["official"].get<bool>(), complete = card["complete"].get<bool>();
  if (official) {
    page.Banner("Official run: every render and physics fingerprint matched the suite's.", false);
  } else {
    page.Banner("Unofficial run: " + (card["unofficial_reasons"].empty()
                                          ? std::string("no reason recorded")
                                          : Join(card["unofficial_reasons"], "; ")),
                true);
  }
  if (!complete) page.Banner("Incomplete: " + EpisodesText(card) + " recorded; not ranked.", true);
  page.Headline(HeadlineText(card), "headline: " + card["headline"]["description"].get<std::string>() +
                                        (card["ranked"].get<bool>() ? " (ranked)" : " (not ranked)"));
  const Json& policy = card["policy"];
  page.KeyValues({
      {"suite", suite},
      {"suite sha256", card["suite"]["sha256"].get<std::string>()},
      {"suite file", card["suite"]["file"].get<std::string>()},
      {"policy", card["label"].get<std::string>()},
      {"policy url", policy.is_object() && policy.contains("url") ? Text(policy["url"]) : "?"},
      {"episodes", EpisodesText(card)},
      {"ranked", card["ranked"].get<bool>() ? "yes"
                                            : "no: " + Join(card["not_ranked_because"], "; ")},
  });

  const std::vector<std::string> axes = ScorecardAxes(card);
  std::vector<io::HtmlBar> bars;
  for (const auto& axis : axes) {
    const Json& a = card["axes"][axis];
    io::HtmlBar bar;
    bar.label = axis;
    bar.empty = a["n"].get<int>() == 0;
    bar.value = a["rate"].get<double>();
    bar.lo = a["wilson95"][0].get<double>();
    bar.hi = a["wilson95"][1].get<double>();
    bar.note = bar.empty ? "no episodes" : Count(a);
    bars.push_back(bar);
  }
  page.Bars("success rate per axis, with its 95% Wilson interval", bars);

  page.Heading("Per axis and task");
  for (const auto& axis : axes) {
    const Json& a = card["axes"][axis];
    page.Heading(axis + ": " + Count(a) + " = " + RateCell(a), 3);
    io::HtmlTable table{{"task", "k/n", "rate [95% Wilson]", "errors", "manifest episodes", "note"}, {}};
    for (const auto& [task, t] : a["tasks"].items()) {
      table.rows.push_back({task, Count(t), RateCell(t), std::to_string(t["errors"].get<int>()),
                            std::to_string(t["expected"].get<int>()), t.value("note", "")});
    }
    table.rows.push_back({"all tasks", Count(a), RateCell(a), std::to_string(a["errors"].get<int>()),
                          std::to_string(a["expected"].get<int>()), a.value("note", "")});
    page.Table(table);
  }

  // The stage funnels, per task and axis (the cards of runs made before stages have none).
  bool has_stages = false;
  for (const auto& axis : axes) {
    for (const auto& [task, t] : card["axes"][axis]["tasks"].items()) has_stages = has_stages || t.contains("funnel");
  }
  if (has_stages) {
    page.Heading("Where episodes are lost: stages");
    page.Paragraph("Per task, the episodes of each axis that reached each stage (the last is the "
                   "task's success), k/n over error-free episodes, and in brackets the rate given "
                   "the stage before. Stages are conditions of the world state "
                   "(tasks/stages/); a condition that held at reset is not credited.");
    std::map<std::string, std::vector<std::string>> task_axes;
    for (const auto& axis : axes) {
      for (const auto& [task, t] : card["axes"][axis]["tasks"].items()) {
        if (t.contains("funnel")) task_axes[task].push_back(axis);
      }
    }
    for (const auto& [task, task_axis_list] : task_axes) {
      const Json& first = card["axes"][task_axis_list.front()]["tasks"][task]["funnel"];
      std::vector<std::string> header = {"axis"};
      for (const auto& st : first["stages"]) header.push_back(Text(st["name"]));
      header.push_back("mean progress");
      io::HtmlTable table{header, {}};
      for (const auto& axis : task_axis_list) {
        const Json& f = card["axes"][axis]["tasks"][task]["funnel"];
        std::vector<std::string> row = {axis};
        for (size_t k = 0; k < f["stages"].size(); ++k) {
          const Json& st = f["stages"][k];
          std::string cell = std::to_string(st["reached"]["successes"].get<int>()) + "/" +
                             std::to_string(st["reached"]["episodes"].get<int>());
          if (k > 0 && st["given_previous"]["episodes"].get<int>() > 0) {
            cell += " (" + Pct(st["given_previous"]["success_rate"].get<double>()) + ")";
          }
          row.push_back(cell);
        }
        row.push_back(Pct(f["mean_progress"].get<double>()));
        table.rows.push_back(std::move(row));
      }
      page.Heading(task, 3);
      page.Table(table);
      // The first axis's stages as bars (nominal, where the task has nominal episodes).
      std::vector<io::HtmlBar> bars;
      for (const auto& st : first["stages"]) {
        io::HtmlBar bar;
        const Json& r = st["reached"];
        bar.label = Text(st["name"]);
        bar.empty = r["episodes"].get<int>() == 0;
        bar.value = r["success_rate"].get<double>();
        bar.lo = r["wilson95"][0].get<double>();
        bar.hi = r["wilson95"][1].get<double>();
        bar.note = std::to_string(r["successes"].get<int>()) + "/" + std::to_string(r["episodes"].get<int>());
        bars.push_back(bar);
      }
      page.Bars(task + ", " + task_axis_list.front() + ": episodes reaching each stage (95% Wilson)",
                bars);
    }
  }

  if (!card["nominal"].is_null()) {
    page.Heading("Drop from nominal");
    page.Paragraph("Nominal rate on the axis's own tasks minus the axis's rate, with the 95% "
                   "interval of that difference "
                   "(Newcombe's hybrid score interval for two independent proportions). "
                   "Underpowered: the interval holds 0 and is wider than the suite's threshold "
                   "(half-width " + Format("%.2f", card["aggregation"]["underpowered_halfwidth"].get<double>()) +
                   "), so a drop of that size could hide in it.");
    io::HtmlTable table{{"axis", "nominal (its tasks)", "axis", "drop (pp)", "95% interval (pp)", "underpowered"}, {}};
    for (const auto& axis : axes) {
      const Json& a = card["axes"][axis];
      if (!a.contains("drop_from_nominal")) continue;
      const Json& d = a["drop_from_nominal"];
      table.rows.push_back({axis, d.contains("nominal") ? RateCell(d["nominal"]) : "n/a",
                            RateCell(a), Signed(d["drop"], "%+.1f"),
                            d["newcombe95"].is_null() ? "n/a" : Interval(d["newcombe95"], "%+.1f"),
                            d["underpowered"].get<bool>() ? "yes" : "no"});
    }
    page.Table(table);
  }

  page.Heading("Provenance and constants");
  std::vector<std::pair<std::string, std::string>> kv;
  for (const char* key : {"provenance", "constants"}) {
    if (!card[key].is_object()) continue;
    for (const auto& [k, v] : card[key].items()) kv.emplace_back(std::string(key) + "." + k, Text(v));
  }
  if (policy.is_object() && policy.contains("metadata")) kv.emplace_back("policy metadata", policy["metadata"].dump());
  page.KeyValues(kv);
  page.Write(html);
}

std::string ComparisonMarkdown(const Json& c) {
  const Json& a = c["a"];
  const Json& b = c["b"];
  auto status = [](const Json& side) {
    return side["ranked"].get<bool>() ? std::string("ranked")
                                      : "not ranked: " + Join(side["not_ranked_because"], "; ");
  };
  std::string md = "# Paired comparison on " + c["suite"]["name"].get<std::string>() + "\n\n";
  md += "Suite sha256 `" + c["suite"]["sha256"].get<std::string>() + "`. A: **" +
        a["label"].get<std::string>() + "** (" + status(a) + "); B: **" + b["label"].get<std::string>() +
        "** (" + status(b) + ").\n\n";
  md += "Paired on the " + std::to_string(c["paired"].get<int>()) +
        " episode ids both recorded (" + std::to_string(c["only_a"].get<int>()) + " only in A, " +
        std::to_string(c["only_b"].get<int>()) + " only in B).\n\n";
  md += "Interval: " + c["interval_method"].get<std::string>() + ". Test: " +
        c["test_method"].get<std::string>() + ". Rates and differences in %.\n\n";
  const std::vector<std::string> header = {"axis", "paired", "A", "B", "B - A", "95% interval",
                                           "A only", "B only", "McNemar p"};
  md += MdRow(header) + MdSeparator(header.size());
  auto row = [&](const std::string& name, const Json& t) {
    char p[32];
    std::snprintf(p, sizeof p, "%.4g", t["mcnemar_p"].get<double>());
    md += MdRow({name, std::to_string(t["n"].get<int>()), Signed(t["a_rate"], "%.1f"),
                 Signed(t["b_rate"], "%.1f"), Signed(t["difference"], "%+.1f"),
                 Interval(t["tango95"], "%+.1f"), std::to_string(t["a_only"].get<int>()),
                 std::to_string(t["b_only"].get<int>()), p});
  };
  for (const auto& axis : c["axis_order"]) row(axis.get<std::string>(), c["axes"][axis.get<std::string>()]);
  row("overall", c["overall"]);
  const Json& h = c["headline"];
  md += "\nHeadline over the paired episodes (no interval): A " + Signed(h["a"], "%.1f") + ", B " +
        Signed(h["b"], "%.1f") + ", B - A " + Signed(h["difference"], "%+.1f") + ".\n";
  if (c.contains("stages") && !c["stages"].empty()) {
    md += "\n## Per stage\n\nEach task's stages, paired on the same episode ids over every axis "
          "(reached or not; errors reach nothing), with the same interval and test.\n\n";
    const std::vector<std::string> sh = {"task", "stage", "paired", "A", "B", "B - A", "95% interval",
                                         "A only", "B only", "McNemar p"};
    md += MdRow(sh) + MdSeparator(sh.size());
    for (const auto& [task, list] : c["stages"].items()) {
      for (const auto& t : list) {
        char p[32];
        std::snprintf(p, sizeof p, "%.4g", t["mcnemar_p"].get<double>());
        md += MdRow({task, Text(t["stage"]), std::to_string(t["n"].get<int>()),
                     Signed(t["a_rate"], "%.1f"), Signed(t["b_rate"], "%.1f"),
                     Signed(t["difference"], "%+.1f"), Interval(t["tango95"], "%+.1f"),
                     std::to_string(t["a_only"].get<int>()), std::to_string(t["b_only"].get<int>()), p});
      }
    }
  }
  return md;
}

std::string LeaderboardMarkdown(const std::vector<Json>& cards) {
  const std::vector<const Json*> order = LeaderboardOrder(cards);
  const Json& first = cards.front();
  const std::vector<std::string> axes = ScorecardAxes(first);
  std::string md = "# " + first["suite"]["name"].get<std::string>() + " leaderboard\n\n";
  md += "Suite sha256 `" + first["suite"]["sha256"].get<std::string>() + "`. Headline: " +
        first["headline"]["description"].get<std::string>() +
        ". Each axis: success rate with its 95% Wilson interval. Progress: how far through its "
        "task's stages an episode got (furthest stage / number of stages), averaged as the "
        "headline averages (n/a for a card without stages). Ranked rows (complete, official "
        "runs) come first, by headline; the others follow, marked with the reason.\n\n";
  std::vector<std::string> header = {"rank", "policy"};
  header.insert(header.end(), axes.begin(), axes.end());
  header.insert(header.end(), {"headline", "progress", "episodes", "status"});
  md += MdRow(header) + MdSeparator(header.size());
  int rank = 0;
  for (const Json* c : order) {
    const bool ranked = (*c)["ranked"].get<bool>();
    std::vector<std::string> row = {ranked ? std::to_string(++rank) : "-", (*c)["label"].get<std::string>()};
    for (const auto& axis : axes) {
      row.push_back((*c)["axes"].contains(axis) ? RateCell((*c)["axes"][axis]) : "n/a");
    }
    row.push_back(HeadlineText(*c));
    const Json& progress = c->value("progress", Json(nullptr));
    row.push_back(progress.is_null() ? "n/a" : Pct(progress.get<double>()));
    row.push_back(std::to_string((*c)["episodes"]["done"].get<int>()) + "/" +
                  std::to_string((*c)["episodes"]["total"].get<int>()));
    row.push_back(ranked ? "ranked" : "not ranked: " + Join((*c)["not_ranked_because"], "; "));
    md += MdRow(row);
  }
  return md;
}

void WriteLeaderboardPage(const std::vector<Json>& cards, const std::string& markdown,
                          const std::filesystem::path& html) {
  const std::filesystem::path dir = html.parent_path();
  io::HtmlPage page = io::HtmlPage::FromMarkdown(markdown, dir, dir);
  std::vector<io::HtmlBar> bars;
  for (const Json* card : LeaderboardOrder(cards)) {
    const Json& c = *card;
    io::HtmlBar bar;
    bar.label = c["label"].get<std::string>();
    bar.empty = c["headline"]["rate"].is_null();
    bar.value = bar.lo = bar.hi = bar.empty ? 0.0 : c["headline"]["rate"].get<double>();
    bar.note = c["ranked"].get<bool>() ? "ranked" : "not ranked";
    bar.colour = c["ranked"].get<bool>() ? kRankedColour : kUnrankedColour;
    bars.push_back(bar);
  }
  page.Bars("headline per policy (grey: not ranked)", bars);
  page.Write(html);
}

}  // namespace axisbench::score
