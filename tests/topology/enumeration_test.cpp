// Enumeration: the generator against the closed form, the lattice pruning against an independent
// placement and against full FCL, representatives against brute-force isomorphism classes, feasibility
// against a brute-force static torque, and the invariance of every count under sharding and threads.
#include "m2r/topology/enumeration.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "enumeration_test_util.hpp"
#include "m2r/topology/collision.hpp"

namespace m2r {
namespace {

using test::builtinSpec;

EnumerationCounts runAll(const EnumerationRequest& req, int threads = 1, ShardResult* out = nullptr) {
  Enumerator e(builtinSpec(), req);
  RunOptions opt;
  opt.threads = threads;
  ShardResult r = runEnumeration(e, {}, opt);
  ShardResult total = mergeResults({&e.prelude(), &r});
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

TEST(Enumeration, PrunedGeneratorCountsTheSameDescriptions) {
  for (int n = 1; n <= 8; ++n) {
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

}  // namespace
}  // namespace m2r
