// Forward simulation: passive motion conserves energy (measured drift, bounded), RK4 converges at fourth
// order, open-loop inverse-dynamics torques reproduce their trajectory, PD tracking converges.
#include "m2r/dynamics/simulation.hpp"

#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "test_util.hpp"

namespace m2r::dynamics::test {
namespace {

Assembly twoBranch() { return loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/two-branch.yaml"); }

TEST(Simulation, PassiveMotionConservesEnergyOverTenSeconds) {
  std::mt19937_64 rng(1717);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<std::pair<std::string, Assembly>> cases = {{"two-branch", twoBranch()}};
  for (int n : {2, 5, 9}) cases.emplace_back("random " + std::to_string(n), randomAssembly(n, 40 + n));
  for (const auto& [name, a] : cases) {
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    Eigen::VectorXd q0(a.size());
    for (int i = 0; i < a.size(); ++i) q0[i] = 0.8 * u(rng);
    const Eigen::VectorXd qd0 = Eigen::VectorXd::Zero(a.size());
    SimulationRequest req;
    req.dt = 5e-4;
    req.t_end = 10.0;
    req.record_every = 20;
    const SimulationResult r = simulate(model, data, q0, qd0, req);
    // Drift relative to the energy that moves around: the largest kinetic energy reached, or m g l.
    double drift = 0, e_min = r.energy[0], e_max = r.energy[0];
    for (double e : r.energy) {
      drift = std::max(drift, std::abs(e - r.energy[0]));
      e_min = std::min(e_min, e);
      e_max = std::max(e_max, e);
    }
    const double scale = std::max(model.totalMass() * 9.81 * 0.1, r.energy[0] - e_min);
    std::ostringstream measured;
    measured << drift / scale;
    RecordProperty(name + " relative energy drift over 10 s", measured.str());
    // Measured here (RK4, 0.5 ms): 1.2e-7 for the two-branch robot (its columns fall and whip around; at
    // 1 ms it is 1.1e-5, so the drift is RK4's truncation error), below 2e-8 for the random trees. Bounded
    // at 1e-6.
    EXPECT_LT(drift / scale, 1e-6) << name << "\n" << assemblyToYaml(a) << "q0 = " << vec(q0);
    // the motion must be real for the test to mean anything
    EXPECT_GT((r.q.bottomRows(1).transpose() - q0).cwiseAbs().maxCoeff() + r.qd.cwiseAbs().maxCoeff(), 0.1) << name;
  }
}

TEST(Simulation, Rk4ConvergesAtFourthOrder) {
  const Assembly a = randomAssembly(4, 77);
  const Model model = buildModel(buildKinematicTree(a));
  Data data(model);
  Eigen::VectorXd q0(4), qd0(4);
  q0 << 0.4, -0.3, 0.6, 0.2;
  qd0 << 0.5, 0.0, -0.4, 0.3;
  auto finalState = [&](double dt) {
    SimulationRequest req;
    req.dt = dt;
    req.t_end = 1.0;
    req.record_every = static_cast<int>(std::lround(1.0 / dt));
    return Eigen::VectorXd(simulate(model, data, q0, qd0, req).q.bottomRows(1).transpose());
  };
  const Eigen::VectorXd ref = finalState(1.0 / 4096);
  const double e1 = (finalState(1.0 / 64) - ref).norm(), e2 = (finalState(1.0 / 128) - ref).norm();
  const double order = std::log2(e1 / e2);
  EXPECT_GT(order, 3.7) << "errors " << e1 << ", " << e2;
  EXPECT_LT(order, 4.3) << "errors " << e1 << ", " << e2;
}

TEST(Simulation, InverseDynamicsTorquesReproduceTheirTrajectory) {
  const Assembly a = twoBranch();
  const Model model = buildModel(buildKinematicTree(a));
  Data data(model), ff(model);
  SinusoidTrajectory traj;
  traj.A = Eigen::VectorXd::Constant(6, 0.3);
  traj.B = Eigen::VectorXd::Constant(6, 0.5);
  traj.B[1] = 0.25;
  const Reference ref = sinusoidReference(traj);
  Eigen::VectorXd rq(6), rqd(6), rqdd(6);
  // Without gravity: the upright columns are inverted pendulums under gravity, and an open-loop error would
  // grow like e^{t sqrt(g/l)} there, which is physics, not a flaw of the integrator.
  const Eigen::Vector3d g0 = Eigen::Vector3d::Zero();
  const TorqueLaw open_loop = [&](double t, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd& tau) {
    ref(t, rq, rqd, rqdd);
    tau = rnea(model, ff, rq, rqd, rqdd, g0);
  };
  ref(0, rq, rqd, rqdd);
  SimulationRequest req;
  req.dt = 1e-3;
  req.t_end = 2.0;
  req.record_every = 100;
  req.gravity = g0;
  const SimulationResult r = simulate(model, data, rq, rqd, req, open_loop);
  double err = 0;
  for (size_t k = 0; k < r.t.size(); ++k) {
    ref(r.t[k], rq, rqd, rqdd);
    err = std::max(err, (r.q.row(k).transpose() - rq).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(err, 1e-8);  // RK4 truncation, amplified by the open-loop instability over 2 s
}

TEST(Simulation, PdTrackingConverges) {
  const Assembly a = twoBranch();
  const Model model = buildModel(buildKinematicTree(a));
  Data data(model);
  SinusoidTrajectory traj;
  traj.A = Eigen::VectorXd::Constant(6, 0.2);
  traj.B = Eigen::VectorXd::Constant(6, 0.25);
  Eigen::VectorXd rq(6), rqd(6), rqdd(6);
  traj.evaluate(0, 1, rq, rqd, rqdd);
  // Critically damped at 20 rad/s on each joint's own inertia (diagonal of M at the start).
  const Eigen::VectorXd Mdiag = crba(model, data, rq).diagonal();
  const double w = 20.0;
  PdGains gains{w * w * Mdiag, 2 * w * Mdiag, true};
  const TorqueLaw law = pdTracking(model, gains, sinusoidReference(traj));
  const Eigen::VectorXd q0 = rq + Eigen::VectorXd::Constant(6, 0.1);
  SimulationRequest req;
  req.dt = 1e-3;
  req.t_end = 4.0;
  req.record_every = 4000;
  const SimulationResult r = simulate(model, data, q0, rqd, req, law);
  traj.evaluate(4.0, 1, rq, rqd, rqdd);
  EXPECT_LT((r.q.bottomRows(1).transpose() - rq).cwiseAbs().maxCoeff(), 1e-3 * 0.1);
}

}  // namespace
}  // namespace m2r::dynamics::test
