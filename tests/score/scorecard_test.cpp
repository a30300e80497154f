// Scorecards of hand-made suite runs: the interval and test formulas against hand computations
// and published examples, the card's counts, duplicates and errors, completeness and
// officialness, drops from nominal, and the pairing of two cards.
#include "axisbench/score/scorecard.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "axisbench/score/report.hpp"
#include "common/errors.hpp"

namespace axisbench::score {
namespace {

namespace fs = std::filesystem;
using core::Json;
using testing::MessageOf;

constexpr double kZ = 1.959963984540054;   // the 95% two-sided normal quantile
constexpr double kExact = 1e-12;           // probability: closed forms computed in double
constexpr double kPublished = 5e-5;        // proportion: published values have 4 decimals
constexpr double kScore = 1e-5;            // score units: the independent statistic at a limit
constexpr double kLimit = 1e-9;            // proportion: limits computed two ways

TEST(Wilson95Test, MatchesTheHandComputation) {
  // k = 0: centre and half-width are both (z^2 / 2n) / (1 + z^2 / n), so the interval is
  // [0, z^2 / (n + z^2)]; n = 10: 3.841459 / 13.841459 = 0.277532.
  const auto [lo0, hi0] = Wilson95(0, 10);
  EXPECT_NEAR(lo0, 0.0, kExact);
  EXPECT_NEAR(hi0, kZ * kZ / (10 + kZ * kZ), kExact);
  EXPECT_NEAR(hi0, 0.2775, kPublished);
  // k = 5, n = 10: centre 0.5, half-width z sqrt(0.025 + z^2 / 400) / (1 + z^2 / 10)
  // = 1.959964 * 0.186011 / 1.384146 = 0.263407.
  const auto [lo, hi] = Wilson95(5, 10);
  const double half = kZ * std::sqrt(0.025 + kZ * kZ / 400) / (1 + kZ * kZ / 10);
  EXPECT_NEAR(lo, 0.5 - half, kExact);
  EXPECT_NEAR(hi, 0.5 + half, kExact);
  EXPECT_NEAR(lo, 0.2366, kPublished);
}

TEST(McNemarTest, ExactPValuesMatchTheHandComputation) {
  // b = 1, c = 6: 2 (C(7,0) + C(7,1)) / 2^7 = 2 * 8 / 128 = 0.125.
  EXPECT_NEAR(McNemarExactP(1, 6), 0.125, kExact);
  EXPECT_NEAR(McNemarExactP(6, 1), 0.125, kExact);
  // b = 0, c = 5: 2 / 2^5 = 0.0625.
  EXPECT_NEAR(McNemarExactP(0, 5), 0.0625, kExact);
  // b = 2, c = 8: 2 (1 + 10 + 45) / 1024 = 0.109375.
  EXPECT_NEAR(McNemarExactP(2, 8), 0.109375, kExact);
  // b = c: 2 P[X <= n/2] > 1, so 1; no discordant pair: 1.
  EXPECT_EQ(McNemarExactP(3, 3), 1.0);
  EXPECT_EQ(McNemarExactP(0, 0), 1.0);
  // Large counts stay finite and tiny instead of overflowing.
  const double p = McNemarExactP(100, 900);
  EXPECT_GE(p, 0.0);
  EXPECT_LT(p, 1e-100);
}

// Newcombe (1998), "Interval estimation for the difference between independent proportions:
// comparison of eleven methods", Stat Med 17:873-890, Table II, method 10 (the hybrid score
// interval), examples (a), (b) and (d)-(h).
TEST(NewcombeTest, ReproducesNewcombesWorkedExamples) {
  struct Example {
    int k1, n1, k2, n2;
    double lo, hi;
  };
  const Example examples[] = {
      {56, 70, 48, 80, 0.0524, 0.3339},  {9, 10, 3, 10, 0.1705, 0.8090},
      {5, 56, 0, 29, -0.0381, 0.1926},   {0, 10, 0, 20, -0.1611, 0.2775},
      {0, 10, 0, 10, -0.2775, 0.2775},   {10, 10, 0, 20, 0.6791, 1.0000},
      {10, 10, 0, 10, 0.6075, 1.0000},
  };
  for (const auto& e : examples) {
    const auto [lo, hi] = NewcombeDifference95(e.k1, e.n1, e.k2, e.n2);
    EXPECT_NEAR(lo, e.lo, kPublished) << e.k1 << "/" << e.n1 << " - " << e.k2 << "/" << e.n2;
    EXPECT_NEAR(hi, e.hi, kPublished) << e.k1 << "/" << e.n1 << " - " << e.k2 << "/" << e.n2;
  }
}

TEST(NewcombeTest, IsTheSquareAndAddOfTheWilsonIntervals) {
  const auto [l1, u1] = Wilson95(13, 20);
  const auto [l2, u2] = Wilson95(4, 12);
  const double p1 = 13.0 / 20, p2 = 4.0 / 12;
  const auto [lo, hi] = NewcombeDifference95(13, 20, 4, 12);
  EXPECT_NEAR(lo, p1 - p2 - std::sqrt((p1 - l1) * (p1 - l1) + (u2 - p2) * (u2 - p2)), kExact);
  EXPECT_NEAR(hi, p1 - p2 + std::sqrt((u1 - p1) * (u1 - p1) + (p2 - l2) * (p2 - l2)), kExact);
  // Swapping the proportions mirrors the interval.
  const auto [mlo, mhi] = NewcombeDifference95(4, 12, 13, 20);
  EXPECT_NEAR(mlo, -hi, kExact);
  EXPECT_NEAR(mhi, -lo, kExact);
  EXPECT_THROW(NewcombeDifference95(0, 0, 1, 2), InternalError);
}

// Tango's score statistic computed independently of the library: p21 maximizing the
// multinomial likelihood under p12 - p21 = delta, found by golden-section search rather than
// the closed-form root the library uses.
double IndependentTangoScore(int x, int y, int n, double delta) {
  auto loglik = [&](double q) {  // q = p21; p12 = q + delta; p11 + p22 = 1 - 2q - delta
    const double p12 = q + delta, rest = 1 - 2 * q - delta;
    double l = 0;
    if (x > 0) l += x * std::log(p12);
    if (y > 0) l += y * std::log(q);
    if (n - x - y > 0) l += (n - x - y) * std::log(rest);
    return l;
  };
  double lo = std::max(0.0, -delta), hi = (1 - delta) / 2;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 200; ++i) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    (loglik(a) < loglik(b) ? lo : hi) = (loglik(a) < loglik(b) ? a : b);
  }
  const double q = 0.5 * (lo + hi);
  return (x - y - n * delta) / std::sqrt(n * (2 * q + delta * (1 - delta)));
}

