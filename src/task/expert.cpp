#include "axisbench/task/expert.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "axisbench/core/error.hpp"
#include "axisbench/core/se3.hpp"
#include "axisbench/task/success.hpp"

namespace axisbench::task {
namespace {

constexpr double kOpen = -1.0, kClosed = 1.0;  // gripper commands
// Phase changes one Act may chain (a waypoint already reached when its phase begins).
constexpr int kMaxPhaseChangesPerStep = 4;
// The measured TCP counts as at a waypoint within reach_tolerance plus this many standard
// deviations of the action noise's norm.
constexpr double kNoiseSigmas = 3.0;

// Height of an upright object from its lowest to its highest point, m.
double ObjectHeight(const sim::ObjectSpec& o) {
  return o.shape == sim::ObjectShape::kSphere ? 2 * o.size.x() : o.size.z();
}

Eigen::Vector3d Clipped(const Eigen::Vector3d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Eigen::Vector3d(v * (max_norm / n)) : v;
}

// The gripper command whose finger target gives `opening` (m) between the pads: World::Step
// maps the command g linearly onto the master finger joint, q = lower + (upper - lower)(1 - g)/2,
// and the follower mirrors it, so the opening is 2 q.
double GripperCommandFor(const sim::World& world, double opening) {
  const sim::RobotModel& model = world.robot_model();
  const sim::Joint& finger = model.joints[model.JointIndex(world.spec().control.finger_joint)];
  const double q = 0.5 * opening;
  return std::clamp(1.0 - 2.0 * (q - finger.lower) / (finger.upper - finger.lower), kOpen, kClosed);
}

}  // namespace

const char* Expert::PhaseName(Phase phase) {
  switch (phase) {
    case Phase::kApproach:
      return "approach";
    case Phase::kDescend:
      return "descend";
    case Phase::kClose:
      return "close";
    case Phase::kLift:
      return "lift";
    case Phase::kCarry:
      return "carry";
    case Phase::kLower:
      return "lower";
    case Phase::kRelease:
      return "release";
    case Phase::kRetreat:
      return "retreat";
    case Phase::kPull:
      return "pull";
    case Phase::kHold:
      return "hold";
    case Phase::kFinished:
      return "finished";
    case Phase::kFailed:
      return "failed";
  }
  return "?";
}

Expert::Expert(const TaskSpec& task, uint64_t seed) : task_(&task), rng_(seed) {}

bool Expert::done() const {
  return phase_ == Phase::kHold || phase_ == Phase::kFinished || phase_ == Phase::kFailed;
}

core::Pose Expert::GraspFrame(const sim::World& world) const {
  const SuccessSpec& s = task_->success;
  if (s.type == SuccessSpec::Type::kJoint) {
    return world.ArticulatedLinkPose(world.ArticulatedIndex(s.articulated),
                                     task_->expert.handle_link);
  }
  return world.ObjectPose(world.ObjectIndex(s.object));
}

Eigen::Vector3d Expert::GraspPoint(const sim::World& world) const {
  return GraspFrame(world).translation() + Eigen::Vector3d(0, 0, task_->expert.grasp_height_offset);
}

Expert::Phase Expert::NextAfter(Phase phase) const {
  const SuccessSpec::Type type = task_->success.type;
  switch (phase) {
    case Phase::kApproach:
      return Phase::kDescend;
    case Phase::kDescend:
      return Phase::kClose;
    case Phase::kClose:
      return type == SuccessSpec::Type::kJoint ? Phase::kPull : Phase::kLift;
    case Phase::kLift:
      return type == SuccessSpec::Type::kPlace ? Phase::kCarry : Phase::kHold;
    case Phase::kCarry:
      return Phase::kLower;
    case Phase::kLower:
      return Phase::kRelease;
    case Phase::kRelease:
      return Phase::kRetreat;
    case Phase::kRetreat:
      return Phase::kFinished;
    case Phase::kPull:
      return Phase::kHold;
    case Phase::kHold:
    case Phase::kFinished:
    case Phase::kFailed:
      return phase;
  }
  return phase;
}

Expert::Goal Expert::CurrentGoal(const sim::World& world) const {
  const ExpertSpec& e = task_->expert;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  switch (phase_) {
    case Phase::kApproach:
      return {GraspPoint(world) + e.approach_height * up, e.max_step, pregrasp_command_};
    case Phase::kDescend:
      return {GraspPoint(world), e.fine_step, pregrasp_command_};
    case Phase::kClose: {
      const double f = std::min(1.0, (phase_steps_ + 1.0) / e.close_steps);
      return {p_W_grasp_, e.fine_step, pregrasp_command_ + f * (kClosed - pregrasp_command_)};
    }
    case Phase::kLift:
      return {p_W_grasp_ + e.lift_height * up, e.max_step, kClosed};
    case Phase::kCarry: {
      const int t = world.ObjectIndex(task_->success.target);
      const sim::ObjectSpec& target = world.spec().objects[t];
      const Eigen::Vector3d p_T = world.ObjectPose(t).translation();
      const double top = p_T.z() - world.object_geometry(t).com_height + ObjectHeight(target);
      Eigen::Vector3d p;
      p.head<2>() = p_T.head<2>() + tcp_minus_object_xy_;
      p.z() = top + e.carry_height + tcp_above_object_bottom_;
      return {p, e.max_step, kClosed};
    }
    case Phase::kLower:
      return {p_W_place_, e.fine_step, kClosed};
    case Phase::kRelease:
      return {p_W_place_, e.fine_step, kOpen};
    case Phase::kRetreat:
      return {p_W_place_ + e.retreat_height * up, e.max_step, kOpen};
    case Phase::kPull:
      return {p_W_grasp_ + e.pull_distance * pull_axis_W_, e.fine_step, kClosed};
    case Phase::kHold:
      return {p_W_hold_, e.fine_step, kClosed};
    case Phase::kFinished:
    case Phase::kFailed:
      return {p_W_hold_, e.fine_step, kOpen};
  }
  throw InternalError("Expert: unknown phase");
}

bool Expert::Reached(const sim::World& world, const Goal& goal) {
  const double tol = task_->expert.reach_tolerance;
  if ((goal.p_W - p_W_nominal_).norm() >= tol) {
    settled_steps_ = 0;
    return false;
  }
  // The measured TCP lags the commanded target (and carries the action noise); wait for it a
  // bounded number of steps so that a grasp never begins before the fingers are in place.
  const double measured_tol = tol + kNoiseSigmas * std::sqrt(3.0) * task_->expert.noise_std;
  if ((goal.p_W - world.TcpPose().translation()).norm() < measured_tol) return true;
  return ++settled_steps_ > task_->expert.settle_steps;
}

void Expert::Enter(Phase next, const sim::World& world) {
  char line[160];
  const Eigen::Vector3d p = world.TcpPose().translation();
  std::snprintf(line, sizeof line, "step %d: %s -> %s, TCP at (%.3f, %.3f, %.3f)", steps_,
                PhaseName(phase_), PhaseName(next), p.x(), p.y(), p.z());
  log_.emplace_back(line);
  const SuccessSpec& s = task_->success;
  switch (next) {
    case Phase::kClose:
      p_W_grasp_ = GraspPoint(world);
      break;
    case Phase::kCarry: {
      const int i = world.ObjectIndex(s.object);
      const Eigen::Vector3d p_O = world.ObjectPose(i).translation();
      tcp_minus_object_xy_ = p_W_nominal_.head<2>() - p_O.head<2>();
      tcp_above_object_bottom_ = p_W_nominal_.z() - (p_O.z() - world.object_geometry(i).com_height);
      break;
    }
    case Phase::kLower: {
      const int t = world.ObjectIndex(s.target);
      const double top = world.ObjectPose(t).translation().z() -
                         world.object_geometry(t).com_height +
                         ObjectHeight(world.spec().objects[t]);
      p_W_place_ = CurrentGoal(world).p_W;  // the carry waypoint above the target
      p_W_place_.z() = top + task_->expert.place_clearance + tcp_above_object_bottom_;
      break;
    }
    case Phase::kPull: {
      const int a = world.ArticulatedIndex(s.articulated);
      Eigen::Vector3d x = world.ArticulatedLinkPose(a, task_->expert.handle_link).linear().col(0);
      x.z() = 0.0;  // pull level with the table
      AXB_CHECK(x.norm() > 1e-6, "the handle link's x axis must not point vertically");
      pull_axis_W_ = x.normalized();
      break;
    }
    case Phase::kHold:
    case Phase::kFinished:
    case Phase::kFailed:
      p_W_hold_ = p_W_nominal_;
      break;
    default:
      break;
  }
  phase_ = next;
  phase_steps_ = 0;
  settled_steps_ = 0;
}

sim::Action Expert::Act(const sim::World& world) {
  const ExpertSpec& e = task_->expert;
  if (!started_) {
    R_W_hold_ = world.TcpTarget().linear();
    p_W_nominal_ = world.TcpTarget().translation();
    pregrasp_command_ =
        e.pregrasp_opening > 0 ? GripperCommandFor(world, e.pregrasp_opening) : kOpen;
    if (e.align_yaw) {
      // The fingers are symmetric: turn by the smaller of the two angles that put the TCP's
      // closing axis (its y) along the grasp frame's y.
      const Eigen::Vector3d want = GraspFrame(world).linear().col(1);
      const Eigen::Vector3d have = R_W_hold_.col(1);
      double turn = std::atan2(want.y(), want.x()) - std::atan2(have.y(), have.x());
      turn = std::remainder(turn, M_PI);  // in [-pi/2, pi/2]
      R_W_hold_ = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_W_hold_;
    }
    started_ = true;
  }
  for (int k = 0; k < kMaxPhaseChangesPerStep && !done(); ++k) {
    bool advance = false;
    if (phase_ == Phase::kClose) {
      advance = phase_steps_ >= e.close_steps;
    } else if (phase_ == Phase::kRelease) {
      advance = phase_steps_ >= e.release_steps;
    } else {
      advance = Reached(world, CurrentGoal(world));
    }
    if (!advance) break;
    Enter(NextAfter(phase_), world);
  }
  if (!done() && phase_steps_ >= e.max_phase_steps) Enter(Phase::kFailed, world);

  // The noise-free plan moves a nominal target; the action takes the commanded target there
  // (undoing the previous step's noise) and adds fresh noise.
  const Goal goal = CurrentGoal(world);
  p_W_nominal_ += Clipped(goal.p_W - p_W_nominal_, goal.step);
  sim::Action a = sim::Action::Zero();
  a.head<3>() = p_W_nominal_ - world.TcpTarget().translation();
  a.segment<3>(3) = core::AxisAngleFromRotation(R_W_hold_ * world.TcpTarget().linear().transpose());
  if (e.noise_std > 0) {
    for (int k = 0; k < 3; ++k) a[k] += rng_.Normal(0.0, e.noise_std);
  }
  if (e.rotation_noise_std > 0) {
    for (int k = 3; k < 6; ++k) a[k] += rng_.Normal(0.0, e.rotation_noise_std);
  }
  a[6] = goal.gripper;
  ++phase_steps_;
  ++steps_;
  return a;
}

ExpertEpisode RunExpertEpisode(const TaskSpec& task, sim::World& world, uint64_t seed,
                               const ExpertEpisodeOptions& options) {
  ExpertEpisode ep;
  Expert expert(task, seed);
  SuccessTracker tracker(task);
  int after_done = 0;
  for (int t = 0; t < task.max_steps; ++t) {
    if (options.record_states) ep.states.push_back(world.GetState());
    const sim::Action a = expert.Act(world);
    world.Step(a);
    ep.actions.push_back(a);
    tracker.Update(world);
    if (tracker.success() && options.stop_at_success) break;
    if (expert.done() && ++after_done > options.steps_after_done) break;
  }
  ep.success = tracker.success();
  ep.success_step = tracker.success_step();
  ep.expert_failed = expert.failed();
  ep.log = expert.log();
  return ep;
}

}  // namespace axisbench::task
