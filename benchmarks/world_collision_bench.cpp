// Collision of a world state (planner/include/m2r/planner/world_collision.hpp) on 50 free modules, beside
// FCL's own broadphase on the same boxes. docs/performance.md, "World collision".
//
// The world: 50 upright modules on a 2.5 x 2.5 m floor, 0.3 m apart on a 7-wide grid. Every iteration moves
// one module (round robin) to the next of 2 000 seeded poses (up to 0.05 m from its place along x and along
// y, up to 1 rad of yaw, motor angle 0: a free module drives with its joint at rest, and turning it dips a
// corner of U_b below the floor) and asks whether it collides: no collision, as in most of a planner's
// queries. In the queries that move the module inside the world (m2r/check, check_moving, check_module_at;
// fcl/self, moving), a moved module stays where it was moved until its next turn (every pose is its home
// plus an offset), so they see all 50 modules, each within 0.071 m of home; the probe queries (m2r/
// module_probe, fcl/probe) see the others at home.
//
// Names: m2r/<query>: check = WorldCollisionChecker::check() of the whole world (every pair, floor and
// edge); check_moving = check() with that module as `moving`; check_module_at = checkModuleAt() with the
// module ignored and placed at the pose (a new ModuleProbe per call); module_probe = one ModuleProbe per
// module made once with the others at home, checked at that module's poses (a drive's validity checker:
// one probe, many poses). fcl/<query>: what a program written against FCL alone does with the same shrunk
// boxes, one fcl::CollisionObjectd per box in a fcl::DynamicAABBTreeCollisionManagerd, with a callback that
// skips pairs of one module and stops at the first contact (module pairs only: no floor or edge test):
// self = the moved module's objects updated in the tree, then the tree's self-collision (check's module
// pairs); moving = the same update, then each of the module's boxes collided against the tree
// (check_moving's); probe = the tree of every module at home, never updated, and the module's boxes as
// objects outside it, placed at the pose and collided against the tree, the module's own boxes in the tree
// skipped (module_probe's query, answered by FCL's broadphase). Counter hits: share of iterations that found
// a collision (0 for this input, for every query).
#include <benchmark/benchmark.h>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <memory>
#include <random>
#include <vector>

#include "m2r/planner/builtin_spec.hpp"
#include "m2r/planner/world_collision.hpp"
#include "m2r/topology/module_pose.hpp"

namespace {

using namespace m2r;
using namespace m2r::planner;

constexpr int kModules = 50;
constexpr int kPoses = 2000;
constexpr std::uint64_t kSeed = 5;

Eigen::Isometry3d upright(const ModuleSpec& spec, double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, -spec.wheels.contacts[0].point.z());
  return T;
}

struct Input {
  WorldState world;  // every module at home
  struct Move {
    int module;
    Eigen::Isometry3d T;
    double alpha;
  };
  std::vector<Move> moves;
};

const Input& input() {
  static const Input in = [] {
    Input i;
    i.world.spec = builtinSpecPtr();
    i.world.floor = FloorSpec{2.5, 2.5};
    const ModuleSpec& spec = *i.world.spec;
    for (int m = 0; m < kModules; ++m)
      i.world.modules.push_back({"f" + std::to_string(m + 1), upright(spec, -1.0 + 0.3 * (m % 7), -1.0 + 0.3 * (m / 7), 0), 0.0});
    std::mt19937_64 rng(kSeed);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    for (int k = 0; k < kPoses; ++k) {
      const int m = k % kModules;
      const Eigen::Vector3d p = i.world.modules[static_cast<size_t>(m)].T_world_module.translation();
      const double dx = u(rng), dy = u(rng), yaw = 20 * u(rng), alpha = 0.0;
      i.moves.push_back({m, upright(spec, p.x() + dx, p.y() + dy, yaw), alpha});
    }
    return i;
  }();
  return in;
}

// The benchmark loop: each iteration asks `collides` about the next move (round robin over the 2 000);
// counter hits = the share of iterations that found a collision.
template <class Collides>
void runMoves(benchmark::State& state, Collides&& collides) {
  const Input& in = input();
  size_t k = 0;
  long hits = 0, n = 0;
  for (auto _ : state) {
    hits += collides(in.moves[k]) ? 1 : 0;
    k = (k + 1) % in.moves.size();
    ++n;
  }
  state.counters["hits"] = n ? static_cast<double>(hits) / static_cast<double>(n) : 0.0;
}

enum class M2rQuery { Check, CheckMoving, CheckModuleAt, ModuleProbe };

void BM_M2r(benchmark::State& state, M2rQuery query) {
  WorldState w = input().world;
  WorldCollisionChecker checker(*w.spec, w.floor, w.obstacles);
  if (query == M2rQuery::ModuleProbe) {
    std::vector<WorldCollisionChecker::ModuleProbe> probes;
    for (int m = 0; m < w.size(); ++m) probes.push_back(checker.probeModule(w, 0.0, {m}));
    runMoves(state, [&](const Input::Move& mv) { return probes[static_cast<size_t>(mv.module)].check(mv.T).collision; });
    return;
  }
  runMoves(state, [&](const Input::Move& mv) {
    WorldModule& m = w.modules[static_cast<size_t>(mv.module)];
    m.T_world_module = mv.T;
    m.alpha = mv.alpha;
    if (query == M2rQuery::Check) return checker.check(w).collision;
    if (query == M2rQuery::CheckMoving) return checker.check(w, {.moving = {mv.module}}).collision;
    return checker.checkModuleAt(w, mv.T, mv.alpha, {mv.module}).collision;
  });
}