TEST(TangoTest, LimitsAreWhereTheScoreTestStatisticIsPlusMinusZ) {
  struct Case {
    int x, y, n;
  };
  for (const auto& c : {Case{1, 7, 21}, Case{12, 2, 50}, Case{5, 3, 40}, Case{0, 4, 10},
                        Case{9, 1, 12}}) {
    const auto [lo, hi] = TangoPairedDifference95(c.x, c.y, c.n);
    EXPECT_NEAR(IndependentTangoScore(c.x, c.y, c.n, lo), kZ, kScore) << c.x << "," << c.y << "," << c.n;
    EXPECT_NEAR(IndependentTangoScore(c.x, c.y, c.n, hi), -kZ, kScore) << c.x << "," << c.y << "," << c.n;
  }
}

TEST(TangoTest, NoDiscordantPairsGiveTheClosedForm) {
  // x = y = 0: the constrained p21 is 0 for delta > 0, so the statistic is
  // -n delta / sqrt(n delta (1 - delta)) = -sqrt(n delta / (1 - delta)); it equals -z at
  // delta = z^2 / (n + z^2): n = 20 gives 0.161125. The interval is not of zero width even
  // when the two policies agree on every episode.
  const auto [lo, hi] = TangoPairedDifference95(0, 0, 20);
  EXPECT_NEAR(hi, kZ * kZ / (20 + kZ * kZ), kLimit);
  EXPECT_NEAR(lo, -kZ * kZ / (20 + kZ * kZ), kLimit);
}

