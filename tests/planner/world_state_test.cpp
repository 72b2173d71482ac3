// World state: the scene as modules and docks, components, component assemblies and their joints
// (planner/include/m2r/planner/world_state.hpp). Oracles: forward kinematics and restOnFloor on the same
// assembly directly, a breadth-first search for components, and the scene -> world -> scene round trip.
#include <gtest/gtest.h>

#include <chrono>
#include <deque>
#include <random>

#include "m2r/planner/world_state.hpp"
#include "m2r/topology/collision.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/kinematic_tree.hpp"
#include "m2r/topology/random_assembly.hpp"

namespace m2r::planner {
namespace {

Assembly randomTree(int n, std::uint64_t seed) {
  RandomAssemblyRequest req;
  req.modules = n;
  req.seed = seed;
  req.random_base = true;
  return randomTreeAssembly(req);
}

Eigen::VectorXd randomAlpha(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.5 * M_PI, 0.5 * M_PI);
  Eigen::VectorXd a(n);
  for (int i = 0; i < n; ++i) a[i] = u(rng);
  return a;
}

// Random angles at which the assembly does not collide with itself (scenes are validated).
Eigen::VectorXd freeAlpha(const Assembly& a, std::mt19937_64& rng) {
  const KinematicTree tree = buildKinematicTree(a);
  for (;;) {
    const Eigen::VectorXd alpha = randomAlpha(a.size(), rng);
    if (!checkSelfCollision(tree, alpha, {.first_only = true}).collision) return alpha;
  }
}

// Renames the modules with a prefix, so that several random assemblies can share a scene.
Assembly prefixed(Assembly a, const std::string& prefix) {
  for (auto& id : a.ids) id = prefix + id;
  return a;
}

double poseError(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B) {
  return (A.matrix() - B.matrix()).cwiseAbs().maxCoeff();
}

TEST(WorldState, SetComponentJointsMatchesForwardKinematicsOfTheSameAssembly) {
  const std::uint64_t seed = 20261218;
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
    const int n = 2 + trial % 7;
    Scene scene;
    PlacedAssembly pa;
    pa.assembly = randomTree(n, seed + trial);
    pa.x = 0.3;
    pa.y = -0.2;
    pa.yaw = 0.7;
    scene.assemblies.push_back(pa);
    finalizeScene(scene);
    WorldState world = worldFromScene(scene);
    ASSERT_EQ(world.size(), n);
    const auto comps = components(world);
    ASSERT_EQ(comps.size(), 1u);
    const Eigen::Isometry3d T_base_before = world.modules[comps[0][0]].T_world_module;

    const Eigen::VectorXd alpha = randomAlpha(n, rng);
    const RestOnFloorResult rest = setComponentJoints(world, comps[0], alpha);

    // Oracle: the scene's assembly itself (its own base, its own order) at the same angles, then dropped.
    const Assembly& a = scene.assemblies[0].assembly;
    const KinematicTree tree = buildKinematicTree(a);
    KinematicsData data(tree);
    forwardKinematics(tree, data, alpha);
    // setComponentJoints keeps module 0's x, y and attitude; move the oracle so that module 0 matches there.
    const Eigen::Isometry3d T_fix = T_base_before * data.T_world_frame[0][0].inverse();
    double z_min = std::numeric_limits<double>::infinity();
    for (int m = 0; m < n; ++m)
      for (int f = 0; f < 2; ++f)
        for (const FloorContact& c : frameFloorFeatures(*a.spec, f))
          z_min = std::min(z_min, (T_fix * data.T_world_frame[m][f] * c.p_world).z());
    for (int m = 0; m < n; ++m) {
      Eigen::Isometry3d expected = T_fix * data.T_world_frame[m][0];
      expected.translation().z() -= z_min;
      EXPECT_LT(poseError(world.modules[m].T_world_module, expected), 1e-12) << "module " << a.ids[m];
      EXPECT_EQ(world.modules[m].alpha, alpha[m]);
    }
    // Module 0 kept its floor position and attitude.
    const Eigen::Isometry3d& T_base_after = world.modules[comps[0][0]].T_world_module;
    EXPECT_LT((T_base_after.linear() - T_base_before.linear()).norm(), 1e-12);
    EXPECT_NEAR(T_base_after.translation().x(), T_base_before.translation().x(), 1e-12);
    EXPECT_NEAR(T_base_after.translation().y(), T_base_before.translation().y(), 1e-12);
    EXPECT_EQ(componentAlpha(world, comps[0]), alpha);

    // componentAssembly is a valid assembly with the world's ids and docks.
    const Assembly ca = componentAssembly(world, comps[0]);
    EXPECT_EQ(ca.ids, a.ids);
    EXPECT_EQ(ca.connections.size(), a.connections.size());
    EXPECT_EQ(ca.base, 0);
    EXPECT_LT(poseError(ca.T_world_base, T_base_after), 1e-15);
    // The rest result describes the same drop as the oracle.
    EXPECT_NEAR(rest.T_world_base.translation().z(), T_base_after.translation().z(), 1e-12);
  }
}

