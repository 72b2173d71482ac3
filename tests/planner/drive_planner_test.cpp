// Drive planning with OMPL (planner/include/m2r/planner/drive_planner.hpp). The module is a rectangle on a
// floor of axis-aligned box obstacles, both defined with a separating-axis test of their own
// (tests/planner/drive_footprint.hpp, shared with the drive benchmark). The
// planner sees the obstacles grown by its resolution, so that a path checked at that resolution is
// collision-free in between (drive_planner.hpp, DriveRequest::resolution); every returned path is then
// re-sampled here at 1 mm against the true obstacles, and every step is checked to be a turn in place or a
// straight segment along the heading with tolerance code of this file.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "drive_footprint.hpp"
#include "m2r/planner/drive_planner.hpp"

namespace m2r::planner {
namespace {

constexpr double kPi = std::numbers::pi;

using test::Box;
using test::overlaps;

struct Floor {
  std::vector<Box> boxes;
  bool free(const Pose2& pose, double grow) const {
    for (const Box& box : boxes)
      if (overlaps(pose, box, grow)) return false;
    return true;
  }
};

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

/// Each step is a turn in place (position kept to 1e-9 m) or straight along the heading (yaw kept to 1e-9
/// rad, displacement parallel to it to 1e-9 m).
void expectExecutable(const std::vector<Pose2>& path) {
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Eigen::Vector2d d = path[k].head<2>() - path[k - 1].head<2>();
    if (d.norm() <= 1e-9) continue;
    EXPECT_LE(std::abs(wrap(path[k].z() - path[k - 1].z())), 1e-9) << "step " << k << " turns while it drives";
    const double lateral = std::abs(-std::sin(path[k - 1].z()) * d.x() + std::cos(path[k - 1].z()) * d.y());
    EXPECT_LE(lateral, 1e-9) << "step " << k << " is not along the heading";
  }
}

/// Re-samples every step at 1 mm of travel (and 1 mm of corner travel in a turn, 0.02 rad) against the
/// true obstacles; returns the number of poses checked.
int expectFreeAt1mm(const std::vector<Pose2>& path, const Floor& floor) {
  int checked = 0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Pose2& a = path[k - 1];
    const Pose2& b = path[k];
    const double turn = wrap(b.z() - a.z());
    const double distance = (b.head<2>() - a.head<2>()).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(std::max(distance / 0.001, std::abs(turn) / 0.02))));
    for (int i = 0; i <= n; ++i) {
      const double t = static_cast<double>(i) / n;
      const Pose2 pose(a.x() + t * (b.x() - a.x()), a.y() + t * (b.y() - a.y()), a.z() + t * turn);
      ++checked;
      if (!floor.free(pose, 0.0)) {
        ADD_FAILURE() << "collision at step " << k << ", t = " << t << ", pose " << pose.transpose();
        return checked;
      }
    }
  }
  return checked;
}

double pathLength(const std::vector<Pose2>& path) {
  double length = 0;
  for (std::size_t k = 1; k < path.size(); ++k) length += (path[k].head<2>() - path[k - 1].head<2>()).norm();
  return length;
}

void expectEnds(const DriveResult& result, const Pose2& start, const Pose2& goal) {
  ASSERT_GE(result.path.size(), 2u);
  EXPECT_EQ(result.path.front(), start);
  EXPECT_EQ(result.path.back(), goal);
}

PoseValidityFn plannerView(const Floor& floor, const DriveRequest& request) {
  return [&floor, grow = request.resolution](const Pose2& pose) { return floor.free(pose, grow); };
}

