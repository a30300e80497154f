// `bench render`'s measurement: the real Observer on the benchmark scene. Counts and shapes of
// the result only: timings are not asserted.
#include "axisbench/bench/observation.hpp"

#include <gtest/gtest.h>

#include "axisbench/core/error.hpp"
#include "axisbench/cue/cue_spec.hpp"
#include "axisbench/sim/bench_physics.hpp"
#include "axisbench/sim/world.hpp"

namespace axisbench::bench {
namespace {

ObservationBenchOptions Small() {
  ObservationBenchOptions o;
  o.width = o.height = 32;
  o.frames = 3;
  o.timing = {.warmup_observations = 1, .observations = 4, .repeats = 2};
  return o;
}

TEST(BenchObservationsTest, ObservesBothViewsOfTheBenchScene) {
  const ObservationBenchResult r = BenchObservations(Small());
  EXPECT_EQ(r.render.views, 2);
  EXPECT_EQ(r.render.observations, 4);
  EXPECT_EQ(r.render.repeat_observations_per_s.size(), 2u);
  EXPECT_GT(r.render.observations_per_s, 0.0);
  EXPECT_DOUBLE_EQ(r.render.renders_per_s, 2 * r.render.observations_per_s);
  EXPECT_GT(r.render.triangles, 0u);
  EXPECT_FALSE(r.device.empty());
  const sim::WorldModel model(sim::BenchScene());
  EXPECT_EQ(r.shapes, static_cast<int>(model.VisualModel().shapes.size()));
}

TEST(BenchObservationsTest, EveryCueTypeRunsThroughTheObserver) {
  ObservationBenchOptions o = Small();
  o.cues = cue::SelectCues(cue::BuiltinCueNames(), {});  // depth for the reticle, history for trace
  EXPECT_GT(BenchObservations(o).render.observations_per_s, 0.0);
}

TEST(BenchObservationsTest, BadOptionsAreInputErrors) {
  ObservationBenchOptions o = Small();
  o.frames = 0;
  EXPECT_THROW(BenchObservations(o), InputError);
  o = Small();
  o.timing.repeats = 0;
  EXPECT_THROW(BenchObservations(o), InputError);
}

}  // namespace
}  // namespace axisbench::bench
