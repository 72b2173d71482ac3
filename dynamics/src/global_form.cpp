#include "m2r/dynamics/global_form.hpp"

#include <stdexcept>
#include <string>

#include "spatial.hpp"

namespace m2r::dynamics {

namespace {

/// Block (i, j) of a 6n x 6n (or 6n x 6) matrix.
Eigen::Block<Eigen::MatrixXd, 6, 6> block(Eigen::MatrixXd& X, int i, int j) { return X.block<6, 6>(6 * i, 6 * j); }

/// Fills the q- and q̇-dependent matrices: Γ, G, P_0, V (Eq. 18), ad_{sq̇}, ad*_V, V̇_0, F^E.
void buildMatrices(const Model& model, GlobalForm& gf, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Vector3d& g_world,
                   const std::vector<Vector6d>* f_ext) {
  if (gf.q_tree.size() != model.nq || gf.Mb.rows() != 6 * model.nq)
    throw std::invalid_argument("globalForm: the GlobalForm was made for a model with " +
                                std::to_string(gf.q_tree.size()) + " joints, expected one made for this model (" +
                                std::to_string(model.nq) + " joints): make a GlobalForm(model) per model");
  detail::checkSize(model, q.size(), "globalForm", "q");
  detail::checkSize(model, qd.size(), "globalForm", "qd");
  if (f_ext) detail::checkWrenches(model, *f_ext, "globalForm");
  const int n = model.nq;
  for (int b = 1; b <= n; ++b) {
    gf.q_tree[b - 1] = model.sign[b] * q[model.module[b]];
    gf.qd_tree[b - 1] = model.sign[b] * qd[model.module[b]];
  }
  gf.Gamma.setZero();
  gf.P0.setZero();
  for (int b = 1; b <= n; ++b) {
    Eigen::Isometry3d T_parent_body;
    detail::jointPose(model, b, gf.q_tree[b - 1], T_parent_body);   // Eq. 9
    const Matrix6d Ad_body_parent = adjoint(T_parent_body.inverse());
    const int p = model.parent[b];
    if (p == 0)
      gf.P0.block<6, 6>(6 * (b - 1), 0) = Ad_body_parent;
    else
      block(gf.Gamma, b - 1, p - 1) = Ad_body_parent;
  }
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(6 * n, 6 * n);
  // G = (I - Γ)⁻¹; I - Γ is unit block-lower-triangular because parents precede children.
  gf.G = (I - gf.Gamma).triangularView<Eigen::UnitLower>().solve(I);
  gf.V = gf.G * gf.s * gf.qd_tree;                                      // Eq. 18
  gf.ad_sqd.setZero();
  gf.ad_V_star.setZero();
  for (int k = 0; k < n; ++k) {
    block(gf.ad_sqd, k, k) = -adTwist(gf.s.block<6, 1>(6 * k, k) * gf.qd_tree[k]);
    block(gf.ad_V_star, k, k) = -adTwist(gf.V.segment<6>(6 * k)).transpose();
  }
  gf.Vdot0 = detail::gravityAcceleration(model, g_world);
  gf.FE.setZero();
  if (f_ext)
    for (int k = 0; k < n; ++k) gf.FE.segment<6>(6 * k) = (*f_ext)[k + 1];
}

/// X_module = Sᵀ X_tree S for the signed permutation q_tree = S α.
void treeToModule(const Model& model, const Eigen::MatrixXd& X_tree, Eigen::MatrixXd& X) {
  for (int i = 1; i <= model.nq; ++i)
    for (int j = 1; j <= model.nq; ++j)
      X(model.module[i], model.module[j]) = model.sign[i] * model.sign[j] * X_tree(i - 1, j - 1);
}
void treeToModule(const Model& model, const Eigen::VectorXd& x_tree, Eigen::VectorXd& x) {
  for (int i = 1; i <= model.nq; ++i) x[model.module[i]] = model.sign[i] * x_tree[i - 1];
}

}  // namespace

GlobalForm::GlobalForm(const Model& model) {
  const int n = model.nq;
  s = Eigen::MatrixXd::Zero(6 * n, n);
  Mb = Eigen::MatrixXd::Zero(6 * n, 6 * n);
  for (int b = 1; b <= n; ++b) {
    s.block<6, 1>(6 * (b - 1), b - 1) = model.twist[b];
    Mb.block<6, 6>(6 * (b - 1), 6 * (b - 1)) = model.inertia[b];
  }
  Gamma = G = ad_sqd = ad_V_star = Eigen::MatrixXd::Zero(6 * n, 6 * n);
  P0 = Eigen::MatrixXd::Zero(6 * n, 6);
  V = Vdot = F = FE = Eigen::VectorXd::Zero(6 * n);
  Vdot0.setZero();
  M_tree = C_tree = M = C = Eigen::MatrixXd::Zero(n, n);
  N_tree = tau_tree = q_tree = qd_tree = qdd_tree = N = tau = Eigen::VectorXd::Zero(n);
}

void globalForm(const Model& model, GlobalForm& gf, const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Vector3d& g_world,
                const std::vector<Vector6d>* f_ext) {
  buildMatrices(model, gf, q, qd, g_world, f_ext);
  const Eigen::MatrixXd& s = gf.s;
  const Eigen::MatrixXd& G = gf.G;
  const Eigen::MatrixXd& M = gf.Mb;
  gf.M_tree = s.transpose() * G.transpose() * M * G * s;                                              // Eq. 23
  gf.C_tree = s.transpose() * G.transpose() * (M * G * gf.ad_sqd * gf.Gamma + gf.ad_V_star * M) * G * s;  // Eq. 24
  gf.N_tree = s.transpose() * G.transpose() * M * G * gf.P0 * gf.Vdot0 - s.transpose() * G.transpose() * gf.FE;  // Eq. 25
  treeToModule(model, gf.M_tree, gf.M);
  treeToModule(model, gf.C_tree, gf.C);
  treeToModule(model, gf.N_tree, gf.N);
}

const Eigen::VectorXd& globalInverseDynamics(const Model& model, GlobalForm& gf,
                                             const Eigen::Ref<const Eigen::VectorXd>& q,
                                             const Eigen::Ref<const Eigen::VectorXd>& qd,
                                             const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                             const Eigen::Vector3d& g_world, const std::vector<Vector6d>* f_ext) {
  detail::checkSize(model, qdd.size(), "globalInverseDynamics", "qdd");
  buildMatrices(model, gf, q, qd, g_world, f_ext);
  for (int b = 1; b <= model.nq; ++b) gf.qdd_tree[b - 1] = model.sign[b] * qdd[model.module[b]];
  const Eigen::MatrixXd& G = gf.G;
  gf.Vdot = G * gf.s * gf.qdd_tree + G * gf.ad_sqd * gf.Gamma * gf.V + G * gf.P0 * gf.Vdot0;          // Eq. 19
  gf.F = G.transpose() * gf.Mb * gf.Vdot + G.transpose() * gf.ad_V_star * gf.Mb * gf.V - G.transpose() * gf.FE;  // Eq. 20
  gf.tau_tree = gf.s.transpose() * gf.F;                                                               // Eq. 21
  treeToModule(model, gf.tau_tree, gf.tau);
  return gf.tau;
}

}  // namespace m2r::dynamics
