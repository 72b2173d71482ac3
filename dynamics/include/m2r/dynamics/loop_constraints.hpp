#pragma once
// The closing docks of a loop assembly as 6-D constraints on the spanning tree (docs/dynamics.md, "Closed
// loops"): residual, constraint Jacobian G(q), its rate term Ġ(q, q̇) q̇, numerical rank and mobility, and the
// projection of a state onto the constraint manifold.
//
// Loop l (model.loops[l]) docks its passive frame P (a module frame of body_passive) onto its active frame A
// (a module frame of body_active) at the constant pose T_AP* = loops[l].T_active_passive. At motor angles q
// the passive frame's pose in the active frame is T_AP(q); the loop error is the pose of the actual passive
// frame in its docked pose, E_l = T_AP*⁻¹ T_AP(q), and the residual is its log map
//     r_l = log(E_l) = [v; w] ∈ R⁶   (m and rad, in the passive frame P; zero iff the dock meets).
// The constraint Jacobian maps joint rates to the twist of P relative to A, expressed in P:
//     G_l q̇ = V_P − Ad_{T_PA} V_A = Ad_{T_P,root} (V^s_P − V^s_A)        (body twists V_P, V_A; root-frame
//                                                                        spatial twists V^s),
// i.e. G_l = J_P − Ad_{T_PA} J_A, the body Jacobian of the passive side minus the active side's, both in P.
// Joints on the common path from the root cancel. G_l = E_l⁻¹ dE_l/dq, so dr_l/dq = J_r⁻¹(r_l) G_l with the
// right Jacobian of SE(3): equal to G_l where the loop is closed (r = 0). Rows are stacked loop by loop:
// G is 6L × nq, in module order (columns like every joint-space matrix of the model, see model.hpp).
//
// Constraint wrench. A wrench λ_l = [f; n] in P, about P's origin, that the active side exerts on the
// passive side (and −λ_l on the active side) enters the joint space as Gᵀλ: M q̈ + C q̇ + N = τ + Gᵀλ.
#include <vector>

#include "m2r/dynamics/data.hpp"

namespace m2r::dynamics {

/// Relative tolerance of the numerical rank of G: singular values σ_i ≤ kLoopRankTolerance · σ_max count
/// as zero (the same 1e-9 the enumeration's loop rank uses with its LU, topology/src/enumeration_rings.cpp).
/// G mixes units (linear rows in m/rad, angular rows in rad/rad); for M²rBot's 0.1 m edge the smallest
/// non-zero singular value of the examples is far above 1e-9 · σ_max.
inline constexpr double kLoopRankTolerance = 1e-9;

/// Workspace and results of the loop algorithms, sized once for a Model (like Data). One per thread.
struct LoopData {
  explicit LoopData(const Model& model);

  int model_nq = 0;     ///< model.nq at construction
  int model_nloops = 0; ///< model.loops.size() at construction

  // ---- Results ----
  Eigen::VectorXd residual;  ///< loopResidual(): r, 6L (m, rad), loop by loop, each in its passive frame
  Eigen::MatrixXd G;         ///< loopJacobian(): G(q), 6L x nq (module order), rows in the passive frames
  Eigen::VectorXd Gdot_qd;   ///< loopJacobianDerivative(): Ġ(q, q̇) q̇, 6L (m/s², rad/s²)
  // singular_values, rank and mobility are also written by the constrained solvers (their G).
  Eigen::VectorXd singular_values;  ///< loopRank(): σ of G, descending (min(6L, nq) of them)
  int rank = 0;                     ///< loopRank(): numerical rank of G
  int mobility = 0;                 ///< loopRank(): nq − rank

  // ---- Results of the constrained dynamics (constrained_dynamics.hpp) ----
  Eigen::VectorXd ddq;       ///< q̈ (rad/s², module order): forward dynamics' result, inverse dynamics' input used
  Eigen::VectorXd lambda;    ///< constraint wrench, 6L (N, N m), on the passive side, in the passive frames
  Eigen::VectorXd tau;       ///< constrainedInverseDynamics(): minimum-norm joint torques, N m
  double gamma_error = 0;    ///< constrainedForwardDynamics(): ‖G q̈ − γ‖∞ (0 unless γ leaves the range of G)
  double qdd_correction = 0; ///< constrainedInverseDynamics(): ‖Δq̈‖∞ that made the given q̈ consistent