// FCL alone: one collision object per shrunk box, tagged with its module.
struct FclWorld {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<std::vector<fcl::CollisionObjectd*>> of_module;
  std::vector<std::vector<std::pair<int, Eigen::Isometry3d>>> local;  // per module: (frame, T_frame_box)
  fcl::DynamicAABBTreeCollisionManagerd manager;

  explicit FclWorld(const WorldState& w) {
    const ModuleSpec& spec = *w.spec;
    of_module.resize(static_cast<size_t>(w.size()));
    local.resize(static_cast<size_t>(w.size()));
    for (int m = 0; m < w.size(); ++m) {
      for (int f = 0; f < static_cast<int>(spec.frames.size()); ++f) {
        for (const Box& b : spec.frames[static_cast<size_t>(f)].boxes) {
          const Eigen::Vector3d size = (b.size.array() - 2 * spec.collision_margin).max(1e-9).matrix();
          auto obj = std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Boxd>(size));
          obj->setUserData(reinterpret_cast<void*>(static_cast<intptr_t>(m)));
          Eigen::Isometry3d T_frame_box = Eigen::Isometry3d::Identity();
          T_frame_box.translation() = b.center;
          local[static_cast<size_t>(m)].push_back({f, T_frame_box});
          of_module[static_cast<size_t>(m)].push_back(obj.get());
          objects.push_back(std::move(obj));
        }
      }
      place(spec, m, w.modules[static_cast<size_t>(m)].T_world_module, w.modules[static_cast<size_t>(m)].alpha);
    }
    std::vector<fcl::CollisionObjectd*> all;
    for (auto& o : objects) all.push_back(o.get());
    manager.registerObjects(all);
    manager.setup();
  }
  void place(const ModuleSpec& spec, int m, const Eigen::Isometry3d& T, double alpha) {
    const auto& boxes = local[static_cast<size_t>(m)];
    for (size_t i = 0; i < boxes.size(); ++i) {
      fcl::CollisionObjectd* o = of_module[static_cast<size_t>(m)][i];
      const Eigen::Isometry3d X = moduleFramePose(spec, T, alpha, boxes[i].first) * boxes[i].second;
      o->setTransform(X.linear(), X.translation());
      o->computeAABB();
    }
  }
};

struct Hit {
  bool found = false;
};

// Contact between boxes of two different modules; stops at the first.
bool otherModule(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
  auto* hit = static_cast<Hit*>(data);
  if (a->getUserData() == b->getUserData()) return false;
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  if (fcl::collide(a, b, request, result) > 0) hit->found = true;
  return hit->found;
}

// Whether one of `boxes` (objects outside the tree or in it) meets a box of another module in the tree.
bool anyBoxCollides(fcl::DynamicAABBTreeCollisionManagerd& manager, const std::vector<fcl::CollisionObjectd*>& boxes) {
  Hit hit;
  for (fcl::CollisionObjectd* o : boxes) {
    manager.collide(o, &hit, otherModule);
    if (hit.found) break;
  }
  return hit.found;
}

enum class FclQuery { Self, Moving, Probe };

void BM_Fcl(benchmark::State& state, FclQuery query) {
  const ModuleSpec& spec = *input().world.spec;
  FclWorld fw(input().world);
  if (query == FclQuery::Probe) {
    // The probe's query: the tree of every module at home, never updated; the moving module's boxes are
    // objects of their own (tagged with its index, so that its boxes in the tree are skipped), placed at each
    // pose and collided against the tree.
    FclWorld moved(input().world);  // its objects are used outside any tree: one set of boxes per module
    runMoves(state, [&](const Input::Move& mv) {
      moved.place(spec, mv.module, mv.T, mv.alpha);
      return anyBoxCollides(fw.manager, moved.of_module[static_cast<size_t>(mv.module)]);
    });
    return;
  }
  runMoves(state, [&](const Input::Move& mv) {
    const std::vector<fcl::CollisionObjectd*>& boxes = fw.of_module[static_cast<size_t>(mv.module)];
    fw.place(spec, mv.module, mv.T, mv.alpha);
    fw.manager.update(boxes);
    if (query == FclQuery::Moving) return anyBoxCollides(fw.manager, boxes);
    Hit hit;
    fw.manager.collide(&hit, otherModule);
    return hit.found;
  });
}

BENCHMARK_CAPTURE(BM_M2r, check, M2rQuery::Check)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_M2r, check_moving, M2rQuery::CheckMoving)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_M2r, check_module_at, M2rQuery::CheckModuleAt)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_M2r, module_probe, M2rQuery::ModuleProbe)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Fcl, self, FclQuery::Self)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Fcl, moving, FclQuery::Moving)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Fcl, probe, FclQuery::Probe)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
