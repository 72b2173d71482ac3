#pragma once
// The docking latch of C0 (docs/swarm.md, "Latch"; parameters LatchSpec in the module file). After the
// micro-switch closes, the latch motor drives four shafts along a sine-acceleration groove for lock_time;
// the lock holds when, at the end of the stroke, C0's misalignment with the partner face is within the
// pin-hole tolerances. The groove ends in a singular point, so a locked dock holds any load unpowered.
#include "m2r/topology/module_spec.hpp"

#include <Eigen/Geometry>

namespace m2r::swarm {

/// How far C0 of the active module is from the ideal docked pose on a passive face.
struct Misalignment {
  double lateral = 0;  ///< m: C0's centre from the face centre, in the face plane
  double angular = 0;  ///< rad: angle of the rotation from the ideal docked C0 frame to the actual one
  double gap = 0;      ///< m: C0's centre from the face plane along its normal (positive: apart)
};

/// Misalignment of `active`'s C0 with face `face` of `passive` for orientation N (frame-0 world poses and
/// motor angles of the two modules).
Misalignment dockMisalignment(const ModuleSpec& spec, const Eigen::Isometry3d& T_world_active, double alpha_active,
                              const Eigen::Isometry3d& T_world_passive, double alpha_passive, int face,
                              int orientation);

/// Shaft stroke as a fraction of its travel at time t of a stroke of lock_time: the sine-acceleration
/// (cycloidal) profile s(u) = u - sin(2 pi u) / (2 pi), u = t / lock_time clamped to [0, 1]. Its velocity
/// and acceleration are zero at both ends: the end is the self-locking singular point.
double latchStroke(double t, double lock_time);

/// True when a lock at this misalignment holds: lateral and angular within the tolerances, and the faces
/// touching (gap within the micro-switch travel plus the lateral tolerance).
bool latchHolds(const Misalignment& m, const LatchSpec& latch, double switch_travel);

}  // namespace m2r::swarm
