#pragma once
// Task specification: what is on the table, where it spawns (the training distribution), the
// cameras, the episode limits, the success predicate and the scripted expert's parameters.
// A TaskSpec is loaded once and never changes; everything per episode (placement, world,
// expert state) lives elsewhere. tasks/README.md documents every JSON key.
//
// Frames and units: world frame = robot base frame (z up, +x toward the table's far edge),
// metres, seconds, kilograms. Angles in the JSON are degrees where the key ends in `_deg`;
// the structs keep the JSON's units so that TaskToJson(LoadTask(f)) reproduces f's values.

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "axisbench/core/fields.hpp"
#include "axisbench/core/json.hpp"
#include "axisbench/cue/cue_spec.hpp"
#include "axisbench/sim/world.hpp"
#include "axisbench/task/predicate.hpp"

namespace axisbench::task {

// The loader's bound on step counts (values above are typos, not experiments).
inline constexpr int kMaxTaskSteps = 100000;  // control steps

// A rectangle of the table top an object may spawn in, with a yaw range.
struct SpawnRegion {
  std::string name;
  Eigen::Vector2d center = Eigen::Vector2d(0.5, 0.0);  // m, world xy
  Eigen::Vector2d extent = Eigen::Vector2d::Zero();    // m, full width along world x and y
  Eigen::Vector2d yaw_deg = Eigen::Vector2d::Zero();   // [min, max] yaw about +z, degrees
};

// Where a placeable thing (object or articulated object) starts an episode. With regions, a
// region is drawn uniformly and then a point uniformly inside it (the training distribution);
// `default_xy` / `default_yaw_deg` hold it fixed when a sweep moves another object, and place
// it when it has no regions. At least one of the two must be given.
struct Spawn {
  std::vector<SpawnRegion> regions;
  std::optional<Eigen::Vector2d> default_xy;  // m, world xy
  double default_yaw_deg = 0.0;
};

struct TaskObject {
  // Shape, size, mass, friction, colour and `fixed`; its xy/yaw are ignored here (placement
  // comes from `spawn`, see MakeWorldSpec).
  sim::ObjectSpec spec;
  Spawn spawn;
};

struct TaskArticulated {
  // Name, URDF (resolved through core::ResolveResource), z, friction, joint friction; xy/yaw
  // come from `spawn`.
  sim::ArticulatedSpec spec;
  Spawn spawn;
  double footprint_radius = 0.0;  // m, radius of a disc about its xy kept clear of other things
};

// Intrinsics of a camera: either a vertical field of view (square pixels, principal point at
// the image centre) or explicit fx, fy, cx, cy in pixels (OpenCV pixel-centre convention).
struct CameraIntrinsicsSpec {
  std::optional<double> fov_deg = 60.0;  // vertical field of view over the full image height
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // used when fov_deg is empty
  int width = 256;                                // pixels
  int height = 256;                               // pixels
};

// The front (agent-view) camera on a sphere around `target` looking at it (core::OrbitCamera:
// azimuth 0 on the +x side, i.e. the table's far side facing the robot; positive elevation up).
struct FrontCameraSpec {
  Eigen::Vector3d target = Eigen::Vector3d(0.5, 0.0, 0.0);  // m, world
  double distance = 1.2;                                    // m
  double azimuth_deg = 0.0;
  double elevation_deg = 40.0;
  CameraIntrinsicsSpec intrinsics;
};

// The wrist (eye-in-hand) camera: the robot URDF link `link` (OpenCV optical convention).
struct WristCameraSpec {
  std::string link = "wrist_camera";
  CameraIntrinsicsSpec intrinsics = {.fov_deg = 80.0};
};

struct CameraSpecs {
  FrontCameraSpec front;
  WristCameraSpec wrist;
};

// Scripted expert parameters (expert.hpp). Heights are of the tool-centre point (TCP).
struct ExpertSpec {
  double approach_height = 0.10;     // m above the grasp point before descending
  double grasp_height_offset = 0.0;  // m, grasp TCP height relative to the object's COM
  // One offset per stage (member of an `all`) instead; empty = grasp_height_offset for all.
  std::vector<double> stage_grasp_height_offsets;
  double lift_height = 0.15;      // m the TCP rises after closing
  double carry_height = 0.10;     // m, held object's bottom above the target's top in transit
  double place_clearance = 0.01;  // m, held object's bottom above the target's top at release
  double retreat_height = 0.10;   // m the TCP rises after releasing
  double pull_distance = 0.15;    // m the TCP moves along the handle's +x (drawer)
  // Joint tasks: with turn_deg != 0 the expert turns the TCP about the handle link's z axis
  // (the knob's joint axis) by turn_deg, turn_step_deg per step, then releases and retreats,
  // instead of pulling.
  double turn_deg = 0.0;
  double turn_step_deg = 5.0;
  std::string handle_link = "handle";  // articulated link whose origin is the grasp point
  // Turn the TCP about world z at the start so that the fingers close along the grasp frame's
  // y axis (the object's body frame, or the handle link); false keeps the home orientation.
  bool align_yaw = false;
  double max_step = 0.02;          // m per control step for free-space moves
  double fine_step = 0.01;         // m per control step near objects (descend, lower, pull)
  double reach_tolerance = 0.003;  // m, a waypoint is reached within this
  // Finger opening (m, between the pads) while approaching and descending; 0 = fully open.
  // Closing ramps the command from it to fully closed over close_steps, so the fingers meet
  // the object slowly (a fast finger can pass through a thin wall within one physics step).
  double pregrasp_opening = 0.0;
  int close_steps = 8;              // control steps to close the gripper
  int release_steps = 6;            // control steps to open it
  int settle_steps = 10;            // steps a reached target may wait for the measured TCP
  int max_phase_steps = 120;        // a phase taking longer ends the expert (a failure)
  double noise_std = 0.0;           // m, Gaussian noise per translation component
  double rotation_noise_std = 0.0;  // rad, Gaussian noise per rotation component
};

struct TaskSpec {
  std::string name;
  std::string instruction;  // the prompt sent to the policy
  std::vector<TaskObject> objects;
  std::vector<TaskArticulated> articulated;
  double spawn_clearance = 0.02;  // m, least gap between the footprints of spawned things
  CameraSpecs cameras;
  sim::PhysicsConfig physics;  // control_hz, physics_hz, solver iterations, gravity
  int max_steps = 200;         // control steps per episode
  SuccessSpec success;         // a predicate of the table in predicate.hpp
  ExpertSpec expert;
  // The cues recorded and sent by default, and the definitions `--cues NAME` finds first
  // (cue_spec.hpp); JSON key `cues`, default [axis_cue].
  std::vector<cue::CueSpec> cues = cue::DefaultCues();
  std::filesystem::path source;  // the file it was loaded from (empty if built in code)

