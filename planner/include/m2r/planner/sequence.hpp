#pragma once
// The reconfiguration planner (docs/planner.md): from a start scene to a goal configuration, a sequence of
// undock / set_joints / drive / dock actions with the fewest docks + undocks it can prove.
//
// Combinatorial layer: A* over world states (docks, motor angles from a grid, free modules parked), cost =
// docks + undocks, heuristic = |E| + |E_goal| - 2 K, where K is the most docks a mapping of modules (up to
// the module's symmetry group) can keep; admissible because one dock or undock changes |E| by one and K by
// at most one. Successors are filtered by the geometric layer: FCL collision, floor contact statics,
// OMPL joint paths (joint_planner.hpp) and OMPL drives (drive_planner.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "m2r/planner/joint_planner.hpp"
#include "m2r/planner/plan.hpp"
#include "m2r/topology/termination.hpp"

namespace m2r::planner {

namespace detail {
/// A request with another time limit (for PlanRequest's defaults).
template <class R>
R withTimeLimit(R r, double seconds) {
  r.time_limit = seconds;
  return r;
}
}  // namespace detail

struct PlanRequest {
  std::uint64_t seed = 1;
  double time_limit = 10;          ///< s for the whole search; past it the best plan so far is returned
  /// Evaluations of successors the search may run (their geometric checks, the search's cost: a successor
  /// whose straight joint lines failed is evaluated a second time with OMPL), 0 for no limit. Past
  /// it the search ends as past the time limit (NoPlanInTime), but at the same point on every machine: the
  /// swarm simulator bounds its self-assembly groups this way (docs/swarm.md, "Determinism").
  int max_evaluations = 0;
  /// Where a new assembly is started (scene frame, m): the first free module of each new assembly drives
  /// to the free pose nearest this point, preferring one with room for the goal (docs/planner.md,
  /// "Where an assembly is built"). The floor's centre unless set.
  Eigen::Vector2d build_site = Eigen::Vector2d::Zero();
  /// Modules (start ids) that cannot act: no latch (never the active side of a dock or an undock), no
  /// wheels (never driven), no motor (their joints stay). The swarm simulator's dead modules, whose living
  /// partners it frees (docs/swarm.md, "Self-assembly").
  std::vector<std::string> inert;
  /// Up to this many modules the search is exhaustive up to the bound (proven minimal); beyond, weighted A*
  /// (anytime) with the bound and gap reported.
  int exact_max_modules = 8;
  /// Seconds of the relaxed search run before the full one (0: none), at most a quarter of time_limit and
  /// counted in it. It makes the same moves with only the checks that depend on the assemblies involved
  /// alone (no other assembly, obstacle, floor edge, drive or joint path between the ends): where it finds
  /// no plan the verdict is Unreachable at once, its cheapest cost is a lower bound on every plan
  /// (PlanResult::relaxed_bound), and the full search first follows its cheapest plans (docs/planner.md,
  /// "The relaxed search").
  double relaxed_time_limit = 0.25;
  /// Its budget of evaluated successors (0: no limit but the time), like max_evaluations; it ends at the
  /// budget or the time, whichever comes first (on the 2-core machine of docs/performance.md 20 000
  /// evaluations take about 1 s for four modules, longer for more, so the time usually ends it). It does not
  /// run when max_evaluations > 0: a search bounded by a count ends at the same point on every machine.
  int relaxed_max_evaluations = 20000;
  double anytime_weight = 2.0;     ///< heuristic weight beyond exact_max_modules
  /// An undock whose plain release fails turns one joint of its assembly to a grid value first. false: the
  /// first joint and value that work (one successor per undock). true: each joint and value is a successor
  /// of its own, so the search is exhaustive over every variant and its minimum is over a larger set of
  /// plans, at the price of many more successors (docs/planner.md, "What the action model allows").
  bool every_undock_variant = false;
  /// Motor angles the search may set a joint to before a dock or an undock, rad.
  std::vector<double> joint_grid = {-1.5707963267948966, 0.0, 1.5707963267948966};
  double standoff = 0.05;          ///< m from the pre-dock pose to the docked pose
  PlanTiming timing;
  /// Per drive: OMPL planner, resolution, time limit (0.1 s: a drive that an open floor allows is found in
  /// about a millisecond, and a failing one must not hold the search; docs/performance.md). The seed is
  /// derived from `seed` and the step.
  DriveRequest drive = detail::withTimeLimit(DriveRequest{}, 0.1);
  /// Per joint path, likewise (0.03 s: a failing query costs its whole budget, and failing joint paths are
  /// most of what an unfinished search spends; on 400 benchmark pairs 0.03 s lost no plan and no verdict
  /// that 0.1 s gave and decided 8 more within 2 s: docs/performance.md, "Reconfiguration planning").
  JointPlanRequest joints = detail::withTimeLimit(JointPlanRequest{}, 0.03);
  /// The share of `joints`' budget (time_limit and max_iterations) OMPL gets for a joint path whose straight
  /// line passes a state at which the component cannot stand on the floor (1: the whole budget, 0: OMPL
  /// all but skipped). In the benchmark of docs/performance.md OMPL solved none of 437 such queries at the
  /// whole budget, and 160 of the 554 others (docs/planner.md, "Where the straight line topples").
  double toppling_budget = 0.1;
  /// Joint paths of a component with more joints than this get toppling_budget of the budget too, their
  /// straight line standing or not: in that many dimensions OMPL seldom finds a path within its budget (in
  /// the benchmark of docs/performance.md 12 of 176 queries of seven to ten joints, against 98 of 253 of
  /// three to six; docs/planner.md, "Where OMPL seldom succeeds"). A large value: none.
  int full_budget_joints = 6;
  /// Polled with the time limit (before every expanded state and every grid probe): once true, the search
  /// ends as at its time limit (verdict NoPlanInTime, reason "stopped ..."). The Python module's Ctrl-C.
  TerminationCondition stop;

};

enum class PlanVerdict {
  Planned,          ///< a plan (optimal or not)
  GoalInfeasible,   ///< the goal cannot stand on the floor within the motor ratings
  Unreachable,      ///< the search proved no plan exists within the action model
  NoPlanInTime,     ///< the time limit ended the search without a plan
  Mismatch,         ///< start and goal differ in module count or module type
};
const char* toString(PlanVerdict verdict);

struct PlanResult {
  PlanVerdict verdict = PlanVerdict::NoPlanInTime;
  bool feasible = false;        ///< verdict == Planned
  std::string reason;           ///< one sentence (for GoalInfeasible: the joint and its load ratio)
  Plan plan;                    ///< the actions (empty unless Planned)
  int lower_bound = 0;          ///< proven lower bound on docks + undocks
  int relaxed_bound = -1;       ///< the relaxed search's cheapest cost (-1: it did not finish or did not run)
  bool optimal = false;
  int expanded = 0;             ///< search states expanded (the relaxed search's not counted)
  int evaluated = 0;            ///< evaluations of successors run (PlanRequest::max_evaluations)
  /// Joint paths whose straight line topples, given PlanRequest::toppling_budget of OMPL's budget.
  int toppling_queries = 0;
  /// Joint paths of more than PlanRequest::full_budget_joints joints, given toppling_budget of OMPL's budget
  /// (their straight line is not sampled, so they are not among toppling_queries).
  int wide_queries = 0;
  double planning_seconds = 0;
  Scene final_scene;            ///< the scene the plan ends in (Planned only)
};

PlanResult planReconfiguration(const Scene& start, const Scene& goal, const PlanRequest& request = {});

namespace detail {
/// The same search with the heuristic switched off when `use_heuristic` is false: uniform-cost search over
/// the same successors and checks (the brute-force reference planner of the tests). With it on, this is
/// planReconfiguration().
PlanResult planReconfigurationWith(const Scene& start, const Scene& goal, const PlanRequest& request,
                                   bool use_heuristic);
}  // namespace detail

}  // namespace m2r::planner