TEST(TangoTest, HoldsTheEstimateStaysInRangeAndShrinksWithN) {
  for (int scale : {1, 4, 16}) {
    const int x = 3 * scale, y = 9 * scale, n = 30 * scale;
    const double estimate = double(x - y) / n;
    const auto [lo, hi] = TangoPairedDifference95(x, y, n);
    EXPECT_LT(lo, estimate);
    EXPECT_GT(hi, estimate);
    EXPECT_GE(lo, -1.0);
    EXPECT_LE(hi, 1.0);
    if (scale > 1) {
      const auto [plo, phi] = TangoPairedDifference95(x / 4, y / 4, n / 4);
      EXPECT_LT(hi - lo, phi - plo) << "scale " << scale;
    }
    // Swapping the two members mirrors the interval.
    const auto [mlo, mhi] = TangoPairedDifference95(y, x, n);
    EXPECT_NEAR(mlo, -hi, kLimit);
    EXPECT_NEAR(mhi, -lo, kLimit);
  }
  EXPECT_EQ(TangoPairedDifference95(0, 0, 0), std::make_pair(-1.0, 1.0));
  EXPECT_EQ(TangoPairedDifference95(5, 0, 5).second, 1.0);
  EXPECT_EQ(TangoPairedDifference95(0, 5, 5).first, -1.0);
}

// A suite_run.json: nominal 2 tasks x 10, viewpoint 1 task x 8 (28 episodes).
Json SuiteRun(const std::string& sha = std::string(64, 'a')) {
  return {{"suite", {{"name", "AxisBench-v1"}, {"sha256", sha}, {"file", "suites/axisbench_v1.json"}}},
          {"label", "zero policy"},
          {"counts", {{"nominal", {{"open_drawer", 10}, {"pick_up_bowl", 10}}},
                      {"viewpoint", {{"open_drawer", 8}}}}},
          {"official", true},
          {"unofficial_reasons", Json::array()},
          {"policy", {{"url", "ws://localhost:8000"}, {"metadata", Json::object()}}},
          {"provenance", {{"harness_commit", "abc123"}}},
          {"constants", {{"control_hz", 10}}},
          {"aggregation", {{"headline", "mean_of_axes"}, {"axes", {"nominal", "viewpoint"}},
                           {"underpowered_halfwidth", 0.10}}}};
}

Json Record(const std::string& axis, const std::string& task, int i, bool success,
            const Json& error = nullptr) {
  char id[128];
  std::snprintf(id, sizeof id, "%s/%s/%04d", axis.c_str(), task.c_str(), i);
  return {{"id", id}, {"axis", axis}, {"task", task}, {"success", success}, {"steps", 10},
          {"error", error}};
}

// Every episode of SuiteRun: the first `k_*` of each task succeed.
std::vector<Json> Episodes(int k_drawer, int k_bowl, int k_view) {
  std::vector<Json> out;
  for (int i = 0; i < 10; ++i) out.push_back(Record("nominal", "open_drawer", i, i < k_drawer));
  for (int i = 0; i < 10; ++i) out.push_back(Record("nominal", "pick_up_bowl", i, i < k_bowl));
  for (int i = 0; i < 8; ++i) out.push_back(Record("viewpoint", "open_drawer", i, i < k_view));
  return out;
}

TEST(ScorecardTest, CountsPerAxisAndTaskWithWilsonIntervalsAndTheHeadline) {
  const Json card = BuildScorecard(SuiteRun(), Episodes(9, 7, 2), std::nullopt, "suite_run.json");
  EXPECT_EQ(card["format"], kScorecardFormat);
  EXPECT_EQ(card["label"], "zero policy");
  EXPECT_EQ(card["suite"]["sha256"], std::string(64, 'a'));
  const Json& nominal = card["axes"]["nominal"];
  EXPECT_EQ(nominal["k"], 16);
  EXPECT_EQ(nominal["n"], 20);
  EXPECT_EQ(nominal["rate"].get<double>(), 0.8);
  const auto [lo, hi] = Wilson95(16, 20);
  EXPECT_EQ(nominal["wilson95"], Json::array({lo, hi}));
  EXPECT_EQ(nominal["tasks"]["pick_up_bowl"]["k"], 7);
  EXPECT_EQ(nominal["tasks"]["pick_up_bowl"]["n"], 10);
  EXPECT_EQ(card["nominal"]["k"], 16);
  EXPECT_EQ(card["axes"]["viewpoint"]["rate"].get<double>(), 0.25);
  EXPECT_NEAR(card["headline"]["rate"].get<double>(), (0.8 + 0.25) / 2, kExact);
  EXPECT_EQ(card["headline"]["formula"], "mean_of_axes");
  EXPECT_EQ(card["episodes"], Json({{"done", 28}, {"total", 28}}));
  EXPECT_TRUE(card["complete"].get<bool>());
  EXPECT_TRUE(card["ranked"].get<bool>());
  EXPECT_EQ(card["outcomes"].size(), 28u);
  EXPECT_EQ(card["outcomes"]["viewpoint/open_drawer/0001"], true);
  EXPECT_EQ(card["outcomes"]["viewpoint/open_drawer/0002"], false);
  EXPECT_EQ(card["episode_ids"]["viewpoint"].size(), 8u);
  EXPECT_EQ(card["provenance"]["harness_commit"], "abc123");
  EXPECT_EQ(card["constants"]["control_hz"], 10);
  // --label wins over the run's.
  EXPECT_EQ(BuildScorecard(SuiteRun(), Episodes(0, 0, 0), "mine", "s")["label"], "mine");
}

