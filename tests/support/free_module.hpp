#pragma once
// Test fixture shared by the report and viewer tests: the built-in module type and one free module placed
// on the floor, as a scene's assembly.
#include <memory>
#include <string>

#include "m2r/planner/scene.hpp"
#include "m2r/topology/module_spec.hpp"

namespace m2r::test {

inline std::shared_ptr<const ModuleSpec> builtinModuleSpec() {
  return std::make_shared<const ModuleSpec>(defaultModuleSpec());
}

/// A free module `id` at (x, y, yaw) on the floor.
inline planner::PlacedAssembly freeModule(const std::string& id, double x, double y, double yaw) {
  planner::PlacedAssembly pa;
  pa.assembly.name = id;
  pa.assembly.spec = builtinModuleSpec();
  pa.assembly.ids = {id};
  finalizeAssembly(pa.assembly);
  pa.x = x;
  pa.y = y;
  pa.yaw = yaw;
  return pa;
}

/// The hand-made plans' scene: free modules m1 at (0, 0, 0) and m2 at (0.4, 0.3, 0.5) on a 2 x 2 m floor.
inline planner::Scene twoFreeModules() {
  planner::Scene s;
  s.name = "two free modules";
  s.spec = builtinModuleSpec();
  s.floor = {2.0, 2.0};
  s.assemblies = {freeModule("m1", 0, 0, 0), freeModule("m2", 0.4, 0.3, 0.5)};
  planner::finalizeScene(s);
  return s;
}

}  // namespace m2r::test
