#pragma once
// Forward kinematics of a kinematic tree (Eq. 1, 3): poses of every body, frame, face and COM.
#include <vector>

#include "m2r/topology/kinematic_tree.hpp"

namespace m2r {

/// Buffers for one forward-kinematics call, sized once for a tree.
struct KinematicsData {
  explicit KinematicsData(const KinematicTree& tree);
  std::vector<Eigen::Isometry3d> T_world_body;          ///< per body
  std::vector<std::array<Eigen::Isometry3d, 2>> T_world_frame;  ///< per module: [U_a, U_b]
  std::vector<Eigen::Vector3d> p_world_com;              ///< per body COM, m
  std::vector<double> q;                                 ///< tree joint coordinates sign * alpha, per body
};

/// Fills `data` for motor angles `alpha` (rad, one per module in assembly order).
/// Throws std::invalid_argument when alpha has the wrong size.
void forwardKinematics(const KinematicTree& tree, KinematicsData& data, const Eigen::VectorXd& alpha);

/// Pose of a face frame of a module (after forwardKinematics).
Eigen::Isometry3d T_world_face(const KinematicTree& tree, const KinematicsData& data, int module, int face);

/// Residual of each loop closure: ||p error|| (m) and ||R error|| (Frobenius), after forwardKinematics.
std::vector<std::pair<double, double>> loopClosureErrors(const KinematicTree& tree, const KinematicsData& data);

/// Whole-assembly centre of mass in the world frame, after forwardKinematics.
Eigen::Vector3d p_world_com(const KinematicTree& tree, const KinematicsData& data);

}  // namespace m2r
