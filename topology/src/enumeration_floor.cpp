// Feasibility on the floor (docs/enumeration.md §5.2, §5.3): every attitude with some module's U_a upright
// in the lowest layer is screened from the lattice (contacts, support polygon, bounds on the load ratio s*
// from subtree moments), and the floor verdict function (contact statics by LP, passed in) is asked only
// where the screen cannot decide. The screen reproduces restOnFloor() at zero angles; its bounds are proven
// in docs/enumeration.md §5.2 and checked against the LP by tests/topology/enumeration_floor_test.cpp.
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "enumeration_internal.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The support verdict restOnFloor() gives for contacts `p` (floor plane) and the COM projection `c`, with
// its margin tolerance `tol`: +1 stable, 0 not stable, -1 too close to a tolerance to tell (any quantity
// restOnFloor compares with tol within kFloorAmbiguity of it). `margin` receives the signed margin when the
// polygon has an area (distance to the nearest edge line inside, negative outside).
int supportVerdict(const std::vector<Eigen::Vector2d>& p, const Eigen::Vector2d& c, double tol, double* margin) {
  const double amb = kFloorAmbiguity;
  if (p.empty()) return 0;
  size_t far = 0;
  for (size_t i = 1; i < p.size(); ++i)
    if ((p[i] - p[0]).norm() > (p[far] - p[0]).norm()) far = i;
  const double spread = (p[far] - p[0]).norm();
  if (std::abs(spread - tol) < amb) return -1;
  if (spread <= tol) return 0;  // one point
  const Eigen::Vector2d dir = (p[far] - p[0]) / spread;
  double off = 0;
  for (const auto& q : p) off = std::max(off, std::abs(cross2(dir, q - p[0])));
  if (std::abs(off - tol) < amb) return -1;
  if (off <= tol) return 0;  // collinear
  // Convex hull (monotone chain; points within amb of a hull line dropped: they cannot change the margin by
  // more than that), then the smallest signed distance of c to the edge lines.
  thread_local std::vector<int> o, h;  // scratch: no allocation per call
  o.resize(p.size());
  std::iota(o.begin(), o.end(), 0);
  std::sort(o.begin(), o.end(), [&](int a, int b) { return p[a].x() < p[b].x() || (p[a].x() == p[b].x() && p[a].y() < p[b].y()); });
  h.assign(2 * p.size(), 0);
  size_t k = 0;
  auto push = [&](int i, size_t floor_k) {
    while (k >= floor_k) {
      const Eigen::Vector2d ob = p[i] - p[h[k - 2]];
      if (cross2(p[h[k - 1]] - p[h[k - 2]], ob) > 1e-12 * ob.norm()) break;
      --k;
    }
    h[k++] = i;
  };
  for (int i : o) push(i, 2);
  const size_t lower = k + 1;
  for (size_t j = o.size() - 1; j-- > 0;) push(o[j], lower);
  h.resize(k - 1);
  // Near-collinear points: restOnFloor and this hull might keep different vertices.
  for (size_t e = 0; e < h.size(); ++e) {
    const Eigen::Vector2d& a = p[h[e]];
    const Eigen::Vector2d& b = p[h[(e + 1) % h.size()]];
    const Eigen::Vector2d& prev = p[h[(e + h.size() - 1) % h.size()]];
    const double len = (b - a).norm();
    for (const auto& q : p) {
      const double d = std::abs(cross2(b - a, q - a)) / len;
      if (d > 1e-12 && d < kHullAmbiguity) return -1;
    }
    const double dv = std::abs(cross2(b - prev, a - prev)) / (b - prev).norm();
    if (dv < kHullAmbiguity) return -1;
  }
  double m = kInf;
  bool inside = true;
  for (size_t e = 0; e < h.size(); ++e) {
    const Eigen::Vector2d& a = p[h[e]];
    const Eigen::Vector2d& b = p[h[(e + 1) % h.size()]];
    const double d = cross2(b - a, c - a) / (b - a).norm();
    m = std::min(m, d);
    if (d < 0) inside = false;
  }
  *margin = m;
  if (!inside) return std::abs(m - tol) < amb ? -1 : 0;  // outside: restOnFloor's margin is negative too
  if (std::abs(m - tol) < amb) return -1;
  return m > tol ? 1 : 0;
}

}  // namespace

