#include "m2r/dynamics/feasibility.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "m2r/dynamics/rnea.hpp"
#include "m2r/dynamics/static_holding.hpp"

namespace m2r::dynamics {

namespace {

/// Accumulates peaks, the worst instant and the first violation, one instant at a time.
struct Verdict {
  explicit Verdict(const Model& model) : rating(model.effort), peak(Eigen::VectorXd::Zero(model.nq)) {}
  void add(double t, const Eigen::VectorXd& tau) {
    for (int m = 0; m < tau.size(); ++m) {
      const double a = std::abs(tau[m]);
      peak[m] = std::max(peak[m], a);
      const double ratio = a / rating[m];
      if (ratio > worst_ratio) {
        worst_ratio = ratio;
        worst = {m, t, tau[m]};
      }
      if (a > rating[m] && first.joint < 0) first = {m, t, tau[m]};
    }
  }
  void into(FeasibilityResult& r) const {
    r.rating = rating;
    r.peak = peak;
    r.margin = rating - peak;
    r.worst = worst;
    r.first_violation = first;
    r.feasible = first.joint < 0;
  }
  Eigen::VectorXd rating, peak;
  double worst_ratio = -1;
  JointInstant worst, first;
};

/// Peak |q̇_m| over the samples against the speed limits.
void speedCheck(const Model& model, const Eigen::MatrixXd& qd, FeasibilityResult& r) {
  r.speed_limit = model.velocity_limit;
  r.speed_peak = qd.rows() > 0 ? Eigen::VectorXd(qd.cwiseAbs().colwise().maxCoeff().transpose())
                               : Eigen::VectorXd(Eigen::VectorXd::Zero(model.nq));
  r.within_speed_limit = (r.speed_peak.array() <= r.speed_limit.array()).all();
}

/// |τ_m| <= rating_m for every module (τ signed or already a peak).
bool withinRating(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& tau) {
  for (int m = 0; m < model.nq; ++m)
    if (std::abs(tau[m]) > model.effort[m]) return false;
  return true;
}

/// Largest s in [0, s_max] with feasible(s), by bisection; 0 when infeasible at 0.
template <class Feasible>
double bisectScale(double s_max, double tol, Feasible&& feasible) {
  if (!feasible(0.0)) return 0.0;
  if (feasible(s_max)) return s_max;
  double lo = 0, hi = s_max;
  while (hi - lo > tol * s_max) {
    const double mid = 0.5 * (lo + hi);
    (feasible(mid) ? lo : hi) = mid;
  }
  return lo;
}

/// Largest s with |s x_i| <= limit for every i (limits symmetric or not); 1 when x = 0.
double jointLimitScale(const Model& model, const Eigen::VectorXd& x_peak_pos, const Eigen::VectorXd& x_peak_neg) {
  double s = std::numeric_limits<double>::infinity();
  for (int m = 0; m < model.nq; ++m) {
    if (x_peak_pos[m] > 0) s = std::min(s, model.upper[m] / x_peak_pos[m]);
    if (x_peak_neg[m] < 0) s = std::min(s, model.lower[m] / x_peak_neg[m]);
  }
  return std::isfinite(s) ? s : 1.0;
}

}  // namespace

void scaledPeaks(const Model& model, Data& data, const JointTrajectory& traj, double scale,
                 const Eigen::Vector3d& g_world, Eigen::Ref<Eigen::VectorXd> peak) {
  checkData(model, data, "scaledPeaks");
  if (traj.joints() != model.nq || peak.size() != model.nq)
    throw std::invalid_argument("scaledPeaks: trajectory has " + std::to_string(traj.joints()) + " joints and peak " +
                                std::to_string(peak.size()) + " entries, expected " + std::to_string(model.nq) +
                                " (one per module)");
  peak.setZero();
  for (int k = 0; k < traj.samples(); ++k) {
    data.q_sample = scale * traj.q.row(k).transpose();
    data.qd_sample = scale * traj.qd.row(k).transpose();
    data.qdd_sample = scale * traj.qdd.row(k).transpose();
    peak = peak.cwiseMax(rnea(model, data, data.q_sample, data.qd_sample, data.qdd_sample, g_world).cwiseAbs());
  }
}

Eigen::MatrixXd torqueSeries(const Model& model, Data& data, const JointTrajectory& traj,
                             const Eigen::Vector3d& g_world) {
  checkData(model, data, "torqueSeries");
  if (traj.joints() != model.nq)
    throw std::invalid_argument("torqueSeries: trajectory has " + std::to_string(traj.joints()) + " joints, expected " +
                                std::to_string(model.nq) + " (one per module)");
  Eigen::MatrixXd tau(traj.samples(), model.nq);
  for (int k = 0; k < traj.samples(); ++k) {
    data.q_sample = traj.q.row(k).transpose();
    data.qd_sample = traj.qd.row(k).transpose();
    data.qdd_sample = traj.qdd.row(k).transpose();
    tau.row(k) = rnea(model, data, data.q_sample, data.qd_sample, data.qdd_sample, g_world).transpose();
  }
  return tau;
}

FeasibilityResult checkTrajectory(const Model& model, Data& data, const JointTrajectory& traj,
                                  const FeasibilityRequest& request) {
  checkData(model, data, "checkTrajectory");
  if (traj.joints() != model.nq)
    throw std::invalid_argument("checkTrajectory: trajectory has " + std::to_string(traj.joints()) +
                                " joints, expected " + std::to_string(model.nq) + " (one per module)");
  FeasibilityResult r;
  Verdict v(model);
  Eigen::MatrixXd tau = torqueSeries(model, data, traj, request.gravity);
  for (int k = 0; k < traj.samples(); ++k) v.add(traj.t[k], tau.row(k).transpose());
  if (request.keep_series) {
    r.t = traj.t;
    r.tau = std::move(tau);
  }
  v.into(r);
  speedCheck(model, traj.qd, r);
  r.scale_limit = request.scale_limit > 0
                      ? request.scale_limit
                      : jointLimitScale(model, traj.q.colwise().maxCoeff().transpose().cwiseMax(0.0),
                                        traj.q.colwise().minCoeff().transpose().cwiseMin(0.0));
  Eigen::VectorXd peak(model.nq);
  r.max_scale = bisectScale(r.scale_limit, request.scale_tolerance, [&](double s) {
    scaledPeaks(model, data, traj, s, request.gravity, peak);
    return withinRating(model, peak);
  });
  return r;
}

FeasibilityResult checkSinusoid(const Model& model, Data& data, const SinusoidTrajectory& traj,
                                const FeasibilityRequest& request) {
  checkData(model, data, "checkSinusoid");
  if (traj.A.size() != model.nq || traj.B.size() != model.nq)
    throw std::invalid_argument("checkSinusoid: A and B need " + std::to_string(model.nq) +
                                " entries (one per module), got " + std::to_string(traj.A.size()) + " and " +
                                std::to_string(traj.B.size()));
  // Scaling A scales q, q̇ and q̈ alike, so the sampled path's scale search is the A search. Its joint-limit
  // scale is the analytic one: |q_i| peaks at (π/2)|A_i| whether the grid hits the peak or not.
  const Eigen::VectorXd amp = 0.5 * M_PI * traj.A.cwiseAbs();
  FeasibilityRequest req = request;
  if (req.scale_limit <= 0) req.scale_limit = jointLimitScale(model, amp, -amp);
  return checkTrajectory(model, data, sample(traj), req);
}

FeasibilityResult checkStaticHolding(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                     const FeasibilityRequest& request) {
  checkData(model, data, "checkStaticHolding");
  if (q.size() != model.nq)
    throw std::invalid_argument("checkStaticHolding: q has " + std::to_string(q.size()) + " entries, expected " +
                                std::to_string(model.nq));
  FeasibilityResult r;
  Verdict v(model);
  const Eigen::VectorXd tau = staticHoldingTorques(model, data, q, request.gravity);
  v.add(0.0, tau);
  v.into(r);
  speedCheck(model, Eigen::MatrixXd::Zero(1, model.nq), r);
  if (request.keep_series) {
    r.t = {0.0};
    r.tau = tau.transpose();
  }
  r.scale_limit = request.scale_limit > 0 ? request.scale_limit
                                          : jointLimitScale(model, q.cwiseMax(0.0), q.cwiseMin(0.0));
  Eigen::VectorXd qs(model.nq);
  r.max_scale = bisectScale(r.scale_limit, request.scale_tolerance, [&](double s) {
    qs = s * q;
    return withinRating(model, staticHoldingTorques(model, data, qs, request.gravity));
  });
  return r;
}

}  // namespace m2r::dynamics
