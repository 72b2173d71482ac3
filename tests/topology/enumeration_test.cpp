// Enumeration: the generator against the closed form, the lattice pruning against an independent
// placement and against full FCL, representatives against brute-force isomorphism classes, feasibility
// against a brute-force static torque, and the invariance of every count under sharding and threads.
#include "m2r/topology/enumeration.hpp"

#include <gtest/gtest.h>

#include <sched.h>

#include <limits>
#include <map>
#include <random>
#include <set>

#include "enumeration_test_util.hpp"
#include "m2r/topology/collision.hpp"
#include "m2r/topology/cpus.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/symmetry.hpp"

namespace m2r {
namespace {

using test::builtinSpec;

std::vector<int> allShards(const Enumerator& e) {
  std::vector<int> all;
  for (int i = 0; i < e.numShards(); ++i) all.push_back(i);
  return all;
}

EnumerationCounts runAll(const EnumerationRequest& req, int threads = 1, ShardResult* out = nullptr) {
  Enumerator e(builtinSpec(), req);
  RunOptions opt;
  opt.threads = threads;
  ShardResult total = enumerate(e, opt);
  EXPECT_EQ(total.status, RunStatus::Complete);
  if (out) *out = total;
  return total.counts;
}

// Number of p-ary plane trees by the recurrence t(n) = sum over (n-1) split into p subtrees, an oracle for
// the closed form's binomial.
std::uint64_t planeTrees(int n, int p) {
  std::vector<std::uint64_t> t(static_cast<size_t>(n) + 1, 0);
  t[0] = 1;
  for (int k = 1; k <= n; ++k) {
    // forests of p trees with k-1 nodes in total
    std::vector<std::uint64_t> f(static_cast<size_t>(k), 0);
    f[0] = 1;
    for (int i = 0; i < p; ++i) {
      std::vector<std::uint64_t> g(static_cast<size_t>(k), 0);
      for (int a = 0; a < k; ++a)
        for (int b = 0; a + b < k; ++b) g[a + b] += f[a] * t[b];
      f = g;
    }
    t[k] = f[k - 1];
  }
  return t[n];
}

TEST(Enumeration, ClosedFormMatchesThePlaneTreeRecurrence) {
  for (int n = 1; n <= 12; ++n) {
    std::uint64_t pow4 = 1;
    for (int i = 1; i < n; ++i) pow4 *= 4;
    EXPECT_EQ(closedFormDescriptions(n), planeTrees(n, 3) * pow4) << "n = " << n;
    EXPECT_EQ(closedFormDescriptions(n, 2, 3), planeTrees(n, 2) * (n > 1 ? static_cast<std::uint64_t>(std::pow(3, n - 1)) : 1))
        << "n = " << n;
  }
}

TEST(Enumeration, ExplicitGeneratorProducesTheClosedFormNumberOfDescriptions) {
  for (int n = 1; n <= 6; ++n) {
    EnumerationRequest req;
    req.modules = n;
    req.level = EnumerationLevel::Descriptions;
    req.explicit_descriptions = true;
    EXPECT_EQ(runAll(req).descriptions, closedFormDescriptions(n)) << "n = " << n;
  }
}

// (n = 8, 7.1e8 descriptions, is left to the benchmark and the CLI: a few seconds, too slow under sanitizers.)
TEST(Enumeration, PrunedGeneratorCountsTheSameDescriptions) {
  for (int n = 1; n <= 7; ++n) {
    EnumerationRequest req;
    req.modules = n;
    req.level = EnumerationLevel::CollisionFree;
    EXPECT_EQ(runAll(req, 2).descriptions, closedFormDescriptions(n)) << "n = " << n;
  }
}

TEST(Enumeration, NaiveGeneratorAgreesWithTheClosedForm) {
  for (int n = 1; n <= 5; ++n)
    EXPECT_EQ(test::naiveDescriptions(defaultModuleSpec(), n).size(), closedFormDescriptions(n)) << "n = " << n;
}

TEST(Enumeration, CollisionFreeMatchesIndependentPlacementAndFinalizeAssembly) {
  const ModuleSpec& spec = defaultModuleSpec();
  for (int n = 1; n <= 5; ++n) {
    std::uint64_t distinct = 0, finalized = 0;
    for (const TreeDescription& t : test::naiveDescriptions(spec, n)) {
      distinct += test::distinctCells(spec, t);
      try {
        treeAssembly(builtinSpec(), t, 0, Eigen::Isometry3d::Identity(), "t");
        ++finalized;
      } catch (const InputError&) {
      }
    }
    EXPECT_EQ(distinct, finalized) << "n = " << n;
    EnumerationRequest req;
    req.modules = n;
    req.level = EnumerationLevel::CollisionFree;
    EXPECT_EQ(runAll(req).collision_free, distinct) << "n = " << n;
    req.explicit_descriptions = true;
    EXPECT_EQ(runAll(req).collision_free, distinct) << "n = " << n << " (explicit)";
  }
}


// The shortcut: M²rBot's boxes lie inside their own cells, so distinct cells need no FCL; full FCL agrees
// on every small case, and forcing FCL changes nothing.
TEST(Enumeration, LatticeShortcutAgreesWithFullFcl) {
  const ModuleSpec& spec = defaultModuleSpec();
  {
    EnumerationRequest req;
    req.level = EnumerationLevel::CollisionFree;
    EXPECT_TRUE(Enumerator(builtinSpec(), req).boxesInsideCells());
  }
  for (int n = 2; n <= 5; ++n) {
    std::uint64_t clear = 0;
    for (const TreeDescription& t : test::naiveDescriptions(spec, n)) {
      if (!test::distinctCells(spec, t)) continue;
      const Assembly a = treeAssembly(builtinSpec(), t, 0, Eigen::Isometry3d::Identity(), "t");
      const bool hit = checkSelfCollision(buildKinematicTree(a), Eigen::VectorXd::Zero(n)).collision;
      EXPECT_FALSE(hit) << "n = " << n << ": FCL finds a collision in distinct cells: " << slotString(plainCode(spec, t));
      clear += !hit;
    }
    EnumerationRequest req;
    req.modules = n;
    req.level = EnumerationLevel::CollisionFree;
    req.always_fcl = n <= 4;
    EXPECT_EQ(runAll(req).collision_free, clear) << "n = " << n;
  }
}

// A module whose U_a box sticks out of its cell upwards: the shortcut is off, FCL runs on every candidate
// and the counts equal full FCL's.
TEST(Enumeration, BoxesOutsideTheCellFallBackToFcl) {
  auto spec = std::make_shared<ModuleSpec>(defaultModuleSpec());
  spec->frames[0].boxes[0].center.z() = 0.01;
  for (int n = 2; n <= 4; ++n) {
    std::uint64_t distinct = 0, clear = 0;
    for (const TreeDescription& t : test::naiveDescriptions(*spec, n)) {
      if (!test::distinctCells(*spec, t)) continue;
      ++distinct;
      const Assembly a = treeAssembly(spec, t, 0, Eigen::Isometry3d::Identity(), "t");
      clear += !checkSelfCollision(buildKinematicTree(a), Eigen::VectorXd::Zero(n)).collision;
    }
    EnumerationRequest req;
    req.modules = n;
    req.level = EnumerationLevel::CollisionFree;
    Enumerator e(spec, req);
    EXPECT_FALSE(e.boxesInsideCells());
    EXPECT_EQ(enumerate(e).counts.collision_free, clear) << "n = " << n;
    if (n >= 3) {
      EXPECT_LT(clear, distinct) << "n = " << n << ": the protruding box should collide somewhere";
    }
  }
}

std::vector<std::string> slotsOf(const ShardResult& r) {
  std::vector<std::string> out;
  for (const FoundAssembly& f : r.found) out.push_back(f.slots + (f.kind == FoundAssembly::Kind::Ring ? "*" : ""));
  return out;
}

// Representatives: exactly one per class of canonical codes over all collision-free descriptions.
TEST(Enumeration, NonIsomorphicAreExactlyTheCanonicalDescriptions) {
  const ModuleSpec& spec = defaultModuleSpec();
  CanonicalForm canon(spec, deriveModuleSymmetry(spec));
  for (int n = 1; n <= 5; ++n) {
    std::set<std::string> codes;
    for (const TreeDescription& t : test::naiveDescriptions(spec, n))
      if (test::distinctCells(spec, t)) codes.insert(slotString(canon.canonicalCode(t)));
    EnumerationRequest req;
    req.modules = n;
    req.level = EnumerationLevel::NonIsomorphic;
    req.list = true;
    ShardResult r;
    const EnumerationCounts c = runAll(req, 2, &r);
    EXPECT_EQ(c.non_isomorphic, codes.size()) << "n = " << n;
    std::set<std::string> listed;
    for (const FoundAssembly& f : r.found)
      if (f.kind == FoundAssembly::Kind::Tree) {
        EXPECT_TRUE(listed.insert(f.slots).second) << "listed twice: " << f.slots;
      }
    EXPECT_EQ(listed, codes) << "n = " << n;
  }
}

// Shards are independent units: any cut, any thread count, any split gives the same counts and the same
// list in the same order.
TEST(Enumeration, FeasibleCountsDoNotDependOnShardsOrThreads) {
  EnumerationRequest req;
  req.modules = 5;
  req.level = EnumerationLevel::Feasible;
  req.list = true;
  req.static_torques = test::bruteStaticTorques;
  req.gravity = test::kGravity;
  req.shard_modules = -1;
  ShardResult reference;
  const EnumerationCounts ref = runAll(req, 1, &reference);
  EXPECT_GT(ref.feasible, 0u);
  for (int cut : {2, 3}) {
    req.shard_modules = cut;
    ShardResult r;
    EXPECT_EQ(runAll(req, 2, &r), ref) << "cut " << cut;
    EXPECT_EQ(slotsOf(r), slotsOf(reference)) << "cut " << cut;
  }
}

TEST(Enumeration, ShardsThreadsAndSplitsDoNotChangeTheResult) {
  EnumerationRequest req;
  req.modules = 6;
  req.level = EnumerationLevel::NonIsomorphic;
  req.list = true;
  ShardResult reference;
  req.shard_modules = -1;  // no shards: everything in the prelude
  const EnumerationCounts ref = runAll(req, 1, &reference);
  EXPECT_GT(ref.rings, 0u);
  for (const auto& [cut, threads] : std::vector<std::pair<int, int>>{{2, 2}, {3, 1}, {3, 2}, {4, 2}}) {
    req.shard_modules = cut;
    ShardResult r;
    EXPECT_EQ(runAll(req, threads, &r), ref) << "cut " << cut << " threads " << threads;
    EXPECT_EQ(slotsOf(r), slotsOf(reference)) << "cut " << cut << " threads " << threads;
  }
  // Two halves run separately (as after an interruption) merge to the whole.
  req.shard_modules = 3;
  Enumerator e(builtinSpec(), req);
  ASSERT_GT(e.numShards(), 4);
  std::vector<int> first, second;
  for (int i = 0; i < e.numShards(); ++i) (i % 3 == 0 ? first : second).push_back(i);
  RunOptions opt;
  opt.threads = 2;
  const ShardResult a = runEnumeration(e, first, opt);
  EXPECT_EQ(a.status, RunStatus::Complete);
  const ShardResult b = runEnumeration(e, second, opt);
  ShardResult halves = mergeResults({&e.prelude(), &a, &b});
  EXPECT_EQ(halves.counts, ref);
  std::vector<std::string> x = slotsOf(halves), y = slotsOf(reference);
  std::sort(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  EXPECT_EQ(x, y);
}

TEST(Enumeration, StopAbandonsShardsAndReportsNothingForThem) {
  EnumerationRequest req;
  req.modules = 7;
  req.level = EnumerationLevel::NonIsomorphic;
  Enumerator e(builtinSpec(), req);
  RunOptions opt;
  opt.termination = TerminationCondition::always();
  int done = 0;
  EnumerationCallbacks cb;
  cb.on_shard_done = [&](int, const ShardResult&) { ++done; };
  const ShardResult r = runEnumeration(e, allShards(e), opt, cb);
  EXPECT_EQ(r.status, RunStatus::Stopped);
  EXPECT_EQ(done, 0);
  EXPECT_EQ(r.counts, EnumerationCounts{});
  const ShardResult one = e.runShard(0, TerminationCondition::always());
  EXPECT_EQ(one.status, RunStatus::Stopped);
  EXPECT_EQ(one.counts, EnumerationCounts{});
  EXPECT_EQ(enumerate(e, opt).status, RunStatus::Stopped);
}

// A run stopped part way holds exactly the shards its callbacks saw, each counted whole: their sum, shard by
// shard, is the merged result.
TEST(Enumeration, AStoppedRunHoldsExactlyTheShardsThatFinished) {
  EnumerationRequest req;
  req.modules = 6;
  req.level = EnumerationLevel::NonIsomorphic;
  Enumerator e(builtinSpec(), req);
  ASSERT_GT(e.numShards(), 20);
  for (int threads : {1, 2}) {
    std::atomic<bool> stop{false};
    RunOptions opt;
    opt.threads = threads;
    opt.termination = TerminationCondition::whenSet(stop);
    std::vector<int> seen;
    EnumerationCallbacks cb;
    cb.on_shard_done = [&](int shard, const ShardResult&) {
      seen.push_back(shard);
      if (seen.size() == 5) stop = true;
    };
    const ShardResult r = runEnumeration(e, allShards(e), opt, cb);
    EXPECT_EQ(r.status, RunStatus::Stopped) << threads << " threads";
    ASSERT_GE(seen.size(), 5u);
    EXPECT_LT(seen.size(), static_cast<size_t>(e.numShards()));
    std::sort(seen.begin(), seen.end());
    std::vector<ShardResult> alone;
    for (int s : seen) alone.push_back(e.runShard(s));
    std::vector<const ShardResult*> parts;
    for (const auto& a : alone) parts.push_back(&a);
    EXPECT_EQ(r.counts, mergeResults(parts).counts) << threads << " threads";
  }
}

// Nothing to run is a complete run of nothing (a finished checkpoint resumes to an empty to-do list).
TEST(Enumeration, AnEmptyShardListRunsNothingAndIsComplete) {
  EnumerationRequest req;
  req.modules = 6;
  req.level = EnumerationLevel::NonIsomorphic;
  Enumerator e(builtinSpec(), req);
  int done = 0;
  EnumerationCallbacks cb;
  cb.on_shard_done = [&](int, const ShardResult&) { ++done; };
  const ShardResult r = runEnumeration(e, std::vector<int>{}, RunOptions{}, cb);
  EXPECT_EQ(r.status, RunStatus::Complete);
  EXPECT_EQ(r.counts, EnumerationCounts{});
  EXPECT_EQ(done, 0);
}

TEST(Enumeration, ThreadCountsAndShardIdsAreChecked) {
  EnumerationRequest req;
  req.modules = 5;
  req.level = EnumerationLevel::CollisionFree;
  Enumerator e(builtinSpec(), req);
  for (int threads : {-1, kMaxEnumerationThreads + 1}) {
    RunOptions opt;
    opt.threads = threads;
    EXPECT_THROW(runEnumeration(e, allShards(e), opt), std::invalid_argument) << threads;
  }
  EXPECT_THROW(runEnumeration(e, std::vector<int>{e.numShards()}, RunOptions{}), std::out_of_range);
  EXPECT_THROW(e.runShard(-1), std::out_of_range);
  const int cpus = usableCpuCount();
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof(set), &set), 0);
  EXPECT_GE(cpus, 1);
  EXPECT_LE(cpus, CPU_COUNT(&set)) << "more threads by default than CPUs the process may run on";
}

// The first error of any worker (the static torque function or a callback) reaches the caller as the same
// exception, and no shard is reported done after it.
TEST(Enumeration, AnErrorInAWorkerStopsTheRunAndIsRethrownToTheCaller) {
  struct Marked : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  for (int threads : {1, 2}) {
    EnumerationRequest req;
    req.modules = 6;
    req.level = EnumerationLevel::Feasible;
    req.gravity = test::kGravity;
    std::atomic<int> calls{0};
    req.static_torques = [&](const KinematicTree& t, Eigen::VectorXd& tau) {
      if (++calls == 500) throw InputError("torques.yaml", 3, "a bad value in the torque model");
      test::bruteStaticTorques(t, tau);
    };
    Enumerator e(builtinSpec(), req);
    RunOptions opt;
    opt.threads = threads;
    int after = 0, reported = 0;
    bool thrown = false;
    EnumerationCallbacks cb;
    cb.on_shard_done = [&](int, const ShardResult&) {
      ++reported;
      after += calls >= 500;
    };
    try {
      runEnumeration(e, allShards(e), opt, cb);
    } catch (const InputError& err) {
      thrown = true;
      EXPECT_EQ(err.file(), "torques.yaml");
      EXPECT_EQ(err.line(), 3);
    }
    EXPECT_TRUE(thrown) << threads << " threads";
    EXPECT_LT(reported, e.numShards()) << threads << " threads: the run went on after the error";
    // On one thread the order is fixed: nothing is reported after the error. (On two, the other worker may
    // finish a shard in the instant between the throw and the flag that stops it.)
    if (threads == 1) {
      EXPECT_EQ(after, 0) << "a shard reported done after the error";
    }
    // A callback's exception, too.
    req.static_torques = test::bruteStaticTorques;
    Enumerator f(builtinSpec(), req);
    int calls_cb = 0;
    cb.on_shard_done = [&](int, const ShardResult&) {
      if (++calls_cb == 3) throw Marked("cannot write the list part");
    };
    EXPECT_THROW(runEnumeration(f, allShards(f), opt, cb), Marked) << threads << " threads";
    EXPECT_EQ(calls_cb, 3) << threads << " threads";
  }
}

// The static screen predicts the torque function with the request's gravity (no constant of its own):
// doubled in both, they still agree; doubled in the request only, they disagree and the function decides.
TEST(Enumeration, TheStaticScreenUsesTheRequestsGravity) {
  EnumerationRequest req;
  req.modules = 5;
  req.level = EnumerationLevel::Feasible;
  req.gravity = test::kGravity;
  req.static_torques = test::bruteStaticTorques;
  ShardResult base;
  runAll(req, 2, &base);
  ASSERT_EQ(base.screen_mismatches, 0u);
  auto doubled = [](const KinematicTree& t, Eigen::VectorXd& tau) {
    test::bruteStaticTorques(t, tau);
    tau *= 2;
  };
  req.gravity = 2 * test::kGravity;
  req.static_torques = doubled;
  ShardResult heavy;
  runAll(req, 2, &heavy);
  EXPECT_EQ(heavy.screen_mismatches, 0u) << "the screen did not follow the request's gravity";
  EXPECT_LT(heavy.counts.feasible, base.counts.feasible);
  req.static_torques = test::bruteStaticTorques;  // the function keeps 1 g, the request says 2 g
  ShardResult wrong;
  runAll(req, 2, &wrong);
  EXPECT_GT(wrong.screen_mismatches, 0u);
  EXPECT_EQ(wrong.counts.feasible, base.counts.feasible) << "the function, not the screen, decides";
  // Level feasible needs a gravity.
  req.gravity = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  EXPECT_THROW(Enumerator(builtinSpec(), req), std::invalid_argument);
}

// The fingerprint a checkpoint is matched by changes with every input that changes the work.
TEST(Enumeration, PlanFingerprintCoversTheModuleAndTheRequest) {
  EnumerationRequest req;
  req.modules = 5;
  req.level = EnumerationLevel::Feasible;
  req.gravity = test::kGravity;
  req.static_torques = test::bruteStaticTorques;
  const std::string ref = Enumerator(builtinSpec(), req).planFingerprint();
  EXPECT_EQ(Enumerator(builtinSpec(), req).planFingerprint(), ref) << "not stable";
  auto differs = [&](const std::string& what, std::shared_ptr<const ModuleSpec> spec, const EnumerationRequest& r) {
    EXPECT_NE(Enumerator(spec, r).planFingerprint(), ref) << what;
  };
  auto weaker = std::make_shared<ModuleSpec>(defaultModuleSpec());
  weaker->joint.effort = 1.2;
  differs("effort", weaker, req);
  auto heavier = std::make_shared<ModuleSpec>(defaultModuleSpec());
  heavier->frames[1].mass += 1e-9;
  differs("mass", heavier, req);
  EnumerationRequest r = req;
  r.list = true;
  differs("list", builtinSpec(), r);
  r = req;
  r.shard_modules = 3;
  differs("cut", builtinSpec(), r);
  r = req;
  r.gravity = 1.01 * test::kGravity;
  differs("gravity", builtinSpec(), r);
  r = req;
  r.level = EnumerationLevel::NonIsomorphic;
  differs("level", builtinSpec(), r);
  r = req;
  r.modules = 6;
  differs("modules", builtinSpec(), r);
}

// Library messages name no command-line flag: the CLI adds its own.
TEST(Enumeration, LibraryErrorsNameNoFlags) {
  try {
    parseLevel("everything");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("enumeration level 'everything'"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
  }
  EnumerationRequest req;
  req.modules = 16;
  try {
    Enumerator e(builtinSpec(), req);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
  }
}

// A module whose faces are not on its cube of side `edge` (built in code, past the loader) is refused by the
// enumerator's own table checks instead of overrunning the grid.
TEST(Enumeration, AModuleOffTheLatticeIsRefusedNotOverrun) {
  for (double edge : {0.05, 0.2, 0.1 / 3}) {
    auto spec = std::make_shared<ModuleSpec>(defaultModuleSpec());
    spec->edge = edge;
    spec->source = "odd.yaml";
    EnumerationRequest req;
    req.modules = 6;
    req.level = EnumerationLevel::CollisionFree;
    try {
      Enumerator e(spec, req);
      ADD_FAILURE() << "edge " << edge << " accepted";
    } catch (const InputError& err) {
      EXPECT_EQ(err.file(), "odd.yaml") << err.what();
    }
  }
  auto spec = std::make_shared<ModuleSpec>(defaultModuleSpec());
  spec->faces[1].orientations = {0, 4};
  EnumerationRequest req;
  req.modules = 3;
  req.level = EnumerationLevel::CollisionFree;
  EXPECT_THROW(Enumerator(spec, req), InputError);
}

// Best margin of one description over every base standing upright in its own frame with no module below
// it, by the torque formula of docs/enumeration.md §5; -infinity when no base qualifies.
double bruteBestMargin(const TreeDescription& t) {
  const ModuleSpec& spec = defaultModuleSpec();
  const std::vector<Eigen::Isometry3d> T = test::placements(spec, t);
  double best = -std::numeric_limits<double>::infinity();
  for (int b = 0; b < t.size(); ++b) {
    bool above = true;
    for (int j = 0; j < t.size(); ++j) above = above && (T[b].inverse() * T[j]).translation().z() > -1e-9;
    if (!above) continue;
    Eigen::Isometry3d up = Eigen::Isometry3d::Identity();
    up.translation().z() = spec.edge / 2;
    Eigen::VectorXd tau;
    test::bruteStaticTorques(buildKinematicTree(treeAssembly(builtinSpec(), t, b, up, "t")), tau);
    best = std::max(best, 1 - tau.cwiseAbs().maxCoeff() / spec.joint.effort);
  }
  return best;
}

ShardResult feasibleListing(int n) {
  EnumerationRequest req;
  req.modules = n;
  req.level = EnumerationLevel::Feasible;
  req.list = true;
  req.static_torques = test::bruteStaticTorques;
  req.gravity = test::kGravity;
  ShardResult r;
  runAll(req, 2, &r);
  return r;
}

void checkListedAssemblies(const ShardResult& r, int n) {
  const ModuleSpec& spec = defaultModuleSpec();
  EXPECT_EQ(r.screen_mismatches, 0u);
  for (const FoundAssembly& f : r.found) {
    // The listed assembly stands on its best base, upright, and holds there.
    Eigen::VectorXd tau;
    test::bruteStaticTorques(buildKinematicTree(f.assembly), tau);
    EXPECT_NEAR(1 - tau.cwiseAbs().maxCoeff() / spec.joint.effort, f.margin, 1e-9) << f.slots;
    EXPECT_TRUE(f.assembly.T_world_base.linear().isIdentity(0));
    // Its derived fields are what finalizeAssembly computes.
    Assembly again = f.assembly;
    again.tree_connections.clear();
    again.T_base_module0.clear();
    again.cells.clear();
    finalizeAssembly(again);
    EXPECT_EQ(again.tree_connections, f.assembly.tree_connections) << f.slots;
    EXPECT_EQ(again.cells, f.assembly.cells) << f.slots;
    for (int m = 0; m < n; ++m)
      EXPECT_LT((again.T_base_module0[m].matrix() - f.assembly.T_base_module0[m].matrix()).norm(), 1e-12) << f.slots;
  }
}

// Feasibility by brute force: every collision-free description (every member of every class), every base
// standing upright in its own frame with no module below it, the static torque formula of docs/enumeration.md §5; a class is
// feasible when some member and base hold, and its margin is the best of them.
TEST(Enumeration, FeasibleMatchesBruteForceOverEveryMemberAndBase) {
  const ModuleSpec& spec = defaultModuleSpec();
  CanonicalForm canon(spec, deriveModuleSymmetry(spec));
  for (int n = 1; n <= 4; ++n) {
    std::map<std::string, double> best_margin;  // canonical code -> best margin over members and bases
    for (const TreeDescription& t : test::naiveDescriptions(spec, n)) {
      if (!test::distinctCells(spec, t)) continue;
      const std::string code = slotString(canon.canonicalCode(t));
      const double m = bruteBestMargin(t);
      auto it = best_margin.find(code);
      if (it == best_margin.end() || m > it->second) best_margin[code] = m;
    }
    std::map<std::string, double> feasible;
    for (const auto& [code, m] : best_margin)
      if (m >= 0) feasible[code] = m;
    const ShardResult r = feasibleListing(n);
    EXPECT_EQ(r.counts.feasible, feasible.size()) << "n = " << n;
    for (const FoundAssembly& f : r.found) {
      auto it = feasible.find(f.slots);
      ASSERT_NE(it, feasible.end()) << "n = " << n << ": listed but not feasible by brute force: " << f.slots;
      EXPECT_NEAR(f.margin, it->second, 1e-9) << f.slots;
    }
    checkListedAssemblies(r, n);
  }
}

// n = 5: every member (every symmetry assignment) of 300 classes drawn with a fixed seed.
TEST(Enumeration, FeasibleMatchesBruteForceOnSampledClassesOfFive) {
  const ModuleSpec& spec = defaultModuleSpec();
  const ModuleSymmetryGroup g = deriveModuleSymmetry(spec);
  EnumerationRequest req;
  req.modules = 5;
  req.level = EnumerationLevel::NonIsomorphic;
  req.list = true;
  ShardResult reps;
  runAll(req, 2, &reps);
  const ShardResult feas = feasibleListing(5);
  checkListedAssemblies(feas, 5);
  std::map<std::string, double> listed;
  for (const FoundAssembly& f : feas.found) listed[f.slots] = f.margin;
  std::vector<std::string> classes;
  for (const FoundAssembly& f : reps.found)
    if (f.kind == FoundAssembly::Kind::Tree) classes.push_back(f.slots);
  const std::uint64_t seed = 7;
  std::mt19937_64 rng(seed);
  std::shuffle(classes.begin(), classes.end(), rng);
  classes.resize(std::min<size_t>(classes.size(), 300));
  int feasible_seen = 0;
  for (const std::string& slots : classes) {
    SCOPED_TRACE("seed " + std::to_string(seed) + ", class " + slots);
    const TreeDescription rep = parseSlotString(spec, slots);
    std::set<Code> seen;
    double best = -std::numeric_limits<double>::infinity();
    std::vector<int> h(5, 0);
    for (;;) {
      const TreeDescription member = treeFromDocks(spec, 5, applySymmetries(g, docksOf(rep), h));
      if (seen.insert(plainCode(spec, member)).second) best = std::max(best, bruteBestMargin(member));
      int i = 0;
      while (i < 5 && ++h[i] == g.order()) h[i++] = 0;
      if (i == 5) break;
    }
    auto it = listed.find(slots);
    if (best >= 0) {
      ++feasible_seen;
      ASSERT_NE(it, listed.end()) << "feasible by brute force (margin " << best << ") but not listed";
      EXPECT_NEAR(it->second, best, 1e-9);
    } else {
      EXPECT_EQ(it, listed.end()) << "listed, but no member and base holds by brute force";
    }
  }
  EXPECT_GT(feasible_seen, 0);
  EXPECT_LT(feasible_seen, static_cast<int>(classes.size())) << "the sample should hold infeasible classes too";
}

// The static screen only picks which base to ask about; with verification on, every candidate is asked
// and nothing changes. A static torque function that disagrees with the screen is obeyed.
TEST(Enumeration, StaticScreenAgreesWithTheFunctionAndYieldsToIt) {
  EnumerationRequest req;
  req.modules = 5;
  req.level = EnumerationLevel::Feasible;
  req.list = true;
  req.static_torques = test::bruteStaticTorques;
  req.gravity = test::kGravity;
  ShardResult fast, verified;
  const EnumerationCounts a = runAll(req, 2, &fast);
  req.verify_static_screen = true;
  const EnumerationCounts b = runAll(req, 2, &verified);
  EXPECT_EQ(a, b);
  EXPECT_EQ(verified.screen_mismatches, 0u);
  EXPECT_GT(verified.static_checks, fast.static_checks);
  ASSERT_EQ(fast.found.size(), verified.found.size());
  for (size_t i = 0; i < fast.found.size(); ++i) EXPECT_NEAR(fast.found[i].margin, verified.found[i].margin, 1e-9);
  // A function that says every torque is 40% larger: fewer feasible, and the screen's mismatch is counted.
  req.verify_static_screen = false;
  req.static_torques = [](const KinematicTree& t, Eigen::VectorXd& tau) {
    test::bruteStaticTorques(t, tau);
    tau *= 1.4;
  };
  ShardResult heavy;
  const EnumerationCounts c = runAll(req, 2, &heavy);
  EXPECT_LT(c.feasible, a.feasible);
  EXPECT_GT(heavy.screen_mismatches, 0u);
  EXPECT_LE(heavy.screen_mismatches, fast.static_checks);
  for (const FoundAssembly& f : heavy.found) {
    Eigen::VectorXd tau;
    test::bruteStaticTorques(buildKinematicTree(f.assembly), tau);
    EXPECT_LE(1.4 * tau.cwiseAbs().maxCoeff(), defaultModuleSpec().joint.effort + 1e-9) << f.slots;
  }
}

// The shard cut: kNoShards, 0 or 2..n-2, anything else an InputError that names no flag (the CLI adds it);
// checked against the definition for every n and a margin of values around the range.
TEST(Enumeration, ShardCutOutsideItsRangeIsAnInputError) {
  for (int n = 1; n <= 15; ++n) {
    for (int k = -6; k <= n + 3; ++k) {
      const bool valid = k == kNoShards || k == 0 || (k >= 2 && k <= n - 2);
      if (valid) {
        EXPECT_NO_THROW(checkShardModules(n, k)) << "n " << n << " k " << k;
        continue;
      }
      try {
        checkShardModules(n, k);
        ADD_FAILURE() << "n " << n << " k " << k << " accepted";
      } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("got " + std::to_string(k)), std::string::npos) << what;
        EXPECT_NE(what.find("expected " + shardModulesRange(n)), std::string::npos) << what;
        EXPECT_EQ(what.find("--"), std::string::npos) << "the library names no flag: " << what;
      }
    }
  }
  EXPECT_EQ(shardModulesRange(3), "0 (automatic)");
  EXPECT_EQ(shardModulesRange(7), "0 (automatic) or 2..5");
  EnumerationRequest req;
  req.modules = 5;
  req.level = EnumerationLevel::CollisionFree;
  for (int k : {-5, 1, 4, 100}) {
    req.shard_modules = k;
    EXPECT_THROW(Enumerator(builtinSpec(), req), InputError) << k;
  }
  req.shard_modules = 3;
  EXPECT_GT(Enumerator(builtinSpec(), req).numShards(), 0);
}

