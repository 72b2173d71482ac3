#include "floating_common.hpp"

namespace m2r::dynamics {

const Eigen::MatrixXd& crbaFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
  checkData(model, data, "crbaFloating");
  detail::checkFloatingSize(model, q.size(), 7, "crbaFloating", "q");
  detail::readRootPose(q, data.T_world_root, "crbaFloating");
  data.M.setZero();  // joints on different branches do not couple; those entries are never written below
  data.Ic[0] = model.inertia_compact[0];
  for (int b = 1; b < model.nbodies; ++b) {
    detail::jointPose(model, b, model.sign[b] * q[7 + model.module[b]], data.T_parent_body[b]);
    data.Ic[b] = model.inertia_compact[b];
  }
  // Composite inertias, tips to base, the root's included: it is the base block.
  for (int b = model.nbodies - 1; b >= 1; --b)
    detail::addTo(data.Ic[model.parent[b]], detail::toParent(data.T_parent_body[b], data.Ic[b]));
  data.M.topLeftCorner<6, 6>() = detail::matrix(data.Ic[0]);
  // toParent() keeps Io symmetric only to rounding; the result promises both triangles equal.
  const Eigen::Matrix3d& Io = data.Ic[0].Io;
  data.M.block<3, 3>(3, 3) = 0.5 * (Io + Io.transpose());
  // Column j: the wrench Ic_j s_j carried up the path to the root; at the root it is the base rows.
  for (int j = 1; j < model.nbodies; ++j) {
    const int cj = 6 + model.module[j];
    const double sj = model.sign[j];
    Vector6d F = detail::apply(data.Ic[j], model.twist[j]);
    data.M(cj, cj) = model.twist[j].dot(F);
    int i = j;
    for (; model.parent[i] > 0;) {
      F = detail::forceToParent(data.T_parent_body[i], F);
      i = model.parent[i];
      const int ci = 6 + model.module[i];
      const double v = sj * model.sign[i] * model.twist[i].dot(F);
      data.M(ci, cj) = v;
      data.M(cj, ci) = v;
    }
    F = sj * detail::forceToParent(data.T_parent_body[i], F);
    data.M.block<6, 1>(0, cj) = F;
    data.M.block<1, 6>(cj, 0) = F.transpose();
  }
  return data.M;
}

}  // namespace m2r::dynamics
