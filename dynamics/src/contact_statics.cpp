#include "m2r/dynamics/contact_statics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "m2r/dynamics/rnea.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/text.hpp"
#include "spatial.hpp"
#include "torque_lp.hpp"

namespace m2r::dynamics {

const char* toString(ContactStaticsStatus status) {
  switch (status) {
    case ContactStaticsStatus::Feasible: return "feasible";
    case ContactStaticsStatus::Overloaded: return "overloaded";
    case ContactStaticsStatus::Unstable: return "unstable";
    case ContactStaticsStatus::NoEquilibrium: return "no equilibrium";
  }
  return "?";
}

/// The LP and the buffers of one call, sized for the model once.
struct ContactStaticsData::Solver {
  explicit Solver(const Model& model)
      : q(Eigen::VectorXd::Zero(model.nq)),
        zero(Eigen::VectorXd::Zero(model.nq)),
        S(static_cast<size_t>(model.nbodies), Vector6d::Zero()),
        f_ext(static_cast<size_t>(model.nbodies), Vector6d::Zero()),
        mark(static_cast<size_t>(model.nbodies), 0) {}
  detail::TorqueLp lp;
  detail::TorqueLpProblem problem;
  Eigen::VectorXd q, zero;       ///< q as a plain vector for restOnFloor(); zero rates for statics
  std::vector<Vector6d> S;       ///< joint twist of body b in world axes about the rested root origin
  std::vector<Vector6d> f_ext;   ///< the reported wrenches on each body, body frame (residual check)
  std::vector<int> mark;         ///< loop columns: +1 on the active body's path, -1 on the passive one's
  std::vector<int> used;         ///< contacts that get LP columns (supportingContacts())
  std::vector<int> group;        ///< scratch of supportingContacts()
  std::vector<int> hull;         ///< scratch of supportingContacts()
  Eigen::VectorXd x, tau;        ///< the equilibrium tried before the LP (certifyFeasible())
};

ContactStaticsData::ContactStaticsData(const Model& model)
    : dynamics(model),
      kinematics(model.tree ? KinematicsData(*model.tree)
                            : throw std::invalid_argument("ContactStaticsData: the model has no kinematic tree")),
      solver(std::make_unique<Solver>(model)) {}
ContactStaticsData::~ContactStaticsData() = default;
ContactStaticsData::ContactStaticsData(ContactStaticsData&&) noexcept = default;
ContactStaticsData& ContactStaticsData::operator=(ContactStaticsData&&) noexcept = default;

namespace {

// The friction pyramid's 4 edges (extreme rays): |f_x| <= mu f_z and |f_y| <= mu f_z is exactly the cone
// of the rays (±mu, ±mu, 1), so a contact force is f = Σ_j λ_j e_j with λ_j >= 0 and no friction rows.
constexpr double kRaySign[4][2] = {{1, 1}, {1, -1}, {-1, 1}, {-1, -1}};
constexpr int kRays = 4;

/// Loop closures must be closed at q: the statics of an open loop is not the ring's.
constexpr double kLoopClosureTolerance = 1e-6;

Eigen::Vector3d ray(double mu, int j) { return {kRaySign[j][0] * mu, kRaySign[j][1] * mu, 1.0}; }

/// A wrench given in world axes about the point o (the rested root origin), seen in body frame T (whose
/// origin is at p_rel = T.translation() - o): [Rᵀ f; Rᵀ (n - p_rel × f)].
Vector6d worldToBody(const Eigen::Matrix3d& R, const Eigen::Vector3d& p_rel, const Vector6d& W) {
  Vector6d out;
  out.head<3>() = R.transpose() * W.head<3>();
  out.tail<3>() = R.transpose() * (W.tail<3>() - p_rel.cross(W.head<3>()));
  return out;
}

/// A contact point is redundant when it is a convex combination of other contacts of the same body with
/// the same mu, all on the floor plane: a force f there is the same wrench on the body as f split over
/// those points with the combination's weights, inside the same pyramids. So only the vertices of the
/// convex hull (x, y) of each (body, mu) group of contacts at z = 0 (to kPlanarTolerance) get LP columns;
/// duplicates (coinciding box corners), edge midpoints and interior points carry no force in the reported
/// solution. Contacts off the plane (up to the rest's contact tolerance above it) are always kept. This
/// halves the LP of an assembly lying on its box faces and changes no s*.
constexpr double kPlanarTolerance = 1e-12;

void supportingContacts(const std::vector<FloorContact>& contacts, std::vector<int>& used, std::vector<int>& sorted,
                        std::vector<int>& chain) {
  used.clear();
  sorted.clear();
  const int n = static_cast<int>(contacts.size());
  auto P = [&](int j) -> const Eigen::Vector3d& { return contacts[static_cast<size_t>(j)].p_world; };
  for (int k = 0; k < n; ++k) (std::abs(P(k).z()) <= kPlanarTolerance ? sorted : used).push_back(k);
  // Groups: the planar contacts sorted by (body, mu), then by (x, y) for Andrew's monotone chain, index last
  // for a deterministic order.
  std::sort(sorted.begin(), sorted.end(), [&](int a, int b) {
    const FloorContact& A = contacts[static_cast<size_t>(a)];
    const FloorContact& B = contacts[static_cast<size_t>(b)];
    if (A.body != B.body) return A.body < B.body;
    if (A.mu != B.mu) return A.mu < B.mu;
    if (A.p_world.x() != B.p_world.x()) return A.p_world.x() < B.p_world.x();
    if (A.p_world.y() != B.p_world.y()) return A.p_world.y() < B.p_world.y();
    return a < b;
  });
  auto cross = [&](int o, int a, int b) {
    return (P(a).x() - P(o).x()) * (P(b).y() - P(o).y()) - (P(a).y() - P(o).y()) * (P(b).x() - P(o).x());
  };
  auto same = [&](int a, int b) { return (P(a) - P(b)).head<2>().cwiseAbs().maxCoeff() <= kPlanarTolerance; };
  for (size_t first = 0; first < sorted.size();) {
    const FloorContact& c = contacts[static_cast<size_t>(sorted[first])];
    size_t last = first;
    while (last < sorted.size() && contacts[static_cast<size_t>(sorted[last])].body == c.body &&
           contacts[static_cast<size_t>(sorted[last])].mu == c.mu)
      ++last;
    // The hull of sorted[first, last): lower chain left to right, upper chain back; a turn that is not
    // strictly counter-clockwise (cross product within kPlanarTolerance m² of zero: collinear or a duplicate)
    // drops the middle point, a convex combination of its neighbours.
    chain.clear();
    for (size_t t = first; t < last; ++t) {
      while (chain.size() >= 2 && cross(chain[chain.size() - 2], chain.back(), sorted[t]) <= kPlanarTolerance)
        chain.pop_back();
      chain.push_back(sorted[t]);
    }
    const size_t lower = chain.size() + 1;
    for (size_t t = last - 1; t-- > first;) {
      while (chain.size() >= lower && cross(chain[chain.size() - 2], chain.back(), sorted[t]) <= kPlanarTolerance)
        chain.pop_back();
      chain.push_back(sorted[t]);
    }
    if (chain.size() > 1) chain.pop_back();  // the upper chain ends where the lower one began
    if (chain.size() == 2 && same(chain[0], chain[1])) chain.pop_back();
    used.insert(used.end(), chain.begin(), chain.end());
    first = last;
  }
  std::sort(used.begin(), used.end());
}

/// The equilibrium tried before the LP when only the verdict matters (ContactStaticsRequest::verdict_only):
/// vertical forces at the supporting contacts, f_u = a + b y_u + c x_u (the least-squares, minimum-norm
/// split of the weight and its moments about x and y: a linear pressure field, as under a rigid plate), each
/// as equal weights on its pyramid's four rays, and zero loop wrenches. It is admissible when every f_u >= 0
/// and it balances every row of E x = e (horizontal forces and the moment about z included) to
/// kCertificateTolerance; then τ = τ0 + A x is a torque the joints may carry, and max |τ_i| / r_i <= 1 proves
/// s* <= 1 without the LP. False (nothing changed but x) when it is not admissible or overloads a joint.
constexpr double kCertificateTolerance = 1e-9;

bool certifyFeasible(const detail::TorqueLpProblem& P, const std::vector<FloorContact>& contacts,
                     const std::vector<int>& used, const Eigen::Vector3d& o, Eigen::VectorXd& x,
                     Eigen::VectorXd& tau) {
  const int nu = static_cast<int>(used.size());
  if (nu == 0) return false;
  // Rows of the vertical force f at p (about o): f_z = f, m_x = p_y f, m_y = -p_x f.
  Eigen::Matrix3Xd M(3, nu);
  for (int u = 0; u < nu; ++u) {
    const Eigen::Vector3d p = contacts[static_cast<size_t>(used[static_cast<size_t>(u)])].p_world - o;
    M.col(u) << 1.0, p.y(), -p.x();
  }
  const Eigen::Vector3d b(P.e[2], P.e[3], P.e[4]);
  const Eigen::Vector3d y = (M * M.transpose()).ldlt().solve(b);
  if (!y.allFinite()) return false;
  const Eigen::VectorXd f = M.transpose() * y;
  if ((f.array() < 0.0).any()) return false;
  x.setZero(P.A.cols());
  for (int u = 0; u < nu; ++u) x.segment<kRays>(kRays * u).setConstant(0.25 * f[u]);
  if ((P.E * x - P.e).cwiseAbs().maxCoeff() > kCertificateTolerance) return false;
  tau.noalias() = P.A * x;
  tau += P.tau0;
  return (tau.cwiseAbs().array() <= P.rating.array()).all();
}

std::string vectorText(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os.precision(17);
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? "," : "") << v[i];
  return os.str();
}

ContactStaticsResult solveOnFloor(const Model& model, ContactStaticsData& data,
                                  const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& qd,
                                  const Eigen::Ref<const Eigen::VectorXd>& qdd, const ContactStaticsRequest& request,
                                  const char* function) {
  checkData(model, data.dynamics, function);
  if (!data.solver || static_cast<int>(data.solver->S.size()) != model.nbodies ||
      static_cast<int>(data.kinematics.T_world_body.size()) != model.nbodies)
    throw std::invalid_argument(std::string(function) + ": the ContactStaticsData was made for another model");
  detail::checkSize(model, q.size(), function, "q");
  detail::checkSize(model, qd.size(), function, "qd");
  detail::checkSize(model, qdd.size(), function, "qdd");
  if (!request.gravity.allFinite())
    throw std::invalid_argument(std::string(function) + ": gravity must be finite");
  ContactStaticsData::Solver& W = *data.solver;
  ContactStaticsResult res;
  res.rating = request.rating.size() == 0 ? model.effort : request.rating;
  if (res.rating.size() != model.nq)
    throw std::invalid_argument(std::string(function) + ": rating has " + std::to_string(res.rating.size()) +
                                " entries, expected " + std::to_string(model.nq) + " (one per module) or none");
  for (int i = 0; i < model.nq; ++i)
    if (!(res.rating[i] > 0) || !std::isfinite(res.rating[i]))
      throw std::invalid_argument(std::string(function) + ": rating of module " + model.joint_names[i] + " is " +
                                  formatNumber(res.rating[i]) + ", expected positive and finite");

  // Rest on the floor: the contact set and the rested poses (data.kinematics).
  W.q = q;
  const KinematicTree& tree = *model.tree;
  res.rest = restOnFloor(tree, data.kinematics, W.q, request.rest);
  res.stable = res.rest.stable;
  const KinematicsData& kin = data.kinematics;
  if (!model.loops.empty()) {
    const auto errs = loopClosureErrors(tree, kin);
    for (size_t i = 0; i < errs.size(); ++i)
      if (!(errs[i].first <= kLoopClosureTolerance) || !(errs[i].second <= kLoopClosureTolerance)) {
        const Assembly& a = *tree.assembly;
        const Connection& c = a.connections[static_cast<size_t>(model.loops[i].connection)];
        throw InputError(a.source, c.line,
                         std::string(function) + ": the loop-closing dock " + a.describe(c) + " is open by " +
                             formatNumber(errs[i].first) + " m and " + formatNumber(errs[i].second) +
                             " in rotation at q = [" + vectorText(W.q) +
                             "] (expected motor angles that close every loop, within " +
                             formatNumber(kLoopClosureTolerance) + ")");
      }
  }

  // τ0 and the root wrench without contacts: RNEA with the base at rest.
  // RNEA reads gravity in the root frame the model was built with (model.T_world_root); a settled rest
  // (RestOnFloorRequest::max_settle_tilt) turned the root, so gravity is given as the built root sees it.
  const Eigen::Isometry3d& T_wr = kin.T_world_body[0];
  const Eigen::Vector3d g_model = model.T_world_root.linear() * T_wr.linear().transpose() * request.gravity;
  rnea(model, data.dynamics, q, qd, qdd, g_model);
  const Eigen::Vector3d o = T_wr.translation();  // moments about the rested root origin, world axes
  const Eigen::Matrix3d R_wr = T_wr.linear();
  Vector6d root;
  root.head<3>() = R_wr * data.dynamics.F[0].head<3>();
  root.tail<3>() = R_wr * data.dynamics.F[0].tail<3>();

  // Joint twists in world axes about o: ω = R s_w, v = R s_v + p × ω.
  for (int b = 1; b < model.nbodies; ++b) {
    const Eigen::Isometry3d& T = kin.T_world_body[b];
    Vector6d& S = W.S[b];
    S.tail<3>() = T.linear() * model.twist[b].tail<3>();
    S.head<3>() = T.linear() * model.twist[b].head<3>() + (T.translation() - o).cross(S.tail<3>());
  }

  const int nc = static_cast<int>(res.rest.contacts.size());
  const int nl = static_cast<int>(model.loops.size());
  supportingContacts(res.rest.contacts, W.used, W.group, W.hull);
  const int nu = static_cast<int>(W.used.size());
  const int m = kRays * nu + 6 * nl;
  detail::TorqueLpProblem& P = W.problem;
  P.resize(model.nq, m, 6, 0);
  P.tau0 = data.dynamics.tau;
  P.rating = res.rating;
  P.e = root;
  // Contacts: column (u, j) is the ray e_j of contact used[u], a wrench [e_j; c × e_j] on its body.
  for (int u = 0; u < nu; ++u) {
    const FloorContact& c = res.rest.contacts[static_cast<size_t>(W.used[static_cast<size_t>(u)])];
    const Eigen::Vector3d p = c.p_world - o;
    for (int j = 0; j < kRays; ++j) {
      const int col = kRays * u + j;
      Vector6d w;
      w.head<3>() = ray(c.mu, j);
      w.tail<3>() = p.cross(w.head<3>());
      P.E.col(col) = w;
      P.x_lo[col] = 0;
      // τ_b (tree) = s_bᵀ F_b and F_b = -(the external wrenches on b's subtree): every joint on the path
      // from the contact's body to the root feels -S_bᵀ w.
      for (int b = c.body; b > 0; b = model.parent[b]) P.A(model.module[b], col) -= model.sign[b] * W.S[b].dot(w);
    }
  }
  // Loops: column (l, i) is the unit wrench e_i on the active frame in its axes, acting on the active body,
  // and its opposite on the passive body; joints on both paths (common ancestors) feel nothing.
  for (int l = 0; l < nl; ++l) {
    const ModelLoop& L = model.loops[static_cast<size_t>(l)];
    const Eigen::Isometry3d T_wa = kin.T_world_body[L.body_active] * L.T_active_body_frame;
    const Eigen::Matrix3d Ra = T_wa.linear();
    const Eigen::Vector3d pa = T_wa.translation() - o;
    for (int b = L.body_active; b > 0; b = model.parent[b]) ++W.mark[b];
    for (int b = L.body_passive; b > 0; b = model.parent[b]) --W.mark[b];
    for (int i = 0; i < 6; ++i) {
      const int col = kRays * nu + 6 * l + i;
      Vector6d w = Vector6d::Zero();
      if (i < 3) {
        w.head<3>() = Ra.col(i);
        w.tail<3>() = pa.cross(Ra.col(i));
      } else {
        w.tail<3>() = Ra.col(i - 3);
      }
      for (int b = 1; b < model.nbodies; ++b)
        if (W.mark[b] != 0) P.A(model.module[b], col) -= W.mark[b] * model.sign[b] * W.S[b].dot(w);
    }
    for (int b = 1; b < model.nbodies; ++b) W.mark[b] = 0;
  }

  res.forces.resize(static_cast<size_t>(nc));
  for (int k = 0; k < nc; ++k) res.forces[static_cast<size_t>(k)].contact = res.rest.contacts[static_cast<size_t>(k)];
  res.loop_wrenches.assign(static_cast<size_t>(nl), Vector6d::Zero());
  res.certified = request.verdict_only && res.stable && certifyFeasible(P, res.rest.contacts, W.used, o, W.x, W.tau);
  const detail::TorqueLpSolution& sol = res.certified ? W.lp.solution() : W.lp.solve(P);
  const Eigen::VectorXd& x = res.certified ? W.x : sol.x;
  if (!res.certified && sol.status == detail::TorqueLpStatus::Failed) {
    throw std::runtime_error(std::string(function) + ": the LP solver (CLP) stopped without a verdict for '" +
                             tree.assembly->name + "' at q = [" + vectorText(W.q) + "]");
  }
  if (!res.certified && sol.status == detail::TorqueLpStatus::Infeasible) {
    res.status = res.stable ? ContactStaticsStatus::NoEquilibrium : ContactStaticsStatus::Unstable;
    return res;
  }

  // Report: forces, loop wrenches, τ = τ0 + A x, the load ratio from τ, the binding joint.
  for (int u = 0; u < nu; ++u) {
    const int k = W.used[static_cast<size_t>(u)];
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    const double mu = res.rest.contacts[static_cast<size_t>(k)].mu;
    for (int j = 0; j < kRays; ++j) f += x[kRays * u + j] * ray(mu, j);
    res.forces[static_cast<size_t>(k)].force_world = f;
  }
  for (int l = 0; l < nl; ++l) res.loop_wrenches[static_cast<size_t>(l)] = x.segment<6>(kRays * nu + 6 * l);
  res.tau = res.certified ? W.tau : sol.tau;
  res.margin = res.rating - res.tau.cwiseAbs();
  // Several joints may sit at s* at the optimal vertex while only some of them hold it there: the binding
  // joint is the one with the largest weight in the LP's dual (the bound that limits s* most); when no
  // bound is active (s* = 0) the first joint attaining the maximum.
  res.load_ratio = 0;
  res.binding_joint = model.nq > 0 ? 0 : -1;
  for (int i = 0; i < model.nq; ++i) res.load_ratio = std::max(res.load_ratio, std::abs(res.tau[i]) / res.rating[i]);
  double best_weight = 0;
  for (int i = 0; i < model.nq && !res.certified; ++i)
    if (sol.weight[i] > best_weight) {
      best_weight = sol.weight[i];
      res.binding_joint = i;
    }
  if (best_weight == 0)
    for (int i = model.nq - 1; i >= 0; --i)
      if (std::abs(res.tau[i]) / res.rating[i] == res.load_ratio) res.binding_joint = i;

  // Residual: RNEA with the reported wrenches as external wrenches must need no root wrench and give τ.
  for (int b = 0; b < model.nbodies; ++b) W.f_ext[b].setZero();
  for (int k = 0; k < nc; ++k) {
    const ContactForce& cf = res.forces[static_cast<size_t>(k)];
    const Eigen::Isometry3d& T = kin.T_world_body[cf.contact.body];
    Vector6d w;
    w.head<3>() = cf.force_world;
    w.tail<3>() = (cf.contact.p_world - o).cross(cf.force_world);
    W.f_ext[cf.contact.body] += worldToBody(T.linear(), T.translation() - o, w);
  }
  for (int l = 0; l < nl; ++l) {
    const ModelLoop& L = model.loops[static_cast<size_t>(l)];
    const Eigen::Isometry3d T_wa = kin.T_world_body[L.body_active] * L.T_active_body_frame;
    const Vector6d& lam = res.loop_wrenches[static_cast<size_t>(l)];
    Vector6d w;
    w.head<3>() = T_wa.linear() * lam.head<3>();
    w.tail<3>() = T_wa.linear() * lam.tail<3>() + (T_wa.translation() - o).cross(w.head<3>());
    const Eigen::Isometry3d& Ta = kin.T_world_body[L.body_active];
    const Eigen::Isometry3d& Tp = kin.T_world_body[L.body_passive];
    W.f_ext[L.body_active] += worldToBody(Ta.linear(), Ta.translation() - o, w);
    W.f_ext[L.body_passive] -= worldToBody(Tp.linear(), Tp.translation() - o, w);
  }
  rnea(model, data.dynamics, q, qd, qdd, W.f_ext, request.gravity);
  res.residual = std::max(data.dynamics.F[0].cwiseAbs().maxCoeff(),
                          model.nq > 0 ? (data.dynamics.tau - res.tau).cwiseAbs().maxCoeff() : 0.0);

  if (!res.stable)
    res.status = ContactStaticsStatus::Unstable;
  else
    res.status = res.load_ratio <= 1 ? ContactStaticsStatus::Feasible : ContactStaticsStatus::Overloaded;
  res.feasible = res.status == ContactStaticsStatus::Feasible;
  return res;
}

}  // namespace

