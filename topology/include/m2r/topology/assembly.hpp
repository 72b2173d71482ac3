#pragma once
// An assembly: modules and the docks between them (docs/assembly-format.md).
//
// An Assembly that leaves loadAssembly()/finalizeAssembly() is valid: ids unique, docks legal, the graph
// connected, every module in its own lattice cell, every loop closed. Code inside m2r relies on that.
#include <memory>
#include <string>
#include <vector>

#include "m2r/topology/errors.hpp"
#include "m2r/topology/module_spec.hpp"

namespace m2r {

/// Most modules one assembly may have (docs/assembly-format.md, "Limits"): twice the 100 000 that validate
/// handles in about 3 s.
inline constexpr int kMaxAssemblyModules = 200000;
/// Largest distance [m] of the base from the world origin: further out, double precision (about 1e-16
/// relative) cannot hold the module geometry to the 1e-9 m the lattice and collision checks need.
inline constexpr double kMaxBaseDistance = 1e6;

/// C0 of module `active` docked onto passive face `face` of module `passive` with orientation N.
struct Connection {
  int active = -1;
  int passive = -1;
  int face = -1;         ///< face index in the module spec
  int orientation = 0;   ///< N
  int line = 0;          ///< line in the source file (1-based), 0 when built in code
};

/// What holds the assembly up (the file's `support` key, docs/assembly-format.md): the floor it rests on
/// (the default: a real M²rBot stands on its wheels and frames) or the base module's U_a fixed to the world.
enum class AssemblySupport {
  Floor,  ///< `support: floor` or no key: free-floating base resting on the floor z = 0 (docs/statics.md)
  Base,   ///< `support: base`: U_a of the base is fixed to the world at base_pose ("cantilever")
};

/// "floor" or "base", the file's spelling.
const char* toString(AssemblySupport support);

struct Assembly {
  std::string name;
  std::string source;                          ///< file it came from, "" when built in code
  std::shared_ptr<const ModuleSpec> spec;      ///< the module type (one type for every module)
  std::vector<std::string> ids;                ///< module ids; joint vectors follow this order
  int base = 0;                                ///< module whose frame 0 (U_a) is fixed to the world
  Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();  ///< pose of the base's frame 0
  AssemblySupport support = AssemblySupport::Floor;  ///< the file's `support` (default floor)
  std::vector<Connection> connections;

  // Derived by finalizeAssembly():
  std::vector<int> tree_connections;           ///< the depth-first spanning tree from the base, in visit order
  std::vector<int> loop_connections;           ///< docks that close a loop (empty for a tree)
  std::vector<Eigen::Isometry3d> T_base_module0;  ///< each module frame in the base's frame at alpha = 0
  std::vector<Eigen::Vector3i> cells;          ///< lattice cell of each module (units of edge, base frame)

  int size() const { return static_cast<int>(ids.size()); }
  bool isTree() const { return loop_connections.empty(); }
  /// Index of the module with this id, or -1.
  int indexOf(const std::string& id) const;
  /// "C0 of m2 onto C2 of m1 (N=0)" for messages.
  std::string describe(const Connection& c) const;
};

struct AssemblyLoadOptions {
  /// Module type to use when the file names none (nullptr: the built-in M²rBot).
  std::shared_ptr<const ModuleSpec> default_spec;
};

/// Reads and validates an assembly file (YAML; JSON is accepted as well). Throws InputError naming the
/// file, the line and the offending value.
Assembly loadAssembly(const std::string& path, const AssemblyLoadOptions& options = {});
/// Same, from text; `source` names it in messages and relative `module:` paths resolve against its folder.
Assembly parseAssembly(const std::string& text, const std::string& source, const AssemblyLoadOptions& options = {});

/// Validates an assembly built in code (ids, spec, base, pose and connections set) and fills the derived
/// fields. Throws InputError on the first problem found (also for more than kMaxAssemblyModules modules or
/// a base further than kMaxBaseDistance from the origin).
void finalizeAssembly(Assembly& assembly);

/// The assembly in the file schema, as YAML (one document, written with yaml-cpp's emitter so that any
/// accepted id reads back unchanged) or as one line of JSON.
std::string assemblyToYaml(const Assembly& assembly);
std::string assemblyToJson(const Assembly& assembly);

}  // namespace m2r
