#include "m2r/topology/enumeration.hpp"

#include <Eigen/LU>
#include <cstring>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "m2r/topology/collision.hpp"
#include "m2r/topology/docking.hpp"
#include "m2r/topology/errors.hpp"
#include "dock_traversal.hpp"

namespace m2r {

// Exact counts of closed-form completions exceed 64 bits in intermediate products.
__extension__ typedef unsigned __int128 u128;

const char* levelName(EnumerationLevel level) {
  switch (level) {
    case EnumerationLevel::Descriptions: return "descriptions";
    case EnumerationLevel::CollisionFree: return "collision_free";
    case EnumerationLevel::NonIsomorphic: return "non_isomorphic";
    case EnumerationLevel::Feasible: return "feasible";
  }
  return "?";
}

EnumerationLevel parseLevel(const std::string& name) {
  for (auto l : {EnumerationLevel::Descriptions, EnumerationLevel::CollisionFree, EnumerationLevel::NonIsomorphic,
                 EnumerationLevel::Feasible})
    if (name == levelName(l)) return l;
  throw InputError("--level: unknown level '" + name +
                   "' (expected descriptions, collision_free, non_isomorphic or feasible)");
}

EnumerationCounts& EnumerationCounts::operator+=(const EnumerationCounts& o) {
  descriptions += o.descriptions;
  collision_free += o.collision_free;
  non_isomorphic += o.non_isomorphic;
  feasible += o.feasible;
  rings += o.rings;
  return *this;
}

void EnumerationStats::merge(const EnumerationStats& o) {
  for (const auto& [k, v] : o.dof) dof[k] += v;
  for (const auto& [k, v] : o.branches) branches[k] += v;
  for (const auto& [k, v] : o.depth) depth[k] += v;
  for (const auto& [k, v] : o.margin_percent) margin_percent[k] += v;
  if (o.best && (!best || o.best->margin > best->margin)) best = o.best;
  if (o.worst && (!worst || o.worst->margin < worst->margin)) worst = o.worst;
}

std::uint64_t closedFormDescriptions(int n, int p, int a) {
  if (n < 1) return 0;
  // C(pn, n) / ((p-1)n + 1) exactly, in 128-bit arithmetic.
  u128 c = 1;
  for (int i = 1; i <= n; ++i) c = c * static_cast<unsigned>(p * n - n + i) / static_cast<unsigned>(i);
  c /= static_cast<unsigned>((p - 1) * n + 1);
  for (int i = 1; i < n; ++i) c *= static_cast<unsigned>(a);
  return static_cast<std::uint64_t>(c);
}

// ---------------------------------------------------------------------------------------------------------
// Tables built once per request.

namespace {
constexpr int kMaxSlots = 8;
// Largest disagreement between the static screen and the static torque function, relative to the motor
// rating, that still counts as agreement (both compute the same sums in double precision).
constexpr double kScreenTolerance = 1e-9;
constexpr int kMaxOrient = 8;
}  // namespace

struct Enumerator::Impl {
  int n = 0;
  int p = 0;                                   // passive slots per module
  std::vector<int> slot_face;
  std::vector<std::vector<int>> orients;       // per slot, allowed N (ascending)
  int S = 0, S2 = 0;                           // grid side and side^2
  int origin = 0;                              // linear index of the root's cell
  int delta[24][kMaxSlots] = {};               // linear cell offset of slot j's child for parent rotation r
  Eigen::Vector3i offset[24][kMaxSlots];       // same, as a vector (units of edge)
  std::int8_t child_rot[24][kMaxSlots][kMaxOrient] = {};
  int c0_delta[24] = {};                       // cell in front of the active face
  DockLabel close_dock[24];                    // dock that closes active -> module of relative rotation r
  bool gauge_ok[kMaxSlots][kMaxOrient] = {};
  std::vector<int> slot_type;                  // slots grouped by orientation count, for closed-form counts
  std::vector<int> type_orients;
  // pow_[t][c][k]: coefficient of x^k in T_t(x)^c, the number of ways to grow k modules into c free slots of
  // type t (with everything below them).
  std::vector<std::vector<std::vector<u128>>> pow_;
  Eigen::Vector3i up_of[24];                   // world-up direction (root frame) of a module of rotation r
};

namespace {

using Impl = Enumerator::Impl;

Eigen::Vector3i round3(const Eigen::Vector3d& v) {
  return Eigen::Vector3i(static_cast<int>(std::lround(v.x())), static_cast<int>(std::lround(v.y())),
                         static_cast<int>(std::lround(v.z())));
}

void buildTables(Impl& t, const ModuleSpec& spec, const ModuleSymmetryGroup& group, int n) {
  t.n = n;
  t.slot_face = passiveFaces(spec);
  t.p = static_cast<int>(t.slot_face.size());
  if (t.p < 1 || t.p > kMaxSlots)
    throw InputError(spec.source, 0, "enumeration supports 1 to " + std::to_string(kMaxSlots) + " passive faces, the module has " + std::to_string(t.p));
  for (int f : t.slot_face) {
    std::vector<int> o = spec.face(f).orientations;
    std::sort(o.begin(), o.end());
    o.erase(std::unique(o.begin(), o.end()), o.end());
    if (o.back() >= kMaxOrient)
      throw InputError(spec.source, 0, "enumeration supports orientations 0.." + std::to_string(kMaxOrient - 1));
    t.orients.push_back(o);
  }
  t.S = 2 * n + 3;
  t.S2 = t.S * t.S;
  t.origin = (n + 1) * (1 + t.S + t.S2);
  const auto& rots = latticeRotations();
  auto lin = [&](const Eigen::Vector3i& v) { return v.x() + t.S * v.y() + t.S2 * v.z(); };
  const double l = spec.edge;
  Eigen::Vector3i c0(0, 0, 0);
  for (int j = 0; j < t.p; ++j) {
    for (int N : t.orients[j]) {
      const Eigen::Isometry3d T_pc = T_active_passive(spec, t.slot_face[j], N).inverse();
      const int rc = latticeRotationIndex(T_pc.linear());
      const Eigen::Vector3i off = round3(T_pc.translation() / l);
      c0 = round3(T_active_passive(spec, t.slot_face[j], N).translation() / l);
      for (int r = 0; r < 24; ++r) {
        t.offset[r][j] = rots[r] * off;
        t.delta[r][j] = lin(t.offset[r][j]);
        t.child_rot[r][j][N] = static_cast<std::int8_t>(latticeRotationProduct(r, rc));
      }
      // Gauge: N is the smallest orientation the child's symmetries can give this dock.
      int best = N;
      for (int h = 0; h < group.order(); ++h) best = std::min(best, group.act(h, 0, {t.slot_face[j], N}).orientation);
      t.gauge_ok[j][N] = best == N;
    }
  }
  for (int r = 0; r < 24; ++r) {
    t.c0_delta[r] = lin(rots[r] * c0);
    t.up_of[r] = rots[r] * Eigen::Vector3i(0, 0, 1);
    t.close_dock[r] = {-1, 0};
  }
  // A module w in front of an active face closes a loop when its pose relative to the active module is a dock.
  for (int j = 0; j < t.p; ++j)
    for (int N : t.orients[j]) {
      const int r = latticeRotationIndex(T_active_passive(spec, t.slot_face[j], N).linear());
      if (t.close_dock[r].face < 0) t.close_dock[r] = {t.slot_face[j], N};
    }
  // Closed-form completion counts: T_t(x) = 1 + a_t x prod_j T_{type(j)}(x), iterated to degree n.
  std::vector<int> type_of_count;
  for (int j = 0; j < t.p; ++j) {
    const int a = static_cast<int>(t.orients[j].size());
    auto it = std::find(t.type_orients.begin(), t.type_orients.end(), a);
    if (it == t.type_orients.end()) {
      t.type_orients.push_back(a);
      t.slot_type.push_back(static_cast<int>(t.type_orients.size()) - 1);
    } else {
      t.slot_type.push_back(static_cast<int>(it - t.type_orients.begin()));
    }
  }
  using Poly = std::vector<u128>;
  const size_t D = static_cast<size_t>(n) + 1;
  auto mul = [&](const Poly& a, const Poly& b) {
    Poly c(D, 0);
    for (size_t i = 0; i < D; ++i)
      if (a[i])
        for (size_t k = 0; i + k < D; ++k) c[i + k] += a[i] * b[k];
    return c;
  };
  const size_t types = t.type_orients.size();
  std::vector<Poly> T(types, Poly(D, 0));
  for (auto& poly : T) poly[0] = 1;
  for (int it = 0; it <= n; ++it) {
    Poly prod(D, 0);
    prod[0] = 1;
    for (int j = 0; j < t.p; ++j) prod = mul(prod, T[static_cast<size_t>(t.slot_type[j])]);
    for (size_t ty = 0; ty < types; ++ty) {
      Poly next(D, 0);
      next[0] = 1;
      for (size_t k = 0; k + 1 < D; ++k) next[k + 1] = static_cast<unsigned>(t.type_orients[ty]) * prod[k];
      T[ty] = next;
    }
  }
  const size_t maxc = static_cast<size_t>(t.p) * static_cast<size_t>(n) + 1;
  t.pow_.assign(types, {});
  for (size_t ty = 0; ty < types; ++ty) {
    Poly cur(D, 0);
    cur[0] = 1;
    for (size_t c = 0; c <= maxc; ++c) {
      t.pow_[ty].push_back(cur);
      cur = mul(cur, T[ty]);
    }
  }
}

// Number of ways to grow exactly k more modules into the free slots counted by `type_count`.
std::uint64_t completions(const Impl& t, const int* type_count, int k) {
  const size_t types = t.type_orients.size();
  if (types == 1) return static_cast<std::uint64_t>(t.pow_[0][static_cast<size_t>(type_count[0])][static_cast<size_t>(k)]);
  std::vector<u128> acc = t.pow_[0][static_cast<size_t>(type_count[0])];
  for (size_t ty = 1; ty < types; ++ty) {
    const auto& b = t.pow_[ty][static_cast<size_t>(type_count[ty])];
    std::vector<u128> c(acc.size(), 0);
    for (size_t i = 0; i < acc.size(); ++i)
      for (size_t j = 0; i + j < acc.size(); ++j) c[i + j] += acc[i] * b[j];
    acc = c;
  }
  return static_cast<std::uint64_t>(acc[static_cast<size_t>(k)]);
}

bool boxesInside(const ModuleSpec& spec) {
  const double half = spec.edge / 2;
  for (const FrameSpec& f : spec.frames)
    for (const Box& b : f.boxes) {
      const Eigen::Vector3d hi = b.center.cwiseAbs() + (b.size / 2).array().matrix() -
                                 Eigen::Vector3d::Constant(spec.collision_margin);
      if (hi.maxCoeff() >= half - 1e-12 * spec.edge) return false;
    }
  return true;
}

// ---------------------------------------------------------------------------------------------------------
// The search: one per thread.

struct Mod {
  int rot = 0;
  int cell = 0;
  Eigen::Vector3i pos = Eigen::Vector3i::Zero();
  int parent = -1;
  int slot = -1;
  int N = 0;
  bool collided = false;
};

class Search {
 public:
  Search(const Impl& t, const EnumerationRequest& req, const ModuleSymmetryGroup& group,
         std::shared_ptr<const ModuleSpec> spec, bool boxes_inside)
      : t_(t), req_(req), group_(group), spec_(std::move(spec)), canon_(*spec_, group) {
    n_ = req.modules;
    mods_.resize(static_cast<size_t>(n_));
    owner_.assign(static_cast<size_t>(t.S * t.S2), -1);
    children_.assign(static_cast<size_t>(n_), std::vector<int>(static_cast<size_t>(t.p), -1));
    type_count_.assign(t.type_orients.size() + 1, 0);
    need_fcl_ = req.always_fcl || !boxes_inside;
    level_ = req.level;
    for (int i = 0; i < n_; ++i) ids_.push_back("m" + std::to_string(i + 1));
    reset();
  }

