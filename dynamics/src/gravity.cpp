#include "m2r/dynamics/gravity.hpp"

#include "spatial.hpp"

namespace m2r::dynamics {

namespace {

// RNEA with q̈ = 0 and, when `with_velocity` is false, q̇ = 0; writes torques into `out`.
void biasRnea(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
              const Eigen::Ref<const Eigen::VectorXd>* qd, const Eigen::Vector3d& g_world, Eigen::VectorXd& out) {
  using detail::apply;
  data.V[0].setZero();
  data.A[0] = detail::gravityAcceleration(model, g_world);
  data.F[0] = apply(model.inertia_compact[0], data.A[0]);
  for (int b = 1; b < model.nbodies; ++b) {
    const int p = model.parent[b];
    const int k = model.module[b];
    const double s = model.sign[b];
    Eigen::Isometry3d& T = data.T_parent_body[b];
    detail::jointPose(model, b, s * q[k], T);
    const BodyInertia& I = model.inertia_compact[b];
    if (qd) {
      const Vector6d Sqd = model.twist[b] * (s * (*qd)[k]);
      data.V[b] = detail::motionToChild(T, data.V[p]) + Sqd;
      data.A[b] = detail::motionToChild(T, data.A[p]) + detail::motionCross(data.V[b], Sqd);
      data.F[b] = apply(I, data.A[b]) + detail::forceCross(data.V[b], apply(I, data.V[b]));
    } else {
      data.V[b].setZero();
      data.A[b] = detail::motionToChild(T, data.A[p]);
      data.F[b] = apply(I, data.A[b]);
    }
  }
  for (int b = model.nbodies - 1; b >= 1; --b) {
    out[model.module[b]] = model.sign[b] * model.twist[b].dot(data.F[b]);
    data.F[model.parent[b]] += detail::forceToParent(data.T_parent_body[b], data.F[b]);
  }
}

}  // namespace

const Eigen::VectorXd& gravity(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Vector3d& g_world) {
  checkData(model, data, "gravity");
  detail::checkSize(model, q.size(), "gravity", "q");
  biasRnea(model, data, q, nullptr, g_world, data.g);
  return data.g;
}

const Eigen::VectorXd& nonlinearEffects(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Vector3d& g_world) {
  checkData(model, data, "nonlinearEffects");
  detail::checkSize(model, q.size(), "nonlinearEffects", "q");
  detail::checkSize(model, qd.size(), "nonlinearEffects", "qd");
  biasRnea(model, data, q, &qd, g_world, data.nle);
  return data.nle;
}

}  // namespace m2r::dynamics
