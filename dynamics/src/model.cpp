#include "m2r/dynamics/model.hpp"

#include <cassert>
#include <stdexcept>

#include "m2r/topology/errors.hpp"
#include "spatial.hpp"

namespace m2r::dynamics {

double Model::totalMass() const {
  double m = 0;
  for (double mb : mass) m += mb;
  return m;
}

Model buildModel(const KinematicTree& tree) { return buildModel(std::make_shared<const KinematicTree>(tree)); }

Model buildModel(std::shared_ptr<const KinematicTree> tree_ptr) {
  const KinematicTree& tree = *tree_ptr;
  const Assembly& a = *tree.assembly;
  const ModuleSpec& spec = tree.spec();
  Model m;
  m.tree = tree_ptr;
  m.nq = tree.numJoints();
  m.nbodies = tree.numBodies();
  if (m.nbodies != m.nq + 1)
    throw std::logic_error("buildModel: a tree of " + std::to_string(m.nq) + " modules must have " +
                           std::to_string(m.nq + 1) + " link bodies, got " + std::to_string(m.nbodies));
  m.joint_names = a.ids;
  m.effort = Eigen::VectorXd::Constant(m.nq, spec.joint.effort);
  m.lower = Eigen::VectorXd::Constant(m.nq, spec.joint.lower);
  m.upper = Eigen::VectorXd::Constant(m.nq, spec.joint.upper);
  m.velocity_limit = Eigen::VectorXd::Constant(m.nq, spec.joint.velocity);
  m.body_of_module = tree.body_of_module;
  m.joint_axis = spec.joint.axis.normalized();
  m.joint_point = spec.joint.point;
  m.joint_is_x = m.joint_axis == Eigen::Vector3d::UnitX() && m.joint_point.isZero(0.0);
  m.T_world_root = a.T_world_base;
  for (const LoopClosure& l : tree.loops) {
    ModelLoop ml;
    ml.connection = l.connection;
    ml.body_active = tree.body_of_frame[l.active.module][l.active.frame];
    ml.body_passive = tree.body_of_frame[l.passive.module][l.passive.frame];
    ml.T_active_body_frame = tree.T_body_frame(l.active);
    ml.T_passive_body_frame = tree.T_body_frame(l.passive);
    ml.T_active_passive = l.T_active_passive;
    m.loops.push_back(ml);
  }

  for (int b = 0; b < m.nbodies; ++b) {
    const LinkBody& body = tree.bodies[b];
    assert(body.parent < b);
    m.parent.push_back(body.parent);
    m.children.push_back(body.children);
    m.module.push_back(body.module);
    m.sign.push_back(body.parent < 0 ? 1.0 : static_cast<double>(body.sign));
    m.T_parent_joint.push_back(body.T_parent_joint);
    m.twist.push_back(body.twist);
    m.mass.push_back(body.mass);
    m.com.push_back(body.com);
    m.inertia.push_back(spatialInertia(body.mass, body.com, body.inertia));
    BodyInertia I;
    I.m = body.mass;
    I.h = body.mass * body.com;
    I.Io = body.inertia - body.mass * hat(body.com) * hat(body.com);
    m.inertia_compact.push_back(I);
  }
  return m;
}

void requireTree(const Model& model, const std::string& what) {
  if (model.loops.empty()) return;
  const Assembly& a = *model.tree->assembly;
  const Connection& c = a.connections[model.loops.front().connection];
  throw InputError(a.source, c.line,
                   what + " handles tree assemblies only, but '" + a.name + "' has " +
                       std::to_string(model.loops.size()) + " loop-closing dock(s), first: " + a.describe(c) +
                       " (hint: remove the dock that closes the loop)");
}

Eigen::Vector3d gravityInRoot(const Model& model, const Eigen::Vector3d& g_world) {
  return model.T_world_root.linear().transpose() * g_world;
}

namespace detail {

void checkSize(const Model& model, Eigen::Index size, const char* function, const char* argument) {
  if (size != model.nq)
    throw std::invalid_argument(std::string(function) + ": " + argument + " has " + std::to_string(size) +
                                " entries, expected " + std::to_string(model.nq) +
                                " (one per module, in assembly order)");
}

void checkWrenches(const Model& model, const std::vector<Vector6d>& f, const char* function) {
  if (static_cast<int>(f.size()) != model.nbodies)
    throw std::invalid_argument(std::string(function) + ": f_ext has " + std::to_string(f.size()) +
                                " wrenches, expected " + std::to_string(model.nbodies) +
                                " (one per link body, root first, in body frames)");
}

}  // namespace detail
}  // namespace m2r::dynamics
