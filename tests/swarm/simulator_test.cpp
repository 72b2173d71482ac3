// The simulator end to end with the planar physics (swarm/simulator.hpp): plans from the planner executed by
// simulated modules to the goal's configuration (and replayed by planner::replayPlan), a misaligned lock
// that fails and is retried, dock-failure faults recovered from, determinism across thread counts, and
// count in = count out under faults (deaths, dock failures, dropouts) read back from the recording.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "m2r/planner/replay.hpp"
#include "m2r/planner/sequence.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/swarm/controller.hpp"
#include "m2r/swarm/recording.hpp"
#include "m2r/swarm/simulator.hpp"
#include "m2r/swarm/world.hpp"

namespace m2r::swarm {
namespace {

std::string path(const std::string& rel) { return std::string(M2R_SOURCE_DIR) + "/" + rel; }

std::string readFile(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string tempPath(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("m2r_simulator_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

const char* kPairWorld = R"(name: pair
floor: {size: [1.5, 1.5]}
assemblies:
  - {assembly: {modules: [a1]}, pose: {x: -0.25, y: 0.1}}
  - {assembly: {modules: [a2]}, pose: {x: 0.25, y: -0.1, yaw: 0.6}}
simulation: {time_step: 0.01, seed: 5, duration: 200, record_rate: 10}
)";

const char* kPairGoal = R"(name: pair-goal
assemblies:
  - assembly:
      name: pair
      modules: [p1, p2]
      connections: [{active: p2, passive: p1, face: C2, orientation: 0}]
)";

// examples/worlds/faults.yaml as it is: its goal is two three-module caterpillars (upright chains, N = 0).
World faultsWorld() {
  World world = loadWorld(path("examples/worlds/faults.yaml"));
  EXPECT_EQ(world.goal.kind, GoalSpec::Kind::Copies);
  EXPECT_EQ(world.goal.count, 2);
  return world;
}

planner::Plan planFor(const planner::Scene& start, const planner::Scene& goal) {
  planner::PlanRequest request;
  request.seed = 1;
  request.time_limit = 5;
  const planner::PlanResult r = planner::planReconfiguration(start, goal, request);
  EXPECT_EQ(r.verdict, planner::PlanVerdict::Planned) << r.reason;
  const planner::ReplayResult replay = planner::replayPlan(start, r.plan);
  EXPECT_TRUE(replay.ok) << "replay: step " << replay.step << ": " << replay.what;
  return r.plan;
}

void expectExecuted(const SimResult& r, const std::string& what) {
  SCOPED_TRACE(what + ": " + resultToJson(r));
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(r.status, "completed");
  ASSERT_TRUE(r.final_matches_goal.has_value());
  EXPECT_TRUE(*r.final_matches_goal);
  EXPECT_GT(r.distance_m, 0);
}

TEST(Simulator, TwoModulePairExecutesThePlannersPlan) {
  const World world = parseWorld(kPairWorld, "pair.yaml");
  const planner::Scene goal = planner::parseScene(kPairGoal, "pair-goal.yaml");
  const planner::Plan plan = planFor(world.scene, goal);
  SimulateOptions opt;
  opt.plan = plan;
  opt.threads = 1;
  const SimResult r = simulate(world, opt);
  expectExecuted(r, "pair");
  EXPECT_EQ(r.docks, plan.docks);
  EXPECT_EQ(r.undocks, plan.undocks);
  EXPECT_EQ(r.modules, 2);
  EXPECT_EQ(r.replans, 0);
  // Executed, not teleported: it takes at least as long as the plan at the speed limits.
  EXPECT_GE(r.sim_seconds, plan.duration() * 0.9);
}

TEST(Simulator, SixFreeModulesBuildTheCaterpillar) {
  const World world = loadWorld(path("examples/worlds/six-free.yaml"));
  const planner::Plan plan = planFor(world.scene, world.goal.scene);
  SimulateOptions opt;
  opt.plan = plan;
  opt.threads = 2;
  const std::string rec = tempPath("six.jsonl");
  opt.record = rec;
  const SimResult r = simulate(world, opt);
  expectExecuted(r, "six-free");
  EXPECT_EQ(r.docks, plan.docks);
  // The recording reads back and re-checks (no overlap, every dock legal, count in = count out).
  const Recording recording = readRecording(rec);
  const RecordingCheck check = checkRecording(recording);
  EXPECT_TRUE(check.ok) << "line " << check.line << ", t = " << check.t << ": " << check.violation;
  EXPECT_EQ(recording.end.modules, 6);
  int docks = 0;
  for (const auto& e : recording.events) docks += e.type == "dock";
  EXPECT_EQ(docks, r.docks);
}

TEST(Simulator, SixFreeModulesBuildTheQuadruped) {
  // The six free modules of examples/scenes/six-free.yaml into examples/assemblies/quadruped.yaml: the body
  // module with four legs and a head, each leg docked from the floor.
  const World world = loadWorld(path("examples/worlds/six-free.yaml"));
  const planner::Scene goal = planner::loadSceneOrAssembly(path("examples/assemblies/quadruped.yaml"));
  const planner::Plan plan = planFor(world.scene, goal);
  SimulateOptions opt;
  opt.plan = plan;
  opt.planning.time_limit = 5;
  const std::string rec = tempPath("quadruped.jsonl");
  opt.record = rec;
  const SimResult r = simulate(world, opt);
  expectExecuted(r, "six-free to quadruped");
  EXPECT_EQ(r.docks - r.undocks, plan.docks - plan.undocks);
  const RecordingCheck check = checkRecording(readRecording(rec));
  EXPECT_TRUE(check.ok) << "line " << check.line << ", t = " << check.t << ": " << check.violation;
  // The final scene is a valid scene in the planner's schema (what --final writes; m2r validate reads it).
  const planner::Scene reread = planner::parseScene(planner::sceneToYaml(r.final_scene), "final.yaml");
  EXPECT_EQ(reread.moduleCount(), 6);
}

TEST(Simulator, WorldGoalIsPlannedFirst) {
  World world = parseWorld(kPairWorld, "pair.yaml");
  world.goal.kind = GoalSpec::Kind::Scene;
  world.goal.scene = planner::parseScene(kPairGoal, "pair-goal.yaml");
  SimulateOptions opt;
  opt.planning.time_limit = 5;
  const SimResult r = simulate(world, opt);
  expectExecuted(r, "pair with the world's goal");
}

TEST(Simulator, MisalignedLockFailsAndIsRetried) {
  // Pin holes so tight (1 micrometre) that no approach meets them: each stroke fails as misaligned, the
  // controller backs off and tries again max_retries times, then the simulator re-plans; at the end the run
  // says what could not be done.
  std::string yaml = defaultModuleYaml();
  const auto at = yaml.find("lateral_tolerance: 0.004");
  ASSERT_NE(at, std::string::npos) << "modules/m2rbot.yaml's latch.lateral_tolerance";
  yaml.replace(at, std::string("lateral_tolerance: 0.004").size(), "lateral_tolerance: 0.000001");
  auto spec = std::make_shared<const ModuleSpec>(parseModuleSpec(yaml, "tight-latch.yaml"));
  ASSERT_EQ(spec->latch.lateral_tolerance, 1e-6);
  planner::SceneLoadOptions so;
  so.default_spec = spec;
  World world = parseWorld(kPairWorld, "pair.yaml", so);
  world.module_yaml = yaml;  // what the recording carries for a module type that is not the built-in one
  const planner::Scene goal = planner::parseScene(kPairGoal, "pair-goal.yaml", so);
  const planner::Plan plan = planFor(world.scene, goal);
  SimulateOptions opt;
  opt.plan = plan;
  opt.max_replans = 1;
  opt.planning.time_limit = 5;
  const std::string rec = tempPath("misaligned.jsonl");
  opt.record = rec;
  const SimResult r = simulate(world, opt);
  SCOPED_TRACE(resultToJson(r));
  EXPECT_FALSE(r.completed);
  EXPECT_EQ(r.status, "failed");
  EXPECT_NE(r.reason.find("lock"), std::string::npos) << r.reason;
  EXPECT_EQ(r.replans, 1);
  const int attempts = ControllerParams{}.max_retries + 1;
  EXPECT_EQ(r.dock_failures, attempts * (r.replans + 1));
  EXPECT_EQ(r.docks, 0);
  ASSERT_TRUE(r.final_matches_goal.has_value());
  EXPECT_FALSE(*r.final_matches_goal);
  const Recording recording = readRecording(rec);
  int failed = 0, switches = 0, replans = 0;
  for (const auto& e : recording.events) {
    if (e.type == "dock_failed") {
      ++failed;
      EXPECT_NE(e.detail.find("misaligned"), std::string::npos) << e.detail;
    }
    switches += e.type == "switch";
    replans += e.type == "replan";
  }
  EXPECT_EQ(failed, r.dock_failures);
  EXPECT_EQ(switches, r.dock_failures);  // every failed stroke followed a micro-switch: a real retry
  EXPECT_EQ(replans, 1);
}

TEST(Simulator, DockFailureFaultsAreRetriedToTheGoal) {
  World world = loadWorld(path("examples/worlds/six-free.yaml"));
  world.faults.dock_failure = 0.4;
  const planner::Plan plan = planFor(world.scene, world.goal.scene);
  SimulateOptions opt;
  opt.plan = plan;
  opt.seed = 11;
  opt.planning.time_limit = 5;
  const SimResult r = simulate(world, opt);
  SCOPED_TRACE("seed 11: " + resultToJson(r));
  expectExecuted(r, "six-free with dock failures");
  EXPECT_GT(r.dock_failures, 0);
  EXPECT_EQ(r.docks, plan.docks);
}

TEST(Simulator, SameSeedSameRecordingWhateverTheThreads) {
  const World world = faultsWorld();
  std::string first;
  for (int threads : {1, 2}) {
    SimulateOptions opt;
    opt.threads = threads;
    opt.duration = 30;
    opt.planning.time_limit = 5;
    opt.record = tempPath("det" + std::to_string(threads) + ".jsonl");
    const SimResult r = simulate(world, opt);
    EXPECT_GT(r.distance_m, 0.5) << resultToJson(r);  // the run did something: wandering, driving, docking
    const std::string text = readFile(opt.record);
    ASSERT_FALSE(text.empty());
    if (first.empty()) {
      first = text;
    } else {
      EXPECT_TRUE(text == first) << "the recordings with 1 and 2 threads differ";
    }
  }
}

TEST(Simulator, CountInEqualsCountOutUnderFaults) {
  World world = faultsWorld();
  world.faults.sensor_dropout = 0.2;
  world.faults.dock_failure = 0.3;
  world.faults.deaths.push_back({"w1", 1.0, 0});
  SimulateOptions opt;
  opt.duration = 60;
  opt.planning.time_limit = 5;
  const std::string rec = tempPath("faults.jsonl");
  opt.record = rec;
  const SimResult r = simulate(world, opt);
  SCOPED_TRACE(resultToJson(r));
  const int n = world.scene.moduleCount();
  EXPECT_EQ(r.modules, n);
  EXPECT_EQ(r.final_scene.moduleCount(), n);
  const Recording recording = readRecording(rec);
  ASSERT_EQ(static_cast<int>(recording.header.modules.size()), n);
  ASSERT_FALSE(recording.frames.empty());
  EXPECT_EQ(static_cast<int>(recording.frames.front().samples.size()), n);  // the first frame lists all
  RecordingCursor cursor(recording);
  for (size_t k = 0; k < recording.frames.size(); ++k) {
    cursor.advanceTo(k);
    ASSERT_EQ(static_cast<int>(cursor.T_world_module.size()), n) << "frame " << k;
    for (const auto& T : cursor.T_world_module) ASSERT_TRUE(T.matrix().allFinite()) << "frame " << k;
  }
  EXPECT_EQ(recording.end.modules, n);
  int deaths = 0;
  for (const auto& e : recording.events) deaths += e.type == "death";
  EXPECT_EQ(deaths, 3);  // w1 at 1 s, w3 at 20 s, w6 at 45.5 s
  const RecordingCheck check = checkRecording(recording);
  EXPECT_TRUE(check.ok) << "line " << check.line << ", t = " << check.t << ": " << check.violation;
}

TEST(Simulator, SelfAssemblyBuildsTheCopiesDespiteFaults) {
  // Eight modules, two of which die while the copies are built, one latch stroke in ten failing and one
  // reading in fifty lost (the faults of examples/worlds/faults.yaml, w6 dying at 30 s instead of 45.5 s):
  // two three-module caterpillars are built all the same. w3 dies just after w5 has docked onto it, and w6
  // dies on its way to dock onto w5: the group is re-planned, and w5, whose latch still works, is first
  // released from the dead w3 (PlanRequest::inert) to join the second copy. (With w6 dying at 45.5 s it dies
  // at the pre-dock pose right behind w5, which then can neither back off nor take a module at its C2: the
  // second copy cannot be built.) The modules stand idle until their actions (with the file's wandering, one
  // can corner itself against the floor's edges, where no drive out is found: docs/swarm.md, "Self-assembly").
  World world = faultsWorld();
  world.simulation.behaviour = Behaviour::Idle;
  ASSERT_EQ(world.faults.deaths.size(), 2u);
  ASSERT_EQ(world.faults.deaths[1].module, "w6");
  world.faults.deaths[1].time = 30;
  SimulateOptions opt;
  opt.planning.time_limit = 5;
  const std::string rec = tempPath("copies.jsonl");
  opt.record = rec;
  const SimResult r = simulate(world, opt);
  SCOPED_TRACE(resultToJson(r));
  EXPECT_TRUE(r.completed);
  ASSERT_TRUE(r.final_matches_goal.has_value());
  EXPECT_TRUE(*r.final_matches_goal);
  EXPECT_GE(r.docks, 4);
  // The copies in the final scene: components of three modules, none with a module that died before the
  // plan that built it was made (dead modules never join a group).
  int copies = 0;
  for (const auto& pa : r.final_scene.assemblies) copies += pa.assembly.size() == 3;
  EXPECT_GE(copies, 2);
  const Recording recording = readRecording(rec);
  bool released = false;
  for (const auto& e : recording.events) released = released || (e.type == "undock" && e.active == "w5" && e.passive == "w3");
  EXPECT_TRUE(released) << "w5 was not released from the dead w3";
  const RecordingCheck check = checkRecording(recording);
  EXPECT_TRUE(check.ok) << "line " << check.line << ", t = " << check.t << ": " << check.violation;
}

// Two groups far apart on the floor (the modules of one out of the other's sensor range: 2.8 m): group A
// (a1..a3) and group B (b1, b2, b4 by the Morton order of the grouping; b3 and b5 spare). Two of B's modules
// die before B's first dock, so an action of B fails. Self-assembly re-plans group B alone, from b2 and the
// spares, while A goes on: A's docks happen at the same instants as in the run without the deaths, although
// B's re-plan came before A's last dock. (When every failure stopped the whole plan until a global re-plan,
// A's later docks came later.)
// The goal of the two-group worlds below: two three-module caterpillars.
const std::string kTwoCaterpillars = R"(goal:
  count: 2
  assembly:
    name: caterpillar3
    modules: [s1, s2, s3]
    connections:
      - {active: s2, passive: s1, face: C2, orientation: 0}
      - {active: s3, passive: s2, face: C2, orientation: 0}
)";

const std::string kTwoGroupsWorld = R"(name: two-groups
floor: {size: [5, 4]}
assemblies:
  - {assembly: {modules: [a1]}, pose: {x: -1.6, y: 0.4}}
  - {assembly: {modules: [a2]}, pose: {x: -1.6, y: 0.8, yaw: 0.5}}
  - {assembly: {modules: [a3]}, pose: {x: -1.6, y: 1.2, yaw: -0.4}}
  - {assembly: {modules: [b1]}, pose: {x: 1.2, y: 0.4}}
  - {assembly: {modules: [b2]}, pose: {x: 1.2, y: 0.8, yaw: 0.3}}
  - {assembly: {modules: [b3]}, pose: {x: 1.2, y: 1.2}}
  - {assembly: {modules: [b4]}, pose: {x: 1.7, y: 0.4, yaw: 1.0}}
  - {assembly: {modules: [b5]}, pose: {x: 1.7, y: 0.8}}
simulation: {time_step: 0.01, seed: 11, duration: 400, record_rate: 10}
)" + kTwoCaterpillars;

TEST(Simulator, SelfAssemblyRepairsOnlyTheFailedGroup) {
  const auto run = [](bool deaths, const std::string& rec) {
    World world = parseWorld(kTwoGroupsWorld, "two-groups.yaml");
    if (deaths) {
      world.faults.deaths.push_back({"b1", 0.5, 0});
      world.faults.deaths.push_back({"b4", 0.5, 0});
    }
    SimulateOptions opt;
    opt.planning.time_limit = 5;
    opt.threads = 1;
    opt.record = rec;
    const SimResult r = simulate(world, opt);
    EXPECT_TRUE(r.completed) << resultToJson(r);
    EXPECT_TRUE(r.final_matches_goal.value_or(false)) << resultToJson(r);
    return readRecording(rec);
  };
  const Recording calm = run(false, tempPath("two-groups-calm.jsonl"));
  const Recording hit = run(true, tempPath("two-groups-deaths.jsonl"));
  const auto docksOfA = [](const Recording& r) {
    std::vector<std::pair<double, std::string>> out;
    for (const auto& e : r.events)
      if (e.type == "dock" && e.active[0] == 'a') out.emplace_back(e.t, e.active + " onto " + e.passive + "." + e.face);
    return out;
  };
  const auto a_calm = docksOfA(calm), a_hit = docksOfA(hit);
  ASSERT_EQ(a_calm.size(), 2u);
  ASSERT_EQ(a_hit.size(), 2u);
  for (size_t i = 0; i < a_calm.size(); ++i) {
    EXPECT_EQ(a_hit[i].second, a_calm[i].second);
    EXPECT_NEAR(a_hit[i].first, a_calm[i].first, 1e-9) << a_calm[i].second;
  }
  double first_replan = -1;
  int b_docks = 0;
  for (const auto& e : hit.events) {
    if (e.type == "replan" && first_replan < 0) first_replan = e.t;
    b_docks += e.type == "dock" && e.active[0] == 'b';
  }
  ASSERT_GE(first_replan, 0) << "no re-plan: the deaths did not make B fail";
  EXPECT_LT(first_replan, a_calm.back().first) << "B failed after A had finished: the test shows nothing";
  EXPECT_EQ(b_docks, 2);
  for (const auto& e : hit.events) {
    if (e.type != "dock") continue;
    EXPECT_TRUE(e.active != "b1" && e.active != "b4" && e.passive != "b1" && e.passive != "b4") << e.active << " onto " << e.passive;
  }
}

// Six free modules in a tight cluster asked for two three-module caterpillars: both groups have the same
// centre. Each copy starts at a build site with room for it (docs/swarm.md, "Self-assembly"), and the copy
// planned second keeps off the floor the first one's plan ends on: the module each copy starts from (the
// first dock's passive module) ends with no module of the other copy nearer than the room the planner asks
// for (the goal's spread, 0.2 m, plus an edge, 0.1 m, from the other copy's cubes, whose half-diagonal is
// 0.07 m; 0.35 m allows for the executed drives). Before, both copies were started where their modules stood,
// 0.3 m apart, the second one's modules obstacles of the first one's plan and nothing more.
const std::string kClusterWorld = R"(name: six-in-a-cluster
floor: {size: [4, 4]}
assemblies:
  - {assembly: {modules: [a1]}, pose: {x: -0.3, y: -0.15}}
  - {assembly: {modules: [a2]}, pose: {x: 0.0, y: -0.15, yaw: 0.5}}
  - {assembly: {modules: [a3]}, pose: {x: 0.3, y: -0.15, yaw: -0.4}}
  - {assembly: {modules: [a4]}, pose: {x: -0.3, y: 0.15, yaw: 1.2}}
  - {assembly: {modules: [a5]}, pose: {x: 0.0, y: 0.15, yaw: 0.3}}
  - {assembly: {modules: [a6]}, pose: {x: 0.3, y: 0.15, yaw: 2.0}}
simulation: {time_step: 0.01, seed: 11, duration: 400, record_rate: 10}
)" + kTwoCaterpillars;

