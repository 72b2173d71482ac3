#pragma once
// Spatial algebra without 6x6 matrices, for the hot loops. Every function here is the product of one of
// the paper's 6x6 operators with a vector, written out in 3-vector form (twists [v; w], wrenches [f; n]):
//
//   motionToChild(T_p_c, V_p)  = Ad_{T_c_p} V_p          (Eq. 10: a parent twist seen in the child)
//   motionToParent(T_p_c, V_c) = Ad_{T_p_c} V_c
//   forceToParent(T_p_c, F_c)  = Ad_{T_c_p}ᵀ F_c         (Eq. 15: a child wrench seen in the parent)
//   motionCross(V, W)          = ad_V W                  (Lie bracket)
//   forceCross(V, F)           = -ad*_V F = -ad_Vᵀ F     (the ×* of Featherstone)
#include <cmath>
#include <vector>

#include "m2r/dynamics/model.hpp"

namespace m2r::dynamics::detail {

// The helpers are tiny and called in the innermost loops; GCC does not always inline them by itself.
#define M2R_HOT inline __attribute__((always_inline))

/// a × b written out: Eigen's cross() on 3-blocks of 6-vectors compiles to slower code here (perf).
template <class A, class B>
M2R_HOT Eigen::Vector3d cross(const A& a, const B& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

M2R_HOT Vector6d motionToChild(const Eigen::Isometry3d& T_p_c, const Vector6d& V_p) {
  const auto R = T_p_c.linear();
  const auto p = T_p_c.translation();
  const Eigen::Vector3d w = V_p.tail<3>();
  Vector6d out;
  out.head<3>().noalias() = R.transpose() * (V_p.head<3>() - cross(p, w));
  out.tail<3>().noalias() = R.transpose() * w;
  return out;
}

M2R_HOT Vector6d motionToParent(const Eigen::Isometry3d& T_p_c, const Vector6d& V_c) {
  const auto R = T_p_c.linear();
  const auto p = T_p_c.translation();
  Vector6d out;
  out.tail<3>().noalias() = R * V_c.tail<3>();
  out.head<3>().noalias() = R * V_c.head<3>();
  out.head<3>() += cross(p, out.tail<3>());
  return out;
}

M2R_HOT Vector6d forceToParent(const Eigen::Isometry3d& T_p_c, const Vector6d& F_c) {
  const auto R = T_p_c.linear();
  const auto p = T_p_c.translation();
  Vector6d out;
  out.head<3>().noalias() = R * F_c.head<3>();
  out.tail<3>().noalias() = R * F_c.tail<3>();
  out.tail<3>() += cross(p, out.head<3>());
  return out;
}

M2R_HOT Vector6d motionCross(const Vector6d& V, const Vector6d& W) {
  Vector6d out;
  out.head<3>() = cross(V.tail<3>(), W.head<3>()) + cross(V.head<3>(), W.tail<3>());
  out.tail<3>() = cross(V.tail<3>(), W.tail<3>());
  return out;
}

M2R_HOT Vector6d forceCross(const Vector6d& V, const Vector6d& F) {
  Vector6d out;
  out.head<3>() = cross(V.tail<3>(), F.head<3>());
  out.tail<3>() = cross(V.head<3>(), F.head<3>()) + cross(V.tail<3>(), F.tail<3>());
  return out;
}

/// M V for the compact inertia: [m v - h × w; h × v + Io w].
M2R_HOT Vector6d apply(const BodyInertia& I, const Vector6d& V) {
  Vector6d out;
  out.head<3>() = I.m * V.head<3>() - cross(I.h, V.tail<3>());
  out.tail<3>().noalias() = I.Io * V.tail<3>();
  out.tail<3>() += cross(I.h, V.head<3>());
  return out;
}

/// The inertia of a child body expressed in its parent frame: Ad_{T_c_p}ᵀ M_c Ad_{T_c_p}.
M2R_HOT BodyInertia toParent(const Eigen::Isometry3d& T_p_c, const BodyInertia& I) {
  const auto R = T_p_c.linear();
  const Eigen::Vector3d p = T_p_c.translation();
  BodyInertia out;
  out.m = I.m;
  const Eigen::Vector3d hR = R * I.h;
  out.h = hR + I.m * p;
  // Io_p = R Io Rᵀ - (ĥR p̂ + p̂ ĥR) - m p̂ p̂  (parallel-axis theorem about the parent origin)
  const Eigen::Matrix3d ph = hat(p), hh = hat(hR);
  out.Io.noalias() = R * I.Io * R.transpose();
  out.Io -= hh * ph + ph * hh + I.m * ph * ph;
  return out;
}

M2R_HOT void addTo(BodyInertia& acc, const BodyInertia& I) {
  acc.m += I.m;
  acc.h += I.h;
  acc.Io += I.Io;
}

inline Matrix6d matrix(const BodyInertia& I) {
  Matrix6d M;
  M.topLeftCorner<3, 3>() = I.m * Eigen::Matrix3d::Identity();
  M.topRightCorner<3, 3>() = -hat(I.h);
  M.bottomLeftCorner<3, 3>() = hat(I.h);
  M.bottomRightCorner<3, 3>() = I.Io;
  return M;
}

/// T_parent_body(q) = T_parent_joint * expRevolute(axis, point, q), written for speed. For a joint about
/// the x axis through the frame origin (M²rBot) the rotation is applied column-wise, without a 3x3 product.
M2R_HOT void jointPose(const Model& model, int b, double q, Eigen::Isometry3d& T_p_b) {
  const Eigen::Isometry3d& T_pj = model.T_parent_joint[b];
  const double s = std::sin(q), c = std::cos(q);
  if (model.joint_is_x) {
    const auto R0 = T_pj.linear();
    auto R = T_p_b.linear();
    R.col(0) = R0.col(0);
    R.col(1) = c * R0.col(1) + s * R0.col(2);
    R.col(2) = c * R0.col(2) - s * R0.col(1);
    T_p_b.translation() = T_pj.translation();
    return;
  }
  // Rodrigues: Rq = I + s K + (1 - c) K², K = hat(axis)
  const Eigen::Matrix3d K = hat(model.joint_axis);
  const Eigen::Matrix3d Rq = Eigen::Matrix3d::Identity() + s * K + (1 - c) * K * K;
  T_p_b.linear().noalias() = T_pj.linear() * Rq;
  T_p_b.translation().noalias() = T_pj.linear() * (model.joint_point - Rq * model.joint_point);
  T_p_b.translation() += T_pj.translation();
}

/// Checks a joint-space argument's size; throws std::invalid_argument naming the function and argument.
void checkSize(const Model& model, Eigen::Index size, const char* function, const char* argument);
/// Same for a per-body wrench list.
void checkWrenches(const Model& model, const std::vector<Vector6d>& f, const char* function);

/// Fills data.q_tree (and optionally qd/qdd) from module-order vectors.
inline void toTree(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd& x_tree) {
  x_tree[0] = 0;
  for (int b = 1; b < model.nbodies; ++b) x_tree[b] = model.sign[b] * x[model.module[b]];
}

/// Root acceleration standing for gravity (Eq. 9): the base accelerates up at g, [-R_wrᵀ g; 0].
inline Vector6d gravityAcceleration(const Model& model, const Eigen::Vector3d& g_world) {
  Vector6d a0;
  a0.head<3>().noalias() = -(model.T_world_root.linear().transpose() * g_world);
  a0.tail<3>().setZero();
  return a0;
}

}  // namespace m2r::dynamics::detail
