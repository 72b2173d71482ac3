#pragma once
// A reconfiguration plan as data: the start and goal scenes, the mapping of start modules to goal modules
// and the actions with their times (docs/planner.md, "PLAN.json"). The planner writes it, `m2r replay`
// and the swarm simulator read it, and so can tools outside m2r: the JSON schema is documented.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "m2r/planner/drive_planner.hpp"
#include "m2r/planner/scene.hpp"

namespace m2r::planner {

enum class ActionType {
  SetJoints,  ///< an assembly moves its joints along a path
  Undock,     ///< the active module's C0 releases
  Drive,      ///< a free, upright module drives on the floor
  Dock,       ///< the straight approach onto a passive face, then the latch locks
};
/// "set_joints", "undock", "drive", "dock".
const char* toString(ActionType type);

struct Action {
  ActionType type = ActionType::SetJoints;
  double t_start = 0;   ///< s from the plan's start
  double duration = 0;  ///< s, from the speed limits (latch time for undock/dock: PlanTiming)

  // set_joints: the moving assembly's module ids (the order of each waypoint's entries) and the path.
  std::vector<std::string> assembly;
  std::vector<Eigen::VectorXd> joint_path;

  // undock / dock: C0 of `active` releases from / locks onto `face` of `passive` with `orientation`.
  std::string active, passive, face;
  int orientation = 0;
  /// dock: the straight approach [x, y, yaw] of the active module, from its pose before the action to the
  /// docked pose (two poses), or empty when the faces already touch (the dock that closes a loop).
  std::vector<Pose2> approach;

  // drive: the free module and its executable path (drive_planner.hpp) from its current pose.
  std::string module;
  std::vector<Pose2> drive_path;

  std::string planner;  ///< OMPL planner that produced the path ("" for none: direct path or no path)
};

/// Fixed durations of the latch (not in the module file): s.
struct PlanTiming {
  double latch = 1.0;  ///< lock or release of one C0
};

struct Plan {
  Scene start;
  Scene goal;
  /// Start module id -> goal module id, for every module: the goal position each physical module ends in.
  std::map<std::string, std::string> mapping;
  std::vector<Action> actions;

  // What the planner knows of it (written to the file, not needed to replay it).
  int docks = 0, undocks = 0;
  int lower_bound = 0;     ///< proven lower bound on docks + undocks
  bool optimal = false;    ///< docks + undocks proven minimal
  std::uint64_t seed = 1;
  double planning_seconds = 0;

  double duration() const;  ///< s: end of the last action
};

/// The plan as JSON (docs/planner.md): one object, scenes inline in the scene schema.
std::string planToJson(const Plan& plan);
/// Reads a plan. Throws InputError naming `source`, the line (when known) and the offending value: unknown
/// action types, missing keys, ids not in the start scene, paths of the wrong width.
Plan parsePlanJson(const std::string& text, const std::string& source);
Plan loadPlan(const std::string& path);

}  // namespace m2r::planner