// A world run on one thread with its recording, read back; the recording must pass m2r replay --recording.
struct RecordedRun {
  SimResult result;
  Recording recording;
};
RecordedRun runRecorded(const World& world, const std::string& name) {
  SimulateOptions opt;
  opt.threads = 1;
  opt.record = tempPath(name + ".jsonl");
  RecordedRun run;
  run.result = simulate(world, opt);
  run.recording = readRecording(opt.record);
  const RecordingCheck check = checkRecording(run.recording);
  EXPECT_TRUE(check.ok) << name << ": line " << check.line << ", t = " << check.t << ": " << check.violation;
  return run;
}

TEST(Simulator, SelfAssemblyCopiesStartWithRoomApart) {
  const RecordedRun run = runRecorded(parseWorld(kClusterWorld, "six-in-a-cluster.yaml"), "cluster");
  const SimResult& r = run.result;
  SCOPED_TRACE(resultToJson(r));
  ASSERT_TRUE(r.completed);
  ASSERT_TRUE(r.final_matches_goal.value_or(false));
  const planner::WorldState end = planner::worldFromScene(r.final_scene);
  const std::vector<int> comp_of = planner::componentOf(end);
  // The first dock of each copy: its passive module started the copy.
  std::map<int, std::string> seed_of;  // component -> module id
  for (const auto& e : run.recording.events)
    if (e.type == "dock") seed_of.emplace(comp_of[static_cast<size_t>(end.indexOf(e.passive))], e.passive);
  ASSERT_EQ(seed_of.size(), 2u);
  for (const auto& [comp, seed] : seed_of) {
    const Eigen::Vector2d p = end.modules[static_cast<size_t>(end.indexOf(seed))].T_world_module.translation().head<2>();
    for (int m = 0; m < end.size(); ++m) {
      if (comp_of[static_cast<size_t>(m)] == comp) continue;
      const double d = (end.modules[static_cast<size_t>(m)].T_world_module.translation().head<2>() - p).norm();
      EXPECT_GE(d, 0.35) << seed << " started a copy " << d << " m from " << end.modules[static_cast<size_t>(m)].id
                         << " of the other copy";
    }
  }
}

