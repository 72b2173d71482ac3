// m2r plan START GOAL [--seed S] [--time-limit T] [-o PLAN.json] [--final OUT.yaml] [--report DIR] [--json]
// The reconfiguration planner (docs/planner.md): from the start scene to the goal configuration, the
// sequence of undock / set_joints / drive / dock actions with the fewest docks + undocks it can prove.
// START and GOAL are scene files or assembly files (placed at the floor's origin). Exit 0 for a plan and for
// a verdict without one (infeasible goal, unreachable, no plan in time), 2 for bad input, 1 internal error.
//
// m2r replay START PLAN [--json]: re-applies every action of PLAN with checks of its own (replay.hpp).
// Exit 0 when the plan holds, 1 with the first violation (step, instant, what failed), 2 for bad input.
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli_common.hpp"
#include "m2r/planner/replay.hpp"
#include "m2r/planner/sequence.hpp"
#include "m2r/report/plan_report.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

namespace {

struct PlanArgs {
  std::string start, goal, module_file;
  std::uint64_t seed = 1;
  double time_limit = 10;
  std::string plan_out, final_out, report_dir;
  bool json = false;
  bool no_replay = false;
};

planner::SceneLoadOptions sceneOptions(const std::string& module_file) {
  planner::SceneLoadOptions opt;
  if (!module_file.empty()) opt.default_spec = std::make_shared<const ModuleSpec>(loadModuleSpec(module_file));
  return opt;
}

std::string replaySentence(const planner::ReplayResult& r, size_t actions) {
  if (r.ok)
    return "the plan holds: " + std::to_string(actions) + " actions replayed, " + std::to_string(r.checks) +
           " collision and statics checks (m2r replay)";
  return "the plan fails at step " + std::to_string(r.step + 1) + ", t = " + formatNumber(r.instant, 6) + " s: " + r.what;
}

std::string commandLine(const PlanArgs& a) {
  std::string s = "m2r plan " + a.start + " " + a.goal + " --seed " + std::to_string(a.seed) + " --time-limit " +
                  formatNumber(a.time_limit);
  if (!a.module_file.empty()) s += " --module " + a.module_file;
  if (!a.plan_out.empty()) s += " -o " + a.plan_out;
  if (!a.final_out.empty()) s += " --final " + a.final_out;
  if (!a.report_dir.empty()) s += " --report " + a.report_dir;
  return s;
}

int runPlan(const PlanArgs& args) {
  namespace fs = std::filesystem;
  // Output paths before any work (cli_common.hpp).
  if (!args.plan_out.empty()) checkOutputPath(args.plan_out, "-o");
  if (!args.final_out.empty()) checkOutputPath(args.final_out, "--final");
  if (!args.report_dir.empty()) checkOutputFolder(args.report_dir, "--report", {"index.html", "plan.json", "final.yaml"});

  const planner::SceneLoadOptions opt = sceneOptions(args.module_file);
  const planner::Scene start = planner::loadSceneOrAssembly(args.start, opt);
  const planner::Scene goal = planner::loadSceneOrAssembly(args.goal, opt);

  planner::PlanRequest request;
  request.seed = args.seed;
  request.time_limit = args.time_limit;
  const planner::PlanResult result = planner::planReconfiguration(start, goal, request);
  const planner::Plan& plan = result.plan;
  const bool planned = result.verdict == planner::PlanVerdict::Planned;

  std::string plan_json;
  if (planned) plan_json = planner::planToJson(plan) + "\n";
  if (!args.plan_out.empty() && planned) writeFileAtomic(args.plan_out, plan_json);
  if (!args.final_out.empty() && planned) writeFileAtomic(args.final_out, planner::sceneToYaml(result.final_scene));
  if (!planned && (!args.plan_out.empty() || !args.final_out.empty()))
    std::cerr << "m2r plan: no plan (" << planner::toString(result.verdict) << "): "
              << (args.plan_out.empty() ? "" : "-o ") << (args.final_out.empty() ? "" : "--final ") << "not written\n";

  std::string report_index;
  if (!args.report_dir.empty()) {
    report::PlanReportInput in;
    in.result = &result;
    in.start = &start;
    in.goal = &goal;
    in.command = commandLine(args);
    if (planned) {
      if (!args.no_replay) in.replay = replaySentence(planner::replayPlan(start, plan), plan.actions.size());
      writeFileAtomic((fs::path(args.report_dir) / "plan.json").string(), plan_json);
      writeFileAtomic((fs::path(args.report_dir) / "final.yaml").string(), planner::sceneToYaml(result.final_scene));
      in.files = {{"plan.json", "plan.json (the plan, docs/planner.md \"PLAN.json\")"},
                  {"final.yaml", "final.yaml (the scene the plan ends in)"}};
    }
    report_index = (fs::path(args.report_dir) / "index.html").string();
    writeFileAtomic(report_index, report::planReportHtml(in));
  }

  if (args.json) {
    Json j;
    j["feasible"] = result.feasible;
    j["verdict"] = planner::toString(result.verdict);
    j["reason"] = result.reason;
    j["steps"] = plan.actions.size();
    j["docks"] = plan.docks;
    j["undocks"] = plan.undocks;
    j["lower_bound"] = result.lower_bound;
    j["optimal"] = result.optimal;
    j["planning_seconds"] = result.planning_seconds;
    j["duration_s"] = plan.duration();
    j["expanded"] = result.expanded;
    j["seed"] = args.seed;
    printJson(j);
    return 0;
  }
  std::cout << start.source << " -> " << goal.source << ": " << planner::toString(result.verdict);
  if (!result.reason.empty()) std::cout << ": " << result.reason;
  std::cout << "\n";
  if (planned) {
    std::cout << "  " << plan.actions.size() << " steps, " << plan.docks << " docks + " << plan.undocks
              << " undocks (lower bound " << result.lower_bound << (result.optimal ? ", proven minimal" : ", not proven minimal")
              << "), " << formatNumber(plan.duration(), 4) << " s to execute; planned in "
              << formatNumber(result.planning_seconds, 4) << " s (" << result.expanded << " states expanded, seed "
              << args.seed << ")\n";
    for (size_t k = 0; k < plan.actions.size(); ++k) {
      const planner::Action& a = plan.actions[k];
      std::ostringstream line;
      line << "  " << (k + 1) << ". [" << formatNumber(a.t_start, 3) << " s, " << formatNumber(a.duration, 3) << " s] "
           << planner::toString(a.type) << ": " << report::describeAction(a);
      std::cout << line.str() << "\n";
    }
  } else {
    std::cout << "  lower bound on docks + undocks " << result.lower_bound << "; " << formatNumber(result.planning_seconds, 4)
              << " s, " << result.expanded << " states expanded\n";
  }
  if (!args.plan_out.empty() && planned) std::cout << "plan: " << args.plan_out << "\n";
  if (!args.final_out.empty() && planned) std::cout << "final scene: " << args.final_out << "\n";
  if (!report_index.empty()) std::cout << "report: " << report_index << "\n";
  return 0;
}

struct ReplayArgs {
  std::string start, plan, module_file;
  bool json = false;
};

int runReplay(const ReplayArgs& args) {
  const planner::Scene start = planner::loadSceneOrAssembly(args.start, sceneOptions(args.module_file));
  const planner::Plan plan = planner::loadPlan(args.plan);
  const planner::ReplayResult r = planner::replayPlan(start, plan);
  if (args.json) {
    Json j;
    j["ok"] = r.ok;
    j["actions"] = plan.actions.size();
    j["step"] = r.step;
    j["instant"] = r.instant;
    j["what"] = r.what;
    j["checks"] = r.checks;
    j["duration_s"] = plan.duration();
    printJson(j);
  } else if (r.ok) {
    std::cout << args.plan << ": " << replaySentence(r, plan.actions.size()) << "; " << formatNumber(plan.duration(), 4)
              << " s to execute\n";
  } else {
    std::cout << args.plan << ": " << (r.step >= static_cast<int>(plan.actions.size()) ? "the final state: " + r.what
                                                                                        : replaySentence(r, plan.actions.size()))
              << "\n";
  }
  return r.ok ? 0 : 1;
}

}  // namespace

void addPlanCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("plan", "Plan a reconfiguration from START to GOAL (scene or assembly files)");
  auto args = std::make_shared<PlanArgs>();
  sub->add_option("START", args->start, "Start: a scene file or an assembly file (docs/scene-format.md)")->required();
  sub->add_option("GOAL", args->goal, "Goal: a scene file or an assembly file")->required();
  sub->add_option("--seed", args->seed, "Seed of the OMPL planners (default 1): a plan is reproducible for a seed");
  sub->add_option("--time-limit", args->time_limit, "Seconds for the whole search (default 10); past it the best plan so far")
      ->check(positiveFiniteNumber());
  sub->add_option("-o,--output", args->plan_out, "Write the plan here (PLAN.json, docs/planner.md)");
  sub->add_option("--final", args->final_out, "Write the scene the plan ends in here (YAML, readable by m2r validate)");
  sub->add_option("--report", args->report_dir, "Write an HTML report (index.html, plan.json, final.yaml) into this folder");
  sub->add_option("--module", args->module_file, "Module file for files that name none (default: the built-in M2rBot)");
  sub->add_flag("--no-replay", args->no_replay, "Do not replay the plan for the report");
  sub->add_flag("--json", args->json,
                "Print {feasible, verdict, reason, steps, docks, undocks, lower_bound, optimal, planning_seconds, duration_s, expanded}");
  sub->callback([args, &exit_code] { exit_code = runPlan(*args); });
}

void addReplayCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("replay", "Check a plan again, action by action, with checks of its own");
  auto args = std::make_shared<ReplayArgs>();
  sub->add_option("START", args->start, "The plan's start: a scene file or an assembly file")->required();
  sub->add_option("PLAN", args->plan, "The plan (PLAN.json, as m2r plan -o writes it)")->required();
  sub->add_option("--module", args->module_file, "Module file for files that name none (default: the built-in M2rBot)");
  sub->add_flag("--json", args->json, "Print {ok, actions, step, instant, what, checks, duration_s}");
  sub->callback([args, &exit_code] { exit_code = runReplay(*args); });
}

}  // namespace m2r::cli
