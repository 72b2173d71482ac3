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

}  // namespace m2r::test
