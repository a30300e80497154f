#include "axisbench/render/bench.hpp"

#include <gtest/gtest.h>

#include "axisbench/core/error.hpp"
#include "render/render_fixture.hpp"

namespace axisbench::render {
namespace {

TEST(SyntheticSceneTest, HasAboutFortyShapesAndTwoViewsSeeingTheTcp) {
  const SyntheticScene scene = MakeSyntheticBenchScene(8, 128, 96);
  EXPECT_GE(scene.model.shapes.size(), 35u);
  EXPECT_LE(scene.model.shapes.size(), 45u);
  ASSERT_EQ(scene.stream.size(), 8u);
  for (const BenchObservation& o : scene.stream) {
    EXPECT_EQ(o.frame.X_WS.size(), scene.model.shapes.size());
    ASSERT_EQ(o.cameras.size(), 2u);
    for (const core::Camera& c : o.cameras) {
      EXPECT_EQ(c.intrinsics.width, 128);
      EXPECT_EQ(c.intrinsics.height, 96);
      const auto uv = c.Project(o.p_W_tcp);
      ASSERT_TRUE(uv.has_value());
      EXPECT_GE(uv->minCoeff(), 0.0);
      EXPECT_LT(uv->x(), 128.0);
      EXPECT_LT(uv->y(), 96.0);
    }
  }
}

// Counts and shapes of the result only: timings are not asserted.
TEST(BenchRenderViewsTest, RendersEveryObservationAndReportsRates) {
  const SyntheticScene scene = MakeSyntheticBenchScene(4, 64, 64);
  Renderer renderer(testing::SharedContext(), scene.model);
  const RenderBenchOptions options{.warmup_observations = 2, .observations = 5, .repeats = 3};
  int calls = 0;
  const RenderBenchResult r =
      BenchRenderViews(renderer, scene.stream, options,
                       [&](const BenchObservation&, std::span<const RenderOutput> views) {
                         ++calls;
                         ASSERT_EQ(views.size(), 2u);
                         EXPECT_EQ(views[0].rgb.width, 64);
                       });
  EXPECT_EQ(calls, 2 + 5 * 3);
  EXPECT_EQ(r.views, 2);
  EXPECT_EQ(r.repeat_observations_per_s.size(), 3u);
  EXPECT_GT(r.observations_per_s, 0.0);
  EXPECT_DOUBLE_EQ(r.renders_per_s, 2 * r.observations_per_s);
  EXPECT_EQ(r.triangles, renderer.num_triangles());
  EXPECT_THROW(BenchRenderViews(renderer, {}, options), InputError);
}

}  // namespace
}  // namespace axisbench::render
