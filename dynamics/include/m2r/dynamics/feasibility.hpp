#pragma once
// Torque feasibility against the motor ratings: along a trajectory or for static holding.
//
// A joint is within rating at an instant when |τ_m(t)| <= effort_m (the module file's joint.effort).
// The verdict is feasible when every joint is within rating at every instant of the grid.
// The joint speed limit (the module file's joint.velocity) is checked beside it, on the same grid, and reported
// separately (speed_peak, within_speed_limit): the verdict stays the torque verdict, so that a
// caller can tell "the motor cannot carry it" from "the motor cannot turn that fast".
#include <vector>

#include "m2r/dynamics/data.hpp"
#include "m2r/dynamics/trajectory.hpp"

namespace m2r::dynamics {

struct FeasibilityRequest {
  Eigen::Vector3d gravity = kStandardGravity;  ///< world frame, m/s²
  bool keep_series = true;                     ///< fill FeasibilityResult::tau (samples x joints)
  /// Bisection on the common scale s: stop when the bracket is narrower than this (relative to s_max).
  double scale_tolerance = 1e-6;
  /// Upper end of the scale search; <= 0: the largest scale that keeps every joint inside its limits.
  double scale_limit = 0;
};

/// One joint at one instant.
struct JointInstant {
  int joint = -1;   ///< module index, -1 when none
  double t = 0;     ///< s
  double tau = 0;   ///< N m (signed)
};

struct FeasibilityResult {
  bool feasible = true;
  Eigen::VectorXd rating;   ///< N m per module
  Eigen::VectorXd peak;     ///< max_t |τ_m(t)|, N m
  Eigen::VectorXd margin;   ///< rating - peak, N m (negative: exceeded)
  JointInstant worst;       ///< the largest |τ| / rating over joints and instants
  JointInstant first_violation;  ///< first instant (then lowest module index) that exceeds; joint -1 if none
  /// Largest common scale s of the motion in [0, s_max] for which the verdict is feasible: A_i -> s A_i for
  /// sinusoids, q(t) -> s q(t) (so q̇, q̈ scale too) for a sampled trajectory, q -> s q for static holding.
  /// Found by bisection, which assumes the feasible scales form an interval from 0. s_max is
  /// request.scale_limit, or the largest scale that keeps every joint within its limits (1 when the motion
  /// is all zero). 0 if infeasible at s = 0.
  double max_scale = 0;
  double scale_limit = 0;   ///< the s_max used
  Eigen::VectorXd speed_limit;  ///< rad/s per module (module file joint.velocity)
  Eigen::VectorXd speed_peak;   ///< max_t |q̇_m(t)| over the grid, rad/s (zero for static holding)
  bool within_speed_limit = true;  ///< speed_peak <= speed_limit for every module
  std::vector<double> t;    ///< s (keep_series)
  Eigen::MatrixXd tau;      ///< samples x joints, N m (keep_series)
};

/// Joint torques along a sampled trajectory: RNEA at every instant, samples x joints, N m.
Eigen::MatrixXd torqueSeries(const Model& model, Data& data, const JointTrajectory& traj,
                             const Eigen::Vector3d& g_world = kStandardGravity);

/// Torques along a sampled trajectory (RNEA at every instant), the verdict and the largest scale.
FeasibilityResult checkTrajectory(const Model& model, Data& data, const JointTrajectory& traj,
                                  const FeasibilityRequest& request = {});

/// The paper's sinusoid family on its grid, and the largest common scale of the A_i.
FeasibilityResult checkSinusoid(const Model& model, Data& data, const SinusoidTrajectory& traj,
                                const FeasibilityRequest& request = {});

/// Static holding at q (q̇ = q̈ = 0; one instant, t = 0), and the largest common scale of q.
FeasibilityResult checkStaticHolding(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                     const FeasibilityRequest& request = {});

/// Peak |τ_m| over the samples of `traj` with q, q̇ and q̈ all multiplied by `scale` (the motion s·q(t); for
/// a sampled sinusoid that is A_i -> s A_i), into `peak` (size nq), N m. This is the inner loop of the
/// scale bisection of checkTrajectory() and checkSinusoid() (which samples its sinusoid once and bisects
/// on the samples): call it directly to evaluate one scale. Allocates nothing; throws
/// std::invalid_argument on wrong sizes or a Data made for another model.
void scaledPeaks(const Model& model, Data& data, const JointTrajectory& traj, double scale,
                 const Eigen::Vector3d& g_world, Eigen::Ref<Eigen::VectorXd> peak);

}  // namespace m2r::dynamics
