// The independent replay (planner/include/m2r/planner/replay.hpp): hand-built plans on small scenes replay
// clean, and each mutation of them fails at the expected step with a message naming the problem. The drive
// collision is checked against the analytic answer for a box beside a straight drive.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "m2r/planner/replay.hpp"
#include "m2r/planner/world_collision.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/topology/text.hpp"
#include "planner_test_util.hpp"

namespace m2r::planner {
namespace {

constexpr double kPi = 3.14159265358979323846;

using namespace test;  // planner_test_util.hpp: builtinSpec, assembly, placed

Scene scene(std::vector<PlacedAssembly> assemblies, std::vector<Obstacle> obstacles = {}) {
  Scene s;
  s.name = "test";
  s.spec = builtinSpec();
  s.assemblies = std::move(assemblies);
  s.obstacles = std::move(obstacles);
  finalizeScene(s);
  return s;
}

Obstacle box(const std::string& name, Eigen::Vector3d center, Eigen::Vector3d size) {
  Obstacle o;
  o.name = name;
  o.center = center;
  o.size = size;
  return o;
}

// Drive paths written by hand: the test's own arithmetic, not the drive planner's.
const double kSpeed = defaultModuleSpec().wheels.max_speed;
const double kTurnRate = 2 * kSpeed / defaultModuleSpec().wheels.track;

struct PathBuilder {
  std::vector<Pose2> path;
  double time = 0;
  explicit PathBuilder(Pose2 p) { path.push_back(p); }
  /// Straight along the heading (+y of the module frame), d < 0 backwards.
  PathBuilder& straight(double d) {
    const Pose2 p = path.back();
    path.emplace_back(p.x() - d * std::sin(p.z()), p.y() + d * std::cos(p.z()), p.z());
    time += std::abs(d) / kSpeed;
    return *this;
  }
  PathBuilder& turnTo(double yaw) {
    const Pose2 p = path.back();
    time += std::abs(std::remainder(yaw - p.z(), 2 * kPi)) / kTurnRate;
    path.emplace_back(p.x(), p.y(), yaw);
    return *this;
  }
};

Action driveAction(const std::string& id, const PathBuilder& b, double t) {
  Action a;
  a.type = ActionType::Drive;
  a.module = id;
  a.drive_path = b.path;
  a.t_start = t;
  a.duration = b.time;
  return a;
}

Action dockAction(const std::string& active, const std::string& passive, const std::string& f, int n,
                  std::vector<Pose2> approach, double t) {
  Action a;
  a.type = ActionType::Dock;
  a.active = active;
  a.passive = passive;
  a.face = f;
  a.orientation = n;
  a.approach = std::move(approach);
  a.t_start = t;
  a.duration = 1.0 + (a.approach.empty() ? 0.0 : (a.approach[1] - a.approach[0]).head<2>().norm() / kSpeed);
  return a;
}

Action undockAction(const std::string& active, double t) {
  Action a;
  a.type = ActionType::Undock;
  a.active = active;
  a.t_start = t;
  a.duration = 1.0;
  return a;
}

Action jointsAction(const std::vector<std::string>& ids, const std::vector<Eigen::VectorXd>& path, double t) {
  Action a;
  a.type = ActionType::SetJoints;
  a.assembly = ids;
  a.joint_path = path;
  a.t_start = t;
  for (size_t k = 1; k < path.size(); ++k)
    a.duration += (path[k] - path[k - 1]).cwiseAbs().maxCoeff() / defaultModuleSpec().joint.velocity;
  return a;
}

double end(const Plan& p) { return p.actions.empty() ? 0.0 : p.actions.back().t_start + p.actions.back().duration; }

/// Two free upright modules, A at the origin and B at (0.4, 0): B backs up, turns, drives in front of A's
/// C2, turns to face it, approaches and docks (N = 0), then undocks and backs away.
struct DockScenario {
  Scene start = scene({placed(assembly({"A"}), 0, 0, 0), placed(assembly({"B"}), 0.4, 0, 0)});
  Scene docked_goal = scene({placed(assembly({"g1", "g2"}, {{1, 0, "C2", 0}}), 1.0, 1.0, 0.3)});
  PathBuilder to_predock = PathBuilder(Pose2(0.4, 0, 0)).straight(-0.15).turnTo(kPi / 2).straight(0.4).turnTo(0);

