// Drive planning of one free module on the floor with OMPL in SE(2) (drive_planner.hpp; docs/planner.md,
// "Driving").
//
// Every motion between two poses a -> b is the differential drive's turn-drive-turn: turn in place at a to
// the heading of the segment a -> b (forward, or backward when that turns less), drive straight, turn in
// place to b's yaw. The OMPL motion validator checks exactly this motion at the request's resolution, so an
// OMPL path is executable edge by edge; the conversion then merges the two turns at each waypoint into one
// when that turn is valid too, and checks the whole result once more before it is returned.
#include "m2r/planner/drive_planner.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/RandomNumbers.h>

#include "ompl_support.hpp"

namespace m2r::planner {

namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

/// m: a turn is checked every resolution / kTurnRadius rad, so that a point this far from the module
/// centre moves at most one resolution between checks (drive_planner.hpp, DriveRequest::resolution).
constexpr double kTurnRadius = 0.05;
/// m and rad: the tolerance of "same position" and "same yaw" (drive_planner.hpp, driveDuration).
constexpr double kTol = 1e-9;
constexpr double kPi = std::numbers::pi;

bool finite(const Pose2& pose) { return pose.allFinite(); }

std::string poseText(const Pose2& pose) {
  std::ostringstream out;
  out.precision(17);
  out << "[" << pose.x() << ", " << pose.y() << ", " << pose.z() << "]";
  return out.str();
}

double stepLength(const Pose2& a, const Pose2& b) { return (b.head<2>() - a.head<2>()).norm(); }
bool samePosition(const Pose2& a, const Pose2& b) { return (b.head<2>() - a.head<2>()).norm() <= kTol; }
bool sameYaw(double a, double b) { return std::abs(angleDiff(a, b)) <= kTol; }

/// Appends `pose` unless it equals the last pose (same position and yaw).
void push(std::vector<Pose2>& poses, const Pose2& pose) {
  if (!poses.empty() && samePosition(poses.back(), pose) && sameYaw(poses.back().z(), pose.z())) return;
  poses.push_back(pose);
}

/// The turn-drive-turn motion a -> b with the segment at yaw `heading` (the direction a -> b, or its reverse
/// to drive backward); a pure turn when a and b share their position.
std::vector<Pose2> turnDriveTurn(const Pose2& a, const Pose2& b, double heading) {
  std::vector<Pose2> poses{a};
  if (!samePosition(a, b)) {
    push(poses, Pose2(a.x(), a.y(), heading));
    push(poses, Pose2(b.x(), b.y(), heading));
  }
  push(poses, b);
  if (poses.size() == 1) poses.push_back(b);  // a == b: one empty step, so that the motion has its two ends
  return poses;
}

/// The two headings of the segment a -> b, forward and backward, the one that turns less in total first.
/// Both costs and the tie-break (the heading in [0, pi) first) are the same for b -> a, so that the motion
/// b -> a sweeps exactly what a -> b sweeps: OMPL may check an edge in one direction and use it in the other
/// (PRM's roadmap is undirected).
std::array<double, 2> headings(const Pose2& a, const Pose2& b) {
  const Eigen::Vector2d d = b.head<2>() - a.head<2>();
  std::array<double, 2> h{angleDiff(std::atan2(d.y(), d.x()), 0.0), 0.0};
  h[1] = angleDiff(h[0] + kPi, 0.0);
  const auto cost = [&](double heading) {
    return std::abs(angleDiff(heading, a.z())) + std::abs(angleDiff(b.z(), heading));
  };
  const double c0 = cost(h[0]);
  const double c1 = cost(h[1]);
  if (c1 < c0 - 1e-12 || (std::abs(c1 - c0) <= 1e-12 && h[1] >= 0.0 && h[1] < kPi)) std::swap(h[0], h[1]);
  return h;
}

/// Number of equal sub-steps of the step a -> b at the resolution.
int subSteps(const Pose2& a, const Pose2& b, double resolution) {
  const double distance = (b.head<2>() - a.head<2>()).norm();
  const double turn = std::abs(angleDiff(b.z(), a.z()));
  const double steps = std::max(distance / resolution, turn / (resolution / kTurnRadius));
  return std::max(1, static_cast<int>(std::ceil(steps - 1e-12)));
}

Pose2 interpolate(const Pose2& a, const Pose2& b, double t) {
  Pose2 pose;
  pose.head<2>() = a.head<2>() + t * (b.head<2>() - a.head<2>());
  pose.z() = a.z() + t * angleDiff(b.z(), a.z());
  return pose;
}

/// The validity of a pose and, optionally, its clearance (DriveRequest::clearance, clearance_reach).
struct PoseCheck {
  PoseValidityFn valid;
  PoseClearanceFn clearance;  ///< empty: every sample is checked
  double reach = 0;
};

/// The first invalid sample of the step a -> b in n sub-steps, sample i being b for i = n and
/// interpolate(a, b, i / n) before; n + 1 when all are valid. With a clearance, a sample checked valid (a
/// itself when `a_valid`) vouches for the samples after it that lie within its clearance: from it to
/// sample j no point of the module moves farther than (j - i) times the step's bound per sample (travel
/// plus reach times turn, interpolate being linear in x, y and yaw), and those samples are not checked. The
/// answer is the same as checking every sample.
int firstInvalid(const Pose2& a, const Pose2& b, int n, const PoseCheck& check, bool a_valid) {
  const double per_sample = check.clearance ? (stepLength(a, b) + check.reach * std::abs(angleDiff(b.z(), a.z()))) / n : 0.0;
  int vouching = 0;  // the sample whose clearance holds
  double clear = a_valid && check.clearance ? check.clearance(a) : 0.0;
  for (int i = 1; i <= n; ++i) {
    if (check.clearance && (i - vouching) * per_sample < clear) continue;
    const Pose2 pose = i == n ? b : interpolate(a, b, static_cast<double>(i) / n);
    if (!check.valid(pose)) return i;
    if (check.clearance) {
      vouching = i;
      clear = check.clearance(pose);
    }
  }
  return n + 1;
}

/// Checks every pose of the motion at the resolution; the first pose only when `check_first`.
bool motionValid(const std::vector<Pose2>& poses, const PoseCheck& check, double resolution, bool check_first) {
  if (check_first && !check.valid(poses.front())) return false;
  for (std::size_t k = 0; k + 1 < poses.size(); ++k) {
    const int n = subSteps(poses[k], poses[k + 1], resolution);
    // poses[k] was checked as the last sample of the step before (or the first pose, when checked).
    if (firstInvalid(poses[k], poses[k + 1], n, check, k > 0 || check_first) <= n) return false;
  }
  return true;
}

/// The first valid turn-drive-turn motion a -> b (the one that turns less first, then the other); a is
/// assumed valid. Empty when both collide.
std::optional<std::vector<Pose2>> driveEdge(const Pose2& a, const Pose2& b, const PoseCheck& valid,
                                            double resolution) {
  if (samePosition(a, b)) {
    std::vector<Pose2> poses = turnDriveTurn(a, b, 0.0);
    if (motionValid(poses, valid, resolution, false)) return poses;
    return std::nullopt;
  }
  for (double heading : headings(a, b)) {
    std::vector<Pose2> poses = turnDriveTurn(a, b, heading);
    if (motionValid(poses, valid, resolution, false)) return poses;
  }
  return std::nullopt;
}

Pose2 toPose(const ob::State* state) {
  const auto* se2 = state->as<ob::SE2StateSpace::StateType>();
  return Pose2(se2->getX(), se2->getY(), se2->getYaw());
}

void fromPose(const Pose2& pose, ob::State* state) {
  auto* se2 = state->as<ob::SE2StateSpace::StateType>();
  se2->setXY(pose.x(), pose.y());
  const double yaw = angleDiff(pose.z(), 0.0);
  se2->setYaw(yaw >= kPi ? yaw - 2.0 * kPi : yaw);  // SO2StateSpace::satisfiesBounds wants [-pi, pi)
}

/// OMPL's motion check = the turn-drive-turn motion of driveEdge() at the resolution.
class DriveMotionValidator : public ob::MotionValidator {
 public:
  DriveMotionValidator(ob::SpaceInformation* si, PoseCheck check, double resolution)
      : ob::MotionValidator(si), check_(std::move(check)), resolution_(resolution) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = driveEdge(toPose(s1), toPose(s2), check_, resolution_).has_value();
    (ok ? valid_ : invalid_)++;
    return ok;
  }

