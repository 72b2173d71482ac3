#pragma once
// The planner's working picture of a scene: every module with its pose and motor angle, every dock, the
// floor and the obstacles. Assemblies are its connected components; docking and undocking add and remove
// one connection. Both the sequence search (sequence.hpp) and the scene writer go through it.
#include <string>
#include <vector>

#include "m2r/planner/scene.hpp"
#include "m2r/topology/floor_contact.hpp"

namespace m2r::planner {

struct WorldModule {
  std::string id;
  Eigen::Isometry3d T_world_module = Eigen::Isometry3d::Identity();  ///< frame 0 (U_a) in the world
  double alpha = 0;                                                   ///< motor angle, rad
};

struct WorldState {
  std::shared_ptr<const ModuleSpec> spec;
  FloorSpec floor;
  std::vector<Obstacle> obstacles;
  std::vector<WorldModule> modules;     ///< global module index = position here (scene order)
  std::vector<Connection> connections;  ///< active/passive are global module indices

  int size() const { return static_cast<int>(modules.size()); }
  int indexOf(const std::string& id) const;
};

/// The scene's modules in scene order (assembly by assembly, each in assembly order) with their resting
/// poses; connections re-indexed globally.
WorldState worldFromScene(const Scene& scene);
/// The scene of a world state: one PlacedAssembly per component (components() order), its base the
/// component's first module, x, y from that module's pose, yaw the yaw of its roll-pitch-yaw angles and
/// R_file = Rz(-yaw) * R_world_base (roll and pitch: docs/scene-format.md). T_world_base is the world's pose
/// as it stands (not rested again, not validated). Throws std::invalid_argument when a pose is not finite.
Scene sceneFromWorld(const WorldState& world, const std::string& name);

/// Connected components, each sorted ascending, ordered by their smallest module index.
std::vector<std::vector<int>> components(const WorldState& world);
/// Component (index into components()) of every module.
std::vector<int> componentOf(const WorldState& world);

/// The assembly of one component: ids and docks from the world, base = component[0], T_world_base its
/// pose, validated with finalizeAssembly(). Module i of the assembly is component[i].
Assembly componentAssembly(const WorldState& world, const std::vector<int>& component);
/// The world of one component alone: its modules in component order (module i is component[i]), their poses
/// and angles, the docks between them re-indexed; floor and obstacles copied (a checker built with another
/// floor, as the relaxed search's, ignores them).
WorldState componentWorld(const WorldState& world, const std::vector<int>& component);
/// Motor angles of a component in componentAssembly() order.
Eigen::VectorXd componentAlpha(const WorldState& world, const std::vector<int>& component);
/// The largest floor (x, y) distance between the frame origins of two modules of one component, m: how far
/// an assembly reaches from any of its modules (where one is built, docs/planner.md, "Dock").
double floorSpread(const WorldState& world);

/// How the planner, its replay and its pictures rest an assembly whose joints turn on the floor: the vertical
/// drop, then restOnFloor's settling, up to kJointTurnTilt in all from the attitude the turn began in
/// (docs/planner.md, "Moving joints on the floor").
constexpr double kJointTurnTilt = 0.7853981633974483;  // 45°
RestOnFloorRequest jointTurnRest();
/// A joint path rocks its assembly smoothly when, sampled kJointTurnSample rad apart (max-norm; the
/// replay's default resolution), the rested base attitude turns by at most kJointTurnMaxJump rad from one
/// sample to the next: more is a fall onto another support, not a rocking.
constexpr double kJointTurnSample = 0.01;
constexpr double kJointTurnMaxJump = 0.05;

/// Sets the component's motor angles and rests it on the floor: forward kinematics from its base
/// (component[0], attitude and x, y kept), then restOnFloor with `rest` (jointTurnRest() after a joint turn:
/// the settling). Updates every T_world_module and alpha of the component; returns the rest result.
RestOnFloorResult setComponentJoints(WorldState& world, const std::vector<int>& component,
                                     const Eigen::VectorXd& alpha, const RestOnFloorRequest& rest = {});

}  // namespace m2r::planner