  void reset() {
    std::fill(owner_.begin(), owner_.end(), static_cast<std::int8_t>(-1));
    for (auto& c : children_) std::fill(c.begin(), c.end(), -1);
    std::fill(type_count_.begin(), type_count_.end(), 0);
    stack_.clear();
    path_.clear();
    collisions_ = 0;
    gauge_bad_ = 0;
    placed_ = 1;
    mods_[0] = Mod{};
    mods_[0].cell = t_.origin;
    owner_[static_cast<size_t>(t_.origin)] = 0;
    pushSlots(0);
  }

  // Planning: record the decision path of every state where module `cut` has just been placed.
  void plan(int cut, std::vector<std::vector<std::int8_t>>* shards, ShardResult* out) {
    cut_ = cut;
    shards_ = shards;
    out_ = out;
    reset();
    dfs();
    shards_ = nullptr;
  }

  std::optional<ShardResult> run(const std::vector<std::int8_t>& path, const std::atomic<bool>* stop) {
    ShardResult result;
    out_ = &result;
    stop_ = stop;
    cut_ = -1;
    reset();
    for (std::int8_t d : path) {
      const auto s = popSlot();
      if (d >= 0) place(s.first, s.second, d);
      path_.push_back(d);
    }
    dfs();
    out_ = nullptr;
    if (aborted_) return std::nullopt;
    return result;
  }

