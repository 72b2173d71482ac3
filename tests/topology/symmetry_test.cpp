// The module's symmetry group, derived from the module file: M²rBot's, the group laws, what breaks a
// symmetry, a more symmetric module type, and that every symmetry action leaves the physical robot as it is.
#include "m2r/topology/symmetry.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "enumeration_test_util.hpp"
#include "m2r/topology/canonical.hpp"
#include "m2r/topology/random_assembly.hpp"

namespace m2r {
namespace {


TEST(Symmetry, LatticeRotationsFormTheRotationGroupOfTheCube) {
  const auto& R = latticeRotations();
  EXPECT_EQ(R[0], Eigen::Matrix3i::Identity());
  std::set<std::vector<int>> distinct;
  for (int a = 0; a < 24; ++a) {
    EXPECT_EQ(R[a].cast<double>().determinant(), 1.0) << "rotation " << a;
    EXPECT_EQ(R[a] * R[a].transpose(), Eigen::Matrix3i::Identity()) << "rotation " << a;
    distinct.insert(std::vector<int>(R[a].data(), R[a].data() + 9));
    EXPECT_EQ(R[latticeRotationInverse(a)], R[a].transpose());
    for (int b = 0; b < 24; ++b) EXPECT_EQ(R[latticeRotationProduct(a, b)], R[a] * R[b]);
    EXPECT_EQ(latticeRotationIndex(R[a].cast<double>()), a);
  }
  EXPECT_EQ(distinct.size(), 24u);
  EXPECT_EQ(latticeRotationIndex(Eigen::Matrix3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()))), -1);
}

TEST(Symmetry, M2rBotHasTheHalfTurnAboutY) {
  const ModuleSpec& spec = defaultModuleSpec();
  const ModuleSymmetryGroup g = deriveModuleSymmetry(spec);
  ASSERT_EQ(g.order(), 2);
  EXPECT_EQ(g.rejected.size(), 22u);
  EXPECT_EQ(g.elements[0].rotation, 0);
  const Eigen::Matrix3i Ry = latticeRotations()[g.elements[1].rotation];
  EXPECT_EQ(Ry, Eigen::Vector3i(-1, 1, -1).asDiagonal().toDenseMatrix()) << Ry;
  const auto& fm = g.elements[1].face_map;
  EXPECT_EQ(fm[spec.faceIndex("C0")], spec.faceIndex("C0"));
  EXPECT_EQ(fm[spec.faceIndex("C1")], spec.faceIndex("C3"));
  EXPECT_EQ(fm[spec.faceIndex("C2")], spec.faceIndex("C2"));
  EXPECT_EQ(fm[spec.faceIndex("C3")], spec.faceIndex("C1"));
  EXPECT_EQ(g.elements[1].axis_sign, -1);
  // Each rejection says why.
  for (const auto& [rot, why] : g.rejected) EXPECT_FALSE(why.empty()) << "rotation " << rot;
}

TEST(Symmetry, GroupIsClosedAndActsAsAGroupOnDocks) {
  for (const ModuleSpec& spec : {defaultModuleSpec(), test::sixFaceModule()}) {
    const ModuleSymmetryGroup g = deriveModuleSymmetry(spec);
    const auto& R = latticeRotations();
    auto element = [&](int rot) {
      for (int e = 0; e < g.order(); ++e)
        if (g.elements[e].rotation == rot) return e;
      return -1;
    };
    for (int a = 0; a < g.order(); ++a)
      for (int b = 0; b < g.order(); ++b) {
        // Re-describing by G_b and then by G_a is re-describing by G_b G_a.
        const int ba = element(latticeRotationProduct(g.elements[b].rotation, g.elements[a].rotation));
        ASSERT_GE(ba, 0) << spec.name << ": not closed under products";
        for (int f : passiveFaces(spec))
          for (int N : spec.face(f).orientations) {
            const DockLabel d{f, N};
            EXPECT_EQ(g.act(a, 0, g.act(b, 0, d)), g.act(ba, 0, d)) << spec.name;
            EXPECT_EQ(g.act(0, a, g.act(0, b, d)), g.act(0, ba, d)) << spec.name;
            EXPECT_EQ(g.act(a, b, d), g.act(a, 0, g.act(0, b, d))) << spec.name;
            EXPECT_EQ(g.act(0, a, d).face, g.elements[a].face_map[f]) << spec.name;
          }
      }
    (void)R;
  }
}

TEST(Symmetry, SixFaceModuleHasTheFourQuarterTurnsAboutItsAxis) {
  const ModuleSpec spec = test::sixFaceModule();
  const ModuleSymmetryGroup g = deriveModuleSymmetry(spec);
  ASSERT_EQ(g.order(), 4);
  for (const ModuleSymmetry& s : g.elements) {
    const Eigen::Matrix3i R = latticeRotations()[s.rotation];
    EXPECT_EQ(R * Eigen::Vector3i::UnitY(), Eigen::Vector3i::UnitY()) << R;
    EXPECT_EQ(s.axis_sign, +1);
  }
}

