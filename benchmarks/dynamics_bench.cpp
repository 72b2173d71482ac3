// Dynamics benchmarks: m2r's RNEA, CRBA, Coriolis, ABA, gravity and the paper's global form, beside
// Orocos KDL's tree RNEA and DART's inverse dynamics and mass matrix on the SAME exported URDF and the SAME
// states, for the two-branch robot and random trees and chains of 6..96 modules; plus the paper's whole
// trajectory (1001 instants); and the floating-base RNEA and CRBA (floating_base.hpp) beside the fixed-base
// ones on the same robots and joint states. benchmarks/run_dynamics.sh turns the JSON output into
// docs/performance.md's tables of ratios.
//
// Names: <algorithm>/<robot>, robot = two-branch | tree<N> | chain<N>. Counter "modules" = N.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <random>

#include "m2r/dynamics/aba.hpp"
#include "m2r/dynamics/coriolis.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/feasibility.hpp"
#include "m2r/dynamics/floating_base.hpp"
#include "m2r/dynamics/global_form.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "m2r/dynamics/static_holding.hpp"
#include "m2r/topology/random_assembly.hpp"
#include "peer_models.hpp"

namespace {

using namespace m2r;
using namespace m2r::dynamics;

constexpr int kStates = 32;

/// Everything one robot needs, built once (the Pinocchio model-fixture idea).
struct Robot {
  explicit Robot(const Assembly& a)
      : tree(buildKinematicTree(a)), model(buildModel(tree)), data(model), fdata(model), kdl(tree), dart(tree) {
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int k = 0; k < kStates; ++k) {
      Eigen::VectorXd q(model.nq), qd(model.nq), qdd(model.nq), tau(model.nq);
      for (int i = 0; i < model.nq; ++i) {
        q[i] = 0.5 * M_PI * u(rng);
        qd[i] = u(rng);
        qdd[i] = u(rng);
        tau[i] = u(rng);
      }
      this->q.push_back(q);
      this->qd.push_back(qd);
      this->qdd.push_back(qdd);
      this->tau.push_back(tau);
      // The same joint state on a floating base at the fixed base's pose, with a random root twist.
      Eigen::VectorXd v(6 + model.nq), a(6 + model.nq);
      for (int i = 0; i < 6; ++i) {
        v[i] = u(rng);
        a[i] = u(rng);
      }
      v.tail(model.nq) = qd;
      a.tail(model.nq) = qdd;
      fq.push_back(floatingConfiguration(model, model.T_world_root, q));
      fv.push_back(v);
      fa.push_back(a);
    }
  }
  KinematicTree tree;
  Model model;
  Data data;
  FloatingData fdata;
  peers::KdlModel kdl;
  peers::DartModel dart;
  std::vector<Eigen::VectorXd> q, qd, qdd, tau;
  std::vector<Eigen::VectorXd> fq, fv, fa;  ///< floating base: [root pose; q], [root twist; qd], [..; qdd]
};

Assembly makeAssembly(const std::string& name) {
  if (name == "two-branch") return loadAssembly(std::string(M2R_SOURCE_DIR_BENCH) + "/examples/assemblies/two-branch.yaml");
  RandomAssemblyRequest req;
  req.chain = name.rfind("chain", 0) == 0;
  req.modules = std::stoi(name.substr(req.chain ? 5 : 4));
  req.seed = 2026 + req.modules;
  req.random_base = !req.chain;
  req.reverse_dock_probability = req.chain ? 0.0 : 0.3;
  return randomTreeAssembly(req);
}

Robot& robot(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Robot>> robots;
  auto& r = robots[name];
  if (!r) r = std::make_unique<Robot>(makeAssembly(name));
  return *r;
}

void tag(benchmark::State& state, const Robot& r) { state.counters["modules"] = r.model.nq; }

