// Collision of a world state (planner/include/m2r/planner/world_collision.hpp): hand cases with the
// module file's geometry (modules/m2rbot.yaml: the arms reach x = +-0.05 m, boxes shrink by 0.5 mm), the
// broadphase against the pairs taken one at a time, checkModuleAt (one pose) and a ModuleProbe (many
// poses) against check() of the world with that module added, and a GroupProbe against check() of the
// world with the group moving.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "m2r/planner/world_collision.hpp"
#include "m2r/topology/docking.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/module_pose.hpp"
#include "m2r/topology/random_assembly.hpp"
#include "planner_test_util.hpp"

namespace m2r::planner {
namespace {

using test::builtinSpec;

// Resting height of an upright module's frame origin: the wheels' lowest points are 0.052 m below it.
double restZ() { return -defaultModuleSpec().wheels.contacts[0].point.z(); }

Eigen::Isometry3d upright(double x, double y, double yaw = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, restZ());
  return T;
}

WorldState freeModules(const std::vector<Eigen::Isometry3d>& poses, FloorSpec floor = {}) {
  WorldState w;
  w.spec = builtinSpec();
  w.floor = floor;
  for (size_t i = 0; i < poses.size(); ++i) w.modules.push_back({"f" + std::to_string(i + 1), poses[i], 0.0});
  return w;
}

TEST(WorldCollision, TwoFreeModules) {
  WorldState w = freeModules({upright(0, 0), upright(0.2, 0)});
  WorldCollisionChecker checker(*w.spec, w.floor, w.obstacles);
  EXPECT_FALSE(checker.check(w).collision);
  // Side by side along x: the arms (x = +-0.05) touch at 0.1; shrunk by 0.5 mm each they overlap below 0.099.
  for (const auto& [dx, expected] : std::vector<std::pair<double, bool>>{
           {0.1, false}, {0.0995, false}, {0.0985, true}, {0.05, true}}) {
    SCOPED_TRACE("dx " + std::to_string(dx));
    w.modules[1].T_world_module = upright(dx, 0);
    const WorldCollisionResult r = checker.check(w);
    EXPECT_EQ(r.collision, expected) << r.what;
    if (expected) {
      EXPECT_EQ(r.contact, WorldContact::Modules);
      EXPECT_EQ(r.module, 0);
      EXPECT_EQ(r.other, 1);
      EXPECT_NE(r.what.find("f1."), std::string::npos) << r.what;
      EXPECT_NE(r.what.find("f2."), std::string::npos) << r.what;
      EXPECT_NE(r.what.find(" and "), std::string::npos) << r.what;
    } else {
      EXPECT_EQ(r.contact, WorldContact::None);
      EXPECT_TRUE(r.what.empty());
    }
  }
}

TEST(WorldCollision, ModuleAgainstObstacle) {
  // A wall whose face is at x = 0.25.
  Obstacle wall;
  wall.name = "wall";
  wall.center = Eigen::Vector3d(0.3, 0, 0.1);
  wall.size = Eigen::Vector3d(0.1, 1.0, 0.2);
  WorldState w = freeModules({upright(0.2, 0)});
  w.obstacles = {wall};
  WorldCollisionChecker checker(*w.spec, w.floor, w.obstacles);
  EXPECT_FALSE(checker.check(w).collision);  // touching, with the module's margin
  w.modules[0].T_world_module = upright(0.21, 0);
  const WorldCollisionResult r = checker.check(w);
  ASSERT_TRUE(r.collision);
  EXPECT_EQ(r.contact, WorldContact::Obstacle);
  EXPECT_EQ(r.module, 0);
  EXPECT_EQ(r.other, 0);
  EXPECT_NE(r.what.find("f1."), std::string::npos) << r.what;
  EXPECT_NE(r.what.find("obstacle wall"), std::string::npos) << r.what;
  // Turned by 45 degrees, the same wall is hit at a larger distance (the box's diagonal reaches further).
  Obstacle turned = wall;
  turned.yaw = M_PI / 4;
  WorldCollisionChecker checker2(*w.spec, w.floor, {turned});
  w.modules[0].T_world_module = upright(0.2, 0);
  EXPECT_TRUE(checker2.check(w).collision);
}

TEST(WorldCollision, OutsideAndBelowTheFloor) {
  WorldState w = freeModules({upright(0.44, 0)}, FloorSpec{1.0, 1.0});
  WorldCollisionChecker checker(*w.spec, w.floor, w.obstacles);
  EXPECT_FALSE(checker.check(w).collision);
  w.modules[0].T_world_module = upright(0.47, 0);  // the arm reaches x = 0.52
  WorldCollisionResult r = checker.check(w);
  ASSERT_TRUE(r.collision);
  EXPECT_EQ(r.contact, WorldContact::OutsideFloor);
  EXPECT_EQ(r.module, 0);
  EXPECT_NE(r.what.find("f1."), std::string::npos) << r.what;
  EXPECT_NE(r.what.find("outside the floor"), std::string::npos) << r.what;
  w.modules[0].T_world_module = upright(0, -0.47);
  EXPECT_EQ(checker.check(w).contact, WorldContact::OutsideFloor);

  w.modules[0].T_world_module = upright(0, 0);
  w.modules[0].T_world_module.translation().z() -= 0.0031;
  r = checker.check(w);
  ASSERT_TRUE(r.collision);
  EXPECT_EQ(r.contact, WorldContact::BelowFloor);
  EXPECT_NE(r.what.find("3.1 mm below the floor"), std::string::npos) << r.what;
  // Resting within the tolerance is no collision.
  w.modules[0].T_world_module = upright(0, 0);
  w.modules[0].T_world_module.translation().z() -= 5e-7;
  EXPECT_FALSE(checker.check(w).collision);
}

// A random cluttered world: free modules at random poses (upright at rest, or tumbled above the floor) and
// random motor angles on a 1.2 x 1.2 m floor, close enough that many of them collide.
WorldState randomWorld(int n, std::mt19937_64& rng, double spread) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d T = upright(spread * u(rng), spread * u(rng), M_PI * u(rng));
    if (u(rng) > 0.5) {
      T.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
      T.translation().z() = 0.08 + 0.1 * (1 + u(rng));
    }
    poses.push_back(T);
  }
  WorldState w = freeModules(poses, FloorSpec{1.2, 1.2});
  for (auto& m : w.modules) m.alpha = 0.5 * M_PI * u(rng);
  return w;
}

