#include "m2r/topology/forward_kinematics.hpp"

#include <stdexcept>

namespace m2r {

KinematicsData::KinematicsData(const KinematicTree& tree)
    : T_world_body(tree.bodies.size(), Eigen::Isometry3d::Identity()),
      T_world_frame(tree.body_of_module.size(), {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()}),
      p_world_com(tree.bodies.size(), Eigen::Vector3d::Zero()),
      q(tree.bodies.size(), 0.0) {}

void forwardKinematics(const KinematicTree& tree, KinematicsData& data, const Eigen::VectorXd& alpha) {
  if (alpha.size() != tree.numJoints())
    throw std::invalid_argument("forwardKinematics: expected " + std::to_string(tree.numJoints()) +
                                " joint angles (one per module), got " + std::to_string(alpha.size()));
  const JointSpec& joint = tree.spec().joint;
  for (size_t k = 0; k < tree.bodies.size(); ++k) {
    const LinkBody& b = tree.bodies[k];
    if (b.parent < 0) {
      data.T_world_body[k] = tree.assembly->T_world_base;
      data.q[k] = 0;
    } else {
      data.q[k] = b.sign * alpha[b.module];
      data.T_world_body[k] =
          data.T_world_body[b.parent] * b.T_parent_joint * expRevolute(joint.axis, joint.point, data.q[k]);
    }
    data.p_world_com[k] = data.T_world_body[k] * b.com;
    for (size_t i = 0; i < b.frames.size(); ++i)
      data.T_world_frame[b.frames[i].module][b.frames[i].frame] = data.T_world_body[k] * b.T_body_frame[i];
  }
}

Eigen::Isometry3d T_world_face(const KinematicTree& tree, const KinematicsData& data, int module, int face) {
  const FaceSpec& f = tree.spec().face(face);
  return data.T_world_frame[module][f.frame] * f.T_frame_face;
}

std::vector<std::pair<double, double>> loopClosureErrors(const KinematicTree& tree, const KinematicsData& data) {
  std::vector<std::pair<double, double>> out;
  for (const LoopClosure& l : tree.loops) {
    const Eigen::Isometry3d have = data.T_world_frame[l.active.module][l.active.frame].inverse() *
                                   data.T_world_frame[l.passive.module][l.passive.frame];
    out.emplace_back((have.translation() - l.T_active_passive.translation()).norm(),
                     (have.linear() - l.T_active_passive.linear()).norm());
  }
  return out;
}

Eigen::Vector3d p_world_com(const KinematicTree& tree, const KinematicsData& data) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double m = 0;
  for (size_t k = 0; k < tree.bodies.size(); ++k) {
    c += tree.bodies[k].mass * data.p_world_com[k];
    m += tree.bodies[k].mass;
  }
  return c / m;
}

}  // namespace m2r
