#include "m2r/dynamics/simulation.hpp"

#include <cmath>
#include <stdexcept>

#include "m2r/dynamics/aba.hpp"
#include "m2r/dynamics/energy.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "simulation_setup.hpp"

namespace m2r::dynamics {

namespace detail {

SimulationSteps checkSimulation(const Model& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0,
                                const SimulationRequest& request, const char* function) {
  if (q0.size() != model.nq || qd0.size() != model.nq)
    throw std::invalid_argument(std::string(function) + ": q0 and qd0 need " + std::to_string(model.nq) +
                                " entries (one per module), got " + std::to_string(q0.size()) + " and " +
                                std::to_string(qd0.size()));
  if (!(request.dt > 0) || !(request.t_end >= 0) || request.record_every < 1)
    throw std::invalid_argument(std::string(function) + ": need dt > 0, t_end >= 0, record_every >= 1");
  SimulationSteps n;
  n.steps = std::lround(request.t_end / request.dt);
  n.records = n.steps / request.record_every + 1;
  return n;
}

void startRecording(SimulationResult& r, long records, int nq) {
  r.t.reserve(records);
  r.energy.reserve(records);
  r.q.resize(records, nq);
  r.qd.resize(records, nq);
  r.tau.resize(records, nq);
}

void recordInstant(const Model& model, Data& data, const TorqueLaw& law, double t, const Eigen::VectorXd& q,
                   const Eigen::VectorXd& qd, Eigen::VectorXd& tau, const Eigen::Vector3d& g_world, long row,
                   SimulationResult& r) {
  if (law)
    law(t, q, qd, tau);
  else
    tau.setZero();
  r.t.push_back(t);
  r.q.row(row) = q.transpose();
  r.qd.row(row) = qd.transpose();
  r.tau.row(row) = tau.transpose();
  r.energy.push_back(kineticEnergy(model, data, q, qd) + potentialEnergy(model, data, q, g_world));
}

}  // namespace detail

Rk4Integrator::Rk4Integrator(const Model& model) {
  for (Eigen::VectorXd* v : {&tau_, &qs_, &qds_, &k1q_, &k1v_, &k2q_, &k2v_, &k3q_, &k3v_, &k4q_, &k4v_})
    *v = Eigen::VectorXd::Zero(model.nq);
}

void Rk4Integrator::step(const Model& model, Data& data, double t, double dt, Eigen::VectorXd& q, Eigen::VectorXd& qd,
                         const TorqueLaw& law, const Eigen::Vector3d& g) {
  checkData(model, data, "Rk4Integrator::step");
  if (tau_.size() != model.nq)
    throw std::invalid_argument("Rk4Integrator::step: the integrator was made for a model with " +
                                std::to_string(tau_.size()) + " joints, this model has " + std::to_string(model.nq) + " joints");
  stepWith(t, dt, q, qd, [&](double ts, const Eigen::VectorXd& qq, const Eigen::VectorXd& vv, Eigen::VectorXd& dv) {
    if (law)
      law(ts, qq, vv, tau_);
    else
      tau_.setZero();
    dv = aba(model, data, qq, vv, tau_, g);
  });
}

SimulationResult simulate(const Model& model, Data& data, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0,
                          const SimulationRequest& request, const TorqueLaw& law) {
  checkData(model, data, "simulate");
  const auto [steps, records] = detail::checkSimulation(model, q0, qd0, request, "simulate");
  SimulationResult r;
  detail::startRecording(r, records, model.nq);
  Eigen::VectorXd q = q0, qd = qd0, tau = Eigen::VectorXd::Zero(model.nq);
  Rk4Integrator rk4(model);
  long row = 0;
  auto record = [&](double t) { detail::recordInstant(model, data, law, t, q, qd, tau, request.gravity, row++, r); };
  record(0.0);
  for (long k = 0; k < steps; ++k) {
    const double t = k * request.dt;
    rk4.step(model, data, t, request.dt, q, qd, law, request.gravity);
    if ((k + 1) % request.record_every == 0) record((k + 1) * request.dt);
  }
  return r;
}

TorqueLaw pdTracking(const Model& model, const PdGains& gains, Reference reference, const Eigen::Vector3d& g) {
  if (gains.kp.size() != model.nq || gains.kd.size() != model.nq)
    throw std::invalid_argument("pdTracking: kp and kd need " + std::to_string(model.nq) + " entries");
  struct State {
    State(const Model& m) : data(m), q(m.nq), qd(m.nq), qdd(m.nq) {}
    Data data;
    Eigen::VectorXd q, qd, qdd;
  };
  auto st = std::make_shared<State>(model);
  const Model* mp = &model;
  return [mp, st, gains, reference = std::move(reference), g](double t, const Eigen::VectorXd& q,
                                                              const Eigen::VectorXd& qd, Eigen::VectorXd& tau) {
    reference(t, st->q, st->qd, st->qdd);
    tau = gains.kp.cwiseProduct(st->q - q) + gains.kd.cwiseProduct(st->qd - qd);
    if (gains.feedforward) tau += rnea(*mp, st->data, st->q, st->qd, st->qdd, g);
  };
}

Reference sinusoidReference(const SinusoidTrajectory& traj, double scale) {
  return [traj, scale](double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) {
    traj.evaluate(t, scale, q, qd, qdd);
  };
}

}  // namespace m2r::dynamics
