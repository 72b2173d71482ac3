#pragma once
// The automatic model's front half: link bodies and the kinematic tree over them (the paper's Sections 2 and 3.1, Eq. 3–8).
//
// A link body is a rigid cluster of module frames between joints. The body that holds the base's frame 0
// is the root, fixed to the world. Every other body hangs from its parent body by exactly one module's
// joint; that module "moves" the body. Bodies are stored in depth-first order from the root, so a body's
// parent always comes before it.
#include <array>
#include <string>
#include <vector>

#include "m2r/topology/assembly.hpp"

namespace m2r {

/// One module frame: module index and frame index (0 = a / U_a, 1 = b / U_b).
struct FrameRef {
  int module = -1;
  int frame = -1;
  bool operator==(const FrameRef&) const = default;
};

struct LinkBody {
  /// The frames welded into this body. frames[0] is the body's reference frame.
  std::vector<FrameRef> frames;
  /// Pose of each frame in the body's reference frame (constant).
  std::vector<Eigen::Isometry3d> T_body_frame;

  double mass = 0;                                     ///< kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();       ///< in the body frame, m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();   ///< about the COM, body axes (parallel-axis included)

  int parent = -1;    ///< parent body, -1 for the root
  int module = -1;    ///< the module whose joint joins this body to its parent (-1 for the root)
  /// q = sign * alpha[module]: +1 when the path from the base enters the module through frame 0 (U_a) and
  /// leaves through frame 1 (U_b), -1 the other way round (Eq. 12).
  int sign = +1;
  /// Pose of the joint-side frame (the module's frame in the parent body) in the parent's body frame.
  Eigen::Isometry3d T_parent_joint = Eigen::Isometry3d::Identity();
  /// Joint twist [v; w] in this body's frame; T_parent_body(q) = T_parent_joint * exp(twist^ * q).
  Vector6d twist = Vector6d::Zero();
  std::vector<int> children;
};

/// A loop-closing dock of a loop assembly: it is not part of the tree, only a constraint.
struct LoopClosure {
  int connection = -1;
  FrameRef active, passive;
  Eigen::Isometry3d T_active_passive = Eigen::Isometry3d::Identity();  ///< required pose
};

struct KinematicTree {
  std::shared_ptr<const Assembly> assembly;
  std::vector<LinkBody> bodies;                    ///< depth-first from the root (body 0)
  std::vector<int> body_of_module;                 ///< body moved by module m's joint
  std::vector<std::array<int, 2>> body_of_frame;   ///< body holding frame f of module m
  std::vector<std::array<int, 2>> slot_of_frame;   ///< index of that frame in the body's frame list
  std::vector<LoopClosure> loops;

  int numJoints() const { return static_cast<int>(body_of_module.size()); }
  int numBodies() const { return static_cast<int>(bodies.size()); }
  const ModuleSpec& spec() const { return *assembly->spec; }
  /// "m1.a", "m2.b"
  std::string frameName(const FrameRef& f) const;
  /// Pose of a frame in the body that holds it.
  const Eigen::Isometry3d& T_body_frame(const FrameRef& f) const {
    return bodies[body_of_frame[f.module][f.frame]].T_body_frame[slot_of_frame[f.module][f.frame]];
  }
};

/// Builds link bodies and the tree from a valid assembly (the base's frame 0 is the root's reference).
KinematicTree buildKinematicTree(const Assembly& assembly);
KinematicTree buildKinematicTree(std::shared_ptr<const Assembly> assembly);

}  // namespace m2r
