// ABA: inverts RNEA, and equals M⁻¹ (τ - C q̇ - N).
#include "m2r/dynamics/aba.hpp"

#include <Eigen/Cholesky>

#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "test_util.hpp"

namespace m2r::dynamics::test {
namespace {

TEST(Aba, InvertsRnea) {
  std::mt19937_64 rng(1212);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 150; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 6000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const State s = randomState(n, rng);
    std::vector<Vector6d> f(model.nbodies, Vector6d::Zero());
    if (trial % 2)
      for (auto& w : f)
        for (int i = 0; i < 6; ++i) w[i] = u(rng);
    const Eigen::Vector3d g(0.5, 0.2, -9.81);
    const Eigen::VectorXd tau = rnea(model, data, s.q, s.qd, s.qdd, f, g);
    const Eigen::VectorXd qdd = aba(model, data, s.q, s.qd, tau, f, g);
    // the error of qdd is that of τ amplified by cond(M); compare in torque space, scaled by M q̈
    const Eigen::MatrixXd M = crba(model, data, s.q);
    const Eigen::VectorXd dtau = M * (qdd - s.qdd);
    EXPECT_LT(dtau.cwiseAbs().maxCoeff() / std::max(1e-300, (M * s.qdd).cwiseAbs().maxCoeff()), 1e-11)
        << describeCase(seed, a, s);
  }
}

TEST(Aba, EqualsMassMatrixSolve) {
  std::mt19937_64 rng(1313);
  for (int trial = 0; trial < 80; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 6500 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const State s = randomState(n, rng);
    const Eigen::VectorXd rhs = s.tau - nonlinearEffects(model, data, s.q, s.qd);
    const Eigen::VectorXd expected = crba(model, data, s.q).llt().solve(rhs);
    const Eigen::VectorXd qdd = aba(model, data, s.q, s.qd, s.tau);
    const Eigen::MatrixXd M = crba(model, data, s.q);
    EXPECT_LT(relErr(Eigen::VectorXd(M * qdd), Eigen::VectorXd(M * expected), rhs.cwiseAbs().maxCoeff()), 1e-11)
        << describeCase(seed, a, s);
  }
}

}  // namespace
}  // namespace m2r::dynamics::test