// ---- m2r ----
void BM_Rnea(benchmark::State& state, const std::string& name) {
  Robot& r = robot(name);
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(rnea(r.model, r.data, r.q[k], r.qd[k], r.qdd[k]).data());
    k = (k + 1) % kStates;
  }
  tag(state, r);
}
void BM_Crba(benchmark::State& state, const std::string& name) {
  Robot& r = robot(name);
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(crba(r.model, r.data, r.q[k]).data());
    k = (k + 1) % kStates;
  }
  tag(state, r);
}
void BM_Coriolis(benchmark::State& state, const std::string& name) {
  Robot& r = robot(name);
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(coriolisMatrix(r.model, r.data, r.q[k], r.qd[k]).data());
    k = (k + 1) % kStates;
  }
  tag(state, r);
}
void BM_Aba(benchmark::State& state, const std::string& name) {
  Robot& r = robot(name);
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(aba(r.model, r.data, r.q[k], r.qd[k], r.tau[k]).data());
    k = (k + 1) % kStates;
  }
  tag(state, r);
}
void BM_Gravity(benchmark::State& state, const std::string& name) {
  Robot& r = robot(name);
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(gravity(r.model, r.data, r.q[k]).data());
    k = (k + 1) % kStates;
  }
  tag(state, r);
}
void BM_StaticHolding(benchmark::State& state, const std::string& name) {
  Robot& r = robot(name);
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(staticHoldingTorques(r.model, r.data, r.q[k]).data());
    k = (k + 1) % kStates;
  }
  tag(state, r);
}
void BM_GlobalForm(benchmark::State& state, const std::string& name) {
  Robot& r = robot(name);
  GlobalForm gf(r.model);
  int k = 0;
  for (auto _ : state) {
    globalForm(r.model, gf, r.q[k], r.qd[k]);
    benchmark::DoNotOptimize(gf.M.data());
    k = (k + 1) % kStates;
  }
  tag(state, r);
}

// ---- floating base, same robots and joint states ----
void BM_RneaFloating(benchmark::State& state, const std::string& name) {
  Robot& r = robot(name);
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(rneaFloating(r.model, r.fdata, r.fq[k], r.fv[k], r.fa[k]).data());
    k = (k + 1) % kStates;
  }
  tag(state, r);
}
void BM_CrbaFloating(benchmark::State& state, const std::string& name) {
  Robot& r = robot(name);
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(crbaFloating(r.model, r.fdata, r.fq[k]).data());
    k = (k + 1) % kStates;
  }
  tag(state, r);
}

// ---- peers, same states ----
void BM_KdlRnea(benchmark::State& state, const std::string& name) {
  Robot& r = robot(name);
  KDL::TreeIdSolver_RNE solver(r.kdl.tree(), KDL::Vector(0, 0, -9.81));
  const int n = r.model.nq;
  KDL::JntArray q(n), qd(n), qdd(n), tau(n);
  std::vector<KDL::JntArray> Q(kStates, q), QD(kStates, q), QDD(kStates, q);
  for (int k = 0; k < kStates; ++k)
    for (int m = 0; m < n; ++m) {
      Q[k](r.kdl.index()[m]) = r.q[k][m];
      QD[k](r.kdl.index()[m]) = r.qd[k][m];
      QDD[k](r.kdl.index()[m]) = r.qdd[k][m];
    }
  const KDL::WrenchMap none;
  int k = 0;
  for (auto _ : state) {
    solver.CartToJnt(Q[k], QD[k], QDD[k], none, tau);
    benchmark::DoNotOptimize(tau.data.data());
    k = (k + 1) % kStates;
  }
  tag(state, r);
}
/// KDL has no tree mass matrix: n tree RNEA calls (unit accelerations, q̇ = 0, no gravity) give it column by
/// column, the way a KDL user on a tree would get M(q).
void BM_KdlMassMatrixByRnea(benchmark::State& state, const std::string& name) {
  Robot& r = robot(name);
  KDL::TreeIdSolver_RNE solver(r.kdl.tree(), KDL::Vector(0, 0, 0));
  const int n = r.model.nq;
  KDL::JntArray q(n), zero(n), e(n), tau(n);
  Eigen::MatrixXd M(n, n);
  const KDL::WrenchMap none;
  int k = 0;
  for (auto _ : state) {
    for (int m = 0; m < n; ++m) q(r.kdl.index()[m]) = r.q[k][m];
    for (int j = 0; j < n; ++j) {
      e.data.setZero();
      e(j) = 1;
      solver.CartToJnt(q, zero, e, none, tau);
      M.col(j) = tau.data;
    }
    benchmark::DoNotOptimize(M.data());
    k = (k + 1) % kStates;
  }
  tag(state, r);
}
void BM_DartInverseDynamics(benchmark::State& state, const std::string& name) {
  Robot& r = robot(name);
  auto skel = r.dart.skeleton();
  skel->setGravity(Eigen::Vector3d(0, 0, -9.81));
  const Eigen::MatrixXd& P = r.dart.permutation();
  std::vector<Eigen::VectorXd> Q, QD, QDD;
  for (int k = 0; k < kStates; ++k) {
    Q.push_back(P * r.q[k]);
    QD.push_back(P * r.qd[k]);
    QDD.push_back(P * r.qdd[k]);
  }
  int k = 0;
  for (auto _ : state) {
    skel->setPositions(Q[k]);
    skel->setVelocities(QD[k]);
    skel->setAccelerations(QDD[k]);
    skel->computeInverseDynamics(false, false, false);
    benchmark::ClobberMemory();
    benchmark::DoNotOptimize(skel->getForce(0));  // getForces() would copy the vector into the timing
    k = (k + 1) % kStates;
  }
  tag(state, r);
}
void BM_DartMassMatrix(benchmark::State& state, const std::string& name) {
  Robot& r = robot(name);
  auto skel = r.dart.skeleton();
  const Eigen::MatrixXd& P = r.dart.permutation();
  std::vector<Eigen::VectorXd> Q;
  for (int k = 0; k < kStates; ++k) Q.push_back(P * r.q[k]);
  int k = 0;
  for (auto _ : state) {
    skel->setPositions(Q[k]);
    benchmark::DoNotOptimize(skel->getMassMatrix().data());
    k = (k + 1) % kStates;
  }
  tag(state, r);
}

