#pragma once
// Jacobian of a point of a link body, fixed base (the floating base's is jacobianFloating(),
// floating_base.hpp).
#include "m2r/dynamics/data.hpp"

namespace m2r::dynamics {

/// 6 x nq Jacobian with [ṗ_world; ω_world] = J α̇ (α̇ in rad/s, module order): ṗ_world is the WORLD-frame
/// velocity (m/s) of the point p_body (m, in the frame of link body `body`, 0 = root) and ω_world the body's
/// angular velocity (rad/s) in the WORLD frame; the root sits at model.T_world_root. Column m is module m's
/// joint: zero unless module m's joint lies on the path from `body` to the root; otherwise, for that joint's
/// body j with twist s_j = [v_s; ω_s] (body frame) and sign σ_j (Eq. 12),
/// σ_j [R_wj v_s + (R_wj ω_s) × (p_world - o_j); R_wj ω_s].
/// Result in data.J_point; also fills data.T_parent_body and data.T_root_body for bodies 0..body.
/// Allocates nothing. Throws std::invalid_argument for a body outside [0, nbodies) or a wrong size of q.
const Eigen::MatrixXd& jacobian(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q, int body,
                                const Eigen::Vector3d& p_body);

}  // namespace m2r::dynamics
