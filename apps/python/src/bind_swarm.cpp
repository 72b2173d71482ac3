// The swarm simulator: worlds, m2r.simulate (as `m2r simulate --json`), recordings.
#include "bindings.hpp"
#include "scene_handle.hpp"
#include "m2r/planner/plan.hpp"
#include "m2r/swarm/recording.hpp"
#include "m2r/swarm/simulator.hpp"
#include "m2r/swarm/world.hpp"

namespace m2r::python {

using namespace pybind11::literals;

namespace {

py::dict eventDict(const swarm::RecordedEvent& e) {
  return py::dict("t"_a = e.t, "type"_a = e.type, "active"_a = e.active, "passive"_a = e.passive, "face"_a = e.face,
                  "orientation"_a = e.orientation, "module"_a = e.module, "detail"_a = e.detail, "line"_a = e.line);
}

}  // namespace

void bindSwarm(py::module_& m) {
  py::class_<WorldHandle>(m, "World", "A world for the swarm simulator (docs/world-format.md).")
      .def_property_readonly("source", [](const WorldHandle& w) { return w.world->source; })
      .def_property_readonly("scene", [](const WorldHandle& w) { return SceneHandle{std::make_shared<const planner::Scene>(w.world->scene)}; })
      .def_property_readonly("time_step", [](const WorldHandle& w) { return w.world->simulation.time_step; })
      .def_property_readonly("seed", [](const WorldHandle& w) { return w.world->simulation.seed; })
      .def_property_readonly("duration", [](const WorldHandle& w) { return w.world->simulation.duration; })
      .def_property_readonly("record_rate", [](const WorldHandle& w) { return w.world->simulation.record_rate; })
      .def_property_readonly("behaviour", [](const WorldHandle& w) { return std::string(swarm::toString(w.world->simulation.behaviour)); })
      .def_property_readonly("goal_kind", [](const WorldHandle& w) {
        switch (w.world->goal.kind) {
          case swarm::GoalSpec::Kind::None: return "none";
          case swarm::GoalSpec::Kind::Scene: return "scene";
          case swarm::GoalSpec::Kind::Copies: return "copies";
        }
        return "none";
      })
      .def("to_yaml", [](const WorldHandle& w) { return swarm::worldToYaml(*w.world); })
      .def("__repr__", [](const WorldHandle& w) { return "<m2r.World " + w.world->source + ">"; });
  m.def("load_world", [](const std::string& path) { return WorldHandle{std::make_shared<const swarm::World>(swarm::loadWorld(path))}; },
        "path"_a, "Reads and validates a world file; InputError on bad input.");

  m.def("simulate", [](const WorldHandle& w, const std::string& physics, const py::object& seed, const py::object& duration,
                       int threads, const py::object& record, const py::object& plan, const py::object& goal,
                       double time_limit, int max_replans) {
    swarm::SimulateOptions opt;
    try {
      opt.physics = swarm::parsePhysicsKind(physics);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(std::string("physics: ") + e.what());
    }
    if (!plan.is_none() && !goal.is_none()) throw py::value_error("plan and goal: give one of them, not both");
    if (!seed.is_none()) opt.seed = seed.cast<std::uint64_t>();
    if (!duration.is_none()) {
      const double d = duration.cast<double>();
      if (!(d > 0) || d > swarm::kMaxSimDuration)
        throw py::value_error("duration: expected a positive number of seconds up to 1e7");
      opt.duration = d;
    }
    opt.threads = threads;
    if (!record.is_none()) opt.record = py::str(py::module_::import("os").attr("fspath")(record));
    opt.max_replans = max_replans;
    opt.planning.seed = opt.seed.value_or(w.world->simulation.seed);
    opt.planning.time_limit = time_limit;
    if (!plan.is_none()) {
      if (py::isinstance<py::str>(plan)) {
        opt.plan = planner::loadPlan(plan.cast<std::string>());
      } else {
        opt.plan = planner::parsePlanJson(plan.attr("to_json")().cast<std::string>(), "<plan>");
      }
    }
    if (!goal.is_none()) {
      swarm::GoalSpec g;
      g.kind = swarm::GoalSpec::Kind::Scene;
      if (py::isinstance<SceneHandle>(goal)) {
        g.scene = *goal.cast<const SceneHandle&>().scene;
        g.source = g.scene.source;
      } else {
        planner::SceneLoadOptions so;
        so.default_spec = w.world->scene.spec;
        g.source = py::str(py::module_::import("os").attr("fspath")(goal));
        g.scene = planner::loadSceneOrAssembly(g.source, so);
      }
      opt.goal = g;
    }
    InterruptGuard guard;
    opt.stop = guard.condition();
    swarm::SimResult r;
    {
      py::gil_scoped_release release;
      r = swarm::simulate(*w.world, opt);
    }
    guard.raiseIfInterrupted();
    py::dict out = jsonLoads(swarm::resultToJson(r));
    return out;
  }, "world"_a, "physics"_a = "planar", "seed"_a = py::none(), "duration"_a = py::none(), "threads"_a = 0,
        "record"_a = py::none(), "plan"_a = py::none(), "goal"_a = py::none(), "time_limit"_a = 10.0, "max_replans"_a = 5,
        "Runs the world (as `m2r simulate`): plan (an m2r.Plan or a PLAN.json path) or goal (an m2r.Scene or a "
        "path), else the world's own goal. Returns the dict `m2r simulate --json` prints. Releases the GIL; "
        "Ctrl-C ends the run (the recording is finished) and raises KeyboardInterrupt.");

  py::class_<RecordingHandle>(m, "Recording", "A simulation recording (docs/recording-format.md).")
      .def_property_readonly("source", [](const RecordingHandle& r) { return r.recording->source; })
      .def_property_readonly("physics", [](const RecordingHandle& r) { return r.recording->header.physics; })
      .def_property_readonly("seed", [](const RecordingHandle& r) { return r.recording->header.seed; })
      .def_property_readonly("time_step", [](const RecordingHandle& r) { return r.recording->header.time_step; })
      .def_property_readonly("record_period", [](const RecordingHandle& r) { return r.recording->header.record_period; })
      .def_property_readonly("modules", [](const RecordingHandle& r) { return r.recording->header.modules; })
      .def_property_readonly("scene", [](const RecordingHandle& r) {
        return SceneHandle{std::make_shared<const planner::Scene>(r.recording->header.scene)};
      })
      .def_property_readonly("times", [](const RecordingHandle& r) {
        Eigen::VectorXd t(static_cast<Eigen::Index>(r.recording->frames.size()));
        for (size_t k = 0; k < r.recording->frames.size(); ++k) t[static_cast<Eigen::Index>(k)] = r.recording->frames[k].t;
        return toNumpy(t);
      }, "s, one per frame")
      .def_property_readonly("events", [](const RecordingHandle& r) {
        py::list out;
        for (const swarm::RecordedEvent& e : r.recording->events) out.append(eventDict(e));
        return out;
      })
      .def_property_readonly("end", [](const RecordingHandle& r) { return jsonLoads(r.recording->end.json).cast<py::dict>(); },
                             "the end line's metrics (dict)")
      .def("state_at", [](const RecordingHandle& r, py::ssize_t frame) {
        const auto n = static_cast<py::ssize_t>(r.recording->frames.size());
        if (frame < 0) frame += n;
        if (frame < 0 || frame >= n) throw py::index_error("frame out of range");
        swarm::RecordingCursor c(*r.recording);
        c.advanceTo(static_cast<std::size_t>(frame));
        Eigen::VectorXd alpha = Eigen::Map<const Eigen::VectorXd>(c.alpha.data(), static_cast<Eigen::Index>(c.alpha.size()));
        return py::make_tuple(posesToNumpy(c.T_world_module), toNumpy(alpha));
      }, "frame"_a, "(T_world_module (n, 4, 4), alpha (n,)) of every module at that frame")
      .def("__len__", [](const RecordingHandle& r) { return r.recording->frames.size(); });
  m.def("read_recording", [](const std::string& path) {
    return RecordingHandle{std::make_shared<const swarm::Recording>(swarm::readRecording(path))};
  }, "path"_a, "Reads a recording; InputError on bad input (truncated, malformed, ...).");
  m.def("check_recording", [](const RecordingHandle& r) {
    const swarm::RecordingCheck c = swarm::checkRecording(*r.recording);
    return py::dict("ok"_a = c.ok, "frames"_a = c.frames, "events"_a = c.events, "t"_a = c.t, "line"_a = c.line,
                    "violation"_a = c.violation);
  }, "recording"_a, "Re-checks a recording independently (as `m2r replay --recording`).");
}

}  // namespace m2r::python
