// m2r.load_module, m2r.load_assembly, m2r.Assembly, m2r.ModuleSpec, forward kinematics, collision, export.
#include "bindings.hpp"
#include "handles.hpp"
#include "m2r/topology/collision.hpp"
#include "m2r/topology/export_mjcf.hpp"
#include "m2r/topology/export_urdf.hpp"
#include "m2r/topology/floor_contact.hpp"
#include "m2r/topology/forward_kinematics.hpp"

namespace m2r::python {

using namespace pybind11::literals;

namespace {

/// m2r.Kinematics: the result of forward_kinematics().
struct KinematicsResult {
  py::array_t<double> T_world_a, T_world_b;  // (n, 4, 4) per module
  py::array_t<double> T_world_body;          // (nbodies, 4, 4)
  py::array_t<double> p_world_com_body;      // (nbodies, 3)
  py::array_t<double> p_world_com;           // (3,)
  std::vector<std::vector<std::string>> body_frames;
  std::vector<double> body_mass;
};

/// m2r.CollisionResult.
struct CollisionOut {
  bool collision = false;
  std::vector<std::pair<std::string, std::string>> pairs;  // "m1.a.body", as m2r kinematics --json
};

Eigen::VectorXd jointArg(const AssemblyHandle& h, const py::handle& q, const char* name) {
  if (q.is_none()) return Eigen::VectorXd::Zero(h.assembly->size());
  py::object keep;
  return vectorArg(q, name, h.assembly->size(), keep);
}

KinematicsResult forward(const AssemblyHandle& h, const py::handle& q_obj) {
  const Eigen::VectorXd q = jointArg(h, q_obj, "q");
  const auto tree = h.tree();
  KinematicsData data(*tree);
  forwardKinematics(*tree, data, q);
  KinematicsResult r;
  std::vector<Eigen::Isometry3d> a, b;
  for (const auto& f : data.T_world_frame) {
    a.push_back(f[0]);
    b.push_back(f[1]);
  }
  r.T_world_a = posesToNumpy(a);
  r.T_world_b = posesToNumpy(b);
  r.T_world_body = posesToNumpy(data.T_world_body);
  Eigen::MatrixXd com(tree->numBodies(), 3);
  for (int k = 0; k < tree->numBodies(); ++k) {
    com.row(k) = data.p_world_com[static_cast<size_t>(k)].transpose();
    std::vector<std::string> frames;
    for (const FrameRef& f : tree->bodies[static_cast<size_t>(k)].frames) frames.push_back(tree->frameName(f));
    r.body_frames.push_back(frames);
    r.body_mass.push_back(tree->bodies[static_cast<size_t>(k)].mass);
  }
  r.p_world_com_body = toNumpy(com);
  r.p_world_com = toNumpy(Eigen::VectorXd(p_world_com(*tree, data)));
  return r;
}

CollisionOut collide(const AssemblyHandle& h, const py::handle& q_obj, bool first_only) {
  const Eigen::VectorXd q = jointArg(h, q_obj, "q");
  const auto tree = h.tree();
  const CollisionResult col = checkSelfCollision(*tree, q, CollisionRequest{.first_only = first_only});
  CollisionOut out;
  out.collision = col.collision;
  const ModuleSpec& spec = tree->spec();
  for (const CollisionPair& p : col.pairs)
    out.pairs.emplace_back(tree->frameName(p.frame_a) + "." +
                               spec.frames[static_cast<size_t>(p.frame_a.frame)].boxes[static_cast<size_t>(p.box_a)].name,
                           tree->frameName(p.frame_b) + "." +
                               spec.frames[static_cast<size_t>(p.frame_b.frame)].boxes[static_cast<size_t>(p.box_b)].name);
  return out;
}

py::dict boxDict(const Box& b) {
  return py::dict("name"_a = b.name, "center"_a = toNumpy(Eigen::VectorXd(b.center)),
                  "size"_a = toNumpy(Eigen::VectorXd(b.size)));
}

}  // namespace

void bindTopology(py::module_& m) {
  py::class_<ModuleSpec, std::shared_ptr<ModuleSpec>> spec(m, "ModuleSpec",
                                                           "A module type (docs/module-model.md); read-only.");
  spec.def_readonly("name", &ModuleSpec::name)
      .def_readonly("source", &ModuleSpec::source)
      .def_readonly("edge", &ModuleSpec::edge, "cube edge = lattice pitch, m")
      .def_property_readonly("mass", &ModuleSpec::mass, "kg, both frames")
      .def_property_readonly("effort", [](const ModuleSpec& s) { return s.joint.effort; }, "motor rating, N m")
      .def_property_readonly("velocity", [](const ModuleSpec& s) { return s.joint.velocity; }, "joint speed limit, rad/s")
      .def_property_readonly("lower", [](const ModuleSpec& s) { return s.joint.lower; }, "joint limit, rad")
      .def_property_readonly("upper", [](const ModuleSpec& s) { return s.joint.upper; }, "joint limit, rad")
      .def_property_readonly("joint_axis", [](const ModuleSpec& s) { return toNumpy(Eigen::VectorXd(s.joint.axis)); })
      .def_property_readonly("joint_point", [](const ModuleSpec& s) { return toNumpy(Eigen::VectorXd(s.joint.point)); })
      .def_readonly("orientation_step", &ModuleSpec::orientation_step, "rad per orientation step N")
      .def_readonly("collision_margin", &ModuleSpec::collision_margin, "m")
      .def_readonly("frame_friction", &ModuleSpec::frame_friction)
      .def_property_readonly("faces", [](const ModuleSpec& s) {
        py::list faces;
        for (const FaceSpec& f : s.faces)
          faces.append(py::dict("name"_a = f.name, "frame"_a = s.frames[static_cast<size_t>(f.frame)].name,
                                "role"_a = f.role == FaceRole::Active ? "active" : "passive",
                                "T_frame_face"_a = poseToNumpy(f.T_frame_face), "orientations"_a = f.orientations));
        return faces;
      }, "list of dicts: name, frame ('a'/'b'), role ('active'/'passive'), T_frame_face (4x4), orientations")
      .def_property_readonly("frames", [](const ModuleSpec& s) {
        py::list frames;
        for (const FrameSpec& f : s.frames) {
          py::list boxes;
          for (const Box& b : f.boxes) boxes.append(boxDict(b));
          frames.append(py::dict("name"_a = f.name, "mass"_a = f.mass, "com"_a = toNumpy(Eigen::VectorXd(f.com)),
                                 "inertia"_a = toNumpy(Eigen::MatrixXd(f.inertia)), "boxes"_a = boxes));
        }
        return frames;
      }, "list of two dicts (U_a, U_b): name, mass (kg), com (m), inertia (3x3 about the COM, kg m^2), boxes")
      .def_property_readonly("wheels", [](const ModuleSpec& s) {
        return py::dict("frame"_a = s.wheels.frame, "radius"_a = s.wheels.radius, "track"_a = s.wheels.track,
                        "max_speed"_a = s.wheels.max_speed, "friction"_a = s.wheels.friction,
                        "max_acceleration"_a = s.wheels.max_acceleration);
      })
      .def("face_index", &ModuleSpec::faceIndex, "face_name"_a, "index of the face with this name, or -1")
      .def("__repr__", [](const ModuleSpec& s) { return "<m2r.ModuleSpec '" + s.name + "' from " + s.source + ">"; });

  m.def("load_module", [](const std::string& path) { return std::make_shared<ModuleSpec>(loadModuleSpec(path)); },
        "path"_a, "Reads a module file (YAML, docs/module-model.md). Raises InputError on bad input.");
  m.def("default_module", [] { return std::make_shared<ModuleSpec>(defaultModuleSpec()); },
        "The built-in M²rBot module (modules/m2rbot.yaml).");

  py::class_<Connection>(m, "Connection", "A dock: C0 of module `active` onto face `face` of module `passive`.")
      .def_readonly("active", &Connection::active, "module index")
      .def_readonly("passive", &Connection::passive, "module index")
      .def_readonly("face", &Connection::face, "face index in the module spec")
      .def_readonly("orientation", &Connection::orientation, "N")
      .def_readonly("line", &Connection::line, "line in the assembly file (0 when built in code)")
      .def("__repr__", [](const Connection& c) {
        return "<m2r.Connection active=" + std::to_string(c.active) + " passive=" + std::to_string(c.passive) +
               " face=" + std::to_string(c.face) + " N=" + std::to_string(c.orientation) + ">";
      });

  py::class_<AssemblyHandle>(m, "Assembly", "A validated assembly (docs/assembly-format.md); read-only.")
      .def_property_readonly("name", [](const AssemblyHandle& h) { return h.assembly->name; })
      .def_property_readonly("source", [](const AssemblyHandle& h) { return h.assembly->source; })
      .def_property_readonly("ids", [](const AssemblyHandle& h) { return h.assembly->ids; },
                             "module ids; joint vectors follow this order")
      .def_property_readonly("base", [](const AssemblyHandle& h) { return h.assembly->base; }, "index of the base module")
      .def_property_readonly("support", [](const AssemblyHandle& h) { return std::string(toString(h.assembly->support)); },
                             "'floor' or 'base'")
      .def_property_readonly("T_world_base", [](const AssemblyHandle& h) { return poseToNumpy(h.assembly->T_world_base); })
      .def_property_readonly("spec", [](const AssemblyHandle& h) { return std::const_pointer_cast<ModuleSpec>(h.assembly->spec); })
      .def_property_readonly("connections", [](const AssemblyHandle& h) { return h.assembly->connections; })
      .def_property_readonly("docks", [](const AssemblyHandle& h) {
        const Assembly& a = *h.assembly;
        py::list docks;
        for (const Connection& c : a.connections)
          docks.append(py::dict("active"_a = a.ids[static_cast<size_t>(c.active)],
                                "passive"_a = a.ids[static_cast<size_t>(c.passive)],
                                "face"_a = a.spec->face(c.face).name, "orientation"_a = c.orientation, "line"_a = c.line));
        return docks;
      }, "list of dicts: active (id), passive (id), face (name), orientation, line — the file's connections")
      .def_property_readonly("tree_connections", [](const AssemblyHandle& h) { return h.assembly->tree_connections; })
      .def_property_readonly("loop_connections", [](const AssemblyHandle& h) { return h.assembly->loop_connections; })
      .def_property_readonly("cells", [](const AssemblyHandle& h) {
        Eigen::MatrixXd c(h.assembly->size(), 3);
        for (int i = 0; i < h.assembly->size(); ++i) c.row(i) = h.assembly->cells[static_cast<size_t>(i)].cast<double>().transpose();
        return toNumpy(c);
      }, "(n, 3) lattice cell of each module, units of edge, base frame")
      .def_property_readonly("is_tree", [](const AssemblyHandle& h) { return h.assembly->isTree(); })
      .def_property_readonly("num_bodies", [](const AssemblyHandle& h) { return h.tree()->numBodies(); })
      .def("index_of", [](const AssemblyHandle& h, const std::string& id) { return h.assembly->indexOf(id); }, "id"_a)
      .def("describe", [](const AssemblyHandle& h, int k) {
        if (k < 0 || k >= static_cast<int>(h.assembly->connections.size())) throw py::index_error("connection index out of range");
        return h.assembly->describe(h.assembly->connections[static_cast<size_t>(k)]);
      }, "connection"_a)
      .def("to_yaml", [](const AssemblyHandle& h) { return assemblyToYaml(*h.assembly); })
      .def("to_json", [](const AssemblyHandle& h) { return assemblyToJson(*h.assembly); })
      .def("__len__", [](const AssemblyHandle& h) { return h.assembly->size(); })
      .def("__repr__", [](const AssemblyHandle& h) {
        return "<m2r.Assembly '" + h.assembly->name + "' (" + std::to_string(h.assembly->size()) + " modules)>";
      });

  m.def("load_assembly", [](const std::string& path, const py::object& module) {
    AssemblyLoadOptions o;
    if (!module.is_none()) o.default_spec = module.cast<std::shared_ptr<ModuleSpec>>();
    return AssemblyHandle{std::make_shared<const Assembly>(loadAssembly(path, o))};
  }, "path"_a, "module"_a = py::none(),
        "Reads and validates an assembly file (YAML or JSON). `module`: the ModuleSpec for files that name none "
        "(default the built-in M²rBot). Raises InputError naming the file, line and value.");
  m.def("parse_assembly", [](const std::string& text, const std::string& source) {
    return AssemblyHandle{std::make_shared<const Assembly>(parseAssembly(text, source))};
  }, "text"_a, "source"_a = "<string>", "An assembly from YAML/JSON text; `source` names it in messages.");

  py::class_<KinematicsResult>(m, "Kinematics", "Forward kinematics at one joint vector (world frame, m).")
      .def_readonly("T_world_a", &KinematicsResult::T_world_a, "(n, 4, 4): U_a of every module")
      .def_readonly("T_world_b", &KinematicsResult::T_world_b, "(n, 4, 4): U_b of every module")
      .def_readonly("T_world_body", &KinematicsResult::T_world_body, "(nbodies, 4, 4): link bodies, tree order")
      .def_readonly("p_world_com_body", &KinematicsResult::p_world_com_body, "(nbodies, 3): each body's COM")
      .def_readonly("p_world_com", &KinematicsResult::p_world_com, "(3,): the assembly's COM")
      .def_readonly("body_frames", &KinematicsResult::body_frames, "frame names of each body ('m1.a', ...)")
      .def_readonly("body_mass", &KinematicsResult::body_mass, "kg per body");
  m.def("forward_kinematics", &forward, "assembly"_a, "q"_a = py::none(),
        "Poses of every module frame and link body at motor angles q (rad, module order; default zeros), the "
        "base's U_a at the file's base_pose (as `m2r kinematics --json`).");

  py::class_<CollisionOut>(m, "CollisionResult")
      .def_readonly("collision", &CollisionOut::collision)
      .def_readonly("pairs", &CollisionOut::pairs, "overlapping boxes as ('m1.a.body', 'm3.b.base') pairs")
      .def("__bool__", [](const CollisionOut& c) { return c.collision; });
  m.def("check_collision", &collide, "assembly"_a, "q"_a = py::none(), "first_only"_a = false,
        "Self-collision (FCL, boxes shrunk by the collision margin) at motor angles q (default zeros).");

  m.def("export_urdf", [](const AssemblyHandle& h) { return exportUrdf(*h.tree()); }, "assembly"_a,
        "URDF text (docs/export.md); InputError for a loop assembly.");
  m.def("export_mjcf", [](const AssemblyHandle& h) { return exportMjcf(*h.tree()); }, "assembly"_a,
        "MJCF (MuJoCo XML) text (docs/export.md); loops as weld equalities.");
}

}  // namespace m2r::python
