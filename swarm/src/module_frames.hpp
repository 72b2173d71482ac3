#pragma once
// World poses of a module's frames and faces from its frame-0 pose and motor angle, as the module file
// defines them (docs/module-model.md): frame 1 = frame 0 * expRevolute(joint.axis, joint.point, alpha),
// a face = its frame * T_frame_face. Internal to the swarm library (sensors.cpp, latch.cpp).
#include <Eigen/Geometry>

#include "m2r/topology/module_spec.hpp"
#include "m2r/topology/se3.hpp"

namespace m2r::swarm::detail {

inline Eigen::Isometry3d T_world_frame(const ModuleSpec& spec, const Eigen::Isometry3d& T_world_module, double alpha,
                                       int frame) {
  if (frame == 0) return T_world_module;
  return T_world_module * expRevolute(spec.joint.axis, spec.joint.point, alpha);
}

inline Eigen::Isometry3d T_world_face(const ModuleSpec& spec, const Eigen::Isometry3d& T_world_module, double alpha,
                                      int face) {
  const FaceSpec& f = spec.face(face);
  return T_world_frame(spec, T_world_module, alpha, f.frame) * f.T_frame_face;
}

}  // namespace m2r::swarm::detail
