// The module controller's state machine (controller.hpp; docs/swarm.md, "Controllers").
//
// Navigate follows a planner drive path (turn-in-place and straight steps, planner/drive_planner.hpp; poses
// in the module frame's yaw, travel along C0's normal) with a pose controller: at a waypoint it turns in
// place to the waypoint's yaw; between waypoints it steers along the segment from the previous waypoint
// with a cross-track correction (a look-ahead of kLookAhead), forward or backward as the segment goes.
// The odometry is the controller's only pose estimate (SensorReadings::odometry).
#include "m2r/swarm/controller.hpp"
#include "m2r/planner/floor_docking.hpp"

#include <algorithm>
#include <cmath>

namespace m2r::swarm {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kLookAhead = 0.05;      // m: cross-track correction distance
constexpr double kTurnGain = 4.0;        // rad/s per rad of heading error
constexpr double kMaxTurnRate = 2.0;     // rad/s commanded at most (under the wheels' turn rate)
constexpr double kMinTurnRate = 0.15;    // rad/s: a turn in place never crawls slower than this
constexpr double kDriveWhileTurning = 0.3;  // rad: a larger heading error turns in place first
constexpr double kBearingGain = 6.0;     // rad/s per rad of heading error in Approach
constexpr double kApproachLookAhead = 0.1;  // m: Approach nulls its offset from the docked axis over this
constexpr double kFinalTolerance = 0.3;  // of waypoint_tolerance: a path's last place is reached closer
// The last part of a path is not blocked by an echo: a path may end close to another module on purpose
// (a pre-dock pose is the standoff, 5 cm, from the partner's face). m, in stop distances.
constexpr double kUnblockedEnd = 2.0;
// Navigate without progress towards its waypoint (5 mm closer, or 0.05 rad closer to its yaw) for this long
// is stuck (e.g. pressed sideways against a body the ultrasonic cone does not see, or jittering while a turn
// rubs a neighbour): it asks for a new path as when blocked. s.
constexpr double kStuckTime = 3.0;


double turnRate(double error) {
  const double w = std::clamp(kTurnGain * error, -kMaxTurnRate, kMaxTurnRate);
  if (std::abs(w) < kMinTurnRate) return error >= 0 ? kMinTurnRate : -kMinTurnRate;
  return w;
}

}  // namespace

const char* toString(ControllerState state) {
  switch (state) {
    case ControllerState::Idle: return "idle";
    case ControllerState::Navigate: return "navigate";
    case ControllerState::Blocked: return "blocked";
    case ControllerState::Align: return "align";
    case ControllerState::Approach: return "approach";
    case ControllerState::Latching: return "latching";
    case ControllerState::BackOff: return "back_off";
    case ControllerState::Wander: return "wander";
    case ControllerState::Done: return "done";
    case ControllerState::Failed: return "failed";
    case ControllerState::Dead: return "dead";
  }
  return "?";
}

ModuleController::ModuleController(const ModuleSpec& spec, int module, const ControllerParams& params)
    : spec_(spec), module_(module), params_(params) {
  forward_yaw_ = planner::forwardYaw(spec_);
  int driven = 0;
  for (const WheelContact& w : spec_.wheels.contacts)
    if (w.driven) {
      axle_ += w.point.head<2>();
      ++driven;
    }
  if (driven > 0) axle_ /= driven;
}

void ModuleController::enter(ControllerState state) {
  state_ = state;
  state_since_ = now_;
}

void ModuleController::assign(const Task& task) {
  if (state_ == ControllerState::Dead) return;
  task_ = task;
  stuck_ = false;
  retries_ = 0;
  waypoint_ = 0;
  segment_set_ = false;
  turn_dir_ = 0;
  switch (task.kind) {
    case Task::Kind::None: enter(ControllerState::Idle); break;
    case Task::Kind::Drive: enter(task.path.empty() ? ControllerState::Done : ControllerState::Navigate); break;
    case Task::Kind::Dock: enter(task.path.empty() ? ControllerState::Align : ControllerState::Navigate); break;
  }
}

void ModuleController::kill() {
  enter(ControllerState::Dead);
}

void ModuleController::latchResult(bool locked) {
  if (state_ != ControllerState::Latching) return;
  if (locked) {
    enter(ControllerState::Done);
    return;
  }
  ++retries_;
  if (retries_ > params_.max_retries) {
    enter(ControllerState::Failed);
    return;
  }
  enter(ControllerState::BackOff);
  segment_set_ = false;  // back_off_from_ is taken at the next update
}

