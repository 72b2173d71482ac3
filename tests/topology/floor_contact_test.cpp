// Resting on the floor: contact sets, support polygon, stability margin and tipping edge. Hand cases worked
// out from modules/m2rbot.yaml, and invariants on seeded random trees against an independent brute force.
#include "m2r/topology/floor_contact.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <limits>
#include <optional>
#include <random>
#include <sstream>

#include "m2r/topology/random_assembly.hpp"
#include "topology_test_util.hpp"

namespace m2r {
namespace {

Assembly assemblyFromYaml(const std::string& text, std::shared_ptr<const ModuleSpec> spec = nullptr) {
  AssemblyLoadOptions o;
  o.default_spec = std::move(spec);
  return parseAssembly(text, "test.yaml", o);
}

std::string single(const std::string& rpy) {
  return "name: one\nmodules: [m1]\nbase: m1\nbase_pose: {xyz: [0.3, -0.2, 1.0], rpy: " + rpy + "}\n";
}

struct Rested {
  KinematicTree tree;
  RestOnFloorResult res;
};

Rested rest(const Assembly& a, const Eigen::VectorXd& alpha, KinematicsData* out = nullptr) {
  Rested r{buildKinematicTree(a), {}};
  KinematicsData d(r.tree);
  r.res = restOnFloor(r.tree, d, alpha);
  if (out) *out = d;
  return r;
}

Rested rest(const Assembly& a) { return rest(a, Eigen::VectorXd::Zero(a.size())); }

int count(const RestOnFloorResult& r, FloorFeature f, int frame = -1) {
  return static_cast<int>(std::count_if(r.contacts.begin(), r.contacts.end(), [&](const FloorContact& c) {
    return c.feature == f && (frame < 0 || c.frame == frame);
  }));
}

// The single module in its 6 resting attitudes (which side is down), at alpha = 0. The COM is the cube's
// centre. Upright it stands on its 4 wheels (x = +-0.035, y = +-0.025): margin 0.025. On a side it lies on
// the box corners of that side: upside down (+z down) U_a's block and U_b's base plate, x in +-0.04, y in
// +-0.05: margin 0.04; C0 (+y) down U_a's block, C2 (-y) down U_b's base plate, both x in +-0.04, z in
// +-0.05: margin 0.04; +-x down one arm plate of U_b, 0.07 square: margin 0.035.
TEST(RestOnFloor, SingleModuleInItsSixAttitudes) {
  struct Case {
    const char* name;
    const char* rpy;
    int wheels, corners_a, corners_b;
    double margin, height;  // margin by hand; height of the module origin after resting
  };
  const double h = 0.05;
  const Case cases[] = {
      {"upright (-z down)", "[0, 0, 0]", 4, 0, 0, 0.025, 0.052},
      {"upside down (+z down)", "[3.141592653589793, 0, 0]", 0, 4, 4, 0.04, h},
      {"C2 (-y) down", "[1.5707963267948966, 0, 0]", 0, 0, 4, 0.04, h},
      {"C0 (+y) down", "[-1.5707963267948966, 0, 0]", 0, 4, 0, 0.04, h},
      {"C3 (+x) down", "[0, 1.5707963267948966, 0]", 0, 0, 4, 0.035, h},
      {"C1 (-x) down", "[0, -1.5707963267948966, 0]", 0, 0, 4, 0.035, h},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const Rested r = rest(assemblyFromYaml(single(c.rpy)));
    EXPECT_EQ(r.res.status, FloorStatus::Stable) << r.res.reason;
    EXPECT_TRUE(r.res.stable);
    EXPECT_EQ(count(r.res, FloorFeature::Wheel), c.wheels);
    EXPECT_EQ(count(r.res, FloorFeature::BoxCorner, 0), c.corners_a);
    EXPECT_EQ(count(r.res, FloorFeature::BoxCorner, 1), c.corners_b);
    EXPECT_NEAR(r.res.margin, c.margin, 1e-12);
    EXPECT_NEAR(r.res.T_world_base.translation().z(), c.height, 1e-12);
    EXPECT_NEAR(r.res.drop, 1.0 - c.height, 1e-12);
    EXPECT_EQ(r.res.hull.size(), 4u) << "a rectangle: collinear corners are not hull vertices";
    for (const FloorContact& k : r.res.contacts) {
      EXPECT_NEAR(k.p_world.z(), 0, 1e-12);
      EXPECT_EQ(k.mu, k.feature == FloorFeature::Wheel ? 0.8 : 0.4);
      EXPECT_EQ(k.body, k.frame) << "a single module: body 0 holds U_a, body 1 U_b";
    }
    EXPECT_NEAR(r.res.p_world_com.z(), c.height, 1e-12);
  }
}

// Upright with U_b turned: the module's COM moves to y = 0.0125 (1 - cos alpha) (U_a's half at +0.025, U_b's
// at -0.025 cos alpha, 0.5 kg each), the wheels stay: margin 0.025 - 0.0125 at +-90 deg. U_b's base plate
// turned under the module reaches z = -0.05, still 2 mm above the wheels' bottom.
TEST(RestOnFloor, SingleModuleUprightTurned) {
  for (double a : {M_PI / 2, -M_PI / 2}) {
    const Rested r = rest(assemblyFromYaml(single("[0, 0, 0]")), Eigen::VectorXd::Constant(1, a));
    EXPECT_EQ(r.res.status, FloorStatus::Stable);
    EXPECT_EQ(count(r.res, FloorFeature::Wheel), 4);
    EXPECT_EQ(r.res.contacts.size(), 4u);
    EXPECT_NEAR(r.res.p_world_com.y(), -0.2 + 0.0125, 1e-12);
    EXPECT_NEAR(r.res.margin, 0.0125, 1e-12);
    // The nearest edge is the driven axle (y = -0.2 + 0.025 in the world).
    for (int i : r.res.edge) {
      ASSERT_GE(i, 0);
      EXPECT_TRUE(r.res.contacts[static_cast<size_t>(i)].p_world.y() > -0.2);
    }
  }
}

// Rolled 45 deg about x, the module balances on the bottom edge of U_b's base plate: two corners, on one
// line under the COM (margin 0): collinear, a verdict, not a crash.
TEST(RestOnFloor, BalancedOnABoxEdgeIsCollinear) {
  const Rested r = rest(assemblyFromYaml(single("[0.7853981633974483, 0, 0]")));
  EXPECT_EQ(r.res.status, FloorStatus::Collinear) << r.res.reason;
  EXPECT_FALSE(r.res.stable);
  ASSERT_EQ(r.res.contacts.size(), 2u);
  EXPECT_EQ(count(r.res, FloorFeature::BoxCorner, 1), 2);
  EXPECT_NEAR(r.res.margin, 0, 1e-12);
  EXPECT_NE(r.res.reason.find("one line"), std::string::npos) << r.res.reason;
}

// Upright at alpha = 45 deg, U_b's base plate's bottom back edge (y = z = -0.05 in U_b) is 0.05 (sin + cos)
// = 0.0707 below the axis, 1.9 cm below the wheels: with U_a's attitude kept, that edge alone touches (at
// y = 0 in the world frame of the module), and the COM at y = 0.0125 (1 - cos 45 deg) is beside it.
TEST(RestOnFloor, UprightAt45DegreesRestsOnThePlateEdge) {
  const Rested r = rest(assemblyFromYaml(single("[0, 0, 0]")), Eigen::VectorXd::Constant(1, M_PI / 4));
  EXPECT_EQ(r.res.status, FloorStatus::Collinear) << r.res.reason;
  ASSERT_EQ(r.res.contacts.size(), 2u);
  EXPECT_EQ(count(r.res, FloorFeature::BoxCorner, 1), 2);
  EXPECT_NEAR(r.res.T_world_base.translation().z(), 0.05 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(r.res.margin, -0.0125 * (1 - std::cos(M_PI / 4)), 1e-12);
}

// Degenerate module types built in code: one wheel point, two, nothing at all.
TEST(RestOnFloor, DegenerateSupportIsAVerdict) {
  auto spec = std::make_shared<ModuleSpec>(defaultModuleSpec());
  for (auto& f : spec->frames) f.boxes.clear();
  spec->wheels.contacts = {{"w", true, {0.01, 0.02, -0.052}}};
  Rested r = rest(assemblyFromYaml(single("[0, 0, 0]"), spec));
  EXPECT_EQ(r.res.status, FloorStatus::OnePoint);
  EXPECT_NEAR(r.res.margin, -std::hypot(0.01, 0.02), 1e-12);
  EXPECT_EQ(r.res.edge[0], 0);

  spec->wheels.contacts = {{"l", true, {-0.035, 0.025, -0.052}}, {"r", true, {0.035, 0.025, -0.052}}};
  r = rest(assemblyFromYaml(single("[0, 0, 0]"), spec));
  EXPECT_EQ(r.res.status, FloorStatus::Collinear);
  EXPECT_NEAR(r.res.margin, -0.025, 1e-12);

  spec->wheels.contacts.clear();
  r = rest(assemblyFromYaml(single("[0, 0, 0]"), spec));
  EXPECT_EQ(r.res.status, FloorStatus::NoGeometry);
  EXPECT_TRUE(r.res.contacts.empty());
  EXPECT_FALSE(r.res.reason.empty());
}

TEST(RestOnFloor, MisuseThrows) {
  const Assembly a = assemblyFromYaml(single("[0, 0, 0]"));
  const KinematicTree tree = buildKinematicTree(a);
  KinematicsData d(tree);
  EXPECT_THROW(restOnFloor(tree, d, Eigen::VectorXd::Zero(2)), std::invalid_argument);
  EXPECT_THROW(restOnFloor(tree, d, Eigen::VectorXd::Zero(1), {.contact_tolerance = -1}), std::invalid_argument);
  EXPECT_THROW(restOnFloor(tree, d, Eigen::VectorXd::Zero(1), {.margin_tolerance = NAN}), std::invalid_argument);
  Assembly far = a;
  far.T_world_base.translation().z() = INFINITY;
  const KinematicTree far_tree = buildKinematicTree(far);
  KinematicsData far_data(far_tree);
  EXPECT_THROW(restOnFloor(far_tree, far_data, Eigen::VectorXd::Zero(1)), std::invalid_argument);
}

// Two modules in a line, flat: m2 docked on m1's C0, straight ahead (+y), both upright on 8 wheels;
// COM at y = 0.05, support y in [-0.025, 0.125], x in +-0.035: margin 0.035.
TEST(RestOnFloor, TwoModuleSnakeFlat) {
  const Rested r = rest(assemblyFromYaml(
      "name: s2\nmodules: [m1, m2]\nbase: m1\nconnections:\n  - {active: m1, passive: m2, face: C2, orientation: 0}\n"));
  EXPECT_EQ(r.res.status, FloorStatus::Stable) << r.res.reason;
  EXPECT_EQ(r.res.contacts.size(), 8u);
  EXPECT_EQ(count(r.res, FloorFeature::Wheel), 8);
  EXPECT_NEAR(r.res.p_world_com.y(), 0.05, 1e-12);
  EXPECT_NEAR(r.res.margin, 0.035, 1e-12);
  EXPECT_EQ(r.res.hull.size(), 4u);
}

// A tower standing on m1's C2 side (base rolled +90 deg: module -y down, +y up): m2 on top of m1, m3 beside
// m2 at +x, m4 beyond m3. The support is m1's base plate, x in +-0.04; at alpha = 0 every module's COM is
// its centre, so the COM is at x = (0 + 0 + 0.1 + 0.2) / 4 = 0.075: it tips about the x = +0.04 edge,
// margin -0.035. Without m4: x = 0.1 / 3, stable with margin 0.04 - 0.1/3.
TEST(RestOnFloor, TowerWithAnArmTips) {
  const std::string head = "name: tower\nbase: m1\nbase_pose: {xyz: [0, 0, 0.05], rpy: [1.5707963267948966, 0, 0]}\n";
  const std::string conns =
      "connections:\n  - {active: m1, passive: m2, face: C2, orientation: 0}\n"
      "  - {active: m3, passive: m2, face: C3, orientation: 0}\n";
  const Rested three = rest(assemblyFromYaml(head + "modules: [m1, m2, m3]\n" + conns));
  EXPECT_EQ(three.res.status, FloorStatus::Stable) << three.res.reason;
  EXPECT_NEAR(three.res.p_world_com.x(), 0.1 / 3, 1e-12);
  EXPECT_NEAR(three.res.margin, 0.04 - 0.1 / 3, 1e-12);
  EXPECT_EQ(count(three.res, FloorFeature::BoxCorner, 1), 4);
  EXPECT_EQ(three.res.contacts.size(), 4u);

  const Rested four = rest(assemblyFromYaml(head + "modules: [m1, m2, m3, m4]\n" + conns +
                                            "  - {active: m4, passive: m3, face: C2, orientation: 0}\n"));
  EXPECT_EQ(four.res.status, FloorStatus::Tips) << four.res.reason;
  EXPECT_FALSE(four.res.stable);
  EXPECT_NEAR(four.res.p_world_com.x(), 0.075, 1e-12);
  EXPECT_NEAR(four.res.margin, -0.035, 1e-12);
  for (int i : four.res.edge) {
    ASSERT_GE(i, 0);
    const Eigen::Vector3d& p = four.res.contacts[static_cast<size_t>(i)].p_world;
    EXPECT_NEAR(p.x(), 0.04, 1e-12);
    EXPECT_NEAR(std::abs(p.y()), 0.05, 1e-12);
  }
  EXPECT_NE(four.res.edge[0], four.res.edge[1]);
  EXPECT_NE(four.res.reason.find("tips about"), std::string::npos) << four.res.reason;
}

// ---- invariants on seeded random trees -------------------------------------------------------------

// Every wheel point and box vertex of the assembly in the world, computed here from the frame poses and
// the module file (not through frameFloorFeatures).
std::vector<Eigen::Vector3d> allGeometry(const KinematicTree& tree, const KinematicsData& d) {
  const ModuleSpec& s = tree.spec();
  std::vector<Eigen::Vector3d> out;
  for (int m = 0; m < tree.assembly->size(); ++m)
    for (int f = 0; f < 2; ++f) {
      const Eigen::Isometry3d& T = d.T_world_frame[m][f];
      if (s.wheels.frame == f)
        for (const WheelContact& w : s.wheels.contacts) out.push_back(T * w.point);
      for (const Box& b : s.frames[f].boxes)
        for (double sz : {-0.5, 0.5})  // x fastest: corner bit 0 is the x side (FloorContact::index)
          for (double sy : {-0.5, 0.5})
            for (double sx : {-0.5, 0.5})
              out.push_back(T * (b.center + Eigen::Vector3d(sx, sy, sz).cwiseProduct(b.size)));
    }
  return out;
}

// Independent COM: mass-weighted frame COMs from the module file.
Eigen::Vector3d comOf(const KinematicTree& tree, const KinematicsData& d) {
  const ModuleSpec& s = tree.spec();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double mass = 0;
  for (int m = 0; m < tree.assembly->size(); ++m)
    for (int f = 0; f < 2; ++f) {
      sum += s.frames[f].mass * (d.T_world_frame[m][f] * s.frames[f].com);
      mass += s.frames[f].mass;
    }
  return sum / mass;
}

double segDist(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - p).norm();
}

// Brute force: an ordered pair (i, j) supports the polygon when no point lies right of the line i -> j.
// Inside: min over supporting lines of the distance; outside: minus the min over supporting segments.
// Returns nullopt for a support without area (every point within 1e-9 of one line).
std::optional<double> bruteMargin(const std::vector<Eigen::Vector2d>& p, const Eigen::Vector2d& c) {
  auto cr = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); };
  bool area = false, inside = true;
  double min_line = 1e300, min_seg = 1e300;
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = 0; j < p.size(); ++j) {
      const Eigen::Vector2d e = p[j] - p[i];
      if (e.norm() <= 1e-9) continue;
      bool supports = true, strict = false;
      for (const auto& k : p) {
        const double d = cr(e, k - p[i]) / e.norm();
        supports = supports && d >= -1e-9;
        strict = strict || d > 1e-9;
      }
      if (!supports || !strict) continue;
      area = true;
      const double d = cr(e, c - p[i]) / e.norm();
      inside = inside && d >= 0;
      min_line = std::min(min_line, d);
      min_seg = std::min(min_seg, segDist(p[i], p[j], c));
    }
  if (!area) return std::nullopt;
  return inside ? min_line : -min_seg;
}