Obstacle pillarAt(const Eigen::Vector3d& center, const Eigen::Vector3d& size) {
  Obstacle pillar;
  pillar.name = "pillar";
  pillar.center = center;
  pillar.size = size;
  return pillar;
}

WorldState subWorld(const WorldState& w, const std::vector<int>& keep) {
  WorldState s = w;
  s.modules.clear();
  for (int i : keep) s.modules.push_back(w.modules[i]);
  return s;
}

TEST(WorldCollision, BroadphaseAgreesWithPairsOneAtATime) {
  const std::uint64_t seed = 9001;
  std::mt19937_64 rng(seed);
  Obstacle box;
  box.name = "crate";
  box.center = Eigen::Vector3d(0.1, -0.1, 0.05);
  box.size = Eigen::Vector3d(0.12, 0.2, 0.1);
  box.yaw = 0.3;
  int collisions = 0, clear = 0;
  for (int trial = 0; trial < 60; ++trial) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
    WorldState w = randomWorld(2 + trial % 8, rng, 0.45);
    w.obstacles = {box};
    WorldCollisionChecker checker(*w.spec, w.floor, w.obstacles);
    WorldCollisionChecker one(*w.spec, w.floor, w.obstacles);
    // Oracle: every single module (floor, obstacle) and every pair (modules) in a world of its own.
    bool any = false;
    std::vector<bool> involves(w.modules.size(), false);
    for (int i = 0; i < w.size(); ++i) {
      if (one.check(subWorld(w, {i})).collision) any = involves[i] = true;
      for (int j = i + 1; j < w.size(); ++j)
        if (one.check(subWorld(w, {i, j})).collision) any = involves[i] = involves[j] = true;
    }
    EXPECT_EQ(checker.check(w).collision, any);
    (any ? collisions : clear)++;
    // Only the pairs of one moving module.
    for (int m = 0; m < w.size(); ++m) {
      bool expected = one.check(subWorld(w, {m})).collision;
      for (int j = 0; j < w.size(); ++j)
        if (j != m) expected = expected || one.check(subWorld(w, {m, j}), {.moving = {0}}).collision;
      EXPECT_EQ(checker.check(w, {.moving = {m}}).collision, expected) << "moving " << m;
    }
  }
  // The random worlds cover both answers.
  EXPECT_GT(collisions, 5);
  EXPECT_GT(clear, 5);
}