TEST(DrivePlanner, EmptyFloorGivesTheDirectPath) {
  const Floor floor;
  const DriveLimits limits;
  const DriveRequest request;
  const Pose2 start(0.1, -0.2, 0.3);
  const Pose2 goal(1.2, 0.6, -2.0);
  const DriveResult result = planDrive(start, goal, plannerView(floor, request), limits, request);
  ASSERT_TRUE(result.solved) << result.reason;
  EXPECT_EQ(result.status, DriveStatus::Solved);
  EXPECT_EQ(result.planner, "");
  expectEnds(result, start, goal);
  expectExecutable(result.path);
  // turn, one segment, turn
  EXPECT_LE(result.path.size(), 4u);
  const double distance = (goal.head<2>() - start.head<2>()).norm();
  EXPECT_NEAR(result.length, distance, 1e-12);
  EXPECT_NEAR(pathLength(result.path), distance, 1e-12);
  EXPECT_NEAR(result.duration, result.length / limits.max_speed + result.turn / limits.turnRate(), 1e-12);
  EXPECT_NEAR(result.duration, driveDuration(result.path, limits), 1e-12);
  // The direct path turns the least of forward and backward.
  const double heading = std::atan2(goal.y() - start.y(), goal.x() - start.x());
  const double forward = std::abs(wrap(heading - start.z())) + std::abs(wrap(goal.z() - heading));
  const double backward = std::abs(wrap(heading + kPi - start.z())) + std::abs(wrap(goal.z() - heading - kPi));
  EXPECT_NEAR(result.turn, std::min(forward, backward), 1e-12);
}

TEST(DrivePlanner, PureTurnAndNoMotion) {
  const Floor floor;
  const DriveLimits limits;
  const Pose2 start(0.0, 0.0, 0.0);
  const Pose2 goal(0.0, 0.0, 3.0);
  const DriveResult turn = planDrive(start, goal, plannerView(floor, {}), limits);
  ASSERT_TRUE(turn.solved);
  ASSERT_EQ(turn.path.size(), 2u);
  EXPECT_NEAR(turn.turn, 3.0, 1e-12);
  EXPECT_EQ(turn.length, 0.0);
  const DriveResult still = planDrive(start, start, plannerView(floor, {}), limits);
  ASSERT_TRUE(still.solved);
  EXPECT_EQ(still.duration, 0.0);
}

TEST(DrivePlanner, DurationIdentities) {
  const DriveLimits limits;  // 0.15 m/s, 0.07 m track
  EXPECT_NEAR(driveDuration({Pose2(0, 0, 0), Pose2(0.15, 0, 0)}, limits), 1.0, 1e-12);
  // backward along the heading
  EXPECT_NEAR(driveDuration({Pose2(0, 0, kPi / 2), Pose2(0, -0.15, kPi / 2)}, limits), 1.0, 1e-12);
  EXPECT_NEAR(driveDuration({Pose2(1, 1, 0.2), Pose2(1, 1, 0.2 + kPi)}, limits), kPi / (2 * 0.15 / 0.07), 1e-12);
  // the shortest way round: -3 rad to +3 rad is 2 pi - 6 rad
  EXPECT_NEAR(driveDuration({Pose2(0, 0, -3.0), Pose2(0, 0, 3.0)}, limits), (2 * kPi - 6.0) / limits.turnRate(), 1e-12);
  EXPECT_EQ(driveDuration({}, limits), 0.0);
  EXPECT_THROW(driveDuration({Pose2(0, 0, 0), Pose2(0.1, 0.1, 0)}, limits), std::invalid_argument);
  EXPECT_THROW(driveDuration({Pose2(0, 0, 0), Pose2(0.1, 0, 0.1)}, limits), std::invalid_argument);
  EXPECT_THROW(driveDuration({Pose2(0, 0, 0), Pose2(0.1, 0, 0)}, DriveLimits{.max_speed = 0.0}), std::invalid_argument);
}

