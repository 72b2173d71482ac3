#pragma once
// The Coriolis matrix C(q, q̇) with Ṁ - 2C skew-symmetric (Echeandia & Wensing 2021; the factorisation of
// Pinocchio's computeCoriolisMatrix). Its product C q̇ equals the paper's Eq. 24 term, but the paper's
// C matrix itself is a different factorisation that does not have the skew property.
#include "m2r/dynamics/data.hpp"

namespace m2r::dynamics {

/// C(q, q̇) (N m s, nq x nq, module order) such that C q̇ is the velocity-product torque of rnea() and
/// Ṁ = C + Cᵀ. With every quantity in the (inertial) root frame, joint column J_j, its rate
/// J̇_j = V_j × J_j, body inertia I_k and B_k = ½[(V_k ×*) I_k - I_k (V_k ×) + (I_k V_k) ×̄*]:
/// C = Σ_k J_kᵀ (I_k J̇_k + B_k J_k), evaluated with composite sums over subtrees.
/// Result in data.C; also fills data.T_parent_body, data.T_root_body, data.V. Allocates nothing.
const Eigen::MatrixXd& coriolisMatrix(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                      const Eigen::Ref<const Eigen::VectorXd>& qd);

}  // namespace m2r::dynamics
