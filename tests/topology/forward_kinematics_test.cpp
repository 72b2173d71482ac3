// Forward kinematics: the lattice property and Table 1 at alpha = 0 on random trees, base independence,
// the joint sign rule (Eq. 12), joint twists by finite differences, loop closure of a ring.
#include "m2r/topology/forward_kinematics.hpp"

#include <gtest/gtest.h>

#include <iostream>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "m2r/topology/random_assembly.hpp"
#include "topology_test_util.hpp"

namespace m2r {
namespace {

using test::poseDiff;
using test::table1;

constexpr double kL = 0.1;  // the paper's edge

/// Random tree i of a sweep: 1..16 modules, random base, varied docking mix.
Assembly sweepAssembly(std::uint64_t seed) {
  RandomAssemblyRequest req;
  req.seed = seed;
  req.modules = 1 + static_cast<int>(seed % 16);
  req.random_base = true;
  req.reverse_dock_probability = (seed % 3) * 0.35;
  req.chain = seed % 7 == 0;
  req.random_base_pose = seed % 2 == 0;
  return randomTreeAssembly(req);
}

Eigen::VectorXd randomAlpha(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-M_PI / 2, M_PI / 2);
  Eigen::VectorXd a(n);
  for (int i = 0; i < n; ++i) a[i] = u(rng);
  return a;
}

/// Rotation by t about x, typed out.
Eigen::Matrix3d Rx(double t) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t);
  return R;
}

