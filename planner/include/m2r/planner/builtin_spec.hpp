#pragma once
// The built-in module type (defaultModuleSpec(), modules/m2rbot.yaml) as the shared pointer that scenes and
// assemblies hold, and the test of "the same module type" between files: one definition for the scene reader
// (planner/src/scene.cpp), the swarm's worlds and its recordings (swarm/src/world.cpp, recording.cpp) and the
// CLI.
#include <filesystem>
#include <memory>
#include <system_error>

#include "m2r/topology/module_spec.hpp"

namespace m2r::planner {

/// defaultModuleSpec(), not owned (its deleter does nothing): scenes built on it compare equal to what the
/// readers give for files that name no module file.
inline std::shared_ptr<const ModuleSpec> builtinSpecPtr() {
  return std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
}

/// True when the two specs are one module type: the same object, the same source, or sources naming the
/// same file (a scene, a world and its goal hold one module type).
inline bool sameModuleFile(const ModuleSpec& a, const ModuleSpec& b) {
  if (&a == &b || a.source == b.source) return true;
  std::error_code ea, eb;
  const auto pa = std::filesystem::weakly_canonical(a.source, ea);
  const auto pb = std::filesystem::weakly_canonical(b.source, eb);
  return !ea && !eb && pa == pb;
}

}  // namespace m2r::planner
