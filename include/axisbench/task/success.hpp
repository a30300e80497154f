#pragma once
// Success predicates: functions of the world state with thresholds from the task's
// SuccessSpec, each the `satisfied` of its row in the predicate table (predicate.hpp). `world`
// must have been built from `task` (MakeWorldSpec), so that the names the spec refers to exist
// in it.

#include "axisbench/sim/world.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::task {

// Whether the task's condition holds in the world's current state (one instant; see
// SuccessTracker for `hold_steps`). The built-in predicates (parameters in predicates.hpp):
// - contact: the gripper is within contact_distance of the object;
// - lift: the object's centre of mass is `height` above its resting COM height on the table
//   top (and, with require_contact, the gripper touches it);
// - place: the object's COM lies over the target's footprint (its disc, or its box's
//   rectangle, shrunk by footprint_margin; for an articulated target, the disc of
//   target_radius about target_link's origin), its COM speed is below max_speed, and the
//   gripper does not touch it;
// - joint: the articulated object's joint is at min_position or beyond (and, with released,
//   the gripper does not touch the articulated object);
// - upright: the object's body z axis is within max_tilt_deg of world +z, its COM speed is
//   below max_speed, and the gripper does not touch it;
// - inside: the object's COM lies in the target container's inner volume (ContainerInterior:
//   over its inner rectangle or disc shrunk by footprint_margin, between its floor and its rim,
//   in the container's frame), at rest, released;
// - cover: the object's disc (a lid: centre at its COM, radius FootprintRadius) covers at
//   least min_fraction of the area of the target's opening disc (its inner radius, or its
//   footprint radius if it has no interior), the object's z axis is within max_tilt_deg of
//   vertical, its bottom is within max_gap of the target's rim, at rest, released;
// - all: every predicate of `all` holds.
bool Success(const TaskSpec& task, const sim::World& world);

// The same for one predicate (a member of an `all`, say): its row's `satisfied`.
bool Success(const SuccessSpec& spec, const sim::World& world);

// Area (m^2) of the intersection of two discs of radii r1 and r2 whose centres are d apart.
double DiscOverlapArea(double r1, double r2, double d);

// Fraction of the target's opening covered by the object's disc in the world's current state
// (the cover predicate's area test; see Success).
double CoveredFraction(const sim::World& world, int object, int target);

// Success over an episode: the condition must hold for hold_steps consecutive control steps;
// once reached it stays reached (latched) for the rest of the episode.
class SuccessTracker {
 public:
  explicit SuccessTracker(const TaskSpec& task);

  // Call once after every control step; returns success().
  bool Update(const sim::World& world);

  bool success() const { return success_step_ >= 0; }
  // The number of Update calls before the one that first reported success; -1 before.
  int success_step() const { return success_step_; }
  int consecutive() const { return consecutive_; }  // current run of steps holding

 private:
  const TaskSpec* task_;
  int steps_ = 0;
  int consecutive_ = 0;
  int success_step_ = -1;
};

}  // namespace axisbench::task