  /// Drive and dock: ends in the docked pair.
  Plan dockPlan() const {
    Plan p;
    p.start = start;
    p.goal = docked_goal;
    p.mapping = {{"A", "g1"}, {"B", "g2"}};
    p.actions.push_back(driveAction("B", to_predock, 0));
    p.actions.push_back(dockAction("B", "A", "C2", 0, {Pose2(0, -0.15, 0), Pose2(0, -0.1, 0)}, end(p)));
    p.docks = 1;
    return p;
  }
  /// The dock plan, then undock and back away: ends in two free modules.
  Plan roundTripPlan() const {
    Plan p = dockPlan();
    p.goal = scene({placed(assembly({"g1"}), -1, -1, 0), placed(assembly({"g2"}), 1, 1, 0)});
    p.actions.push_back(undockAction("B", end(p)));
    p.actions.push_back(driveAction("B", PathBuilder(Pose2(0, -0.1, 0)).straight(-0.2), end(p)));
    p.undocks = 1;
    return p;
  }
};

void expectFailure(const ReplayResult& r, int step, const std::string& pattern) {
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.step, step) << r.what;
  EXPECT_NE(r.what.find(pattern), std::string::npos) << "message: " << r.what << "\nexpected to contain: " << pattern;
}

TEST(Replay, DockPlanHolds) {
  DockScenario s;
  const Plan p = s.dockPlan();
  const ReplayResult r = replayPlan(s.start, p);
  EXPECT_TRUE(r.ok) << "step " << r.step << " at " << r.instant << " s: " << r.what;
  EXPECT_EQ(r.step, -1);
  // One collision check per drive sample at least: 0.55 m at 2 mm and two quarter turns at 0.04 rad.
  EXPECT_GT(r.checks, 0.55 / 0.002 + 2 * (kPi / 2) / 0.04);
}

TEST(Replay, DockUndockDriveAwayHolds) {
  DockScenario s;
  const ReplayResult r = replayPlan(s.start, s.roundTripPlan());
  EXPECT_TRUE(r.ok) << "step " << r.step << " at " << r.instant << " s: " << r.what;
}

TEST(Replay, DriveThroughAnObstacleFails) {
  DockScenario s;
  // A crate on B's way along y = -0.15, half-way between x = 0.4 and x = 0.
  Scene start = scene({placed(assembly({"A"}), 0, 0, 0), placed(assembly({"B"}), 0.4, 0, 0)},
                      {box("crate", {0.2, -0.15, 0.05}, {0.05, 0.05, 0.1})});
  const Plan p = s.dockPlan();
  const ReplayResult r = replayPlan(start, p);
  expectFailure(r, 0, "crate");
  EXPECT_NE(r.what.find("drive of B"), std::string::npos) << r.what;
  // It hits the crate on the straight stretch (after the 1 s back-up and the quarter turn), when U_a's body,
  // 0.05 m ahead of the module centre less the collision margin, reaches the crate's face at x = 0.225: at
  // the first 2 mm sample past that.
  const double straight_start = 0.15 / kSpeed + (kPi / 2) / kTurnRate;
  const double contact = 0.4 - (0.225 + 0.05 - defaultModuleSpec().collision_margin);
  EXPECT_GE(r.instant, straight_start + contact / kSpeed - 1e-9);
  EXPECT_LE(r.instant, straight_start + (contact + 0.002) / kSpeed + 1e-9);
  EXPECT_NE(r.what.find("B.a body and obstacle crate"), std::string::npos) << r.what;
}

TEST(Replay, DriveIntoAnotherModuleFails) {
  DockScenario s;
  Plan p = s.dockPlan();
  // Straight at A from the pre-dock pose, 5 cm too far: U_a's body meets A's C2 plate.
  p.actions[1].approach[1].y() = -0.05;
  const ReplayResult r = replayPlan(s.start, p);
  expectFailure(r, 1, "collision of B.a body and A.b base");
}

TEST(Replay, DriveOffTheFloorFails) {
  // The default floor is 4 m x 4 m: B at y = 1.8 drives 0.2 m towards the edge at y = 2.
  const Scene start = scene({placed(assembly({"B"}), 0, 1.8, 0)});
  Plan p;
  p.start = start;
  p.goal = start;
  p.mapping = {{"B", "B"}};
  p.actions.push_back(driveAction("B", PathBuilder(Pose2(0, 1.8, 0)).straight(0.2), 0));
  const ReplayResult r = replayPlan(start, p);
  expectFailure(r, 0, "outside the floor");
  // The front of U_a's body (0.05 m ahead) crosses y = 2 after 0.15 m.
  EXPECT_NEAR(r.instant, 0.15 / kSpeed, 0.002 / kSpeed + 1e-9);
}

// ---- set_joints ----------------------------------------------------------------------------------------

/// L, K, J, M1 (and M2) in a row along -y, each docked with C0 onto the C2 of the one before: J's joint
/// swings the arm beyond it up (alpha < 0 turns J's C2 from -y towards +z).
Scene armScene(bool two_arm_modules, std::vector<Obstacle> obstacles = {}) {
  std::vector<std::string> ids{"L", "K", "J", "M1"};
  std::vector<Dock> docks{{1, 0, "C2", 0}, {2, 1, "C2", 0}, {3, 2, "C2", 0}};
  if (two_arm_modules) {
    ids.push_back("M2");
    docks.push_back({4, 3, "C2", 0});
  }
  return scene({placed(assembly(ids, docks), 0, 0.1, 0)}, std::move(obstacles));
}

std::vector<Eigen::VectorXd> liftJ(int n, double to) {
  // Rows in the order J, L, K, M1 [, M2]: any order of the assembly's ids is accepted.
  Eigen::VectorXd a = Eigen::VectorXd::Zero(n), b = Eigen::VectorXd::Zero(n);
  b[0] = to;
  return {a, b};
}
std::vector<std::string> liftIds(int n) {
  std::vector<std::string> ids{"J", "L", "K", "M1"};
  if (n == 5) ids.push_back("M2");
  return ids;
}

Plan armPlan(const Scene& start, int n, double to) {
  Plan p;
  p.start = start;
  p.goal = start;
  for (const auto& id : start.assemblies[0].assembly.ids) p.mapping[id] = id;
  p.actions.push_back(jointsAction(liftIds(n), liftJ(n, to), 0));
  return p;
}

TEST(Replay, UndockingALiftedModuleLeavesItNotUpright) {
  // The arm lifted straight up (J at -90 deg), then M1 lets go: M1 lies on its side, it cannot drive.
  const Scene start = armScene(false);
  Plan p = armPlan(start, 4, -kPi / 2);
  p.actions.push_back(undockAction("M1", end(p)));
  const ReplayResult r = replayPlan(start, p);
  expectFailure(r, 1, "M1 is not upright");
}

TEST(Replay, UndockInsideAChainLeavesTwoStandingParts) {
  const Scene start = armScene(false);
  const Scene goal = scene({placed(assembly({"g1", "g2"}, {{1, 0, "C2", 0}}), 0, 0, 0),
                            placed(assembly({"g3", "g4"}, {{1, 0, "C2", 0}}), 1, 0, 0)});
  Plan p;
  p.start = start;
  p.goal = goal;
  p.mapping = {{"L", "g1"}, {"K", "g2"}, {"J", "g3"}, {"M1", "g4"}};
  p.actions.push_back(undockAction("J", 0));
  EXPECT_TRUE(replayPlan(start, p).ok);
  p.actions.push_back(undockAction("J", 1));  // twice
  expectFailure(replayPlan(start, p), 1, "C0 of J is not docked");
}

TEST(Replay, SidewaysSlideFails) {
  DockScenario s;
  Plan p = s.dockPlan();
  // A step of 0.1 m along x with yaw 0: the heading is +y, so this is a slide, not a drive.
  p.actions[0].drive_path = {Pose2(0.4, 0, 0), Pose2(0.3, 0, 0)};
  expectFailure(replayPlan(s.start, p), 0, "neither a turn in place nor a straight segment");
  // A step that turns while it moves is no differential-drive step either.
  p.actions[0].drive_path = {Pose2(0.4, 0, 0), Pose2(0.4, 0.1, 0.3)};
  expectFailure(replayPlan(s.start, p), 0, "neither a turn in place nor a straight segment");
}

TEST(Replay, DriveTooFastFails) {
  DockScenario s;
  Plan p = s.dockPlan();
  const double needed = p.actions[0].duration;
  p.actions[0].duration = needed - 1e-3;
  const ReplayResult r = replayPlan(s.start, p);
  expectFailure(r, 0, "needs at least");
  EXPECT_NE(r.what.find(formatNumber(needed, 4)), std::string::npos) << r.what;
  // Exactly at the limit it holds; the planner's own durations are not needed.
  p.actions[0].duration = needed;
  EXPECT_TRUE(replayPlan(s.start, p).ok);
}

TEST(Replay, DriveFromAnotherPoseFails) {
  DockScenario s;
  Plan p = s.dockPlan();
  p.actions[0].drive_path[0].x() += 0.01;
  expectFailure(replayPlan(s.start, p), 0, "but B is at");
}

TEST(Replay, DriveOfADockedModuleFails) {
  DockScenario s;
  Plan p = s.dockPlan();
  p.actions.push_back(driveAction("B", PathBuilder(Pose2(0, -0.1, 0)).straight(-0.2), end(p)));
  expectFailure(replayPlan(s.start, p), 2, "only a free module drives");
}

TEST(Replay, DockOntoAnOccupiedFaceFails) {
  // C already sits on A's C2; B tries the same face.
  const Scene start = scene({placed(assembly({"A", "C"}, {{1, 0, "C2", 0}}), 0, 0, 0), placed(assembly({"B"}), 0.4, 0, 0)});
  Plan p;
  p.start = start;
  p.goal = start;
  p.mapping = {{"A", "A"}, {"B", "B"}, {"C", "C"}};
  p.actions.push_back(dockAction("B", "A", "C2", 0, {Pose2(0.4, 0, 0), Pose2(0.4, 0.05, 0)}, 0));
  expectFailure(replayPlan(start, p), 0, "C2 of A is occupied (C0 of C onto C2 of A");
}

TEST(Replay, DockWithABusyActiveFaceFails) {
  DockScenario s;
  Plan p = s.dockPlan();
  p.actions.push_back(dockAction("B", "A", "C3", 0, {}, end(p)));
  expectFailure(replayPlan(s.start, p), 2, "C0 of B is not free");
}

TEST(Replay, DockWithTheWrongOrientationFails) {
  DockScenario s;
  Plan p = s.dockPlan();
  p.actions[1].orientation = 1;  // the faces meet with N = 0; N = 1 is a quarter turn off
  const ReplayResult r = replayPlan(s.start, p);
  expectFailure(r, 1, "away from the docked pose on C2 of A (N=1)");
  EXPECT_NE(r.what.find(formatNumber(kPi / 2, 6) + " rad"), std::string::npos) << r.what;
  p.actions[1].orientation = 7;  // not an orientation the module file allows
  expectFailure(replayPlan(s.start, p), 1, "N=7 is not allowed on C2");
}

TEST(Replay, ApproachEndingOneMillimetreOffFails) {
  DockScenario s;
  Plan p = s.dockPlan();
  p.actions[1].approach[1].y() = -0.101;
  const ReplayResult r = replayPlan(s.start, p);
  expectFailure(r, 1, "C0 of B is 1 mm and 0 rad away from the docked pose");
  EXPECT_DOUBLE_EQ(r.instant, p.actions[1].t_start + p.actions[1].duration);
}

TEST(Replay, ApproachThatIsNotStraightFails) {
  DockScenario s;
  Plan p = s.dockPlan();
  p.actions[1].approach[1].x() = 0.001;  // slides 1 mm sideways on the way in
  expectFailure(replayPlan(s.start, p), 1, "neither a turn in place nor a straight segment");
}

TEST(Replay, EmptyApproachNeedsTouchingFaces) {
  DockScenario s;
  Plan p = s.dockPlan();
  p.actions[1].approach.clear();
  expectFailure(replayPlan(s.start, p), 1, "without an approach, C0 of B is 50 mm");
}

TEST(Replay, UndockOfAFreeC0Fails) {
  DockScenario s;
  Plan p = s.roundTripPlan();
  p.actions.insert(p.actions.begin(), undockAction("A", 0));
  for (size_t i = 1; i < p.actions.size(); ++i) p.actions[i].t_start += 1.0;
  expectFailure(replayPlan(s.start, p), 0, "C0 of A is not docked");
}

TEST(Replay, FinalConfigurationNotTheGoalFails) {
  DockScenario s;
  Plan p = s.roundTripPlan();
  p.goal = s.docked_goal;  // the plan undocks again: two free modules, not the pair
  const ReplayResult r = replayPlan(s.start, p);
  expectFailure(r, static_cast<int>(p.actions.size()), "not the goal's");
  EXPECT_DOUBLE_EQ(r.instant, p.duration());
}

TEST(Replay, TheGoalIsMatchedUpToSymmetryNotByPose) {
  DockScenario s;
  Plan p = s.dockPlan();
  // The goal pair may stand elsewhere, turned, with other ids: only the configuration counts.
  p.goal = scene({placed(assembly({"x", "y"}, {{1, 0, "C2", 0}}), -1.2, 0.5, 2.0)});
  p.mapping = {{"A", "x"}, {"B", "y"}};
  EXPECT_TRUE(replayPlan(s.start, p).ok);
  // Another configuration of two modules (B on C1 of A) is not the goal.
  p.goal = scene({placed(assembly({"x", "y"}, {{1, 0, "C1", 0}}), -1.2, 0.5, 2.0)});
  expectFailure(replayPlan(s.start, p), 2, "not the goal's");
}

TEST(Replay, MappingThatSplitsAnAssemblyFails) {
  const Scene start = scene({placed(assembly({"A", "B"}, {{1, 0, "C2", 0}}), 0, 0, 0),
                             placed(assembly({"C", "D"}, {{1, 0, "C2", 0}}), 0.5, 0, 0)});
  const Scene goal = scene({placed(assembly({"g1", "g2"}, {{1, 0, "C2", 0}}), 0, 0, 0),
                            placed(assembly({"g3", "g4"}, {{1, 0, "C2", 0}}), 0.5, 0, 0)});
  Plan p;
  p.start = start;
  p.goal = goal;
  p.mapping = {{"A", "g1"}, {"B", "g2"}, {"C", "g3"}, {"D", "g4"}};
  EXPECT_TRUE(replayPlan(start, p).ok);
  p.mapping = {{"A", "g1"}, {"B", "g3"}, {"C", "g2"}, {"D", "g4"}};
  expectFailure(replayPlan(start, p), 0, "splits the final assembly of A, B");
}

TEST(Replay, OverlappingActionsFail) {
  DockScenario s;
  Plan p = s.dockPlan();
  p.actions[1].t_start = p.actions[0].t_start + 0.5 * p.actions[0].duration;
  expectFailure(replayPlan(s.start, p), 1, "before the previous action ends");
}

TEST(Replay, LiftingOneModuleHolds) {
  const Scene start = armScene(false);
  const ReplayResult r = replayPlan(start, armPlan(start, 4, -kPi / 2));
  EXPECT_TRUE(r.ok) << "step " << r.step << " at " << r.instant << " s: " << r.what;
  // Every 0.01 rad of the quarter turn: one statics and one collision check each, and the start row.
  EXPECT_EQ(r.checks, 2 * (static_cast<int>(std::ceil((kPi / 2) / 0.01)) + 1));
}

TEST(Replay, LiftingTwoModulesStraightOutOverloadsTheJoint) {
  const Scene start = armScene(true);
  const Plan p = armPlan(start, 5, -kPi / 2);
  const ReplayResult r = replayPlan(start, p);
  expectFailure(r, 0, "overloads the joint of J: load ratio");
  // At the first sample off the floor: one joint_resolution step (at most 0.01 rad) into the move.
  const double step = (kPi / 2) / std::ceil((kPi / 2) / 0.01);
  EXPECT_NEAR(r.instant, step / defaultModuleSpec().joint.velocity, 1e-9);
}

TEST(Replay, SetJointsOutOfLimitsFails) {
  const Scene start = armScene(false);
  expectFailure(replayPlan(start, armPlan(start, 4, -1.7)), 0, "puts the joint of J at -1.7 rad, outside its limits");
}

TEST(Replay, SetJointsIntoCollisionFails) {
  // A shelf above J that the lifted arm reaches near the vertical (M1's top rises to 0.202 m).
  const Scene start = armScene(false, {box("shelf", {0, -0.1, 0.25}, {0.3, 0.1, 0.1})});
  const ReplayResult r = replayPlan(start, armPlan(start, 4, -kPi / 2));
  expectFailure(r, 0, "collision");
  EXPECT_NE(r.what.find("shelf"), std::string::npos) << r.what;
  EXPECT_NE(r.what.find("M1"), std::string::npos) << r.what;
}

TEST(Replay, SetJointsMustStartAtTheCurrentAnglesAndCoverOneAssembly) {
  const Scene start = armScene(false);
  Plan p = armPlan(start, 4, -0.5);
  p.actions[0].joint_path[0][1] = 0.2;  // L is at 0, not 0.2
  expectFailure(replayPlan(start, p), 0, "away from the assembly's current angles");
  p = armPlan(start, 4, -0.5);
  p.actions[0].assembly = {"J", "L", "K"};
  for (auto& row : p.actions[0].joint_path) row.conservativeResize(3);
  expectFailure(replayPlan(start, p), 0, "not one assembly");
  p = armPlan(start, 4, -0.5);
  p.actions[0].duration *= 0.5;
  expectFailure(replayPlan(start, p), 0, "joint speed limit");
}

// ---- The drive collision against the analytic answer ---------------------------------------------------

TEST(Replay, DriveCollisionMatchesTheFootprintBeside) {
  // B drives 0.6 m along +y at x = 0 past a 5 cm crate at x = dx. The module is 0.1 m wide across its arms
  // (U_b's arms at |x| <= 0.05), shrunk by the collision margin: they meet iff |dx| < 0.05 - margin + 0.025.
  const double margin = defaultModuleSpec().collision_margin;
  const double limit = 0.05 - margin + 0.025;
  const std::uint64_t seed = 7;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> off(-0.004, 0.004);
  for (int k = 0; k < 12; ++k) {
    const double dx = limit + (k % 2 == 0 ? 1 : -1) * (0.0005 + std::abs(off(rng)));
    SCOPED_TRACE("seed " + std::to_string(seed) + " dx " + std::to_string(dx));
    const Scene start = scene({placed(assembly({"B"}), 0, -0.3, 0)}, {box("crate", {dx, 0, 0.05}, {0.05, 0.05, 0.1})});
    Plan p;
    p.start = start;
    p.goal = start;
    p.mapping = {{"B", "B"}};
    p.actions.push_back(driveAction("B", PathBuilder(Pose2(0, -0.3, 0)).straight(0.6), 0));
    const ReplayResult r = replayPlan(start, p);
    EXPECT_EQ(r.ok, dx > limit) << r.what;
  }
}

TEST(Replay, DriveCollisionAgreesWithThePlannersCheckerOnRandomCrates) {
  // Two independent FCL checks: the replay's own and the planner's WorldCollisionChecker, sample by sample
  // along random straight drives past randomly turned crates. The replay's first colliding sample (its
  // instant) must be the first sample the planner's checker finds in collision, or both find none.
  const std::uint64_t seed = 20261218;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  int collided = 0, clean = 0;
  for (int trial = 0; trial < 40; ++trial) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
    const double yaw = kPi * u(rng);
    std::vector<Obstacle> crates;
    for (int k = 0; k < 3; ++k) {
      Obstacle o = box("crate" + std::to_string(k), {0.5 * u(rng), 0.5 * u(rng), 0.05},
                       {0.06 + 0.04 * u(rng), 0.06 + 0.04 * u(rng), 0.1});
      o.yaw = kPi * u(rng);
      crates.push_back(o);
    }
    Scene start;
    try {
      start = scene({placed(assembly({"B"}), 0, 0, yaw)}, crates);
    } catch (const InputError&) {
      continue;  // a crate on the start pose: the scene itself is refused
    }
    const double length = 0.6 * std::abs(u(rng)) + 0.01;
    const PathBuilder path = PathBuilder(Pose2(0, 0, yaw)).straight(u(rng) < 0 ? -length : length);
    Plan p;
    p.start = start;
    p.goal = start;
    p.mapping = {{"B", "B"}};
    p.actions.push_back(driveAction("B", path, 0));
    const ReplayResult r = replayPlan(start, p);

    // The oracle: the same samples (every 2 mm, ends included) through the planner's checker.
    const WorldState world = worldFromScene(start);
    WorldCollisionChecker checker(*start.spec, start.floor, start.obstacles);
    const int n = static_cast<int>(std::ceil(length / 0.002));
    int first = -1;
    for (int k = 0; k <= n && first < 0; ++k) {
      const Pose2 q = path.path[0] + (path.path[1] - path.path[0]) * (static_cast<double>(k) / n);
      Eigen::Isometry3d T = world.modules[0].T_world_module;
      T.translation().head<2>() = q.head<2>();
      if (checker.checkModuleAt(world, T, 0.0, {0}).collision) first = k;
    }
    if (first < 0) {
      EXPECT_TRUE(r.ok) << r.what;
      ++clean;
    } else {
      ASSERT_FALSE(r.ok);
      EXPECT_NE(r.what.find("obstacle crate"), std::string::npos) << r.what;
      EXPECT_NEAR(r.instant, (static_cast<double>(first) / n) * path.time, 1e-9) << r.what;
      ++collided;
    }
  }
  // Both outcomes occur in the sample.
  EXPECT_GT(collided, 5);
  EXPECT_GT(clean, 5);
}

