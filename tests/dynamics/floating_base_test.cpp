// Floating-base dynamics (floating_base.hpp), by identities on 210
// seeded random assemblies of 1–16 modules at random states: aba(rnea(a)) = a; M a + nle = rnea;
// M symmetric positive definite; a floating base that does not move is the fixed base (joint rows = rnea(),
// base rows = the fixed base's root wrench data.F[0]); the joint block of M is crba(); gravity and nle are
// RNEA with zero terms; kinetic energy and momentum from M against the bodies' twists from the Jacobians;
// free fall; point forces as external wrenches = -Jᵀ f. Seeded; a failure prints the case. (The Jacobians
// themselves: jacobian_test.cpp.)
#include <Eigen/Eigenvalues>
#include <limits>

#include "floating_test_util.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/rnea.hpp"

namespace m2r::dynamics::test {
namespace {

constexpr int kAssemblies = 210;
constexpr double kTol = 1e-9;

std::vector<Vector6d> randomWrenches(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vector6d> f(n);
  for (auto& w : f)
    for (int i = 0; i < 6; ++i) w[i] = u(rng);
  return f;
}

/// Visits `trials` random assemblies (1–16 modules) with their model, a random floating state and gravity;
/// every fourth one made of obliqueJointSpec() modules.
template <class F>
void forRandomCases(std::uint64_t seed0, int trials, F&& check) {
  std::mt19937_64 rng(seed0);
  for (int trial = 0; trial < trials; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = seed0 + trial;
    RandomAssemblyRequest req;
    req.modules = n;
    req.seed = seed;
    req.random_base = true;
    req.random_base_pose = true;
    req.chain = trial % 5 == 0;
    if (trial % 4 == 3) req.spec = obliqueJointSpec();
    const Assembly a = randomTreeAssembly(req);
    const Model model = buildModel(buildKinematicTree(a));
    const FloatingState s = randomFloatingState(n, rng);
    const Eigen::Vector3d g = randomGravity(rng);
    const std::string what = describeFloatingCase(seed, a, s) + "g = " + vec(g) + "\n";
    check(model, s, g, rng, what);
    if (::testing::Test::HasFailure()) return;  // one printed case is enough
  }
}

TEST(FloatingBase, AbaInvertsRnea) {
  forRandomCases(710000, kAssemblies, [](const Model& model, const FloatingState& s, const Eigen::Vector3d& g,
                                         std::mt19937_64& rng, const std::string& what) {
    FloatingData d(model);
    const Eigen::VectorXd a = abaFloating(model, d, s.q, s.v, s.tau, g);
    const Eigen::VectorXd tau = rneaFloating(model, d, s.q, s.v, a, g);
    EXPECT_LT(relErr(tau, s.tau, 1.0), kTol) << "rnea(aba(tau)) = tau\n" << what;
    const Eigen::VectorXd tau2 = rneaFloating(model, d, s.q, s.v, s.a, g);
    EXPECT_LT(relErr(abaFloating(model, d, s.q, s.v, tau2, g), s.a, 1.0), kTol) << "aba(rnea(a)) = a\n" << what;
    const std::vector<Vector6d> f = randomWrenches(model.nbodies, rng);
    const Eigen::VectorXd tau3 = rneaFloating(model, d, s.q, s.v, s.a, f, g);
    EXPECT_LT(relErr(abaFloating(model, d, s.q, s.v, tau3, f, g), s.a, 1.0), kTol) << "with f_ext\n" << what;
  });
}

TEST(FloatingBase, MassMatrixIsSymmetricPositiveDefiniteAndConsistentWithRnea) {
  forRandomCases(720000, kAssemblies, [](const Model& model, const FloatingState& s, const Eigen::Vector3d& g,
                                         std::mt19937_64&, const std::string& what) {
    FloatingData d(model);
    const Eigen::MatrixXd M = crbaFloating(model, d, s.q);
    EXPECT_EQ((M - M.transpose()).cwiseAbs().maxCoeff(), 0.0) << what;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-9 * eig.eigenvalues().maxCoeff()) << what;
    const Eigen::VectorXd nle = nonLinearEffectsFloating(model, d, s.q, s.v, g);
    const Eigen::VectorXd tau = rneaFloating(model, d, s.q, s.v, s.a, g);
    EXPECT_LT(relErr(M * s.a + nle, tau, productScale(M, s.a)), kTol) << "M a + nle = rnea\n" << what;
    // M depends on the joint angles only: another root pose gives the same matrix.
    Eigen::VectorXd q2 = s.q;
    q2.head<7>() << 3, -2, 1, 0, 0, 0, 1;
    EXPECT_LT(relErr(crbaFloating(model, d, q2), M), 1e-15) << what;
  });
}

TEST(FloatingBase, ResultsDoNotDependOnThePreviousCall) {
  forRandomCases(725000, 32, [](const Model& model, const FloatingState& s, const Eigen::Vector3d& g,
                                std::mt19937_64& rng, const std::string& what) {
    FloatingData fresh(model), used(model);
    const FloatingState other = randomFloatingState(model.nq, rng);
    rneaFloating(model, used, other.q, other.v, other.a, g);
    abaFloating(model, used, other.q, other.v, other.tau, g);
    crbaFloating(model, used, other.q);
    EXPECT_EQ(rneaFloating(model, used, s.q, s.v, s.a, g), rneaFloating(model, fresh, s.q, s.v, s.a, g)) << what;
    EXPECT_EQ(abaFloating(model, used, s.q, s.v, s.tau, g), abaFloating(model, fresh, s.q, s.v, s.tau, g)) << what;
    EXPECT_EQ(crbaFloating(model, used, s.q), crbaFloating(model, fresh, s.q)) << what;
  });
}

// The identity the floor contact statics rely on (docs/dynamics.md): a floating base that does not move,
// at the fixed base's pose, is the fixed base; its base rows are the wrench the world applies to the root.
TEST(FloatingBase, RestingBaseEqualsFixedBase) {
  forRandomCases(730000, kAssemblies, [](const Model& model, const FloatingState& s, const Eigen::Vector3d& g,
                                         std::mt19937_64& rng, const std::string& what) {
    FloatingData fd(model);
    Data d(model);
    const int n = model.nq;
    const Eigen::VectorXd alpha = s.q.tail(n), qd = s.v.tail(n), qdd = s.a.tail(n);
    const Eigen::VectorXd q = floatingConfiguration(model, model.T_world_root, alpha);
    Eigen::VectorXd v = Eigen::VectorXd::Zero(6 + n), a = Eigen::VectorXd::Zero(6 + n);
    v.tail(n) = qd;
    a.tail(n) = qdd;
    const Eigen::VectorXd tau_f = rneaFloating(model, fd, q, v, a, g);
    const Eigen::VectorXd tau = rnea(model, d, alpha, qd, qdd, g);
    EXPECT_LT(relErr(tau_f.tail(n), tau), kTol) << "joint rows\n" << what;
    EXPECT_LT(relErr(Vector6d(tau_f.head<6>()), d.F[0]), kTol) << "base rows = data.F[0]\n" << what;
    const std::vector<Vector6d> f = randomWrenches(model.nbodies, rng);
    const Eigen::VectorXd tau_ff = rneaFloating(model, fd, q, v, a, f, g);
    const Eigen::VectorXd tau_fx = rnea(model, d, alpha, qd, qdd, f, g);
    EXPECT_LT(relErr(tau_ff.tail(n), tau_fx), kTol) << "joint rows with f_ext\n" << what;
    EXPECT_LT(relErr(Vector6d(tau_ff.head<6>()), d.F[0]), kTol) << "base rows with f_ext\n" << what;
    // The joint block of the floating mass matrix is the fixed base's.
    EXPECT_LT(relErr(Eigen::MatrixXd(crbaFloating(model, fd, s.q).bottomRightCorner(n, n)), crba(model, d, alpha)),
              1e-12)
        << "M joint block\n" << what;
  });
}

TEST(FloatingBase, GravityAndNonLinearEffectsAreRneaWithZeroTerms) {
  forRandomCases(740000, kAssemblies, [](const Model& model, const FloatingState& s, const Eigen::Vector3d& g,
                                         std::mt19937_64&, const std::string& what) {
    FloatingData d(model);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6 + model.nq);
    const Eigen::VectorXd r0 = rneaFloating(model, d, s.q, zero, zero, g);
    EXPECT_LT(relErr(gravityFloating(model, d, s.q, g), r0), 1e-14) << what;
    const Eigen::VectorXd r1 = rneaFloating(model, d, s.q, s.v, zero, g);
    EXPECT_LT(relErr(nonLinearEffectsFloating(model, d, s.q, s.v, g), r1), 1e-14) << what;
    // Gravity on a free body: the base rows are the weight in the root frame, -(m R_wrᵀ g) (force part).
    const Eigen::Matrix3d R = floatingRootPose(model, s.q).linear();
    EXPECT_LT(relErr(Eigen::Vector3d(r0.head<3>()), Eigen::Vector3d(-model.totalMass() * (R.transpose() * g))), kTol)
        << what;
  });
}

