#include "axisbench/task/expert.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "axisbench/core/error.hpp"
#include "axisbench/core/se3.hpp"
#include "axisbench/task/placement.hpp"
#include "axisbench/task/success.hpp"

namespace axisbench::task {
namespace {

constexpr double kOpen = -1.0, kClosed = 1.0;  // gripper commands
// Phase changes one Act may chain (a waypoint already reached when its phase begins).
constexpr int kMaxPhaseChangesPerStep = 4;
// The measured TCP counts as at a waypoint within reach_tolerance plus this many standard
// deviations of the action noise's norm.
constexpr double kNoiseSigmas = 3.0;
// rad per control step the expert turns the TCP toward a new orientation (below the world's
// clip of ControlConfig::max_rotation_per_step).
constexpr double kMaxRotationStep = 0.4;
// rad; an orientation counts as reached within this (plus the rotation noise's sigmas).
constexpr double kRotationTolerance = 0.01;

bool IsPlaceLike(const ExpertRole& r) { return r.plan == ExpertPlan::kPickAndPlace; }

// Angle (rad) of the rotation between two orientations.
double AngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return core::AxisAngleFromRotation(a * b.transpose()).norm();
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

// Where a place-like stage puts its object: the xy its centre goes to, the target's highest
// point (cleared while carrying) and the surface the object is lowered onto.
struct PlaceTarget {
  Eigen::Vector3d centre_W;
  double top;      // m
  double surface;  // m
};

PlaceTarget PlaceTargetOf(const TaskSpec& task, const sim::World& world,
                          const std::vector<ExpertRole>& stages, int stage) {
  const ExpertRole& s = stages[stage];
  if (task.ArticulatedIndex(s.target) >= 0) {  // a link of an articulated object
    const Eigen::Vector3d p =
        world.ArticulatedLinkPose(world.ArticulatedIndex(s.target), s.target_link).translation();
    return {p, p.z(), p.z()};
  }
  const int t = world.ObjectIndex(s.target);
  const sim::ObjectSpec& target = world.spec().objects[t];
  const core::Pose X_WT = world.ObjectPose(t);
  const double bottom = X_WT.translation().z() - world.object_geometry(t).com_height;
  PlaceTarget out{X_WT.translation(), bottom + ObjectHeight(target), bottom + ObjectHeight(target)};
  ContainerInterior c;
  if (s.into_container && Interior(target, &c)) {
    // Equal slots along the container's longer side, one per stage into it.
    int n = 0, rank = 0;
    for (int k = 0; k < static_cast<int>(stages.size()); ++k) {
      if (stages[k].into_container && stages[k].target == s.target) {
        rank += k < stage;
        ++n;
      }
    }
    const Eigen::Vector2d half = c.rectangular ? c.half_extent : Eigen::Vector2d::Constant(c.radius);
    const int axis = half.x() >= half.y() ? 0 : 1;
    Eigen::Vector3d slot_T = Eigen::Vector3d::Zero();
    slot_T[axis] = 2 * half[axis] * ((rank + 0.5) / n - 0.5);
    out.centre_W += X_WT.linear() * slot_T;
    out.surface = bottom + c.floor;
  }
  return out;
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
    case Phase::kTurn:
      return "turn";
    case Phase::kHold:
      return "hold";
    case Phase::kFinished:
      return "finished";
    case Phase::kFailed:
      return "failed";
  }
  return "?";
}

Expert::Expert(const TaskSpec& task, uint64_t seed) : task_(&task), rng_(seed) {
  const std::vector<const SuccessSpec*> stages = ExpertStages(task.success);
  for (const SuccessSpec* stage : stages) roles_.push_back(ExpertRoleOf(*stage, task));
  for (size_t k = 0; k < roles_.size(); ++k) {
    const ExpertRole& r = roles_[k];
    if (r.plan == ExpertPlan::kStages) {
      throw InputError(task.source.string() +
                       ": success: the scripted expert has no plan for a nested `" +
                       stages[k]->type + "`");
    }
    if (r.plan == ExpertPlan::kNone) {
      throw InputError(task.source.string() + ": success: the scripted expert has no plan for `" +
                       stages[k]->type + "`");
    }
    if (!r.refusal.empty()) throw InputError(task.source.string() + ": " + r.refusal);
    const bool holds = r.plan == ExpertPlan::kGraspAndHold ||
                       (r.plan == ExpertPlan::kJoint && task.expert.turn_deg == 0.0);
    if (holds && k + 1 < roles_.size()) {
      throw InputError(task.source.string() + ": success.all[" + std::to_string(k) +
                       "]: the expert ends holding after this predicate; only the last member " +
                       "may be a contact, lift or pulled joint");
    }
  }
}

bool Expert::done() const {
  return phase_ == Phase::kHold || phase_ == Phase::kFinished || phase_ == Phase::kFailed;
}

core::Pose Expert::GraspFrame(const sim::World& world) const {
  const ExpertRole& s = Role();
  if (s.plan == ExpertPlan::kJoint) {
    return world.ArticulatedLinkPose(world.ArticulatedIndex(s.articulated),
                                     task_->expert.handle_link);
  }
  const int i = world.ObjectIndex(s.object);
  const core::Pose X_WO = world.ObjectPose(i);
  if (s.plan != ExpertPlan::kTipUpright) return X_WO;
  // A pot's handle: the one nearer the robot base, grasped 85 % of the way out; y along the
  // pot's axis (levelled), so the fingers close across the handle's thickness.
  const sim::ObjectSpec& pot = world.spec().objects[i];
  const double r = pot.size.x(), t = pot.size.y();
  const double out = r - t / 2 + 0.85 * sim::kPotHandleLength;
  const double z = pot.size.z() - sim::kPotHandleHeightBelowRim - world.object_geometry(i).com_height;
  const Eigen::Vector3d a = X_WO * Eigen::Vector3d(out, 0, z), b = X_WO * Eigen::Vector3d(-out, 0, z);
  core::Pose X = core::Pose::Identity();
  X.translation() = a.head<2>().norm() <= b.head<2>().norm() ? a : b;
  Eigen::Vector3d y = X_WO.linear().col(2);
  y.z() = 0;
  y = y.norm() > 0.1 ? Eigen::Vector3d(y.normalized()) : Eigen::Vector3d(X_WO.linear().col(1));
  X.linear().col(1) = y;
  X.linear().col(2) = Eigen::Vector3d::UnitZ();
  X.linear().col(0) = y.cross(Eigen::Vector3d::UnitZ()).normalized();
  return X;
}

Eigen::Vector3d Expert::GraspPoint(const sim::World& world) const {
  const ExpertSpec& e = task_->expert;
  const double offset = e.stage_grasp_height_offsets.empty() ? e.grasp_height_offset
                                                             : e.stage_grasp_height_offsets[stage_];
  return GraspFrame(world).translation() + Eigen::Vector3d(0, 0, offset);
}

Expert::Phase Expert::NextAfter(Phase phase) const {
  const ExpertPlan plan = Role().plan;
  const bool turn = plan == ExpertPlan::kJoint && task_->expert.turn_deg != 0.0;
  switch (phase) {
    case Phase::kApproach:
      return Phase::kDescend;
    case Phase::kDescend:
      return Phase::kClose;
    case Phase::kClose:
      if (plan == ExpertPlan::kJoint) return turn ? Phase::kTurn : Phase::kPull;
      return plan == ExpertPlan::kTipUpright ? Phase::kTurn : Phase::kLift;
    case Phase::kLift:
      return IsPlaceLike(Role()) ? Phase::kCarry : Phase::kHold;
    case Phase::kCarry:
      return Phase::kLower;
    case Phase::kLower:
      return Phase::kRelease;
    case Phase::kRelease:
      return Phase::kRetreat;
    case Phase::kRetreat:
      return stage_ + 1 < static_cast<int>(roles_.size()) ? Phase::kApproach : Phase::kFinished;
    case Phase::kPull:
      return Phase::kHold;
    case Phase::kTurn:
      return Phase::kRelease;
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
      const PlaceTarget target = PlaceTargetOf(*task_, world, roles_, stage_);
      Eigen::Vector3d p;
      p.head<2>() = target.centre_W.head<2>() + tcp_minus_object_xy_;
      p.z() = target.top + e.carry_height + tcp_above_object_bottom_;
      return {p, e.max_step, kClosed};
    }
    case Phase::kLower:
      return {p_W_place_, e.fine_step, kClosed};
    case Phase::kRelease:
      return {p_W_place_, e.fine_step, kOpen};
    case Phase::kRetreat:
      if (Role().plan == ExpertPlan::kTipUpright) {  // back out along the tool axis
        return {p_W_place_ - e.retreat_height * R_W_hold_.col(2), e.max_step, kOpen};
      }
      return {p_W_place_ + e.retreat_height * up, e.max_step, kOpen};
    case Phase::kPull:
      return {p_W_grasp_ + e.pull_distance * pull_axis_W_, e.fine_step, kClosed};
    case Phase::kTurn: {
      const Eigen::Matrix3d R = Eigen::AngleAxisd(turned_, turn_axis_W_).toRotationMatrix();
      return {turn_pivot_W_ + R * (turn_start_W_ - turn_pivot_W_), e.max_step, kClosed};
    }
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
  const double rotation_tol =
      kRotationTolerance + kNoiseSigmas * std::sqrt(3.0) * task_->expert.rotation_noise_std;
  if ((goal.p_W - p_W_nominal_).norm() >= tol ||
      AngleBetween(R_W_hold_, world.TcpTarget().linear()) >= rotation_tol) {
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
  if (next == Phase::kApproach && phase_ == Phase::kRetreat) {
    ++stage_;
    if (task_->expert.align_yaw) AlignYaw(world);
  }
  const ExpertRole& s = Role();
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
      const PlaceTarget target = PlaceTargetOf(*task_, world, roles_, stage_);
      p_W_place_ = CurrentGoal(world).p_W;  // the carry waypoint above the target
      p_W_place_.z() = target.surface + task_->expert.place_clearance + tcp_above_object_bottom_;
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
    case Phase::kTurn: {
      turn_start_W_ = p_W_nominal_;
      R_W_turn_start_ = R_W_hold_;
      turned_ = 0.0;
      if (s.plan == ExpertPlan::kJoint) {
        // About the knob's axis through the TCP.
        const int a = world.ArticulatedIndex(s.articulated);
        const double sign = task_->expert.turn_deg > 0 ? 1.0 : -1.0;
        turn_axis_W_ =
            sign * world.ArticulatedLinkPose(a, task_->expert.handle_link).linear().col(2);
        turn_pivot_W_ = p_W_nominal_;
        turn_total_ = std::abs(task_->expert.turn_deg) * M_PI / 180.0;
      } else {
        // Tip the pot up about the lowest point of its bottom's rim: the rotation that takes
        // its axis to vertical.
        const int i = world.ObjectIndex(s.object);
        const core::Pose X_WO = world.ObjectPose(i);
        const Eigen::Vector3d z_O = X_WO.linear().col(2);
        const Eigen::Vector3d bottom =
            X_WO.translation() - world.object_geometry(i).com_height * z_O;
        Eigen::Vector3d down = -Eigen::Vector3d::UnitZ() + z_O.z() * z_O;  // in the bottom's plane
        down = down.norm() > 1e-6 ? Eigen::Vector3d(down.normalized()) : Eigen::Vector3d::Zero();
        turn_pivot_W_ = bottom + world.spec().objects[i].size.x() * down;
        const Eigen::Vector3d axis = z_O.cross(Eigen::Vector3d::UnitZ());
        AXB_CHECK(axis.norm() > 1e-6, "the pot is upright already");
        turn_axis_W_ = axis.normalized();
        // All the way to vertical, or turn_deg of it: past the bottom edge the pot falls the
        // rest of the way onto its bottom once released, and the arm stays clear of the
        // wrist's limits near a horizontal tool.
        turn_total_ = std::acos(std::clamp(z_O.z(), -1.0, 1.0));
        if (task_->expert.turn_deg != 0.0) {
          turn_total_ = std::min(turn_total_, std::abs(task_->expert.turn_deg) * M_PI / 180.0);
        }
      }
      break;
    }
    case Phase::kRelease:
      // Joint and upright stages release where the turn ended (place-like ones: at the lower).
      if (!IsPlaceLike(s)) p_W_place_ = p_W_nominal_;
      break;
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

void Expert::AlignYaw(const sim::World& world) {
  // The fingers are symmetric: turn by the smaller of the two angles that put the TCP's
  // closing axis (its y) along the grasp frame's y.
  const Eigen::Vector3d want = GraspFrame(world).linear().col(1);
  const Eigen::Vector3d have = R_W_hold_.col(1);
  double turn = std::atan2(want.y(), want.x()) - std::atan2(have.y(), have.x());
  turn = std::remainder(turn, M_PI);  // in [-pi/2, pi/2]
  R_W_hold_ = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_W_hold_;
}

sim::Action Expert::Act(const sim::World& world) {
  const ExpertSpec& e = task_->expert;
  if (!started_) {
    R_W_hold_ = world.TcpTarget().linear();
    p_W_nominal_ = world.TcpTarget().translation();
    pregrasp_command_ =
        e.pregrasp_opening > 0 ? GripperCommandFor(world, e.pregrasp_opening) : kOpen;
    if (e.align_yaw) AlignYaw(world);
    started_ = true;
  }
  for (int k = 0; k < kMaxPhaseChangesPerStep && !done(); ++k) {
    bool advance = false;
    if (phase_ == Phase::kClose) {
      advance = phase_steps_ >= e.close_steps;
    } else if (phase_ == Phase::kRelease) {
      advance = phase_steps_ >= e.release_steps;
    } else if (phase_ == Phase::kTurn) {
      advance = turned_ >= turn_total_ - 1e-9 && Reached(world, CurrentGoal(world));
    } else {
      advance = Reached(world, CurrentGoal(world));
    }
    if (!advance) break;
    Enter(NextAfter(phase_), world);
  }
  if (!done() && phase_steps_ >= e.max_phase_steps) Enter(Phase::kFailed, world);

  // The noise-free plan moves a nominal target; the action takes the commanded target there
  // (undoing the previous step's noise) and adds fresh noise.
  if (phase_ == Phase::kTurn) {
    // Turn the held orientation (and, about an off-TCP pivot, the waypoint) one step further.
    const double d = std::min(e.turn_step_deg * M_PI / 180.0, turn_total_ - turned_);
    if (d > 0) {
      turned_ += d;
      R_W_hold_ = Eigen::AngleAxisd(turned_, turn_axis_W_).toRotationMatrix() * R_W_turn_start_;
    }
  }
  const Goal goal = CurrentGoal(world);
  p_W_nominal_ += Clipped(goal.p_W - p_W_nominal_, goal.step);
  sim::Action a = sim::Action::Zero();
  a.head<3>() = p_W_nominal_ - world.TcpTarget().translation();
  a.segment<3>(3) = Clipped(
      core::AxisAngleFromRotation(R_W_hold_ * world.TcpTarget().linear().transpose()),
      kMaxRotationStep);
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

}  // namespace axisbench::task
