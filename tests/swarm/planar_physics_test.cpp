// The planar physics (swarm/include/m2r/swarm/planar_physics.hpp). Oracles: the closed forms of a
// differential drive (v(t) = min(a t, v), turn in place at 2 v / track, the circle of radius
// track/2 (r+l)/(r-l)), the friction limit mu g / 2 of two driven wheels out of four contacts, FCL (the
// planner's WorldCollisionChecker) for overlaps, the slab method for rays against a box, brute force for
// modulesNear, forward kinematics for docked poses, the planner's contact statics for the stall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <thread>

#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/planner/floor_docking.hpp"
#include "m2r/planner/world_collision.hpp"
#include "m2r/swarm/planar_physics.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/kinematic_tree.hpp"

namespace m2r::swarm {
namespace {

using planner::WorldState;

std::shared_ptr<ModuleSpec> specCopy() { return std::make_shared<ModuleSpec>(defaultModuleSpec()); }

WorldState freeWorld(std::shared_ptr<const ModuleSpec> spec, const std::vector<Pose2>& poses, double floor = 4.0,
                     const std::vector<planner::Obstacle>& obstacles = {}) {
  WorldState w;
  w.spec = spec;
  w.floor.size_x = w.floor.size_y = floor;
  w.obstacles = obstacles;
  for (size_t i = 0; i < poses.size(); ++i)
    w.modules.push_back({"m" + std::to_string(i), planner::uprightPose(*spec, poses[i]), 0.0});
  return w;
}

// A chain of n upright modules (each C0 on the previous one's C2, N = 0: a caterpillar) at (x, y, yaw), plus
// free modules at `free_poses`.
WorldState chainWorld(std::shared_ptr<const ModuleSpec> spec, int n, const Pose2& pose,
                      const std::vector<Pose2>& free_poses = {}, const Eigen::VectorXd& alpha = {}) {
  planner::Scene scene;
  scene.spec = spec;
  planner::PlacedAssembly pa;
  pa.assembly.name = "chain";
  pa.assembly.spec = spec;
  for (int i = 0; i < n; ++i) pa.assembly.ids.push_back("c" + std::to_string(i + 1));
  for (int i = 1; i < n; ++i) pa.assembly.connections.push_back({i, i - 1, spec->faceIndex("C2"), 0, 0});
  pa.x = pose.x();
  pa.y = pose.y();
  pa.yaw = pose.z();
  pa.alpha = alpha.size() ? alpha : Eigen::VectorXd::Zero(n);
  scene.assemblies.push_back(pa);
  for (size_t k = 0; k < free_poses.size(); ++k) {
    planner::PlacedAssembly f;
    f.assembly.name = "free" + std::to_string(k);
    f.assembly.spec = spec;
    f.assembly.ids = {"f" + std::to_string(k)};
    f.x = free_poses[k].x();
    f.y = free_poses[k].y();
    f.yaw = free_poses[k].z();
    scene.assemblies.push_back(f);
  }
  planner::finalizeScene(scene);
  return planner::worldFromScene(scene);
}

// The axle midpoint of the driven wheels of an upright module (M²rBot: (0, 0.025) in its frame).
Eigen::Vector2d axle(const ModuleSpec& spec, const Eigen::Isometry3d& T) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  int n = 0;
  for (const WheelContact& c : spec.wheels.contacts)
    if (c.driven) {
      p += c.point;
      ++n;
    }
  return (T * (p / n)).head<2>();
}

Eigen::Vector2d forwardOf(double yaw) { return Eigen::Vector2d(-std::sin(yaw), std::cos(yaw)); }

TEST(PlanarPhysics, FreeModulePoseIsThePlannersUprightPose) {
  auto spec = specCopy();
  auto physics = makePlanarPhysics(freeWorld(spec, {Pose2(0.3, -0.2, 0.4)}));
  physics->setWheels(0, {0.05, 0.08});
  for (int k = 0; k < 50; ++k) physics->step(0.01);
  const Eigen::Isometry3d T = physics->T_world_module(0);
  const Eigen::Isometry3d U = planner::uprightPose(*spec, physics->pose2(0));
  EXPECT_LT((T.matrix() - U.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(planner::isUpright(T));
  EXPECT_STREQ(physics->name(), "planar");
  EXPECT_EQ(physics->moduleCount(), 1);
}

TEST(PlanarPhysics, StraightDriveFollowsTheAccelerationLimitThenTheCommandedSpeed) {
  auto spec = specCopy();
  const double yaw = 0.3, v = 0.1, a = spec->wheels.max_acceleration, dt = 0.01;
  auto physics = makePlanarPhysics(freeWorld(spec, {Pose2(0, 0, yaw)}));
  const Eigen::Vector2d start = physics->pose2(0).head<2>();
  physics->setWheels(0, {v, v});
  double x_discrete = 0;  // sum of the per-step speeds times dt (the semi-implicit Euler the engine integrates)
  for (int k = 1; k <= 100; ++k) {
    physics->step(dt);
    const double expected = std::min(a * k * dt, v);
    x_discrete += expected * dt;
    ASSERT_NEAR(physics->speed(0), expected, 2e-5) << "step " << k;
  }
  const Pose2 p = physics->pose2(0);
  const Eigen::Vector2d d = p.head<2>() - start;
  const double T = 1.0, x_closed = v * T - v * v / (2 * a);  // integral of min(a t, v)
  EXPECT_NEAR(d.dot(forwardOf(yaw)), x_discrete, 1e-5);
  EXPECT_NEAR(d.dot(forwardOf(yaw)), x_closed, 0.5 * a * dt * (v / a) + 1e-5);
  EXPECT_NEAR(std::abs(d.x() * std::cos(yaw) + d.y() * std::sin(yaw)), 0.0, 1e-6);  // no sideways drift
  EXPECT_NEAR(p.z(), yaw, 1e-6);
  // Beyond max_speed the command is clamped.
  physics->setWheels(0, {1.0, 1.0});
  for (int k = 0; k < 200; ++k) physics->step(dt);
  EXPECT_NEAR(physics->speed(0), spec->wheels.max_speed, 2e-5);
}

TEST(PlanarPhysics, TurnInPlaceTurnsAtTwoVOverTrackAboutTheAxle) {
  auto spec = specCopy();
  const double v = 0.05, dt = 0.01, omega = 2 * v / spec->wheels.track;
  auto physics = makePlanarPhysics(freeWorld(spec, {Pose2(0.5, 0.5, 0)}));
  const Eigen::Vector2d pivot = axle(*spec, physics->T_world_module(0));
  physics->setWheels(0, {-v, v});
  for (int k = 0; k < 50; ++k) physics->step(dt);  // ramp: v / a = 0.1 s
  double yaw = 0;
  const double yaw0 = physics->pose2(0).z();
  for (int k = 0; k < 100; ++k) {
    physics->step(dt);
    EXPECT_LT((axle(*spec, physics->T_world_module(0)) - pivot).norm(), 2e-5) << "step " << k;
  }
  yaw = planner::angleDiff(physics->pose2(0).z(), yaw0);
  EXPECT_NEAR(yaw, omega * 1.0, 1e-4 * omega);
}

TEST(PlanarPhysics, DifferentWheelSpeedsDriveTheClosedFormCircle) {
  auto spec = specCopy();
  const double l = 0.05, r = 0.1, dt = 0.01;
  const double R = spec->wheels.track / 2 * (r + l) / (r - l), omega = (r - l) / spec->wheels.track;
  auto physics = makePlanarPhysics(freeWorld(spec, {Pose2(0, 0, 0.7)}));
  physics->setWheels(0, {l, r});
  for (int k = 0; k < 50; ++k) physics->step(dt);
  const Eigen::Isometry3d T0 = physics->T_world_module(0);
  const double yaw0 = physics->pose2(0).z();
  const Eigen::Vector2d p0 = axle(*spec, T0);
  // Turning left (r > l): the centre is R to the left of the heading, i.e. at the heading turned +90 deg.
  const Eigen::Vector2d f0 = forwardOf(yaw0), left(-f0.y(), f0.x());
  const Eigen::Vector2d centre = p0 + R * left;
  for (int k = 1; k <= 1000; ++k) {
    physics->step(dt);
    const Eigen::Vector2d p = axle(*spec, physics->T_world_module(0));
    ASSERT_NEAR((p - centre).norm(), R, 2e-4) << "step " << k;
  }
  EXPECT_NEAR(planner::angleDiff(physics->pose2(0).z(), yaw0 + omega * 10.0), 0.0, 2e-3);
}

TEST(PlanarPhysics, AccelerationBeyondTheFrictionLimitIsMuGOverTwo) {
  for (const double mu : {0.1, 0.8}) {
    SCOPED_TRACE("friction " + std::to_string(mu));
    auto spec = specCopy();
    spec->wheels.friction = mu;
    spec->wheels.max_acceleration = 50;  // rims far faster than the floor can follow
    // Two driven contacts of four carry m g / 2: the traction is mu m g / 2, the acceleration mu g / 2.
    const double a = mu * 9.81 / 2, dt = 0.01, v = 0.15;
    auto physics = makePlanarPhysics(freeWorld(spec, {Pose2(0, 0, -1.0)}));
    physics->setWheels(0, {v, v});
    for (int k = 1; k <= 60; ++k) {
      physics->step(dt);
      ASSERT_NEAR(physics->speed(0), std::min(a * k * dt, v), 1e-4) << "step " << k;
    }
    // Braking from full speed (command 0) is friction-limited too.
    physics->setWheels(0, {0, 0});
    for (int k = 1; k <= 3; ++k) {
      physics->step(dt);
      ASSERT_NEAR(physics->speed(0), std::max(v - a * k * dt, 0.0), 1e-4) << "braking step " << k;
    }
  }
}

TEST(PlanarPhysics, HeadOnModulesNeverOverlapAndKeepTheirCentreOfMass) {
  auto spec = specCopy();
  auto physics = makePlanarPhysics(freeWorld(spec, {Pose2(0, -0.2, 0), Pose2(0, 0.2, M_PI)}));
  planner::WorldCollisionChecker checker(*spec, physics->worldState().floor, {});
  physics->setWheels(0, {0.1, 0.1});
  physics->setWheels(1, {0.1, 0.1});
  bool touched = false;
  for (int k = 0; k < 400; ++k) {
    physics->step(0.01);
    const WorldState w = physics->worldState();
    const auto c = checker.check(w);
    ASSERT_FALSE(c.collision) << "step " << k << ": " << c.what;
    const Eigen::Vector2d com = 0.5 * (physics->pose2(0).head<2>() + physics->pose2(1).head<2>());
    ASSERT_LT(com.norm(), 1e-4) << "step " << k;  // symmetric push: zero total momentum
    touched = touched || physics->activeFaceContact(0, spec->sensors.micro_switch.travel);
  }
  EXPECT_TRUE(touched);
  // Equal traction against equal traction: both stand, C0 against C0.
  EXPECT_LT(physics->speed(0), 1e-3);
  EXPECT_LT(physics->speed(1), 1e-3);
  const double gap = (physics->pose2(1).head<2>() - physics->pose2(0).head<2>()).norm() - spec->edge;
  EXPECT_GT(gap, 0.0);
  EXPECT_LT(gap, spec->sensors.micro_switch.travel);
}

TEST(PlanarPhysics, AModulePushesALightAssemblyAndStopsAtAHeavyOne) {
  for (const bool light : {true, false}) {
    SCOPED_TRACE(light ? "light" : "heavy");
    auto spec = specCopy();
    // Light: 2 modules at frame friction 0.05 resist 0.98 N, under the pusher's traction mu m g / 2 = 3.9 N.
    // Heavy: 6 modules at 0.4 resist 23.5 N.
    spec->frame_friction = light ? 0.05 : 0.4;
    const int n = light ? 2 : 6;
    // The chain runs along -y from c1 at y = 0; the pusher comes from below, its C0 towards +y.
    const double tail = -(n - 1) * spec->edge;
    WorldState w = chainWorld(spec, n, Pose2(0, 0, 0), {Pose2(0, tail - 0.25, 0)});
    auto physics = makePlanarPhysics(w);
    planner::WorldCollisionChecker checker(*spec, w.floor, {});
    const int pusher = n;
    const Eigen::Vector2d chain0 = physics->pose2(0).head<2>();
    physics->setWheels(pusher, {0.1, 0.1});
    for (int k = 0; k < 500; ++k) {
      physics->step(0.01);
      const auto c = checker.check(physics->worldState());
      ASSERT_FALSE(c.collision) << "step " << k << ": " << c.what;
    }
    const double moved = (physics->pose2(0).head<2>() - chain0).norm();
    if (light) {
      // Both move together at the pusher's speed: the friction on the assembly (0.98 N) is within traction.
      EXPECT_NEAR(physics->speed(0), 0.1, 2e-3);
      EXPECT_NEAR(physics->speed(pusher), 0.1, 2e-3);
      EXPECT_GT(moved, 0.2);
    } else {
      EXPECT_LT(moved, 1e-3);
      EXPECT_LT(physics->speed(pusher), 1e-3);
    }
  }
}

TEST(PlanarPhysics, AModuleStopsAtTheFloorsEdgeAndItsMicroSwitchCloses) {
  auto spec = specCopy();
  auto physics = makePlanarPhysics(freeWorld(spec, {Pose2(0.3, 1.7, 0)}));  // floor [-2, 2]^2, C0 towards +y
  const double travel = spec->sensors.micro_switch.travel;
  EXPECT_FALSE(physics->activeFaceContact(0, travel));
  physics->setWheels(0, {0.15, 0.15});
  for (int k = 0; k < 400; ++k) physics->step(0.01);
  const double front = physics->pose2(0).y() + 0.5 * spec->edge;
  EXPECT_LE(front, 2.0);
  EXPECT_GT(front, 2.0 - travel);
  EXPECT_LT(physics->speed(0), 1e-3);
  EXPECT_TRUE(physics->activeFaceContact(0, travel));
  const RayHit h = physics->rayCast(physics->T_world_module(0).translation(), Eigen::Vector3d(0, 1, 0), 1.0, 0);
  EXPECT_TRUE(h.hit);
  EXPECT_EQ(h.module, -1);
  EXPECT_EQ(h.obstacle, -1);
}

// Slab method: distance along unit u from o to the yawed box, or -1.
double rayBox(const Eigen::Vector2d& o, const Eigen::Vector2d& u, const planner::Obstacle& b, double range) {
  const Eigen::Rotation2Dd R(-b.yaw);
  const Eigen::Vector2d lo = R * (o - b.center.head<2>()), lu = R * u, h = 0.5 * b.size.head<2>();
  double t0 = 0, t1 = range;
  for (int i = 0; i < 2; ++i) {
    if (std::abs(lu[i]) < 1e-15) {
      if (std::abs(lo[i]) > h[i]) return -1;
      continue;
    }
    double a = (-h[i] - lo[i]) / lu[i], c = (h[i] - lo[i]) / lu[i];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
    if (t0 > t1) return -1;
  }
  return t0;
}

TEST(PlanarPhysics, RayCastDistancesMatchTheSlabMethodOnABox) {
  auto spec = specCopy();
  planner::Obstacle box;
  box.name = "box";
  box.center = Eigen::Vector3d(1.0, 0.0, 0.15);
  box.size = Eigen::Vector3d(0.2, 0.4, 0.3);
  box.yaw = 0.5;
  planner::Obstacle square;  // unturned, 0.2 m square at (-1.5, 1)
  square.name = "square";
  square.center = Eigen::Vector3d(-1.5, 1.0, 0.1);
  square.size = Eigen::Vector3d(0.2, 0.2, 0.2);
  auto physics = makePlanarPhysics(freeWorld(spec, {Pose2(-1.0, -1.0, 0)}, 4.0, {box, square}));
  // By hand: from (-1.9, 1.0) along +x the square's face x = -1.6 is 0.3 m away; from (-1.5, 0.2) along +y
  // its face y = 0.9 is 0.7 m away.
  RayHit h = physics->rayCast(Eigen::Vector3d(-1.9, 1.0, 0), Eigen::Vector3d(1, 0, 0), 2.0, -1);
  EXPECT_EQ(h.obstacle, 1);
  EXPECT_NEAR(h.distance, 0.3, 1e-6);
  h = physics->rayCast(Eigen::Vector3d(-1.5, 0.2, 0), Eigen::Vector3d(0, 1, 0), 2.0, -1);
  EXPECT_EQ(h.obstacle, 1);
  EXPECT_NEAR(h.distance, 0.7, 1e-6);
  // The turned box.
  h = physics->rayCast(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(1, 0, 0), 2.0, -1);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.obstacle, 0);
  EXPECT_EQ(h.module, -1);
  EXPECT_NEAR(h.distance, rayBox({0, 0}, {1, 0}, box, 2.0), 1e-5);
  // The floor's edge at y = -2.
  h = physics->rayCast(Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d(0, -1, 0), 3.0, -1);
  EXPECT_TRUE(h.hit);
  EXPECT_NEAR(h.distance, 2.0, 1e-5);
  EXPECT_EQ(h.module, -1);
  EXPECT_EQ(h.obstacle, -1);
  // Out of range: no hit, the range reported.
  h = physics->rayCast(Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d(0, -1, 0), 1.0, -1);
  EXPECT_FALSE(h.hit);
  EXPECT_EQ(h.distance, 1.0);
  // The module at (-1, -1): its C2 face (the back, y = -1.05) seen from below, and ignored.
  h = physics->rayCast(Eigen::Vector3d(-1.0, -1.5, 0), Eigen::Vector3d(0, 1, 0), 3.0, -1);
  EXPECT_EQ(h.module, 0);
  EXPECT_NEAR(h.distance, 0.45, 1e-5);
  h = physics->rayCast(Eigen::Vector3d(-1.0, -1.5, 0), Eigen::Vector3d(0, 1, 0), 4.0, 0);
  EXPECT_EQ(h.module, -1);
  EXPECT_NEAR(h.distance, 3.5, 1e-5);
  // Random rays against the slab method.
  const std::uint64_t seed = 20261224;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  int hits = 0;
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector2d o(1.0 + 0.6 * u(rng), 0.6 * u(rng));
    const Eigen::Vector2d to = box.center.head<2>() + Eigen::Vector2d(0.15 * u(rng), 0.25 * u(rng));
    const Eigen::Vector2d d = (to - o).normalized();
    const double expected = rayBox(o, d, box, 1.5);
    if (expected <= 0) continue;  // starts inside
    const RayHit r = physics->rayCast(Eigen::Vector3d(o.x(), o.y(), 0), Eigen::Vector3d(d.x(), d.y(), 0), 1.5, -1);
    ASSERT_TRUE(r.hit) << "seed " << seed << " ray " << k;
    ASSERT_EQ(r.obstacle, 0) << "seed " << seed << " ray " << k;
    ASSERT_NEAR(r.distance, expected, 2e-5) << "seed " << seed << " ray " << k;
    ++hits;
  }
  EXPECT_GT(hits, 100);
}

TEST(PlanarPhysics, ModulesNearMatchesBruteForce) {
  auto spec = specCopy();
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.8, 1.8), yaw(-M_PI, M_PI), rad(0, 1.0);
    std::vector<Pose2> poses;
    for (int i = 0; i < 150; ++i) poses.emplace_back(u(rng), u(rng), yaw(rng));
    auto physics = makePlanarPhysics(freeWorld(spec, poses));
    for (int i = 0; i < 150; ++i) physics->setWheels(i, {0.1 * rad(rng), 0.1 * rad(rng)});
    for (int round = 0; round < 3; ++round) {
      for (int k = 0; k < 30; ++k) physics->step(0.01);
      for (int q = 0; q < 100; ++q) {
        const Eigen::Vector2d c(u(rng), u(rng));
        const double r = q == 0 ? 0.0 : rad(rng);
        std::vector<int> brute;
        for (int i = 0; i < physics->moduleCount(); ++i)
          if ((physics->T_world_module(i).translation().head<2>() - c).norm() <= r) brute.push_back(i);
        ASSERT_EQ(physics->modulesNear(c, r), brute) << "seed " << seed << " round " << round << " query " << q;
      }
    }
  }
}

