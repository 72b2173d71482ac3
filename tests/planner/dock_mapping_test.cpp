// The mapping bound (planner/dock_mapping.hpp) against brute force over every permutation and symmetry
// assignment, and the isomorphism used for a plan's mapping.
#include "m2r/planner/dock_mapping.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace m2r::planner {
namespace {

struct Fixture {
  ModuleSpec spec = defaultModuleSpec();
  ModuleSymmetryGroup group = deriveModuleSymmetry(spec);
  std::vector<int> passive = passiveFaces(spec);
  int faces() const { return static_cast<int>(spec.faces.size()); }
};

// A random forest of n modules: module i (in a random labelling) docks its active face onto a free passive
// face of an earlier module with probability `p_dock`, with a random allowed N.
std::vector<LabelledDock> randomForest(const Fixture& fx, int n, double p_dock, std::mt19937_64& rng) {
  std::vector<int> label(static_cast<size_t>(n));
  std::iota(label.begin(), label.end(), 0);
  std::shuffle(label.begin(), label.end(), rng);
  std::vector<std::vector<char>> used(static_cast<size_t>(n), std::vector<char>(fx.spec.faces.size(), 0));
  std::vector<LabelledDock> docks;
  std::uniform_real_distribution<double> u01(0, 1);
  for (int i = 1; i < n; ++i) {
    if (u01(rng) >= p_dock) continue;
    std::vector<std::pair<int, int>> free;
    for (int j = 0; j < i; ++j)
      for (int f : fx.passive)
        if (!used[static_cast<size_t>(j)][static_cast<size_t>(f)]) free.push_back({j, f});
    const auto [j, f] = free[std::uniform_int_distribution<size_t>(0, free.size() - 1)(rng)];
    used[static_cast<size_t>(j)][static_cast<size_t>(f)] = 1;
    const auto& ns = fx.spec.face(f).orientations;
    const int N = ns[std::uniform_int_distribution<size_t>(0, ns.size() - 1)(rng)];
    docks.push_back({label[static_cast<size_t>(i)], label[static_cast<size_t>(j)], {f, N}});
  }
  return docks;
}

// The same configuration relabelled by a random permutation and re-described by random symmetry elements.
std::vector<LabelledDock> scramble(const Fixture& fx, int n, const std::vector<LabelledDock>& docks, std::mt19937_64& rng) {
  std::vector<int> perm(static_cast<size_t>(n)), g(static_cast<size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  for (int& e : g) e = std::uniform_int_distribution<int>(0, fx.group.order() - 1)(rng);
  std::vector<LabelledDock> out = applySymmetries(fx.group, docks, g);
  for (LabelledDock& d : out) {
    d.active = perm[static_cast<size_t>(d.active)];
    d.passive = perm[static_cast<size_t>(d.passive)];
  }
  std::shuffle(out.begin(), out.end(), rng);
  return out;
}

// The relaxed assignment with every module that keeps no dock moved to a goal module nobody else uses:
// kept docks are unchanged, and the result is a bijection unless two kept groups overlap.
ModuleMapping completed(const Fixture& fx, int n, const std::vector<LabelledDock>& current,
                        const std::vector<LabelledDock>& goal, ModuleMapping m) {
  std::vector<char> linked(static_cast<size_t>(n), 0), used(static_cast<size_t>(n), 0);
  for (const LabelledDock& d : current) {
    if (keptDocks(fx.group, {d}, goal, m) == 1) linked[static_cast<size_t>(d.active)] = linked[static_cast<size_t>(d.passive)] = 1;
  }
  for (int u = 0; u < n; ++u)
    if (linked[static_cast<size_t>(u)]) used[static_cast<size_t>(m.goal_of[static_cast<size_t>(u)])] = 1;
  int next = 0;
  for (int u = 0; u < n; ++u) {
    if (linked[static_cast<size_t>(u)]) continue;
    while (next < n && used[static_cast<size_t>(next)]) ++next;
    if (next == n) break;
    m.goal_of[static_cast<size_t>(u)] = next;
    used[static_cast<size_t>(next)] = 1;
  }
  return m;
}

bool injective(const ModuleMapping& m) {
  std::vector<int> v = m.goal_of;
  std::sort(v.begin(), v.end());
  return std::adjacent_find(v.begin(), v.end()) == v.end();
}

TEST(DockMapping, RelaxedBoundIsAtLeastTheExactKeptCount) {
  const Fixture fx;
  ASSERT_EQ(fx.group.order(), 2);
  int injective_cases = 0, strict_cases = 0;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937_64 rng(seed);
    const int n = 2 + static_cast<int>(seed % 4);  // 2..5
    const auto current = randomForest(fx, n, 0.8, rng);
    const auto goal = randomForest(fx, n, 0.9, rng);
    DockMapper mapper(fx.group, fx.faces(), n, goal);
    const int relaxed = mapper.keptRelaxed(current);
    const int exact = keptExactBruteForce(fx.group, n, current, goal);
    ASSERT_GE(relaxed, exact);
    EXPECT_LE(relaxed, static_cast<int>(std::min(current.size(), goal.size())));
    // One connected kept group is a mapping's kept set: at most the exact K (and at most K_r).
    EXPECT_LE(mapper.keptConnected(), exact);
    const int h = mapper.lowerBound(current);
    EXPECT_GE(h, static_cast<int>(current.size() + goal.size()) - 2 * relaxed);
    // When the relaxed optimum happens to be a bijection it is a mapping: then it is the exact K.
    const ModuleMapping a = completed(fx, n, current, goal, mapper.relaxedAssignment());
    if (injective(a)) {
      ++injective_cases;
      EXPECT_EQ(keptDocks(fx.group, current, goal, a), relaxed);
      EXPECT_EQ(relaxed, exact);
    } else {
      strict_cases += relaxed > exact ? 1 : 0;
    }
  }
  EXPECT_GT(injective_cases, 300);
  std::printf("injective relaxed optima: %d of 400; relaxed > exact: %d\n", injective_cases, strict_cases);
}

TEST(DockMapping, IdenticalConfigurationsGiveZero) {
  const Fixture fx;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937_64 rng(seed);
    const int n = 1 + static_cast<int>(seed % 10);  // 1..10
    const auto goal = randomForest(fx, n, 0.85, rng);
    const auto current = scramble(fx, n, goal, rng);
    DockMapper mapper(fx.group, fx.faces(), n, goal);
    EXPECT_EQ(mapper.keptRelaxed(current), static_cast<int>(goal.size()));
    EXPECT_EQ(mapper.lowerBound(current), 0);
    const auto iso = findIsomorphism(fx.group, fx.faces(), n, current, goal);
    ASSERT_TRUE(iso.has_value());
    EXPECT_TRUE(injective(*iso));
    EXPECT_EQ(keptDocks(fx.group, current, goal, *iso), static_cast<int>(goal.size()));
  }
}

