// The MuJoCo physics (swarm/include/m2r/swarm/mujoco_physics.hpp). Oracles: the module file's mass and COM
// against MuJoCo's compiled model, the docked transform of topology/docking.hpp against the welded bodies,
// the differential drive's kinematics (v = rim speed, omega = 2 v / track), the floor statics' load ratio
// (dynamics/contact_statics.hpp, as the planner checks joint motions) against the motor's stall, ray
// distances against hand geometry, the recording's independent re-check (swarm/src/recording_check.cpp) of a
// run with pushing contacts, the sum of the step() calls' dt against time(), and a second run for determinism.
#include "m2r/swarm/mujoco_physics.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/planner/scene.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/swarm/recording.hpp"
#include "m2r/topology/docking.hpp"
#include "m2r/topology/kinematic_tree.hpp"
#include "m2r/topology/se3.hpp"

namespace m2r::swarm {
namespace {

planner::WorldState worldOf(const std::string& yaml) {
  return planner::worldFromScene(planner::parseScene(yaml, "<test scene>"));
}

planner::WorldState exampleWorld(const std::string& name) {
  return planner::worldFromScene(
      planner::loadScene(std::string(M2R_SOURCE_DIR) + "/examples/scenes/" + name + ".yaml"));
}

double yawOf(const Eigen::Isometry3d& T) { return std::atan2(T(1, 0), T(0, 0)); }

double angleOf(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle(); }

/// Frame 1 (U_b) of a module in the world.
Eigen::Isometry3d frameB(const Physics& physics, const ModuleSpec& spec, int module) {
  return physics.T_world_module(module) * expRevolute(spec.joint.axis, spec.joint.point, physics.alpha(module));
}

/// Pose error of a dock: the active module's frame 0 against where the passive one's face frame puts it.
void dockError(const Physics& physics, const ModuleSpec& spec, const Connection& c, double& dist, double& angle) {
  const Eigen::Isometry3d T_passive =
      spec.face(c.face).frame == 0 ? physics.T_world_module(c.passive) : frameB(physics, spec, c.passive);
  const Eigen::Isometry3d expected = T_passive * T_activeUFrame_passiveUFrame(spec, c.face, c.orientation).inverse();
  const Eigen::Isometry3d actual = physics.T_world_module(c.active);
  dist = (expected.translation() - actual.translation()).norm();
  angle = angleOf(expected.linear().transpose() * actual.linear());
}

void run(Physics& physics, double seconds) { physics.step(seconds); }

TEST(MujocoPhysics, MjcfOfTheExampleScenesCompilesWithTheModuleFilesMassAndPoses) {
  for (const char* name : {"six-free", "caterpillar"}) {
    SCOPED_TRACE(name);
    const planner::WorldState world = exampleWorld(name);
    const std::string xml = worldToMjcf(world);
    // Compile the text on its own: total mass and centre of mass are the module file's.
    const std::string path =
        (std::filesystem::temp_directory_path() / ("m2r_mujoco_physics_" + std::to_string(::getpid()) + ".xml"))
            .string();
    {
      std::ofstream out(path);
      out << xml;
    }
    char error[1000] = "";
    mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
    std::filesystem::remove(path);
    ASSERT_NE(m, nullptr) << error;
    mjData* d = mj_makeData(m);
    mj_forward(m, d);
    const ModuleSpec& spec = *world.spec;
    double mass = 0;
    for (int b = 1; b < m->nbody; ++b) mass += m->body_mass[b];
    EXPECT_NEAR(mass, world.size() * spec.mass(), 1e-12);
    const Eigen::Vector3d com_module =
        (spec.frames[0].mass * spec.frames[0].com + spec.frames[1].mass * spec.frames[1].com) / spec.mass();
    for (int k = 0; k < world.size(); ++k) {
      const int body = mj_name2id(m, mjOBJ_BODY, (world.modules[k].id + ".a").c_str());
      ASSERT_GE(body, 0);
      const Eigen::Vector3d com(d->subtree_com[3 * body], d->subtree_com[3 * body + 1], d->subtree_com[3 * body + 2]);
      EXPECT_LT((com - world.modules[k].T_world_module * com_module).norm(), 1e-12) << world.modules[k].id;
    }
    EXPECT_EQ(m->neq, static_cast<int>(world.connections.size()));
    mj_deleteData(d);
    mj_deleteModel(m);

    // The physics starts where the world stands, docks included, and holds the docked transforms.
    auto physics = makeMujocoPhysics(world);
    EXPECT_STREQ(physics->name(), "mujoco");
    ASSERT_EQ(physics->moduleCount(), world.size());
    for (int k = 0; k < world.size(); ++k) {
      EXPECT_LT((physics->T_world_module(k).matrix() - world.modules[k].T_world_module.matrix()).cwiseAbs().maxCoeff(),
                1e-9);
      EXPECT_NEAR(physics->alpha(k), world.modules[k].alpha, 1e-12);
    }
    ASSERT_EQ(physics->connections().size(), world.connections.size());
    run(*physics, 0.5);
    for (const Connection& c : physics->connections()) {
      double dist = 0, angle = 0;
      dockError(*physics, spec, c, dist, angle);
      EXPECT_LT(dist, 1e-4);
      EXPECT_LT(angle, 1e-3);
    }
    for (int k = 0; k < world.size(); ++k) {
      EXPECT_GT(physics->T_world_module(k)(2, 2), 0.999) << "module " << k << " tipped";
      EXPECT_LT(
          (physics->T_world_module(k).translation() - world.modules[k].T_world_module.translation()).head<2>().norm(),
          1e-3);
    }
    const planner::WorldState now = physics->worldState();
    EXPECT_EQ(now.connections.size(), world.connections.size());
    EXPECT_EQ(now.size(), world.size());
  }
}

TEST(MujocoPhysics, LockRefusesATakenActiveFaceOrPassiveFace) {
  const planner::WorldState world = exampleWorld("six-free");
  const ModuleSpec& spec = *world.spec;
  const int c2 = spec.faceIndex("C2"), c1 = spec.faceIndex("C1");
  MujocoPhysicsOptions options;
  options.candidate_docks = {{.active = 1, .passive = 0, .face = c2},
                             {.active = 1, .passive = 2, .face = c1},
                             {.active = 3, .passive = 0, .face = c2}};
  auto physics = makeMujocoPhysics(world, options);
  physics->lock(options.candidate_docks[0]);
  EXPECT_THROW(physics->lock(options.candidate_docks[1]), std::logic_error);  // f2's C0 is docked
  EXPECT_THROW(physics->lock(options.candidate_docks[2]), std::logic_error);  // f1's C2 is taken
  EXPECT_EQ(physics->connections().size(), 1u);
  physics->release(0);  // f1's C0 is not docked: no-op
  EXPECT_EQ(physics->connections().size(), 1u);
  physics->release(1);
  EXPECT_TRUE(physics->connections().empty());
  options.candidate_docks = {{.active = 1, .passive = 1, .face = c2}};
  EXPECT_THROW(makeMujocoPhysics(world, options), std::invalid_argument);
  options.candidate_docks = {{.active = 1, .passive = 0, .face = spec.activeFace()}};
  EXPECT_THROW(makeMujocoPhysics(world, options), std::invalid_argument);
}

TEST(MujocoPhysics, RefusesTooManyModules) {
  const planner::WorldState world = exampleWorld("six-free");
  MujocoPhysicsOptions options;
  options.max_modules = 5;
  try {
    makeMujocoPhysics(world, options);
    FAIL() << "6 modules accepted with max_modules = 5";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 5 modules, the world has 6"), std::string::npos) << e.what();
  }
}

TEST(MujocoPhysics, FreeModuleAtRestStaysUprightOnItsWheels) {
  const planner::WorldState world =
      worldOf("assemblies:\n  - {assembly: {modules: [f1]}, pose: {x: 0.2, y: -0.3, yaw: 0.7}}\n");
  auto physics = makeMujocoPhysics(world);
  const Eigen::Isometry3d T0 = world.modules[0].T_world_module;
  double worst = 0;
  for (int i = 0; i < 200; ++i) {
    physics->step(0.01);
    worst = std::max(worst, (physics->T_world_module(0).translation() - T0.translation()).head<2>().norm());
  }
  EXPECT_LT(worst, 1e-3);
  const Eigen::Isometry3d T = physics->T_world_module(0);
  EXPECT_GT(T(2, 2), 0.9999);
  EXPECT_NEAR(yawOf(T), 0.7, 1e-3);
  std::printf("at rest after 2 s: drift %.3g m, sunk %.3g m\n", worst, T0.translation().z() - T.translation().z());
  // Sunk into the soft floor contact by well under a millimetre, not through it.
  EXPECT_NEAR(T.translation().z(), T0.translation().z(), 1e-3);
  EXPECT_LT(physics->speed(0), 1e-4);
  EXPECT_EQ(physics->motorState(0), MotorState::Idle);
}

TEST(MujocoPhysics, DrivesStraightAtTheCommandedSpeed) {
  const planner::WorldState world = worldOf("assemblies:\n  - {assembly: {modules: [f1]}, pose: {x: 0, y: -0.8}}\n");
  auto physics = makeMujocoPhysics(world);
  const double v = 0.1;
  physics->setWheels(0, {v, v});
  physics->step(1.0);  // 0.2 s to reach v at 0.5 m/s^2, then steady
  const Eigen::Isometry3d T1 = physics->T_world_module(0);
  EXPECT_NEAR(physics->speed(0), v, 0.05 * v);
  physics->step(10.0);
  const Eigen::Isometry3d T2 = physics->T_world_module(0);
  const Eigen::Vector2d travel = (T2.translation() - T1.translation()).head<2>();
  EXPECT_NEAR(travel.norm() / 10.0, v, 0.05 * v);
  EXPECT_GT(travel.y(), 0.9);  // forward is +y at yaw 0
  EXPECT_LT(std::abs(yawOf(T2) - yawOf(T1)), 0.02);
  EXPECT_LT(std::abs(travel.x()), 0.02);
  EXPECT_NEAR(physics->speed(0), v, 0.05 * v);
  // A command beyond the rim speed limit is clamped to it.
  physics->setWheels(0, {1.0, 1.0});
  physics->step(1.0);
  EXPECT_NEAR(physics->speed(0), physics->worldState().spec->wheels.max_speed, 0.05 * v);
}

TEST(MujocoPhysics, TurnsInPlaceAtTwiceTheRimSpeedOverTheTrack) {
  const planner::WorldState world = worldOf("assemblies:\n  - {assembly: {modules: [f1]}, pose: {x: 0, y: 0}}\n");
  const WheelSpec& wheels = world.spec->wheels;
  auto physics = makeMujocoPhysics(world);
  const double v = 0.05;
  physics->setWheels(0, {-v, v});  // left back, right forward: counter-clockwise
  physics->step(0.5);
  // It turns about the midpoint of its driven wheels.
  Eigen::Vector3d axle = Eigen::Vector3d::Zero();
  for (const WheelContact& c : wheels.contacts)
    if (c.driven) axle += c.point / 2;
  const double yaw1 = yawOf(physics->T_world_module(0));
  const Eigen::Vector3d p1 = physics->T_world_module(0) * axle;
  double turned = 0, last = yaw1;
  for (int i = 0; i < 100; ++i) {
    physics->step(0.01);
    const double y = yawOf(physics->T_world_module(0));
    turned += std::remainder(y - last, 2 * M_PI);
    last = y;
  }
  const double omega = turned / 1.0;
  EXPECT_NEAR(omega, 2 * v / wheels.track, 0.1 * 2 * v / wheels.track);
  EXPECT_LT((physics->T_world_module(0) * axle - p1).head<2>().norm(), 0.005);
}

TEST(MujocoPhysics, KilledModuleStopsForGood) {
  const planner::WorldState world = worldOf(
      "assemblies:\n  - {assembly: {modules: [f1]}, pose: {x: 0, y: -0.5}}\n"
      "  - {assembly: {modules: [f2]}, pose: {x: 0.5, y: -0.5}}\n");
  auto physics = makeMujocoPhysics(world);
  for (int k = 0; k < 2; ++k) physics->setWheels(k, {0.1, 0.1});
  physics->setJointTarget(0, -0.5);  // lifts U_b's base off the floor side (+0.5 would tip it onto U_b)
  physics->step(0.4);
  ASSERT_GT(physics->speed(0), 0.05);
  const double alpha = physics->alpha(0);
  physics->kill(0);
  physics->setWheels(0, {0.1, 0.1});  // ignored from now on
  physics->setJointTarget(0, -1.0);
  physics->step(0.5);
  EXPECT_LT(physics->speed(0), 1e-3);
  EXPECT_NEAR(physics->alpha(0), alpha, 0.02);
  const Eigen::Vector3d p = physics->T_world_module(0).translation();
  physics->step(1.0);
  EXPECT_LT((physics->T_world_module(0).translation() - p).norm(), 1e-3);
  EXPECT_NEAR(physics->speed(1), 0.1, 0.005);  // the other one drives on
  EXPECT_THROW(physics->setWheels(1, {std::nan(""), 0}), std::invalid_argument);
  EXPECT_THROW(physics->setJointTarget(1, std::nan("")), std::invalid_argument);
}

TEST(MujocoPhysics, RayCastsFromSeveralThreadsAgreeWithOneThread) {
  auto physics = makeMujocoPhysics(exampleWorld("six-free"));
  physics->step(0.1);
  std::vector<RayHit> serial(64), parallel(64);
  auto cast = [&](int i) {
    const double a = 2 * M_PI * i / 64;
    return physics->rayCast({0, 0, 0.05}, {std::cos(a), std::sin(a), 0}, 3.0, -1);
  };
  for (int i = 0; i < 64; ++i) serial[i] = cast(i);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int i = t; i < 64; i += 4) parallel[i] = cast(i);
    });
  for (std::thread& t : threads) t.join();
  int modules = 0;
  for (int i = 0; i < 64; ++i) {
    EXPECT_EQ(serial[i].hit, parallel[i].hit) << i;
    EXPECT_EQ(serial[i].distance, parallel[i].distance) << i;
    EXPECT_EQ(serial[i].module, parallel[i].module) << i;
    modules += serial[i].module >= 0;
    EXPECT_TRUE(serial[i].hit) << "ray " << i << " left a walled floor";
  }
  EXPECT_GT(modules, 0);
}