// Face centres and outward normals as docs/module-model.md reads Table 1 (module frame, alpha = 0): C0 +y on U_a;
// C1 -x, C2 -y, C3 +x on U_b. Typed here, not taken from the module file.
const Eigen::Vector3d kFaceNormal[4] = {{0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {1, 0, 0}};
const int kFaceFrame[4] = {0, 1, 1, 1};

// The lattice model of docs/module-model.md: with all joints at zero every module sits on the cubic lattice of pitch
// l, axes aligned, one per cell; every docked pair is face to face, and the pose of the passive module in
// the active module's frame, as forward kinematics puts them, is Table 1's T.
TEST(ForwardKinematics, LatticeAndTable1AtZeroOnRandomTrees) {
  const int kAssemblies = 240;
  std::set<std::pair<int, int>> modes_seen;
  int docks = 0, modules = 0;
  for (std::uint64_t seed = 1; seed <= kAssemblies; ++seed) {
    const Assembly a = sweepAssembly(seed);
    SCOPED_TRACE("randomTreeAssembly seed " + std::to_string(seed) + ", " + std::to_string(a.size()) +
                 " modules, base " + a.ids[a.base] + "\n" + assemblyToYaml(a));
    const KinematicTree tree = buildKinematicTree(a);
    KinematicsData data(tree);
    forwardKinematics(tree, data, Eigen::VectorXd::Zero(a.size()));
    const Eigen::Isometry3d T_base_world = a.T_world_base.inverse();
    EXPECT_LT(poseDiff(data.T_world_frame[a.base][0], a.T_world_base), 1e-15);
    std::set<std::tuple<long, long, long>> cells;
    for (int m = 0; m < a.size(); ++m) {
      ++modules;
      EXPECT_LT(poseDiff(data.T_world_frame[m][0], data.T_world_frame[m][1]), 1e-12) << "U_a != U_b at 0, " << a.ids[m];
      for (int f = 0; f < 2; ++f) {
        const Eigen::Isometry3d T = T_base_world * data.T_world_frame[m][f];
        const Eigen::Vector3d cell = T.translation() / kL;
        EXPECT_LT((cell - cell.array().round().matrix()).cwiseAbs().maxCoeff(), 1e-9)
            << a.ids[m] << " frame " << f << " off the lattice: " << cell.transpose();
        const Eigen::Matrix3d R = T.linear();
        EXPECT_LT((R - R.array().round().matrix()).cwiseAbs().maxCoeff(), 1e-12) << "axes not on the lattice:\n" << R;
        EXPECT_LE(R.array().round().abs().maxCoeff(), 1.0);
        if (f == 0) {
          EXPECT_TRUE(cells.insert({std::lround(cell.x()), std::lround(cell.y()), std::lround(cell.z())}).second)
              << a.ids[m] << " shares cell " << cell.transpose();
        }
      }
    }
    for (const Connection& c : a.connections) {
      ++docks;
      const std::string k_name = a.spec->face(c.face).name;
      ASSERT_EQ(k_name.size(), 2u);
      const int k = k_name[1] - '0';
      modes_seen.insert({k, c.orientation});
      SCOPED_TRACE(a.describe(c));
      // Face to face, from the typed face geometry on the frame each face sits on.
      const Eigen::Isometry3d& T_w_active = data.T_world_frame[c.active][kFaceFrame[0]];
      const Eigen::Isometry3d& T_w_passive = data.T_world_frame[c.passive][kFaceFrame[k]];
      const Eigen::Vector3d p0 = T_w_active * (kFaceNormal[0] * kL / 2);
      const Eigen::Vector3d pk = T_w_passive * (kFaceNormal[k] * kL / 2);
      EXPECT_LT((p0 - pk).norm(), 1e-12) << "C0 at " << p0.transpose() << ", " << k_name << " at " << pk.transpose();
      EXPECT_NEAR((T_w_active.linear() * kFaceNormal[0]).dot(T_w_passive.linear() * kFaceNormal[k]), -1.0, 1e-12);
      // The same through the library's face frames.
      const Eigen::Isometry3d F0 = T_world_face(tree, data, c.active, a.spec->activeFace());
      const Eigen::Isometry3d Fk = T_world_face(tree, data, c.passive, c.face);
      EXPECT_LT((F0.translation() - Fk.translation()).norm(), 1e-12);
      EXPECT_NEAR(F0.linear().col(2).dot(Fk.linear().col(2)), -1.0, 1e-12);
      // Table 1: pose of the passive module in the active module's frame.
      const Eigen::Matrix4d T_ap = (data.T_world_frame[c.active][0].inverse() * data.T_world_frame[c.passive][0]).matrix();
      EXPECT_LT((T_ap - table1(k, c.orientation, kL)).cwiseAbs().maxCoeff(), 1e-12)
          << "FK gives\n" << test::str(T_ap) << "\nTable 1 says\n" << test::str(table1(k, c.orientation, kL));
    }
  }
  EXPECT_GT(docks, 1000);
  EXPECT_EQ(modes_seen.size(), 12u) << "the sweep did not exercise every connection mode";
  std::cout << kAssemblies << " random trees, " << modules << " modules, " << docks << " docks checked\n";
}

// Any module can be the base: re-rooting at X with X's world pose kept gives the same world pose for
// every frame, face and COM, at random joint vectors.
TEST(ForwardKinematics, AnyModuleCanBeTheBase) {
  std::mt19937_64 rng(20240611);
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    const Assembly a = sweepAssembly(seed * 7 + 3);
    const Eigen::VectorXd alpha = randomAlpha(a.size(), rng);
    SCOPED_TRACE("assembly seed " + std::to_string(seed * 7 + 3) + "\n" + assemblyToYaml(a));
    const KinematicTree tree = buildKinematicTree(a);
    KinematicsData data(tree);
    forwardKinematics(tree, data, alpha);
    for (int X = 0; X < a.size(); ++X) {
      SCOPED_TRACE("new base " + a.ids[X]);
      Assembly b = a;
      b.base = X;
      b.T_world_base = data.T_world_frame[X][0];
      finalizeAssembly(b);
      const KinematicTree tree_b = buildKinematicTree(b);
      KinematicsData data_b(tree_b);
      forwardKinematics(tree_b, data_b, alpha);
      for (int m = 0; m < a.size(); ++m) {
        for (int f = 0; f < 2; ++f)
          EXPECT_LT(poseDiff(data_b.T_world_frame[m][f], data.T_world_frame[m][f]), 1e-12) << a.ids[m] << " frame " << f;
        for (size_t face = 0; face < a.spec->faces.size(); ++face)
          EXPECT_LT(poseDiff(T_world_face(tree_b, data_b, m, static_cast<int>(face)),
                             T_world_face(tree, data, m, static_cast<int>(face))),
                    1e-12);
      }
      EXPECT_LT((p_world_com(tree_b, data_b) - p_world_com(tree, data)).norm(), 1e-12);
    }
  }
}

