#pragma once
// What planner/src/drive_planner.cpp and planner/src/joint_planner.cpp share about OMPL, and the drive
// problem's setup as the drive benchmark needs it (benchmarks/drive_planner_benchmark.cpp). Private to
// src/ and benchmarks/: OMPL's headers never reach m2r's public headers.
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <ompl/base/Planner.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>

#include "m2r/planner/drive_planner.hpp"

namespace m2r::planner::detail {

/// OMPL draws the seed of every ompl::RNG it constructs (samplers, planners, nearest-neighbour structures,
/// the path simplifier) from one process-wide generator that ompl::RNG::setSeed re-seeds (OMPL 1.5
/// src/ompl/util/src/RandomNumbers.cpp; after the first RNG it logs an error but still re-seeds). A plan is
/// therefore deterministic for a seed when setSeed and every construction and solve that follow run with no
/// other thread creating RNGs in between: planDrive and planJointPath hold this mutex over their OMPL part.
inline std::mutex& omplMutex() {
  static std::mutex mutex;
  return mutex;
}

/// The termination condition of a solve: time_limit seconds, or also `max_iterations` calls when > 0
/// (DriveRequest::max_iterations, JointPlanRequest::max_iterations: a budget independent of the machine's load).
/// OMPL 1.5 has no iteration condition of its own (IterationTerminationCondition came later), so the calls
/// are counted here; a planner polls its condition about once per iteration, from the solving thread.
inline ompl::base::PlannerTerminationCondition solveCondition(double time_limit, unsigned max_iterations) {
  ompl::base::PlannerTerminationCondition timed = ompl::base::timedPlannerTerminationCondition(time_limit);
  if (max_iterations == 0) return timed;
  auto calls = std::make_shared<unsigned>(0);
  ompl::base::PlannerTerminationCondition counted([calls, max_iterations] { return ++*calls > max_iterations; });
  return ompl::base::plannerOrTerminationCondition(timed, counted);
}

/// "within T s (or N iterations)": the budget of a solve for a Timeout's reason.
inline std::string budgetText(double time_limit, unsigned max_iterations) {
  return "within " + std::to_string(time_limit) + " s" +
         (max_iterations ? " or " + std::to_string(max_iterations) + " iterations" : "");
}

/// OMPL's seed for a request's 64-bit seed: OMPL's seed generator keeps 31 bits and rejects 0, so the seed
/// is reduced to 1 .. 2147483562 (one-to-one below 2147483562).
inline std::uint_fast32_t omplSeed(std::uint64_t seed) {
  return static_cast<std::uint_fast32_t>(1 + seed % 2147483562ULL);
}

/// OMPL writes its messages to the console by default; library code must not (docs/planner.md, "Driving").
inline void silenceOmpl() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); });
}

/// OMPL's shortcutting (PathSimplifier: reduceVertices, collapseCloseVertices, shortcutPath), each change
/// kept only when `path_ok` accepts the changed path. A shortcut splits an edge at an interpolated state and
/// checks only the new edge, yet the two pieces of the split edge are sampled at other points than the edge
/// was (and a drive's piece ends with a new turn), so every changed path is checked whole. B-spline
/// smoothing (PathSimplifier::simplify) is left out: it makes many short segments, each a stop and a turn
/// in place for a differential drive.
template <class PathOk>
void simplifyChecked(ompl::geometric::PathSimplifier& simplifier, ompl::geometric::PathGeometric& path,
                     const PathOk& path_ok) {
  for (int round = 0; round < 8; ++round) {
    bool changed = false;
    for (int op = 0; op < 3; ++op) {
      ompl::geometric::PathGeometric trial(path);
      const bool trial_changed = op == 0   ? simplifier.reduceVertices(trial)
                                 : op == 1 ? simplifier.collapseCloseVertices(trial)
                                           : simplifier.shortcutPath(trial);
      if (trial_changed && path_ok(trial)) {
        path = trial;
        changed = true;
      }
    }
    if (!changed) break;
  }
}

/// The OMPL planner of a drive or joint request by name ("RRTConnect", "PRM", "RRTstar", "KPIECE1");
/// throws std::invalid_argument for any other name.
ompl::base::PlannerPtr makePlanner(const std::string& name, const ompl::base::SpaceInformationPtr& si);

/// The drive problem exactly as planDrive() hands it to OMPL: SE(2) within request.bounds, state validity =
/// `valid` inside the bounds, the turn-drive-turn motion validator at request.resolution, start and goal.
/// No planner is set. The caller seeds (ompl::RNG::setSeed) before calling. Throws std::invalid_argument on
/// bad input, like planDrive().
ompl::geometric::SimpleSetupPtr makeDriveSetup(const Pose2& start, const Pose2& goal, const PoseValidityFn& valid,
                                               const DriveRequest& request);

/// From OMPL's solution path of the drive problem to planDrive()'s executable path: checked shortcutting
/// (when request.simplify; simplifyChecked), the ends set to the request's poses, the turn + segment
/// conversion and its check at request.resolution. Empty, with `reason` set, when that path collides.
std::optional<std::vector<Pose2>> executableDrive(const ompl::base::SpaceInformationPtr& si,
                                                  ompl::geometric::PathGeometric path, const Pose2& start,
                                                  const Pose2& goal, const PoseValidityFn& valid,
                                                  const DriveRequest& request, std::string& reason);

}  // namespace m2r::planner::detail
