// The paper's global matrix form (Eq. 18–25) against the recursive algorithms, and the structure of G.
#include "m2r/dynamics/global_form.hpp"

#include "m2r/dynamics/coriolis.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "test_util.hpp"

namespace m2r::dynamics::test {
namespace {

TEST(GlobalForm, EqualsRecursiveForm) {
  std::mt19937_64 rng(555);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 120; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 8000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    GlobalForm gf(model);
    const State s = randomState(n, rng);
    std::vector<Vector6d> f(model.nbodies, Vector6d::Zero());
    for (auto& w : f)
      for (int i = 0; i < 6; ++i) w[i] = u(rng);
    const Eigen::Vector3d g(0.1, -0.4, -9.81);
    globalForm(model, gf, s.q, s.qd, g, &f);
    const std::string what = describeCase(seed, a, s);
    EXPECT_LT(relErr(gf.M, crba(model, data, s.q)), 1e-12) << what;
    // C differs as a matrix (the paper's is not the skew-symmetric factorisation); C q̇ must agree.
    const Eigen::VectorXd Cqd = gf.C * s.qd;
    EXPECT_LT(relErr(Cqd, Eigen::VectorXd(coriolisMatrix(model, data, s.q, s.qd) * s.qd), std::max(productScale(gf.C, s.qd), gf.M.cwiseAbs().maxCoeff() * s.qd.squaredNorm())),
              1e-12)
        << what;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    const Eigen::VectorXd N_rnea = rnea(model, data, s.q, zero, zero, f, g);
    EXPECT_LT(relErr(gf.N, N_rnea), 1e-12) << what;
    // Eq. 22 assembled from Eq. 23–25 and Eq. 18–21 directly, against RNEA.
    const Eigen::VectorXd tau = rnea(model, data, s.q, s.qd, s.qdd, f, g);
    const Eigen::VectorXd tau22 = gf.M * s.qdd + Cqd + gf.N;
    EXPECT_LT(relErr(tau22, tau), 1e-12) << what;
    EXPECT_LT(relErr(globalInverseDynamics(model, gf, s.q, s.qd, s.qdd, g, &f), tau), 1e-12) << what;
  }
}

TEST(GlobalForm, GBlocksAreAdjointsAlongPathsToTheRoot) {
  // G = (I - Γ)⁻¹ has block (i, j) = Ad_{T_{i,j}} when j is on i's path to the root, zero otherwise.
  std::mt19937_64 rng(556);
  const std::uint64_t seed = 8500;
  const Assembly a = randomAssembly(9, seed);
  const Model model = buildModel(buildKinematicTree(a));
  GlobalForm gf(model);
  const State s = randomState(9, rng);
  globalForm(model, gf, s.q, s.qd);
  Data data(model);
  rnea(model, data, s.q, s.qd, s.qdd);
  std::vector<Eigen::Isometry3d> T_root(model.nbodies, Eigen::Isometry3d::Identity());
  for (int b = 1; b < model.nbodies; ++b) T_root[b] = T_root[model.parent[b]] * data.T_parent_body[b];
  for (int i = 1; i < model.nbodies; ++i)
    for (int j = 1; j < model.nbodies; ++j) {
      bool ancestor = false;
      for (int k = i; k > 0; k = model.parent[k]) ancestor |= k == j;
      const Matrix6d expected = ancestor ? adjoint(T_root[i].inverse() * T_root[j]) : Matrix6d::Zero();
      EXPECT_LT((gf.G.block<6, 6>(6 * (i - 1), 6 * (j - 1)) - expected).cwiseAbs().maxCoeff(), 1e-12)
          << "block (" << i << ", " << j << ")\n" << describeCase(seed, a, s);
    }
}

}  // namespace
}  // namespace m2r::dynamics::test
