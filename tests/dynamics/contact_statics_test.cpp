// Contact statics on the floor (dynamics/contact_statics.hpp): every reported solution is checked by an
// independent equilibrium (sums of world wrenches about the world origin, on the whole assembly and on each
// joint's far subtree), the friction pyramid and the unilateral contacts; hand cases from modules/m2rbot.yaml.
#include "m2r/dynamics/contact_statics.hpp"

#include <coin/ClpSimplex.hpp>
#include <coin/CoinPackedMatrix.hpp>
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <iostream>
#include <memory>
#include <random>
#include <thread>
#include <sstream>

#include "m2r/dynamics/feasibility.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/random_assembly.hpp"
#include "test_util.hpp"

namespace m2r::dynamics {
namespace {

constexpr double kG = 9.81;
// Half a module (one frame), kg, and the lever of a frame's COM from the joint axis at alpha = 0, m
// (modules/m2rbot.yaml: com [0, ±0.025, 0], joint axis x through the origin).
constexpr double kHalf = 0.5;
constexpr double kLever = 0.025;
constexpr double kRating = 1.5;

Assembly assemblyFromYaml(const std::string& text) { return parseAssembly(text, "test.yaml"); }

struct Built {
  Model model;
  explicit Built(const Assembly& a) : model(buildModel(std::make_shared<const KinematicTree>(buildKinematicTree(a)))) {}
};

/// The checks every reported equilibrium must pass, written without the LP's matrices: with the rested
/// poses in `data.kinematics`, the external forces (gravity at each body's COM, the contact forces, the
/// loop wrenches) sum to zero about the world origin on the whole assembly; on the subtree beyond each
/// joint they leave exactly the reported τ about the joint axis (the motor's torque on the far side); every
/// contact force is in its pyramid. Returns the largest violation (N, N m) and writes what failed.
double independentResidual(const Model& model, const ContactStaticsData& data, const ContactStaticsResult& r,
                           const Eigen::Vector3d& g, std::string* why = nullptr) {
  const KinematicsData& kin = data.kinematics;
  // World wrench [f; n] about the world origin acting on each body.
  std::vector<Vector6d> W(static_cast<size_t>(model.nbodies), Vector6d::Zero());
  auto add = [&](int body, const Eigen::Vector3d& p, const Eigen::Vector3d& f, const Eigen::Vector3d& n) {
    W[static_cast<size_t>(body)].head<3>() += f;
    W[static_cast<size_t>(body)].tail<3>() += p.cross(f) + n;
  };
  for (int b = 0; b < model.nbodies; ++b) add(b, kin.p_world_com[b], model.mass[b] * g, Eigen::Vector3d::Zero());
  for (const ContactForce& c : r.forces) add(c.contact.body, c.contact.p_world, c.force_world, Eigen::Vector3d::Zero());
  for (size_t l = 0; l < model.loops.size(); ++l) {
    const ModelLoop& L = model.loops[l];
    const Eigen::Isometry3d T = kin.T_world_body[L.body_active] * L.T_active_body_frame;
    const Eigen::Vector3d f = T.linear() * r.loop_wrenches[l].head<3>();
    const Eigen::Vector3d n = T.linear() * r.loop_wrenches[l].tail<3>();
    add(L.body_active, T.translation(), f, n);
    add(L.body_passive, T.translation(), -f, -n);
  }
  double worst = 0;
  std::ostringstream os;
  Vector6d total = Vector6d::Zero();
  for (const Vector6d& w : W) total += w;
  if (total.cwiseAbs().maxCoeff() > worst) worst = total.cwiseAbs().maxCoeff();
  os << "whole assembly: " << total.transpose() << "\n";
  // Far subtree of the joint moving body b: b and its descendants (descendants come after b in body order).
  for (int b = 1; b < model.nbodies; ++b) {
    std::vector<bool> in(static_cast<size_t>(model.nbodies), false);
    Vector6d sub = Vector6d::Zero();
    for (int k = b; k < model.nbodies; ++k) {
      in[static_cast<size_t>(k)] = k == b || (model.parent[k] >= 0 && in[static_cast<size_t>(model.parent[k])]);
      if (in[static_cast<size_t>(k)]) sub += W[static_cast<size_t>(k)];
    }
    // Axis of the joint in the world: direction ω and a point on it (the joint twist [v; ω] has v = -ω × p).
    const Eigen::Isometry3d& T = kin.T_world_body[b];
    const Eigen::Vector3d w_b = model.twist[b].tail<3>(), v_b = model.twist[b].head<3>();
    const Eigen::Vector3d p_b = w_b.cross(v_b) / w_b.squaredNorm();
    const Eigen::Vector3d axis = T.linear() * w_b, point = T * p_b;
    // The motor turns body b by +sign about `axis`; its torque on the far side balances the external moment.
    const double moment = axis.dot(sub.tail<3>() - point.cross(sub.head<3>()));
    const double tau = -model.sign[b] * moment;
    const double err = std::abs(tau - r.tau[model.module[b]]);
    os << "joint of " << model.joint_names[model.module[b]] << ": tau " << tau << " reported " << r.tau[model.module[b]]
       << "\n";
    worst = std::max(worst, err);
  }
  for (const ContactForce& c : r.forces) {
    const Eigen::Vector3d& f = c.force_world;
    worst = std::max({worst, -f.z(), std::abs(f.x()) - c.contact.mu * f.z(), std::abs(f.y()) - c.contact.mu * f.z()});
  }
  if (why) *why = os.str();
  return worst;
}

/// contactStatics() and every check of a reported equilibrium; returns the result.
ContactStaticsResult solveAndCheck(const Model& model, const Eigen::VectorXd& q, const ContactStaticsRequest& req = {},
                                   const std::string& label = "") {
  ContactStaticsData data(model);
  ContactStaticsResult r = contactStatics(model, data, q, req);
  if (r.status == ContactStaticsStatus::NoEquilibrium || r.tau.size() == 0) return r;
  std::string why;
  const double indep = independentResidual(model, data, r, req.gravity, &why);
  EXPECT_LE(r.residual, 1e-9) << label;
  EXPECT_LE(indep, 1e-9) << label << "\n" << why;
  EXPECT_EQ(r.forces.size(), r.rest.contacts.size()) << label;
  // The load ratio and the binding joint are what τ says.
  double s = 0;
  for (int i = 0; i < model.nq; ++i) s = std::max(s, std::abs(r.tau[i]) / r.rating[i]);
  EXPECT_NEAR(r.load_ratio, s, 1e-12) << label;
  if (model.nq > 0) {
    EXPECT_NEAR(std::abs(r.tau[r.binding_joint]) / r.rating[r.binding_joint], s, 1e-9) << label;
  }
  EXPECT_LE((r.margin - (r.rating - r.tau.cwiseAbs())).cwiseAbs().maxCoeff(), 1e-15) << label;
  return r;
}

std::string snake(int n, const std::string& rpy) {
  std::string y = "name: snake\nmodules: [";
  for (int i = 1; i <= n; ++i) y += (i > 1 ? ", s" : "s") + std::to_string(i);
  y += "]\nbase: s1\nbase_pose: {xyz: [0.3, -0.2, 0.4], rpy: " + rpy + "}\nconnections:\n";
  for (int i = 2; i <= n; ++i)
    y += "  - {active: s" + std::to_string(i) + ", passive: s" + std::to_string(i - 1) + ", face: C2, orientation: 0}\n";
  return y;
}

// A snake of 8 (each C0 on the previous one's C2, orientation 0: a straight line along -y, all joint axes
// along x) lying upside down (+z down): every link body touches the floor with box corners (U_a's block,
// U_b's base plate), so the floor can carry each body and no motor needs a torque: s* = 0. Held by its
// base in the air (the cantilever verdict) the same snake is far beyond the rating: 7 modules hang from
// s1's joint, about 0.5 g 0.025 + Σ 1 kg g 0.1 k, some 27 N m.
TEST(ContactStatics, SnakeOfEightLyingFlatNeedsNoTorqueButFailsCantilever) {
  const Built s(assemblyFromYaml(snake(8, "[3.141592653589793, 0, 0]")));
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(8);
  const ContactStaticsResult r = solveAndCheck(s.model, q);
  EXPECT_EQ(r.status, ContactStaticsStatus::Feasible) << r.rest.reason;
  EXPECT_TRUE(r.feasible);
  EXPECT_TRUE(r.stable);
  EXPECT_LE(r.load_ratio, 1e-9);
  EXPECT_EQ(r.rest.contacts.size(), 64u) << "8 corners per module: U_a's block and U_b's base plate";
  // Total normal force = the weight, 8 kg g.
  double fz = 0;
  for (const ContactForce& c : r.forces) fz += c.force_world.z();
  EXPECT_NEAR(fz, 8 * kG, 1e-9);

  Data d(s.model);
  const FeasibilityResult cantilever = checkStaticHolding(s.model, d, q);
  EXPECT_FALSE(cantilever.feasible);
  EXPECT_GT(cantilever.peak.maxCoeff(), 10 * kRating);
}

// The same snake upright on its wheels: the tail body is U_b of s8 alone, which has no wheels and touches
// nothing (its base plate is 2 mm above the floor): s8's motor holds it alone, τ = m g × lever =
// 0.5 kg × 9.81 × 0.025 m = 0.122625 N m, whatever the floor does. Every other body has wheels, and the LP
// can do no better than that: s* = 0.122625 / 1.5 = 0.08175, binding joint s8.
TEST(ContactStatics, UprightSnakeTailIsHeldByItsMotor) {
  for (int n : {2, 3, 8}) {
    SCOPED_TRACE(n);
    const Built s(assemblyFromYaml(snake(n, "[0, 0, 0]")));
    const ContactStaticsResult r = solveAndCheck(s.model, Eigen::VectorXd::Zero(n));
    EXPECT_EQ(r.status, ContactStaticsStatus::Feasible) << r.rest.reason;
    EXPECT_EQ(r.rest.contacts.size(), static_cast<size_t>(4 * n));
    const double tail = kHalf * kG * kLever;
    EXPECT_NEAR(std::abs(r.tau[n - 1]), tail, 1e-9);
    EXPECT_NEAR(r.load_ratio, tail / kRating, 1e-9);
    EXPECT_EQ(r.binding_joint, n - 1);
  }
}

// One module upright on its wheels holds a neighbour straight up: m1's joint at -90° turns U_b's base (C2)
// to the ceiling, m2 stands on it (its C0 down). At alpha2 = 0 every COM above the floor is on the vertical
// through m1's axis: no torque. At alpha2 = 90° m2's U_b swings its COM 0.025 m sideways (m2's axis is
// horizontal and parallel to m1's): both motors hold 0.5 kg g × 0.025 m = 0.122625 N m, and nothing on
// the floor can help, since only m1's U_a touches it (4 wheels).
TEST(ContactStatics, OneModuleHoldsANeighbourStraightUp) {
  const Built s(assemblyFromYaml(
      "name: up\nmodules: [m1, m2]\nbase: m1\nconnections:\n  - {active: m2, passive: m1, face: C2, orientation: 0}\n"));
  Eigen::VectorXd q(2);
  q << -M_PI / 2, 0;
  ContactStaticsResult r = solveAndCheck(s.model, q);
  EXPECT_EQ(r.status, ContactStaticsStatus::Feasible) << r.rest.reason;
  EXPECT_EQ(r.rest.contacts.size(), 4u);
  EXPECT_LE(r.load_ratio, 1e-12);
  q[1] = M_PI / 2;
  r = solveAndCheck(s.model, q);
  EXPECT_EQ(r.status, ContactStaticsStatus::Feasible) << r.rest.reason;
  EXPECT_EQ(r.rest.contacts.size(), 4u);
  EXPECT_NEAR(std::abs(r.tau[0]), kHalf * kG * kLever, 1e-9);
  EXPECT_NEAR(std::abs(r.tau[1]), kHalf * kG * kLever, 1e-9);
  EXPECT_NEAR(r.load_ratio, kHalf * kG * kLever / kRating, 1e-9);
}

// Worked by hand, two modules: m1 upright on its 4 wheels, m2 docked on m1's C2 (a 2-snake), m1's joint at
// alpha1 = -60°: U_b of m1 and all of m2 swing up by θ = 60° about m1's horizontal axis, into the air. Only the
// root body (m1's U_a) touches the floor, so τ is unique: each joint holds the weight beyond it times its
// horizontal lever, the levers being the distances along the tilted line times cos θ:
//   τ1 = g cos θ (0.5 kg × 0.025 m [m1's U_b COM] + 1 kg × 0.1 m [m2's centre]) = 9.81 × 0.5 × 0.1125
//      = 0.5518125 N m
//   τ2 = g cos θ (0.5 kg × 0.025 m [m2's U_b COM from m2's axis])          = 9.81 × 0.5 × 0.0125
//      = 0.0613125 N m
// s* = 0.5518125 / 1.5 = 0.367875, binding joint m1. It stands: the COM's y is
// (0.5 × 0.025 - cos θ (0.5 × 0.025 + 1 × 0.1)) / 2 = (0.0125 - 0.05625) / 2 = -0.021875, inside the wheels'
// y in [-0.025, 0.025] (margin 0.003125). The floor carries the whole weight, 2 kg × 9.81 = 19.62 N.
TEST(ContactStatics, TwoModulesLiftedByHand) {
  const Built s(assemblyFromYaml(snake(2, "[0, 0, 0]")));
  Eigen::VectorXd q(2);
  q << -M_PI / 3, 0;
  const ContactStaticsResult r = solveAndCheck(s.model, q);
  EXPECT_EQ(r.status, ContactStaticsStatus::Feasible) << r.rest.reason;
  EXPECT_EQ(r.rest.contacts.size(), 4u);
  EXPECT_NEAR(r.rest.margin, 0.003125, 1e-12);
  EXPECT_NEAR(std::abs(r.tau[0]), 0.5518125, 1e-9);
  EXPECT_NEAR(std::abs(r.tau[1]), 0.0613125, 1e-9);
  EXPECT_NEAR(r.load_ratio, 0.367875, 1e-9);
  EXPECT_EQ(r.binding_joint, 0);
  double fz = 0;
  for (const ContactForce& c : r.forces) fz += c.force_world.z();
  EXPECT_NEAR(fz, 19.62, 1e-9);
}

// Worked by hand, three modules: the same with m3 on m2's C2 (a 3-snake), m1's joint at alpha1 = -80°. Levers
// along the tilted line: m1's U_b 0.025, m2's centre 0.1, m2's U_b 0.125 from m1's axis (0.025 from m2's),
// m3's centre 0.2 (0.1 from m2's axis), m3's U_b 0.025 from m3's axis; c = cos 80° = 0.17364817766693041:
//   τ1 = g c (0.5 × 0.025 + 1 × 0.1 + 1 × 0.2)  = 9.81 × 0.3125 c = 0.532339... N m
//   τ2 = g c (0.5 × 0.025 + 1 × 0.1)            = 9.81 × 0.1125 c = 0.191642... N m
//   τ3 = g c (0.5 × 0.025)                      = 9.81 × 0.0125 c = 0.021293... N m
// The COM's y is (0.0125 - 0.3125 c) / 3 = -0.0139217 (stable, margin 0.0110783). With a rating of
// 0.5 N m for m1 only, s* = τ1 / 0.5 = 1.06468 > 1: overloaded, binding joint m1.
TEST(ContactStatics, ThreeModulesLiftedByHand) {
  const Built s(assemblyFromYaml(snake(3, "[0, 0, 0]")));
  Eigen::VectorXd q(3);
  q << -80 * M_PI / 180, 0, 0;
  const double c = std::cos(80 * M_PI / 180);
  ContactStaticsRequest req;
  ContactStaticsResult r = solveAndCheck(s.model, q, req);
  EXPECT_EQ(r.status, ContactStaticsStatus::Feasible) << r.rest.reason;
  EXPECT_NEAR(r.rest.margin, 0.025 + (0.0125 - 0.3125 * c) / 3, 1e-12);
  EXPECT_NEAR(std::abs(r.tau[0]), kG * 0.3125 * c, 1e-9);
  EXPECT_NEAR(std::abs(r.tau[1]), kG * 0.1125 * c, 1e-9);
  EXPECT_NEAR(std::abs(r.tau[2]), kG * 0.0125 * c, 1e-9);
  EXPECT_NEAR(r.load_ratio, kG * 0.3125 * c / kRating, 1e-9);
  req.rating = Eigen::Vector3d(0.5, kRating, kRating);
  r = solveAndCheck(s.model, q, req);
  EXPECT_EQ(r.status, ContactStaticsStatus::Overloaded);
  EXPECT_FALSE(r.feasible);
  EXPECT_NEAR(r.load_ratio, kG * 0.3125 * c / 0.5, 1e-9);
  EXPECT_EQ(r.binding_joint, 0);
  EXPECT_NEAR(r.margin[0], 0.5 - kG * 0.3125 * c, 1e-9);
}

// Only the root body touches the floor, so the floor must supply exactly the root wrench of the fixed-base
// inverse dynamics: contactDynamics's τ is RNEA's at (q, q̇, q̈), and the contact forces add up to the
// root's reaction force (world frame). A q̈ whose horizontal inertial force the wheels' friction cannot
// carry (|f_h| > 0.8 f_z) has no equilibrium.
TEST(ContactStatics, DynamicTorquesAreRneaWhenOnlyTheRootTouches) {
  const Built s(assemblyFromYaml(snake(2, "[0, 0, 0]")));
  ContactStaticsData data(s.model);
  Eigen::VectorXd q(2), qd(2), qdd(2);
  q << -M_PI / 3, 0.2;
  qd << 0.4, -0.3;
  qdd << 1.5, -2.0;
  const ContactStaticsResult r = contactDynamics(s.model, data, q, qd, qdd);
  ASSERT_EQ(r.status, ContactStaticsStatus::Feasible) << r.rest.reason;
  Data d(s.model);
  const Eigen::VectorXd tau = rnea(s.model, d, q, qd, qdd);
  EXPECT_LE((r.tau - tau).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LE(r.residual, 1e-9);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const ContactForce& c : r.forces) sum += c.force_world;
  EXPECT_LE((sum - s.model.T_world_root.linear() * d.F[0].head<3>()).cwiseAbs().maxCoeff(), 1e-9);

  qdd << 400, 0;
  const ContactStaticsResult slip = contactDynamics(s.model, data, q, qd, qdd);
  EXPECT_EQ(slip.status, ContactStaticsStatus::NoEquilibrium);
  EXPECT_TRUE(slip.stable);
  EXPECT_FALSE(slip.feasible);
  EXPECT_EQ(slip.load_ratio, std::numeric_limits<double>::infinity());
  EXPECT_EQ(slip.binding_joint, -1);
  EXPECT_EQ(slip.tau.size(), 0);
  EXPECT_EQ(slip.forces.size(), slip.rest.contacts.size());
}

// Tipping and degenerate support are verdicts: a 3-snake lifted at -60° has its COM beyond the wheels
// (no equilibrium at all: Unstable, s* = +inf); a module balanced on a box edge (rolled 45°) has an
// equilibrium with its COM over the edge but does not stand (Unstable with a finite s*).
TEST(ContactStatics, UnstableIsAVerdict) {
  const Built tower(assemblyFromYaml(snake(3, "[0, 0, 0]")));
  Eigen::VectorXd q(3);
  q << -M_PI / 3, 0, 0;
  ContactStaticsData data(tower.model);
  const ContactStaticsResult tips = contactStatics(tower.model, data, q);
  EXPECT_EQ(tips.rest.status, FloorStatus::Tips);
  EXPECT_EQ(tips.status, ContactStaticsStatus::Unstable);
  EXPECT_EQ(tips.load_ratio, std::numeric_limits<double>::infinity());
  EXPECT_STREQ(toString(tips.status), "unstable");

  const Built edge(assemblyFromYaml("name: one\nmodules: [m1]\nbase: m1\nbase_pose: {xyz: [0, 0, 1], rpy: [0.7853981633974483, 0, 0]}\n"));
  const ContactStaticsResult r = solveAndCheck(edge.model, Eigen::VectorXd::Zero(1));
  EXPECT_EQ(r.rest.status, FloorStatus::Collinear);
  EXPECT_EQ(r.status, ContactStaticsStatus::Unstable);
  EXPECT_TRUE(std::isfinite(r.load_ratio));
}

/// A straight-line trajectory of m1's angle (the others at 0) from a to b, rad, in n samples, at rest.
JointTrajectory liftM1(int joints, double a, double b, int n) {
  JointTrajectory traj;
  traj.q = Eigen::MatrixXd::Zero(n, joints);
  traj.qd = Eigen::MatrixXd::Zero(n, joints);
  traj.qdd = Eigen::MatrixXd::Zero(n, joints);
  for (int k = 0; k < n; ++k) {
    traj.t.push_back(0.1 * k);
    traj.q(k, 0) = a + (b - a) * k / (n - 1);
  }
  return traj;
}

bool sameRatio(double a, double b) { return a == b || std::abs(a - b) <= 1e-9; }

// Quasi-static and dynamic checks along a sampled trajectory: m1 of a 2-snake lifts m2 from flat to
// straight up. Each instant is contactStatics() at that sample. Flat (instant 0) only the tail needs a
// torque; once m2's wheels leave the floor the COM's y is (0.0125 - 0.1125 cos θ) / 2, beyond the wheels'
// -0.025 until 0.1125 cos θ < 0.0625, cos θ < 5/9 (θ > 56.25°): those instants tip (no equilibrium, s* = +inf), so the worst instant
// is the first lifted one and the motion is infeasible from there.
TEST(ContactStatics, TrajectoryOnTheFloorReportsTheWorstInstant) {
  const Built s(assemblyFromYaml(snake(2, "[0, 0, 0]")));
  const int n = 19;
  const JointTrajectory traj = liftM1(2, 0, -M_PI / 2, n);  // 5° steps
  ContactStaticsData data(s.model);
  const FloorTrajectoryResult quasi = checkTrajectoryOnFloor(s.model, data, traj, false);
  const FloorTrajectoryResult dyn = checkTrajectoryOnFloor(s.model, data, traj, true);
  ASSERT_EQ(quasi.load_ratio.size(), static_cast<size_t>(n));
  ContactStaticsData fresh(s.model);
  int stable = 0;
  for (int k = 0; k < n; ++k) {
    const ContactStaticsResult r = contactStatics(s.model, fresh, traj.q.row(k).transpose());
    EXPECT_TRUE(sameRatio(quasi.load_ratio[static_cast<size_t>(k)], r.load_ratio)) << k;
    EXPECT_TRUE(sameRatio(dyn.load_ratio[static_cast<size_t>(k)], r.load_ratio)) << k;
    EXPECT_EQ(quasi.stable[static_cast<size_t>(k)], r.stable) << k;
    const double theta = 5.0 * k;
    if (k > 0) {
      EXPECT_EQ(r.stable, std::cos(theta * M_PI / 180) < 5.0 / 9) << theta << "° " << r.rest.reason;
    }
    stable += r.stable;
  }
  EXPECT_EQ(stable, 1 + 7) << "flat, and 60°, 65°, ..., 90°";
  EXPECT_NEAR(quasi.load_ratio[0], kHalf * kG * kLever / kRating, 1e-9);
  EXPECT_FALSE(quasi.feasible);
  EXPECT_EQ(quasi.first_infeasible, 1);
  EXPECT_EQ(quasi.worst_sample, 1) << "the first instant without equilibrium";
  EXPECT_EQ(quasi.worst_load_ratio, std::numeric_limits<double>::infinity());
  EXPECT_EQ(quasi.worst.status, ContactStaticsStatus::Unstable);
  EXPECT_EQ(dyn.first_infeasible, 1);

  // From 75° to 90° it stands throughout; the worst instant is the lowest angle, τ1 = g 0.1125 cos θ. A
  // rating of 0.25 N m for m1 fails the instants with τ1 > 0.25 (cos θ > 0.2265: θ < 76.9°, the first two).
  const JointTrajectory high = liftM1(2, -75 * M_PI / 180, -M_PI / 2, 16);  // 1° steps
  const FloorTrajectoryResult up = checkTrajectoryOnFloor(s.model, data, high, false);
  EXPECT_TRUE(up.feasible);
  EXPECT_EQ(up.worst_sample, 0);
  EXPECT_NEAR(up.worst_load_ratio, kG * 0.1125 * std::cos(75 * M_PI / 180) / kRating, 1e-9);
  ContactStaticsRequest req;
  req.rating = Eigen::Vector2d(0.25, kRating);
  const FloorTrajectoryResult weak = checkTrajectoryOnFloor(s.model, data, high, false, req);
  EXPECT_FALSE(weak.feasible);
  EXPECT_EQ(weak.first_infeasible, 0);
  EXPECT_EQ(weak.worst.status, ContactStaticsStatus::Overloaded);
  EXPECT_GT(weak.load_ratio[1], 1);
  EXPECT_LT(weak.load_ratio[2], 1);
}

// Misuse throws with what was expected; a ring at angles that open its loop is refused naming the dock.
TEST(ContactStatics, MisuseThrows) {
  const Built s(assemblyFromYaml(snake(2, "[0, 0, 0]")));
  ContactStaticsData data(s.model);
  EXPECT_THROW(contactStatics(s.model, data, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  ContactStaticsRequest req;
  req.rating = Eigen::VectorXd::Constant(2, 0.0);
  EXPECT_THROW(contactStatics(s.model, data, Eigen::VectorXd::Zero(2), req), std::invalid_argument);
  req.rating = Eigen::VectorXd::Constant(3, 1.0);
  EXPECT_THROW(contactStatics(s.model, data, Eigen::VectorXd::Zero(2), req), std::invalid_argument);
  const Built big(assemblyFromYaml(snake(4, "[0, 0, 0]")));
  EXPECT_THROW(contactStatics(big.model, data, Eigen::VectorXd::Zero(4)), std::invalid_argument);

  const Built ring(loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/ring.yaml"));
  ContactStaticsData rd(ring.model);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[2] = 0.3;
  try {
    contactStatics(ring.model, rd, q);
    ADD_FAILURE() << "an open loop was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("ring.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("r6"), std::string::npos) << what;
    EXPECT_NE(what.find("close"), std::string::npos) << what;
  }
}

// With q̇ = q̈ = 0 the dynamic version is the static one.
TEST(ContactStatics, DynamicWithZeroRatesEqualsStatic) {
  const Built s(assemblyFromYaml(snake(4, "[0, 0, 0]")));
  ContactStaticsData data(s.model);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(4);
  const ContactStaticsResult a = contactStatics(s.model, data, z);
  const ContactStaticsResult b = contactDynamics(s.model, data, z, z, z);
  EXPECT_EQ(a.status, ContactStaticsStatus::Feasible);
  EXPECT_EQ(a.status, b.status);
  EXPECT_NEAR(a.load_ratio, b.load_ratio, 1e-12);
  EXPECT_LE((a.tau - b.tau).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_EQ(a.forces.size(), b.forces.size());
  for (size_t k = 0; k < a.forces.size(); ++k)
    EXPECT_LE((a.forces[k].force_world - b.forces[k].force_world).cwiseAbs().maxCoeff(), 1e-9);
}

// The ring of examples/assemblies/ring.yaml (six modules in a closed loop, flat on the floor): its closing
// dock's wrench is a free unknown; the reported forces, τ and loop wrench balance every subtree of the
// spanning tree (the loop wrench acting on both sides of the cut dock).
TEST(ContactStatics, RingOnTheFloorHasALoopWrench) {
  const Built s(loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/ring.yaml"));
  ASSERT_EQ(s.model.loops.size(), 1u);
  const ContactStaticsResult r = solveAndCheck(s.model, Eigen::VectorXd::Zero(6));
  EXPECT_NE(r.status, ContactStaticsStatus::NoEquilibrium) << r.rest.reason;
  EXPECT_TRUE(std::isfinite(r.load_ratio));
  EXPECT_EQ(r.loop_wrenches.size(), 1u);
  EXPECT_EQ(r.rest.contacts.size(), 24u) << "every module upright on its 4 wheels";
  // Every link body of the ring holds wheels, but at the cut dock r6's U_a and r1's U_b are separate
  // bodies; the open chain (the ring without its closing dock) needs torque where the ring needs none:
  // the loop wrench is what carries that load.
  EXPECT_LE(r.load_ratio, 1e-9);
  EXPECT_GT(r.loop_wrenches[0].cwiseAbs().maxCoeff(), 0.01);
  const Built open(assemblyFromYaml(
      "name: open-ring\nmodules: [r1, r2, r3, r4, r5, r6]\nbase: r1\nconnections:\n"
      "  - {active: r1, passive: r2, face: C2, orientation: 0}\n  - {active: r2, passive: r3, face: C1, orientation: 0}\n"
      "  - {active: r3, passive: r4, face: C1, orientation: 0}\n  - {active: r4, passive: r5, face: C2, orientation: 0}\n"
      "  - {active: r5, passive: r6, face: C1, orientation: 0}\n"));
  const ContactStaticsResult o = solveAndCheck(open.model, Eigen::VectorXd::Zero(6));
  EXPECT_EQ(o.status, ContactStaticsStatus::Feasible);
  EXPECT_NEAR(o.load_ratio, kHalf * kG * kLever / kRating, 1e-9) << "one U_b alone at the open end";
}

// ---- An independent formulation of the same LP, for random cases ----
//
// Unknowns: each contact force f_k itself (f_z >= 0, the pyramid as 4 rows |f_x| <= mu f_z, |f_y| <= mu f_z),
// each loop wrench in world axes at the active frame's origin, and s. The matrices come from RNEA with unit
// external wrenches (one RNEA call per unknown: τ_u - τ0 and F0_u - F0), not from the kinematic paths; the
// LP is solved by CLP's primal simplex from scratch.
struct Independent {
  bool feasible = false;
  double s = 0;
};

Independent independentLoadRatio(const Model& model, const KinematicsData& kin, const RestOnFloorResult& rest,
                                 const Eigen::VectorXd& q, const Eigen::VectorXd& rating, const Eigen::Vector3d& g) {
  Data d(model);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(model.nq);
  const Eigen::VectorXd tau0 = rnea(model, d, q, z, z, g);
  const Vector6d F0 = d.F[0];
  const int nc = static_cast<int>(rest.contacts.size()), nl = static_cast<int>(model.loops.size());
  const int m = 3 * nc + 6 * nl, n = model.nq;
  Eigen::MatrixXd A(n, m), E(6, m);
  auto bodyWrench = [&](int b, const Eigen::Vector3d& p, const Eigen::Vector3d& f, const Eigen::Vector3d& n_w) {
    const Eigen::Isometry3d& T = kin.T_world_body[b];
    Vector6d w;
    w.head<3>() = T.linear().transpose() * f;
    w.tail<3>() = T.linear().transpose() * ((p - T.translation()).cross(f) + n_w);
    return w;
  };
  std::vector<Vector6d> f_ext(static_cast<size_t>(model.nbodies));
  auto column = [&](int col) {
    rnea(model, d, q, z, z, f_ext, g);
    A.col(col) = d.tau - tau0;
    E.col(col) = d.F[0] - F0;
  };
  for (int k = 0; k < nc; ++k)
    for (int a = 0; a < 3; ++a) {
      for (auto& w : f_ext) w.setZero();
      const FloorContact& c = rest.contacts[static_cast<size_t>(k)];
      f_ext[static_cast<size_t>(c.body)] = bodyWrench(c.body, c.p_world, Eigen::Vector3d::Unit(a), Eigen::Vector3d::Zero());
      column(3 * k + a);
    }
  for (int l = 0; l < nl; ++l) {
    const ModelLoop& L = model.loops[static_cast<size_t>(l)];
    const Eigen::Vector3d p = (kin.T_world_body[L.body_active] * L.T_active_body_frame).translation();
    for (int a = 0; a < 6; ++a) {
      for (auto& w : f_ext) w.setZero();
      Eigen::Vector3d f = Eigen::Vector3d::Zero(), nn = Eigen::Vector3d::Zero();
      (a < 3 ? f : nn)[a % 3] = 1;
      f_ext[static_cast<size_t>(L.body_active)] += bodyWrench(L.body_active, p, f, nn);
      f_ext[static_cast<size_t>(L.body_passive)] -= bodyWrench(L.body_passive, p, f, nn);
      column(3 * nc + 6 * l + a);
    }
  }
  // Rows: 6 equilibrium, 4 per contact, 2 per joint. Columns: x (m), s.
  const int rows = 6 + 4 * nc + 2 * n, cols = m + 1;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(rows, cols);
  std::vector<double> lo(static_cast<size_t>(rows), -COIN_DBL_MAX), hi(static_cast<size_t>(rows), 0.0);
  M.topLeftCorner(6, m) = E;
  for (int r = 0; r < 6; ++r) lo[static_cast<size_t>(r)] = hi[static_cast<size_t>(r)] = -F0[r];
  for (int k = 0; k < nc; ++k) {
    const double mu = rest.contacts[static_cast<size_t>(k)].mu;
    for (int a = 0; a < 2; ++a)
      for (int sgn = 0; sgn < 2; ++sgn) {
        const int r = 6 + 4 * k + 2 * a + sgn;
        M(r, 3 * k + a) = sgn ? -1 : 1;
        M(r, 3 * k + 2) = -mu;
      }
  }
  for (int i = 0; i < n; ++i) {
    const int r = 6 + 4 * nc + 2 * i;
    M.block(r, 0, 1, m) = A.row(i);
    M(r, m) = -rating[i];
    hi[static_cast<size_t>(r)] = -tau0[i];
    M.block(r + 1, 0, 1, m) = -A.row(i);
    M(r + 1, m) = -rating[i];
    hi[static_cast<size_t>(r + 1)] = tau0[i];
  }
  std::vector<double> clo(static_cast<size_t>(cols), -COIN_DBL_MAX), chi(static_cast<size_t>(cols), COIN_DBL_MAX),
      obj(static_cast<size_t>(cols), 0.0);
  for (int k = 0; k < nc; ++k) clo[static_cast<size_t>(3 * k + 2)] = 0;
  clo[static_cast<size_t>(m)] = 0;
  obj[static_cast<size_t>(m)] = 1;
  std::vector<int> ri, ci;
  std::vector<double> v;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (M(r, c) != 0) {
        ri.push_back(r);
        ci.push_back(c);
        v.push_back(M(r, c));
      }
  const CoinPackedMatrix matrix(false, ri.data(), ci.data(), v.data(), static_cast<CoinBigIndex>(v.size()));
  ClpSimplex clp;
  clp.setLogLevel(0);
  clp.loadProblem(matrix, clo.data(), chi.data(), obj.data(), lo.data(), hi.data());
  clp.setPrimalTolerance(1e-10);
  clp.setDualTolerance(1e-10);
  clp.primal();
  Independent out;
  out.feasible = clp.status() == 0;
  EXPECT_TRUE(clp.status() == 0 || clp.status() == 1) << "CLP status " << clp.status();
  if (out.feasible) out.s = clp.primalColumnSolution()[m];
  return out;
}

// The 24 rotations of the cube (entries 0, ±1, det +1): the lattice attitudes of the base.
std::vector<Eigen::Matrix3d> latticeRotations() {
  std::vector<Eigen::Matrix3d> out;
  int perm[3] = {0, 1, 2};
  do {
    for (int sg = 0; sg < 8; ++sg) {
      Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
      for (int r = 0; r < 3; ++r) R(r, perm[r]) = (sg >> r & 1) ? -1 : 1;
      if (R.determinant() > 0) out.push_back(R);
    }
  } while (std::next_permutation(perm, perm + 3));
  return out;
}

std::string describe(std::uint64_t seed, const Assembly& a, const Eigen::VectorXd& q) {
  return "seed " + std::to_string(seed) + "\n--- assembly\n" + assemblyToYaml(a) + "\n--- q = " + test::vec(q) + "\n";
}

/// A seeded random tree of 1-10 modules (seed % 10 + 1) with its base in a lattice attitude, 1 m up, and
/// motor angles by seed % 3: zero (flat, many contacts), quarter turns, or small random angles.
std::pair<Assembly, Eigen::VectorXd> latticeCase(std::uint64_t seed, std::uint64_t rng_seed,
                                                 const std::vector<Eigen::Matrix3d>& rots) {
  std::mt19937_64 rng(rng_seed);
  Assembly a = randomTreeAssembly({.modules = 1 + static_cast<int>(seed % 10), .seed = seed});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rots[rng() % 24];
  std::uniform_real_distribution<double> u(-1, 1);
  T.translation() = Eigen::Vector3d(u(rng), u(rng), 1);
  a.T_world_base = T;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(a.size());
  const int kind = static_cast<int>(seed % 3);
  for (int i = 0; i < a.size(); ++i) {
    if (kind == 1) q[i] = (static_cast<int>(rng() % 3) - 1) * M_PI / 2;
    if (kind == 2) q[i] = 0.3 * u(rng);
  }
  return {std::move(a), std::move(q)};
}

// s* against the independent formulation on seeded random trees of 1-10 modules in lattice attitudes:
// zero angles (flat, many contacts), quarter turns, and small random angles. Every equilibrium the library
// reports also passes the independent equilibrium check; the two LPs agree on whether one exists.
TEST(ContactStaticsProperty, RandomAssembliesAgainstAnIndependentLp) {
  const auto rots = latticeRotations();
  int with_equilibrium = 0, without = 0, binding_nonzero = 0;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    auto [a, q] = latticeCase(seed, seed * 104729, rots);
    const std::string label = describe(seed, a, q);
    const Built s(a);
    ContactStaticsData data(s.model);
    const ContactStaticsResult r = contactStatics(s.model, data, q);
    const Independent ind = independentLoadRatio(s.model, data.kinematics, r.rest, q, r.rating, kStandardGravity);
    const bool has = std::isfinite(r.load_ratio);
    ASSERT_EQ(has, ind.feasible) << label << "status " << toString(r.status) << " " << r.rest.reason;
    if (!has) {
      ++without;
      continue;
    }
    ++with_equilibrium;
    if (r.load_ratio > 1e-6) ++binding_nonzero;
    EXPECT_NEAR(r.load_ratio, ind.s, 1e-8 * std::max(1.0, ind.s)) << label;
    std::string why;
    EXPECT_LE(r.residual, 1e-9) << label;
    EXPECT_LE(independentResidual(s.model, data, r, kStandardGravity, &why), 1e-9) << label << why;
    EXPECT_EQ(r.status, !r.stable ? ContactStaticsStatus::Unstable
                        : r.load_ratio <= 1 ? ContactStaticsStatus::Feasible
                                            : ContactStaticsStatus::Overloaded)
        << label;
  }
  std::cout << "random cases: " << with_equilibrium << " with an equilibrium (" << binding_nonzero
            << " with s* > 0), " << without << " without\n";
  EXPECT_GE(with_equilibrium, 150);
  EXPECT_GE(binding_nonzero, 80);
}

// The rings (examples/assemblies/ring.yaml, tests/data/ring4.yaml) in each of the 24 lattice attitudes at
// zero angles: the loop wrench's columns too agree with the independent formulation.
TEST(ContactStaticsProperty, RingsInEveryLatticeAttitudeAgainstAnIndependentLp) {
  int with_equilibrium = 0;
  for (const char* file : {"/examples/assemblies/ring.yaml", "/tests/data/ring4.yaml"}) {
    Assembly a = loadAssembly(std::string(M2R_SOURCE_DIR) + file);
    const auto rots = latticeRotations();
    for (size_t k = 0; k < rots.size(); ++k) {
      a.T_world_base.linear() = rots[k];
      const Eigen::VectorXd q = Eigen::VectorXd::Zero(a.size());
      const std::string label = std::string(file) + " attitude " + std::to_string(k) + "\n" + describe(k, a, q);
      const Built s(a);
      ASSERT_FALSE(s.model.loops.empty());
      ContactStaticsData data(s.model);
      const ContactStaticsResult r = contactStatics(s.model, data, q);
      const Independent ind = independentLoadRatio(s.model, data.kinematics, r.rest, q, r.rating, kStandardGravity);
      ASSERT_EQ(std::isfinite(r.load_ratio), ind.feasible) << label << toString(r.status);
      if (!ind.feasible) continue;
      ++with_equilibrium;
      EXPECT_NEAR(r.load_ratio, ind.s, 1e-8 * std::max(1.0, ind.s)) << label;
      std::string why;
      EXPECT_LE(r.residual, 1e-9) << label;
      EXPECT_LE(independentResidual(s.model, data, r, kStandardGravity, &why), 1e-9) << label << why;
    }
  }
  EXPECT_GE(with_equilibrium, 24);
}

// ContactStaticsRequest::verdict_only: the verdict is the LP's on every case (the random trees above in
// lattice attitudes, at ratings that make some overloaded, and the rings); where the equilibrium tried first
// decided it, that equilibrium is real (the independent residual), its forces sit in their pyramids, its
// torques are within the ratings, and its load ratio is at least the LP's s* and at most 1. Both ways of
// answering are exercised: certified cases, and feasible cases the LP had to decide.
TEST(ContactStaticsProperty, VerdictOnlyGivesTheLpsVerdict) {
  const auto rots = latticeRotations();
  int certified = 0, above_optimum = 0, lp_feasible = 0, not_feasible = 0;
  const auto compare = [&](const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& rating,
                           const std::string& label) {
    ContactStaticsRequest exact;
    exact.rating = rating;
    ContactStaticsRequest verdict = exact;
    verdict.verdict_only = true;
    ContactStaticsData d1(model), d2(model);
    const ContactStaticsResult r = contactStatics(model, d1, q, exact);
    const ContactStaticsResult v = contactStatics(model, d2, q, verdict);
    ASSERT_EQ(v.status, r.status) << label << toString(r.status) << " against " << toString(v.status);
    ASSERT_EQ(v.feasible, r.feasible) << label;
    EXPECT_FALSE(r.certified) << label;
    if (!v.feasible) {
      EXPECT_FALSE(v.certified) << label;
      ++not_feasible;
      return;
    }
    if (!v.certified) {
      ++lp_feasible;
      EXPECT_EQ(v.load_ratio, r.load_ratio) << label;
      return;
    }
    ++certified;
    EXPECT_LE(v.load_ratio, 1.0) << label;
    EXPECT_GE(v.load_ratio, r.load_ratio - 1e-9) << label;
    if (v.load_ratio > r.load_ratio + 1e-6) ++above_optimum;
    EXPECT_LE(v.residual, 1e-9) << label;
    std::string why;
    EXPECT_LE(independentResidual(model, d2, v, kStandardGravity, &why), 1e-9) << label << why;
    for (const ContactForce& f : v.forces) {
      EXPECT_GE(f.force_world.z(), 0.0) << label;
      EXPECT_LE(std::abs(f.force_world.x()), f.contact.mu * f.force_world.z() + 1e-12) << label;
      EXPECT_LE(std::abs(f.force_world.y()), f.contact.mu * f.force_world.z() + 1e-12) << label;
    }
    ASSERT_EQ(v.tau.size(), model.nq) << label;
    EXPECT_TRUE((v.tau.cwiseAbs().array() <= v.rating.array()).all()) << label << "tau " << test::vec(v.tau);
    EXPECT_DOUBLE_EQ(v.load_ratio, (v.tau.cwiseAbs().array() / v.rating.array()).maxCoeff()) << label;
    ASSERT_GE(v.binding_joint, 0) << label;
    EXPECT_DOUBLE_EQ(std::abs(v.tau[v.binding_joint]) / v.rating[v.binding_joint], v.load_ratio) << label;
  };
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    auto [a, q] = latticeCase(seed, seed * 7919, rots);
    const Built s(a);
    // Ratings from the module file's down to a tenth of it: near the bound the certificate often fails.
    const double scale = std::vector<double>{1.0, 0.5, 0.2, 0.1}[seed % 4];
    const Eigen::VectorXd rating = scale * s.model.effort;
    ASSERT_NO_FATAL_FAILURE(compare(s.model, q, rating, describe(seed, a, q) + "rating x " + std::to_string(scale) + "\n"));
  }
  for (const char* file : {"/examples/assemblies/ring.yaml", "/tests/data/ring4.yaml"}) {
    Assembly a = loadAssembly(std::string(M2R_SOURCE_DIR) + file);
    for (size_t k = 0; k < rots.size(); ++k) {
      a.T_world_base.linear() = rots[k];
      const Eigen::VectorXd q = Eigen::VectorXd::Zero(a.size());
      const Built s(a);
      ASSERT_NO_FATAL_FAILURE(compare(s.model, q, s.model.effort, std::string(file) + " attitude " + std::to_string(k) + "\n"));
    }
  }
  std::cout << "verdict only: " << certified << " certified (" << above_optimum << " above s* by more than 1e-6), "
            << lp_feasible << " feasible by the LP, " << not_feasible << " not feasible\n";
  EXPECT_GE(certified, 50);
  EXPECT_GE(above_optimum, 10);
  EXPECT_GE(lp_feasible, 20);
  EXPECT_GE(not_feasible, 50);
}

// One ContactStaticsData serves every model of the same size (a sweep over assemblies): the warm start from
// another assembly's basis changes no answer.
TEST(ContactStaticsProperty, OneDataForManyModelsOfTheSameSize) {
  std::unique_ptr<ContactStaticsData> shared;
  int compared = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    const Assembly a = randomTreeAssembly({.modules = 6, .seed = seed});
    const Built s(a);
    if (!shared) shared = std::make_unique<ContactStaticsData>(s.model);
    ContactStaticsData fresh(s.model);
    const Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
    const ContactStaticsResult x = contactStatics(s.model, *shared, q);
    const ContactStaticsResult y = contactStatics(s.model, fresh, q);
    const std::string label = describe(seed, a, q);
    ASSERT_EQ(x.status, y.status) << label;
    EXPECT_TRUE(x.load_ratio == y.load_ratio || std::abs(x.load_ratio - y.load_ratio) <= 1e-9) << label;
    if (std::isfinite(x.load_ratio)) {
      ++compared;
      EXPECT_LE(x.residual, 1e-9) << label;
    }
  }
  EXPECT_GE(compared, 20);
}

// One ContactStaticsData per thread: two threads solving the same seeded cases at once give the serial
// answers (CLP instances share no state).
TEST(ContactStaticsProperty, TwoThreadsGiveTheSerialAnswers) {
  std::vector<Model> models;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    models.push_back(Built(randomTreeAssembly({.modules = 1 + static_cast<int>(seed % 8), .seed = seed})).model);
  }
  auto run = [&](std::vector<double>& out) {
    for (const Model& m : models) {
      ContactStaticsData data(m);
      for (int rep = 0; rep < 5; ++rep) out.push_back(contactStatics(m, data, Eigen::VectorXd::Zero(m.nq)).load_ratio);
    }
  };
  std::vector<double> serial, a, b;
  run(serial);
  std::thread ta([&] { run(a); }), tb([&] { run(b); });
  ta.join();
  tb.join();
  ASSERT_EQ(a.size(), serial.size());
  ASSERT_EQ(b.size(), serial.size());
  for (size_t i = 0; i < serial.size(); ++i) {
    EXPECT_TRUE(a[i] == serial[i] || std::abs(a[i] - serial[i]) <= 1e-12) << "seed " << 1 + i / 5;
    EXPECT_TRUE(b[i] == serial[i] || std::abs(b[i] - serial[i]) <= 1e-12) << "seed " << 1 + i / 5;
  }
}


// A settled rest (RestOnFloorRequest::max_settle_tilt) turns the root away from where the model was built:
// the statics must read gravity in the turned root. Oracles: the independent equilibrium residual in the
// world, and the same LP on a model built at the settled base pose without settling.
TEST(ContactStatics, SettledRestIsTheRestOfAModelBuiltThere) {
  int compared = 0;
  for (std::uint64_t seed = 1; seed <= 120; ++seed) {
    std::mt19937_64 rng(seed * 7907);
    Assembly a = randomTreeAssembly({.modules = 2 + static_cast<int>(seed % 4), .seed = seed});
    std::uniform_real_distribution<double> u(-1, 1);
    a.T_world_base.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    Eigen::VectorXd q(a.size());
    for (int i = 0; i < a.size(); ++i) q(i) = u(rng) * M_PI / 2;
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Built here(a);
    ContactStaticsData data(here.model);
    ContactStaticsRequest request;
    request.rest.max_settle_tilt = M_PI / 2;
    const ContactStaticsResult r = contactStatics(here.model, data, q, request);
    if (!r.stable || r.rest.tilt == 0 || r.tau.size() != here.model.nq || !std::isfinite(r.load_ratio)) continue;
    ++compared;
    std::string why;
    EXPECT_LT(independentResidual(here.model, data, r, request.gravity, &why), 1e-6) << why;
    Assembly settled = a;
    settled.T_world_base = r.rest.T_world_base;
    const Built there(settled);
    ContactStaticsData data2(there.model);
    const ContactStaticsResult r2 = contactStatics(there.model, data2, q);
    ASSERT_TRUE(r2.stable);
    EXPECT_NEAR(r2.rest.drop, 0, 1e-9);
    EXPECT_EQ(r2.feasible, r.feasible);
    EXPECT_NEAR(r2.load_ratio, r.load_ratio, 1e-6 * std::max(1.0, r.load_ratio));
  }
  std::cout << "settled rests compared: " << compared << "\n";
  EXPECT_GT(compared, 20);
}

}  // namespace
}  // namespace m2r::dynamics
