// The sequence search (planner/sequence.hpp): A* against the brute-force planner (the same successors with
// h = 0) on small seeded start/goal pairs, the paper's shapes, the verdicts, and every plan replayed.
#include "m2r/planner/sequence.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>

#include "m2r/planner/dock_mapping.hpp"
#include "m2r/planner/replay.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/topology/canonical.hpp"
#include "planner_test_util.hpp"

namespace m2r::planner {
namespace {

const double kHalfPi = 1.5707963267948966;

using test::freeModules;
using test::oneAssembly;
using test::randomUprightTree;

Assembly example(const std::string& file) {
  return loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/" + file);
}

void expectReplays(const Scene& start, const PlanResult& r, const std::string& what) {
  ASSERT_EQ(r.verdict, PlanVerdict::Planned) << what << ": " << r.reason;
  const ReplayResult rr = replayPlan(start, r.plan);
  EXPECT_TRUE(rr.ok) << what << ": replay fails at step " << rr.step << ": " << rr.what;
}

// Planned with `docks` docks and `undocks` undocks, against a lower bound of `bound`, and proven optimal.
void expectOptimalPlan(const PlanResult& r, int docks, int undocks, int bound) {
  ASSERT_EQ(r.verdict, PlanVerdict::Planned) << r.reason;
  EXPECT_EQ(r.plan.docks, docks);
  EXPECT_EQ(r.plan.undocks, undocks);
  EXPECT_EQ(r.lower_bound, bound);
  EXPECT_TRUE(r.optimal);
}

PlanRequest quickRequest(std::uint64_t seed) {
  PlanRequest req;
  req.seed = seed;
  req.time_limit = 20;
  req.drive.time_limit = 0.5;
  req.joints.time_limit = 0.2;
  return req;
}

TEST(Sequence, SixFreeModulesBuildTheQuadrupedWithFiveDocks) {
  const Scene start = freeModules(6);
  const Scene goal = oneAssembly(example("quadruped.yaml"), "quadruped");
  const PlanResult r = planReconfiguration(start, goal, quickRequest(1));
  ASSERT_NO_FATAL_FAILURE(expectOptimalPlan(r, 5, 0, 5));
  EXPECT_EQ(r.plan.mapping.size(), 6u);
  std::printf("six free -> quadruped: %zu actions, %d expanded, %.3f s\n", r.plan.actions.size(), r.expanded,
              r.planning_seconds);
  expectReplays(start, r, "six free -> quadruped");
}

// The evaluation budget ends the search at a count, not a time: the same search with a budget at or above
// what it needs returns the same plan; one evaluation short of it, no plan, and the reason names the budget.
TEST(Sequence, EvaluationBudgetStopsTheSearchAtACount) {
  const Scene start = freeModules(6);
  const Scene goal = oneAssembly(example("quadruped.yaml"), "quadruped");
  const PlanResult free = planReconfiguration(start, goal, quickRequest(1));
  ASSERT_EQ(free.verdict, PlanVerdict::Planned) << free.reason;
  ASSERT_GT(free.evaluated, 1);
  PlanRequest enough = quickRequest(1);
  enough.max_evaluations = free.evaluated;
  const PlanResult same = planReconfiguration(start, goal, enough);
  ASSERT_EQ(same.verdict, PlanVerdict::Planned) << same.reason;
  EXPECT_EQ(same.evaluated, free.evaluated);
  ASSERT_EQ(same.plan.actions.size(), free.plan.actions.size());
  for (size_t i = 0; i < free.plan.actions.size(); ++i) {
    EXPECT_EQ(same.plan.actions[i].type, free.plan.actions[i].type) << "action " << i + 1;
    EXPECT_EQ(same.plan.actions[i].module + same.plan.actions[i].active, free.plan.actions[i].module + free.plan.actions[i].active);
  }
  PlanRequest short_one = quickRequest(1);
  short_one.max_evaluations = free.evaluated - 1;
  const PlanResult cut = planReconfiguration(start, goal, short_one);
  EXPECT_EQ(cut.verdict, PlanVerdict::NoPlanInTime);
  EXPECT_EQ(cut.evaluated, free.evaluated - 1);
  EXPECT_NE(cut.reason.find("budget of " + std::to_string(free.evaluated - 1) + " evaluated successors"), std::string::npos)
      << cut.reason;
}

// PlanRequest::stop ends the search as its time limit would: already true, no state is expanded; set after
// a few evaluations (as Ctrl-C in the Python module), the search ends there without a plan.
TEST(Sequence, StopConditionEndsTheSearch) {
  const Scene start = freeModules(6);
  const Scene goal = oneAssembly(example("quadruped.yaml"), "quadruped");
  PlanRequest now = quickRequest(1);
  now.stop = TerminationCondition::always();
  const PlanResult stopped = planReconfiguration(start, goal, now);
  EXPECT_EQ(stopped.verdict, PlanVerdict::NoPlanInTime);
  EXPECT_EQ(stopped.expanded, 0);
  EXPECT_NE(stopped.reason.find("stopped"), std::string::npos) << stopped.reason;
  PlanRequest later = quickRequest(1);
  auto polls = std::make_shared<int>(0);
  later.stop = TerminationCondition([polls] { return ++*polls > 3; });
  const PlanResult cut = planReconfiguration(start, goal, later);
  EXPECT_EQ(cut.verdict, PlanVerdict::NoPlanInTime) << cut.reason;
  EXPECT_GT(*polls, 3);
  EXPECT_NE(cut.reason.find("stopped"), std::string::npos) << cut.reason;
}

TEST(Sequence, ModuleCountMismatch) {
  const PlanResult r = planReconfiguration(freeModules(5), oneAssembly(example("quadruped.yaml"), "quadruped"));
  EXPECT_EQ(r.verdict, PlanVerdict::Mismatch);
  EXPECT_NE(r.reason.find("5"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("6"), std::string::npos) << r.reason;
  EXPECT_FALSE(r.feasible);
}

// Three modules on C1 of each other with the first two joints at +90 degrees: stable on the floor, the
// third module's joint at load ratio 0.736 of the stock 1.5 N m. With 1.0 N m motors it is 1.10: the goal
// is rejected before any search, naming that joint.
TEST(Sequence, OverloadedGoalIsRejectedNamingTheJoint) {
  auto weak = std::make_shared<ModuleSpec>(defaultModuleSpec());
  weak->joint.effort = 1.0;
  const std::shared_ptr<const ModuleSpec> spec = weak;
  Assembly chain = treeAssembly(spec, parseSlotString(*spec, "0--0-----"), 0, Eigen::Isometry3d::Identity(), "chain");
  const Scene goal = oneAssembly(chain, "overloaded", Eigen::Vector3d(kHalfPi, kHalfPi, 0));
  const PlanResult r = planReconfiguration(freeModules(3, spec), goal, quickRequest(1));
  ASSERT_EQ(r.verdict, PlanVerdict::GoalInfeasible) << r.reason;
  EXPECT_NE(r.reason.find("joint of m3"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("load ratio 1.1"), std::string::npos) << r.reason;
  EXPECT_EQ(r.expanded, 0);
}

// Where a new assembly starts (PlanRequest::build_site, Search::stage): its first module drives to the free
// pose nearest the site where the goal fits around it. Three free modules in a corner build a three-module
// caterpillar; four boxes stand round the floor's centre, 0.12 m from it, so a module fits at the centre but
// a second one docked to it, whichever way, would not: the module that starts the copy stops farther out,
// with the whole caterpillar's floor clear (before, it stopped at the centre and no dock fitted there).
// With the site set elsewhere it stops within a slot (0.15 m grid) of it.
TEST(Sequence, NewAssemblyStartsWhereTheGoalHasRoom) {
  const auto spec = test::stockSpec();
  Scene start = test::sceneOf(spec, "corner", 3.0);
  test::place(start, test::single(spec, "f1"), -1.1, -1.1, 0.0);
  test::place(start, test::single(spec, "f2"), -0.8, -1.1, 0.0);
  test::place(start, test::single(spec, "f3"), -1.1, -0.8, 0.0);
  for (const Eigen::Vector2d& c : {Eigen::Vector2d(0.22, 0), Eigen::Vector2d(-0.22, 0), Eigen::Vector2d(0, 0.22),
                                   Eigen::Vector2d(0, -0.22)}) {
    Obstacle box;
    box.name = "box " + std::to_string(start.obstacles.size() + 1);
    box.center = Eigen::Vector3d(c.x(), c.y(), 0.05);
    box.size = Eigen::Vector3d(0.2, 0.2, 0.1);
    start.obstacles.push_back(box);
  }
  finalizeScene(start);
  const Scene goal = oneAssembly(test::assembly({"s1", "s2", "s3"}, {{1, 0, "C2"}, {2, 1, "C2"}}), "caterpillar3");
  // The module the copy starts from: the first dock's passive one, where the plan ends.
  const auto startedAt = [&](const PlanResult& r) -> Eigen::Vector2d {
    for (const Action& a : r.plan.actions)
      if (a.type == ActionType::Dock) {
        const WorldState end = worldFromScene(r.final_scene);
        return end.modules[static_cast<size_t>(end.indexOf(a.passive))].T_world_module.translation().head<2>();
      }
    ADD_FAILURE() << "no dock in the plan";
    return Eigen::Vector2d::Zero();
  };
  const PlanResult centred = planReconfiguration(start, goal, quickRequest(3));
  ASSERT_NO_FATAL_FAILURE(expectOptimalPlan(centred, 2, 0, 2));
  expectReplays(start, centred, "round the boxes");
  const Eigen::Vector2d p = startedAt(centred);
  EXPECT_GT(p.norm(), 0.3) << "started at (" << p.transpose() << "), among the boxes";
  EXPECT_LT(p.norm(), 0.9) << "started at (" << p.transpose() << "): not the room nearest the centre";

  PlanRequest there = quickRequest(3);
  there.build_site = Eigen::Vector2d(0.6, -0.7);
  const PlanResult sited = planReconfiguration(start, goal, there);
  ASSERT_NO_FATAL_FAILURE(expectOptimalPlan(sited, 2, 0, 2));
  expectReplays(start, sited, "at the site");
  const Eigen::Vector2d q = startedAt(sited);
  EXPECT_LT((q - there.build_site).norm(), 0.15 * std::sqrt(0.5) + 1e-9) << "started at (" << q.transpose() << ")";

  // Free modules count for the room: three in a cluster at the centre of an open floor, 0.2 m apart. The
  // module that starts the copy leaves the cluster for a pose with none of the others within the room (the
  // goal's spread, 0.2 m, plus an edge), instead of starting where it stands among them.
  Scene cluster = test::sceneOf(spec, "cluster", 3.0);
  test::place(cluster, test::single(spec, "f1"), 0.0, 0.0, 0.0);
  test::place(cluster, test::single(spec, "f2"), 0.2, 0.0, 0.0);
  test::place(cluster, test::single(spec, "f3"), 0.0, 0.2, 0.0);
  finalizeScene(cluster);
  const PlanResult apart = planReconfiguration(cluster, goal, quickRequest(3));
  ASSERT_NO_FATAL_FAILURE(expectOptimalPlan(apart, 2, 0, 2));
  expectReplays(cluster, apart, "from a cluster");
  const Eigen::Vector2d s = startedAt(apart);
  std::string seed;
  for (const Action& act : apart.plan.actions)
    if (act.type == ActionType::Dock && seed.empty()) seed = act.passive;
  const WorldState before = worldFromScene(cluster);
  for (const WorldModule& other : before.modules) {
    if (other.id == seed) continue;
    const double d = (other.T_world_module.translation().head<2>() - s).norm();
    EXPECT_GE(d, 0.2 + spec->edge - 1e-9) << "started at (" << s.transpose() << "), " << d << " m from where " << other.id << " stood";
  }
}

// PlanRequest::inert: a pair (p2's C0 on p1's C2) taken apart to two free modules. With p1 inert, p2 undocks
// and drives off, p1 stays where it was released (no action moves it); with p2 inert, nothing can release the
// dock (p2's latch would have to run), so no plan exists; nor can an inert free module dock.
TEST(Sequence, InertModulesNeverAct) {
  const auto spec = test::stockSpec();
  Scene pair = test::sceneOf(spec, "pair", 2.0);
  Assembly a = test::assembly({"p1", "p2"}, {{1, 0, "C2"}});
  test::place(pair, a, 0.0, 0.3, 0.0);
  finalizeScene(pair);
  Scene two = test::sceneOf(spec, "two free", 2.0);
  test::place(two, test::single(spec, "f1"), -0.5, 0.0, 0.0);
  test::place(two, test::single(spec, "f2"), 0.5, 0.0, 0.0);
  finalizeScene(two);

  const auto expectNeverActs = [](const PlanResult& r, const std::string& id) {
    for (const Action& act : r.plan.actions) {
      EXPECT_NE(act.module, id) << "the inert " << id << " drives";
      EXPECT_NE(act.active, id) << "the inert " << id << "'s latch runs";
    }
  };
  const auto planWithInert = [](const Scene& from, const Scene& to, const std::string& id) {
    PlanRequest req = quickRequest(1);
    req.inert = {id};
    return planReconfiguration(from, to, req);
  };
  const PlanResult apart = planWithInert(pair, two, "p1");
  ASSERT_NO_FATAL_FAILURE(expectOptimalPlan(apart, 0, 1, 1));
  expectReplays(pair, apart, "p1 inert");
  expectNeverActs(apart, "p1");
  const WorldState before = worldFromScene(pair), after = worldFromScene(apart.final_scene);
  EXPECT_LT((after.modules[static_cast<size_t>(after.indexOf("p1"))].T_world_module.translation() -
             before.modules[static_cast<size_t>(before.indexOf("p1"))].T_world_module.translation()).norm(), 1e-9);

  const PlanResult stuck = planWithInert(pair, two, "p2");
  EXPECT_EQ(stuck.verdict, PlanVerdict::Unreachable) << stuck.reason;

  // Two free modules to the pair: the one inert can only be docked onto, so the other docks.
  const PlanResult built = planWithInert(two, pair, "f1");
  ASSERT_NO_FATAL_FAILURE(expectOptimalPlan(built, 1, 0, 1));
  expectReplays(two, built, "f1 inert");
  expectNeverActs(built, "f1");
}

TEST(Sequence, IdenticalStartAndGoalNeedNothing) {
  const Scene start = oneAssembly(example("quadruped.yaml"), "quadruped");
  const PlanResult r = planReconfiguration(start, start, quickRequest(1));
  ASSERT_EQ(r.verdict, PlanVerdict::Planned) << r.reason;
  EXPECT_EQ(r.plan.docks + r.plan.undocks, 0);
  EXPECT_TRUE(r.optimal);
  expectReplays(start, r, "quadruped -> quadruped");
}

// One seeded pair of the brute-force comparison: n = 2 + seed % 3 modules; an even seed starts from free
// modules, an odd one from a random upright tree; the goal is a random upright tree.
struct SmallPair {
  int n = 0;
  Scene start, goal;
};
SmallPair smallPair(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  SmallPair p;
  p.n = 2 + static_cast<int>(seed % 3);  // 2..4
  if (seed % 2 == 0) {
    p.start = freeModules(p.n);
  } else {
    const auto a = randomUprightTree(p.n, rng, "s");
    if (!a) throw std::runtime_error("no standing start tree for seed " + std::to_string(seed));
    p.start = oneAssembly(*a, "start");
  }
  const auto g = randomUprightTree(p.n, rng, "g");
  if (!g) throw std::runtime_error("no standing goal tree for seed " + std::to_string(seed));
  p.goal = oneAssembly(*g, "goal");
  return p;
}

// A* and the brute-force planner (uniform cost over the same successors) on one pair: the same verdict,
// the same cost, the bound at most the cost, A* optimal and expanding no more states; both plans replay.
// Returns the A* result.
PlanResult compareWithBruteForce(const Scene& start, const Scene& goal, const PlanRequest& req, const std::string& what) {
  const PlanResult astar = planReconfiguration(start, goal, req);
  const PlanResult brute = detail::planReconfigurationWith(start, goal, req, false);
  EXPECT_EQ(astar.verdict, brute.verdict) << what << ": " << astar.reason << " / " << brute.reason;
  if (astar.verdict != PlanVerdict::Planned || brute.verdict != PlanVerdict::Planned) return astar;
  const int ca = astar.plan.docks + astar.plan.undocks, cb = brute.plan.docks + brute.plan.undocks;
  EXPECT_EQ(ca, cb) << what;
  EXPECT_LE(astar.lower_bound, ca) << what;
  if (astar.relaxed_bound >= 0) {
    EXPECT_LE(astar.relaxed_bound, cb) << what << ": the relaxed search's bound";
  }
  EXPECT_TRUE(astar.optimal) << what;
  EXPECT_LE(astar.expanded, brute.expanded) << what;
  std::printf("  %s: cost %d, bound %d, expanded A* %d brute %d (%.2f s / %.2f s)\n", what.c_str(), ca,
              astar.lower_bound, astar.expanded, brute.expanded, astar.planning_seconds, brute.planning_seconds);
  expectReplays(start, astar, what + ", A*");
  expectReplays(start, brute, what + ", brute force");
  return astar;
}

// The cheap part of the comparison (label unit, also under the sanitizers): the seeds of 2 and 3 modules.
TEST(Sequence, AStarMatchesUniformCostOnTwoAndThreeModules) {
  int planned = 0;
  for (std::uint64_t seed : {1, 3, 4, 6, 7}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SmallPair p = smallPair(seed);
    ASSERT_LE(p.n, 3);
    const PlanResult r = compareWithBruteForce(p.start, p.goal, quickRequest(seed), "seed " + std::to_string(seed) +
                                                                                         " n=" + std::to_string(p.n));
    planned += r.verdict == PlanVerdict::Planned ? 1 : 0;
  }
  EXPECT_GE(planned, 3);
}

// Every seed 1..8, the four-module ones included (their uniform-cost searches expand up to 390 states:
// label slow, tests/planner/CMakeLists.txt).
TEST(Sequence, AStarEqualsBruteForceOnSmallPairs) {
  int planned = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SmallPair p = smallPair(seed);
    const PlanResult r = compareWithBruteForce(p.start, p.goal, quickRequest(seed), "seed " + std::to_string(seed) +
                                                                                         " n=" + std::to_string(p.n));
    planned += r.verdict == PlanVerdict::Planned ? 1 : 0;
  }
  EXPECT_GE(planned, 4);
}

// A pair whose cheapest plan costs more than the bound (found with benchmarks/plan_search_profile.cpp --n 4,
// seed 20: cost 4 against the bound 2): four modules, random upright trees from seed 20 for the start and
// the goal. A* proves the cost by exhausting the states below it; the brute force agrees.
TEST(Sequence, AStarAboveTheBoundEqualsBruteForce) {
  const std::uint64_t seed = 20;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const auto a = randomUprightTree(4, rng, "s");
  ASSERT_TRUE(a.has_value());
  const auto g = randomUprightTree(4, rng, "g");
  ASSERT_TRUE(g.has_value());
  const Scene start = oneAssembly(*a, "start"), goal = oneAssembly(*g, "goal");
  // Without the relaxed search the bound is the mapping's, 2, and exhaustive A* proves the 4.
  PlanRequest req = quickRequest(seed);
  req.relaxed_time_limit = 0;
  const PlanResult r = compareWithBruteForce(start, goal, req, "seed 20 n=4, no relaxed search");
  ASSERT_EQ(r.verdict, PlanVerdict::Planned) << r.reason;
  const int cost = r.plan.docks + r.plan.undocks;
  EXPECT_GT(cost, r.lower_bound);
  EXPECT_TRUE(r.optimal);  // n <= exact_max_modules: proven by the search, not by the bound
  EXPECT_EQ(r.relaxed_bound, -1);
  // With it, the relaxed search's cheapest cost is the 4: the bound proves it, and the full search follows
  // the relaxed plan without expanding a state.
  const PlanResult q = compareWithBruteForce(start, goal, quickRequest(seed), "seed 20 n=4");
  ASSERT_EQ(q.verdict, PlanVerdict::Planned) << q.reason;
  EXPECT_EQ(q.relaxed_bound, cost);
  EXPECT_EQ(q.lower_bound, cost);
  EXPECT_EQ(q.plan.lower_bound, cost);
  EXPECT_TRUE(q.optimal);
  EXPECT_EQ(q.expanded, 0);
}

// Four-module trees of the enumeration (what `m2r enumerate --modules 4 --list` lists), by name.
const Assembly& enumeratedTree(const std::string& name) {
  static const std::map<std::string, Assembly> trees = [] {
    std::map<std::string, Assembly> m;
    test::forEachFeasibleTree(4, [&m](const Assembly& a) { m.emplace(a.name, a); });
    return m;
  }();
  const auto it = trees.find(name);
  if (it == trees.end()) throw std::runtime_error("no feasible four-module tree " + name);
  return it->second;
}

// One of them alone at the origin of the benchmark's 4 × 4 m floor (docs/performance.md).
Scene enumeratedScene(const std::string& tree, const std::string& scene_name) {
  return oneAssembly(enumeratedTree(tree), scene_name, {}, 4.0);
}

// Pairs of the planning benchmark (docs/performance.md) that the relaxed search proves unreachable: a
// rolled module that no joint of the grid brings onto its wheels, a dock no upright approach makes. The
// uniform-cost search without it, over every successor and with every check, must agree; the last pair
// took the full search 2 s to prove.
TEST(Sequence, RelaxedSearchProvesUnreachableAsTheBruteForceDoes) {
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"n4-tree:--01---1----", "n4-tree:--0--0--0---"},
      {"n4-tree:--1--0-1----", "n4-tree:-1-0---0----"},
      {"n4-tree:-1-1---1----", "n4-tree:--100-------"},
      {"n4-tree:-11----1----", "n4-tree:--1--0-1----"},
      {"n4-tree:-1-0---0----", "n4-tree:--000-------"},
  };
  for (const auto& [from, to] : pairs) {
    SCOPED_TRACE(from + " -> " + to);
    const Scene start = enumeratedScene(from, "start"), goal = enumeratedScene(to, "goal");
    PlanRequest req = quickRequest(1);
    req.time_limit = 60;
    req.relaxed_time_limit = 15;  // a quarter of the 60 s: room for its 20 000 evaluations on a slow machine
    const PlanResult r = planReconfiguration(start, goal, req);
    EXPECT_EQ(r.verdict, PlanVerdict::Unreachable) << r.reason;
    EXPECT_NE(r.reason.find("relaxed search"), std::string::npos) << r.reason;
    const PlanResult brute = detail::planReconfigurationWith(start, goal, req, false);
    EXPECT_EQ(brute.verdict, PlanVerdict::Unreachable) << brute.reason;
    std::printf("  %s -> %s: relaxed %.3f s (%d states), uniform cost %.3f s (%d states)\n", from.c_str(), to.c_str(),
                r.planning_seconds, r.expanded, brute.planning_seconds, brute.expanded);
  }
}

// Pairs from the enumeration whose joint turns only work because the assembly rocks onto a new support as
// it turns (restOnFloor's settling, docs/planner.md, "Moving joints on the floor"): each is planned, proven
// minimal and replays clean, and the replay that keeps the base's attitude (ReplayRequest::settle = false,
// the model before settling) rejects the same plan at a set_joints, where the assembly would balance on
// an edge. Without settling neither is planned: the first is unreachable in that model, the second runs
// out of time.
TEST(Sequence, JointTurnsRockTheAssemblyOntoItsNextSupport) {
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"n4-tree:--1-01------", "n4-tree:1----11-----"},
      {"n4-tree:-1--00------", "n4-tree:-1--01------"},
  };
  for (const auto& [from, to] : pairs) {
    SCOPED_TRACE(from + " -> " + to);
    const Scene start = enumeratedScene(from, "start"), goal = enumeratedScene(to, "goal");
    PlanRequest req = quickRequest(1);
    req.max_evaluations = 2000;  // machine-independent; both plan within a few hundred
    const PlanResult r = planReconfiguration(start, goal, req);
    expectReplays(start, r, from + " -> " + to);
    EXPECT_TRUE(r.optimal);
    ReplayRequest kept;
    kept.settle = false;
    const ReplayResult rr = replayPlan(start, r.plan, kept);
    EXPECT_FALSE(rr.ok) << "the plan holds without settling";
    ASSERT_GE(rr.step, 0);
    ASSERT_LT(rr.step, static_cast<int>(r.plan.actions.size()));
    EXPECT_EQ(r.plan.actions[static_cast<size_t>(rr.step)].type, ActionType::SetJoints) << rr.what;
    EXPECT_NE(rr.what.find("does not stand"), std::string::npos) << rr.what;
    std::printf("  %s -> %s: %d docks + %d undocks, %.3f s; without settling the replay fails: %s\n", from.c_str(),
                to.c_str(), r.plan.docks, r.plan.undocks, r.planning_seconds, rr.what.c_str());
  }
}