namespace {
// Index of an up direction (a unit lattice vector) among +x, -x, +y, -y, +z, -z.
int dirIndex(const Eigen::Vector3i& u) {
  for (int k = 0; k < 3; ++k)
    if (u[k] != 0) return 2 * k + (u[k] < 0 ? 1 : 0);
  return 0;
}
}  // namespace

// Every wheel point and box vertex of a module (frame a, then b) in the module frame, for each of the 24
// lattice rotations of the module: at zero angles both frames coincide with the module frame. And, per
// rotation and up direction, the symmetric description that puts the module's lowest point lowest (the
// wheels down, for an M²rBot whose joint axis is horizontal and U_a vertical).
void Search::buildFloorFeatures() {
  const auto& rots = latticeRotations();
  std::vector<Eigen::Vector3d> local;
  feat_frame_.clear();
  for (int f = 0; f < 2; ++f)
    for (const FloorContact& c : frameFloorFeatures(*spec_, f)) {
      local.push_back(c.p_world);
      feat_frame_.push_back(f);
    }
  feat_pos_.assign(24, {});
  for (int r = 0; r < 24; ++r)
    for (const auto& q : local) feat_pos_[static_cast<size_t>(r)].push_back(rots[r].cast<double>() * q);
  for (int r = 0; r < 24; ++r)
    for (int d = 0; d < 6; ++d) {
      Eigen::Vector3d up = Eigen::Vector3d::Zero();
      up[d / 2] = d % 2 ? -1.0 : 1.0;
      low_z_[r][d] = kInf;
      for (int h = 0; h < group_.order(); ++h) {
        const int rr = latticeRotationProduct(r, group_.elements[h].rotation);
        double z = kInf;
        for (const auto& q : feat_pos_[static_cast<size_t>(rr)]) z = std::min(z, up.dot(q));
        if (z < low_z_[r][d] - 1e-12) {
          low_z_[r][d] = z;
          low_h_[r][d] = static_cast<std::int8_t>(h);
        }
      }
    }
}

// The candidate attitudes of the current tree: for each world up, the first base (preorder) and symmetry
// element that stands a module's U_a upright with no module below its layer.
void Search::floorAttitudes() {
  const auto& rots = latticeRotations();
  atts_.clear();
  for (int b = 0; b < n_; ++b) {
    const Mod& mb = mods_[static_cast<size_t>(b)];
    for (int h = 0; h < group_.order(); ++h) {
      const Eigen::Vector3i up = rots[mb.rot] * rots[group_.elements[h].rotation] * Eigen::Vector3i(0, 0, 1);
      if (std::any_of(atts_.begin(), atts_.end(), [&](const Attitude& a) { return a.up == up; })) continue;
      bool above = true;
      for (int j = 0; j < n_ && above; ++j) above = (mods_[static_cast<size_t>(j)].pos - mb.pos).dot(up) >= 0;
      if (!above) continue;
      Attitude a;
      a.b = b;
      a.h = h;
      a.up = up;
      atts_.push_back(a);
    }
  }
}

