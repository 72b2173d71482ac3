#pragma once
// A world for the swarm simulator (docs/world-format.md): a scene in the planner's schema (floor, obstacles,
// assemblies; planner/scene.hpp) plus the simulation settings, sensor noise, faults and an optional goal.
//
//   floor: {size: [4, 4]}            # the scene's keys, as in docs/scene-format.md
//   assemblies: [...]
//   simulation: {time_step: 0.01, seed: 7, duration: 600, record_rate: 10, behaviour: idle}
//   noise: {ultrasonic: 0.003, infrared_bearing: 0.01, infrared_intensity: 0.02}
//   faults: {dock_failure: 0.1, sensor_dropout: 0.01, deaths: [{module: m3, time: 20}]}
//   goal: goal.yaml                  # a scene or assembly file, relative to this file; or inline
//   goal: {assembly: snake.yaml, count: 10}   # self-assembly: as many copies as modules allow
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "m2r/planner/scene.hpp"

namespace m2r::swarm {

/// What a free module with no task does.
enum class Behaviour {
  Idle,    ///< stands still
  Wander,  ///< drives straight and turns away from what its ultrasonic sensor sees (obstacle avoidance)
};
const char* toString(Behaviour behaviour);

/// The longest run a world file or `m2r simulate --duration` may ask for, s (about 116 days simulated).
inline constexpr double kMaxSimDuration = 1e7;

struct SimSettings {
  double time_step = 0.01;     ///< s per physics step
  std::uint64_t seed = 1;      ///< every random stream of the run derives from it
  double duration = 600;       ///< s of simulated time at most
  double record_rate = 10;     ///< Hz: recorded frames per simulated second
  Behaviour behaviour = Behaviour::Idle;
};

/// Sensor noise; an unset value keeps the module file's default (SensorSpec).
struct NoiseSettings {
  std::optional<double> ultrasonic;          ///< m
  std::optional<double> infrared_bearing;    ///< rad
  std::optional<double> infrared_intensity;  ///< relative
};

struct ModuleDeath {
  std::string module;  ///< id
  double time = 0;     ///< s: the module stops for good (its wheels, motor and latch)
  int line = 0;
};

struct FaultSettings {
  double dock_failure = 0;    ///< probability that a latch stroke fails although aligned
  double sensor_dropout = 0;  ///< probability that one sensor reading is lost
  std::vector<ModuleDeath> deaths;
};

/// The goal of a run.
struct GoalSpec {
  enum class Kind {
    None,    ///< no goal (e.g. modules wandering)
    Scene,   ///< a configuration: `scene` (compared by canonical form, not pose)
    Copies,  ///< self-assembly: `count` copies of `assembly`, any module anywhere (the rest stay free)
  };
  Kind kind = Kind::None;
  planner::Scene scene;   ///< Kind::Scene
  Assembly assembly;      ///< Kind::Copies
  int count = 0;          ///< Kind::Copies
  std::string source;     ///< the file it came from, or the world file for an inline goal
  int line = 0;
};

struct World {
  std::string source;     ///< the world file, "" when built in code
  planner::Scene scene;   ///< validated (planner::finalizeScene)
  SimSettings simulation;
  NoiseSettings noise;
  FaultSettings faults;
  GoalSpec goal;
  /// The text of the module file the scene names (`module:`), read with the world; empty for the built-in
  /// module type and for a spec given as SceneLoadOptions::default_spec (its caller holds the text). It is
  /// what a recording of the run carries (RecordingHeader::module_yaml).
  std::string module_yaml;
};

/// Reads and validates a world file (YAML or JSON). Throws InputError naming the file, line and value:
/// unknown keys, non-positive time step or rate, a duration over 1e7 s, probabilities outside [0, 1], a death
/// of an unknown module, a goal that is not a scene or an assembly, plus everything loadScene refuses.
World loadWorld(const std::string& path, const planner::SceneLoadOptions& options = {});
World parseWorld(const std::string& text, const std::string& source, const planner::SceneLoadOptions& options = {});

/// True when the YAML/JSON text is a world: a scene (planner::isSceneText) with at least one of the keys
/// `simulation`, `noise`, `faults` or `goal` (`m2r validate` tells worlds from scenes with it).
bool isWorldText(const std::string& text);

/// The world in the file schema (reads back with parseWorld to the same world; an external goal file is
/// written inline).
std::string worldToYaml(const World& world);

/// `m2r world --random N`: N free modules scattered on a square floor with random positions and yaws
/// (no overlaps, `density` modules per m^2), and a goal of N / group caterpillars of `group` modules
/// (copies; straight chains of upright modules, each C0 on the previous module's C2 with N = 0).
struct RandomWorldOptions {
  int modules = 10;
  std::uint64_t seed = 1;
  double density = 4.0;  ///< modules per m^2 of floor
  int group = 5;         ///< modules per caterpillar of the goal (0: no goal)
  Behaviour behaviour = Behaviour::Idle;
};
World randomWorld(const RandomWorldOptions& options);

}  // namespace m2r::swarm
