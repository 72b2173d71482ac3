// The coordinator (swarm/coordinator.hpp): its dependencies against a brute-force definition on the plans
// of examples/scenes (planned here), and the execution bookkeeping under random finishing orders.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "m2r/planner/sequence.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/swarm/coordinator.hpp"
#include "m2r/topology/errors.hpp"

namespace m2r::swarm {
namespace {

std::string path(const std::string& rel) { return std::string(M2R_SOURCE_DIR) + "/" + rel; }

planner::Plan planOf(const std::string& start, const std::string& goal) {
  static std::map<std::string, planner::Plan> cache;
  const auto hit = cache.find(start + " " + goal);
  if (hit != cache.end()) return hit->second;
  planner::PlanRequest request;
  request.seed = 1;
  // A limit far above the plan's need (0.1 s in Release, 2 s under AddressSanitizer on a busy machine): the
  // test checks the coordinator, not the planner's speed.
  request.time_limit = 60;
  const planner::PlanResult r =
      planner::planReconfiguration(planner::loadSceneOrAssembly(path(start)), planner::loadSceneOrAssembly(path(goal)), request);
  EXPECT_EQ(r.verdict, planner::PlanVerdict::Planned) << start << " -> " << goal << ": " << r.reason;
  cache[start + " " + goal] = r.plan;
  return r.plan;
}

// The brute-force definition: the modules each action touches, from the plan's world replayed with the
// planner's own graph functions (planner::components), then every earlier action sharing a module.
std::vector<std::set<int>> bruteTouches(const planner::Plan& plan, planner::WorldState world) {
  std::vector<std::set<int>> out;
  for (const planner::Action& a : plan.actions) {
    const auto comps = planner::components(world);
    const auto comp_of = planner::componentOf(world);
    const auto compOf = [&](const std::string& id) {
      const auto& c = comps[static_cast<size_t>(comp_of[static_cast<size_t>(world.indexOf(id))])];
      return std::set<int>(c.begin(), c.end());
    };
    std::set<int> t;
    switch (a.type) {
      case planner::ActionType::Drive: t = {world.indexOf(a.module)}; break;
      case planner::ActionType::SetJoints:
        for (const auto& id : a.assembly) {
          const auto c = compOf(id);
          t.insert(c.begin(), c.end());
        }
        break;
      case planner::ActionType::Undock: {
        t = compOf(a.active);
        const int m = world.indexOf(a.active);
        std::erase_if(world.connections, [&](const Connection& c) { return c.active == m; });
        break;
      }
      case planner::ActionType::Dock: {
        t = compOf(a.active);
        const auto p = compOf(a.passive);
        t.insert(p.begin(), p.end());
        Connection c;
        c.active = world.indexOf(a.active);
        c.passive = world.indexOf(a.passive);
        c.face = world.spec->faceIndex(a.face);
        c.orientation = a.orientation;
        world.connections.push_back(c);
        break;
      }
    }
    out.push_back(t);
  }
  // A drive whose module's next action is a dock of its C0 touches what that dock touches.
  for (size_t k = 0; k < plan.actions.size(); ++k) {
    const planner::Action& a = plan.actions[k];
    if (a.type != planner::ActionType::Drive) continue;
    const int m = world.indexOf(a.module);
    for (size_t j = k + 1; j < plan.actions.size(); ++j) {
      if (!out[j].count(m)) continue;
      if (plan.actions[j].type == planner::ActionType::Dock && plan.actions[j].active == a.module) out[k] = out[j];
      break;
    }
  }
  return out;
}

void expectBruteForce(const std::string& start, const std::string& goal) {
  SCOPED_TRACE(start + " -> " + goal);
  const planner::Plan plan = planOf(start, goal);
  ASSERT_FALSE(plan.actions.empty());
  const planner::WorldState world = planner::worldFromScene(plan.start);
  const Coordinator coordinator(plan, world);
  const auto touches = bruteTouches(plan, world);
  ASSERT_EQ(coordinator.dependencies().size(), plan.actions.size());
  for (size_t i = 0; i < plan.actions.size(); ++i) {
    const auto& got_t = coordinator.touches()[i];
    EXPECT_EQ(std::set<int>(got_t.begin(), got_t.end()), touches[i]) << "action " << i + 1;
    std::vector<int> want;
    for (size_t j = 0; j < i; ++j) {
      std::vector<int> common;
      std::set_intersection(touches[i].begin(), touches[i].end(), touches[j].begin(), touches[j].end(),
                            std::back_inserter(common));
      if (!common.empty()) want.push_back(static_cast<int>(j));
    }
    EXPECT_EQ(coordinator.dependencies()[i], want) << "action " << i + 1;
  }
  // Execution under random finishing orders (seeded): an action starts only when its dependencies are Done,
  // no two running actions share a module, and every action ends Done.
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Coordinator c(plan, world);
    std::mt19937_64 rng(seed);
    std::vector<int> running;
    int rounds = 0;
    while (!c.done() && rounds++ < 10000) {
      std::vector<int> expected_ready;
      for (size_t k = 0; k < plan.actions.size(); ++k) {
        if (c.status(static_cast<int>(k)) != ActionStatus::Waiting) continue;
        bool all = true;
        for (size_t j = 0; j < k; ++j)
          if (!coordinator.dependencies()[k].empty() &&
              std::binary_search(coordinator.dependencies()[k].begin(), coordinator.dependencies()[k].end(), static_cast<int>(j)))
            all = all && c.status(static_cast<int>(j)) == ActionStatus::Done;
        if (all) expected_ready.push_back(static_cast<int>(k));
      }
      ASSERT_EQ(c.ready(), expected_ready);
      for (int k : c.ready()) {
        if (std::find(running.begin(), running.end(), k) != running.end()) continue;
        for (int d : c.dependencies()[static_cast<size_t>(k)]) ASSERT_EQ(c.status(d), ActionStatus::Done);
        for (int r : running) {
          std::vector<int> common;
          std::set_intersection(touches[static_cast<size_t>(k)].begin(), touches[static_cast<size_t>(k)].end(),
                                touches[static_cast<size_t>(r)].begin(), touches[static_cast<size_t>(r)].end(),
                                std::back_inserter(common));
          ASSERT_TRUE(common.empty()) << "actions " << k + 1 << " and " << r + 1 << " run together on a module";
        }
        c.start(k);
        EXPECT_EQ(c.status(k), ActionStatus::Running);
        running.push_back(k);
      }
      ASSERT_FALSE(running.empty()) << "nothing ready and not done";
      const size_t pick = std::uniform_int_distribution<size_t>(0, running.size() - 1)(rng);
      c.finish(running[pick], true);
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(pick));
    }
    EXPECT_TRUE(c.done());
    EXPECT_FALSE(c.failed());
  }
}

