#include "m2r/dynamics/rnea.hpp"

#include "spatial.hpp"

namespace m2r::dynamics {

namespace {

/// The two passes. kAxisX: the joint twist is s = [0; e_x] (x axis through the body origin, M²rBot), so
/// s q̇, ad_V (s q̇) and sᵀ F reduce to a few scalar operations; otherwise the general 6-vector forms.
template <bool kAxisX>
void rneaPasses(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& qdd,
                const std::vector<Vector6d>& f_ext, const Eigen::Vector3d& g_world) {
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
    const double qdb = s * qd[k], qddb = s * qdd[k];
    Eigen::Isometry3d& T = data.T_parent_body[b];
    detail::jointPose(model, b, s * q[k], T);
    Vector6d& V = data.V[b];
    Vector6d& A = data.A[b];
    V = detail::motionToChild(T, data.V[p]);
    A = detail::motionToChild(T, data.A[p]);
    if constexpr (kAxisX) {
      V[3] += qdb;
      A[3] += qddb;
      // ad_V (s q̇) = [v × e_x; w × e_x] q̇
      A[1] += V[2] * qdb;
      A[2] -= V[1] * qdb;
      A[4] += V[5] * qdb;
      A[5] -= V[4] * qdb;
    } else {
      const Vector6d& S = model.twist[b];
      V += S * qdb;
      A += S * qddb + detail::motionCross(V, S * qdb);
    }
    const BodyInertia& I = model.inertia_compact[b];
    data.F[b] = apply(I, A) + detail::forceCross(V, apply(I, V)) - f_ext[b];
  }
  // Backward pass, tips to base: every child's wrench lands in its parent before the parent is visited.
  for (int b = model.nbodies - 1; b >= 1; --b) {
    const double tau_b = kAxisX ? data.F[b][3] : model.twist[b].dot(data.F[b]);
    data.tau[model.module[b]] = model.sign[b] * tau_b;
    data.F[model.parent[b]] += detail::forceToParent(data.T_parent_body[b], data.F[b]);
  }
}

}  // namespace

const Eigen::VectorXd& rnea(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& qdd,
                            const Eigen::Vector3d& g_world) {
  return rnea(model, data, q, qd, qdd, data.f_zero, g_world);
}

const Eigen::VectorXd& rnea(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& qdd,
                            const std::vector<Vector6d>& f_ext, const Eigen::Vector3d& g_world) {
  checkData(model, data, "rnea");
  detail::checkSize(model, q.size(), "rnea", "q");
  detail::checkSize(model, qd.size(), "rnea", "qd");
  detail::checkSize(model, qdd.size(), "rnea", "qdd");
  detail::checkWrenches(model, f_ext, "rnea");
  if (model.joint_is_x)
    rneaPasses<true>(model, data, q, qd, qdd, f_ext, g_world);
  else
    rneaPasses<false>(model, data, q, qd, qdd, f_ext, g_world);
  return data.tau;
}

}  // namespace m2r::dynamics
