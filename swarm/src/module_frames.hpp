#pragma once
// World poses of a module's frames and faces from its frame-0 pose and motor angle, as the module file
// defines them (docs/module-model.md): frame 1 = frame 0 * expRevolute(joint.axis, joint.point, alpha),
// a face = its frame * T_frame_face (topology/module_pose.hpp). Internal to the swarm library (sensors.cpp,
// latch.cpp).
#include <Eigen/Geometry>

#include "m2r/topology/module_pose.hpp"

namespace m2r::swarm::detail {

inline Eigen::Isometry3d T_world_frame(const ModuleSpec& spec, const Eigen::Isometry3d& T_world_module, double alpha,
                                       int frame) {
  return moduleFramePose(spec, T_world_module, alpha, frame);
}

inline Eigen::Isometry3d T_world_face(const ModuleSpec& spec, const Eigen::Isometry3d& T_world_module, double alpha,
                                      int face) {
  const FaceSpec& f = spec.face(face);
  return moduleFramePose(spec, T_world_module, alpha, f.frame) * f.T_frame_face;
}

}  // namespace m2r::swarm::detail
