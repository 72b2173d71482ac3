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

Json instantJson(const dynamics::Model& model, const dynamics::JointInstant& w) {
  if (w.joint < 0) return nullptr;
  return Json{{"joint", model.joint_names[w.joint]}, {"t", w.t}, {"tau", w.tau}};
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

// ---- On the floor (docs/statics.md) -------------------------------------------------------------------

// The floor verdict at every instant, and what the report needs: the worst instant's full result, the
// LP's torques per instant (for the peaks and the plots), the counts of instants that tip or have no
// equilibrium.
struct FloorCheck {
  dynamics::ContactStaticsResult worst;  // the instant of largest s* (first on ties)
  double worst_t = 0;
  bool feasible = true;
  std::vector<double> t;
  Eigen::MatrixXd tau;        // samples x joints, N m; rows of instants without equilibrium are NaN
  std::vector<bool> equilibrium;  // per instant: the LP found admissible forces
  bool finite = true;             // every reported torque, force and load ratio is a finite number
  Eigen::VectorXd rating, peak, margin;  // peak over the instants with an equilibrium
  Eigen::VectorXd speed_limit, speed_peak;
  bool within_speed_limit = true;
  dynamics::JointInstant first_violation;  // first |tau| > rating
  int first_infeasible = -1;               // first instant that is not Feasible
  std::string first_infeasible_status;
  int unstable = 0, no_equilibrium = 0;    // instant counts
};

// The contact LP at every instant (contactDynamics, or contactStatics when quasi-static; the aggregation
// is checkTrajectoryOnFloor()'s, which keeps no per-instant torques): the worst instant is the first of
// largest s* (+inf without equilibrium). The LP's τ is one minimiser of max |τ_i| / rating_i; its joints
// other than the binding one may take other values at the same s*.
FloorCheck checkOnFloor(const dynamics::Model& model, const dynamics::JointTrajectory* traj, const Eigen::VectorXd& q,
                        bool dynamic, const dynamics::ContactStaticsRequest& req) {
  dynamics::ContactStaticsData data(model);
  FloorCheck f;
  const int n = model.nq;
  f.rating = req.rating.size() == n ? req.rating : model.effort;
  f.speed_limit = model.velocity_limit;
  f.speed_peak = Eigen::VectorXd::Zero(n);
  f.peak = Eigen::VectorXd::Zero(n);
  f.t = traj ? traj->t : std::vector<double>{0};
  if (traj)
    for (int m = 0; m < n; ++m) f.speed_peak[m] = traj->qd.col(m).cwiseAbs().maxCoeff();
  const Eigen::Index samples = static_cast<Eigen::Index>(f.t.size());
  f.tau = Eigen::MatrixXd::Constant(samples, n, std::numeric_limits<double>::quiet_NaN());
  f.equilibrium.assign(static_cast<size_t>(samples), false);
  int worst = -1;
  Eigen::VectorXd qk(n), qdk(n), qddk(n);
  for (Eigen::Index k = 0; k < samples; ++k) {
    dynamics::ContactStaticsResult rk;
    if (!traj) {
      rk = dynamics::contactStatics(model, data, q, req);
    } else {
      qk = traj->q.row(k).transpose();
      if (dynamic) {
        qdk = traj->qd.row(k).transpose();
        qddk = traj->qdd.row(k).transpose();
        rk = dynamics::contactDynamics(model, data, qk, qdk, qddk, req);
      } else {
        rk = dynamics::contactStatics(model, data, qk, req);
      }
    }
    if (!rk.stable) ++f.unstable;
    if (!rk.feasible) {
      f.feasible = false;
      if (f.first_infeasible < 0) {
        f.first_infeasible = static_cast<int>(k);
        f.first_infeasible_status = dynamics::toString(rk.status);
      }
    }
    const bool eq = hasEquilibrium(rk, n);
    if (eq) {
      f.equilibrium[static_cast<size_t>(k)] = true;
      f.tau.row(k) = rk.tau.transpose();
      f.finite = f.finite && rk.tau.allFinite() && std::isfinite(rk.load_ratio);
      for (const dynamics::ContactForce& c : rk.forces) f.finite = f.finite && c.force_world.allFinite();
      for (int m = 0; m < n; ++m) {
        const double a = std::abs(rk.tau[m]);
        f.peak[m] = std::max(f.peak[m], a);
        if (f.first_violation.joint < 0 && a > f.rating[m])
          f.first_violation = {m, f.t[static_cast<size_t>(k)], rk.tau[m]};
      }
    } else {
      ++f.no_equilibrium;
    }
    if (worst < 0 || rk.load_ratio > f.worst.load_ratio || (std::isnan(rk.load_ratio) && !std::isnan(f.worst.load_ratio))) {
      worst = static_cast<int>(k);
      f.worst_t = f.t[static_cast<size_t>(k)];
      f.worst = std::move(rk);
    }
  }
  f.margin = f.rating - f.peak;
  f.within_speed_limit = (f.speed_peak.array() <= f.speed_limit.array()).all();
  return f;
}

// The instants that have an equilibrium, as a FeasibilityResult for the plots (torques of the LP).
dynamics::FeasibilityResult plotSeries(const FloorCheck& f, const dynamics::JointTrajectory* traj,
                                       dynamics::JointTrajectory& kept) {
  dynamics::FeasibilityResult r;
  r.rating = f.rating;
  r.peak = f.peak;
  std::vector<Eigen::Index> rows;
  for (Eigen::Index k = 0; k < f.tau.rows(); ++k)
    if (f.equilibrium[static_cast<size_t>(k)]) rows.push_back(k);
  const Eigen::Index n = f.tau.cols(), m = static_cast<Eigen::Index>(rows.size());
  r.tau.resize(m, n);
  if (traj) kept.q.resize(m, n);
  for (Eigen::Index i = 0; i < m; ++i) {
    r.t.push_back(f.t[static_cast<size_t>(rows[static_cast<size_t>(i)])]);
    r.tau.row(i) = f.tau.row(rows[static_cast<size_t>(i)]);
    if (traj) kept.q.row(i) = traj->q.row(rows[static_cast<size_t>(i)]);
  }
  kept.t = r.t;
  return r;
}

std::string describeEdge(const dynamics::ContactStaticsResult& r) {
  const auto& e = r.rest.edge;
  if (e[0] < 0) return "";
  if (e[0] == e[1]) return "contact " + std::to_string(e[0]);
  return "contacts " + std::to_string(e[0]) + "-" + std::to_string(e[1]);
}

Json floorJson(const dynamics::Model& model, const FloorCheck& f, const std::string& mode, bool dynamic) {
  const KinematicTree& tree = *model.tree;
  const Assembly& a = *tree.assembly;
  const dynamics::ContactStaticsResult& w = f.worst;
  const bool eq = hasEquilibrium(w, model.nq);
  auto instant = [&](const dynamics::JointInstant& i) {
    return i.joint < 0 ? Json(nullptr) : Json{{"joint", model.joint_names[i.joint]}, {"t", i.t}, {"tau", i.tau}};
  };
  Json j;
  // The keys of --support base, with the floor's values.
  j["feasible"] = f.feasible;
  j["rating"] = vectorJson(f.rating);
  j["peak"] = vectorJson(f.peak);
  j["margin"] = vectorJson(f.margin);
  j["worst"] = eq && w.binding_joint >= 0
                   ? Json{{"joint", model.joint_names[w.binding_joint]}, {"t", f.worst_t}, {"tau", w.tau[w.binding_joint]}}
                   : Json(nullptr);
  j["max_scale"] = nullptr;  // the amplitude scale search is --support base's
  j["scale_limit"] = nullptr;
  j["first_violation"] = instant(f.first_violation);
  j["mode"] = mode;
  j["samples"] = f.t.size();
  j["speed"] = {{"limit", vectorJson(f.speed_limit)}, {"peak", vectorJson(f.speed_peak)},
                {"within_limit", f.within_speed_limit}};
  // The floor's own keys: the worst instant's (the only one for static holding).
  j["support"] = "floor";
  j["dynamic"] = dynamic;
  j["status"] = dynamics::toString(w.status);
  j["stable"] = f.unstable == 0;
  j["load_ratio"] = finiteOrNull(w.load_ratio);
  j["binding_joint"] = eq && w.binding_joint >= 0 ? Json(model.joint_names[w.binding_joint]) : Json(nullptr);
  j["t"] = f.worst_t;
  j["tau"] = eq ? vectorJson(w.tau) : Json(nullptr);
  j["stability"] = {{"status", toString(w.rest.status)},
                    {"margin", w.rest.margin},
                    {"reason", w.rest.reason},
                    {"tipping_edge", w.rest.edge},
                    {"support_polygon", w.rest.hull},
                    {"com", vec3Json(w.rest.p_world_com)}};
  Json contacts = Json::array();
  for (size_t k = 0; k < w.rest.contacts.size(); ++k) {
    Json c = floorContactJson(tree, w.rest.contacts[k]);
    c["force"] = eq && k < w.forces.size() ? vec3Json(w.forces[k].force_world) : Json(nullptr);
    contacts.push_back(c);
  }
  j["contacts"] = contacts;
  Json loops = Json::array();
  for (size_t l = 0; l < model.loops.size(); ++l)
    loops.push_back({{"dock", a.describe(a.connections[static_cast<size_t>(model.loops[l].connection)])},
                     {"wrench", eq && l < w.loop_wrenches.size() ? vectorJson(w.loop_wrenches[l]) : Json(nullptr)}});
  if (!model.loops.empty()) j["loop_wrenches"] = loops;
  j["residual"] = eq ? Json(w.residual) : Json(nullptr);
  j["unstable_instants"] = f.unstable;
  j["no_equilibrium_instants"] = f.no_equilibrium;
  j["first_infeasible"] = f.first_infeasible < 0 ? Json(nullptr)
                                                 : Json{{"t", f.t[static_cast<size_t>(f.first_infeasible)]},
                                                        {"status", f.first_infeasible_status}};
  return j;
}

void printFloor(std::ostream& os, const dynamics::Model& model, const FloorCheck& f, const std::string& mode,
                bool dynamic) {
  const KinematicTree& tree = *model.tree;
  const Assembly& a = *tree.assembly;
  const dynamics::ContactStaticsResult& w = f.worst;
  const bool eq = hasEquilibrium(w, model.nq);
  const bool series = f.t.size() > 1 || mode != "static";
  os << "assembly: " << a.name << " (" << model.nq << " joints" << (model.loops.empty() ? "" : ", loop") << ")\n"
     << "support:  floor (rests on z = 0 with the file's base attitude; contact forces by LP, docs/statics.md)\n"
     << "mode:     " << mode << (series ? (dynamic ? ", dynamic" : ", quasi-static") : "") << " (" << f.t.size()
     << " instant" << (f.t.size() == 1 ? "" : "s") << ")\n"
     << std::setprecision(6);
  if (series)
    os << "worst:    t = " << f.worst_t << " s (largest load ratio); " << f.unstable << " instant"
       << (f.unstable == 1 ? "" : "s") << " not stable, " << f.no_equilibrium << " without equilibrium\n";
  os << "stability: " << toString(w.rest.status) << ", margin " << w.rest.margin << " m";
  const std::string edge = describeEdge(w);
  if (!edge.empty()) os << (w.rest.stable ? " (nearest edge: " : " (tips about ") << edge << ")";
  os << "\n           " << w.rest.reason << "\n";
  if (eq) {
    os << "load ratio s* = " << w.load_ratio << " (max |tau| / rating, minimised over the contact forces; binding joint "
       << (w.binding_joint >= 0 ? model.joint_names[w.binding_joint] : std::string("none")) << ")\n";
    printJointTable(os, model, {{"rating [N m]", w.rating}, {"tau [N m]", w.tau}, {"margin [N m]", w.margin}});
    if (series) printJointTable(os, model, {{"peak [N m]", f.peak}, {"min margin", f.margin}});
  } else {
    os << "load ratio: none (no admissible contact forces balance the assembly)\n";
  }
  os << "contacts: " << w.rest.contacts.size() << " (force: floor on robot, world frame)\n";
  os << std::left << std::setw(4) << "#" << std::setw(6) << "body" << std::setw(10) << "frame" << std::setw(26)
     << "feature" << std::setw(34) << "point [m]" << "force [N]\n";
  for (size_t k = 0; k < w.rest.contacts.size(); ++k) {
    const Json c = floorContactJson(tree, w.rest.contacts[k]);
    const Eigen::Vector3d& p = w.rest.contacts[k].p_world;
    std::ostringstream pt, fo;
    pt << std::setprecision(5) << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
    if (eq && k < w.forces.size()) {
      const Eigen::Vector3d& F = w.forces[k].force_world;
      fo << std::setprecision(5) << "(" << F.x() << ", " << F.y() << ", " << F.z() << ")";
    } else {
      fo << "-";
    }
    os << std::left << std::setw(4) << k << std::setw(6) << w.rest.contacts[k].body << std::setw(10)
       << c["frame"].get<std::string>() << std::setw(26) << c["feature"].get<std::string>() << std::setw(34)
       << pt.str() << fo.str() << "\n";
  }
  os << std::right;
  if (!f.within_speed_limit) {
    Eigen::Index m = 0;
    (f.speed_peak.array() / f.speed_limit.array()).maxCoeff(&m);
    os << "speed:    " << model.joint_names[m] << " turns at up to " << f.speed_peak[m] << " rad/s, beyond its speed limit of "
       << f.speed_limit[m] << " rad/s\n";
  }
  if (f.first_infeasible >= 0 && series)
    os << "first:    not feasible at t = " << f.t[static_cast<size_t>(f.first_infeasible)] << " s ("
       << f.first_infeasible_status << ")\n";
  std::string why;
  if (!f.feasible) {
    why = !eq                                                         ? "no equilibrium: it cannot rest there"
          : f.unstable > 0 && !w.rest.stable                         ? "it tips: not stable on the floor"
          : f.unstable > 0                                            ? "it tips at some instant"
                                                                      : "overloaded: s* > 1";
  }
  os << "verdict:  " << (f.feasible ? "feasible (stable and s* <= 1)" : "NOT feasible (" + why + ")") << "\n";
}

// ---- A loop held by its base (constrained inverse dynamics) -----------------------------------------------

// At every instant the least-loaded torques of the actuated loop (constrainedMinMaxTorque(): among all
// τ = τ₀ − Gᵀλ the one of least max |τ_i| / rating_i), the peaks, the worst joint and instant, as the
// base-held check of a tree reports them.
struct LoopBaseCheck {
  dynamics::FeasibilityResult r;       // rating, peak, margin, worst, first_violation, speed, t, tau
  double load_ratio = 0;               // max over instants of s*
  double worst_t = 0;
  dynamics::MinMaxTorqueResult worst;  // at the instant of largest s*
  double qdd_correction = 0;           // max over instants
  int rank = 0, mobility = 0;          // of G at the first instant
};

LoopBaseCheck checkLoopOnBase(const dynamics::Model& model, const dynamics::JointTrajectory* traj,
                              const Eigen::VectorXd& q, const Eigen::Vector3d& gravity) {
  dynamics::Data data(model);
  dynamics::LoopData ld(model);
  LoopBaseCheck out;
  dynamics::FeasibilityResult& r = out.r;
  const int n = model.nq;
  r.rating = model.effort;
  r.speed_limit = model.velocity_limit;
  r.speed_peak = Eigen::VectorXd::Zero(n);
  r.peak = Eigen::VectorXd::Zero(n);
  r.t = traj ? traj->t : std::vector<double>{0};
  if (traj)
    for (int m = 0; m < n; ++m) r.speed_peak[m] = traj->qd.col(m).cwiseAbs().maxCoeff();
  const Eigen::Index samples = static_cast<Eigen::Index>(r.t.size());
  r.tau.resize(samples, n);
  Eigen::VectorXd qk = q, qdk = Eigen::VectorXd::Zero(n), qddk = Eigen::VectorXd::Zero(n);
  double worst_ratio = -1;
  for (Eigen::Index k = 0; k < samples; ++k) {
    if (traj) {
      qk = traj->q.row(k).transpose();
      qdk = traj->qd.row(k).transpose();
      qddk = traj->qdd.row(k).transpose();
    }
    if (k == 0) {
      dynamics::loopJacobian(model, ld, qk);
      out.rank = dynamics::loopRank(model, ld);
      out.mobility = ld.mobility;
    }
    dynamics::MinMaxTorqueResult m = dynamics::constrainedMinMaxTorque(model, data, ld, qk, qdk, qddk, {}, gravity);
    const double t = r.t[static_cast<size_t>(k)];
    if (m.status != dynamics::MinMaxTorqueStatus::Optimal)
      throw std::runtime_error("the constrained min-max torque LP stopped without an optimum at t = " + formatNumber(t) +
                               " s (numerical trouble of the LP solver)");
    r.tau.row(k) = m.tau.transpose();
    out.qdd_correction = std::max(out.qdd_correction, m.qdd_correction);
    for (int j = 0; j < n; ++j) {
      const double a = std::abs(m.tau[j]);
      r.peak[j] = std::max(r.peak[j], a);
      if (r.first_violation.joint < 0 && a > r.rating[j]) r.first_violation = {j, t, m.tau[j]};
      if (a / r.rating[j] > worst_ratio) {
        worst_ratio = a / r.rating[j];
        r.worst = {j, t, m.tau[j]};
      }
    }
    if (k == 0 || m.load_ratio > out.load_ratio) {
      out.load_ratio = m.load_ratio;
      out.worst_t = t;
      out.worst = std::move(m);
    }
  }
  r.margin = r.rating - r.peak;
  r.feasible = (r.peak.array() <= r.rating.array()).all();
  r.within_speed_limit = (r.speed_peak.array() <= r.speed_limit.array()).all();
  r.max_scale = r.scale_limit = std::numeric_limits<double>::quiet_NaN();  // no scale search for a loop
  return out;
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
                "first_infeasible}");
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
          Json j;
          j["feasible"] = r.feasible;
          j["rating"] = vectorJson(r.rating);
          j["peak"] = vectorJson(r.peak);
          j["margin"] = vectorJson(r.margin);
          j["worst"] = instantJson(model, r.worst);
          j["max_scale"] = nullptr;  // the amplitude-scale search is the tree's
          j["scale_limit"] = nullptr;
          j["first_violation"] = instantJson(model, r.first_violation);
          j["mode"] = mode;
          j["samples"] = r.t.size();
          j["speed"] = {{"limit", vectorJson(r.speed_limit)}, {"peak", vectorJson(r.speed_peak)},
                        {"within_limit", r.within_speed_limit}};
          j["support"] = "base";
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
          if (!r.within_speed_limit) {
            Eigen::Index m = 0;
            (r.speed_peak.array() / r.speed_limit.array()).maxCoeff(&m);
            std::cout << "speed:    " << model.joint_names[m] << " turns at up to " << r.speed_peak[m]
                      << " rad/s, beyond its speed limit of " << r.speed_limit[m] << " rad/s\n";
          }
          if (r.first_violation.joint >= 0)
            std::cout << "first:    " << model.joint_names[r.first_violation.joint] << " exceeds its rating at t = "
                      << r.first_violation.t << " s (tau = " << r.first_violation.tau << " N m)\n";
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
      j["load_ratio"] = (r.peak.array() / r.rating.array()).maxCoeff();
      printJson(j);
    } else {
      std::cout << "assembly: " << a.name << " (" << model.nq << " joints)\n"
                << "support:  base (U_a of the base module fixed to the world at base_pose, docs/dynamics.md)\n"
                << "mode:     " << mode << " (" << r.t.size() << " instant" << (r.t.size() == 1 ? "" : "s") << ")\n"
                << std::setprecision(6);
      printJointTable(std::cout, model, {{"rating [N m]", r.rating}, {"peak [N m]", r.peak}, {"margin [N m]", r.margin}});
      std::cout << "verdict:  " << (r.feasible ? "feasible" : "NOT feasible") << " (torque against the ratings)\n";
      if (!r.within_speed_limit) {
        Eigen::Index m = 0;
        (r.speed_peak.array() / r.speed_limit.array()).maxCoeff(&m);
        std::cout << "speed:    " << model.joint_names[m] << " turns at up to " << r.speed_peak[m]
                  << " rad/s, beyond its speed limit of " << r.speed_limit[m] << " rad/s\n";
      }
      if (r.first_violation.joint >= 0)
        std::cout << "first:    " << model.joint_names[r.first_violation.joint] << " exceeds its rating at t = "
                  << r.first_violation.t << " s (tau = " << r.first_violation.tau << " N m)\n";
      std::cout << "worst:    " << model.joint_names[r.worst.joint] << " at t = " << r.worst.t << " s, tau = " << r.worst.tau
                << " N m\n"
                << "max scale " << r.max_scale << " (of " << r.scale_limit << " allowed by the joint limits)\n";
      if (!c.plot_dir.empty()) std::cout << "plots:    " << c.plot_dir << "/torques.svg\n";
    }
    exit_code = 0;
  });
}

}  // namespace m2r::cli