// Eq. 12: whatever the base, U_b relative to U_a is the rotation by +alpha about the module's joint axis
// (x through the module origin); in world terms T_world_b * T_world_a^-1 is the rotation by alpha about the
// world line through U_a's origin along U_a's x axis. The tree coordinate is q = sign * alpha.
TEST(ForwardKinematics, SignRuleEq12WhateverTheBase) {
  std::mt19937_64 rng(77);
  int flipped = 0, straight = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    Assembly a = sweepAssembly(seed * 13 + 1);
    const Eigen::VectorXd alpha = randomAlpha(a.size(), rng);
    for (int X = 0; X < a.size(); ++X) {
      SCOPED_TRACE("assembly seed " + std::to_string(seed * 13 + 1) + ", base " + a.ids[X]);
      a.base = X;
      finalizeAssembly(a);
      const KinematicTree tree = buildKinematicTree(a);
      KinematicsData data(tree);
      forwardKinematics(tree, data, alpha);
      for (int m = 0; m < a.size(); ++m) {
        const Eigen::Isometry3d& Ta = data.T_world_frame[m][0];
        const Eigen::Isometry3d& Tb = data.T_world_frame[m][1];
        const Eigen::Isometry3d T_a_b = Ta.inverse() * Tb;
        EXPECT_LT((T_a_b.linear() - Rx(alpha[m])).cwiseAbs().maxCoeff(), 1e-12) << a.ids[m];
        EXPECT_LT(T_a_b.translation().norm(), 1e-12) << a.ids[m];
        Eigen::Isometry3d W = Eigen::Isometry3d::Identity();
        W.linear() = Eigen::AngleAxisd(alpha[m], Ta.linear().col(0)).toRotationMatrix();
        W.translation() = Ta.translation() - W.linear() * Ta.translation();
        EXPECT_LT(poseDiff(Tb * Ta.inverse(), W), 1e-12) << a.ids[m];
        const int body = tree.body_of_module[m];
        const bool enters_through_a = tree.body_of_frame[m][0] == tree.bodies[body].parent;
        EXPECT_EQ(tree.bodies[body].sign, enters_through_a ? +1 : -1);
        EXPECT_NEAR(data.q[body], (enters_through_a ? 1 : -1) * alpha[m], 1e-15);
        (enters_through_a ? straight : flipped)++;
      }
    }
  }
  // Both directions of traversal occurred.
  EXPECT_GT(flipped, 100);
  EXPECT_GT(straight, 100);
}

