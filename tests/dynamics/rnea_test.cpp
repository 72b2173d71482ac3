// RNEA against the closed form it must equal: τ = M(q) q̈ + C(q, q̇) q̇ + N(q), built from the fast
// algorithms (CRBA, Coriolis, gravity) and from brute force (unit-acceleration columns).
#include "m2r/dynamics/rnea.hpp"

#include "m2r/dynamics/coriolis.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "test_util.hpp"

namespace m2r::dynamics::test {
namespace {

TEST(Rnea, EqualsMqddPlusCqdPlusN) {
  std::mt19937_64 rng(20260311);
  for (int trial = 0; trial < 150; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 1000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const State s = randomState(n, rng);
    const Eigen::Vector3d g(0.3, -1.1, -9.81);
    const Eigen::VectorXd tau = rnea(model, data, s.q, s.qd, s.qdd, g);
    const Eigen::MatrixXd M = crba(model, data, s.q);
    const Eigen::MatrixXd C = coriolisMatrix(model, data, s.q, s.qd);
    const Eigen::VectorXd N = gravity(model, data, s.q, g);
    const Eigen::VectorXd Mqdd = M * s.qdd, Cqd = C * s.qd;
    const double scale = std::max({Mqdd.cwiseAbs().maxCoeff(), Cqd.cwiseAbs().maxCoeff(), N.cwiseAbs().maxCoeff()});
    EXPECT_LT(relErr(Eigen::VectorXd(Mqdd + Cqd + N), tau, scale), 1e-12) << describeCase(seed, a, s);
  }
}

TEST(Rnea, LinearInAccelerationWithMassMatrixColumns) {
  // Brute force: column j of M is rnea(q, 0, e_j) - rnea(q, 0, 0), gravity off.
  std::mt19937_64 rng(77);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 12;
    const std::uint64_t seed = 5000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const State s = randomState(n, rng);
    const Eigen::Vector3d g0 = Eigen::Vector3d::Zero();
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd Mb(n, n);
    for (int j = 0; j < n; ++j) Mb.col(j) = rnea(model, data, s.q, zero, Eigen::VectorXd::Unit(n, j), g0);
    EXPECT_LT(relErr(Mb, crba(model, data, s.q)), 1e-12) << describeCase(seed, a, s);
  }
}

TEST(Rnea, ExternalWrenchEqualsJacobianTransposeForce) {
  // A wrench F_b acting on body b changes τ by -J_bᵀ F_b. Virtual work: for any q̇,
  // (τ_F - τ_0) · q̇ = -Σ_b F_b · V_b, with V_b the body twist that q̇ produces.
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 10;
    const std::uint64_t seed = 7000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const State s = randomState(n, rng);
    std::vector<Vector6d> f(model.nbodies, Vector6d::Zero());
    for (auto& w : f)
      for (int i = 0; i < 6; ++i) w[i] = u(rng);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    const Eigen::VectorXd tau0 = rnea(model, data, s.q, s.qd, s.qdd);
    const Eigen::VectorXd tauF = rnea(model, data, s.q, s.qd, s.qdd, f);
    // twists of every body for q̇ = s.qd with zero base motion (from a kinematic-only rnea pass)
    rnea(model, data, s.q, s.qd, zero, Eigen::Vector3d::Zero());
    double power = 0;
    for (int b = 0; b < model.nbodies; ++b) power += f[b].dot(data.V[b]);
    const double dtau_qd = (tauF - tau0).dot(s.qd);
    EXPECT_NEAR(dtau_qd, -power, 1e-12 * (1 + std::abs(power))) << describeCase(seed, a, s);
  }
}

TEST(Rnea, RejectsWrongSizes) {
  const Model model = buildModel(buildKinematicTree(randomAssembly(3, 1)));
  Data data(model);
  const Eigen::VectorXd ok = Eigen::VectorXd::Zero(3), bad = Eigen::VectorXd::Zero(2);
  try {
    rnea(model, data, ok, bad, ok);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rnea: qd has 2 entries, expected 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace m2r::dynamics::test