TEST(Coordinator, DependenciesOfSixFreeToCaterpillarMatchBruteForce) {
  expectBruteForce("examples/scenes/six-free.yaml", "examples/scenes/caterpillar.yaml");
}

TEST(Coordinator, DependenciesOfCaterpillarToQuadrupedMatchBruteForce) {
  expectBruteForce("examples/scenes/caterpillar.yaml", "examples/assemblies/quadruped.yaml");
}

TEST(Coordinator, FailureStopsNewActions) {
  const planner::Plan plan = planOf("examples/scenes/six-free.yaml", "examples/scenes/caterpillar.yaml");
  Coordinator c(plan, planner::worldFromScene(plan.start));
  const auto ready = c.ready();
  ASSERT_FALSE(ready.empty());
  c.start(ready[0]);
  c.finish(ready[0], false);
  EXPECT_TRUE(c.failed());
  EXPECT_FALSE(c.done());
  EXPECT_EQ(c.status(ready[0]), ActionStatus::Failed);
  EXPECT_TRUE(c.ready().empty());
}

// Local failures (self-assembly's groups): after a failure the actions independent of it still become
// ready, in the same order as without the failure, and no action that depends on it, directly or through
// others, ever does (brute force over the dependency lists).
TEST(Coordinator, LocalFailureStopsOnlyWhatDependsOnIt) {
  const planner::Plan plan = planOf("examples/scenes/six-free.yaml", "examples/scenes/caterpillar.yaml");
  const planner::WorldState world = planner::worldFromScene(plan.start);
  const int n = static_cast<int>(plan.actions.size());
  for (int failing = 0; failing < n; ++failing) {
    SCOPED_TRACE("action " + std::to_string(failing + 1) + " fails");
    Coordinator c(plan, world);
    c.setLocalFailures(true);
    std::vector<char> blocked(static_cast<size_t>(n), 0);  // the failed action and everything after it
    blocked[static_cast<size_t>(failing)] = 1;
    for (int k = failing + 1; k < n; ++k)
      for (int d : c.dependencies()[static_cast<size_t>(k)]) blocked[static_cast<size_t>(k)] |= blocked[static_cast<size_t>(d)];
    // Run everything that can run, in order; the failing action fails when it runs.
    for (int round = 0; round < n + 1; ++round) {
      const std::vector<int> ready = c.ready();
      if (ready.empty()) break;
      for (int k : ready) {
        ASSERT_FALSE(blocked[static_cast<size_t>(k)] && k != failing) << "action " << k + 1 << " depends on the failure";
        c.start(k);
        c.finish(k, k != failing);
      }
    }
    for (int k = 0; k < n; ++k)
      EXPECT_EQ(c.status(k), k == failing ? ActionStatus::Failed
                             : blocked[static_cast<size_t>(k)] ? ActionStatus::Waiting : ActionStatus::Done)
          << "action " << k + 1;
    EXPECT_TRUE(c.failed());
    EXPECT_FALSE(c.done());
  }
}

TEST(Coordinator, UnknownModuleIsInputError) {
  planner::Plan plan = planOf("examples/scenes/six-free.yaml", "examples/scenes/caterpillar.yaml");
  ASSERT_FALSE(plan.actions.empty());
  planner::Action& a = plan.actions[0];
  if (a.type == planner::ActionType::Drive) a.module = "nobody";
  else a.active = "nobody";
  try {
    Coordinator c(plan, planner::worldFromScene(plan.start));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'nobody' is not a module of the world"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace m2r::swarm