/// World-frame twist [v_origin; ω] of body b from jacobianFloating, turned into the body frame.
Vector6d bodyTwist(const Model& model, FloatingData& d, const Eigen::VectorXd& q, const Eigen::VectorXd& v, int b,
                   Eigen::Matrix3d* R_wb = nullptr) {
  const Eigen::VectorXd t = jacobianFloating(model, d, q, b, Eigen::Vector3d::Zero()) * v;
  const Eigen::Matrix3d R = d.T_world_root.linear() * d.T_root_body[b].linear();
  if (R_wb) *R_wb = R;
  Vector6d V;
  V.head<3>() = R.transpose() * t.head<3>();
  V.tail<3>() = R.transpose() * t.tail<3>();
  return V;
}

TEST(FloatingBase, EnergyAndMomentumAgreeWithTheBodiesTwists) {
  forRandomCases(750000, kAssemblies, [](const Model& model, const FloatingState& s, const Eigen::Vector3d&,
                                         std::mt19937_64&, const std::string& what) {
    FloatingData d(model), dj(model);
    const Eigen::MatrixXd M = crbaFloating(model, d, s.q);
    double T = 0;
    Eigen::Vector3d P = Eigen::Vector3d::Zero(), L = Eigen::Vector3d::Zero();  // world, L about the root origin
    const Eigen::Isometry3d T_wr = floatingRootPose(model, s.q);
    double scaleP = 0;
    for (int b = 0; b < model.nbodies; ++b) {
      Eigen::Matrix3d R;
      const Vector6d V = bodyTwist(model, dj, s.q, s.v, b, &R);
      const Vector6d h = model.inertia[b] * V;  // body-frame momentum about the body origin
      T += 0.5 * V.dot(h);
      const Eigen::Vector3d o = T_wr * dj.T_root_body[b].translation();
      P += R * h.head<3>();
      L += R * h.tail<3>() + (o - T_wr.translation()).cross(R * h.head<3>());
      scaleP += h.head<3>().norm();
    }
    EXPECT_LT(std::abs(0.5 * s.v.dot(M * s.v) - T) / std::max(T, 1e-12), kTol) << "kinetic energy\n" << what;
    // The base rows of M v are the whole assembly's momentum about the root origin, in the root frame.
    const Eigen::VectorXd Mv = M * s.v;
    EXPECT_LT((T_wr.linear() * Mv.head<3>() - P).norm() / std::max(scaleP, 1e-12), kTol) << "linear momentum\n"
                                                                                           << what;
    EXPECT_LT((T_wr.linear() * Mv.segment<3>(3) - L).norm() / std::max(scaleP, 1e-12), kTol)
        << "angular momentum\n" << what;
  });
}

