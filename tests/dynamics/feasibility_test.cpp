// Feasibility: peaks, margins and verdicts against brute force over the torque series; the bisection's
// max_scale is the edge (feasible at it, infeasible just above); static holding equals gravity.
#include "m2r/dynamics/feasibility.hpp"

#include <random>

#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "test_util.hpp"

namespace m2r::dynamics::test {
namespace {

bool feasibleAt(const Model& model, Data& data, const SinusoidTrajectory& traj, double s) {
  const JointTrajectory tr = sample(traj, s);
  for (int k = 0; k < tr.samples(); ++k) {
    const Eigen::VectorXd tau = rnea(model, data, Eigen::VectorXd(tr.q.row(k).transpose()),
                                     Eigen::VectorXd(tr.qd.row(k).transpose()), Eigen::VectorXd(tr.qdd.row(k).transpose()));
    if ((tau.cwiseAbs() - model.effort).maxCoeff() > 0) return false;
  }
  return true;
}

/// The paper's sinusoids on [0, t_end] with coefficients drawn in module order (A_1, B_1, A_2, B_2, ...).
template <class DrawA, class DrawB>
SinusoidTrajectory randomSinusoid(int n, double t_end, double dt, DrawA&& draw_A, DrawB&& draw_B) {
  SinusoidTrajectory traj;
  traj.A.resize(n);
  traj.B.resize(n);
  for (int i = 0; i < n; ++i) {
    traj.A[i] = draw_A();
    traj.B[i] = draw_B();
  }
  traj.t_end = t_end;
  traj.dt = dt;
  return traj;
}

TEST(Feasibility, SinusoidVerdictMatchesBruteForce) {
  std::mt19937_64 rng(2468);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 12; ++trial) {
    const int n = 2 + trial;
    const std::uint64_t seed = 12000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const SinusoidTrajectory traj = randomSinusoid(
        n, 4, 0.02, [&] { return u(rng); }, [&] { return std::pow(0.5, static_cast<int>(4 * std::abs(u(rng)))); });
    SCOPED_TRACE(assemblyToYaml(a) + "A = " + vec(traj.A) + "\nB = " + vec(traj.B));
    const FeasibilityResult r = checkSinusoid(model, data, traj);
    // brute force over the stored series
    ASSERT_EQ(r.tau.rows(), traj.samples());
    const JointTrajectory tr = sample(traj);
    Eigen::VectorXd peak = Eigen::VectorXd::Zero(n);
    JointInstant first;
    for (int k = 0; k < tr.samples(); ++k) {
      const Eigen::VectorXd tau = rnea(model, data, Eigen::VectorXd(tr.q.row(k).transpose()),
                                       Eigen::VectorXd(tr.qd.row(k).transpose()), Eigen::VectorXd(tr.qdd.row(k).transpose()));
      EXPECT_LT((tau.transpose() - r.tau.row(k)).cwiseAbs().maxCoeff(), 1e-12);
      peak = peak.cwiseMax(tau.cwiseAbs());
      for (int m = 0; m < n && first.joint < 0; ++m)
        if (std::abs(tau[m]) > model.effort[m]) first = {m, tr.t[k], tau[m]};
    }
    EXPECT_LT((r.peak - peak).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((r.margin - (model.effort - peak)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(r.feasible, first.joint < 0);
    EXPECT_EQ(r.first_violation.joint, first.joint);
    EXPECT_DOUBLE_EQ(r.first_violation.t, first.t);
    Eigen::Index worst = -1;
    (peak.array() / model.effort.array()).maxCoeff(&worst);
    EXPECT_EQ(r.worst.joint, worst);
    EXPECT_DOUBLE_EQ(std::abs(r.worst.tau), peak[worst]);
    // the scale: feasible at max_scale, infeasible just above (unless max_scale is the joint-limit scale)
    EXPECT_DOUBLE_EQ(r.scale_limit, 1.0 / traj.A.cwiseAbs().maxCoeff());
    if (r.max_scale > 0) {
      EXPECT_TRUE(feasibleAt(model, data, traj, r.max_scale)) << r.max_scale;
    }
    if (r.max_scale < r.scale_limit) {
      EXPECT_FALSE(feasibleAt(model, data, traj, r.max_scale + 2e-6 * r.scale_limit)) << r.max_scale;
    }
  }
}

TEST(Feasibility, StaticHoldingEqualsGravityAndScalesTheAngles) {
  std::mt19937_64 rng(1357);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 13000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const State s = randomState(n, rng);
    SCOPED_TRACE(describeCase(seed, a, s));
    const FeasibilityResult r = checkStaticHolding(model, data, s.q);
    const Eigen::VectorXd N = gravity(model, data, s.q);
    EXPECT_LT(relErr(Eigen::VectorXd(r.tau.row(0).transpose()), N), 1e-12);
    EXPECT_EQ(r.feasible, (N.cwiseAbs() - model.effort).maxCoeff() <= 0);
    // the joint-limit scale brings the largest |q_i| to the limit
    EXPECT_NEAR(r.scale_limit * s.q.cwiseAbs().maxCoeff(), M_PI / 2, 1e-12);
    auto ok = [&](double sc) {
      return (gravity(model, data, Eigen::VectorXd(sc * s.q)).cwiseAbs() - model.effort).maxCoeff() <= 0;
    };
    if (r.max_scale > 0) {
      EXPECT_TRUE(ok(r.max_scale)) << r.max_scale << " of " << r.scale_limit;
    }
    if (r.max_scale < r.scale_limit) {
      EXPECT_FALSE(ok(r.max_scale + 2e-6 * r.scale_limit));
    }
  }
}

TEST(Feasibility, SampledScaleSearchScalesTheWholeMotion) {
  // Scaling A by s is scaling q(t), q̇(t), q̈(t) by s: the sampled path's max_scale is the sinusoid's.
  const Assembly a = randomAssembly(5, 14000);
  const Model model = buildModel(buildKinematicTree(a));
  Data data(model);
  SinusoidTrajectory traj;
  traj.A = (Eigen::VectorXd(5) << 0.3, -0.2, 0.5, 0.1, 0.4).finished();
  traj.B = (Eigen::VectorXd(5) << 0.5, 0.25, 1.0, 0.5, 0.125).finished();
  const FeasibilityResult rs = checkSinusoid(model, data, traj);
  FeasibilityRequest req;
  req.scale_limit = rs.scale_limit;
  const FeasibilityResult rt = checkTrajectory(model, data, sample(traj), req);
  EXPECT_DOUBLE_EQ(rt.max_scale, rs.max_scale);
  EXPECT_LT((rt.peak - rs.peak).cwiseAbs().maxCoeff(), 1e-15);
  // and the sampled path's own joint-limit scale comes from its extreme samples
  const FeasibilityResult own = checkTrajectory(model, data, sample(traj));
  EXPECT_NEAR(own.scale_limit, (M_PI / 2) / sample(traj).q.cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Feasibility, ScaledPeaksIsTheBisectionsInnerLoop) {
  // scaledPeaks(samples, s) is the peak of the torque series of the motion s·q(t) (brute force, RNEA on
  // sample(traj, s)), and the bisection's max_scale is the edge of withinRating(scaledPeaks(·, s)).
  for (std::uint64_t seed : {14100u, 14101u, 14102u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Assembly a = randomAssembly(6, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uA(-0.6, 0.6);
    const double Bs[] = {1.0, 0.5, 0.25};
    SinusoidTrajectory traj = randomSinusoid(6, 4.0, 0.02, [&] { return uA(rng); }, [&] { return Bs[rng() % 3]; });
    const JointTrajectory samples = sample(traj);
    Eigen::VectorXd peak(6);
    for (double s : {0.0, 0.3, 1.0, 1.7}) {
      scaledPeaks(model, data, samples, s, kStandardGravity, peak);
      const Eigen::MatrixXd tau = torqueSeries(model, data, sample(traj, s));
      const Eigen::VectorXd brute = tau.cwiseAbs().colwise().maxCoeff().transpose();
      EXPECT_LT((peak - brute).cwiseAbs().maxCoeff(), 1e-12 * (1 + brute.maxCoeff())) << "scale " << s;
    }
    const FeasibilityResult r = checkSinusoid(model, data, traj);
    if (r.max_scale > 0 && r.max_scale < r.scale_limit) {
      scaledPeaks(model, data, samples, r.max_scale, kStandardGravity, peak);
      EXPECT_LE((peak - model.effort).maxCoeff(), 0.0) << "feasible at max_scale";
      // the bracket is narrower than scale_tolerance · s_max (FeasibilityRequest)
      scaledPeaks(model, data, samples, r.max_scale + 2e-6 * r.scale_limit, kStandardGravity, peak);
      EXPECT_GT((peak - model.effort).maxCoeff(), 0.0) << "infeasible just above max_scale";
    }
  }
}

TEST(Feasibility, SpeedPeaksAreTheSinusoidsAnalyticPeaksAgainstTheLimit) {
  // q_i = (π/2) A_i sin(B_i π t) has |q̇_i| <= (π/2)|A_i| B_i π, reached at t = 0, which is on the grid.
  std::mt19937_64 rng(97531);
  std::uniform_real_distribution<double> u(-1, 1);
  int over = 0, under = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 2 + trial;
    const std::uint64_t seed = 15000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const SinusoidTrajectory traj = randomSinusoid(
        n, 2, 0.01, [&] { return 0.3 * u(rng); }, [&] { return std::abs(u(rng)); });
    SCOPED_TRACE("seed " + std::to_string(seed) + "\n" + assemblyToYaml(a) + "A = " + vec(traj.A) + "\nB = " + vec(traj.B));
    const FeasibilityResult r = checkSinusoid(model, data, traj);
    const Eigen::VectorXd analytic = (M_PI / 2) * M_PI * traj.A.cwiseAbs().cwiseProduct(traj.B);
    EXPECT_LT((r.speed_peak - analytic).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(r.speed_limit, model.velocity_limit);
    const bool within = (analytic.array() <= model.velocity_limit.array()).all();
    EXPECT_EQ(r.within_speed_limit, within);
    (within ? under : over)++;
  }
  EXPECT_GT(over, 0) << "no trial exceeded the speed limit: the comparison proves little";
  EXPECT_GT(under, 0);
  // Static holding does not move.
  const Model model = buildModel(buildKinematicTree(randomAssembly(4, 15100)));
  Data data(model);
  const FeasibilityResult r = checkStaticHolding(model, data, Eigen::VectorXd::Constant(4, 0.3));
  EXPECT_EQ(r.speed_peak, Eigen::VectorXd::Zero(4));
  EXPECT_TRUE(r.within_speed_limit);
}

TEST(Feasibility, SampledTrajectoryWithWrongJointCountIsRejected) {
  const Model model = buildModel(buildKinematicTree(randomAssembly(3, 5)));
  Data data(model);
  SinusoidTrajectory traj;
  traj.A = Eigen::VectorXd::Constant(2, 0.1);
  traj.B = Eigen::VectorXd::Constant(2, 0.5);
  EXPECT_THROW(checkTrajectory(model, data, sample(traj)), std::invalid_argument);
  EXPECT_THROW(checkSinusoid(model, data, traj), std::invalid_argument);
}

}  // namespace
}  // namespace m2r::dynamics::test
