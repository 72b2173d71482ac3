#pragma once
// Mechanical energy of the assembly, for the conservation check of passive simulation.
#include "m2r/dynamics/data.hpp"

namespace m2r::dynamics {

/// Kinetic energy ½ Σ_b V_bᵀ M_b V_b (J) at (q, q̇) (module order). Fills data.T_parent_body, data.V.
double kineticEnergy(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd);

/// Potential energy -Σ_b m_b g_worldᵀ p_world_com_b (J; zero at the world origin) at q. Fills
/// data.T_parent_body, data.T_root_body.
double potentialEnergy(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Vector3d& g_world = kStandardGravity);

}  // namespace m2r::dynamics
