#pragma once
// Initial placements of a task's objects (one episode's draw from the training distribution),
// the task's world spec and the sim placement a draw makes.

#include <Eigen/Core>
#include <vector>

#include "axisbench/core/rng.hpp"
#include "axisbench/sim/world.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::task {

struct Placement {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // m, world xy on the table top
  double yaw = 0.0;                              // rad about +z
  int region = -1;  // index into the thing's Spawn::regions it was drawn from; -1 = default
};

struct InitialPlacement {
  std::vector<Placement> objects;      // one per TaskSpec::objects, same order
  std::vector<Placement> articulated;  // one per TaskSpec::articulated, same order
};

// Draws every object and articulated object from its spawn regions: a region uniformly, then
// xy uniformly inside it and yaw uniformly in its range. Things without regions take their
// default. Draws again (the whole placement) until all footprints are at least
// task.spawn_clearance apart; throws InputError naming the task if that keeps failing.
// Deterministic: the result depends on the task and the generator's state only.
InitialPlacement SampleInitialPlacement(const TaskSpec& task, core::Rng& rng);

// Every thing at its default, or at its first region's centre (and mid yaw) if it has none.
InitialPlacement DefaultPlacement(const TaskSpec& task);

// Radius (m) of the disc about an object's xy that holds its footprint on the table (a pot's
// handles included).
double FootprintRadius(const sim::ObjectSpec& object);

// Height (m) of an upright object from its lowest to its highest point.
double ObjectHeight(const sim::ObjectSpec& object);

// The inner volume of a container (basket, pot, bowl) in its body frame, measured from its
// lowest point: a rectangle (basket) or a disc (pot, bowl) from the floor's top up to the rim.
struct ContainerInterior {
  bool rectangular = false;
  Eigen::Vector2d half_extent = Eigen::Vector2d::Zero();  // m, rectangle half sides (basket)
  double radius = 0.0;                                    // m, disc (pot, bowl)
  double floor = 0.0;                                     // m, floor top above the bottom
  double rim = 0.0;                                       // m, rim above the bottom
};
// Whether `object` has an inner volume (basket, pot, bowl); fills `out` if so.
bool Interior(const sim::ObjectSpec& object, ContainerInterior* out);

// The spec of the task's world model: robot, table, objects and articulated objects, no
// per-episode poses (those are SimPlacement's).
sim::WorldSpec MakeWorldSpec(const TaskSpec& task);

// Where `placement` puts the task's things, as the world takes it. Throws InputError if the
// placement does not match the task (wrong counts).
sim::Placement SimPlacement(const TaskSpec& task, const InitialPlacement& placement);

}  // namespace axisbench::task