// Budgets of counts, not seconds, so the same plan is found on every machine and under the sanitizers (the
// time limits are a safety net): the search's evaluations, each OMPL call's iterations.
PlanRequest countBudgetedRequest() {
  PlanRequest req = quickRequest(1);
  req.time_limit = 600;
  req.max_evaluations = 3000;
  req.joints.max_iterations = 100;
  req.drive.max_iterations = 1000;
  req.joints.time_limit = req.drive.time_limit = 60;
  return req;
}

// Joint paths planned by OMPL among motions that rock (JointPlanRequest::step_valid): on these four-module
// enumeration pairs the cheapest sequences turn several joints of an assembly lying on the floor, and the
// paths OMPL found without the step rule let the assembly fall between two samples, so they failed the
// check afterwards (without the rule, checked by removing it: the second pair is not planned within the
// budget, and no plan of the first has a joint path of OMPL's). Each plan is proven minimal, replays clean
// and has a set_joints of OMPL's.
//
// The same pairs with every_undock_variant (each joint an undock may turn first a move of its own): the
// search is exhaustive over more plans, so its minimum can only be lower or equal; on the first pair it is
// lower (4 against 6: the undock that turns the first joint that works is not the one of the cheapest plan).
TEST(Sequence, JointPathsAreSearchedAmongMotionsThatRock) {
  struct Case {
    std::string from, to;
    int ops, ops_every_variant;
  };
  const std::vector<Case> cases = {
      {"n4-tree:--0-01------", "n4-tree:--1-01------", 6, 4},
      {"n4-tree:--0--1-1----", "n4-tree:--100-------", 6, 6},
  };
  for (const Case& c : cases) {
    for (const bool every : {false, true}) {
      const std::string what = c.from + " -> " + c.to + (every ? ", every undock variant" : "");
      SCOPED_TRACE(what);
      const Scene start = enumeratedScene(c.from, "start"), goal = enumeratedScene(c.to, "goal");
      PlanRequest req = countBudgetedRequest();
      req.every_undock_variant = every;
      const PlanResult r = planReconfiguration(start, goal, req);
      ASSERT_EQ(r.verdict, PlanVerdict::Planned) << r.reason;
      expectReplays(start, r, what);
      EXPECT_TRUE(r.optimal);
      EXPECT_EQ(r.plan.docks + r.plan.undocks, every ? c.ops_every_variant : c.ops);
      int by_ompl = 0;
      for (const Action& a : r.plan.actions) by_ompl += a.type == ActionType::SetJoints && !a.planner.empty();
      EXPECT_GE(by_ompl, 1);
      std::printf("  %s: %d docks + %d undocks (bound %d), %d set_joints by OMPL, %d evaluated, %.3f s\n",
                  what.c_str(), r.plan.docks, r.plan.undocks, r.lower_bound, by_ompl, r.evaluated, r.planning_seconds);
    }
  }
}

