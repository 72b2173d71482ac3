#include "m2r/dynamics/aba.hpp"

#include "spatial.hpp"

namespace m2r::dynamics {

const Eigen::VectorXd& aba(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& tau,
                           const Eigen::Vector3d& g_world) {
  return aba(model, data, q, qd, tau, data.f_zero, g_world);
}

const Eigen::VectorXd& aba(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& tau,
                           const std::vector<Vector6d>& f_ext, const Eigen::Vector3d& g_world) {
  checkData(model, data, "aba");
  detail::checkSize(model, q.size(), "aba", "q");
  detail::checkSize(model, qd.size(), "aba", "qd");
  detail::checkSize(model, tau.size(), "aba", "tau");
  detail::checkWrenches(model, f_ext, "aba");
  using detail::apply;

  // Pass 1, base to tips: velocities, velocity-product accelerations, rigid-body inertias and bias forces.
  data.V[0].setZero();
  for (int b = 1; b < model.nbodies; ++b) {
    const int p = model.parent[b];
    const double s = model.sign[b];
    const int k = model.module[b];
    const Vector6d& S = model.twist[b];
    Eigen::Isometry3d& T = data.T_parent_body[b];
    detail::jointPose(model, b, s * q[k], T);
    const Vector6d Sqd = S * (s * qd[k]);
    data.V[b] = detail::motionToChild(T, data.V[p]) + Sqd;
    data.c[b] = detail::motionCross(data.V[b], Sqd);
    const BodyInertia& I = model.inertia_compact[b];
    data.IA[b] = model.inertia[b];
    data.pA[b] = detail::forceCross(data.V[b], apply(I, data.V[b])) - f_ext[b];
  }
  // Pass 2, tips to base: articulated inertias and bias forces.
  for (int b = model.nbodies - 1; b >= 1; --b) {
    const int p = model.parent[b];
    const Vector6d& S = model.twist[b];
    data.U[b].noalias() = data.IA[b] * S;
    data.D[b] = S.dot(data.U[b]);
    data.u[b] = model.sign[b] * tau[model.module[b]] - S.dot(data.pA[b]);
    if (p == 0) continue;  // the root is fixed: nothing to propagate into it
    const Matrix6d Ia = data.IA[b] - data.U[b] * data.U[b].transpose() / data.D[b];
    const Vector6d pa = data.pA[b] + Ia * data.c[b] + data.U[b] * (data.u[b] / data.D[b]);
    const Matrix6d X = adjoint(data.T_parent_body[b].inverse());  // Ad_{T_b_p}: parent twist -> body b
    data.IA[p].noalias() += X.transpose() * Ia * X;
    data.pA[p] += detail::forceToParent(data.T_parent_body[b], pa);
  }
  // Pass 3, base to tips: accelerations.
  data.A[0] = detail::gravityAcceleration(model, g_world);
  for (int b = 1; b < model.nbodies; ++b) {
    const int p = model.parent[b];
    const Vector6d a = detail::motionToChild(data.T_parent_body[b], data.A[p]) + data.c[b];
    const double qdd = (data.u[b] - data.U[b].dot(a)) / data.D[b];
    data.qdd_tree[b] = qdd;
    data.ddq[model.module[b]] = model.sign[b] * qdd;
    data.A[b] = a + model.twist[b] * qdd;
  }
  return data.ddq;
}

}  // namespace m2r::dynamics
