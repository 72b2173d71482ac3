#pragma once
// The fast path for static holding (q̇ = q̈ = 0): the torque each motor must exert to hold the assembly
// still at q. This is what topology enumeration calls millions of times.
#include "m2r/dynamics/data.hpp"

namespace m2r::dynamics {

/// Holding torques (N m, module order) at motor angles q (rad) under g_world (world frame, m/s²); equal
/// to gravity() but computed from subtree masses and first moments only (no 6x6 algebra):
/// τ_b = s_bᵀ [-m_sub g_b; -h_sub × g_b], with g_b gravity in body b's frame and m_sub, h_sub the mass
/// and first moment (kg m, body frame) of the subtree hanging from joint b.
/// Result in data.tau_static. Allocates nothing, never throws for a correctly sized q.
const Eigen::VectorXd& staticHoldingTorques(const Model& model, Data& data,
                                            const Eigen::Ref<const Eigen::VectorXd>& q,
                                            const Eigen::Vector3d& g_world = kStandardGravity);

/// Smallest margin min_m (rating_m - |τ_m|) of static holding at q (N m; negative: some motor is
/// overloaded). Calls staticHoldingTorques().
double staticHoldingMargin(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Vector3d& g_world = kStandardGravity);

}  // namespace m2r::dynamics
