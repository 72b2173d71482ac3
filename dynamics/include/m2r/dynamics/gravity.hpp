#pragma once
// Gravity torques N(q) and the nonlinear effects C(q, q̇) q̇ + N(q), both by RNEA (Eq. 25 without F^E).
#include "m2r/dynamics/data.hpp"

namespace m2r::dynamics {

/// N(q): torques (N m, module order) that balance gravity g_world (world frame, m/s²) at motor angles q
/// (rad): RNEA with q̇ = q̈ = 0. Result in data.g. Allocates nothing.
const Eigen::VectorXd& gravity(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Vector3d& g_world = kStandardGravity);

/// C(q, q̇) q̇ + N(q) (N m, module order): RNEA with q̈ = 0. Result in data.nle. Allocates nothing.
const Eigen::VectorXd& nonlinearEffects(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qd,
                                        const Eigen::Vector3d& g_world = kStandardGravity);

}  // namespace m2r::dynamics