// The screen of one attitude (computeMoments() has run): restOnFloor's contact set and stability from the
// lattice, and for trees (`tree_bounds`) a lower and an upper bound on s*.
//   Lower: a joint with no contact on one side must hold that side's gravity moment about its axis alone:
//          s* >= max over such joints of |tau| / rating.
//   Upper: when the COM projects strictly inside the support polygon of the contacts of one link body K, the
//          forces can all go to K; then every joint holds the gravity moment of its side away from K, and
//          s* <= max |tau| / rating of that choice (the best such K).
// Both are the same value when every contact is on one body: then s* is exact.
void Search::screenAttitude(Attitude& a, bool tree_bounds) {
  const double l = spec_->edge;
  const double tol_c = req_.rest.contact_tolerance, tol_m = req_.rest.margin_tolerance;
  const Eigen::Matrix3d R = baseRotation(a.b, a.h);  // world axes in the root frame (columns)
  const Eigen::Vector3d ex = R.col(0), ey = R.col(1), ez = R.col(2);
  // Each module in the description that puts its lowest point lowest (the symmetry group ignores the
  // wheels, docs/enumeration.md §2: of the class's members this is the one with the most wheels down); the
  // lowest height over all modules.
  const int d = dirIndex(a.up);
  double zmin = kInf;
  // The base stands upright in its description h by definition.
  auto lowestOf = [&](int j) {
    const Mod& md = mods_[static_cast<size_t>(j)];
    if (j != a.b) return low_z_[md.rot][d];
    double z = kInf;
    for (const auto& q : feat_pos_[static_cast<size_t>(latticeRotationProduct(md.rot, group_.elements[a.h].rotation))])
      z = std::min(z, ez.dot(q));
    return z;
  };
  for (int j = 0; j < n_; ++j) {
    const Mod& md = mods_[static_cast<size_t>(j)];
    a.g[static_cast<size_t>(j)] = j == a.b ? static_cast<std::int8_t>(a.h) : low_h_[md.rot][d];
    zmin = std::min(zmin, ez.dot(md.pos.cast<double>() * l) + lowestOf(j));
  }
  a.zmin = zmin;
  pts_.clear();
  pts3_.clear();
  pt_body_.clear();
  pt_mod_.clear();
  pt_frame_.clear();
  for (int j = 0; j < n_; ++j) {
    const Mod& md = mods_[static_cast<size_t>(j)];
    const Eigen::Vector3d pj = md.pos.cast<double>() * l;
    const double lowest = ez.dot(pj) + lowestOf(j);
    if (lowest - zmin > tol_c + kFloorAmbiguity) continue;  // no feature of this module is near the floor
    const int rr = latticeRotationProduct(md.rot, group_.elements[a.g[static_cast<size_t>(j)]].rotation);
    const auto& fp = feat_pos_[static_cast<size_t>(rr)];
    for (size_t k = 0; k < fp.size(); ++k) {
      const Eigen::Vector3d q = pj + fp[k];
      const double dz = ez.dot(q) - zmin;
      if (std::abs(dz - tol_c) < kFloorAmbiguity) {
        a.ambiguous = true;
        return;
      }
      if (dz > tol_c) continue;
      pts_.emplace_back(ex.dot(q), ey.dot(q));
      pts3_.push_back(q);
      // Link bodies: U_b of module j with the U_a of its children is body j; the root's U_a is body n.
      pt_body_.push_back(feat_frame_[k] == 1 ? j : (j == 0 ? n_ : mods_[static_cast<size_t>(j)].parent));
      pt_mod_.push_back(j);
      pt_frame_.push_back(feat_frame_[k]);
    }
  }
  const Eigen::Vector3d com = sub_h_[0] / sub_m_[0];
  const Eigen::Vector2d c(ex.dot(com), ey.dot(com));
  double margin = 0;
  const int v = supportVerdict(pts_, c, tol_m, &margin);
  if (v < 0) {
    a.ambiguous = true;
    return;
  }
  a.stable = v > 0;
  if (!a.stable || !tree_bounds) return;

  // Bounds on s* (trees). Contacts per body, and per subtree of B bodies (preorder: subtree of m is
  // m..m+size-1).
  const Eigen::Vector3d g = R * req_.gravity;
  const double rating = spec_->joint.effort;
  const int C = static_cast<int>(pts_.size());
  cnt_.assign(static_cast<size_t>(n_ + 1), 0);
  for (int bd : pt_body_) ++cnt_[static_cast<size_t>(bd)];
  cnt_sub_.assign(static_cast<size_t>(n_), 0);
  for (int m = n_ - 1; m >= 0; --m) {
    cnt_sub_[static_cast<size_t>(m)] += cnt_[static_cast<size_t>(m)];
    if (m > 0) cnt_sub_[static_cast<size_t>(mods_[static_cast<size_t>(m)].parent)] += cnt_sub_[static_cast<size_t>(m)];
  }
  const double M = sub_m_[0];
  const Eigen::Vector3d& H = sub_h_[0];
  // Gravity moment about joint m's axis of its U_b side (tub) and of its U_a side (tua).
  auto tub = [&](int m) { return std::abs(g.dot(axis_[m].cross(bs_h_[m] - bs_m_[m] * point_[m]))); };
  auto tua = [&](int m) {
    return std::abs(g.dot(axis_[m].cross((H - bs_h_[m]) - (M - bs_m_[m]) * point_[m])));
  };
  double lb = 0;
  for (int m = 0; m < n_; ++m) {
    const int ub_side = cnt_sub_[static_cast<size_t>(m)];
    if (ub_side == 0) lb = std::max(lb, tub(m) / rating);
    if (ub_side == C) lb = std::max(lb, tua(m) / rating);
  }
  double ub = kInf;
  for (int K = 0; K <= n_; ++K) {
    if (cnt_[static_cast<size_t>(K)] == 0) continue;
    kpts_.clear();
    for (int i = 0; i < C; ++i)
      if (pt_body_[static_cast<size_t>(i)] == K) kpts_.push_back(pts_[static_cast<size_t>(i)]);
    double mk = 0;
    if (supportVerdict(kpts_, c, kFloorAmbiguity, &mk) <= 0) continue;  // strictly inside, by more than the band
    double worst = 0;
    for (int m = 0; m < n_; ++m) {
      // K is on joint m's U_b side when K = B_k with k in m's subtree.
      const bool k_ub = K < n_ && K >= m && K < m + size_[static_cast<size_t>(m)];
      worst = std::max(worst, (k_ub ? tua(m) : tub(m)) / rating);
    }
    ub = std::min(ub, worst);
  }
  // Local carriers: every frame is carried by the contacts of its own module (the frame's own body if that
  // frame touches, else the other frame's), a module without contacts by the nearest module with contacts
  // (module tree, breadth first). Valid when each carrier body's group projects strictly inside that body's
  // own contacts; then each group is in equilibrium on its carrier, and joint m holds the moments of the
  // frames on one side whose carrier is on the other.
  if (C > 0) {
    const auto& rots = latticeRotations();
    frame_h_.resize(static_cast<size_t>(2 * n_));
    carrier_.assign(static_cast<size_t>(2 * n_), -1);
    auto bodyOf = [&](int j, int f) { return f == 1 ? j : (j == 0 ? n_ : mods_[static_cast<size_t>(j)].parent); };
    thread_local std::vector<std::array<int, 2>> touch;
    touch.assign(static_cast<size_t>(n_), std::array<int, 2>{-1, -1});
    for (int i = 0; i < C; ++i) touch[static_cast<size_t>(pt_mod_[i])][static_cast<size_t>(pt_frame_[i])] = pt_body_[i];
    for (int j = 0; j < n_; ++j) {
      const Mod& md = mods_[static_cast<size_t>(j)];
      const Eigen::Matrix3d Rj = rots[md.rot].cast<double>();
      const Eigen::Vector3d pj = md.pos.cast<double>() * l;
      for (int f = 0; f < 2; ++f) {
        const FrameSpec& fs = spec_->frames[static_cast<size_t>(f)];
        frame_h_[static_cast<size_t>(2 * j + f)] = fs.mass * (pj + Rj * fs.com);
      }
      const auto& t = touch[static_cast<size_t>(j)];
      if (t[0] >= 0 || t[1] >= 0)
        for (int f = 0; f < 2; ++f) carrier_[static_cast<size_t>(2 * j + f)] = t[f] >= 0 ? t[f] : t[1 - f];
    }
    // Breadth first from the modules with contacts over the module tree (parents and children).
    bfs_.clear();
    for (int j = 0; j < n_; ++j)
      if (carrier_[static_cast<size_t>(2 * j)] >= 0) bfs_.push_back(j);
    for (size_t q = 0; q < bfs_.size(); ++q) {
      const int j = bfs_[q];
      auto visit = [&](int k) {
        if (k < 0 || carrier_[static_cast<size_t>(2 * k)] >= 0) return;
        carrier_[static_cast<size_t>(2 * k)] = carrier_[static_cast<size_t>(2 * k + 1)] = carrier_[static_cast<size_t>(2 * j)];
        bfs_.push_back(k);
      };
      visit(mods_[static_cast<size_t>(j)].parent);
      for (int k = j + 1; k < n_; ++k)
        if (mods_[static_cast<size_t>(k)].parent == j) visit(k);
    }
    grp_m_.assign(static_cast<size_t>(n_ + 1), 0.0);
    grp_h_.assign(static_cast<size_t>(n_ + 1), Eigen::Vector3d::Zero());
    for (int j = 0; j < n_; ++j)
      for (int f = 0; f < 2; ++f) {
        const int K = carrier_[static_cast<size_t>(2 * j + f)];
        grp_m_[static_cast<size_t>(K)] += spec_->frames[static_cast<size_t>(f)].mass;
        grp_h_[static_cast<size_t>(K)] += frame_h_[static_cast<size_t>(2 * j + f)];
      }
    bool valid = true;
    for (int K = 0; K <= n_ && valid; ++K) {
      if (grp_m_[static_cast<size_t>(K)] == 0) continue;
      kpts_.clear();
      for (int i = 0; i < C; ++i)
        if (pt_body_[static_cast<size_t>(i)] == K) kpts_.push_back(pts_[static_cast<size_t>(i)]);
      const Eigen::Vector3d cK = grp_h_[static_cast<size_t>(K)] / grp_m_[static_cast<size_t>(K)];
      double mk = 0;
      valid = supportVerdict(kpts_, Eigen::Vector2d(ex.dot(cK), ey.dot(cK)), kFloorAmbiguity, &mk) > 0;
    }
    if (valid) {
      double worst = 0;
      for (int m = 0; m < n_; ++m) {
        const int end = m + size_[static_cast<size_t>(m)];
        auto bodyUb = [&](int K) { return K < n_ && K >= m && K < end; };
        Eigen::Vector3d h = Eigen::Vector3d::Zero();
        double mass = 0;
        for (int j = 0; j < n_; ++j)
          for (int f = 0; f < 2; ++f) {
            const bool frame_ub = bodyUb(bodyOf(j, f));
            const bool carrier_ub = bodyUb(carrier_[static_cast<size_t>(2 * j + f)]);
            if (frame_ub == carrier_ub) continue;
            const double sgn = frame_ub ? 1.0 : -1.0;
            h += sgn * frame_h_[static_cast<size_t>(2 * j + f)];
            mass += sgn * spec_->frames[static_cast<size_t>(f)].mass;
          }
        worst = std::max(worst, std::abs(g.dot(axis_[m].cross(h - mass * point_[m]))) / rating);
      }
      ub = std::min(ub, worst);
    }
  }
  // Certificate: vertical contact forces that zero the torque of every joint with contacts on both sides
  // (the others hold what the lower bound says). Equilibrium (total force, two moments) and those torques
  // are linear equations in the forces: the least-norm correction of the uniform distribution solves them;
  // when it is non-negative it is admissible (no friction needed), and s* <= its max |tau| / rating.
  if (!(std::isfinite(ub) && ub - lb <= 1e-12 * std::max(1.0, ub))) {
    thread_local std::vector<int> bridging;
    bridging.clear();
    for (int m = 0; m < n_; ++m)
      if (cnt_sub_[static_cast<size_t>(m)] > 0 && cnt_sub_[static_cast<size_t>(m)] < C) bridging.push_back(m);
    const double W = M * g.norm();
    const int rows = 3 + static_cast<int>(bridging.size());
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, C);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(rows);
    rhs(0) = W;
    for (int i = 0; i < C; ++i) {
      A(0, i) = 1;
      A(1, i) = pts_[static_cast<size_t>(i)].x() - c.x();
      A(2, i) = pts_[static_cast<size_t>(i)].y() - c.y();
    }
    auto onUb = [&](int i, int m) {
      const int K = pt_body_[static_cast<size_t>(i)];
      return K < n_ && K >= m && K < m + size_[static_cast<size_t>(m)];
    };
    thread_local std::vector<double> G;
    G.resize(static_cast<size_t>(n_));
    for (int m = 0; m < n_; ++m) G[static_cast<size_t>(m)] = axis_[m].dot((bs_h_[m] - bs_m_[m] * point_[m]).cross(g));
    for (size_t r = 0; r < bridging.size(); ++r) {
      const int m = bridging[r];
      rhs(3 + static_cast<int>(r)) = -G[static_cast<size_t>(m)];
      for (int i = 0; i < C; ++i)
        if (onUb(i, m)) A(3 + static_cast<int>(r), i) = axis_[m].dot((pts3_[static_cast<size_t>(i)] - point_[m]).cross(ez));
    }
    // Up to twelve rounds of dropping the contacts that came out negative (a heuristic: whatever it finds is
    // checked exactly below). First with every bridging torque zero, then (a weaker certificate, for the
    // decision only) with equilibrium alone.
    const double scale = W * (1.0 + l);
    Eigen::VectorXd f = Eigen::VectorXd::Zero(C);
    for (int variant = 0; variant < 2; ++variant) {
    const int use_rows = variant == 0 ? rows : 3;
    std::vector<bool> active(static_cast<size_t>(C), true);
    bool found = false;
    for (int round = 0; round < 12 && !found; ++round) {
      Eigen::MatrixXd Aa = A.topRows(use_rows);
      int on = 0;
      for (int i = 0; i < C; ++i) {
        if (!active[static_cast<size_t>(i)]) Aa.col(i).setZero();
        on += active[static_cast<size_t>(i)] ? 1 : 0;
      }
      if (on == 0) break;
      Eigen::VectorXd f0 = Eigen::VectorXd::Zero(C);
      for (int i = 0; i < C; ++i)
        if (active[static_cast<size_t>(i)]) f0(i) = W / on;
      f = f0 + Aa.completeOrthogonalDecomposition().solve(rhs.head(use_rows) - Aa * f0);
      for (int i = 0; i < C; ++i)
        if (!active[static_cast<size_t>(i)]) f(i) = 0;
      if ((A.topRows(use_rows) * f - rhs.head(use_rows)).cwiseAbs().maxCoeff() > 1e-9 * scale) break;
      found = f.minCoeff() >= 0;
      for (int i = 0; i < C; ++i)
        if (f(i) < 0) active[static_cast<size_t>(i)] = false;
    }
    if (found) {
      double worst = 0;
      for (int m = 0; m < n_; ++m) {
        double tau = G[static_cast<size_t>(m)];
        for (int i = 0; i < C; ++i)
          if (onUb(i, m)) tau += f(i) * axis_[m].dot((pts3_[static_cast<size_t>(i)] - point_[m]).cross(ez));
        worst = std::max(worst, std::abs(tau) / rating);
      }
      ub = std::min(ub, worst);
    }
    if (ub - lb <= 1e-9 * std::max(1.0, ub) || (!req_.exact_load_ratio && ub <= 1.0 - kLoadAmbiguity)) break;
    }
  }
  a.lb = lb;
  a.ub = ub;
  // Exact when the bounds meet (to the LP's own accuracy).
  a.known = std::isfinite(ub) && ub - lb <= 1e-9 * std::max(1.0, ub);
  if (a.known) a.lb = a.ub;
}

