#include "m2r/dynamics/coriolis.hpp"

#include "spatial.hpp"

namespace m2r::dynamics {

namespace {

/// The skew-symmetric matrix of v ↦ v ×* h for a wrench h = [f; n]: [[0, -f̂], [-f̂, -n̂]].
Matrix6d crossBarStar(const Vector6d& h) {
  Matrix6d X;
  const Eigen::Matrix3d fh = hat(h.head<3>());
  X.topLeftCorner<3, 3>().setZero();
  X.topRightCorner<3, 3>() = -fh;
  X.bottomLeftCorner<3, 3>() = -fh;
  X.bottomRightCorner<3, 3>() = -hat(h.tail<3>());
  return X;
}

}  // namespace

const Eigen::MatrixXd& coriolisMatrix(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                      const Eigen::Ref<const Eigen::VectorXd>& qd) {
  checkData(model, data, "coriolisMatrix");
  detail::checkSize(model, q.size(), "coriolisMatrix", "q");
  detail::checkSize(model, qd.size(), "coriolisMatrix", "qd");
  data.C.setZero();
  data.V[0].setZero();
  data.T_root_body[0].setIdentity();
  for (int b = 1; b < model.nbodies; ++b) {
    const int p = model.parent[b];
    const double s = model.sign[b];
    const int k = model.module[b];
    Eigen::Isometry3d& T = data.T_parent_body[b];
    detail::jointPose(model, b, s * q[k], T);
    data.T_root_body[b] = data.T_root_body[p] * T;
    const Vector6d& S = model.twist[b];
    data.V[b] = detail::motionToChild(T, data.V[p]) + S * (s * qd[k]);
    // Root-frame quantities.
    const Eigen::Isometry3d& X = data.T_root_body[b];
    const Vector6d Vw = detail::motionToParent(X, data.V[b]);
    data.J[b] = detail::motionToParent(X, S);
    data.dJ[b] = detail::motionCross(Vw, data.J[b]);
    const Matrix6d Iw = detail::matrix(detail::toParent(X, model.inertia_compact[b]));
    // B = ½[(V×*) I - I (V×) + (I V)×̄*]; with I symmetric, (V×*) I - I (V×) = Y + Yᵀ, Y = (V×*) I.
    Matrix6d Y;
    for (int c = 0; c < 6; ++c) Y.col(c) = detail::forceCross(Vw, Iw.col(c));
    data.Bw[b] = 0.5 * (Y + Y.transpose() + crossBarStar(Iw * Vw));
    data.Iw[b] = Iw;
  }
  // Composite sums over subtrees (root frame: a plain sum).
  for (int b = model.nbodies - 1; b >= 1; --b) {
    const int p = model.parent[b];
    if (p > 0) {
      data.Iw[p] += data.Iw[b];
      data.Bw[p] += data.Bw[b];
    }
  }
  // C(i, j) = J_iᵀ (Ic_j J̇_j + Bc_j J_j)        for i an ancestor of j (or i = j),
  // C(j, i) = J̇_iᵀ Ic_j J_j + J_iᵀ Bc_jᵀ J_j     for i a strict ancestor of j.
  for (int j = 1; j < model.nbodies; ++j) {
    const int kj = model.module[j];
    const double sj = model.sign[j];
    const Vector6d a = data.Iw[j] * data.dJ[j] + data.Bw[j] * data.J[j];
    const Vector6d bv = data.Iw[j] * data.J[j];
    const Vector6d cv = data.Bw[j].transpose() * data.J[j];
    data.C(kj, kj) = data.J[j].dot(a);
    for (int i = model.parent[j]; i > 0; i = model.parent[i]) {
      const int ki = model.module[i];
      const double ss = sj * model.sign[i];
      data.C(ki, kj) = ss * data.J[i].dot(a);
      data.C(kj, ki) = ss * (data.dJ[i].dot(bv) + data.J[i].dot(cv));
    }
  }
  return data.C;
}

}  // namespace m2r::dynamics
