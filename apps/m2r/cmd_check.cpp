// m2r check FILE [--q ..] [--A a1,.. --B b1,.. --t-end 10 --dt 0.01 | --trajectory FILE.csv]
//                [--support floor|base] [--quasi-static] [--gravity gx,gy,gz] [--plot DIR] [--json]
// Torque feasibility against the motor ratings: static holding at --q, the paper's sinusoids
// q_i = (pi/2) A_i sin(B_i pi t), or a CSV trajectory. Held by the base module fixed to the world
// (--support base, docs/dynamics.md) or resting on the floor (--support floor, the default unless the file
// says `support: base`; the contact statics LP of docs/statics.md). Exit 0 whatever the verdict.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

#include "cli_common.hpp"
#include "dynamics_cli.hpp"
#include "check_support.hpp"
#include "floor_cli.hpp"
#include "m2r/dynamics/constrained_dynamics.hpp"
#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/feasibility.hpp"
#include "m2r/report/svg_plot.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

namespace {

struct CheckArgs {
  AssemblyArgs assembly;
  StateArgs state;
  std::string A, B, trajectory, plot_dir, support;
  double t_end = 10, dt = 0.01;
  bool json = false;
  bool quasi_static = false;
};

// The paper's sinusoid of --A, --B, --t-end, --dt, with `instants` samples: |A_i| <= 1 (within ±90°) and
// at most kMaxTrajectoryValues values per series.
dynamics::SinusoidTrajectory parseSinusoid(const CheckArgs& c, const dynamics::Model& model, double instants) {
  dynamics::SinusoidTrajectory sin;
  sin.A = parseVector(c.A, "--A", model.nq);
  sin.B = parseVector(c.B, "--B", model.nq);
  for (int i = 0; i < model.nq; ++i)
    if (std::abs(sin.A[i]) > 1 + 1e-12)
      throw InputError("--A: |A| = " + formatNumber(std::abs(sin.A[i])) + " for module '" + model.joint_names[i] +
                       "' drives it beyond +-90 deg (expected |A_i| <= 1)");
  sin.t_end = c.t_end;
  sin.dt = c.dt;
  if (instants * model.nq > static_cast<double>(dynamics::kMaxTrajectoryValues))
    throw InputError("--t-end, --dt: " + formatNumber(instants) + " instants of " + std::to_string(model.nq) +
                     " joints make more than the limit of " + std::to_string(dynamics::kMaxTrajectoryValues) +
                     " values per series (raise --dt or lower --t-end)");
  return sin;
}

// The "speed:" line when a joint exceeds its speed limit, and the "first:" line of the first violation.
void printSpeedAndFirstViolation(const dynamics::Model& model, const dynamics::FeasibilityResult& r) {
  if (!r.within_speed_limit) printSpeedExcess(std::cout, model, r.speed_peak, r.speed_limit);
  if (r.first_violation.joint >= 0)
    std::cout << "first:    " << model.joint_names[r.first_violation.joint] << " exceeds its rating at t = "
              << r.first_violation.t << " s (tau = " << r.first_violation.tau << " N m)\n";
}

Json instantJson(const dynamics::Model& model, const dynamics::JointInstant& w) {
  if (w.joint < 0) return nullptr;
  return Json{{"joint", model.joint_names[w.joint]}, {"t", w.t}, {"tau", w.tau}};
}

// The JSON keys of a check held by its base, in their documented order, through "support".
Json baseCheckJson(const dynamics::Model& model, const dynamics::FeasibilityResult& r, const std::string& mode) {
  Json j;
  j["feasible"] = r.feasible;
  j["rating"] = vectorJson(r.rating);
  j["peak"] = vectorJson(r.peak);
  j["margin"] = vectorJson(r.margin);
  j["worst"] = instantJson(model, r.worst);
  j["max_scale"] = r.max_scale;
  j["scale_limit"] = r.scale_limit;
  j["first_violation"] = instantJson(model, r.first_violation);
  j["mode"] = mode;
  j["samples"] = r.t.size();
  j["speed"] = {{"limit", vectorJson(r.speed_limit)}, {"peak", vectorJson(r.speed_peak)},
                {"within_limit", r.within_speed_limit}};
  j["support"] = "base";
  return j;
}

void writePlots(const std::string& dir, const dynamics::Model& model, const dynamics::FeasibilityResult& r,
                const dynamics::JointTrajectory* traj, const std::string& title) {
  writeFileAtomic(dir + "/torques.csv", timeSeriesCsv(torqueCsvHeader(model), r.t, {&r.tau}, 17));
  if (!traj) {  // static holding: one bar per joint against the rating
    report::BarChart chart;
    chart.title = title + ": static holding torques";
    chart.x_label = "module";
    chart.y.label = "|torque| [N·m]";
    chart.categories = model.joint_names;
    report::BarSeries peak{"|tau|", {}, ""}, rating{"rating", {}, "#888888"};
    for (int m = 0; m < model.nq; ++m) {
      peak.values.push_back(r.peak[m]);
      rating.values.push_back(r.rating[m]);
    }
    chart.series = {peak, rating};
    chart.value_labels = true;
    writeFileAtomic(dir + "/torques.svg", report::drawBarChart(chart));
    return;
  }
  report::LinePlot torques;
  torques.title = title + ": joint torques";
  torques.x.label = "t [s]";
  torques.y.label = "torque [N·m]";
  report::LinePlot angles;
  angles.title = title + ": joint angles";
  angles.x.label = "t [s]";
  angles.y.label = "alpha [rad]";
  for (int m = 0; m < model.nq; ++m) {
    report::PlotSeries ts, qs;
    ts.name = qs.name = model.joint_names[m];
    ts.x = qs.x = r.t;
    for (size_t k = 0; k < r.t.size(); ++k) {
      ts.y.push_back(r.tau(static_cast<Eigen::Index>(k), m));
      qs.y.push_back(traj->q(static_cast<Eigen::Index>(k), m));
    }
    torques.series.push_back(ts);
    angles.series.push_back(qs);
  }
  const double rating = r.rating.maxCoeff();
  if (r.peak.maxCoeff() > 0.5 * rating) {  // show the rating when it is in view
    torques.y_references.push_back({rating, "+rating", "#cc0000"});
    torques.y_references.push_back({-rating, "-rating", "#cc0000"});
  }
  writeFileAtomic(dir + "/torques.svg", report::drawLinePlot(torques));
  writeFileAtomic(dir + "/joints.svg", report::drawLinePlot(angles));
}

}  // namespace

void addCheckCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand(
      "check", "Torque feasibility: static holding at --q, sinusoids (--A, --B) or a CSV trajectory, against ratings");
  auto args = std::make_shared<CheckArgs>();
  addAssemblyArgs(sub, args->assembly);
  addStateArgs(sub, args->state, false);
  sub->add_option("--A", args->A, "Range coefficients A_i (|A_i| <= 1), module order: q_i = (pi/2) A_i sin(B_i pi t)");
  sub->add_option("--B", args->B, "Speed coefficients B_i [1/s], module order (period 2/B_i s)");
  sub->add_option("--t-end", args->t_end, "End of the time grid [s] (default 10)")->check(finiteNumber());
  sub->add_option("--dt", args->dt, "Grid step [s] (default 0.01)")->check(finiteNumber());
  sub->add_option("--trajectory", args->trajectory,
                  "CSV of t, q_1..q_n, qd_1..qd_n, qdd_1..qdd_n (module order, SI units), one row per instant");
  CLI::Option* plot = sub->add_option("--plot", args->plot_dir, "Write torques.csv, torques.svg (and joints.svg) into this folder");
  addSupportArg(sub, args->support,
                "floor: resting on the floor z = 0, contact forces solved by LP (default, unless the file says "
                "support: base); base: the base module's U_a fixed to the world (docs/statics.md)");
  CLI::Option* quasi = sub->add_flag(
      "--quasi-static", args->quasi_static,
      "On the floor along a trajectory: leave out the motion's inertial terms (qd, qdd), statics at every instant");
  sub->add_flag("--json", args->json,
                "Print JSON: {feasible, rating, peak, margin, worst, max_scale, scale_limit, first_violation, mode, "
                "samples, speed, support, load_ratio} and on the floor {dynamic, status, stable, binding_joint, t, "
                "tau, stability, contacts, loop_wrenches, residual, unstable_instants, no_equilibrium_instants, "
                "first_infeasible}; a loop held by its base adds {binding_joint, t, tau, loop_wrenches, loop_rank, "
                "mobility, qdd_correction}");
  sub->callback([args, &exit_code, plot, quasi] {
    const CheckArgs& c = *args;
    if (plot->count() > 0) checkOutputFolder(c.plot_dir, "--plot", {"torques.csv", "torques.svg", "joints.svg"});
    const bool sinus = !c.A.empty() || !c.B.empty();
    if (sinus && !c.trajectory.empty())
      throw InputError("--trajectory: give either --A/--B (sinusoids) or --trajectory (a CSV), not both");
    if (sinus && (c.A.empty() || c.B.empty()))
      throw InputError(std::string(c.A.empty() ? "--A" : "--B") + ": sinusoids need both --A and --B");
    if ((sinus || !c.trajectory.empty()) && !c.state.q.empty())
      throw InputError("--q: applies to static holding only (no --A/--B, no --trajectory)");
    if (sinus && !(c.dt > 0 && std::isfinite(c.dt)))
      throw InputError("--dt: expected a positive finite step [s], got " + formatNumber(c.dt));
    if (sinus && !(c.t_end >= c.dt && std::isfinite(c.t_end)))
      throw InputError("--t-end: expected a finite end time >= --dt [s], got " + formatNumber(c.t_end));
    // The grid's size in double first: t_end / dt may exceed every integer type.
    const double instants = sinus ? std::round(c.t_end / c.dt) + 1 : 0;
    if (instants > static_cast<double>(dynamics::kMaxTrajectorySamples))
      throw InputError("--t-end, --dt: " + formatNumber(c.t_end) + " s in steps of " + formatNumber(c.dt) + " s make " +
                       formatNumber(instants) + " instants, more than the limit of " +
                       std::to_string(dynamics::kMaxTrajectorySamples) + " (raise --dt or lower --t-end)");

    const Assembly a = loadAssemblyArg(c.assembly);
    const bool floor = resolveSupport(c.support, a) == AssemblySupport::Floor;
    const std::string support_source = c.support.empty() ? "the file's support: base" : "--support base";
    if (quasi->count() > 0 && !floor)
      throw InputError("--quasi-static: applies to --support floor only (the base-held check of " + support_source +
                       " always includes the motion's inertial terms)");
    if (quasi->count() > 0 && !sinus && c.trajectory.empty())
      throw InputError("--quasi-static: applies along a trajectory (--A/--B or --trajectory); static holding is static");
    if (floor || !a.isTree()) {  // the floor's LP, or a loop held by its base: both take loops
      const dynamics::Model model = buildFloorModel(a);
      const DynamicsState s = parseState(c.state, model);
      dynamics::ContactStaticsRequest req;
      req.gravity = s.gravity;
      dynamics::JointTrajectory traj;
      std::string mode = "static";
      if (sinus) {
        const dynamics::SinusoidTrajectory sin = parseSinusoid(c, model, instants);
        traj = dynamics::sample(sin);
        mode = "sinusoid";
      } else if (!c.trajectory.empty()) {
        traj = dynamics::loadTrajectoryCsv(c.trajectory, model.nq);
        mode = "trajectory";
      }
      const bool series = mode != "static";
      const std::string flag = sinus ? "--A, --B" : series ? "--trajectory " + messageValue(c.trajectory) : "--q";
      if (series) {
        for (Eigen::Index k = 0; k < traj.q.rows(); ++k)
          requireClosedLoops(model, traj.q.row(k).transpose(), flag,
                             "at t = " + formatNumber(traj.t[static_cast<size_t>(k)]) + " s");
      } else {
        requireClosedLoops(model, s.q, "--q", "");
      }
      const bool dynamic = series && !c.quasi_static;
      const std::string cause = overflowInputs(a, {{flag, sinus || series || !c.state.q.empty()},
                                                   {"--gravity", !c.state.gravity.empty()}});
      {
        // Inputs beyond double precision first, as --support base finds them: the joint torques of the
        // spanning tree held by its base (what the floor LP starts from) must be finite, and so must the
        // weight the floor carries.
        dynamics::JointTrajectory at = traj;
        if (!series) {
          at.t = {0};
          at.q = s.q.transpose();
          at.qd = at.qdd = Eigen::MatrixXd::Zero(1, model.nq);
        } else if (!dynamic) {
          at.qd.setZero();
          at.qdd.setZero();
        }
        dynamics::Data tree_data(model);
        requireFinite(dynamics::torqueSeries(model, tree_data, at, s.gravity), "the joint torque tau(t)", model, cause);
        if (!std::isfinite(model.totalMass() * s.gravity.norm()))
          throw InputError("the weight on the floor overflowed: " + formatNumber(model.totalMass()) + " kg under " +
                           formatNumber(s.gravity.norm()) + " m/s^2, beyond double precision (inputs: " + cause + ")");
      }
      if (!floor) {
        const LoopBaseCheck l = checkLoopOnBase(model, series ? &traj : nullptr, s.q, s.gravity);
        const dynamics::FeasibilityResult& r = l.r;
        requireFinite(r.tau, "the joint torque tau(t)", model, cause);
        if (!c.plot_dir.empty()) writePlots(c.plot_dir, model, r, series ? &traj : nullptr, a.name);
        Json loops = Json::array();
        for (size_t k = 0; k < model.loops.size(); ++k)
          loops.push_back({{"dock", a.describe(a.connections[static_cast<size_t>(model.loops[k].connection)])},
                           {"wrench", vectorJson(l.worst.lambda.segment(static_cast<Eigen::Index>(6 * k), 6))}});
        if (c.json) {
          Json j = baseCheckJson(model, r, mode);
          j["max_scale"] = nullptr;  // the amplitude-scale search is the tree's
          j["scale_limit"] = nullptr;
          j["load_ratio"] = l.load_ratio;
          j["binding_joint"] = l.worst.binding_joint >= 0 ? Json(model.joint_names[l.worst.binding_joint]) : Json(nullptr);
          j["t"] = l.worst_t;
          j["tau"] = vectorJson(l.worst.tau);
          j["loop_wrenches"] = loops;
          j["loop_rank"] = l.rank;
          j["mobility"] = l.mobility;
          j["qdd_correction"] = l.qdd_correction;
          printJson(j);
        } else {
          std::cout << "assembly: " << a.name << " (" << model.nq << " joints, loop)\n"
                    << "support:  base (U_a of the base module fixed to the world at base_pose; the loop's closing "
                       "dock by constrained inverse dynamics, docs/statics.md)\n"
                    << "mode:     " << mode << " (" << r.t.size() << " instant" << (r.t.size() == 1 ? "" : "s") << ")\n"
                    << std::setprecision(6) << "loop:     rank " << l.rank << " of G, mobility " << l.mobility
                    << "; the least-loaded torques among all that hold it (LP)\n"
                    << "load ratio s* = " << l.load_ratio << " at t = " << l.worst_t << " s (binding joint "
                    << (l.worst.binding_joint >= 0 ? model.joint_names[l.worst.binding_joint] : std::string("none")) << ")\n";
          printJointTable(std::cout, model, {{"rating [N m]", r.rating}, {"peak [N m]", r.peak}, {"margin [N m]", r.margin}});
          printSpeedAndFirstViolation(model, r);
          std::cout << "verdict:  " << (r.feasible ? "feasible" : "NOT feasible") << " (torque against the ratings)\n";
          if (!c.plot_dir.empty()) std::cout << "plots:    " << c.plot_dir << "/torques.svg\n";
        }
        exit_code = 0;
        return;
      }
      const FloorCheck f = checkOnFloor(model, series ? &traj : nullptr, s.q, dynamic, req);
      if (!f.finite)
        throw InputError("the contact forces or joint torques on the floor overflowed: the LP's solution is not finite "
                         "(inputs: " + cause + "; expected inputs of physical size)");
      if (!c.plot_dir.empty()) {
        dynamics::JointTrajectory kept;
        const dynamics::FeasibilityResult r = plotSeries(f, series ? &traj : nullptr, kept);
        writePlots(c.plot_dir, model, r, series ? &kept : nullptr, a.name);
      }
      if (c.json) {
        printJson(floorJson(model, f, mode, dynamic));
      } else {
        printFloor(std::cout, model, f, mode, dynamic);
        if (!c.plot_dir.empty()) std::cout << "plots:    " << c.plot_dir << "/torques.svg\n";
      }
      exit_code = 0;
      return;
    }

    const dynamics::Model model = buildDynamicsModel(a);
    const DynamicsState s = parseState(c.state, model);
    dynamics::Data data(model);
    dynamics::FeasibilityRequest req;
    req.gravity = s.gravity;
    dynamics::FeasibilityResult r;
    std::string mode;
    dynamics::JointTrajectory traj;
    if (sinus) {
      const dynamics::SinusoidTrajectory sin = parseSinusoid(c, model, instants);
      r = dynamics::checkSinusoid(model, data, sin, req);
      traj = dynamics::sample(sin);
      mode = "sinusoid";
    } else if (!c.trajectory.empty()) {
      traj = dynamics::loadTrajectoryCsv(c.trajectory, model.nq);
      r = dynamics::checkTrajectory(model, data, traj, req);
      mode = "trajectory";
    } else {
      r = dynamics::checkStaticHolding(model, data, s.q, req);
      mode = "static";
    }
    const bool g = !c.state.gravity.empty();
    const std::string cause =
        sinus                   ? overflowInputs(a, {{"--A, --B", true}, {"--gravity", g}})
        : !c.trajectory.empty() ? overflowInputs(a, {{"--trajectory " + messageValue(c.trajectory), true}, {"--gravity", g}})
                                : overflowInputs(a, {{"--q", !c.state.q.empty()}, {"--gravity", g}});
    requireFiniteFeasibility(r, model, cause);
    if (!c.plot_dir.empty()) writePlots(c.plot_dir, model, r, mode == "static" ? nullptr : &traj, a.name);

    if (c.json) {
      Json j = baseCheckJson(model, r, mode);
      j["load_ratio"] = (r.peak.array() / r.rating.array()).maxCoeff();
      printJson(j);
    } else {
      std::cout << "assembly: " << a.name << " (" << model.nq << " joints)\n"
                << "support:  base (U_a of the base module fixed to the world at base_pose, docs/dynamics.md)\n"
                << "mode:     " << mode << " (" << r.t.size() << " instant" << (r.t.size() == 1 ? "" : "s") << ")\n"
                << std::setprecision(6);
      printJointTable(std::cout, model, {{"rating [N m]", r.rating}, {"peak [N m]", r.peak}, {"margin [N m]", r.margin}});
      std::cout << "verdict:  " << (r.feasible ? "feasible" : "NOT feasible") << " (torque against the ratings)\n";
      printSpeedAndFirstViolation(model, r);
      std::cout << "worst:    " << model.joint_names[r.worst.joint] << " at t = " << r.worst.t << " s, tau = " << r.worst.tau
                << " N m\n"
                << "max scale " << r.max_scale << " (of " << r.scale_limit << " allowed by the joint limits)\n";
      if (!c.plot_dir.empty()) std::cout << "plots:    " << c.plot_dir << "/torques.svg\n";
    }
    exit_code = 0;
  });
}

}  // namespace m2r::cli
