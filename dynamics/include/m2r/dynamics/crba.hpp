#pragma once
// Composite rigid body algorithm: the joint-space mass matrix M(q) of Eq. 23 in O(n·depth).
#include "m2r/dynamics/data.hpp"

namespace m2r::dynamics {

/// M(q) (kg m², nq x nq, module order, both triangles filled) at motor angles q (rad, module order).
/// Composite inertias Ic_b = M_b + Σ_children Ad_{T_{c,b}}ᵀ Ic_c Ad_{T_{c,b}} (tips to base); then
/// M(i, j) = s_iᵀ Ad_{T_{j,i}}ᵀ Ic_j s_j for every ancestor i of j, times sign_i sign_j for module order.
/// Result in data.M; also fills data.T_parent_body and data.Ic. Allocates nothing.
const Eigen::MatrixXd& crba(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q);

}  // namespace m2r::dynamics
