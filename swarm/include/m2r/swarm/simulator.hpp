#pragma once
// The swarm simulator (docs/swarm.md): a world (world.hpp), its physics (physics.hpp), every module's sensors
// and controller, the coordinator executing a plan, the recording. `m2r simulate` is a thin layer over
// simulate().
//
// One step: sensors are read (each at its module-file rate) and controllers updated for every module with
// something to do, in parallel (each module has its own random stream, so the result is independent of the
// thread count), then the commands are applied in module order and the physics steps once, single-threaded. Latch strokes, joint motions and undocks run for their
// durations; dock and undock take effect in the physics at the end of the stroke.
#include <functional>
#include <optional>
#include <string>

#include "m2r/planner/plan.hpp"
#include "m2r/planner/sequence.hpp"
#include "m2r/swarm/physics.hpp"
#include "m2r/swarm/world.hpp"
#include "m2r/topology/termination.hpp"

namespace m2r::swarm {

struct SimProgress {
  double sim_seconds = 0;
  double wall_seconds = 0;
  double duration = 0;       ///< the run's limit, s
  int actions_done = 0;   ///< over every plan of the run (a re-plan adds its actions to the total)
  int actions_total = 0;
  int docks = 0;
  std::string planning;      ///< what is being planned now ("group 3 of 20"); empty while the simulation steps
};

struct SimulateOptions {
  PhysicsKind physics = PhysicsKind::Planar;
  std::optional<std::uint64_t> seed;   ///< overrides the world's simulation.seed
  std::optional<double> duration;      ///< overrides the world's simulation.duration, s
  int threads = 0;                     ///< 0: every CPU the process may use
  std::string record;                  ///< recording path ("" for none)
  /// What to do: a plan (executed from the world's scene, whose ids it must use) or a goal (planned here with
  /// `planning`, then executed); neither: the world's own goal, if any, else the world's behaviour only.
  std::optional<planner::Plan> plan;
  std::optional<GoalSpec> goal;
  planner::PlanRequest planning;       ///< for the plans made here and every re-plan
  int max_replans = 5;
  TerminationCondition stop;           ///< e.g. SIGINT: the run ends, recording finished, result partial
  std::function<void(const SimProgress&)> progress;  ///< called about once per wall second
  double progress_period = 1.0;
};

struct SimResult {
  bool completed = false;        ///< the plan (or goal) was carried out to its end
  std::string status;            ///< "completed", "failed", "timeout" (duration reached), "stopped", "no_goal"
  std::string reason;            ///< one sentence when not completed: what could not be done
  double sim_seconds = 0;
  double wall_seconds = 0;
  int modules = 0;               ///< at the end (always equal to the start's: count in = count out)
  int docks = 0;                 ///< locks that held
  int undocks = 0;
  int dock_failures = 0;         ///< latch strokes that failed
  int replans = 0;
  double distance_m = 0;         ///< driven by all modules together
  std::optional<bool> final_matches_goal;  ///< by canonical form; empty without a goal
  planner::Scene final_scene;    ///< the world as it ends (sceneFromWorld)
  std::string physics;
  std::uint64_t seed = 0;
};

SimResult simulate(const World& world, const SimulateOptions& options = {});

/// The result as the one-line JSON `m2r simulate --json` prints: completed, status, reason, sim_seconds,
/// wall_seconds, modules, docks, undocks, dock_failures, replans, distance_m, final_matches_goal, physics,
/// seed.
std::string resultToJson(const SimResult& result);

}  // namespace m2r::swarm
