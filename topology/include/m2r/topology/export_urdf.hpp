#pragma once
// Export of a tree assembly to URDF (docs/export.md).
//
// Links: "world", then one link per link body named after its reference frame ("m1.a", "m2.b", ...).
// Joints: "world_to_<root>" (fixed, at the assembly's base pose) and one revolute joint per module named
// after the module id, whose position equals the motor angle alpha (the axis carries the sign of Eq. 12),
// with the module file's limits, effort and velocity. Inertials come from the link bodies (mass, COM,
// inertia about the COM with the parallel-axis term); every collision box is both visual and collision.
#include <string>

#include "m2r/topology/kinematic_tree.hpp"

namespace m2r {

/// URDF text for a tree assembly. Throws InputError for an assembly with a loop (URDF is a tree format).
std::string exportUrdf(const KinematicTree& tree);

/// Name of the URDF/MJCF link (body) for link body k: its reference frame's name.
std::string linkName(const KinematicTree& tree, int body);

}  // namespace m2r
