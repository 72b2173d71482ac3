// m2r plan START GOAL [--seed S] [--time-limit T] [-o PLAN.json] [--final OUT.yaml] [--report DIR] [--json]
// The reconfiguration planner (docs/planner.md): from the start scene to the goal configuration, the
// sequence of undock / set_joints / drive / dock actions with the fewest docks + undocks it can prove.
// START and GOAL are scene files or assembly files (placed at the floor's origin). Exit 0 for a plan and for
// a verdict without one (infeasible goal, unreachable, no plan in time), 2 for bad input, 1 internal error.
// `m2r replay` (cmd_replay.cpp) checks the plans it writes.
//
// m2r docks SCENE [--face ID:FACE] [--standoff M] [-o OUT.svg] [--json]: where a free, upright module can
// dock onto the scene from the floor (floor_docking.hpp): each face, the N it gives, the pre-dock pose; the
// picture shows the face normals, the pre-dock poses and (with --face) a free module there and the result.
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli_common.hpp"
#include "m2r/planner/floor_docking.hpp"
#include "m2r/planner/replay.hpp"
#include "m2r/planner/sequence.hpp"
#include "m2r/topology/assembly.hpp"
#include "m2r/report/html_report.hpp"
#include "m2r/report/plan_report.hpp"
#include "m2r/report/svg_assembly.hpp"
#include "m2r/report/svg_scene.hpp"
#include "m2r/report/viewer_data.hpp"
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
  bool every_undock_variant = false;
  double toppling_budget = planner::PlanRequest{}.toppling_budget;
  int full_budget_joints = planner::PlanRequest{}.full_budget_joints;
  double joint_time_limit = planner::PlanRequest{}.joints.time_limit;
  double drive_time_limit = planner::PlanRequest{}.drive.time_limit;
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
  if (a.every_undock_variant) s += " --every-undock-variant";
  if (a.toppling_budget != planner::PlanRequest{}.toppling_budget) s += " --toppling-budget " + formatNumber(a.toppling_budget);
  if (a.full_budget_joints != planner::PlanRequest{}.full_budget_joints)
    s += " --full-budget-joints " + std::to_string(a.full_budget_joints);
  if (a.joint_time_limit != planner::PlanRequest{}.joints.time_limit) s += " --joint-time-limit " + formatNumber(a.joint_time_limit);
  if (a.drive_time_limit != planner::PlanRequest{}.drive.time_limit) s += " --drive-time-limit " + formatNumber(a.drive_time_limit);
  return s;
}

