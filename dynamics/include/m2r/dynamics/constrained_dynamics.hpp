#pragma once
// Dynamics of a loop assembly: the spanning tree's model under the closing docks' constraints
// (loop_constraints.hpp; docs/dynamics.md, "Closed loops").
//
// Equations of motion, joint space in module order:
//     M(q) q̈ + C(q, q̇) q̇ + N(q) = τ + Gᵀ λ,        G q̈ = γ,
// λ (6 per loop, stacked) the wrench the active side exerts on the passive side, in the passive frame
// (loop_constraints.hpp). As one KKT system:  [M Gᵀ; G 0] [q̈; −λ] = [τ − C q̇ − N; γ], with the constraint
// acceleration γ = −Ġ q̇ − α G q̇ − β r (Baumgarte stabilisation: the closed loop's error obeys
// ë + α ė + β e = 0 to first order; α = β = 0 keeps the exact G q̈ = −Ġ q̇).
//
// Rank-deficient G (a ring generally is: six docks' 36 rows can never all be independent, and even one
// dock's 6 rows are not when the loop's joints cannot move it in every direction). The solvers work in the
// row space of G: with the SVD G = U Σ Vᵀ truncated to the rank k (kLoopRankTolerance), the k independent
// rows G_k = Σ_k V_kᵀ and γ_k = U_kᵀ γ replace G and γ. q̈ is then unique, λ = U_k λ_k is the constraint
// wrench of minimum norm (any λ + null(Gᵀ) gives the same motion), and a γ outside the range of G (only
// possible off the constraint manifold) is met in the least-squares sense (reported in
// LoopData::gamma_error).
#include "m2r/dynamics/loop_constraints.hpp"
#include "m2r/dynamics/simulation.hpp"

