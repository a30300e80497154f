#pragma once
// The scripted expert: a phase machine that reads privileged world state (object and handle
// poses, the TCP) and emits one 7-float action per control step, so its demonstrations take
// exactly the path a policy's actions take (World::Step).

#include <cstdint>
#include <string>
#include <vector>

#include "axisbench/core/rng.hpp"
#include "axisbench/sim/world.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::task {

// One episode's expert. What it does follows from the task's success predicate: its row's
// expert hook (predicate.hpp) names a plan and its roles (ExpertRoleOf); a kStages predicate
// (`all`) is a sequence of stages, one per member in order, each run by its plan:
// - kGraspAndHold (contact, lift): approach -> descend -> close -> lift -> hold;
// - kPickAndPlace (place, inside, cover): approach -> descend -> close -> lift -> carry ->
//                   lower -> release -> retreat -> (next stage or) finished;
// - kJoint (drawer): approach (above the handle) -> descend (fingers around the handle) ->
//                   close -> pull (along the handle link's +x) -> hold;
// - kJoint with turn_deg != 0 (knob): approach -> descend -> close -> turn (the TCP about the
//                   handle link's z axis) -> release -> retreat -> (next stage or) finished.
// - kTipUpright (upright, a pot lying on its side): approach (above the handle nearer the
//                   robot) -> descend -> close (fingers across the handle) -> turn (tip the
//                   pot up about its bottom edge on the table, the TCP on the arc and turning
//                   with it, until
//                   its axis is vertical) -> release -> retreat (back along the tool axis) ->
//                   (next stage or) finished. Only pots (with handles) have this plan.
// Each motion phase servoes the commanded TCP target toward a waypoint in straight lines of at
// most max_step (fine_step near objects) per step, holding the stage's orientation (turned
// about z first with align_yaw, at most kMaxRotationStep per step), and ends when target and
// measured TCP are within reach_tolerance of it (or the target is and settle_steps have
// passed). Waypoints before the grasp follow the object's current pose; the place waypoints
// keep the object-in-hand offset measured at the end of the lift. A stage `into_container`
// (inside) lowers the object onto the container's floor; several into one container use equal
// slots along the container's longer side, in stage order. The fingers stay at pregrasp_opening
// until closing, and the close ramps the command to closed over close_steps. A phase that
// takes more than max_phase_steps ends the expert as failed.
// With noise_std / rotation_noise_std > 0, Gaussian noise from the seeded generator is added to
// every action's translation / rotation components; the plan itself is noise-free and the
// next action undoes the previous step's noise.
class Expert {
 public:
  enum class Phase {
    kApproach,
    kDescend,
    kClose,
    kLift,
    kCarry,
    kLower,
    kRelease,
    kRetreat,
    kPull,
    kTurn,
    kHold,      // done, gripper closed, holding still (contact, lift, joint tasks)
    kFinished,  // done, gripper open, holding still (place tasks)
    kFailed,    // done: a phase ran out of steps; gripper open, holding still
  };

  // `task` must outlive the expert. The same (task, seed, world states) give the same actions.
  // Throws InputError (naming the task's source) for a predicate it has no plan for.
  Expert(const TaskSpec& task, uint64_t seed);

  // The action for the world's current state; advances the phase machine. Call once per
  // control step, then World::Step with the result.
  sim::Action Act(const sim::World& world);

  bool done() const;  // in kHold, kFinished or kFailed
  bool failed() const { return phase_ == Phase::kFailed; }
  Phase phase() const { return phase_; }
  int steps() const { return steps_; }  // Act calls so far
  int stage() const { return stage_; }  // index of the current stage (member of an `all`)
  // One line per phase change: "step 12: descend -> close, TCP at (0.512, 0.100, 0.028)".
  const std::vector<std::string>& log() const { return log_; }

  static const char* PhaseName(Phase phase);

 private:
  struct Goal {
    Eigen::Vector3d p_W;  // TCP waypoint, m
    double step;          // m per control step
    double gripper;       // command in [-1, 1]
  };
  const ExpertRole& Role() const { return roles_[stage_]; }
  void AlignYaw(const sim::World& world);
  Goal CurrentGoal(const sim::World& world) const;
  core::Pose GraspFrame(const sim::World& world) const;  // object body frame or handle link
  Eigen::Vector3d GraspPoint(const sim::World& world) const;
  void Enter(Phase next, const sim::World& world);
  bool Reached(const sim::World& world, const Goal& goal);
  Phase NextAfter(Phase phase) const;

  const TaskSpec* task_;
  std::vector<ExpertRole> roles_;  // one per stage: the predicate, or the members of its `all`
  int stage_ = 0;
  core::Rng rng_;
  Phase phase_ = Phase::kApproach;
  int steps_ = 0;
  int phase_steps_ = 0;    // steps spent in the current phase
  int settled_steps_ = 0;  // steps the commanded target has sat on the waypoint
  bool started_ = false;
  Eigen::Matrix3d R_W_hold_ = Eigen::Matrix3d::Identity();         // TCP orientation to hold
  Eigen::Vector3d p_W_nominal_ = Eigen::Vector3d::Zero();          // noise-free commanded TCP, m
  Eigen::Vector3d p_W_grasp_ = Eigen::Vector3d::Zero();            // TCP waypoint where it closed
  Eigen::Vector3d p_W_hold_ = Eigen::Vector3d::Zero();             // waypoint of hold/finish phases
  Eigen::Vector3d p_W_place_ = Eigen::Vector3d::Zero();            // TCP waypoint at release
  Eigen::Vector3d pull_axis_W_ = Eigen::Vector3d::UnitX();         // handle +x at the grasp
  // Turning: the TCP turns by turn_total_ about the line through turn_pivot_W_ along
  // turn_axis_W_ (the knob's axis through the TCP, or a lying pot's bottom edge on the table),
  // from the pose it had when the turn began.
  Eigen::Vector3d turn_axis_W_ = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d turn_pivot_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d turn_start_W_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_W_turn_start_ = Eigen::Matrix3d::Identity();
  double turn_total_ = 0.0;  // rad
  double turned_ = 0.0;      // rad turned so far
  double pregrasp_command_ = -1.0;                                 // gripper command before closing
  Eigen::Vector2d tcp_minus_object_xy_ = Eigen::Vector2d::Zero();  // held object offset, m
  double tcp_above_object_bottom_ = 0.0;                           // held object, m
  std::vector<std::string> log_;
};

}  // namespace axisbench::task