void ModuleController::newPath(const std::vector<Pose2>& path) {
  if (state_ != ControllerState::Blocked || path.empty()) return;
  stuck_ = false;
  task_.path = path;
  waypoint_ = 0;
  segment_set_ = false;
  enter(ControllerState::Navigate);
}

WheelCommand ModuleController::wheels(double v, double omega) const {
  const double half = spec_.wheels.track / 2;
  double left = v - omega * half, right = v + omega * half;
  const double top = std::max(std::abs(left), std::abs(right));
  const double limit = spec_.wheels.max_speed;
  if (top > limit && top > 0) {
    left *= limit / top;
    right *= limit / top;
  }
  return {left, right};
}

const InfraredSignal* ModuleController::partnerSignal(const SensorReadings& r) const {
  if (!r.infrared.valid) return nullptr;
  for (const InfraredSignal& s : r.infrared.signals)
    if (s.module == task_.passive && s.face == task_.face) return &s;
  return nullptr;
}

ControllerOutput ModuleController::update(double t, double /*dt*/, const SensorReadings& readings, Behaviour behaviour,
                                          ModuleRng* rng) {
  now_ = t;
  ControllerOutput out;
  switch (state_) {
    case ControllerState::Idle:
      if (behaviour == Behaviour::Wander && task_.kind == Task::Kind::None) {
        enter(ControllerState::Wander);
        return wander(readings, rng);
      }
      return out;
    case ControllerState::Wander:
      if (behaviour != Behaviour::Wander || task_.kind != Task::Kind::None) {
        enter(ControllerState::Idle);
        return out;
      }
      return wander(readings, rng);
    case ControllerState::Navigate: return navigate(readings);
    case ControllerState::Blocked: {
      if (!stuck_ && readings.ultrasonic.valid && readings.ultrasonic.range >= 1.2 * params_.stop_distance) {
        enter(ControllerState::Navigate);
        segment_set_ = false;
        return navigate(readings);
      }
      if (t - state_since_ >= params_.blocked_wait) {
        out.request_path = true;
        state_since_ = t;  // asks again after another blocked_wait unless a path comes
      }
      return out;
    }
    case ControllerState::Align: return align(readings);
    case ControllerState::Approach: return approach(readings);
    case ControllerState::Latching: return out;  // stands still while the latch runs
    case ControllerState::BackOff: {
      if (!segment_set_) {
        back_off_from_ = readings.odometry;
        segment_set_ = true;
      }
      const double gone = (readings.odometry.head<2>() - back_off_from_.head<2>()).norm();
      if (gone >= params_.back_off) {
        enter(ControllerState::Align);
        return align(readings);
      }
      out.wheels = wheels(-params_.approach_speed, 0);
      return out;
    }
    case ControllerState::Done:
    case ControllerState::Failed:
    case ControllerState::Dead: return out;
  }
  return out;
}

// A differential drive turns in place about its axle midpoint, not about the module frame's origin (for
// M²rBot 2.5 cm apart), so the planner's turns in place (the origin fixed) are not exactly executable. The
// controller follows the path with the axle point instead: each place of the path becomes the axle point's
// position at the yaw the path has there when it leaves that place; the axle point drives from place to place
// and turns in place at each to its yaw. At every place, and exactly at the end, the frame origin is then
// where the path puts it; in between it strays from the planned turns by at most the axle offset.
void ModuleController::setTargets() {
  targets_.clear();
  for (const Pose2& w : task_.path) {
    const Eigen::Vector2d place = w.head<2>();
    Pose2 q;
    const Eigen::Rotation2Dd R(w.z());
    q.head<2>() = place + R * axle_;
    q.z() = w.z();
    if (!targets_.empty()) {
      const Pose2& prev = targets_.back();
      const Eigen::Vector2d prev_origin = prev.head<2>() - Eigen::Rotation2Dd(prev.z()) * axle_;
      if ((prev_origin - place).norm() < 1e-6) {  // the same place: a turn in place, keep the last yaw
        targets_.back() = q;
        continue;
      }
    }
    targets_.push_back(q);
  }
}

