// Feasibility in the cantilever load case (docs/enumeration.md §5): every base that can stand upright
// with no module below the floor is screened by static torques from subtree moments, and the static torque
// function (the dynamics model, passed in) decides about the best one, or about every one when the two
// disagree. Gravity comes with the request: this file knows no physical constant.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "dock_traversal.hpp"
#include "enumeration_internal.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::detail {

// Mass and first moment (root frame, at zero angles) of every module's subtree and of the U_b side of
// every joint, for the static screen.
void Search::computeMoments(const TreeDescription& t) {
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

// Orientation of the world frame in the root frame when module b, re-described by symmetry h, is the base
// standing upright (its frame is the world's, up to a translation: baseAssembly()).
Eigen::Matrix3d Search::baseRotation(int b, int h) const {
  const auto& rots = latticeRotations();
  return (rots[mods_[static_cast<size_t>(b)].rot] * rots[group_.elements[h].rotation]).cast<double>();
}

// Screened static torques |tau| (N m, module order) with base b and the world frame at R_root_world.
double Search::screen(int b, const Eigen::Matrix3d& R_root_world, Eigen::VectorXd& tau_abs) const {
  const Eigen::Vector3d g = R_root_world * req_.gravity;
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
Assembly Search::baseAssembly(const TreeDescription& t, int b, int h) const {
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

void Search::fillDerived(Assembly& a, int b, int h) const {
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
double Search::confirm(const TreeDescription& t, int b, int h, Eigen::VectorXd& tau_abs) {
  const KinematicTree kt = buildKinematicTree(std::make_shared<const Assembly>(baseAssembly(t, b, h)));
  req_.static_torques(kt, tau_);
  ++out_->static_checks;
  if (tau_.size() != n_)
    throw std::logic_error("static torque function returned " + std::to_string(tau_.size()) + " torques for " +
                           std::to_string(n_) + " modules");
  // A finite function of finite masses and lengths overflows only when the module file's numbers are too
  // large for double: bad input of that file, not an internal error.
  for (int j = 0; j < n_; ++j)
    if (!std::isfinite(tau_[j]))
      throw InputError(spec_->source, 0,
                       "the static holding torque of joint " + std::to_string(j + 1) + " in an assembly of " + std::to_string(n_) +
                           " modules overflows (" + formatNumber(tau_[j]) +
                           " N·m): the module's masses and lengths are too large for the torque to be computed");
  tau_abs = tau_.cwiseAbs();
  return tau_abs.maxCoeff() / spec_->joint.effort;
}

// One judged configuration: its required-rating bin (when its s* is exact) and, on request, its record.
void Search::recordRequired(bool ring, const TreeDescription& t, double ratio, int b, int h, bool stable) {
  const double rating = spec_->joint.effort;
  ++out_->stats.required_mNm[requiredTorqueBin(b >= 0 ? ratio * rating : std::numeric_limits<double>::infinity())];
  if (!req_.required_torque) return;
  RequiredTorque r;
  r.ring = ring;
  r.slots = slotString(plainCode(*spec_, t));
  r.load_ratio = b >= 0 ? ratio : std::numeric_limits<double>::infinity();
  r.rating = rating;
  r.base = b;
  r.base_symmetry = b >= 0 ? h : 0;
  r.stable = stable;
  out_->required.push_back(std::move(r));
}

void Search::checkFeasible(const TreeDescription& t) {
  const auto& rots = latticeRotations();
  computeMoments(t);
  // Candidate placements: a base and one of its symmetric re-descriptions with a distinct world up,
  // every module at or above the base's level.
  std::vector<CandidateSlot>& cands = cands_;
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
      if (above) cands.push_back({b, h, screen(b, baseRotation(b, h), screened_)});
    }
  }
  if (cands.empty()) {
    recordRequired(false, t, std::numeric_limits<double>::infinity(), -1, 0, false);
    return;
  }
  // The screen computes the same static torques from subtree moments; the model (the static torque
  // function) decides. Confirm the best screened candidate; if the model and the screen disagree by more
  // than kScreenTolerance (or on request), ask the model about every candidate.
  size_t pick = 0;
  for (size_t c = 1; c < cands.size(); ++c)
    if (cands[c].screened < cands[pick].screened - 2 * kScreenTolerance) pick = c;
  double best_ratio = confirm(t, cands[pick].b, cands[pick].h, confirmed_);
  int best_base = cands[pick].b, best_h = cands[pick].h;
  screen(best_base, baseRotation(best_base, best_h), screened_);
  const bool agree = (confirmed_ - screened_).cwiseAbs().maxCoeff() <= kScreenTolerance * spec_->joint.effort;
  bool mismatch = !agree;
  if (!agree || req_.verify_static_screen) {
    best_base = -1;
    for (const CandidateSlot& c : cands) {
      const double r = confirm(t, c.b, c.h, confirmed_);
      screen(c.b, baseRotation(c.b, c.h), screened_);
      if ((confirmed_ - screened_).cwiseAbs().maxCoeff() > kScreenTolerance * spec_->joint.effort) mismatch = true;
      if (best_base < 0 || r < best_ratio - 2 * kScreenTolerance) {
        best_ratio = r;
        best_base = c.b;
        best_h = c.h;
      }
    }
  }
  if (mismatch) ++out_->screen_mismatches;
  recordRequired(false, t, best_ratio, best_base, best_h, true);
  if (best_base < 0 || best_ratio > 1.0) return;
  ++out_->counts.feasible;
  const double margin = 1.0 - best_ratio;
  const std::string slots = slotString(plainCode(*spec_, t));
  recordFeasible(out_->stats, t, NotableAssembly{slots, best_base, best_h, margin});
  if (req_.list) {
    FoundAssembly f;
    f.slots = slots;
    f.margin = margin;
    f.assembly = baseAssembly(t, best_base, best_h);
    f.assembly.name = "n" + std::to_string(n_) + "-tree:" + slots;
    out_->found.push_back(std::move(f));
  }
}

}  // namespace m2r::detail
