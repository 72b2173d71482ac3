#include <Eigen/SVD>
#include <stdexcept>

#include "m2r/dynamics/constrained_dynamics.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "spatial.hpp"

namespace m2r::dynamics {

const Eigen::VectorXd& constrainedInverseDynamics(const Model& model, Data& data, LoopData& ld,
                                                  const Eigen::Ref<const Eigen::VectorXd>& q,
                                                  const Eigen::Ref<const Eigen::VectorXd>& qd,
                                                  const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                                  const Eigen::Vector3d& g_world) {
  checkData(model, data, "constrainedInverseDynamics");
  checkLoopData(model, ld, "constrainedInverseDynamics");
  detail::checkSize(model, q.size(), "constrainedInverseDynamics", "q");
  detail::checkSize(model, qd.size(), "constrainedInverseDynamics", "qd");
  detail::checkSize(model, qdd.size(), "constrainedInverseDynamics", "qdd");
  ld.ddq = qdd;
  ld.qdd_correction = 0;
  ld.rank = 0;
  if (model.loops.empty()) {
    ld.tau = rnea(model, data, q, qd, qdd, g_world);
    return ld.tau;
  }
  loopJacobianDerivative(model, ld, q, qd);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(ld.G, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(kLoopRankTolerance);
  ld.singular_values = svd.singularValues();
  ld.rank = static_cast<int>(svd.rank());
  ld.mobility = model.nq - ld.rank;
  const int k = ld.rank;
  // Nearest consistent q̈: q̈ + G⁺(−Ġ q̇ − G q̈).
  const Eigen::VectorXd dq = svd.solve(Eigen::VectorXd(-ld.Gdot_qd - ld.G * qdd));
  ld.ddq += dq;
  ld.qdd_correction = dq.size() ? dq.cwiseAbs().maxCoeff() : 0.0;
  const Eigen::VectorXd tau0 = rnea(model, data, q, qd, ld.ddq, g_world);
  if (k == 0) {
    ld.tau = tau0;
    ld.lambda.setZero();
    return ld.tau;
  }
  const auto Vk = svd.matrixV().leftCols(k);
  const Eigen::VectorXd c = Vk.transpose() * tau0;
  ld.tau = tau0 - Vk * c;  // the component of τ₀ in null(G)
  // λ = (Gᵀ)⁺ τ₀ = U_k Σ_k⁻¹ V_kᵀ τ₀, so that Gᵀ λ = V_k V_kᵀ τ₀ = τ₀ − τ.
  ld.lambda = svd.matrixU().leftCols(k) * ld.singular_values.head(k).cwiseInverse().cwiseProduct(c);
  return ld.tau;
}

}  // namespace m2r::dynamics