  /// When the motion collides, the last valid pose reported is on the straight part of the preferred
  /// option (its motion from s1 is the same turn and part of the same segment), or s1 itself.
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    const Pose2 a = toPose(s1);
    const Pose2 b = toPose(s2);
    if (driveEdge(a, b, check_, resolution_)) {
      ++valid_;
      return true;
    }
    ++invalid_;
    Pose2 last = a;
    double fraction = 0.0;
    const std::vector<Pose2> poses = turnDriveTurn(a, b, headings(a, b)[0]);
    for (std::size_t k = 0; k + 1 < poses.size(); ++k) {
      const bool straight = !samePosition(poses[k], poses[k + 1]);
      const int n = subSteps(poses[k], poses[k + 1], resolution_);
      const int invalid = firstInvalid(poses[k], poses[k + 1], n, check_, k > 0);
      // Every sample before the first invalid one is valid; the last of them on the straight part counts.
      if (straight && invalid > 1) {
        fraction = static_cast<double>(invalid - 1) / n;
        last = interpolate(poses[k], poses[k + 1], fraction);
      }
      if (invalid <= n) break;
    }
    if (last_valid.first != nullptr) fromPose(last, last_valid.first);
    last_valid.second = fraction;
    return false;
  }

 private:
  PoseCheck check_;
  double resolution_;
};

