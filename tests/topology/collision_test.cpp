// Self-collision (FCL) against hand-built cases and an independent separating-axis test.
#include "m2r/topology/collision.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <random>
#include <set>
#include <tuple>

#include "m2r/topology/random_assembly.hpp"
#include "topology_test_util.hpp"

namespace m2r {
namespace {

using Key = std::tuple<int, int, int, int, int, int>;  // module, frame, box of a; then of b (a < b)

/// World box `b` of frame `f` of module `m`, shrunk by the module file's collision margin.
test::Obb worldBox(const KinematicTree& tree, const KinematicsData& data, int m, int f, int b) {
  const ModuleSpec& s = tree.spec();
  const Box& box = s.frames[f].boxes[b];
  const Eigen::Isometry3d& T = data.T_world_frame[m][f];
  return {T * box.center, T.linear(), box.size / 2 - Eigen::Vector3d::Constant(s.collision_margin)};
}

struct BruteForce {
  std::set<Key> overlapping;
  int ambiguous = 0;         ///< pairs within 1e-9 m of touching: not compared
  int same_module_overlaps = 0;
};

/// Every pair of boxes of different modules, by the separating-axis test.
BruteForce bruteForce(const KinematicTree& tree, const KinematicsData& data) {
  BruteForce out;
  const ModuleSpec& s = tree.spec();
  std::vector<std::tuple<int, int, int>> all;
  for (int m = 0; m < tree.numJoints(); ++m)
    for (int f = 0; f < 2; ++f)
      for (size_t b = 0; b < s.frames[f].boxes.size(); ++b) all.emplace_back(m, f, static_cast<int>(b));
  for (size_t i = 0; i < all.size(); ++i)
    for (size_t j = i + 1; j < all.size(); ++j) {
      const auto [m1, f1, b1] = all[i];
      const auto [m2, f2, b2] = all[j];
      const double pen = test::obbPenetration(worldBox(tree, data, m1, f1, b1), worldBox(tree, data, m2, f2, b2));
      if (m1 == m2) {
        out.same_module_overlaps += pen > 1e-9;
        continue;
      }
      if (std::abs(pen) < 1e-9) {
        ++out.ambiguous;
      } else if (pen > 0) {
        out.overlapping.insert({m1, f1, b1, m2, f2, b2});
      }
    }
  return out;
}

std::set<Key> keys(const CollisionResult& r) {
  std::set<Key> k;
  for (const CollisionPair& p : r.pairs)
    k.insert({p.frame_a.module, p.frame_a.frame, p.box_a, p.frame_b.module, p.frame_b.frame, p.box_b});
  return k;
}

std::string describe(const KinematicTree& tree, const std::set<Key>& s) {
  std::string out;
  for (const auto& [m1, f1, b1, m2, f2, b2] : s)
    out += tree.frameName({m1, f1}) + "/" + tree.spec().frames[f1].boxes[b1].name + " x " + tree.frameName({m2, f2}) +
           "/" + tree.spec().frames[f2].boxes[b2].name + "; ";
  return out.empty() ? "none" : out;
}

Assembly randomAssembly(std::uint64_t seed, int max_modules) {
  RandomAssemblyRequest req;
  req.seed = seed;
  req.modules = 1 + static_cast<int>(seed % max_modules);
  req.reverse_dock_probability = (seed % 3) * 0.35;
  req.random_base_pose = seed % 2 == 0;
  return randomTreeAssembly(req);
}

// At alpha = 0 a valid assembly is collision-free: docked faces touch, lattice neighbours that are not
// docked touch too, and neither counts.
TEST(Collision, ValidAssembliesAreCollisionFreeAtZero) {
  int touching_undocked = 0;
  for (std::uint64_t seed = 1; seed <= 240; ++seed) {
    const Assembly a = randomAssembly(seed, 16);
    const KinematicTree tree = buildKinematicTree(a);
    const CollisionResult r = checkSelfCollision(tree, Eigen::VectorXd::Zero(a.size()));
    EXPECT_FALSE(r.collision) << "seed " << seed << ": " << describe(tree, keys(r)) << "\n" << assemblyToYaml(a);
    // Count face-adjacent cells with no dock between them (so that the claim is exercised).
    std::set<std::pair<int, int>> docked;
    for (const Connection& c : a.connections) docked.insert({std::min(c.active, c.passive), std::max(c.active, c.passive)});
    for (int i = 0; i < a.size(); ++i)
      for (int j = i + 1; j < a.size(); ++j)
        if ((a.cells[i] - a.cells[j]).cwiseAbs().sum() == 1 && !docked.count({i, j})) ++touching_undocked;
  }
  EXPECT_GT(touching_undocked, 50);
  // The ring (every neighbour docked, one dock a loop closure) and the same chain left open (m4 and m1
  // neighbours without a dock).
  Assembly ring = loadAssembly(test::dataPath("ring4.yaml"));
  EXPECT_FALSE(checkSelfCollision(buildKinematicTree(ring), Eigen::VectorXd::Zero(4)).collision);
  Assembly open = ring;
  open.connections.pop_back();
  finalizeAssembly(open);
  ASSERT_TRUE(open.isTree());
  ASSERT_EQ((open.cells[0] - open.cells[3]).cwiseAbs().sum(), 1);
  EXPECT_FALSE(checkSelfCollision(buildKinematicTree(open), Eigen::VectorXd::Zero(4)).collision);
}

// The shipped examples, whatever they are, are collision-free at zero.
TEST(Collision, ExamplesAreCollisionFreeAtZero) {
  const std::filesystem::path dir = test::sourcePath("examples/assemblies");
  int n = 0;
  if (std::filesystem::exists(dir))
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      if (e.path().extension() != ".yaml") continue;
      SCOPED_TRACE(e.path().string());
      const Assembly a = loadAssembly(e.path().string());
      const KinematicTree tree = buildKinematicTree(a);
      const CollisionResult r = checkSelfCollision(tree, Eigen::VectorXd::Zero(a.size()));
      EXPECT_FALSE(r.collision) << describe(tree, keys(r));
      ++n;
    }
  std::cout << n << " example assemblies checked\n";
}

// A straight chain of five along -y (each C0 on the previous module's C2, N = 0). Folding the first four
// joints by +90 deg each turns the chain a quarter turn per module about x: the links point -z, +y, +z,
// -y, and m5 comes back into m1's cell. Only m1 and m5 may collide (quarter turns keep every box inside
// its cube); with the last fold undone m5 is in a free cell and nothing collides.
TEST(Collision, ChainFoldingOntoItself) {
  const Assembly a = parseAssembly(R"(modules: [m1, m2, m3, m4, m5]
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
  - {active: m3, passive: m2, face: C2, orientation: 0}
  - {active: m4, passive: m3, face: C2, orientation: 0}
  - {active: m5, passive: m4, face: C2, orientation: 0}
)",
                                   "fold");
  const KinematicTree tree = buildKinematicTree(a);
  Eigen::VectorXd alpha(5);
  alpha << M_PI / 2, M_PI / 2, M_PI / 2, M_PI / 2, 0;
  KinematicsData data(tree);
  forwardKinematics(tree, data, alpha);
  ASSERT_LT((data.T_world_frame[4][0].translation() - data.T_world_frame[0][0].translation()).norm(), 1e-12)
      << "m5 should be back in m1's cell";
  CollisionChecker checker(tree);
  const CollisionResult r = checker.check(data);
  ASSERT_TRUE(r.collision);
  ASSERT_FALSE(r.pairs.empty());
  for (const CollisionPair& p : r.pairs) {
    EXPECT_EQ(p.frame_a.module, 0) << describe(tree, keys(r));
    EXPECT_EQ(p.frame_b.module, 4) << describe(tree, keys(r));
  }
  EXPECT_EQ(keys(r), bruteForce(tree, data).overlapping);
  const CollisionResult first = checker.check(data, {.first_only = true});
  EXPECT_TRUE(first.collision);
  EXPECT_EQ(first.pairs.size(), 1u);