TEST(ScorecardTest, AZeroRateStaysOnTheCardWithANote) {
  const Json card = BuildScorecard(SuiteRun(), Episodes(5, 0, 0), std::nullopt, "s");
  const Json& view = card["axes"]["viewpoint"];
  EXPECT_EQ(view["n"], 8);
  EXPECT_EQ(view["rate"].get<double>(), 0.0);
  EXPECT_NE(view["note"].get<std::string>().find("no evidence about this axis"), std::string::npos);
  EXPECT_NE(card["axes"]["nominal"]["tasks"]["pick_up_bowl"]["note"].get<std::string>().find(
                "no evidence about this task"),
            std::string::npos);
  EXPECT_FALSE(card["axes"]["nominal"].contains("note"));
}

TEST(ScorecardTest, DuplicatesKeepTheLaterErrorFreeRecordAndErrorsCountAsFailures) {
  std::vector<Json> episodes = Episodes(0, 0, 0);
  // drawer 0: an error, then a rerun's success -> success.
  episodes[0] = Record("nominal", "open_drawer", 0, false, "policy server went away");
  episodes.push_back(Record("nominal", "open_drawer", 0, true));
  // drawer 1: a success, then a later error -> the success stays.
  episodes[1] = Record("nominal", "open_drawer", 1, true);
  episodes.push_back(Record("nominal", "open_drawer", 1, false, "timeout"));
  // drawer 2: an error claiming success, twice -> one failure, one error.
  episodes[2] = Record("nominal", "open_drawer", 2, true, "NaN action");
  episodes.push_back(Record("nominal", "open_drawer", 2, true, "NaN action"));
  // drawer 3: two error-free records: the later wins.
  episodes[3] = Record("nominal", "open_drawer", 3, true);
  episodes.push_back(Record("nominal", "open_drawer", 3, false));
  const Json card = BuildScorecard(SuiteRun(), episodes, std::nullopt, "s");
  const Json& drawer = card["axes"]["nominal"]["tasks"]["open_drawer"];
  EXPECT_EQ(drawer["n"], 10);
  EXPECT_EQ(drawer["k"], 2);  // ids 0 and 1
  EXPECT_EQ(drawer["errors"], 1);
  EXPECT_EQ(card["axes"]["nominal"]["errors"], 1);
  EXPECT_EQ(card["outcomes"]["nominal/open_drawer/0002"], false);
  EXPECT_EQ(card["outcomes"]["nominal/open_drawer/0003"], false);
  EXPECT_EQ(card["episodes"]["done"], 28);
  EXPECT_TRUE(card["complete"].get<bool>());
}

TEST(ScorecardTest, AnIncompleteRunIsNotRankedAndSaysNOfM) {
  std::vector<Json> episodes = Episodes(9, 7, 2);
  episodes.resize(25);  // three viewpoint episodes missing
  const Json card = BuildScorecard(SuiteRun(), episodes, std::nullopt, "s");
  EXPECT_FALSE(card["complete"].get<bool>());
  EXPECT_FALSE(card["ranked"].get<bool>());
  EXPECT_EQ(card["episodes"], Json({{"done", 25}, {"total", 28}}));
  EXPECT_EQ(card["not_ranked_because"], Json::array({"incomplete: 25 of 28 episodes"}));
  EXPECT_EQ(card["axes"]["viewpoint"]["n"], 5);
  EXPECT_EQ(card["axes"]["viewpoint"]["expected"], 8);
  // An aggregated axis without any episode leaves the headline undefined.
  episodes.resize(20);
  const Json empty = BuildScorecard(SuiteRun(), episodes, std::nullopt, "s");
  EXPECT_TRUE(empty["headline"]["rate"].is_null());
  EXPECT_TRUE(empty["axes"]["viewpoint"]["drop_from_nominal"]["drop"].is_null());
}

