// Table 1 of the paper (the double-module spatial pose transformation) against topology/docking.
#include "m2r/topology/docking.hpp"

#include <gtest/gtest.h>

#include <set>

#include "topology_test_util.hpp"

namespace m2r {
namespace {

using test::table1;

// All 12 connection modes e = <C0, N, Ck> equal Transy(l) * I_k * O_k^N with the matrices as printed.
TEST(Docking, Table1LiterallyAllTwelveModes) {
  const ModuleSpec& spec = defaultModuleSpec();
  ASSERT_DOUBLE_EQ(spec.edge, 0.1);  // the paper's l
  int checked = 0;
  for (int k = 1; k <= 3; ++k) {
    const int face = spec.faceIndex("C" + std::to_string(k));
    ASSERT_GE(face, 0) << "the M2rBot file has no face C" << k;
    for (int N = 0; N < 4; ++N) {
      SCOPED_TRACE("k = " + std::to_string(k) + ", N = " + std::to_string(N));
      const Eigen::Matrix4d expected = table1(k, N, 0.1);
      const Eigen::Matrix4d got = T_active_passive(spec, face, N).matrix();
      EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-12)
          << "expected (Table 1)\n" << test::str(expected) << "\ngot\n" << test::str(got);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 12);
}

// The typed table itself: the 12 modes are distinct rigid motions, each a lattice symmetry (signed
// permutation) followed by one pitch along +y — so a typo in table1() cannot hide behind the comparison.
TEST(Docking, Table1IsTwelveDistinctLatticeMotions) {
  std::set<std::vector<long>> seen;
  for (int k = 1; k <= 3; ++k)
    for (int N = 0; N < 4; ++N) {
      const Eigen::Matrix4d T = table1(k, N, 0.1);
      const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
      EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
      EXPECT_LT((T.topRightCorner<3, 1>() - Eigen::Vector3d(0, 0.1, 0)).norm(), 1e-15);
      std::vector<long> key;
      for (int i = 0; i < 9; ++i) key.push_back(std::lround(R(i / 3, i % 3)));
      seen.insert(key);
    }
  EXPECT_EQ(seen.size(), 12u);
}

// The face-level dock: the passive face frame sits on the active face (same origin), its outward normal
// opposite, and its key direction turned by N quarter turns about the active normal.
TEST(Docking, FacesMeetBackToBack) {
  const ModuleSpec& spec = defaultModuleSpec();
  for (int N = 0; N < 4; ++N) {
    SCOPED_TRACE("N = " + std::to_string(N));
    const Eigen::Isometry3d T = T_activeFace_passiveFace(spec, N);
    EXPECT_LT(T.translation().norm(), 1e-15);
    EXPECT_LT((T.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-15);
    const double angle = std::atan2(T.linear()(1, 0), T.linear()(0, 0));
    const double expected = std::remainder(N * M_PI / 2, 2 * M_PI);
    EXPECT_NEAR(std::remainder(angle - expected, 2 * M_PI), 0.0, 1e-12) << "angle " << angle;
  }
}

// At alpha = 0, the passive module placed by T has its face Ck exactly on the active module's C0, with
// opposite normals — for every one of the 12 modes, from the face frames in the module file.
TEST(Docking, PassiveFaceLandsOnActiveFace) {
  const ModuleSpec& spec = defaultModuleSpec();
  const FaceSpec& c0 = spec.face(spec.activeFace());
  EXPECT_EQ(c0.name, "C0");
  for (int k = 1; k <= 3; ++k) {
    const int face = spec.faceIndex("C" + std::to_string(k));
    for (int N = 0; N < 4; ++N) {
      SCOPED_TRACE("k = " + std::to_string(k) + ", N = " + std::to_string(N));
      Eigen::Isometry3d T_ap;
      T_ap.matrix() = table1(k, N, spec.edge);
      const Eigen::Isometry3d T_a_c0 = c0.T_frame_face;
      const Eigen::Isometry3d T_a_ck = T_ap * spec.face(face).T_frame_face;
      EXPECT_LT((T_a_c0.translation() - T_a_ck.translation()).norm(), 1e-15);
      EXPECT_NEAR(T_a_c0.linear().col(2).dot(T_a_ck.linear().col(2)), -1.0, 1e-15);
    }
  }
}

// Nothing of M2rBot is hard-coded: a module type with twice the edge (face centres twice as far out)
// gives Table 1 with l = 0.2.
TEST(Docking, Table1FollowsTheModuleFilesEdge) {
  ModuleSpec big = defaultModuleSpec();
  big.edge = 0.2;
  for (FaceSpec& f : big.faces) f.T_frame_face.translation() *= 2;
  for (int k = 1; k <= 3; ++k)
    for (int N = 0; N < 4; ++N) {
      SCOPED_TRACE("k = " + std::to_string(k) + ", N = " + std::to_string(N));
      EXPECT_LT((T_active_passive(big, big.faceIndex("C" + std::to_string(k)), N).matrix() - table1(k, N, 0.2))
                    .cwiseAbs()
                    .maxCoeff(),
                1e-12);
    }
}

}  // namespace
}  // namespace m2r
