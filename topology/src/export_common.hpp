#pragma once
// Shared pieces of the URDF and MJCF writers (numbers and escaping: m2r/topology/text.hpp). Internal to the
// topology library.
#include <string>

#include "m2r/topology/kinematic_tree.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::detail {

inline std::string xmlVec(const Eigen::Vector3d& v) {
  return formatNumber(v.x()) + " " + formatNumber(v.y()) + " " + formatNumber(v.z());
}

/// A rotation as MJCF's quat attribute: w x y z.
inline std::string xmlQuat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return formatNumber(q.w()) + " " + formatNumber(q.x()) + " " + formatNumber(q.y()) + " " + formatNumber(q.z());
}

/// Pose of our body frame in the exported link frame: exporters put a non-root link's frame on its joint
/// axis (at the joint's `point`), ours sits at the module frame origin.
inline Eigen::Isometry3d T_link_body(const KinematicTree& tree, int body) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (tree.bodies[body].parent >= 0) T.translation() = -tree.spec().joint.point;
  return T;
}

/// Light tone for U_a, darker for U_b, so exported models show which frame is which.
inline std::string frameColor(const FrameRef& f) { return f.frame == 0 ? "0.85 0.55 0.2 1" : "0.3 0.45 0.75 1"; }

}  // namespace m2r::detail