namespace m2r::dynamics {

/// Baumgarte gains of γ = −Ġ q̇ − α G q̇ − β r.
struct BaumgarteGains {
  double alpha = 0;  ///< 1/s, on the constraint velocity G q̇
  double beta = 0;   ///< 1/s², on the residual r
  /// Critically damped error dynamics with time constant T (s): α = 2/T, β = 1/T².
  static BaumgarteGains criticallyDamped(double time_constant) {
    return {2.0 / time_constant, 1.0 / (time_constant * time_constant)};
  }
};

/// Constrained forward dynamics by the KKT system (file comment), solved through the Schur complement
/// (G_k M⁻¹ G_kᵀ) λ_k = γ_k − G_k M⁻¹ (τ − h), q̈ = M⁻¹ (τ − h + G_kᵀ λ_k), h = C q̇ + N (rnea()).
/// q, qd, tau: rad, rad/s, N m, module order. Results: ld.ddq (rad/s²), ld.lambda (6L: N, N m per loop, in
/// its passive frame), ld.rank, ld.gamma_error; also fills ld.G, ld.Gdot_qd, ld.residual (when β ≠ 0),
/// data.M, data.nle. A tree (no loops) gives aba()'s q̈. Throws std::invalid_argument on wrong sizes.
const Eigen::VectorXd& constrainedForwardDynamics(const Model& model, Data& data, LoopData& ld,
                                                  const Eigen::Ref<const Eigen::VectorXd>& q,
                                                  const Eigen::Ref<const Eigen::VectorXd>& qd,
                                                  const Eigen::Ref<const Eigen::VectorXd>& tau,
                                                  const BaumgarteGains& gains = {},
                                                  const Eigen::Vector3d& g_world = kStandardGravity);

/// Constrained inverse dynamics: the joint torques that produce q̈ at (q, q̇) on the loops. All modules are
/// actuated, so τ = M q̈ + h − Gᵀλ holds for every λ: the minimum-norm τ is the projection of τ₀ =
/// rnea(q, q̇, q̈) onto null(G) (the joint-space directions the loop leaves free), τ = (I − V_k V_kᵀ) τ₀, with
/// the constraint wrench λ = (Gᵀ)⁺ τ₀ (minimum norm). q̈ is first replaced by the nearest q̈ consistent with
/// the constraints, q̈ + G⁺(−Ġ q̇ − G q̈) (a consistent q̈ is kept to rounding). Results: ld.tau (N m),
/// ld.lambda, ld.ddq (the q̈ used), ld.qdd_correction (‖Δq̈‖∞, rad/s²), ld.rank; also ld.G, ld.Gdot_qd,
/// data.tau. (q, q̇) should be on the loops (projectOntoLoops()); it is not checked.
const Eigen::VectorXd& constrainedInverseDynamics(const Model& model, Data& data, LoopData& ld,
                                                  const Eigen::Ref<const Eigen::VectorXd>& q,
                                                  const Eigen::Ref<const Eigen::VectorXd>& qd,
                                                  const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                                  const Eigen::Vector3d& g_world = kStandardGravity);

enum class MinMaxTorqueStatus {
  Optimal,  ///< tau, lambda, load_ratio hold a minimiser
  Failed,   ///< the LP solver stopped without an optimum (numerical trouble; never expected)
};

/// The torques of an actuated loop that keep every motor least loaded relative to its rating.
struct MinMaxTorqueResult {
  MinMaxTorqueStatus status = MinMaxTorqueStatus::Failed;
  double load_ratio = 0;      ///< s* = min over λ of max_i |τ_i| / rating_i (≤ 1: every motor within rating)
  int binding_joint = -1;     ///< module whose bound limits s* most (largest dual weight), -1 when s* = 0
  Eigen::VectorXd tau;        ///< N m, module order: τ = M q̈ + h − Gᵀλ at the optimum
  Eigen::VectorXd lambda;     ///< 6L, the constraint wrench at the optimum (in the row space of G)
  Eigen::VectorXd qdd;        ///< the consistent q̈ used (as constrainedInverseDynamics())
  double qdd_correction = 0;  ///< ‖Δq̈‖∞ that made the given q̈ consistent
  Eigen::VectorXd weight;     ///< dual weight of each joint's bound (≥ 0, Σ = 1 when s* > 0)
};

/// Constrained inverse dynamics with motor ratings: among all τ = τ₀ − Gᵀλ (τ₀ = rnea(q, q̇, q̈) with q̈ made
/// consistent as in constrainedInverseDynamics()), the one of least load ratio, by the linear program
///     minimise s  subject to  τ = τ₀ + G_kᵀ x,  −s r_i ≤ τ_i ≤ s r_i
/// over x ∈ R^k free (G_k the k independent rows of G, so the LP has no redundant unknowns; λ = −U_k x),
/// solved with CLP (dynamics/src/torque_lp.hpp, shared with contact statics). `rating` (N m, module order,
/// every entry > 0) defaults to model.effort when empty. Fills ld.G, ld.Gdot_qd and data.tau. Allocates
/// (one LP per call). Throws std::invalid_argument on wrong sizes or a rating that is not positive and
/// finite.
MinMaxTorqueResult constrainedMinMaxTorque(const Model& model, Data& data, LoopData& ld,
                                           const Eigen::Ref<const Eigen::VectorXd>& q,
                                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                                           const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                           const Eigen::VectorXd& rating = {},
                                           const Eigen::Vector3d& g_world = kStandardGravity);

struct ConstrainedSimulationRequest {
  SimulationRequest simulation;  ///< dt, t_end, gravity, record_every
  BaumgarteGains gains;          ///< stabilisation (zero: none, the constraint drifts)
  /// After every step, project (q, q̇) back onto the loops (projectOntoLoops()): removes the drift up to
  /// the projection's tolerance, at the cost of a few Newton steps per step.
  bool project = false;
  /// The run stops with status Diverged when ‖r‖∞ exceeds this (m or rad) or the state stops being finite.
  double divergence_residual = 1e-2;
};

/// Completed: ran to t_end. Diverged: the loops came apart (ConstrainedSimulationRequest::
/// divergence_residual) or the state overflowed; the result ends at the last step before that. At a
/// singular configuration (G loses rank there, e.g. the example ring lying flat: first-order mobility 3 of a
/// rigid ring) the acceleration-level constraint does not hold the loop together; projection does.
enum class ConstrainedSimulationStatus { Completed, Diverged };

struct ConstrainedSimulationResult : SimulationResult {
  ConstrainedSimulationStatus status = ConstrainedSimulationStatus::Completed;
  double t_diverged = 0;                  ///< s, the time of the first step that diverged (status Diverged)
  std::vector<double> residual;           ///< ‖r(q)‖∞ per recorded instant (m or rad)
  std::vector<double> velocity_residual;  ///< ‖G(q) q̇‖∞ per recorded instant (m/s or rad/s)
};

/// Fixed-step RK4 of the constrained dynamics from (q0, q̇0) (which should be on the loops:
/// projectOntoLoops()) under `law` (empty: passive, τ = 0); q̈ from constrainedForwardDynamics() with the
/// request's gains. Energy (kinetic + potential, J) as simulate() records it. Throws
/// std::invalid_argument for wrong sizes or a non-positive dt.
ConstrainedSimulationResult simulateConstrained(const Model& model, Data& data, LoopData& ld,
                                                const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0,
                                                const ConstrainedSimulationRequest& request,
                                                const TorqueLaw& law = {});

}  // namespace m2r::dynamics
