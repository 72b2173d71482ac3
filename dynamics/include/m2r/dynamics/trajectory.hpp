#pragma once
// Joint trajectories sampled on a time grid: the paper's sinusoid family (Section 4) and CSV files.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace m2r::dynamics {

/// Most instants of one trajectory (a sinusoid grid or a CSV file's rows), and most values (instants times
/// joints) in one of its q, q̇, q̈ matrices (docs/dynamics.md, "Limits"): beyond them memory, not the
/// answer, would decide the run.
inline constexpr long kMaxTrajectorySamples = 1000000;
inline constexpr long kMaxTrajectoryValues = 10000000;

/// Samples of a joint trajectory; row k is instant t[k]; columns are joints in MODULE order.
struct JointTrajectory {
  std::vector<double> t;  ///< s, strictly increasing
  Eigen::MatrixXd q;      ///< rad
  Eigen::MatrixXd qd;     ///< rad/s
  Eigen::MatrixXd qdd;    ///< rad/s²
  int samples() const { return static_cast<int>(t.size()); }
  int joints() const { return static_cast<int>(q.cols()); }
};

/// The paper's family (Section 4): q_i(t) = (π/2) A_i sin(B_i π t), with its exact derivatives.
struct SinusoidTrajectory {
  Eigen::VectorXd A;   ///< range coefficients (|A_i| <= 1 keeps q_i within ±π/2)
  Eigen::VectorXd B;   ///< speed coefficients, 1/s (period 2/B_i s)
  double t_end = 10;   ///< s
  double dt = 0.01;    ///< s; the grid is t_k = k dt, k = 0..round(t_end/dt) (1001 instants by default)

  /// round(t_end / dt) + 1. Throws std::invalid_argument when dt or t_end is not positive and finite, or
  /// when the count exceeds kMaxTrajectorySamples.
  int samples() const;
  double time(int k) const { return k * dt; }
  /// q, q̇, q̈ at time t (module order, written into the given vectors of size A.size()).
  void evaluate(double t, double scale, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd) const;
};

/// Samples `traj` on its grid, with every A_i multiplied by `scale`. Throws std::invalid_argument when A and
/// B differ in size, dt/t_end are not positive, or the grid exceeds kMaxTrajectorySamples instants or
/// kMaxTrajectoryValues values.
JointTrajectory sample(const SinusoidTrajectory& traj, double scale = 1.0);

/// Reads a trajectory CSV: one row per instant, `t, q_1..q_n, qd_1..qd_n, qdd_1..qdd_n` (3n + 1 numbers,
/// module order, SI units). Blank lines and lines starting with '#' are skipped; the first other line may be
/// a header (its first field not a number). t must increase strictly; at most kMaxTrajectorySamples rows and
/// kMaxTrajectoryValues values per matrix; the file at most kMaxInputFileBytes (m2r/topology/input_file.hpp).
/// Throws InputError with the file, the line and the offending value.
JointTrajectory loadTrajectoryCsv(const std::string& path, int joints);
/// Same, from text; `source` names it in messages.
JointTrajectory parseTrajectoryCsv(const std::string& text, const std::string& source, int joints);

}  // namespace m2r::dynamics