TEST(PlanarPhysics, GridQueriesEqualBox2dsOwnRayCastAndQueryAabb) {
  // The same seeded world twice: sensor queries on the grid, and through b2World::RayCast / QueryAABB.
  auto spec = specCopy();
  const std::uint64_t seed = 314;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.8, 1.8), yaw(-M_PI, M_PI), s(0, 0.15);
  std::vector<Pose2> poses;
  for (int i = 0; i < 150; ++i) poses.emplace_back(u(rng), u(rng), yaw(rng));
  planner::Obstacle box;
  box.center = Eigen::Vector3d(0.4, -0.3, 0.1);
  box.size = Eigen::Vector3d(0.5, 0.2, 0.2);
  box.yaw = 0.3;
  WorldState w = freeWorld(spec, poses, 4.0, {box});
  w.modules.erase(std::remove_if(w.modules.begin(), w.modules.end(),
                                 [&](const planner::WorldModule& m) {
                                   const Eigen::Vector2d d = Eigen::Rotation2Dd(-box.yaw) *
                                                             (m.T_world_module.translation() - box.center).head<2>();
                                   return std::abs(d.x()) < 0.35 && std::abs(d.y()) < 0.2;
                                 }),
                  w.modules.end());
  PlanarPhysicsOptions grid_options, box2d_options;
  box2d_options.query_grid = false;
  auto grid = makePlanarPhysics(w, grid_options), ref = makePlanarPhysics(w, box2d_options);
  for (int i = 0; i < grid->moduleCount(); ++i) {
    const WheelCommand c{s(rng), s(rng)};
    grid->setWheels(i, c);
    ref->setWheels(i, c);
  }
  int hits = 0;
  for (int round = 0; round < 3; ++round) {
    for (int k = 0; k < 40; ++k) {
      grid->step(0.01);
      ref->step(0.01);
    }
    for (int q = 0; q < 400; ++q) {
      const Eigen::Vector3d o(u(rng), u(rng), 0);
      const double a = yaw(rng), range = 3 * s(rng) / 0.15;
      const int ignore = q % 3 == 0 ? -1 : static_cast<int>(rng() % static_cast<unsigned>(grid->moduleCount()));
      const RayHit g = grid->rayCast(o, Eigen::Vector3d(std::cos(a), std::sin(a), 0), range, ignore);
      const RayHit r = ref->rayCast(o, Eigen::Vector3d(std::cos(a), std::sin(a), 0), range, ignore);
      SCOPED_TRACE("seed " + std::to_string(seed) + " round " + std::to_string(round) + " query " + std::to_string(q));
      ASSERT_EQ(g.hit, r.hit);
      ASSERT_NEAR(g.distance, r.distance, 1e-5);
      if (std::abs(g.distance - r.distance) < 1e-9) {  // not a tie broken differently
        ASSERT_EQ(g.module, r.module);
        ASSERT_EQ(g.obstacle, r.obstacle);
      }
      hits += g.hit;
      const Eigen::Vector2d c = o.head<2>();
      ASSERT_EQ(grid->modulesNear(c, range / 3), ref->modulesNear(c, range / 3));
    }
    for (int i = 0; i < grid->moduleCount(); ++i)
      ASSERT_EQ(grid->activeFaceContact(i, 0.002), ref->activeFaceContact(i, 0.002)) << "module " << i;
  }
  EXPECT_GT(hits, 300);
}

