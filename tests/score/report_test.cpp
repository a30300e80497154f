// report.json from hand-made episodes.jsonl files with known counts: the Wilson interval, every
// split with its errors (novel positions between and beyond the training regions by the region
// box), per azimuth and per perturbation level, shards merged and runs pooled.
#include "axisbench/score/report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "axisbench/core/json.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/rollout/records.hpp"
#include "common/errors.hpp"

namespace axisbench::score {

using rollout::ReadEpisodes;

namespace {

namespace fs = std::filesystem;
using core::Json;

TEST(RateJsonTest, GivesCountsRateAndTheWilsonInterval) {
  const core::Json j = RateJson(37, 40);
  EXPECT_EQ(j["episodes"].get<int>(), 40);
  EXPECT_EQ(j["successes"].get<int>(), 37);
  EXPECT_EQ(j["success_rate"].get<double>(), 37.0 / 40);
  const auto [lo, hi] = Wilson95(37, 40);
  EXPECT_EQ(j["wilson95"][0].get<double>(), lo);  // the same function, bit for bit
  EXPECT_EQ(j["wilson95"][1].get<double>(), hi);
  EXPECT_LT(lo, 37.0 / 40);
  EXPECT_GT(hi, 37.0 / 40);
}

TEST(RateJsonTest, NoEpisodesGiveRateZeroAndTheWholeInterval) {
  const core::Json j = RateJson(0, 0);
  EXPECT_EQ(j["success_rate"].get<double>(), 0.0);
  EXPECT_EQ(j["wilson95"], core::Json::array({0.0, 1.0}));
}

constexpr double kBoxTolerance = 1e-12;  // m
// pick_up_bowl's eight bowl regions: centres x 0.35..0.65, y -0.2..0.2, each 0.06 m square.
constexpr double kBoxMinX = 0.32, kBoxMaxX = 0.68, kBoxMinY = -0.23, kBoxMaxY = 0.23;  // m

// One episodes.jsonl record (the fields report.cpp reads); `error` empty: none.
Json Episode(int index, double x, double y, bool in_distribution, bool success, double azimuth,
             int level, const std::string& error = "") {
  return {{"index", index},
          {"cell", {index % 4, 0}},
          {"xy", {x, y}},
          {"azimuth_offset_deg", azimuth},
          {"perturbation_level", level},
          {"perturbation", {{"rotation_deg", 3.0 * level}}},
          {"in_distribution", in_distribution},
          {"success", success},
          {"steps", 10},
          {"wall_s", 1.0},
          {"latency_ms", {{"mean", 2.0}, {"p50", 2.0}, {"p95", 3.0}}},
          {"error", error.empty() ? Json(nullptr) : Json(error)}};
}

// Run A, by index: where the bowl stood, outcome, azimuth, level.
std::vector<Json> RunA() {
  return {Episode(0, 0.35, 0.2, true, true, 0, 0),
          Episode(1, 0.5, 0.2, true, false, 30, 1),
          Episode(2, 0.5, 0.0, false, true, 0, 1),                // between the regions
          Episode(3, 0.5, 0.1, false, false, 30, 0, "policy"),    // between, an error
          Episode(4, 0.75, 0.3, false, false, 0, 0, "timeout"),   // beyond, retried below
          Episode(5, 0.2, -0.3, false, false, 30, 1, "NaN"),      // beyond, an error
          Episode(6, 0.65, -0.2, true, false, -30, 0, "policy"),  // an azimuth with errors only
          Episode(4, 0.75, 0.3, false, false, 0, 0)};             // the retry: error-free
}

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("axb_report_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A run directory: config.json (pick_up_bowl, its 4 x 4 sweep over three azimuths and two
  // perturbation levels, or `sweep` as given) and episodes.jsonl.
  fs::path Run(const std::string& name, const std::vector<Json>& episodes, Json sweep = nullptr) {
    if (sweep.is_null()) {
      sweep = core::ReadJsonFile(core::ResourceRoot() / "tasks/sweeps/pick_up_bowl_4x4.json");
      sweep["azimuth_offsets_deg"] = {-30, 0, 30};
      sweep["perturbations"] = Json::array({Json::object(), {{"rotation_deg", 3.0}}});
    }
    const fs::path d = dir_ / name;
    fs::create_directories(d);
    core::WriteJsonFile(d / "config.json",
                        {{"task_file", (core::ResourceRoot() / "tasks/pick_up_bowl.json").string()},
                         {"policy", "ws://" + name},
                         {"sweep", sweep}});
    std::ofstream f(d / "episodes.jsonl");
    for (const auto& e : episodes) f << e.dump() << "\n";
    return d;
  }

  fs::path dir_;
};

// k successes of n error-free episodes and `errors` errors, the interval RateJson's.
void ExpectTally(const Json& t, int k, int n, int errors, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(t["successes"].get<int>(), k);
  EXPECT_EQ(t["episodes"].get<int>(), n);
  EXPECT_EQ(t["errors"].get<int>(), errors);
  EXPECT_EQ(t["success_rate"].get<double>(), n ? double(k) / n : 0.0);
  const auto [lo, hi] = Wilson95(k, n);
  EXPECT_EQ(t["wilson95"], Json::array({lo, hi}));
}

TEST_F(ReportTest, CountsEverySplitWithItsErrorsAndTheRegionBoxItUsed) {
  const Json r = WriteReport({Run("a", RunA())}, dir_ / "a");
  ExpectTally(r["overall"], 2, 4, 3, "overall");
  ExpectTally(r["in_distribution"], 1, 2, 1, "in_distribution");
  ExpectTally(r["novel"], 1, 2, 2, "novel");
  ExpectTally(r["novel_interior"], 1, 1, 1, "novel_interior");
  ExpectTally(r["novel_exterior"], 0, 1, 1, "novel_exterior");
  EXPECT_EQ(r["errors"]["count"].get<int>(), 3);
  const Json& box = r["region_box"];
  EXPECT_EQ(box["object"], "bowl");
  EXPECT_NEAR(box["min"][0].get<double>(), kBoxMinX, kBoxTolerance);
  EXPECT_NEAR(box["min"][1].get<double>(), kBoxMinY, kBoxTolerance);
  EXPECT_NEAR(box["max"][0].get<double>(), kBoxMaxX, kBoxTolerance);
  EXPECT_NEAR(box["max"][1].get<double>(), kBoxMaxY, kBoxTolerance);
  // the file holds what the call returned
  EXPECT_EQ(core::ReadJsonFile(dir_ / "a" / "report.json")["novel_exterior"], r["novel_exterior"]);
}

TEST_F(ReportTest, PerAzimuthAndPerLevelCountErrorsAndKeepAnAzimuthWithOnlyErrors) {
  const Json r = WriteReport({Run("a", RunA())}, dir_ / "a");
  ASSERT_EQ(r["per_azimuth"].size(), 3u);
  ExpectTally(r["per_azimuth"]["-30"], 0, 0, 1, "-30");
  ExpectTally(r["per_azimuth"]["+0"], 2, 3, 0, "+0");
  ExpectTally(r["per_azimuth"]["+30"], 0, 1, 2, "+30");
  ASSERT_EQ(r["per_perturbation"].size(), 2u);
  EXPECT_EQ(r["per_perturbation"][0]["level"].get<int>(), 0);
  ExpectTally(r["per_perturbation"][0], 1, 2, 2, "level 0");
  EXPECT_EQ(r["per_perturbation"][1]["level"].get<int>(), 1);
  EXPECT_EQ(r["per_perturbation"][1]["perturbation"]["rotation_deg"].get<double>(), 3.0);
  ExpectTally(r["per_perturbation"][1], 1, 2, 1, "level 1");
}

TEST_F(ReportTest, WithoutABoxNoNovelEpisodeIsBetweenOrBeyondTheRegions) {
  std::vector<Json> episodes = RunA();
  episodes.erase(episodes.begin() + 4);  // one record per index, as WriteReport passes them
  const Json r = BuildReport(episodes, Json::object());
  ExpectTally(r["novel"], 1, 2, 2, "novel");
  ExpectTally(r["novel_interior"], 0, 0, 0, "novel_interior");
  ExpectTally(r["novel_exterior"], 0, 0, 0, "novel_exterior");
  EXPECT_TRUE(r["region_box"].is_null());
  // A sweep without a grid moves no object: its report has no box either.
  Json sweep = core::ReadJsonFile(core::ResourceRoot() / "tasks/sweeps/pick_up_bowl_4x4.json");
  sweep.erase("grid");
  const Json w = WriteReport({Run("nogrid", {Episode(0, 0.35, 0.2, true, true, 0, 0)}, sweep)},
                             dir_ / "nogrid");
  EXPECT_TRUE(w["region_box"].is_null());
  ExpectTally(w["in_distribution"], 1, 1, 0, "in_distribution");
}

TEST_F(ReportTest, PoolingRunsKeepsEveryRunsEpisodesWhereMergingShardsKeepsOnePerIndex) {
  // Run B: the same sweep, another seed: every index of A again, all successes, no errors.
  std::vector<Json> b;
  for (int i = 0; i < 7; ++i) {
    Json e = RunA()[i];
    e["success"] = true;
    e["error"] = nullptr;
    b.push_back(e);
  }
  const fs::path ra = Run("a", RunA()), rb = Run("b", b);
  const Json pooled = WritePooledReport({ra, rb}, dir_ / "pooled", "two seeds");
  ExpectTally(pooled["overall"], 2 + 7, 4 + 7, 3, "pooled overall");
  ExpectTally(pooled["novel_interior"], 1 + 2, 1 + 2, 1, "pooled novel_interior");
  ExpectTally(pooled["novel_exterior"], 0 + 2, 1 + 2, 1, "pooled novel_exterior");
  ExpectTally(pooled["per_azimuth"]["-30"], 1, 1, 1, "pooled -30");
  const int per_run = 3 * 2 * 16;  // azimuths x levels x cells, one repeat
  EXPECT_EQ(pooled["expected_episodes"].get<int>(), 2 * per_run);
  EXPECT_EQ(pooled["config"]["policy"], "two seeds");
  EXPECT_EQ(pooled["config"]["pooled_runs"].get<int>(), 2);
  // The pooled directory is a run of its own: B's indices follow A's, one record each.
  const auto episodes = ReadEpisodes(dir_ / "pooled");
  ASSERT_EQ(episodes.size(), 14u);
  EXPECT_EQ(episodes[7]["index"].get<int>(), per_run + 0);
  EXPECT_EQ(WriteReport({dir_ / "pooled"}, dir_ / "pooled")["overall"], pooled["overall"]);
  // Merged as shards, one record per index: A's, but where A's is an error (3, 5, 6), B's.
  const Json merged = WriteReport({ra, rb}, dir_ / "merged");
  ExpectTally(merged["overall"], 5, 7, 0, "merged overall");
}

TEST_F(ReportTest, PoolingRefusesRunsOfAnotherSweepAndOverwritingARun) {
  const fs::path ra = Run("a", RunA());
  Json sweep = core::ReadJsonFile(core::ResourceRoot() / "tasks/sweeps/pick_up_bowl_4x4.json");
  const fs::path other = Run("other", RunA(), sweep);
  EXPECT_NE(testing::MessageOf([&] { WritePooledReport({ra, other}, dir_ / "p", ""); })
                .find("other/config.json: another sweep"),
            std::string::npos);
  EXPECT_NE(testing::MessageOf([&] { WritePooledReport({ra}, ra, ""); }).find("would overwrite"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "p"));
}

}  // namespace
}  // namespace axisbench::score
