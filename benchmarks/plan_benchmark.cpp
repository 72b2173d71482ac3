// Reconfiguration planning over seeded random start/goal pairs (docs/performance.md, "Reconfiguration
// planning"): for each module count n, `pairs` pairs (start, goal) of configurations that stand on the
// floor within the motor ratings, each one assembly placed at the floor's origin; planReconfiguration()
// plans it, replayPlan() replays every plan produced. Reported per n: success rate, `unreachable` verdicts,
// the pairs decided (a plan proven minimal or a verdict: the answer is proven, not cut by the time limit),
// planning time (median, p95, over every pair), docks + undocks against the proven lower bound and against
// the naive plan (take everything apart, rebuild: 2 (n - 1) operations between two trees), how often the plan
// is proven minimal, execution duration, replay-clean rate.
//
// How the pairs are drawn:
//  * n <= --enumerate-max (default 8): uniformly from the enumeration's feasible trees in the floor load case
//    (topology's Enumerator at level feasible, as `m2r enumerate --modules n --list` lists them: collision-free,
//    non-isomorphic, resting upright on the best base with s* <= 1), by reservoir sampling over the shards.
//  * larger n (the enumeration of 10 modules is out of reach): random trees grown by randomTreeAssembly()
//    (topology/random_assembly.hpp, seeded), kept when their base stands upright on the floor at zero angles
//    stable with contact-statics load ratio s* <= 1 (the same verdict, at the tree's own base).
// Start and goal of a pair are two independent draws (equal draws are kept: the empty plan counts). With
// --free-start the start is instead n free modules standing in a grid (a build from the floor). With --upright
// only configurations in which every module, rested on the floor, stands on its wheels (U_a's z axis up) are
// drawn: those an upright module docking from the floor can build without turning a joint first
// (docs/planner.md, "Docking from the floor"); most of the enumeration's trees have modules turned on their
// side, which the planner's action model cannot release or right.
//
//   m2r_bench_plan [--modules 4,6,8,10,12] [--pairs 50] [--seed 1] [--time-limit 10] [--log FILE.jsonl]
//                  [--enumerate-max 8] [--free-start] [--upright] [--every-undock-variant] [--toppling-budget F] [--full-budget-joints N] [--relaxed-time-limit S]
//                  [--joint-time-limit S] [--drive-time-limit S]
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <random>
#include <sstream>
#include <utility>

#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/planner/floor_docking.hpp"
#include "m2r/planner/replay.hpp"
#include "m2r/planner/sequence.hpp"
#include "m2r/topology/assembly.hpp"
#include "m2r/topology/collision.hpp"
#include "m2r/topology/enumeration.hpp"
#include "m2r/topology/random_assembly.hpp"
#include "planner_test_util.hpp"

