// m2r.Model / m2r.Data and the dynamics algorithms (Pinocchio's shape: free functions of (model, data, ...)
// that write into data and return the result), the paper's global form, the floating base, contact statics
// on the floor, loop constraints and torque feasibility.
#include "bindings.hpp"
#include "handles.hpp"
#include "m2r/dynamics/aba.hpp"
#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/coriolis.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/feasibility.hpp"
#include "m2r/dynamics/floating_base.hpp"
#include "m2r/dynamics/global_form.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/loop_constraints.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "m2r/dynamics/static_holding.hpp"
#include "m2r/dynamics/trajectory.hpp"

namespace m2r::python {

using namespace pybind11::literals;
using dynamics::Data;
using dynamics::FloatingData;
using dynamics::Model;

namespace {

// Argument names in messages. Joint-space arguments have shape (nq,) ((7 + nq,) / (6 + nq,) for the floating
// base), float64; zero-copy when contiguous.
const char* kQ = "q";
const char* kV = "v";
const char* kA = "a";
const char* kTau = "tau";

py::dict feasibilityDict(const Model& model, const dynamics::FeasibilityResult& r) {
  auto instant = [&](const dynamics::JointInstant& w) -> py::object {
    if (w.joint < 0) return py::none();
    return py::dict("joint"_a = model.joint_names[static_cast<size_t>(w.joint)], "t"_a = w.t, "tau"_a = w.tau);
  };
  py::dict d("feasible"_a = r.feasible, "rating"_a = toNumpy(r.rating), "peak"_a = toNumpy(r.peak),
             "margin"_a = toNumpy(r.margin), "worst"_a = instant(r.worst), "max_scale"_a = r.max_scale,
             "scale_limit"_a = r.scale_limit, "first_violation"_a = instant(r.first_violation),
             "samples"_a = r.t.size(), "speed_limit"_a = toNumpy(r.speed_limit), "speed_peak"_a = toNumpy(r.speed_peak),
             "within_speed_limit"_a = r.within_speed_limit,
             "load_ratio"_a = r.rating.size() ? (r.peak.array() / r.rating.array()).maxCoeff() : 0.0);
  d["t"] = toNumpy(Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(r.t.data(), static_cast<Eigen::Index>(r.t.size()))));
  d["tau"] = toNumpy(r.tau);
  return d;
}

dynamics::FeasibilityRequest feasibilityRequest(const py::handle& gravity) {
  dynamics::FeasibilityRequest req;
  req.gravity = vec3Arg(gravity, "gravity", dynamics::kStandardGravity);
  return req;
}

dynamics::JointTrajectory trajectoryArg(const Model& model, const py::handle& t, const py::handle& q,
                                        const py::handle& qd, const py::handle& qdd) {
  dynamics::JointTrajectory traj;
  py::object keep;
  const ConstVecMap tv = vectorArg(t, "t", -1, keep);
  traj.t.assign(tv.data(), tv.data() + 0);
  for (Eigen::Index k = 0; k < tv.size(); ++k) traj.t.push_back(tv[k]);
  const Eigen::Index n = tv.size();
  traj.q = matrixArg(q, "q", n, model.nq);
  traj.qd = qd.is_none() ? Eigen::MatrixXd::Zero(n, model.nq) : matrixArg(qd, "qd", n, model.nq);
  traj.qdd = qdd.is_none() ? Eigen::MatrixXd::Zero(n, model.nq) : matrixArg(qdd, "qdd", n, model.nq);
  for (Eigen::Index k = 1; k < n; ++k)
    if (!(traj.t[static_cast<size_t>(k)] > traj.t[static_cast<size_t>(k - 1)]))
      throw py::value_error("t: must increase strictly (t[" + std::to_string(k) + "] <= t[" + std::to_string(k - 1) + "])");
  return traj;
}

struct ContactOut {
  std::string status;
  bool feasible = false, stable = false;
  double load_ratio = 0;
  py::object binding_joint;
  py::array_t<double> tau, rating, margin;
  py::array_t<double> contact_points, contact_forces;  // (k, 3) world
  std::vector<int> contact_bodies;
  std::vector<std::string> contact_frames;
  std::vector<py::array_t<double>> loop_wrenches;
  double residual = 0;
  std::string rest_status, rest_reason;
  double rest_margin = 0;
  py::array_t<double> T_world_base, p_world_com;
};

ContactOut contactOut(const Model& model, const dynamics::ContactStaticsResult& r) {
  ContactOut o;
  o.status = dynamics::toString(r.status);
  o.feasible = r.feasible;
  o.stable = r.stable;
  o.load_ratio = r.load_ratio;
  o.binding_joint = r.binding_joint >= 0 ? py::object(py::str(model.joint_names[static_cast<size_t>(r.binding_joint)]))
                                         : py::object(py::none());
  o.tau = toNumpy(r.tau);
  o.rating = toNumpy(r.rating);
  o.margin = toNumpy(r.margin);
  Eigen::MatrixXd p(static_cast<Eigen::Index>(r.forces.size()), 3), f(static_cast<Eigen::Index>(r.forces.size()), 3);
  for (size_t k = 0; k < r.forces.size(); ++k) {
    p.row(static_cast<Eigen::Index>(k)) = r.forces[k].contact.p_world.transpose();
    f.row(static_cast<Eigen::Index>(k)) = r.forces[k].force_world.transpose();
    o.contact_bodies.push_back(r.forces[k].contact.body);
    o.contact_frames.push_back(model.tree->frameName({r.forces[k].contact.module, r.forces[k].contact.frame}));
  }
  o.contact_points = toNumpy(p);
  o.contact_forces = toNumpy(f);
  for (const Vector6d& w : r.loop_wrenches) o.loop_wrenches.push_back(toNumpy(Eigen::VectorXd(w)));
  o.residual = r.residual;
  o.rest_status = toString(r.rest.status);
  o.rest_reason = r.rest.reason;
  o.rest_margin = r.rest.margin;
  o.T_world_base = poseToNumpy(r.rest.T_world_base);
  o.p_world_com = toNumpy(Eigen::VectorXd(r.rest.p_world_com));
  return o;
}

dynamics::ContactStaticsRequest contactRequest(const Model& model, const py::handle& rating, const py::handle& gravity) {
  dynamics::ContactStaticsRequest req;
  req.gravity = vec3Arg(gravity, "gravity", dynamics::kStandardGravity);
  if (!rating.is_none()) {
    if (py::isinstance<py::float_>(rating) || py::isinstance<py::int_>(rating)) {
      req.rating = Eigen::VectorXd::Constant(model.nq, rating.cast<double>());
    } else {
      py::object keep;
      req.rating = vectorArg(rating, "rating", model.nq, keep);
    }
  }
  return req;
}

}  // namespace