TEST(PlanarPhysics, LockSnapsToTheDockedPoseAndReleaseKeepsCountAndPoses) {
  auto spec = specCopy();
  WorldState w = freeWorld(spec, {Pose2(0, 0, 0.3), Pose2(1, 1, 0)});
  const int c2 = spec->faceIndex("C2");
  const auto dock = planner::floorDock(w, 0, c2);
  ASSERT_TRUE(dock.has_value());
  // The active module close to the docked pose (1 mm aside, 0.01 rad off, 1 mm short), as after a latch.
  Pose2 near = dock->docked;
  near += Pose2(0.001, -0.001, 0.01);
  w.modules[1].T_world_module = planner::uprightPose(*spec, near);
  auto physics = makePlanarPhysics(w);
  const Connection c{1, 0, c2, dock->orientation, 0};
  physics->lock(c);
  ASSERT_EQ(physics->connections().size(), 1u);
  const WorldState locked = physics->worldState();
  EXPECT_EQ(locked.size(), 2);
  // To float precision: Box2D keeps the passive module's pose in floats.
  EXPECT_LT((physics->T_world_module(1).matrix() - dock->T_world_active.matrix()).cwiseAbs().maxCoeff(), 1e-6);
  // Oracle: forward kinematics of the component's assembly from the passive module.
  const auto comps = planner::components(locked);
  ASSERT_EQ(comps.size(), 1u);
  const KinematicTree tree = buildKinematicTree(planner::componentAssembly(locked, comps[0]));
  KinematicsData data(tree);
  forwardKinematics(tree, data, planner::componentAlpha(locked, comps[0]));
  EXPECT_LT((data.T_world_frame[1][0].matrix() - physics->T_world_module(1).matrix()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((physics->T_world_module(0).matrix() - w.modules[0].T_world_module.matrix()).cwiseAbs().maxCoeff(), 1e-6);
  // The pair is one body now: the active module's wheels do nothing.
  physics->setWheels(1, {0.1, 0.1});
  for (int k = 0; k < 50; ++k) physics->step(0.01);
  EXPECT_LT(physics->speed(1), 1e-6);
  std::vector<Eigen::Isometry3d> before;
  for (int i = 0; i < 2; ++i) before.push_back(physics->T_world_module(i));
  physics->release(0);  // not docked by its C0: nothing
  EXPECT_EQ(physics->connections().size(), 1u);
  physics->release(1);
  EXPECT_TRUE(physics->connections().empty());
  EXPECT_EQ(physics->moduleCount(), 2);
  EXPECT_EQ(planner::components(physics->worldState()).size(), 2u);
  for (int i = 0; i < 2; ++i)
    EXPECT_LT((physics->T_world_module(i).matrix() - before[i].matrix()).cwiseAbs().maxCoeff(), 1e-6) << i;
  // Free again: the active module backs away (forward would push C0 into the passive module).
  physics->setWheels(1, {-0.1, -0.1});
  for (int k = 0; k < 50; ++k) physics->step(0.01);
  EXPECT_NEAR(physics->speed(1), 0.1, 1e-4);
  EXPECT_THROW(physics->lock({5, 0, c2, 0, 0}), std::invalid_argument);
  physics->lock(c);
  try {
    physics->lock({1, 0, spec->faceIndex("C3"), 0, 0});
    ADD_FAILURE() << "a second dock of module 1's C0 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("active face of module 1 is already docked"), std::string::npos) << e.what();
  }
  EXPECT_EQ(physics->connections().size(), 1u);

}

// The sensor grid follows the modules, not the floor: on a 2000 m floor a step and its queries cost what they
// cost on a small one (a grid of 0.25 m cells over the floor was 64 million cells rebuilt each step). Oracle
// for the rays: the walls' planes at +-(size / 2), and Box2D's own b2World::RayCast.
TEST(PlanarPhysics, ALargeFloorCostsWhatTheModulesCostAndAFloorBeyondFloatPrecisionIsRefused) {
  auto spec = specCopy();
  const double floor = 2000;
  const WorldState w = freeWorld(spec, {Pose2(0, 0, 0), Pose2(900, 0, 0.5), Pose2(-900, 900, -1)}, floor);
  PlanarPhysicsOptions box2d;
  box2d.query_grid = false;
  auto physics = makePlanarPhysics(w), ref = makePlanarPhysics(w, box2d);
  const double inf = std::numeric_limits<double>::infinity();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 20; ++k) {
    physics->setWheels(0, {0.1, 0.1});
    physics->step(0.01);
    // From beside module 0 towards +x (module 1 is at y = 0: pass above it), -y, and -x.
    const RayHit east = physics->rayCast(Eigen::Vector3d(0.5, 5, 0), Eigen::Vector3d(1, 0, 0), inf, -1);
    ASSERT_TRUE(east.hit) << "step " << k;
    EXPECT_EQ(east.module, -1);
    EXPECT_EQ(east.obstacle, -1);
    EXPECT_NEAR(east.distance, 0.5 * floor - 0.5, 1e-3) << "step " << k;
    ASSERT_EQ(physics->modulesNear(Eigen::Vector2d(0, 0), inf), (std::vector<int>{0, 1, 2})) << "step " << k;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 1.0) << "20 steps and their queries on a " << floor << " m floor";
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(-1, 0, 0),
                                   Eigen::Vector3d(0.6, 0.8, 0)})
    for (double range : {inf, 1e30, 3000.0, 999.0}) {
      const Eigen::Vector3d o(0.5, 5, 0);
      const RayHit g = physics->rayCast(o, d, range, -1), r = ref->rayCast(o, d, range, -1);
      SCOPED_TRACE("direction " + std::to_string(d.x()) + " " + std::to_string(d.y()) + " range " + std::to_string(range));
      ASSERT_EQ(g.hit, r.hit);
      if (!g.hit) {
        EXPECT_EQ(g.distance, range);
        EXPECT_EQ(r.distance, range);
        continue;
      }
      EXPECT_NEAR(g.distance, r.distance, 1e-3);
      // The wall's plane the ray meets first.
      const double tx = d.x() != 0 ? (std::copysign(0.5 * floor, d.x()) - o.x()) / d.x() : inf;
      const double ty = d.y() != 0 ? (std::copysign(0.5 * floor, d.y()) - o.y()) / d.y() : inf;
      EXPECT_NEAR(g.distance, std::min(tx, ty), 1e-3);
    }
  // Far floors, obstacles and modules: refused (Box2D would hold their positions to millimetres, and a grid
  // over them did not fit in memory).
  auto refused = [](const WorldState& bad, const std::string& what) {
    try {
      makePlanarPhysics(bad);
      ADD_FAILURE() << what << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("1638.4 m"), std::string::npos) << e.what();
    }
  };
  refused(freeWorld(spec, {Pose2(0, 0, 0)}, 20000), "a 20000 m floor");
  refused(freeWorld(spec, {Pose2(0, 0, 0)}, 3300), "a 3300 m floor");
  planner::Obstacle far_box;
  far_box.center = Eigen::Vector3d(1638, 0, 0.1);
  far_box.size = Eigen::Vector3d(1, 1, 0.2);
  refused(freeWorld(spec, {Pose2(0, 0, 0)}, 4, {far_box}), "an obstacle at 1638 m");
  refused(freeWorld(spec, {Pose2(0, 1e6, 0)}, 4), "a module at 1e6 m");
  EXPECT_NO_THROW(makePlanarPhysics(freeWorld(spec, {Pose2(1600, -1600, 0)}, 3270)));
}