// Asks the floor verdict function about one attitude: the representative (or ring) based at module 0 with
// the attitude's rotation. Records the value in `a` and returns s* (+inf when not stable for the LP).
double Search::floorVerdict(const TreeDescription& t, const RingDescription* ring, Attitude& a) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = baseRotation(a.b, a.h).transpose() * latticeRotations()[group_.elements[a.g[0]].rotation].cast<double>();
  const Assembly as = memberAssembly(t, ring, a, 0, T, "n" + std::to_string(n_) + "-floor");
  const KinematicTree kt = buildKinematicTree(std::make_shared<const Assembly>(as));
  const FloorVerdict v = req_.floor_verdict(kt, floor_ws_);
  ++out_->lp_calls;
  if (std::isnan(v.load_ratio))
    throw std::logic_error("floor verdict function returned a NaN load ratio");
  if (v.stable && !std::isfinite(v.load_ratio))
    throw InputError(spec_->source, 0, "the load ratio of a stable assembly of " + std::to_string(n_) +
                                           " modules is not finite: the module's masses and lengths are too large for the floor statics");
  bool mismatch = false;
  if (!a.ambiguous && req_.verify_floor_screen) {
    // The screen's claims: stability, and the bounds (exact when they meet).
    const double tol = kLoadAmbiguity * std::max(1.0, v.load_ratio);
    if (v.stable != a.stable) mismatch = true;
    if (v.stable && a.stable && (v.load_ratio < a.lb - tol || v.load_ratio > a.ub + tol)) mismatch = true;
  }
  if (mismatch) ++out_->screen_mismatches;
  a.stable = v.stable;
  a.known = true;
  a.lb = a.ub = v.stable ? v.load_ratio : kInf;
  return a.lb;
}

