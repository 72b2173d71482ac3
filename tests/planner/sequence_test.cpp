// The sequence search (planner/sequence.hpp): A* against the brute-force planner (the same successors with
// h = 0) on small seeded start/goal pairs, the paper's shapes, the verdicts, and every plan replayed.
#include "m2r/planner/sequence.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "m2r/planner/dock_mapping.hpp"
#include "m2r/planner/replay.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/topology/canonical.hpp"

namespace m2r::planner {
namespace {

const double kHalfPi = 1.5707963267948966;

std::shared_ptr<const ModuleSpec> stockSpec() {
  static const auto s = std::make_shared<const ModuleSpec>(defaultModuleSpec());
  return s;
}

Assembly single(const std::shared_ptr<const ModuleSpec>& spec, const std::string& id) {
  Assembly a;
  a.name = id;
  a.spec = spec;
  a.ids = {id};
  finalizeAssembly(a);
  return a;
}

Scene sceneOf(const std::shared_ptr<const ModuleSpec>& spec, const std::string& name) {
  Scene s;
  s.name = name;
  s.spec = spec;
  s.floor.size_x = 2.0;
  s.floor.size_y = 2.0;
  return s;
}

void place(Scene& s, Assembly a, double x, double y, double yaw, Eigen::VectorXd alpha = {}) {
  PlacedAssembly pa;
  if (alpha.size() == 0) alpha = Eigen::VectorXd::Zero(a.size());
  pa.assembly = std::move(a);
  pa.x = x;
  pa.y = y;
  pa.yaw = yaw;
  pa.alpha = alpha;
  s.assemblies.push_back(std::move(pa));
}

// n free modules in rows of six near the bottom edge, ids f1..fn.
Scene freeModules(int n, const std::shared_ptr<const ModuleSpec>& spec = stockSpec()) {
  Scene s = sceneOf(spec, "free");
  for (int i = 0; i < n; ++i)
    place(s, single(spec, "f" + std::to_string(i + 1)), -0.75 + 0.3 * (i % 6), -0.45 - 0.3 * (i / 6), 0.0);
  finalizeScene(s);
  return s;
}

Scene oneAssembly(const Assembly& a, const std::string& name, const Eigen::VectorXd& alpha = {}) {
  Scene s = sceneOf(a.spec, name);
  place(s, a, 0, 0.2, 0, alpha);
  finalizeScene(s);
  return s;
}

Assembly example(const std::string& file) {
  return loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/" + file);
}

// A random tree of upright docks (every dock N = 0 onto C1, C2 or C3: what floorDock gives at zero angles),
// ids prefixed, that finalizes (distinct cells) and stands on the floor; nullopt after 50 tries.
std::optional<Assembly> randomUprightTree(int n, std::mt19937_64& rng, const std::string& prefix) {
  const auto spec = stockSpec();
  const std::vector<int> faces = passiveFaces(*spec);
  for (int attempt = 0; attempt < 50; ++attempt) {
    std::vector<LabelledDock> docks;
    std::vector<std::vector<char>> used(static_cast<size_t>(n), std::vector<char>(spec->faces.size(), 0));
    for (int i = 1; i < n; ++i) {
      std::vector<std::pair<int, int>> free;
      for (int j = 0; j < i; ++j)
        for (int f : faces)
          if (!used[static_cast<size_t>(j)][static_cast<size_t>(f)]) free.push_back({j, f});
      const auto [j, f] = free[std::uniform_int_distribution<size_t>(0, free.size() - 1)(rng)];
      used[static_cast<size_t>(j)][static_cast<size_t>(f)] = 1;
      docks.push_back({i, j, {f, 0}});
    }
    try {
      Assembly a = treeAssembly(spec, treeFromDocks(*spec, n, docks), 0, Eigen::Isometry3d::Identity(), prefix + "tree");
      for (auto& id : a.ids) id = prefix + id;
      finalizeAssembly(a);
      Scene probe = oneAssembly(a, "probe");  // throws when it does not stand
      return a;
    } catch (const std::exception&) {
    }
  }
  return std::nullopt;
}

void expectReplays(const Scene& start, const PlanResult& r, const std::string& what) {
  ASSERT_EQ(r.verdict, PlanVerdict::Planned) << what << ": " << r.reason;
  const ReplayResult rr = replayPlan(start, r.plan);
  EXPECT_TRUE(rr.ok) << what << ": replay fails at step " << rr.step << ": " << rr.what;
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
  ASSERT_EQ(r.verdict, PlanVerdict::Planned) << r.reason;
  EXPECT_EQ(r.plan.docks, 5);
  EXPECT_EQ(r.plan.undocks, 0);
  EXPECT_EQ(r.lower_bound, 5);
  EXPECT_TRUE(r.optimal);
  EXPECT_EQ(r.plan.mapping.size(), 6u);
  std::printf("six free -> quadruped: %zu actions, %d expanded, %.3f s\n", r.plan.actions.size(), r.expanded,
              r.planning_seconds);
  expectReplays(start, r, "six free -> quadruped");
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

TEST(Sequence, IdenticalStartAndGoalNeedNothing) {
  const Scene start = oneAssembly(example("quadruped.yaml"), "quadruped");
  const PlanResult r = planReconfiguration(start, start, quickRequest(1));
  ASSERT_EQ(r.verdict, PlanVerdict::Planned) << r.reason;
  EXPECT_EQ(r.plan.docks + r.plan.undocks, 0);
  EXPECT_TRUE(r.optimal);
  expectReplays(start, r, "quadruped -> quadruped");
}

// A* and the brute-force planner (uniform cost over the same successors) agree on the cost; both plans
// replay; the bound never exceeds the cost.
TEST(Sequence, AStarEqualsBruteForceOnSmallPairs) {
  int planned = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    std::mt19937_64 rng(seed);
    const int n = 2 + static_cast<int>(seed % 3);  // 2..4
    Scene start;
    if (seed % 2 == 0) {
      start = freeModules(n);
    } else {
      const auto a = randomUprightTree(n, rng, "s");
      ASSERT_TRUE(a.has_value());
      start = oneAssembly(*a, "start");
    }
    const auto g = randomUprightTree(n, rng, "g");
    ASSERT_TRUE(g.has_value());
    const Scene goal = oneAssembly(*g, "goal");
    const PlanRequest req = quickRequest(seed);
    const PlanResult astar = planReconfiguration(start, goal, req);
    const PlanResult brute = detail::planReconfigurationWith(start, goal, req, false);
    ASSERT_EQ(astar.verdict, brute.verdict) << astar.reason << " / " << brute.reason;
    if (astar.verdict != PlanVerdict::Planned) continue;
    ++planned;
    const int ca = astar.plan.docks + astar.plan.undocks, cb = brute.plan.docks + brute.plan.undocks;
    EXPECT_EQ(ca, cb);
    EXPECT_LE(astar.lower_bound, ca);
    EXPECT_TRUE(astar.optimal);
    EXPECT_LE(astar.expanded, brute.expanded);
    std::printf("  n=%d cost %d, bound %d, expanded A* %d brute %d\n", n, ca, astar.lower_bound, astar.expanded,
                brute.expanded);
    expectReplays(start, astar, "A*");
    expectReplays(start, brute, "brute force");
  }
  EXPECT_GE(planned, 4);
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
  ASSERT_EQ(r.verdict, PlanVerdict::Planned) << r.reason;
  EXPECT_EQ(r.plan.docks, 1);
  EXPECT_EQ(r.plan.undocks, 0);
  EXPECT_EQ(r.lower_bound, 1);
  EXPECT_TRUE(r.optimal);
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
  ASSERT_EQ(there.verdict, PlanVerdict::Planned) << there.reason;
  EXPECT_EQ(there.plan.docks, 3);
  EXPECT_EQ(there.plan.undocks, 3);
  EXPECT_EQ(there.lower_bound, 6);
  EXPECT_TRUE(there.optimal);
  expectReplays(quadruped, there, "quadruped -> two-branch");
  const PlanResult back = planReconfiguration(two_branch, quadruped, quickRequest(1));
  EXPECT_EQ(back.verdict, PlanVerdict::Unreachable) << back.reason;
}

}  // namespace
}  // namespace m2r::planner
