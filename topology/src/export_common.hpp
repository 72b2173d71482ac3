#pragma once
// Shared pieces of the URDF and MJCF writers. Internal to the topology library.
#include <cstdio>
#include <string>

#include "m2r/topology/kinematic_tree.hpp"

namespace m2r::detail {

inline std::string num(double v) {
  if (v == 0) return "0";  // no "-0"
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

inline std::string xmlVec(const Eigen::Vector3d& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

inline std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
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
