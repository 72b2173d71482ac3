// World files (swarm/include/m2r/swarm/world.hpp, docs/world-format.md): the shipped examples, the round trip
// through worldToYaml, every kind of bad input with its file and line, seeded byte mutations, and
// randomWorld (no overlaps by brute force and by FCL, deterministic per seed, the caterpillar goal).
#include <gtest/gtest.h>

#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>

#include "../support/temp_dir_test.hpp"
#include "../support/mutate_text.hpp"
#include "m2r/planner/builtin_spec.hpp"
#include "m2r/planner/world_collision.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/swarm/recording.hpp"
#include "m2r/swarm/world.hpp"

namespace m2r::swarm {
namespace {

namespace fs = std::filesystem;

class WorldFiles : public test::TempDirTest {};

std::string example(const std::string& name) { return std::string(M2R_SOURCE_DIR) + "/examples/" + name; }

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Everything of a world that the file holds, as text: two worlds are the same when these are equal.
std::string describe(const World& w) {
  std::string s = planner::sceneToYaml(w.scene);
  s += "time_step " + std::to_string(w.simulation.time_step) + " seed " + std::to_string(w.simulation.seed) +
       " duration " + std::to_string(w.simulation.duration) + " rate " + std::to_string(w.simulation.record_rate) +
       " behaviour " + toString(w.simulation.behaviour) + "\n";
  for (const auto& v : {w.noise.ultrasonic, w.noise.infrared_bearing, w.noise.infrared_intensity})
    s += v ? std::to_string(*v) + " " : std::string("unset ");
  s += "\nfaults " + std::to_string(w.faults.dock_failure) + " " + std::to_string(w.faults.sensor_dropout) + "\n";
  for (const auto& d : w.faults.deaths) s += d.module + "@" + std::to_string(d.time) + "\n";
  s += "goal " + std::to_string(static_cast<int>(w.goal.kind)) + "\n";
  if (w.goal.kind == GoalSpec::Kind::Scene) s += planner::sceneToYaml(w.goal.scene);
  if (w.goal.kind == GoalSpec::Kind::Copies) s += assemblyToYaml(w.goal.assembly) + std::to_string(w.goal.count);
  return s;
}

TEST(World, ShippedExamplesLoad) {
  const World six = loadWorld(example("worlds/six-free.yaml"));
  EXPECT_EQ(six.scene.moduleCount(), 6);
  EXPECT_DOUBLE_EQ(six.simulation.time_step, 0.01);
  EXPECT_EQ(six.simulation.seed, 7u);
  EXPECT_DOUBLE_EQ(six.simulation.duration, 600);
  EXPECT_DOUBLE_EQ(six.simulation.record_rate, 10);
  EXPECT_EQ(six.simulation.behaviour, Behaviour::Idle);
  ASSERT_TRUE(six.noise.ultrasonic.has_value());
  EXPECT_DOUBLE_EQ(*six.noise.ultrasonic, 0.003);
  ASSERT_EQ(six.goal.kind, GoalSpec::Kind::Scene);
  EXPECT_EQ(six.goal.scene.moduleCount(), 6);
  EXPECT_EQ(six.goal.scene.assemblies.size(), 1u);  // the caterpillar: one chain
  EXPECT_EQ(six.goal.scene.assemblies[0].assembly.connections.size(), 5u);

  const World faults = loadWorld(example("worlds/faults.yaml"));
  EXPECT_EQ(faults.scene.moduleCount(), 8);
  EXPECT_EQ(faults.scene.obstacles.size(), 1u);
  EXPECT_EQ(faults.simulation.behaviour, Behaviour::Wander);
  EXPECT_DOUBLE_EQ(faults.faults.dock_failure, 0.1);
  EXPECT_DOUBLE_EQ(faults.faults.sensor_dropout, 0.02);
  ASSERT_EQ(faults.faults.deaths.size(), 2u);
  EXPECT_EQ(faults.faults.deaths[1].module, "w6");
  EXPECT_DOUBLE_EQ(faults.faults.deaths[1].time, 45.5);
  EXPECT_GT(faults.faults.deaths[1].line, faults.faults.deaths[0].line);
  EXPECT_FALSE(faults.noise.ultrasonic.has_value());
  ASSERT_EQ(faults.goal.kind, GoalSpec::Kind::Copies);
  EXPECT_EQ(faults.goal.count, 2);
  EXPECT_EQ(faults.goal.assembly.size(), 3);
  EXPECT_TRUE(isWorldText(readFile(example("worlds/faults.yaml"))));
  EXPECT_FALSE(isWorldText(readFile(example("scenes/six-free.yaml"))));
  EXPECT_FALSE(isWorldText(readFile(example("assemblies/snake.yaml"))));
}

TEST_F(WorldFiles, DefaultsAndGoalForms) {
  const std::string base = "assemblies:\n  - {assembly: {modules: [a]}, pose: {x: 0, y: 0}}\n"
                           "  - {assembly: {modules: [b]}, pose: {x: 0.3, y: 0}}\n";
  const World w = parseWorld(base + "simulation: {}\n", (dir_ / "w.yaml").string());
  EXPECT_EQ(w.simulation.time_step, SimSettings{}.time_step);
  EXPECT_EQ(w.simulation.seed, SimSettings{}.seed);
  EXPECT_EQ(w.goal.kind, GoalSpec::Kind::None);
  // Copies without a count: as many as the modules allow.
  write("pair.yaml", "modules: [p1, p2]\nconnections:\n  - {active: p2, passive: p1, face: C2, orientation: 0}\n");
  const World c = parseWorld(base + "goal: {assembly: pair.yaml}\n", (dir_ / "w.yaml").string());
  EXPECT_EQ(c.goal.kind, GoalSpec::Kind::Copies);
  EXPECT_EQ(c.goal.count, 1);
  EXPECT_EQ(c.goal.source, (dir_ / "pair.yaml").string());
  // An assembly file as the goal scene; an inline scene, block and flow.
  const World f = parseWorld(base + "goal: pair.yaml\n", (dir_ / "w.yaml").string());
  ASSERT_EQ(f.goal.kind, GoalSpec::Kind::Scene);
  EXPECT_EQ(f.goal.scene.assemblies[0].assembly.connections.size(), 1u);
  const World b = parseWorld(base + "goal:\n  assemblies:\n    - assembly: {modules: [x, y], connections: "
                                    "[{active: y, passive: x, face: C2, orientation: 0}]}\n",
                             (dir_ / "w.yaml").string());
  ASSERT_EQ(b.goal.kind, GoalSpec::Kind::Scene);
  EXPECT_EQ(b.goal.scene.moduleCount(), 2);
  const World fl = parseWorld("{\"assemblies\": [{\"assembly\": {\"modules\": [\"a\"]}}, {\"assembly\": {\"modules\": "
                              "[\"b\"]}, \"pose\": {\"x\": 0.3}}], \"goal\": {\"assemblies\": [{\"assembly\": "
                              "{\"modules\": [\"u\"]}}, {\"assembly\": {\"modules\": [\"v\"]}, \"pose\": {\"x\": 0.5}}]}, "
                              "\"simulation\": {\"seed\": 9}}",
                              (dir_ / "w.json").string());
  EXPECT_EQ(fl.goal.scene.moduleCount(), 2);
  EXPECT_EQ(fl.simulation.seed, 9u);
  // Spellings the reader must not miss (it reads the world's sections apart from the scene's): a quoted key,
  // an indented document, a flow mapping continued at column 0, an alias of an anchor in the scene part, a
  // complex key.
  const std::string path = (dir_ / "w.yaml").string();
  EXPECT_EQ(parseWorld(base + "\"simulation\": {seed: 5}\n", path).simulation.seed, 5u);
  EXPECT_EQ(parseWorld("  assemblies:\n    - {assembly: {modules: [a]}}\n  simulation: {seed: 6}\n", path).simulation.seed, 6u);
  EXPECT_EQ(parseWorld(base + "simulation: {seed: 7,\nduration: 5}\n", path).simulation.duration, 5.0);
  EXPECT_EQ(parseWorld("assemblies:\n  - {assembly: {modules: [a]}, pose: {x: &px 0.5}}\n"
                       "faults: {deaths: [{module: a, time: *px}]}\n", path).faults.deaths.at(0).time, 0.5);
  EXPECT_EQ(parseWorld(base + "? simulation\n: {seed: 8}\n", path).simulation.seed, 8u);
  EXPECT_EQ(parseWorld(base + "# a comment\nsimulation:   # another\n  seed: 10\n", path).simulation.seed, 10u);
  // The line of a problem in a later section, after a long scene part, is the file's.
  try {
    parseWorld(base + "simulation: {seed: 2}\nnoise:\n  ultrasonic: -3\n", path);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 6) << e.what();
  }
}

TEST_F(WorldFiles, TheModuleFileTextTravelsWithTheWorldIntoItsRecording) {
  const std::string text = "# my module\n" + defaultModuleYaml();
  write("my-module.yaml", text);
  const std::string scene = "assemblies:\n  - {assembly: {modules: [a]}}\n";
  const World w = parseWorld("module: my-module.yaml\n" + scene + "simulation: {seed: 4}\n", (dir_ / "w.yaml").string());
  EXPECT_EQ(w.module_yaml, text);
  EXPECT_EQ(parseWorld(scene + "simulation: {}\n", (dir_ / "w.yaml").string()).module_yaml, "");  // the built-in type
  planner::SceneLoadOptions given;
  given.default_spec = w.scene.spec;
  EXPECT_EQ(parseWorld(scene + "simulation: {}\n", (dir_ / "w.yaml").string(), given).module_yaml, "");
  // The run's recording carries the text the world was read with, though the file has changed since.
  write("my-module.yaml", "name: not the module of the run\n");
  RecordingHeader h;
  h.physics = "planar";
  h.seed = w.simulation.seed;
  h.time_step = 0.01;
  h.record_period = 0.1;
  h.modules = {"a"};
  h.scene = w.scene;
  h.module_yaml = w.module_yaml;
  const std::string rec = (dir_ / "run.jsonl").string();
  {
    RecordingWriter writer(rec, h);
    writer.frame(0, {planner::worldFromScene(w.scene).modules[0].T_world_module}, {0.0});
    writer.finish(0, R"({"modules":1})");
  }
  fs::remove(dir_ / "my-module.yaml");
  const Recording r = readRecording(rec);
  EXPECT_EQ(r.header.module_yaml, text);
  EXPECT_EQ(r.header.scene.spec->name, defaultModuleSpec().name);
}

TEST(World, TheBuiltinModuleTypeIsOneObjectEverywhere) {
  // planner::builtinSpecPtr() is the one shared pointer to defaultModuleSpec(): the scene reader, randomWorld
  // and the recording reader all hand it out, so their scenes compare equal module type by pointer.
  EXPECT_EQ(planner::builtinSpecPtr().get(), &defaultModuleSpec());
  EXPECT_EQ(planner::parseScene("assemblies:\n  - {assembly: {modules: [a]}}\n", "s.yaml").spec.get(), &defaultModuleSpec());
  RandomWorldOptions o;
  o.modules = 3;
  o.group = 0;
  const World w = randomWorld(o);
  EXPECT_EQ(w.scene.spec.get(), &defaultModuleSpec());
  EXPECT_EQ(w.module_yaml, "");
}

TEST(World, RoundTripThroughYaml) {
  RandomWorldOptions ro;
  ro.modules = 23;
  ro.seed = 11;
  ro.group = 4;
  ro.behaviour = Behaviour::Wander;
  std::vector<World> worlds = {loadWorld(example("worlds/six-free.yaml")), loadWorld(example("worlds/faults.yaml")),
                               randomWorld(ro)};
  worlds.back().simulation.seed = 18446744073709551615ull;  // the largest seed survives
  worlds.back().noise.infrared_bearing = 0.1 / 3;
  worlds.back().faults.deaths.push_back({"m7", 1.0 / 7, 0});
  worlds.back().faults.deaths.push_back({"m1", 0, 0});
  for (const World& w : worlds) {
    const std::string text = worldToYaml(w);
    const World back = parseWorld(text, example("worlds/round-trip.yaml"));
    EXPECT_EQ(describe(back), describe(w)) << text;
    EXPECT_EQ(worldToYaml(back), text);
  }
}

struct BadCase {
  std::string name;
  std::string text;  ///< appended to the two-module scene of lines 1-3
  int line;          ///< expected line in the world file
  std::string fragment;
};

TEST_F(WorldFiles, BadInputNamesFileLineAndValue) {
  write("pair.yaml", "modules: [p1, p2]\nconnections:\n  - {active: p2, passive: p1, face: C2, orientation: 0}\n");
  write("broken.yaml", "modules: [b1, b2]\nconnections:\n  - {active: b2, passive: b1, face: C9, orientation: 0}\n");
  write("trio.yaml", "assemblies:\n  - {assembly: {modules: [t1]}}\n  - {assembly: {modules: [t2]}, pose: {x: 0.3}}\n"
                     "  - {assembly: {modules: [t3]}, pose: {x: 0.6}}\n");
  const std::string base = "assemblies:\n  - {assembly: {modules: [a]}, pose: {x: 0, y: 0}}\n"
                           "  - {assembly: {modules: [b]}, pose: {x: 0.3, y: 0}}\n";
  const std::vector<BadCase> cases = {
      {"unknown top key", "colour: red\n", 4, "unknown key 'colour'"},
      {"unknown simulation key", "simulation: {step: 1}\n", 4, "simulation: unknown key 'step'"},
      {"time step zero", "simulation:\n  time_step: 0\n", 5, "simulation.time_step: expected a number in (0, 0.1], got '0'"},
      {"time step too long", "simulation: {time_step: 0.5}\n", 4, "got '0.5'"},
      {"time step nan", "simulation: {time_step: .nan}\n", 4, "simulation.time_step: expected a finite number, got '.nan'"},
      {"time step a list", "simulation: {time_step: [1]}\n", 4, "simulation.time_step: expected a number, got a list"},
      {"record rate zero", "simulation: {record_rate: 0}\n", 4, "simulation.record_rate: expected a number in (0, 1000]"},
      {"record rate too high", "simulation: {record_rate: 1e4}\n", 4, "got '1e4'"},
      {"duration too long", "simulation:\n  seed: 3\n  duration: 2e7\n", 6, "simulation.duration: expected a number in (0, 1e+07]"},
      {"duration infinite", "simulation: {duration: .inf}\n", 4, "simulation.duration: expected a finite number"},
      {"negative seed", "simulation: {seed: -1}\n", 4, "simulation.seed: expected an integer in [0, 2^64), got '-1'"},
      {"fractional seed", "simulation: {seed: 1.5}\n", 4, "simulation.seed: expected an integer"},
      {"seed overflow", "simulation: {seed: 18446744073709551616}\n", 4, "got '18446744073709551616'"},
      {"unknown behaviour", "simulation: {behaviour: fly}\n", 4, "simulation.behaviour: expected idle or wander, got 'fly'"},
      {"negative noise", "noise:\n  ultrasonic: -1\n", 5, "noise.ultrasonic: expected a number >= 0, got '-1'"},
      {"unknown noise key", "noise: {sonar: 1}\n", 4, "noise: unknown key 'sonar'"},
      {"dock failure over 1", "faults: {dock_failure: 1.5}\n", 4, "faults.dock_failure: expected a number in [0, 1], got '1.5'"},
      {"negative dropout", "faults: {sensor_dropout: -0.1}\n", 4, "faults.sensor_dropout: expected a number in [0, 1]"},
      {"death of an unknown module", "faults:\n  deaths:\n    - {module: m9, time: 3}\n", 6,
       "faults.deaths[0].module: unknown module id 'm9'"},
      {"two deaths of one module", "faults:\n  deaths:\n    - {module: a, time: 3}\n    - {module: a, time: 4}\n", 7,
       "module 'a' already dies (line 6)"},
      {"negative death time", "faults: {deaths: [{module: b, time: -2}]}\n", 4, "faults.deaths[0].time: expected a number in [0, 1e+07]"},
      {"death without time", "faults:\n  deaths:\n    - {module: b}\n", 6, "faults.deaths[0]: missing key 'time'"},
      {"deaths not a list", "faults: {deaths: 3}\n", 4, "faults.deaths: expected a list"},
      {"unknown death key", "faults: {deaths: [{module: b, time: 1, when: 2}]}\n", 4, "unknown key 'when'"},
      {"missing goal file", "goal: nowhere.yaml\n", 4, "goal: "},
      {"goal a list", "goal: [1, 2]\n", 4, "goal: expected a scene or assembly file"},
      {"goal of another size", "goal: trio.yaml\n", 4, "goal: the goal has 3 modules, the world's scene 2"},
      {"too many copies", "goal: {assembly: pair.yaml, count: 2}\n", 4, "goal.count: 2 copies of the 2-module assembly"},
      {"zero copies", "goal:\n  assembly: pair.yaml\n  count: 0\n", 6, "goal.count: expected an integer >= 1, got '0'"},
      {"copies bad file", "goal: {assembly: broken.yaml}\n", 4, "goal.assembly: "},
      {"copies unknown key", "goal: {assembly: pair.yaml, number: 1}\n", 4, "goal: unknown key 'number'"},
      {"inline goal scene: a bad key on its own line",
       "goal:\n  assemblies:\n    - assembly: {modules: [x]}\n      place: {x: 1}\n    - {assembly: {modules: [y]}}\n", 7,
       "assemblies[0]: unknown key 'place'"},
      {"inline goal scene: modules intersecting",
       "goal:\n  assemblies:\n    - {assembly: {modules: [x]}}\n    - {assembly: {modules: [y]}, pose: {x: 0.05}}\n", 7,
       "intersects"},
      {"inline copies assembly: a bad face",
       "goal:\n  count: 1\n  assembly:\n    modules: [x, y]\n    connections:\n      - {active: y, passive: x, face: C7, "
       "orientation: 0}\n",
       9, "C7"},
      {"a scene error still names its line", "", 0, ""},  // replaced below
  };
  for (const BadCase& c : cases) {
    std::string text = base + c.text;
    int line = c.line;
    std::string fragment = c.fragment;
    if (c.name == "a scene error still names its line") {
      text = "simulation: {seed: 2}\n" + base + "  - {assembly: {modules: [c]}, pose: {x: 0.31, y: 0}}\n";
      line = 5;
      fragment = "assemblies[2] ('c') intersects assemblies[1] ('b')";
    }
    const std::string path = (dir_ / "world.yaml").string();
    try {
      parseWorld(text, path);
      ADD_FAILURE() << c.name << ": accepted\n" << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path) << c.name << ": " << e.what();
      EXPECT_EQ(e.line(), line) << c.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << c.name << ": " << e.what();
    }
  }
}