ContactStaticsResult contactStatics(const Model& model, ContactStaticsData& data,
                                    const Eigen::Ref<const Eigen::VectorXd>& q, const ContactStaticsRequest& request) {
  if (!data.solver) throw std::invalid_argument("contactStatics: the ContactStaticsData was moved from");
  const Eigen::VectorXd& zero = data.solver->zero;
  if (zero.size() != model.nq)
    throw std::invalid_argument("contactStatics: the ContactStaticsData was made for another model");
  return solveOnFloor(model, data, q, zero, zero, request, "contactStatics");
}

ContactStaticsResult contactDynamics(const Model& model, ContactStaticsData& data,
                                     const Eigen::Ref<const Eigen::VectorXd>& q,
                                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                                     const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                     const ContactStaticsRequest& request) {
  if (!data.solver) throw std::invalid_argument("contactDynamics: the ContactStaticsData was moved from");
  return solveOnFloor(model, data, q, qd, qdd, request, "contactDynamics");
}

FloorTrajectoryResult checkTrajectoryOnFloor(const Model& model, ContactStaticsData& data,
                                             const JointTrajectory& traj, bool dynamic,
                                             const ContactStaticsRequest& request) {
  const int n = traj.samples();
  if (traj.q.rows() != n || traj.q.cols() != model.nq || (dynamic && (traj.qd.rows() != n || traj.qdd.rows() != n ||
                                                                      traj.qd.cols() != model.nq ||
                                                                      traj.qdd.cols() != model.nq)))
    throw std::invalid_argument("checkTrajectoryOnFloor: the trajectory has " + std::to_string(n) + " instants and " +
                                std::to_string(traj.q.rows()) + " x " + std::to_string(traj.q.cols()) +
                                " angles, expected " + std::to_string(model.nq) + " joints per instant" +
                                (dynamic ? " (and q̇, q̈ of the same size)" : ""));
  FloorTrajectoryResult out;
  out.t = traj.t;
  out.load_ratio.resize(static_cast<size_t>(n));
  out.stable.resize(static_cast<size_t>(n));
  Eigen::VectorXd q(model.nq), qd(model.nq), qdd(model.nq);
  for (int k = 0; k < n; ++k) {
    q = traj.q.row(k).transpose();
    ContactStaticsResult r;
    if (dynamic) {
      qd = traj.qd.row(k).transpose();
      qdd = traj.qdd.row(k).transpose();
      r = contactDynamics(model, data, q, qd, qdd, request);
    } else {
      r = contactStatics(model, data, q, request);
    }
    out.load_ratio[static_cast<size_t>(k)] = r.load_ratio;
    out.stable[static_cast<size_t>(k)] = r.stable;
    if (!r.feasible) {
      out.feasible = false;
      if (out.first_infeasible < 0) out.first_infeasible = k;
    }
    if (out.worst_sample < 0 || r.load_ratio > out.worst_load_ratio) {
      out.worst_load_ratio = r.load_ratio;
      out.worst_sample = k;
      out.worst = std::move(r);
    }
  }
  return out;
}

}  // namespace m2r::dynamics
