// Joint-space planning with OMPL (planner/include/m2r/planner/joint_planner.hpp). A forbidden box in a 2-D
// joint space stands for a collision; the planner sees it grown by its resolution (a max-norm step h between
// checks keeps every point of a segment within h/2 of a checked state), and every path is re-checked here
// at a twentieth of the resolution against the true box.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <thread>
#include <vector>

#include "m2r/planner/joint_planner.hpp"

namespace m2r::planner {
namespace {

struct JointBox {
  Eigen::Vector2d lo, hi;
  bool inside(const Eigen::VectorXd& q, double grow) const {
    return q[0] >= lo[0] - grow && q[0] <= hi[0] + grow && q[1] >= lo[1] - grow && q[1] <= hi[1] + grow;
  }
};

JointValidityFn avoiding(const std::vector<JointBox>& boxes, double grow) {
  return [boxes, grow](const Eigen::VectorXd& q) {
    for (const JointBox& box : boxes)
      if (box.inside(q, grow)) return false;
    return true;
  };
}

/// Re-checks every segment with samples at most `step` apart in every joint (own interpolation).
void expectFree(const std::vector<Eigen::VectorXd>& path, const std::vector<JointBox>& boxes, double step,
                const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Eigen::VectorXd d = path[k] - path[k - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.cwiseAbs().maxCoeff() / step)));
    for (int i = 0; i <= n; ++i) {
      const Eigen::VectorXd q = path[k - 1] + (static_cast<double>(i) / n) * d;
      ASSERT_TRUE(((q.array() >= lower.array()).all() && (q.array() <= upper.array()).all())) << q.transpose();
      for (const JointBox& box : boxes)
        ASSERT_FALSE(box.inside(q, 0.0)) << "segment " << k << " enters the box at " << q.transpose();
    }
  }
}

const Eigen::VectorXd kLower = Eigen::Vector2d(-std::numbers::pi / 2, -std::numbers::pi / 2);
const Eigen::VectorXd kUpper = Eigen::Vector2d(std::numbers::pi / 2, std::numbers::pi / 2);

TEST(JointPlanner, FreeSpaceGivesTheStraightLine) {
  const Eigen::VectorXd start = Eigen::Vector2d(-1.0, 0.2);
  const Eigen::VectorXd goal = Eigen::Vector2d(1.0, -0.4);
  const JointPlanRequest request;
  const JointPlanResult result = planJointPath(kLower, kUpper, start, goal, avoiding({}, 0.0), request);
  ASSERT_TRUE(result.solved);
  EXPECT_EQ(result.planner, "");
  ASSERT_EQ(result.path.size(), 2u);
  EXPECT_EQ(result.path[0], start);
  EXPECT_EQ(result.path[1], goal);
  // start, goal, and every step of 0.02 rad of the 2 rad line but the first
  EXPECT_EQ(result.checks, 2 + 100);
}

TEST(JointPlanner, ForbiddenBoxForcesADetour) {
  const std::vector<JointBox> boxes{{Eigen::Vector2d(-0.3, -1.2), Eigen::Vector2d(0.3, 1.2)}};
  const Eigen::VectorXd start = Eigen::Vector2d(-1.0, 0.0);
  const Eigen::VectorXd goal = Eigen::Vector2d(1.0, 0.1);
  for (const char* name : {"RRTConnect", "PRM"}) {
    for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
      SCOPED_TRACE(::testing::Message() << name << " seed " << seed);
      const JointPlanRequest request{.seed = seed, .time_limit = 0.5, .planner = name};
      const JointPlanResult result =
          planJointPath(kLower, kUpper, start, goal, avoiding(boxes, request.resolution), request);
      ASSERT_TRUE(result.solved) << result.reason;
      EXPECT_EQ(result.planner, name);
      ASSERT_GE(result.path.size(), 3u);
      EXPECT_EQ(result.path.front(), start);
      EXPECT_EQ(result.path.back(), goal);
      expectFree(result.path, boxes, request.resolution / 20, kLower, kUpper);
      // The detour passes above or below the box: some waypoint beyond |q2| > 1.2.
      double reach = 0;
      for (const Eigen::VectorXd& q : result.path) reach = std::max(reach, std::abs(q[1]));
      EXPECT_GT(reach, 1.2);
      EXPECT_GT(result.checks, 0);
      std::cout << name << " seed " << seed << ": " << result.path.size() << " waypoints, " << result.checks
                << " checks, " << result.planning_seconds << " s\n";
    }
  }
}

