// The depth-first search of the enumeration (docs/enumeration.md §4): grows a description one decision
// at a time in preorder, keeps occupied lattice cells in a fixed grid, counts colliding branches in closed
// form and hands every complete tree in distinct cells to the higher levels.
#include <algorithm>
#include <stdexcept>

#include "enumeration_internal.hpp"
#include "m2r/topology/collision.hpp"
#include "m2r/topology/forward_kinematics.hpp"

namespace m2r::detail {

Search::Search(const Enumerator::Impl& t, const EnumerationRequest& req, const ModuleSymmetryGroup& group,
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

void Search::reset() {
  floor_ws_.reset();  // each shard (and the prelude) starts the floor verdict function afresh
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

void Search::plan(int cut, std::vector<std::vector<std::int8_t>>* shards, ShardResult* out) {
  cut_ = cut;
  shards_ = shards;
  out_ = out;
  reset();
  dfs();
  shards_ = nullptr;
}

ShardResult Search::run(const std::vector<std::int8_t>& path, const TerminationCondition& termination) {
  ShardResult result;
  out_ = &result;
  termination_ = &termination;
  aborted_ = false;
  poll_ = 0;
  cut_ = -1;
  reset();
  for (std::int8_t d : path) {
    const auto s = popSlot();
    if (d >= 0) place(s.first, s.second, d);
    path_.push_back(d);
  }
  dfs();
  out_ = nullptr;
  termination_ = nullptr;
  if (aborted_) {
    ShardResult stopped;
    stopped.status = RunStatus::Stopped;
    return stopped;
  }
  return result;
}

// Every lattice index goes through here. The tables guarantee that it stays in the grid (each dock is one
// cell, the grid reaches n + 1 cells from the root); the check makes sure no module file can make the search
// write outside it.
static inline size_t checkedCell(int cell, size_t grid) {
  if (static_cast<size_t>(cell) >= grid) [[unlikely]]
    throw std::logic_error("enumeration: lattice cell " + std::to_string(cell) + " outside the grid of " +
                           std::to_string(grid) + " cells");
  return static_cast<size_t>(cell);
}

void Search::pushSlots(int m) {
  for (int j = t_.p - 1; j >= 0; --j) {
    stack_.emplace_back(m, j);
    ++type_count_[static_cast<size_t>(t_.slot_type[static_cast<size_t>(j)])];
  }
}

std::pair<int, int> Search::popSlot() {
  const auto s = stack_.back();
  stack_.pop_back();
  --type_count_[static_cast<size_t>(t_.slot_type[static_cast<size_t>(s.second)])];
  return s;
}

void Search::unpopSlot(std::pair<int, int> s) {
  stack_.push_back(s);
  ++type_count_[static_cast<size_t>(t_.slot_type[static_cast<size_t>(s.second)])];
}

void Search::place(int m, int j, int N) {
  const int k = placed_++;
  Mod& c = mods_[static_cast<size_t>(k)];
  const Mod& pm = mods_[static_cast<size_t>(m)];
  c.rot = t_.child_rot[pm.rot][j][N];
  c.cell = static_cast<int>(checkedCell(pm.cell + t_.delta[pm.rot][j], owner_.size()));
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

void Search::unplace() {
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

bool Search::stopRequested() {
  if (aborted_) return true;
  if (termination_ && (poll_++ & 1023) == 0 && termination_->eval()) aborted_ = true;
  return aborted_;
}

void Search::dfs() {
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
  const Mod& pm = mods_[static_cast<size_t>(m)];
  const size_t cell = checkedCell(pm.cell + t_.delta[pm.rot][j], owner_.size());
  for (int N : t_.orients[static_cast<size_t>(j)]) {
    if (owner_[cell] >= 0 && !req_.explicit_descriptions) {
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
void Search::lastModule() {
  const bool listing_cf = req_.list && level_ == EnumerationLevel::CollisionFree;
  for (size_t idx = 0; idx < stack_.size(); ++idx) {
    const auto [m, j] = stack_[idx];
    const auto& orients = t_.orients[static_cast<size_t>(j)];
    out_->counts.descriptions += orients.size();
    if (collisions_ > 0) continue;
    const Mod& pm = mods_[static_cast<size_t>(m)];
    if (owner_[checkedCell(pm.cell + t_.delta[pm.rot][j], owner_.size())] >= 0) continue;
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

TreeDescription& Search::currentTree() {
  tree_.parent.resize(static_cast<size_t>(n_));
  tree_.dock.resize(static_cast<size_t>(n_));
  for (int i = 0; i < n_; ++i) {
    const Mod& md = mods_[static_cast<size_t>(i)];
    tree_.parent[i] = md.parent;
    tree_.dock[i] = i == 0 ? DockLabel{} : DockLabel{t_.slot_face[static_cast<size_t>(md.slot)], md.N};
  }
  return tree_;
}

bool Search::fclCollisionFree() {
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
bool Search::finishTree() {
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
  if (req_.load_case == LoadCase::Cantilever) {
    checkFeasible(t);
  } else {
    checkFloor(t, nullptr);
  }
  return true;
}

Eigen::Isometry3d Search::upright() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0, 0, spec_->edge / 2);
  return T;
}

}  // namespace m2r::detail
