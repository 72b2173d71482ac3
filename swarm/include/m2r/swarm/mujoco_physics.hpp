#pragma once
// The MuJoCo physics (docs/swarm.md, "MuJoCo physics"): the whole scene as one MJCF model — every module a
// free body (U_a, with its driven wheels as hinge joints under velocity actuators and its casters as
// frictionless spheres) carrying U_b on the motor's hinge, the motor a position servo whose force range is
// joint.effort (so it stalls at its rating), the floor a plane with the module file's friction, obstacles
// boxes; each dock the scene can form a weld equality, active at lock and inactive at release.
#include <memory>

#include "m2r/swarm/physics.hpp"

namespace m2r::swarm {

struct MujocoPhysicsOptions {
  /// s, MuJoCo's integrator step; Physics::step(dt) takes n = ceil(dt / timestep) equal steps of dt / n
  double timestep = 0.001;
  int max_modules = 64;     ///< larger worlds are refused (the mujoco physics is for small, faithful scenes)
  /// Docks that may be locked later (besides those of the world): one weld equality is declared for each
  /// (MuJoCo cannot add constraints to a compiled model). lock() of a dock not declared throws.
  std::vector<Connection> candidate_docks;
};

std::unique_ptr<Physics> makeMujocoPhysics(const planner::WorldState& world, const MujocoPhysicsOptions& options = {});

/// The MJCF text of the world as makeMujocoPhysics() builds it (for inspection and `m2r simulate --mjcf`).
std::string worldToMjcf(const planner::WorldState& world, const MujocoPhysicsOptions& options = {});

}  // namespace m2r::swarm