// Two modules face to face as a dock would leave them: f2's C0 on f1's C2.
constexpr const char* kTouching =
    "assemblies:\n"
    "  - {assembly: {modules: [f1]}, pose: {x: 0, y: 0.05}}\n"
    "  - {assembly: {modules: [f2]}, pose: {x: 0, y: -0.05}}\n";

TEST(MujocoPhysics, LockedWeldKeepsTheDockedTransformAndReleaseLetsGo) {
  const planner::WorldState world = worldOf(kTouching);
  const ModuleSpec& spec = *world.spec;
  const Connection dock{.active = 1, .passive = 0, .face = spec.faceIndex("C2"), .orientation = 0};
  MujocoPhysicsOptions options;
  options.candidate_docks = {dock};
  auto physics = makeMujocoPhysics(world, options);
  EXPECT_TRUE(physics->connections().empty());
  double dist = 1, angle = 1;
  dockError(*physics, spec, dock, dist, angle);
  ASSERT_LT(dist, 1e-9) << "the scene is not at the docked pose";
  EXPECT_TRUE(physics->activeFaceContact(1, spec.sensors.micro_switch.travel));
  EXPECT_FALSE(physics->activeFaceContact(0, spec.sensors.micro_switch.travel));

  // Locking a dock that was not declared is a logic error that names it.
  try {
    physics->lock({.active = 0, .passive = 1, .face = spec.faceIndex("C2"), .orientation = 0});
    FAIL() << "an undeclared dock locked";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("C0 of f1 onto C2 of f2 (orientation 0)"), std::string::npos) << e.what();
  }

  physics->lock(dock);
  ASSERT_EQ(physics->connections().size(), 1u);
  physics->lock(dock);  // again: no change
  ASSERT_EQ(physics->connections().size(), 1u);
  // f2 may not drive while docked.
  physics->setWheels(1, {0.1, 0.1});
  physics->setJointTarget(0, 0.4);
  double worst_dist = 0, worst_angle = 0;
  for (int i = 0; i < 100; ++i) {
    physics->step(0.01);
    dockError(*physics, spec, dock, dist, angle);
    worst_dist = std::max(worst_dist, dist);
    worst_angle = std::max(worst_angle, angle);
  }
  std::printf("weld while f1's joint moves: worst %.3g m, %.3g rad\n", worst_dist, worst_angle);
  EXPECT_NEAR(physics->alpha(0), 0.4, 0.02);
  EXPECT_LT(worst_dist, 1e-3);
  EXPECT_LT(worst_angle, 0.01);
  EXPECT_LT(physics->speed(1), 0.02);
  physics->setJointTarget(0, 0.0);
  physics->setWheels(1, {0, 0});
  physics->step(1.0);
  EXPECT_NEAR(physics->alpha(0), 0.0, 0.02);

  // Released, f2 backs away on its wheels.
  physics->release(1);
  EXPECT_TRUE(physics->connections().empty());
  physics->setWheels(1, {-0.1, -0.1});
  physics->step(1.0);
  const double gap = (physics->T_world_module(1).translation() - physics->T_world_module(0).translation()).norm();
  EXPECT_GT(gap, 0.1 + 0.06);
  EXPECT_FALSE(physics->activeFaceContact(1, spec.sensors.micro_switch.travel));
}