// ---- the paper's whole trajectory: 1001 instants of RNEA on the two-branch robot ----
// scaledPeaks() on the sampled trajectory: one step of checkSinusoid's scale bisection, the call it repeats.
void BM_PaperTrajectory(benchmark::State& state) {
  Robot& r = robot("two-branch");
  SinusoidTrajectory traj;
  traj.A = (Eigen::VectorXd(6) << 0.1, 0.1, 0.1, 0, -0.1, -0.1).finished();
  traj.B = (Eigen::VectorXd(6) << 0.25, 0.25, 0.25, 0, 0.25, 0.25).finished();
  const JointTrajectory samples = sample(traj);
  Eigen::VectorXd peak(6);
  for (auto _ : state) {
    scaledPeaks(r.model, r.data, samples, 1.0, kStandardGravity, peak);
    benchmark::DoNotOptimize(peak.data());
  }
  state.counters["instants"] = samples.samples();
}
BENCHMARK(BM_PaperTrajectory)->Unit(benchmark::kMicrosecond);

const bool registered = [] {
  std::vector<std::string> robots = {"two-branch"};
  for (int n : {6, 12, 24, 48, 96}) robots.push_back("tree" + std::to_string(n));
  for (int n : {6, 12, 24, 48, 96}) robots.push_back("chain" + std::to_string(n));
  using Fn = void (*)(benchmark::State&, const std::string&);
  const std::vector<std::pair<const char*, Fn>> fns = {
      {"Rnea", BM_Rnea},         {"Crba", BM_Crba},
      {"Coriolis", BM_Coriolis}, {"Aba", BM_Aba},
      {"Gravity", BM_Gravity},   {"StaticHolding", BM_StaticHolding},
      {"RneaFloating", BM_RneaFloating}, {"CrbaFloating", BM_CrbaFloating},
      {"KdlRnea", BM_KdlRnea},   {"KdlMassMatrixByRnea", BM_KdlMassMatrixByRnea},
      {"DartInverseDynamics", BM_DartInverseDynamics}, {"DartMassMatrix", BM_DartMassMatrix}};
  for (const auto& [fname, fn] : fns)
    for (const auto& rname : robots)
      benchmark::RegisterBenchmark((std::string(fname) + "/" + rname).c_str(), fn, rname)->Unit(benchmark::kNanosecond);
  for (const auto& rname : robots)  // O(n³): fewer iterations for the big ones
    benchmark::RegisterBenchmark(("GlobalForm/" + rname).c_str(), BM_GlobalForm, rname)
        ->Unit(benchmark::kMicrosecond)
        ->MinTime(rname.find("96") != std::string::npos ? 0.05 : 0.2);
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