TEST(DrivePlanner, SampleDriveSpacing) {
  const std::vector<Pose2> path{Pose2(0, 0, 0), Pose2(0, 0, 1.0), Pose2(0.1 * std::cos(1.0), 0.1 * std::sin(1.0), 1.0)};
  const double resolution = 0.005;
  const std::vector<Pose2> samples = sampleDrive(path, resolution);
  EXPECT_EQ(samples.front(), path.front());
  EXPECT_EQ(samples.back(), path.back());
  // 1 rad at 0.1 rad per check, 0.1 m at 5 mm per check
  EXPECT_EQ(samples.size(), 1u + 10u + 20u);
  for (std::size_t k = 1; k < samples.size(); ++k) {
    EXPECT_LE((samples[k].head<2>() - samples[k - 1].head<2>()).norm(), resolution + 1e-12);
    EXPECT_LE(std::abs(wrap(samples[k].z() - samples[k - 1].z())), resolution / 0.05 + 1e-12);
  }
}

/// A wall across the straight line from start to goal, with gaps at both ends.
Floor wallFloor() { return Floor{{Box{0.45, -0.6, 0.55, 0.6}}}; }

TEST(DrivePlanner, WallForcesOmplAndThePathIsFreeAt1mm) {
  const Floor floor = wallFloor();
  const DriveLimits limits;
  const Pose2 start(0.0, 0.0, 0.0);
  const Pose2 goal(1.0, 0.1, kPi / 2);
  for (const char* name : {"RRTConnect", "KPIECE1", "PRM", "RRTstar"}) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      SCOPED_TRACE(::testing::Message() << name << " seed " << seed);
      DriveRequest request{.seed = seed, .time_limit = 0.3, .planner = name};
      const DriveResult result = planDrive(start, goal, plannerView(floor, request), limits, request);
      ASSERT_TRUE(result.solved) << result.reason;
      EXPECT_EQ(result.planner, name);
      expectEnds(result, start, goal);
      expectExecutable(result.path);
      const int checked = expectFreeAt1mm(result.path, floor);
      // around the wall: at least to y = 0.6 + half the module and back
      EXPECT_GT(result.length, 2 * 0.6);
      EXPECT_NEAR(result.length, pathLength(result.path), 1e-9);
      EXPECT_NEAR(result.duration, result.length / limits.max_speed + result.turn / limits.turnRate(), 1e-9);
      EXPECT_GT(result.planning_seconds, 0.0);
      std::cout << name << " seed " << seed << ": " << result.path.size() << " poses, " << result.length << " m, "
                << result.turn << " rad, " << result.duration << " s, planned in " << result.planning_seconds << " s; "
                << checked << " poses re-checked at 1 mm\n";
    }
  }
}

TEST(DrivePlanner, TurnsAreCheckedInANarrowCorridor) {
  // A corridor along x, 0.07 m wide: the module (0.08 x 0.05 m) drives along it but cannot turn inside.
  const Floor floor{{Box{-0.5, 0.035, 1.0, 0.5}, Box{-0.5, -0.5, 1.0, -0.035}, Box{-0.6, -0.5, -0.5, 0.5}}};
  const DriveLimits limits;
  const Pose2 start(0.2, 0.0, 0.0);
  const Pose2 goal(1.5, 0.5, kPi / 2);
  DriveRequest request{.seed = 11, .time_limit = 1.0, .resolution = 0.002, .bounds = Eigen::Vector4d(-0.45, -1, 2, 1)};
  std::cout << "seed " << request.seed << "\n";
  ASSERT_TRUE(floor.free(start, request.resolution));
  // Turning at the start would collide: the direct path is not available.
  ASSERT_FALSE(floor.free(Pose2(0.2, 0.0, 0.3), 0.0));
  const DriveResult result = planDrive(start, goal, plannerView(floor, request), limits, request);
  ASSERT_TRUE(result.solved) << result.reason;
  EXPECT_EQ(result.planner, "RRTConnect");
  expectEnds(result, start, goal);
  expectExecutable(result.path);
  expectFreeAt1mm(result.path, floor);
  // Every turn in place of more than 0.3 rad happens outside the corridor (in it, the corners reach the
  // walls at 0.04 sin 0.3 + 0.025 cos 0.3 = 0.0357 m > 0.035 m).
  for (std::size_t k = 1; k < result.path.size(); ++k) {
    if (std::abs(wrap(result.path[k].z() - result.path[k - 1].z())) > 0.3) {
      const Pose2& p = result.path[k];
      EXPECT_GT(p.x(), 1.0 - 0.01) << "turn at " << p.transpose();
    }
  }
}