ControllerOutput ModuleController::navigate(const SensorReadings& r) {
  ControllerOutput out;
  const Pose2& p = r.odometry;
  const Eigen::Vector2d axle = p.head<2>() + Eigen::Rotation2Dd(p.z()) * axle_;
  if (!segment_set_) {
    setTargets();
    segment_from_ = Pose2(axle.x(), axle.y(), p.z());
    segment_set_ = true;
    progress_waypoint_ = targets_.size();  // none yet: the first check below starts the clock
  }
  // Progress is getting closer to the current waypoint (5 mm) or to its yaw (0.05 rad), not any motion: a
  // module pressed against a body while it turns jitters back and forth without getting anywhere.
  if (waypoint_ < targets_.size()) {
    const Pose2& w = targets_[waypoint_];
    const double distance = (w.head<2>() - axle).norm();
    const double yaw_error = std::abs(planner::angleDiff(w.z(), p.z()));
    if (waypoint_ != progress_waypoint_ || distance < best_distance_ - 0.005 || yaw_error < best_yaw_error_ - 0.05) {
      const bool fresh = waypoint_ != progress_waypoint_;
      best_distance_ = fresh ? distance : std::min(best_distance_, distance);
      best_yaw_error_ = fresh ? yaw_error : std::min(best_yaw_error_, yaw_error);
      progress_waypoint_ = waypoint_;
      progress_since_ = now_;
    }
  }
  if (now_ - progress_since_ > kStuckTime) {
    stuck_ = true;
    enter(ControllerState::Blocked);
    state_since_ = now_ - params_.blocked_wait;  // asks for a path at once
    return out;
  }
  const double body_heading = p.z() + forward_yaw_;
  while (waypoint_ < targets_.size()) {
    const Pose2& w = targets_[waypoint_];
    const Eigen::Vector2d to_w = w.head<2>() - axle;
    const double dist = to_w.norm();
    Eigen::Vector2d seg = w.head<2>() - segment_from_.head<2>();
    if (seg.norm() < params_.waypoint_tolerance) seg = to_w;
    Eigen::Vector2d u = seg.norm() > 1e-12 ? Eigen::Vector2d(seg.normalized()) : Eigen::Vector2d::Zero();
    double along = u.dot(to_w);
    // At the place (or past it, within the tolerance off the line): turn in place to its yaw. A path's last
    // place is reached closer: a dock's approach starts from there, and a parked module is a later partner.
    const bool final_place = waypoint_ + 1 == targets_.size();
    const double tolerance = params_.waypoint_tolerance * (final_place ? kFinalTolerance : 1.0);
    // The path's first place is where the module stands: only its yaw is taken (turning about the axle).
    const bool start_place = waypoint_ == 0 && targets_.size() > 1;
    if (along < 0 && dist >= 3 * tolerance && !start_place) {
      // Past the place and off it: aim at it afresh from here (backwards if it is behind).
      segment_from_ = Pose2(axle.x(), axle.y(), p.z());
      u = to_w / dist;
      along = dist;
    }
    if (start_place || dist < tolerance || (along < 0 && dist < 3 * tolerance) || u.isZero()) {
      const double e = planner::angleDiff(w.z(), p.z());
      if (std::abs(e) < params_.heading_tolerance) {
        segment_from_ = w;
        ++waypoint_;
        continue;
      }
      out.wheels = wheels(0, turnRate(e));
      return out;
    }
    // Towards the place along the segment from the last one, forward or backward whichever the module
    // faces (the planner's retreats are backward segments).
    const double seg_heading = std::atan2(u.y(), u.x());
    const bool reverse = std::cos(seg_heading - body_heading) < 0;
    const Eigen::Vector2d from_w = axle - w.head<2>();
    const double cross = u.x() * from_w.y() - u.y() * from_w.x();  // > 0: left of the line
    const double travel = seg_heading - std::atan2(cross, kLookAhead);
    const double body_target = reverse ? travel + kPi : travel;
    const double e = planner::angleDiff(body_target, body_heading);
    if (std::abs(e) > kDriveWhileTurning) {
      out.wheels = wheels(0, turnRate(e));
      return out;
    }
    const Pose2& last = task_.path.back();
    const bool near_end = (p.head<2>() - last.head<2>()).norm() < kUnblockedEnd * params_.stop_distance;
    if (!reverse && !near_end && r.ultrasonic.valid && r.ultrasonic.range < params_.stop_distance) {
      enter(ControllerState::Blocked);
      return out;
    }
    const double speed = std::clamp(1.5 * along, 0.02, params_.cruise_speed) * std::cos(e);
    out.wheels = wheels(reverse ? -speed : speed, std::clamp(kTurnGain * e, -kMaxTurnRate, kMaxTurnRate));
    return out;
  }
  // The path's end.
  if (task_.kind == Task::Kind::Dock) {
    enter(ControllerState::Align);
    return align(r);
  }
  enter(ControllerState::Done);
  return out;
}