TEST(JointPlanner, PrmCallsTheValidityFunctionFromTheCallingThreadOnly) {
  const std::vector<JointBox> boxes{{Eigen::Vector2d(-0.3, -1.2), Eigen::Vector2d(0.3, 1.2)}};
  const JointValidityFn inner = avoiding(boxes, 0.02);
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> elsewhere{0};
  const JointValidityFn valid = [&](const Eigen::VectorXd& q) {
    if (std::this_thread::get_id() != caller) ++elsewhere;
    return inner(q);
  };
  const JointPlanRequest request{.seed = 5, .time_limit = 0.5, .planner = "PRM"};
  std::cout << "seed " << request.seed << "\n";
  const JointPlanResult result =
      planJointPath(kLower, kUpper, Eigen::Vector2d(-1.0, 0.0), Eigen::Vector2d(1.0, 0.1), valid, request);
  ASSERT_TRUE(result.solved) << result.reason;
  EXPECT_EQ(result.planner, "PRM");
  EXPECT_EQ(elsewhere.load(), 0);
}

TEST(JointPlanner, SameSeedSamePath) {
  const std::vector<JointBox> boxes{{Eigen::Vector2d(-0.3, -1.2), Eigen::Vector2d(0.3, 1.2)}};
  const Eigen::VectorXd start = Eigen::Vector2d(-1.0, 0.0);
  const Eigen::VectorXd goal = Eigen::Vector2d(1.0, 0.1);
  const JointPlanRequest request{.seed = 42, .time_limit = 2.0};
  std::cout << "seed " << request.seed << "\n";
  const JointPlanResult a = planJointPath(kLower, kUpper, start, goal, avoiding(boxes, 0.02), request);
  const JointPlanResult b = planJointPath(kLower, kUpper, start, goal, avoiding(boxes, 0.02), request);
  ASSERT_TRUE(a.solved && b.solved);
  EXPECT_EQ(a.path, b.path);
  EXPECT_EQ(a.checks, b.checks);
}

TEST(JointPlanner, FourJointsThroughAWindow) {
  // In 4-D: a slab across joint 0 with one window (joints 1..3 near +1 rad): the path must pass the window.
  const Eigen::VectorXd lower = Eigen::VectorXd::Constant(4, -1.5);
  const Eigen::VectorXd upper = Eigen::VectorXd::Constant(4, 1.5);
  const double h = 0.02;
  const auto blocked = [](const Eigen::VectorXd& q, double grow) {
    if (std::abs(q[0]) > 0.1 + grow) return false;
    for (int i = 1; i < 4; ++i)
      if (std::abs(q[i] - 1.0) > 0.35 - grow) return true;  // outside the window
    return false;
  };
  const JointValidityFn valid = [&](const Eigen::VectorXd& q) { return !blocked(q, h); };
  Eigen::VectorXd start(4), goal(4);
  start << -1.0, -1.0, 0.0, -1.0;
  goal << 1.0, -1.0, -0.5, 0.0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const JointPlanRequest request{.seed = seed, .time_limit = 2.0, .resolution = h};
    const JointPlanResult result = planJointPath(lower, upper, start, goal, valid, request);
    ASSERT_TRUE(result.solved) << result.reason;
    EXPECT_EQ(result.planner, "RRTConnect");  // the straight line (joint 1 at -1 rad) misses the window
    // independent re-check at h / 20 against the exact slab
    for (const Eigen::VectorXd& q : sampleJointPath(result.path, h / 20))
      ASSERT_FALSE(blocked(q, 0.0)) << q.transpose();
    std::cout << "seed " << seed << ": " << result.path.size() << " waypoints, " << result.checks << " checks, "
              << jointPathDuration(result.path, Eigen::VectorXd::Constant(4, 1.0)) << " s at 1 rad/s\n";
  }
}

