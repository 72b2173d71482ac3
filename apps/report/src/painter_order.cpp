// Painter's order of convex faces by pairwise overlap tests and a topological sort (Newell, Newell & Sancha
// 1972, simplified: the depth comparison is made at the centroid of the faces' projected intersection).
#include <algorithm>
#include <cmath>
#include <queue>

#include "m2r/report/assembly_scene.hpp"

namespace m2r::report {

namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Signed area and area centroid of a simple polygon.
PolygonOverlap areaAndCentroid(const std::vector<Eigen::Vector2d>& p) {
  PolygonOverlap r;
  if (p.size() < 3) return r;
  double a2 = 0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& u = p[i];
    const Eigen::Vector2d& v = p[(i + 1) % p.size()];
    const double w = cross2(u, v);
    a2 += w;
    c += w * (u + v);
  }
  r.area = std::abs(a2) / 2;
  if (std::abs(a2) > 1e-300) {
    r.centroid = c / (3 * a2);
  } else {
    for (const auto& q : p) r.centroid += q;
    r.centroid /= static_cast<double>(p.size());
  }
  return r;
}

}  // namespace

PolygonOverlap convexOverlap(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  // Sutherland-Hodgman: clip a by each edge of b (both counter-clockwise).
  std::vector<Eigen::Vector2d> out = a, in;
  for (size_t i = 0; i < b.size() && !out.empty(); ++i) {
    const Eigen::Vector2d e0 = b[i], e1 = b[(i + 1) % b.size()];
    const Eigen::Vector2d e = e1 - e0;
    auto side = [&](const Eigen::Vector2d& p) { return cross2(e, p - e0); };
    in.swap(out);
    out.clear();
    for (size_t k = 0; k < in.size(); ++k) {
      const Eigen::Vector2d& p = in[k];
      const Eigen::Vector2d& q = in[(k + 1) % in.size()];
      const double sp = side(p), sq = side(q);
      if (sp >= 0) out.push_back(p);
      if ((sp >= 0) != (sq >= 0)) out.push_back(p + (q - p) * (sp / (sp - sq)));
    }
  }
  return areaAndCentroid(out);
}

std::vector<int> painterOrder(const std::vector<SceneFace>& faces, const OrthoCamera& camera) {
  const int n = static_cast<int>(faces.size());
  std::vector<Eigen::AlignedBox2d> bbox(static_cast<size_t>(n));
  std::vector<std::vector<Eigen::Vector2d>> poly(static_cast<size_t>(n));
  std::vector<double> depth(static_cast<size_t>(n)), area(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const SceneFace& f = faces[static_cast<size_t>(i)];
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k) {
      bbox[static_cast<size_t>(i)].extend(f.p_view[static_cast<size_t>(k)]);
      poly[static_cast<size_t>(i)].push_back(f.p_view[static_cast<size_t>(k)]);
      c += f.p_world[static_cast<size_t>(k)];
    }
    depth[static_cast<size_t>(i)] = camera.depth(c / 4);
    area[static_cast<size_t>(i)] = areaAndCentroid(poly[static_cast<size_t>(i)]).area;
  }
  std::vector<std::vector<int>> later(static_cast<size_t>(n));  // later[i]: faces to draw after i
  std::vector<int> indegree(static_cast<size_t>(n), 0);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const auto& bi = bbox[static_cast<size_t>(i)];
      const auto& bj = bbox[static_cast<size_t>(j)];
      if (bi.intersection(bj).isEmpty()) continue;
      const PolygonOverlap ov = convexOverlap(poly[static_cast<size_t>(i)], poly[static_cast<size_t>(j)]);
      const double tiny = 1e-9 * std::max(area[static_cast<size_t>(i)], area[static_cast<size_t>(j)]);
      if (ov.area <= tiny) continue;  // touching along an edge only
      const double ti = faces[static_cast<size_t>(i)].depthAt(camera, ov.centroid);
      const double tj = faces[static_cast<size_t>(j)].depthAt(camera, ov.centroid);
      if (std::abs(ti - tj) < 1e-12) continue;  // coplanar: either order looks the same
      const int far = ti < tj ? i : j, near = ti < tj ? j : i;
      later[static_cast<size_t>(far)].push_back(near);
      ++indegree[static_cast<size_t>(near)];
    }
  }
  // Kahn's algorithm, farthest free face first (ties by index, so the order is deterministic).
  auto farther = [&](int a, int b) {  // priority_queue puts the "largest" on top: make that the farthest
    if (depth[static_cast<size_t>(a)] != depth[static_cast<size_t>(b)])
      return depth[static_cast<size_t>(a)] > depth[static_cast<size_t>(b)];
    return a > b;
  };
  std::priority_queue<int, std::vector<int>, decltype(farther)> free(farther);
  for (int i = 0; i < n; ++i)
    if (indegree[static_cast<size_t>(i)] == 0) free.push(i);
  std::vector<int> order;
  std::vector<char> done(static_cast<size_t>(n), 0);
  order.reserve(static_cast<size_t>(n));
  while (static_cast<int>(order.size()) < n) {
    if (free.empty()) {
      // A cycle: release the farthest face not yet drawn.
      int pick = -1;
      for (int i = 0; i < n; ++i)
        if (!done[static_cast<size_t>(i)] && (pick < 0 || farther(pick, i))) pick = i;
      indegree[static_cast<size_t>(pick)] = 0;
      free.push(pick);
    }
    const int i = free.top();
    free.pop();
    if (done[static_cast<size_t>(i)]) continue;
    done[static_cast<size_t>(i)] = 1;
    order.push_back(i);
    for (int j : later[static_cast<size_t>(i)])
      if (!done[static_cast<size_t>(j)] && --indegree[static_cast<size_t>(j)] == 0) free.push(j);
  }
  return order;
}

}  // namespace m2r::report
