#include "m2r/topology/floor_contact.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace m2r {

const char* toString(FloorStatus status) {
  switch (status) {
    case FloorStatus::Stable: return "stable";
    case FloorStatus::Tips: return "tips";
    case FloorStatus::OnePoint: return "one point";
    case FloorStatus::Collinear: return "collinear";
    case FloorStatus::NoGeometry: return "no geometry";
  }
  return "?";
}

std::vector<FloorContact> frameFloorFeatures(const ModuleSpec& spec, int frame) {
  std::vector<FloorContact> out;
  if (spec.wheels.frame == frame) {
    for (size_t i = 0; i < spec.wheels.contacts.size(); ++i) {
      FloorContact c;
      c.feature = FloorFeature::Wheel;
      c.frame = frame;
      c.index = static_cast<int>(i);
      c.p_world = spec.wheels.contacts[i].point;
      c.mu = spec.wheels.friction;
      out.push_back(c);
    }
  }
  const auto& boxes = spec.frames[static_cast<size_t>(frame)].boxes;
  for (size_t b = 0; b < boxes.size(); ++b) {
    for (int corner = 0; corner < 8; ++corner) {
      FloorContact c;
      c.feature = FloorFeature::BoxCorner;
      c.frame = frame;
      c.index = static_cast<int>(8 * b) + corner;
      for (int k = 0; k < 3; ++k)
        c.p_world(k) = boxes[b].center(k) + ((corner >> k & 1) ? 0.5 : -0.5) * boxes[b].size(k);
      c.mu = spec.frame_friction;
      out.push_back(c);
    }
  }
  return out;
}

namespace {

using Vec2 = Eigen::Vector2d;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

double segmentDistance(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

// Convex hull (Andrew's monotone chain), counter-clockwise; a point within `tol` of the line through its
// neighbours is dropped, so no hull vertex is (nearly) collinear or repeated. Needs points not all within
// `tol` of one line (the caller has classified that case).
std::vector<int> convexHull(const std::vector<Vec2>& p, double tol) {
  std::vector<int> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return p[a].x() < p[b].x() || (p[a].x() == p[b].x() && p[a].y() < p[b].y());
  });
  std::vector<int> h(2 * p.size());
  size_t k = 0;
  auto keep = [&](int i) {
    // Pop the last vertex while it is not strictly left of the line from the one before it to p[i].
    while (k >= 2) {
      const Vec2& o = p[h[k - 2]];
      const Vec2 ob = p[i] - o;
      if (cross(p[h[k - 1]] - o, ob) > tol * ob.norm()) break;
      --k;
    }
    h[k++] = i;
  };
  for (int i : order) keep(i);
  const size_t lower = k + 1;
  for (size_t j = order.size() - 1; j-- > 0;) {
    const int i = order[j];
    while (k >= lower) {
      const Vec2& o = p[h[k - 2]];
      const Vec2 ob = p[i] - o;
      if (cross(p[h[k - 1]] - o, ob) > tol * ob.norm()) break;
      --k;
    }
    h[k++] = i;
  }
  h.resize(k - 1);  // the last point repeats the first
  return h;
}

// Fixed-point text of v with `digits` decimals (as std::fixed with that precision prints it). std::to_chars:
// restOnFloor writes its reason on every call, and the planner's joint paths call it thousands of times per
// search (docs/performance.md, "Reconfiguration planning"), where a stream cost a sixth of the time.
void appendFixed(std::string& out, double v, int digits) {
  char buf[400];  // the largest double in fixed notation: 309 digits, the sign, the point and the decimals
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, digits);
  out.append(buf, r.ec == std::errc() ? r.ptr : buf);
}

std::string mm(double metres) {
  std::string s;
  appendFixed(s, metres * 1e3, 3);
  s += " mm";
  return s;
}

std::string xy(const Eigen::Vector3d& p) {
  std::string s = "(";
  appendFixed(s, p.x(), 4);
  s += ", ";
  appendFixed(s, p.y(), 4);
  s += ')';
  return s;
}

}  // namespace