TEST(Symmetry, MassDistributionOrFacesOrOrientationsBreakTheHalfTurn) {
  {
    ModuleSpec spec = defaultModuleSpec();
    spec.frames[0].com.x() = 0.01;
    const ModuleSymmetryGroup g = deriveModuleSymmetry(spec);
    EXPECT_EQ(g.order(), 1);
    bool said = false;
    for (const auto& [rot, why] : g.rejected) said = said || why.find("centre of mass") != std::string::npos;
    EXPECT_TRUE(said);
  }
  {
    ModuleSpec spec = defaultModuleSpec();
    spec.frames[1].inertia(0, 1) = spec.frames[1].inertia(1, 0) = 1e-5;
    EXPECT_EQ(deriveModuleSymmetry(spec).order(), 1);
  }
  {
    // C2's key direction flips under the half turn, so N = 0 becomes N = 2, which this file forbids.
    ModuleSpec spec = defaultModuleSpec();
    spec.faces[spec.faceIndex("C2")].orientations = {0, 1};
    const ModuleSymmetryGroup g = deriveModuleSymmetry(spec);
    EXPECT_EQ(g.order(), 1);
    bool said = false;
    for (const auto& [rot, why] : g.rejected) said = said || why.find("does not allow") != std::string::npos;
    EXPECT_TRUE(said);
  }
  {
    // A box of U_b on one side only.
    ModuleSpec spec = defaultModuleSpec();
    spec.frames[1].boxes.pop_back();
    EXPECT_EQ(deriveModuleSymmetry(spec).order(), 1);
  }
}

TEST(Symmetry, NonLatticeModuleIsRejectedWithTheFileName) {
  ModuleSpec spec = defaultModuleSpec();
  spec.source = "odd.yaml";
  spec.orientation_step = 1.0;
  try {
    deriveModuleSymmetry(spec);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("odd.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lattice"), std::string::npos) << e.what();
  }
}

// Re-describing modules by symmetries changes faces and orientations, never the robot: every frame's
// centre of mass and every box centre lands at the same place in the world.
TEST(Symmetry, ActionsLeaveThePhysicalRobotUnchanged) {
  const ModuleSymmetryGroup g = deriveModuleSymmetry(defaultModuleSpec());
  const ModuleSpec& spec = defaultModuleSpec();
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    RandomAssemblyRequest rq;
    rq.modules = 2 + static_cast<int>(seed % 7);
    rq.seed = seed;
    const Assembly a = randomTreeAssembly(rq);
    std::mt19937_64 rng(seed);
    std::vector<int> h(static_cast<size_t>(a.size()));
    for (int& x : h) x = std::uniform_int_distribution<int>(0, g.order() - 1)(rng);
    std::vector<LabelledDock> docks;
    for (const Connection& c : a.connections) docks.push_back({c.active, c.passive, {c.face, c.orientation}});
    const std::vector<LabelledDock> moved = applySymmetries(g, docks, h);
    Assembly b = a;
    b.connections.clear();
    for (const LabelledDock& d : moved) b.connections.push_back(connectionOf(d));
    Eigen::Isometry3d G = Eigen::Isometry3d::Identity();
    G.linear() = latticeRotations()[g.elements[h[a.base]].rotation].cast<double>();
    b.T_world_base = a.T_world_base * G;
    finalizeAssembly(b);
    const KinematicTree ta = buildKinematicTree(a), tb = buildKinematicTree(b);
    KinematicsData da(ta), db(tb);
    forwardKinematics(ta, da, Eigen::VectorXd::Zero(a.size()));
    forwardKinematics(tb, db, Eigen::VectorXd::Zero(b.size()));
    for (int m = 0; m < a.size(); ++m) {
      Eigen::Isometry3d Gm = Eigen::Isometry3d::Identity();
      Gm.linear() = latticeRotations()[g.elements[h[m]].rotation].cast<double>();
      EXPECT_TRUE((db.T_world_frame[m][0].matrix() - (da.T_world_frame[m][0] * Gm).matrix()).norm() < 1e-12)
          << "module " << m;
      for (int f = 0; f < 2; ++f) {
        EXPECT_LT((db.T_world_frame[m][f] * spec.frames[f].com - da.T_world_frame[m][f] * spec.frames[f].com).norm(), 1e-12);
        std::multiset<std::vector<long>> boxes_a, boxes_b;
        for (const Box& box : spec.frames[f].boxes) {
          boxes_a.insert(test::rounded(da.T_world_frame[m][f] * box.center, 1e-6));
          boxes_b.insert(test::rounded(db.T_world_frame[m][f] * box.center, 1e-6));
        }
        EXPECT_EQ(boxes_a, boxes_b) << "module " << m << " frame " << f;
      }
    }
  }
}

}  // namespace
}  // namespace m2r