// A rule on motions rather than states (JointPlanRequest::step_valid; in the planner, an assembly that must
// rock rather than fall): every state is valid, but a step may cross the line q0 = 0 only where q1 > 1 (a
// ridge passable at one end). The straight line crosses at q1 near 0; the planner must go round by q1 > 1,
// and every step it checked, hence every step of the returned path at the resolution, obeys the rule.
TEST(JointPlanner, StepRuleShapesThePath) {
  const auto crossesBelow = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return (a[0] < 0) != (b[0] < 0) && !(a[1] > 1.0 && b[1] > 1.0);
  };
  const Eigen::VectorXd start = Eigen::Vector2d(-1.0, 0.0);
  const Eigen::VectorXd goal = Eigen::Vector2d(1.0, 0.1);
  const JointValidityFn everywhere = avoiding({}, 0.0);
  const JointPlanResult free = planJointPath(kLower, kUpper, start, goal, everywhere, JointPlanRequest{});
  ASSERT_TRUE(free.solved);
  ASSERT_EQ(free.path.size(), 2u);  // without the rule the straight line holds
  for (const char* name : {"RRTConnect", "PRM"}) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      SCOPED_TRACE(::testing::Message() << name << " seed " << seed);
      double longest = 0;
      JointPlanRequest request{.seed = seed, .time_limit = 1.0, .planner = name};
      request.step_valid = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
        longest = std::max(longest, (b - a).cwiseAbs().maxCoeff());
        return !crossesBelow(a, b);
      };
      const JointPlanResult result = planJointPath(kLower, kUpper, start, goal, everywhere, request);
      ASSERT_TRUE(result.solved) << result.reason;
      EXPECT_EQ(result.planner, name);
      EXPECT_EQ(result.path.front(), start);
      EXPECT_EQ(result.path.back(), goal);
      EXPECT_LE(longest, request.resolution + 1e-12);  // the rule sees steps at the resolution
      const std::vector<Eigen::VectorXd> steps = sampleJointPath(result.path, request.resolution);
      for (std::size_t k = 1; k < steps.size(); ++k)
        ASSERT_FALSE(crossesBelow(steps[k - 1], steps[k])) << steps[k - 1].transpose() << " -> " << steps[k].transpose();
      // Independently, at a twentieth of the resolution: the path crosses q0 = 0 only above q1 = 1.
      const std::vector<Eigen::VectorXd> fine = sampleJointPath(result.path, request.resolution / 20);
      int crossings = 0;
      for (std::size_t k = 1; k < fine.size(); ++k)
        if ((fine[k - 1][0] < 0) != (fine[k][0] < 0)) {
          ++crossings;
          EXPECT_GT(std::min(fine[k - 1][1], fine[k][1]), 1.0) << fine[k].transpose();
        }
      EXPECT_GE(crossings, 1);
    }
  }
  // A rule no step across q0 = 0 obeys: no path, whatever the planner tries.
  JointPlanRequest wall{.seed = 4, .time_limit = 0.2};
  wall.step_valid = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a[0] < 0) == (b[0] < 0); };
  const JointPlanResult none = planJointPath(kLower, kUpper, start, goal, everywhere, wall);
  EXPECT_FALSE(none.solved);
  EXPECT_EQ(none.status, JointPlanStatus::Timeout);
}

