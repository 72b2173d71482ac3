#pragma once
// The module file's floor-contact keys (wheels.contacts, wheels.friction, frame_friction), read after the
// rest of the module. Internal to the topology library; docs/module-model.md, "Floor contact".
#include "m2r/topology/module_spec.hpp"
#include "yaml_reader.hpp"

namespace m2r::detail {

/// Fills spec.wheels.contacts, spec.wheels.friction and spec.frame_friction from `root`, or their documented
/// defaults when absent. Needs the frames, edge and wheels already read. Throws InputError naming the
/// file, line and value for a negative or non-finite coefficient or a wheel point not under its frame.
void readFloorContact(const YamlReader& r, const YAML::Node& root, ModuleSpec& spec);

}  // namespace m2r::detail
