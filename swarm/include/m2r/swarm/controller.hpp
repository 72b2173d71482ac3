#pragma once
// The controller of one module (docs/swarm.md, "Controllers"): a state machine that sees only its own
// sensors (sensors.hpp) and its task, and commands its wheels.
//
//   Idle -> Navigate (follow the planned drive path) -> Align (turn onto the partner's infrared bearing)
//        -> Approach (forward, steering on the bearing, slowing on the ultrasonic range) -> Latching (the
//        micro-switch closed; the latch stroke runs) -> Done
//   Navigate -> Blocked (the ultrasonic range ahead is under the stop distance; asks for a re-planned path)
//   Latching -> BackOff (the lock failed: reverse, then Align again; at most max_retries times) -> Failed
//   any -> Dead (a fault)
#include <optional>
#include <string>
#include <vector>

#include "m2r/swarm/sensors.hpp"
#include "m2r/swarm/world.hpp"

namespace m2r::swarm {

enum class ControllerState { Idle, Navigate, Blocked, Align, Approach, Latching, BackOff, Wander, Done, Failed, Dead };
const char* toString(ControllerState state);

/// What a module is asked to do. Poses are (x, y, module-frame yaw), as in plans and scenes.
struct Task {
  enum class Kind {
    None,    ///< nothing (Idle, or Wander when the world's behaviour says so)
    Drive,   ///< follow `path` (a planner drive path) to its end
    Dock,    ///< follow `path` to `pre_dock`, then align, approach and latch onto (passive, face) with N
  };
  Kind kind = Kind::None;
  int action = -1;              ///< the plan action it executes (coordinator.hpp), -1 for none
  std::vector<Pose2> path;      ///< from about the module's pose to the end of the drive / the pre-dock pose
  int passive = -1;             ///< Dock: global module index of the partner
  int face = -1;                ///< Dock: face index
  int orientation = 0;          ///< Dock: N
  Pose2 pre_dock = Pose2::Zero();
  Pose2 docked = Pose2::Zero();
};

struct ControllerParams {
  double cruise_speed = 0.12;       ///< m/s along a path (under wheels.max_speed)
  double approach_speed = 0.03;     ///< m/s in the final approach
  double waypoint_tolerance = 0.01; ///< m: a path pose counts as reached
  double heading_tolerance = 0.02;  ///< rad
  double stop_distance = 0.06;      ///< m: an echo closer than this ahead blocks Navigate
  double align_tolerance = 0.02;    ///< rad of infrared bearing before the approach starts
  double back_off = 0.05;           ///< m reversed after a failed lock
  int max_retries = 3;              ///< failed locks before Failed
  double blocked_wait = 1.0;        ///< s standing blocked before asking for a new path
};

/// What the controller asks of the simulator this step.
struct ControllerOutput {
  WheelCommand wheels;
  bool start_latch = false;     ///< the micro-switch closed in Approach: run the latch stroke
  bool request_path = false;    ///< Blocked for blocked_wait: plan a new path to the task's end
};

class ModuleController {
 public:
  ModuleController(const ModuleSpec& spec, int module, const ControllerParams& params = {});
  void assign(const Task& task);
  /// One control step at time t from this module's readings. `rng` (the module's own stream) draws Wander's
  /// turn directions; without one it always turns left.
  ControllerOutput update(double t, double dt, const SensorReadings& readings, Behaviour behaviour,
                          ModuleRng* rng = nullptr);
  /// The latch stroke the controller started ended: locked or not.
  void latchResult(bool locked);
  /// A new path after request_path (empty: none found; the controller keeps waiting and asks again).
  void newPath(const std::vector<Pose2>& path);
  void kill();

  ControllerState state() const { return state_; }
  const Task& task() const { return task_; }
  int retries() const { return retries_; }
  int module() const { return module_; }

 private:
  ModuleSpec spec_;
  int module_ = -1;
  ControllerParams params_;
  Task task_;
  ControllerState state_ = ControllerState::Idle;
  int retries_ = 0;
  std::size_t waypoint_ = 0;
  double state_since_ = 0;
  Pose2 back_off_from_ = Pose2::Zero();
  Pose2 segment_from_ = Pose2::Zero();  ///< where the current path segment starts
  bool segment_set_ = false;            ///< segment_from_ is taken from the odometry at the next update
  double forward_yaw_ = 0;              ///< direction of travel in the module frame (C0's normal), rad
  /// The driven wheels' axle midpoint in the module frame (x, y), m: the point a turn in place turns about.
  Eigen::Vector2d axle_ = Eigen::Vector2d::Zero();
  /// The path as the axle point should follow it: one (x, y, yaw) per place of the path (consecutive poses
  /// at the same place merged, the last yaw kept), x, y the axle point's position at that yaw.
  std::vector<Pose2> targets_;
  void setTargets();
  int turn_dir_ = 0;                    ///< Wander: +1 left, -1 right, 0 driving straight
  double turn_since_ = 0;
  double now_ = 0;
  // Navigate's progress towards its current waypoint: the waypoint, the closest distance and the smallest
  // yaw error to it so far, and since when neither improved.
  std::size_t progress_waypoint_ = 0;
  double best_distance_ = 0, best_yaw_error_ = 0;
  double progress_since_ = 0;
  bool stuck_ = false;                  ///< Blocked because Navigate made no progress (not an echo ahead)

  void enter(ControllerState state);
  WheelCommand wheels(double v, double omega) const;
  ControllerOutput navigate(const SensorReadings& r);
  ControllerOutput align(const SensorReadings& r);
  ControllerOutput approach(const SensorReadings& r);
  ControllerOutput wander(const SensorReadings& r, ModuleRng* rng);
  const InfraredSignal* partnerSignal(const SensorReadings& r) const;
};

}  // namespace m2r::swarm