TEST(MujocoPhysics, LockPullsTheActiveModuleIntoTheDockedPose) {
  // f2 3 mm to the side and 0.03 rad turned from the docked pose: within the latch's tolerances.
  const planner::WorldState world = worldOf(
      "assemblies:\n"
      "  - {assembly: {modules: [f1]}, pose: {x: 0, y: 0.05}}\n"
      "  - {assembly: {modules: [f2]}, pose: {x: 0.003, y: -0.0505, yaw: 0.03}}\n");
  const ModuleSpec& spec = *world.spec;
  const Connection dock{.active = 1, .passive = 0, .face = spec.faceIndex("C2"), .orientation = 0};
  MujocoPhysicsOptions options;
  options.candidate_docks = {dock};
  auto physics = makeMujocoPhysics(world, options);
  double dist = 0, angle = 0;
  dockError(*physics, spec, dock, dist, angle);
  ASSERT_GT(dist, 0.002);
  physics->lock(dock);
  physics->step(0.5);
  dockError(*physics, spec, dock, dist, angle);
  std::printf("lock from 3 mm / 0.03 rad off: after 0.5 s %.3g m, %.3g rad\n", dist, angle);
  EXPECT_LT(dist, 1e-4);
  EXPECT_LT(angle, 1e-3);
  for (int k = 0; k < 2; ++k) EXPECT_GT(physics->T_world_module(k)(2, 2), 0.999);
}