TEST(ScorecardTest, AnUnofficialRunIsNotRankedAndSaysWhy) {
  Json run = SuiteRun();
  run["official"] = false;
  run["unofficial_reasons"] = {"render fingerprint differs"};
  const Json card = BuildScorecard(run, Episodes(9, 7, 2), std::nullopt, "s");
  EXPECT_TRUE(card["complete"].get<bool>());
  EXPECT_FALSE(card["ranked"].get<bool>());
  EXPECT_EQ(card["unofficial_reasons"], Json::array({"render fingerprint differs"}));
  EXPECT_EQ(card["not_ranked_because"],
            Json::array({"unofficial: render fingerprint differs"}));
}

TEST(ScorecardTest, DropsFromNominalWithNewcombeIntervalsAndUnderpower) {
  // The viewpoint axis runs open_drawer only, so its drop is from open_drawer's nominal 9/10,
  // not from all of nominal (12/20, pick_up_bowl's 3/10 in it): 0.9 - 2/8 = 0.65, whose
  // interval excludes 0.
  const Json big = BuildScorecard(SuiteRun(), Episodes(9, 3, 2), std::nullopt, "s");
  const Json& d = big["axes"]["viewpoint"]["drop_from_nominal"];
  EXPECT_NEAR(d["drop"].get<double>(), 0.9 - 0.25, kExact);
  EXPECT_EQ(d["nominal"]["k"], 9);
  EXPECT_EQ(d["nominal"]["n"], 10);
  EXPECT_EQ(d["nominal_tasks"], Json::array({"open_drawer"}));
  EXPECT_EQ(big["nominal"]["k"], 12);  // the card's nominal score stays every task's
  const auto [lo, hi] = NewcombeDifference95(9, 10, 2, 8);
  EXPECT_EQ(d["newcombe95"], Json::array({lo, hi}));
  EXPECT_GT(lo, 0.0);
  EXPECT_FALSE(d["underpowered"].get<bool>());
  EXPECT_FALSE(big["axes"]["nominal"].contains("drop_from_nominal"));
  // open_drawer's nominal 6/10, viewpoint 4/8: the interval holds 0 and is far wider than
  // +-0.10.
  const Json small = BuildScorecard(SuiteRun(), Episodes(6, 6, 4), std::nullopt, "s");
  const Json& s = small["axes"]["viewpoint"]["drop_from_nominal"];
  EXPECT_NEAR(s["drop"].get<double>(), 0.1, kExact);
  EXPECT_LT(s["newcombe95"][0].get<double>(), 0.0);
  EXPECT_TRUE(s["underpowered"].get<bool>());
  // The same interval is not underpowered under a threshold wider than its half-width.
  Json lax = SuiteRun();
  lax["aggregation"]["underpowered_halfwidth"] = 0.5;
  EXPECT_FALSE(BuildScorecard(lax, Episodes(6, 6, 4), std::nullopt, "s")["axes"]["viewpoint"]
                   ["drop_from_nominal"]["underpowered"].get<bool>());
}