// The two four-module pairs of the joint-budget tests below.
const std::vector<std::pair<std::string, std::string>> kBudgetPairs = {
    {"n4-tree:--0-01------", "n4-tree:--1-01------"}, {"n4-tree:-00----1----", "n4-tree:--10--1-----"}};

/// One pair planned on count budgets (countBudgetedRequest) once per setting, in order; each plan replayed.
std::vector<PlanResult> planWithSettings(const std::string& from, const std::string& to,
                                         const std::vector<std::pair<std::string, std::function<void(PlanRequest&)>>>& settings) {
  const Scene start = enumeratedScene(from, "start"), goal = enumeratedScene(to, "goal");
  std::vector<PlanResult> results;
  for (const auto& [what, set] : settings) {
    PlanRequest req = countBudgetedRequest();
    set(req);
    results.push_back(planReconfiguration(start, goal, req));
    const PlanResult& r = results.back();
    EXPECT_EQ(r.verdict, PlanVerdict::Planned) << what << ": " << r.reason;
    if (r.verdict == PlanVerdict::Planned) expectReplays(start, r, from + " -> " + to);
    std::printf("  %s -> %s, %s: %d docks + %d undocks, %d evaluated, %d toppling and %d wide joint queries, %.3f s\n",
                from.c_str(), to.c_str(), what.c_str(), r.plan.docks, r.plan.undocks, r.evaluated, r.toppling_queries,
                r.wide_queries, r.planning_seconds);
  }
  return results;
}

