// Contact statics on the floor (dynamics/contact_statics.hpp): every reported solution is checked by an
// independent equilibrium (sums of world wrenches about the world origin, on the whole assembly and on each
// joint's far subtree), the friction pyramid and the unilateral contacts; hand cases from modules/m2rbot.yaml.
#include "m2r/dynamics/contact_statics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "m2r/dynamics/feasibility.hpp"
#include "m2r/dynamics/rnea.hpp"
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
    EXPECT_LE((a.forces[k].force_world - b.forces[k].force_world).cwiseAbs().maxCoeff(), 1e-12);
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

}  // namespace
}  // namespace m2r::dynamics