TEST(ScorecardTest, BadRunsAreRefusedNamingTheProblem) {
  std::vector<Json> extra = Episodes(1, 1, 1);
  extra.push_back(Record("calibration", "open_drawer", 0, true));
  EXPECT_NE(MessageOf([&] { BuildScorecard(SuiteRun(), extra, std::nullopt, "r.json"); })
                .find("\"calibration\""),
            std::string::npos);
  std::vector<Json> too_many = Episodes(1, 1, 1);
  too_many.push_back(Record("viewpoint", "open_drawer", 8, true));
  EXPECT_NE(MessageOf([&] { BuildScorecard(SuiteRun(), too_many, std::nullopt, "r.json"); })
                .find("more distinct episode ids of viewpoint/open_drawer"),
            std::string::npos);
  Json formula = SuiteRun();
  formula["aggregation"]["headline"] = "median";
  EXPECT_NE(MessageOf([&] { BuildScorecard(formula, {}, std::nullopt, "r.json"); })
                .find("unknown aggregation formula \"median\""),
            std::string::npos);
  Json axis = SuiteRun();
  axis["aggregation"]["axes"].push_back("position");
  EXPECT_NE(MessageOf([&] { BuildScorecard(axis, {}, std::nullopt, "r.json"); })
                .find("axis \"position\" is not in counts"),
            std::string::npos);
  Json hash = SuiteRun("abc");
  EXPECT_NE(MessageOf([&] { BuildScorecard(hash, {}, std::nullopt, "r.json"); }).find("sha256"),
            std::string::npos);
  std::vector<Json> no_id = {Json{{"axis", "nominal"}, {"task", "open_drawer"}}};
  EXPECT_NE(MessageOf([&] { BuildScorecard(SuiteRun(), no_id, std::nullopt, "r.json"); })
                .find("record 1.id: required key is missing"),
            std::string::npos);
}

class ScorecardDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("axisbench_scorecard_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A run directory with `episodes` (and a truncated last line, as a crash leaves).
  fs::path Run(const std::string& name, const Json& run, const std::vector<Json>& episodes) {
    const fs::path d = dir_ / name;
    fs::create_directories(d);
    std::ofstream(d / "suite_run.json") << run.dump();
    std::ofstream out(d / "episodes.jsonl");
    for (const auto& e : episodes) out << e.dump() << "\n";
    out << R"({"id": "nominal/open_drawer/00)";
    return d;
  }
  fs::path dir_;
};

TEST_F(ScorecardDirTest, WritesTheCardAndPageAndIgnoresATruncatedLine) {
  const fs::path run = Run("a", SuiteRun(), Episodes(9, 7, 2));
  const Json card = WriteScorecard({run}, std::nullopt);
  EXPECT_EQ(card["episodes"]["done"], 28);
  EXPECT_EQ(core::ReadJsonFile(run / "scorecard.json"), card);
  EXPECT_TRUE(fs::exists(run / "scorecard.html"));
  EXPECT_EQ(ReadScorecard(run), card);  // a run directory names its card
}

TEST_F(ScorecardDirTest, BadDirectoriesAndFilesAreInputErrorsAndWriteNothing) {
  fs::create_directories(dir_ / "empty");
  EXPECT_NE(MessageOf([&] { WriteScorecard({dir_ / "empty"}, std::nullopt); }).find("no suite_run.json"),
            std::string::npos);
  EXPECT_NE(MessageOf([&] { WriteScorecard({dir_ / "missing"}, std::nullopt); }).find("no such run directory"),
            std::string::npos);
  EXPECT_TRUE(fs::is_empty(dir_ / "empty"));
  EXPECT_NE(MessageOf([&] { ReadScorecard(dir_ / "empty"); }).find("no scorecard.json"),
            std::string::npos);
  std::ofstream(dir_ / "other.json") << R"({"overall": {}})";
  EXPECT_NE(MessageOf([&] { ReadScorecard(dir_ / "other.json"); }).find("not an axisbench scorecard"),
            std::string::npos);
  Json bad_run = SuiteRun();
  bad_run.erase("counts");
  const fs::path run = Run("bad", bad_run, {});
  EXPECT_NE(MessageOf([&] { WriteScorecard({run}, std::nullopt); }).find("counts"), std::string::npos);
  EXPECT_FALSE(fs::exists(run / "scorecard.json"));
  EXPECT_FALSE(fs::exists(run / "scorecard.html"));
}

TEST(CompareTest, RefusesScorecardsOfDifferentSuites) {
  const Json a = BuildScorecard(SuiteRun(), Episodes(1, 1, 1), std::nullopt, "a");
  const Json b = BuildScorecard(SuiteRun(std::string(64, 'b')), Episodes(1, 1, 1), std::nullopt, "b");
  const std::string message = MessageOf([&] { CompareScorecards(a, b); });
  EXPECT_NE(message.find("different suites"), std::string::npos) << message;
  EXPECT_NE(message.find(std::string(64, 'a')), std::string::npos) << message;
  EXPECT_NE(message.find(std::string(64, 'b')), std::string::npos) << message;
  EXPECT_NE(MessageOf([&] { LeaderboardMarkdown({a, b}); }).find("different suites"),
            std::string::npos);
}