// Components by breadth-first search over the connection list: the independent oracle.
std::vector<int> bfsComponents(const WorldState& w) {
  std::vector<int> of(w.modules.size(), -1);
  int next = 0;
  for (int s = 0; s < w.size(); ++s) {
    if (of[s] >= 0) continue;
    std::deque<int> q{s};
    of[s] = next;
    while (!q.empty()) {
      const int m = q.front();
      q.pop_front();
      for (const Connection& c : w.connections) {
        const int other = c.active == m ? c.passive : c.passive == m ? c.active : -1;
        if (other >= 0 && of[other] < 0) {
          of[other] = next;
          q.push_back(other);
        }
      }
    }
    ++next;
  }
  return of;
}

TEST(WorldState, ComponentsAfterRemovingConnections) {
  const std::uint64_t seed = 77;
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 30; ++trial) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
    Scene scene;
    scene.floor = {10, 10};
    for (int k = 0; k < 3; ++k) {
      PlacedAssembly pa;
      pa.assembly = prefixed(randomTree(3 + (trial + k) % 5, seed * 100 + trial * 3 + k), "a" + std::to_string(k));
      pa.x = -3.0 + 3.0 * k;
      scene.assemblies.push_back(pa);
    }
    finalizeScene(scene);
    WorldState world = worldFromScene(scene);
    // Remove up to three random docks.
    const int removals = 1 + trial % 3;
    for (int r = 0; r < removals && !world.connections.empty(); ++r) {
      std::uniform_int_distribution<size_t> pick(0, world.connections.size() - 1);
      world.connections.erase(world.connections.begin() + static_cast<long>(pick(rng)));
    }
    const std::vector<int> oracle = bfsComponents(world);
    const auto comps = components(world);
    const std::vector<int> of = componentOf(world);
    // Same partition as the oracle (labels agree because both number components by their smallest member).
    EXPECT_EQ(of, oracle);
    int total = 0;
    for (size_t k = 0; k < comps.size(); ++k) {
      ASSERT_FALSE(comps[k].empty());
      EXPECT_TRUE(std::is_sorted(comps[k].begin(), comps[k].end()));
      if (k > 0) {
        EXPECT_LT(comps[k - 1][0], comps[k][0]);
      }
      for (int m : comps[k]) EXPECT_EQ(of[m], static_cast<int>(k));
      total += static_cast<int>(comps[k].size());
      // Each component is a valid (connected) assembly: finalizeAssembly() would throw otherwise.
      const Assembly a = componentAssembly(world, comps[k]);
      EXPECT_EQ(a.size(), static_cast<int>(comps[k].size()));
      EXPECT_EQ(a.connections.size() + 1, comps[k].size());  // trees stay trees
    }
    EXPECT_EQ(total, world.size());
    EXPECT_EQ(comps.size(), 3u + static_cast<size_t>(removals));
  }
}

