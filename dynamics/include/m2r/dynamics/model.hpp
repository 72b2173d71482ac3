#pragma once
// The dynamic model of a tree assembly (paper Eq. 4–25): built once from a KinematicTree, immutable.
//
// Bodies are the tree's link bodies in the same depth-first order: body 0 is the root (the base module's
// U_a and everything welded to it), fixed to the world at T_world_root = assembly.T_world_base; body b > 0
// hangs from parent[b] < b by the joint of module[b]. Every quantity of body b is expressed in body b's
// reference frame; twists are V = [v; w] and wrenches F = [f; n] as in the paper.
//
// Joint space. All joint-space vectors and matrices of the public API (q, q̇, q̈, τ, M, C, ...) are in
// MODULE order (the assembly file's order) and in motor angles α. Internally the tree coordinate of body
// b is q_b = sign[b] * α[module[b]] (Eq. 12); the algorithms convert on the way in and out, so that
// τ_module = sign * τ_tree and M_module(i, j) = sign_i sign_j M_tree(i, j).
#include <memory>
#include <string>
#include <vector>

#include "m2r/topology/kinematic_tree.hpp"

namespace m2r::dynamics {

/// Standard gravity in the world frame (z up), m/s².
inline const Eigen::Vector3d kStandardGravity(0.0, 0.0, -9.81);

/// Mass properties of one body in a compact form: mass m, first moment h = m c and the rotational
/// inertia Io about the frame origin, all in the body frame. Equal to the 6x6 spatial inertia
/// [[m 1, -ĥ], [ĥ, Io]] acting on twists [v; w].
struct BodyInertia {
  double m = 0;                                  ///< kg
  Eigen::Vector3d h = Eigen::Vector3d::Zero();   ///< kg m
  Eigen::Matrix3d Io = Eigen::Matrix3d::Zero();  ///< kg m², about the frame origin
};

/// A loop-closing dock of the assembly (KinematicTree::loops), seen from the model's bodies: the spanning
/// tree's algorithms ignore it; the loop's constraint is that the passive frame sits at T_active_passive in
/// the active frame.
struct ModelLoop {
  int connection = -1;                                ///< index into assembly.connections
  int body_active = -1, body_passive = -1;            ///< bodies holding the active and the passive frame
  Eigen::Isometry3d T_active_body_frame = Eigen::Isometry3d::Identity();   ///< active frame in its body
  Eigen::Isometry3d T_passive_body_frame = Eigen::Isometry3d::Identity();  ///< passive frame in its body
  Eigen::Isometry3d T_active_passive = Eigen::Isometry3d::Identity();      ///< the docked pose
};

struct Model {
  int nq = 0;       ///< number of joints = number of modules
  int nbodies = 0;  ///< number of link bodies including the root (nq + 1 for a tree)

  // Per joint, in MODULE order.
  std::vector<std::string> joint_names;  ///< module ids
  Eigen::VectorXd effort;                ///< rated motor torque per module, N m (module file joint.effort)
  Eigen::VectorXd lower, upper;          ///< joint limits on α, rad
  Eigen::VectorXd velocity_limit;        ///< rad/s
  std::vector<int> body_of_module;       ///< body moved by module m's joint

  // Per body, index 0 = root (its joint entries are unused: module -1, sign +1, twist 0).
  std::vector<int> parent;                       ///< -1 for the root
  std::vector<std::vector<int>> children;
  std::vector<int> module;                       ///< module whose joint moves the body (-1 for the root)
  std::vector<double> sign;                      ///< q_b = sign * α[module] (+1 / -1)
  std::vector<Eigen::Isometry3d> T_parent_joint; ///< joint frame in the parent body frame (constant)
  std::vector<Vector6d> twist;                   ///< joint twist s_b = [v; w] in the body frame
  std::vector<Matrix6d> inertia;                 ///< spatial inertia M_b (6x6, for [v; w]) in the body frame
  std::vector<BodyInertia> inertia_compact;      ///< the same, compact
  std::vector<double> mass;                      ///< kg
  std::vector<Eigen::Vector3d> com;              ///< m, body frame

  /// The revolute joint: T_joint_body(q) = expRevolute(joint_axis, joint_point, q), in the joint frame.
  Eigen::Vector3d joint_axis = Eigen::Vector3d::UnitX();
  Eigen::Vector3d joint_point = Eigen::Vector3d::Zero();
  /// joint_axis == x and joint_point == 0 (M²rBot): the algorithms take a faster path for the joint pose.
  bool joint_is_x = false;

  /// Pose of the root body frame in the world (= assembly.T_world_base).
  Eigen::Isometry3d T_world_root = Eigen::Isometry3d::Identity();

  /// Loop-closing docks, empty for a tree. The bodies and every algorithm above are the spanning tree's
  /// (KinematicTree); a closure is a constraint on top of it.
  std::vector<ModelLoop> loops;

  /// The tree the model was built from (names, frames, forward kinematics).
  std::shared_ptr<const KinematicTree> tree;

  double totalMass() const;
  /// Tree coordinate of body b > 0 for motor angles α (module order).
  double treeCoordinate(int b, const Eigen::Ref<const Eigen::VectorXd>& alpha) const {
    return sign[b] * alpha[module[b]];
  }
};

/// Builds the model of an assembly: the spanning tree's bodies and joints (KinematicTree), and its
/// loop-closing docks in `loops`. RNEA as written in the paper (Eq. 9–17) is the tree's; a caller that
/// cannot treat the loops' constraints calls requireTree() first.
Model buildModel(const KinematicTree& tree);
Model buildModel(std::shared_ptr<const KinematicTree> tree);

/// Throws InputError naming the assembly file, the line of the first loop-closing dock and `what` (e.g.
/// "m2r check") when the model has loops.
void requireTree(const Model& model, const std::string& what);

/// Gravity expressed in the root body frame, m/s²: R_world_rootᵀ g_world.
Eigen::Vector3d gravityInRoot(const Model& model, const Eigen::Vector3d& g_world);

}  // namespace m2r::dynamics