// A radius of 1e9 or infinity finds every module (the cell range was converted to int before its clamp);
// a ray of infinite range is the ray of a range that reaches the walls. Oracle: brute force, both query paths.
TEST(PlanarPhysics, HugeAndInfiniteRadiiAndRangesAnswerAsLargeFiniteOnes) {
  auto spec = specCopy();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.8, 1.8), yaw(-M_PI, M_PI);
  std::vector<Pose2> poses;
  for (int i = 0; i < 40; ++i) poses.emplace_back(u(rng), u(rng), yaw(rng));
  const WorldState w = freeWorld(spec, poses);
  PlanarPhysicsOptions box2d;
  box2d.query_grid = false;
  std::vector<int> all(40);
  std::iota(all.begin(), all.end(), 0);
  const double inf = std::numeric_limits<double>::infinity();
  for (const PlanarPhysicsOptions& options : {PlanarPhysicsOptions{}, box2d}) {
    auto physics = makePlanarPhysics(w, options);
    SCOPED_TRACE(options.query_grid ? "grid" : "box2d");
    for (double r : {10.0, 1e9, 1e300, inf}) {
      EXPECT_EQ(physics->modulesNear(Eigen::Vector2d(0.3, -0.2), r), all) << "radius " << r;
      EXPECT_EQ(physics->modulesNear(Eigen::Vector2d(1e8, -1e8), r).size(), r > 1e8 ? 40u : 0u) << "radius " << r;
    }
    EXPECT_TRUE(physics->modulesNear(Eigen::Vector2d(0.3, -0.2), -inf).empty());
    for (int q = 0; q < 100; ++q) {
      const Eigen::Vector3d o(u(rng), u(rng), 0);
      const double a = yaw(rng);
      const Eigen::Vector3d d(std::cos(a), std::sin(a), 0);
      const RayHit finite = physics->rayCast(o, d, 10.0, q % 40), infinite = physics->rayCast(o, d, inf, q % 40);
      SCOPED_TRACE("seed 5 query " + std::to_string(q));
      ASSERT_TRUE(finite.hit);  // the walls are within 10 m
      ASSERT_TRUE(infinite.hit);
      EXPECT_NEAR(infinite.distance, finite.distance, 1e-6);
      EXPECT_EQ(infinite.module, finite.module);
      EXPECT_EQ(infinite.obstacle, finite.obstacle);
    }
  }
  // Without obstacles the grid skips the walls for a ray that stays inside the floor: the same answers as
  // Box2D's own ray cast, near the walls too.
  auto grid = makePlanarPhysics(w), ref = makePlanarPhysics(w, box2d);
  std::uniform_real_distribution<double> edge(1.7, 2.0), range(0.01, 0.6);
  int walls = 0;
  for (int q = 0; q < 400; ++q) {
    const Eigen::Vector3d o(q % 2 ? u(rng) : std::copysign(edge(rng), u(rng)), q % 2 ? std::copysign(edge(rng), u(rng)) : u(rng), 0);
    const double a = yaw(rng), r = range(rng);
    const Eigen::Vector3d d(std::cos(a), std::sin(a), 0);
    const RayHit g = grid->rayCast(o, d, r, -1), b = ref->rayCast(o, d, r, -1);
    SCOPED_TRACE("seed 5 wall query " + std::to_string(q));
    ASSERT_EQ(g.hit, b.hit);
    ASSERT_NEAR(g.distance, b.distance, 1e-5);
    ASSERT_EQ(g.module, b.module);
    walls += g.hit && g.module < 0;
  }
  EXPECT_GT(walls, 50);
}