// The 24 rotations of the cube (entries 0, +-1, det +1).
std::vector<Eigen::Matrix3d> latticeRotations() {
  std::vector<Eigen::Matrix3d> out;
  int perm[3] = {0, 1, 2};
  do {
    for (int s = 0; s < 8; ++s) {
      Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
      for (int r = 0; r < 3; ++r) R(r, perm[r]) = (s >> r & 1) ? -1 : 1;
      if (R.determinant() > 0) out.push_back(R);
    }
  } while (std::next_permutation(perm, perm + 3));
  return out;
}

TEST(RestOnFloorProperty, RandomTreesAgainstBruteForce) {
  const auto rots = latticeRotations();
  ASSERT_EQ(rots.size(), 24u);
  int stable = 0, tips = 0, degenerate = 0, many = 0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937_64 rng(seed * 7919);
    Assembly a = randomTreeAssembly({.modules = 1 + static_cast<int>(seed % 8), .seed = seed});
    // A third: lattice attitude, zero angles (flat faces, many contacts); a third: lattice attitude, random
    // angles; a third: any attitude, random angles.
    const int kind = static_cast<int>(seed % 3);
    std::uniform_real_distribution<double> u(-1, 1);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    if (kind < 2) {
      T.linear() = rots[rng() % 24];
    } else {
      T.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    }
    T.translation() = Eigen::Vector3d(u(rng), u(rng), 1 + u(rng));
    a.T_world_base = T;
    Eigen::VectorXd alpha = Eigen::VectorXd::Zero(a.size());
    if (kind > 0)
      for (int i = 0; i < a.size(); ++i) alpha(i) = u(rng) * M_PI / 2;

    KinematicsData d(buildKinematicTree(a));
    const Rested r = rest(a, alpha, &d);
    const RestOnFloorRequest req_defaults;

    // Resting: the lowest geometry is at z = 0, nothing below; the contact set is exactly what lies within
    // the tolerance, in the same order.
    const auto geo = allGeometry(r.tree, d);
    double z_min = 1e300;
    for (const auto& g : geo) z_min = std::min(z_min, g.z());
    EXPECT_NEAR(z_min, 0, 1e-12);
    std::vector<Eigen::Vector3d> expected;
    for (const auto& g : geo)
      if (g.z() <= req_defaults.contact_tolerance) expected.push_back(g);
    ASSERT_EQ(r.res.contacts.size(), expected.size());
    for (size_t i = 0; i < expected.size(); ++i) EXPECT_LT((r.res.contacts[i].p_world - expected[i]).norm(), 1e-12);
    EXPECT_LT((r.res.p_world_com - comOf(r.tree, d)).norm(), 1e-12);
    EXPECT_NEAR(r.res.T_world_base.translation().z(), T.translation().z() - r.res.drop, 1e-12);

    // Margin against the brute force.
    std::vector<Eigen::Vector2d> p;
    for (const auto& c : r.res.contacts) p.push_back(c.p_world.head<2>());
    const Eigen::Vector2d com = r.res.p_world_com.head<2>();
    const auto brute = bruteMargin(p, com);
    if (brute) {
      EXPECT_NEAR(r.res.margin, *brute, 1e-9);
      EXPECT_EQ(r.res.stable, r.res.margin > 1e-9);
      EXPECT_TRUE(r.res.status == FloorStatus::Stable || r.res.status == FloorStatus::Tips) << toString(r.res.status);
      EXPECT_GE(r.res.hull.size(), 3u);
      if (r.res.stable) {
        ++stable;
      } else {
        ++tips;
      }
      many += r.res.contacts.size() >= 8;
      // The reported edge is a hull edge at |margin| from the COM projection (line distance inside,
      // segment distance outside).
      const Eigen::Vector2d ea = p[r.res.edge[0]], eb = p[r.res.edge[1]];
      const double dl = ((eb - ea).x() * (com - ea).y() - (eb - ea).y() * (com - ea).x()) / (eb - ea).norm();
      EXPECT_NEAR(r.res.margin >= 0 ? dl : -segDist(ea, eb, com), r.res.margin, 1e-9);
    } else {
      ++degenerate;
      EXPECT_TRUE(r.res.status == FloorStatus::OnePoint || r.res.status == FloorStatus::Collinear)
          << toString(r.res.status);
      EXPECT_FALSE(r.res.stable);
      EXPECT_LE(r.res.margin, 0);
    }

    // Yawing and translating the file's base pose moves the contacts with it and changes no verdict.
    const double yaw = u(rng) * M_PI;
    Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
    M.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    M.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    Assembly moved = a;
    moved.T_world_base = M * T;
    const Rested r2 = rest(moved, alpha);
    EXPECT_EQ(r2.res.status, r.res.status);
    EXPECT_NEAR(r2.res.margin, r.res.margin, 1e-9);
    ASSERT_EQ(r2.res.contacts.size(), r.res.contacts.size());
    Eigen::Isometry3d Mxy = M;
    Mxy.translation().z() = 0;
    for (size_t i = 0; i < r.res.contacts.size(); ++i) {
      EXPECT_EQ(r2.res.contacts[i].module, r.res.contacts[i].module);
      EXPECT_EQ(r2.res.contacts[i].frame, r.res.contacts[i].frame);
      EXPECT_EQ(r2.res.contacts[i].index, r.res.contacts[i].index);
      EXPECT_LT((r2.res.contacts[i].p_world - Mxy * r.res.contacts[i].p_world).norm(), 1e-9);
    }
    // The same support polygon (as points: of coincident contacts, either may be the vertex).
    ASSERT_EQ(r2.res.hull.size(), r.res.hull.size());
    for (int i : r2.res.hull) {
      bool found = false;
      for (int j : r.res.hull)
        found = found || (r2.res.contacts[i].p_world - Mxy * r.res.contacts[j].p_world).norm() < 1e-9;
      EXPECT_TRUE(found) << "hull vertex " << i << " of the moved assembly";
    }
  }
  // The sample covers every verdict.
  std::cout << "stable " << stable << ", tips " << tips << ", degenerate " << degenerate << ", >= 8 contacts "
            << many << "\n";
  EXPECT_GT(stable, 20);
  EXPECT_GT(tips, 20);
  EXPECT_GT(degenerate, 20);
  EXPECT_GT(many, 20);
}


