#pragma once
// Replays a plan with checks of its own, written apart from the planner's (docs/planner.md, "Replay"): the
// planner's output is verified, not trusted.
//
// Each action is applied to the start scene in order and checked:
//  * graph changes are legal: undock needs a docked C0; dock needs a free C0 on the active module, a free
//    passive face with that orientation allowed, and the faces back to back at the end of the approach;
//  * drive: the module is free and upright on its wheels, the path starts at its pose, every step is a turn
//    in place or a straight segment along the heading, and the duration respects wheels.max_speed;
//  * set_joints: the path starts at the assembly's current angles, stays in the joint limits, and its
//    duration respects joint.velocity;
//  * FCL collision (between modules, with obstacles, the floor and its edge) at every sample of every path
//    (resolution below), and floor contact statics (stable, load ratio <= 1) at every sample of a set_joints
//    and after every undock and dock for every assembly that changed;
//  * at the end, the scene's configuration equals the goal's up to isomorphism (canonical forms of every
//    assembly, as a multiset), and the mapping sends the final assemblies onto the goal's.
#include <string>

#include "m2r/planner/plan.hpp"
#include "m2r/topology/canonical.hpp"

namespace m2r::planner {

struct ReplayRequest {
  double drive_resolution = 0.002;  ///< m between collision samples of a drive (and 0.04 rad of a turn)
  double joint_resolution = 0.01;   ///< rad between samples of a set_joints path
  double pose_tolerance = 1e-6;     ///< m / rad: path continuity, faces back to back
  double time_tolerance = 1e-6;     ///< s: a duration may be this much shorter than the limits allow
  /// set_joints states rested as the planner rests them, settling (jointTurnRest(), world_state.hpp); false:
  /// the drop alone, the base attitude kept (the planner's model before settling; the tests compare).
  bool settle = true;
};

struct ReplayResult {
  bool ok = false;
  int step = -1;         ///< index of the first failing action, -1 when ok (or for a final-state failure: actions.size())
  double instant = 0;    ///< s from the plan's start of the failing sample
  std::string what;      ///< one sentence: what failed, naming modules, faces, values
  int checks = 0;        ///< collision and statics checks made
};

ReplayResult replayPlan(const Scene& start, const Plan& plan, const ReplayRequest& request = {});

/// The canonical code of an assembly's configuration, "tree:" or "ring:" and the slot string of its canonical
/// form: two assemblies are the same configuration (isomorphic, up to the module's symmetry) exactly when
/// their codes are equal. This is how the replay compares the final configuration with the goal (as a
/// multiset of codes, one per assembly), and how the swarm simulator does. Throws std::invalid_argument for
/// an assembly of more than one loop. The first overload reuses a CanonicalForm of `spec` (faster in loops).
std::string configurationCode(CanonicalForm& canonical, const ModuleSpec& spec, const Assembly& assembly);
std::string configurationCode(const ModuleSpec& spec, const Assembly& assembly);

}  // namespace m2r::planner
