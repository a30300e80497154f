// The small suite's fingerprints match on this build, and not with another renderer setting or
// another physics end state.
#include "axisbench/suite/fingerprint.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "axisbench/render/renderer.hpp"
#include "suite/suite_fixture.hpp"

namespace axisbench::suite {
namespace {

namespace fs = std::filesystem;
using core::Json;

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

}  // namespace
}  // namespace axisbench::suite