// ---- settling (RestOnFloorRequest::max_settle_tilt) -------------------------------------------------

RestOnFloorRequest settling(double max_tilt) {
  RestOnFloorRequest r;
  r.max_settle_tilt = max_tilt;
  return r;
}

// Balanced exactly on a box edge, the COM over the edge: no way down, so it stays as it is (a verdict).
TEST(RestOnFloorSettle, BalancedOnAnEdgeHasNoWayDown) {
  const Assembly a = assemblyFromYaml(single("[0.7853981633974483, 0, 0]"));
  const KinematicTree tree = buildKinematicTree(a);
  KinematicsData d(tree);
  const RestOnFloorResult r = restOnFloor(tree, d, Eigen::VectorXd::Zero(1), settling(M_PI / 2));
  EXPECT_EQ(r.status, FloorStatus::Collinear) << r.reason;
  EXPECT_EQ(r.tilt, 0);
}

// Upright at alpha = 45 deg the plate edge alone touches (UprightAt45DegreesRestsOnThePlateEdge) and the COM
// is beside it: the module rocks about that edge, the way the COM goes down, until U_a's block comes down on
// its own bottom edge. Both edges lie 0.05 sqrt(2) from the joint axis, so it stops where the fold is shared
// evenly: a turn of 45 / 2 deg, standing on two edges (2 corners of each frame).
TEST(RestOnFloorSettle, UprightAt45DegreesRocksOntoBothEdges) {
  const Assembly a = assemblyFromYaml(single("[0, 0, 0]"));
  const KinematicTree tree = buildKinematicTree(a);
  KinematicsData d(tree);
  const RestOnFloorResult r = restOnFloor(tree, d, Eigen::VectorXd::Constant(1, M_PI / 4), settling(M_PI / 4));
  ASSERT_TRUE(r.stable) << r.reason;
  EXPECT_NEAR(r.tilt, M_PI / 8, 1e-9);
  EXPECT_EQ(count(r, FloorFeature::BoxCorner, 0), 2);
  EXPECT_EQ(count(r, FloorFeature::BoxCorner, 1), 2);
  EXPECT_EQ(r.contacts.size(), 4u);
  // Off (max_settle_tilt = 0) and too small a budget: the drop alone, as before.
  KinematicsData d0(tree);
  EXPECT_EQ(restOnFloor(tree, d0, Eigen::VectorXd::Constant(1, M_PI / 4)).status, FloorStatus::Collinear);
  EXPECT_EQ(restOnFloor(tree, d0, Eigen::VectorXd::Constant(1, M_PI / 4), settling(r.tilt * 0.99)).status,
            FloorStatus::Collinear);
}

