#include "axisbench/eval/report.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace axisbench::eval {
namespace {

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

}  // namespace
}  // namespace axisbench::eval
