// Profiling driver of the sequence search (planner/src/sequence.cpp; docs/performance.md, "Reconfiguration
// planning"): a fixed list of seeded start/goal pairs (half free modules -> a random tree of upright docks,
// half tree -> tree, built as in tests/planner/sequence_test.cpp), each planned once, every plan replayed
// (replayPlan), one line per pair and the median and p95 of the planning time at the end. Rerun it before and
// after a change of the search on the same pairs; run it under perf or valgrind --tool=callgrind for the
// profile. The benchmark over pairs drawn from the enumeration is another program (plan_benchmark).
//
//   m2r_plan_search_profile [--n N] [--pairs P] [--seed0 S] [--time-limit T] [--drive-limit D] [--joint-limit J]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "m2r/planner/replay.hpp"
#include "m2r/planner/scene.hpp"
#include "m2r/planner/sequence.hpp"
#include "m2r/topology/canonical.hpp"
#include "planner_test_util.hpp"  // tests/planner: the seeded pair builders

using namespace m2r;
using namespace m2r::planner;

namespace {

// The pair builders are tests/planner/planner_test_util.hpp's, so that the profiled pairs are built as
// tests/planner/sequence_test.cpp builds its own.
Scene freeModules(int n, double size) { return test::freeModules(n, test::stockSpec(), size); }
Scene oneAssembly(const Assembly& a, const std::string& name, double size) {
  return test::oneAssembly(a, name, {}, size);
}
using test::randomUprightTree;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  const double frac = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - frac) + v[i + 1] * frac : v[i];
}

}  // namespace

int main(int argc, char** argv) {
  int n = 10, pairs = 10;
  std::uint64_t seed0 = 1;
  // Drive and joint limits 0.1 s: the settings of the runs in docs/performance.md (PlanRequest's joint
  // default is 0.03 s now).
  double time_limit = 10, drive_limit = 0.1, joint_limit = 0.1, size = 2.0;
  for (int i = 1; i < argc; ++i) {
    const auto arg = [&](const char* name) { return std::strcmp(argv[i], name) == 0 && i + 1 < argc; };
    if (arg("--n")) n = std::atoi(argv[++i]);
    else if (arg("--pairs")) pairs = std::atoi(argv[++i]);
    else if (arg("--seed0")) seed0 = std::strtoull(argv[++i], nullptr, 10);
    else if (arg("--time-limit")) time_limit = std::atof(argv[++i]);
    else if (arg("--drive-limit")) drive_limit = std::atof(argv[++i]);
    else if (arg("--joint-limit")) joint_limit = std::atof(argv[++i]);
    else if (arg("--floor")) size = std::atof(argv[++i]);
    else {
      std::fprintf(stderr, "usage: %s [--n N] [--pairs P] [--seed0 S] [--time-limit T] [--drive-limit D] "
                   "[--joint-limit J] [--floor M]\n", argv[0]);
      return 2;
    }
  }
  for (const auto& [flag, value] : {std::pair<const char*, double>{"--time-limit", time_limit},
                                    std::pair<const char*, double>{"--drive-limit", drive_limit},
                                    std::pair<const char*, double>{"--joint-limit", joint_limit}})
    if (!(value > 0 && std::isfinite(value))) {
      std::fprintf(stderr, "%s: error: %s: expected a positive finite number of seconds, got %s\n", argv[0], flag,
                   std::to_string(value).c_str());
      return 2;
    }
  std::vector<double> times;
  int planned = 0, replay_ok = 0, at_bound = 0;
  for (int k = 0; k < pairs; ++k) {
    const std::uint64_t seed = seed0 + static_cast<std::uint64_t>(k);
    std::mt19937_64 rng(seed);
    Scene start;
    if (k % 2 == 0) {
      start = freeModules(n, size);
    } else {
      const auto a = randomUprightTree(n, rng, "s", size);
      if (!a) {
        std::printf("seed %llu: no standing start tree\n", static_cast<unsigned long long>(seed));
        continue;
      }
      start = oneAssembly(*a, "start", size);
    }
    const auto g = randomUprightTree(n, rng, "g", size);
    if (!g) {
      std::printf("seed %llu: no standing goal tree\n", static_cast<unsigned long long>(seed));
      continue;
    }
    const Scene goal = oneAssembly(*g, "goal", size);
    PlanRequest req;
    req.seed = seed;
    req.time_limit = time_limit;
    req.drive.time_limit = drive_limit;
    req.joints.time_limit = joint_limit;
    const PlanResult r = planReconfiguration(start, goal, req);
    times.push_back(r.planning_seconds);
    std::string replay = "-";
    if (r.verdict == PlanVerdict::Planned) {
      ++planned;
      const ReplayResult rr = replayPlan(start, r.plan);
      replay = rr.ok ? "clean" : "FAILS at step " + std::to_string(rr.step) + ": " + rr.what;
      if (!rr.ok && rr.step >= 0 && rr.step < static_cast<int>(r.plan.actions.size())) {
        // The failing action and the one before it (a staging drive precedes a dock's drive).
        for (int s = std::max(0, rr.step - 1); s <= rr.step; ++s) {
          const Action& a = r.plan.actions[static_cast<size_t>(s)];
          std::printf("  action %d: %s module %s planner '%s', %zu poses:", s, toString(a.type), a.module.c_str(),
                      a.planner.c_str(), a.drive_path.size());
          for (const Pose2& p : a.drive_path) std::printf(" (%.4f %.4f %.4f)", p.x(), p.y(), p.z());
          std::printf("\n");
        }
      }
      replay_ok += rr.ok ? 1 : 0;
      at_bound += r.plan.docks + r.plan.undocks == r.lower_bound ? 1 : 0;
    }
    std::printf("seed %llu %s n=%d: %s cost %d bound %d optimal %d expanded %d %.3f s replay %s\n",
                static_cast<unsigned long long>(seed), k % 2 == 0 ? "free->tree" : "tree->tree", n,
                toString(r.verdict), r.plan.docks + r.plan.undocks, r.lower_bound, r.optimal ? 1 : 0, r.expanded,
                r.planning_seconds, replay.c_str());
    std::fflush(stdout);
  }
  std::printf("pairs %zu planned %d (at the bound %d) replayed clean %d; planning time median %.3f s p95 %.3f s\n",
              times.size(), planned, at_bound, replay_ok, quantile(times, 0.5), quantile(times, 0.95));
  return replay_ok == planned ? 0 : 1;
}