void checkRequest(const Pose2& start, const Pose2& goal, const DriveRequest& request) {
  if (!finite(start)) throw std::invalid_argument("planDrive: the start pose must be finite, got " + poseText(start));
  if (!finite(goal)) throw std::invalid_argument("planDrive: the goal pose must be finite, got " + poseText(goal));
  if (!(request.resolution > 0.0) || !std::isfinite(request.resolution))
    throw std::invalid_argument("planDrive: request.resolution must be a positive number of m, got " +
                                std::to_string(request.resolution));
  if (!(request.time_limit > 0.0) || !std::isfinite(request.time_limit))
    throw std::invalid_argument("planDrive: request.time_limit must be a positive number of s, got " +
                                std::to_string(request.time_limit));
  const Eigen::Vector4d& b = request.bounds;
  if (!b.allFinite() || !(b[0] < b[2]) || !(b[1] < b[3]))
    throw std::invalid_argument("planDrive: request.bounds must be finite (x_min, y_min, x_max, y_max) with min < max");
  for (const Pose2* pose : {&start, &goal}) {
    if (pose->x() < b[0] || pose->x() > b[2] || pose->y() < b[1] || pose->y() > b[3])
      throw std::invalid_argument(std::string("planDrive: the ") + (pose == &start ? "start" : "goal") + " pose " +
                                  poseText(*pose) + " is outside request.bounds; hint: widen the bounds");
  }
}

/// `valid` restricted to the bounds of the request, with the request's clearance (DriveRequest::clearance)
/// capped by the distance of the pose's point to the bounds' edges (a point the turns do not move).
PoseCheck withinBounds(const PoseValidityFn& valid, const DriveRequest& request) {
  const Eigen::Vector4d b = request.bounds;
  PoseCheck check;
  check.valid = [valid, b](const Pose2& pose) {
    return pose.x() >= b[0] && pose.x() <= b[2] && pose.y() >= b[1] && pose.y() <= b[3] && valid(pose);
  };
  if (request.clearance) {
    check.clearance = [clearance = request.clearance, b](const Pose2& pose) {
      const double edge = std::min({pose.x() - b[0], b[2] - pose.x(), pose.y() - b[1], b[3] - pose.y()});
      return std::max(0.0, std::min(edge, clearance(pose)));
    };
    check.reach = request.clearance_reach;
  }
  return check;
}

/// True when b lies on the ray of the straight step from a along its heading direction and c extends it.
bool collinearSameWay(const Pose2& a, const Pose2& b, const Pose2& c) {
  if (!sameYaw(a.z(), b.z()) || !sameYaw(b.z(), c.z())) return false;
  const Eigen::Vector2d u = b.head<2>() - a.head<2>();
  const Eigen::Vector2d v = c.head<2>() - b.head<2>();
  if (u.norm() <= kTol || v.norm() <= kTol) return false;
  return std::abs(u.x() * v.y() - u.y() * v.x()) <= kTol * (u.norm() + v.norm()) && u.dot(v) > 0.0;
}

