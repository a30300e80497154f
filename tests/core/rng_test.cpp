#include "axisbench/core/rng.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace axisbench::core {
namespace {

TEST(RngTest, SameSeedSameSequence) {
  Rng a(42), b(42), c(43);
  bool differs_from_other_seed = false;
  for (int i = 0; i < 1000; ++i) {
    const uint64_t x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    differs_from_other_seed |= x != c.NextU64();
  }
  EXPECT_TRUE(differs_from_other_seed);
}

TEST(RngTest, EpisodeStreamsDependOnSeedAndIndexOnly) {
  Rng a = Rng::ForEpisode(7, 3), b = Rng::ForEpisode(7, 3);
  Rng c = Rng::ForEpisode(7, 4), d = Rng::ForEpisode(8, 3);
  const uint64_t x = a.NextU64();
  EXPECT_EQ(x, b.NextU64());
  EXPECT_NE(x, c.NextU64());
  EXPECT_NE(x, d.NextU64());
}

TEST(RngTest, MomentsOfDistributions) {
  constexpr int kN = 200000;
  constexpr double kMomentTol = 0.01;  // ~4 standard errors at this sample size
  Rng rng(1);
  double sum_u = 0, sum_n = 0, sum_n2 = 0;
  int lo = 0, hi = 0;
  for (int i = 0; i < kN; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum_u += u;
    const double n = rng.Normal();
    sum_n += n;
    sum_n2 += n * n;
    const int k = rng.UniformInt(-2, 2);
    ASSERT_GE(k, -2);
    ASSERT_LE(k, 2);
    lo += k == -2;
    hi += k == 2;
  }
  EXPECT_NEAR(sum_u / kN, 0.5, kMomentTol);
  EXPECT_NEAR(sum_n / kN, 0.0, kMomentTol);
  EXPECT_NEAR(sum_n2 / kN, 1.0, 2 * kMomentTol);
  EXPECT_NEAR(static_cast<double>(lo) / kN, 0.2, kMomentTol);
  EXPECT_NEAR(static_cast<double>(hi) / kN, 0.2, kMomentTol);
  EXPECT_NEAR(rng.UnitVector().norm(), 1.0, 1e-12);
}

}  // namespace
}  // namespace axisbench::core
