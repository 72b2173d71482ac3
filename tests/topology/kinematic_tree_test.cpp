// Link bodies and the kinematic tree over them (the paper's Sections 2 and 3.1, Eq. 3–8): structure, rigidity, mass properties with
// the parallel-axis term (the paper's Eq. 6 erratum), against brute force and a hand computation.
#include "m2r/topology/kinematic_tree.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>

#include "m2r/topology/docking.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/random_assembly.hpp"
#include "topology_test_util.hpp"

namespace m2r {
namespace {

using test::poseDiff;

Assembly sweepAssembly(std::uint64_t seed) {
  RandomAssemblyRequest req;
  req.seed = seed;
  req.modules = 1 + static_cast<int>(seed % 16);
  req.reverse_dock_probability = (seed % 3) * 0.35;
  req.random_base_pose = seed % 2 == 1;
  return randomTreeAssembly(req);
}

Eigen::VectorXd randomAlpha(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-M_PI / 2, M_PI / 2);
  Eigen::VectorXd a(n);
  for (int i = 0; i < n; ++i) a[i] = u(rng);
  return a;
}

// Structure on random trees: n + 1 bodies, every U-frame in exactly one body, depth-first order, one
// joint per non-root body, the sign rule, masses.
TEST(KinematicTree, StructureOnRandomTrees) {
  for (std::uint64_t seed = 1; seed <= 220; ++seed) {
    const Assembly a = sweepAssembly(seed);
    SCOPED_TRACE("randomTreeAssembly seed " + std::to_string(seed) + "\n" + assemblyToYaml(a));
    const KinematicTree tree = buildKinematicTree(a);
    const int n = a.size();
    ASSERT_EQ(tree.numBodies(), n + 1);
    ASSERT_EQ(tree.numJoints(), n);
    // Each frame appears in exactly one body's frame list, and the lookup tables agree.
    std::map<std::pair<int, int>, int> count;
    double mass = 0;
    for (int k = 0; k < tree.numBodies(); ++k) {
      const LinkBody& b = tree.bodies[k];
      ASSERT_FALSE(b.frames.empty());
      ASSERT_EQ(b.frames.size(), b.T_body_frame.size());
      EXPECT_LT(poseDiff(b.T_body_frame[0], Eigen::Isometry3d::Identity()), 1e-15) << "frames[0] is the reference";
      for (size_t i = 0; i < b.frames.size(); ++i) {
        const FrameRef f = b.frames[i];
        ++count[{f.module, f.frame}];
        EXPECT_EQ(tree.body_of_frame[f.module][f.frame], k);
        EXPECT_EQ(tree.slot_of_frame[f.module][f.frame], static_cast<int>(i));
        EXPECT_EQ(poseDiff(tree.T_body_frame(f), b.T_body_frame[i]), 0.0);
      }
      EXPECT_NEAR(b.mass, 0.5 * b.frames.size(), 1e-15);
      mass += b.mass;
      if (k == 0) {
        EXPECT_EQ(b.parent, -1);
        EXPECT_EQ(b.module, -1);
        EXPECT_EQ(b.frames[0], (FrameRef{a.base, 0})) << "the root's reference is the base's U_a";
        continue;
      }
      ASSERT_GE(b.parent, 0);
      EXPECT_LT(b.parent, k) << "not depth-first: parent after child";
      const auto& siblings = tree.bodies[b.parent].children;
      EXPECT_EQ(std::count(siblings.begin(), siblings.end(), k), 1);
      // The body hangs from its parent by its module's joint: one frame of that module on each side.
      const int m = b.module;
      ASSERT_GE(m, 0);
      EXPECT_EQ(tree.body_of_module[m], k);
      const int f_parent = tree.body_of_frame[m][0] == b.parent ? 0 : 1;
      EXPECT_EQ(tree.body_of_frame[m][f_parent], b.parent);
      EXPECT_EQ(tree.body_of_frame[m][1 - f_parent], k);
      EXPECT_EQ(b.frames[0], (FrameRef{m, 1 - f_parent})) << "the reference frame is the joint's moving side";
      EXPECT_EQ(b.sign, f_parent == 0 ? +1 : -1) << "Eq. 12";
      EXPECT_LT(poseDiff(b.T_parent_joint, tree.T_body_frame(FrameRef{m, f_parent})), 1e-15);
    }
    for (int m = 0; m < n; ++m)
      for (int f = 0; f < 2; ++f) EXPECT_EQ((count[{m, f}]), 1) << a.ids[m] << " frame " << f;
    EXPECT_NEAR(mass, n * 1.0, 1e-12) << "masses sum to n * 1 kg";
    // The depth-first order from the root: children listed in increasing order, each subtree contiguous.
    std::vector<int> order;
    std::vector<int> stack{0};
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      order.push_back(k);
      const auto& ch = tree.bodies[k].children;
      for (auto it = ch.rbegin(); it != ch.rend(); ++it) stack.push_back(*it);
    }
    std::vector<int> expected(tree.numBodies());
    std::iota(expected.begin(), expected.end(), 0);
    EXPECT_EQ(order, expected);
    EXPECT_TRUE(tree.loops.empty());
  }
}

