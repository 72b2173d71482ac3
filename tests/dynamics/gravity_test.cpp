// Gravity torques: RNEA with q̇ = q̈ = 0, the static-holding fast path, and the gradient of the potential
// energy (central differences) must agree; the base attitude enters only through gravity in the root frame.
#include "m2r/dynamics/gravity.hpp"

#include "m2r/dynamics/energy.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "m2r/dynamics/static_holding.hpp"
#include "test_util.hpp"

namespace m2r::dynamics::test {
namespace {

TEST(Gravity, EqualsRneaAtRestAndStaticFastPath) {
  std::mt19937_64 rng(9001);
  for (int trial = 0; trial < 150; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 9000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const State s = randomState(n, rng);
    const Eigen::Vector3d g(1.0, -2.0, -9.0);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    const Eigen::VectorXd N = gravity(model, data, s.q, g);
    EXPECT_LT(relErr(N, rnea(model, data, s.q, zero, zero, g)), 1e-12) << describeCase(seed, a, s);
    EXPECT_LT(relErr(staticHoldingTorques(model, data, s.q, g), N), 1e-12) << describeCase(seed, a, s);
    const double margin = staticHoldingMargin(model, data, s.q, g);
    EXPECT_DOUBLE_EQ(margin, (model.effort - data.tau_static.cwiseAbs()).minCoeff()) << describeCase(seed, a, s);
  }
}

TEST(Gravity, IsGradientOfPotentialEnergy) {
  std::mt19937_64 rng(9002);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 9500 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const State s = randomState(n, rng);
    const Eigen::VectorXd N = gravity(model, data, s.q);
    const double h = 1e-6;
    Eigen::VectorXd grad(n);
    for (int i = 0; i < n; ++i) {
      const Eigen::VectorXd e = h * Eigen::VectorXd::Unit(n, i);
      grad[i] = (potentialEnergy(model, data, s.q + e) - potentialEnergy(model, data, s.q - e)) / (2 * h);
    }
    // √ε-level tolerance for central differences, at the scale m_total g l
    EXPECT_LT(relErr(grad, N, model.totalMass() * 9.81 * 0.1), 1e-7) << describeCase(seed, a, s);
  }
}

TEST(Gravity, BaseAttitudeActsThroughGravityInTheRootFrame) {
  std::mt19937_64 rng(9003);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 12;
    const std::uint64_t seed = 9800 + trial;
    Assembly a = randomAssembly(n, seed);
    const State s = randomState(n, rng);
    const Model tilted = buildModel(buildKinematicTree(a));
    const Eigen::Matrix3d R = a.T_world_base.linear();
    a.T_world_base = Eigen::Isometry3d::Identity();
    const Model upright = buildModel(buildKinematicTree(a));
    Data d1(tilted), d2(upright);
    const Eigen::VectorXd t1 = staticHoldingTorques(tilted, d1, s.q);
    const Eigen::VectorXd t2 = staticHoldingTorques(upright, d2, s.q, R.transpose() * kStandardGravity);
    EXPECT_LT(relErr(t1, t2), 1e-12) << describeCase(seed, a, s);
  }
}

}  // namespace
}  // namespace m2r::dynamics::test