  alpha[3] = 0;
  forwardKinematics(tree, data, alpha);
  const CollisionResult r2 = checker.check(data);
  EXPECT_FALSE(r2.collision) << describe(tree, keys(r2));
}

// The ring of four left open (no closing dock): m4 sits in the cell on m1's C0 side, touching it without a
// dock. At zero that is no collision. Turning m1's joint by 45 deg turns everything beyond m1's U_b
// (m2, m3, m4) about m1's x axis, so relative to m4 it is m1's U_a that turns: its box (a half cube on
// the C0 side) has edges at radius l/sqrt(2) from the axis, and at 45 deg one of them points straight at
// m4, 0.02 m into m4's cell. Expected: a collision, only between m1's U_a and m4, and it includes the box
// of m4 nearest the face (the U_b arm that carries m4's C1). The exact set is the brute force's.
TEST(Collision, ModuleTurned45DegreesNextToAnUndockedNeighbour) {
  Assembly a = loadAssembly(test::dataPath("ring4.yaml"));
  a.connections.pop_back();  // m1's C0 onto m4's C1 closed the ring
  finalizeAssembly(a);
  const KinematicTree tree = buildKinematicTree(a);
  const ModuleSpec& s = tree.spec();
  KinematicsData data(tree);
  forwardKinematics(tree, data, Eigen::VectorXd::Zero(4));
  // m4 is where m1's C0 points, one cell away.
  const Eigen::Vector3d c0 = T_world_face(tree, data, 0, s.activeFace()).translation();
  const Eigen::Vector3d c1_of_m4 = T_world_face(tree, data, 3, s.faceIndex("C1")).translation();
  ASSERT_LT((c0 - c1_of_m4).norm(), 1e-12);
  CollisionChecker checker(tree);
  EXPECT_FALSE(checker.check(data).collision);
  // The box of m4 that touches the shared face: the one whose centre is nearest to it.
  int near_box = -1;
  double best = 1e9;
  for (size_t b = 0; b < s.frames[1].boxes.size(); ++b) {
    const double d = (data.T_world_frame[3][1] * s.frames[1].boxes[b].center - c1_of_m4).norm();
    if (d < best) best = d, near_box = static_cast<int>(b);
  }
  for (double angle : {M_PI / 4, -M_PI / 4}) {
    SCOPED_TRACE("alpha(m1) = " + std::to_string(angle));
    Eigen::VectorXd alpha = Eigen::VectorXd::Zero(4);
    alpha[0] = angle;
    forwardKinematics(tree, data, alpha);
    const CollisionResult r = checker.check(data);
    ASSERT_TRUE(r.collision);
    for (const CollisionPair& p : r.pairs) {
      EXPECT_EQ(p.frame_a, (FrameRef{0, 0})) << describe(tree, keys(r));
      EXPECT_EQ(p.frame_b.module, 3) << describe(tree, keys(r));
    }
    EXPECT_EQ(keys(r).count({0, 0, 0, 3, 1, near_box}), 1u)
        << "expected m1.a x m4.b/" << s.frames[1].boxes[near_box].name << ", got " << describe(tree, keys(r));
    EXPECT_EQ(keys(r), bruteForce(tree, data).overlapping);
    // Turning m4's own joint instead is harmless: only m4's U_a turns, away from m1.
    alpha = Eigen::VectorXd::Zero(4);
    alpha[3] = angle;
    forwardKinematics(tree, data, alpha);
    EXPECT_FALSE(checker.check(data).collision) << describe(tree, keys(checker.check(data)));
  }
  // Half a degree stays clear: m1.a's shrunk box edge rises to 0.0495 (cos + sin)(0.5 deg) = 0.0499 m from
  // m1's centre, short of m4's shrunk boxes at 0.0505 m.
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(4);
  alpha[0] = 0.5 * M_PI / 180;
  forwardKinematics(tree, data, alpha);
  EXPECT_FALSE(checker.check(data).collision);
}

