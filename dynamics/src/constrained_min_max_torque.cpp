#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

#include "m2r/dynamics/constrained_dynamics.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "spatial.hpp"
#include "torque_lp.hpp"

namespace m2r::dynamics {

MinMaxTorqueResult constrainedMinMaxTorque(const Model& model, Data& data, LoopData& ld,
                                           const Eigen::Ref<const Eigen::VectorXd>& q,
                                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                                           const Eigen::Ref<const Eigen::VectorXd>& qdd, const Eigen::VectorXd& rating,
                                           const Eigen::Vector3d& g_world) {
  checkData(model, data, "constrainedMinMaxTorque");
  checkLoopData(model, ld, "constrainedMinMaxTorque");
  detail::checkSize(model, q.size(), "constrainedMinMaxTorque", "q");
  detail::checkSize(model, qd.size(), "constrainedMinMaxTorque", "qd");
  detail::checkSize(model, qdd.size(), "constrainedMinMaxTorque", "qdd");
  const Eigen::VectorXd r = rating.size() ? rating : model.effort;
  detail::checkSize(model, r.size(), "constrainedMinMaxTorque", "rating");
  for (int i = 0; i < model.nq; ++i)
    if (!(r[i] > 0) || !std::isfinite(r[i]))
      throw std::invalid_argument("constrainedMinMaxTorque: rating[" + std::to_string(i) + "] = " +
                                  std::to_string(r[i]) + ", expected a positive finite torque (N m)");
  MinMaxTorqueResult out;
  out.qdd = qdd;
  out.lambda = Eigen::VectorXd::Zero(6 * static_cast<Eigen::Index>(model.loops.size()));
  int k = 0;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd;
  if (!model.loops.empty()) {
    loopJacobianDerivative(model, ld, q, qd);
    svd.compute(ld.G, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(kLoopRankTolerance);
    k = static_cast<int>(svd.rank());
    const Eigen::VectorXd dq = svd.solve(Eigen::VectorXd(-ld.Gdot_qd - ld.G * qdd));
    out.qdd += dq;
    out.qdd_correction = dq.cwiseAbs().maxCoeff();
  }
  const Eigen::VectorXd tau0 = rnea(model, data, q, qd, out.qdd, g_world);

  detail::TorqueLpProblem p;
  p.resize(model.nq, k, 0, 0);
  p.tau0 = tau0;
  p.rating = r;
  if (k > 0) p.A = svd.matrixV().leftCols(k) * svd.singularValues().head(k).asDiagonal();  // G_kᵀ
  detail::TorqueLp lp;
  const detail::TorqueLpSolution& sol = lp.solve(p);
  if (sol.status != detail::TorqueLpStatus::Optimal) return out;  // x is free: never infeasible
  out.status = MinMaxTorqueStatus::Optimal;
  out.load_ratio = sol.s;
  out.tau = sol.tau;
  out.weight = sol.weight;
  if (k > 0) out.lambda = -(svd.matrixU().leftCols(k) * sol.x);
  if (sol.s > 0 && sol.weight.size()) {
    Eigen::Index i = 0;
    sol.weight.maxCoeff(&i);
    out.binding_joint = static_cast<int>(i);
  }
  return out;
}

}  // namespace m2r::dynamics