namespace {

constexpr int kMaxSettleSteps = 8;  // turns about successive pivots; an assembly that needs more falls

// The support polygon of res.contacts against res.p_world_com: status, hull, margin, edge and reason.
void judge(const RestOnFloorRequest& request, RestOnFloorResult& res) {
  if (res.contacts.empty()) return;
  // Support polygon in the floor plane.
  const double tol = request.margin_tolerance;
  std::vector<Vec2> p;
  p.reserve(res.contacts.size());
  for (const FloorContact& c : res.contacts) p.emplace_back(c.p_world.x(), c.p_world.y());
  const Vec2 com(res.p_world_com.x(), res.p_world_com.y());
  size_t far = 0;
  for (size_t i = 1; i < p.size(); ++i)
    if ((p[i] - p[0]).norm() > (p[far] - p[0]).norm()) far = i;
  if ((p[far] - p[0]).norm() <= tol) {
    res.status = FloorStatus::OnePoint;
    res.hull = {0};
    res.edge = {0, 0};
    res.margin = -(com - p[0]).norm();
    res.reason = "the assembly touches the floor at a single point " + xy(res.contacts[0].p_world) +
                 ": it cannot stand";
    return;
  }
  const Vec2 dir = (p[far] - p[0]).normalized();
  double off_line = 0;
  size_t lo = 0, hi = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    off_line = std::max(off_line, std::abs(cross(dir, p[i] - p[0])));
    if ((p[i] - p[0]).dot(dir) < (p[lo] - p[0]).dot(dir)) lo = i;
    if ((p[i] - p[0]).dot(dir) > (p[hi] - p[0]).dot(dir)) hi = i;
  }
  if (off_line <= tol) {
    res.status = FloorStatus::Collinear;
    res.hull = {static_cast<int>(lo), static_cast<int>(hi)};
    res.edge = {static_cast<int>(lo), static_cast<int>(hi)};
    res.margin = -segmentDistance(p[lo], p[hi], com);
    res.reason = "the " + std::to_string(p.size()) + " floor contacts lie on one line from " +
                 xy(res.contacts[lo].p_world) + " to " + xy(res.contacts[hi].p_world) +
                 ": no support area, it tips about that line";
    return;
  }

  res.hull = convexHull(p, tol);
  // Signed distance to the polygon: inside, the smallest distance to an edge's line; outside, minus the
  // smallest distance to an edge segment (the nearest edge; of two meeting at the nearest vertex, the one
  // whose line the projection is farther outside).
  const size_t n = res.hull.size();
  double min_line = std::numeric_limits<double>::infinity(), best_seg = min_line, best_seg_line = 0;
  std::array<int, 2> line_edge = {-1, -1}, seg_edge = {-1, -1};
  for (size_t k = 0; k < n; ++k) {
    const int a = res.hull[k], b = res.hull[(k + 1) % n];
    const Vec2 &pa = p[static_cast<size_t>(a)], &pb = p[static_cast<size_t>(b)];
    const double d_line = cross(pb - pa, com - pa) / (pb - pa).norm();  // > 0: on the inner (left) side
    const double d_seg = segmentDistance(pa, pb, com);
    if (d_line < min_line) {
      min_line = d_line;
      line_edge = {a, b};
    }
    const bool tie = std::abs(d_seg - best_seg) <= 1e-12;
    if ((!tie && d_seg < best_seg) || (tie && d_line < best_seg_line)) {
      best_seg = std::min(best_seg, d_seg);
      best_seg_line = d_line;
      seg_edge = {a, b};
    }
  }
  if (min_line >= 0) {
    res.margin = min_line;
    res.edge = line_edge;
  } else {
    res.margin = -best_seg;
    res.edge = seg_edge;
  }
  const std::string edge_text = xy(res.contacts[static_cast<size_t>(res.edge[0])].p_world) + " to " +
                                xy(res.contacts[static_cast<size_t>(res.edge[1])].p_world);
  if (res.margin > tol) {
    res.status = FloorStatus::Stable;
    res.stable = true;
    res.reason = "the centre of mass projects " + mm(res.margin) + " inside the support polygon of " +
                 std::to_string(res.contacts.size()) + " contacts (nearest edge " + edge_text + ")";
  } else {
    res.status = FloorStatus::Tips;
    res.reason = "the centre of mass projects " + mm(-res.margin) + (res.margin < 0 ? " outside" : " inside") +
                 " the support polygon, not strictly inside: it tips about the edge from " + edge_text;
  }
}

// Moves the whole assembly rigidly by M (world frame): every pose and body COM in `data`, every candidate
// and the rested base pose. The drop's M is a translation (exact: only z changes), a settling turn's a
// rotation about a floor line.
template <class Motion>
void moveRigidly(const Motion& M, KinematicsData& data, std::vector<FloorContact>& all, RestOnFloorResult& res) {
  res.T_world_base = M * res.T_world_base;
  for (auto& T : data.T_world_body) T = M * T;
  for (auto& Ts : data.T_world_frame)
    for (auto& T : Ts) T = M * T;
  for (auto& p : data.p_world_com) p = M * p;
  for (FloorContact& c : all) c.p_world = M * c.p_world;
}

// Moves everything down by the lowest candidate's height (res.drop grows by it), collects the contacts and
// judges the support polygon.
void dropAndJudge(const KinematicTree& tree, KinematicsData& data, std::vector<FloorContact>& all,
                  const RestOnFloorRequest& request, RestOnFloorResult& res) {
  double z_min = std::numeric_limits<double>::infinity();
  for (const FloorContact& c : all) z_min = std::min(z_min, c.p_world.z());
  res.drop += z_min;
  moveRigidly(Eigen::Translation3d(0, 0, -z_min), data, all, res);
  res.contacts.clear();
  res.hull.clear();
  res.status = FloorStatus::NoGeometry;
  res.stable = false;
  for (const FloorContact& c : all)
    if (c.p_world.z() <= request.contact_tolerance) res.contacts.push_back(c);
  res.p_world_com = p_world_com(tree, data);
  judge(request, res);
}

