#pragma once
// The physics of a simulated world, behind one interface with two fidelities (docs/swarm.md, "Physics"):
//   planar  (planar_physics.hpp) — Box2D: free modules as differential-drive bodies on the floor, docked
//           assemblies as rigid groups whose joints follow their commanded angles; for scale.
//   mujoco  (mujoco_physics.hpp) — the whole scene in MuJoCo, wheels, motors and floor contacts; docks are
//           weld equalities switched on at lock and off at release; for fidelity, small scenes.
// The simulator (simulator.hpp) owns one Physics, commands it (wheels, joint targets, lock, release), steps it,
// and reads it back (poses, contacts, ray casts for the sensors). Modules are addressed by their global index
// in the planner::WorldState the physics was built from (scene order); that index never changes, whatever
// docks and undocks: count in = count out.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "m2r/planner/drive_planner.hpp"
#include "m2r/planner/world_state.hpp"

namespace m2r::swarm {

using planner::Pose2;

/// Target rim speeds of the two driven wheels, m/s (forward = towards C0, the module frame's +y). The
/// physics clamps them to wheels.max_speed and reaches them within wheels.max_acceleration.
struct WheelCommand {
  double left = 0;
  double right = 0;
};

/// The first thing a ray meets (sensors.hpp casts them).
struct RayHit {
  bool hit = false;
  double distance = 0;  ///< m from the origin along the ray (the ray's max range when nothing was hit)
  int module = -1;      ///< global index of the module hit, -1 for an obstacle, the floor's edge or nothing
  int obstacle = -1;    ///< index into the world's obstacles, -1 otherwise
};

/// What a module's motor is doing this step.
enum class MotorState {
  Idle,      ///< at its target
  Moving,    ///< moving towards its target at up to joint.velocity
  Stalled,   ///< the load the next step would need exceeds joint.effort: the motor holds (and stays)
};

class Physics {
 public:
  virtual ~Physics() = default;
  /// "planar" or "mujoco".
  virtual const char* name() const = 0;

  /// Number of modules (fixed for the life of the physics).
  virtual int moduleCount() const = 0;

  // --- commands (take effect at the next step) ---
  /// Wheel speeds of a module. Only a free module (an assembly of one) that stands upright on its wheels
  /// drives; for any other the command is stored and has no effect until it is free and upright.
  virtual void setWheels(int module, const WheelCommand& command) = 0;
  /// Motor angle target of a module's joint, rad (clamped to the joint limits). The joint moves towards it
  /// at up to joint.velocity; in an assembly every step is checked against the motor rating (floor statics)
  /// and a motor whose load would exceed it stalls.
  virtual void setJointTarget(int module, double alpha) = 0;
  /// Locks the dock `connection` (global indices): the two modules' bodies become one rigid group, with the
  /// active module pulled into the exact docked pose (the latch's shafts centre it; the simulator only calls
  /// this after the latch succeeded, so the correction is within the pin-hole tolerance).
  virtual void lock(const Connection& connection) = 0;
  /// Releases the dock of module `active`'s C0 (no-op when it is not docked): the group splits into its parts,
  /// each keeping its pose.
  virtual void release(int active) = 0;
  /// Removes a dead module's drive: its wheels and motor stop for good; it stays in the world as a body.
  virtual void kill(int module) = 0;

  /// Advances the world by dt seconds. Deterministic: the same commands from the same state give the same
  /// state, bit for bit, whatever the thread count.
  virtual void step(double dt) = 0;
  /// Simulated time, s.
  virtual double time() const = 0;

  // --- state ---
  /// World pose of the module's frame 0 (U_a).
  virtual Eigen::Isometry3d T_world_module(int module) const = 0;
  /// Motor angle, rad.
  virtual double alpha(int module) const = 0;
  virtual MotorState motorState(int module) const = 0;
  /// The module's pose on the floor (x, y, module-frame yaw) — meaningful for an upright module.
  Pose2 pose2(int module) const;
  /// Linear speed of the module's frame origin on the floor, m/s (for the distance travelled).
  virtual double speed(int module) const = 0;
  /// The docks as they stand (global indices).
  virtual std::vector<Connection> connections() const = 0;
  /// The whole world as it stands: module poses and angles, docks, floor and obstacles — what the
  /// planner re-plans from and what `--final` writes (planner::sceneFromWorld).
  virtual planner::WorldState worldState() const = 0;

  // --- queries for the sensors (sensors.hpp); const and safe to call from several threads at once ---
  /// The first body (another module, an obstacle, or the floor's edge as a wall) along the ray from `origin`
  /// in direction `direction` (unit, world frame) within `max_range`, ignoring module `ignore`. The planar
  /// physics casts in the floor plane (z of origin and direction ignored); the mujoco physics in 3-D.
  virtual RayHit rayCast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range,
                         int ignore) const = 0;
  /// Indices of the modules whose frame origin lies within `radius` of (x, y) on the floor, ascending.
  virtual std::vector<int> modulesNear(const Eigen::Vector2d& xy, double radius) const = 0;
  /// True when something touches module `module`'s C0 ahead: a body within `travel` m of C0's face along its
  /// normal, over C0's face (the micro-switch; MicroSwitchSpec::travel).
  virtual bool activeFaceContact(int module, double travel) const = 0;
};

/// Which fidelity (`--physics`).
enum class PhysicsKind { Planar, Mujoco };
const char* toString(PhysicsKind kind);
/// "planar" or "mujoco"; throws std::invalid_argument naming the value otherwise.
PhysicsKind parsePhysicsKind(const std::string& text);

/// The physics of a world state. The world's modules rest as planner::worldFromScene placed them.
/// `candidate_docks`: docks that may be locked later (the mujoco physics declares a weld for each; the planar
/// one ignores them). Throws InputError when the world cannot be built in that physics (e.g. too many
/// modules for mujoco).
std::unique_ptr<Physics> makePhysics(PhysicsKind kind, const planner::WorldState& world,
                                     const std::vector<Connection>& candidate_docks = {});

}  // namespace m2r::swarm