TEST(WorldCollision, CheckModuleAtEqualsCheckOfTheWorldWithThatModule) {
  const std::uint64_t seed = 31337;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const Obstacle pillar = pillarAt(Eigen::Vector3d(-0.2, 0.2, 0.15), Eigen::Vector3d(0.1, 0.1, 0.3));
  int collisions = 0, clear = 0;
  for (int trial = 0; trial < 40; ++trial) {
    WorldState w = randomWorld(6, rng, 0.4);
    w.obstacles = {pillar};
    WorldCollisionChecker checker(*w.spec, w.floor, w.obstacles);
    WorldCollisionChecker reference(*w.spec, w.floor, w.obstacles);
    for (int q = 0; q < 50; ++q) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial) + " query " + std::to_string(q));
      Eigen::Isometry3d T = upright(0.45 * u(rng), 0.45 * u(rng), M_PI * u(rng));
      if (q % 5 == 0) T.translation().z() -= 0.002 * (1 + u(rng));  // sometimes into the floor
      const double alpha = 0.5 * M_PI * u(rng);
      std::vector<int> ignore;
      for (int i = 0; i < w.size(); ++i)
        if (u(rng) > 0.6) ignore.push_back(i);
      const WorldCollisionResult r = checker.checkModuleAt(w, T, alpha, ignore);
      // The world without the ignored modules, plus the probe as its last module, checked for that module.
      std::vector<int> keep;
      for (int i = 0; i < w.size(); ++i)
        if (std::find(ignore.begin(), ignore.end(), i) == ignore.end()) keep.push_back(i);
      WorldState with = subWorld(w, keep);
      with.modules.push_back({"probe", T, alpha});
      const WorldCollisionResult e = reference.check(with, {.moving = {with.size() - 1}});
      ASSERT_EQ(r.collision, e.collision) << "checkModuleAt: " << r.what << " | check: " << e.what;
      EXPECT_EQ(r.contact, e.contact);
      if (r.contact == WorldContact::Modules) {
        // The module it names is one that the probe hits, not an ignored one.
        EXPECT_EQ(r.other, -1);
        ASSERT_GE(r.module, 0);
        EXPECT_EQ(std::find(ignore.begin(), ignore.end(), r.module), ignore.end());
        WorldState pair = subWorld(w, {r.module});
        pair.modules.push_back({"probe", T, alpha});
        EXPECT_TRUE(reference.check(pair, {.moving = {1}}).collision) << r.what;
      }
      (r.collision ? collisions : clear)++;
    }
  }
  EXPECT_GT(collisions, 100);
  EXPECT_GT(clear, 100);
}