/// The first pair of kBudgetPairs planned with `set` applied to a quick request must be refused with
/// std::invalid_argument naming `field` (`what` names the bad value in the failure).
void expectRefused(const std::string& field, const std::string& what, const std::function<void(PlanRequest&)>& set) {
  const Scene start = enumeratedScene(kBudgetPairs[0].first, "start"), goal = enumeratedScene(kBudgetPairs[0].second, "goal");
  PlanRequest req = quickRequest(1);
  set(req);
  try {
    (void)planReconfiguration(start, goal, req);
    ADD_FAILURE() << what << " accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

// Joint paths whose straight line passes a state at which the assembly cannot stand get a share of OMPL's
// budget (PlanRequest::toppling_budget). On these four-module pairs (count budgets: the same search on
// every machine) the rule cuts some queries, and the search evaluates the same successors and returns
// plans of the same cost with and without it: OMPL solved none of the cut queries with the whole budget.
TEST(Sequence, ToppledStraightLinesGetAShareOfTheJointBudget) {
  for (const auto& [from, to] : kBudgetPairs) {
    SCOPED_TRACE(from + " -> " + to);
    const std::vector<PlanResult> results = planWithSettings(
        from, to, {{"toppling_budget 1", [](PlanRequest& r) { r.toppling_budget = 1.0; }},
                   {"toppling_budget 0.1", [](PlanRequest& r) { r.toppling_budget = 0.1; }}});
    ASSERT_TRUE(results[0].feasible && results[1].feasible);
    EXPECT_EQ(results[0].toppling_queries, 0);  // the whole budget: the rule does not run
    EXPECT_GT(results[1].toppling_queries, 0);
    EXPECT_EQ(results[1].plan.docks + results[1].plan.undocks, results[0].plan.docks + results[0].plan.undocks);
    EXPECT_EQ(results[1].optimal, results[0].optimal);
    EXPECT_EQ(results[1].evaluated, results[0].evaluated);
  }
  // A share outside [0, 1] is refused, naming the field.
  for (const double bad : {-0.1, 1.5, std::nan("")})
    expectRefused("toppling_budget", "toppling_budget " + std::to_string(bad), [bad](PlanRequest& r) { r.toppling_budget = bad; });
}

// Joint paths of components with more than PlanRequest::full_budget_joints joints get toppling_budget of
// OMPL's budget too. On the pairs above (count budgets), with the bound at 2 every OMPL query of the three-
// and four-joint components is cut and counted, with it at 100 none; both plan, the plans replay, and the
// cut budget never gives a cheaper plan. A negative bound is refused, naming the field.
TEST(Sequence, WideJointQueriesGetAShareOfTheJointBudget) {
  for (const auto& [from, to] : kBudgetPairs) {
    SCOPED_TRACE(from + " -> " + to);
    const std::vector<PlanResult> results = planWithSettings(
        from, to, {{"full_budget_joints 100", [](PlanRequest& r) { r.full_budget_joints = 100; }},
                   {"full_budget_joints 2", [](PlanRequest& r) { r.full_budget_joints = 2; }}});
    ASSERT_TRUE(results[0].feasible && results[1].feasible);
    EXPECT_EQ(results[0].wide_queries, 0);
    EXPECT_GT(results[0].toppling_queries, 0);
    EXPECT_GT(results[1].wide_queries, 0);
    EXPECT_GE(results[1].plan.docks + results[1].plan.undocks, results[0].plan.docks + results[0].plan.undocks);
  }
  expectRefused("full_budget_joints", "full_budget_joints -1", [](PlanRequest& r) { r.full_budget_joints = -1; });
}

// OMPL's budget per joint path and per drive (PlanRequest::joints.time_limit, drive.time_limit) must be a
// positive finite number of seconds: anything else is refused, naming the field.
TEST(Sequence, PerQueryTimeLimitsMustBePositiveSeconds) {
  for (const double bad : {0.0, -0.1, std::nan(""), std::numeric_limits<double>::infinity()}) {
    expectRefused("joints.time_limit", "joints.time_limit " + std::to_string(bad), [bad](PlanRequest& r) { r.joints.time_limit = bad; });
    expectRefused("drive.time_limit", "drive.time_limit " + std::to_string(bad), [bad](PlanRequest& r) { r.drive.time_limit = bad; });
  }
}

// The snake of examples/ rolls every other module a quarter turn about the chain: such a module can
// neither drive away alone nor be re-docked upright. The verdict is reported, not a crash.
TEST(Sequence, SnakeToQuadrupedVerdict) {
  const Scene start = oneAssembly(example("snake.yaml"), "snake");
  const Scene goal = oneAssembly(example("quadruped.yaml"), "quadruped");
  PlanRequest req = quickRequest(1);
  req.time_limit = 30;
  const PlanResult r = planReconfiguration(start, goal, req);
  std::printf("snake -> quadruped: %s (%s), %d expanded, %.2f s\n", toString(r.verdict), r.reason.c_str(), r.expanded,
              r.planning_seconds);
  EXPECT_EQ(r.verdict, PlanVerdict::Unreachable) << r.reason;
  EXPECT_NE(r.reason.find("expanded"), std::string::npos);
}

}  // namespace
}  // namespace m2r::planner