// A release keeps the group's velocity field: each part moves on as the group did at its points (each part
// had the velocity at its first module's origin as its centre-of-mass velocity, off by w x (com - origin)).
// A turning module docks on the end of a four-module chain, so the five spin together; releasing the middle
// leaves {c1, c2} and {c3, c4, free}: the speed at every module's origin, two per part (which fixes a rigid
// part's velocity and angular velocity), is what it was.
TEST(PlanarPhysics, ReleaseOfASpinningAssemblyKeepsEachPartsVelocityField) {
  auto spec = specCopy();
  const int c2 = spec->faceIndex("C2");
  WorldState w = chainWorld(spec, 4, Pose2(0, 0.2, 0), {Pose2(1.2, -1, 0)});
  auto dock = planner::floorDock(w, 3, c2);
  ASSERT_TRUE(dock.has_value());
  auto physics = makePlanarPhysics(w);
  physics->setWheels(4, {-0.1, 0.1});  // turn in place
  for (int k = 0; k < 40; ++k) physics->step(0.01);
  physics->lock({4, 3, c2, dock->orientation, 0});
  ASSERT_EQ(planner::components(physics->worldState()).size(), 1u);
  std::vector<double> before(5);
  for (int i = 0; i < 5; ++i) before[static_cast<size_t>(i)] = physics->speed(i);
  // Spinning: the speeds differ along the chain.
  const auto [lo, hi] = std::minmax_element(before.begin(), before.end());
  ASSERT_GT(*hi - *lo, 1e-3) << "speeds " << before[0] << " .. " << before[4];
  physics->release(2);
  ASSERT_EQ(planner::components(physics->worldState()).size(), 2u);
  for (int i = 0; i < 5; ++i)
    EXPECT_NEAR(physics->speed(i), before[static_cast<size_t>(i)], 1e-6 + 1e-5 * before[static_cast<size_t>(i)])
        << "module " << i;
  // And again from the five-module part down to single modules.
  physics->release(3);
  physics->release(4);
  std::vector<double> mid(5);
  for (int i = 0; i < 5; ++i) mid[static_cast<size_t>(i)] = physics->speed(i);
  for (int i = 0; i < 5; ++i)
    EXPECT_NEAR(mid[static_cast<size_t>(i)], before[static_cast<size_t>(i)], 1e-6 + 1e-5 * before[static_cast<size_t>(i)])
        << "module " << i << " after all releases";
}

