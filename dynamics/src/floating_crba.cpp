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
  // The base block [[m 1, -ĥ], [ĥ, Io]], written entry by entry (Eigen's block assignment into the dynamic
  // M is not inlined here, perf). toParent() keeps Io symmetric only to rounding; the result promises both
  // triangles equal.
  const BodyInertia& I0 = data.Ic[0];
  Eigen::MatrixXd& M = data.M;
  const Eigen::Matrix3d hh = hat(I0.h);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      M(r, c) = r == c ? I0.m : 0.0;
      M(r, 3 + c) = -hh(r, c);
      M(3 + r, c) = hh(r, c);
      M(3 + r, 3 + c) = 0.5 * (I0.Io(r, c) + I0.Io(c, r));
    }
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
