// Rings (docs/enumeration.md §6): a collision-free tree closes a single loop when the cell in front of its
// root's active face holds a module whose pose relative to the root is a dock onto one of its free passive
// faces; the ring is counted once, at its canonical ring code.
#include <Eigen/LU>

#include "enumeration_internal.hpp"

namespace m2r::detail {

void Search::checkRing(const TreeDescription& t) {
  const int cell = mods_[0].cell + t_.c0_delta[mods_[0].rot];
  if (static_cast<size_t>(cell) >= owner_.size()) return;  // outside the grid: no module there
  const int w = owner_[static_cast<size_t>(cell)];
  if (w < 0) return;
  const int rel = latticeRotationProduct(latticeRotationInverse(mods_[0].rot), mods_[static_cast<size_t>(w)].rot);
  const DockLabel d = t_.close_dock[rel];
  if (d.face < 0) return;
  int slot = -1;
  for (int j = 0; j < t_.p; ++j)
    if (t_.slot_face[static_cast<size_t>(j)] == d.face) slot = j;
  if (slot < 0 || children_[static_cast<size_t>(w)][static_cast<size_t>(slot)] >= 0) return;
  RingDescription ring{t, w, d};
  if (!canon_.isCanonicalRing(ring)) return;
  ++out_->counts.rings;
  ++out_->stats.dof[n_ - loopRank(ring)];
  // Rings are judged on the floor (the LP takes the closing dock's wrench as free unknowns); the cantilever
  // and motion load cases do not judge them (docs/enumeration.md §5).
  if (level_ == EnumerationLevel::Feasible && req_.load_case == LoadCase::Floor) checkFloor(t, &ring);
  if (req_.list && level_ == EnumerationLevel::NonIsomorphic) {
    FoundAssembly f;
    f.kind = FoundAssembly::Kind::Ring;
    f.slots = slotString(plainCode(*spec_, t));
    f.assembly = ringAssembly(spec_, ring, upright(), "n" + std::to_string(n_) + "-ring:" + f.slots);
    out_->found.push_back(std::move(f));
  }
}

// Rank of the loop's joint twists at zero angles (root frame): the loop removes that many DOF.
int Search::loopRank(const RingDescription& ring) const {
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

}  // namespace m2r::detail
