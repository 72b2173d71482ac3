#pragma once
// World poses of one module's frames and faces from its frame-0 (U_a) pose and motor angle, as the module
// file defines them (docs/module-model.md): frame 1 (U_b) = frame 0 * expRevolute(joint.axis, joint.point,
// alpha), a face = its frame * T_frame_face. For code that holds a module as (T_world_module, alpha): the
// planner's WorldState, the swarm recordings, the viewer's data (apps/report/src/viewer_data.cpp).
#include <Eigen/Geometry>

#include "m2r/topology/module_spec.hpp"
#include "m2r/topology/se3.hpp"

namespace m2r {

/// Frame `frame` (0 = U_a, 1 = U_b) of a module whose frame 0 is at T_world_module, motor angle alpha.
inline Eigen::Isometry3d moduleFramePose(const ModuleSpec& spec, const Eigen::Isometry3d& T_world_module, double alpha,
                                         int frame) {
  if (frame == 0) return T_world_module;
  return T_world_module * expRevolute(spec.joint.axis, spec.joint.point, alpha);
}

/// Face `face` (index into spec.faces) of the same module: origin at the face centre, z its outward normal.
inline Eigen::Isometry3d moduleFacePose(const ModuleSpec& spec, const Eigen::Isometry3d& T_world_module, double alpha,
                                        int face) {
  const FaceSpec& f = spec.faces.at(static_cast<size_t>(face));
  return moduleFramePose(spec, T_world_module, alpha, f.frame) * f.T_frame_face;
}

}  // namespace m2r