TEST(CompareTest, PairsOnlyTheIdsBothRecorded) {
  // A: every nominal drawer episode, the first 6 succeed. B: drawer episodes 3..9 only, where
  // 3, 4 fail and 5..9 succeed; no bowl or viewpoint episode. Pairs: ids 3..9 (7).
  std::vector<Json> a_eps, b_eps;
  for (int i = 0; i < 10; ++i) a_eps.push_back(Record("nominal", "open_drawer", i, i < 6));
  for (int i = 3; i < 10; ++i) b_eps.push_back(Record("nominal", "open_drawer", i, i >= 5));
  const Json a = BuildScorecard(SuiteRun(), a_eps, std::string("A"), "a");
  const Json b = BuildScorecard(SuiteRun(), b_eps, std::string("B"), "b");
  const Json c = CompareScorecards(a, b);
  EXPECT_EQ(c["paired"], 7);
  EXPECT_EQ(c["only_a"], 3);
  EXPECT_EQ(c["only_b"], 0);
  // A on 3..9: 3, 4, 5 succeed (3/7); B: 5..9 (5/7). A only: 3, 4 (b = 2); B only: 6..9 (c = 4).
  const Json& o = c["overall"];
  EXPECT_EQ(o["n"], 7);
  EXPECT_NEAR(o["a_rate"].get<double>(), 3.0 / 7, kExact);
  EXPECT_NEAR(o["b_rate"].get<double>(), 5.0 / 7, kExact);
  EXPECT_NEAR(o["difference"].get<double>(), 2.0 / 7, kExact);
  EXPECT_EQ(o["a_only"], 2);
  EXPECT_EQ(o["b_only"], 4);
  // 2 (C(6,0) + C(6,1) + C(6,2)) / 64 = 2 * 22 / 64 = 0.6875.
  EXPECT_NEAR(o["mcnemar_p"].get<double>(), 0.6875, kExact);
  const auto [lo, hi] = TangoPairedDifference95(4, 2, 7);
  EXPECT_EQ(o["tango95"], Json::array({lo, hi}));
  EXPECT_EQ(c["axes"]["nominal"]["n"], 7);
  EXPECT_EQ(c["axes"]["viewpoint"]["n"], 0);
  EXPECT_TRUE(c["axes"]["viewpoint"]["difference"].is_null());
  EXPECT_TRUE(c["headline"]["difference"].is_null());  // viewpoint has no pair
  EXPECT_EQ(c["a"]["label"], "A");
  EXPECT_FALSE(c["b"]["ranked"].get<bool>());
  const std::string md = ComparisonMarkdown(c);
  EXPECT_NE(md.find("| overall | 7 | 42.9 | 71.4 | +28.6 |"), std::string::npos) << md;
}

TEST(LeaderboardTest, RankedRowsByHeadlineThenTheUnrankedWithTheirReason) {
  const Json low = BuildScorecard(SuiteRun(), Episodes(2, 2, 1), std::string("low"), "l");
  const Json high = BuildScorecard(SuiteRun(), Episodes(9, 9, 7), std::string("high"), "h");
  std::vector<Json> partial = Episodes(10, 10, 8);
  partial.resize(20);
  const Json best_but_incomplete = BuildScorecard(SuiteRun(), partial, std::string("partial"), "p");
  const std::string md = LeaderboardMarkdown({best_but_incomplete, low, high});
  const size_t h = md.find("| 1 | high |"), l = md.find("| 2 | low |"),
               p = md.find("| - | partial |");
  ASSERT_NE(h, std::string::npos) << md;
  ASSERT_NE(l, std::string::npos) << md;
  ASSERT_NE(p, std::string::npos) << md;
  EXPECT_LT(h, l);
  EXPECT_LT(l, p);
  EXPECT_NE(md.find("not ranked: incomplete: 20 of 28 episodes"), std::string::npos) << md;
  EXPECT_NE(md.find("90.0% [69.9, 97.2]"), std::string::npos) << md;  // high's nominal 18/20
}

}  // namespace
}  // namespace axisbench::score
