#include "m2r/dynamics/loop_constraints.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>
#include <string>

#include "spatial.hpp"

namespace m2r::dynamics {

LoopData::LoopData(const Model& model)
    : model_nq(model.nq),
      model_nloops(static_cast<int>(model.loops.size())),
      residual(Eigen::VectorXd::Zero(6 * model_nloops)),
      G(Eigen::MatrixXd::Zero(6 * model_nloops, model.nq)),
      Gdot_qd(Eigen::VectorXd::Zero(6 * model_nloops)),
      singular_values(Eigen::VectorXd::Zero(std::min(6 * model_nloops, model.nq))),
      mobility(model.nq),
      ddq(Eigen::VectorXd::Zero(model.nq)),
      lambda(Eigen::VectorXd::Zero(6 * model_nloops)),
      tau(Eigen::VectorXd::Zero(model.nq)),
      T_root_body(model.nbodies, Eigen::Isometry3d::Identity()),
      Vs(model.nbodies, Vector6d::Zero()),
      S(model.nbodies, Vector6d::Zero()),
      dS(model.nbodies, Vector6d::Zero()),
      gamma(Eigen::VectorXd::Zero(6 * model_nloops)) {}

void checkLoopData(const Model& model, const LoopData& ld, const char* function) {
  if (ld.model_nq == model.nq && ld.model_nloops == static_cast<int>(model.loops.size()) &&
      static_cast<int>(ld.T_root_body.size()) == model.nbodies)
    return;
  throw std::invalid_argument(std::string(function) + ": the LoopData was made for a model with " +
                              std::to_string(ld.model_nq) + " joints and " + std::to_string(ld.model_nloops) +
                              " loops, this model has " + std::to_string(model.nq) + " joints and " +
                              std::to_string(model.loops.size()) + " loops (make a LoopData for it)");
}

Vector6d logSE3(const Eigen::Isometry3d& T) {
  const Eigen::AngleAxisd aa(T.linear());
  const double theta = aa.angle();
  const Eigen::Vector3d w = theta * aa.axis();
  const Eigen::Matrix3d W = hat(w);
  // V⁻¹ = I − ½ŵ + c ŵ², c = (1 − θ sin θ / (2 (1 − cos θ))) / θ² → 1/12 + θ²/720 as θ → 0.
  const double c = theta < 1e-4 ? 1.0 / 12.0 + theta * theta / 720.0
                                 : (1.0 - theta * std::sin(theta) / (2.0 * (1.0 - std::cos(theta)))) / (theta * theta);
  Vector6d out;
  out.head<3>() = (Eigen::Matrix3d::Identity() - 0.5 * W + c * W * W) * T.translation();
  out.tail<3>() = w;
  return out;
}

namespace {

void checkQ(const Model& model, Eigen::Index size, const char* function, const char* what) {
  detail::checkSize(model, size, function, what);
}

/// Root-frame poses, spatial twists (when qd is given), joint columns and their rates (when qd is given).
void loopKinematics(const Model& model, LoopData& ld, const Eigen::Ref<const Eigen::VectorXd>& q,
                    const Eigen::VectorXd* qd) {
  ld.T_root_body[0].setIdentity();
  ld.Vs[0].setZero();
  Eigen::Isometry3d T_p_b = Eigen::Isometry3d::Identity();
  for (int b = 1; b < model.nbodies; ++b) {
    const int p = model.parent[b];
    const int k = model.module[b];
    detail::jointPose(model, b, model.sign[b] * q[k], T_p_b);
    ld.T_root_body[b] = ld.T_root_body[p] * T_p_b;
    ld.S[b] = detail::motionToParent(ld.T_root_body[b], model.twist[b]);
    if (qd) {
      ld.Vs[b] = ld.Vs[p] + ld.S[b] * (model.sign[b] * (*qd)[k]);
      ld.dS[b] = detail::motionCross(ld.Vs[b], ld.S[b]);
    }
  }
}

Eigen::Isometry3d rootPassive(const LoopData& ld, const ModelLoop& l) {
  return ld.T_root_body[l.body_passive] * l.T_passive_body_frame;
}

}  // namespace

const Eigen::VectorXd& loopResidual(const Model& model, LoopData& ld, const Eigen::Ref<const Eigen::VectorXd>& q) {
  checkLoopData(model, ld, "loopResidual");
  checkQ(model, q.size(), "loopResidual", "q");
  loopKinematics(model, ld, q, nullptr);
  for (size_t l = 0; l < model.loops.size(); ++l) {
    const ModelLoop& lp = model.loops[l];
    const Eigen::Isometry3d T_root_A = ld.T_root_body[lp.body_active] * lp.T_active_body_frame;
    const Eigen::Isometry3d T_A_P = T_root_A.inverse() * rootPassive(ld, lp);
    ld.residual.segment<6>(6 * static_cast<Eigen::Index>(l)) = logSE3(lp.T_active_passive.inverse() * T_A_P);
  }
  return ld.residual;
}

namespace {

/// G (and, with qd, Ġ q̇) from the kinematics in ld.
void assembleJacobian(const Model& model, LoopData& ld, const Eigen::VectorXd* qd) {
  ld.G.setZero();
  for (size_t l = 0; l < model.loops.size(); ++l) {
    const ModelLoop& lp = model.loops[l];
    const Eigen::Index row = 6 * static_cast<Eigen::Index>(l);
    const Eigen::Isometry3d T_root_P = rootPassive(ld, lp);
    Vector6d dsum = Vector6d::Zero();
    // Passive side +, active side −; the common path from the root cancels exactly (x − x = 0).
    for (int side = 0; side < 2; ++side) {
      const double sgn = side == 0 ? 1.0 : -1.0;
      for (int b = side == 0 ? lp.body_passive : lp.body_active; b > 0; b = model.parent[b]) {
        const int k = model.module[b];
        ld.G.block<6, 1>(row, k) += (sgn * model.sign[b]) * detail::motionToChild(T_root_P, ld.S[b]);
        if (qd) dsum += (sgn * model.sign[b] * (*qd)[k]) * ld.dS[b];
      }
    }
    if (qd) {
      const Vector6d& VP = ld.Vs[lp.body_passive];
      const Vector6d X = VP - ld.Vs[lp.body_active];
      ld.Gdot_qd.segment<6>(row) = detail::motionToChild(T_root_P, Vector6d(dsum - detail::motionCross(VP, X)));
    }
  }
}

}  // namespace

const Eigen::MatrixXd& loopJacobian(const Model& model, LoopData& ld, const Eigen::Ref<const Eigen::VectorXd>& q) {
  checkLoopData(model, ld, "loopJacobian");
  checkQ(model, q.size(), "loopJacobian", "q");
  loopKinematics(model, ld, q, nullptr);
  assembleJacobian(model, ld, nullptr);
  return ld.G;
}

const Eigen::VectorXd& loopJacobianDerivative(const Model& model, LoopData& ld,
                                              const Eigen::Ref<const Eigen::VectorXd>& q,
                                              const Eigen::Ref<const Eigen::VectorXd>& qd) {
  checkLoopData(model, ld, "loopJacobianDerivative");
  checkQ(model, q.size(), "loopJacobianDerivative", "q");
  checkQ(model, qd.size(), "loopJacobianDerivative", "qd");
  const Eigen::VectorXd qd_copy = qd;
  loopKinematics(model, ld, q, &qd_copy);
  assembleJacobian(model, ld, &qd_copy);
  return ld.Gdot_qd;
}

int loopRank(const Model& model, LoopData& ld, double rel_tol) {
  checkLoopData(model, ld, "loopRank");
  if (!(rel_tol >= 0)) throw std::invalid_argument("loopRank: rel_tol must be >= 0, got " + std::to_string(rel_tol));
  ld.rank = 0;
  if (ld.G.rows() > 0 && ld.G.cols() > 0) {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(ld.G);
    ld.singular_values = svd.singularValues();
    const double smax = ld.singular_values[0];
    if (smax > 0)
      for (Eigen::Index i = 0; i < ld.singular_values.size(); ++i)
        if (ld.singular_values[i] > rel_tol * smax) ++ld.rank;
  }
  ld.mobility = model.nq - ld.rank;
  return ld.rank;
}

LoopSummary loopSummary(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q, double rel_tol) {
  LoopData ld(model);
  loopJacobian(model, ld, q);
  loopRank(model, ld, rel_tol);
  return {ld.G, ld.singular_values, ld.rank, ld.mobility};
}

LoopProjectionResult projectOntoLoops(const Model& model, LoopData& ld, Eigen::VectorXd& q, Eigen::VectorXd* qd,
                                      const LoopProjectionRequest& request) {
  checkLoopData(model, ld, "projectOntoLoops");
  checkQ(model, q.size(), "projectOntoLoops", "q");
  if (qd) checkQ(model, qd->size(), "projectOntoLoops", "qd");
  LoopProjectionResult out;
  if (model.loops.empty()) {
    out.status = LoopProjectionStatus::Converged;
    return out;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd;
  for (;;) {
    out.residual = loopResidual(model, ld, q).cwiseAbs().maxCoeff();
    if (!std::isfinite(out.residual)) break;
    if (out.residual <= request.tolerance) {
      out.status = LoopProjectionStatus::Converged;
      break;
    }
    if (out.iterations >= request.max_iterations) break;
    loopJacobian(model, ld, q);
    svd.compute(ld.G, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(kLoopRankTolerance);
    q -= svd.solve(ld.residual);
    ++out.iterations;
  }
  if (qd) {
    loopJacobian(model, ld, q);
    svd.compute(ld.G, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(kLoopRankTolerance);
    *qd -= svd.solve(ld.G * *qd);
  }
  return out;
}

}  // namespace m2r::dynamics