TEST(DrivePlanner, YawsBeyondPiAreKeptAtTheEnds) {
  // OMPL holds yaw in [-pi, pi); the returned path starts and ends at the request's poses as given.
  const Floor floor = wallFloor();
  const Pose2 start(0.0, 0.0, 7.0);
  const Pose2 goal(1.0, 0.1, -10.0);
  const DriveRequest request{.seed = 4};
  std::cout << "seed " << request.seed << "\n";
  const DriveResult result = planDrive(start, goal, plannerView(floor, request), DriveLimits{}, request);
  ASSERT_TRUE(result.solved) << result.reason;
  EXPECT_EQ(result.planner, "RRTConnect");
  expectEnds(result, start, goal);
  expectExecutable(result.path);
  expectFreeAt1mm(result.path, floor);
  // a yaw of exactly pi (OMPL's bound is open there) as the goal
  const DriveResult to_pi = planDrive(start, Pose2(1.0, 0.1, kPi), plannerView(floor, request), DriveLimits{}, request);
  ASSERT_TRUE(to_pi.solved) << to_pi.reason;
  EXPECT_EQ(to_pi.path.back(), Pose2(1.0, 0.1, kPi));
}

TEST(DrivePlanner, SameSeedSamePath) {
  const Floor floor = wallFloor();
  const Pose2 start(0.0, 0.0, 0.0);
  const Pose2 goal(1.0, 0.1, kPi / 2);
  for (const char* name : {"RRTConnect", "KPIECE1"}) {
    for (std::uint64_t seed : {5u, 6u}) {
      SCOPED_TRACE(::testing::Message() << name << " seed " << seed);
      DriveRequest request{.seed = seed, .time_limit = 2.0, .planner = name};
      const DriveResult a = planDrive(start, goal, plannerView(floor, request), DriveLimits{}, request);
      const DriveResult b = planDrive(start, goal, plannerView(floor, request), DriveLimits{}, request);
      ASSERT_TRUE(a.solved && b.solved) << a.reason << " / " << b.reason;
      ASSERT_EQ(a.path.size(), b.path.size());
      for (std::size_t k = 0; k < a.path.size(); ++k) EXPECT_EQ(a.path[k], b.path[k]) << "pose " << k;
    }
  }
  // Different seeds explore differently: among four seeds at least two paths differ.
  std::vector<std::vector<Pose2>> paths;
  for (std::uint64_t seed = 20; seed < 24; ++seed) {
    DriveRequest request{.seed = seed};
    paths.push_back(planDrive(start, goal, plannerView(floor, request), DriveLimits{}, request).path);
  }
  bool differ = false;
  for (std::size_t i = 1; i < paths.size(); ++i) differ = differ || paths[i] != paths[0];
  EXPECT_TRUE(differ);
}

TEST(DrivePlanner, SameSeedFromThreadsAtOnce) {
  // planDrive serialises its OMPL part and seeds OMPL inside it (planner/src/ompl_support.hpp), so calls
  // from several threads at once give the paths of sequential calls.
  const Floor floor = wallFloor();
  const Pose2 start(0.0, 0.0, 0.0);
  const Pose2 goal(1.0, 0.1, kPi / 2);
  const std::vector<std::uint64_t> seeds{5, 5, 9, 5};
  std::cout << "seeds 5 and 9\n";
  std::vector<std::vector<Pose2>> expected;
  for (std::uint64_t seed : seeds) {
    DriveRequest request{.seed = seed, .time_limit = 2.0};
    expected.push_back(planDrive(start, goal, plannerView(floor, request), DriveLimits{}, request).path);
  }
  std::vector<std::vector<Pose2>> got(seeds.size());
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < seeds.size(); ++i)
    threads.emplace_back([&, i] {
      DriveRequest request{.seed = seeds[i], .time_limit = 2.0};
      got[i] = planDrive(start, goal, plannerView(floor, request), DriveLimits{}, request).path;
    });
  for (std::thread& thread : threads) thread.join();
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    ASSERT_FALSE(expected[i].empty());
    EXPECT_EQ(got[i], expected[i]) << "call " << i << ", seed " << seeds[i];
  }
}

