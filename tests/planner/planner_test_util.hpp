#pragma once
// Scene builders shared by the planner tests, the sequence-search profiling driver and the planning
// benchmark's upright draw (benchmarks/plan_search_profile.cpp and plan_benchmark.cpp, which add tests/planner to its include path as m2r_bench_dynamics
// does with tests/dynamics): the random start/goal pairs it profiles must be the ones
// tests/planner/sequence_test.cpp plans, so they are built by one copy of the code. Header only, no gtest.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <functional>
#include <map>
#include <utility>
#include <vector>

#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/planner/scene.hpp"
#include "m2r/topology/enumeration.hpp"
#include "m2r/topology/canonical.hpp"

namespace m2r::planner::test {

/// The built-in module type itself (defaultModuleSpec(), not owned): scenes built on it compare equal to
/// what the readers give for files that name no module file.
inline std::shared_ptr<const ModuleSpec> builtinSpec() {
  static const auto s = std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
  return s;
}

/// A dock of assembly(): module indices, the passive face by name, N.
struct Dock {
  int active, passive;
  std::string face;
  int orientation = 0;
};

/// An assembly of the built-in module type with modules `ids` (named after the first) and `docks`.
inline Assembly assembly(const std::vector<std::string>& ids, const std::vector<Dock>& docks = {}) {
  Assembly a;
  a.name = ids[0];
  a.spec = builtinSpec();
  a.ids = ids;
  for (const Dock& d : docks) {
    Connection c;
    c.active = d.active;
    c.passive = d.passive;
    c.face = a.spec->faceIndex(d.face);
    c.orientation = d.orientation;
    a.connections.push_back(c);
  }
  finalizeAssembly(a);
  return a;
}

/// `a` at (x, y, yaw) with joint angles `alpha` (empty: the scene's default, all zero).
inline PlacedAssembly placed(Assembly a, double x, double y, double yaw, Eigen::VectorXd alpha = {}) {
  PlacedAssembly pa;
  pa.assembly = std::move(a);
  pa.x = x;
  pa.y = y;
  pa.yaw = yaw;
  pa.alpha = std::move(alpha);
  return pa;
}

/// The stock module type, owned (shared by every scene of a test).
inline std::shared_ptr<const ModuleSpec> stockSpec() {
  static const auto s = std::make_shared<const ModuleSpec>(defaultModuleSpec());
  return s;
}

/// A one-module assembly named and identified `id`.
inline Assembly single(const std::shared_ptr<const ModuleSpec>& spec, const std::string& id) {
  Assembly a;
  a.name = id;
  a.spec = spec;
  a.ids = {id};
  finalizeAssembly(a);
  return a;
}

/// An empty scene on a square floor of side `size` m.
inline Scene sceneOf(const std::shared_ptr<const ModuleSpec>& spec, const std::string& name, double size = 2.0) {
  Scene s;
  s.name = name;
  s.spec = spec;
  s.floor.size_x = size;
  s.floor.size_y = size;
  return s;
}

/// Appends `a` at (x, y, yaw) with joint angles `alpha` (empty: all zero).
inline void place(Scene& s, Assembly a, double x, double y, double yaw, Eigen::VectorXd alpha = {}) {
  PlacedAssembly pa;
  if (alpha.size() == 0) alpha = Eigen::VectorXd::Zero(a.size());
  pa.assembly = std::move(a);
  pa.x = x;
  pa.y = y;
  pa.yaw = yaw;
  pa.alpha = alpha;
  s.assemblies.push_back(std::move(pa));
}

/// n free modules in rows of six near the bottom edge, ids f1..fn.
inline Scene freeModules(int n, const std::shared_ptr<const ModuleSpec>& spec = stockSpec(), double size = 2.0) {
  Scene s = sceneOf(spec, "free", size);
  for (int i = 0; i < n; ++i)
    place(s, single(spec, "f" + std::to_string(i + 1)), -0.75 + 0.3 * (i % 6), -0.45 - 0.3 * (i / 6), 0.0);
  finalizeScene(s);
  return s;
}

/// `a` alone at (0, 0.2), yaw 0, joint angles `alpha` (empty: all zero).
inline Scene oneAssembly(const Assembly& a, const std::string& name, const Eigen::VectorXd& alpha = {},
                         double size = 2.0) {
  Scene s = sceneOf(a.spec, name, size);
  place(s, a, 0, 0.2, 0, alpha);
  finalizeScene(s);
  return s;
}

/// A random tree of upright docks (every dock N = 0 onto C1, C2 or C3: what floorDock gives at zero angles),
/// ids prefixed, that finalizes (distinct cells) and stands on the floor; nullopt after 50 tries.
inline std::optional<Assembly> randomUprightTree(int n, std::mt19937_64& rng, const std::string& prefix,
                                                 double size = 2.0) {
  const auto spec = stockSpec();
  const std::vector<int> faces = passiveFaces(*spec);
  for (int attempt = 0; attempt < 50; ++attempt) {
    std::vector<LabelledDock> docks;
    std::vector<std::vector<char>> used(static_cast<size_t>(n), std::vector<char>(spec->faces.size(), 0));
    for (int i = 1; i < n; ++i) {
      std::vector<std::pair<int, int>> free;
      for (int j = 0; j < i; ++j)
        for (int f : faces)
          if (!used[static_cast<size_t>(j)][static_cast<size_t>(f)]) free.push_back({j, f});
      const auto [j, f] = free[std::uniform_int_distribution<size_t>(0, free.size() - 1)(rng)];
      used[static_cast<size_t>(j)][static_cast<size_t>(f)] = 1;
      docks.push_back({i, j, {f, 0}});
    }
    try {
      Assembly a = treeAssembly(spec, treeFromDocks(*spec, n, docks), 0, Eigen::Isometry3d::Identity(), prefix + "tree");
      for (auto& id : a.ids) id = prefix + id;
      finalizeAssembly(a);
      (void)oneAssembly(a, "probe", {}, size);  // throws when it does not stand
      return a;
    } catch (const std::exception&) {
    }
  }
  return std::nullopt;
}

// Contact statics of a tree resting on the floor at zero angles (the enumeration's floor load case).
inline dynamics::ContactStaticsResult floorVerdict(const KinematicTree& tree) {
  const dynamics::Model model = dynamics::buildModel(tree);
  dynamics::ContactStaticsData data(model);
  return dynamics::contactStatics(model, data, Eigen::VectorXd::Zero(model.nq));
}

// Every feasible tree of n built-in modules in the floor load case, in the enumeration's order whatever
// the timing of its shards: what `m2r enumerate --modules n --list` lists (collision-free, non-isomorphic,
// resting on its best base with s* <= 1), each named "n<n>-tree:<slot string>".
inline void forEachFeasibleTree(int n, const std::function<void(const Assembly&)>& visit) {
  EnumerationRequest req;
  req.modules = n;
  req.level = EnumerationLevel::Feasible;
  req.list = true;
  req.load_case = LoadCase::Floor;
  req.exact_load_ratio = false;
  req.gravity = dynamics::kStandardGravity;
  req.floor_verdict = [](const KinematicTree& tree, std::shared_ptr<void>&) {
    const dynamics::ContactStaticsResult r = floorVerdict(tree);
    return FloorVerdict{r.stable, r.load_ratio};
  };
  const Enumerator e(std::make_shared<const ModuleSpec>(defaultModuleSpec()), req);
  const auto offer = [&](const FoundAssembly& f) {
    if (f.kind == FoundAssembly::Kind::Tree) visit(f.assembly);
  };
  for (const FoundAssembly& f : e.prelude().found) offer(f);
  std::vector<int> shards(static_cast<size_t>(e.numShards()));
  for (int i = 0; i < e.numShards(); ++i) shards[static_cast<size_t>(i)] = i;
  RunOptions opt;
  opt.threads = 1;
  opt.keep_found = false;
  std::map<int, std::vector<FoundAssembly>> pending;
  int next = 0;
  EnumerationCallbacks cb;
  cb.on_shard_done = [&](int shard, const ShardResult& r) {
    pending[shard] = r.found;
    while (pending.count(next)) {
      for (const FoundAssembly& f : pending[next]) offer(f);
      pending.erase(next++);
    }
  };
  runEnumeration(e, shards, opt, cb);
}

}  // namespace m2r::planner::test