// One probe answers for many poses (a drive's validity checker): its floor test below z = 0 is kept between
// poses of one height and tilt, and its world boxes are gathered once. Runs of upright poses (some across the
// floor's edge) are interleaved with lowered and tilted ones, so the kept test is reused and invalidated;
// each answer is compared with check() of the world with the module added.
TEST(WorldCollision, OneProbeAnswersAsCheckAtEveryPose) {
  const std::uint64_t seed = 4242;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const Obstacle pillar = pillarAt(Eigen::Vector3d(0.25, -0.2, 0.1), Eigen::Vector3d(0.12, 0.08, 0.2));
  std::map<WorldContact, int> seen;
  for (int trial = 0; trial < 30; ++trial) {
    WorldState w = randomWorld(5, rng, 0.4);
    w.obstacles = {pillar};
    WorldCollisionChecker checker(*w.spec, w.floor, w.obstacles);
    WorldCollisionChecker reference(*w.spec, w.floor, w.obstacles);
    const double alpha = 0.5 * M_PI * u(rng);
    std::vector<int> ignore;
    for (int i = 0; i < w.size(); ++i)
      if (u(rng) > 0.5) ignore.push_back(i);
    std::vector<int> keep;
    for (int i = 0; i < w.size(); ++i)
      if (std::find(ignore.begin(), ignore.end(), i) == ignore.end()) keep.push_back(i);
    const WorldCollisionChecker::ModuleProbe probe = checker.probeModule(w, alpha, ignore);
    for (int q = 0; q < 200; ++q) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial) + " pose " + std::to_string(q));
      // Up to 0.65 m from the centre of the 1.2 m floor: some poses reach over its edge.
      Eigen::Isometry3d T = upright(0.65 * u(rng), 0.65 * u(rng), M_PI * u(rng));
      const int kind = (q / 20) % 4;  // runs of 20: upright, lowered, upright, tilted
      if (kind == 1) T.translation().z() -= 0.003 * (1 + u(rng));
      if (kind == 3) {
        T.linear() = Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d(u(rng), u(rng), 0).normalized()).toRotationMatrix() *
                     T.linear();
        T.translation().z() += 0.02;
      }
      const WorldCollisionResult r = probe.check(T);
      WorldState with = subWorld(w, keep);
      with.modules.push_back({"probe", T, alpha});
      const WorldCollisionResult e = reference.check(with, {.moving = {with.size() - 1}});
      ASSERT_EQ(r.collision, e.collision) << "probe: " << r.what << " | check: " << e.what;
      EXPECT_EQ(r.contact, e.contact) << "probe: " << r.what << " | check: " << e.what;
      ++seen[r.contact];
    }
  }
  // Every kind of answer occurs.
  for (WorldContact c : {WorldContact::None, WorldContact::Modules, WorldContact::Obstacle, WorldContact::BelowFloor,
                         WorldContact::OutsideFloor})
    EXPECT_GT(seen[c], 20) << "contact kind " << static_cast<int>(c);
}

