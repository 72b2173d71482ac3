#pragma once
// Joint-space motion of one assembly (OMPL, a real vector space in the joint box): from one motor-angle
// vector to another, every state along the path valid by the caller's check (collision and floor statics
// in the planner), checked at a fixed resolution (docs/planner.md, "Moving joints").
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace m2r::planner {

/// True when the assembly at these motor angles (rad, assembly order) is valid.
using JointValidityFn = std::function<bool(const Eigen::VectorXd&)>;

/// True when the motion from one state to the next is valid, both states valid and at most the resolution
/// apart on a straight line the planner checks (e.g. a rested attitude that turns continuously rather than
/// falling onto another support). Called for every two consecutive states of every motion checked, the
/// later one right after it passed the validity function.
using JointStepFn = std::function<bool(const Eigen::VectorXd& from, const Eigen::VectorXd& to)>;

struct JointPlanRequest {
  std::uint64_t seed = 1;
  double time_limit = 1.0;             ///< s, PlannerTerminationCondition
  std::string planner = "RRTConnect";  ///< "RRTConnect" or "PRM"
  /// Largest step between two checked states, rad (max-norm over joints).
  double resolution = 0.02;
  bool simplify = true;                ///< OMPL's PathSimplifier (shortcutting), re-checked at the resolution
  /// > 0: the OMPL solve also ends after this many calls of its termination condition (about one per
  /// planner iteration; ompl::base::IterationTerminationCondition). Unlike time_limit, this budget does not
  /// depend on the machine's speed or load, so a request answers the same on a busy machine (the swarm
  /// simulator's plans: byte-identical recordings). time_limit still ends a solve that runs past it.
  unsigned max_iterations = 0;
  /// Checked between consecutive states of every motion (OMPL's motion validator, the straight line, the
  /// simplified path), so the planner searches only among motions that pass it; empty: every motion whose
  /// states are valid is valid.
  JointStepFn step_valid = {};
};

enum class JointPlanStatus { Solved, StartInvalid, GoalInvalid, Timeout };
const char* toString(JointPlanStatus status);

struct JointPlanResult {
  JointPlanStatus status = JointPlanStatus::Timeout;
  bool solved = false;
  std::string planner;                 ///< "" when the straight line was valid and OMPL did not run
  std::vector<Eigen::VectorXd> path;   ///< waypoints from start to goal (straight lines between them valid)
  int checks = 0;                      ///< validity calls made
  double planning_seconds = 0;
  std::string reason;
};

/// Plans a joint path inside [lower, upper] (rad). The straight line is tried first (checked at the
/// resolution); OMPL runs only when it is invalid. Throws std::invalid_argument on mismatched sizes or a
/// start/goal outside the box.
JointPlanResult planJointPath(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, const Eigen::VectorXd& start,
                              const Eigen::VectorXd& goal, const JointValidityFn& valid,
                              const JointPlanRequest& request = {});

/// Every state along a waypoint path at most `resolution` rad apart (max-norm), ends included.
std::vector<Eigen::VectorXd> sampleJointPath(const std::vector<Eigen::VectorXd>& path, double resolution);

/// Duration of a joint path at the speed limits (rad/s per joint): each segment takes max_i |Δα_i| / v_i.
double jointPathDuration(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& velocity_limit);

}  // namespace m2r::planner