TEST(DrivePlanner, PrmCallsTheValidityFunctionFromTheCallingThreadOnly) {
  // OMPL's PRM runs a second thread (PRM::checkForSolution); with one goal state it only searches the
  // roadmap, so a validity function that is not thread-safe (a collision scene) is safe to pass.
  const Floor floor = wallFloor();
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> calls{0}, elsewhere{0};
  const PoseValidityFn valid = [&](const Pose2& pose) {
    ++calls;
    if (std::this_thread::get_id() != caller) ++elsewhere;
    return floor.free(pose, 0.005);
  };
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    DriveRequest request{.seed = seed, .time_limit = 0.5, .planner = "PRM"};
    const DriveResult result = planDrive(Pose2(0.0, 0.0, 0.0), Pose2(1.0, 0.1, kPi / 2), valid, DriveLimits{}, request);
    EXPECT_TRUE(result.solved) << "seed " << seed << ": " << result.reason;
    EXPECT_EQ(result.planner, "PRM");
  }
  EXPECT_GT(calls.load(), 0);
  EXPECT_EQ(elsewhere.load(), 0);
}

TEST(DrivePlanner, EnclosedGoalTimesOut) {
  // A closed room around the goal.
  const Floor floor{
      {Box{0.8, 0.8, 1.2, 0.85}, Box{0.8, 1.15, 1.2, 1.2}, Box{0.8, 0.8, 0.85, 1.2}, Box{1.15, 0.8, 1.2, 1.2}}};
  const Pose2 start(0.0, 0.0, 0.0);
  const Pose2 goal(1.0, 1.0, 0.0);
  for (const char* name : {"RRTConnect", "PRM"}) {
    DriveRequest request{.seed = 3, .time_limit = 0.3, .planner = name};
    std::cout << name << " seed " << request.seed << "\n";
    const auto t0 = std::chrono::steady_clock::now();
    const DriveResult result = planDrive(start, goal, plannerView(floor, request), DriveLimits{}, request);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_FALSE(result.solved);
    EXPECT_EQ(result.status, DriveStatus::Timeout);
    EXPECT_TRUE(result.path.empty());
    EXPECT_FALSE(result.reason.empty());
    EXPECT_GE(seconds, request.time_limit * 0.9);
    EXPECT_LT(seconds, request.time_limit + 0.5);
    EXPECT_LE(result.planning_seconds, seconds);
  }
}

