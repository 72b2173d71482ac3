// Passive loop assemblies under gravity (dynamics/constrained_dynamics.hpp, simulateConstrained): the
// constraint residual after one step, and the residual growth and energy drift over a run without
// stabilisation, with Baumgarte stabilisation and with projection, all bounded. The mobile ring is the first
// enumerated 6-module ring (topology/enumeration.hpp) with a well-conditioned closed state away from zero
// (seeded search, kept conditioning of G ≥ 0.05); the example ring (rigid: a singular configuration with a
// first-order mobility of 3) is
// run at rest (it needs projection). Measured figures are printed (docs/dynamics.md quotes them).
#include <iostream>

#include "loop_test_util.hpp"
#include "m2r/dynamics/constrained_dynamics.hpp"
#include "m2r/dynamics/energy.hpp"

namespace m2r::dynamics::test {
namespace {

struct MobileRing {
  Assembly assembly;
  State state;
};

/// The first enumerated ring of 6 modules with a moving, well-conditioned closed state (seed 9001).
MobileRing mobileRing() {
  std::mt19937_64 rng(9001);
  for (const Assembly& a : enumeratedRings(6)) {
    const Model model = buildModel(buildKinematicTree(a));
    for (int k = 0; k < 5; ++k) {
      State s;
      if (randomConsistentState(model, rng, 0.8, s) && keptConditioning(model, s.q) >= 0.05 &&
          s.qd.norm() > 0.1 && s.q.cwiseAbs().maxCoeff() > 0.5) {
        return {a, s};
      }
    }
  }
  return {};
}

struct Drift {
  double residual = 0;           ///< max ‖r‖∞ over the run
  double velocity_residual = 0;  ///< max ‖G q̇‖∞
  double energy = 0;             ///< max |E − E0|, J
};

Drift measure(const ConstrainedSimulationResult& r) {
  Drift d;
  for (size_t i = 0; i < r.t.size(); ++i) {
    d.residual = std::max(d.residual, r.residual[i]);
    d.velocity_residual = std::max(d.velocity_residual, r.velocity_residual[i]);
    d.energy = std::max(d.energy, std::abs(r.energy[i] - r.energy[0]));
  }
  return d;
}

std::ostream& operator<<(std::ostream& os, const Drift& d) {
  return os << "max |r| " << d.residual << ", max |G qd| " << d.velocity_residual << ", max |E - E0| "
            << d.energy << " J";
}

TEST(ConstrainedSimulation, PassiveMobileRingDriftIsBounded) {
  const MobileRing ring = mobileRing();
  ASSERT_GT(ring.assembly.size(), 0) << "no mobile 6-module ring found";
  const Model model = buildModel(buildKinematicTree(ring.assembly));
  Data data(model);
  LoopData ld(model);
  const std::string what = describeCase(9001, ring.assembly, ring.state);
  const double E_scale = kineticEnergy(model, data, ring.state.q, ring.state.qd) +
                         model.totalMass() * 9.81 * ring.assembly.spec->edge;

  // One step from a closed state stays closed to the integrator's local error.
  ConstrainedSimulationRequest one;
  one.simulation.dt = 1e-3;
  one.simulation.t_end = 1e-3;
  const ConstrainedSimulationResult r1 = simulateConstrained(model, data, ld, ring.state.q, ring.state.qd, one);
  EXPECT_LT(r1.residual.back(), 1e-12) << what;
  EXPECT_LT(r1.velocity_residual.back(), 1e-10) << what;

  for (const double dt : {1e-3, 5e-3}) {
    ConstrainedSimulationRequest req;
    req.simulation.dt = dt;
    req.simulation.t_end = 3.0;
    const ConstrainedSimulationResult rn = simulateConstrained(model, data, ld, ring.state.q, ring.state.qd, req);
    EXPECT_EQ(rn.status, ConstrainedSimulationStatus::Completed);
    const Drift none = measure(rn);
    req.gains = BaumgarteGains::criticallyDamped(0.05);
    const Drift baum = measure(simulateConstrained(model, data, ld, ring.state.q, ring.state.qd, req));
    req.gains = {};
    req.project = true;
    const Drift proj = measure(simulateConstrained(model, data, ld, ring.state.q, ring.state.qd, req));
    std::cout << ring.assembly.name << ", dt " << dt << " s, 3 s (energy scale " << E_scale << " J)\n"
              << "  none:       " << none << "\n  Baumgarte:  " << baum << "\n  projection: " << proj << "\n";
    EXPECT_LT(none.residual, 1e-5) << what;
    EXPECT_LT(baum.residual, 1e-7) << what;
    EXPECT_LT(proj.residual, 1e-11) << what;
    EXPECT_LT(none.energy, 1e-4 * E_scale) << what;
    EXPECT_LT(baum.energy, 1e-4 * E_scale) << what;
    EXPECT_LT(proj.energy, 1e-4 * E_scale) << what;
  }
}

TEST(ConstrainedSimulation, ExampleRingAtRestNeedsProjection) {
  // Lying flat, the example ring is at a singular configuration: G has rank 3, so the acceleration-level
  // constraint lets gravity start three sagging modes that the closed ring (rigid at second order) does
  // not have. Baumgarte cannot pull them back (r has no gradient along them there): the run diverges, and
  // says so. Projection holds the ring where it is, dissipating a little energy.
  const Model model = buildModel(buildKinematicTree(exampleRing()));
  Data data(model);
  LoopData ld(model);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nq);
  ConstrainedSimulationRequest req;
  req.simulation.dt = 1e-3;
  req.simulation.t_end = 2.0;
  for (const bool baumgarte : {false, true}) {
    req.gains = baumgarte ? BaumgarteGains::criticallyDamped(0.05) : BaumgarteGains{};
    const ConstrainedSimulationResult r = simulateConstrained(model, data, ld, zero, zero, req);
    EXPECT_EQ(r.status, ConstrainedSimulationStatus::Diverged);
    EXPECT_LT(r.t_diverged, 2.0);
    EXPECT_EQ(static_cast<long>(r.t.size()), r.q.rows());
    for (double res : r.residual) EXPECT_LE(res, req.divergence_residual);
    std::cout << "example ring at rest, " << (baumgarte ? "Baumgarte" : "none") << ": diverged at t = "
              << r.t_diverged << " s\n";
  }
  req.gains = {};
  req.project = true;
  const ConstrainedSimulationResult r = simulateConstrained(model, data, ld, zero, zero, req);
  EXPECT_EQ(r.status, ConstrainedSimulationStatus::Completed);
  const Drift d = measure(r);
  std::cout << "example ring at rest, projection: " << d << ", max |q| " << r.q.cwiseAbs().maxCoeff() << "\n";
  EXPECT_LT(d.residual, 1e-11);
  EXPECT_LT(r.q.cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT(d.energy, 1e-4);
}

}  // namespace
}  // namespace m2r::dynamics::test
