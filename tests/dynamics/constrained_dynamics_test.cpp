// Constrained dynamics of loop assemblies (dynamics/constrained_dynamics.hpp) against identities and an
// independent solution: the KKT q̈ meets G q̈ = −Ġ q̇; q̈ and λ equal the null-space (joint-space projection)
// solution Zᵀ(M q̈ + h − τ) = 0, Gᵀλ = M q̈ + h − τ computed with an LU kernel and a complete orthogonal
// decomposition; the same ring cut at another dock moves the same way; inverse and forward dynamics invert
// each other and the inverse's τ is the minimum-norm one. Rings: the example and every non-isomorphic ring
// of 4–6 modules (topology/enumeration.hpp), at projected random closed states. Seeded; failures print the
// case.
#include <Eigen/LU>
#include <Eigen/QR>
#include <iostream>

#include "loop_test_util.hpp"
#include "m2r/dynamics/aba.hpp"
#include "m2r/dynamics/constrained_dynamics.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/rnea.hpp"

namespace m2r::dynamics::test {
namespace {

std::vector<Assembly> testRings() {
  std::vector<Assembly> rings{exampleRing()};
  for (int n = 4; n <= 6; ++n)
    for (Assembly& a : enumeratedRings(n)) rings.push_back(std::move(a));
  return rings;
}

struct NullSpaceSolution {
  Eigen::VectorXd qdd, lambda;
};

/// The independent reference: q̈ = q̈_p + Z ν with G q̈_p = −Ġ q̇ (least squares), Z a basis of null(G)
/// (FullPivLU kernel), (Zᵀ M Z) ν = Zᵀ(τ − h − M q̈_p); then λ the minimum-norm solution of
/// Gᵀ λ = M q̈ + h − τ (complete orthogonal decomposition).
NullSpaceSolution nullSpaceSolution(const Model& model, const State& s, const Eigen::Vector3d& g) {
  Data data(model);
  LoopData ld(model);
  const Eigen::MatrixXd M = crba(model, data, s.q);
  const Eigen::VectorXd h = nonlinearEffects(model, data, s.q, s.qd, g);
  loopJacobianDerivative(model, ld, s.q, s.qd);
  const Eigen::MatrixXd G = ld.G;
  // The threshold decides the rank inside compute(): set it first.
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(G.rows(), G.cols());
  cod.setThreshold(kLoopRankTolerance);
  cod.compute(G);
  const Eigen::VectorXd qdd_p = cod.solve(Eigen::VectorXd(-ld.Gdot_qd));
  Eigen::FullPivLU<Eigen::MatrixXd> lu(G);
  lu.setThreshold(kLoopRankTolerance);
  const Eigen::MatrixXd Z = lu.kernel();
  NullSpaceSolution out;
  if (lu.rank() == model.nq) {
    out.qdd = qdd_p;
  } else {
    const Eigen::MatrixXd ZMZ = Z.transpose() * M * Z;
    const Eigen::VectorXd nu = ZMZ.ldlt().solve(Z.transpose() * (s.tau - h - M * qdd_p));
    out.qdd = qdd_p + Z * nu;
  }
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> codT(G.cols(), G.rows());
  codT.setThreshold(kLoopRankTolerance);
  codT.compute(G.transpose());
  out.lambda = codT.solve(Eigen::VectorXd(M * out.qdd + h - s.tau));
  return out;
}

TEST(ConstrainedDynamics, KktMeetsTheConstraintAndEqualsTheNullSpaceSolution) {
  std::mt19937_64 rng(8101);
  int cases = 0, moving = 0;
  for (const Assembly& a : testRings()) {
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    LoopData ld(model);
    for (const State& s : loopTestStates(model, rng, 5)) {
      ++cases;
      moving += s.qd.norm() > 0;
      const Eigen::VectorXd qdd = constrainedForwardDynamics(model, data, ld, s.q, s.qd, s.tau);
      const Eigen::VectorXd lambda = ld.lambda;
      std::ostringstream sv;
      sv << "singular values of G: " << ld.singular_values.transpose() << "\n";
      const std::string what = describeCase(8101, a, s) + sv.str();
      // G q̈ = −Ġ q̇ (the closed loop's relative acceleration vanishes).
      loopJacobianDerivative(model, ld, s.q, s.qd);
      const double scale = std::max(1.0, productScale(ld.G, qdd));
      EXPECT_LT((ld.G * qdd + ld.Gdot_qd).cwiseAbs().maxCoeff(), 1e-9 * scale) << what;
      // M q̈ + h = τ + Gᵀλ.
      const Eigen::VectorXd tau0 = rnea(model, data, s.q, s.qd, qdd);
      EXPECT_LT(relErr(tau0, s.tau + ld.G.transpose() * lambda, s.tau.cwiseAbs().maxCoeff()), 1e-9) << what;
      // The independent null-space solution.
      const NullSpaceSolution ref = nullSpaceSolution(model, s, kStandardGravity);
      EXPECT_LT(relErr(qdd, ref.qdd, 1.0), 1e-8) << what;
      EXPECT_LT(relErr(lambda, ref.lambda, 1.0), 1e-8) << what;
    }
  }
  EXPECT_GT(cases, 60);
  EXPECT_GE(moving, 15);
  std::cout << cases << " states, " << moving << " of them moving\n";
}

TEST(ConstrainedDynamics, TreeIsAba) {
  std::mt19937_64 rng(8102);
  const Model model = buildModel(buildKinematicTree(randomAssembly(7, 8102)));
  Data data(model), data2(model);
  LoopData ld(model);
  const State s = randomState(7, rng);
  EXPECT_LT(relErr(constrainedForwardDynamics(model, data, ld, s.q, s.qd, s.tau), aba(model, data2, s.q, s.qd, s.tau)),
            1e-14);
  EXPECT_LT(relErr(constrainedInverseDynamics(model, data, ld, s.q, s.qd, s.qdd), rnea(model, data2, s.q, s.qd, s.qdd)),
            1e-14);
}

TEST(ConstrainedDynamics, TheSameRingCutAtAnotherDockMovesTheSame) {
  // Each ring with its connections in reverse order: the spanning tree goes round the other way and another
  // dock closes the loop. Same bodies, same fixed base: the same motion and the same minimum-norm torques.
  std::mt19937_64 rng(8103);
  int cases = 0;
  for (const Assembly& a : testRings()) {
    const Assembly b = reversedConnections(a);
    const Model ma = buildModel(buildKinematicTree(a)), mb = buildModel(buildKinematicTree(b));
    ASSERT_EQ(mb.loops.size(), 1u);
    const Connection& ca = a.connections[ma.loops[0].connection];
    const Connection& cb = b.connections[mb.loops[0].connection];
    ASSERT_FALSE(ca.active == cb.active && ca.passive == cb.passive) << "another dock must close the loop";
    Data da(ma), db(mb);
    LoopData la(ma), lb(mb);
    for (const State& s : loopTestStates(ma, rng, 2)) {
      ++cases;
      const std::string what = describeCase(8103, a, s);
      EXPECT_LT(loopResidual(mb, lb, s.q).cwiseAbs().maxCoeff(), 1e-11) << what;
      const Eigen::VectorXd qa = constrainedForwardDynamics(ma, da, la, s.q, s.qd, s.tau);
      const Eigen::VectorXd qb = constrainedForwardDynamics(mb, db, lb, s.q, s.qd, s.tau);
      EXPECT_EQ(la.rank, lb.rank) << what;
      EXPECT_LT(relErr(qa, qb, 1.0), 1e-8) << what;
      const Eigen::VectorXd ta = constrainedInverseDynamics(ma, da, la, s.q, s.qd, qa);
      const Eigen::VectorXd tb = constrainedInverseDynamics(mb, db, lb, s.q, s.qd, qa);
      EXPECT_LT(relErr(ta, tb, 1.0), 1e-8) << what;
    }
  }
  EXPECT_GT(cases, 60);
}

TEST(ConstrainedDynamics, InverseDynamicsIsMinimumNormAndInvertsForwardDynamics) {
  std::mt19937_64 rng(8104);
  int cases = 0;
  for (const Assembly& a : testRings()) {
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    LoopData ld(model);
    for (const State& s : loopTestStates(model, rng, 1)) {
    ++cases;
    const std::string what = describeCase(8104, a, s);
    // A consistent q̈: the forward dynamics of a random τ.
    const Eigen::VectorXd qdd = constrainedForwardDynamics(model, data, ld, s.q, s.qd, s.tau);
    const Eigen::VectorXd tau = constrainedInverseDynamics(model, data, ld, s.q, s.qd, qdd);
    EXPECT_LT(ld.qdd_correction, 1e-9 * std::max(1.0, qdd.cwiseAbs().maxCoeff())) << what;
    // τ + Gᵀλ = M q̈ + h, and τ has no component along the rows of G (minimum norm).
    const Eigen::VectorXd tau0 = rnea(model, data, s.q, s.qd, ld.ddq);
    const Eigen::MatrixXd G = ld.G;
    EXPECT_LT(relErr(tau + G.transpose() * ld.lambda, tau0, 1.0), 1e-10) << what;
    EXPECT_LT((G * tau).cwiseAbs().maxCoeff(), 1e-10 * std::max(1.0, tau0.norm()) * G.norm()) << what;
    // The minimum-norm τ is no longer than the random τ that made q̈ (which differs by Gᵀ(λ' − λ)).
    EXPECT_LE(tau.norm(), s.tau.norm() + 1e-12) << what;
    // ... and produces the same motion.
    LoopData ld2(model);
    EXPECT_LT(relErr(constrainedForwardDynamics(model, data, ld2, s.q, s.qd, tau), qdd, 1.0), 1e-8) << what;
    // An inconsistent q̈ is replaced by the nearest consistent one.
    Eigen::VectorXd bad = qdd;
    bad += G.transpose() * Eigen::VectorXd::Ones(G.rows());
    constrainedInverseDynamics(model, data, ld, s.q, s.qd, bad);
    if (ld.rank > 0) {
      EXPECT_GT(ld.qdd_correction, 1e-6) << what;
      EXPECT_LT(relErr(ld.ddq, qdd, 1.0), 1e-8) << what;
    }
    }
  }
  EXPECT_GT(cases, 60);
}

TEST(ConstrainedDynamics, MinMaxTorqueIsOptimalByItsDualCertificate) {
  // The LP's answer against what optimality means: τ + Gᵀλ = M q̈ + h, max |τ_i|/r_i = s*, s* no more than
  // the minimum-norm τ's ratio, no random move along the rows of G lowers it, and the dual weights w prove
  // it (μ_i = sign(τ_i) w_i / r_i satisfies G μ = 0: no move along the rows of G helps, with w_i > 0 only at joints on their
  // bound and Σ w_i = 1).
  std::mt19937_64 rng(8105);
  std::uniform_real_distribution<double> u(-1, 1);
  int cases = 0, loaded = 0;
  for (const Assembly& a : testRings()) {
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    LoopData ld(model);
    for (const State& s : loopTestStates(model, rng, 1)) {
      ++cases;
      const std::string what = describeCase(8105, a, s);
      const Eigen::VectorXd qdd = constrainedForwardDynamics(model, data, ld, s.q, s.qd, s.tau);
      Eigen::VectorXd rating(model.nq);
      for (int i = 0; i < model.nq; ++i) rating[i] = 1.0 + 0.5 * u(rng);
      const MinMaxTorqueResult r = constrainedMinMaxTorque(model, data, ld, s.q, s.qd, qdd, rating);
      ASSERT_EQ(r.status, MinMaxTorqueStatus::Optimal) << what;
      const Eigen::MatrixXd G = ld.G;
      const Eigen::VectorXd tau0 = rnea(model, data, s.q, s.qd, r.qdd);
      const double scale = std::max(1.0, tau0.cwiseAbs().maxCoeff());
      EXPECT_LT((r.tau + G.transpose() * r.lambda - tau0).cwiseAbs().maxCoeff(), 1e-8 * scale) << what;
      const Eigen::VectorXd ratio = r.tau.cwiseAbs().cwiseQuotient(rating);
      EXPECT_NEAR(ratio.maxCoeff(), r.load_ratio, 1e-8 * scale) << what;
      const Eigen::VectorXd tmin = constrainedInverseDynamics(model, data, ld, s.q, s.qd, qdd);
      EXPECT_LE(r.load_ratio, tmin.cwiseAbs().cwiseQuotient(rating).maxCoeff() + 1e-9) << what;
      for (int t = 0; t < 50; ++t) {
        const Eigen::VectorXd dl = 1e-3 * Eigen::VectorXd::NullaryExpr(G.rows(), [&] { return u(rng); });
        EXPECT_GE((r.tau - G.transpose() * dl).cwiseAbs().cwiseQuotient(rating).maxCoeff(), r.load_ratio - 1e-9)
            << what;
      }
      if (r.load_ratio > 1e-9) {
        ++loaded;
        EXPECT_NEAR(r.weight.sum(), 1.0, 1e-8) << what;
        Eigen::VectorXd mu(model.nq);
        for (int i = 0; i < model.nq; ++i) {
          mu[i] = (r.tau[i] < 0 ? -1.0 : 1.0) * r.weight[i] / rating[i];
          if (r.weight[i] > 1e-9) {
            EXPECT_NEAR(ratio[i], r.load_ratio, 1e-7 * scale) << what;
          }
        }
        EXPECT_LT((G * mu).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, G.norm())) << what;
        ASSERT_GE(r.binding_joint, 0);
        EXPECT_NEAR(ratio[r.binding_joint], r.load_ratio, 1e-7 * scale) << what;
      }
    }
  }
  EXPECT_GT(cases, 60);
  EXPECT_GT(loaded, 60);
  // A tree has nothing to redistribute: s* = max |rnea| / rating.
  const Model tree = buildModel(buildKinematicTree(randomAssembly(6, 8106)));
  Data data(tree);
  LoopData ld(tree);
  const State s = randomState(6, rng);
  const MinMaxTorqueResult r = constrainedMinMaxTorque(tree, data, ld, s.q, s.qd, s.qdd);
  const Eigen::VectorXd tau = rnea(tree, data, s.q, s.qd, s.qdd);
  EXPECT_NEAR(r.load_ratio, tau.cwiseAbs().cwiseQuotient(tree.effort).maxCoeff(), 1e-12);
  EXPECT_THROW(constrainedMinMaxTorque(tree, data, ld, s.q, s.qd, s.qdd, Eigen::VectorXd::Zero(6)),
               std::invalid_argument);
}

TEST(ConstrainedDynamics, RedundantLoopsStackAndShareTheWrench) {
  // M²rBot modules have one active face each, so a file closes at most one loop; the algorithms stack any
  // number. The same dock listed twice is the sharpest test of that: 12 rows of rank at most 6, the same
  // q̈ and τ as with one, and the minimum-norm wrench split evenly between the two copies.
  std::mt19937_64 rng(8107);
  int cases = 0;
  for (const Assembly& a : testRings()) {
    const Model one = buildModel(buildKinematicTree(a));
    Model two = one;
    two.loops.push_back(two.loops[0]);
    Data d1(one), d2(two);
    LoopData l1(one), l2(two);
    for (const State& s : loopTestStates(one, rng, 1)) {
      ++cases;
      const std::string what = describeCase(8107, a, s);
      const Eigen::VectorXd q1 = constrainedForwardDynamics(one, d1, l1, s.q, s.qd, s.tau);
      const Eigen::VectorXd q2 = constrainedForwardDynamics(two, d2, l2, s.q, s.qd, s.tau);
      ASSERT_EQ(l2.G.rows(), 12);
      EXPECT_EQ(l1.rank, l2.rank) << what;
      EXPECT_LT(relErr(q1, q2, 1.0), 1e-9) << what;
      EXPECT_LT(relErr(l2.lambda.head<6>(), 0.5 * l1.lambda, 1.0), 1e-8) << what;
      EXPECT_LT(relErr(l2.lambda.tail<6>(), 0.5 * l1.lambda, 1.0), 1e-8) << what;
      const Eigen::VectorXd t1 = constrainedInverseDynamics(one, d1, l1, s.q, s.qd, q1);
      const Eigen::VectorXd t2 = constrainedInverseDynamics(two, d2, l2, s.q, s.qd, q1);
      EXPECT_LT(relErr(t1, t2, 1.0), 1e-9) << what;
      EXPECT_EQ(loopRank(two, l2), l1.rank) << what;
    }
  }
  EXPECT_GT(cases, 60);
}

TEST(ConstrainedDynamics, WrongSizesAreRefused) {
  const Model model = buildModel(buildKinematicTree(exampleRing()));
  Data data(model);
  LoopData ld(model);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(model.nq), z3 = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(constrainedForwardDynamics(model, data, ld, z, z, z3), std::invalid_argument);
  EXPECT_THROW(constrainedInverseDynamics(model, data, ld, z, z3, z), std::invalid_argument);
}

}  // namespace
}  // namespace m2r::dynamics::test
