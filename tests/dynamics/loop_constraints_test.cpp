// The closing docks' constraints (dynamics/loop_constraints.hpp) against independent computations: the
// residual against topology's forward kinematics, G against central differences of the loop error, Ġ q̇
// against central differences of G along q̇, and the rank against the enumerator's own loop rank (the joint
// twists around the loop, LU, topology/src/enumeration_rings.cpp) over every non-isomorphic ring of 4–6
// modules. Seeded; a failure prints the assembly and the state.
#include <Eigen/LU>
#include <iostream>
#include <map>

#include "loop_test_util.hpp"
#include "m2r/topology/forward_kinematics.hpp"

namespace m2r::dynamics::test {
namespace {

/// E_l(q) = T_AP*⁻¹ T_AP(q) from topology's forward kinematics (independent of the dynamics code).
std::vector<Eigen::Isometry3d> loopErrors(const KinematicTree& tree, const Eigen::VectorXd& q) {
  KinematicsData kd(tree);
  forwardKinematics(tree, kd, q);
  std::vector<Eigen::Isometry3d> E;
  for (const LoopClosure& l : tree.loops) {
    const Eigen::Isometry3d& T_wa = kd.T_world_frame[l.active.module][l.active.frame];
    const Eigen::Isometry3d& T_wp = kd.T_world_frame[l.passive.module][l.passive.frame];
    E.push_back(l.T_active_passive.inverse() * T_wa.inverse() * T_wp);
  }
  return E;
}

/// Central differences of the loop error in its own tangent space: column j of G is
/// (log(E⁻¹ E(q + h e_j)) − log(E⁻¹ E(q − h e_j))) / 2h, valid at any q (closed or not).
Eigen::MatrixXd numericJacobian(const KinematicTree& tree, const Eigen::VectorXd& q, double h) {
  const auto E0 = loopErrors(tree, q);
  const int L = static_cast<int>(E0.size());
  Eigen::MatrixXd G(6 * L, q.size());
  for (int j = 0; j < q.size(); ++j) {
    Eigen::VectorXd qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    const auto Ep = loopErrors(tree, qp), Em = loopErrors(tree, qm);
    for (int l = 0; l < L; ++l)
      G.block<6, 1>(6 * l, j) = (logSE3(E0[l].inverse() * Ep[l]) - logSE3(E0[l].inverse() * Em[l])) / (2 * h);
  }
  return G;
}

/// Rank of the root-frame twists of the joints on the loop's path (the enumerator's definition).
int twistRank(const KinematicTree& tree, const Eigen::VectorXd& q) {
  KinematicsData kd(tree);
  forwardKinematics(tree, kd, q);
  std::vector<int> on_path(tree.numBodies(), 0);
  for (const LoopClosure& l : tree.loops)
    for (int side = 0; side < 2; ++side) {
      const FrameRef f = side ? l.active : l.passive;
      for (int b = tree.body_of_frame[f.module][f.frame]; b > 0; b = tree.bodies[b].parent) on_path[b] ^= 1;
    }
  Eigen::MatrixXd J(6, 0);
  for (int b = 1; b < tree.numBodies(); ++b) {
    if (!on_path[b]) continue;
    const Eigen::Isometry3d& T = kd.T_world_body[b];
    J.conservativeResize(6, J.cols() + 1);
    J.col(J.cols() - 1) = adjoint(T) * tree.bodies[b].twist;
  }
  if (J.cols() == 0) return 0;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(J);
  lu.setThreshold(1e-9);
  return static_cast<int>(lu.rank());
}

TEST(LoopConstraints, ExampleRingClosesAndHasTheEnumeratorsMobility) {
  const Model model = buildModel(buildKinematicTree(exampleRing()));
  ASSERT_EQ(model.loops.size(), 1u);
  LoopData ld(model);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nq);
  EXPECT_LT(loopResidual(model, ld, zero).cwiseAbs().maxCoeff(), 1e-12);
  loopJacobian(model, ld, zero);
  EXPECT_EQ(ld.G.rows(), 6);
  EXPECT_EQ(ld.G.cols(), model.nq);
  const int rank = loopRank(model, ld);
  EXPECT_EQ(rank, twistRank(*model.tree, zero));
  EXPECT_EQ(ld.mobility, model.nq - rank);
  EXPECT_LT(relErr(numericJacobian(*model.tree, zero, 1e-6), ld.G), 1e-8);
  // The summary is the same computation.
  const LoopSummary s = loopSummary(model, zero);
  EXPECT_EQ(s.rank, rank);
  EXPECT_EQ(s.G, ld.G);
}

TEST(LoopConstraints, TreesHaveNoConstraints) {
  const Model model = buildModel(buildKinematicTree(randomAssembly(5, 11)));
  LoopData ld(model);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(5, 0.3);
  EXPECT_EQ(loopResidual(model, ld, q).size(), 0);
  EXPECT_EQ(loopJacobian(model, ld, q).rows(), 0);
  EXPECT_EQ(loopRank(model, ld), 0);
  EXPECT_EQ(ld.mobility, 5);
}

TEST(LoopConstraints, ResidualMatchesForwardKinematicsAndVanishesOnlyWhenClosed) {
  const Model model = buildModel(buildKinematicTree(exampleRing()));
  LoopData ld(model);
  std::mt19937_64 rng(7001);
  for (int k = 0; k < 20; ++k) {
    const State s = randomState(model.nq, rng);
    const auto E = loopErrors(*model.tree, s.q);
    loopResidual(model, ld, s.q);
    EXPECT_LT((ld.residual - logSE3(E[0])).cwiseAbs().maxCoeff(), 1e-12) << describeCase(7001, *model.tree->assembly, s);
    // exp(r) = E: the log map is the inverse of the exponential (checked through the pose itself).
    const Vector6d r = ld.residual;
    const double theta = r.tail<3>().norm();
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    if (theta > 0) {
      const Eigen::Vector3d w = r.tail<3>() / theta;
      const Eigen::Matrix3d W = hat(w);
      X.linear() = Eigen::AngleAxisd(theta, w).toRotationMatrix();
      const Eigen::Matrix3d V = Eigen::Matrix3d::Identity() + (1 - std::cos(theta)) / theta * W +
                                (theta - std::sin(theta)) / theta * W * W;
      X.translation() = V * r.head<3>();
    } else {
      X.translation() = r.head<3>();
    }
    EXPECT_LT((X.matrix() - E[0].matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(LoopConstraints, JacobianMatchesCentralDifferencesOnRandomStates) {
  // Off the constraint manifold too (the difference is taken in the error's own tangent space).
  std::mt19937_64 rng(7002);
  const Model model = buildModel(buildKinematicTree(exampleRing()));
  LoopData ld(model);
  for (int k = 0; k < 20; ++k) {
    const State s = randomState(model.nq, rng);
    loopJacobian(model, ld, s.q);
    EXPECT_LT(relErr(numericJacobian(*model.tree, s.q, 1e-6), ld.G), 1e-8)
        << describeCase(7002, *model.tree->assembly, s);
  }
}

TEST(LoopConstraints, JacobianRateMatchesCentralDifferences) {
  std::mt19937_64 rng(7003);
  const Model model = buildModel(buildKinematicTree(exampleRing()));
  LoopData ld(model), ld2(model);
  const double h = 1e-6;
  for (int k = 0; k < 20; ++k) {
    const State s = randomState(model.nq, rng);
    const Eigen::VectorXd Gdqd = loopJacobianDerivative(model, ld, s.q, s.qd);
    const Eigen::MatrixXd Gp = loopJacobian(model, ld2, s.q + h * s.qd);
    const Eigen::MatrixXd Gm = loopJacobian(model, ld2, s.q - h * s.qd);
    const Eigen::VectorXd num = (Gp - Gm) * s.qd / (2 * h);
    EXPECT_LT(relErr(num, Gdqd, 1.0), 1e-7) << describeCase(7003, *model.tree->assembly, s);
    EXPECT_LT(relErr(ld.G, loopJacobian(model, ld2, s.q)), 1e-15);
  }
}

TEST(LoopConstraints, EnumeratedRingsAgreeWithTheEnumeratorAndCentralDifferences) {
  // Every non-isomorphic ring of 4..6 modules: closed at zero angles, rank = the twist rank,
  // the mobility histogram equals the enumerator's dof statistics (which also count the trees, at
  // mobility n, where no ring can be), and G matches central differences at zero and at projected random
  // closed states.
  std::mt19937_64 rng(7004);
  int rings = 0, projected = 0;
  for (int n = 4; n <= 6; ++n) {
    EnumerationRequest req;
    req.modules = n;
    req.level = EnumerationLevel::NonIsomorphic;
    req.list = true;
    Enumerator e(std::make_shared<ModuleSpec>(defaultModuleSpec()), req);
    RunOptions opt;
    opt.threads = 1;
    const ShardResult res = enumerate(e, opt);
    std::map<int, std::uint64_t> ours;
    for (const FoundAssembly& f : res.found) {
      if (f.kind != FoundAssembly::Kind::Ring) continue;
      ++rings;
      const Model model = buildModel(buildKinematicTree(f.assembly));
      SCOPED_TRACE("ring " + f.assembly.name + "\n" + assemblyToYaml(f.assembly));
      ASSERT_EQ(model.loops.size(), 1u);
      LoopData ld(model);
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
      EXPECT_LT(loopResidual(model, ld, zero).cwiseAbs().maxCoeff(), 1e-12);
      loopJacobian(model, ld, zero);
      loopRank(model, ld);
      EXPECT_EQ(ld.rank, twistRank(*model.tree, zero));
      ++ours[ld.mobility];
      EXPECT_LT(relErr(numericJacobian(*model.tree, zero, 1e-6), ld.G), 1e-8);
      State s;
      if (ld.mobility > 0 && randomConsistentState(model, rng, 0.3, s)) {
        ++projected;
        EXPECT_LT(loopResidual(model, ld, s.q).cwiseAbs().maxCoeff(), 1e-12);
        loopJacobian(model, ld, s.q);
        // Up to the singular values below the rank tolerance, which the projection keeps.
        EXPECT_LT((ld.G * s.qd).cwiseAbs().maxCoeff(), 1e-12 + 1e-8 * s.qd.norm()) << describeCase(7004, f.assembly, s);
        EXPECT_LT(relErr(numericJacobian(*model.tree, s.q, 1e-6), ld.G), 1e-8) << describeCase(7004, f.assembly, s);
      }
    }
    std::map<int, std::uint64_t> theirs = res.stats.dof;
    theirs.erase(n);
    EXPECT_EQ(ours, theirs) << "n = " << n;
  }
  EXPECT_GT(rings, 10);
  EXPECT_GT(projected, 0);
  std::cout << rings << " rings, " << projected << " projected random closed states\n";
}

TEST(LoopConstraints, ProjectionClosesTheExampleRing) {
  std::mt19937_64 rng(7005);
  const Model model = buildModel(buildKinematicTree(exampleRing()));
  LoopData ld(model);
  int ok = 0;
  for (int k = 0; k < 20; ++k) {
    State s;
    if (!randomConsistentState(model, rng, 0.4, s)) continue;
    ++ok;
    EXPECT_LT(loopResidual(model, ld, s.q).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((loopJacobian(model, ld, s.q) * s.qd).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_GE(ok, 10);
}

TEST(LoopConstraints, WrongSizesAreRefused) {
  const Model model = buildModel(buildKinematicTree(exampleRing()));
  LoopData ld(model);
  EXPECT_THROW(loopResidual(model, ld, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  const Model tree = buildModel(buildKinematicTree(randomAssembly(6, 3)));
  EXPECT_THROW(loopJacobian(tree, ld, Eigen::VectorXd::Zero(6)), std::invalid_argument);
}

}  // namespace
}  // namespace m2r::dynamics::test
