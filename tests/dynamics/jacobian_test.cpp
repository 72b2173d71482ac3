// Point Jacobians (jacobian.hpp, and jacobianFloating in floating_base.hpp) against central differences of
// forward kinematics (topology/forward_kinematics.hpp) at a random point of a random body, on 210 seeded
// random assemblies of 1–16 modules each (every fourth of modules with an oblique, off-centre joint axis),
// the floating one's base columns included; misuse messages. Seeded; a failure prints the case.
#include "floating_test_util.hpp"
#include "m2r/dynamics/jacobian.hpp"
#include "m2r/topology/forward_kinematics.hpp"

namespace m2r::dynamics::test {
namespace {

constexpr int kAssemblies = 210;

Assembly jacobianAssembly(int trial, std::uint64_t seed) {
  RandomAssemblyRequest req;
  req.modules = 1 + trial % 16;
  req.seed = seed;
  req.random_base = true;
  req.random_base_pose = true;
  req.chain = trial % 5 == 0;
  if (trial % 4 == 3) req.spec = obliqueJointSpec();
  return randomTreeAssembly(req);
}

// ---- Jacobians against central differences of forward kinematics ----

/// Angular velocity ω (world) with R(+h) ≈ exp(ω̂ h) R(0) ≈ R(-h) exp(ω̂ 2h), by the rotation's log.
Eigen::Vector3d angularDifference(const Eigen::Matrix3d& Rp, const Eigen::Matrix3d& Rm, double h) {
  const Eigen::AngleAxisd aa(Rp * Rm.transpose());
  return aa.axis() * aa.angle() / (2 * h);
}

constexpr double kH = 1e-6;
constexpr double kFdTol = 1e-7;  // central differences: O(h²) truncation, O(ε/h) rounding

TEST(Jacobian, FixedBaseAgreesWithCentralDifferencesOfForwardKinematics) {
  std::mt19937_64 rng(770000);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < kAssemblies; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 770000 + trial;
    const Assembly a = jacobianAssembly(trial, seed);
    const KinematicTree tree = buildKinematicTree(a);
    const Model model = buildModel(tree);
    Data d(model);
    KinematicsData kp(tree), km(tree);
    const State s = randomState(n, rng);
    const int body = std::uniform_int_distribution<int>(0, model.nbodies - 1)(rng);
    const Eigen::Vector3d p(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng));
    const std::string what = describeCase(seed, a, s) + "body " + std::to_string(body) + " p " + vec(p) + "\n";
    const Eigen::MatrixXd J = jacobian(model, d, s.q, body, p);
    ASSERT_EQ(J.rows(), 6);
    ASSERT_EQ(J.cols(), n);
    for (int m = 0; m < n; ++m) {
      Eigen::VectorXd qp = s.q, qm = s.q;
      qp[m] += kH;
      qm[m] -= kH;
      forwardKinematics(tree, kp, qp);
      forwardKinematics(tree, km, qm);
      Vector6d fd;
      fd.head<3>() = (kp.T_world_body[body] * p - km.T_world_body[body] * p) / (2 * kH);
      fd.tail<3>() = angularDifference(kp.T_world_body[body].linear(), km.T_world_body[body].linear(), kH);
      EXPECT_LT((J.col(m) - fd).cwiseAbs().maxCoeff(), kFdTol) << "module " << m << "\n" << what;
    }
    if (HasFailure()) return;
  }
}