TEST(World, MutatedWorldsAreValidOrInputErrors) {
  // Seeded byte mutations of the shipped worlds either load or raise InputError naming the world file (or, for
  // the goal, the world file with the goal file inside the message); nothing else escapes.
  const std::vector<std::string> texts = {readFile(example("worlds/six-free.yaml")), readFile(example("worlds/faults.yaml"))};
  const std::string source = example("worlds/fuzz-input.yaml");
  test::expectMutationsLoadOrRefuse(texts, "{}[]:,-#'\" \n0123456789.eE+xyzabcw_", source, 4242, 1200,
                                    [&](const std::string& t) { return parseWorld(t, source).scene.moduleCount(); });
}

// Brute force: every pair of modules, every pair of their (margin-shrunk) boxes, FCL narrow phase.
int bruteForceOverlaps(const planner::WorldState& world) {
  const ModuleSpec& spec = *world.spec;
  struct B {
    std::shared_ptr<fcl::Boxd> shape;
    Eigen::Vector3d center;
  };
  std::vector<B> boxes;
  for (int f = 0; f < 2; ++f)
    for (const Box& b : spec.frames[static_cast<size_t>(f)].boxes) {
      const Eigen::Vector3d s = (b.size.array() - 2 * spec.collision_margin).matrix();
      boxes.push_back({std::make_shared<fcl::Boxd>(s.x(), s.y(), s.z()), b.center});
    }
  int overlaps = 0;
  for (int i = 0; i < world.size(); ++i)
    for (int j = i + 1; j < world.size(); ++j)
      for (const B& bi : boxes)
        for (const B& bj : boxes) {
          const Eigen::Isometry3d& Ti = world.modules[static_cast<size_t>(i)].T_world_module;
          const Eigen::Isometry3d& Tj = world.modules[static_cast<size_t>(j)].T_world_module;
          fcl::CollisionObjectd oi(bi.shape, Ti.linear(), Ti * bi.center);
          fcl::CollisionObjectd oj(bj.shape, Tj.linear(), Tj * bj.center);
          fcl::CollisionRequestd req;
          fcl::CollisionResultd res;
          if (fcl::collide(&oi, &oj, req, res) > 0) ++overlaps;
        }
  return overlaps;
}

