#pragma once
// Geometry of one dock: the double-module pose transformation of the paper (Eq. 2, Table 1), derived
// from the module file's face frames instead of being hard-coded.
#include "m2r/topology/module_spec.hpp"

namespace m2r {

/// Pose of face P's frame in face A's frame when the active face A is docked onto the passive face P with
/// orientation N: faces back to back (Rx(pi)), then N steps about A's outward normal.
Eigen::Isometry3d T_activeFace_passiveFace(const ModuleSpec& spec, int orientation);

/// Pose of the passive module's frame in the active module's frame, both at alpha = 0, when the active
/// face of `spec` is docked onto passive face `passive_face` with orientation N. For M²rBot this is
/// Table 1's T = Transy(l) * I_k * O_k^N.
Eigen::Isometry3d T_active_passive(const ModuleSpec& spec, int passive_face, int orientation);

/// The frame-level version: pose of the passive face's frame (e.g. j.b) in the active face's frame (i.a).
/// Equal to T_active_passive because both frames coincide with their module frame at alpha = 0, but this
/// is the one that holds at any joint angle.
inline Eigen::Isometry3d T_activeUFrame_passiveUFrame(const ModuleSpec& spec, int passive_face, int orientation) {
  return T_active_passive(spec, passive_face, orientation);
}

}  // namespace m2r
