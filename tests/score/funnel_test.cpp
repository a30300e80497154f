// Stage funnels from hand-made records with known counts: each stage's rate, the rate given the
// stage before and the mean progress, checked against values computed by hand; a report's
// tallies carry them; a scorecard's tasks carry them and a comparison pairs them per stage
// (McNemar's exact p by hand).
#include "axisbench/score/funnel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/score/report.hpp"
#include "axisbench/score/scorecard.hpp"

namespace axisbench::score {
namespace {

using core::Json;

constexpr double kExact = 1e-12;  // rates computed from the same integers

// A record whose stages reach/cleared: `reached` holds each stage's first step (-1: never).
Json Staged(int index, const std::vector<int>& reached, const Json& error = nullptr) {
  const std::vector<std::string> names = {"reach", "grasp", "lift", "placed"};
  Json stages = Json::array();
  int furthest = -1;
  for (size_t k = 0; k < names.size(); ++k) {
    const int t = k < reached.size() ? reached[k] : -1;
    if (t >= 0) furthest = static_cast<int>(k);
    stages.push_back({{"name", names[k]}, {"first_step", t >= 0 ? Json(t) : Json(nullptr)},
                      {"at_reset", false}, {"at_end", t >= 0}});
  }
  return {{"index", index},
          {"success", furthest == 3},
          {"error", error},
          {"stages", stages},
          {"furthest_stage", furthest >= 0 ? Json(names[furthest]) : Json(nullptr)},
          {"furthest_stage_index", furthest}};
}

// Ten episodes: 8 reach, 5 of them grasp, 3 of those lift, 2 place; one more grasps without a
// credited reach (its reach held at reset, say), and one error (left out of every count).
std::vector<Json> TenEpisodes() {
  std::vector<Json> e;
  e.push_back(Staged(0, {1, 3, 5, 9}));
  e.push_back(Staged(1, {1, 3, 5, 9}));
  e.push_back(Staged(2, {1, 4, 6}));
  e.push_back(Staged(3, {2, 4}));
  e.push_back(Staged(4, {2, 6}));
  e.push_back(Staged(5, {2}));
  e.push_back(Staged(6, {3}));
  e.push_back(Staged(7, {3}));
  e.push_back(Staged(8, {-1, 5}));  // grasp without reach
  e.push_back(Staged(9, {}));
  e.push_back(Staged(10, {1, 2, 3, 4}, "policy server went away"));
  return e;
}

TEST(FunnelTest, RatesAndRatesGivenThePreviousStageByHand) {
  const Funnel f = FunnelOf(TenEpisodes());
  ASSERT_EQ(f.episodes(), 10);
  EXPECT_EQ(f.names(), (std::vector<std::string>{"reach", "grasp", "lift", "placed"}));
  // reached: reach 8, grasp 5 + 1 = 6, lift 3, placed 2.
  EXPECT_EQ(f.reached(0), 8);
  EXPECT_EQ(f.reached(1), 6);
  EXPECT_EQ(f.reached(2), 3);
  EXPECT_EQ(f.reached(3), 2);
  // given the stage before: grasp 5 of the 8 that reached; lift 3 of the 6 that grasped;
  // placed 2 of the 3 that lifted.
  EXPECT_EQ(f.previous(1), 8);
  EXPECT_EQ(f.reached_after_previous(1), 5);
  EXPECT_EQ(f.previous(2), 6);
  EXPECT_EQ(f.reached_after_previous(2), 3);
  EXPECT_EQ(f.previous(3), 3);
  EXPECT_EQ(f.reached_after_previous(3), 2);
  // progress: (4 + 4 + 3 + 2 + 2 + 1 + 1 + 1 + 2 + 0) / 4 / 10 = 20 / 40.
  EXPECT_NEAR(f.mean_progress(), 0.5, kExact);

  const Json j = f.ToJson();
  EXPECT_EQ(j["stages"][1]["name"], "grasp");
  EXPECT_EQ(j["stages"][1]["reached"], RateJson(6, 10));
  EXPECT_EQ(j["stages"][1]["given_previous"], RateJson(5, 8));
  EXPECT_NEAR(j["stages"][3]["given_previous"]["success_rate"].get<double>(), 2.0 / 3, kExact);
  EXPECT_EQ(j["stages"][0]["given_previous"], RateJson(8, 10));  // the first: every episode
}

TEST(FunnelTest, RecordsWithoutStagesAreNotCountedAndMismatchedStagesAreRefused) {
  Funnel f;
  f.Add({{"index", 0}, {"success", true}, {"error", nullptr}});
  EXPECT_TRUE(f.empty());
  f.Add(Staged(1, {1}));
  Json other = Staged(2, {1});
  other["stages"][0]["name"] = "approach";
  EXPECT_THROW(f.Add(other), InputError);
}

TEST(FunnelTest, EveryReportTallyCarriesItsFunnel) {
  std::vector<Json> e = TenEpisodes();
  for (size_t i = 0; i < e.size(); ++i) {
    e[i]["cell"] = {static_cast<int>(i % 2), 0};
    e[i]["xy"] = {0.5, 0.0};
    e[i]["azimuth_offset_deg"] = i < 5 ? 0.0 : 30.0;
    e[i]["perturbation_level"] = 0;
    e[i]["perturbation"] = Json::object();
    e[i]["in_distribution"] = i < 5;
    e[i]["wall_s"] = 1.0;
    e[i]["steps"] = 10;
    e[i]["latency_ms"] = {{"p50", 1.0}};
  }
  const Json r = BuildReport(e, Json::object());
  EXPECT_EQ(r["overall"]["funnel"], FunnelOf(e).ToJson());
  // Episodes 0..4 are in distribution and at +0: reach 5, grasp 4 (0,1,2,3... 4 grasped at 6).
  const Json& in = r["in_distribution"]["funnel"];
  EXPECT_EQ(in["stages"][0]["reached"]["successes"], 5);
  EXPECT_EQ(in["stages"][1]["reached"]["successes"], 5);
  EXPECT_EQ(in["stages"][2]["reached"]["successes"], 3);
  EXPECT_EQ(r["per_azimuth"]["+0"]["funnel"], in);
  // Episodes 5..9 (novel, +30): reach 3 (5, 6, 7), grasp 1 (8, without reach).
  const Json& novel = r["per_azimuth"]["+30"]["funnel"];
  EXPECT_EQ(novel["stages"][0]["reached"]["successes"], 3);
  EXPECT_EQ(novel["stages"][1]["reached"]["successes"], 1);
  EXPECT_EQ(novel["stages"][1]["given_previous"]["successes"], 0);
  EXPECT_EQ(r["per_cell"].size(), 2u);
  EXPECT_TRUE(r["per_cell"][0].contains("funnel"));
}

// A suite run of one task on two axes, stages recorded.
Json StagedSuiteRun() {
  return {{"suite", {{"name", "S"}, {"sha256", std::string(64, 'b')}, {"file", "suites/s.json"}}},
          {"label", "x"},
          {"counts", {{"nominal", {{"pick_place_bowl", 10}}}, {"viewpoint", {{"pick_place_bowl", 10}}}}},
          {"official", true},
          {"unofficial_reasons", Json::array()},
          {"aggregation", {{"headline", "mean_of_axes"}, {"axes", {"nominal", "viewpoint"}},
                           {"underpowered_halfwidth", 0.10}}}};
}

std::vector<Json> SuiteEpisodes(const std::vector<std::vector<int>>& nominal,
                                const std::vector<std::vector<int>>& viewpoint) {
  std::vector<Json> out;
  for (const auto& [axis, list] : {std::pair{"nominal", &nominal}, std::pair{"viewpoint", &viewpoint}}) {
    for (size_t i = 0; i < list->size(); ++i) {
      Json e = Staged(static_cast<int>(out.size()), (*list)[i]);
      char id[64];
      std::snprintf(id, sizeof id, "%s/pick_place_bowl/%04zu", axis, i);
      e["id"] = id;
      e["axis"] = axis;
      e["task"] = "pick_place_bowl";
      out.push_back(std::move(e));
    }
  }
  return out;
}

TEST(FunnelTest, ScorecardsCarryTheFunnelAndComparisonsPairEachStage) {
  // A: 10 nominal episodes, reach in 6, grasp in 2; 10 viewpoint, reach in 4.
  // B: reach in all 10 nominal, grasp in 7; viewpoint reach in 4 (the same ones as A).
  std::vector<std::vector<int>> a_nom(10), b_nom(10), view(10);
  for (int i = 0; i < 10; ++i) {
    if (i < 6) a_nom[i] = {1};
    if (i < 2) a_nom[i] = {1, 3};
    b_nom[i] = i < 7 ? std::vector<int>{1, 3} : std::vector<int>{1};
    if (i < 4) view[i] = {2};
  }
  const Json a = BuildScorecard(StagedSuiteRun(), SuiteEpisodes(a_nom, view), std::string("A"), "a");
  const Json b = BuildScorecard(StagedSuiteRun(), SuiteEpisodes(b_nom, view), std::string("B"), "b");
  const Json& f = a["axes"]["nominal"]["tasks"]["pick_place_bowl"]["funnel"];
  EXPECT_EQ(f["stages"][0]["reached"], RateJson(6, 10));
  EXPECT_EQ(f["stages"][1]["given_previous"], RateJson(2, 6));
  // progress: nominal (4 * 1 + 2 * 2) / 4 / 10 = 0.2, viewpoint 4 / 4 / 10 = 0.1; mean 0.15.
  EXPECT_NEAR(a["axes"]["nominal"]["mean_progress"].get<double>(), 0.2, kExact);
  EXPECT_NEAR(a["progress"].get<double>(), 0.15, kExact);

  const Json c = CompareScorecards(a, b);
  const Json& stages = c["stages"]["pick_place_bowl"];
  ASSERT_EQ(stages.size(), 4u);
  EXPECT_EQ(stages[0]["stage"], "reach");
  // reach, over 20 paired ids: A only 0, B only 4 (nominal 6..9): p = 2 * 0.5^4 = 0.125.
  EXPECT_EQ(stages[0]["n"], 20);
  EXPECT_EQ(stages[0]["a_only"], 0);
  EXPECT_EQ(stages[0]["b_only"], 4);
  EXPECT_NEAR(stages[0]["mcnemar_p"].get<double>(), 0.125, kExact);
  // grasp: B only 5 (nominal 2..6): p = 2 * 0.5^5 = 0.0625.
  EXPECT_EQ(stages[1]["b_only"], 5);
  EXPECT_NEAR(stages[1]["mcnemar_p"].get<double>(), 0.0625, kExact);
  EXPECT_NEAR(stages[1]["difference"].get<double>(), 5.0 / 20, kExact);
  // placed: neither: p = 1.
  EXPECT_EQ(stages[3]["mcnemar_p"].get<double>(), 1.0);
  const std::string md = ComparisonMarkdown(c);
  EXPECT_NE(md.find("| pick_place_bowl | grasp | 20 | 10.0 | 35.0 | +25.0 |"), std::string::npos)
      << md;
  const std::string board = LeaderboardMarkdown({a, b});
  EXPECT_NE(board.find("| progress |"), std::string::npos) << board;
  EXPECT_NE(board.find("15.0%"), std::string::npos) << board;
}

}  // namespace
}  // namespace axisbench::score
