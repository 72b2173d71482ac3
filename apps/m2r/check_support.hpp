#pragma once
// m2r check beyond a tree held by its base: resting on the floor (the contact statics LP at every instant,
// docs/statics.md) and a loop held by its base (the actuated loop's least-loaded torques), with the floor's
// JSON and text report.
#include <ostream>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "m2r/dynamics/constrained_dynamics.hpp"
#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/feasibility.hpp"

namespace m2r::cli {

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

/// The contact LP at every instant of `traj` (nullptr: static holding at q): contactDynamics() when
/// `dynamic`, else contactStatics(). The worst instant is the first of largest s* (+inf without
/// equilibrium). The LP's τ is one minimiser of max |τ_i| / rating_i; the joints other than the binding one
/// may take other values at the same s*.
FloorCheck checkOnFloor(const dynamics::Model& model, const dynamics::JointTrajectory* traj, const Eigen::VectorXd& q,
                        bool dynamic, const dynamics::ContactStaticsRequest& req);

/// The instants with an equilibrium as a FeasibilityResult (t, tau, rating, peak) for the torque plots, and
/// their joint angles in `kept` (when `traj` is given).
dynamics::FeasibilityResult plotSeries(const FloorCheck& f, const dynamics::JointTrajectory* traj,
                                       dynamics::JointTrajectory& kept);

/// `m2r check --json` on the floor (keys in docs/statics.md, "On the command line").
Json floorJson(const dynamics::Model& model, const FloorCheck& f, const std::string& mode, bool dynamic);

/// The human-readable report on the floor: support, mode, stability, s*, joint and contact tables, verdict.
void printFloor(std::ostream& os, const dynamics::Model& model, const FloorCheck& f, const std::string& mode,
                bool dynamic);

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

/// constrainedMinMaxTorque() at every instant of `traj` (nullptr: static holding at q). Throws
/// std::runtime_error if the LP stops without an optimum.
LoopBaseCheck checkLoopOnBase(const dynamics::Model& model, const dynamics::JointTrajectory* traj,
                              const Eigen::VectorXd& q, const Eigen::Vector3d& gravity);

}  // namespace m2r::cli
