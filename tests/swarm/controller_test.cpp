// The module controller (swarm/controller.hpp) on synthetic readings: a kinematic differential drive
// (the unicycle model integrated here, independent of any physics) closes the loop, so the tests check
// what the controller achieves (the path's end reached, the partner faced), not what it commands.
#include <gtest/gtest.h>

#include <cmath>

#include "m2r/swarm/controller.hpp"

namespace m2r::swarm {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 0.01;

const ModuleSpec& spec() { return defaultModuleSpec(); }

// The unicycle: module-frame yaw, travel along (-sin yaw, cos yaw) (M²rBot's C0 normal is its +y), turning
// about the driven wheels' axle midpoint (as a differential drive does), not about the frame origin.
Eigen::Vector2d axleOffset() {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  int n = 0;
  for (const auto& w : spec().wheels.contacts)
    if (w.driven) {
      c += w.point.head<2>();
      ++n;
    }
  return c / n;
}
struct Kinematic {
  Pose2 pose = Pose2::Zero();
  void step(const WheelCommand& w) {
    const double v = (w.left + w.right) / 2, omega = (w.right - w.left) / spec().wheels.track;
    Eigen::Vector2d axle = pose.head<2>() + Eigen::Rotation2Dd(pose.z()) * axleOffset();
    axle += Eigen::Vector2d(-std::sin(pose.z()), std::cos(pose.z())) * v * kDt;
    pose.z() += omega * kDt;
    pose.head<2>() = axle - Eigen::Rotation2Dd(pose.z()) * axleOffset();
  }
};

SensorReadings clearReadings(double t, const Pose2& pose) {
  SensorReadings r;
  r.t = t;
  r.ultrasonic.valid = true;
  r.ultrasonic.range = spec().sensors.ultrasonic.max_range;
  r.infrared.valid = true;
  r.odometry = pose;
  return r;
}

// Runs until the state leaves `while_in` or `seconds` pass; returns the time.
template <class Readings>
double runWhile(ModuleController& c, Kinematic& k, double t, double seconds, Readings readings,
                std::initializer_list<ControllerState> while_in) {
  const double end = t + seconds;
  while (t < end) {
    if (std::find(while_in.begin(), while_in.end(), c.state()) == while_in.end()) break;
    const ControllerOutput out = c.update(t, kDt, readings(t, k.pose), Behaviour::Idle);
    EXPECT_LE(std::abs(out.wheels.left), spec().wheels.max_speed + 1e-12);
    EXPECT_LE(std::abs(out.wheels.right), spec().wheels.max_speed + 1e-12);
    k.step(out.wheels);
    t += kDt;
  }
  return t;
}

TEST(Controller, DriveTaskFollowsAPlannerPathToItsEnd) {
  // A drive path as the planner makes them: turn in place, straight forward, turn, straight backward, turn.
  const double yaw1 = -kPi / 2;  // travel along +x (-sin(-pi/2) = 1)
  Task task;
  task.kind = Task::Kind::Drive;
  task.path = {Pose2(0, 0, 0), Pose2(0, 0, yaw1), Pose2(0.4, 0, yaw1), Pose2(0.4, 0, 0), Pose2(0.4, -0.2, 0),
               Pose2(0.4, -0.2, 0.7)};
  ModuleController c(spec(), 0);
  c.assign(task);
  EXPECT_EQ(c.state(), ControllerState::Navigate);
  Kinematic k;
  const double t = runWhile(c, k, 0, 60, clearReadings, {ControllerState::Navigate});
  ASSERT_EQ(c.state(), ControllerState::Done) << "after " << t << " s at " << k.pose.transpose();
  const ControllerParams p;
  EXPECT_LT((k.pose.head<2>() - task.path.back().head<2>()).norm(), 3 * p.waypoint_tolerance) << k.pose.transpose();
  EXPECT_LT(std::abs(planner::angleDiff(k.pose.z(), task.path.back().z())), p.heading_tolerance + 0.01);
  // Not faster than the wheels allow: 0.6 m at cruise speed at least.
  EXPECT_GT(t, 0.6 / p.cruise_speed);
}

TEST(Controller, EchoAheadBlocksThenAsksForAPathAndResumes) {
  Task task;
  task.kind = Task::Kind::Drive;
  task.path = {Pose2(0, 0, 0), Pose2(0, 1.0, 0)};
  ControllerParams params;
  ModuleController c(spec(), 3, params);
  c.assign(task);
  Kinematic k;
  double t = 0;
  // Clear for a second: it drives.
  t = runWhile(c, k, t, 1.0, clearReadings, {ControllerState::Navigate});
  EXPECT_EQ(c.state(), ControllerState::Navigate);
  EXPECT_GT(k.pose.y(), 0.05);
  // Something 3 cm ahead: Blocked, standing still.
  const auto blocked = [](double tt, const Pose2& pose) {
    SensorReadings r = clearReadings(tt, pose);
    r.ultrasonic.range = 0.03;
    return r;
  };
  ControllerOutput out = c.update(t, kDt, blocked(t, k.pose), Behaviour::Idle);
  EXPECT_EQ(c.state(), ControllerState::Blocked);
  EXPECT_EQ(out.wheels.left, 0);
  EXPECT_EQ(out.wheels.right, 0);
  // Still blocked: the request comes after blocked_wait, not before.
  int requests = 0;
  double first_request = -1;
  for (double tt = t + kDt; tt < t + params.blocked_wait + 0.05; tt += kDt) {
    out = c.update(tt, kDt, blocked(tt, k.pose), Behaviour::Idle);
    if (out.request_path) {
      ++requests;
      if (first_request < 0) first_request = tt - t;
    }
  }
  EXPECT_EQ(requests, 1);
  EXPECT_NEAR(first_request, params.blocked_wait, 2 * kDt);
  // A new path around: Navigate again, and it reaches the new path's end.
  const std::vector<Pose2> around = {k.pose, Pose2(k.pose.x(), k.pose.y(), kPi / 2), Pose2(-0.2, k.pose.y(), kPi / 2)};
  c.newPath(around);
  EXPECT_EQ(c.state(), ControllerState::Navigate);
  runWhile(c, k, t + 2, 30, clearReadings, {ControllerState::Navigate});
  EXPECT_EQ(c.state(), ControllerState::Done);
  EXPECT_NEAR(k.pose.x(), -0.2, 0.03);
}

TEST(Controller, NoProgressCountsAsBlocked) {
  // Pressed sideways against something the ultrasonic cone does not see, the module does not move: after
  // a few seconds it asks for a new path, and a clear echo alone does not send it on along the old one.
  Task task;
  task.kind = Task::Kind::Drive;
  task.path = {Pose2(0, 0, 0), Pose2(0, 1.0, 0)};
  ModuleController c(spec(), 0);
  c.assign(task);
  double first_request = -1;
  for (double t = 0; t < 10 && first_request < 0; t += kDt) {
    const ControllerOutput out = c.update(t, kDt, clearReadings(t, Pose2::Zero()), Behaviour::Idle);
    if (out.request_path) first_request = t;
  }
  EXPECT_EQ(c.state(), ControllerState::Blocked);
  EXPECT_GT(first_request, 2.5);
  EXPECT_LT(first_request, 4.0);
  c.update(first_request + kDt, kDt, clearReadings(first_request, Pose2::Zero()), Behaviour::Idle);
  EXPECT_EQ(c.state(), ControllerState::Blocked);
  c.newPath({Pose2::Zero(), Pose2(0.3, 0, 0)});
  EXPECT_EQ(c.state(), ControllerState::Navigate);
}

TEST(Controller, NoBlockingNearThePathsEnd) {
  // A pre-dock pose is 5 cm from the partner's face: the echo there must not block.
  Task task;
  task.kind = Task::Kind::Drive;
  task.path = {Pose2(0, 0, 0), Pose2(0, 0.05, 0)};
  ModuleController c(spec(), 0);
  c.assign(task);
  Kinematic k;
  const auto close = [](double tt, const Pose2& pose) {
    SensorReadings r = clearReadings(tt, pose);
    r.ultrasonic.range = 0.05 - pose.y() + 0.05;
    return r;
  };
  runWhile(c, k, 0, 10, close, {ControllerState::Navigate});
  EXPECT_EQ(c.state(), ControllerState::Done);
}

// The docking sequence against a partner face whose emitter sits at `emitter` facing -y (the module
// approaches along +y): synthetic infrared bearing from the kinematic pose, micro-switch at contact.
struct DockScene {
  Eigen::Vector2d emitter{0.0, 0.10};
  int passive = 5, face = 2;
  bool ir = true;
  SensorReadings operator()(double t, const Pose2& pose) const {
    SensorReadings r = clearReadings(t, pose);
    const Eigen::Vector2d fwd(-std::sin(pose.z()), std::cos(pose.z()));
    const Eigen::Vector2d to = emitter - pose.head<2>();
    const double dist = to.norm();
    r.ultrasonic.range = std::max(spec().sensors.ultrasonic.min_range, dist);
    const double bearing = std::atan2(fwd.x() * to.y() - fwd.y() * to.x(), fwd.dot(to));
    if (ir && std::abs(bearing) < spec().sensors.infrared.receiver_half_angle) {
      InfraredSignal s;
      s.module = passive;
      s.face = face;
      s.bearing = bearing;
      s.intensity = 1;
      InfraredSignal other = s;  // another emitter, which the controller must ignore
      other.module = passive + 1;
      other.bearing = bearing + 0.3;
      r.infrared.signals = {other, s};
    }
    // The face: a plane across +y at the emitter, 5 cm wide each side; the switch closes on touching it.
    r.micro_switch = pose.y() >= emitter.y() - spec().sensors.micro_switch.travel && std::abs(pose.x() - emitter.x()) < 0.05;
    return r;
  }
};

Task dockTask(const DockScene& scene) {
  Task task;
  task.kind = Task::Kind::Dock;
  task.passive = scene.passive;
  task.face = scene.face;
  task.pre_dock = Pose2(0, scene.emitter.y() - 0.05, 0);
  task.docked = Pose2(0, scene.emitter.y(), 0);
  task.path = {Pose2(0, 0, 0), task.pre_dock};
  return task;
}

TEST(Controller, DockSequenceAlignsOnTheBearingApproachesAndLatches) {
  DockScene scene;
  ModuleController c(spec(), 0);
  c.assign(dockTask(scene));
  Kinematic k;
  k.pose = Pose2(0.004, 0, 0.15);  // a little off and turned: Align must turn it back
  double t = runWhile(c, k, 0, 30, scene, {ControllerState::Navigate, ControllerState::Align, ControllerState::Approach});
  ASSERT_EQ(c.state(), ControllerState::Latching) << "at " << k.pose.transpose();
  // Docked within the latch's tolerances: lateral offset and angle at contact.
  EXPECT_LT(std::abs(k.pose.x() - scene.emitter.x()), spec().latch.lateral_tolerance) << k.pose.transpose();
  EXPECT_LT(std::abs(k.pose.z()), spec().latch.angular_tolerance) << k.pose.transpose();
  // The latch fails: back off by back_off, align and approach again.
  c.latchResult(false);
  EXPECT_EQ(c.state(), ControllerState::BackOff);
  EXPECT_EQ(c.retries(), 1);
  const Pose2 before = k.pose;
  t = runWhile(c, k, t, 10, scene, {ControllerState::BackOff});
  EXPECT_EQ(c.state(), ControllerState::Approach);
  EXPECT_NEAR((k.pose.head<2>() - before.head<2>()).norm(), ControllerParams{}.back_off, 0.005);
  t = runWhile(c, k, t, 10, scene, {ControllerState::Align, ControllerState::Approach});
  ASSERT_EQ(c.state(), ControllerState::Latching) << "at " << k.pose.transpose();
  EXPECT_LT(std::abs(k.pose.x() - scene.emitter.x()), spec().latch.lateral_tolerance) << k.pose.transpose();
  EXPECT_LT(std::abs(k.pose.z()), spec().latch.angular_tolerance) << k.pose.transpose();
  c.latchResult(true);
  EXPECT_EQ(c.state(), ControllerState::Done);
}

TEST(Controller, FailsAfterMaxRetries) {
  DockScene scene;
  ControllerParams params;
  params.max_retries = 2;
  ModuleController c(spec(), 0, params);
  c.assign(dockTask(scene));
  Kinematic k;
  double t = 0;
  for (int attempt = 0; attempt <= params.max_retries; ++attempt) {
    t = runWhile(c, k, t, 30, scene,
                 {ControllerState::Navigate, ControllerState::Align, ControllerState::Approach, ControllerState::BackOff});
    ASSERT_EQ(c.state(), ControllerState::Latching) << "attempt " << attempt;
    c.latchResult(false);
  }
  EXPECT_EQ(c.state(), ControllerState::Failed);
  EXPECT_EQ(c.retries(), params.max_retries + 1);
  const ControllerOutput out = c.update(t, kDt, scene(t, k.pose), Behaviour::Idle);
  EXPECT_EQ(out.wheels.left, 0);
  EXPECT_EQ(out.wheels.right, 0);
}

TEST(Controller, AlignWithoutInfraredUsesOdometry) {
  DockScene scene;
  scene.ir = false;
  ModuleController c(spec(), 0);
  Task task = dockTask(scene);
  task.path = {};  // already at the pre-dock pose: straight to Align
  c.assign(task);
  EXPECT_EQ(c.state(), ControllerState::Align);
  Kinematic k;
  k.pose = Pose2(0, 0.05, -0.4);
  runWhile(c, k, 0, 10, scene, {ControllerState::Align});
  EXPECT_EQ(c.state(), ControllerState::Approach);
  EXPECT_LT(std::abs(k.pose.z()), ControllerParams{}.heading_tolerance + 0.01);
}

TEST(Controller, WanderTurnsAwayFromAnEcho) {
  ModuleController c(spec(), 0);
  Kinematic k;
  SensorReadings r = clearReadings(0, k.pose);
  ControllerOutput out = c.update(0, kDt, r, Behaviour::Wander);
  EXPECT_EQ(c.state(), ControllerState::Wander);
  EXPECT_GT(out.wheels.left, 0);
  EXPECT_DOUBLE_EQ(out.wheels.left, out.wheels.right);  // straight on
  r.ultrasonic.range = 0.03;
  out = c.update(kDt, kDt, r, Behaviour::Wander);
  EXPECT_DOUBLE_EQ(out.wheels.left, -out.wheels.right);  // a turn in place
  EXPECT_NE(out.wheels.left, 0);
  // Still turning while the echo is between one and two stop distances; straight again past two.
  r.ultrasonic.range = 1.5 * ControllerParams{}.stop_distance;
  out = c.update(0.5, kDt, r, Behaviour::Wander);
  EXPECT_DOUBLE_EQ(out.wheels.left, -out.wheels.right);
  r.ultrasonic.range = 1.0;
  out = c.update(0.6, kDt, r, Behaviour::Wander);
  EXPECT_DOUBLE_EQ(out.wheels.left, out.wheels.right);
  EXPECT_GT(out.wheels.left, 0);
  // Idle behaviour: it stops.
  out = c.update(0.7, kDt, r, Behaviour::Idle);
  EXPECT_EQ(c.state(), ControllerState::Idle);
}

TEST(Controller, WanderTurnDirectionComesFromTheModulesStream) {
  // Left and right both occur over modules, and each module's choice is its stream's: the same stream
  // state gives the same turn.
  int left = 0, right = 0;
  for (int module = 0; module < 40; ++module) {
    int first = 0;
    for (int run = 0; run < 2; ++run) {
      ModuleRng rng(99, module);
      ModuleController c(spec(), module);
      SensorReadings r = clearReadings(0, Pose2::Zero());
      r.ultrasonic.range = 0.03;
      const ControllerOutput out = c.update(0, kDt, r, Behaviour::Wander, &rng);
      const int dir = out.wheels.right > out.wheels.left ? 1 : -1;
      if (run == 0) first = dir;
      EXPECT_EQ(dir, first) << "module " << module << ", seed 99";
    }
    (first > 0 ? left : right) += 1;
  }
  EXPECT_GT(left, 5);
  EXPECT_GT(right, 5);
}

TEST(Controller, DeadStaysDead) {
  ModuleController c(spec(), 0);
  Task task;
  task.kind = Task::Kind::Drive;
  task.path = {Pose2(0, 0, 0), Pose2(0, 1, 0)};
  c.assign(task);
  c.kill();
  EXPECT_EQ(c.state(), ControllerState::Dead);
  c.assign(task);
  EXPECT_EQ(c.state(), ControllerState::Dead);
  const ControllerOutput out = c.update(0, kDt, clearReadings(0, Pose2::Zero()), Behaviour::Wander);
  EXPECT_EQ(out.wheels.left, 0);
  EXPECT_EQ(out.wheels.right, 0);
  EXPECT_EQ(c.state(), ControllerState::Dead);
}

}  // namespace
}  // namespace m2r::swarm
