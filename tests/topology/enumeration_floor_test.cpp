// The floor and motion load cases of the enumeration (docs/enumeration.md §5.2-§5.4) against contact statics
// called directly: the floor screen against the LP on every attitude of every configuration for n <= 5 and
// on seeded shards of n = 6, 7; the counts against a brute force over every description (every member of
// every class, every base and symmetry); rings; the motion case; the required-torque records and their
// histogram; the linear scaling of the required rating with the module mass and edge.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "enumeration_test_util.hpp"
#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/topology/enumeration.hpp"

namespace m2r {
namespace {

using test::builtinSpec;

// The verdicts `m2r enumerate` wires in (apps/m2r/cmd_enumerate.cpp), rebuilt here from the dynamics API.
FloorVerdict floorStatics(const KinematicTree& tree) {
  const dynamics::Model model = dynamics::buildModel(tree);
  dynamics::ContactStaticsData data(model);
  dynamics::ContactStaticsRequest r;
  r.gravity = test::kGravity;
  const auto res = dynamics::contactStatics(model, data, Eigen::VectorXd::Zero(model.nq), r);
  return {res.stable, res.load_ratio};
}

// The standard motion of docs/enumeration.md §5.3.
dynamics::JointTrajectory standardMotion(int joints) {
  dynamics::SinusoidTrajectory traj;
  traj.A = Eigen::VectorXd::Constant(joints, 0.02);
  traj.B = Eigen::VectorXd::Constant(joints, 0.25);
  traj.t_end = 8;
  traj.dt = 0.5;
  return dynamics::sample(traj);
}

FloorVerdict floorMotion(const KinematicTree& tree) {
  const dynamics::Model model = dynamics::buildModel(tree);
  dynamics::ContactStaticsData data(model);
  dynamics::ContactStaticsRequest r;
  r.gravity = test::kGravity;
  const auto res = dynamics::checkTrajectoryOnFloor(model, data, standardMotion(model.nq), true, r);
  return {std::all_of(res.stable.begin(), res.stable.end(), [](bool b) { return b; }), res.worst_load_ratio};
}

EnumerationRequest floorRequest(int n, LoadCase lc = LoadCase::Floor) {
  EnumerationRequest req;
  req.modules = n;
  req.level = EnumerationLevel::Feasible;
  req.load_case = lc;
  if (lc == LoadCase::Motion) {
    req.floor_verdict = [](const KinematicTree& t, std::shared_ptr<void>&) { return floorMotion(t); };
  } else {
    req.floor_verdict = [](const KinematicTree& t, std::shared_ptr<void>&) { return floorStatics(t); };
  }
  req.gravity = test::kGravity;
  return req;
}

// ---- brute force: every description, every base and symmetry element, contact statics called directly

struct Placement {
  Eigen::Isometry3d T_world_root;  // the attitude (translation irrelevant: the assembly is rested)
  int base, h;
};

// Every placement of a configuration whose module poses (root frame) are `T`: module b upright in its own
// frame (+z up: its wheels down), no module below b's level. (The other descriptions of b by its symmetries
// are other members of the class, which the brute force visits anyway.)
std::vector<Placement> placements(const ModuleSymmetryGroup&, const std::vector<Eigen::Isometry3d>& T, double edge) {
  std::vector<Placement> out;
  for (size_t b = 0; b < T.size(); ++b)
    for (int h = 0; h < 1; ++h) {
      const Eigen::Matrix3d R = T[b].linear();
      const Eigen::Vector3d up = R.col(2);
      bool above = true;
      for (const auto& Tj : T) above = above && (Tj.translation() - T[b].translation()).dot(up) >= -1e-9 * edge;
      if (!above) continue;
      Eigen::Isometry3d W = Eigen::Isometry3d::Identity();
      W.linear() = R.transpose();
      out.push_back({W, static_cast<int>(b), h});
    }
  return out;
}

// The smallest s* over stable placements (+inf when none is stable).
double bestLoadRatio(const std::shared_ptr<const ModuleSpec>& spec, const ModuleSymmetryGroup& group, const TreeDescription& t,
                     const RingDescription* ring, FloorVerdict (*verdict)(const KinematicTree&)) {
  double best = std::numeric_limits<double>::infinity();
  for (const Placement& p : placements(group, test::placements(*spec, t), spec->edge)) {
    const Assembly a = ring ? ringAssembly(spec, *ring, p.T_world_root, "brute") : treeAssembly(spec, t, 0, p.T_world_root, "brute");
    const FloorVerdict v = verdict(buildKinematicTree(std::make_shared<const Assembly>(a)));
    if (v.stable) best = std::min(best, v.load_ratio);
  }
  return best;
}

struct Brute {
  std::uint64_t feasible = 0;
  std::map<Code, double> best;  // canonical code -> smallest s* over every member and placement
};

// Classes of collision-free descriptions of n modules; a sample of `max_classes` (seeded) when positive.
Brute bruteForce(int n, FloorVerdict (*verdict)(const KinematicTree&), int max_classes = 0, unsigned seed = 0) {
  const auto spec = builtinSpec();
  const ModuleSymmetryGroup group = deriveModuleSymmetry(*spec);
  CanonicalForm canon(*spec, group);
  std::map<Code, std::vector<const TreeDescription*>> classes;
  for (const TreeDescription& t : test::naiveDescriptions(*spec, n))
    if (test::distinctCells(*spec, t)) classes[canon.canonicalCode(t)].push_back(&t);
  std::vector<Code> keys;
  for (const auto& [k, v] : classes) keys.push_back(k);
  if (max_classes > 0 && static_cast<int>(keys.size()) > max_classes) {
    std::mt19937 rng(seed);
    std::shuffle(keys.begin(), keys.end(), rng);
    keys.resize(static_cast<size_t>(max_classes));
  }
  Brute out;
  for (const Code& k : keys) {
    double best = std::numeric_limits<double>::infinity();
    for (const TreeDescription* t : classes[k]) best = std::min(best, bestLoadRatio(spec, group, *t, nullptr, verdict));
    out.best[k] = best;
    if (best <= 1.0) ++out.feasible;
  }
  return out;
}

// ---- the screen against the LP

TEST(EnumerationFloor, TheScreenAgreesWithTheLpOnEveryAttitudeUpToFiveModules) {
  for (int n = 1; n <= 5; ++n) {
    EnumerationRequest req = floorRequest(n);
    req.required_torque = true;
    const ShardResult fast = enumerate(Enumerator(builtinSpec(), req));
    req.verify_floor_screen = true;
    const ShardResult all = enumerate(Enumerator(builtinSpec(), req));
    EXPECT_EQ(all.screen_mismatches, 0u) << "n = " << n;
    EXPECT_EQ(all.lp_calls, all.attitudes) << "n = " << n;
    EXPECT_EQ(fast.counts, all.counts) << "n = " << n;
    EXPECT_EQ(fast.stats.required_mNm, all.stats.required_mNm) << "n = " << n;
    ASSERT_EQ(fast.required.size(), all.required.size());
    for (size_t i = 0; i < fast.required.size(); ++i) {
      EXPECT_EQ(fast.required[i].slots, all.required[i].slots);
      EXPECT_EQ(fast.required[i].stable, all.required[i].stable) << fast.required[i].slots;
      if (std::isfinite(all.required[i].load_ratio))
        EXPECT_NEAR(fast.required[i].load_ratio, all.required[i].load_ratio, 1e-7) << fast.required[i].slots;
      else
        EXPECT_FALSE(std::isfinite(fast.required[i].load_ratio)) << fast.required[i].slots;
    }
    // The screen's bookkeeping adds up; it saves LP calls.
    EXPECT_EQ(fast.attitudes, fast.lp_calls + fast.screened_unstable + fast.screened_exact + fast.screened_bound) << "n = " << n;
    if (n >= 3) {
      EXPECT_LT(fast.lp_calls, fast.attitudes) << "n = " << n;
    }
    // The count-only mode decides the same configurations.
    EnumerationRequest dec = floorRequest(n);
    dec.exact_load_ratio = false;
    const ShardResult d = enumerate(Enumerator(builtinSpec(), dec));
    EXPECT_EQ(d.counts, fast.counts) << "n = " << n;
    EXPECT_LE(d.lp_calls, fast.lp_calls) << "n = " << n;
  }
}

TEST(EnumerationFloor, TheScreenAgreesWithTheLpOnSeededShardsOfSixAndSeven) {
  const unsigned seed = 20261216;
  std::mt19937 rng(seed);
  for (int n : {6, 7}) {
    for (bool exact : {true, false}) {
      EnumerationRequest req = floorRequest(n);
      req.exact_load_ratio = exact;
      req.verify_floor_screen = true;
      const Enumerator e(builtinSpec(), req);
      std::uniform_int_distribution<int> pick(0, e.numShards() - 1);
      std::uint64_t attitudes = 0;
      for (int k = 0; k < (n == 6 ? 40 : 12); ++k) {
        const int s = pick(rng);
        const ShardResult r = e.runShard(s);
        EXPECT_EQ(r.screen_mismatches, 0u) << "n = " << n << ", shard " << s << ", seed " << seed;
        attitudes += r.attitudes;
      }
      EXPECT_GT(attitudes, 100u) << "n = " << n << ": the sample is too small to mean anything (seed " << seed << ")";
    }
  }
}

// ---- counts against the brute force

TEST(EnumerationFloor, CountsMatchABruteForceOverEveryDescription) {
  for (int n = 1; n <= 5; ++n) {
    const Brute b = bruteForce(n, floorStatics);
    EnumerationRequest req = floorRequest(n);
    req.required_torque = true;
    const ShardResult r = enumerate(Enumerator(builtinSpec(), req));
    EXPECT_EQ(r.counts.feasible, b.feasible) << "n = " << n;
    const auto spec = builtinSpec();
    CanonicalForm canon(*spec, deriveModuleSymmetry(*spec));
    size_t trees = 0;
    for (const RequiredTorque& q : r.required) {
      if (q.ring) continue;
      ++trees;
      const Code k = canon.canonicalCode(parseSlotString(*spec, q.slots));
      ASSERT_TRUE(b.best.count(k)) << q.slots;
      const double want = b.best.at(k);
      if (std::isfinite(want)) {
        EXPECT_NEAR(q.load_ratio, want, 1e-7) << q.slots;
      } else {
        EXPECT_FALSE(std::isfinite(q.load_ratio)) << q.slots;
      }
    }
    EXPECT_EQ(trees, b.best.size()) << "n = " << n;
  }
}

TEST(EnumerationFloor, RingsAreJudgedOnTheFloorLikeABruteForce) {
  const auto spec = builtinSpec();
  const ModuleSymmetryGroup group = deriveModuleSymmetry(*spec);
  for (int n : {4, 5}) {
    // The rings themselves (level non_isomorphic lists them), judged by contact statics directly.
    EnumerationRequest list;
    list.modules = n;
    list.level = EnumerationLevel::NonIsomorphic;
    list.list = true;
    std::uint64_t feasible = 0, rings = 0;
    for (const FoundAssembly& f : enumerate(Enumerator(spec, list)).found) {
      if (f.kind != FoundAssembly::Kind::Ring) continue;
      ++rings;
      // Module placements from the ring's own kinematics at zero angles.
      const KinematicTree kt = buildKinematicTree(f.assembly);
      KinematicsData data(kt);
      forwardKinematics(kt, data, Eigen::VectorXd::Zero(n));
      std::vector<Eigen::Isometry3d> T;
      for (int m = 0; m < n; ++m) T.push_back(f.assembly.T_world_base.inverse() * data.T_world_frame[static_cast<size_t>(m)][0]);
      double best = std::numeric_limits<double>::infinity();
      for (const Placement& p : placements(group, T, spec->edge)) {
        Assembly a = f.assembly;
        a.T_world_base = p.T_world_root * T[static_cast<size_t>(a.base)];
        const FloorVerdict v = floorStatics(buildKinematicTree(std::make_shared<const Assembly>(a)));
        if (v.stable) best = std::min(best, v.load_ratio);
      }
      if (best <= 1.0) ++feasible;
    }
    const ShardResult r = enumerate(Enumerator(spec, floorRequest(n)));
    EXPECT_EQ(r.counts.rings, rings);
    EXPECT_EQ(r.counts.feasible_rings, feasible) << "n = " << n;
    EXPECT_GT(rings, 0u);
  }
}

// The motion case judges one member per class: the floor case's (docs/enumeration.md §5.2: for M²rBot
// every module whose U_a z axis points down is re-described by the half turn, so that its wheels are down; a
// module re-described runs its sinusoid about the reversed axis, so members differ in motion). Rebuilt here
// from the representative's own placements, for every base and symmetry element.
Brute bruteMotion(int n) {
  const auto spec = builtinSpec();
  const ModuleSymmetryGroup group = deriveModuleSymmetry(*spec);
  EXPECT_EQ(group.order(), 2);
  const int flip = latticeRotations()[group.elements[0].rotation] == Eigen::Matrix3i::Identity() ? 1 : 0;
  CanonicalForm canon(*spec, group);
  Brute out;
  for (const TreeDescription& t : test::naiveDescriptions(*spec, n)) {
    if (!test::distinctCells(*spec, t) || canon.canonicalCode(t) != plainCode(*spec, t)) continue;
    const std::vector<Eigen::Isometry3d> T = test::placements(*spec, t);
    double best = std::numeric_limits<double>::infinity();
    for (int b = 0; b < n; ++b)
      for (int h = 0; h < 2; ++h) {
        const Eigen::Matrix3d Rb = T[b].linear() * latticeRotations()[group.elements[h].rotation].cast<double>();
        const Eigen::Vector3d up = Rb.col(2);
        bool above = true;
        for (const auto& Tj : T) above = above && (Tj.translation() - T[b].translation()).dot(up) >= -1e-9;
        if (!above) continue;
        std::vector<int> g(static_cast<size_t>(n), 1 - flip);
        for (int j = 0; j < n; ++j) g[j] = T[j].linear().col(2).dot(up) < -0.5 ? flip : 1 - flip;
        g[b] = h;
        Assembly a;
        a.spec = spec;
        for (int i = 0; i < n; ++i) a.ids.push_back("m" + std::to_string(i + 1));
        a.base = 0;
        a.T_world_base = Eigen::Isometry3d::Identity();
        a.T_world_base.linear() = Rb.transpose() * latticeRotations()[group.elements[g[0]].rotation].cast<double>();
        for (const LabelledDock& d : applySymmetries(group, docksOf(t), g)) a.connections.push_back(connectionOf(d));
        finalizeAssembly(a);
        const FloorVerdict v = floorMotion(buildKinematicTree(std::make_shared<const Assembly>(a)));
        if (v.stable) best = std::min(best, v.load_ratio);
      }
    out.best[plainCode(*spec, t)] = best;
    if (best <= 1.0) ++out.feasible;
  }
  return out;
}

TEST(EnumerationFloor, MotionCountsMatchABruteForce) {
  std::uint64_t feasible = 0;
  for (int n = 1; n <= 4; ++n) {
    const Brute b = bruteMotion(n);
    EnumerationRequest req = floorRequest(n, LoadCase::Motion);
    req.required_torque = true;
    const ShardResult r = enumerate(Enumerator(builtinSpec(), req));
    EXPECT_EQ(r.counts.feasible, b.feasible) << "n = " << n;
    EXPECT_EQ(r.counts.feasible_rings, 0u);
    const auto spec = builtinSpec();
    CanonicalForm canon(*spec, deriveModuleSymmetry(*spec));
    for (const RequiredTorque& q : r.required) {
      const double want = b.best.at(canon.canonicalCode(parseSlotString(*spec, q.slots)));
      if (std::isfinite(want)) {
        EXPECT_NEAR(q.load_ratio, want, 1e-7) << q.slots;
      } else {
        EXPECT_FALSE(std::isfinite(q.load_ratio)) << q.slots;
      }
    }
    feasible += r.counts.feasible;
  }
  EXPECT_GT(feasible, 0u) << "the standard motion holds nothing: the comparison means little";
}

// ---- records, histogram, scaling

TEST(EnumerationFloor, RecordsAndHistogramAgreeWithTheCounts) {
  for (LoadCase lc : {LoadCase::Floor, LoadCase::Cantilever}) {
    EnumerationRequest req = floorRequest(5, lc);
    req.static_torques = test::bruteStaticTorques;
    req.required_torque = true;
    const ShardResult r = enumerate(Enumerator(builtinSpec(), req));
    const std::uint64_t judged = r.counts.non_isomorphic + (lc == LoadCase::Floor ? r.counts.rings : 0);
    EXPECT_EQ(r.required.size(), judged);
    std::uint64_t within = 0, hist = 0, total = 0;
    for (const RequiredTorque& q : r.required) within += q.load_ratio * q.rating <= 1.5 ? 1 : 0;
    for (const auto& [bin, count] : r.stats.required_mNm) {
      total += count;
      if (bin >= 0 && bin <= 1500) hist += count;
    }
    const std::uint64_t feasible = r.counts.feasible + r.counts.feasible_rings;
    EXPECT_EQ(within, feasible) << loadCaseName(lc);
    EXPECT_EQ(hist, feasible) << loadCaseName(lc);
    EXPECT_EQ(total, judged) << loadCaseName(lc);
  }
}

// Statics: tau is linear in m g at fixed geometry (contacts and the friction cones unchanged), and linear in
// the lengths at fixed mass. Every record's s* must scale exactly so.
ModuleSpec scaled(double mass_factor, double length_factor) {
  ModuleSpec s = defaultModuleSpec();
  s.edge *= length_factor;
  for (FrameSpec& f : s.frames) {
    f.mass *= mass_factor;
    f.com *= length_factor;
    f.inertia *= mass_factor * length_factor * length_factor;
    for (Box& b : f.boxes) {
      b.center *= length_factor;
      b.size *= length_factor;
    }
  }
  s.joint.point *= length_factor;
  for (FaceSpec& f : s.faces) f.T_frame_face.translation() *= length_factor;
  s.wheels.radius *= length_factor;
  s.wheels.track *= length_factor;
  for (auto& c : s.wheels.contacts) c.point *= length_factor;
  s.collision_margin *= length_factor;
  return s;
}

TEST(EnumerationFloor, RequiredRatingScalesLinearlyWithMassAndEdge) {
  for (LoadCase lc : {LoadCase::Floor, LoadCase::Cantilever}) {
    EnumerationRequest req = floorRequest(4, lc);
    req.static_torques = test::bruteStaticTorques;
    req.required_torque = true;
    const ShardResult base = enumerate(Enumerator(builtinSpec(), req));
    for (const auto& [mf, lf] : {std::pair{2.0, 1.0}, std::pair{1.0, 2.0}, std::pair{0.5, 3.0}}) {
      const ShardResult r = enumerate(Enumerator(std::make_shared<const ModuleSpec>(scaled(mf, lf)), req));
      ASSERT_EQ(r.required.size(), base.required.size());
      for (size_t i = 0; i < r.required.size(); ++i) {
        const RequiredTorque &a = base.required[i], &b = r.required[i];
        EXPECT_EQ(a.slots, b.slots);
        EXPECT_EQ(a.stable, b.stable) << a.slots;
        if (!std::isfinite(a.load_ratio)) {
          EXPECT_FALSE(std::isfinite(b.load_ratio)) << a.slots;
          continue;
        }
        EXPECT_NEAR(b.load_ratio, a.load_ratio * mf * lf, 1e-7 * std::max(1.0, a.load_ratio * mf * lf))
            << loadCaseName(lc) << " " << a.slots << " mass x" << mf << " edge x" << lf;
      }
    }
  }
}

TEST(EnumerationFloor, RequestsWithoutTheirFunctionAreRefused) {
  EnumerationRequest req = floorRequest(3);
  req.floor_verdict = nullptr;
  EXPECT_THROW(Enumerator(builtinSpec(), req), std::invalid_argument);
  req = floorRequest(3);
  req.exact_load_ratio = false;
  req.required_torque = true;
  EXPECT_THROW(Enumerator(builtinSpec(), req), std::invalid_argument);
  EXPECT_THROW(parseLoadCase("ceiling"), InputError);
  EXPECT_EQ(parseLoadCase("motion"), LoadCase::Motion);
}

}  // namespace
}  // namespace m2r