/// The executable path through the OMPL waypoints: each edge's validated turn-drive-turn motion, the two
/// turns at a waypoint merged into one when that turn is valid, consecutive segments along one line joined.
std::optional<std::vector<Pose2>> convert(const std::vector<Pose2>& waypoints, const PoseCheck& valid,
                                          double resolution, std::string& reason) {
  std::vector<Pose2> path{waypoints.front()};
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const std::optional<std::vector<Pose2>> edge = driveEdge(waypoints[i], waypoints[i + 1], valid, resolution);
    if (!edge) {
      reason = "the OMPL path's edge from " + poseText(waypoints[i]) + " to " + poseText(waypoints[i + 1]) +
               " collides as a turn-drive-turn motion";
      return std::nullopt;
    }
    for (std::size_t k = 1; k < edge->size(); ++k) {
      const Pose2& next = (*edge)[k];
      // Merge a turn that follows a turn at the same position when the single turn is valid.
      // (All three positions within the tolerance of each other, so that a merged turn never drifts.)
      if (path.size() >= 2 && samePosition(path[path.size() - 2], path.back()) && samePosition(path.back(), next) &&
          samePosition(path[path.size() - 2], next)) {
        const std::vector<Pose2> merged{path[path.size() - 2], next};
        if (motionValid(merged, valid, resolution, false)) {
          path.back() = next;
          if (sameYaw(path[path.size() - 2].z(), next.z())) path.pop_back();
          continue;
        }
      }
      if (path.size() >= 2 && collinearSameWay(path[path.size() - 2], path.back(), next)) {
        path.back() = next;
        continue;
      }
      push(path, next);
    }
  }
  if (path.size() == 1) path.push_back(waypoints.back());
  return path;
}

}  // namespace

const char* toString(DriveStatus status) {
  switch (status) {
    case DriveStatus::Solved: return "solved";
    case DriveStatus::StartInvalid: return "start invalid";
    case DriveStatus::GoalInvalid: return "goal invalid";
    case DriveStatus::Timeout: return "timeout";
  }
  return "?";
}

double angleDiff(double a, double b) {
  double d = std::remainder(a - b, 2.0 * kPi);
  if (d <= -kPi) d += 2.0 * kPi;
  return d;
}

double driveDuration(const std::vector<Pose2>& path, const DriveLimits& limits) {
  if (!(limits.max_speed > 0.0) || !(limits.track > 0.0) || !std::isfinite(limits.max_speed) ||
      !std::isfinite(limits.track))
    throw std::invalid_argument("driveDuration: limits.max_speed and limits.track must be positive, got " +
                                std::to_string(limits.max_speed) + " m/s and " + std::to_string(limits.track) + " m");
  double seconds = 0.0;
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (!finite(path[k]))
      throw std::invalid_argument("driveDuration: pose " + std::to_string(k) + " is not finite: " + poseText(path[k]));
    if (k == 0) continue;
    const Pose2& a = path[k - 1];
    const Pose2& b = path[k];
    const Eigen::Vector2d d = b.head<2>() - a.head<2>();
    if (d.norm() <= kTol) {
      seconds += std::abs(angleDiff(b.z(), a.z())) / limits.turnRate();
      continue;
    }
    const Eigen::Vector2d heading(std::cos(a.z()), std::sin(a.z()));
    const double lateral = std::abs(heading.x() * d.y() - heading.y() * d.x());
    if (!sameYaw(a.z(), b.z()) || lateral > kTol)
      throw std::invalid_argument("driveDuration: step " + std::to_string(k - 1) + " from " + poseText(a) + " to " +
                                  poseText(b) + " is neither a turn in place nor a straight segment along the heading");
    seconds += d.norm() / limits.max_speed;
  }
  return seconds;
}

std::vector<Pose2> sampleDrive(const std::vector<Pose2>& path, double resolution) {
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    throw std::invalid_argument("sampleDrive: resolution must be a positive number of m, got " +
                                std::to_string(resolution));
  std::vector<Pose2> samples;
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (!finite(path[k]))
      throw std::invalid_argument("sampleDrive: pose " + std::to_string(k) + " is not finite: " + poseText(path[k]));
    if (k == 0) {
      samples.push_back(path[0]);
      continue;
    }
    const int n = subSteps(path[k - 1], path[k], resolution);
    for (int i = 1; i <= n; ++i)
      samples.push_back(i == n ? path[k] : interpolate(path[k - 1], path[k], static_cast<double>(i) / n));
  }
  return samples;
}

