#pragma once
// The coordinator (docs/swarm.md, "Executing a plan"): hands the actions of a plan (planner/plan.hpp) to
// the modules, starts independent actions at once, waits for each one's outcome, and after a failure asks
// for a new plan from the scene as it stands.
//
// Two actions depend on each other when they touch a common module, where an action touches every module of
// the components it acts on as the plan's world stands just before it (set_joints: its assembly; undock: the
// assembly it splits; dock: both parts; drive: the module, and when the module's next action is a dock of its
// C0, what that dock touches: the drive ends at the pre-dock pose beside the partner's assembly, which must
// be finished there first). Each action waits for the earlier actions it
// depends on; the others run in parallel. Drives that meet are resolved by the controllers (Blocked, a new
// path).
#include <vector>

#include "m2r/planner/plan.hpp"
#include "m2r/planner/world_state.hpp"

namespace m2r::swarm {

enum class ActionStatus { Waiting, Running, Done, Failed };

class Coordinator {
 public:
  /// `start`: the world the plan starts from (its module ids are the plan's). Throws InputError when an
  /// action names a module the world does not have.
  Coordinator(const planner::Plan& plan, const planner::WorldState& start);
  /// Actions whose dependencies are all Done and that have not started, ascending. After a failure: none,
  /// unless failures are local (setLocalFailures), when only the actions that wait for the failed one (and
  /// so never become ready) stop; the caller keeps the failed action's independent part from starting.
  std::vector<int> ready() const;
  /// Local failures (self-assembly: the groups of a merged plan share no module, so one group's failure need
  /// not stop the others). Default off: the first failure stops every start.
  void setLocalFailures(bool on) { local_failures_ = on; }
  void start(int action);
  void finish(int action, bool ok);
  ActionStatus status(int action) const;
  const planner::Plan& plan() const { return plan_; }
  /// Every action Done.
  bool done() const;
  /// Some action Failed: the simulator re-plans from the current scene.
  bool failed() const;
  /// The actions each action waits for, ascending (for tests and the report): every earlier action that
  /// touches a module it touches.
  const std::vector<std::vector<int>>& dependencies() const { return depends_on_; }
  /// The global module indices (in `start`) each action touches, ascending.
  const std::vector<std::vector<int>>& touches() const { return touches_; }

 private:
  planner::Plan plan_;
  std::vector<std::vector<int>> depends_on_;
  std::vector<std::vector<int>> touches_;
  std::vector<std::vector<int>> dependents_;
  std::vector<int> pending_;      ///< dependencies not yet Done
  std::vector<ActionStatus> status_;
  int done_ = 0;
  int failed_ = 0;
  bool local_failures_ = false;
};

}  // namespace m2r::swarm
