// The sensor models (swarm/sensors.hpp) on the real planar physics (Box2D, swarm/planar_physics.hpp): the
// ranges and bearings it gives agree with the geometry of the poses the physics reports, before and after
// a module drives, and the micro-switch closes against a wall. Box2D computes in single precision, hence
// the tolerances of a tenth of a millimetre.
#include <gtest/gtest.h>

#include <cmath>

#include "m2r/planner/floor_docking.hpp"
#include "m2r/swarm/planar_physics.hpp"
#include "m2r/swarm/sensors.hpp"

namespace m2r::swarm {
namespace {

SensorNoise noNoise() {
  SensorNoise n;
  n.ultrasonic = n.infrared_bearing = n.infrared_intensity = n.dropout = 0;
  return n;
}

Eigen::Vector2d dir(double a) { return {std::cos(a), std::sin(a)}; }

struct PlanarScene {
  std::shared_ptr<const ModuleSpec> spec = std::make_shared<ModuleSpec>(defaultModuleSpec());
  planner::WorldState world;
  PlanarScene() {
    world.spec = spec;
    world.floor.size_x = world.floor.size_y = 4.0;
  }
  int add(const Pose2& p) {
    world.modules.push_back({"m" + std::to_string(world.size()), planner::uprightPose(*spec, p), 0.0});
    return world.size() - 1;
  }
  Eigen::Isometry3d c0(const Physics& physics, int m) const {
    return physics.T_world_module(m) * spec->face(spec->activeFace()).T_frame_face;
  }
};

// A receiver facing a wall 0.6 m ahead, an emitter module 0.4 m away at -0.45 rad (outside the ultrasonic
// cone, inside the infrared one) with its C2 turned to the receiver. Then the receiver drives 2 s forward.
TEST(SensorsOnPlanarPhysics, RangeAndBearingMatchThePhysicsPoses) {
  PlanarScene s;
  const double yaw = 0.3, normal = yaw + M_PI / 2, D = 0.6, r = 0.4, beta = -0.45;
  const int rx = s.add(Pose2(-0.5, -0.8, yaw));
  const Eigen::Vector2d c = (s.world.modules[0].T_world_module * s.spec->face(s.spec->activeFace()).T_frame_face)
                                .translation()
                                .head<2>();
  planner::Obstacle wall;
  wall.name = "wall";
  wall.center << c + (D + 0.05) * dir(normal), 0.1;
  wall.size << 0.1, 1.5, 0.2;
  wall.yaw = normal;
  s.world.obstacles.push_back(wall);
  // The emitter's C2 (its -y side, 0.05 from its origin) at e, facing back along -dir(normal + beta).
  const Eigen::Vector2d e = c + r * dir(normal + beta);
  const double facing = normal + beta + M_PI;
  const Eigen::Vector2d origin = e - 0.05 * dir(facing);
  const int tx = s.add(Pose2(origin.x(), origin.y(), facing + M_PI / 2));
  auto physics = makePlanarPhysics(s.world);
  const Sensors sensors(*s.spec, noNoise());
  ModuleRng rng(1, rx);

  const SensorReadings before = sensors.read(*physics, rx, rng);
  ASSERT_TRUE(before.ultrasonic.valid);
  EXPECT_NEAR(before.ultrasonic.range, D, 1e-4);
  ASSERT_TRUE(before.infrared.valid);
  ASSERT_EQ(before.infrared.signals.size(), 1u);
  const InfraredSignal& sig = before.infrared.signals[0];
  EXPECT_EQ(sig.module, tx);
  EXPECT_EQ(sig.face, s.spec->faceIndex("C2"));
  EXPECT_NEAR(sig.bearing, beta, 1e-4);
  EXPECT_NEAR(sig.intensity, std::cos(beta) / ((r / 0.1) * (r / 0.1)), 1e-3 * sig.intensity);
  EXPECT_FALSE(before.micro_switch);

  // Drive forward: the range shrinks by the distance C0 moved along its normal, as the physics has it.
  physics->setWheels(rx, {0.1, 0.1});
  for (int k = 0; k < 200; ++k) physics->step(0.01);
  const Eigen::Isometry3d c0_after = s.c0(*physics, rx);
  const Eigen::Vector2d moved = c0_after.translation().head<2>() - c;
  ASSERT_GT(moved.norm(), 0.1) << "the module did not drive";
  const SensorReadings after = sensors.read(*physics, rx, rng);
  ASSERT_TRUE(after.ultrasonic.valid);
  // The wall's near side, from C0's centre along the wall normal, with the heading the physics reports.
  const Eigen::Vector2d wall_normal = dir(normal);
  const double ahead = D - moved.dot(wall_normal);
  const double heading_error = std::abs(std::remainder(after.odometry.z() + M_PI / 2 - normal, 2 * M_PI));
  EXPECT_LT(heading_error, 0.01) << "driving straight";
  EXPECT_NEAR(after.ultrasonic.range, ahead, 1e-3);
  EXPECT_EQ(after.odometry, planner::floorPose(physics->T_world_module(rx)));
  EXPECT_DOUBLE_EQ(after.t, physics->time());
  // The emitter, now far to the right, is outside the receiver's cone.
  // (Its motor at 0: U_b, which carries C2, coincides with the module frame.)
  const Eigen::Vector3d e_now = (physics->T_world_module(tx) * s.spec->face(s.spec->faceIndex("C2")).T_frame_face).translation();
  const Eigen::Vector3d to_e = e_now - c0_after.translation();
  const Eigen::Vector3d n3 = c0_after.linear().col(2);
  const double bearing_now = std::atan2(n3.cross(to_e).z(), n3.dot(to_e));
  ASSERT_GT(std::abs(bearing_now), s.spec->sensors.infrared.receiver_half_angle);
  EXPECT_TRUE(after.infrared.signals.empty());
}

TEST(SensorsOnPlanarPhysics, MicroSwitchClosesAgainstAWall) {
  for (double gap : {0.001, 0.005}) {
    SCOPED_TRACE("gap " + std::to_string(gap));
    PlanarScene s;
    const int m = s.add(Pose2(0, 0, 0));
    planner::Obstacle wall;
    wall.name = "wall";
    wall.center << 0, 0.05 + gap + 0.05, 0.1;  // C0 at y = 0.05
    wall.size << 0.5, 0.1, 0.2;
    s.world.obstacles.push_back(wall);
    auto physics = makePlanarPhysics(s.world);
    const Sensors sensors(*s.spec, noNoise());
    EXPECT_EQ(sensors.microSwitch(*physics, m), gap <= s.spec->sensors.micro_switch.travel);
    ModuleRng rng(1, m);
    EXPECT_NEAR(sensors.ultrasonic(*physics, m, rng).range, std::max(gap, s.spec->sensors.ultrasonic.min_range), 1e-4);
  }
}

}  // namespace
}  // namespace m2r::swarm