TEST(DrivePlanner, AnIterationBudgetEndsTheSolveWhateverTheClock) {
  // The enclosed goal again: with a 30 s time limit and a budget of 300 iterations the solve ends on the
  // budget, long before the clock, and says so.
  const Floor room{
      {Box{0.8, 0.8, 1.2, 0.85}, Box{0.8, 1.15, 1.2, 1.2}, Box{0.8, 0.8, 0.85, 1.2}, Box{1.15, 0.8, 1.2, 1.2}}};
  DriveRequest request{.seed = 3, .time_limit = 30, .planner = "RRTConnect"};
  request.max_iterations = 300;
  const auto t0 = std::chrono::steady_clock::now();
  const DriveResult stuck =
      planDrive(Pose2(0, 0, 0), Pose2(1, 1, 0), plannerView(room, request), DriveLimits{}, request);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(stuck.status, DriveStatus::Timeout);
  EXPECT_LT(seconds, 10.0) << "the budget, not the 30 s clock, must end the solve";
  EXPECT_NE(stuck.reason.find("300 iterations"), std::string::npos) << stuck.reason;
  // Around the wall a budget that suffices gives the same path on every call.
  const Floor floor = wallFloor();
  request.max_iterations = 20000;
  const DriveResult a = planDrive(Pose2(0, 0, 0), Pose2(1, 0.1, kPi / 2), plannerView(floor, request), DriveLimits{}, request);
  const DriveResult b = planDrive(Pose2(0, 0, 0), Pose2(1, 0.1, kPi / 2), plannerView(floor, request), DriveLimits{}, request);
  ASSERT_TRUE(a.solved) << a.reason;
  ASSERT_EQ(a.path.size(), b.path.size());
  for (size_t k = 0; k < a.path.size(); ++k) EXPECT_EQ(a.path[k], b.path[k]) << "pose " << k;
}

TEST(DrivePlanner, InvalidStartAndGoal) {
  const Floor floor = wallFloor();
  const DriveResult start_in_wall =
      planDrive(Pose2(0.5, 0.0, 0.0), Pose2(1.0, 0.0, 0.0), plannerView(floor, {}), DriveLimits{});
  EXPECT_EQ(start_in_wall.status, DriveStatus::StartInvalid);
  EXPECT_FALSE(start_in_wall.solved);
  EXPECT_FALSE(start_in_wall.reason.empty());
  const DriveResult goal_in_wall =
      planDrive(Pose2(0.0, 0.0, 0.0), Pose2(0.5, 0.3, 0.0), plannerView(floor, {}), DriveLimits{});
  EXPECT_EQ(goal_in_wall.status, DriveStatus::GoalInvalid);
  EXPECT_STREQ(toString(DriveStatus::GoalInvalid), "goal invalid");
}

TEST(DrivePlanner, BadInputsThrow) {
  const Floor floor;
  const PoseValidityFn valid = plannerView(floor, {});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(planDrive(Pose2(nan, 0, 0), Pose2(1, 0, 0), valid, {}), std::invalid_argument);
  EXPECT_THROW(planDrive(Pose2(0, 0, 0), Pose2(1, inf, 0), valid, {}), std::invalid_argument);
  EXPECT_THROW(planDrive(Pose2(0, 0, 0), Pose2(1, 0, nan), valid, {}), std::invalid_argument);
  EXPECT_THROW(planDrive(Pose2(0, 0, 0), Pose2(3, 0, 0), valid, {}), std::invalid_argument);  // outside bounds
  EXPECT_THROW(planDrive(Pose2(0, 0, 0), Pose2(1, 0, 0), valid, {}, {.planner = "RRT"}), std::invalid_argument);
  EXPECT_THROW(planDrive(Pose2(0, 0, 0), Pose2(1, 0, 0), valid, {}, {.resolution = 0}), std::invalid_argument);
  EXPECT_THROW(planDrive(Pose2(0, 0, 0), Pose2(1, 0, 0), valid, {}, {.time_limit = -1}), std::invalid_argument);
  EXPECT_THROW(planDrive(Pose2(0, 0, 0), Pose2(1, 0, 0), valid, {.track = 0}), std::invalid_argument);
  EXPECT_THROW(planDrive(Pose2(0, 0, 0), Pose2(1, 0, 0), PoseValidityFn{}, {}), std::invalid_argument);
  EXPECT_THROW(sampleDrive({Pose2(0, 0, 0)}, 0.0), std::invalid_argument);
}