TEST(PlanarPhysics, ReleaseInAChainSplitsItIntoItsParts) {
  auto spec = specCopy();
  auto physics = makePlanarPhysics(chainWorld(spec, 4, Pose2(0, 0.2, 0)));
  std::vector<Eigen::Isometry3d> before;
  for (int i = 0; i < 4; ++i) before.push_back(physics->T_world_module(i));
  physics->release(2);  // c3 off c2: {c1, c2} and {c3, c4}
  EXPECT_EQ(physics->connections().size(), 2u);
  const auto comps = planner::components(physics->worldState());
  ASSERT_EQ(comps.size(), 2u);
  EXPECT_EQ(comps[0], (std::vector<int>{0, 1}));
  EXPECT_EQ(comps[1], (std::vector<int>{2, 3}));
  for (int i = 0; i < 4; ++i)
    EXPECT_LT((physics->T_world_module(i).matrix() - before[i].matrix()).cwiseAbs().maxCoeff(), 1e-6) << i;
  physics->release(3);  // c4 free and upright: it drives
  physics->setWheels(3, {-0.05, -0.05});
  for (int k = 0; k < 100; ++k) physics->step(0.01);
  EXPECT_NEAR(physics->speed(3), 0.05, 1e-4);
  EXPECT_LT(physics->speed(0), 1e-6);
}