// ModuleProbe::clearance is a lower bound: from a pose where check() finds nothing, every motion in the floor
// plane (a turn about the vertical through the module frame's origin and a horizontal shift) that moves no
// point farther than the clearance (shift + reach() × turn) finds nothing either, upright or tilted, near
// modules, the pillar and the floor's edge; where check() finds something the clearance is 0. It is not
// vacuous: many poses get a clearance of several centimetres.
TEST(WorldCollision, ProbeClearanceIsALowerBoundOfTheFreeMotion) {
  const std::uint64_t seed = 9191;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const Obstacle pillar = pillarAt(Eigen::Vector3d(0.25, -0.2, 0.1), Eigen::Vector3d(0.12, 0.08, 0.2));
  int free_poses = 0, wide = 0, motions = 0;
  double max_reach = 0;
  for (int trial = 0; trial < 30; ++trial) {
    WorldState w = randomWorld(5, rng, 0.4);
    w.obstacles = {pillar};
    WorldCollisionChecker checker(*w.spec, w.floor, w.obstacles);
    const double alpha = 0.5 * M_PI * u(rng);
    const WorldCollisionChecker::ModuleProbe probe = checker.probeModule(w, alpha, {});
    const double reach = probe.reach();
    ASSERT_GT(reach, 0.0);
    max_reach = std::max(max_reach, reach);
    for (int q = 0; q < 100; ++q) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial) + " pose " + std::to_string(q));
      Eigen::Isometry3d T = upright(0.65 * u(rng), 0.65 * u(rng), M_PI * u(rng));
      if (q % 2 == 1) {
        T.linear() = Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d(u(rng), u(rng), 0).normalized()).toRotationMatrix() *
                     T.linear();
        T.translation().z() += 0.02;
      }
      const double c = probe.clearance(T);
      ASSERT_GE(c, 0.0);
      if (const WorldCollisionResult r = probe.check(T); r.collision) {
        // Below the floor is a matter of height and tilt, which these motions keep: no promise there.
        if (r.contact != WorldContact::BelowFloor) {
          EXPECT_EQ(c, 0.0) << r.what;
        }
        continue;
      }
      ++free_poses;
      if (c > 0.05) ++wide;
      for (int k = 0; k < 20 && c > 0; ++k) {
        // A share of the clearance as a turn, the rest as a shift in a random direction, the last ones to the
        // very bound.
        const double share = 0.5 * (1 + u(rng));
        const double scale = k < 15 ? 0.5 * (1 + u(rng)) : 1.0;
        const double turn = (u(rng) > 0 ? 1 : -1) * scale * share * c / reach;
        const double dir = M_PI * u(rng);
        const Eigen::Vector3d shift = scale * (1 - share) * c * Eigen::Vector3d(std::cos(dir), std::sin(dir), 0);
        Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
        M.linear() = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        M.translation() = T.translation() + shift - M.linear() * T.translation();  // the turn about T's origin
        const WorldCollisionResult r = probe.check(M * T);
        EXPECT_FALSE(r.collision) << "clearance " << c << " m, turn " << turn << " rad, shift " << shift.norm()
                                  << " m: " << r.what;
        ++motions;
      }
    }
  }
  std::cout << "clearance: reach up to " << max_reach << " m; " << free_poses << " free poses, " << wide << " with more than 5 cm, " << motions
            << " motions checked\n";
  EXPECT_GE(free_poses, 500);
  EXPECT_GE(wide, 100);
}