TEST(DockMapping, IsomorphismExactlyWhenBruteForceKeepsEverything) {
  const Fixture fx;
  int found = 0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937_64 rng(seed);
    const int n = 2 + static_cast<int>(seed % 3);  // 2..4: small enough for many isomorphic pairs
    const auto current = randomForest(fx, n, 1.0, rng);
    const auto goal = randomForest(fx, n, 1.0, rng);
    const int exact = keptExactBruteForce(fx.group, n, current, goal);
    const bool same = exact == static_cast<int>(goal.size()) && current.size() == goal.size();
    const auto iso = findIsomorphism(fx.group, fx.faces(), n, current, goal);
    EXPECT_EQ(iso.has_value(), same);
    if (iso) {
      ++found;
      EXPECT_TRUE(injective(*iso));
      EXPECT_EQ(keptDocks(fx.group, current, goal, *iso), exact);
    }
  }
  EXPECT_GT(found, 10);
}

// One dock more or less changes the relaxed K by 0 or 1: the heuristic is consistent.
TEST(DockMapping, OneDockChangesTheBoundByAtMostOne) {
  const Fixture fx;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937_64 rng(seed);
    const int n = 2 + static_cast<int>(seed % 8);
    const auto goal = randomForest(fx, n, 0.9, rng);
    auto current = randomForest(fx, n, 0.9, rng);
    if (current.empty()) continue;
    DockMapper mapper(fx.group, fx.faces(), n, goal);
    const int with = mapper.keptRelaxed(current);
    const int connected_with = mapper.keptConnected();
    const size_t k = std::uniform_int_distribution<size_t>(0, current.size() - 1)(rng);
    const int released = current[k].active;
    bool leaf = true;  // the released module carries nothing: it leaves alone (the inverse is a single dock)
    for (const LabelledDock& d : current) leaf = leaf && d.passive != released;
    current.erase(current.begin() + static_cast<long>(k));
    const int without = mapper.keptRelaxed(current);
    const int connected_without = mapper.keptConnected();
    EXPECT_TRUE(with == without || with == without + 1) << with << " " << without;
    // One connected group: an undock never adds to it; a single module leaving takes at most one dock.
    EXPECT_LE(connected_without, connected_with);
    if (leaf) {
      EXPECT_LE(connected_with, connected_without + 1);
    }
  }
}

// A ring (the square of four modules, examples/assemblies/ring.yaml's docks) against relabelled copies.
TEST(DockMapping, RingsAreMatchedByCuttingTheCycle) {
  const Fixture fx;
  const int c1 = fx.spec.faceIndex("C1"), c2 = fx.spec.faceIndex("C2"), c3 = fx.spec.faceIndex("C3");
  (void)c1;
  (void)c2;
  // Each module's C0 onto the next one's C3 with N = 0... closed by the last onto the first.
  std::vector<LabelledDock> ring = {{1, 0, {c3, 0}}, {2, 1, {c3, 0}}, {3, 2, {c3, 0}}, {0, 3, {c3, 0}}};
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937_64 rng(seed);
    const auto current = scramble(fx, 4, ring, rng);
    const auto iso = findIsomorphism(fx.group, fx.faces(), 4, current, ring);
    ASSERT_TRUE(iso.has_value());
    EXPECT_EQ(keptDocks(fx.group, current, ring, *iso), 4);
    DockMapper mapper(fx.group, fx.faces(), 4, ring);
    EXPECT_EQ(mapper.lowerBound(current), 0);
  }
  // The ring against its tree (one dock open): not isomorphic, bound 1.
  const std::vector<LabelledDock> open(ring.begin(), ring.end() - 1);
  EXPECT_FALSE(findIsomorphism(fx.group, fx.faces(), 4, open, ring).has_value());
  DockMapper mapper(fx.group, fx.faces(), 4, ring);
  EXPECT_EQ(mapper.lowerBound(open), 1);
}

}  // namespace
}  // namespace m2r::planner