// ---- Rings and the plan file ---------------------------------------------------------------------------

TEST(Replay, OpeningAndClosingARingHolds) {
  // The six-module ring of examples/assemblies/ lying on the floor: r6 lets go of r1 (the ring opens into a
  // chain that still stands), then docks again without an approach: the faces still touch (a loop closing).
  const Scene start = loadSceneOrAssembly("examples/assemblies/ring.yaml");
  Plan p;
  p.start = start;
  p.goal = start;
  for (const auto& id : start.assemblies[0].assembly.ids) p.mapping[id] = id;
  p.actions.push_back(undockAction("r6", 0));
  p.actions.push_back(dockAction("r6", "r1", "C1", 0, {}, 1));
  const ReplayResult r = replayPlan(start, p);
  EXPECT_TRUE(r.ok) << "step " << r.step << ": " << r.what;
  // The open chain is not the ring.
  p.actions.pop_back();
  expectFailure(replayPlan(start, p), 1, "not the goal's");
  // Closing onto another face, or with another N, is refused: the faces do not touch that way.
  p.actions.push_back(dockAction("r6", "r1", "C3", 0, {}, 1));
  expectFailure(replayPlan(start, p), 1, "without an approach, C0 of r6 is");
  p.actions.back() = dockAction("r6", "r1", "C1", 2, {}, 1);
  expectFailure(replayPlan(start, p), 1, "(N=2)");
}

