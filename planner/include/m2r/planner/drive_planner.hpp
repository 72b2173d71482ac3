#pragma once
// Drive planning of one free, upright module on the floor (OMPL, SE(2)): from its pose to a goal pose, the
// path made executable for a differential drive (docs/planner.md, "Driving").
//
// A drive path is a list of poses [x, y, yaw] in which each step is either a turn in place (same x, y) or a
// straight segment along the heading (forward or backward: yaw equal at both ends and the displacement
// parallel to it). Such a path is what a differential drive executes exactly; its duration follows from the
// wheel speed limit: v_max for a segment, 2 v_max / track rad/s for a turn in place.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace m2r::planner {

/// A pose on the floor: x, y (m) and yaw (rad). For planDrive, driveDuration and sampleDrive the yaw is the
/// direction of travel: a straight step moves along (cos yaw, sin yaw). Plans, scenes and the replay use the
/// module frame's yaw instead (M²rBot drives along its +y, towards C0: (-sin yaw, cos yaw)); the one caller
/// that plans drives converts at the call (planner/src/sequence.cpp, Search::drive).
using Pose2 = Eigen::Vector3d;

/// True when the module placed at the pose touches nothing (the caller's collision check).
using PoseValidityFn = std::function<bool(const Pose2&)>;
/// At a valid pose p, a distance c(p) >= 0 (m) such that every pose reached from p by a motion in the floor
/// plane that moves a point of the module (fixed in its frame, at most DriveRequest::clearance_reach from the
/// pose's point) by at most c(p) is valid too (0: no such promise).
using PoseClearanceFn = std::function<double(const Pose2&)>;

struct DriveLimits {
  double max_speed = 0.15;  ///< m/s at the wheel rim (wheels.max_speed)
  double track = 0.07;      ///< m between the driven wheels (wheels.track)
  double turnRate() const { return 2.0 * max_speed / track; }  ///< rad/s of a turn in place
};

struct DriveRequest {
  std::uint64_t seed = 1;        ///< OMPL's RNG seed (ompl::RNG::setSeed), for a deterministic path
  double time_limit = 1.0;       ///< s, the PlannerTerminationCondition of the OMPL solve
  std::string planner = "RRTConnect";  ///< "RRTConnect", "PRM", "RRTstar" or "KPIECE1"
  /// Collision checks along any motion are at most this far apart: m of travel, and resolution / 0.05 m
  /// of turn (0.1 rad for the 5 mm default) about the module centre.
  double resolution = 0.005;
  /// The floor rectangle the module frame's origin must stay in, m (x_min, y_min, x_max, y_max).
  Eigen::Vector4d bounds = Eigen::Vector4d(-2, -2, 2, 2);
  bool simplify = true;          ///< OMPL's PathSimplifier before the conversion to turn + segment
  /// > 0: the OMPL solve also ends after this many calls of its termination condition (about one per
  /// planner iteration; ompl::base::IterationTerminationCondition). Unlike time_limit, this budget does not
  /// depend on the machine's speed or load, so a request answers the same on a busy machine (the swarm
  /// simulator's plans: byte-identical recordings). time_limit still ends a solve that runs past it.
  unsigned max_iterations = 0;
  /// Optional (with clearance_reach): the validity function's clearance, e.g.
  /// WorldCollisionChecker::ModuleProbe::clearance. The checks along a motion then skip the samples that a
  /// valid sample's clearance vouches for: every check answers as if each sample had been checked, so the
  /// paths are the same, with fewer calls of the validity function (docs/planner.md, "Driving").
  PoseClearanceFn clearance = {};
  /// m: the distance of the point whose motion the clearance bounds from the pose's point (x, y), so that a
  /// step of travel d and turn θ moves it by at most d + clearance_reach · |θ|.
  double clearance_reach = 0;
};

enum class DriveStatus {
  Solved,          ///< path found and converted; every step checked at the resolution
  StartInvalid,    ///< the start pose is in collision
  GoalInvalid,     ///< the goal pose is in collision
  Timeout,         ///< OMPL found no path within time_limit
};
const char* toString(DriveStatus status);

struct DriveResult {
  DriveStatus status = DriveStatus::Timeout;
  bool solved = false;
  std::string planner;          ///< the OMPL planner that ran ("" when none ran: the straight path was valid)
  std::vector<Pose2> path;      ///< turn-in-place / straight steps from start to goal (see the header comment)
  double length = 0;            ///< m travelled
  double turn = 0;              ///< rad turned
  double duration = 0;          ///< s at the limits
  double planning_seconds = 0;
  std::string reason;           ///< one sentence when not solved
};

/// Plans a drive from `start` to `goal`. The direct turn-drive-turn path is tried first; OMPL's planner runs
/// only when it collides. Deterministic for a seed.
DriveResult planDrive(const Pose2& start, const Pose2& goal, const PoseValidityFn& valid, const DriveLimits& limits,
                      const DriveRequest& request = {});

/// Duration of an executable drive path at the limits, s. Throws std::invalid_argument when a step is
/// neither a turn in place nor a straight segment along the heading (to 1e-9 m and 1e-9 rad).
double driveDuration(const std::vector<Pose2>& path, const DriveLimits& limits);

/// Every pose along an executable path at most `resolution` m (and resolution / 0.05 m rad) apart, ends included.
std::vector<Pose2> sampleDrive(const std::vector<Pose2>& path, double resolution);

/// Whether every pose of sampleDrive(path, resolution) is valid; with a clearance (DriveRequest::clearance,
/// clearance_reach) the samples a valid one vouches for are not checked. Throws std::invalid_argument as
/// sampleDrive() does.
bool drivePathValid(const std::vector<Pose2>& path, const PoseValidityFn& valid, double resolution,
                    const PoseClearanceFn& clearance = {}, double clearance_reach = 0);

/// The smallest signed angle a - b, in (-pi, pi].
double angleDiff(double a, double b);

}  // namespace m2r::planner