/// The floor statics' worst load ratio along the straight joint motion of one module of an assembly world.
double worstLoadRatio(const planner::WorldState& world, int module, double target) {
  const std::vector<int> comp = planner::components(world)[0];
  const Assembly a = planner::componentAssembly(world, comp);
  const dynamics::Model model = dynamics::buildModel(buildKinematicTree(a));
  dynamics::ContactStaticsData data(model);
  Eigen::VectorXd q = planner::componentAlpha(world, comp);
  const int j = static_cast<int>(std::find(comp.begin(), comp.end(), module) - comp.begin());
  double worst = 0;
  for (int i = 0; i <= 20; ++i) {
    q[j] = target * i / 20.0;
    const dynamics::ContactStaticsResult r = dynamics::contactStatics(model, data, q);
    if (std::getenv("M2R_TEST_VERBOSE"))
      std::printf("  q %.3f: %s, load ratio %.3f\n", q[j], dynamics::toString(r.status), r.load_ratio);
    worst = std::max(worst, r.load_ratio);
  }
  return worst;
}

TEST(MujocoPhysics, JointWithinItsRatingReachesTheTargetAndOverloadedStalls) {
  struct Case {
    const char* what;
    std::string yaml;
    int module;
    double target;
  };
  const std::string pair =
      "assemblies:\n"
      "  - assembly: {modules: [p1, p2], connections: [{active: p2, passive: p1, face: C2, orientation: 0}]}\n"
      "    pose: {x: 0, y: 0.05}\n";
  auto snake = [](int n) {
    std::string yaml = "assemblies:\n  - assembly:\n      modules: [s1";
    for (int i = 2; i <= n; ++i) yaml += ", s" + std::to_string(i);
    yaml += "]\n      connections:\n";
    for (int i = 2; i <= n; ++i)
      yaml += "        - {active: s" + std::to_string(i) + ", passive: s" + std::to_string(i - 1) +
              ", face: C2, orientation: 0}\n";
    return yaml + "    pose: {x: 0, y: " + std::to_string(0.05 * (n - 1)) + "}\n";
  };
  // Negative angles lift what hangs behind the module's U_b (positive ones would push it into the floor).
  const Case cases[] = {{"pair lifts p2's U_b", pair, 1, -0.8},
                        {"three-module snake lifts s2's U_b and s3", snake(3), 1, -0.5},
                        {"six-module snake lifts three modules behind s4", snake(6), 3, -0.6}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const planner::WorldState world = worldOf(c.yaml);
    const double ratio = worstLoadRatio(world, c.module, c.target);
    std::printf("%s: worst floor-statics load ratio %.3f\n", c.what, ratio);
    ASSERT_TRUE(ratio < 0.8 || ratio > 1.25) << "too close to the rating to tell: " << ratio;
    auto physics = makeMujocoPhysics(world);
    physics->setJointTarget(c.module, c.target);
    bool stalled = false;
    for (int i = 0; i < 200 && !stalled; ++i) {
      physics->step(0.01);
      stalled = physics->motorState(c.module) == MotorState::Stalled;
    }
    if (ratio < 1) {
      EXPECT_FALSE(stalled);
      EXPECT_NEAR(physics->alpha(c.module), c.target, 0.05);
      EXPECT_EQ(physics->motorState(c.module), MotorState::Idle);
    } else {
      EXPECT_TRUE(stalled) << "alpha " << physics->alpha(c.module);
      EXPECT_LT(std::abs(physics->alpha(c.module)), std::abs(c.target) - 0.1);
      // It stays stalled on the same target.
      physics->setJointTarget(c.module, c.target);
      physics->step(0.2);
      EXPECT_EQ(physics->motorState(c.module), MotorState::Stalled);
    }
  }
}