TEST(JointPlanner, InvalidStartGoalAndTimeout) {
  const std::vector<JointBox> boxes{{Eigen::Vector2d(-0.3, -1.2), Eigen::Vector2d(0.3, 1.2)}};
  const JointValidityFn valid = avoiding(boxes, 0.02);
  const JointPlanResult start_bad =
      planJointPath(kLower, kUpper, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 0.0), valid);
  EXPECT_EQ(start_bad.status, JointPlanStatus::StartInvalid);
  EXPECT_FALSE(start_bad.solved);
  EXPECT_EQ(start_bad.checks, 1);
  const JointPlanResult goal_bad =
      planJointPath(kLower, kUpper, Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.1, 0.5), valid);
  EXPECT_EQ(goal_bad.status, JointPlanStatus::GoalInvalid);
  // A wall across the whole joint box: no path.
  const std::vector<JointBox> wall{{Eigen::Vector2d(-0.3, -2.0), Eigen::Vector2d(0.3, 2.0)}};
  const JointPlanRequest request{.seed = 9, .time_limit = 0.2};
  const auto t0 = std::chrono::steady_clock::now();
  const JointPlanResult none = planJointPath(kLower, kUpper, Eigen::Vector2d(-1.0, 0.0), Eigen::Vector2d(1.0, 0.0),
                                             avoiding(wall, 0.02), request);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(none.status, JointPlanStatus::Timeout);
  EXPECT_FALSE(none.reason.empty());
  EXPECT_LT(seconds, request.time_limit + 0.5);
  EXPECT_STREQ(toString(JointPlanStatus::Timeout), "timeout");
}

TEST(JointPlanner, DurationAndSampling) {
  const std::vector<Eigen::VectorXd> path{Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.5, 0.2),
                                          Eigen::Vector2d(0.5, 1.2)};
  // segment 1: max(0.5 / 1, 0.2 / 2) = 0.5 s; segment 2: max(0, 1.0 / 2) = 0.5 s
  EXPECT_NEAR(jointPathDuration(path, Eigen::Vector2d(1.0, 2.0)), 1.0, 1e-15);
  EXPECT_NEAR(jointPathDuration(path, Eigen::Vector2d(0.25, 0.25)), 0.5 / 0.25 + 1.0 / 0.25, 1e-15);
  EXPECT_THROW(jointPathDuration(path, Eigen::Vector2d(1.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(jointPathDuration(path, Eigen::Vector3d(1.0, 1.0, 1.0)), std::invalid_argument);
  const std::vector<Eigen::VectorXd> samples = sampleJointPath(path, 0.1);
  EXPECT_EQ(samples.front(), path.front());
  EXPECT_EQ(samples.back(), path.back());
  EXPECT_EQ(samples.size(), 1u + 5u + 10u);
  for (std::size_t k = 1; k < samples.size(); ++k)
    EXPECT_LE((samples[k] - samples[k - 1]).cwiseAbs().maxCoeff(), 0.1 + 1e-12);
}

TEST(JointPlanner, BadInputsThrow) {
  const JointValidityFn valid = avoiding({}, 0.0);
  EXPECT_THROW(planJointPath(kLower, kUpper, Eigen::Vector3d(0, 0, 0), Eigen::Vector2d(0, 0), valid),
               std::invalid_argument);
  EXPECT_THROW(planJointPath(kLower, kUpper, Eigen::Vector2d(2.0, 0), Eigen::Vector2d(0, 0), valid),
               std::invalid_argument);
  EXPECT_THROW(planJointPath(kUpper, kLower, Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 0), valid),
               std::invalid_argument);
  EXPECT_THROW(
      planJointPath(kLower, kUpper, Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 0), valid, {.planner = "KPIECE1"}),
      std::invalid_argument);
  EXPECT_THROW(planJointPath(kLower, kUpper, Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 0), valid, {.resolution = 0}),
               std::invalid_argument);
  EXPECT_THROW(sampleJointPath({Eigen::Vector2d(0, 0), Eigen::Vector3d(0, 0, 0)}, 0.1), std::invalid_argument);
}

}  // namespace
}  // namespace m2r::planner