bool drivePathValid(const std::vector<Pose2>& path, const PoseValidityFn& valid, double resolution,
                    const PoseClearanceFn& clearance, double clearance_reach) {
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    throw std::invalid_argument("drivePathValid: resolution must be a positive number of m, got " +
                                std::to_string(resolution));
  for (std::size_t k = 0; k < path.size(); ++k)
    if (!finite(path[k]))
      throw std::invalid_argument("drivePathValid: pose " + std::to_string(k) + " is not finite: " + poseText(path[k]));
  if (path.empty()) return true;
  if (path.size() == 1) return valid(path[0]);
  return motionValid(path, PoseCheck{valid, clearance, clearance_reach}, resolution, true);
}

namespace detail {

ompl::base::PlannerPtr makePlanner(const std::string& name, const ompl::base::SpaceInformationPtr& si) {
  if (name == "RRTConnect") return std::make_shared<og::RRTConnect>(si);
  if (name == "PRM") return std::make_shared<og::PRM>(si);
  if (name == "RRTstar") return std::make_shared<og::RRTstar>(si);
  if (name == "KPIECE1") return std::make_shared<og::KPIECE1>(si);
  throw std::invalid_argument("unknown planner '" + name + "'; expected RRTConnect, PRM, RRTstar or KPIECE1");
}

ompl::geometric::SimpleSetupPtr makeDriveSetup(const Pose2& start, const Pose2& goal, const PoseValidityFn& valid,
                                               const DriveRequest& request) {
  if (!valid) throw std::invalid_argument("planDrive: the validity function is empty");
  checkRequest(start, goal, request);
  silenceOmpl();
  auto space = std::make_shared<ob::SE2StateSpace>();
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, request.bounds[0]);
  bounds.setLow(1, request.bounds[1]);
  bounds.setHigh(0, request.bounds[2]);
  bounds.setHigh(1, request.bounds[3]);
  space->setBounds(bounds);
  // Planners that count interpolation steps (PathGeometric::interpolate, KPIECE1's projections) use the
  // same step as the checks.
  space->setLongestValidSegmentFraction(std::min(1.0, request.resolution / space->getMaximumExtent()));
  auto setup = std::make_shared<og::SimpleSetup>(space);
  const PoseCheck inside = withinBounds(valid, request);
  setup->setStateValidityChecker([inside](const ob::State* state) { return inside.valid(toPose(state)); });
  const ob::SpaceInformationPtr& si = setup->getSpaceInformation();
  si->setMotionValidator(std::make_shared<DriveMotionValidator>(si.get(), inside, request.resolution));
  ob::ScopedState<ob::SE2StateSpace> s(space), g(space);
  fromPose(start, s.get());
  fromPose(goal, g.get());
  setup->setStartAndGoalStates(s, g);
  return setup;
}

std::optional<std::vector<Pose2>> executableDrive(const ompl::base::SpaceInformationPtr& si,
                                                  ompl::geometric::PathGeometric path, const Pose2& start,
                                                  const Pose2& goal, const PoseValidityFn& valid,
                                                  const DriveRequest& request, std::string& reason) {
  const PoseCheck inside = withinBounds(valid, request);
  if (request.simplify) {
    og::PathSimplifier simplifier(si);
    simplifyChecked(simplifier, path, [&](og::PathGeometric& trial) {
      const std::vector<ob::State*>& states = trial.getStates();
      for (std::size_t k = 0; k + 1 < states.size(); ++k)
        if (!driveEdge(toPose(states[k]), toPose(states[k + 1]), inside, request.resolution)) return false;
      return true;
    });
  }
  std::vector<Pose2> waypoints;
  for (const ob::State* state : path.getStates()) waypoints.push_back(toPose(state));
  if (waypoints.empty()) {
    reason = "OMPL's solution path is empty";
    return std::nullopt;
  }
  // The path's ends are the request's poses (OMPL holds the yaw wrapped to [-pi, pi)).
  if (samePosition(waypoints.front(), start) && sameYaw(waypoints.front().z(), start.z()))
    waypoints.front() = start;
  else
    waypoints.insert(waypoints.begin(), start);
  if (samePosition(waypoints.back(), goal) && sameYaw(waypoints.back().z(), goal.z()))
    waypoints.back() = goal;
  else
    waypoints.push_back(goal);
  std::optional<std::vector<Pose2>> executable = convert(waypoints, inside, request.resolution, reason);
  if (executable && !motionValid(*executable, inside, request.resolution, true)) {
    reason = "the converted turn + segment path collides when checked again";
    executable.reset();
  }
  return executable;
}

}  // namespace detail