// The class member the attitude stands for: every module re-described by a.g (docks relabelled), based at
// `base` with the given pose of the base's re-described frame.
Assembly Search::memberAssembly(const TreeDescription& t, const RingDescription* ring, const Attitude& a, int base,
                                const Eigen::Isometry3d& T_world_base, const std::string& name) const {
  std::vector<LabelledDock> docks = docksOf(t);
  if (ring) docks.push_back({0, ring->closing_module, ring->closing});
  const std::vector<int> g(a.g.begin(), a.g.begin() + n_);
  Assembly as;
  as.spec = spec_;
  as.ids = ids_;
  as.base = base;
  as.T_world_base = T_world_base;
  as.name = name;
  for (const LabelledDock& dk : applySymmetries(group_, docks, g)) as.connections.push_back(connectionOf(dk));
  finalizeAssembly(as);
  return as;
}

// The Floor and Motion load cases for one non-isomorphic tree (ring == nullptr) or ring.
void Search::checkFloor(const TreeDescription& t, const RingDescription* ring) {
  const bool motion = req_.load_case == LoadCase::Motion;
  const bool bounds = !motion && ring == nullptr;
  if (feat_pos_.empty()) buildFloorFeatures();
  computeMoments(t);
  floorAttitudes();
  out_->attitudes += atts_.size();
  // Stability first for every attitude; the bounds at once when every stable attitude needs them (exact
  // load ratios), else one attitude at a time below.
  const bool all_bounds = bounds && req_.exact_load_ratio;
  for (Attitude& a : atts_) {
    screenAttitude(a, all_bounds);
    if (!all_bounds && a.stable) {  // no bound yet: only the LP knows s*
      a.lb = 0;
      a.ub = kInf;
    }
  }
  // The function decides where the screen cannot, and everywhere on request.
  std::vector<bool> asked(atts_.size(), false);
  auto ask = [&](size_t i) {
    if (asked[i]) return;
    asked[i] = true;
    floorVerdict(t, ring, atts_[i]);
  };
  for (size_t i = 0; i < atts_.size(); ++i) {
    if (atts_[i].ambiguous) ++out_->screened_ambiguous;
    if (atts_[i].ambiguous || req_.verify_floor_screen) ask(i);
  }
  // A value too close to 1 for the screen to call is the LP's to call.
  auto nearOne = [](double x) { return std::abs(x - 1.0) <= kLoadAmbiguity; };
  int best = -1;
  double best_ratio = kInf;
  if (req_.exact_load_ratio) {
    // The smallest s* over stable attitudes: visit them by lower bound; stop when no bound can beat the best.
    std::vector<size_t> order;
    for (size_t i = 0; i < atts_.size(); ++i)
      if (atts_[i].stable) order.push_back(i);
    std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return atts_[x].lb < atts_[y].lb; });
    for (size_t i : order) {
      Attitude& a = atts_[i];
      if (a.lb > best_ratio + 2e-9) break;
      if (!a.known || nearOne(a.lb)) ask(i);
      if (!a.stable) continue;
      const bool better = a.lb < best_ratio - 2e-9 || (a.lb <= best_ratio + 2e-9 && static_cast<int>(i) < best);
      if (best < 0 || better) {
        best = static_cast<int>(i);
        best_ratio = a.lb;
      }
    }
  } else {
    // Decide only: the first attitude (in order) proven to hold, by the screen's upper bound or the LP.
    for (size_t i = 0; i < atts_.size() && best < 0; ++i) {
      Attitude& a = atts_[i];
      if (bounds && a.stable && !asked[i]) screenAttitude(a, true);  // the same contacts, now with bounds
      if (a.stable && a.ub <= 1.0 - kLoadAmbiguity) best = static_cast<int>(i);
    }
    // The LP in order of the lower bound (the likeliest to hold first).
    thread_local std::vector<size_t> order;
    order.clear();
    for (size_t i = 0; i < atts_.size(); ++i)
      if (atts_[i].stable && atts_[i].lb <= 1.0 + kLoadAmbiguity) order.push_back(i);
    std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return atts_[x].lb < atts_[y].lb; });
    for (size_t i : order) {
      if (best >= 0) break;
      Attitude& a = atts_[i];
      ask(i);
      if (a.stable && a.lb <= 1.0) best = static_cast<int>(i);
    }
  }
  for (size_t i = 0; i < atts_.size(); ++i) {
    const Attitude& a = atts_[i];
    if (asked[i] || a.ambiguous) continue;
    if (!a.stable) {
      ++out_->screened_unstable;
    } else if (a.known) {
      ++out_->screened_exact;
    } else {
      ++out_->screened_bound;
    }
  }
  const bool stable = best >= 0;
  const int b = stable ? atts_[static_cast<size_t>(best)].b : -1;
  const int h = stable ? atts_[static_cast<size_t>(best)].h : 0;
  // Without exact load ratios neither the histogram nor the records would be complete: none are kept.
  if (req_.exact_load_ratio) recordRequired(ring != nullptr, t, best_ratio, b, h, stable);
  const bool feasible = stable && (req_.exact_load_ratio ? best_ratio <= 1.0 : true);
  if (!feasible) return;
  const double margin = req_.exact_load_ratio ? 1.0 - best_ratio : 0.0;
  const std::string slots = slotString(plainCode(*spec_, t));
  const Attitude& ba = atts_[static_cast<size_t>(best)];
  if (ring) {
    ++out_->counts.feasible_rings;
    if (req_.list) {
      // Listed as the judged member, resting on the floor: the root at the attitude's rotation, the lowest
      // point at z = 0.
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = baseRotation(ba.b, ba.h).transpose() * latticeRotations()[group_.elements[ba.g[0]].rotation].cast<double>();
      T.translation().z() = -ba.zmin;
      FoundAssembly f;
      f.kind = FoundAssembly::Kind::Ring;
      f.slots = slots;
      f.margin = margin;
      f.assembly = memberAssembly(t, ring, ba, 0, T, "n" + std::to_string(n_) + "-ring:" + slots);
      out_->found.push_back(std::move(f));
    }
    return;
  }
  ++out_->counts.feasible;
  recordFeasible(out_->stats, t, NotableAssembly{slots, b, h, margin}, req_.exact_load_ratio);
  if (req_.list) {
    // Listed standing on its best base, upright, resting on the floor (the lowest point at z = 0).
    FoundAssembly f;
    f.slots = slots;
    f.margin = margin;
    // The judged member (every module's lowest side down), standing on its best base, upright.
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().z() = baseRotation(b, h).col(2).dot(mods_[static_cast<size_t>(b)].pos.cast<double>() * spec_->edge) - ba.zmin;
    f.assembly = memberAssembly(t, nullptr, ba, b, T, "");
    f.assembly.name = "n" + std::to_string(n_) + "-tree:" + slots;
    out_->found.push_back(std::move(f));
  }
}

}  // namespace m2r::detail
