#pragma once
// The HTML report of a reconfiguration plan (`m2r plan --report DIR`, docs/planner.md "Using it"): the
// verdict and totals, the start and the goal seen from above, then one figure per action: the floor from
// above after the action (svg_scene.hpp: drive paths and the docking approach drawn, the moving or docking
// module highlighted) beside the changed assembly (svg_assembly.hpp), and for every set_joints the torque
// load |τ_i| / rating_i of each joint along the path, recomputed here with the floor contact statics
// (dynamics/contact_statics.hpp) at every sample, with the rating line at 1.
//
// The page is self-contained (inline SVG and CSS, no scripts, no network). Figures carry
// class="step" data-step="k" data-type="set_joints|undock|drive|dock"; torque plots class="torque".
#include <string>
#include <vector>

#include "m2r/planner/plan.hpp"
#include "m2r/planner/sequence.hpp"
#include "m2r/planner/world_state.hpp"

namespace m2r::report {

struct PlanReportInput {
  const planner::PlanResult* result = nullptr;  ///< required; its plan holds start and goal (Planned or not)
  /// Start and goal as the planner got them (shown for every verdict; the plan's copies when Planned).
  const planner::Scene* start = nullptr;
  const planner::Scene* goal = nullptr;
  std::string command;        ///< the command line, shown in the header ("" = none)
  std::string replay;         ///< the replay's verdict in one sentence ("" = not replayed)
  std::vector<std::pair<std::string, std::string>> files;  ///< (relative path, text) links beside the page
  /// "" or the plan's 3-D viewer page beside the report (relative, "view.html"): linked at the top, and
  /// each step's figure links to VIEWER#t=<the step's end, s> (docs/viewer.md, "Links").
  std::string viewer;
};

struct PlanReportOptions {
  double torque_resolution = 0.02;  ///< rad between torque samples of a set_joints path (max-norm)
  int max_torque_samples = 400;     ///< per set_joints; the resolution is coarsened to stay below
};

/// The page (a complete HTML document).
std::string planReportHtml(const PlanReportInput& input, const PlanReportOptions& options = {});

/// One line for a user: "C0 of m3 docks onto C1 of m2 (N = 0) after a 5 cm approach", ...
std::string describeAction(const planner::Action& action);

/// Applies one action to a world state for viewing (no checks: `m2r replay` verifies plans). Throws
/// std::invalid_argument when the action names a module that is not in the world or a face the module
/// type does not have.
void applyActionForView(planner::WorldState& world, const planner::Action& action);

/// The component of `world` that a set_joints action moves (sorted module indices, componentAssembly()
/// order) and the action's waypoints in that order (modules the action does not list keep their angle).
/// Throws std::invalid_argument like applyActionForView, or on a waypoint of the wrong width.
std::vector<Eigen::VectorXd> setJointsPath(const planner::WorldState& world, const planner::Action& action,
                                           std::vector<int>& component);

/// Load |τ_i| / rating_i of every joint of an assembly along a set_joints path (rested on the floor at each
/// sample, contact statics): the assembly is the component of world `before` holding the action's modules.
struct JointLoadCurve {
  std::vector<std::string> ids;          ///< joints (module ids), component order
  std::vector<double> t;                 ///< s from the plan's start
  std::vector<std::vector<double>> load; ///< load[j][k]: joint j at sample k (NaN: no equilibrium)
  double worst = 0;                      ///< largest load over every joint and sample (inf: no equilibrium somewhere)
  int unstable = 0;                      ///< samples where the assembly does not stand
};
JointLoadCurve jointLoadAlong(const planner::WorldState& before, const planner::Action& action,
                              const PlanReportOptions& options = {});

}  // namespace m2r::report