// Turns in place until the partner's emitter is straight ahead; without its signal (out of the cone,
// occluded, a dropout) the odometry's heading error to the docked yaw stands in, so that the turn goes the
// right way and ends when the module faces the face.
ControllerOutput ModuleController::align(const SensorReadings& r) {
  ControllerOutput out;
  const InfraredSignal* s = partnerSignal(r);
  const double e = s ? s->bearing : planner::angleDiff(task_.docked.z(), r.odometry.z());
  const double tolerance = s ? params_.align_tolerance : params_.heading_tolerance;
  if (std::abs(e) < tolerance) {
    enter(ControllerState::Approach);
    return approach(r);
  }
  out.wheels = wheels(0, turnRate(e));
  return out;
}

// Forward at approach_speed onto the docked pose's axis: the partner's emitter is seen at the infrared
// bearing, at the ultrasonic range, so its offset across the docked axis (the docked yaw from the task, the
// module's heading from its odometry) is range * sin(bearing + heading error); the module steers to null
// that offset over kApproachLookAhead while turning onto the docked heading, so that at contact both the
// lateral and the angular misalignment are small. Without the partner's signal the offset comes from the
// odometry and the task's docked pose. Slows to a third of the speed in the last 2 cm of range; the
// micro-switch ends it.
ControllerOutput ModuleController::approach(const SensorReadings& r) {
  ControllerOutput out;
  if (r.micro_switch) {
    enter(ControllerState::Latching);
    out.start_latch = true;
    return out;
  }
  const double docked_heading = task_.docked.z() + forward_yaw_;
  const double body_heading = r.odometry.z() + forward_yaw_;
  const double heading_error = planner::angleDiff(body_heading, docked_heading);
  double offset = 0;  // the docked axis through the partner's face, left of the module: > 0
  const double min_range = spec_.sensors.ultrasonic.min_range;
  const bool touching = r.ultrasonic.valid && r.ultrasonic.range <= 1.25 * min_range;
  if (touching) {
    offset = 0;  // at the range's lower clamp the bearing is ill-conditioned: hold the docked heading
  } else if (const InfraredSignal* s = partnerSignal(r)) {
    const double range = r.ultrasonic.valid ? r.ultrasonic.range : 0.05;
    offset = range * std::sin(s->bearing + heading_error);
  } else {
    const Eigen::Vector2d to = task_.docked.head<2>() - r.odometry.head<2>();
    const Eigen::Vector2d axis(std::cos(docked_heading), std::sin(docked_heading));
    offset = axis.x() * to.y() - axis.y() * to.x();
  }
  const double target = docked_heading + std::atan2(offset, kApproachLookAhead);
  const double omega = std::clamp(kBearingGain * planner::angleDiff(target, body_heading), -kMaxTurnRate, kMaxTurnRate);
  double v = params_.approach_speed;
  if (r.ultrasonic.valid) v *= std::clamp(r.ultrasonic.range / 0.02, 1.0 / 3.0, 1.0);
  out.wheels = wheels(v, omega);
  return out;
}

// Straight on at cruise speed; an echo under the stop distance starts a turn in place, left or right at
// random (the module's stream), kept until the echo is beyond twice the stop distance.
ControllerOutput ModuleController::wander(const SensorReadings& r, ModuleRng* rng) {
  ControllerOutput out;
  const bool close = r.ultrasonic.valid && r.ultrasonic.range < params_.stop_distance;
  const bool clear = r.ultrasonic.valid && r.ultrasonic.range >= 2 * params_.stop_distance;
  if (turn_dir_ == 0 && close) {
    turn_dir_ = (rng && rng->uniform() < 0.5) ? -1 : 1;
    turn_since_ = now_;
  } else if (turn_dir_ != 0 && clear && now_ - turn_since_ > 0.2) {
    turn_dir_ = 0;
  }
  if (turn_dir_ != 0) {
    out.wheels = wheels(0, turn_dir_ * kMaxTurnRate / 2);
  } else {
    out.wheels = wheels(params_.cruise_speed, 0);
  }
  return out;
}

}  // namespace m2r::swarm
