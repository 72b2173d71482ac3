// The search's state keys (planner/state_key.hpp) against a brute force over every relabelling and every
// re-description of the modules by the symmetry group, and the relaxed search's over every re-description.
#include "m2r/planner/state_key.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>

#include "planner_test_util.hpp"

namespace m2r::planner {
namespace {

constexpr double kQuarter = 1.5707963267948966;
const std::vector<double> kGrid = {-kQuarter, 0.0, kQuarter};

// A labelled state: docks, motor angles, inert marks.
struct State {
  std::vector<LabelledDock> docks;
  std::vector<double> alpha;
  std::vector<char> inert;
};

std::vector<Connection> connectionsOf(const std::vector<LabelledDock>& docks) {
  std::vector<Connection> out;
  for (const LabelledDock& d : docks) out.push_back(connectionOf(d));
  return out;
}

std::string keyOf(const StateKey& keys, const State& s) {
  return keys.relabelled(connectionsOf(s.docks), s.alpha, s.inert);
}

std::string text(const State& s) {
  std::ostringstream out;
  for (const LabelledDock& d : s.docks) out << d.active << "->" << d.passive << " f" << d.label.face << " N" << d.label.orientation << "; ";
  out << "alpha:";
  for (double a : s.alpha) out << ' ' << a;
  out << " inert:";
  for (char i : s.inert) out << ' ' << static_cast<int>(i);
  return out.str();
}

// A random state of n modules: a random forest, angles from `values`, each module inert with probability 1/6.
State randomState(const ModuleSpec& spec, int n, const std::vector<double>& values, std::mt19937_64& rng) {
  State s;
  s.docks = test::randomForest(spec, n, 0.8, rng);
  for (int u = 0; u < n; ++u) {
    s.alpha.push_back(values[std::uniform_int_distribution<size_t>(0, values.size() - 1)(rng)]);
    s.inert.push_back(std::uniform_int_distribution<int>(0, 5)(rng) == 0 ? 1 : 0);
  }
  return s;
}

// `s` relabelled and re-described at random (module u becomes perm[u] under element[u], its angle read
// through the element's axis sign).
State scrambled(const ModuleSymmetryGroup& group, const State& s, std::mt19937_64& rng) {
  const int n = static_cast<int>(s.alpha.size());
  const test::Scrambled sc = test::scramble(group, n, s.docks, rng);
  State out;
  out.docks = sc.docks;
  out.alpha.assign(static_cast<size_t>(n), 0.0);
  out.inert.assign(static_cast<size_t>(n), 0);
  for (int u = 0; u < n; ++u) {
    const size_t v = static_cast<size_t>(sc.perm[static_cast<size_t>(u)]);
    out.alpha[v] = group.elements[static_cast<size_t>(sc.element[static_cast<size_t>(u)])].axis_sign * s.alpha[static_cast<size_t>(u)];
    out.inert[v] = s.inert[static_cast<size_t>(u)];
  }
  return out;
}

// World up in the frame of a module re-described by element g: G^T·up.
Eigen::Vector3d upIn(const ModuleSymmetryGroup& group, int g, const Eigen::Vector3d& up) {
  return latticeRotations()[static_cast<size_t>(group.elements[static_cast<size_t>(g)].rotation)].cast<double>().transpose() * up;
}

// Brute force: some assignment of the allowed elements to a's modules, then module u renamed perm[u], maps a
// onto b: docks as sets, angles through the axis signs, inert marks and, where given, attitudes.
bool mapsOnto(const ModuleSymmetryGroup& group, const std::vector<int>& elements, const State& a, const State& b,
              const std::vector<int>& perm, const std::vector<Eigen::Vector3d>* up_a = nullptr,
              const std::vector<Eigen::Vector3d>* up_b = nullptr) {
  const int n = static_cast<int>(a.alpha.size());
  if (a.docks.size() != b.docks.size()) return false;
  for (int u = 0; u < n; ++u)
    if (a.inert[static_cast<size_t>(u)] != b.inert[static_cast<size_t>(perm[static_cast<size_t>(u)])]) return false;
  std::vector<int> pick(static_cast<size_t>(n), 0);  // index into `elements` per module
  while (true) {
    std::vector<int> g(static_cast<size_t>(n));
    bool same = true;
    for (int u = 0; u < n && same; ++u) {
      const size_t v = static_cast<size_t>(perm[static_cast<size_t>(u)]);
      const int e = g[static_cast<size_t>(u)] = elements[static_cast<size_t>(pick[static_cast<size_t>(u)])];
      same = std::abs(group.elements[static_cast<size_t>(e)].axis_sign * a.alpha[static_cast<size_t>(u)] - b.alpha[v]) < 1e-9 &&
             (!up_a || (upIn(group, e, (*up_a)[static_cast<size_t>(u)]) - (*up_b)[v]).norm() < 1e-9);
    }
    for (const LabelledDock& d : same ? applySymmetries(group, a.docks, g) : std::vector<LabelledDock>{}) {
      bool found = false;
      for (const LabelledDock& e : b.docks)
        found = found || (e.active == perm[static_cast<size_t>(d.active)] && e.passive == perm[static_cast<size_t>(d.passive)] &&
                          e.label == d.label);
      same = same && found;
    }
    if (same) return true;
    int u = 0;
    while (u < n && ++pick[static_cast<size_t>(u)] == static_cast<int>(elements.size())) pick[static_cast<size_t>(u++)] = 0;
    if (u == n) return false;
  }
}

// Brute force over every relabelling too.
bool equivalent(const ModuleSymmetryGroup& group, const std::vector<int>& elements, const State& a, const State& b) {
  std::vector<int> perm(a.alpha.size());
  std::iota(perm.begin(), perm.end(), 0);
  do {
    if (mapsOnto(group, elements, a, b, perm)) return true;
  } while (std::next_permutation(perm.begin(), perm.end()));
  return false;
}

// A near miss of `s`: one angle negated or changed, one dock moved to another face or N, or a mark flipped;
// about half of them are still the same state up to symmetry, which the brute force decides.
State nearMiss(const ModuleSpec& spec, const State& s, std::mt19937_64& rng) {
  State t = s;
  const int n = static_cast<int>(s.alpha.size());
  const int u = std::uniform_int_distribution<int>(0, n - 1)(rng);
  switch (std::uniform_int_distribution<int>(0, 3)(rng)) {
    case 0: t.alpha[static_cast<size_t>(u)] = -t.alpha[static_cast<size_t>(u)]; break;
    case 1: t.alpha[static_cast<size_t>(u)] = kGrid[std::uniform_int_distribution<size_t>(0, 2)(rng)]; break;
    case 2:
      if (!t.docks.empty()) {
        LabelledDock& d = t.docks[std::uniform_int_distribution<size_t>(0, t.docks.size() - 1)(rng)];
        const std::vector<int> passive = passiveFaces(spec);
        const int f = passive[std::uniform_int_distribution<size_t>(0, passive.size() - 1)(rng)];
        bool used = false;
        for (const LabelledDock& e : t.docks) used = used || (e.passive == d.passive && e.label.face == f && &e != &d);
        if (!used) {
          const auto& ns = spec.face(f).orientations;
          d.label = {f, ns[std::uniform_int_distribution<size_t>(0, ns.size() - 1)(rng)]};
        }
      }
      break;
    default: t.inert[static_cast<size_t>(u)] = t.inert[static_cast<size_t>(u)] ? 0 : 1; break;
  }
  return t;
}

// The built-in module, its symmetry group and the keys on the stock joint grid.
class StateKeys : public ::testing::Test {
 protected:
  const ModuleSpec& spec = defaultModuleSpec();
  const ModuleSymmetryGroup group = deriveModuleSymmetry(spec);
  const StateKey keys{spec, group, kGrid};
};

TEST_F(StateKeys, RelabelledAndRedescribedStatesShareTheirKey) {
  ASSERT_EQ(keys.elements().size(), static_cast<size_t>(group.order())) << "M²rBot's half turn applies on the symmetric grid";
  const unsigned seed = 20261225;
  std::mt19937_64 rng(seed);
  // Off-grid start angles too: a state keeps its start angles until a joint turns.
  const std::vector<double> values = {-kQuarter, 0.0, kQuarter, 0.3, -0.7};
  for (int trial = 0; trial < 600; ++trial) {
    const int n = 1 + trial % 10;
    const State s = randomState(spec, n, values, rng);
    const State t = scrambled(group, s, rng);
    EXPECT_EQ(keyOf(keys, s), keyOf(keys, t)) << "seed " << seed << " trial " << trial << "\n  " << text(s) << "\n  " << text(t);
  }
}

TEST_F(StateKeys, EqualKeysExactlyForStatesEquivalentByBruteForce) {
  const unsigned seed = 7;
  std::mt19937_64 rng(seed);
  int same = 0, different = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const int n = 2 + trial % 4;  // 2..5 modules: 5! · 2⁵ mappings at most
    const State a = randomState(spec, n, kGrid, rng);
    // A scrambled near miss: equivalent about half of the time, rarely by construction.
    const State b = scrambled(group, trial % 3 == 0 ? a : nearMiss(spec, a, rng), rng);
    const bool brute = equivalent(group, keys.elements(), a, b);
    (brute ? same : different)++;
    EXPECT_EQ(keyOf(keys, a) == keyOf(keys, b), brute)
        << "seed " << seed << " trial " << trial << " brute force says " << (brute ? "equivalent" : "different") << "\n  "
        << text(a) << "\n  " << text(b);
  }
  // Both outcomes must be well represented for the comparison to mean something.
  EXPECT_GT(same, 250);
  EXPECT_GT(different, 100);
}

TEST_F(StateKeys, RedescriptionsStayApartWhereTheGridIsNotSymmetric) {
  int half_turn = -1;
  for (int g = 0; g < group.order(); ++g)
    if (group.elements[static_cast<size_t>(g)].axis_sign < 0) half_turn = g;
  ASSERT_GE(half_turn, 0) << "M²rBot's group has an element that reads the motor angle as -alpha";
  // Module 1 on C1 of module 0 at +90°, and its re-description by the half turn.
  State s;
  s.docks = {{1, 0, {spec.faceIndex("C1"), 0}}};
  s.alpha = {kQuarter, 0.0};
  s.inert = {0, 0};
  State t = s;
  t.docks = applySymmetries(group, s.docks, {half_turn, 0});
  t.alpha = {-kQuarter, 0.0};
  ASSERT_NE(t.docks[0].label, s.docks[0].label);
  EXPECT_EQ(keyOf(keys, s), keyOf(keys, t));
  // A grid of 0 and +90° only: at t, the grid's +90° is the physical -90°, so t has other moves than s.
  const StateKey one_sided(spec, group, {0.0, kQuarter});
  EXPECT_EQ(one_sided.elements(), std::vector<int>{0});
  EXPECT_NE(keyOf(one_sided, s), keyOf(one_sided, t));
  // The same for a joint range that is not symmetric about 0.
  ModuleSpec lopsided = spec;
  lopsided.joint.lower = -1.0;
  const StateKey lopsided_keys(lopsided, group, kGrid);
  EXPECT_EQ(lopsided_keys.elements(), std::vector<int>{0});
  EXPECT_NE(keyOf(lopsided_keys, s), keyOf(lopsided_keys, t));
}

TEST_F(StateKeys, PredictedDocksOntoFacesTheHalfTurnSwapsShareTheirKey) {
  // A dock whose free module is not chosen yet (active -1) onto a lone module: on C1 with N, and on the
  // face and N the half turn of the target makes of it, are one predicted state; on C2 it is another.
  int half_turn = -1;
  for (int g = 0; g < group.order(); ++g)
    if (group.elements[static_cast<size_t>(g)].axis_sign < 0) half_turn = g;
  ASSERT_GE(half_turn, 0);
  const auto predicted = [&](int face, int N) {
    Connection c;
    c.active = -1;
    c.passive = 0;
    c.face = face;
    c.orientation = N;
    return keys.relabelled({c}, {0.0, 0.0});
  };
  const int c1 = spec.faceIndex("C1");
  for (int N : spec.face(c1).orientations) {
    const DockLabel mirrored = group.act(0, half_turn, {c1, N});
    ASSERT_NE(mirrored.face, c1);
    EXPECT_EQ(predicted(c1, N), predicted(mirrored.face, mirrored.orientation)) << "C1, N = " << N;
    EXPECT_NE(predicted(c1, N), predicted(spec.faceIndex("C2"), N)) << "C1 and C2, N = " << N;
  }
}

// The relaxed search's key (module indices kept, attitudes read in the re-described frame) against a brute
// force over every assignment of elements to the modules.
TEST_F(StateKeys, RelaxedKeyMergesExactlyTheRedescribedStates) {
  const unsigned seed = 11;
  std::mt19937_64 rng(seed);
  // Attitudes: the lattice's six directions and a tilted one (a settled rest).
  const std::vector<Eigen::Vector3d> ups = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                            -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ(),
                                            Eigen::Vector3d(0.0, std::sin(0.2), std::cos(0.2))};
  int same = 0, different = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const int n = 1 + trial % 7;
    const State a = randomState(spec, n, kGrid, rng);
    std::vector<Eigen::Vector3d> up_a;
    for (int u = 0; u < n; ++u) up_a.push_back(ups[std::uniform_int_distribution<size_t>(0, ups.size() - 1)(rng)]);
    // b: a near miss (or a itself, or a's attitude of one module changed), re-described at random.
    State b = trial % 3 == 0 ? a : nearMiss(spec, a, rng);
    b.inert = a.inert;  // inert by index: fixed in one search, and not in this key
    std::vector<Eigen::Vector3d> up_b = up_a;
    if (trial % 5 == 1) up_b[std::uniform_int_distribution<size_t>(0, static_cast<size_t>(n - 1))(rng)] = ups[std::uniform_int_distribution<size_t>(0, ups.size() - 1)(rng)];
    std::vector<int> g(static_cast<size_t>(n));
    for (int& e : g) e = std::uniform_int_distribution<int>(0, group.order() - 1)(rng);
    State c = b;
    c.docks = applySymmetries(group, b.docks, g);
    std::vector<Eigen::Vector3d> up_c(static_cast<size_t>(n));
    for (int u = 0; u < n; ++u) {
      c.alpha[static_cast<size_t>(u)] = group.elements[static_cast<size_t>(g[static_cast<size_t>(u)])].axis_sign * b.alpha[static_cast<size_t>(u)];
      up_c[static_cast<size_t>(u)] = upIn(group, g[static_cast<size_t>(u)], up_b[static_cast<size_t>(u)]);
    }
    std::shuffle(c.docks.begin(), c.docks.end(), rng);
    std::vector<int> identity(static_cast<size_t>(n));
    std::iota(identity.begin(), identity.end(), 0);
    const bool brute = mapsOnto(group, keys.elements(), a, c, identity, &up_a, &up_c);
    (brute ? same : different)++;
    const bool keyed = keys.redescribed(connectionsOf(a.docks), a.alpha, up_a) == keys.redescribed(connectionsOf(c.docks), c.alpha, up_c);
    EXPECT_EQ(keyed, brute) << "seed " << seed << " trial " << trial << " brute force says " << (brute ? "the same" : "different")
                            << "\n  " << text(a) << "\n  " << text(c);
  }
  EXPECT_GT(same, 250);
  EXPECT_GT(different, 100);
  // Indices are kept: two free modules lying differently, swapped, are another relaxed state.
  const std::vector<double> zero = {0.0, 0.0};
  EXPECT_NE(keys.redescribed({}, zero, {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()}),
            keys.redescribed({}, zero, {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ()}));
}

}  // namespace
}  // namespace m2r::planner