// Frames in one body stay rigidly together at any joint vector; the two frames of a module whose joint
// moves do not.
TEST(KinematicTree, BodiesAreRigid) {
  std::mt19937_64 rng(31);
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    const Assembly a = sweepAssembly(seed);
    SCOPED_TRACE("seed " + std::to_string(seed));
    const KinematicTree tree = buildKinematicTree(a);
    KinematicsData d0(tree), d1(tree);
    forwardKinematics(tree, d0, Eigen::VectorXd::Zero(a.size()));
    const Eigen::VectorXd alpha = randomAlpha(a.size(), rng);
    forwardKinematics(tree, d1, alpha);
    for (const LinkBody& b : tree.bodies)
      for (const FrameRef& f : b.frames) {
        const FrameRef& r = b.frames[0];
        const Eigen::Isometry3d rel0 = d0.T_world_frame[r.module][r.frame].inverse() * d0.T_world_frame[f.module][f.frame];
        const Eigen::Isometry3d rel1 = d1.T_world_frame[r.module][r.frame].inverse() * d1.T_world_frame[f.module][f.frame];
        EXPECT_LT(poseDiff(rel0, rel1), 1e-12) << tree.frameName(f) << " moves against " << tree.frameName(r);
      }
    for (int m = 0; m < a.size(); ++m) {
      const Eigen::Isometry3d rel = d1.T_world_frame[m][0].inverse() * d1.T_world_frame[m][1];
      EXPECT_NEAR(Eigen::AngleAxisd(rel.linear()).angle(), std::abs(alpha[m]), 1e-9);
    }
  }
}

// Mass properties against a brute-force recomputation from the frames' world poses (each frame's own
// inertia rotated into the world plus the parallel-axis term about the body COM), at random joint vectors.
TEST(KinematicTree, MassPropertiesAgainstBruteForce) {
  std::mt19937_64 rng(4);
  for (std::uint64_t seed = 1; seed <= 120; ++seed) {
    const Assembly a = sweepAssembly(seed);
    SCOPED_TRACE("seed " + std::to_string(seed));
    const KinematicTree tree = buildKinematicTree(a);
    KinematicsData data(tree);
    forwardKinematics(tree, data, randomAlpha(a.size(), rng));
    // Group frames by body through the lookup, then recompute from world poses only.
    for (int k = 0; k < tree.numBodies(); ++k) {
      double m = 0;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      std::vector<FrameRef> members;
      for (int i = 0; i < a.size(); ++i)
        for (int f = 0; f < 2; ++f)
          if (tree.body_of_frame[i][f] == k) members.push_back({i, f});
      for (const FrameRef& f : members) {
        const FrameSpec& fs = a.spec->frames[f.frame];
        m += fs.mass;
        c += fs.mass * (data.T_world_frame[f.module][f.frame] * fs.com);
      }
      c /= m;
      Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
      for (const FrameRef& f : members) {
        const FrameSpec& fs = a.spec->frames[f.frame];
        const Eigen::Matrix3d R = data.T_world_frame[f.module][f.frame].linear();
        const Eigen::Vector3d d = data.T_world_frame[f.module][f.frame] * fs.com - c;
        J += R * fs.inertia * R.transpose() + fs.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
      }
      const LinkBody& b = tree.bodies[k];
      const Eigen::Matrix3d R_wb = data.T_world_body[k].linear();
      EXPECT_NEAR(b.mass, m, 1e-15);
      EXPECT_LT((data.p_world_com[k] - c).norm(), 1e-12) << "body " << k;
      EXPECT_LT((data.T_world_body[k] * b.com - c).norm(), 1e-12) << "body " << k;
      EXPECT_LT((R_wb * b.inertia * R_wb.transpose() - J).cwiseAbs().maxCoeff(), 1e-15) << "body " << k;
      EXPECT_LT((b.inertia - b.inertia.transpose()).cwiseAbs().maxCoeff(), 1e-18);
    }
  }
}

