// m2r simulate WORLD [--plan PLAN.json | --goal GOAL]: runs the swarm simulator (swarm/simulator.hpp,
// docs/swarm.md "m2r simulate"). Exit 0 when the run ends, whether it completed or not (the summary says);
// 2 on bad input (files, flags, a plan whose start modules are not the world's); 1 on an internal error.
// SIGINT or SIGTERM stop the run cleanly: the recording is finished and the partial result printed.
#include <unistd.h>

#include <atomic>
#include <optional>
#include <csignal>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli_common.hpp"
#include "m2r/swarm/simulator.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

namespace {

std::atomic<bool> g_simulate_stop{false};
extern "C" void onSimulateInterrupt(int) { g_simulate_stop.store(true); }

struct SimulateArgs {
  std::string world, plan, goal, physics = "planar", record, final_out;
  std::optional<std::uint64_t> seed;  // checked by seedNumber()
  double duration = 0;
  double time_limit = 10;
  int threads = 0;
  int max_replans = 5;
  bool json = false;
  bool no_progress = false;
};

int runSimulate(const SimulateArgs& args) {
  if (!args.record.empty()) checkOutputPath(args.record, "--record");
  if (!args.final_out.empty()) checkOutputPath(args.final_out, "--final");
  if (!args.plan.empty() && !args.goal.empty()) throw InputError("--plan and --goal: give one of them, not both");
  swarm::SimulateOptions opt;
  try {
    opt.physics = swarm::parsePhysicsKind(args.physics);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--physics: ") + e.what());
  }
  const swarm::World world = swarm::loadWorld(args.world);
  opt.seed = args.seed;
  if (args.duration > 0) opt.duration = args.duration;
  opt.threads = args.threads;
  opt.record = args.record;
  opt.max_replans = args.max_replans;
  opt.planning.seed = opt.seed.value_or(world.simulation.seed);
  opt.planning.time_limit = args.time_limit;
  if (!args.plan.empty()) opt.plan = planner::loadPlan(args.plan);
  if (!args.goal.empty()) {
    planner::SceneLoadOptions so;
    so.default_spec = world.scene.spec;
    swarm::GoalSpec g;
    g.kind = swarm::GoalSpec::Kind::Scene;
    g.scene = planner::loadSceneOrAssembly(args.goal, so);
    g.source = args.goal;
    opt.goal = g;
  }
  std::signal(SIGINT, onSimulateInterrupt);
  std::signal(SIGTERM, onSimulateInterrupt);
  opt.stop = TerminationCondition::whenSet(g_simulate_stop);
  const bool tty = !args.no_progress && ::isatty(STDERR_FILENO);
  bool shown = false;
  if (tty) {
    opt.progress = [&shown](const swarm::SimProgress& p) {
      std::ostringstream os;
      os << "\rm2r simulate: t = " << std::fixed << std::setprecision(1) << p.sim_seconds << " / " << p.duration
         << " s sim, " << p.wall_seconds << " s wall (" << std::setprecision(1)
         << (p.wall_seconds > 0 ? p.sim_seconds / p.wall_seconds : 0.0) << "x)";
      if (p.actions_total > 0) os << ", actions " << p.actions_done << "/" << p.actions_total;
      os << ", docks " << p.docks;
      if (!p.planning.empty()) os << ", planning " << p.planning;
      os << "\033[K";  // erase what a longer line left
      std::cerr << os.str() << std::flush;
      shown = true;
    };
  }
  const swarm::SimResult r = swarm::simulate(world, opt);
  if (shown) std::cerr << "\n";
  if (!args.final_out.empty()) writeFileAtomic(args.final_out, planner::sceneToYaml(r.final_scene));
  if (args.json) {
    std::cout << swarm::resultToJson(r) << "\n";
    return 0;
  }
  std::cout << args.world << ": " << r.status;
  if (!r.reason.empty()) std::cout << ": " << r.reason;
  std::cout << "\n  " << formatNumber(r.sim_seconds, 4) << " s simulated in " << formatNumber(r.wall_seconds, 4)
            << " s (" << r.physics << " physics, seed " << r.seed << "), " << r.modules << " modules, " << r.docks
            << " docks, " << r.undocks << " undocks, " << r.dock_failures << " failed locks, " << r.replans
            << " re-plans, " << formatNumber(r.distance_m, 4) << " m driven\n";
  if (r.final_matches_goal)
    std::cout << "  final configuration " << (*r.final_matches_goal ? "matches" : "does not match") << " the goal\n";
  if (!args.record.empty()) std::cout << "recording: " << args.record << "\n";
  if (!args.final_out.empty()) std::cout << "final scene: " << args.final_out << "\n";
  return 0;
}

}  // namespace

void addSimulateCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("simulate", "Run the swarm simulator on a world (docs/swarm.md): a plan, a goal or free behaviour");
  auto args = std::make_shared<SimulateArgs>();
  sub->add_option("WORLD", args->world, "The world file (docs/world-format.md)")->required();
  sub->add_option("--plan", args->plan, "Execute this plan (PLAN.json from m2r plan; its start modules must be the world's)")
      ->check(nonEmptyText());
  sub->add_option("--goal", args->goal, "Plan towards this goal (a scene or assembly file), then execute it")
      ->check(nonEmptyText());
  sub->add_option("--physics", args->physics, "planar (default, Box2D) or mujoco")->check(nonEmptyText());
  sub->add_option("--seed", args->seed, "Seed of the run (default: the world's simulation.seed)")->check(seedNumber());
  sub->add_option("--duration", args->duration, "Simulated seconds at most (default: the world's simulation.duration)")
      ->check(positiveFiniteNumber())
      ->check(numberInRange(0, swarm::kMaxSimDuration));
  sub->add_option("--record", args->record, "Write the recording here (JSON Lines, docs/recording-format.md)")
      ->check(nonEmptyText());
  sub->add_option("--threads", args->threads, "Threads for the sensors and controllers (default 0: every CPU)")
      ->check(CLI::Range(0, 1024));
  sub->add_option("--final", args->final_out, "Write the final scene here (YAML, readable by m2r validate)")
      ->check(nonEmptyText());
  sub->add_option("--time-limit", args->time_limit, "Seconds for each planning (default 10)")->check(positiveFiniteNumber());
  sub->add_option("--max-replans", args->max_replans, "Re-plans after failures at most (default 5; in self-assembly, per module)")->check(CLI::Range(0, 1000));
  sub->add_flag("--no-progress", args->no_progress, "No progress line (it is shown only when stderr is a terminal)");
  sub->add_flag("--json", args->json,
                "Print {completed, status, reason, sim_seconds, wall_seconds, modules, docks, undocks, dock_failures, "
                "replans, distance_m, final_matches_goal, physics, seed}");
  sub->callback([args, &exit_code] { exit_code = runSimulate(*args); });
}

}  // namespace m2r::cli