// The two frames of one module never count, even where their boxes overlap (at 90 deg, U_b's base
// swings into U_a's half of the cube).
TEST(Collision, FramesOfOneModuleNeverCollide) {
  const Assembly a = parseAssembly("modules: [solo]\n", "solo");
  const KinematicTree tree = buildKinematicTree(a);
  for (double angle : {M_PI / 2, -M_PI / 2, 1.2, -1.2}) {
    SCOPED_TRACE("alpha = " + std::to_string(angle));
    Eigen::VectorXd alpha(1);
    alpha << angle;
    KinematicsData data(tree);
    forwardKinematics(tree, data, alpha);
    const BruteForce bf = bruteForce(tree, data);
    EXPECT_GT(bf.same_module_overlaps, 0) << "the case does not exercise the rule";
    EXPECT_FALSE(CollisionChecker(tree).check(data).collision);
  }
}

// The checker against the independent separating-axis test, on random trees at random joint vectors: the
// same overlapping pairs, every time. One checker per tree is reused across joint vectors.
TEST(Collision, AgreesWithSeparatingAxisBruteForce) {
  std::mt19937_64 rng(424242);
  std::uniform_real_distribution<double> u(-M_PI / 2, M_PI / 2);
  int colliding_pairs = 0, configurations = 0, colliding_configurations = 0, ambiguous = 0, same_module = 0;
  for (std::uint64_t seed = 1; seed <= 150; ++seed) {
    const Assembly a = randomAssembly(seed, 12);
    const KinematicTree tree = buildKinematicTree(a);
    CollisionChecker checker(tree);
    KinematicsData data(tree);
    for (int trial = 0; trial < 6; ++trial) {
      Eigen::VectorXd alpha(a.size());
      for (int i = 0; i < a.size(); ++i) alpha[i] = trial == 0 ? 0.0 : u(rng);
      // Some trials move only a few joints, so that both outcomes are common.
      if (trial >= 4)
        for (int i = 0; i < a.size(); ++i)
          if (u(rng) < 0.7) alpha[i] = 0;
      forwardKinematics(tree, data, alpha);
      const BruteForce bf = bruteForce(tree, data);
      const CollisionResult r = checker.check(data);
      std::ostringstream trace;
      trace.precision(17);
      trace << "seed " << seed << " trial " << trial << " alpha [" << alpha.transpose() << "]\n" << assemblyToYaml(a);
      ++configurations;
      ambiguous += bf.ambiguous;
      same_module += bf.same_module_overlaps;
      if (bf.ambiguous == 0) {
        EXPECT_EQ(keys(r), bf.overlapping) << trace.str() << "FCL: " << describe(tree, keys(r))
                                           << "\nSAT: " << describe(tree, bf.overlapping);
      }
      EXPECT_EQ(r.collision, !r.pairs.empty());
      EXPECT_EQ(r.pairs.size(), keys(r).size()) << "a pair reported twice";
      colliding_pairs += static_cast<int>(bf.overlapping.size());
      colliding_configurations += !bf.overlapping.empty();
      const CollisionResult first = checker.check(data, {.first_only = true});
      EXPECT_EQ(first.collision, r.collision);
      EXPECT_LE(first.pairs.size(), 1u);
    }
  }
  std::cout << configurations << " configurations, " << colliding_configurations << " with a collision, "
            << colliding_pairs << " overlapping box pairs, " << ambiguous << " touching pairs not compared, "
            << same_module << " same-module overlaps ignored\n";
  EXPECT_GT(colliding_configurations, configurations / 5);
  EXPECT_LT(colliding_configurations, configurations * 4 / 5);
  EXPECT_LT(ambiguous, configurations);
}

}  // namespace
}  // namespace m2r