namespace {

using namespace m2r;

// Contact statics at zero angles, the floor load case's verdict (apps/m2r/cmd_enumerate.cpp, useFloor).
using planner::test::floorVerdict;

// Every module stands on its wheels when the assembly rests on the floor at zero angles (--upright).
bool everyModuleUpright(const Assembly& a) {
  const KinematicTree tree = buildKinematicTree(a);
  KinematicsData data(tree);
  restOnFloor(tree, data, Eigen::VectorXd::Zero(a.size()));
  for (const auto& frames : data.T_world_frame) {
    if (!planner::isUpright(frames[0], 1e-9)) return false;
  }
  return true;
}

// `count` feasible trees of n modules drawn uniformly from the enumeration (reservoir sampling, seeded);
// with `upright`, from those whose every module stands on its wheels.
std::vector<Assembly> drawFromEnumeration(int n, int count, std::uint64_t seed, bool upright) {
  std::mt19937_64 rng(seed);
  std::vector<Assembly> sample;
  std::uint64_t seen = 0;
  planner::test::forEachFeasibleTree(n, [&](const Assembly& a) {
    if (upright && !everyModuleUpright(a)) return;
    ++seen;
    if (sample.size() < static_cast<size_t>(count)) {
      sample.push_back(a);
    } else {
      const std::uint64_t j = std::uniform_int_distribution<std::uint64_t>(0, seen - 1)(rng);
      if (j < static_cast<std::uint64_t>(count)) sample[j] = a;
    }
  });
  std::shuffle(sample.begin(), sample.end(), rng);
  std::cerr << "plan_benchmark: n = " << n << ": " << count << " of " << seen << " feasible trees of the enumeration\n";
  return sample;
}

// `count` random trees of n modules whose base stands on the floor within the ratings.
std::vector<Assembly> drawRandomTrees(int n, int count, std::uint64_t seed, bool upright) {
  std::vector<Assembly> out;
  int tried = 0;
  std::mt19937_64 rng(seed);
  for (std::uint64_t s = seed * 1000003ULL; static_cast<int>(out.size()) < count; ++s) {
    ++tried;
    Assembly a;
    if (upright) {
      // Random growth with N drawn from {0..3} gives an all-upright tree with probability 4^-(n-1): grow
      // upright docks directly (tests/planner/planner_test_util.hpp, the trees the sequence test plans).
      std::optional<Assembly> t = planner::test::randomUprightTree(n, rng, "", 4.0);
      if (!t) continue;
      a = std::move(*t);
    } else {
      RandomAssemblyRequest req;
      req.modules = n;
      req.seed = s;
      req.random_base = true;
      a = randomTreeAssembly(req);
    }
    const KinematicTree tree = buildKinematicTree(a);
    if (checkSelfCollision(tree, Eigen::VectorXd::Zero(n), {.first_only = true}).collision) continue;
    if (!floorVerdict(tree).feasible) continue;
    if (upright && !everyModuleUpright(a)) continue;  // the base's own attitude: checked, not assumed
    a.name = "random-n" + std::to_string(n) + "-seed" + std::to_string(s);
    out.push_back(std::move(a));
  }
  std::cerr << "plan_benchmark: n = " << n << ": " << count << " random trees standing on the floor (of " << tried << " grown)\n";
  return out;
}

planner::Scene sceneOf(const Assembly& a, const std::string& name) {
  planner::Scene s;
  s.name = name;
  s.spec = a.spec;
  s.floor = {4.0, 4.0};
  planner::PlacedAssembly pa;
  pa.assembly = a;
  s.assemblies.push_back(pa);
  planner::finalizeScene(s);
  return s;
}

// n free modules standing upright on the floor in a grid, 0.3 m apart, centred, all yaw 0: the start of a
// build from the floor (--free-start), ids m1..mn like the drawn trees.
planner::Scene freeModules(int n, std::shared_ptr<const ModuleSpec> spec) {
  planner::Scene s;
  s.name = "free";
  s.spec = spec;
  s.floor = {4.0, 4.0};
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int rows = (n + cols - 1) / cols;
  for (int i = 0; i < n; ++i) {
    planner::PlacedAssembly pa;
    pa.assembly.name = "m" + std::to_string(i + 1);
    pa.assembly.spec = spec;
    pa.assembly.ids = {"m" + std::to_string(i + 1)};
    finalizeAssembly(pa.assembly);
    pa.x = 0.3 * (i % cols - 0.5 * (cols - 1));
    pa.y = 0.3 * (i / cols - 0.5 * (rows - 1));
    s.assemblies.push_back(pa);
  }
  planner::finalizeScene(s);
  return s;
}

int docksOf(const planner::Scene& s) {
  int e = 0;
  for (const planner::PlacedAssembly& pa : s.assemblies) e += static_cast<int>(pa.assembly.connections.size());
  return e;
}

// Written to a temporary file beside it and renamed: a reader never sees half a scene.
bool writeText(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out.flush()) return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  return !ec;
}