TEST(FloatingBase, FreeFallAcceleratesTheCentreOfMassAtG) {
  // At rest, no motor torque and no base wrench: every body may swing, but the centre of mass falls at g.
  forRandomCases(760000, kAssemblies, [](const Model& model, const FloatingState& s, const Eigen::Vector3d& g,
                                         std::mt19937_64&, const std::string& what) {
    FloatingData d(model), dj(model);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6 + model.nq);
    const Eigen::VectorXd a = abaFloating(model, d, s.q, zero, zero, g);
    Eigen::Vector3d mc = Eigen::Vector3d::Zero();
    for (int b = 0; b < model.nbodies; ++b) mc += model.mass[b] * (jacobianFloating(model, dj, s.q, b, model.com[b]) * a).head<3>();
    EXPECT_LT((mc / model.totalMass() - g).norm() / 9.81, kTol) << what;
  });
}

TEST(FloatingBase, PointForcesAsExternalWrenchesEqualTheJacobianTranspose) {
  // Virtual work: world-frame forces f_c at points of bodies, given to RNEA as body wrenches, change the
  // generalized forces by -Σ J_cᵀ f_c (the floor contact statics' equation, docs/dynamics.md).
  forRandomCases(765000, kAssemblies, [](const Model& model, const FloatingState& s, const Eigen::Vector3d& g,
                                         std::mt19937_64& rng, const std::string& what) {
    FloatingData d(model), dj(model);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<Vector6d> f(model.nbodies, Vector6d::Zero());
    Eigen::VectorXd JTf = Eigen::VectorXd::Zero(6 + model.nq);
    for (int c = 0; c < 4; ++c) {
      const int b = std::uniform_int_distribution<int>(0, model.nbodies - 1)(rng);
      const Eigen::Vector3d p(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)), fw(u(rng), u(rng), 5 * u(rng));
      const Eigen::MatrixXd J = jacobianFloating(model, dj, s.q, b, p);
      JTf += J.topRows<3>().transpose() * fw;
      const Eigen::Matrix3d R_wb = dj.T_world_root.linear() * dj.T_root_body[b].linear();
      const Eigen::Vector3d fb = R_wb.transpose() * fw;
      f[b].head<3>() += fb;
      f[b].tail<3>() += p.cross(fb);
    }
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6 + model.nq);
    const Eigen::VectorXd lhs = rneaFloating(model, d, s.q, zero, zero, f, g);
    const Eigen::VectorXd rhs = gravityFloating(model, d, s.q, g) - JTf;
    EXPECT_LT(relErr(lhs, rhs, model.totalMass() * 9.81 * 0.1), kTol) << what;
  });
}

