// CRBA: M(q) symmetric positive definite, and equal to the kinetic energy's Hessian: ½ q̇ᵀ M q̇ = T.
#include "m2r/dynamics/crba.hpp"

#include <Eigen/Eigenvalues>

#include "m2r/dynamics/energy.hpp"
#include "test_util.hpp"

namespace m2r::dynamics::test {
namespace {

TEST(Crba, SymmetricPositiveDefinite) {
  std::mt19937_64 rng(4242);
  for (int trial = 0; trial < 150; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 2000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const State s = randomState(n, rng);
    const Eigen::MatrixXd M = crba(model, data, s.q);
    EXPECT_LT(relErr(M, Eigen::MatrixXd(M.transpose())), 1e-15) << describeCase(seed, a, s);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << describeCase(seed, a, s) << "M =\n" << M;
  }
}

TEST(Crba, QuadraticFormIsTwiceKineticEnergy) {
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 80; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 3000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const State s = randomState(n, rng);
    const double T = kineticEnergy(model, data, s.q, s.qd);
    const double quad = 0.5 * s.qd.dot(crba(model, data, s.q) * s.qd);
    EXPECT_NEAR(quad, T, 1e-12 * T) << describeCase(seed, a, s);
  }
}

}  // namespace
}  // namespace m2r::dynamics::test