// A non-finite holding torque is the module file's numbers overflowing: InputError naming the file and the
// joint, never a logic_error. Both a function that returns infinity and the brute-force formula on a module
// (built in memory, past the loader's mass bound) whose frames weigh 1e308 kg.
TEST(Enumeration, AnOverflowingTorqueIsAnInputErrorNamingTheModuleFile) {
  auto heavy = std::make_shared<ModuleSpec>(defaultModuleSpec());
  heavy->source = "heavy-module.yaml";
  EnumerationRequest req;
  req.modules = 3;
  req.level = EnumerationLevel::Feasible;
  req.gravity = test::kGravity;
  req.static_torques = [](const KinematicTree& tree, Eigen::VectorXd& tau) {
    test::bruteStaticTorques(tree, tau);
    tau[1] = std::numeric_limits<double>::infinity();
  };
  auto expectNamed = [&](std::shared_ptr<const ModuleSpec> spec, const EnumerationRequest& r, const std::string& what) {
    try {
      const Enumerator e(spec, r);
      (void)enumerate(e);
      ADD_FAILURE() << what << ": no error";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind("heavy-module.yaml: ", 0), 0u) << what << ": " << msg;
      EXPECT_NE(msg.find("overflows"), std::string::npos) << what << ": " << msg;
      EXPECT_NE(msg.find("joint "), std::string::npos) << what << ": " << msg;
    }
  };
  expectNamed(heavy, req, "infinite torque");
  req.modules = 4;
  expectNamed(heavy, req, "infinite torque, n = 4");
  heavy->frames[0].mass = heavy->frames[1].mass = 1e308;
  req.static_torques = test::bruteStaticTorques;
  expectNamed(heavy, req, "1e308 kg frames");
}

}  // namespace
}  // namespace m2r