  // Index of the object named `name`, or -1.
  int ObjectIndex(const std::string& name) const;
  // Index of the articulated object named `name`, or -1.
  int ArticulatedIndex(const std::string& name) const;
};

// Reads and validates a task file. Relative paths resolve through core::ResolveResource.
// Throws InputError naming the file and the key path (e.g. "objects[1].size[0]") for unknown
// keys, wrong types, out-of-range values, unknown object references, empty spawn regions and
// duplicate names.
TaskSpec LoadTask(const std::filesystem::path& path);

// Parses a task from JSON already in memory; `source` names it in error messages.
TaskSpec ParseTask(const core::Json& json, const std::string& source);

// The task as JSON, in the layout LoadTask reads (all fields written, defaults included).
core::Json TaskToJson(const TaskSpec& task);

// Checks a task built (or changed) in code with the loader's rules: ranges, names, object
// references, the predicate's own checks. Throws InputError "<source or task 'name'>: <key
// path>: <what>", in the words LoadTask uses.
void ValidateTask(const TaskSpec& task);

// The one field list of a task file (core/fields.hpp): ParseTask, TaskToJson and ValidateTask
// derive from it; tasks/README.md documents its keys.
const core::FieldList<TaskSpec>& TaskFields();
// The `expert` object's list (a part of TaskFields).
const core::FieldList<ExpertSpec>& ExpertFields();

}  // namespace axisbench::task
