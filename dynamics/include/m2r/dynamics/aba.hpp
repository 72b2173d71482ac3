#pragma once
// Articulated body algorithm (Featherstone): forward dynamics q̈ = M⁻¹ (τ - C q̇ - N) in O(n).
#include <vector>

#include "m2r/dynamics/data.hpp"

namespace m2r::dynamics {

/// Joint accelerations (rad/s², module order) produced by the motor torques tau (N m, module order) at
/// (q, q̇), under gravity g_world (world frame, m/s²). Inverts rnea(): rnea(q, q̇, aba(q, q̇, τ)) = τ.
/// Result in data.ddq; also fills data.T_parent_body, data.V, data.A and the articulated inertias.
/// Allocates nothing.
const Eigen::VectorXd& aba(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& tau,
                           const Eigen::Vector3d& g_world = kStandardGravity);

/// Same with an external wrench acting on each body (root first, body frames; see rnea()).
const Eigen::VectorXd& aba(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& tau,
                           const std::vector<Vector6d>& f_ext, const Eigen::Vector3d& g_world = kStandardGravity);

}  // namespace m2r::dynamics
