#pragma once
// Recursive Newton–Euler inverse dynamics on a multi-branch tree (paper Eq. 9–17).
#include <vector>

#include "m2r/dynamics/data.hpp"

namespace m2r::dynamics {

/// Joint torques τ = M(q) q̈ + C(q, q̇) q̇ + N(q) that produce q̈ at (q, q̇).
///
/// q, qd, qdd: motor angles α (rad), rates (rad/s), accelerations (rad/s²), one per module in assembly
/// order. g_world: gravity in the world frame (m/s²); the root sits at model.T_world_root, so the base
/// acceleration of Eq. 9 is V̇_0 = [-R_world_rootᵀ g; 0].
/// Forward pass (Eq. 9–11): T_{p,b} = T_{p,b}(0) e^{ŝ q}, V_b = Ad_{T_{b,p}} V_p + s q̇,
/// V̇_b = s q̈ + Ad_{T_{b,p}} V̇_p + ad_{V_b} s q̇. Backward pass (Eq. 15–17), every branch at once:
/// F_b = Σ_children Ad_{T_{c,b}}ᵀ F_c - F^e_b + M_b V̇_b - ad*_{V_b}(M_b V_b), τ_b = s_bᵀ F_b.
/// Result: data.tau (N m, module order, τ_module = sign · τ_tree); also fills data.T_parent_body, data.V,
/// data.A, data.F (body frames; data.F[0] is the wrench the world applies to the root).
/// Allocates nothing. Throws std::invalid_argument on wrong sizes.
const Eigen::VectorXd& rnea(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& qdd,
                            const Eigen::Vector3d& g_world = kStandardGravity);

/// Same with an external wrench F^e_b = [f; n] acting ON each link body (root first, nbodies entries), in
/// the body frame, about the body frame origin (N, N m). It enters Eq. 15 as -F^e_b.
const Eigen::VectorXd& rnea(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& qdd,
                            const std::vector<Vector6d>& f_ext, const Eigen::Vector3d& g_world = kStandardGravity);

}  // namespace m2r::dynamics
