// m2r bench FILE [--iterations N] [--seed S] [--json]
// Nanoseconds per call of each dynamics algorithm on this assembly, measured in-process on random states
// (seeded). For careful numbers and peer comparisons use the benchmarks/ binary (docs/performance.md).
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <optional>
#include <random>

#include "cli_common.hpp"
#include "dynamics_cli.hpp"
#include "m2r/dynamics/aba.hpp"
#include "m2r/dynamics/coriolis.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/global_form.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

namespace {

/// Most calls per algorithm: enough for a stable mean, few enough that a typo does not run for hours.
constexpr int kMaxIterations = 10000000;

/// Mean time per call and the number of calls it is the mean of.
struct Timing {
  double ns = 0;
  int calls = 0;
};

/// Mean ns per call of f(state k) over at most `iterations` calls cycling through the states.
template <class F>
Timing nsPerCall(int iterations, int states, F&& f) {
  // Both loops also stop at a time budget (after at least one call), so that a large assembly costs about
  // a second per algorithm whatever `iterations` says: the mean is over the calls actually made.
  using Clock = std::chrono::steady_clock;
  constexpr std::chrono::milliseconds kWarmUpBudget{100}, kBudget{1000};
  volatile double sink = 0;
  const auto w0 = Clock::now();
  for (int k = 0; k < std::min(iterations, 16) && (k == 0 || Clock::now() - w0 < kWarmUpBudget); ++k)
    sink = sink + f(k % states);  // warm-up
  const auto t0 = Clock::now();
  int calls = 0;
  while (calls < iterations && (calls == 0 || Clock::now() - t0 < kBudget)) sink = sink + f(calls++ % states);
  const auto t1 = Clock::now();
  return {std::chrono::duration<double, std::nano>(t1 - t0).count() / calls, calls};
}

}  // namespace

void addBenchCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("bench", "Time RNEA, CRBA, Coriolis, ABA, gravity and the paper's global form [ns/call]");
  auto args = std::make_shared<AssemblyArgs>();
  auto iterations = std::make_shared<int>(20000);
  auto seed = std::make_shared<unsigned>(1);
  auto json = std::make_shared<bool>(false);
  addAssemblyArgs(sub, *args);
  sub->add_option("--iterations", *iterations,
                  "At most N calls, and at most about 1 s, per algorithm; N from 1 to 10000000 (default 20000; the "
                  "O(n^3) global form runs at most max(10, N/100) calls). The calls actually made are reported");
  sub->add_option("--seed", *seed, "Seed of the random states (default 1)");
  sub->add_flag("--json", *json,
                "Print JSON: {rnea_ns, crba_ns, coriolis_ns, aba_ns, gravity_ns, global_form_ns, calls: {rnea, "
                "crba, coriolis, aba, gravity, global_form}} (global_form only up to 200 joints; a loop assembly "
                "adds spanning_tree_of_loop: true)");
  sub->callback([args, iterations, seed, json, &exit_code] {
    if (*iterations < 1 || *iterations > kMaxIterations)
      throw InputError("--iterations: expected a count from 1 to " + std::to_string(kMaxIterations) + ", got " +
                       std::to_string(*iterations));
    const Assembly a = loadAssemblyArg(*args);
    // A loop assembly: the algorithms are the spanning tree's (what its constrained dynamics is built on,
    // docs/dynamics.md), timed as such and said so.
    const dynamics::Model model = dynamics::buildModel(buildKinematicTree(a));
    dynamics::Data data(model);
    // The paper's dense global form (6n x 6n matrices, O(n^3) per call: about 1 s at 200 joints, hours of
    // calls at 1 000) is timed only up to 200 joints; the recursive algorithms above it run at any size.
    constexpr int kGlobalFormMaxJoints = 200;
    std::optional<dynamics::GlobalForm> gf;
    if (model.nq <= kGlobalFormMaxJoints) gf.emplace(model);
    constexpr int kStates = 64;
    std::mt19937_64 rng(*seed);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<Eigen::VectorXd> q(kStates), qd(kStates), qdd(kStates), tau(kStates);
    for (int k = 0; k < kStates; ++k) {
      q[k].resize(model.nq);
      qd[k].resize(model.nq);
      qdd[k].resize(model.nq);
      tau[k].resize(model.nq);
      for (int i = 0; i < model.nq; ++i) {
        q[k][i] = 0.5 * M_PI * u(rng);
        qd[k][i] = u(rng);
        qdd[k][i] = u(rng);
        tau[k][i] = u(rng);
      }
    }
    const int N = *iterations;
    std::vector<std::pair<std::string, Timing>> timings;
    timings.emplace_back("rnea", nsPerCall(N, kStates, [&](int k) { return dynamics::rnea(model, data, q[k], qd[k], qdd[k])[0]; }));
    timings.emplace_back("crba", nsPerCall(N, kStates, [&](int k) { return dynamics::crba(model, data, q[k])(0, 0); }));
    timings.emplace_back(
        "coriolis", nsPerCall(N, kStates, [&](int k) { return dynamics::coriolisMatrix(model, data, q[k], qd[k])(0, 0); }));
    timings.emplace_back("aba", nsPerCall(N, kStates, [&](int k) { return dynamics::aba(model, data, q[k], qd[k], tau[k])[0]; }));
    timings.emplace_back("gravity", nsPerCall(N, kStates, [&](int k) { return dynamics::gravity(model, data, q[k])[0]; }));
    if (gf) timings.emplace_back("global_form", nsPerCall(std::max(10, N / 100), kStates, [&](int k) {
      dynamics::globalForm(model, *gf, q[k], qd[k]);
      return gf->M(0, 0);
    }));
    Json j, calls;
    for (const auto& [name, t] : timings) {
      if (!std::isfinite(t.ns))
        throw InputError("--iterations: the time per call " + name + "_ns is not finite (" + formatNumber(t.ns) + ")");
      j[name + "_ns"] = t.ns;
      calls[name] = t.calls;
    }
    j["calls"] = calls;
    if (!model.loops.empty()) j["spanning_tree_of_loop"] = true;
    if (*json) {
      printJson(j);
    } else {
      std::cout << "assembly: " << a.name << " (" << model.nq << " joints), at most " << N
                << " calls and about 1 s per algorithm, seed " << *seed << "\n";
      if (!model.loops.empty())
        std::cout << "loop:     " << model.loops.size() << " closing dock(s); the spanning tree's algorithms are timed\n";
      std::cout << std::left << std::setw(16) << "algorithm" << std::right << std::setw(14) << "ns/call" << std::setw(12)
                << "calls" << "\n";
      for (const auto& [name, t] : timings)
        std::cout << std::left << std::setw(16) << name + "_ns" << std::right << std::setw(14) << std::fixed
                  << std::setprecision(1) << t.ns << std::setw(12) << t.calls << "\n";
      if (!gf) std::cout << "global_form_ns  not timed (" << model.nq << " joints > " << kGlobalFormMaxJoints << ")\n";
    }
    exit_code = 0;
  });
}

}  // namespace m2r::cli
