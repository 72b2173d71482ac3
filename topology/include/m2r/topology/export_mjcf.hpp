#pragma once
// Export of a tree assembly to MJCF (MuJoCo XML, docs/export.md).
//
// Nested bodies mirror the kinematic tree: the root body (the base's link body) is welded to the world at
// the base pose; every other body carries one hinge joint named after its module id, whose position equals
// the motor angle alpha, with range from the module file; one motor actuator per joint with the module's
// rated effort as force range. Inertials are the link bodies' (fullinertia about the COM); boxes are geoms.
#include <string>

#include "m2r/topology/kinematic_tree.hpp"

namespace m2r {

/// MJCF text for a tree assembly. Gravity is (0, 0, -9.81). Throws InputError for a loop assembly.
std::string exportMjcf(const KinematicTree& tree);

}  // namespace m2r
