#include "m2r/planner/world_state.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/kinematic_tree.hpp"

namespace m2r::planner {

int WorldState::indexOf(const std::string& id) const {
  for (size_t i = 0; i < modules.size(); ++i)
    if (modules[i].id == id) return static_cast<int>(i);
  return -1;
}

WorldState worldFromScene(const Scene& scene) {
  WorldState w;
  w.spec = scene.spec;
  w.floor = scene.floor;
  w.obstacles = scene.obstacles;
  for (const PlacedAssembly& pa : scene.assemblies) {
    const Assembly& a = pa.assembly;
    const int offset = w.size();
    const Eigen::VectorXd alpha = pa.alpha.size() == 0 ? Eigen::VectorXd::Zero(a.size()) : pa.alpha;
    if (alpha.size() != a.size())
      throw std::invalid_argument("worldFromScene: assembly '" + a.name + "' has " + std::to_string(a.size()) +
                                  " modules but " + std::to_string(alpha.size()) + " joint angles");
    const KinematicTree tree = buildKinematicTree(a);
    KinematicsData data(tree);
    forwardKinematics(tree, data, alpha);
    for (int i = 0; i < a.size(); ++i) w.modules.push_back({a.ids[i], data.T_world_frame[i][0], alpha[i]});
    for (Connection c : a.connections) {
      c.active += offset;
      c.passive += offset;
      w.connections.push_back(c);
    }
  }
  return w;
}

double floorSpread(const WorldState& world) {
  double spread = 0;
  for (const auto& comp : components(world))
    for (int a : comp)
      for (int b : comp)
        spread = std::max(spread, (world.modules[static_cast<size_t>(a)].T_world_module.translation().head<2>() -
                                   world.modules[static_cast<size_t>(b)].T_world_module.translation().head<2>()).norm());
  return spread;
}

std::vector<std::vector<int>> components(const WorldState& world) {
  // Union-find over the docks; components come out ordered by their smallest member because modules are
  // visited in index order.
  const int n = world.size();
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&parent](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const Connection& c : world.connections) {
    const int a = root(c.active), b = root(c.passive);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<std::vector<int>> out;
  std::vector<int> slot(n, -1);
  for (int i = 0; i < n; ++i) {
    const int r = root(i);
    if (slot[r] < 0) {
      slot[r] = static_cast<int>(out.size());
      out.emplace_back();
    }
    out[slot[r]].push_back(i);
  }
  return out;
}

std::vector<int> componentOf(const WorldState& world) {
  std::vector<int> of(world.modules.size(), -1);
  const auto comps = components(world);
  for (size_t k = 0; k < comps.size(); ++k)
    for (int i : comps[k]) of[i] = static_cast<int>(k);
  return of;
}

Assembly componentAssembly(const WorldState& world, const std::vector<int>& component) {
  if (component.empty()) throw std::invalid_argument("componentAssembly: empty component");
  std::vector<int> local(world.modules.size(), -1);
  Assembly a;
  a.spec = world.spec;
  for (size_t k = 0; k < component.size(); ++k) {
    const int g = component[k];
    if (g < 0 || g >= world.size() || local[g] >= 0)
      throw std::invalid_argument("componentAssembly: module index " + std::to_string(g) +
                                  " out of range or repeated");
    local[g] = static_cast<int>(k);
    a.ids.push_back(world.modules[g].id);
  }
  a.name = a.ids[0];
  a.base = 0;
  a.T_world_base = world.modules[component[0]].T_world_module;
  for (const Connection& c : world.connections) {
    const bool in_a = local[c.active] >= 0, in_p = local[c.passive] >= 0;
    if (in_a != in_p)
      throw std::invalid_argument("componentAssembly: the dock of '" + world.modules[c.active].id + "' onto '" +
                                  world.modules[c.passive].id + "' leaves the component");
    if (!in_a) continue;
    Connection l = c;
    l.active = local[c.active];
    l.passive = local[c.passive];
    a.connections.push_back(l);
  }
  finalizeAssembly(a);
  return a;
}

Eigen::VectorXd componentAlpha(const WorldState& world, const std::vector<int>& component) {
  Eigen::VectorXd alpha(static_cast<Eigen::Index>(component.size()));
  for (size_t k = 0; k < component.size(); ++k) alpha[static_cast<Eigen::Index>(k)] = world.modules.at(component[k]).alpha;
  return alpha;
}

WorldState componentWorld(const WorldState& world, const std::vector<int>& component) {
  WorldState out;
  out.spec = world.spec;
  out.floor = world.floor;
  out.obstacles = world.obstacles;
  std::vector<int> local(world.modules.size(), -1);
  for (size_t k = 0; k < component.size(); ++k) {
    local[static_cast<size_t>(component[k])] = static_cast<int>(k);
    out.modules.push_back(world.modules[static_cast<size_t>(component[k])]);
  }
  for (Connection c : world.connections) {
    if (local[static_cast<size_t>(c.active)] < 0 || local[static_cast<size_t>(c.passive)] < 0) continue;
    c.active = local[static_cast<size_t>(c.active)];
    c.passive = local[static_cast<size_t>(c.passive)];
    out.connections.push_back(c);
  }
  return out;
}

RestOnFloorRequest jointTurnRest() {
  RestOnFloorRequest r;
  r.max_settle_tilt = kJointTurnTilt;
  return r;
}

RestOnFloorResult setComponentJoints(WorldState& world, const std::vector<int>& component,
                                     const Eigen::VectorXd& alpha, const RestOnFloorRequest& rest_request) {
  if (alpha.size() != static_cast<Eigen::Index>(component.size()))
    throw std::invalid_argument("setComponentJoints: expected " + std::to_string(component.size()) +
                                " joint angles (one per module of the component), got " +
                                std::to_string(alpha.size()));
  const KinematicTree tree = buildKinematicTree(componentAssembly(world, component));
  KinematicsData data(tree);
  RestOnFloorResult rest = restOnFloor(tree, data, alpha, rest_request);
  for (size_t k = 0; k < component.size(); ++k) {
    WorldModule& m = world.modules[component[k]];
    m.T_world_module = data.T_world_frame[k][0];
    m.alpha = alpha[static_cast<Eigen::Index>(k)];
  }
  return rest;
}

Scene sceneFromWorld(const WorldState& world, const std::string& name) {
  Scene s;
  s.name = name;
  s.spec = world.spec;
  s.floor = world.floor;
  s.obstacles = world.obstacles;
  for (const std::vector<int>& comp : components(world)) {
    const Eigen::Isometry3d& T = world.modules[comp[0]].T_world_module;
    if (!T.matrix().allFinite())
      throw std::invalid_argument("sceneFromWorld: the pose of module '" + world.modules[comp[0]].id +
                                  "' is not finite");
    PlacedAssembly pa;
    pa.assembly = componentAssembly(world, comp);
    pa.alpha = componentAlpha(world, comp);
    pa.x = T.translation().x();
    pa.y = T.translation().y();
    pa.yaw = rpyFromRotation(T.linear()).z();
    Eigen::Matrix3d R_file = Eigen::AngleAxisd(-pa.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * T.linear();
    // An upright base gives R_file = I up to rounding: snap the rounding so that the file reads "rpy: [0, 0, 0]".
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (std::abs(R_file(r, c)) < 1e-15) R_file(r, c) = 0.0;
    pa.R_file = R_file;
    s.assemblies.push_back(std::move(pa));
  }
  return s;
}

}  // namespace m2r::planner