TEST(MujocoPhysics, RayCastMeetsModulesObstaclesAndWallsWhereHandGeometryPutsThem) {
  const planner::WorldState world = worldOf(
      "floor: {size: [4, 4]}\n"
      "obstacles:\n"
      "  - {name: crate, center: [0, 0.5, 0.1], size: [0.4, 0.1, 0.2], yaw: 0}\n"
      "assemblies:\n"
      "  - {assembly: {modules: [f1]}, pose: {x: 0, y: 0}}\n");
  const ModuleSpec& spec = *world.spec;
  auto physics = makeMujocoPhysics(world);
  const Eigen::Isometry3d T = physics->T_world_module(0);
  const double z = T.translation().z();
  // From C0 forward: the crate's near face at y = 0.45.
  const Eigen::Vector3d c0 = T * spec.face(spec.activeFace()).T_frame_face.translation();
  RayHit h = physics->rayCast(c0, Eigen::Vector3d::UnitY(), 2.0, 0);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance, 0.45 - c0.y(), 1e-9);
  EXPECT_EQ(h.obstacle, 0);
  EXPECT_EQ(h.module, -1);
  // Along +x at the module's height: U_b's left arm (x in [-0.05, -0.04] as the module file gives it).
  const Eigen::Vector3d from(-0.5, 0, z);
  h = physics->rayCast(from, Eigen::Vector3d::UnitX(), 2.0, -1);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.module, 0);
  EXPECT_EQ(h.obstacle, -1);
  EXPECT_NEAR(h.distance, 0.45, 1e-6);
  // Ignoring the module, the ray goes on to the floor's edge at x = 2.
  h = physics->rayCast(from, Eigen::Vector3d::UnitX(), 3.0, 0);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.module, -1);
  EXPECT_EQ(h.obstacle, -1);
  EXPECT_NEAR(h.distance, 2.5, 1e-6);
  // Out of range, and down onto the floor (not a body): no hit, the range as distance.
  h = physics->rayCast(from, Eigen::Vector3d::UnitX(), 0.3, -1);
  EXPECT_FALSE(h.hit);
  EXPECT_EQ(h.distance, 0.3);
  h = physics->rayCast(Eigen::Vector3d(1, 1, 0.5), -Eigen::Vector3d::UnitZ(), 1.0, -1);
  EXPECT_FALSE(h.hit) << h.distance << " " << h.module << " " << h.obstacle;
  EXPECT_FALSE(physics->activeFaceContact(0, spec.sensors.micro_switch.travel));
}

