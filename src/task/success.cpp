#include "axisbench/task/success.hpp"

#include <algorithm>
#include <cmath>

#include "axisbench/core/error.hpp"
#include "axisbench/task/placement.hpp"

namespace axisbench::task {

double DiscOverlapArea(double r1, double r2, double d) {
  if (r1 <= 0 || r2 <= 0) return 0.0;
  if (d >= r1 + r2) return 0.0;
  if (d <= std::abs(r1 - r2)) return M_PI * std::pow(std::min(r1, r2), 2);
  // Two circular segments cut by the common chord.
  const double a1 = std::acos(std::clamp((d * d + r1 * r1 - r2 * r2) / (2 * d * r1), -1.0, 1.0));
  const double a2 = std::acos(std::clamp((d * d + r2 * r2 - r1 * r1) / (2 * d * r2), -1.0, 1.0));
  return r1 * r1 * (a1 - std::sin(2 * a1) / 2) + r2 * r2 * (a2 - std::sin(2 * a2) / 2);
}

double CoveredFraction(const sim::World& world, int object, int target) {
  const sim::ObjectSpec& t = world.spec().objects[target];
  ContainerInterior interior;
  const double opening = Interior(t, &interior) ? interior.radius : FootprintRadius(t);
  const double lid = FootprintRadius(world.spec().objects[object]);
  const double d = (world.ObjectPose(object).translation().head<2>() -
                    world.ObjectPose(target).translation().head<2>())
                       .norm();
  return DiscOverlapArea(lid, opening, d) / (M_PI * opening * opening);
}

bool Success(const SuccessSpec& s, const sim::World& world) {
  return PredicateOf(s).satisfied(s, world);
}

bool Success(const TaskSpec& task, const sim::World& world) { return Success(task.success, world); }

SuccessTracker::SuccessTracker(const TaskSpec& task) : task_(&task) {}

bool SuccessTracker::Update(const sim::World& world) {
  if (!success()) {
    consecutive_ = Success(*task_, world) ? consecutive_ + 1 : 0;
    if (consecutive_ >= task_->success.hold_steps) success_step_ = steps_;
  }
  ++steps_;
  return success();
}

}  // namespace axisbench::task