TEST(WorldState, ChainSplitsWhereTheDockIsRemoved) {
  // A chain m1..m6 (each C0 on the previous module's C2); removing the dock of m4 onto m3 leaves
  // {m1, m2, m3} and {m4, m5, m6}.
  Assembly a;
  a.spec = std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
  for (int i = 1; i <= 6; ++i) a.ids.push_back("m" + std::to_string(i));
  const int c2 = a.spec->faceIndex("C2");
  for (int i = 1; i < 6; ++i) a.connections.push_back({i, i - 1, c2, 0, 0});
  a.T_world_base = Eigen::Isometry3d::Identity();
  // Not finalized: finalizeScene() derives the spanning tree and lattice itself.
  Scene scene;
  PlacedAssembly pa;
  pa.assembly = a;
  scene.assemblies.push_back(pa);
  finalizeScene(scene);
  WorldState world = worldFromScene(scene);
  ASSERT_EQ(components(world).size(), 1u);
  // A straight upright chain along -y: module i at y = -0.1 i, all on their wheels.
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(world.modules[i].T_world_module.translation().y(), -0.1 * i, 1e-12);
    EXPECT_NEAR(world.modules[i].T_world_module.translation().z(), 0.052, 1e-12);
  }
  world.connections.erase(world.connections.begin() + 2);  // m4 onto m3
  const auto comps = components(world);
  ASSERT_EQ(comps.size(), 2u);
  EXPECT_EQ(comps[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(comps[1], (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(componentOf(world), (std::vector<int>{0, 0, 0, 1, 1, 1}));
  EXPECT_EQ(componentAssembly(world, comps[1]).ids, (std::vector<std::string>{"m4", "m5", "m6"}));
}

TEST(WorldState, WorldFromSceneSceneFromWorldRoundTrip) {
  const std::uint64_t seed = 4242;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
    Scene scene;
    scene.floor = {12, 12};
    for (int k = 0; k < 3; ++k) {
      PlacedAssembly pa;
      pa.assembly = prefixed(randomTree(2 + (trial + k) % 6, seed + 10 * trial + k), "s" + std::to_string(k));
      pa.x = -3.5 + 3.5 * k + 0.2 * u(rng);
      pa.y = 0.5 * u(rng);
      pa.yaw = M_PI * u(rng);
      pa.alpha = freeAlpha(pa.assembly, rng);
      if (k == 2) {
        // An attitude from the file (on its side): kept in R_file, yaw on top.
        pa.assembly.T_world_base = poseFromXyzRpy(Eigen::Vector3d::Zero(), Eigen::Vector3d(M_PI / 2, 0, 0));
      }
      scene.assemblies.push_back(pa);
    }
    finalizeScene(scene);
    const WorldState w1 = worldFromScene(scene);
    Scene back = sceneFromWorld(w1, "back");
    ASSERT_EQ(back.assemblies.size(), scene.assemblies.size());
    for (size_t k = 0; k < scene.assemblies.size(); ++k) {
      const PlacedAssembly& pa = scene.assemblies[k];
      const PlacedAssembly& pb = back.assemblies[k];
      EXPECT_EQ(pb.assembly.ids, pa.assembly.ids);
      EXPECT_EQ(pb.alpha, pa.alpha);
      ASSERT_TRUE(pb.R_file.has_value());
      // The base of the scene's assembly may be any module; sceneFromWorld's base is module 0: compare poses.
      EXPECT_LT(poseError(pb.assembly.T_world_base, w1.modules[w1.indexOf(pa.assembly.ids[0])].T_world_module), 1e-15);
      // Rz(yaw) * R_file rebuilds the base attitude.
      const Eigen::Matrix3d R = Eigen::AngleAxisd(pb.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * *pb.R_file;
      EXPECT_LT((R - pb.assembly.T_world_base.linear()).norm(), 1e-12);
    }
    // Finalizing the scene of the world rests it again at the same place: the same world.
    finalizeScene(back);
    const WorldState w2 = worldFromScene(back);
    ASSERT_EQ(w2.size(), w1.size());
    for (int i = 0; i < w1.size(); ++i) {
      EXPECT_EQ(w2.modules[i].id, w1.modules[i].id);
      EXPECT_EQ(w2.modules[i].alpha, w1.modules[i].alpha);
      EXPECT_LT(poseError(w2.modules[i].T_world_module, w1.modules[i].T_world_module), 1e-12) << w1.modules[i].id;
    }
    ASSERT_EQ(w2.connections.size(), w1.connections.size());
    // Same docks as sets (each component's docks keep their order).
    auto key = [](const Connection& c) { return std::make_tuple(c.active, c.passive, c.face, c.orientation); };
    std::vector<std::tuple<int, int, int, int>> k1, k2;
    for (const auto& c : w1.connections) k1.push_back(key(c));
    for (const auto& c : w2.connections) k2.push_back(key(c));
    std::sort(k1.begin(), k1.end());
    std::sort(k2.begin(), k2.end());
    EXPECT_EQ(k1, k2);
    // Finalizing twice changes nothing (R_file is kept).
    Scene again = back;
    finalizeScene(again);
    for (size_t k = 0; k < back.assemblies.size(); ++k)
      EXPECT_LT(poseError(again.assemblies[k].assembly.T_world_base, back.assemblies[k].assembly.T_world_base), 1e-12);
  }
}

}  // namespace
}  // namespace m2r::planner

namespace m2r::planner {
namespace {

TEST(WorldState, SetComponentJointsCost) {
  // The planner sets a component's joints at every sampled instant: measure it for a 10-module tree among
  // 30 free modules (printed; a loose bound only).
  const std::uint64_t seed = 3;
  std::mt19937_64 rng(seed);
  Scene scene;
  scene.floor = {10, 10};
  PlacedAssembly tree;
  tree.assembly = randomTree(10, seed);
  scene.assemblies.push_back(tree);
  for (int i = 0; i < 30; ++i) {
    PlacedAssembly f;
    f.assembly = componentAssembly(worldFromScene([&] {
                                     Scene one;
                                     PlacedAssembly p;
                                     p.assembly = randomTree(1, 1);
                                     one.assemblies.push_back(p);
                                     finalizeScene(one);
                                     return one;
                                   }()),
                                   {0});
    f.assembly.ids = {"free" + std::to_string(i)};
    f.x = -4.0 + 0.3 * (i % 10);
    f.y = 3.0 + 0.3 * (i / 10);
    scene.assemblies.push_back(f);
  }
  finalizeScene(scene);
  WorldState world = worldFromScene(scene);
  const std::vector<int> comp = components(world)[0];
  ASSERT_EQ(comp.size(), 10u);
  const int rounds = 500;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < rounds; ++k) setComponentJoints(world, comp, randomAlpha(10, rng));
  const double per = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / rounds;
  std::printf("setComponentJoints, 10 modules in a 40-module world: %.1f us (seed %llu)\n", 1e6 * per,
              static_cast<unsigned long long>(seed));
  EXPECT_LT(per, 5e-3);
}

}  // namespace
}  // namespace m2r::planner