TEST(MujocoPhysics, ModulesNearIsTheDiscAroundThePoint) {
  auto physics = makeMujocoPhysics(exampleWorld("six-free"));
  // f1..f3 at y = 0.15, f4..f6 at y = -0.15, x = -0.3, 0, 0.3.
  EXPECT_EQ(physics->modulesNear({0, 0.15}, 0.31), (std::vector<int>{0, 1, 2, 4}));
  EXPECT_EQ(physics->modulesNear({0.3, -0.15}, 0.01), (std::vector<int>{5}));
  EXPECT_TRUE(physics->modulesNear({1, 1}, 0.1).empty());
}

// Module f1 (yaw 0, C0 towards +y) drives at 0.05 m/s into what stands 2 cm ahead of its C0 and keeps pushing:
// the micro-switch stays closed and the ultrasonic's ray from C0 reads no distance, as the planar physics
// does (swarm/src/planar_physics.cpp, activeFaceContact).
struct Pushing {
  int closed_last = 0;       ///< switch closed over the last `last` steps
  int last = 0;
  double worst_range = 0;    ///< the largest ray distance from C0 over the last steps (no hit: infinity)
  double gap = 0;            ///< C0's face to what it pushes at the end, along y, from the poses (m)
};

Pushing pushInto(const std::string& yaml, double front) {
  const planner::WorldState world = worldOf(yaml);
  const ModuleSpec& spec = *world.spec;
  auto physics = makeMujocoPhysics(world);
  physics->setWheels(0, {0.05, 0.05});
  Pushing out;
  out.last = 100;
  const int steps = 200;  // 2 s: 0.5 s to cover the 2 cm, then 1.5 s of pushing
  for (int i = 0; i < steps; ++i) {
    physics->step(0.01);
    if (i < steps - out.last) continue;
    out.closed_last += physics->activeFaceContact(0, spec.sensors.micro_switch.travel);
    const FaceSpec& c0 = spec.face(spec.activeFace());
    const Eigen::Isometry3d T_c0 =
        (c0.frame == 0 ? physics->T_world_module(0) : frameB(*physics, spec, 0)) * c0.T_frame_face;
    const RayHit h = physics->rayCast(T_c0.translation(), T_c0.linear().col(2), spec.sensors.ultrasonic.max_range, 0);
    out.worst_range = std::max(out.worst_range, h.hit ? h.distance : std::numeric_limits<double>::infinity());
    // What it pushes: the obstacle or wall at `front`, or f2's C2 face half an edge behind its origin.
    const double ahead = world.size() > 1 ? physics->T_world_module(1).translation().y() - spec.edge / 2 : front;
    out.gap = ahead - T_c0.translation().y();
  }
  return out;
}

