// Canonical forms against brute force: every relabelling and every symmetry action for small n, a purely
// geometric congruence test, mirror images, and rings.
#include "m2r/topology/canonical.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "enumeration_test_util.hpp"
#include "m2r/topology/enumeration.hpp"
#include "m2r/topology/symmetry.hpp"

namespace m2r {
namespace {

using test::builtinSpec;

using DockKey = std::vector<std::array<int, 4>>;

DockKey key(const std::vector<LabelledDock>& docks) {
  DockKey k;
  for (const LabelledDock& d : docks) k.push_back({d.active, d.passive, d.label.face, d.label.orientation});
  std::sort(k.begin(), k.end());
  return k;
}

// The smallest labelled dock list over every relabelling of the modules and every assignment of a
// symmetry element to each module: equal exactly for isomorphic assemblies (by definition).
DockKey orbitKey(const ModuleSymmetryGroup& g, int n, const std::vector<LabelledDock>& docks) {
  DockKey best;
  std::vector<int> h(static_cast<size_t>(n), 0);
  std::vector<int> perm(static_cast<size_t>(n));
  for (;;) {
    const std::vector<LabelledDock> acted = applySymmetries(g, docks, h);
    std::iota(perm.begin(), perm.end(), 0);
    do {
      std::vector<LabelledDock> relabelled = acted;
      for (LabelledDock& d : relabelled) {
        d.active = perm[d.active];
        d.passive = perm[d.passive];
      }
      DockKey k = key(relabelled);
      if (best.empty() || k < best) best = k;
    } while (std::next_permutation(perm.begin(), perm.end()));
    int i = 0;
    while (i < n && ++h[i] == g.order()) h[i++] = 0;
    if (i == n) break;
  }
  return best;
}

TEST(Canonical, SlotStringsRoundTripAndBadOnesAreRejected) {
  const ModuleSpec& spec = defaultModuleSpec();
  for (int n = 1; n <= 4; ++n)
    for (const TreeDescription& t : test::naiveDescriptions(spec, n)) {
      const std::string s = slotString(plainCode(spec, t));
      EXPECT_EQ(s.size(), static_cast<size_t>(3 * n));
      EXPECT_EQ(parseSlotString(spec, s), t) << s;
    }
  EXPECT_EQ(slotString(plainCode(spec, parseSlotString(spec, "0-----"))), "0-----");
  for (const std::string bad : {"0--", "0------", "x--", "4-----"}) {
    try {
      parseSlotString(spec, bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

TEST(Canonical, DescriptionsIgnoreModuleLabelsAndFileOrder) {
  const ModuleSpec& spec = defaultModuleSpec();
  std::mt19937_64 rng(11);
  for (const TreeDescription& t : test::naiveDescriptions(spec, 4)) {
    std::vector<int> perm(4);
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    std::vector<LabelledDock> docks = docksOf(t);
    for (LabelledDock& d : docks) {
      d.active = perm[d.active];
      d.passive = perm[d.passive];
    }
    std::shuffle(docks.begin(), docks.end(), rng);
    EXPECT_EQ(treeFromDocks(spec, 4, docks), t) << slotString(plainCode(spec, t));
    if (test::distinctCells(spec, t)) {
      const Assembly a = treeAssembly(builtinSpec(), t, 2, Eigen::Isometry3d::Identity(), "x");
      EXPECT_EQ(treeFromAssembly(a), t);
    }
  }
}

// Brute force: classes of descriptions under every relabelling and symmetry action agree with classes of
// canonical codes, and the canonical description is the unique representative whose code is canonical.
void checkAgainstBruteForce(const ModuleSpec& spec, int n) {
  SCOPED_TRACE(spec.name + " n = " + std::to_string(n));
  const ModuleSymmetryGroup g = deriveModuleSymmetry(spec);
  CanonicalForm canon(spec, g);
  std::map<DockKey, Code> code_of_orbit;
  std::map<Code, DockKey> orbit_of_code;
  std::size_t representatives = 0;
  for (const TreeDescription& t : test::naiveDescriptions(spec, n)) {
    const DockKey k = orbitKey(g, n, docksOf(t));
    const Code c = canon.canonicalCode(t);
    auto [it, fresh] = code_of_orbit.emplace(k, c);
    EXPECT_EQ(it->second, c) << "isomorphic descriptions with different canonical codes: "
                             << slotString(plainCode(spec, t));
    auto [jt, fresh2] = orbit_of_code.emplace(c, k);
    EXPECT_EQ(jt->second, k) << "canonical code " << slotString(c) << " shared by non-isomorphic descriptions";
    const bool is_rep = canon.isCanonical(t);
    representatives += is_rep;
    EXPECT_EQ(is_rep, plainCode(spec, t) == c);
    EXPECT_EQ(plainCode(spec, canon.canonicalTree(t)), c);
  }
  EXPECT_EQ(representatives, code_of_orbit.size());
  EXPECT_EQ(orbit_of_code.size(), code_of_orbit.size());
}

TEST(Canonical, AgreesWithEveryRelabellingAndSymmetryActionM2rBot) {
  for (int n = 1; n <= 4; ++n) checkAgainstBruteForce(defaultModuleSpec(), n);
}

TEST(Canonical, AgreesWithBruteForceForAModuleWithAFourElementGroup) {
  const ModuleSpec& spec = test::sixFaceModule();
  ASSERT_EQ(deriveModuleSymmetry(spec).order(), 4);
  for (int n = 1; n <= 3; ++n) checkAgainstBruteForce(spec, n);
}

// The geometric oracle knows nothing of the symmetry group: two collision-free descriptions are the same
// robot exactly when a proper rigid motion of the lattice maps every frame's mass, box, face, joint axis
// and dock of one onto the other's.
TEST(Canonical, AgreesWithGeometricCongruence) {
  const ModuleSpec& spec = defaultModuleSpec();
  const ModuleSymmetryGroup g = deriveModuleSymmetry(spec);
  CanonicalForm canon(spec, g);
  const auto& rots = latticeRotations();
  for (int n = 1; n <= 4; ++n) {
    std::map<test::Signature, Code> code_of;
    std::map<Code, test::Signature> sig_of;
    for (const TreeDescription& t : test::naiveDescriptions(spec, n)) {
      if (!test::distinctCells(spec, t)) continue;
      const test::Signature s = test::treeSignature(spec, t, rots);
      const Code c = canon.canonicalCode(t);
      EXPECT_EQ(code_of.emplace(s, c).first->second, c) << "n = " << n << ": congruent robots, different codes: " << slotString(plainCode(spec, t));
      EXPECT_EQ(sig_of.emplace(c, s).first->second, s) << "n = " << n << ": one code, different robots: " << slotString(c);
    }
    EXPECT_EQ(code_of.size(), sig_of.size());
  }
  // n = 5: random members of random classes (seeded) keep their code and their geometry.
  std::mt19937_64 rng(5);
  std::vector<TreeDescription> all = test::naiveDescriptions(spec, 5);
  std::shuffle(all.begin(), all.end(), rng);
  int checked = 0;
  for (const TreeDescription& t : all) {
    if (!test::distinctCells(spec, t)) continue;
    if (++checked > 150) break;
    std::vector<int> h(5);
    for (int& x : h) x = std::uniform_int_distribution<int>(0, g.order() - 1)(rng);
    std::vector<LabelledDock> docks = applySymmetries(g, docksOf(t), h);
    std::vector<int> perm{0, 1, 2, 3, 4};
    std::shuffle(perm.begin(), perm.end(), rng);
    for (LabelledDock& d : docks) {
      d.active = perm[d.active];
      d.passive = perm[d.passive];
    }
    const TreeDescription u = treeFromDocks(spec, 5, docks);
    SCOPED_TRACE(slotString(plainCode(spec, t)) + " vs " + slotString(plainCode(spec, u)));
    EXPECT_EQ(canon.canonicalCode(t), canon.canonicalCode(u));
    EXPECT_EQ(test::treeSignature(spec, t, rots), test::treeSignature(spec, u, rots));
  }
}

// Mirror images are different robots: the mirror image of a chiral configuration is realisable (M²rBot is
// mirror-symmetric) but lies in another class.
TEST(Canonical, MirrorImagesAreDifferentRobots) {
  const ModuleSpec& spec = defaultModuleSpec();
  const ModuleSymmetryGroup g = deriveModuleSymmetry(spec);
  CanonicalForm canon(spec, g);
  const auto& rots = latticeRotations();
  std::array<Eigen::Matrix3i, 24> mirrored;
  for (int i = 0; i < 24; ++i) mirrored[i] = rots[i] * Eigen::Vector3i(-1, 1, 1).asDiagonal().toDenseMatrix();
  // Signatures are class invariants (AgreesWithGeometricCongruence), so the representatives suffice.
  std::map<test::Signature, Code> code_of;
  std::vector<std::pair<Code, test::Signature>> mirrors;
  for (const TreeDescription& t : test::naiveDescriptions(spec, 4)) {
    if (!test::distinctCells(spec, t) || !canon.isCanonical(t)) continue;
    const Code c = plainCode(spec, t);
    code_of.emplace(test::treeSignature(spec, t, rots), c);
    mirrors.emplace_back(c, test::treeSignature(spec, t, mirrored));
  }
  EXPECT_EQ(code_of.size(), 228u);
  int chiral = 0;
  for (const auto& [c, ms] : mirrors) {
    auto it = code_of.find(ms);
    ASSERT_NE(it, code_of.end()) << "the mirror image of " << slotString(c) << " is not an assembly";
    chiral += it->second != c;
  }
  EXPECT_GT(chiral, 0) << "no chiral configuration of 4 modules found";
}

// Rings of n modules by brute force: every collision-free tree whose root's active face meets a free
// passive face of another module exactly, closed, and classified by every relabelling and symmetry action.
std::size_t bruteForceRings(const ModuleSpec& spec, int n) {
  const ModuleSymmetryGroup g = deriveModuleSymmetry(spec);
  std::set<DockKey> orbits;
  for (const TreeDescription& t : test::naiveDescriptions(spec, n)) {
    if (!test::distinctCells(spec, t)) continue;
    const std::vector<Eigen::Isometry3d> T = test::placements(spec, t);
    for (int w = 1; w < n; ++w) {
      const Eigen::Isometry3d want = T[0].inverse() * T[w];
      // Only a module right in front of the root's active face can close the loop.
      if ((want.translation() - T_active_passive(spec, passiveFaces(spec)[0], 0).translation()).norm() > 1e-9) continue;
      for (int f : passiveFaces(spec)) {
        bool used = false;
        for (int i = 1; i < n; ++i) used = used || (t.parent[i] == w && t.dock[i].face == f);
        if (used) continue;
        for (int N : spec.face(f).orientations) {
          if ((want.matrix() - T_active_passive(spec, f, N).matrix()).norm() > 1e-9) continue;
          std::vector<LabelledDock> docks = docksOf(t);
          docks.push_back({0, w, {f, N}});
          orbits.insert(orbitKey(g, n, docks));
        }
      }
    }
  }
  return orbits.size();
}

TEST(Canonical, RingsAgreeWithBruteForce) {
  for (int n = 4; n <= 5; ++n) {
    EnumerationRequest req;
    req.modules = n;
    req.level = EnumerationLevel::NonIsomorphic;
    Enumerator e(builtinSpec(), req);
    const ShardResult total = enumerate(e);
    EXPECT_EQ(total.counts.rings, bruteForceRings(defaultModuleSpec(), n)) << "n = " << n;
  }
}

}  // namespace
}  // namespace m2r
