#pragma once
// The built-in module type (defaultModuleSpec(), modules/m2rbot.yaml) as the shared pointer that scenes and
// assemblies hold: one definition for the scene reader (planner/src/scene.cpp), the swarm's worlds and its
// recordings (swarm/src/world.cpp, recording.cpp).
#include <memory>

#include "m2r/topology/module_spec.hpp"

namespace m2r::planner {

/// defaultModuleSpec(), not owned (its deleter does nothing): scenes built on it compare equal to what the
/// readers give for files that name no module file.
inline std::shared_ptr<const ModuleSpec> builtinSpecPtr() {
  return std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
}

}  // namespace m2r::planner