TEST(MujocoPhysics, MicroSwitchAndUltrasonicSeeABodyPressedAgainstC0) {
  // f2 stands 0.12 m ahead (its C2 face at y = 0.07, f1's C0 at y = 0.05); the floor's edge at y = 1 with f1's
  // C0 at y = 0.97; an obstacle's face at y = 0.07.
  const struct {
    const char* what;
    std::string yaml;
    double front;
  } cases[] = {
      {"module",
       "assemblies:\n  - {assembly: {modules: [f1]}, pose: {x: 0, y: 0}}\n"
       "  - {assembly: {modules: [f2]}, pose: {x: 0, y: 0.12}}\n",
       0.07},
      {"wall", "floor: {size: [2, 2]}\nassemblies:\n  - {assembly: {modules: [f1]}, pose: {x: 0, y: 0.92}}\n", 1.0},
      {"obstacle",
       "obstacles:\n  - {name: crate, center: [0, 0.17, 0.1], size: [0.4, 0.2, 0.2], yaw: 0}\n"
       "assemblies:\n  - {assembly: {modules: [f1]}, pose: {x: 0, y: 0}}\n",
       0.07},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    const Pushing p = pushInto(c.yaml, c.front);
    std::printf("pushing into a %s: switch closed %d of the last %d steps, ray from C0 at most %.3g m, C0 %.3g m "
                "into it\n",
                c.what, p.closed_last, p.last, p.worst_range, -p.gap);
    EXPECT_EQ(p.closed_last, p.last);
    EXPECT_LT(p.worst_range, 1e-3);
    EXPECT_LT(std::abs(p.gap), 2e-3) << "f1 did not reach it, or went through";
  }
}

// A module pushing another and one pushing into an obstacle, recorded as the simulator records a run: the
// independent re-check (swarm/src/recording_check.cpp, boxes shrunk by the collision margin, obstacles full
// size) finds no overlap, MuJoCo's soft contacts notwithstanding.
TEST(MujocoPhysics, ARecordedRunOfPushingContactsPassesTheRecordingCheck) {
  const std::string text =
      "floor: {size: [3, 3]}\n"
      "obstacles:\n  - {name: crate, center: [0.5, 0.17, 0.1], size: [0.3, 0.2, 0.2], yaw: 0}\n"
      "assemblies:\n  - {assembly: {modules: [a]}, pose: {x: 0, y: 0}}\n"
      "  - {assembly: {modules: [b]}, pose: {x: 0, y: 0.12}}\n"
      "  - {assembly: {modules: [c]}, pose: {x: 0.5, y: 0}}\n"
      "  - {assembly: {modules: [d]}, pose: {x: -0.5, y: 1.42}}\n";
  const planner::Scene scene = planner::parseScene(text, "<pushing scene>");
  const planner::WorldState world = planner::worldFromScene(scene);
  auto physics = makeMujocoPhysics(world);
  RecordingHeader header;
  header.physics = "mujoco";
  header.seed = 1;
  header.time_step = 0.01;
  header.record_period = 0.01;
  for (const auto& m : world.modules) header.modules.push_back(m.id);
  header.scene = scene;
  const std::string path =
      (std::filesystem::temp_directory_path() / ("m2r_mujoco_push_" + std::to_string(::getpid()) + ".jsonl")).string();
  {
    RecordingWriter w(path, header);
    for (int k : {0, 2, 3}) physics->setWheels(k, {0.05, 0.05});  // a pushes b, c the crate, d the wall
    for (int i = 0; i <= 250; ++i) {
      if (i > 0) physics->step(0.01);
      std::vector<Eigen::Isometry3d> T;
      std::vector<double> alpha;
      for (int k = 0; k < world.size(); ++k) {
        T.push_back(physics->T_world_module(k));
        alpha.push_back(physics->alpha(k));
      }
      w.frame(physics->time(), T, alpha);
    }
    w.finish(physics->time(), "{\"completed\":true,\"modules\":4}");
  }
  const Recording rec = readRecording(path);
  std::filesystem::remove(path);
  const RecordingCheck check = checkRecording(rec);
  EXPECT_TRUE(check.ok) << check.violation << " (t = " << check.t << " s, line " << check.line << ")";
  EXPECT_EQ(check.frames, 251);
  // They did push: a moved b, c and d stand at the crate and the wall.
  EXPECT_GT(physics->T_world_module(1).translation().y() - 0.12, 0.01);
  EXPECT_GT(physics->T_world_module(2).translation().y(), 0.015);
  EXPECT_GT(physics->T_world_module(3).translation().y(), 1.435);
}