TEST(PlanarPhysics, AJointOfATwoModuleAssemblyMovesAtJointVelocity) {
  auto spec = specCopy();
  WorldState w = chainWorld(spec, 2, Pose2(0, 0, 0));
  auto physics = makePlanarPhysics(w);
  const double dt = 0.01, v = spec->joint.velocity, target = -0.5;
  // c2's U_b (its C2 is free): a light load. (Positive angles put U_b's lower edge under the wheels' plane.)
  physics->setJointTarget(1, target);
  for (int k = 1; k <= 80; ++k) {
    physics->step(dt);
    const double expected = std::max(-v * k * dt, target);
    ASSERT_NEAR(physics->alpha(1), expected, 1e-12) << "step " << k;
    ASSERT_EQ(physics->motorState(1), -v * (k - 1) * dt > target + 1e-12 ? MotorState::Moving : MotorState::Idle) << k;
  }
  // Poses: the planner's setComponentJoints on the start at the reached angles (the body has not moved).
  WorldState oracle = w;
  planner::setComponentJoints(oracle, {0, 1}, Eigen::Vector2d(0, target));
  for (int i = 0; i < 2; ++i)
    EXPECT_LT((physics->T_world_module(i).matrix() - oracle.modules[static_cast<size_t>(i)].T_world_module.matrix())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-6)
        << i;
  // Targets are clamped to the joint limits.
  physics->setJointTarget(1, -10.0);
  for (int k = 0; k < 200; ++k) physics->step(dt);
  EXPECT_NEAR(physics->alpha(1), spec->joint.lower, 1e-12);
  EXPECT_EQ(physics->motorState(1), MotorState::Idle);
}

