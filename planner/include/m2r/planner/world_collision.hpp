#pragma once
// Collision of a world state (FCL): module boxes of different modules (shrunk by the module file's
// collision_margin, as in topology/collision.hpp), modules against obstacles, modules against the floor
// (a box vertex below z = -floor_tolerance) and against the floor's edge (a box vertex outside the rectangle).
#include <memory>
#include <string>
#include <vector>

#include "m2r/planner/world_state.hpp"

namespace m2r::planner {

/// What a collision involves.
enum class WorldContact {
  None,          ///< no collision
  Modules,       ///< boxes of two different modules
  Obstacle,      ///< a module's box and an obstacle
  BelowFloor,    ///< a box vertex or a wheel point below z = -floor_tolerance
  OutsideFloor,  ///< a box vertex outside the floor rectangle (by more than floor_tolerance)
};

struct WorldCollisionResult {
  bool collision = false;
  WorldContact contact = WorldContact::None;
  /// World index of the module involved (the lower one for Modules); -1 for checkModuleAt's module.
  int module = -1;
  /// Modules: the other module's world index (-1 for checkModuleAt's module); Obstacle: the obstacle's
  /// index; otherwise -1.
  int other = -1;
  /// The first contact found, for a user: "m3.b arm_left and m5.a body", "m2.a body and obstacle wall",
  /// "m4.b base 3.1 mm below the floor", "m1.a body outside the floor". Empty without collision.
  std::string what;
};

struct WorldCollisionRequest {
  double floor_tolerance = 1e-6;  ///< m: a resting assembly touches z = 0 within this
  /// Only pairs involving at least one of these modules (world indices), and only these modules against the
  /// floor and the obstacles, are checked (empty: every module). The planner passes the modules that moved.
  std::vector<int> moving;
};

/// Builds FCL geometry once for a module type, obstacles and floor; check() may be called many times (not
/// thread-safe: one per thread).
class WorldCollisionChecker {
 public:
  WorldCollisionChecker(const ModuleSpec& spec, const FloorSpec& floor, const std::vector<Obstacle>& obstacles);
  ~WorldCollisionChecker();
  WorldCollisionChecker(const WorldCollisionChecker&) = delete;
  WorldCollisionChecker& operator=(const WorldCollisionChecker&) = delete;

  /// Collision of the world as its poses and motor angles stand.
  WorldCollisionResult check(const WorldState& world, const WorldCollisionRequest& request = {});
  /// Collision of one module at pose T_world_module and motor angle alpha against the world's other
  /// modules (those not in `ignore`), the obstacles and the floor (default floor_tolerance): the drive
  /// planner's query. Equal to check() of the world without the ignored modules and with this one added, with
  /// `moving` = {the added module}. Messages name the module as ignore[0] (the module that moves), or
  /// "module" when `ignore` is empty.
  WorldCollisionResult checkModuleAt(const WorldState& world, const Eigen::Isometry3d& T_world_module, double alpha,
                                     const std::vector<int>& ignore);

  class ModuleProbe;
  /// checkModuleAt's query prepared once for many poses of the module (a drive's validity checker, the
  /// slots of a parking search): see ModuleProbe. `world` must outlive the probe and not change while it is
  /// used.
  ModuleProbe probeModule(const WorldState& world, double alpha, const std::vector<int>& ignore);
  class GroupProbe;
  /// check(world, {.moving = group}) prepared once for many states of `group` while the rest of `world`
  /// stands still (a joint path's validity checker): see GroupProbe. The group's docks are read from
  /// `world`; they and the other modules must not change while the probe is used.
  GroupProbe probeGroup(const WorldState& world, const std::vector<int>& group);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One module at one motor angle against one world: its other modules (those not ignored), its obstacles
/// and the floor, at any pose. check(T) equals checkModuleAt(world, T, alpha, ignore) at every pose
/// (tests/planner/world_collision_test.cpp), and is what checkModuleAt runs. The world's boxes are placed
/// once, with their axis-aligned bounds; at a pose, a world box is tested (FCL's narrow phase, box against
/// box) only where its bounds reach the module's bounding sphere and the bounds of one of the module's
/// boxes, so a module in open floor costs a few comparisons per world box instead of a broadphase query
/// per box of its own. The floor test below z = 0 is kept for the last pose's height and tilt (a drive
/// changes only x, y and yaw). Not thread-safe (one probe per thread).
class WorldCollisionChecker::ModuleProbe {
 public:
  ModuleProbe(ModuleProbe&&) noexcept;
  ModuleProbe& operator=(ModuleProbe&&) noexcept;
  ~ModuleProbe();
  WorldCollisionResult check(const Eigen::Isometry3d& T_world_module) const;
  /// m, at a pose where check() finds nothing: by a motion in the floor plane (turns about the vertical and
  /// horizontal shifts, which keep the height and tilt the test below the floor depends on) that moves the
  /// centre of the module's bounding spheres by at most this, check() still finds nothing. A lower bound: the
  /// gap between the sphere round the module's boxes and the bounds of every world box, and between the
  /// sphere round its box vertices and the floor rectangle's edges; 0 where they touch. A drive's checks skip
  /// the samples it vouches for (DriveRequest::clearance).
  double clearance(const Eigen::Isometry3d& T_world_module) const;
  /// m: the distance of those spheres' centre from the module frame's origin, so that a shift by d and a
  /// turn by θ about a vertical through the origin move the centre by at most d + reach() · |θ|
  /// (DriveRequest::clearance_reach, for drive poses (x, y, yaw) that place the frame's origin at (x, y)).
  double reach() const;

 private:
  friend class WorldCollisionChecker;
  struct Data;
  explicit ModuleProbe(std::unique_ptr<Data> data);
  std::unique_ptr<Data> data_;
};

/// A group of modules (one assembly whose joints turn) against itself, the world's other modules, its
/// obstacles and the floor: check(world) equals check(world, {.moving = group}) for every state of the group
/// that its docks allow (the group's modules placed by forward kinematics at any motor angles, moved as one
/// rigid body: docked frames keep their relative pose), the others as they stood when the probe was made
/// (tests/planner/world_collision_test.cpp). What it saves over check(): the still boxes are placed once (no broadphase tree
/// to update), each pair of the group's boxes is tested once (check() meets it from both sides), and a pair
/// whose frames docks hold rigidly together (the active module's C0 frame and the passive face's frame, and
/// whatever else those docks join) is tested once, when the probe is made: its relative pose never changes,
/// so neither does its answer. Those are the pairs of docked neighbours, whose boxes lie a millimetre apart
/// face to face and so always reach FCL's narrow phase in check(). Not thread-safe (one probe per thread).
class WorldCollisionChecker::GroupProbe {
 public:
  GroupProbe(GroupProbe&&) noexcept;
  GroupProbe& operator=(GroupProbe&&) noexcept;
  ~GroupProbe();
  WorldCollisionResult check(const WorldState& world) const;

 private:
  friend class WorldCollisionChecker;
  struct Data;
  explicit GroupProbe(std::unique_ptr<Data> data);
  std::unique_ptr<Data> data_;
};

}  // namespace m2r::planner