TEST(MujocoPhysics, StepAdvancesExactlyDtWhateverItsRatioToTheTimestep) {
  const planner::WorldState world = worldOf("assemblies:\n  - {assembly: {modules: [f1]}, pose: {x: 0, y: 0}}\n");
  auto physics = makeMujocoPhysics(world);  // timestep 1 ms
  physics->setWheels(0, {0.1, 0.1});
  physics->step(0.2);
  const double y0 = physics->T_world_module(0).translation().y();
  // Less than a timestep still moves the world on.
  physics->step(0.0004);
  EXPECT_NEAR(physics->time(), 0.2004, 1e-12);
  EXPECT_GT(physics->T_world_module(0).translation().y(), y0);
  // 1.5 timesteps are 1.5 timesteps, not 2.
  physics->step(0.0015);
  EXPECT_NEAR(physics->time(), 0.2019, 1e-12);
  // The sum of many odd steps is their sum.
  for (int i = 0; i < 1000; ++i) physics->step(0.00037);
  EXPECT_NEAR(physics->time(), 0.2019 + 0.37, 1e-9);
  // The speed it reached moves it by v dt over any dt: 0.1 m/s for 0.37 s, within 2 %.
  const double y1 = physics->T_world_module(0).translation().y();
  for (int i = 0; i < 1000; ++i) physics->step(0.00037);
  EXPECT_NEAR(physics->T_world_module(0).translation().y() - y1, 0.037, 0.02 * 0.037);
  for (double bad : {0.0, -0.01, std::nan(""), std::numeric_limits<double>::infinity()})
    EXPECT_THROW(physics->step(bad), std::invalid_argument) << bad;
}

// The example assemblies stand on their wheels or boxes: a module box's contact starts at its full size (the
// model's box, shrunk by the collision margin, keeps that margin as MuJoCo's contact margin), so whatever
// rests on boxes settles by a fraction of the margin (not by the margin) and then stands still.
TEST(MujocoPhysics, ExampleAssembliesSettleByLessThanTheMarginAndStandStill) {
  for (const char* name : {"quadruped", "ring", "two-branch"}) {
    SCOPED_TRACE(name);
    const planner::WorldState world = worldOf("assemblies:\n  - file: " + std::string(M2R_SOURCE_DIR) +
                                              "/examples/assemblies/" + name + ".yaml\n    pose: {x: 0, y: 0}\n");
    auto physics = makeMujocoPhysics(world);
    physics->step(0.3);
    double settle = 0;
    std::vector<Eigen::Vector3d> p0;
    for (int k = 0; k < world.size(); ++k) {
      p0.push_back(physics->T_world_module(k).translation());
      settle = std::max(settle, (p0.back() - world.modules[k].T_world_module.translation()).norm());
    }
    physics->step(1.0);
    double drift = 0;
    for (int k = 0; k < world.size(); ++k)
      drift = std::max(drift, (physics->T_world_module(k).translation() - p0[static_cast<size_t>(k)]).norm());
    std::printf("%s: settles by %.3g m in 0.3 s, then drifts %.3g m in 1 s\n", name, settle, drift);
    EXPECT_LT(settle, 3e-4);
    EXPECT_LT(drift, 2e-4);
  }
}

/// Six free modules driving with different commands for `seconds`: every module pose, bit for bit.
std::vector<Eigen::Matrix4d> driveSix(double seconds, double* wall = nullptr) {
  auto physics = makeMujocoPhysics(exampleWorld("six-free"));
  for (int k = 0; k < 6; ++k) physics->setWheels(k, {0.05 + 0.01 * k, 0.08 - 0.01 * k});
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < static_cast<int>(std::lround(seconds / 0.01)); ++i) physics->step(0.01);
  if (wall) *wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<Eigen::Matrix4d> out;
  for (int k = 0; k < 6; ++k) out.push_back(physics->T_world_module(k).matrix());
  return out;
}

TEST(MujocoPhysics, SameCommandsGiveBitIdenticalRuns) {
  const auto a = driveSix(1.0);
  const auto b = driveSix(1.0);
  for (int k = 0; k < 6; ++k) EXPECT_TRUE((a[k].array() == b[k].array()).all()) << "module " << k;
  // They did move.
  const planner::WorldState world = exampleWorld("six-free");
  for (int k = 0; k < 6; ++k)
    EXPECT_GT((a[k].block<3, 1>(0, 3) - world.modules[k].T_world_module.translation()).norm(), 0.03);
}

// The wall-time ratio of docs/swarm.md ("MuJoCo physics"): run with --gtest_also_run_disabled_tests.
TEST(MujocoPhysics, DISABLED_SixFreeDrivingTenSecondsWallTime) {
  double wall = 0;
  const auto poses = driveSix(10.0, &wall);
  std::printf("six-free, 10 s simulated in %.3f s wall: %.1fx real time\n", wall, 10.0 / wall);
  for (const auto& T : poses) EXPECT_GT(T(2, 2), 0.99);
}

}  // namespace
}  // namespace m2r::swarm
