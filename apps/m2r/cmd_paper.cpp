// m2r paper [--assembly FILE] [--A 0.1] [--B b1,..,b6] [--out DIR] [--json] [--scan | --readings]
// Reproduces the paper's Section 4 example on the two-branch robot (Fig. 2a, 6): t in [0, 10] s, step
// 0.01 s, q_4 = 0, q_i = (pi/2) A sin(B_i pi t) with branch 2 (m5, m6) moving opposite to branch 1 (m2, m3).
// Writes CSVs and SVG plots like Fig. 7-11 into DIR and checks each claim of Section 4 with numbers and
// the thresholds it uses (docs/paper-reproduction.md explains the readings). --scan scores every B reading,
// --readings every dock face and orientation of the assembly's five docks.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>

#include <Eigen/Eigenvalues>

#include "cli_common.hpp"
#include "dynamics_cli.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/feasibility.hpp"
#include "m2r/report/svg_plot.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

extern const char* const kPaperExampleYaml;  // generated from examples/assemblies/two-branch.yaml

namespace {

/// What --assembly names when not given: the copy of examples/assemblies/two-branch.yaml compiled in.
const char* const kBuiltinAssembly = "<builtin examples/assemblies/two-branch.yaml>";

struct PaperArgs {
  std::string assembly = kBuiltinAssembly;
  std::string out = "out/paper";
  double A = 0.1;
  std::string B = "0.25,0.25,0.25,0,0.25,0.25";
  bool json = false;
  bool scan = false;
  bool readings = false;
};

// Thresholds of the claims (reported with each verdict, asserted by tests/apps/cli_dynamics_test.cpp).
constexpr double kOthersFarBelow = 0.5;     ///< "far below": every other joint's peak < this fraction of the rating
constexpr double kIdenticalCurves = 1e-6;   ///< "identical": max |τ_6(t) - σ τ_3(t + δ)| / max |τ_3|
constexpr double kSinusoidFit = 0.05;       ///< "a sinusoid": max residual of the fit / peak
constexpr double kCausedByJoint1 = 1e-3;    ///< "caused by joint 1": peak with joint 1 still / peak
constexpr double kPeriodic = 1e-9;          ///< "period P": max |τ(t + P) - τ(t)| / max |τ|
constexpr double kSymmetric = 1e-6;         ///< "symmetric about 6 s": max |τ(6 + u) - τ(6 - u)| / max |τ|
constexpr double kComTogether = 1e-3;       ///< "the same / overlapping" COM curves: deviation from a constant offset, m
constexpr double kComMoves = 1e-6;          ///< a COM coordinate "varies" / two curves "cross": by more than this, m

// Branch directions of the reading (docs/paper-reproduction.md): m1 and branch 1 (m2, m3) +A, m4 still,
// branch 2 (m5, m6) -A.
const Eigen::VectorXd kDirection = (Eigen::VectorXd(6) << 1, 1, 1, 0, -1, -1).finished();

/// Digits in the CSVs (the plots and claims do not depend on it).
constexpr int kCsvPrecision = 12;

report::PlotSeries series(const std::string& name, const std::vector<double>& t, const Eigen::VectorXd& y,
                          bool dashed = false) {
  report::PlotSeries s;
  s.name = name;
  s.x = t;
  s.y.assign(y.data(), y.data() + y.size());
  s.dashed = dashed;
  return s;
}

/// max |x| (at least 1e-300): the size residuals are relative to.
double sizeOf(const Eigen::VectorXd& x) { return std::max(x.cwiseAbs().maxCoeff(), 1e-300); }

/// max_t |x(t + shift) - sigma y(t)| / max |x|, over the samples where both exist (shift in samples). Stops
/// early, returning a value >= `stop`, once the residual reaches `stop`. `scale`: sizeOf(x), when known.
double shiftResidual(const Eigen::VectorXd& x, const Eigen::VectorXd& y, Eigen::Index shift, int sigma,
                     double stop = std::numeric_limits<double>::infinity(), double scale = 0) {
  if (scale <= 0) scale = sizeOf(x);
  const double stop_num = stop * scale;
  double num = 0;
  for (Eigen::Index k = 0; k + shift < x.size(); ++k) {
    num = std::max(num, std::abs(x[k + shift] - sigma * y[k]));
    if (num >= stop_num) break;
  }
  return num / scale;
}

/// Smallest period among 1, 2, 4, 8, 16 s (the periods 2/B of B = 1/2^n) that the signal repeats with, to
/// 1e-9 of its size; 0 if none. `y` must cover at least 32 s on a 0.01 s grid.
double dyadicPeriod(const Eigen::VectorXd& y) {
  for (double P : {1.0, 2.0, 4.0, 8.0, 16.0})
    if (shiftResidual(y, y, static_cast<Eigen::Index>(std::lround(P / 0.01)), 1) < kPeriodic) return P;
  return 0;
}

/// Best match of y(t) to sigma * x(t + delta) over delta in [0, 16) s and sigma = ±1 (x, y over >= 32 s).
struct Match {
  double residual = std::numeric_limits<double>::infinity(), delta = 0;
  int sigma = 1;
};
Match bestShift(const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
  Match best;
  const double scale = sizeOf(x);
  for (Eigen::Index d = 0; d < 1600; ++d)
    for (int sigma : {1, -1}) {
      const double r = shiftResidual(x, y, d, sigma, best.residual, scale);
      if (r < best.residual) best = {r, d * 0.01, sigma};
    }
  return best;
}

/// max_{u in [0, 4]} |y(6 + u) - y(6 - u)| / max |y| (0.01 s grid from t = 0).
double asymmetryAbout6(const Eigen::VectorXd& y) {
  double num = 0;
  for (int u = 0; u <= 400; ++u) num = std::max(num, std::abs(y[600 + u] - y[600 - u]));
  return num / std::max(y.head(1001).cwiseAbs().maxCoeff(), 1e-300);
}

/// Joint torques over [0, 32] s (periods and phase shifts need more than the paper's 10 s: a period of 8 s
/// repeats only after 16 s).
Eigen::MatrixXd longTorques(const dynamics::Model& model, dynamics::Data& data, const dynamics::SinusoidTrajectory& traj,
                            const Eigen::Vector3d& g) {
  dynamics::SinusoidTrajectory traj_long = traj;
  traj_long.t_end = 32.0;
  return dynamics::torqueSeries(model, data, dynamics::sample(traj_long), g);
}

/// Mean of cb(t) - ca(t) and the largest deviation from it, per axis (COM curves, one row per instant).
std::pair<Eigen::Vector3d, Eigen::Vector3d> offsetAndSpread(const Eigen::MatrixXd& ca, const Eigen::MatrixXd& cb) {
  const Eigen::Vector3d offset = (cb - ca).colwise().mean().transpose();
  const Eigen::Vector3d spread = ((cb - ca).rowwise() - offset.transpose()).cwiseAbs().colwise().maxCoeff().transpose();
  return {offset, spread};
}

/// Fig. 8's "vary crosswise in all three directions": in each of x, y, z both COM curves vary by more than
/// kComMoves and their difference takes both signs beyond it.
bool crossInAllDirections(const Eigen::MatrixXd& c2, const Eigen::MatrixXd& c5) {
  const Eigen::Vector3d range2 = (c2.colwise().maxCoeff() - c2.colwise().minCoeff()).transpose();
  const Eigen::Vector3d range5 = (c5.colwise().maxCoeff() - c5.colwise().minCoeff()).transpose();
  const Eigen::MatrixXd d25 = c5 - c2;
  const Eigen::Vector3d d25_max = d25.colwise().maxCoeff().transpose(), d25_min = d25.colwise().minCoeff().transpose();
  bool crosses = true;
  for (int c = 0; c < 3; ++c)
    crosses = crosses && range2[c] > kComMoves && range5[c] > kComMoves && d25_max[c] > kComMoves &&
              d25_min[c] < -kComMoves;
  return crosses;
}

std::string verdictWord(bool ok) { return ok ? "reproduced" : "not reproduced"; }

/// The paper's Section 4 motion: q_i = (pi/2) A_i sin(B_i pi t) with A_i = A times the example's direction
/// of each joint, on t in [0, 10] s every 0.01 s.
dynamics::SinusoidTrajectory paperTrajectory(const PaperArgs& p, const Eigen::VectorXd& B) {
  dynamics::SinusoidTrajectory traj;
  traj.A = p.A * kDirection;
  traj.B = B;
  traj.t_end = 10;
  traj.dt = 0.01;
  return traj;
}

/// Runs the example for one B, evaluates every claim of Section 4, and writes the CSVs and plots into
/// `out` (nothing when empty). `scan`: skip what no verdict needs (the A of joint 1 alone) and bisect the
/// common A to `scale_tolerance` only.
Json runExample(const KinematicTree& tree, const dynamics::Model& model, const PaperArgs& p, const Eigen::VectorXd& B,
                const std::string& out, bool scan = false, double scale_tolerance = 1e-6) {
  dynamics::Data data(model);
  const dynamics::SinusoidTrajectory traj = paperTrajectory(p, B);
  dynamics::FeasibilityRequest req;
  req.scale_tolerance = scale_tolerance;
  const dynamics::FeasibilityResult r = dynamics::checkSinusoid(model, data, traj, req);
  // A result double precision cannot hold is the input's fault (as in `m2r check`): never NaN verdicts.
  const std::string cause = p.assembly == kBuiltinAssembly ? "--A, --B" : "--A, --B, --assembly " + messageValue(p.assembly);
  requireFiniteFeasibility(r, model, cause);
  const dynamics::JointTrajectory s = dynamics::sample(traj);
  const int K = s.samples();
  const double rating = model.effort[0];

  // COM of every link body (world frame), and M(q)'s smallest eigenvalue along the way.
  KinematicsData kin(tree);
  std::vector<Eigen::MatrixXd> com(model.nbodies, Eigen::MatrixXd(K, 3));
  double min_eig = std::numeric_limits<double>::infinity();
  for (int k = 0; k < K; ++k) {
    const Eigen::VectorXd q = s.q.row(k).transpose();
    forwardKinematics(tree, kin, q);
    for (int b = 0; b < model.nbodies; ++b) com[b].row(k) = kin.p_world_com[b].transpose();
    if (k % 10 == 0)
      min_eig = std::min(min_eig, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(dynamics::crba(model, data, q))
                                      .eigenvalues()
                                      .minCoeff());
  }
  // The paper's link body i is the one joint i moves (Section 3.1): body_of_module[i - 1].
  auto linkBody = [&](int i) { return model.body_of_module[i - 1]; };

  // ---- the claims ----
  Eigen::Index worst_joint = 0;
  r.peak.maxCoeff(&worst_joint);
  const double peak1 = r.peak[0];
  double others_max = 0;
  for (int m = 1; m < 6; ++m) others_max = std::max(others_max, r.peak[m]);
  // A at which joint 1 reaches its rating: (i) the common A of every joint (the paper has one A), by the
  // library's bisection; (ii) joint 1's A alone, the others kept at A.
  const double A_common = std::abs(p.A) * r.max_scale;
  auto peakWithA1 = [&](double a1) {
    dynamics::SinusoidTrajectory t1 = traj;
    t1.A[0] = a1;
    Eigen::VectorXd pk(6);
    dynamics::scaledPeaks(model, data, dynamics::sample(t1), 1.0, req.gravity, pk);
    return pk[0];
  };
  // which joint reaches the rating first when the common A grows: the worst joint just above max_scale
  Eigen::Index first_to_exceed = -1;
  if (r.max_scale < r.scale_limit) {
    Eigen::VectorXd pk(6);
    dynamics::scaledPeaks(model, data, s, r.max_scale * (1 + 10 * scale_tolerance), req.gravity, pk);
    (pk - model.effort).maxCoeff(&first_to_exceed);
  }
  double A1_alone = -1;
  if (!scan && peakWithA1(1.0) >= rating) {
    double lo = 0, hi = 1;
    while (hi - lo > 1e-7) ((peakWithA1(0.5 * (lo + hi)) < rating) ? lo : hi) = 0.5 * (lo + hi);
    A1_alone = lo;
  }
  const Eigen::MatrixXd tau_long = longTorques(model, data, traj, req.gravity);
  const Match m36 = bestShift(tau_long.col(2), tau_long.col(5));
  const double period4 = dyadicPeriod(tau_long.col(3)), period5 = dyadicPeriod(tau_long.col(4));
  // joint 4's torque with joint 1 still: "caused by joint 1" means it vanishes then.
  dynamics::SinusoidTrajectory still1 = traj;
  still1.A[0] = 0;
  const double peak4_still1 =
      dynamics::torqueSeries(model, data, dynamics::sample(still1), req.gravity).col(3).cwiseAbs().maxCoeff();
  // a sinusoid: τ4 against its best fit c + a sin(π B_1 t) + b cos(π B_1 t) over [0, 10] s
  double sin_residual4 = 1;
  {
    const double w = M_PI * traj.B[0];
    Eigen::MatrixXd X(K, 3);
    for (int k = 0; k < K; ++k) X.row(k) << 1, std::sin(w * s.t[k]), std::cos(w * s.t[k]);
    const Eigen::VectorXd y = r.tau.col(3);
    if (w > 0) sin_residual4 = (y - X * X.colPivHouseholderQr().solve(y)).cwiseAbs().maxCoeff() /
                               std::max(y.cwiseAbs().maxCoeff(), 1e-300);
  }
  const double asym4 = asymmetryAbout6(r.tau.col(3)), asym5 = asymmetryAbout6(r.tau.col(4));
  // COMs: Fig. 9 says X identical, Y and Z overlapping for link bodies 3 and 6.
  const Eigen::MatrixXd& c3 = com[linkBody(3)];
  const Eigen::MatrixXd& c6 = com[linkBody(6)];
  const auto [offset36, spread36] = offsetAndSpread(c3, c6);
  const Eigen::MatrixXd& c2 = com[linkBody(2)];
  const Eigen::MatrixXd& c5 = com[linkBody(5)];

  if (!out.empty()) {
    const std::string& d = out;
    std::vector<std::string> hq{"t"};
    for (const char* pre : {"q_", "qd_", "qdd_"})
      for (const auto& id : model.joint_names) hq.push_back(pre + id);
    writeFileAtomic(d + "/trajectory.csv", timeSeriesCsv(hq, s.t, {&s.q, &s.qd, &s.qdd}, kCsvPrecision));
    writeFileAtomic(d + "/torques.csv", timeSeriesCsv(torqueCsvHeader(model), s.t, {&r.tau}, kCsvPrecision));
    std::vector<std::string> hc{"t"};
    std::vector<const Eigen::MatrixXd*> cblocks;
    for (int i = 1; i <= 6; ++i) {
      for (const char* ax : {"x", "y", "z"}) hc.push_back("com" + std::to_string(i) + "_" + ax);
      cblocks.push_back(&com[linkBody(i)]);
    }
    writeFileAtomic(d + "/com.csv", timeSeriesCsv(hc, s.t, cblocks, kCsvPrecision));

    report::LinePlot f7;
    f7.title = "Fig. 7: end joints 3 and 6";
    f7.x.label = "t [s]";
    f7.y.label = "joint angle [rad]";
    f7.series = {series("q3 (m3)", s.t, s.q.col(2)), series("q6 (m6)", s.t, s.q.col(5), true)};
    writeFileAtomic(d + "/fig7_end_joints.svg", report::drawLinePlot(f7));
    auto comPlot = [&](const std::string& title, int i, int j) {
      report::LinePlot f;
      f.title = title;
      f.x.label = "t [s]";
      f.y.label = "COM position, world frame [m]";
      const char* axes[] = {"x", "y", "z"};
      for (int c = 0; c < 3; ++c) {
        f.series.push_back(series(std::string(axes[c]) + " body " + std::to_string(i), s.t, com[linkBody(i)].col(c)));
        f.series.push_back(series(std::string(axes[c]) + " body " + std::to_string(j), s.t, com[linkBody(j)].col(c), true));
      }
      return report::drawLinePlot(f);
    };
    writeFileAtomic(d + "/fig8_com_bodies_2_5.svg", comPlot("Fig. 8: COM of link bodies 2 and 5", 2, 5));
    writeFileAtomic(d + "/fig9_com_bodies_3_6.svg", comPlot("Fig. 9: COM of link bodies 3 and 6", 3, 6));
    report::LinePlot f10;
    f10.title = "Fig. 10: joint torques 1, 2, 3, 6";
    f10.x.label = "t [s]";
    f10.y.label = "torque [N·m]";
    for (int m : {0, 1, 2, 5}) f10.series.push_back(series("tau" + std::to_string(m + 1), s.t, r.tau.col(m), m == 5));
    writeFileAtomic(d + "/fig10_torques.svg", report::drawLinePlot(f10));
    report::LinePlot f11;
    f11.title = "Fig. 11: joint torques 4 and 5";
    f11.x.label = "t [s]";
    f11.y.label = "torque [N·m]";
    for (int m : {3, 4}) f11.series.push_back(series("tau" + std::to_string(m + 1), s.t, r.tau.col(m)));
    writeFileAtomic(d + "/fig11_torques.svg", report::drawLinePlot(f11));
    // Peak torques against the common A, with the rating.
    report::LinePlot fa;
    fa.title = "Peak joint torques against the range coefficient A";
    fa.x.label = "A";
    fa.y.label = "peak |torque| [N·m]";
    fa.y_references.push_back({rating, "rating 1.5 N·m", "#cc0000"});
    std::vector<double> As;
    std::vector<Eigen::VectorXd> peaks;
    for (int i = 0; i <= 60; ++i) {
      As.push_back(0.005 * i);
      Eigen::VectorXd pk(6);
      dynamics::SinusoidTrajectory ta = traj;
      ta.A = As.back() * kDirection;
      dynamics::scaledPeaks(model, data, dynamics::sample(ta), 1.0, req.gravity, pk);
      peaks.push_back(pk);
    }
    for (int m = 0; m < 6; ++m) {
      report::PlotSeries ps;
      ps.name = "joint " + std::to_string(m + 1);
      ps.x = As;
      for (const auto& pk : peaks) ps.y.push_back(pk[m]);
      fa.series.push_back(ps);
    }
    writeFileAtomic(d + "/peak_vs_A.svg", report::drawLinePlot(fa));

  }
  // ---- report ----
  Json j;
  j["assembly"] = p.assembly;
  j["A"] = p.A;
  j["B"] = vectorJson(traj.B);
  j["A_per_joint"] = vectorJson(traj.A);
  j["samples"] = K;
  j["rating"] = rating;
  j["peak"] = vectorJson(r.peak);
  j["claims"] = Json::array();
  auto claim = [&](const std::string& id, const std::string& text, bool ok, Json numbers, Json thresholds) {
    j["claims"].push_back({{"id", id},
                           {"claim", text},
                           {"verdict", verdictWord(ok)},
                           {"numbers", numbers},
                           {"thresholds", thresholds}});
  };
  claim("joint1_largest", "joint 1 has the largest peak torque", worst_joint == 0,
        {{"largest", model.joint_names[worst_joint]}, {"peak_joint1", peak1}, {"next_largest", others_max}},
        {{"test", "argmax_m peak_m = joint 1"}});
  claim("joint1_below_rating", "joint 1's peak is below the rated 1.5 N·m with A = " + formatNumber(p.A),
        peak1 < rating,
        {{"peak_joint1", peak1}, {"margin", rating - peak1}}, {{"test", "peak_joint1 < rating"}, {"rating", rating}});
  claim("raising_A_exceeds", "raising A would make joint 1 exceed the rating", first_to_exceed == 0,
        {{"A_common_at_rating", A_common},
         {"first_joint_to_exceed", first_to_exceed < 0 ? Json(nullptr) : Json(model.joint_names[first_to_exceed])},
         {"A1_alone_at_rating", A1_alone < 0 ? Json(nullptr) : Json(A1_alone)}},
        {{"test", "as the common A grows, joint 1 is the first to exceed its rating"},
         {"bisection_tolerance", scale_tolerance}});
  claim("others_far_below", "the other joints stay far below the rating", others_max < kOthersFarBelow * rating,
        {{"largest_other_peak", others_max}, {"fraction_of_rating", others_max / rating}},
        {{"test", "every other peak < fraction * rating"}, {"fraction", kOthersFarBelow}});
  claim("tau3_tau6_identical", "joints 3 and 6 have identical torque curves, phase-shifted",
        m36.residual < kIdenticalCurves,
        {{"max_relative_residual", m36.residual}, {"best_shift_s", m36.delta}, {"sign", m36.sigma}},
        {{"test", "min over shift d in [0, 16) s and sign ±1 of max |tau6(t) - sign tau3(t + d)| / max |tau3| "
                  "over 32 s < residual"},
         {"residual", kIdenticalCurves}});
  claim("tau4_sinusoid_from_joint1", "joint 4's torque is a sinusoid caused by joint 1",
        sin_residual4 < kSinusoidFit && peak4_still1 < kCausedByJoint1 * std::max(r.peak[3], 1e-300),
        {{"max_relative_residual_of_sinusoid_fit", sin_residual4},
         {"peak_joint4", r.peak[3]},
         {"peak_joint4_with_joint1_still", peak4_still1}},
        {{"test", "fit c + a sin(pi B1 t) + b cos(pi B1 t) leaves < sinusoid_fit of the peak, and with joint 1 still "
                  "the peak falls below joint1_still of it"},
         {"sinusoid_fit", kSinusoidFit},
         {"joint1_still", kCausedByJoint1}});
  claim("period_8s", "joints 4 and 5 have period 8 s", period4 == 8 && period5 == 8,
        {{"period_joint4_s", period4}, {"period_joint5_s", period5}},
        {{"test", "smallest P in {1, 2, 4, 8, 16} s with max |tau(t + P) - tau(t)| / max |tau| < periodic (32 s) is 8"},
         {"periodic", kPeriodic}});
  claim("symmetric_at_6s", "the joint 4 and 5 curves are symmetric about t = 6 s",
        asym4 < kSymmetric && asym5 < kSymmetric,
        {{"relative_asymmetry_joint4", asym4}, {"relative_asymmetry_joint5", asym5}},
        {{"test", "max over u in [0, 4] s of |tau(6 + u) - tau(6 - u)| / max |tau| < symmetric"},
         {"symmetric", kSymmetric}});
  claim("com_3_6", "COMs of link bodies 3 and 6: X curves the same, Y and Z curves overlap",
        spread36.maxCoeff() < kComTogether,
        {{"mean_offset_m", {offset36.x(), offset36.y(), offset36.z()}},
         {"max_deviation_from_offset_m", {spread36.x(), spread36.y(), spread36.z()}}},
        {{"test", "in x, y and z, c6(t) - c3(t) stays within deviation of its mean"}, {"deviation_m", kComTogether}});
  // Fig. 8: "they vary crosswise in all three directions, one full period apart". Two curves cross when
  // their difference changes sign; a curve "varies" when its range exceeds kComMoves.
  const Eigen::Vector3d range2 = (c2.colwise().maxCoeff() - c2.colwise().minCoeff()).transpose();
  const Eigen::Vector3d range5 = (c5.colwise().maxCoeff() - c5.colwise().minCoeff()).transpose();
  const Eigen::MatrixXd d25 = c5 - c2;
  const Eigen::Vector3d d25_max = d25.colwise().maxCoeff().transpose(), d25_min = d25.colwise().minCoeff().transpose();
  const bool crosses_3d = crossInAllDirections(c2, c5);
  // "one full period apart": c5(t) against c2(t + P), P = 2/B_2, up to a constant offset
  double period_apart = std::numeric_limits<double>::quiet_NaN();
  if (traj.B[1] > 0) {
    const Eigen::Index shift = std::lround(2.0 / traj.B[1] / 0.01);
    if (shift < K) {
      const Eigen::MatrixXd dd = c5.topRows(K - shift) - c2.bottomRows(K - shift);
      const Eigen::RowVector3d mean = dd.colwise().mean();
      period_apart = (dd.rowwise() - mean).cwiseAbs().maxCoeff();
    }
  }
  claim("com_2_5", "COMs of link bodies 2 and 5 vary crosswise in all three directions, one full period apart",
        crosses_3d,
        {{"range_body2_m", {range2.x(), range2.y(), range2.z()}},
         {"range_body5_m", {range5.x(), range5.y(), range5.z()}},
         {"difference_c5_minus_c2_min_m", {d25_min.x(), d25_min.y(), d25_min.z()}},
         {"difference_c5_minus_c2_max_m", {d25_max.x(), d25_max.y(), d25_max.z()}},
         {"max_deviation_c5_t_from_c2_t_plus_period_m", std::isnan(period_apart) ? Json(nullptr) : Json(period_apart)}},
        {{"test", "in each of x, y, z both curves vary by more than cross_m and c5 - c2 takes both signs beyond cross_m"},
         {"cross_m", kComMoves}});
  claim("mass_matrix_spd", "M(q) is symmetric positive definite (the printed example has -0.1152 on its diagonal)",
        min_eig > 0, {{"min_eigenvalue_along_trajectory", min_eig}},
        {{"test", "smallest eigenvalue of M(q) at every 10th instant > 0"}});
  j["files"] = {"trajectory.csv", "torques.csv", "com.csv", "fig7_end_joints.svg", "fig8_com_bodies_2_5.svg",
                "fig9_com_bodies_3_6.svg", "fig10_torques.svg", "fig11_torques.svg", "peak_vs_A.svg"};
  j["out"] = out;
  return j;
}

/// Claims tau3_tau6_identical or com_3_6 of runExample() (the same computation): a reading that reproduces
/// neither reaches at most 9 of the 11 claims. Also claim com_2_5, into `com25`.
bool tau36OrCom36(const KinematicTree& tree, const dynamics::Model& model, const PaperArgs& p, const Eigen::VectorXd& B,
                  bool& com25) {
  dynamics::Data data(model);
  const dynamics::SinusoidTrajectory traj = paperTrajectory(p, B);
  const dynamics::JointTrajectory s = dynamics::sample(traj);
  KinematicsData kin(tree);
  const int b2 = model.body_of_module[1], b3 = model.body_of_module[2], b5 = model.body_of_module[4],
            b6 = model.body_of_module[5];
  Eigen::MatrixXd c2(s.samples(), 3), c3(s.samples(), 3), c5(s.samples(), 3), c6(s.samples(), 3);
  for (int k = 0; k < s.samples(); ++k) {
    forwardKinematics(tree, kin, s.q.row(k).transpose());
    c2.row(k) = kin.p_world_com[b2].transpose();
    c3.row(k) = kin.p_world_com[b3].transpose();
    c5.row(k) = kin.p_world_com[b5].transpose();
    c6.row(k) = kin.p_world_com[b6].transpose();
  }
  com25 = crossInAllDirections(c2, c5);
  if (offsetAndSpread(c3, c6).second.maxCoeff() < kComTogether) return true;
  const Eigen::MatrixXd tau_long = longTorques(model, data, traj, dynamics::kStandardGravity);
  // bestShift(...).residual < kIdenticalCurves, stopping each shift as soon as it reaches the threshold
  const Eigen::VectorXd x = tau_long.col(2), y = tau_long.col(5);
  const double scale = sizeOf(x);
  for (Eigen::Index d = 0; d < 1600; ++d)
    for (int sigma : {1, -1})
      if (shiftResidual(x, y, d, sigma, kIdenticalCurves, scale) < kIdenticalCurves) return true;
  return false;
}

/// One reading of the docks: face index and N of every connection (assembly-file order).
std::string describeDocks(const Assembly& a) {
  std::string out;
  for (const Connection& c : a.connections) {
    if (!out.empty()) out += ", ";
    out += a.ids[c.active] + "->" + a.ids[c.passive] + "." + a.spec->faces[c.face].name + " N" +
           std::to_string(c.orientation);
  }
  return out;
}

/// Every passive face and orientation of the docks `vary` (0-based connection indices; the others as in the
/// file), keeping which module docks onto which: builds each reading, drops those finalizeAssembly rejects
/// (two docks on one face, two modules in one lattice cell), and scores the claims of each valid one.
Json scoreReadings(const Assembly& a, const PaperArgs& p, const Eigen::VectorXd& B, const std::vector<int>& vary,
                   bool full) {
  struct Mode {
    int face, orientation;
  };
  std::vector<Mode> modes;
  for (int f = 0; f < static_cast<int>(a.spec->faces.size()); ++f)
    if (a.spec->faces[f].role == FaceRole::Passive)
      for (int n : a.spec->faces[f].orientations) modes.push_back({f, n});
  long total = 1;
  for (std::size_t i = 0; i < vary.size(); ++i) total *= static_cast<long>(modes.size());
  const int nclaims = 11;
  std::vector<long> histogram(nclaims + 1, 0);
  std::map<std::string, long> per_claim;
  struct Row {
    int score;
    std::vector<Connection> connections;
  };
  std::vector<Row> rows;
  long valid = 0, misses_both = 0, com25_count = 0;
  for (long n = 0; n < total; ++n) {
    Assembly b = a;
    long code = n;
    for (int d : vary) {
      const Mode& m = modes[code % static_cast<long>(modes.size())];
      code /= static_cast<long>(modes.size());
      b.connections[d].face = m.face;
      b.connections[d].orientation = m.orientation;
    }
    b.tree_connections.clear();
    b.loop_connections.clear();
    b.T_base_module0.clear();
    b.cells.clear();
    try {
      finalizeAssembly(b);
    } catch (const InputError&) {
      continue;
    }
    ++valid;
    const KinematicTree tree = buildKinematicTree(b);
    const dynamics::Model model = dynamics::buildModel(tree);
    bool com25 = false;
    const bool scored = full || tau36OrCom36(tree, model, p, B, com25);
    if (com25) ++com25_count;  // without --full the check runs for every valid reading
    if (!scored) {
      ++misses_both;  // at most 9 of the 11 claims
      continue;
    }
    const Json j = runExample(tree, model, p, B, "", true, 1e-4);
    Row row{0, b.connections};
    for (const auto& c : j["claims"])
      if (c["verdict"] == "reproduced") {
        ++row.score;
        ++per_claim[c["id"].get<std::string>()];
      }
    ++histogram[row.score];
    rows.push_back(std::move(row));
  }
  std::stable_sort(rows.begin(), rows.end(), [](const Row& x, const Row& y) { return x.score > y.score; });
  Json out;
  out["varied_docks"] = Json::array();
  for (int d : vary) out["varied_docks"].push_back(a.describe(a.connections[d]));
  out["readings"] = total;
  out["valid"] = valid;
  out["scored"] = valid - misses_both;
  out["missing_tau3_tau6_and_com_3_6"] = full ? Json(nullptr) : Json(misses_both);
  // Claim com_2_5 is cheap (kinematics only): checked for every valid reading, scored or not.
  out["com_2_5_in_valid_readings"] =
      full ? Json(per_claim.count("com_2_5") ? per_claim.at("com_2_5") : 0L) : Json(com25_count);
  out["B"] = vectorJson(B);
  out["A"] = p.A;
  out["histogram"] = Json::object();
  for (int k = nclaims; k >= 0; --k)
    if (histogram[k] > 0) out["histogram"][std::to_string(k)] = histogram[k];
  out["per_claim"] = per_claim;
  // The best readings, re-scored at the full bisection tolerance of `m2r paper` (the scan bisects to 1e-4).
  out["best"] = Json::array();
  const int best = rows.empty() ? 0 : rows.front().score;
  for (const Row& row : rows) {
    if (row.score < best - 1 || out["best"].size() >= 200) break;
    Assembly b = a;
    b.connections = row.connections;
    b.tree_connections.clear();
    b.loop_connections.clear();
    b.T_base_module0.clear();
    b.cells.clear();
    finalizeAssembly(b);
    const KinematicTree tree = buildKinematicTree(b);
    const Json j = runExample(tree, dynamics::buildModel(tree), p, B, "", true, 1e-6);
    int score = 0;
    Json missed = Json::array();
    for (const auto& c : j["claims"]) (c["verdict"] == "reproduced") ? void(++score) : missed.push_back(c["id"]);
    out["best"].push_back({{"claims", score}, {"claims_in_scan", row.score}, {"docks", describeDocks(b)},
                           {"missed", missed}, {"peak", j["peak"]}});
  }
  return out;
}

}  // namespace

void addPaperCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("paper", "Reproduce the paper's two-branch example (Section 4): CSV, plots, claims");
  auto args = std::make_shared<PaperArgs>();
  sub->add_option("--assembly", args->assembly,
                  "The two-branch robot (default: examples/assemblies/two-branch.yaml as compiled into m2r, so the "
                  "command runs from any folder)");
  sub->add_option("--A", args->A, "The common range coefficient A, |A| <= 1 (default 0.1, the paper's value)")
      ->check(finiteNumber());
  sub->add_option("--B", args->B, "Speed coefficients B_1..B_6 [1/s] (default 0.25,0.25,0.25,0,0.25,0.25; our reading)");
  sub->add_option("--out", args->out, "Folder for the CSVs and plots (default out/paper)");
  auto* scan_flag = sub->add_flag("--scan", args->scan,
                "Instead: evaluate the claims for every B_1, B_2 = B_5, B_3 = B_6 in {1, 1/2, 1/4, 1/8} (no files)");
  auto* readings_flag = sub->add_flag("--readings", args->readings,
                "Instead: score the claims for every passive face and orientation of the assembly's docks (no files)");
  auto vary = std::make_shared<std::string>("");
  sub->add_option("--vary", *vary,
                  "With --readings: the docks to vary, 1-based in file order, e.g. 4,5 (default: all of them)")
      ->needs(readings_flag);
  auto full = std::make_shared<bool>(false);
  sub->add_flag("--full", *full,
                "With --readings: score all 11 claims of every reading (default: only of those that reproduce "
                "tau3_tau6_identical or com_3_6; the others reach at most 9)")
      ->needs(readings_flag);
  readings_flag->excludes(scan_flag);
  sub->add_flag("--json", args->json, "Print the claims and numbers as JSON");
  sub->callback([args, vary, full, &exit_code] {
    const PaperArgs& p = *args;
    if (!p.scan && !p.readings)
      checkOutputFolder(p.out, "--out",
                        {"trajectory.csv", "torques.csv", "com.csv", "fig7_end_joints.svg", "fig8_com_bodies_2_5.svg",
                         "fig9_com_bodies_3_6.svg", "fig10_torques.svg", "fig11_torques.svg", "peak_vs_A.svg"});
    const Assembly a =
        p.assembly == kBuiltinAssembly ? parseAssembly(kPaperExampleYaml, kBuiltinAssembly) : loadAssembly(p.assembly);
    if (a.size() != 6)
      throw InputError(p.assembly, 0, "the paper's example has 6 modules, this assembly has " + std::to_string(a.size()));
    if (!(std::abs(p.A) <= 1)) throw InputError("--A: expected |A| <= 1, got " + formatNumber(p.A));
    const KinematicTree tree = buildKinematicTree(a);
    const dynamics::Model model = dynamics::buildModel(tree);
    // The paper's example is a tree held by its base: the tree's RNEA on a ring's spanning tree would
    // silently ignore the closing dock.
    dynamics::requireTree(model, "m2r paper (the paper's base-held example)");
    if (p.readings) {
      std::vector<int> docks;
      if (vary->empty()) {
        for (int d = 0; d < static_cast<int>(a.connections.size()); ++d) docks.push_back(d);
      } else {
        const Eigen::VectorXd v = parseVector(*vary, "--vary", -1);
        for (double x : v) {
          const int d = static_cast<int>(x);
          if (d != x || d < 1 || d > static_cast<int>(a.connections.size()) ||
              std::find(docks.begin(), docks.end(), d - 1) != docks.end())
            throw InputError("--vary: expected distinct dock numbers 1.." + std::to_string(a.connections.size()) +
                             ", got " + *vary);
          docks.push_back(d - 1);
        }
      }
      const Json r = scoreReadings(a, p, parseVector(p.B, "--B", 6), docks, *full);
      if (p.json) {
        printJson(r);
      } else {
        std::cout << "readings of the docks (" << r["varied_docks"].size() << " varied): " << r["readings"].get<long>()
                  << ", valid " << r["valid"].get<long>() << ", all 11 claims scored for " << r["scored"].get<long>();
        if (!r["missing_tau3_tau6_and_com_3_6"].is_null())
          std::cout << " (the other " << r["missing_tau3_tau6_and_com_3_6"].get<long>()
                    << " reproduce neither tau3_tau6_identical nor com_3_6: at most 9 claims)";
        std::cout << "\n";
        std::cout << "valid readings reproducing com_2_5: " << r["com_2_5_in_valid_readings"].get<long>() << "\n";
        std::cout << "claims reproduced -> readings:";
        for (const auto& [k, v] : r["histogram"].items()) std::cout << " " << k << ": " << v.get<long>() << ";";
        std::cout << "\nreadings reproducing each claim:";
        for (const auto& [k, v] : r["per_claim"].items()) std::cout << " " << k << " " << v.get<long>() << ";";
        std::cout << "\nbest readings:\n";
        for (const auto& row : r["best"])
          std::cout << "  " << row["claims"].get<int>() << " claims  " << row["docks"].get<std::string>()
                    << "  missed: " << row["missed"].dump() << "\n";
      }
      exit_code = 0;
      return;
    }
    if (p.scan) {
      // Every B_1, B_2 = B_5, B_3 = B_6 in {1, 1/2, 1/4, 1/8}: which claims each reading reproduces.
      Json rows = Json::array();
      for (double b1 : {1.0, 0.5, 0.25, 0.125})
        for (double b2 : {1.0, 0.5, 0.25, 0.125})
          for (double b3 : {1.0, 0.5, 0.25, 0.125}) {
            const Eigen::VectorXd B = (Eigen::VectorXd(6) << b1, b2, b3, 0, b2, b3).finished();
            const Json j = runExample(tree, model, p, B, "");
            Json row = {{"B", vectorJson(B)}, {"reproduced", 0}, {"claims", Json::object()}};
            for (const auto& c : j["claims"]) {
              row["claims"][c["id"].get<std::string>()] = c["verdict"];
              if (c["verdict"] == "reproduced") row["reproduced"] = row["reproduced"].get<int>() + 1;
            }
            rows.push_back(row);
          }
      if (p.json) {
        printJson(rows);
      } else {
        for (const auto& row : rows) {
          std::cout << "B = " << row["B"].dump() << "  reproduced " << row["reproduced"].get<int>() << ":";
          for (const auto& [id, v] : row["claims"].items())
            if (v == "reproduced") std::cout << " " << id;
          std::cout << "\n";
        }
      }
      exit_code = 0;
      return;
    }
    const std::string d = p.out;
    const Json j = runExample(tree, model, p, parseVector(p.B, "--B", 6), d);
    const int K = j["samples"].get<int>();
    if (p.json) {
      printJson(j);
    } else {
      std::cout << "paper example: " << a.name << ", A = " << p.A << ", B = " << p.B << ", " << K << " instants\n"
                << std::setprecision(4);
      for (const auto& c : j["claims"])
        std::cout << "  [" << c["verdict"].get<std::string>() << "] " << c["claim"].get<std::string>() << ": "
                  << c["numbers"].dump() << "\n";
      std::cout << "files in " << d << "/\n";
    }
    exit_code = 0;
  });
}

}  // namespace m2r::cli
