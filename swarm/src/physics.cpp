// The physics interface's shared parts (physics.hpp): the floor pose, the kind's names, the factory.
#include "m2r/swarm/physics.hpp"

#include <stdexcept>

#include "m2r/planner/floor_docking.hpp"
#include "m2r/swarm/mujoco_physics.hpp"
#include "m2r/swarm/planar_physics.hpp"

namespace m2r::swarm {

Pose2 Physics::pose2(int module) const { return planner::floorPose(T_world_module(module)); }

const char* toString(PhysicsKind kind) {
  switch (kind) {
    case PhysicsKind::Planar: return "planar";
    case PhysicsKind::Mujoco: return "mujoco";
  }
  return "?";
}

PhysicsKind parsePhysicsKind(const std::string& text) {
  if (text == "planar") return PhysicsKind::Planar;
  if (text == "mujoco") return PhysicsKind::Mujoco;
  throw std::invalid_argument("physics '" + text + "': expected planar or mujoco");
}

std::unique_ptr<Physics> makePhysics(PhysicsKind kind, const planner::WorldState& world,
                                     const std::vector<Connection>& candidate_docks) {
  if (kind == PhysicsKind::Mujoco) {
    MujocoPhysicsOptions options;
    options.candidate_docks = candidate_docks;
    return makeMujocoPhysics(world, options);
  }
  return makePlanarPhysics(world);
}

}  // namespace m2r::swarm