// A group probe (a joint path's validity checker) against check() of the world with the group moving: a
// random tree assembly at random motor angles and base poses (upright or tumbled, some over the floor's edge,
// some into the floor) among free modules and an obstacle, its docks holding some frames rigidly together.
TEST(WorldCollision, GroupProbeAnswersAsCheckOfTheMovingGroup) {
  const std::uint64_t seed = 777;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const Obstacle pillar = pillarAt(Eigen::Vector3d(0.3, 0.25, 0.1), Eigen::Vector3d(0.1, 0.1, 0.2));
  std::map<WorldContact, int> seen;
  int self = 0;  // collisions within the group
  for (int trial = 0; trial < 24; ++trial) {
    RandomAssemblyRequest rq;
    rq.modules = 3 + trial % 5;
    rq.seed = seed + static_cast<std::uint64_t>(trial);
    const Assembly a = randomTreeAssembly(rq);
    const KinematicTree tree = buildKinematicTree(a);
    KinematicsData kin(tree);
    WorldState w = randomWorld(4, rng, 0.45);  // the free modules
    w.obstacles = {pillar};
    std::vector<int> group;
    for (size_t k = 0; k < a.ids.size(); ++k) {
      group.push_back(w.size());
      w.modules.push_back({a.ids[k], Eigen::Isometry3d::Identity(), 0.0});
    }
    for (Connection c : a.connections) {
      c.active = group[static_cast<size_t>(c.active)];
      c.passive = group[static_cast<size_t>(c.passive)];
      w.connections.push_back(c);
    }
    const auto pose = [&]() {
      Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
      D.linear() = Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      if (u(rng) > 0.6) D.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
      D.translation() = Eigen::Vector3d(0.55 * u(rng), 0.55 * u(rng), 0.03 * u(rng) + (u(rng) > 0 ? 0.0 : 0.1));
      Eigen::VectorXd alpha(static_cast<Eigen::Index>(group.size()));
      for (Eigen::Index k = 0; k < alpha.size(); ++k) alpha[k] = 0.5 * M_PI * u(rng);
      forwardKinematics(tree, kin, alpha);
      for (size_t k = 0; k < group.size(); ++k) {
        w.modules[static_cast<size_t>(group[k])].T_world_module = D * kin.T_world_frame[k][0];
        w.modules[static_cast<size_t>(group[k])].alpha = alpha[static_cast<Eigen::Index>(k)];
      }
    };
    pose();
    WorldCollisionChecker checker(*w.spec, w.floor, w.obstacles);
    WorldCollisionChecker reference(*w.spec, w.floor, w.obstacles);
    const WorldCollisionChecker::GroupProbe probe = checker.probeGroup(w, group);
    for (int q = 0; q < 60; ++q) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial) + " state " + std::to_string(q));
      pose();
      const WorldCollisionResult r = probe.check(w);
      const WorldCollisionResult e = reference.check(w, {.moving = group});
      ASSERT_EQ(r.collision, e.collision) << "probe: " << r.what << " | check: " << e.what;
      EXPECT_EQ(r.contact, e.contact) << "probe: " << r.what << " | check: " << e.what;
      ++seen[r.contact];
      if (r.contact == WorldContact::Modules && r.other >= group.front() && r.module >= group.front()) ++self;
    }
  }
  for (WorldContact c : {WorldContact::None, WorldContact::Modules, WorldContact::Obstacle, WorldContact::BelowFloor,
                         WorldContact::OutsideFloor})
    EXPECT_GT(seen[c], 10) << "contact kind " << static_cast<int>(c);
  EXPECT_GT(self, 10);
}

// A dock whose frames overlap: the pair held rigidly together collides at every state, and the probe, which
// tests it once, says so at every state as check() does.
TEST(WorldCollision, GroupProbeKeepsARigidPairThatCollides) {
  const auto spec = builtinSpec();
  WorldState w = freeModules({upright(0, 0), upright(0, 0)});
  const int c2 = spec->faceIndex("C2");
  w.connections.push_back({1, 0, c2, 0, 0});
  // Module 1 docked onto module 0's C2 (the base of its frame b), then pushed 1 cm into it along the face's
  // normal: module 1's body overlaps module 0's base, a pair the dock holds rigidly together; module 1's own
  // frame b lies beyond its body, away from module 0, so no other pair meets at any angle.
  const Eigen::Isometry3d T_b0_c2 = spec->face(c2).T_frame_face;
  const Eigen::Isometry3d T_b0_c0 = T_b0_c2 * T_activeFace_passiveFace(*spec, 0).inverse();
  Eigen::Isometry3d X = T_b0_c0 * spec->face(spec->activeFace()).T_frame_face.inverse();
  X.pretranslate(-0.01 * T_b0_c2.linear().col(2));  // z of a face frame: its outward normal
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1, 1);
  const auto pose = [&](double alpha, double x, double y, double yaw) {
    w.modules[0].T_world_module = upright(x, y, yaw);
    w.modules[0].T_world_module.translation().z() += 0.05;  // above the floor: only the two modules meet
    w.modules[0].alpha = alpha;
    w.modules[1].T_world_module = w.modules[0].T_world_module * expRevolute(spec->joint.axis, spec->joint.point, alpha) * X;
    w.modules[1].alpha = 0.5 * M_PI * u(rng);
  };
  pose(0, 0, 0, 0);
  WorldCollisionChecker checker(*w.spec, w.floor, w.obstacles);
  WorldCollisionChecker reference(*w.spec, w.floor, w.obstacles);
  const auto probe = checker.probeGroup(w, {0, 1});
  int modules = 0;
  for (int q = 0; q < 50; ++q) {
    pose(0.5 * M_PI * u(rng), 0.3 * u(rng), 0.3 * u(rng), M_PI * u(rng));
    const WorldCollisionResult e = reference.check(w, {.moving = {0, 1}});
    const WorldCollisionResult r = probe.check(w);
    ASSERT_TRUE(e.collision) << "state " << q;
    ASSERT_TRUE(r.collision) << "state " << q << ": check says " << e.what;
    EXPECT_EQ(r.contact, e.contact) << "state " << q << ": probe " << r.what << " | check " << e.what;
    modules += r.contact == WorldContact::Modules;
  }
  EXPECT_GT(modules, 25);
}