// Two modules stacked: m2's C0 on m1's C2 (N = 0) puts m2 right below m1 along -y; the middle body is
// m1's U_b (the -y half of m1's cube) and m2's U_a (the +y half of m2's cube): together a solid box
// 0.1 x 0.1 x 0.1 of 1 kg centred on the common face. By hand: d = ±(0, l/4, 0),
// I = sum J + m (|d|^2 I - d d^T) = that of a uniform cube, m l^2 / 6 on the diagonal. Eq. 6 without the
// parallel-axis term would give 2J, which is wrong about x and z.
TEST(KinematicTree, TwoStackedModulesByHand) {
  const Assembly a = parseAssembly(
      "modules: [m1, m2]\nbase_pose: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\n"
      "connections:\n  - {active: m2, passive: m1, face: C2, orientation: 0}\n",
      "stacked");
  const KinematicTree tree = buildKinematicTree(a);
  ASSERT_EQ(tree.numBodies(), 3);
  const int mid = tree.body_of_frame[0][1];
  ASSERT_EQ(tree.body_of_frame[1][0], mid) << "m1.b and m2.a must be one body";
  KinematicsData data(tree);
  forwardKinematics(tree, data, Eigen::VectorXd::Zero(2));
  const double l = 0.1, m = 0.5;
  const Eigen::Matrix3d J = a.spec->frames[0].inertia;  // both frames carry the same J in the file
  ASSERT_EQ(J, a.spec->frames[1].inertia);
  const Eigen::Vector3d c(0, -l / 2, 0);  // the common face of m1 and m2
  const Eigen::Vector3d d1(0, l / 4, 0), d2(0, -l / 4, 0);
  const Eigen::Matrix3d I3 = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d expected =
      J + m * (d1.squaredNorm() * I3 - d1 * d1.transpose()) + J + m * (d2.squaredNorm() * I3 - d2 * d2.transpose());
  const Eigen::Matrix3d R = data.T_world_body[mid].linear();
  EXPECT_NEAR(tree.bodies[mid].mass, 1.0, 1e-15);
  EXPECT_LT((data.p_world_com[mid] - c).norm(), 1e-15) << data.p_world_com[mid].transpose();
  EXPECT_LT((R * tree.bodies[mid].inertia * R.transpose() - expected).cwiseAbs().maxCoeff(), 1e-15)
      << "got\n" << R * tree.bodies[mid].inertia * R.transpose() << "\nexpected\n" << expected;
  // The uniform-cube closed form, and a reminder of the size of the paper's omission.
  EXPECT_LT((expected - (1.0 * l * l / 6) * I3).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_GT(((2 * J) - expected).cwiseAbs().maxCoeff(), 5e-4);
  // The end bodies are single frames.
  EXPECT_EQ(tree.bodies[tree.body_of_frame[0][0]].frames.size(), 1u);
  EXPECT_EQ(tree.bodies[tree.body_of_frame[1][1]].frames.size(), 1u);
}

// Two modules side by side (m2's C0 on m1's C1, N = 0: m2 at -x of m1, turned by -90 deg about z): the
// middle body is m1's U_b and m2's U_a, an L-shaped pair. By hand in m1's frame: m1.b's COM at
// (0, -l/4, 0) with R = I; m2.a's COM at (-l + l/4, 0, 0) with R = Rz(-90 deg).
TEST(KinematicTree, TwoSideBySideModulesByHand) {
  const Assembly a = parseAssembly(
      "modules: [m1, m2]\nbase_pose: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\n"
      "connections:\n  - {active: m2, passive: m1, face: C1, orientation: 0}\n",
      "side-by-side");
  const KinematicTree tree = buildKinematicTree(a);
  const int mid = tree.body_of_frame[0][1];
  ASSERT_EQ(tree.body_of_frame[1][0], mid);
  KinematicsData data(tree);
  forwardKinematics(tree, data, Eigen::VectorXd::Zero(2));
  const double l = 0.1, m = 0.5;
  const Eigen::Matrix3d J = a.spec->frames[0].inertia;
  Eigen::Matrix3d Rz_m90;
  Rz_m90 << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  const Eigen::Vector3d p1(0, -l / 4, 0), p2(-3 * l / 4, 0, 0);
  const Eigen::Vector3d c = (p1 + p2) / 2;
  const Eigen::Vector3d d1 = p1 - c, d2 = p2 - c;
  const Eigen::Matrix3d I3 = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d expected = J + m * (d1.squaredNorm() * I3 - d1 * d1.transpose()) +
                                   Rz_m90 * J * Rz_m90.transpose() + m * (d2.squaredNorm() * I3 - d2 * d2.transpose());
  EXPECT_LT((data.p_world_com[mid] - c).norm(), 1e-15) << data.p_world_com[mid].transpose();
  const Eigen::Matrix3d R = data.T_world_body[mid].linear();
  EXPECT_LT((R * tree.bodies[mid].inertia * R.transpose() - expected).cwiseAbs().maxCoeff(), 1e-15)
      << "got\n" << R * tree.bodies[mid].inertia * R.transpose() << "\nexpected\n" << expected;
  EXPECT_GT(std::abs(expected(0, 1)), 1e-4) << "the L shape has a product of inertia";
}

// A single module: two bodies, the root (U_a) and U_b on the joint with sign +1.
TEST(KinematicTree, SingleModule) {
  const Assembly a = parseAssembly("modules: [solo]\n", "solo");
  const KinematicTree tree = buildKinematicTree(a);
  ASSERT_EQ(tree.numBodies(), 2);
  EXPECT_EQ(tree.bodies[1].parent, 0);
  EXPECT_EQ(tree.bodies[1].module, 0);
  EXPECT_EQ(tree.bodies[1].sign, +1);
  EXPECT_EQ(tree.frameName(tree.bodies[0].frames[0]), "solo.a");
  EXPECT_EQ(tree.frameName(tree.bodies[1].frames[0]), "solo.b");
  EXPECT_LT((tree.bodies[0].com - a.spec->frames[0].com).norm(), 1e-15);
  EXPECT_LT((tree.bodies[1].inertia - a.spec->frames[1].inertia).norm(), 1e-18);
}

// A loop assembly: the spanning tree carries the bodies, the loop dock becomes a closure constraint with
// Table 1's pose.
TEST(KinematicTree, RingKeepsItsClosingDockAsAConstraint) {
  const Assembly a = loadAssembly(test::dataPath("ring4.yaml"));
  const KinematicTree tree = buildKinematicTree(a);
  ASSERT_EQ(tree.loops.size(), 1u);
  const LoopClosure& lc = tree.loops[0];
  const Connection& c = a.connections[lc.connection];
  EXPECT_EQ(lc.active, (FrameRef{c.active, 0}));
  EXPECT_EQ(lc.passive, (FrameRef{c.passive, 1}));
  const int k = a.spec->face(c.face).name[1] - '0';
  EXPECT_LT((lc.T_active_passive.matrix() - test::table1(k, c.orientation, 0.1)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(tree.numBodies(), a.size() + 1);
}

}  // namespace
}  // namespace m2r

namespace m2r {
namespace {

// A chain as long as an assembly may usefully be (the loader's limit is kMaxAssemblyModules): the tree is
// built without recursion (a recursive build overflowed the stack at about 10^5 modules), bodies in
// depth-first order, and forward kinematics puts the last module where n straight docks put it.
TEST(KinematicTree, HundredThousandModuleChain) {
  const int n = 100000;
  Assembly a;
  a.spec = std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
  for (int i = 0; i < n; ++i) a.ids.push_back("m" + std::to_string(i));
  const int c2 = a.spec->faceIndex("C2");
  for (int i = 1; i < n; ++i) a.connections.push_back({i, i - 1, c2, 0, 0});
  finalizeAssembly(a);
  const KinematicTree tree = buildKinematicTree(a);
  ASSERT_EQ(tree.numJoints(), n);
  for (int m = 0; m < n; ++m) ASSERT_EQ(tree.bodies[tree.body_of_module[m]].module, m);
  for (int k = 1; k < tree.numBodies(); ++k) ASSERT_LT(tree.bodies[k].parent, k);
  KinematicsData data(tree);
  forwardKinematics(tree, data, Eigen::VectorXd::Zero(n));
  const Eigen::Isometry3d step = T_active_passive(*a.spec, c2, 0).inverse();  // module i in module i - 1's frame
  Eigen::Isometry3d T = a.T_world_base;
  for (int i = 1; i < n; ++i) T = T * step;
  EXPECT_LT((data.T_world_frame[n - 1][0].translation() - T.translation()).norm(), 1e-6);
}

}  // namespace
}  // namespace m2r
