#include "m2r/dynamics/rnea.hpp"

#include "spatial.hpp"

namespace m2r::dynamics {

const Eigen::VectorXd& rnea(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& qdd,
                            const Eigen::Vector3d& g_world) {
  return rnea(model, data, q, qd, qdd, data.f_zero, g_world);
}

const Eigen::VectorXd& rnea(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& qdd,
                            const std::vector<Vector6d>& f_ext, const Eigen::Vector3d& g_world) {
  detail::checkSize(model, q.size(), "rnea", "q");
  detail::checkSize(model, qd.size(), "rnea", "qd");
  detail::checkSize(model, qdd.size(), "rnea", "qdd");
  detail::checkWrenches(model, f_ext, "rnea");
  using detail::apply;

  // Root: fixed, V_0 = 0, V̇_0 = the base accelerating up at g (Eq. 9).
  data.V[0].setZero();
  data.A[0] = detail::gravityAcceleration(model, g_world);
  data.F[0] = apply(model.inertia_compact[0], data.A[0]) - f_ext[0];

  // Forward pass, base to tips (parents come first in body order).
  for (int b = 1; b < model.nbodies; ++b) {
    const int p = model.parent[b];
    const int k = model.module[b];
    const double s = model.sign[b];
    const Vector6d& S = model.twist[b];
    const double qdb = s * qd[k];
    Eigen::Isometry3d& T = data.T_parent_body[b];
    detail::jointPose(model, b, s * q[k], T);
    data.V[b] = detail::motionToChild(T, data.V[p]) + S * qdb;
    data.A[b] = detail::motionToChild(T, data.A[p]) + S * (s * qdd[k]) + detail::motionCross(data.V[b], S * qdb);
    const BodyInertia& I = model.inertia_compact[b];
    data.F[b] = apply(I, data.A[b]) + detail::forceCross(data.V[b], apply(I, data.V[b])) - f_ext[b];
  }
  // Backward pass, tips to base: every child's wrench lands in its parent before the parent is visited.
  for (int b = model.nbodies - 1; b >= 1; --b) {
    const int k = model.module[b];
    data.tau[k] = model.sign[b] * model.twist[b].dot(data.F[b]);
    data.F[model.parent[b]] += detail::forceToParent(data.T_parent_body[b], data.F[b]);
  }
  return data.tau;
}

}  // namespace m2r::dynamics