// ---- Coordinates and misuse ----

TEST(FloatingBase, ConfigurationRoundTripsTheRootPose) {
  const Model model = buildModel(buildKinematicTree(randomAssembly(3, 5)));
  std::mt19937_64 rng(5);
  const FloatingState s = randomFloatingState(3, rng);
  const Eigen::Isometry3d T = floatingRootPose(model, s.q);
  const Eigen::VectorXd q = floatingConfiguration(model, T, s.q.tail(3));
  EXPECT_LT((floatingRootPose(model, q).matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-15);
  // The quaternion is read as (x, y, z, w): (0, 0, 1, 0) is a half turn about z.
  Eigen::VectorXd qz = q;
  qz.segment<4>(3) << 0, 0, 1, 0;
  EXPECT_LT((floatingRootPose(model, qz).linear() - Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix())
                .cwiseAbs()
                .maxCoeff(),
            1e-15);
}

void expectContains(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "expected '" << part << "' in: " << text;
}

TEST(FloatingBase, MisuseSaysWhatWasExpected) {
  const Model model = buildModel(buildKinematicTree(randomAssembly(3, 6)));
  const Model other = buildModel(buildKinematicTree(randomAssembly(4, 6)));
  FloatingData d(model), wrong(other);
  const Eigen::VectorXd q = floatingConfiguration(model, model.T_world_root, Eigen::VectorXd::Zero(3));
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(9);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  expectContains(message([&] { rneaFloating(model, d, v, v, v); }),
              ("rneaFloating: q has 9 entries, expected 10 (root position 3, quaternion"));
  expectContains(message([&] { abaFloating(model, d, q, q, v); }),
              ("abaFloating: v has 10 entries, expected 9 (root linear 3, root angular 3"));
  Eigen::VectorXd bad = q;
  bad.segment<4>(3) << 0, 0, 0, 2;
  expectContains(message([&] { crbaFloating(model, d, bad); }),
              ("crbaFloating: q[3..6] must be the root orientation as a unit quaternion (x, y, z, w); it is "
               "(0, 0, 0, 2) of norm 2, expected norm 1 (to 1e-6)"));
  bad.segment<4>(3) << 0, 0, 0, std::nan("");
  expectContains(message([&] { gravityFloating(model, d, bad); }), ("of norm nan, expected norm 1"));
  bad = q;
  bad[1] = std::numeric_limits<double>::infinity();
  expectContains(message([&] { abaFloating(model, d, bad, v, v); }),
                 ("abaFloating: q[0..2], the root position, is (" ));
  expectContains(message([&] { abaFloating(model, d, bad, v, v); }), (", inf, "));
  expectContains(message([&] { rneaFloating(model, wrong, q, v, v); }),
              ("FloatingData was made for a model with 4 joints"));
  expectContains(message([&] { jacobianFloating(model, d, q, 4, Eigen::Vector3d::Zero()); }),
              ("jacobianFloating: body 4 does not exist, expected a link body index in [0, 4)"));
  expectContains(message([&] { floatingConfiguration(model, model.T_world_root, v); }),
              ("floatingConfiguration: alpha has 9 entries, expected 3"));
}

}  // namespace
}  // namespace m2r::dynamics::test
