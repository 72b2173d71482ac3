#pragma once
// Docking from the floor (docs/planner.md, "Docking from the floor"): which passive faces of a resting
// assembly a free, upright module can dock onto, with which orientation N, from which pre-dock pose.
//
// A free module stands upright on its wheels and drives; its C0 is horizontal at the height h0 of an
// upright module's C0 centre. It can dock onto a passive face whose outward normal is horizontal and whose
// centre is at h0, approaching along the face normal; the N that results is the one (if any) for which the
// docked module stands upright: fixed by the face's roll about its normal.
#include <optional>
#include <vector>

#include "m2r/planner/drive_planner.hpp"
#include "m2r/planner/world_state.hpp"

namespace m2r::planner {

/// Where and how a free module docks onto one face.
struct FloorDock {
  int passive = -1;       ///< global module index
  int face = -1;          ///< face index in the module spec
  int orientation = 0;    ///< the N an upright approach gives
  Eigen::Isometry3d T_world_active = Eigen::Isometry3d::Identity();  ///< the docked module's frame 0
  Pose2 docked;           ///< its pose on the floor
  Pose2 pre_dock;         ///< `standoff` back along the face normal: where the straight approach starts
};

/// Height of an upright free module's C0 centre above the floor, m (0.052 for M²rBot).
double uprightActiveFaceHeight(const ModuleSpec& spec);
/// True when the module's frame 0 is upright: its z axis is world z (to `tol`), so it stands on its wheels.
bool isUpright(const Eigen::Isometry3d& T_world_module, double tol = 1e-9);
/// The world pose of an upright module at a floor pose (x, y, yaw), resting on its wheels.
Eigen::Isometry3d uprightPose(const ModuleSpec& spec, const Pose2& pose);
/// The floor pose (x, y, yaw) of an upright module's frame 0.
Pose2 floorPose(const Eigen::Isometry3d& T_world_module);
/// The angle from the module frame's x axis to its drive direction, C0's outward normal, about z (pi/2 for
/// M²rBot, which drives along +y): a drive path's yaw (drive_planner.hpp) is the module frame's yaw plus it.
double forwardYaw(const ModuleSpec& spec);

/// The dock onto face `face` of global module `passive` as the world stands, if the face is free, its normal
/// horizontal and its centre at uprightActiveFaceHeight() (to `tol`), and some allowed N makes the docked
/// module upright. Collision is not checked here.
std::optional<FloorDock> floorDock(const WorldState& world, int passive, int face, double standoff = 0.05,
                                   double tol = 1e-6);

/// floorDock() with the height h0 = uprightActiveFaceHeight(spec) given: for callers in a loop (h0 costs a
/// rest of a module). No argument checks beyond floorDock()'s on the indices.
std::optional<FloorDock> floorDockAtHeight(const WorldState& world, int passive, int face, double h0,
                                           double standoff = 0.05, double tol = 1e-6);

/// Every floor dock of the world's free passive faces.
std::vector<FloorDock> floorDocks(const WorldState& world, double standoff = 0.05, double tol = 1e-6);

}  // namespace m2r::planner
