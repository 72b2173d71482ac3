#pragma once
// The argument checks and sizes shared by simulate() and simulateConstrained(), private to m2r_dynamics.
#include "m2r/dynamics/simulation.hpp"

namespace m2r::dynamics::detail {

/// Steps and recorded instants of a run over [0, request.t_end].
struct SimulationSteps {
  long steps = 0;    ///< round(t_end / dt)
  long records = 0;  ///< steps / record_every + 1 (the initial state included)
};

/// Throws std::invalid_argument naming `function` when q0 or qd0 has the wrong size, or dt <= 0, t_end < 0 or
/// record_every < 1; returns the run's steps and records.
SimulationSteps checkSimulation(const Model& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0,
                                const SimulationRequest& request, const char* function);

/// Sizes r's series for `records` instants of `nq` joints (recordInstant() fills them row by row).
void startRecording(SimulationResult& r, long records, int nq);

/// Records the instant t into row `row` of r: q, q̇, the law's τ (zero without a law, written into `tau`)
/// and the energy (kinetic + potential under g_world).
void recordInstant(const Model& model, Data& data, const TorqueLaw& law, double t, const Eigen::VectorXd& q,
                   const Eigen::VectorXd& qd, Eigen::VectorXd& tau, const Eigen::Vector3d& g_world, long row,
                   SimulationResult& r);

}  // namespace m2r::dynamics::detail