// The YAML lines of a chain's docks: each of prefix2..prefix<n> with its C0 on the previous module's C2,
// orientation 0.
std::string chainDocks(const std::string& prefix, int n) {
  std::string out;
  for (int i = 2; i <= n; ++i)
    out += "      - {active: " + prefix + std::to_string(i) + ", passive: " + prefix + std::to_string(i - 1) +
           ", face: C2, orientation: 0}\n";
  return out;
}

// A nine-module caterpillar walled in where it grows (a box right beyond its last module's C2) and one free
// module, asked for one ten-module caterpillar: no plan of a few docks finishes it (it needs 8 undocks and 9
// docks against a bound of 1), so the group finds none within its budgets; self-assembly then takes the
// walled-in assembly apart (the planner's plan to ten free modules) and builds the copy from the free
// modules elsewhere. Before, the run ended failed at its first planning.
std::string walledInWorld() {
  return R"(name: walled-in
floor: {size: [5, 3]}
assemblies:
  - assembly:
      name: chain9
      modules: [c1, c2, c3, c4, c5, c6, c7, c8, c9]
      connections:
)" + chainDocks("c", 9) +
         R"(    pose: {x: -1.0, y: 0.0, yaw: 0}
  - {assembly: {modules: [f1]}, pose: {x: 1.5, y: 1.0, yaw: 0.3}}
