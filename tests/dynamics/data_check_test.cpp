// Every algorithm checks at entry that its Data (GlobalForm, Rk4Integrator) was made for a model of this
// size: a mismatch throws std::invalid_argument naming the function, what the workspace was made for and
// what the model is, and leaves no out-of-bounds write behind (the sanitizer build runs this file too).
#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>
#include <string>

#include "m2r/dynamics/aba.hpp"
#include "m2r/dynamics/coriolis.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/energy.hpp"
#include "m2r/dynamics/feasibility.hpp"
#include "m2r/dynamics/floating_base.hpp"
#include "m2r/dynamics/global_form.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/jacobian.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "m2r/dynamics/simulation.hpp"
#include "m2r/dynamics/static_holding.hpp"
#include "test_util.hpp"

namespace m2r::dynamics::test {
namespace {

/// `call` throws std::invalid_argument whose message names `function` and both sizes.
void expectMismatch(const std::function<void()>& call, const std::string& function, int made_for, int model_nq) {
  try {
    call();
    ADD_FAILURE() << function << ": no exception for a Data made for " << made_for << " joints, model has "
                  << model_nq;
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(function + ":", 0), 0u) << what;
    EXPECT_NE(what.find(std::to_string(made_for) + " joints"), std::string::npos) << what;
    EXPECT_NE(what.find(std::to_string(model_nq) + " joints"), std::string::npos) << what;
  }
}

TEST(DataCheck, EveryAlgorithmRejectsADataMadeForAnotherModelSize) {
  const std::uint64_t seed = 4242;
  const Model model = buildModel(buildKinematicTree(randomAssembly(6, seed)));
  std::mt19937_64 rng(seed);
  const State s = randomState(6, rng);
  const std::vector<Vector6d> f(model.nbodies, Vector6d::Constant(0.1));
  SinusoidTrajectory traj;
  traj.A = Eigen::VectorXd::Constant(6, 0.1);
  traj.B = Eigen::VectorXd::Constant(6, 0.5);
  traj.t_end = 1;
  const JointTrajectory samples = sample(traj);
  for (int other : {3, 9}) {  // a smaller model (the overrun) and a larger one
    SCOPED_TRACE("seed " + std::to_string(seed) + ", Data made for " + std::to_string(other) + " modules");
    const Model small = buildModel(buildKinematicTree(randomAssembly(other, seed + other)));
    Data d(small);
    EXPECT_EQ(d.model_nq, other);
    EXPECT_EQ(d.model_nbodies, other + 1);
    Eigen::VectorXd peak(6);
    const std::vector<std::pair<std::string, std::function<void()>>> calls = {
        {"rnea", [&] { rnea(model, d, s.q, s.qd, s.qdd); }},
        {"rnea", [&] { rnea(model, d, s.q, s.qd, s.qdd, f); }},
        {"crba", [&] { crba(model, d, s.q); }},
        {"coriolisMatrix", [&] { coriolisMatrix(model, d, s.q, s.qd); }},
        {"aba", [&] { aba(model, d, s.q, s.qd, s.tau); }},
        {"aba", [&] { aba(model, d, s.q, s.qd, s.tau, f); }},
        {"gravity", [&] { gravity(model, d, s.q); }},
        {"nonlinearEffects", [&] { nonlinearEffects(model, d, s.q, s.qd); }},
        {"staticHoldingTorques", [&] { staticHoldingTorques(model, d, s.q); }},
        {"staticHoldingTorques", [&] { staticHoldingMargin(model, d, s.q); }},
        {"kineticEnergy", [&] { kineticEnergy(model, d, s.q, s.qd); }},
        {"potentialEnergy", [&] { potentialEnergy(model, d, s.q); }},
        {"torqueSeries", [&] { torqueSeries(model, d, samples); }},
        {"checkTrajectory", [&] { checkTrajectory(model, d, samples); }},
        {"checkSinusoid", [&] { checkSinusoid(model, d, traj); }},
        {"checkStaticHolding", [&] { checkStaticHolding(model, d, s.q); }},
        {"scaledPeaks", [&] { scaledPeaks(model, d, samples, 1.0, kStandardGravity, peak); }},
        {"simulate", [&] {
           SimulationRequest req;
           req.t_end = 0.01;
           simulate(model, d, s.q, s.qd, req);
         }},
        {"Rk4Integrator::step", [&] {
           Rk4Integrator rk4(model);
           Eigen::VectorXd q = s.q, qd = s.qd;
           rk4.step(model, d, 0, 1e-3, q, qd, {});
         }},
        {"jacobian", [&] { jacobian(model, d, s.q, 6, Eigen::Vector3d::Zero()); }},
    };
    for (const auto& [function, call] : calls) expectMismatch(call, function, other, 6);
    // The floating base's FloatingData.
    FloatingData fd(small);
    const Eigen::VectorXd fq = floatingConfiguration(model, model.T_world_root, s.q);
    const Eigen::VectorXd fv = Eigen::VectorXd::Zero(12);
    const std::vector<std::pair<std::string, std::function<void()>>> floating_calls = {
        {"rneaFloating", [&] { rneaFloating(model, fd, fq, fv, fv); }},
        {"rneaFloating", [&] { rneaFloating(model, fd, fq, fv, fv, f); }},
        {"crbaFloating", [&] { crbaFloating(model, fd, fq); }},
        {"abaFloating", [&] { abaFloating(model, fd, fq, fv, fv); }},
        {"abaFloating", [&] { abaFloating(model, fd, fq, fv, fv, f); }},
        {"gravityFloating", [&] { gravityFloating(model, fd, fq); }},
        {"nonLinearEffectsFloating", [&] { nonLinearEffectsFloating(model, fd, fq, fv); }},
        {"jacobianFloating", [&] { jacobianFloating(model, fd, fq, 6, Eigen::Vector3d::Zero()); }},
    };
    for (const auto& [function, call] : floating_calls) expectMismatch(call, function, other, 6);
    // The workspaces of the global form and of the integrator are checked the same way.
    GlobalForm gf(small);
    expectMismatch([&] { globalForm(model, gf, s.q, s.qd); }, "globalForm", other, 6);
    expectMismatch([&] { globalInverseDynamics(model, gf, s.q, s.qd, s.qdd); }, "globalForm", other, 6);
    Data right(model);
    Rk4Integrator rk4_small(small);
    Eigen::VectorXd q = s.q, qd = s.qd;
    expectMismatch([&] { rk4_small.step(model, right, 0, 1e-3, q, qd, {}); }, "Rk4Integrator::step", other, 6);
  }
  // A Data made for this model passes, and so does one made for another model of the same size.
  Data right(model);
  EXPECT_NO_THROW(rnea(model, right, s.q, s.qd, s.qdd));
  Data same_size(buildModel(buildKinematicTree(randomAssembly(6, seed + 1))));
  EXPECT_NO_THROW(rnea(model, same_size, s.q, s.qd, s.qdd));
  EXPECT_LT((same_size.tau - right.tau).cwiseAbs().maxCoeff(), 1e-12 * (1 + right.tau.cwiseAbs().maxCoeff()));
}

}  // namespace
}  // namespace m2r::dynamics::test