TEST(Replay, TheRingGoalIsMatchedWhateverItsDescription) {
  // The same ring described from another module: renamed, another base, the loop closed by another dock.
  const Scene start = loadSceneOrAssembly("examples/assemblies/ring.yaml");
  const Assembly& ring = start.assemblies[0].assembly;
  // Renaming r_i -> q_{(i + 2) mod 6}: the goal's module q_k sits where r_{k-2} does.
  std::vector<std::string> ids;
  for (int i = 0; i < 6; ++i) ids.push_back("q" + std::to_string((i + 2) % 6 + 1));
  Assembly renamed = ring;
  renamed.ids = ids;
  renamed.base = 3;
  renamed.T_world_base = Eigen::Isometry3d::Identity();
  std::rotate(renamed.connections.begin(), renamed.connections.begin() + 2, renamed.connections.end());
  finalizeAssembly(renamed);
  Plan p;
  p.start = start;
  p.goal = scene({placed(renamed, 0.3, -0.2, 1.0)});
  for (int i = 0; i < 6; ++i) p.mapping[ring.ids[static_cast<size_t>(i)]] = ids[static_cast<size_t>(i)];
  const ReplayResult r = replayPlan(start, p);
  EXPECT_TRUE(r.ok) << r.what;
}

TEST(Replay, APlanReadFromItsFileReplaysTheSame) {
  DockScenario s;
  for (const Plan& p : {s.dockPlan(), s.roundTripPlan()}) {
    const Plan q = parsePlanJson(planToJson(p), "plan.json");
    const ReplayResult a = replayPlan(s.start, p), b = replayPlan(q.start, q);
    EXPECT_TRUE(a.ok) << a.what;
    EXPECT_EQ(a.ok, b.ok);
    EXPECT_EQ(a.checks, b.checks);
  }
  Plan bad = s.dockPlan();
  bad.actions[1].approach[1].y() = -0.101;
  const Plan q = parsePlanJson(planToJson(bad), "plan.json");
  const ReplayResult a = replayPlan(s.start, bad), b = replayPlan(q.start, q);
  EXPECT_EQ(b.step, a.step);
  EXPECT_EQ(b.instant, a.instant);
  EXPECT_EQ(b.what, a.what);
}

}  // namespace
}  // namespace m2r::planner
