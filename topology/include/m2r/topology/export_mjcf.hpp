#pragma once
// Export of a tree assembly to MJCF (MuJoCo XML, docs/export.md).
//
// Nested bodies mirror the kinematic tree: the root body (the base's link body) is welded to the world at
// the base pose; every other body carries one hinge joint named after its module id, whose position equals
// the motor angle alpha, with range from the module file; one motor actuator per joint with the module's
// rated effort as force range. Inertials are the link bodies' (fullinertia about the COM); boxes are geoms.
// A loop assembly exports its spanning tree (KinematicTree) plus one `weld` equality per loop-closing dock:
// body1 the active side's link, body2 the passive side's, relpose the passive link's docked pose in the
// active link (MuJoCo 2.2's weld: position then quaternion w x y z), named after the dock.
#include <string>

#include "m2r/topology/kinematic_tree.hpp"

namespace m2r {

/// MuJoCo's weld is a soft constraint. solref = (time constant 0.02 s, damping ratio 1) is MuJoCo's default
/// for the error's correction; solimp = (0.9999, 0.9999, 0.001) is the stiffest impedance MuJoCo allows
/// (mjMAXIMP), so the weld's regularisation is 1e-4 of the constraint's inertia and its accelerations come
/// within about that of the rigid loop's (tests/dynamics/mujoco_loop_test.cpp measures it).
inline constexpr const char* kMjcfWeldSolref = "0.02 1";
inline constexpr const char* kMjcfWeldSolimp = "0.9999 0.9999 0.001";

/// MJCF text for an assembly (tree or loop). Gravity is (0, 0, -9.81).
std::string exportMjcf(const KinematicTree& tree);

}  // namespace m2r