TEST(PlanarPhysics, ALoadBeyondTheRatingStallsWhereThePlannersLoadRatioExceedsOne) {
  // A four-module caterpillar holds its tail (c3, c4) up on c2's joint at -1.5 rad and lowers it towards
  // -0.5: the tail's lever grows, and the planner's load ratio (dynamics::contactStatics, default rating)
  // passes 1 on the way (about -1.05 rad), before the angles where the chain would tip. The physics must
  // stall at the first step whose angles contactStatics() refuses, and nowhere before.
  auto spec = specCopy();
  const int n = 4;
  const double dt = 0.01, v = spec->joint.velocity, start = -1.5, target = -0.5;
  const WorldState w = chainWorld(spec, n, Pose2(0, 0.2, 0), {}, Eigen::Vector4d(0, start, 0, 0));
  const dynamics::Model model =
      dynamics::buildModel(buildKinematicTree(planner::componentAssembly(w, planner::components(w)[0])));
  dynamics::ContactStaticsData data(model);
  int expected_stall = -1;  // the first step the planner's function refuses
  dynamics::ContactStaticsStatus why = dynamics::ContactStaticsStatus::Feasible;
  for (int k = 1; start + k * v * dt < target; ++k) {
    const dynamics::ContactStaticsResult r =
        dynamics::contactStatics(model, data, Eigen::Vector4d(0, start + k * v * dt, 0, 0));
    if (!r.feasible) {
      expected_stall = k;
      why = r.status;
      break;
    }
  }
  ASSERT_GT(expected_stall, 10);
  ASSERT_EQ(why, dynamics::ContactStaticsStatus::Overloaded) << "the stall must come from the rating";
  auto physics = makePlanarPhysics(w);
  physics->setJointTarget(1, target);
  for (int k = 1; k < expected_stall; ++k) {
    physics->step(dt);
    ASSERT_EQ(physics->motorState(1), MotorState::Moving) << "step " << k;
  }
  const double held = physics->alpha(1);
  EXPECT_NEAR(held, start + (expected_stall - 1) * v * dt, 1e-12);
  for (int k = 0; k < 20; ++k) {
    physics->step(dt);
    ASSERT_EQ(physics->motorState(1), MotorState::Stalled);
    ASSERT_EQ(physics->alpha(1), held);
  }
  // Lifting again (back towards -1.5) the load falls: the motor moves.
  physics->setJointTarget(1, start);
  physics->step(dt);
  EXPECT_EQ(physics->motorState(1), MotorState::Moving);
  EXPECT_NEAR(physics->alpha(1), held - v * dt, 1e-12);
}

TEST(PlanarPhysics, ADeadModuleBrakesAndIgnoresCommands) {
  auto spec = specCopy();
  auto physics = makePlanarPhysics(freeWorld(spec, {Pose2(0, 0, 0)}));
  physics->setWheels(0, {0.15, 0.15});
  for (int k = 0; k < 100; ++k) physics->step(0.01);
  ASSERT_NEAR(physics->speed(0), 0.15, 1e-4);
  physics->kill(0);
  physics->setWheels(0, {0.15, 0.15});
  physics->setJointTarget(0, 1.0);
  // Stopped wheels: the floor friction (mu g / 2 = 3.9 m/s^2) stops it within a step.
  for (int k = 0; k < 5; ++k) physics->step(0.01);
  EXPECT_LT(physics->speed(0), 1e-6);
  EXPECT_EQ(physics->alpha(0), 0.0);
  EXPECT_EQ(physics->motorState(0), MotorState::Idle);
}

// Random wanderers that turn away from what their forward ray sees.
std::vector<double> wanderRun(std::uint64_t seed) {
  auto spec = specCopy();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.4, 1.4), yaw(-M_PI, M_PI), s(0.02, 0.12);
  std::vector<Pose2> poses;
  for (int i = 0; i < 120; ++i) poses.emplace_back(u(rng), u(rng), yaw(rng));
  auto physics = makePlanarPhysics(freeWorld(spec, poses, 3.0));
  std::vector<double> out;
  for (int k = 0; k < 300; ++k) {
    for (int i = 0; i < physics->moduleCount(); ++i) {
      const Pose2 p = physics->pose2(i);
      const Eigen::Vector2d f = forwardOf(p.z());
      const Eigen::Vector3d o = physics->T_world_module(i) * Eigen::Vector3d(0, 0.05, 0);
      const RayHit h = physics->rayCast(o, Eigen::Vector3d(f.x(), f.y(), 0), 0.3, i);
      if (h.hit && h.distance < 0.1)
        physics->setWheels(i, {-0.05, 0.05});
      else if (k % 50 == 0)
        physics->setWheels(i, {s(rng), s(rng)});
    }
    physics->step(0.01);
  }
  for (int i = 0; i < physics->moduleCount(); ++i) {
    const Eigen::Isometry3d T = physics->T_world_module(i);
    out.insert(out.end(), T.data(), T.data() + 16);
  }
  return out;
}

TEST(PlanarPhysics, TwoRunsAreBitIdentical) {
  const std::vector<double> a = wanderRun(7), b = wanderRun(7);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  EXPECT_NE(std::memcmp(a.data(), wanderRun(8).data(), a.size() * sizeof(double)), 0);
}

TEST(PlanarPhysics, ConcurrentQueriesAgreeWithSerialOnes) {
  auto spec = specCopy();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.8, 1.8), yaw(-M_PI, M_PI);
  std::vector<Pose2> poses;
  for (int i = 0; i < 300; ++i) poses.emplace_back(u(rng), u(rng), yaw(rng));
  const WorldState w = freeWorld(spec, poses);
  auto serial_physics = makePlanarPhysics(w), parallel_physics = makePlanarPhysics(w);
  for (auto* p : {serial_physics.get(), parallel_physics.get()}) {
    for (int i = 0; i < 300; ++i) p->setWheels(i, {0.1, 0.05});
    for (int k = 0; k < 10; ++k) p->step(0.01);
  }
  auto probe = [&](const Physics* physics, int i) {
    const Pose2 p = physics->pose2(i);
    const RayHit h = physics->rayCast(physics->T_world_module(i).translation(),
                                      Eigen::Vector3d(-std::sin(p.z()), std::cos(p.z()), 0), 2.0, i);
    return h.distance + 10 * h.module + static_cast<double>(physics->modulesNear(p.head<2>(), 0.5).size()) +
           (physics->activeFaceContact(i, 0.002) ? 1000 : 0);
  };
  std::vector<double> serial(300), parallel(300);
  for (int i = 0; i < 300; ++i) serial[static_cast<size_t>(i)] = probe(serial_physics.get(), i);
  // The first queries after the step race to build the grid.
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int i = t; i < 300; i += 4) parallel[static_cast<size_t>(i)] = probe(parallel_physics.get(), i);
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(serial, parallel);
}

}  // namespace
}  // namespace m2r::swarm