DriveResult planDrive(const Pose2& start, const Pose2& goal, const PoseValidityFn& valid, const DriveLimits& limits,
                      const DriveRequest& request) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!valid) throw std::invalid_argument("planDrive: the validity function is empty");
  checkRequest(start, goal, request);
  if (!(limits.max_speed > 0.0) || !(limits.track > 0.0) || !std::isfinite(limits.max_speed) ||
      !std::isfinite(limits.track))
    throw std::invalid_argument("planDrive: limits.max_speed and limits.track must be positive, got " +
                                std::to_string(limits.max_speed) + " m/s and " + std::to_string(limits.track) + " m");
  if (request.planner != "RRTConnect" && request.planner != "PRM" && request.planner != "RRTstar" &&
      request.planner != "KPIECE1")
    throw std::invalid_argument("planDrive: unknown planner '" + request.planner +
                                "'; expected RRTConnect, PRM, RRTstar or KPIECE1");
  const PoseCheck inside = withinBounds(valid, request);

  DriveResult result;
  const auto finish = [&](DriveResult& r) -> DriveResult {
    r.planning_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  const auto solved = [&](std::vector<Pose2> path) {
    result.status = DriveStatus::Solved;
    result.solved = true;
    result.reason.clear();
    result.length = 0.0;
    result.turn = 0.0;
    for (std::size_t k = 1; k < path.size(); ++k) {
      result.length += stepLength(path[k - 1], path[k]);
      result.turn += std::abs(angleDiff(path[k].z(), path[k - 1].z()));
    }
    result.duration = driveDuration(path, limits);
    result.path = std::move(path);
  };

  if (!inside.valid(start)) {
    result.status = DriveStatus::StartInvalid;
    result.reason = "the start pose " + poseText(start) + " is in collision";
    return finish(result);
  }
  if (!inside.valid(goal)) {
    result.status = DriveStatus::GoalInvalid;
    result.reason = "the goal pose " + poseText(goal) + " is in collision";
    return finish(result);
  }
  if (std::optional<std::vector<Pose2>> direct = driveEdge(start, goal, inside, request.resolution)) {
    solved(std::move(*direct));
    return finish(result);
  }

  std::optional<std::vector<Pose2>> path;
  std::string reason;
  {
    std::lock_guard<std::mutex> lock(detail::omplMutex());
    detail::silenceOmpl();
    ompl::RNG::setSeed(detail::omplSeed(request.seed));
    og::SimpleSetupPtr setup = detail::makeDriveSetup(start, goal, valid, request);
    ob::PlannerPtr planner = detail::makePlanner(request.planner, setup->getSpaceInformation());
    result.planner = planner->getName();
    setup->setPlanner(planner);
    setup->setup();
    const ob::PlannerStatus status = setup->solve(detail::solveCondition(request.time_limit, request.max_iterations));
    if (status != ob::PlannerStatus::EXACT_SOLUTION || !setup->haveExactSolutionPath()) {
      result.status = DriveStatus::Timeout;
      result.reason = "OMPL's " + result.planner + " found no path " +
                      detail::budgetText(request.time_limit, request.max_iterations) + " (" + status.asString() + ")";
      return finish(result);
    }
    path = detail::executableDrive(setup->getSpaceInformation(), setup->getSolutionPath(), start, goal, valid, request,
                                   reason);
  }
  if (!path) {
    result.status = DriveStatus::Timeout;
    result.reason = reason;
    return finish(result);
  }
  solved(std::move(*path));
  return finish(result);
}

}  // namespace m2r::planner
