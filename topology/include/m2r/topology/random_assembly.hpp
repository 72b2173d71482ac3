#pragma once
// Random valid tree assemblies for property tests and benchmarks (seeded, reproducible).
#include <cstdint>

#include "m2r/topology/assembly.hpp"

namespace m2r {

struct RandomAssemblyRequest {
  int modules = 6;
  std::uint64_t seed = 1;
  /// Probability that a new module is docked by an existing module's free active face onto one of the new
  /// module's passive faces (instead of the new module's active face onto an existing passive face).
  double reverse_dock_probability = 0.3;
  /// Pick a random base module (else the first).
  bool random_base = true;
  /// Only straight-ish chains: every new module docks onto the most recent one.
  bool chain = false;
  /// Pose of the base; default upright on the floor.
  bool random_base_pose = false;
  std::shared_ptr<const ModuleSpec> spec = nullptr;  ///< nullptr: the built-in M²rBot
};

/// A random tree assembly with every module in its own lattice cell (grown one module at a time).
/// Ids are "m1".."mN". Deterministic for a given request.
Assembly randomTreeAssembly(const RandomAssemblyRequest& request);

}  // namespace m2r
