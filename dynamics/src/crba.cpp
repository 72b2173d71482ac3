#include "m2r/dynamics/crba.hpp"

#include "spatial.hpp"

namespace m2r::dynamics {

const Eigen::MatrixXd& crba(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
  checkData(model, data, "crba");
  detail::checkSize(model, q.size(), "crba", "q");
  data.M.setZero();  // joints on different branches do not couple; those entries are never written below
  for (int b = 1; b < model.nbodies; ++b) {
    detail::jointPose(model, b, model.sign[b] * q[model.module[b]], data.T_parent_body[b]);
    data.Ic[b] = model.inertia_compact[b];
  }
  // Composite inertias, tips to base. The root's is not needed: its joint does not exist.
  for (int b = model.nbodies - 1; b >= 1; --b) {
    const int p = model.parent[b];
    if (p > 0) detail::addTo(data.Ic[p], detail::toParent(data.T_parent_body[b], data.Ic[b]));
  }
  // Column j: the wrench Ic_j s_j carried up the path to the root.
  for (int j = 1; j < model.nbodies; ++j) {
    const int kj = model.module[j];
    const double sj = model.sign[j];
    Vector6d F = detail::apply(data.Ic[j], model.twist[j]);
    data.M(kj, kj) = model.twist[j].dot(F);
    for (int i = j; model.parent[i] > 0;) {
      F = detail::forceToParent(data.T_parent_body[i], F);
      i = model.parent[i];
      const int ki = model.module[i];
      const double v = sj * model.sign[i] * model.twist[i].dot(F);
      data.M(ki, kj) = v;
      data.M(kj, ki) = v;
    }
  }
  return data.M;
}

}  // namespace m2r::dynamics