  // ---- Scratch ----
  std::vector<Eigen::Isometry3d> T_root_body;  ///< pose of each body in the root frame
  std::vector<Vector6d> Vs;                    ///< spatial twist of each body, root frame
  std::vector<Vector6d> S, dS;                 ///< joint column of each body (root frame) and its rate
  Eigen::VectorXd gamma;                       ///< constraint acceleration γ, 6L
};

/// Throws std::invalid_argument naming `function` when `ld` was made for a model of another size.
void checkLoopData(const Model& model, const LoopData& ld, const char* function);

/// SE(3) log map of a pose, as a twist [v; w] (m, rad) in the pose's own frame: exp(log(T)^) = T.
/// |w| ≤ π; near |w| = π the axis is taken from the rotation matrix.
Vector6d logSE3(const Eigen::Isometry3d& T);

/// Residual r(q) of every loop (see the file comment), into ld.residual (6L; empty for a tree).
/// q: motor angles (rad, module order). Throws std::invalid_argument on wrong sizes.
const Eigen::VectorXd& loopResidual(const Model& model, LoopData& ld, const Eigen::Ref<const Eigen::VectorXd>& q);

/// Constraint Jacobian G(q) (6L x nq, module order), into ld.G. Also fills ld.T_root_body and ld.S.
const Eigen::MatrixXd& loopJacobian(const Model& model, LoopData& ld, const Eigen::Ref<const Eigen::VectorXd>& q);

/// G(q) into ld.G and its rate term Ġ(q, q̇) q̇ (6L) into ld.Gdot_qd: the relative acceleration of P with
/// respect to A (in P) is G q̈ + Ġ q̇. With root-frame joint columns S_j, their rates Ṡ_j = ad_{V^s_j} S_j
/// and X = Σ_{j→P} S_j q̇_j − Σ_{j→A} S_j q̇_j: Ġ q̇ = Ad_{T_P,root}(Σ_{j→P} Ṡ_j q̇_j − Σ_{j→A} Ṡ_j q̇_j −
/// ad_{V^s_P} X).
const Eigen::VectorXd& loopJacobianDerivative(const Model& model, LoopData& ld,
                                              const Eigen::Ref<const Eigen::VectorXd>& q,
                                              const Eigen::Ref<const Eigen::VectorXd>& qd);

/// Numerical rank of ld.G (call loopJacobian() first) by SVD: σ_i > rel_tol · σ_max (and σ_max > 0).
/// Writes ld.singular_values, ld.rank and ld.mobility = nq − rank; returns the rank. A tree has rank 0.
int loopRank(const Model& model, LoopData& ld, double rel_tol = kLoopRankTolerance);

/// The constrained model's summary at q: G(q), its rank and the loop mobility (nq − rank).
struct LoopSummary {
  Eigen::MatrixXd G;  ///< 6L x nq, module order
  Eigen::VectorXd singular_values;
  int rank = 0;
  int mobility = 0;
};
LoopSummary loopSummary(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                        double rel_tol = kLoopRankTolerance);

struct LoopProjectionRequest {
  double tolerance = 1e-12;  ///< stop when ‖r‖∞ ≤ tolerance (m, rad)
  int max_iterations = 50;
};

enum class LoopProjectionStatus { Converged, NotConverged };

struct LoopProjectionResult {
  LoopProjectionStatus status = LoopProjectionStatus::NotConverged;
  int iterations = 0;
  double residual = 0;  ///< ‖r‖∞ at the returned q
};

/// Moves q onto the constraint manifold (r(q) = 0) by Newton steps on SE(3): E(q + Δq) ≈ E(q) exp(G Δq), so
/// Δq = −G⁺ r makes the linearised error vanish (G⁺ the SVD pseudo-inverse with kLoopRankTolerance:
/// minimum-norm steps, so q stays near its start); then q̇ onto the tangent space: q̇ ← (I − G⁺G) q̇ (the nearest q̇ with
/// G q̇ = 0). qd may be empty (then only q is projected). In place. NotConverged is a status, not an error
/// (q is far from any closed configuration, e.g. the loop cannot close there).
LoopProjectionResult projectOntoLoops(const Model& model, LoopData& ld, Eigen::VectorXd& q, Eigen::VectorXd* qd,
                                      const LoopProjectionRequest& request = {});

}  // namespace m2r::dynamics