// The rotation that settles an assembly which does not stand (OnePoint, Collinear, Tips) onto its next
// contact: about the line it tips about (the support line, the tipping edge, or through the single point
// across the COM's direction), the way the COM goes down, by the smallest angle that brings another
// candidate to the floor. Nothing when the COM is over the pivot (no way down) or no candidate comes down.
std::optional<Eigen::Isometry3d> settleStep(const std::vector<FloorContact>& all, const RestOnFloorResult& res,
                                            double& angle) {
  Eigen::Vector3d p, u;
  if (res.status == FloorStatus::OnePoint) {
    p = res.contacts[0].p_world;
    Eigen::Vector3d d = res.p_world_com - p;
    d.z() = 0;
    if (d.norm() < 1e-9) return std::nullopt;
    u = Eigen::Vector3d::UnitZ().cross(d).normalized();
  } else {
    p = res.contacts[static_cast<size_t>(res.edge[0])].p_world;
    u = res.contacts[static_cast<size_t>(res.edge[1])].p_world - p;
    u.z() = 0;
    if (u.norm() < 1e-12) return std::nullopt;
    u.normalize();
  }
  p.z() = 0;
  // Turning by θ about u takes a point at r from the axis (r ⟂ u) to height r_z cos θ + (u × r)_z sin θ.
  const double com_rate = u.cross(res.p_world_com - p).z();
  if (std::abs(com_rate) < 1e-12) return std::nullopt;  // the COM is over the axis
  if (com_rate > 0) u = -u;
  // The smallest turn atan(height / -rate) over the candidates, compared by its tangent (atan is monotonic).
  double best = std::numeric_limits<double>::infinity();
  for (const FloorContact& c : all) {
    Eigen::Vector3d r = c.p_world - p;
    r -= r.dot(u) * u;
    const double height = r.z(), rate = u.cross(r).z();
    if (rate >= -1e-12) continue;  // on the axis or going up
    if (height <= 1e-12) {
      if (r.norm() > 1e-9) return std::nullopt;  // a contact off the axis would go through the floor
      continue;
    }
    best = std::min(best, height / -rate);
  }
  if (!std::isfinite(best)) return std::nullopt;
  angle = std::atan(best);
  return Eigen::Translation3d(p) * Eigen::AngleAxisd(angle, u) * Eigen::Translation3d(-p);
}

}  // namespace

RestOnFloorResult restOnFloor(const KinematicTree& tree, KinematicsData& data, const Eigen::VectorXd& alpha,
                              const RestOnFloorRequest& request) {
  if (!(request.contact_tolerance >= 0 && std::isfinite(request.contact_tolerance)) ||
      !(request.margin_tolerance >= 0 && std::isfinite(request.margin_tolerance)) ||
      !(request.max_settle_tilt >= 0 && std::isfinite(request.max_settle_tilt)))
    throw std::invalid_argument("restOnFloor: expected finite tolerances >= 0 and max_settle_tilt >= 0, got contact_tolerance " +
                                std::to_string(request.contact_tolerance) + ", margin_tolerance " +
                                std::to_string(request.margin_tolerance) + " and max_settle_tilt " +
                                std::to_string(request.max_settle_tilt));
  forwardKinematics(tree, data, alpha);
  const ModuleSpec& spec = tree.spec();
  RestOnFloorResult res;
  const std::array<std::vector<FloorContact>, 2> local = {frameFloorFeatures(spec, 0), frameFloorFeatures(spec, 1)};

  // Every candidate in the world at the file's base pose.
  std::vector<FloorContact> all;
  for (int m = 0; m < tree.assembly->size(); ++m) {
    for (int f = 0; f < 2; ++f) {
      const Eigen::Isometry3d& T = data.T_world_frame[static_cast<size_t>(m)][static_cast<size_t>(f)];
      for (FloorContact c : local[static_cast<size_t>(f)]) {
        c.module = m;
        c.body = tree.body_of_frame[static_cast<size_t>(m)][static_cast<size_t>(f)];
        c.p_world = T * c.p_world;
        if (!c.p_world.allFinite())
          throw std::invalid_argument("restOnFloor: the assembly's poses are not finite (base pose or angles overflowed)");
        all.push_back(c);
      }
    }
  }
  res.T_world_base = tree.assembly->T_world_base;
  if (all.empty()) {
    res.p_world_com = p_world_com(tree, data);
    res.reason = "the module type has no wheel contacts and no collision boxes: nothing can touch the floor";
    return res;
  }
  dropAndJudge(tree, data, all, request, res);

  // Settling: turn about what it tips on until it stands, at most max_settle_tilt in all.
  for (int step = 0; step < kMaxSettleSteps && !res.stable && request.max_settle_tilt > 0; ++step) {
    double angle = 0;
    const std::optional<Eigen::Isometry3d> R = settleStep(all, res, angle);
    if (!R || res.tilt + angle > request.max_settle_tilt) break;
    res.tilt += angle;
    moveRigidly(*R, data, all, res);
    dropAndJudge(tree, data, all, request, res);
  }
  return res;
}

}  // namespace m2r