TEST(RestOnFloorSettle, MisuseThrows) {
  const Assembly a = assemblyFromYaml(single("[0, 0, 0]"));
  const KinematicTree tree = buildKinematicTree(a);
  KinematicsData d(tree);
  for (double bad : {-0.1, std::nan(""), std::numeric_limits<double>::infinity()})
    EXPECT_THROW(restOnFloor(tree, d, Eigen::VectorXd::Zero(1), settling(bad)), std::invalid_argument) << bad;
}

// Seeded random trees in random attitudes and angles, settled with a budget of 90 deg: what stands after the
// drop is left alone; what settles moved rigidly (every wheel point and box vertex by one rigid motion),
// keeps everything at or above the floor, and an independent rest from the settled base pose without
// settling finds it resting there (no drop) with the same verdict and margin, checked by the brute force.
TEST(RestOnFloorSettle, RandomTreesRockRigidlyOntoASupport) {
  int settled = 0, stood = 0, unchanged = 0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    std::mt19937_64 rng(seed * 104729);
    Assembly a = randomTreeAssembly({.modules = 1 + static_cast<int>(seed % 6), .seed = seed});
    std::uniform_real_distribution<double> u(-1, 1);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    if (seed % 2) T.linear() = latticeRotations()[rng() % 24];
    T.translation() = Eigen::Vector3d(u(rng), u(rng), 1 + u(rng));
    a.T_world_base = T;
    Eigen::VectorXd alpha(a.size());
    for (int i = 0; i < a.size(); ++i) alpha(i) = u(rng) * M_PI / 2;
    std::ostringstream where;
    where << "seed " << seed << ", alpha " << alpha.transpose();
    SCOPED_TRACE(where.str());

    const KinematicTree tree = buildKinematicTree(a);
    KinematicsData d0(tree), d1(tree);
    const RestOnFloorResult r0 = restOnFloor(tree, d0, alpha);
    const RestOnFloorResult r1 = restOnFloor(tree, d1, alpha, settling(M_PI / 2));
    EXPECT_LE(r1.tilt, M_PI / 2 + 1e-12);
    if (r0.stable) {
      ++unchanged;
      EXPECT_EQ(r1.tilt, 0);
      EXPECT_LT((r1.T_world_base.matrix() - r0.T_world_base.matrix()).norm(), 1e-12);
      continue;
    }
    if (r1.tilt == 0) continue;
    ++settled;
    stood += r1.stable;
    // One rigid motion takes the dropped geometry to the settled geometry.
    const Eigen::Isometry3d M = r1.T_world_base * r0.T_world_base.inverse();
    const auto g0 = allGeometry(tree, d0), g1 = allGeometry(tree, d1);
    ASSERT_EQ(g0.size(), g1.size());
    double z_min = 1e300;
    for (size_t i = 0; i < g0.size(); ++i) {
      EXPECT_LT((M * g0[i] - g1[i]).norm(), 1e-9);
      z_min = std::min(z_min, g1[i].z());
    }
    EXPECT_NEAR(z_min, 0, 1e-12);
    // The turns compose to at most their sum (the geodesic distance on SO(3) obeys the triangle inequality).
    EXPECT_LE(Eigen::AngleAxisd(M.linear()).angle(), r1.tilt + 1e-9);
    // Rested anew from there without settling: already resting, same verdict.
    Assembly there = a;
    there.T_world_base = r1.T_world_base;
    const KinematicTree tree2 = buildKinematicTree(there);
    KinematicsData d2(tree2);
    const RestOnFloorResult r2 = restOnFloor(tree2, d2, alpha);
    EXPECT_NEAR(r2.drop, 0, 1e-9);
    EXPECT_EQ(r2.stable, r1.stable);
    EXPECT_NEAR(r2.margin, r1.margin, 1e-9);
    if (r1.stable) {
      std::vector<Eigen::Vector2d> p;
      for (const auto& c : r1.contacts) p.push_back(c.p_world.head<2>());
      const auto brute = bruteMargin(p, r1.p_world_com.head<2>());
      ASSERT_TRUE(brute.has_value());
      EXPECT_NEAR(r1.margin, *brute, 1e-9);
      EXPECT_GT(*brute, 0);
    }
  }
  std::cout << "settling: " << unchanged << " stood after the drop, " << settled << " settled (" << stood
            << " onto a support)\n";
  EXPECT_GT(unchanged, 10);
  EXPECT_GT(settled, 50);
  EXPECT_GT(stood, 30);
}

}  // namespace
}  // namespace m2r