TEST(WorldCollision, FiftyModulesTheThreeQueriesAgree) {
  // 50 modules on a 2.5 x 2.5 m grid, 0.3 m apart (no collision), the planner's pattern: one module moves
  // (up to 0.25 m and 1.25 rad, so that it often meets a neighbour, dips U_b below the floor or leaves it),
  // and the moving one is checked three ways: the whole world, check() with it as the moving module, and
  // checkModuleAt with it ignored and placed again. They must agree at every pose. (How fast each is:
  // benchmarks/world_collision_bench.cpp.)
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 50; ++i) poses.push_back(upright(-1.0 + 0.3 * (i % 7), -1.0 + 0.3 * (i / 7)));
  WorldState w = freeModules(poses, FloorSpec{2.5, 2.5});
  WorldCollisionChecker checker(*w.spec, w.floor, w.obstacles);
  ASSERT_FALSE(checker.check(w).collision);
  const std::uint64_t seed = 5;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  std::map<WorldContact, int> seen;
  for (int k = 0; k < 2000; ++k) {
    const int m = k % 50;
    const Eigen::Isometry3d T = upright(poses[m].translation().x() + u(rng), poses[m].translation().y() + u(rng), 5 * u(rng));
    const double alpha = 5 * u(rng);
    w.modules[m].T_world_module = T;
    w.modules[m].alpha = alpha;
    const WorldCollisionResult full = checker.check(w);
    const WorldCollisionResult moving = checker.check(w, {.moving = {m}});
    const WorldCollisionResult at = checker.checkModuleAt(w, T, alpha, {m});
    const std::string where = "seed " + std::to_string(seed) + ", round " + std::to_string(k) + ", module " + std::to_string(m);
    ASSERT_EQ(full.collision, moving.collision) << where << ": " << full.what << " | " << moving.what;
    ASSERT_EQ(moving.collision, at.collision) << where << ": " << moving.what << " | " << at.what;
    ASSERT_EQ(moving.contact, at.contact) << where << ": " << moving.what << " | " << at.what;
    ++seen[moving.contact];
    w.modules[m].T_world_module = poses[m];
    w.modules[m].alpha = 0;
  }
  std::printf("seed %llu: %d free, %d against a module, %d below the floor, %d outside it\n",
              static_cast<unsigned long long>(seed), seen[WorldContact::None], seen[WorldContact::Modules],
              seen[WorldContact::BelowFloor], seen[WorldContact::OutsideFloor]);
  // The draws reach every kind of contact a module can have here (no obstacles), and free floor.
  EXPECT_GT(seen[WorldContact::None], 100);
  EXPECT_GT(seen[WorldContact::Modules], 100);
  EXPECT_GT(seen[WorldContact::BelowFloor], 100);
  EXPECT_GT(seen[WorldContact::OutsideFloor], 10);
}

}  // namespace
}  // namespace m2r::planner
