#include "m2r/dynamics/energy.hpp"

#include "spatial.hpp"

namespace m2r::dynamics {

double kineticEnergy(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd) {
  checkData(model, data, "kineticEnergy");
  detail::checkSize(model, q.size(), "kineticEnergy", "q");
  detail::checkSize(model, qd.size(), "kineticEnergy", "qd");
  data.V[0].setZero();
  double e = 0;
  for (int b = 1; b < model.nbodies; ++b) {
    const double s = model.sign[b];
    const int k = model.module[b];
    detail::jointPose(model, b, s * q[k], data.T_parent_body[b]);
    data.V[b] = detail::motionToChild(data.T_parent_body[b], data.V[model.parent[b]]) + model.twist[b] * (s * qd[k]);
    e += 0.5 * data.V[b].dot(detail::apply(model.inertia_compact[b], data.V[b]));
  }
  return e;
}

double potentialEnergy(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Vector3d& g_world) {
  checkData(model, data, "potentialEnergy");
  detail::checkSize(model, q.size(), "potentialEnergy", "q");
  data.T_root_body[0].setIdentity();
  Eigen::Vector3d h_root = model.mass[0] * model.com[0];  // Σ m c in the root frame
  for (int b = 1; b < model.nbodies; ++b) {
    detail::jointPose(model, b, model.sign[b] * q[model.module[b]], data.T_parent_body[b]);
    data.T_root_body[b] = data.T_root_body[model.parent[b]] * data.T_parent_body[b];
    h_root += model.mass[b] * (data.T_root_body[b] * model.com[b]);
  }
  const Eigen::Vector3d h_world = model.T_world_root.linear() * h_root + model.totalMass() * model.T_world_root.translation();
  return -g_world.dot(h_world);
}

}  // namespace m2r::dynamics
