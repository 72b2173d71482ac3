#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <stdexcept>

#include "m2r/dynamics/aba.hpp"
#include "m2r/dynamics/constrained_dynamics.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "spatial.hpp"

namespace m2r::dynamics {

const Eigen::VectorXd& constrainedForwardDynamics(const Model& model, Data& data, LoopData& ld,
                                                  const Eigen::Ref<const Eigen::VectorXd>& q,
                                                  const Eigen::Ref<const Eigen::VectorXd>& qd,
                                                  const Eigen::Ref<const Eigen::VectorXd>& tau,
                                                  const BaumgarteGains& gains, const Eigen::Vector3d& g_world) {
  checkData(model, data, "constrainedForwardDynamics");
  checkLoopData(model, ld, "constrainedForwardDynamics");
  detail::checkSize(model, q.size(), "constrainedForwardDynamics", "q");
  detail::checkSize(model, qd.size(), "constrainedForwardDynamics", "qd");
  detail::checkSize(model, tau.size(), "constrainedForwardDynamics", "tau");
  ld.gamma_error = 0;
  ld.rank = 0;
  if (model.loops.empty()) {
    ld.ddq = aba(model, data, q, qd, tau, g_world);
    return ld.ddq;
  }
  // γ = −Ġ q̇ − α G q̇ − β r
  if (gains.beta != 0) {
    loopResidual(model, ld, q);
    ld.gamma = -gains.beta * ld.residual;
  } else {
    ld.gamma.setZero();
  }
  loopJacobianDerivative(model, ld, q, qd);
  ld.gamma -= ld.Gdot_qd;
  if (gains.alpha != 0) ld.gamma.noalias() -= gains.alpha * (ld.G * qd);

  crba(model, data, q);
  nonlinearEffects(model, data, q, qd, g_world);
  const Eigen::LLT<Eigen::MatrixXd> llt(data.M);
  const Eigen::VectorXd a0 = llt.solve(tau - data.nle);

  // The row space of G: G = U Σ Vᵀ, keep the k singular values above the rank tolerance.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(ld.G, Eigen::ComputeThinU | Eigen::ComputeThinV);
  ld.singular_values = svd.singularValues();
  const double smax = ld.singular_values.size() ? ld.singular_values[0] : 0.0;
  int k = 0;
  while (k < ld.singular_values.size() && smax > 0 && ld.singular_values[k] > kLoopRankTolerance * smax) ++k;
  ld.rank = k;
  ld.mobility = model.nq - k;
  if (k == 0) {
    ld.ddq = a0;
    ld.lambda.setZero();
  } else {
    const Eigen::MatrixXd Gk = ld.singular_values.head(k).asDiagonal() * svd.matrixV().leftCols(k).transpose();
    const Eigen::VectorXd gk = svd.matrixU().leftCols(k).transpose() * ld.gamma;
    const Eigen::MatrixXd MinvGkT = llt.solve(Gk.transpose());
    const Eigen::MatrixXd A = Gk * MinvGkT;  // k x k, symmetric positive definite
    const Eigen::VectorXd lk = A.ldlt().solve(gk - Gk * a0);
    ld.ddq = a0 + MinvGkT * lk;
    ld.lambda = svd.matrixU().leftCols(k) * lk;
  }
  ld.gamma_error = (ld.G * ld.ddq - ld.gamma).cwiseAbs().maxCoeff();
  return ld.ddq;
}

}  // namespace m2r::dynamics
