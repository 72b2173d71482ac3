#pragma once
// The planar physics (Box2D; docs/swarm.md, "Planar physics"). Each body group — a free module or a docked
// assembly — is one Box2D body on the floor seen from above:
//   * a free upright module is a dynamic body with its footprint (the U_a and U_b boxes projected on the
//     floor); its two driven wheels push with Coulomb friction (wheels.friction x the wheel's normal load,
//     the module's weight shared by its four contacts), the wheel motors reach their commanded rim speed
//     within wheels.max_speed and wheels.max_acceleration, lateral slip is resisted by the same friction;
//   * an assembly is a dynamic body with the union of its modules' footprints, held by frame/floor friction
//     (frame_friction x weight) so that a push by a driving module does not shove it like ice; its joints
//     follow their targets at joint.velocity, its footprint follows its joints, and each step is checked by
//     the floor statics (dynamics/contact_statics.hpp): a motor whose load ratio would exceed 1 stalls;
//   * obstacles and the floor's edges are static bodies.
// Box2D is stepped single-threaded (deterministic); the sensor queries are read-only and run in parallel.
#include <memory>

#include "m2r/swarm/physics.hpp"

namespace m2r::swarm {

struct PlanarPhysicsOptions {
  int velocity_iterations = 8;  ///< Box2D solver iterations per step
  int position_iterations = 3;
  /// Sensor queries (rayCast, modulesNear, activeFaceContact) on uniform grids of the fixtures' polygons (the
  /// modules' rebuilt after each change over their bounding box, the walls' and obstacles' built once);
  /// false: Box2D's b2World::RayCast and QueryAABB (the reference, slower).
  bool query_grid = true;
};

/// Throws m2r::InputError for a floor, obstacle or module farther than 1638.4 m from the origin (Box2D's
/// float positions would be coarser than 0.1 mm; docs/swarm.md, "Planar physics").
std::unique_ptr<Physics> makePlanarPhysics(const planner::WorldState& world, const PlanarPhysicsOptions& options = {});

}  // namespace m2r::swarm
