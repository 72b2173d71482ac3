#pragma once
// The paper's global matrix form and closed-form model (paper Eq. 18–25), kept literal.
//
// This is the reference implementation of the paper: dense 6n x 6n block matrices, one block per link
// body (the n moving bodies 1..n of the tree; the fixed root plays the paper's "base", index 0). It costs
// O(n³) and allocates; use rnea()/crba()/coriolisMatrix() for speed. The tests check one against the other.
//
// Notation (paper → here), tree order (index k = body k+1), tree coordinates q_b = sign_b α_module:
//   s    = diag(s_1..s_n)                     6n x n    joint twists in body frames (constant)
//   M    = diag(M_1..M_n)                     6n x 6n   spatial inertias (constant)
//   Γ    block (i, parent(i)) = Ad_{T_{i,parent(i)}}, zero elsewhere (the OCR shows only the chain case)
//   G    = (I - Γ)⁻¹                          block (i, j) = Ad_{T_{i,j}} when j is on i's path to the root
//   P_0  block i = Ad_{T_{i,0}} for each child i of the root, zero elsewhere          6n x 6
//   ad_{sq̇} = diag(-ad_{s_i q̇_i}),  ad*_V = diag(-ad*_{V_i}) = diag(-ad_{V_i}ᵀ)
//   V = G s q̇                                                                       (Eq. 18)
//   V̇ = G s q̈ + G ad_{sq̇} Γ V + G P_0 V̇_0                                            (Eq. 19)
//   F = Gᵀ M V̇ + Gᵀ ad*_V M V - Gᵀ F^E                                               (Eq. 20)
//   τ = sᵀ F                                                                         (Eq. 21)
//   M(q) = sᵀ Gᵀ M G s                                                               (Eq. 23)
//   C(q, q̇) = sᵀ Gᵀ (M G ad_{sq̇} Γ + ad*_V M) G s                                    (Eq. 24)
//   N(q) = sᵀ Gᵀ M G P_0 V̇_0 - sᵀ Gᵀ F^E                                             (Eq. 25)
// Erratum (sign of F^E): Eq. 13–15 subtract F^e, the wrench the environment applies to the body; Eq. 20
// and 25 add it. Both cannot hold with one definition. We keep Eq. 15's meaning (f_ext acts ON the body,
// as in rnea()) and therefore subtract Gᵀ F^E in Eq. 20 and 25.
// The paper's C of Eq. 24 satisfies C q̇ = the velocity-product torque but not the skew property
// Ṁ - 2C; coriolisMatrix() gives the one that does. Both agree on C q̇.
#include <vector>

#include "m2r/dynamics/model.hpp"

namespace m2r::dynamics {

/// The paper's matrices for one state, and the closed-form model they give. Sized once for a model.
struct GlobalForm {
  explicit GlobalForm(const Model& model);

  // Tree order (paper's notation), see the header comment.
  Eigen::MatrixXd s;        ///< 6n x n, constant
  Eigen::MatrixXd Mb;       ///< 6n x 6n, constant (the paper's bold M)
  Eigen::MatrixXd Gamma;    ///< 6n x 6n
  Eigen::MatrixXd G;        ///< 6n x 6n
  Eigen::MatrixXd P0;       ///< 6n x 6
  Eigen::MatrixXd ad_sqd;   ///< 6n x 6n
  Eigen::MatrixXd ad_V_star;///< 6n x 6n
  Eigen::VectorXd V;        ///< 6n stacked body twists (Eq. 18)
  Eigen::VectorXd Vdot;     ///< 6n stacked body accelerations (Eq. 19; globalInverseDynamics only)
  Eigen::VectorXd F;        ///< 6n stacked joint wrenches (Eq. 20; globalInverseDynamics only)
  Vector6d Vdot0;           ///< base acceleration [-R_world_rootᵀ g; 0] (Eq. 9)
  Eigen::VectorXd FE;       ///< 6n stacked external wrenches on bodies 1..n
  Eigen::MatrixXd M_tree, C_tree;
  Eigen::VectorXd N_tree, tau_tree;
  Eigen::VectorXd q_tree, qd_tree, qdd_tree;

  // Results in MODULE order (see model.hpp).
  Eigen::MatrixXd M;        ///< M(q), kg m²
  Eigen::MatrixXd C;        ///< C(q, q̇) of Eq. 24, N m s
  Eigen::VectorXd N;        ///< N(q), N m
  Eigen::VectorXd tau;      ///< globalInverseDynamics(): τ of Eq. 21, N m
};

/// Builds s, M, Γ, G, P_0 and evaluates M(q), C(q, q̇), N(q) (Eq. 23–25) at motor angles q (rad) and rates
/// q̇ (rad/s), module order. f_ext: nullptr or one wrench per body (root first; the root's is ignored),
/// body frames, acting on the body. Results in gf.M, gf.C, gf.N (module order).
void globalForm(const Model& model, GlobalForm& gf, const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Vector3d& g_world = kStandardGravity,
                const std::vector<Vector6d>* f_ext = nullptr);

/// Inverse dynamics through Eq. 18–21 literally (V, V̇, F stacked, then τ = sᵀ F). Result in gf.tau
/// (module order). Also fills everything globalForm() fills except M, C, N.
const Eigen::VectorXd& globalInverseDynamics(const Model& model, GlobalForm& gf,
                                             const Eigen::Ref<const Eigen::VectorXd>& q,
                                             const Eigen::Ref<const Eigen::VectorXd>& qd,
                                             const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                             const Eigen::Vector3d& g_world = kStandardGravity,
                                             const std::vector<Vector6d>* f_ext = nullptr);

}  // namespace m2r::dynamics
