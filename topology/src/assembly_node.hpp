#pragma once
// The assembly schema read from a YAML node that is already parsed: parseAssembly() reads a whole file with
// it, and the scene reader (planner/src/scene.cpp) the inline assemblies of a scene file, so that their
// messages name the scene file's lines. Internal to m2r (src/ only).
#include <string>

#include "m2r/topology/assembly.hpp"
#include "yaml_reader.hpp"

namespace m2r::detail {

/// The assembly of the mapping `root` (docs/assembly-format.md), validated by finalizeAssembly(); `name`
/// when the mapping has no `name`. Relative `module:` paths resolve against the folder of r.source().
/// Throws InputError naming r.source() and the line.
Assembly parseAssemblyNode(const YamlReader& r, const YAML::Node& root, const std::string& default_name,
                           const AssemblyLoadOptions& options);

}  // namespace m2r::detail