TEST(World, RandomWorldHasNoOverlapsByBruteForce) {
  for (std::uint64_t seed : {1ull, 2ull, 99ull}) {
    for (double density : {4.0, 30.0}) {
      RandomWorldOptions o;
      o.modules = 60;
      o.seed = seed;
      o.density = density;
      const World w = randomWorld(o);
      const planner::WorldState world = planner::worldFromScene(w.scene);
      ASSERT_EQ(world.size(), 60);
      EXPECT_EQ(bruteForceOverlaps(world), 0) << "seed " << seed << " density " << density;
      EXPECT_NEAR(w.scene.floor.size_x * w.scene.floor.size_y, 60 / density, 0.01) << "seed " << seed;
      for (int i = 0; i < world.size(); ++i) {
        EXPECT_EQ(world.modules[static_cast<size_t>(i)].id, "m" + std::to_string(i + 1));
        EXPECT_NEAR(world.modules[static_cast<size_t>(i)].T_world_module.linear()(2, 2), 1.0, 1e-12);  // upright
      }
    }
  }
}

TEST(World, RandomWorldIsDeterministicAndLargeOnesDoNotOverlap) {
  RandomWorldOptions o;
  o.modules = 30000;
  o.seed = 5;
  const auto t0 = std::chrono::steady_clock::now();
  const World a = randomWorld(o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("randomWorld(30000): %.3f s (placement and the scene's validation)\n", seconds);
  EXPECT_LT(seconds, 30.0);
  // FCL broadphase over the whole world: no two modules, nothing outside the floor.
  const planner::WorldState world = planner::worldFromScene(a.scene);
  planner::WorldCollisionChecker checker(*world.spec, world.floor, world.obstacles);
  const planner::WorldCollisionResult r = checker.check(world);
  EXPECT_FALSE(r.collision) << r.what;
  ASSERT_EQ(a.goal.kind, GoalSpec::Kind::Copies);
  EXPECT_EQ(a.goal.count, 6000);
  // Same seed: the same world; another seed: another one.
  o.modules = 200;
  const std::string first = worldToYaml(randomWorld(o));
  EXPECT_EQ(worldToYaml(randomWorld(o)), first);
  o.seed = 6;
  EXPECT_NE(worldToYaml(randomWorld(o)), first);
}

TEST(World, RandomWorldGoalIsAStraightCaterpillar) {
  RandomWorldOptions o;
  o.modules = 17;
  o.group = 6;
  const World w = randomWorld(o);
  ASSERT_EQ(w.goal.kind, GoalSpec::Kind::Copies);
  EXPECT_EQ(w.goal.count, 2);
  // The same assembly as examples/scenes/caterpillar.yaml (six modules, each C0 on the previous C2, N = 0).
  const Assembly snake = planner::loadScene(example("scenes/caterpillar.yaml")).assemblies.at(0).assembly;
  ASSERT_EQ(w.goal.assembly.size(), snake.size());
  ASSERT_EQ(w.goal.assembly.connections.size(), snake.connections.size());
  for (size_t k = 0; k < snake.connections.size(); ++k) {
    EXPECT_EQ(w.goal.assembly.connections[k].active, snake.connections[k].active);
    EXPECT_EQ(w.goal.assembly.connections[k].passive, snake.connections[k].passive);
    EXPECT_EQ(w.goal.assembly.connections[k].face, snake.connections[k].face);
    EXPECT_EQ(w.goal.assembly.connections[k].orientation, snake.connections[k].orientation);
  }
  o.group = 0;
  EXPECT_EQ(randomWorld(o).goal.kind, GoalSpec::Kind::None);
}

// With a goal, the world allows 400 simulated seconds per metre of the floor's side (at least the default,
// at most what a world file may say); without one, the default. The floor's side is sqrt(N / density)
// rounded up to the millimetre: 1 000 modules at 4 per m^2, 15.812 m, 6 325 s; 60, 3.873 m, 1 550 s; a
// density of 1e-6, a 31.6 km floor, the file limit.
TEST(World, RandomWorldDurationFitsItsGoal) {
  RandomWorldOptions o;
  o.modules = 1000;
  o.group = 10;
  EXPECT_DOUBLE_EQ(randomWorld(o).simulation.duration, 6325);
  o.modules = 60;
  o.group = 3;
  EXPECT_DOUBLE_EQ(randomWorld(o).simulation.duration, 1550);
  o.modules = 4;
  o.group = 2;
  EXPECT_DOUBLE_EQ(randomWorld(o).simulation.duration, SimSettings{}.duration);  // 1 m floor: the default
  o.group = 0;
  o.modules = 1000;
  EXPECT_DOUBLE_EQ(randomWorld(o).simulation.duration, SimSettings{}.duration);
  o.group = 10;
  o.density = 1e-6;
  EXPECT_DOUBLE_EQ(randomWorld(o).simulation.duration, kMaxSimDuration);
}

TEST(World, RandomWorldRefusesBadOptions) {
  RandomWorldOptions o;
  o.modules = 0;
  EXPECT_THROW(randomWorld(o), InputError);
  o.modules = 10;
  o.density = std::nan("");
  EXPECT_THROW(randomWorld(o), InputError);
  o.density = 1000;  // modules would overlap
  try {
    randomWorld(o);
    ADD_FAILURE() << "density 1000 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--density"), std::string::npos) << e.what();
  }
  o.density = 4;
  o.group = 11;
  EXPECT_THROW(randomWorld(o), InputError);
}

}  // namespace
}  // namespace m2r::swarm