obstacles:
  - {name: wall, center: [-1.0, -0.97, 0.05], size: [0.4, 0.08, 0.1]}
simulation: {time_step: 0.01, seed: 3, duration: 1500, record_rate: 10}
goal:
  count: 1
  assembly:
    name: caterpillar10
    modules: [s1, s2, s3, s4, s5, s6, s7, s8, s9, s10]
    connections:
)" + chainDocks("s", 10);
}

TEST(Simulator, SelfAssemblyTakesAWalledInAssemblyApart) {
  const SimResult r = runRecorded(parseWorld(walledInWorld(), "walled-in.yaml"), "walled-in").result;
  SCOPED_TRACE(resultToJson(r));
  EXPECT_TRUE(r.completed);
  ASSERT_TRUE(r.final_matches_goal.value_or(false));
  EXPECT_EQ(r.undocks, 8);  // taken apart to the last dock
  EXPECT_GE(r.docks, 9);
}

TEST(Simulator, StopEndsTheRunWithAFinishedRecording) {
  const World world = faultsWorld();
  SimulateOptions opt;
  opt.planning.time_limit = 5;
  opt.stop = TerminationCondition::always();
  const std::string rec = tempPath("stopped.jsonl");
  opt.record = rec;
  const SimResult r = simulate(world, opt);
  EXPECT_EQ(r.status, "stopped");
  EXPECT_FALSE(r.completed);
  const Recording recording = readRecording(rec);  // not truncated: the end line is there
  EXPECT_EQ(recording.end.modules, world.scene.moduleCount());
}

TEST(Simulator, ResultJsonHasTheDocumentedKeys) {
  SimResult r;
  r.status = "completed";
  r.completed = true;
  const auto j = nlohmann::json::parse(resultToJson(r));
  for (const char* key : {"completed", "status", "reason", "sim_seconds", "wall_seconds", "modules", "docks", "undocks",
                          "dock_failures", "replans", "distance_m", "final_matches_goal", "physics", "seed"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j["final_matches_goal"].is_null());
}

}  // namespace
}  // namespace m2r::swarm
