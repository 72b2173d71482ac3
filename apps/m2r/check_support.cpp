#include "check_support.hpp"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "dynamics_cli.hpp"
#include "floor_cli.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

namespace {

std::string describeEdge(const dynamics::ContactStaticsResult& r) {
  const auto& e = r.rest.edge;
  if (e[0] < 0) return "";
  if (e[0] == e[1]) return "contact " + std::to_string(e[0]);
  return "contacts " + std::to_string(e[0]) + "-" + std::to_string(e[1]);
}

}  // namespace

// ---- On the floor (docs/statics.md) -------------------------------------------------------------------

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
  if (!f.within_speed_limit) printSpeedExcess(os, model, f.speed_peak, f.speed_limit);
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

}  // namespace m2r::cli
