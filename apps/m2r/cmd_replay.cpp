// m2r replay START PLAN: re-applies every action of a plan to the start scene with the replay's own checks
// (planner/include/m2r/planner/replay.hpp, docs/planner.md "Replay"). Exit 0 when the plan holds, 1 with
// the first violation (step, instant, what failed), 2 on bad input.
//
// m2r replay --recording REC: re-checks a swarm simulator's recording (swarm/recording.hpp checkRecording,
// docs/recording-format.md "Checking"): no overlaps at any frame, every dock legal, count in = count out.
// Exit 0 when it holds, 1 with the first violation (t, line, what), 2 for an unreadable or truncated file.
#include <iostream>
#include <set>

#include "cli_common.hpp"
#include "m2r/planner/replay.hpp"
#include "m2r/swarm/recording.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

namespace {

struct ReplayArgs {
  std::string start, plan, module_file, recording;
  bool json = false;
  double drive_resolution = planner::ReplayRequest{}.drive_resolution;
  double joint_resolution = planner::ReplayRequest{}.joint_resolution;
};

std::set<std::string> moduleIds(const planner::Scene& s) {
  std::set<std::string> ids;
  for (const auto& pa : s.assemblies) ids.insert(pa.assembly.ids.begin(), pa.assembly.ids.end());
  return ids;
}

std::string idList(const std::set<std::string>& ids) {
  std::string s;
  for (const auto& id : ids) s += (s.empty() ? "" : ", ") + messageValue(id);
  return s;
}

int replayRecording(const ReplayArgs& args) {
  const swarm::Recording rec = swarm::readRecording(args.recording);
  const swarm::RecordingCheck c = swarm::checkRecording(rec);
  const int n = static_cast<int>(rec.header.modules.size());
  if (args.json) {
    Json j;
    j["ok"] = c.ok;
    j["t"] = c.ok ? Json(nullptr) : Json(c.t);
    j["line"] = c.ok ? Json(nullptr) : Json(c.line);
    j["violation"] = c.violation;
    j["frames"] = c.frames;
    j["events"] = c.events;
    j["modules"] = n;
    j["completed"] = rec.end.completed;
    printJson(j);
  } else if (c.ok) {
    std::cout << args.recording << ": the recording holds: " << c.frames << " frame" << (c.frames == 1 ? "" : "s")
              << " and " << c.events << " event" << (c.events == 1 ? "" : "s") << " of " << n
              << " modules checked: no overlaps, every dock legal, " << rec.end.modules << " modules at the end\n";
  } else {
    std::cout << args.recording << ":" << c.line << ": violation at t = " << formatNumber(c.t, 6) << " s: " << c.violation
              << "\n";
  }
  return c.ok ? 0 : 1;
}

}  // namespace

void addReplayCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("replay", "Check a plan again, action by action, with checks of its own (or a "
                                           "simulator's recording with --recording)");
  auto args = std::make_shared<ReplayArgs>();
  sub->add_option("START", args->start, "Start: a scene file or one assembly file (placed at the origin)");
  sub->add_option("PLAN", args->plan, "The plan (PLAN.json, docs/planner.md)");
  sub->add_option("--recording", args->recording,
                  "A recording of m2r simulate (docs/recording-format.md) to re-check instead of a plan")
      ->check(nonEmptyText());
  sub->add_option("--module", args->module_file, "Module file for a START that names no module type")
      ->check(nonEmptyText());
  sub->add_option("--drive-resolution", args->drive_resolution, "m between collision samples of a drive (default 0.002; 1e-5 to 1)")
      ->check(numberInRange(1e-5, 1.0));
  sub->add_option("--joint-resolution", args->joint_resolution,
                  "rad between samples of a set_joints path (default 0.01; 1e-5 to 1)")
      ->check(numberInRange(1e-5, 1.0));
  sub->add_flag("--json", args->json, "Print the verdict as JSON");
  sub->callback([args, sub, &exit_code] {
    if (!args->recording.empty()) {
      if (!args->start.empty() || !args->plan.empty() || !args->module_file.empty() ||
          sub->count("--drive-resolution") > 0 || sub->count("--joint-resolution") > 0)
        throw InputError("--recording REC takes no START, PLAN, --module or resolutions (the recording holds its "
                         "start and its own samples)");
      exit_code = replayRecording(*args);
      return;
    }
    if (args->start.empty() || args->plan.empty())
      throw InputError("expected START and PLAN (m2r replay START PLAN), or --recording REC");
    planner::SceneLoadOptions options;
    if (!args->module_file.empty())
      options.default_spec = std::make_shared<const ModuleSpec>(loadModuleSpec(args->module_file));
    const planner::Scene start = planner::loadSceneOrAssembly(args->start, options);
    const planner::Plan plan = planner::loadPlan(args->plan);
    const std::set<std::string> have = moduleIds(start), want = moduleIds(plan.start);
    if (have != want)
      throw InputError(args->start, 0,
                       "the start has the modules " + idList(have) + ", but the plan " + args->plan +
                           " starts from the modules " + idList(want));
    planner::ReplayRequest request;
    request.drive_resolution = args->drive_resolution;
    request.joint_resolution = args->joint_resolution;
    const planner::ReplayResult r = planner::replayPlan(start, plan, request);
    const int n = static_cast<int>(plan.actions.size());
    const std::string action =
        r.ok ? "" : (r.step >= 0 && r.step < n ? planner::toString(plan.actions[static_cast<size_t>(r.step)].type) : "final");
    if (args->json) {
      Json j;
      j["ok"] = r.ok;
      j["step"] = r.ok ? Json(nullptr) : Json(r.step);
      j["action"] = r.ok ? Json(nullptr) : Json(action);
      j["instant"] = r.ok ? Json(nullptr) : Json(r.instant);
      j["what"] = r.what;
      j["checks"] = r.checks;
      j["actions"] = n;
      j["duration_s"] = plan.duration();
      printJson(j);
    } else if (r.ok) {
      std::cout << args->plan << ": the plan holds: " << n << " action" << (n == 1 ? "" : "s") << " replayed from "
                << args->start << " with " << r.checks << " collision and statics checks, ending at "
                << formatNumber(plan.duration(), 3) << " s in the goal's configuration\n";
    } else {
      std::cout << args->plan << ": violation at "
                << (action == "final" ? std::string("the end") : "step " + std::to_string(r.step) + " (" + action + ")")
                << ", t = " << formatNumber(r.instant, 4) << " s: " << r.what << "\n";
    }
    exit_code = r.ok ? 0 : 1;
  });
}

}  // namespace m2r::cli
