#include <Eigen/Cholesky>

#include "floating_common.hpp"

namespace m2r::dynamics {

const Eigen::VectorXd& abaFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& v,
                                   const Eigen::Ref<const Eigen::VectorXd>& tau, const Eigen::Vector3d& g_world) {
  return abaFloating(model, data, q, v, tau, data.f_zero, g_world);
}

const Eigen::VectorXd& abaFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& v,
                                   const Eigen::Ref<const Eigen::VectorXd>& tau, const std::vector<Vector6d>& f_ext,
                                   const Eigen::Vector3d& g_world) {
  checkData(model, data, "abaFloating");
  detail::checkFloatingSize(model, q.size(), 7, "abaFloating", "q");
  detail::checkFloatingSize(model, v.size(), 6, "abaFloating", "v");
  detail::checkFloatingSize(model, tau.size(), 6, "abaFloating", "tau");
  detail::checkWrenches(model, f_ext, "abaFloating");
  detail::readRootPose(q, data.T_world_root, "abaFloating");
  using detail::apply;

  // Pass 1, base to tips: velocities, velocity-product accelerations, rigid-body inertias and bias forces.
  // The root moves with V_0 = v_root and has no joint (c_0 = 0).
  data.V[0] = v.head<6>();
  data.IA[0] = model.inertia[0];
  data.pA[0] = detail::forceCross(data.V[0], apply(model.inertia_compact[0], data.V[0])) - f_ext[0];
  for (int b = 1; b < model.nbodies; ++b) {
    const int p = model.parent[b];
    const double s = model.sign[b];
    const int k = model.module[b];
    const Vector6d& S = model.twist[b];
    Eigen::Isometry3d& T = data.T_parent_body[b];
    detail::jointPose(model, b, s * q[7 + k], T);
    const Vector6d Sqd = S * (s * v[6 + k]);
    data.V[b] = detail::motionToChild(T, data.V[p]) + Sqd;
    data.c[b] = detail::motionCross(data.V[b], Sqd);
    data.IA[b] = model.inertia[b];
    data.pA[b] = detail::forceCross(data.V[b], apply(model.inertia_compact[b], data.V[b])) - f_ext[b];
  }
  // Pass 2, tips to base: articulated inertias and bias forces, into the root too (it is free).
  for (int b = model.nbodies - 1; b >= 1; --b) {
    const int p = model.parent[b];
    const Vector6d& S = model.twist[b];
    data.U[b].noalias() = data.IA[b] * S;
    data.D[b] = S.dot(data.U[b]);
    data.u[b] = model.sign[b] * tau[6 + model.module[b]] - S.dot(data.pA[b]);
    const Matrix6d Ia = data.IA[b] - data.U[b] * data.U[b].transpose() / data.D[b];
    const Vector6d pa = data.pA[b] + Ia * data.c[b] + data.U[b] * (data.u[b] / data.D[b]);
    const Matrix6d X = adjoint(data.T_parent_body[b].inverse());  // Ad_{T_b_p}: parent twist -> body b
    data.IA[p].noalias() += X.transpose() * Ia * X;
    data.pA[p] += detail::forceToParent(data.T_parent_body[b], pa);
  }
  // The root: IA_0 A_0 + pA_0 = [f_root; n_root], A_0 the root's acceleration with gravity as a base
  // acceleration of -g (as in rnea()); a_root = A_0 + [R_wrᵀ g; 0].
  const Eigen::LLT<Matrix6d> llt(data.IA[0]);
  data.A[0] = llt.solve(Vector6d(tau.head<6>() - data.pA[0]));
  data.ddq.head<6>() = data.A[0];
  data.ddq.head<3>().noalias() += data.T_world_root.linear().transpose() * g_world;
  // Pass 3, base to tips: accelerations.
  for (int b = 1; b < model.nbodies; ++b) {
    const int p = model.parent[b];
    const Vector6d a = detail::motionToChild(data.T_parent_body[b], data.A[p]) + data.c[b];
    const double qdd = (data.u[b] - data.U[b].dot(a)) / data.D[b];
    data.ddq[6 + model.module[b]] = model.sign[b] * qdd;
    data.A[b] = a + model.twist[b] * qdd;
  }
  return data.ddq;
}

}  // namespace m2r::dynamics