int runPlan(const PlanArgs& args) {
  namespace fs = std::filesystem;
  // Output paths before any work (cli_common.hpp).
  if (!args.plan_out.empty()) checkOutputPath(args.plan_out, "-o");
  if (!args.final_out.empty()) checkOutputPath(args.final_out, "--final");
  if (!args.report_dir.empty()) checkOutputFolder(args.report_dir, "--report", {"index.html", "plan.json", "final.yaml", "view.html"});

  const planner::SceneLoadOptions opt = sceneOptions(args.module_file);
  const planner::Scene start = planner::loadSceneOrAssembly(args.start, opt);
  const planner::Scene goal = planner::loadSceneOrAssembly(args.goal, opt);

  planner::PlanRequest request;
  request.seed = args.seed;
  request.time_limit = args.time_limit;
  request.every_undock_variant = args.every_undock_variant;
  request.toppling_budget = args.toppling_budget;
  request.full_budget_joints = args.full_budget_joints;
  request.joints.time_limit = args.joint_time_limit;
  request.drive.time_limit = args.drive_time_limit;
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
      // The plan's 3-D viewer beside the report (docs/viewer.md); each step's figure links to its end.
      const report::ViewerJson view = report::planViewerData(plan, "plan.json", planner::toString(result.verdict));
      writeFileAtomic((fs::path(args.report_dir) / "view.html").string(), report::viewerPage(view));
      in.viewer = "view.html";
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
    // The relaxed search's cheapest cost (docs/planner.md, "The relaxed search"), part of lower_bound; null
    // where it did not finish.
    if (result.relaxed_bound >= 0) {
      j["relaxed_bound"] = result.relaxed_bound;
    } else {
      j["relaxed_bound"] = nullptr;
    }
    // How far the plan may be from the minimum: docks + undocks - the proven lower bound (0 when the count
    // is proven minimal by the bound; without a plan, null).
    if (planned) {
      j["gap"] = plan.docks + plan.undocks - result.lower_bound;
    } else {
      j["gap"] = nullptr;
    }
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
              << " undocks (lower bound " << result.lower_bound << ", gap " << plan.docks + plan.undocks - result.lower_bound
              << (result.optimal ? ", proven minimal" : ", not proven minimal")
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

struct DocksArgs {
  std::string scene, module_file, face, out;
  double standoff = 0.05;
  bool json = false;
};

Json poseJson2(const planner::Pose2& p) { return Json::array({p.x(), p.y(), p.z()}); }

Eigen::Isometry3d faceInWorld(const planner::WorldState& w, int module, int face) {
  const ModuleSpec& spec = *w.spec;
  const FaceSpec& f = spec.face(face);
  const planner::WorldModule& m = w.modules[static_cast<size_t>(module)];
  Eigen::Isometry3d T = m.T_world_module;
  if (f.frame == 1) T = T * expRevolute(spec.joint.axis, spec.joint.point, m.alpha);
  return T * f.T_frame_face;
}

// Two or more SVG documents side by side in one (nested <svg> elements, tops aligned).
std::string sideBySide(const std::vector<std::string>& svgs) {
  double x = 0, h = 0;
  std::string body;
  auto attr = [](const std::string& svg, const std::string& name) {
    const auto tag_end = svg.find('>');
    const auto at = svg.find(" " + name + "=\"");
    if (at == std::string::npos || at > tag_end) return 0.0;
    return std::stod(svg.substr(at + name.size() + 3));
  };
  for (const std::string& raw : svgs) {
    const std::string svg = report::inlineSvg(raw);
    const double w = attr(svg, "width"), hh = attr(svg, "height");
    body += "<svg x=\"" + formatNumber(x, 1) + "\" y=\"0\"" + svg.substr(svg.find("<svg") + 4);
    x += w + 10;
    h = std::max(h, hh);
  }
  const std::string W = formatNumber(std::ceil(x - 10), 0), H = formatNumber(std::ceil(h), 0);
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + W + "\" height=\"" + H + "\" viewBox=\"0 0 " + W + " " + H +
         "\">\n<rect x=\"0\" y=\"0\" width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n" + body + "</svg>\n";
}

int runDocks(const DocksArgs& args) {
  if (!args.out.empty()) checkOutputPath(args.out, "-o");
  const planner::Scene scene = planner::loadSceneOrAssembly(args.scene, sceneOptions(args.module_file));
  planner::WorldState world = planner::worldFromScene(scene);
  const ModuleSpec& spec = *world.spec;
  std::vector<planner::FloorDock> docks = planner::floorDocks(world, args.standoff);
  if (!args.face.empty()) {
    const auto colon = args.face.rfind(':');
    const std::string id = colon == std::string::npos ? "" : args.face.substr(0, colon);
    const std::string face = colon == std::string::npos ? "" : args.face.substr(colon + 1);
    const int m = world.indexOf(id), f = spec.faceIndex(face);
    if (m < 0 || f < 0)
      throw InputError("--face: expected MODULE:FACE with a module of the scene and a face of " + spec.name + " (e.g. " +
                       world.modules.front().id + ":" + spec.face(spec.activeFace() == 0 ? 1 : 0).name + "), got '" +
                       messageValue(args.face) + "'");
    std::erase_if(docks, [&](const planner::FloorDock& d) { return d.passive != m || d.face != f; });
    if (docks.empty())
      throw InputError("--face: " + face + " of " + id + " is not dockable from the floor as the scene stands (its normal "
                       "must be horizontal, its centre at the upright C0 height " + formatNumber(planner::uprightActiveFaceHeight(spec), 4) +
                       " m, the face free, and some N must leave the docked module upright)");
  }
  const double h0 = planner::uprightActiveFaceHeight(spec);
  if (!args.out.empty()) {
    report::SceneTopView v;
    v.spec = &spec;
    v.floor_x = world.floor.size_x;
    v.floor_y = world.floor.size_y;
    for (const planner::Obstacle& o : world.obstacles) v.obstacles.push_back({o.name, o.center, o.size, o.yaw});
    for (int i = 0; i < world.size(); ++i) {
      const planner::WorldModule& m = world.modules[static_cast<size_t>(i)];
      report::TopViewModule t;
      t.id = m.id;
      t.color = i;
      t.T_world_frame = {m.T_world_module, m.T_world_module * expRevolute(spec.joint.axis, spec.joint.point, m.alpha)};
      v.modules.push_back(t);
    }
    for (const planner::FloorDock& d : docks) {
      const Eigen::Isometry3d F = faceInWorld(world, d.passive, d.face);
      const Eigen::Vector2d c = F.translation().head<2>(), n = F.linear().col(2).head<2>().normalized();
      v.arrows.push_back({c, c + n * std::max(0.8 * args.standoff, 0.3 * spec.edge),
                          "n of " + spec.face(d.face).name + ": N = " + std::to_string(d.orientation)});
      v.poses.push_back({d.pre_dock, docks.size() == 1 ? "pre-dock pose" : ""});
    }
    std::vector<std::string> svgs;
    if (docks.size() == 1) {
      // The free module at the pre-dock pose, its straight approach, and the docked result from the side.
      const planner::FloorDock& d = docks.front();
      report::TopViewModule free;
      free.id = "free";
      free.color = world.size();
      free.highlight = true;
      const Eigen::Isometry3d T_pre = planner::uprightPose(spec, d.pre_dock);
      free.T_world_frame = {T_pre, T_pre};
      v.modules.push_back(free);
      v.paths.push_back({"free", {d.pre_dock, d.docked}, true, "#c2185b"});
      v.max_width = 420;
      v.max_height = 320;
      v.title = "docking from the floor onto " + spec.face(d.face).name + " of " + world.modules[static_cast<size_t>(d.passive)].id +
                ": top view";
      v.notes = {"the free module drives to the pre-dock pose " + formatNumber(args.standoff * 100, 3) +
                     " cm out along the face normal n, then straight in;",
                 "the docked module stands upright: N = " + std::to_string(d.orientation) + " is fixed by the face's roll about n"};
      svgs.push_back(report::drawSceneTopView(v));
      planner::WorldState after = world;
      planner::WorldModule docked;
      docked.id = "free";
      docked.T_world_module = d.T_world_active;
      after.modules.push_back(docked);
      Connection con;
      con.active = after.size() - 1;
      con.passive = d.passive;
      con.face = d.face;
      con.orientation = d.orientation;
      after.connections.push_back(con);
      const std::vector<int> of = planner::componentOf(after);
      const std::vector<int> comp = planner::components(after).at(static_cast<size_t>(of.back()));
      const Assembly a = planner::componentAssembly(after, comp);
      const KinematicTree tree = buildKinematicTree(a);
      KinematicsData data(tree);
      forwardKinematics(tree, data, planner::componentAlpha(after, comp));
      report::AssemblyDrawOptions opt;
      const Eigen::Vector2d n = faceInWorld(world, d.passive, d.face).linear().col(2).head<2>().normalized();
      // Seen along the face (perpendicular to n, slightly from above): the two C0 / face centres at h0.
      opt.views = {report::AssemblyView{Eigen::Vector3d(-n.y(), n.x(), 0.05), "from the side: faces back to back"},
                   report::AssemblyView{Eigen::Vector3d(-n.y() + n.x(), n.x() + n.y(), 0.9), "3-D"}};
      opt.floor_line = true;
      opt.legend = false;
      opt.face_labels = true;
      opt.colors = comp;
      opt.max_panel_width = 320;
      opt.max_panel_height = 300;
      opt.title = "the result: C0 of the free module on " + spec.face(d.face).name + ", N = " + std::to_string(d.orientation);
      opt.notes = {"C0 of an upright module and the face centre at h0 = " + formatNumber(h0 * 1000, 4) + " mm above the floor"};
      svgs.push_back(report::drawAssemblySvg(tree, data, opt));
    } else {
      v.title = "faces dockable from the floor: normals and pre-dock poses";
      svgs.push_back(report::drawSceneTopView(v));
    }
    writeFileAtomic(args.out, svgs.size() == 1 ? svgs.front() : sideBySide(svgs));
  }
  if (args.json) {
    Json j;
    j["h0"] = h0;
    j["standoff"] = args.standoff;
    j["docks"] = Json::array();
    for (const planner::FloorDock& d : docks)
      j["docks"].push_back({{"passive", world.modules[static_cast<size_t>(d.passive)].id},
                            {"face", spec.face(d.face).name},
                            {"orientation", d.orientation},
                            {"pre_dock", poseJson2(d.pre_dock)},
                            {"docked", poseJson2(d.docked)}});
    printJson(j);
  } else {
    std::cout << scene.source << ": " << docks.size() << " face" << (docks.size() == 1 ? "" : "s")
              << " dockable from the floor (C0 of an upright module at h0 = " << formatNumber(h0, 4) << " m)\n";
    for (const planner::FloorDock& d : docks)
      std::cout << "  " << spec.face(d.face).name << " of " << world.modules[static_cast<size_t>(d.passive)].id << ": N = "
                << d.orientation << ", pre-dock (" << formatNumber(d.pre_dock.x(), 4) << ", " << formatNumber(d.pre_dock.y(), 4)
                << ", " << formatNumber(d.pre_dock.z(), 4) << ")\n";
    if (!args.out.empty()) std::cout << "picture: " << args.out << "\n";
  }
  return 0;
}

}  // namespace

void addDocksCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("docks", "List (and draw) the faces a free module can dock onto from the floor");
  auto args = std::make_shared<DocksArgs>();
  sub->add_option("SCENE", args->scene, "A scene file or an assembly file")->required();
  sub->add_option("--face", args->face, "Only this face: MODULE:FACE (e.g. m1:C2); the picture then adds a free module and the result")->check(nonEmptyText());
  sub->add_option("--standoff", args->standoff, "Distance of the pre-dock pose from the docked pose, m (default 0.05)")
      ->check(positiveFiniteNumber());
  sub->add_option("-o,--output", args->out, "Write the picture here (SVG)")->check(nonEmptyText());
  sub->add_option("--module", args->module_file, "Module file for files that name none (default: the built-in M2rBot)")
      ->check(nonEmptyText());
  sub->add_flag("--json", args->json, "Print {h0, standoff, docks: [{passive, face, orientation, pre_dock, docked}]}");
  sub->callback([args, &exit_code] { exit_code = runDocks(*args); });
}

void addPlanCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("plan", "Plan a reconfiguration from START to GOAL (scene or assembly files)");
  auto args = std::make_shared<PlanArgs>();
  sub->add_option("START", args->start, "Start: a scene file or an assembly file (docs/scene-format.md)")->required();
  sub->add_option("GOAL", args->goal, "Goal: a scene file or an assembly file")->required();
  sub->add_option("--seed", args->seed, "Seed of the OMPL planners (default 1): a plan is reproducible for a seed")
      ->check(seedNumber());
  sub->add_option("--time-limit", args->time_limit, "Seconds for the whole search (default 10); past it the best plan so far")
      ->check(positiveFiniteNumber());
  sub->add_option("-o,--output", args->plan_out, "Write the plan here (PLAN.json, docs/planner.md)")->check(nonEmptyText());
  sub->add_option("--final", args->final_out, "Write the scene the plan ends in here (YAML, readable by m2r validate)")->check(nonEmptyText());
  sub->add_option("--report", args->report_dir, "Write an HTML report (index.html, plan.json, final.yaml, view.html: the 3-D viewer) into this folder")->check(nonEmptyText());
  sub->add_option("--module", args->module_file, "Module file for files that name none (default: the built-in M2rBot)")
      ->check(nonEmptyText());
  sub->add_flag("--no-replay", args->no_replay, "Do not replay the plan for the report");
  sub->add_flag("--every-undock-variant", args->every_undock_variant,
                "Search each joint an undock may turn first as a move of its own (a minimum over more plans, a slower search)");
  sub->add_option("--toppling-budget", args->toppling_budget,
                  "Share in [0, 1] of OMPL's budget for a joint path whose straight line topples (default 0.1; 1: the whole budget)")
      ->check(numberInRange(0.0, 1.0));
  sub->add_option("--full-budget-joints", args->full_budget_joints,
                  "Joint paths of assemblies with more joints get the --toppling-budget share too (default 6)")
      ->check(CLI::Range(0, kMaxAssemblyModules));  // more joints than any assembly has: none
  sub->add_option("--joint-time-limit", args->joint_time_limit,
                  "Seconds OMPL gets for one joint path (default 0.03); a failing path costs this much of --time-limit")
      ->check(positiveFiniteNumber());
  sub->add_option("--drive-time-limit", args->drive_time_limit,
                  "Seconds OMPL gets for one drive (default 0.1); a failing drive costs this much of --time-limit")
      ->check(positiveFiniteNumber());
  sub->add_flag("--json", args->json,
                "Print {feasible, verdict, reason, steps, docks, undocks, lower_bound, relaxed_bound, gap, optimal, planning_seconds, duration_s, expanded, seed}");
  sub->callback([args, &exit_code] { exit_code = runPlan(*args); });
}

}  // namespace m2r::cli