 private:
  // ---- state changes
  void pushSlots(int m) {
    for (int j = t_.p - 1; j >= 0; --j) {
      stack_.emplace_back(m, j);
      ++type_count_[static_cast<size_t>(t_.slot_type[static_cast<size_t>(j)])];
    }
  }
  std::pair<int, int> popSlot() {
    const auto s = stack_.back();
    stack_.pop_back();
    --type_count_[static_cast<size_t>(t_.slot_type[static_cast<size_t>(s.second)])];
    return s;
  }
  void unpopSlot(std::pair<int, int> s) {
    stack_.push_back(s);
    ++type_count_[static_cast<size_t>(t_.slot_type[static_cast<size_t>(s.second)])];
  }
  void place(int m, int j, int N) {
    const int k = placed_++;
    Mod& c = mods_[static_cast<size_t>(k)];
    const Mod& pm = mods_[static_cast<size_t>(m)];
    c.rot = t_.child_rot[pm.rot][j][N];
    c.cell = pm.cell + t_.delta[pm.rot][j];
    c.pos = pm.pos + t_.offset[pm.rot][j];
    c.parent = m;
    c.slot = j;
    c.N = N;
    c.collided = owner_[static_cast<size_t>(c.cell)] >= 0;
    if (c.collided) {
      ++collisions_;
    } else {
      owner_[static_cast<size_t>(c.cell)] = static_cast<std::int8_t>(k);
    }
    if (!t_.gauge_ok[j][N]) ++gauge_bad_;
    children_[static_cast<size_t>(m)][static_cast<size_t>(j)] = k;
    pushSlots(k);
  }
  void unplace() {
    const int k = --placed_;
    const Mod& c = mods_[static_cast<size_t>(k)];
    for (int j = 0; j < t_.p; ++j) popSlot();
    children_[static_cast<size_t>(c.parent)][static_cast<size_t>(c.slot)] = -1;
    if (c.collided) {
      --collisions_;
    } else {
      owner_[static_cast<size_t>(c.cell)] = -1;
    }
    if (!t_.gauge_ok[c.slot][c.N]) --gauge_bad_;
  }

