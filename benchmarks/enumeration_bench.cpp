// Enumeration throughput (docs/performance.md, enumeration section): assemblies per second at each level,
// the time for n = 6, 7, 8, and the speed-up from one to two threads. Feasibility uses the automatic model
// (m2r::dynamics static holding torques), as `m2r enumerate` does. Ranks: see docs/performance.md (mpirun
// around the CLI).
//
//   build/bin/m2r_bench_enumeration --benchmark_filter='n:8'
#include <benchmark/benchmark.h>

#include "m2r/dynamics/data.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/dynamics/static_holding.hpp"
#include "m2r/topology/enumeration.hpp"

namespace {

using namespace m2r;

std::shared_ptr<const ModuleSpec> builtin() {
  return std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
}

void staticTorques(const KinematicTree& tree, Eigen::VectorXd& tau) {
  const dynamics::Model model = dynamics::buildModel(tree);
  dynamics::Data data(model);
  tau = dynamics::staticHoldingTorques(model, data, Eigen::VectorXd::Zero(model.nq));
}

std::uint64_t countAt(const EnumerationCounts& c, EnumerationLevel l) {
  switch (l) {
    case EnumerationLevel::Descriptions: return c.descriptions;
    case EnumerationLevel::CollisionFree: return c.collision_free;
    case EnumerationLevel::NonIsomorphic: return c.non_isomorphic;
    case EnumerationLevel::Feasible: return c.feasible;
  }
  return 0;
}

// Args: level (0..3), modules, threads. One iteration is one whole enumeration (planning included).
void BM_Enumerate(benchmark::State& state) {
  const auto level = static_cast<EnumerationLevel>(state.range(0));
  const int n = static_cast<int>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  EnumerationCounts counts;
  std::uint64_t checks = 0;
  for (auto _ : state) {
    EnumerationRequest req;
    req.modules = n;
    req.level = level;
    if (level == EnumerationLevel::Feasible) {
      req.static_torques = staticTorques;
      req.gravity = dynamics::kStandardGravity;
    }
    Enumerator e(builtin(), req);
    RunOptions opt;
    opt.threads = threads;
    const ShardResult total = enumerate(e, opt);
    counts = total.counts;
    checks = total.static_checks;
    benchmark::DoNotOptimize(counts);
  }
  const double found = static_cast<double>(countAt(counts, level));
  state.counters["assemblies"] = found;
  state.counters["assemblies_per_s"] = benchmark::Counter(found, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["descriptions_per_s"] =
      benchmark::Counter(static_cast<double>(counts.descriptions), benchmark::Counter::kIsIterationInvariantRate);
  if (level == EnumerationLevel::Feasible) state.counters["static_checks"] = static_cast<double>(checks);
  state.SetLabel(std::string(levelName(level)) + " n:" + std::to_string(n) + " threads:" + std::to_string(threads));
}

void levels(benchmark::internal::Benchmark* b) {
  for (int n : {6, 7, 8})
    for (int level = 0; level < 4; ++level)
      for (int threads : {1, 2}) b->Args({level, n, threads});
}

BENCHMARK(BM_Enumerate)->Apply(levels)->ArgNames({"level", "n", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