/// The footprint's clearance on `floor` at a free pose: the distance from its centre to the nearest grown
/// box less its circumradius (reach 0: the footprint turns about its centre). Written here from the box
/// geometry alone, not from the library's probe.
PoseClearanceFn footprintClearance(const Floor& floor, double grow) {
  return [&floor, grow](const Pose2& pose) {
    double c = std::numeric_limits<double>::infinity();
    for (const Box& b : floor.boxes) {
      const double dx = std::max({b.x0 - grow - pose.x(), 0.0, pose.x() - b.x1 - grow});
      const double dy = std::max({b.y0 - grow - pose.y(), 0.0, pose.y() - b.y1 - grow});
      c = std::min(c, std::hypot(dx, dy) - std::hypot(test::kHalfLong, test::kHalfWide));
    }
    return std::max(0.0, c - 1e-9);
  };
}

/// Eight seeded random boxes on the 2 m floor, the start and goal corners (-0.9, -0.9) and (0.9, 0.9) kept
/// free.
Floor clutteredFloor(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-0.8, 0.8), size(0.05, 0.3);
  Floor floor;
  while (floor.boxes.size() < 8) {
    const double x = pos(rng), y = pos(rng), w = size(rng), h = size(rng);
    const Box box{x - w / 2, y - h / 2, x + w / 2, y + h / 2};
    Floor one{{box}};
    if (!one.free(Pose2(-0.9, -0.9, 0.0), 0.1) || !one.free(Pose2(0.9, 0.9, 0.0), 0.1)) continue;
    floor.boxes.push_back(box);
  }
  return floor;
}

TEST(DrivePlanner, RandomClutteredFloors) {
  // Seeded random floors of eight boxes; every solved path is executable and free at 1 mm. A floor may wall
  // the goal off (its map is printed then), but most leave a way round.
  int solved = 0;
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(::testing::Message() << "floor seed " << seed);
    const Floor floor = clutteredFloor(seed);
    DriveRequest request{.seed = seed, .time_limit = 1.0, .bounds = Eigen::Vector4d(-1, -1, 1, 1)};
    const Pose2 start(-0.9, -0.9, 0.0);
    const Pose2 goal(0.9, 0.9, kPi);
    const DriveResult result = planDrive(start, goal, plannerView(floor, request), DriveLimits{}, request);
    std::cout << "floor seed " << seed << ": " << toString(result.status) << " by '" << result.planner << "', "
              << result.length << " m in " << result.planning_seconds << " s\n";
    if (!result.solved) {
      for (int row = 19; row >= 0; --row) {
        for (int col = 0; col < 40; ++col)
          std::cout << (floor.free(Pose2(-1 + col * 0.05 + 0.025, -1 + row * 0.1 + 0.05, 0.0), 0.0) ? '.' : '#');
        std::cout << "\n";
      }
      EXPECT_EQ(result.status, DriveStatus::Timeout);
      continue;
    }
    ++solved;
    expectEnds(result, start, goal);
    expectExecutable(result.path);
    expectFreeAt1mm(result.path, floor);
  }
  EXPECT_GE(solved, 4);
}

