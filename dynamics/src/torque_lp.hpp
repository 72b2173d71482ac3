#pragma once
// The min-max torque linear program, private to m2r_dynamics (docs/statics.md, "Contact statics"):
//
//   minimize    s
//   subject to  τ = τ0 + A x                      (the joint torques, affine in the unknowns x)
//               E x = e                           (equality rows, e.g. equilibrium of a free body)
//               g_lo <= G x <= g_hi               (ranged inequality rows, e.g. friction faces)
//               x_lo <= x <= x_hi                 (per-unknown bounds, ±infinity allowed)
//               -s r_i <= τ_i <= s r_i, s >= 0    (every joint within s times its rating r_i > 0)
//
// so that s* = min over admissible x of max_i |τ_i| / r_i, the load ratio. contactStatics() uses it with
// contact forces and loop wrenches as x; a constrained inverse dynamics of an over-determined loop uses it with
// the loop's constraint wrench as x. Solved with CLP's dual simplex (coinor-libclp); the CLP headers stay
// in torque_lp.cpp.
#include <memory>

#include <Eigen/Core>

namespace m2r::dynamics::detail {

/// The data of one LP: n joints, m unknowns, k equality rows, l inequality rows. Dense matrices; zeros are
/// not passed to the solver. E, e, G, g_lo, g_hi may be empty (k = 0, l = 0).
struct TorqueLpProblem {
  Eigen::VectorXd tau0;         ///< n, N m
  Eigen::MatrixXd A;            ///< n x m
  Eigen::VectorXd rating;       ///< n, N m, every entry > 0 and finite
  Eigen::MatrixXd E;            ///< k x m
  Eigen::VectorXd e;            ///< k
  Eigen::MatrixXd G;            ///< l x m
  Eigen::VectorXd g_lo, g_hi;   ///< l (±infinity allowed)
  Eigen::VectorXd x_lo, x_hi;   ///< m (±infinity allowed)

  /// Sets every size (matrices to zero, bounds to free, rows to unbounded); keeps the allocation when the
  /// sizes are unchanged.
  void resize(int n, int m, int k, int l);
};

enum class TorqueLpStatus {
  Optimal,     ///< x, s, τ hold a minimizer
  Infeasible,  ///< no x satisfies the equality, inequality and bound constraints (a verdict)
  Failed,      ///< the solver stopped without a proof either way (iteration limit, numerical trouble)
};

struct TorqueLpSolution {
  TorqueLpStatus status = TorqueLpStatus::Failed;
  double s = 0;           ///< the optimal load ratio (Optimal only)
  Eigen::VectorXd x;      ///< m, the minimizer (Optimal only)
  Eigen::VectorXd tau;    ///< n, τ0 + A x (Optimal only)
  /// n, the weight of each joint's bound |τ_i| <= s r_i in the optimal dual: w_i >= 0, Σ w_i = 1 when s > 0
  /// (Optimal only). w_i > 0 only for joints at the bound; the largest w_i names the joint that limits s most.
  Eigen::VectorXd weight;
  int iterations = 0;     ///< simplex iterations of this solve
  bool warm = false;      ///< started from the previous call's basis
};

/// One reusable solver (not thread-safe: one per thread). Successive solves of problems of the same sizes
/// start from the previous optimal basis (warm start), which is what a sweep over similar assemblies or the
/// instants of a trajectory needs.
class TorqueLp {
 public:
  TorqueLp();
  ~TorqueLp();
  TorqueLp(TorqueLp&&) noexcept;
  TorqueLp& operator=(TorqueLp&&) noexcept;

  /// Primal and dual feasibility tolerance of the simplex (default 1e-10: the equality rows of a reported
  /// solution hold to about that, times the problem's scale).
  void setTolerance(double tolerance);

  /// Solves `problem`. Throws std::invalid_argument naming the mismatched sizes or a rating that is not
  /// positive and finite. Infeasibility is a status, never an exception.
  const TorqueLpSolution& solve(const TorqueLpProblem& problem);

  const TorqueLpSolution& solution() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace m2r::dynamics::detail