namespace m2r::planner {
namespace {

// The ring of examples/ opened at its closing dock: its C0 still sits back to back with the face, so the
// one dock that closes it again needs no approach (a ring-closing successor).
TEST(Sequence, OpenRingClosesWithOneDockWithoutApproach) {
  const Assembly ring = example("ring.yaml");
  ASSERT_FALSE(ring.isTree());
  Assembly open = ring;
  open.connections.erase(open.connections.begin() + ring.loop_connections.front());
  open.name = "ring opened";
  finalizeAssembly(open);
  const Scene start = oneAssembly(open, "open ring");
  const Scene goal = oneAssembly(ring, "ring");
  const PlanResult r = planReconfiguration(start, goal, quickRequest(3));
  ASSERT_NO_FATAL_FAILURE(expectOptimalPlan(r, 1, 0, 1));
  ASSERT_EQ(r.plan.actions.size(), 1u);
  EXPECT_EQ(r.plan.actions[0].type, ActionType::Dock);
  EXPECT_TRUE(r.plan.actions[0].approach.empty());
  expectReplays(start, r, "open ring -> ring");
}

}  // namespace
}  // namespace m2r::planner

namespace m2r::planner {
namespace {

// The paper's shapes (examples/assemblies): the quadruped becomes the two-branch robot with three undocks
// and three docks, the bound; the two-branch robot (its base stands on C0, so its modules are not on their
// wheels) cannot go back within the action model: the search runs out of states.
TEST(Sequence, QuadrupedToTwoBranchAndBack) {
  const Scene quadruped = oneAssembly(example("quadruped.yaml"), "quadruped");
  const Scene two_branch = oneAssembly(example("two-branch.yaml"), "two-branch");
  const PlanResult there = planReconfiguration(quadruped, two_branch, quickRequest(1));
  ASSERT_NO_FATAL_FAILURE(expectOptimalPlan(there, 3, 3, 6));
  expectReplays(quadruped, there, "quadruped -> two-branch");
  const PlanResult back = planReconfiguration(two_branch, quadruped, quickRequest(1));
  EXPECT_EQ(back.verdict, PlanVerdict::Unreachable) << back.reason;
}

}  // namespace
}  // namespace m2r::planner