// The joint twist of each body, in the body frame: T_world_body^-1 dT_world_body/dalpha_m = sign * s^
// (central differences), and a joint moves only the bodies of its subtree.
TEST(ForwardKinematics, TwistsByFiniteDifferences) {
  std::mt19937_64 rng(5);
  const double h = 1e-6;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const Assembly a = sweepAssembly(seed * 5 + 2);
    SCOPED_TRACE("assembly seed " + std::to_string(seed * 5 + 2));
    const KinematicTree tree = buildKinematicTree(a);
    KinematicsData d0(tree), dp(tree), dm(tree);
    const Eigen::VectorXd alpha = randomAlpha(a.size(), rng);
    forwardKinematics(tree, d0, alpha);
    for (int m = 0; m < a.size(); ++m) {
      Eigen::VectorXd ap = alpha, am = alpha;
      ap[m] += h;
      am[m] -= h;
      forwardKinematics(tree, dp, ap);
      forwardKinematics(tree, dm, am);
      const int k = tree.body_of_module[m];
      const LinkBody& b = tree.bodies[k];
      const Eigen::Matrix4d dT = (dp.T_world_body[k].matrix() - dm.T_world_body[k].matrix()) / (2 * h);
      const Eigen::Matrix4d body_twist_hat = d0.T_world_body[k].matrix().inverse() * dT;
      Eigen::Matrix4d expected = Eigen::Matrix4d::Zero();
      expected.topLeftCorner<3, 3>() = b.sign * hat(b.twist.tail<3>());
      expected.topRightCorner<3, 1>() = b.sign * b.twist.head<3>();
      EXPECT_LT((body_twist_hat - expected).cwiseAbs().maxCoeff(), 1e-7) << a.ids[m];
      // The twist is the module file's joint (axis x through the origin) seen from the moving frame.
      Vector6d s;
      s << 0, 0, 0, 1, 0, 0;
      EXPECT_LT((b.twist - s).norm(), 1e-15);
      for (int j = 0; j < tree.numBodies(); ++j) {
        bool in_subtree = false;
        for (int p = j; p >= 0; p = tree.bodies[p].parent) in_subtree |= p == k;
        const double moved = poseDiff(dp.T_world_body[j], dm.T_world_body[j]);
        if (!in_subtree) {
          EXPECT_EQ(moved, 0.0) << "body " << j << " moved by " << a.ids[m];
        }
      }
    }
  }
}

// Whole-assembly COM = mass-weighted mean of every frame's COM, placed by FK.
TEST(ForwardKinematics, AssemblyCentreOfMass) {
  std::mt19937_64 rng(9);
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const Assembly a = sweepAssembly(seed);
    const KinematicTree tree = buildKinematicTree(a);
    KinematicsData data(tree);
    forwardKinematics(tree, data, randomAlpha(a.size(), rng));
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double m = 0;
    for (int i = 0; i < a.size(); ++i)
      for (int f = 0; f < 2; ++f) {
        c += a.spec->frames[f].mass * (data.T_world_frame[i][f] * a.spec->frames[f].com);
        m += a.spec->frames[f].mass;
      }
    EXPECT_NEAR(m, a.size() * 1.0, 1e-12);
    EXPECT_LT((p_world_com(tree, data) - c / m).norm(), 1e-12) << "seed " << seed;
  }
}

TEST(ForwardKinematics, WrongJointVectorSize) {
  const Assembly a = sweepAssembly(3);
  const KinematicTree tree = buildKinematicTree(a);
  KinematicsData data(tree);
  EXPECT_THROW(forwardKinematics(tree, data, Eigen::VectorXd::Zero(a.size() + 1)), std::invalid_argument);
}

// The ring closes at alpha = 0; the closure residual is a real measurement (it opens when a single joint
// of the ring moves).
TEST(ForwardKinematics, RingClosesAtZero) {
  const Assembly a = loadAssembly(test::dataPath("ring4.yaml"));
  const KinematicTree tree = buildKinematicTree(a);
  ASSERT_EQ(tree.loops.size(), 1u);
  KinematicsData data(tree);
  forwardKinematics(tree, data, Eigen::VectorXd::Zero(4));
  const auto err = loopClosureErrors(tree, data);
  ASSERT_EQ(err.size(), 1u);
  EXPECT_LT(err[0].first, 1e-12);
  EXPECT_LT(err[0].second, 1e-12);
  // The loop dock's frames in FK are Table 1's T apart.
  const Connection& c = a.connections[tree.loops[0].connection];
  const int k = a.spec->face(c.face).name[1] - '0';
  EXPECT_LT(((data.T_world_frame[c.active][0].inverse() * data.T_world_frame[c.passive][0]).matrix() -
             table1(k, c.orientation, kL))
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(4);
  alpha[2] = 0.3;
  forwardKinematics(tree, data, alpha);
  EXPECT_GT(loopClosureErrors(tree, data)[0].first + loopClosureErrors(tree, data)[0].second, 1e-3);
}

}  // namespace
}  // namespace m2r
