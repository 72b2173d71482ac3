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

/// Mean ns per call of f(state k) over `iterations` calls cycling through the states.
template <class F>
double nsPerCall(int iterations, int states, F&& f) {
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
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / calls;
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
                  "Calls per algorithm, 1 to 10000000 (default 20000; the O(n^3) global form runs max(10, N/100) calls)");
  sub->add_option("--seed", *seed, "Seed of the random states (default 1)");
  sub->add_flag("--json", *json,
                "Print JSON: {rnea_ns, crba_ns, coriolis_ns, aba_ns, gravity_ns, global_form_ns} (global_form_ns "
                "only up to 200 joints)");
  sub->callback([args, iterations, seed, json, &exit_code] {
    if (*iterations < 1 || *iterations > kMaxIterations)
      throw InputError("--iterations: expected a count from 1 to " + std::to_string(kMaxIterations) + ", got " +
                       std::to_string(*iterations));
    const Assembly a = loadAssemblyArg(*args);
    const dynamics::Model model = buildDynamicsModel(a);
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
    Json j;
    j["rnea_ns"] = nsPerCall(N, kStates, [&](int k) { return dynamics::rnea(model, data, q[k], qd[k], qdd[k])[0]; });
    j["crba_ns"] = nsPerCall(N, kStates, [&](int k) { return dynamics::crba(model, data, q[k])(0, 0); });
    j["coriolis_ns"] =
        nsPerCall(N, kStates, [&](int k) { return dynamics::coriolisMatrix(model, data, q[k], qd[k])(0, 0); });
    j["aba_ns"] = nsPerCall(N, kStates, [&](int k) { return dynamics::aba(model, data, q[k], qd[k], tau[k])[0]; });
    j["gravity_ns"] = nsPerCall(N, kStates, [&](int k) { return dynamics::gravity(model, data, q[k])[0]; });
    if (gf) j["global_form_ns"] = nsPerCall(std::max(10, N / 100), kStates, [&](int k) {
      dynamics::globalForm(model, *gf, q[k], qd[k]);
      return gf->M(0, 0);
    });
    for (const auto& [key, value] : j.items())
      if (!std::isfinite(value.get<double>()))
        throw InputError("--iterations: the time per call " + key + " is not finite (" +
                         formatNumber(value.get<double>()) + ")");
    if (*json) {
      printJson(j);
    } else {
      std::cout << "assembly: " << a.name << " (" << model.nq << " joints), " << N << " calls each, seed " << *seed << "\n";
      for (const auto& [key, value] : j.items())
        std::cout << std::left << std::setw(16) << key << std::right << std::setw(14) << std::fixed
                  << std::setprecision(1) << value.get<double>() << "\n";
      if (!gf) std::cout << "global_form_ns  not timed (" << model.nq << " joints > " << kGlobalFormMaxJoints << ")\n";
    }
    exit_code = 0;
  });
}

}  // namespace m2r::cli
