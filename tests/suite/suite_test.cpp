// A small suite frozen into a temporary directory: what its manifest holds (explicit poses,
// azimuths, calibration errors, seeds hashed from each line, positions beyond the training
// regions), that a frozen suite is never rewritten and an edit is caught, that the fingerprints
// match on this build and not with another renderer setting or another physics end state, and
// that a run directory holds one run at a time.
#include "axisbench/suite/suite.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "axisbench/core/resources.hpp"
#include "axisbench/task/placement.hpp"
#include "common/errors.hpp"

namespace axisbench::suite {

using rollout::RunLock;
namespace {

namespace fs = std::filesystem;
using core::Json;
using testing::MessageOf;

constexpr double kAngleTolerance = 1e-9;  // rad/deg: exact values written and read back

Json SmallSuite() {
  return Json::parse(R"({
    "name": "small", "description": "a test suite", "seed": 7,
    "protocol": {"control_hz": 10, "image_size": [256, 256], "views": ["front", "wrist"],
                 "cues": ["axis_cue"], "cameras": true, "replan_steps": 4,
                 "max_steps": {"pick_up_bowl": 30, "open_drawer": 30}},
    "axes": {
      "viewpoint": {"tasks": ["pick_up_bowl"], "azimuth_offsets_deg": [-40, 40], "episodes": 2},
      "nominal": {"tasks": ["pick_up_bowl", "open_drawer"], "episodes": 3},
      "position": {"tasks": ["pick_up_bowl"], "episodes": 4, "workspace_center": [0.5, 0.0],
                   "workspace_extent": [0.5, 0.7], "region_margin": 0.03},
      "calibration": {"tasks": ["pick_up_bowl"], "episodes": 2,
                      "levels": [{"rotation_deg": 6, "translation_cm": 3},
                                 {"focal_pct": 10, "principal_px": 10}]}},
    "aggregation": {"headline": "mean_of_axes",
                    "axes": ["nominal", "position", "viewpoint", "calibration"],
                    "underpowered_halfwidth": 0.1}})");
}

class SuiteTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("axisbench_suite_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    file_ = dir_ / "small.json";
    Write(file_, SmallSuite().dump(2));
  }
  void TearDown() override { fs::remove_all(dir_); }
  static void Write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  static std::string Read(const fs::path& p) {
    std::ifstream in(p);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  fs::path dir_, file_;
};

TEST_F(SuiteTest, ManifestWritesEveryEpisodeOutExplicitly) {
  const FrozenSuite s = FreezeSuite(LoadSuiteSpec(file_));
  // 2 x 3 nominal + 4 position + 2 azimuths x 2 + 2 levels x 2, in the fixed axis order.
  ASSERT_EQ(s.episodes.size(), 6u + 4u + 4u + 4u);
  EXPECT_EQ(s.episodes.front().axis, "nominal");
  EXPECT_EQ(s.episodes.back().axis, "calibration");
  std::set<std::string> ids;
  const task::TaskSpec bowl = task::LoadTask(core::ResolveResource("tasks/pick_up_bowl.json"));
  for (const auto& e : s.episodes) {
    EXPECT_TRUE(ids.insert(e.id).second) << e.id;
    EXPECT_EQ(e.max_steps, 30);
    EXPECT_EQ(e.replan_steps, 4);
    EXPECT_EQ(e.robot_start.size(), 6u);
    EXPECT_EQ(e.seed.size(), 16u);
    if (e.axis == "position") {
      // Beyond every training region by the margin, inside the workspace box.
      const Eigen::Vector2d xy = e.setup.placement.objects[0].xy;
      for (const auto& r : bowl.objects[0].spawn.regions) {
        const Eigen::Vector2d d = ((xy - r.center).cwiseAbs() - r.extent / 2).cwiseMax(0.0);
        EXPECT_GE(d.norm(), 0.03 - 1e-12) << e.id << " lies in or near region " << r.name;
      }
      EXPECT_LE(std::abs(xy.x() - 0.5), 0.25);
      EXPECT_LE(std::abs(xy.y()), 0.35);
      EXPECT_EQ(e.setup.placement.objects[0].region, -1);
    } else {
      EXPECT_GE(e.setup.placement.objects.empty() ? e.setup.placement.articulated[0].region
                                                  : e.setup.placement.objects[0].region,
                0)
          << e.id << ": drawn from a training region";
    }
    if (e.axis == "viewpoint") {
      EXPECT_NEAR(std::abs(e.setup.azimuth_offset_deg), 40.0, kAngleTolerance);
    } else {
      EXPECT_EQ(e.setup.azimuth_offset_deg, 0.0);
    }
    if (e.axis == "calibration") {
      // The level's magnitudes exactly; explicit unit directions.
      const auto& f = e.setup.camera_errors.front;
      EXPECT_EQ(f.rotation_deg, e.level.rotation_deg);
      EXPECT_EQ(std::abs(f.focal_pct), e.level.focal_pct);
      EXPECT_NEAR(f.rotation_axis.norm(), 1.0, 1e-12);
      EXPECT_FALSE(e.level.is_zero());
    } else {
      EXPECT_TRUE(e.setup.camera_errors.front.is_zero());
      EXPECT_TRUE(e.line["calibration"].is_null());
    }
  }
  // The two viewpoint azimuths take two episodes each.
  int left = 0;
  for (const auto& e : s.episodes) left += e.axis == "viewpoint" && e.setup.azimuth_offset_deg < 0;
  EXPECT_EQ(left, 2);
  // What was frozen is what loads, to the bit, and the identity is the same.
  const FrozenSuite again = LoadFrozenSuite(file_);
  ASSERT_EQ(again.episodes.size(), s.episodes.size());
  EXPECT_EQ(again.sha256, s.sha256);
  for (size_t i = 0; i < s.episodes.size(); ++i) {
    EXPECT_EQ(again.episodes[i].line, s.episodes[i].line);
    EXPECT_EQ(again.episodes[i].setup.placement.objects.size(),
              s.episodes[i].setup.placement.objects.size());
  }
}

TEST_F(SuiteTest, AFrozenSuiteIsNeverRewrittenAndEditsAreCaught) {
  FreezeSuite(LoadSuiteSpec(file_));
  EXPECT_NE(MessageOf([&] { FreezeSuite(LoadSuiteSpec(file_)); }).find("never rewritten"),
            std::string::npos);
  const fs::path manifest = dir_ / "small.episodes.jsonl";
  const std::string original = Read(manifest);
  // One coordinate changed: the manifest's hash no longer matches.
  std::string edited = original;
  const size_t at = edited.find("\"xy\":[0.") + 8;
  edited[at] = edited[at] == '1' ? '2' : '1';
  Write(manifest, edited);
  EXPECT_NE(MessageOf([&] { LoadFrozenSuite(file_); }).find("was the manifest edited?"),
            std::string::npos);
  Write(manifest, original);
  EXPECT_NO_THROW(LoadFrozenSuite(file_));
  // The suite file changed (a constant): not the suite that was frozen.
  Json spec = SmallSuite();
  spec["protocol"]["replan_steps"] = 8;
  Write(file_, spec.dump(2));
  EXPECT_NE(MessageOf([&] { LoadFrozenSuite(file_); }).find("was the suite file edited?"),
            std::string::npos);
}

TEST_F(SuiteTest, BadSuiteFilesAreNamed) {
  Json spec = SmallSuite();
  spec["axes"]["lighting"] = {{"tasks", {"pick_up_bowl"}}, {"episodes", 1}};
  Write(file_, spec.dump());
  EXPECT_NE(MessageOf([&] { LoadSuiteSpec(file_); }).find("axes.lighting: unknown axis"),
            std::string::npos);
  spec = SmallSuite();
  spec["axes"]["nominal"]["tasks"] = {"pick_up_teapot"};
  Write(file_, spec.dump());
  EXPECT_NE(MessageOf([&] { LoadSuiteSpec(file_); }).find("unknown task \"pick_up_teapot\""),
            std::string::npos);
  spec = SmallSuite();
  spec["protocol"]["image_size"] = {128, 128};
  Write(file_, spec.dump());
  EXPECT_NE(MessageOf([&] { FreezeSuite(LoadSuiteSpec(file_)); }).find("image_size"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "small.episodes.jsonl"));
  EXPECT_NE(MessageOf([&] { LoadFrozenSuite(dir_ / "missing.json"); }).find("no such suite file"),
            std::string::npos);
}

TEST_F(SuiteTest, FingerprintsMatchHereAndNotWithAnotherRendererOrPhysics) {
  FreezeSuite(LoadSuiteSpec(file_));
  const FrozenSuite s = LoadFrozenSuite(file_);
  const FingerprintCheck same = CheckFingerprints(s);
  EXPECT_TRUE(same.mismatches.empty()) << same.mismatches.front();
  for (const auto& d : same.details["render"]) EXPECT_EQ(d["mean_abs_diff"].get<double>(), 0.0);
  for (const auto& d : same.details["physics"]) EXPECT_EQ(d["max_abs_diff"].get<double>(), 0.0);

  // A renderer setting changed (4x multisampling smooths every edge): every reference frame is
  // reported, by id and view.
  render::RendererOptions msaa;
  msaa.msaa_samples = 4;
  const FingerprintCheck other = CheckFingerprints(s, msaa);
  ASSERT_FALSE(other.mismatches.empty());
  EXPECT_NE(other.mismatches.front().find("render fingerprint: nominal/pick_up_bowl/0000 front"),
            std::string::npos)
      << other.mismatches.front();

  // Another physics end state (a state entry moved by 1 mm): the task is named.
  Json frozen = core::ReadJsonFile(dir_ / "small.frozen.json");
  frozen["fingerprint"]["physics"][0]["state"][3] =
      frozen["fingerprint"]["physics"][0]["state"][3].get<double>() + 1e-3;
  core::WriteJsonFile(dir_ / "small.frozen.json", frozen);
  const FingerprintCheck moved = CheckFingerprints(LoadFrozenSuite(file_));
  ASSERT_EQ(moved.mismatches.size(), 1u);
  EXPECT_NE(moved.mismatches[0].find("physics fingerprint: pick_up_bowl's replayed state"),
            std::string::npos)
      << moved.mismatches[0];
}

TEST_F(SuiteTest, ARunDirectoryHoldsOneRunAtATime) {
  const fs::path out = dir_ / "run";
  {
    const RunLock first(out);
    const std::string message = MessageOf([&] { RunLock second(out); });
    EXPECT_NE(message.find("another run is writing there (pid " + std::to_string(::getpid()) + ")"),
              std::string::npos)
        << message;
  }
  EXPECT_NO_THROW(RunLock again(out));  // released with its holder
}

}  // namespace
}  // namespace axisbench::suite
