// Coriolis matrix: Ṁ = C + Cᵀ (central differences of CRBA along q̇), and C q̇ = the velocity-product
// torque of RNEA.
#include "m2r/dynamics/coriolis.hpp"

#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "test_util.hpp"

namespace m2r::dynamics::test {
namespace {

TEST(Coriolis, MdotEqualsCPlusCTransposeByCentralDifferences) {
  std::mt19937_64 rng(8080);
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 4000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const State s = randomState(n, rng);
    const double h = 1e-5;
    const Eigen::MatrixXd Mp = crba(model, data, s.q + h * s.qd);
    const Eigen::MatrixXd Mm = crba(model, data, s.q - h * s.qd);
    const Eigen::MatrixXd Mdot = (Mp - Mm) / (2 * h);
    const Eigen::MatrixXd C = coriolisMatrix(model, data, s.q, s.qd);
    // central differences: error O(h²) ≈ 1e-10 of the scale, plus rounding ε/h ≈ 1e-11
    // Ṁ's natural scale is ‖M‖ ‖q̇‖ (Ṁ itself may vanish, e.g. for coaxial joints)
    const double scale = crba(model, data, s.q).cwiseAbs().maxCoeff() * s.qd.cwiseAbs().maxCoeff();
    EXPECT_LT(relErr(Eigen::MatrixXd(C + C.transpose()), Mdot, scale), 1e-7) << describeCase(seed, a, s);
  }
}

TEST(Coriolis, TimesVelocityIsVelocityProductTorque) {
  std::mt19937_64 rng(8181);
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 4500 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const State s = randomState(n, rng);
    const Eigen::VectorXd bias = nonlinearEffects(model, data, s.q, s.qd, Eigen::Vector3d::Zero());
    const Eigen::MatrixXd C = coriolisMatrix(model, data, s.q, s.qd);
    const Eigen::VectorXd Cqd = C * s.qd;
    // velocity-product torques scale as ‖M‖ ‖q̇‖² (they may vanish, e.g. for coaxial joints)
    const double scale = crba(model, data, s.q).cwiseAbs().maxCoeff() * s.qd.squaredNorm();
    EXPECT_LT(relErr(Cqd, bias, std::max(scale, productScale(C, s.qd))), 1e-12) << describeCase(seed, a, s);
  }
}

}  // namespace
}  // namespace m2r::dynamics::test
