#pragma once
// A scene: the floor, box obstacles and assemblies placed on it (docs/scene-format.md). The start and the
// goal of a reconfiguration plan are scenes; a free module is an assembly of one.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "m2r/topology/assembly.hpp"

namespace m2r::planner {

/// The floor: the rectangle [-size_x/2, size_x/2] x [-size_y/2, size_y/2] of the plane z = 0, m. Nothing of
/// an assembly and no drive may leave it.
struct FloorSpec {
  double size_x = 4.0;
  double size_y = 4.0;
};

/// A box obstacle standing on the floor: centre (x, y, z) and full edge lengths, turned by yaw about z.
struct Obstacle {
  std::string name;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< m, world
  Eigen::Vector3d size = Eigen::Vector3d::Zero();    ///< m, full edge lengths before the yaw
  double yaw = 0;                                    ///< rad, about world z
  int line = 0;                                      ///< line in the scene file, 0 when built in code
};

/// One assembly of a scene, placed on the floor.
struct PlacedAssembly {
  /// The assembly; its T_world_base is the resting pose: Trans(x, y, z_rest) * Rz(yaw) * R_file, where R_file
  /// is the attitude of the assembly file's base_pose (its xyz is ignored) and z_rest puts the lowest wheel
  /// point or box vertex at z = 0 with the joints at `alpha` (restOnFloor, topology/floor_contact.hpp).
  Assembly assembly;
  double x = 0, y = 0, yaw = 0;  ///< the base module's frame origin on the floor (m) and its yaw (rad), as written
  Eigen::VectorXd alpha;         ///< motor angles, rad, assembly order (empty: zeros)
  /// R_file. Empty: finalizeScene() takes it from assembly.T_world_base (as loadAssembly() leaves it) and
  /// keeps it here, so that finalizing a scene twice gives the same poses.
  std::optional<Eigen::Matrix3d> R_file;
  int line = 0;                  ///< line of the entry in the scene file, 0 when built in code
};

struct Scene {
  std::string name;
  std::string source;                       ///< file it came from, "" when built in code
  std::shared_ptr<const ModuleSpec> spec;   ///< the one module type of every assembly
  FloorSpec floor;
  std::vector<Obstacle> obstacles;
  std::vector<PlacedAssembly> assemblies;

  int moduleCount() const;
  /// (assembly index, module index within it) of the module with this id, or {-1, -1}. Ids are unique
  /// across the scene.
  std::pair<int, int> find(const std::string& id) const;
};

struct SceneLoadOptions {
  std::shared_ptr<const ModuleSpec> default_spec;  ///< nullptr: the built-in M²rBot
  /// Top-level keys accepted besides the scene's and ignored (a world file's `simulation`, `goal`, ...:
  /// swarm/world.hpp reads them itself).
  std::vector<std::string> extra_keys;
};

/// Reads and validates a scene file (YAML or JSON, schema in docs/scene-format.md): ids unique across the
/// scene, every assembly valid, resting on the floor (support: floor) and inside the floor rectangle, joints
/// within limits, no assembly intersecting itself, another assembly or an obstacle (FCL, boxes shrunk by the
/// collision margin). Stability is not required: an assembly that tips is a verdict of the planner, not bad
/// input. Throws InputError naming the file, the line and the offending value.
Scene loadScene(const std::string& path, const SceneLoadOptions& options = {});
Scene parseScene(const std::string& text, const std::string& source, const SceneLoadOptions& options = {});
/// A start or a goal as the CLI takes it: a scene file (a mapping with the key `assemblies`) or one
/// assembly file, placed with its base at the floor's origin, yaw 0, joints 0, on the default floor.
Scene loadSceneOrAssembly(const std::string& path, const SceneLoadOptions& options = {});
/// True when the YAML/JSON text is a scene (a mapping with the key `assemblies`), false for anything else.
bool isSceneText(const std::string& text);

/// Validates a scene built in code (as loadScene does; a null spec becomes the first assembly's or the
/// built-in one, an empty alpha zeros) and fills each assembly's resting T_world_base, finalizing each
/// assembly (finalizeAssembly). Throws InputError naming scene.source and the entry's line.
void finalizeScene(Scene& scene);

/// The scene in the file schema, as YAML, with every assembly inline (reads back with parseScene to the
/// same scene), and as one line of JSON (the same schema; the plan file embeds it).
std::string sceneToYaml(const Scene& scene);
std::string sceneToJson(const Scene& scene);

}  // namespace m2r::planner
