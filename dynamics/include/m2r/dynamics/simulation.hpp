#pragma once
// Forward simulation: M(q) q̈ = τ - C(q, q̇) q̇ - N(q) integrated with fixed-step RK4 (q̈ from aba()).
// No friction, no joint limits (the motion may leave ±90°; check the result if that matters).
#include <functional>
#include <memory>
#include <vector>

#include "m2r/dynamics/data.hpp"
#include "m2r/dynamics/trajectory.hpp"

namespace m2r::dynamics {

/// Motor torques τ(t, q, q̇) (N m, module order), written into `tau` (already sized nq; do not resize).
using TorqueLaw =
    std::function<void(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::VectorXd& tau)>;
/// A reference motion: q, q̇, q̈ at time t (module order, already sized nq).
using Reference =
    std::function<void(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd)>;

struct SimulationRequest {
  double dt = 1e-3;                            ///< s, fixed step
  double t_end = 1.0;                          ///< s
  Eigen::Vector3d gravity = kStandardGravity;  ///< world frame, m/s²
  int record_every = 1;                        ///< keep every k-th step (the initial state always)
};

struct SimulationResult {
  std::vector<double> t;       ///< s
  Eigen::MatrixXd q, qd, tau;  ///< rows = recorded instants, columns = modules; tau at the start of the step
  std::vector<double> energy;  ///< kinetic + potential, J (potential zero at the world origin)
};

/// Fixed-step RK4 on the state (q, q̇). Holds its stage buffers; allocates nothing per step (the torque
/// law may, if it is written to).
class Rk4Integrator {
 public:
  explicit Rk4Integrator(const Model& model);
  /// Advances (q, q̇) from t to t + dt in place. An empty law means τ = 0 (passive).
  void step(const Model& model, Data& data, double t, double dt, Eigen::VectorXd& q, Eigen::VectorXd& qd,
            const TorqueLaw& law, const Eigen::Vector3d& g_world = kStandardGravity);
  /// The same RK4 step for any dynamics: accel(t, q, q̇, q̈) writes the acceleration at (t, q, q̇) into q̈
  /// (step() passes ABA under the torque law; simulateConstrained() the constrained forward dynamics).
  template <class Acceleration>
  void stepWith(double t, double dt, Eigen::VectorXd& q, Eigen::VectorXd& qd, Acceleration&& accel) {
    accel(t, q, qd, k1v_);
    qs_ = q + 0.5 * dt * qd;
    qds_ = qd + 0.5 * dt * k1v_;
    k2q_ = qds_;
    accel(t + 0.5 * dt, qs_, qds_, k2v_);
    qs_ = q + 0.5 * dt * k2q_;
    qds_ = qd + 0.5 * dt * k2v_;
    k3q_ = qds_;
    accel(t + 0.5 * dt, qs_, qds_, k3v_);
    qs_ = q + dt * k3q_;
    qds_ = qd + dt * k3v_;
    accel(t + dt, qs_, qds_, k4v_);
    q += (dt / 6.0) * (qd + 2.0 * k2q_ + 2.0 * k3q_ + qds_);
    qd += (dt / 6.0) * (k1v_ + 2.0 * k2v_ + 2.0 * k3v_ + k4v_);
  }

 private:
  Eigen::VectorXd tau_, qs_, qds_, k1q_, k1v_, k2q_, k2v_, k3q_, k3v_, k4q_, k4v_;
};

/// Simulates from (q0, q̇0) over [0, request.t_end] under `law` (empty: passive, τ = 0).
/// Throws std::invalid_argument for wrong sizes or a non-positive dt.
SimulationResult simulate(const Model& model, Data& data, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0,
                          const SimulationRequest& request, const TorqueLaw& law = {});

struct PdGains {
  Eigen::VectorXd kp;       ///< N m / rad, per module
  Eigen::VectorXd kd;       ///< N m s / rad, per module
  bool feedforward = true;  ///< add τ_ff = rnea(q_ref, q̇_ref, q̈_ref) (computed-torque feedforward)
};

/// PD tracking: τ = kp (q_ref - q) + kd (q̇_ref - q̇) [+ rnea(q_ref, q̇_ref, q̈_ref)]. The returned law
/// owns its buffers (one Data of its own); `model` must outlive it.
TorqueLaw pdTracking(const Model& model, const PdGains& gains, Reference reference,
                     const Eigen::Vector3d& g_world = kStandardGravity);

/// The sinusoid family as a Reference.
Reference sinusoidReference(const SinusoidTrajectory& traj, double scale = 1.0);

}  // namespace m2r::dynamics