struct Run {
  int naive = 0;  ///< take everything apart, rebuild: the start's docks + the goal's (2 (n - 1) for two trees)
  int n = 0, pair = 0;
  std::string start, goal;
  std::string verdict;
  bool planned = false, optimal = false, replay_ok = false;
  int ops = 0, lower_bound = 0, expanded = 0, steps = 0;
  double seconds = 0, duration = 0;
  std::string replay_what;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

std::string fmt(double v, int prec = 3) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream os;
  os << std::fixed << std::setprecision(prec) << v;
  return os.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"m2r_bench_plan: reconfiguration planning over seeded random start/goal pairs"};
  std::vector<int> sizes = {4, 6, 8, 10, 12};
  int pairs = 50, enumerate_max = 8;
  std::uint64_t seed = 1;
  double time_limit = 10;
  double relaxed_time_limit = planner::PlanRequest{}.relaxed_time_limit;
  double toppling_budget = planner::PlanRequest{}.toppling_budget;
  int full_budget_joints = planner::PlanRequest{}.full_budget_joints;
  double joint_time_limit = planner::PlanRequest{}.joints.time_limit;
  double drive_time_limit = planner::PlanRequest{}.drive.time_limit;
  std::string log_path, dump_dir;
  bool free_start = false, upright = false, every_undock_variant = false;
  app.add_flag("--upright", upright, "Draw only configurations whose every module stands on its wheels on the floor");
  app.add_flag("--free-start", free_start, "Start from n free modules in a grid (0.3 m apart) instead of a drawn configuration");
  app.add_option("--modules", sizes, "Module counts n")->delimiter(',');
  app.add_option("--pairs", pairs, "Start/goal pairs per n (default 50)")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "Seed of the draw and of the planner (default 1)");
  app.add_option("--time-limit", time_limit, "Seconds per plan (default 10)")->check(CLI::PositiveNumber);
  app.add_option("--log", log_path, "Write one JSON line per run here");
  app.add_option("--dump", dump_dir,
                 "Write each pair's start and goal scenes here (n<n>-pair<p>-start.yaml, -goal.yaml) for m2r plan");
  app.add_option("--enumerate-max", enumerate_max, "Draw from the enumeration up to this n, random trees beyond (default 8)");
  app.add_flag("--every-undock-variant", every_undock_variant,
               "Each joint an undock may turn first is a move of its own (PlanRequest::every_undock_variant)");
  app.add_option("--relaxed-time-limit", relaxed_time_limit,
                 "Seconds of the relaxed search before the full one, 0 for none (default: PlanRequest's)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--toppling-budget", toppling_budget,
                 "Share of OMPL's joint budget where the straight line topples (PlanRequest::toppling_budget)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--full-budget-joints", full_budget_joints,
                 "Joint paths of assemblies with more joints get the toppling share too (PlanRequest::full_budget_joints)")
      ->check(CLI::Range(0, kMaxAssemblyModules));  // more joints than any assembly has: none
  app.add_option("--joint-time-limit", joint_time_limit, "Seconds of OMPL per joint path (PlanRequest::joints.time_limit)")
      ->check(CLI::PositiveNumber);
  app.add_option("--drive-time-limit", drive_time_limit, "Seconds of OMPL per drive (PlanRequest::drive.time_limit)")
      ->check(CLI::PositiveNumber);
  // Bad flags exit 2 with the message, as m2r's do (CLI11_PARSE would exit 105); NaN passes CLI11's range
  // checks, so the seconds are checked here.
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "m2r_bench_plan: error: " << e.what() << "\n";
    return 2;
  }
  for (const auto& [flag, value] : {std::pair<const char*, double>{"--time-limit", time_limit},
                                    std::pair<const char*, double>{"--relaxed-time-limit", relaxed_time_limit},
                                    std::pair<const char*, double>{"--joint-time-limit", joint_time_limit},
                                    std::pair<const char*, double>{"--drive-time-limit", drive_time_limit}})
    if (!std::isfinite(value)) {
      std::cerr << "m2r_bench_plan: error: " << flag << ": expected a finite number of seconds, got " << value << "\n";
      return 2;
    }
  if (!(toppling_budget >= 0 && toppling_budget <= 1)) {
    std::cerr << "m2r_bench_plan: error: --toppling-budget: expected a share in [0, 1], got " << toppling_budget << "\n";
    return 2;
  }

  // An empty path is a mistake (a variable that expanded to nothing), not a request for no output.
  for (const auto& [flag, path] : {std::pair<const char*, const std::string*>{"--log", &log_path},
                                   std::pair<const char*, const std::string*>{"--dump", &dump_dir}})
    if (app.count(flag) > 0 && path->empty()) {
      std::cerr << "m2r_bench_plan: error: " << flag << ": expected a path, got an empty one\n";
      return 2;
    }
  std::ofstream log;
  if (!log_path.empty()) {
    log.open(log_path);
    if (!log) {
      std::cerr << "m2r_bench_plan: error: --log: cannot write " << log_path << "\n";
      return 2;
    }
  }
  if (!dump_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(dump_dir, ec);
    if (ec || !std::filesystem::is_directory(dump_dir)) {
      std::cerr << "m2r_bench_plan: error: --dump: cannot create the directory " << dump_dir << "\n";
      return 2;
    }
  }
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  nlohmann::ordered_json header = {{"benchmark", "m2r_bench_plan"}, {"host", host},       {"seed", seed},
                                   {"pairs", pairs},                 {"time_limit", time_limit}, {"enumerate_max", enumerate_max},
                                   {"free_start", free_start}, {"upright", upright},
                                   {"every_undock_variant", every_undock_variant}, {"toppling_budget", toppling_budget},
                                   {"full_budget_joints", full_budget_joints}, {"joint_time_limit", joint_time_limit},
                                   {"drive_time_limit", drive_time_limit}};
  if (log) log << header.dump() << "\n";
  std::cout << "m2r_bench_plan: host " << host << ", seed " << seed << ", " << pairs << " pairs per n, time limit " << time_limit
            << " s per plan" << (free_start ? ", starts: n free modules" : "")
            << (upright ? ", upright configurations only" : "") << "\n";

  std::vector<std::vector<Run>> all;
  for (int n : sizes) {
    const std::uint64_t draw_seed = seed * 7919 + static_cast<std::uint64_t>(n);
    std::vector<Assembly> pool = n <= enumerate_max ? drawFromEnumeration(n, 2 * pairs, draw_seed, upright)
                                                    : drawRandomTrees(n, 2 * pairs, draw_seed, upright);
    std::vector<Run> runs;
    std::mt19937_64 pick(draw_seed + 1);
    for (int p = 0; p < pairs; ++p) {
      Run r;
      r.n = n;
      r.pair = p;
      // Two independent uniform draws from the pool (of at most 2 pairs distinct configurations).
      const Assembly& A = pool[std::uniform_int_distribution<size_t>(0, pool.size() - 1)(pick)];
      const Assembly& B = pool[std::uniform_int_distribution<size_t>(0, pool.size() - 1)(pick)];
      r.start = free_start ? "free" : A.name;
      r.goal = B.name;
      const planner::Scene start = free_start ? freeModules(n, A.spec) : sceneOf(A, "start"), goal = sceneOf(B, "goal");
      r.naive = docksOf(start) + docksOf(goal);
      if (!dump_dir.empty()) {
        const std::string stem = dump_dir + "/n" + std::to_string(n) + "-pair" + std::to_string(p);
        if (!writeText(stem + "-start.yaml", planner::sceneToYaml(start)) ||
            !writeText(stem + "-goal.yaml", planner::sceneToYaml(goal))) {
          std::cerr << "m2r_bench_plan: error: --dump: cannot write " << stem << "-start.yaml\n";
          return 2;
        }
      }
      planner::PlanRequest req;
      req.seed = seed + static_cast<std::uint64_t>(p);
      req.time_limit = time_limit;
      req.relaxed_time_limit = relaxed_time_limit;
      req.every_undock_variant = every_undock_variant;
      req.toppling_budget = toppling_budget;
      req.full_budget_joints = full_budget_joints;
      req.joints.time_limit = joint_time_limit;
      req.drive.time_limit = drive_time_limit;
      const auto t0 = std::chrono::steady_clock::now();
      const planner::PlanResult res = planner::planReconfiguration(start, goal, req);
      r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      r.verdict = planner::toString(res.verdict);
      r.planned = res.verdict == planner::PlanVerdict::Planned;
      r.lower_bound = res.lower_bound;
      r.expanded = res.expanded;
      if (r.planned) {
        r.optimal = res.optimal;
        r.ops = res.plan.docks + res.plan.undocks;
        r.steps = static_cast<int>(res.plan.actions.size());
        r.duration = res.plan.duration();
        const planner::ReplayResult rp = planner::replayPlan(start, res.plan);
        r.replay_ok = rp.ok;
        if (!rp.ok) r.replay_what = "step " + std::to_string(rp.step + 1) + ": " + rp.what;
      }
      if (log)
        log << nlohmann::ordered_json{{"n", n}, {"pair", p}, {"start", r.start}, {"goal", r.goal}, {"verdict", r.verdict},
                                      {"reason", res.reason}, {"seconds", r.seconds}, {"planning_seconds", res.planning_seconds},
                                      {"expanded", r.expanded}, {"ops", r.ops}, {"lower_bound", r.lower_bound},
                                      {"naive", r.naive}, {"optimal", r.optimal}, {"steps", r.steps},
                                      {"duration_s", r.duration}, {"replay_ok", r.replay_ok}, {"replay_what", r.replay_what}}
                   .dump()
            << "\n"
            << std::flush;
      std::cerr << "  n = " << n << " pair " << p << ": " << r.verdict << ", " << fmt(r.seconds) << " s"
                << (r.planned ? ", " + std::to_string(r.ops) + " ops (bound " + std::to_string(r.lower_bound) + ")" +
                                    (r.replay_ok ? ", replay clean" : ", REPLAY FAILS: " + r.replay_what)
                              : "")
                << "\n";
      runs.push_back(r);
    }
    all.push_back(runs);
  }

  std::cout << "\n| n | pairs | planned | unreachable | decided | time median [s] | time p95 [s] | ops / bound | ops = bound | "
               "proven minimal | ops / naive | duration median [s] | replay clean |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::vector<Run>& runs : all) {
    if (runs.empty()) continue;
    const int n = runs.front().n;
    std::vector<double> t, dur;
    double ratio_bound = 0, ratio_naive = 0;
    int planned = 0, at_bound = 0, optimal = 0, clean = 0, with_bound = 0, unreachable = 0, decided = 0;
    for (const Run& r : runs) {
      t.push_back(r.seconds);
      unreachable += r.verdict == planner::toString(planner::PlanVerdict::Unreachable);
      // Decided: the answer is proven, a plan of the fewest docks + undocks or a verdict (not the time limit).
      decided += r.planned ? r.optimal : r.verdict != planner::toString(planner::PlanVerdict::NoPlanInTime);
      if (!r.planned) continue;
      ++planned;
      dur.push_back(r.duration);
      if (r.lower_bound > 0) {
        ratio_bound += static_cast<double>(r.ops) / r.lower_bound;
        ++with_bound;
      }
      at_bound += r.ops == r.lower_bound;
      optimal += r.optimal;
      clean += r.replay_ok;
      ratio_naive += r.naive > 0 ? static_cast<double>(r.ops) / r.naive : 1.0;
    }
    auto pct = [](int a, int b) { return b ? fmt(100.0 * a / b, 0) + " %" : std::string("-"); };
    std::cout << "| " << n << " | " << runs.size() << " | " << planned << " (" << pct(planned, static_cast<int>(runs.size())) << ") | "
              << unreachable << " | " << decided << " (" << pct(decided, static_cast<int>(runs.size())) << ") | "
              << fmt(quantile(t, 0.5)) << " | " << fmt(quantile(t, 0.95)) << " | "
              << (with_bound ? fmt(ratio_bound / with_bound, 2) : "-") << " | " << pct(at_bound, planned) << " | "
              << pct(optimal, planned) << " | " << (planned ? fmt(ratio_naive / planned, 2) : "-") << " | "
              << fmt(quantile(dur, 0.5), 1) << " | " << pct(clean, planned) << " |\n";
  }
  std::cout << "\ntime: wall-clock seconds of planReconfiguration per pair, every pair counted (a pair that ends at the time "
               "limit counts its full time). ops = docks + undocks of the plan; bound = the planner's proven lower bound "
               "(pairs with bound 0 are left out of ops / bound); naive = the start's docks + the goal's (take everything apart, rebuild: 2 (n - 1) between two trees, n - 1 from free modules); replay clean = plans that replayPlan() accepts; decided = pairs whose answer is proven: a plan proven minimal, or a verdict (unreachable, goal infeasible) rather than the time limit.\n";
  // Non-zero when some plan does not replay: a benchmark run doubles as a check.
  for (const auto& runs : all)
    for (const Run& r : runs)
      if (r.planned && !r.replay_ok) return 1;
  return 0;
}
