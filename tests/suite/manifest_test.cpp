// The small suite frozen: what its manifest holds (explicit poses, azimuths, calibration
// errors, seeds hashed from each line, positions beyond the training regions), that a frozen
// suite is never rewritten and that an edit is caught.
#include "axisbench/suite/manifest.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>

#include "axisbench/core/resources.hpp"
#include "axisbench/task/placement.hpp"
#include "common/errors.hpp"
#include "suite/suite_fixture.hpp"

namespace axisbench::suite {
namespace {

namespace fs = std::filesystem;
using core::Json;
using testing::MessageOf;

constexpr double kAngleTolerance = 1e-9;  // rad/deg: exact values written and read back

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

}  // namespace
}  // namespace axisbench::suite