void bindDynamics(py::module_& m) {
  m.attr("STANDARD_GRAVITY") = toNumpy(Eigen::VectorXd(dynamics::kStandardGravity));

  py::class_<Model, std::shared_ptr<Model>> model_class(m, "Model",
      "The dynamic model of an assembly (dynamics/model.hpp): immutable. Joint-space vectors are in module "
      "order (the assembly file's), motor angles in rad.");
  model_class.def_readonly("nq", &Model::nq)
      .def_readonly("nbodies", &Model::nbodies)
      .def_readonly("joint_names", &Model::joint_names, "module ids")
      .def_property_readonly("effort", [](const Model& md) { return toNumpy(md.effort); }, "rated torque per joint, N m")
      .def_property_readonly("lower", [](const Model& md) { return toNumpy(md.lower); }, "rad")
      .def_property_readonly("upper", [](const Model& md) { return toNumpy(md.upper); }, "rad")
      .def_property_readonly("velocity_limit", [](const Model& md) { return toNumpy(md.velocity_limit); }, "rad/s")
      .def_readonly("parent", &Model::parent, "parent body per body (-1 for the root)")
      .def_readonly("module", &Model::module, "module whose joint moves each body (-1 for the root)")
      .def_readonly("sign", &Model::sign, "q_tree = sign * alpha (Eq. 12)")
      .def_readonly("mass", &Model::mass, "kg per body")
      .def_readonly("body_of_module", &Model::body_of_module)
      .def_property_readonly("T_world_root", [](const Model& md) { return poseToNumpy(md.T_world_root); })
      .def_property_readonly("num_loops", [](const Model& md) { return static_cast<int>(md.loops.size()); })
      .def("total_mass", &Model::totalMass, "kg")
      .def("__repr__", [](const Model& md) {
        return "<m2r.Model nq=" + std::to_string(md.nq) + " nbodies=" + std::to_string(md.nbodies) +
               " loops=" + std::to_string(md.loops.size()) + ">";
      });

  m.def("build_model", [](const AssemblyHandle& h) { return std::make_shared<Model>(dynamics::buildModel(h.tree())); },
        "assembly"_a,
        "The dynamic model, root fixed at the assembly's base_pose. A loop assembly's model is its spanning "
        "tree's with the closing docks as constraints (loop_* functions, contact_statics).");

  py::class_<Data>(m, "Data",
      "Workspace of the dynamics algorithms, sized once for a Model (one per thread). Results are read-only "
      "views of its buffers, valid until the next call that writes them.")
      .def(py::init<const Model&>(), "model"_a)
      .def_property_readonly("tau", [](const py::object& self) { return viewOf(self.cast<const Data&>().tau, self); })
      .def_property_readonly("M", [](const py::object& self) { return viewOf(self.cast<const Data&>().M, self); })
      .def_property_readonly("C", [](const py::object& self) { return viewOf(self.cast<const Data&>().C, self); })
      .def_property_readonly("ddq", [](const py::object& self) { return viewOf(self.cast<const Data&>().ddq, self); })
      .def_property_readonly("g", [](const py::object& self) { return viewOf(self.cast<const Data&>().g, self); })
      .def_property_readonly("nle", [](const py::object& self) { return viewOf(self.cast<const Data&>().nle, self); })
      .def_property_readonly("base_wrench", [](const Data& d) { return toNumpy(Eigen::VectorXd(d.F[0])); },
                             "after rnea(): the wrench [f; n] the world applies to the root, root frame (N, N m)")
      .def_property_readonly("T_parent_body", [](const Data& d) { return posesToNumpy(d.T_parent_body); });
  model_class.def("create_data", [](const Model& md) { return Data(md); }, "A Data sized for this model.");

  // The hot path: no keyword-dictionary work beyond pybind11's, arguments mapped without copies.
  m.def("rnea", [](const Model& md, Data& d, const py::handle& q, const py::handle& v, const py::handle& a,
                   const py::handle& gravity) {
    py::object k1, k2, k3;
    const ConstVecMap mq = vectorArg(q, kQ, md.nq, k1), mv = vectorArg(v, kV, md.nq, k2), ma = vectorArg(a, kA, md.nq, k3);
    return toNumpy(dynamics::rnea(md, d, mq, mv, ma, vec3Arg(gravity, "gravity", dynamics::kStandardGravity)));
  }, "model"_a, "data"_a, "q"_a, "v"_a, "a"_a, "gravity"_a = py::none(),
        "Inverse dynamics tau = M(q) a + C(q, v) v + N(q) (N m, module order); also in data.tau. gravity: world "
        "frame, m/s^2 (default [0, 0, -9.81]).");
  m.def("crba", [](const Model& md, Data& d, const py::handle& q) {
    py::object k1;
    return toNumpy(dynamics::crba(md, d, vectorArg(q, kQ, md.nq, k1)));
  }, "model"_a, "data"_a, "q"_a, "Joint-space mass matrix M(q) (nq x nq, kg m^2, both triangles); also in data.M.");
  m.def("coriolis", [](const Model& md, Data& d, const py::handle& q, const py::handle& v) {
    py::object k1, k2;
    return toNumpy(dynamics::coriolisMatrix(md, d, vectorArg(q, kQ, md.nq, k1), vectorArg(v, kV, md.nq, k2)));
  }, "model"_a, "data"_a, "q"_a, "v"_a,
        "Coriolis matrix C(q, v) (N m s) with dM/dt - 2C skew-symmetric (Pinocchio's computeCoriolisMatrix); "
        "also in data.C.");
  m.def("aba", [](const Model& md, Data& d, const py::handle& q, const py::handle& v, const py::handle& tau,
                  const py::handle& gravity) {
    py::object k1, k2, k3;
    return toNumpy(dynamics::aba(md, d, vectorArg(q, kQ, md.nq, k1), vectorArg(v, kV, md.nq, k2),
                                 vectorArg(tau, kTau, md.nq, k3), vec3Arg(gravity, "gravity", dynamics::kStandardGravity)));
  }, "model"_a, "data"_a, "q"_a, "v"_a, "tau"_a, "gravity"_a = py::none(),
        "Forward dynamics: joint accelerations (rad/s^2) for torques tau; also in data.ddq.");
  m.def("gravity", [](const Model& md, Data& d, const py::handle& q, const py::handle& gravity) {
    py::object k1;
    return toNumpy(dynamics::gravity(md, d, vectorArg(q, kQ, md.nq, k1), vec3Arg(gravity, "gravity", dynamics::kStandardGravity)));
  }, "model"_a, "data"_a, "q"_a, "gravity"_a = py::none(), "Gravity torques N(q) (N m); also in data.g.");
  m.def("nonlinear_effects", [](const Model& md, Data& d, const py::handle& q, const py::handle& v, const py::handle& gravity) {
    py::object k1, k2;
    return toNumpy(dynamics::nonlinearEffects(md, d, vectorArg(q, kQ, md.nq, k1), vectorArg(v, kV, md.nq, k2),
                                              vec3Arg(gravity, "gravity", dynamics::kStandardGravity)));
  }, "model"_a, "data"_a, "q"_a, "v"_a, "gravity"_a = py::none(), "C(q, v) v + N(q) (N m); also in data.nle.");
  m.def("static_holding_torques", [](const Model& md, Data& d, const py::handle& q, const py::handle& gravity) {
    py::object k1;
    return toNumpy(dynamics::staticHoldingTorques(md, d, vectorArg(q, kQ, md.nq, k1),
                                                  vec3Arg(gravity, "gravity", dynamics::kStandardGravity)));
  }, "model"_a, "data"_a, "q"_a, "gravity"_a = py::none(), "Torques that hold the assembly still at q (N m).");

  // ---- The paper's global form (dynamics/global_form.hpp) ----
  py::class_<dynamics::GlobalForm>(m, "GlobalForm",
      "The paper's matrices (Eq. 18-25) for one state, sized once for a model; dense, O(n^3): the reference.")
      .def(py::init<const Model&>(), "model"_a)
      .def_property_readonly("M", [](const py::object& s) { return viewOf(s.cast<const dynamics::GlobalForm&>().M, s); })
      .def_property_readonly("C", [](const py::object& s) { return viewOf(s.cast<const dynamics::GlobalForm&>().C, s); })
      .def_property_readonly("N", [](const py::object& s) { return viewOf(s.cast<const dynamics::GlobalForm&>().N, s); })
      .def_property_readonly("tau", [](const py::object& s) { return viewOf(s.cast<const dynamics::GlobalForm&>().tau, s); })
      .def_property_readonly("s", [](const py::object& s) { return viewOf(s.cast<const dynamics::GlobalForm&>().s, s); })
      .def_property_readonly("Mb", [](const py::object& s) { return viewOf(s.cast<const dynamics::GlobalForm&>().Mb, s); })
      .def_property_readonly("Gamma", [](const py::object& s) { return viewOf(s.cast<const dynamics::GlobalForm&>().Gamma, s); })
      .def_property_readonly("G", [](const py::object& s) { return viewOf(s.cast<const dynamics::GlobalForm&>().G, s); })
      .def_property_readonly("P0", [](const py::object& s) { return viewOf(s.cast<const dynamics::GlobalForm&>().P0, s); })
      .def_property_readonly("V", [](const py::object& s) { return viewOf(s.cast<const dynamics::GlobalForm&>().V, s); });
  m.def("global_form", [](const Model& md, dynamics::GlobalForm& gf, const py::handle& q, const py::handle& v,
                          const py::handle& gravity) {
    py::object k1, k2;
    dynamics::globalForm(md, gf, vectorArg(q, kQ, md.nq, k1), vectorArg(v, kV, md.nq, k2),
                         vec3Arg(gravity, "gravity", dynamics::kStandardGravity));
    return py::make_tuple(toNumpy(gf.M), toNumpy(gf.C), toNumpy(gf.N));
  }, "model"_a, "gf"_a, "q"_a, "v"_a, "gravity"_a = py::none(),
        "(M, C, N) of the paper's Eq. 23-25 (module order; its C is not the skew-symmetric one, C v agrees).");
  m.def("global_inverse_dynamics", [](const Model& md, dynamics::GlobalForm& gf, const py::handle& q,
                                      const py::handle& v, const py::handle& a, const py::handle& gravity) {
    py::object k1, k2, k3;
    return toNumpy(dynamics::globalInverseDynamics(md, gf, vectorArg(q, kQ, md.nq, k1), vectorArg(v, kV, md.nq, k2),
                                                   vectorArg(a, kA, md.nq, k3),
                                                   vec3Arg(gravity, "gravity", dynamics::kStandardGravity)));
  }, "model"_a, "gf"_a, "q"_a, "v"_a, "a"_a, "gravity"_a = py::none(), "tau through Eq. 18-21 literally.");

  // ---- Floating base (dynamics/floating_base.hpp): q = [p; quat (x, y, z, w); alpha], v = [v; w; alpha dot] ----
  py::class_<FloatingData>(m, "FloatingData", "Workspace of the floating-base algorithms (6 + nq velocities).")
      .def(py::init<const Model&>(), "model"_a)
      .def_property_readonly("tau", [](const py::object& s) { return viewOf(s.cast<const FloatingData&>().tau, s); })
      .def_property_readonly("M", [](const py::object& s) { return viewOf(s.cast<const FloatingData&>().M, s); })
      .def_property_readonly("ddq", [](const py::object& s) { return viewOf(s.cast<const FloatingData&>().ddq, s); })
      .def_property_readonly("g", [](const py::object& s) { return viewOf(s.cast<const FloatingData&>().g, s); });
  m.def("floating_configuration", [](const Model& md, const py::handle& T, const py::handle& alpha) {
    py::object k1;
    return toNumpy(dynamics::floatingConfiguration(md, poseArg(T, "T_world_root"), vectorArg(alpha, "alpha", md.nq, k1)));
  }, "model"_a, "T_world_root"_a, "alpha"_a, "q = [p (3); quaternion x, y, z, w (4); alpha (nq)].");
  m.def("floating_root_pose", [](const Model& md, const py::handle& q) {
    py::object k1;
    return poseToNumpy(dynamics::floatingRootPose(md, vectorArg(q, kQ, md.nq + 7, k1)));
  }, "model"_a, "q"_a);
  m.def("rnea_floating", [](const Model& md, FloatingData& d, const py::handle& q, const py::handle& v,
                            const py::handle& a, const py::handle& gravity) {
    py::object k1, k2, k3;
    return toNumpy(dynamics::rneaFloating(md, d, vectorArg(q, kQ, md.nq + 7, k1), vectorArg(v, kV, md.nq + 6, k2),
                                          vectorArg(a, kA, md.nq + 6, k3),
                                          vec3Arg(gravity, "gravity", dynamics::kStandardGravity)));
  }, "model"_a, "data"_a, "q"_a, "v"_a, "a"_a, "gravity"_a = py::none(),
        "Floating-base inverse dynamics: [f_root; n_root; tau] (6 + nq; root frame).");
  m.def("crba_floating", [](const Model& md, FloatingData& d, const py::handle& q) {
    py::object k1;
    return toNumpy(dynamics::crbaFloating(md, d, vectorArg(q, kQ, md.nq + 7, k1)));
  }, "model"_a, "data"_a, "q"_a, "Floating-base mass matrix, (6 + nq)^2.");
  m.def("aba_floating", [](const Model& md, FloatingData& d, const py::handle& q, const py::handle& v,
                           const py::handle& tau, const py::handle& gravity) {
    py::object k1, k2, k3;
    return toNumpy(dynamics::abaFloating(md, d, vectorArg(q, kQ, md.nq + 7, k1), vectorArg(v, kV, md.nq + 6, k2),
                                         vectorArg(tau, kTau, md.nq + 6, k3),
                                         vec3Arg(gravity, "gravity", dynamics::kStandardGravity)));
  }, "model"_a, "data"_a, "q"_a, "v"_a, "tau"_a, "gravity"_a = py::none(), "Floating-base forward dynamics (6 + nq).");
  m.def("gravity_floating", [](const Model& md, FloatingData& d, const py::handle& q, const py::handle& gravity) {
    py::object k1;
    return toNumpy(dynamics::gravityFloating(md, d, vectorArg(q, kQ, md.nq + 7, k1),
                                             vec3Arg(gravity, "gravity", dynamics::kStandardGravity)));
  }, "model"_a, "data"_a, "q"_a, "gravity"_a = py::none());

  // ---- Contact statics on the floor (dynamics/contact_statics.hpp) ----
  py::class_<ContactOut>(m, "ContactStaticsResult", "The assembly rested on the floor and its contact statics LP.")
      .def_readonly("status", &ContactOut::status, "'feasible', 'overloaded', 'unstable' or 'no equilibrium'")
      .def_readonly("feasible", &ContactOut::feasible)
      .def_readonly("stable", &ContactOut::stable)
      .def_readonly("load_ratio", &ContactOut::load_ratio, "s* = min max |tau_i| / rating_i (inf without equilibrium)")
      .def_readonly("binding_joint", &ContactOut::binding_joint, "module id attaining s*, or None")
      .def_readonly("tau", &ContactOut::tau, "N m, module order")
      .def_readonly("rating", &ContactOut::rating)
      .def_readonly("margin", &ContactOut::margin)
      .def_readonly("contact_points", &ContactOut::contact_points, "(k, 3) world, m")
      .def_readonly("contact_forces", &ContactOut::contact_forces, "(k, 3) floor on robot, world, N")
      .def_readonly("contact_bodies", &ContactOut::contact_bodies)
      .def_readonly("contact_frames", &ContactOut::contact_frames)
      .def_readonly("loop_wrenches", &ContactOut::loop_wrenches)
      .def_readonly("residual", &ContactOut::residual)
      .def_readonly("rest_status", &ContactOut::rest_status)
      .def_readonly("rest_reason", &ContactOut::rest_reason)
      .def_readonly("rest_margin", &ContactOut::rest_margin, "m")
      .def_readonly("T_world_base", &ContactOut::T_world_base, "the rested base pose")
      .def_readonly("p_world_com", &ContactOut::p_world_com);
  m.def("contact_statics", [](const Model& md, const py::handle& q, const py::handle& rating, const py::handle& gravity) {
    py::object k1;
    const Eigen::VectorXd qv = q.is_none() ? Eigen::VectorXd::Zero(md.nq) : Eigen::VectorXd(vectorArg(q, kQ, md.nq, k1));
    dynamics::ContactStaticsData csd(md);
    return contactOut(md, dynamics::contactStatics(md, csd, qv, contactRequest(md, rating, gravity)));
  }, "model"_a, "q"_a = py::none(), "rating"_a = py::none(), "gravity"_a = py::none(),
        "Rests the assembly on the floor at motor angles q (default zeros) with the base's attitude of "
        "model.T_world_root and solves the contact statics LP. rating: N m, a number or one per joint "
        "(default the module's effort).");
  m.def("contact_dynamics", [](const Model& md, const py::handle& q, const py::handle& v, const py::handle& a,
                               const py::handle& rating, const py::handle& gravity) {
    py::object k1, k2, k3;
    dynamics::ContactStaticsData csd(md);
    return contactOut(md, dynamics::contactDynamics(md, csd, vectorArg(q, kQ, md.nq, k1), vectorArg(v, kV, md.nq, k2),
                                                    vectorArg(a, kA, md.nq, k3), contactRequest(md, rating, gravity)));
  }, "model"_a, "q"_a, "v"_a, "a"_a, "rating"_a = py::none(), "gravity"_a = py::none(),
        "The same LP with the motion's inertial terms (base at rest on the floor).");

  m.def("check_trajectory_on_floor", [](const Model& md, const py::handle& t, const py::handle& q, const py::handle& qd,
                                        const py::handle& qdd, bool dynamic, const py::handle& rating,
                                        const py::handle& gravity) {
    const dynamics::JointTrajectory traj = trajectoryArg(md, t, q, qd, qdd);
    dynamics::ContactStaticsData csd(md);
    const dynamics::FloorTrajectoryResult r =
        dynamics::checkTrajectoryOnFloor(md, csd, traj, dynamic, contactRequest(md, rating, gravity));
    Eigen::VectorXd ratio = Eigen::Map<const Eigen::VectorXd>(r.load_ratio.data(), static_cast<Eigen::Index>(r.load_ratio.size()));
    std::vector<bool> stable(r.stable.begin(), r.stable.end());
    return py::dict("feasible"_a = r.feasible, "worst_load_ratio"_a = r.worst_load_ratio, "worst_sample"_a = r.worst_sample,
                    "first_infeasible"_a = r.first_infeasible, "worst"_a = contactOut(md, r.worst),
                    "load_ratio"_a = toNumpy(ratio), "stable"_a = stable);
  }, "model"_a, "t"_a, "q"_a, "qd"_a = py::none(), "qdd"_a = py::none(), "dynamic"_a = true, "rating"_a = py::none(),
        "gravity"_a = py::none(),
        "The floor's contact statics (dynamic: with the motion's inertial terms) at every sample of a trajectory, "
        "the assembly rested anew at each (m2r check --support floor along a trajectory): feasible, "
        "worst_load_ratio, worst_sample, first_infeasible, worst (a ContactStaticsResult), load_ratio and "
        "stable per sample.");

  // ---- Loop constraints (dynamics/loop_constraints.hpp) ----
  m.def("loop_residual", [](const Model& md, const py::handle& q) {
    py::object k1;
    dynamics::LoopData ld(md);
    return toNumpy(dynamics::loopResidual(md, ld, vectorArg(q, kQ, md.nq, k1)));
  }, "model"_a, "q"_a, "Residual r(q) of every closing dock: 6 per loop (m, rad), in the passive frames.");
  m.def("loop_jacobian", [](const Model& md, const py::handle& q) {
    py::object k1;
    dynamics::LoopData ld(md);
    return toNumpy(dynamics::loopJacobian(md, ld, vectorArg(q, kQ, md.nq, k1)));
  }, "model"_a, "q"_a, "Constraint Jacobian G(q), 6L x nq.");
  m.def("loop_summary", [](const Model& md, const py::handle& q) {
    py::object k1;
    const dynamics::LoopSummary s = dynamics::loopSummary(md, vectorArg(q, kQ, md.nq, k1));
    return py::dict("G"_a = toNumpy(s.G), "singular_values"_a = toNumpy(s.singular_values), "rank"_a = s.rank,
                    "mobility"_a = s.mobility);
  }, "model"_a, "q"_a, "G(q), its singular values, rank and the loop mobility nq - rank.");
  m.def("project_onto_loops", [](const Model& md, const py::handle& q, const py::handle& v) {
    py::object k1, k2;
    Eigen::VectorXd qv = vectorArg(q, kQ, md.nq, k1);
    Eigen::VectorXd vv;
    if (!v.is_none()) vv = vectorArg(v, kV, md.nq, k2);
    dynamics::LoopData ld(md);
    const dynamics::LoopProjectionResult r = dynamics::projectOntoLoops(md, ld, qv, v.is_none() ? nullptr : &vv);
    return py::dict("q"_a = toNumpy(qv), "v"_a = v.is_none() ? py::object(py::none()) : py::object(toNumpy(vv)),
                    "converged"_a = r.status == dynamics::LoopProjectionStatus::Converged,
                    "iterations"_a = r.iterations, "residual"_a = r.residual);
  }, "model"_a, "q"_a, "v"_a = py::none(), "Newton projection of q (and v) onto the closed-loop manifold.");

  // ---- Torque feasibility (dynamics/feasibility.hpp), as `m2r check --support base` ----
  m.def("check_static", [](const Model& md, const py::handle& q, const py::handle& gravity) {
    py::object k1;
    Data d(md);
    const Eigen::VectorXd qv = q.is_none() ? Eigen::VectorXd::Zero(md.nq) : Eigen::VectorXd(vectorArg(q, kQ, md.nq, k1));
    return feasibilityDict(md, dynamics::checkStaticHolding(md, d, qv, feasibilityRequest(gravity)));
  }, "model"_a, "q"_a = py::none(), "gravity"_a = py::none(),
        "Static holding at q against the ratings (as `m2r check --json` held by its base): a dict with feasible, "
        "rating, peak, margin, worst, max_scale, scale_limit, first_violation, load_ratio, speed, t, tau.");
  m.def("check_sinusoid", [](const Model& md, const py::handle& A, const py::handle& B, double t_end, double dt,
                             const py::handle& gravity) {
    py::object k1, k2;
    dynamics::SinusoidTrajectory s;
    s.A = vectorArg(A, "A", md.nq, k1);
    s.B = vectorArg(B, "B", md.nq, k2);
    s.t_end = t_end;
    s.dt = dt;
    Data d(md);
    return feasibilityDict(md, dynamics::checkSinusoid(md, d, s, feasibilityRequest(gravity)));
  }, "model"_a, "A"_a, "B"_a, "t_end"_a = 10.0, "dt"_a = 0.01, "gravity"_a = py::none(),
        "The paper's sinusoids q_i = (pi/2) A_i sin(B_i pi t) on the grid 0..t_end step dt (m2r check --A --B).");
  m.def("check_trajectory", [](const Model& md, const py::handle& t, const py::handle& q, const py::handle& qd,
                               const py::handle& qdd, const py::handle& gravity) {
    const dynamics::JointTrajectory traj = trajectoryArg(md, t, q, qd, qdd);
    Data d(md);
    return feasibilityDict(md, dynamics::checkTrajectory(md, d, traj, feasibilityRequest(gravity)));
  }, "model"_a, "t"_a, "q"_a, "qd"_a = py::none(), "qdd"_a = py::none(), "gravity"_a = py::none(),
        "A sampled trajectory: t (k,), q, qd, qdd (k, nq) (m2r check --trajectory).");
  m.def("load_trajectory_csv", [](const std::string& path, int joints) {
    const dynamics::JointTrajectory tr = dynamics::loadTrajectoryCsv(path, joints);
    return py::dict("t"_a = toNumpy(Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(tr.t.data(), static_cast<Eigen::Index>(tr.t.size())))),
                    "q"_a = toNumpy(tr.q), "qd"_a = toNumpy(tr.qd), "qdd"_a = toNumpy(tr.qdd));
  }, "path"_a, "joints"_a, "Reads a trajectory CSV (t, q.., qd.., qdd..); InputError on bad input.");
}

}  // namespace m2r::python