  bool stopRequested() {
    if (aborted_) return true;
    if (stop_ && (poll_++ & 1023) == 0 && stop_->load(std::memory_order_relaxed)) aborted_ = true;
    return aborted_;
  }

  // ---- the search
  void dfs() {
    if (stopRequested()) return;
    const int r = n_ - placed_;
    if (r == 0) {
      ++out_->counts.descriptions;
      if (collisions_ == 0 && finishTree()) ++out_->counts.collision_free;
      return;
    }
    if (stack_.empty()) return;
    if (r == 1 && !req_.explicit_descriptions) {
      lastModule();
      return;
    }
    const auto s = popSlot();
    if (!stack_.empty()) {
      path_.push_back(-1);
      dfs();
      path_.pop_back();
    }
    const auto [m, j] = s;
    const int cell = mods_[static_cast<size_t>(m)].cell + t_.delta[mods_[static_cast<size_t>(m)].rot][j];
    for (int N : t_.orients[static_cast<size_t>(j)]) {
      if (owner_[static_cast<size_t>(cell)] >= 0 && !req_.explicit_descriptions) {
        // Every completion of this branch collides: count them without growing them.
        for (int jj = 0; jj < t_.p; ++jj) ++type_count_[static_cast<size_t>(t_.slot_type[static_cast<size_t>(jj)])];
        out_->counts.descriptions += completions(t_, type_count_.data(), r - 1);
        for (int jj = 0; jj < t_.p; ++jj) --type_count_[static_cast<size_t>(t_.slot_type[static_cast<size_t>(jj)])];
        continue;
      }
      place(m, j, N);
      path_.push_back(static_cast<std::int8_t>(N));
      if (shards_ && placed_ == cut_) {
        shards_->push_back(path_);
      } else {
        dfs();
      }
      path_.pop_back();
      unplace();
    }
    unpopSlot(s);
  }

  // The last module goes into one of the free slots (all others stay free).
  void lastModule() {
    const bool listing_cf = req_.list && level_ == EnumerationLevel::CollisionFree;
    for (size_t idx = 0; idx < stack_.size(); ++idx) {
      const auto [m, j] = stack_[idx];
      const auto& orients = t_.orients[static_cast<size_t>(j)];
      out_->counts.descriptions += orients.size();
      if (collisions_ > 0) continue;
      const Mod& pm = mods_[static_cast<size_t>(m)];
      const int cell = pm.cell + t_.delta[pm.rot][j];
      if (owner_[static_cast<size_t>(cell)] >= 0) continue;
      for (int N : orients) {
        const bool want_tree = level_ >= EnumerationLevel::NonIsomorphic && gauge_bad_ == 0 && t_.gauge_ok[j][N];
        if (!need_fcl_ && !listing_cf && !want_tree) {
          ++out_->counts.collision_free;
          continue;
        }
        // The slot stays on the stack meanwhile: nothing below reads it.
        place(m, j, N);
        if (finishTree()) ++out_->counts.collision_free;
        unplace();
      }
    }
  }

  TreeDescription& currentTree() {
    tree_.parent.resize(static_cast<size_t>(n_));
    tree_.dock.resize(static_cast<size_t>(n_));
    for (int i = 0; i < n_; ++i) {
      tree_.parent[i] = mods_[static_cast<size_t>(i)].parent;
      tree_.dock[i] = i == 0 ? DockLabel{} : DockLabel{t_.slot_face[static_cast<size_t>(mods_[i].slot)], mods_[i].N};
    }
    return tree_;
  }

  bool fclCollisionFree() {
    const Assembly a = treeAssembly(spec_, currentTree(), 0, Eigen::Isometry3d::Identity(), "fcl");
    const KinematicTree kt = buildKinematicTree(a);
    KinematicsData data(kt);
    forwardKinematics(kt, data, Eigen::VectorXd::Zero(n_));
    CollisionChecker checker(kt);
    CollisionRequest creq;
    creq.first_only = true;
    return !checker.check(data, creq).collision;
  }

