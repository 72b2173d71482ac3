// Scenes, reconfiguration planning (`m2r plan`), plans as Python objects and PLAN.json, the replay.
#include "bindings.hpp"
#include "handles.hpp"
#include "scene_handle.hpp"
#include "m2r/planner/plan.hpp"
#include "m2r/planner/replay.hpp"
#include "m2r/planner/sequence.hpp"

namespace m2r::python {

using namespace pybind11::literals;

namespace {

planner::SceneLoadOptions sceneOptions(const py::object& module) {
  planner::SceneLoadOptions o;
  if (!module.is_none()) o.default_spec = module.cast<std::shared_ptr<ModuleSpec>>();
  return o;
}

// A start or goal: an m2r.Scene, or a path to a scene or assembly file (as `m2r plan START GOAL`).
std::shared_ptr<const planner::Scene> sceneArg(const py::handle& obj, const char* name, const py::object& module) {
  if (py::isinstance<SceneHandle>(obj)) return obj.cast<const SceneHandle&>().scene;
  if (py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(obj));
    return std::make_shared<const planner::Scene>(planner::loadSceneOrAssembly(path, sceneOptions(module)));
  }
  throw py::type_error(std::string(name) + ": expected an m2r.Scene or the path of a scene or assembly file");
}

py::array_t<double> poses2(const std::vector<planner::Pose2>& ps) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(ps.size()), 3);
  for (size_t k = 0; k < ps.size(); ++k) m.row(static_cast<Eigen::Index>(k)) = ps[k].transpose();
  return toNumpy(m);
}

py::dict actionDict(const planner::Action& a) {
  // The keys and values of PLAN.json's actions (docs/planner.md), paths as arrays.
  py::dict d("type"_a = planner::toString(a.type), "t"_a = a.t_start, "duration"_a = a.duration);
  switch (a.type) {
    case planner::ActionType::SetJoints: {
      d["assembly"] = a.assembly;
      Eigen::MatrixXd path(static_cast<Eigen::Index>(a.joint_path.size()), static_cast<Eigen::Index>(a.assembly.size()));
      for (size_t k = 0; k < a.joint_path.size(); ++k) path.row(static_cast<Eigen::Index>(k)) = a.joint_path[k].transpose();
      d["path"] = toNumpy(path);
      d["planner"] = a.planner;
      break;
    }
    case planner::ActionType::Undock:
    case planner::ActionType::Dock:
      d["active"] = a.active;
      d["passive"] = a.passive;
      d["face"] = a.face;
      d["orientation"] = a.orientation;
      if (a.type == planner::ActionType::Dock) d["approach"] = poses2(a.approach);
      break;
    case planner::ActionType::Drive:
      d["module"] = a.module;
      d["path"] = poses2(a.drive_path);
      d["planner"] = a.planner;
      break;
  }
  return d;
}

/// m2r.PlanResult.
struct PlanOut {
  std::string verdict, reason;
  bool feasible = false, optimal = false;
  int lower_bound = 0, expanded = 0, evaluated = 0;
  double planning_seconds = 0;
  std::uint64_t seed = 1;
  py::object plan;         // PlanHandle or None
  py::object final_scene;  // SceneHandle or None
};

}  // namespace

