#pragma once
// The parameter structs of the built-in success predicates (predicate.hpp's table), one per
// type; JSON keys are the member names. Read a task's with spec.Params<LiftParams>(), build one
// with MakeSuccess("lift", LiftParams{...}). What each predicate tests: success.hpp.

#include <string>
#include <vector>

#include "axisbench/task/predicate.hpp"

namespace axisbench::task {

// contact: the gripper touches `object`.
struct ContactParams {
  std::string object;
};

// lift: `object`'s centre of mass at least `height` above its resting height.
struct LiftParams {
  std::string object;
  double height = 0.05;         // m above the resting COM height
  bool require_contact = true;  // the gripper must touch the object too
};

// place: `object`'s COM over `target`'s footprint, at rest, gripper not touching it.
struct PlaceParams {
  std::string object;
  std::string target;           // an object of the task, or an articulated object with target_link
  std::string target_link;      // on an articulated object: the link whose origin is the centre
                                // of the target disc and its top
  double target_radius = 0.05;  // on an articulated object: m, the disc's radius
  double footprint_margin = 0.0;  // m the footprint is shrunk by (> 0 stricter)
  double max_speed = 0.02;        // m/s, COM speed "at rest"
};

// joint: joint `joint` of articulated `articulated` at least `min_position`.
struct JointParams {
  std::string articulated;
  std::string joint;
  double min_position = 0.10;  // m (prismatic) or rad (revolute)
  bool released = false;       // the gripper must not touch the articulated object
};

// upright: `object`'s z axis within max_tilt_deg of vertical, at rest, released.
struct UprightParams {
  std::string object;
  double max_tilt_deg = 15.0;  // degrees between the body z axis and vertical
  double max_speed = 0.02;     // m/s
};

// inside: `object`'s COM inside container `target`'s inner volume, at rest, released.
struct InsideParams {
  std::string object;
  std::string target;             // a container: basket, pot, bowl
  double footprint_margin = 0.0;  // m the inner footprint is shrunk by
  double max_speed = 0.02;        // m/s
};

// cover: `object` (a lid) covers min_fraction of `target`'s opening, seated, released.
struct CoverParams {
  std::string object;
  std::string target;
  double min_fraction = 0.7;   // fraction of the opening's area under the lid disc
  double max_tilt_deg = 10.0;  // degrees between the lid's z axis and vertical
  double max_gap = 0.01;       // m, lid bottom at most this above (or below) the rim
  double max_speed = 0.02;     // m/s
};

// The stage predicates (tasks/stages/: where an episode got to, not whether it succeeded).

// tcp_near: the TCP within `radius` of `object`'s centre of mass, or of link `link` of
// articulated object `articulated` (exactly one of the two).
struct TcpNearParams {
  std::string object;
  std::string articulated;
  std::string link;     // with articulated: the link whose origin is the point
  double radius = 0.05;  // m
};

// grasped: both fingers within contact_distance of `object` (or of articulated object
// `articulated`, any link) and, with off_table, `object` not touching the table.
struct GraspedParams {
  std::string object;
  std::string articulated;
  bool off_table = true;  // only for an object: it must not touch the table
};

// over: `object`'s COM over `target`'s footprint (as place, but neither at rest nor released).
struct OverParams {
  std::string object;
  std::string target;             // an object of the task, or an articulated object with target_link
  std::string target_link;        // on an articulated object: the link at the disc's centre
  double target_radius = 0.05;    // on an articulated object: m, the disc's radius
  double footprint_margin = 0.0;  // m the footprint is shrunk by (> 0 stricter)
};

// released: the gripper does not touch `object`.
struct ReleasedParams {
  std::string object;
};

// all: every member predicate at once (their hold_steps unused).
struct AllParams {
  std::vector<SuccessSpec> all;
};

}  // namespace axisbench::task
