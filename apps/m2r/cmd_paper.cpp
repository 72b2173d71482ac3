// m2r paper [--assembly FILE] [--A 0.1] [--B b1,..,b6] [--out DIR] [--json]
// Reproduces the paper's Section 4 example (SUMMARY §9) on the two-branch robot: t in [0, 10] s, step
// 0.01 s, q_4 = 0, q_i = (pi/2) A sin(B_i pi t) with branch 2 (m5, m6) moving opposite to branch 1 (m2, m3).
// Writes CSVs and SVG plots like Fig. 7-11 into DIR and checks each claim of §9 with numbers
// (docs/paper-reproduction.md explains the readings).
#include <cmath>
#include <iomanip>
#include <iostream>

#include <Eigen/Eigenvalues>

#include "cli_common.hpp"
#include "dynamics_cli.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/feasibility.hpp"
#include "m2r/report/svg_plot.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/forward_kinematics.hpp"

namespace m2r::cli {

namespace {

struct PaperArgs {
  std::string assembly = "examples/assemblies/two-branch.yaml";
  std::string out = "out/paper";
  double A = 0.1;
  std::string B = "0.25,0.25,0.25,0,0.25,0.25";
  bool json = false;
  bool scan = false;
};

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

/// max_t |y(t + shift) - sigma y'(t)| / max |y|, over the samples where both exist (shift in samples).
double shiftResidual(const Eigen::VectorXd& x, const Eigen::VectorXd& y, Eigen::Index shift, int sigma) {
  double num = 0;
  for (Eigen::Index k = 0; k + shift < x.size(); ++k) num = std::max(num, std::abs(x[k + shift] - sigma * y[k]));
  return num / std::max(x.cwiseAbs().maxCoeff(), 1e-300);
}

/// Smallest period among 1, 2, 4, 8, 16 s (the periods 2/B of B = 1/2^n) that the signal repeats with, to
/// 1e-9 of its size; 0 if none. `y` must cover at least 32 s on a 0.01 s grid.
double dyadicPeriod(const Eigen::VectorXd& y) {
  for (double P : {1.0, 2.0, 4.0, 8.0, 16.0})
    if (shiftResidual(y, y, static_cast<Eigen::Index>(std::lround(P / 0.01)), 1) < 1e-9) return P;
  return 0;
}

/// Best match of y(t) to sigma * x(t + delta) over delta in [0, 16) s and sigma = ±1 (x, y over >= 32 s).
struct Match {
  double residual = std::numeric_limits<double>::infinity(), delta = 0;
  int sigma = 1;
};
Match bestShift(const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
  Match best;
  for (Eigen::Index d = 0; d < 1600; ++d)
    for (int sigma : {1, -1}) {
      const double r = shiftResidual(x, y, d, sigma);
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

std::string verdictWord(bool ok) { return ok ? "reproduced" : "not reproduced"; }

/// Runs the example for one B, evaluates every claim of SUMMARY §9, and writes the CSVs and plots into
/// `out` (nothing when empty).
Json runExample(const KinematicTree& tree, const dynamics::Model& model, const PaperArgs& p, const Eigen::VectorXd& B,
                const std::string& out) {
  dynamics::Data data(model);

  dynamics::SinusoidTrajectory traj;
  traj.A = p.A * kDirection;
  traj.B = B;
  traj.t_end = 10;
  traj.dt = 0.01;
  dynamics::FeasibilityRequest req;
  const dynamics::FeasibilityResult r = dynamics::checkSinusoid(model, data, traj, req);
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
  // The paper's link body i is the one joint i moves (SUMMARY §5): body_of_module[i - 1].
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
    dynamics::sinusoidPeaks(model, data, t1, 1.0, req.gravity, pk);
    return pk[0];
  };
  // which joint reaches the rating first when the common A grows
  Eigen::Index first_to_exceed = -1;
  if (r.max_scale < r.scale_limit) {
    Eigen::VectorXd pk(6);
    dynamics::sinusoidPeaks(model, data, traj, r.max_scale * (1 + 1e-5), req.gravity, pk);
    (pk - model.effort).maxCoeff(&first_to_exceed);
  }
  double A1_alone = -1;
  if (peakWithA1(1.0) >= rating) {
    double lo = 0, hi = 1;
    while (hi - lo > 1e-7) ((peakWithA1(0.5 * (lo + hi)) < rating) ? lo : hi) = 0.5 * (lo + hi);
    A1_alone = lo;
  }
  // Periods and phase shifts need more than the paper's 10 s (a period of 8 s repeats only after 16 s).
  dynamics::SinusoidTrajectory traj_long = traj;
  traj_long.t_end = 32.0;
  const Eigen::MatrixXd tau_long = dynamics::torqueSeries(model, data, dynamics::sample(traj_long), req.gravity);
  const Match m36 = bestShift(tau_long.col(2), tau_long.col(5));
  const double period4 = dyadicPeriod(tau_long.col(3)), period5 = dyadicPeriod(tau_long.col(4));
  // joint 4's torque with joint 1 still: "caused by joint 1" means it vanishes then.
  dynamics::SinusoidTrajectory still1 = traj;
  still1.A[0] = 0;
  const dynamics::FeasibilityResult r_still1 = dynamics::checkSinusoid(model, data, still1, req);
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
  const Eigen::Vector3d offset36 = (c6 - c3).colwise().mean().transpose();
  const Eigen::Vector3d spread36 =
      ((c6 - c3).rowwise() - offset36.transpose()).cwiseAbs().colwise().maxCoeff().transpose();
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
      dynamics::sinusoidPeaks(model, data, ta, 1.0, req.gravity, pk);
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
  auto claim = [&](const std::string& id, const std::string& text, const std::string& verdict, Json numbers) {
    j["claims"].push_back({{"id", id}, {"claim", text}, {"verdict", verdict}, {"numbers", numbers}});
  };
  claim("joint1_largest", "joint 1 has the largest peak torque", verdictWord(worst_joint == 0),
        {{"largest", model.joint_names[worst_joint]}, {"peak_joint1", peak1}, {"next_largest", others_max}});
  claim("joint1_below_rating", "joint 1's peak is below the rated 1.5 N·m with A = 0.1",
        verdictWord(peak1 < rating), {{"peak_joint1", peak1}, {"margin", rating - peak1}});
  claim("raising_A_exceeds", "raising A would make joint 1 exceed the rating",
        verdictWord(first_to_exceed == 0),
        {{"A_common_at_rating", A_common},
         {"first_joint_to_exceed", first_to_exceed < 0 ? Json(nullptr) : Json(model.joint_names[first_to_exceed])},
         {"A1_alone_at_rating", A1_alone < 0 ? Json(nullptr) : Json(A1_alone)}});
  claim("others_far_below", "the other joints stay far below the rating", verdictWord(others_max < 0.5 * rating),
        {{"largest_other_peak", others_max}, {"fraction_of_rating", others_max / rating}});
  claim("tau3_tau6_identical", "joints 3 and 6 have identical torque curves, phase-shifted",
        verdictWord(m36.residual < 1e-6),
        {{"max_relative_residual", m36.residual}, {"best_shift_s", m36.delta}, {"sign", m36.sigma}});
  claim("tau4_sinusoid_from_joint1", "joint 4's torque is a sinusoid caused by joint 1",
        verdictWord(sin_residual4 < 0.05 && r_still1.peak[3] < 1e-3 * std::max(r.peak[3], 1e-300)),
        {{"max_relative_residual_of_sinusoid_fit", sin_residual4},
         {"peak_joint4", r.peak[3]},
         {"peak_joint4_with_joint1_still", r_still1.peak[3]}});
  claim("period_8s", "joints 4 and 5 have period 8 s", verdictWord(period4 == 8 && period5 == 8),
        {{"period_joint4_s", period4}, {"period_joint5_s", period5}});
  claim("symmetric_at_6s", "the joint 4 and 5 curves are symmetric about t = 6 s",
        verdictWord(asym4 < 1e-6 && asym5 < 1e-6),
        {{"relative_asymmetry_joint4", asym4}, {"relative_asymmetry_joint5", asym5}});
  claim("com_3_6", "COMs of link bodies 3 and 6: X curves the same, Y and Z curves overlap",
        verdictWord(spread36.maxCoeff() < 1e-3),
        {{"mean_offset_m", {offset36.x(), offset36.y(), offset36.z()}},
         {"max_deviation_from_offset_m", {spread36.x(), spread36.y(), spread36.z()}}});
  const Eigen::Vector3d range2 = (c2.colwise().maxCoeff() - c2.colwise().minCoeff()).transpose();
  const Eigen::Vector3d range5 = (c5.colwise().maxCoeff() - c5.colwise().minCoeff()).transpose();
  // "cross each other" is not quantified in the paper; motion along every axis is the checkable part.
  const bool moves_3d = range2.minCoeff() > 1e-6 && range5.minCoeff() > 1e-6;
  claim("com_2_5", "COMs of link bodies 2 and 5 cross each other in all three directions",
        moves_3d ? "not checkable" : "not reproduced",
        {{"range_body2_m", {range2.x(), range2.y(), range2.z()}}, {"range_body5_m", {range5.x(), range5.y(), range5.z()}}});
  claim("mass_matrix_spd", "M(q) is symmetric positive definite (the printed example has -0.1152 on its diagonal)",
        verdictWord(min_eig > 0), {{"min_eigenvalue_along_trajectory", min_eig}});
  j["files"] = {"trajectory.csv", "torques.csv", "com.csv", "fig7_end_joints.svg", "fig8_com_bodies_2_5.svg",
                "fig9_com_bodies_3_6.svg", "fig10_torques.svg", "fig11_torques.svg", "peak_vs_A.svg"};
  j["out"] = out;
  return j;
}

}  // namespace

void addPaperCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("paper", "Reproduce the paper's two-branch example (Section 4): CSV, plots, claims");
  auto args = std::make_shared<PaperArgs>();
  sub->add_option("--assembly", args->assembly, "The two-branch robot (default examples/assemblies/two-branch.yaml)");
  sub->add_option("--A", args->A, "The common range coefficient A (default 0.1, the paper's value)");
  sub->add_option("--B", args->B, "Speed coefficients B_1..B_6 [1/s] (default 0.25,0.25,0.25,0,0.25,0.25; our reading)");
  sub->add_option("--out", args->out, "Folder for the CSVs and plots (default out/paper)");
  sub->add_flag("--scan", args->scan,
                "Instead: evaluate the claims for every B_1, B_2 = B_5, B_3 = B_6 in {1, 1/2, 1/4, 1/8} (no files)");
  sub->add_flag("--json", args->json, "Print the claims and numbers as JSON");
  sub->callback([args, &exit_code] {
    const PaperArgs& p = *args;
    const Assembly a = loadAssembly(p.assembly);
    if (a.size() != 6)
      throw InputError(p.assembly, 0, "the paper's example has 6 modules, this assembly has " + std::to_string(a.size()));
    if (!(std::abs(p.A) <= 1)) throw InputError("--A: expected |A| <= 1, got " + std::to_string(p.A));
    const KinematicTree tree = buildKinematicTree(a);
    const dynamics::Model model = dynamics::buildModel(tree);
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