void bindPlanner(py::module_& m) {
  py::class_<SceneHandle>(m, "Scene", "A validated scene (docs/scene-format.md): floor, obstacles, assemblies.")
      .def_property_readonly("name", [](const SceneHandle& s) { return s.scene->name; })
      .def_property_readonly("source", [](const SceneHandle& s) { return s.scene->source; })
      .def_property_readonly("module_count", [](const SceneHandle& s) { return s.scene->moduleCount(); })
      .def_property_readonly("floor_size", [](const SceneHandle& s) { return py::make_tuple(s.scene->floor.size_x, s.scene->floor.size_y); })
      .def_property_readonly("spec", [](const SceneHandle& s) { return std::const_pointer_cast<ModuleSpec>(s.scene->spec); })
      .def_property_readonly("assemblies", [](const SceneHandle& s) {
        py::list out;
        for (const planner::PlacedAssembly& p : s.scene->assemblies)
          out.append(py::dict("assembly"_a = AssemblyHandle{std::make_shared<const Assembly>(p.assembly)}, "x"_a = p.x,
                              "y"_a = p.y, "yaw"_a = p.yaw,
                              "alpha"_a = toNumpy(p.alpha.size() ? p.alpha : Eigen::VectorXd::Zero(p.assembly.size())),
                              "T_world_base"_a = poseToNumpy(p.assembly.T_world_base)));
        return out;
      }, "list of dicts: assembly (m2r.Assembly at its resting pose), x, y, yaw, alpha, T_world_base")
      .def_property_readonly("obstacles", [](const SceneHandle& s) {
        py::list out;
        for (const planner::Obstacle& o : s.scene->obstacles)
          out.append(py::dict("name"_a = o.name, "center"_a = toNumpy(Eigen::VectorXd(o.center)),
                              "size"_a = toNumpy(Eigen::VectorXd(o.size)), "yaw"_a = o.yaw));
        return out;
      })
      .def("find", [](const SceneHandle& s, const std::string& id) { return s.scene->find(id); }, "id"_a,
           "(assembly index, module index) of a module id, (-1, -1) if absent")
      .def("to_yaml", [](const SceneHandle& s) { return planner::sceneToYaml(*s.scene); })
      .def("to_json", [](const SceneHandle& s) { return planner::sceneToJson(*s.scene); })
      .def("__repr__", [](const SceneHandle& s) {
        return "<m2r.Scene '" + s.scene->name + "' (" + std::to_string(s.scene->assemblies.size()) + " assemblies, " +
               std::to_string(s.scene->moduleCount()) + " modules)>";
      });
  m.def("load_scene", [](const std::string& path, const py::object& module) {
    return SceneHandle{std::make_shared<const planner::Scene>(planner::loadScene(path, sceneOptions(module)))};
  }, "path"_a, "module"_a = py::none(), "Reads and validates a scene file; InputError on bad input.");
  m.def("load_scene_or_assembly", [](const std::string& path, const py::object& module) {
    return SceneHandle{std::make_shared<const planner::Scene>(planner::loadSceneOrAssembly(path, sceneOptions(module)))};
  }, "path"_a, "module"_a = py::none(),
        "A scene file, or one assembly file placed at the floor's origin (as `m2r plan` takes START and GOAL).");

  py::class_<PlanHandle>(m, "Plan", "A reconfiguration plan (docs/planner.md, \"PLAN.json\").")
      .def_property_readonly("actions", [](const PlanHandle& p) {
        py::list out;
        for (const planner::Action& a : p.plan->actions) out.append(actionDict(a));
        return out;
      }, "list of dicts with the keys of PLAN.json's actions: type ('set_joints', 'undock', 'drive', 'dock'), t, "
                             "duration, and the type's fields (paths as arrays: set_joints (k, joints), drive (k, 3) x, y, yaw)")
      .def_property_readonly("mapping", [](const PlanHandle& p) { return p.plan->mapping; },
                             "start module id -> goal module id")
      .def_property_readonly("docks", [](const PlanHandle& p) { return p.plan->docks; })
      .def_property_readonly("undocks", [](const PlanHandle& p) { return p.plan->undocks; })
      .def_property_readonly("lower_bound", [](const PlanHandle& p) { return p.plan->lower_bound; })
      .def_property_readonly("optimal", [](const PlanHandle& p) { return p.plan->optimal; })
      .def_property_readonly("seed", [](const PlanHandle& p) { return p.plan->seed; })
      .def_property_readonly("duration", [](const PlanHandle& p) { return p.plan->duration(); }, "s")
      .def_property_readonly("start", [](const PlanHandle& p) { return SceneHandle{std::make_shared<const planner::Scene>(p.plan->start)}; })
      .def_property_readonly("goal", [](const PlanHandle& p) { return SceneHandle{std::make_shared<const planner::Scene>(p.plan->goal)}; })
      .def("to_json", [](const PlanHandle& p) { return planner::planToJson(*p.plan) + "\n"; },
           "The PLAN.json text, as `m2r plan -o PLAN.json` writes it.")
      .def("__len__", [](const PlanHandle& p) { return p.plan->actions.size(); });
  m.def("load_plan", [](const std::string& path) { return PlanHandle{std::make_shared<const planner::Plan>(planner::loadPlan(path))}; },
        "path"_a, "Reads a PLAN.json; InputError on bad input.");
  m.def("parse_plan_json", [](const std::string& text, const std::string& source) {
    return PlanHandle{std::make_shared<const planner::Plan>(planner::parsePlanJson(text, source))};
  }, "text"_a, "source"_a = "<string>");

  py::class_<PlanOut>(m, "PlanResult", "What plan() found (the keys of `m2r plan --json`).")
      .def_readonly("verdict", &PlanOut::verdict, "'planned', 'goal infeasible', ... (planner::toString)")
      .def_readonly("feasible", &PlanOut::feasible)
      .def_readonly("reason", &PlanOut::reason)
      .def_readonly("lower_bound", &PlanOut::lower_bound)
      .def_readonly("optimal", &PlanOut::optimal)
      .def_readonly("expanded", &PlanOut::expanded)
      .def_readonly("evaluated", &PlanOut::evaluated, "evaluations of successors run (max_evaluations)")
      .def_readonly("planning_seconds", &PlanOut::planning_seconds)
      .def_readonly("seed", &PlanOut::seed)
      .def_readonly("plan", &PlanOut::plan, "m2r.Plan, or None without a plan")
      .def_readonly("final_scene", &PlanOut::final_scene, "m2r.Scene the plan ends in, or None")
      .def_property_readonly("actions", [](const PlanOut& r) -> py::object {
        if (r.plan.is_none()) return py::list();
        return r.plan.attr("actions");
      })
      .def("to_json", [](const PlanOut& r) -> std::string {
        if (r.plan.is_none()) throw py::value_error("no plan: " + r.verdict + " (" + r.reason + ")");
        return planner::planToJson(*r.plan.cast<const PlanHandle&>().plan) + "\n";
      }, "The PLAN.json text (ValueError without a plan).")
      .def("__bool__", [](const PlanOut& r) { return r.feasible; });

  m.def("plan", [](const py::object& start, const py::object& goal, std::uint64_t seed, double time_limit,
                   int max_evaluations, const py::object& module, bool every_undock_variant, double toppling_budget,
                   int full_budget_joints, double joint_time_limit, double drive_time_limit) {
    if (!(time_limit > 0) || !std::isfinite(time_limit)) throw py::value_error("time_limit: expected a positive finite number of seconds");
    const auto s = sceneArg(start, "start", module);
    const auto g = sceneArg(goal, "goal", module);
    planner::PlanRequest req;
    req.seed = seed;
    req.time_limit = time_limit;
    if (max_evaluations < 0) throw py::value_error("max_evaluations: expected 0 (no limit) or a positive count");
    req.max_evaluations = max_evaluations;
    req.every_undock_variant = every_undock_variant;
    req.toppling_budget = toppling_budget;  // planReconfiguration refuses a share outside [0, 1] (ValueError)
    req.full_budget_joints = full_budget_joints;  // and a negative count
    req.joints.time_limit = joint_time_limit;     // and a per-query limit that is not a positive number
    req.drive.time_limit = drive_time_limit;
    InterruptGuard guard;
    req.stop = guard.condition();
    planner::PlanResult r;
    {
      py::gil_scoped_release release;
      r = planner::planReconfiguration(*s, *g, req);
    }
    guard.raiseIfInterrupted();
    PlanOut o;
    o.verdict = planner::toString(r.verdict);
    o.reason = r.reason;
    o.feasible = r.feasible;
    o.optimal = r.optimal;
    o.lower_bound = r.lower_bound;
    o.expanded = r.expanded;
    o.evaluated = r.evaluated;
    o.planning_seconds = r.planning_seconds;
    o.seed = seed;
    const bool planned = r.verdict == planner::PlanVerdict::Planned;
    o.plan = planned ? py::cast(PlanHandle{std::make_shared<const planner::Plan>(std::move(r.plan))}) : py::none();
    o.final_scene = planned ? py::cast(SceneHandle{std::make_shared<const planner::Scene>(std::move(r.final_scene))}) : py::none();
    return o;
  }, "start"_a, "goal"_a, "seed"_a = 1, "time_limit"_a = 10.0, "max_evaluations"_a = 0, "module"_a = py::none(),
        "every_undock_variant"_a = false, "toppling_budget"_a = planner::PlanRequest{}.toppling_budget,
        "full_budget_joints"_a = planner::PlanRequest{}.full_budget_joints,
        "joint_time_limit"_a = planner::PlanRequest{}.joints.time_limit,
        "drive_time_limit"_a = planner::PlanRequest{}.drive.time_limit,
        "Plans the reconfiguration from start to goal (m2r.Scene objects or paths of scene/assembly files), as "
        "`m2r plan`. max_evaluations: a budget of successor evaluations (0: none), the same on every machine. "
        "every_undock_variant: each joint an undock may turn first is a move of its own (`m2r plan "
        "--every-undock-variant`). toppling_budget: the share of OMPL's budget for a joint path whose straight "
        "line topples (`m2r plan --toppling-budget`); full_budget_joints: joint paths of assemblies with more "
        "joints get that share too (`m2r plan --full-budget-joints`). joint_time_limit, drive_time_limit: seconds "
        "of OMPL per joint path and per drive (`m2r plan --joint-time-limit`, `--drive-time-limit`). Releases the GIL; Ctrl-C raises KeyboardInterrupt.");

  m.def("replay", [](const py::object& start, const PlanHandle& p, const py::object& module) {
    const auto s = sceneArg(start, "start", module);
    planner::ReplayResult r;
    {
      py::gil_scoped_release release;
      r = planner::replayPlan(*s, *p.plan);
    }
    return py::dict("ok"_a = r.ok, "step"_a = r.step, "instant"_a = r.instant, "what"_a = r.what, "checks"_a = r.checks);
  }, "start"_a, "plan"_a, "module"_a = py::none(),
        "Replays a plan with the replay's own checks (as `m2r replay`): ok, step, instant, what, checks.");
}

}  // namespace m2r::python