  // A complete tree in distinct cells. Returns whether it is collision-free; does the work of the higher levels.
  bool finishTree() {
    if (need_fcl_ && !fclCollisionFree()) return false;
    if (level_ == EnumerationLevel::CollisionFree && req_.list) {
      const TreeDescription& t = currentTree();
      FoundAssembly f;
      f.slots = slotString(plainCode(*spec_, t));
      f.assembly = treeAssembly(spec_, t, 0, upright(), "n" + std::to_string(n_) + "-tree:" + f.slots);
      out_->found.push_back(std::move(f));
    }
    if (level_ < EnumerationLevel::NonIsomorphic || gauge_bad_ != 0) return true;
    const TreeDescription& t = currentTree();
    checkRing(t);
    if (!canon_.isCanonical(t)) return true;
    ++out_->counts.non_isomorphic;
    ++out_->stats.dof[n_];
    if (level_ == EnumerationLevel::NonIsomorphic) {
      if (req_.list) {
        FoundAssembly f;
        f.slots = slotString(plainCode(*spec_, t));
        f.assembly = treeAssembly(spec_, t, 0, upright(), "n" + std::to_string(n_) + "-tree:" + f.slots);
        out_->found.push_back(std::move(f));
      }
      return true;
    }
    checkFeasible(t);
    return true;
  }

  Eigen::Isometry3d upright() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0, 0, spec_->edge / 2);
    return T;
  }

  void checkRing(const TreeDescription& t) {
    const int cell = mods_[0].cell + t_.c0_delta[mods_[0].rot];
    const int w = owner_[static_cast<size_t>(cell)];
    if (w < 0) return;
    const int rel = latticeRotationProduct(latticeRotationInverse(mods_[0].rot), mods_[static_cast<size_t>(w)].rot);
    const DockLabel d = t_.close_dock[rel];
    if (d.face < 0) return;
    int slot = -1;
    for (int j = 0; j < t_.p; ++j)
      if (t_.slot_face[static_cast<size_t>(j)] == d.face) slot = j;
    if (children_[static_cast<size_t>(w)][static_cast<size_t>(slot)] >= 0) return;
    RingDescription ring{t, w, d};
    if (!canon_.isCanonicalRing(ring)) return;
    ++out_->counts.rings;
    ++out_->stats.dof[n_ - loopRank(ring)];
    if (req_.list && level_ == EnumerationLevel::NonIsomorphic) {
      FoundAssembly f;
      f.kind = FoundAssembly::Kind::Ring;
      f.slots = slotString(plainCode(*spec_, t));
      f.assembly = ringAssembly(spec_, ring, upright(), "n" + std::to_string(n_) + "-ring:" + f.slots);
      out_->found.push_back(std::move(f));
    }
  }