TEST(Jacobian, FloatingBaseAgreesWithCentralDifferencesIncludingTheBaseColumns) {
  std::mt19937_64 rng(780000);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < kAssemblies; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 780000 + trial;
    const Assembly a = jacobianAssembly(trial, seed);
    const KinematicTree tree = buildKinematicTree(a);
    const Model model = buildModel(tree);
    FloatingData fd(model);
    Data d(model);
    KinematicsData kin(tree);
    const FloatingState s = randomFloatingState(n, rng);
    const int body = std::uniform_int_distribution<int>(0, model.nbodies - 1)(rng);
    const Eigen::Vector3d p(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng));
    const std::string what =
        describeFloatingCase(seed, a, s) + "body " + std::to_string(body) + " p " + vec(p) + "\n";
    const Eigen::MatrixXd J = jacobianFloating(model, fd, s.q, body, p);
    ASSERT_EQ(J.rows(), 6);
    ASSERT_EQ(J.cols(), 6 + n);
    // Pose of the body for a root pose and motor angles, from forward kinematics (which puts the root at
    // the assembly's base pose).
    auto pose = [&](const Eigen::Isometry3d& T_wr, const Eigen::VectorXd& alpha) {
      forwardKinematics(tree, kin, alpha);
      return Eigen::Isometry3d(T_wr * a.T_world_base.inverse() * kin.T_world_body[body]);
    };
    auto column = [&](const Eigen::Isometry3d& Tp, const Eigen::Isometry3d& Tm) {
      Vector6d c;
      c.head<3>() = (Tp * p - Tm * p) / (2 * kH);
      c.tail<3>() = angularDifference(Tp.linear(), Tm.linear(), kH);
      return c;
    };
    const Eigen::Isometry3d T_wr = floatingRootPose(model, s.q);
    const Eigen::VectorXd alpha = s.q.tail(n);
    for (int i = 0; i < 6; ++i) {  // the root twist's unit directions, in the root frame
      Eigen::Isometry3d Tp = T_wr, Tm = T_wr;
      if (i < 3) {
        Tp.translate(kH * Eigen::Vector3d::Unit(i));
        Tm.translate(-kH * Eigen::Vector3d::Unit(i));
      } else {
        Tp.rotate(Eigen::AngleAxisd(kH, Eigen::Vector3d::Unit(i - 3)));
        Tm.rotate(Eigen::AngleAxisd(-kH, Eigen::Vector3d::Unit(i - 3)));
      }
      EXPECT_LT((J.col(i) - column(pose(Tp, alpha), pose(Tm, alpha))).cwiseAbs().maxCoeff(), kFdTol)
          << "base column " << i << "\n" << what;
    }
    for (int m = 0; m < n; ++m) {
      Eigen::VectorXd ap = alpha, am = alpha;
      ap[m] += kH;
      am[m] -= kH;
      EXPECT_LT((J.col(6 + m) - column(pose(T_wr, ap), pose(T_wr, am))).cwiseAbs().maxCoeff(), kFdTol)
          << "module " << m << "\n" << what;
    }
    // At the fixed base's pose the joint columns are the fixed base's Jacobian.
    const Eigen::VectorXd q0 = floatingConfiguration(model, model.T_world_root, alpha);
    const Eigen::MatrixXd J0 = jacobianFloating(model, fd, q0, body, p);
    EXPECT_LT((Eigen::MatrixXd(J0.rightCols(n)) - jacobian(model, d, alpha, body, p)).cwiseAbs().maxCoeff(), 1e-14)
        << what;
    if (HasFailure()) return;
  }
}

TEST(Jacobian, MisuseSaysWhatWasExpected) {
  const Model model = buildModel(buildKinematicTree(randomAssembly(3, 6)));
  Data d(model);
  FloatingData fd(model);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  const Eigen::VectorXd q = floatingConfiguration(model, model.T_world_root, Eigen::VectorXd::Zero(3));
  auto expectContains = [](const std::string& text, const std::string& part) {
    EXPECT_NE(text.find(part), std::string::npos) << "expected '" << part << "' in: " << text;
  };
  expectContains(message([&] { jacobian(model, d, Eigen::VectorXd::Zero(3), -1, Eigen::Vector3d::Zero()); }),
                 "jacobian: body -1 does not exist, expected a link body index in [0, 4)");
  expectContains(message([&] { jacobian(model, d, q, 0, Eigen::Vector3d::Zero()); }),
                 "jacobian: q has 10 entries, expected 3");
  expectContains(message([&] { jacobianFloating(model, fd, q, 4, Eigen::Vector3d::Zero()); }),
                 "jacobianFloating: body 4 does not exist, expected a link body index in [0, 4)");
  expectContains(message([&] { jacobianFloating(model, fd, Eigen::VectorXd::Zero(3), 0, Eigen::Vector3d::Zero()); }),
                 "jacobianFloating: q has 3 entries, expected 10");
}

}  // namespace
}  // namespace m2r::dynamics::test
