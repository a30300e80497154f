// `axisbench suite score`, `axisbench suite compare` and `axisbench leaderboard`: scorecards of
// frozen-suite runs, their paired comparison and their ranking (score/scorecard.hpp).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "axisbench/score/scorecard.hpp"
#include "commands.hpp"

namespace axisbench::app {
namespace {

std::string Pct(const core::Json& v, const char* fmt = "%.1f") {
  if (v.is_null()) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, fmt, 100 * v.get<double>());
  return buf;
}

void PrintScorecard(const core::Json& card, const std::filesystem::path& dir) {
  std::printf("scorecard: %s, %s (sha256 %s)\n", card["label"].get<std::string>().c_str(),
              card["suite"]["name"].get<std::string>().c_str(),
              card["suite"]["sha256"].get<std::string>().c_str());
  std::printf("  %d of %d episodes%s; %s\n", card["episodes"]["done"].get<int>(),
              card["episodes"]["total"].get<int>(), card["complete"].get<bool>() ? "" : " (incomplete)",
              card["official"].get<bool>() ? "official" : "unofficial");
  for (const auto& axis : score::ScorecardAxes(card)) {
    const core::Json& a = card["axes"][axis];
    std::printf("  %-14s %4d/%-4d %6s%% [%s, %s]", axis.c_str(), a["k"].get<int>(),
                a["n"].get<int>(), Pct(a["rate"]).c_str(), Pct(a["wilson95"][0]).c_str(),
                Pct(a["wilson95"][1]).c_str());
    if (a.contains("drop_from_nominal") && !a["drop_from_nominal"]["drop"].is_null()) {
      const core::Json& d = a["drop_from_nominal"];
      std::printf("  drop %s pp [%s, %s]%s", Pct(d["drop"], "%+.1f").c_str(),
                  Pct(d["newcombe95"][0], "%+.1f").c_str(), Pct(d["newcombe95"][1], "%+.1f").c_str(),
                  d["underpowered"].get<bool>() ? " underpowered" : "");
    }
    std::printf("\n");
  }
  std::printf("  headline %s%% (%s)\n", Pct(card["headline"]["rate"]).c_str(),
              card["headline"]["formula"].get<std::string>().c_str());
  if (card["ranked"].get<bool>()) {
    std::printf("  ranked\n");
  } else {
    for (const auto& r : card["not_ranked_because"]) {
      std::printf("  not ranked: %s\n", r.get<std::string>().c_str());
    }
  }
  std::printf("  -> %s, %s\n", (dir / "scorecard.json").c_str(), (dir / "scorecard.html").c_str());
}

void PrintComparison(const core::Json& c, const std::filesystem::path& out) {
  std::printf("compare: A %s vs B %s on %s: %d paired episodes (%d only in A, %d only in B)\n",
              c["a"]["label"].get<std::string>().c_str(), c["b"]["label"].get<std::string>().c_str(),
              c["suite"]["name"].get<std::string>().c_str(), c["paired"].get<int>(),
              c["only_a"].get<int>(), c["only_b"].get<int>());
  std::printf("  B - A with Tango's paired score interval (95%%); McNemar's exact p\n");
  std::printf("  %-14s %6s %7s %7s %8s %18s %9s\n", "axis", "paired", "A %", "B %", "B - A",
              "95% interval", "p");
  auto row = [](const std::string& name, const core::Json& t) {
    std::printf("  %-14s %6d %7s %7s %8s %18s %9.4g\n", name.c_str(), t["n"].get<int>(),
                Pct(t["a_rate"]).c_str(), Pct(t["b_rate"]).c_str(),
                Pct(t["difference"], "%+.1f").c_str(),
                ("[" + Pct(t["tango95"][0], "%+.1f") + ", " + Pct(t["tango95"][1], "%+.1f") + "]").c_str(),
                t["mcnemar_p"].get<double>());
  };
  for (const auto& axis : c["axis_order"]) row(axis.get<std::string>(), c["axes"][axis.get<std::string>()]);
  row("overall", c["overall"]);
  std::printf("  -> %s, %s\n", (out / "compare.json").c_str(), (out / "compare.md").c_str());
}

}  // namespace

void RegisterSuiteScoring(CLI::App& suite_cmd) {
  auto* score_cmd =
      suite_cmd.add_subcommand("score", "score a suite run: DIR/scorecard.json and .html");
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto label = std::make_shared<std::string>();
  score_cmd
      ->add_option("dirs", *dirs,
                   "the suite run directory (suite_run.json, episodes.jsonl), "
                   "or the directories of its shards (the card goes to the first)")
      ->required();
  auto score_out = std::make_shared<std::string>();
  score_cmd->add_option("--out", *score_out,
                        "where scorecard.json and .html go (default: the first "
                        "run directory)");
  auto* label_opt = score_cmd->add_option("--label", *label,
                                          "the policy's name on the card "
                                          "(default: the run's label, else the policy url)");
  score_cmd->callback([=] {
    const std::vector<std::filesystem::path> paths(dirs->begin(), dirs->end());
    const std::filesystem::path path =
        score_out->empty() ? paths.front() : std::filesystem::path(*score_out);
    const auto card = score::WriteScorecard(
        paths, label_opt->count() ? std::optional<std::string>(*label) : std::nullopt, path);
    PrintScorecard(card, path);
  });

  auto* compare = suite_cmd.add_subcommand(
      "compare", "pair two scorecards of one suite on their common episodes (B - A, McNemar)");
  auto a = std::make_shared<std::string>();
  auto b = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>(".");
  compare->add_option("a", *a, "scorecard A: a scorecard.json or a run directory holding one")
      ->required();
  compare->add_option("b", *b, "scorecard B (the difference is B - A)")->required();
  compare->add_option("--out", *out, "where compare.json and compare.md go (default: the "
                      "current directory)");
  compare->callback([=] {
    const auto c = score::WriteScorecardComparison(*a, *b, *out);
    PrintComparison(c, *out);
  });
}

void RegisterLeaderboard(CLI::App& app) {
  auto* cmd = app.add_subcommand("leaderboard", "rank scorecards of one suite: leaderboard.md and .html");
  auto cards = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("scorecards", *cards, "scorecard.json files or run directories holding one")
      ->required();
  cmd->add_option("--out", *out, "the output directory")->required();
  cmd->callback([=] {
    const std::vector<std::filesystem::path> paths(cards->begin(), cards->end());
    score::WriteLeaderboard(paths, *out);
    const std::filesystem::path dir(*out);
    std::printf("leaderboard: %zu scorecards -> %s, %s\n", paths.size(),
                (dir / "leaderboard.md").c_str(), (dir / "leaderboard.html").c_str());
  });
}

}  // namespace axisbench::app
