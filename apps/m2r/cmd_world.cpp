// m2r world --random N --seed S [--density D] [--group K] [--behaviour idle|wander] -o WORLD.yaml
// Writes a world file (docs/world-format.md) of N free upright modules m1..mN scattered on a square floor
// (swarm::randomWorld: no overlaps, D modules per m^2) with a goal of N / K caterpillars of K modules.
// Exit 0 when written, 2 for bad flags (also for a world too large for m2r's YAML readers, about 68 000
// modules).
#include <iostream>

#include "cli_common.hpp"
#include "m2r/swarm/world.hpp"
#include "m2r/topology/input_file.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

namespace {

struct WorldArgs {
  int modules = 0;
  std::uint64_t seed = 1;
  double density = swarm::RandomWorldOptions{}.density;
  int group = swarm::RandomWorldOptions{}.group;
  std::string behaviour = "idle";
  std::string out;
};

}  // namespace

void addWorldCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("world", "Write a world file for the swarm simulator (docs/world-format.md)");
  auto args = std::make_shared<WorldArgs>();
  sub->add_option("--random", args->modules, "N: scatter N free upright modules m1..mN on a square floor")
      ->required()
      ->check(CLI::Range(1, kMaxAssemblyModules));
  sub->add_option("--seed", args->seed, "Seed of the positions and yaws (default 1)")->check(seedNumber());
  sub->add_option("--density", args->density, "Modules per m^2 of floor (default 4)")->check(positiveFiniteNumber());
  sub->add_option("--group", args->group, "Modules per caterpillar of the goal (default 5; 0: no goal)")
      ->check(CLI::Range(0, kMaxAssemblyModules));
  sub->add_option("--behaviour", args->behaviour, "What a module without a task does: idle (default) or wander")
      ->check(CLI::IsMember({"idle", "wander"}));
  sub->add_option("-o,--output", args->out, "The world file to write")->required()->check(nonEmptyText());
  sub->callback([args, &exit_code] {
    checkOutputPath(args->out, "-o");
    swarm::RandomWorldOptions o;
    o.modules = args->modules;
    o.seed = args->seed;
    o.density = args->density;
    o.group = args->group;
    o.behaviour = args->behaviour == "wander" ? swarm::Behaviour::Wander : swarm::Behaviour::Idle;
    const swarm::World w = swarm::randomWorld(o);
    const std::string text = "# m2r world --random " + std::to_string(o.modules) + " --seed " + std::to_string(o.seed) +
                             " --density " + formatNumber(o.density) + " --group " + std::to_string(o.group) +
                             " --behaviour " + args->behaviour + "\n" + swarm::worldToYaml(w);
    // Never write a world that m2r cannot read back (the YAML input limit, docs/assembly-format.md "Limits").
    if (text.size() > kMaxYamlFileBytes)
      throw InputError("--random " + std::to_string(o.modules) + ": the world file would have " +
                       std::to_string(text.size()) + " bytes, more than the " + std::to_string(kMaxYamlFileBytes >> 20) +
                       " MiB that m2r reads (docs/assembly-format.md, \"Limits\"); at most about " +
                       std::to_string(static_cast<long long>(kMaxYamlFileBytes / (text.size() / o.modules + 1))) +
                       " modules fit");
    writeFileAtomic(args->out, text);
    std::cout << args->out << ": " << o.modules << " free modules on a " << formatNumber(w.scene.floor.size_x, 3)
              << " x " << formatNumber(w.scene.floor.size_y, 3) << " m floor (seed " << o.seed << ")";
    if (w.goal.kind == swarm::GoalSpec::Kind::Copies)
      std::cout << ", goal: " << w.goal.count << " caterpillar" << (w.goal.count == 1 ? "" : "s") << " of " << o.group
                << " modules";
    std::cout << "\n";
    exit_code = 0;
  });
}

}  // namespace m2r::cli