  // Rank of the loop's joint twists at zero angles (root frame): the loop removes that many DOF.
  int loopRank(const RingDescription& ring) const {
    std::vector<int> loop;
    for (int m = ring.closing_module; m >= 0; m = ring.tree.parent[m]) loop.push_back(m);
    Eigen::MatrixXd J(6, static_cast<long>(loop.size()));
    const auto& rots = latticeRotations();
    for (size_t i = 0; i < loop.size(); ++i) {
      const Mod& md = mods_[static_cast<size_t>(loop[i])];
      const Eigen::Matrix3d R = rots[md.rot].cast<double>();
      const Eigen::Vector3d w = R * spec_->joint.axis;
      const Eigen::Vector3d p = R * spec_->joint.point + md.pos.cast<double>() * spec_->edge;
      J.col(static_cast<long>(i)) << -w.cross(p), w;
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(J);
    lu.setThreshold(1e-9);
    return static_cast<int>(lu.rank());
  }

  // Mass and first moment (root frame, at zero angles) of every module's subtree and of the U_b side of
  // every joint, for the static screen.
  void computeMoments(const TreeDescription& t) {
    const auto& rots = latticeRotations();
    const double l = spec_->edge;
    sub_m_.assign(static_cast<size_t>(n_), 0.0);
    sub_h_.assign(static_cast<size_t>(n_), Eigen::Vector3d::Zero());
    bs_m_.assign(static_cast<size_t>(n_), 0.0);
    bs_h_.assign(static_cast<size_t>(n_), Eigen::Vector3d::Zero());
    size_.assign(static_cast<size_t>(n_), 1);
    axis_.resize(static_cast<size_t>(n_));
    point_.resize(static_cast<size_t>(n_));
    for (int j = 0; j < n_; ++j) {
      const Mod& md = mods_[static_cast<size_t>(j)];
      const Eigen::Matrix3d R = rots[md.rot].cast<double>();
      const Eigen::Vector3d p = md.pos.cast<double>() * l;
      const FrameSpec& fa = spec_->frames[0];
      const FrameSpec& fb = spec_->frames[1];
      bs_m_[j] = fb.mass;
      bs_h_[j] = fb.mass * (p + R * fb.com);
      sub_m_[j] = fa.mass;
      sub_h_[j] = fa.mass * (p + R * fa.com);
      axis_[j] = R * spec_->joint.axis;
      point_[j] = p + R * spec_->joint.point;
    }
    // Children come after their parent in preorder: accumulate from the back.
    for (int j = n_ - 1; j >= 0; --j) {
      sub_m_[j] += bs_m_[j];
      sub_h_[j] += bs_h_[j];
      if (j > 0) {
        const int pj = t.parent[j];
        bs_m_[pj] += sub_m_[j];
        bs_h_[pj] += sub_h_[j];
        size_[pj] += size_[j];
      }
    }
  }

  // Screened static torques |tau| (N m, module order) with base b and world up `up` (root frame).
  double screen(int b, const Eigen::Vector3d& up, Eigen::VectorXd& tau_abs) const {
    const Eigen::Vector3d g = -9.81 * up;
    tau_abs.resize(n_);
    const double M = sub_m_[0];
    const Eigen::Vector3d& H = sub_h_[0];
    for (int m = 0; m < n_; ++m) {
      // The far side of joint m is its U_b side unless the base sits there (strictly inside m's subtree).
      const bool base_below = b > m && b < m + size_[static_cast<size_t>(m)];
      const double ms = base_below ? M - bs_m_[m] : bs_m_[m];
      const Eigen::Vector3d hs = base_below ? Eigen::Vector3d(H - bs_h_[m]) : bs_h_[m];
      tau_abs[m] = std::abs(g.dot(axis_[m].cross(hs - ms * point_[m])));
    }
    return tau_abs.maxCoeff() / spec_->joint.effort;
  }

  // The assembly with base b re-described by symmetry h (so that its own frame stands upright), with
  // the derived fields finalizeAssembly() would fill (same traversal), without its checks: the tree is
  // known to be valid. enumeration_test checks it against finalizeAssembly().
  Assembly baseAssembly(const TreeDescription& t, int b, int h) const {
    Assembly a;
    a.spec = spec_;
    a.ids = ids_;
    a.base = b;
    a.T_world_base = upright();
    a.name = "n" + std::to_string(n_);
    for (int i = 1; i < n_; ++i) {
      DockLabel d = t.dock[i];
      if (h != 0 && i == b) d = group_.act(h, 0, d);
      if (h != 0 && t.parent[i] == b) d = group_.act(0, h, d);
      a.connections.push_back(connectionOf({i, t.parent[i], d}));
    }
    fillDerived(a, b, h);
    return a;
  }

  void fillDerived(Assembly& a, int b, int h) const {
    const auto& rots = latticeRotations();
    const int n = a.size();
    detail::traverseDocks(a, b, [&a](int, int k, int, bool discovers) {
      if (discovers) a.tree_connections.push_back(k);
    });
    // Poses from the lattice: module j at rotation R_j, cell pos_j in the root frame; the base's frame is
    // re-described by G_h.
    const Mod& mb = mods_[static_cast<size_t>(b)];
    const Eigen::Matrix3i Rb = rots[mb.rot] * rots[group_.elements[h].rotation];
    a.T_base_module0.resize(static_cast<size_t>(n));
    a.cells.resize(static_cast<size_t>(n));
    for (int j = 0; j < n; ++j) {
      const Mod& md = mods_[static_cast<size_t>(j)];
      const Eigen::Matrix3i Rj = j == b ? Rb : rots[md.rot];
      const Eigen::Vector3i cell = Rb.transpose() * (md.pos - mb.pos);
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = (Rb.transpose() * Rj).cast<double>();
      T.translation() = cell.cast<double>() * spec_->edge;
      a.T_base_module0[j] = T;
      a.cells[j] = cell;
    }
  }

  // Calls the static torque function for one candidate; returns max |tau| / rating and |tau| in tau_abs.
  double confirm(const TreeDescription& t, int b, int h, Eigen::VectorXd& tau_abs) {
    const KinematicTree kt = buildKinematicTree(std::make_shared<const Assembly>(baseAssembly(t, b, h)));
    req_.static_torques(kt, tau_);
    ++out_->static_checks;
    if (tau_.size() != n_)
      throw std::logic_error("static torque function returned " + std::to_string(tau_.size()) + " torques for " +
                             std::to_string(n_) + " modules");
    tau_abs = tau_.cwiseAbs();
    return tau_abs.maxCoeff() / spec_->joint.effort;
  }

  void checkFeasible(const TreeDescription& t) {
    const auto& rots = latticeRotations();
    computeMoments(t);
    // Candidate placements: a base and one of its symmetric re-descriptions with a distinct world up,
    // every module at or above the base's level.
    using Candidate = CandidateSlot;
    std::vector<Candidate>& cands = cands_;
    cands.clear();
    for (int b = 0; b < n_; ++b) {
      const Mod& mb = mods_[static_cast<size_t>(b)];
      ups_seen_.clear();
      for (int h = 0; h < group_.order(); ++h) {
        const Eigen::Vector3i up = rots[mb.rot] * rots[group_.elements[h].rotation] * Eigen::Vector3i(0, 0, 1);
        if (std::find(ups_seen_.begin(), ups_seen_.end(), up) != ups_seen_.end()) continue;
        ups_seen_.push_back(up);
        bool above = true;
        for (int j = 0; j < n_ && above; ++j) above = (mods_[static_cast<size_t>(j)].pos - mb.pos).dot(up) >= 0;
        if (above) cands.push_back({b, h, screen(b, up.cast<double>(), screened_)});
      }
    }
    if (cands.empty()) return;
    // The screen computes the same static torques from subtree moments; the model (the static torque
    // function) decides. Confirm the best screened candidate; if the model and the screen disagree by more
    // than kScreenTolerance (or on request), ask the model about every candidate.
    size_t pick = 0;
    for (size_t c = 1; c < cands.size(); ++c)
      if (cands[c].screened < cands[pick].screened - 2 * kScreenTolerance) pick = c;
    double best_ratio = confirm(t, cands[pick].b, cands[pick].h, confirmed_);
    int best_base = cands[pick].b, best_h = cands[pick].h;
    screen(cands[pick].b, (rots[mods_[static_cast<size_t>(best_base)].rot] * rots[group_.elements[best_h].rotation] *
                           Eigen::Vector3i(0, 0, 1)).cast<double>(), screened_);
    const bool agree = (confirmed_ - screened_).cwiseAbs().maxCoeff() <= kScreenTolerance * spec_->joint.effort;
    bool mismatch = !agree;
    if (!agree || req_.verify_static_screen) {
      best_base = -1;
      for (const Candidate& c : cands) {
        const double r = confirm(t, c.b, c.h, confirmed_);
        const Eigen::Vector3i up = rots[mods_[static_cast<size_t>(c.b)].rot] * rots[group_.elements[c.h].rotation] * Eigen::Vector3i(0, 0, 1);
        screen(c.b, up.cast<double>(), screened_);
        if ((confirmed_ - screened_).cwiseAbs().maxCoeff() > kScreenTolerance * spec_->joint.effort) mismatch = true;
        if (best_base < 0 || r < best_ratio - 2 * kScreenTolerance) {
          best_ratio = r;
          best_base = c.b;
          best_h = c.h;
        }
      }
    }
    if (mismatch) ++out_->screen_mismatches;
    if (best_base < 0 || best_ratio > 1.0) return;
    ++out_->counts.feasible;
    const double margin = 1.0 - best_ratio;
    // Distributions over the undirected module tree.
    std::vector<int> degree(static_cast<size_t>(n_), 0);
    std::vector<std::vector<int>> adj(static_cast<size_t>(n_));
    for (int i = 1; i < n_; ++i) {
      ++degree[static_cast<size_t>(i)];
      ++degree[static_cast<size_t>(t.parent[i])];
      adj[static_cast<size_t>(i)].push_back(t.parent[i]);
      adj[static_cast<size_t>(t.parent[i])].push_back(i);
    }
    const int branches = static_cast<int>(std::count(degree.begin(), degree.end(), 1));
    std::vector<int> dist(static_cast<size_t>(n_), -1);
    std::vector<int> queue{best_base};
    dist[static_cast<size_t>(best_base)] = 0;
    for (size_t q = 0; q < queue.size(); ++q)
      for (int v : adj[static_cast<size_t>(queue[q])])
        if (dist[static_cast<size_t>(v)] < 0) {
          dist[static_cast<size_t>(v)] = dist[static_cast<size_t>(queue[q])] + 1;
          queue.push_back(v);
        }
    EnumerationStats& st = out_->stats;
    ++st.branches[branches];
    ++st.depth[*std::max_element(dist.begin(), dist.end())];
    ++st.margin_percent[std::min(95, static_cast<int>(std::floor(margin * 20.0)) * 5)];
    const std::string slots = slotString(plainCode(*spec_, t));
    const NotableAssembly note{slots, best_base, best_h, margin};
    if (!st.best || margin > st.best->margin) st.best = note;
    if (!st.worst || margin < st.worst->margin) st.worst = note;
    if (req_.list) {
      FoundAssembly f;
      f.slots = slots;
      f.margin = margin;
      f.assembly = baseAssembly(t, best_base, best_h);
      f.assembly.name = "n" + std::to_string(n_) + "-tree:" + slots;
      out_->found.push_back(std::move(f));
    }
  }

  const Impl& t_;
  const EnumerationRequest& req_;
  const ModuleSymmetryGroup& group_;
  std::shared_ptr<const ModuleSpec> spec_;
  CanonicalForm canon_;
  EnumerationLevel level_;
  int n_ = 0;
  bool need_fcl_ = false;
  std::vector<Mod> mods_;
  std::vector<std::int8_t> owner_;
  std::vector<std::vector<int>> children_;
  std::vector<int> type_count_;
  std::vector<std::pair<int, int>> stack_;
  std::vector<std::int8_t> path_;
  int placed_ = 1;
  int collisions_ = 0;
  int gauge_bad_ = 0;
  int cut_ = -1;
  std::vector<std::vector<std::int8_t>>* shards_ = nullptr;
  ShardResult* out_ = nullptr;
  const std::atomic<bool>* stop_ = nullptr;
  unsigned poll_ = 0;
  bool aborted_ = false;
  TreeDescription tree_;
  Eigen::VectorXd tau_, screened_, confirmed_;
  std::vector<std::string> ids_;
  std::vector<double> sub_m_, bs_m_;
  std::vector<Eigen::Vector3d> sub_h_, bs_h_, axis_, point_;
  std::vector<int> size_;
  struct CandidateSlot {
    int b, h;
    double screened;
  };
  std::vector<CandidateSlot> cands_;
  std::vector<Eigen::Vector3i> ups_seen_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------------------

Enumerator::Enumerator(std::shared_ptr<const ModuleSpec> spec, EnumerationRequest request)
    : spec_(std::move(spec)), request_(std::move(request)) {
  if (!spec_) throw std::invalid_argument("Enumerator: no module spec");
  if (request_.modules < 1 || request_.modules > 15)
    throw InputError("--modules: expected 1..15 modules, got " + std::to_string(request_.modules));
  if (request_.level == EnumerationLevel::Feasible && !request_.static_torques)
    throw std::invalid_argument("Enumerator: level feasible needs a static torque function");
  group_ = deriveModuleSymmetry(*spec_);
  boxes_inside_cells_ = boxesInside(*spec_);
  impl_ = std::make_unique<Impl>();
  buildTables(*impl_, *spec_, group_, request_.modules);
  const int n = request_.modules;
  int cut = request_.shard_modules;
  // Automatic cut: 12, 192, 3520 or 69120 shards (cut 2..5 for M²rBot); a few thousand keep two threads
  // busy to the end and checkpoints small.
  if (cut == 0) cut = n >= 10 ? 5 : std::clamp(n - 3, 2, 4);
  Search search(*impl_, request_, group_, spec_, boxes_inside_cells_);
  // Shards only make sense when there is a search below them (at least two modules left to place).
  search.plan(cut >= 2 && cut <= n - 2 ? cut : -1, &shards_, &prelude_);
}

Enumerator::~Enumerator() = default;

std::optional<ShardResult> Enumerator::runShard(int shard, const std::atomic<bool>* stop) const {
  if (shard < 0 || shard >= numShards())
    throw std::out_of_range("Enumerator::runShard: shard " + std::to_string(shard) + " of " + std::to_string(numShards()));
  Search search(*impl_, request_, group_, spec_, boxes_inside_cells_);
  return search.run(shards_[static_cast<size_t>(shard)], stop);
}

std::string Enumerator::planFingerprint() const {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](std::uint64_t v) {
    h ^= v;
    h *= 1099511628211ull;
  };
  for (const auto& s : shards_) {
    mix(s.size());
    for (auto d : s) mix(static_cast<std::uint64_t>(d + 1));
  }
  std::ostringstream os;
  os << spec_->name << "/n" << request_.modules << "/" << levelName(request_.level) << (request_.list ? "/list" : "")
     << "/g" << group_.order() << "/shards" << shards_.size() << "/" << std::hex << h;
  return os.str();
}

ShardResult mergeResults(const std::vector<const ShardResult*>& parts) {
  ShardResult out;
  for (const ShardResult* p : parts) {
    out.counts += p->counts;
    out.stats.merge(p->stats);
    out.static_checks += p->static_checks;
    out.screen_mismatches += p->screen_mismatches;
    out.found.insert(out.found.end(), p->found.begin(), p->found.end());
  }
  return out;
}

ShardResult runEnumeration(const Enumerator& e, const std::vector<int>& shards_in, const RunOptions& options,
                           const EnumerationCallbacks& callbacks) {
  std::vector<int> shards = shards_in;
  if (shards.empty())
    for (int i = 0; i < e.numShards(); ++i) shards.push_back(i);
  const int threads = options.threads > 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::optional<ShardResult>> results(shards.size());
  std::atomic<size_t> next{0};
  std::mutex mu;
  int done = 0;
  std::exception_ptr error;
  auto worker = [&]() {
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= shards.size()) return;
      if (options.stop && options.stop->load()) return;
      std::optional<ShardResult> r;
      try {
        r = e.runShard(shards[i], options.stop);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
        return;
      }
      if (!r) return;
      std::lock_guard<std::mutex> lock(mu);
      if (callbacks.on_shard_done) callbacks.on_shard_done(shards[i], *r);
      if (!options.keep_found) r->found.clear();
      results[i] = std::move(r);
      ++done;
      if (callbacks.on_progress) callbacks.on_progress(done, static_cast<int>(shards.size()));
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  std::vector<const ShardResult*> parts;
  for (const auto& r : results)
    if (r) parts.push_back(&*r);
  return mergeResults(parts);
}

}  // namespace m2r