// DriveRequest::clearance changes which samples are checked, never an answer: on seeded cluttered floors,
// with an iteration budget (so that both runs make the same OMPL iterations) and the planners whose runs
// repeat (PRM is left out: it grows its roadmap in a thread of its own, so its iterations depend on the
// machine's load), the result with the clearance is the result without it (status, planner, every pose of
// the path), with fewer validity calls.
TEST(DrivePlanner, AClearanceSkipsChecksAndChangesNoPath) {
  long with_calls = 0, without_calls = 0;
  int solved = 0, compared = 0;
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    const Floor floor = clutteredFloor(seed);
    for (const char* planner : {"RRTConnect", "RRTstar", "KPIECE1"}) {
      SCOPED_TRACE(::testing::Message() << "floor seed " << seed << ", " << planner);
      DriveRequest request{.seed = seed, .time_limit = 30.0, .planner = planner, .bounds = Eigen::Vector4d(-1, -1, 1, 1),
                           .max_iterations = 400};
      long calls = 0;
      const PoseValidityFn view = plannerView(floor, request);
      const PoseValidityFn counted = [&](const Pose2& p) {
        ++calls;
        return view(p);
      };
      const Pose2 start(-0.9, -0.9, 0.0), goal(0.9, 0.9, kPi);
      const DriveResult plain = planDrive(start, goal, counted, DriveLimits{}, request);
      without_calls += calls;
      calls = 0;
      request.clearance = footprintClearance(floor, request.resolution);
      request.clearance_reach = 0.0;
      const DriveResult fast = planDrive(start, goal, counted, DriveLimits{}, request);
      with_calls += calls;
      ++compared;
      ASSERT_EQ(fast.status, plain.status);
      EXPECT_EQ(fast.planner, plain.planner);
      ASSERT_EQ(fast.path.size(), plain.path.size());
      for (size_t k = 0; k < plain.path.size(); ++k) EXPECT_EQ(fast.path[k], plain.path[k]) << "pose " << k;
      if (!fast.solved) continue;
      ++solved;
      expectFreeAt1mm(fast.path, floor);
    }
  }
  std::cout << compared << " drives, " << solved << " solved: " << without_calls << " validity calls without the clearance, "
            << with_calls << " with it\n";
  EXPECT_GE(solved, 9);
  EXPECT_LT(2 * with_calls, without_calls);
}

// drivePathValid() against checking every pose of sampleDrive(): turn-drive-turn paths through seeded
// cluttered floors, with and without a clearance (and with a reach, the footprint's centre taken 2 cm off
// the pose's point), free and colliding ones.
TEST(DrivePlanner, DrivePathValidIsEverySampleValid) {
  int free_paths = 0, colliding = 0;
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    const Floor floor = clutteredFloor(seed);
    std::mt19937 rng(seed + 100);
    std::uniform_real_distribution<double> pos(-0.95, 0.95), yaw(-kPi, kPi);
    const PoseValidityFn valid = [&floor](const Pose2& p) { return floor.free(p, 0.0); };
    const PoseClearanceFn clearance = footprintClearance(floor, 0.0);
    // The same floor seen by a footprint whose centre is 2 cm ahead of the pose's point.
    const auto ahead = [](const Pose2& p) { return Pose2(p.x() + 0.02 * std::cos(p.z()), p.y() + 0.02 * std::sin(p.z()), p.z()); };
    const PoseValidityFn valid_ahead = [&](const Pose2& p) { return valid(ahead(p)); };
    const PoseClearanceFn clearance_ahead = [&](const Pose2& p) { return clearance(ahead(p)); };
    for (int trial = 0; trial < 60; ++trial) {
      SCOPED_TRACE(::testing::Message() << "floor seed " << seed << " path " << trial);
      std::vector<Pose2> path{Pose2(pos(rng), pos(rng), yaw(rng))};
      for (int leg = 0; leg < 3; ++leg) {
        const Pose2 last = path.back();
        const double heading = yaw(rng), length = 0.3 * (1 + pos(rng));
        path.emplace_back(last.x(), last.y(), heading);
        path.emplace_back(last.x() + length * std::cos(heading), last.y() + length * std::sin(heading), heading);
      }
      for (const double resolution : {0.002, 0.005}) {
        bool every = true, every_ahead = true;
        for (const Pose2& p : sampleDrive(path, resolution)) {
          every = every && valid(p);
          every_ahead = every_ahead && valid_ahead(p);
        }
        EXPECT_EQ(drivePathValid(path, valid, resolution), every);
        EXPECT_EQ(drivePathValid(path, valid, resolution, clearance, 0.0), every);
        EXPECT_EQ(drivePathValid(path, valid_ahead, resolution, clearance_ahead, 0.02), every_ahead);
        (every ? free_paths : colliding)++;
      }
    }
  }
  std::cout << free_paths << " free, " << colliding << " colliding\n";
  EXPECT_GE(free_paths, 50);
  EXPECT_GE(colliding, 50);
}

}  // namespace
}  // namespace m2r::planner
