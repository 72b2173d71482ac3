#pragma once
// Shared pieces of the floating-base algorithms (floating_*.cpp): argument checks, the root pose read from
// q, and the floating-base RNEA passes that rneaFloating(), gravityFloating() and
// nonLinearEffectsFloating() all run.
#include "m2r/dynamics/floating_base.hpp"
#include "spatial.hpp"

namespace m2r::dynamics::detail {

/// Throws std::invalid_argument naming the function and argument unless size == model.nq + extra (extra = 7
/// for a configuration, 6 for a velocity, acceleration or force).
void checkFloatingSize(const Model& model, Eigen::Index size, int extra, const char* function, const char* argument);

/// Reads the root pose of q into T (the quaternion normalized); throws std::invalid_argument when its norm
/// is not 1 to 1e-6 or not finite.
void readRootPose(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Isometry3d& T, const char* function);

/// The floating-base RNEA (rneaFloating() documents it): V_0 = v_root, V̇_0 = a_root - [R_wrᵀ g; 0], then the
/// fixed base's passes (rnea.cpp) on the joints. kVel / kAcc false: v / a taken as zero (gravity, nle).
/// data.T_world_root must hold the root pose already. Writes [F_0; τ] into out.
template <bool kAxisX, bool kVel, bool kAcc>
void floatingRneaPasses(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& v, const Eigen::Ref<const Eigen::VectorXd>& a,
                        const std::vector<Vector6d>& f_ext, const Eigen::Vector3d& g_world, Eigen::VectorXd& out) {
  using detail::apply;
  const BodyInertia& I0 = model.inertia_compact[0];
  if constexpr (kVel)
    data.V[0] = v.head<6>();
  else
    data.V[0].setZero();
  if constexpr (kAcc)
    data.A[0] = a.head<6>();
  else
    data.A[0].setZero();
  data.A[0].head<3>().noalias() -= data.T_world_root.linear().transpose() * g_world;
  data.F[0] = apply(I0, data.A[0]) - f_ext[0];
  if constexpr (kVel) data.F[0] += forceCross(data.V[0], apply(I0, data.V[0]));

  for (int b = 1; b < model.nbodies; ++b) {
    const int p = model.parent[b];
    const int k = model.module[b];
    const double s = model.sign[b];
    Eigen::Isometry3d& T = data.T_parent_body[b];
    jointPose(model, b, s * q[7 + k], T);
    Vector6d& V = data.V[b];
    Vector6d& A = data.A[b];
    A = motionToChild(T, data.A[p]);
    if constexpr (kAcc) {
      const double qddb = s * a[6 + k];
      if constexpr (kAxisX)
        A[3] += qddb;
      else
        A += model.twist[b] * qddb;
    }
    const BodyInertia& I = model.inertia_compact[b];
    if constexpr (kVel) {
      const double qdb = s * v[6 + k];
      V = motionToChild(T, data.V[p]);
      if constexpr (kAxisX) {
        V[3] += qdb;
        A[1] += V[2] * qdb;
        A[2] -= V[1] * qdb;
        A[4] += V[5] * qdb;
        A[5] -= V[4] * qdb;
      } else {
        const Vector6d& S = model.twist[b];
        V += S * qdb;
        A += motionCross(V, S * qdb);
      }
      data.F[b] = apply(I, A) + forceCross(V, apply(I, V)) - f_ext[b];
    } else {
      V.setZero();
      data.F[b] = apply(I, A) - f_ext[b];
    }
  }
  for (int b = model.nbodies - 1; b >= 1; --b) {
    const double tau_b = kAxisX ? data.F[b][3] : model.twist[b].dot(data.F[b]);
    out[6 + model.module[b]] = model.sign[b] * tau_b;
    data.F[model.parent[b]] += forceToParent(data.T_parent_body[b], data.F[b]);
  }
  out.head<6>() = data.F[0];
}

template <bool kVel, bool kAcc>
void floatingRnea(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                  const Eigen::Ref<const Eigen::VectorXd>& v, const Eigen::Ref<const Eigen::VectorXd>& a,
                  const std::vector<Vector6d>& f_ext, const Eigen::Vector3d& g_world, Eigen::VectorXd& out) {
  if (model.joint_is_x)
    floatingRneaPasses<true, kVel, kAcc>(model, data, q, v, a, f_ext, g_world, out);
  else
    floatingRneaPasses<false, kVel, kAcc>(model, data, q, v, a, f_ext, g_world, out);
}

}  // namespace m2r::dynamics::detail
