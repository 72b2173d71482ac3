#include <cmath>
#include <stdexcept>

#include "m2r/dynamics/constrained_dynamics.hpp"
#include "simulation_setup.hpp"

namespace m2r::dynamics {

ConstrainedSimulationResult simulateConstrained(const Model& model, Data& data, LoopData& ld,
                                                const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0,
                                                const ConstrainedSimulationRequest& request, const TorqueLaw& law) {
  checkData(model, data, "simulateConstrained");
  checkLoopData(model, ld, "simulateConstrained");
  const SimulationRequest& sr = request.simulation;
  const auto [steps, records] = detail::checkSimulation(model, q0, qd0, sr, "simulateConstrained");
  ConstrainedSimulationResult r;
  detail::startRecording(r, records, model.nq);
  r.residual.reserve(records);
  r.velocity_residual.reserve(records);

  const int n = model.nq;
  Eigen::VectorXd q = q0, qd = qd0, tau = Eigen::VectorXd::Zero(n);
  Rk4Integrator rk4(model);
  auto accel = [&](double t, const Eigen::VectorXd& qq, const Eigen::VectorXd& vv, Eigen::VectorXd& dv) {
    if (law)
      law(t, qq, vv, tau);
    else
      tau.setZero();
    dv = constrainedForwardDynamics(model, data, ld, qq, vv, tau, request.gains, sr.gravity);
  };
  long row = 0;
  auto record = [&](double t) {
    detail::recordInstant(model, data, law, t, q, qd, tau, sr.gravity, row, r);
    const bool loops = !model.loops.empty();
    r.residual.push_back(loops ? loopResidual(model, ld, q).cwiseAbs().maxCoeff() : 0.0);
    r.velocity_residual.push_back(loops ? (loopJacobian(model, ld, q) * qd).cwiseAbs().maxCoeff() : 0.0);
    ++row;
  };
  record(0.0);
  const double dt = sr.dt;
  for (long k = 0; k < steps; ++k) {
    const double t = k * dt;
    rk4.stepWith(t, dt, q, qd, accel);
    if (request.project) projectOntoLoops(model, ld, q, &qd);
    const double res = model.loops.empty() ? 0.0 : loopResidual(model, ld, q).cwiseAbs().maxCoeff();
    if (!q.allFinite() || !qd.allFinite() || !(res <= request.divergence_residual)) {
      r.status = ConstrainedSimulationStatus::Diverged;
      r.t_diverged = (k + 1) * dt;
      break;
    }
    if ((k + 1) % sr.record_every == 0) record((k + 1) * dt);
  }
  r.q.conservativeResize(row, n);
  r.qd.conservativeResize(row, n);
  r.tau.conservativeResize(row, n);
  return r;
}

}  // namespace m2r::dynamics
