#include "m2r/planner/scene.hpp"

#include <cmath>
#include <map>

#include "m2r/topology/floor_contact.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/kinematic_tree.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::planner {

int Scene::moduleCount() const {
  int n = 0;
  for (const PlacedAssembly& pa : assemblies) n += pa.assembly.size();
  return n;
}

std::pair<int, int> Scene::find(const std::string& id) const {
  for (size_t k = 0; k < assemblies.size(); ++k) {
    const int i = assemblies[k].assembly.indexOf(id);
    if (i >= 0) return {static_cast<int>(k), i};
  }
  return {-1, -1};
}

namespace {

[[noreturn]] void fail(const Scene& s, int line, const std::string& message) {
  throw InputError(s.source, line, message);
}

std::string assemblyLabel(const Scene& s, size_t k) {
  const PlacedAssembly& pa = s.assemblies[k];
  return "assemblies[" + std::to_string(k) + "] ('" + messageValue(pa.assembly.name) + "')";
}

// Puts one assembly at its scene pose and rests it on the floor: T_world_base = Trans(x, y, z_rest) *
// Rz(yaw) * R_file with the joints at alpha.
void restPlaced(PlacedAssembly& pa) {
  if (!pa.R_file) pa.R_file = pa.assembly.T_world_base.linear();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(pa.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * *pa.R_file;
  T.translation() = Eigen::Vector3d(pa.x, pa.y, 0.0);
  pa.assembly.T_world_base = T;
  const KinematicTree tree = buildKinematicTree(pa.assembly);
  KinematicsData data(tree);
  pa.assembly.T_world_base = restOnFloor(tree, data, pa.alpha).T_world_base;
}

}  // namespace

void finalizeScene(Scene& s) {
  if (!s.spec) {
    if (!s.assemblies.empty() && s.assemblies[0].assembly.spec)
      s.spec = s.assemblies[0].assembly.spec;
    else
      s.spec = std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
  }
  const ModuleSpec& spec = *s.spec;
  if (!(std::isfinite(s.floor.size_x) && s.floor.size_x > 0 && std::isfinite(s.floor.size_y) && s.floor.size_y > 0))
    fail(s, 0, "floor.size: expected two positive numbers, got [" + formatNumber(s.floor.size_x) + ", " +
                   formatNumber(s.floor.size_y) + "]");
  if (s.assemblies.empty()) fail(s, 0, "assemblies: the scene has no assemblies");

  std::map<std::string, std::pair<size_t, int>> seen;  // id -> (assembly, line of its entry)
  for (size_t k = 0; k < s.assemblies.size(); ++k) {
    PlacedAssembly& pa = s.assemblies[k];
    Assembly& a = pa.assembly;
    if (!a.spec) a.spec = s.spec;
    if (a.spec != s.spec) {
      if (a.spec->source != spec.source || a.spec->name != spec.name)
        fail(s, pa.line, assemblyLabel(s, k) + ": module type '" + messageValue(a.spec->name) + "' from '" +
                             messageValue(a.spec->source) + "', but the scene's modules are '" +
                             messageValue(spec.name) + "' from '" + messageValue(spec.source) +
                             "' (a scene has one module type)");
      a.spec = s.spec;
    }
    if (a.support == AssemblySupport::Base)
      fail(s, pa.line, assemblyLabel(s, k) + ": support: base (held by its base module) is not allowed in a scene; "
                                            "every assembly of a scene rests on the floor");
    for (const std::string& id : a.ids) {
      const auto [it, inserted] = seen.emplace(id, std::make_pair(k, pa.line));
      if (!inserted)
        fail(s, pa.line, "module id '" + messageValue(id) + "' of " + assemblyLabel(s, k) + " is also in " +
                             assemblyLabel(s, it->second.first) +
                             (it->second.second > 0 ? " (line " + std::to_string(it->second.second) + ")" : "") +
                             "; module ids must be unique across the scene");
    }
    if (!(std::isfinite(pa.x) && std::isfinite(pa.y) && std::isfinite(pa.yaw)))
      fail(s, pa.line, assemblyLabel(s, k) + ": pose: expected finite numbers, got x " + formatNumber(pa.x) + ", y " +
                           formatNumber(pa.y) + ", yaw " + formatNumber(pa.yaw));
    if (pa.alpha.size() == 0) pa.alpha = Eigen::VectorXd::Zero(a.size());
    if (pa.alpha.size() != a.size())
      fail(s, pa.line, assemblyLabel(s, k) + ": joints: expected " + std::to_string(a.size()) +
                           " angles (one per module), got " + std::to_string(pa.alpha.size()));
    for (int i = 0; i < a.size(); ++i) {
      const double q = pa.alpha[i];
      if (!(std::isfinite(q) && q >= spec.joint.lower - 1e-12 && q <= spec.joint.upper + 1e-12))
        fail(s, pa.line, assemblyLabel(s, k) + ": joints: " + formatNumber(q) + " rad for module '" +
                             messageValue(a.ids[i]) + "' is outside the joint limits [" +
                             formatNumber(spec.joint.lower) + ", " + formatNumber(spec.joint.upper) + "] rad");
    }
    if (pa.R_file && !pa.R_file->allFinite()) fail(s, pa.line, assemblyLabel(s, k) + ": the attitude is not finite");
    if (!pa.R_file && !a.T_world_base.linear().allFinite())
      fail(s, pa.line, assemblyLabel(s, k) + ": base_pose: the attitude is not finite");
    restPlaced(pa);
    finalizeAssembly(a);
  }
}

}  // namespace m2r::planner
