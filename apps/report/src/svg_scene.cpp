// The top view of a floor scene (svg_scene.hpp): footprints as convex hulls of projected box vertices,
// painted from the lowest frame to the highest so that what is on top covers what is below.
#include "m2r/report/svg_scene.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "m2r/report/svg_assembly.hpp"
#include "m2r/report/svg_common.hpp"
#include "svg_canvas.hpp"

namespace m2r::report {

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

namespace {

double cross(const V2& o, const V2& a, const V2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

bool finitePose(const Eigen::Isometry3d& T) { return T.matrix().allFinite(); }

// A nice length for the scale bar: 1, 2 or 5 times a power of ten, at most `max_m`.
double scaleBarLength(double max_m) {
  const double p = std::pow(10.0, std::floor(std::log10(max_m)));
  for (double f : {5.0, 2.0, 1.0})
    if (f * p <= max_m) return f * p;
  return p;
}

std::string lengthText(double m) {
  if (m >= 1) return formatNumber(m, 3) + " m";
  if (m >= 0.01) return formatNumber(m * 100, 3) + " cm";
  return formatNumber(m * 1000, 3) + " mm";
}

}  // namespace

std::vector<V2> convexHull2d(std::vector<V2> pts) {
  std::sort(pts.begin(), pts.end(), [](const V2& a, const V2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  pts.erase(std::unique(pts.begin(), pts.end(), [](const V2& a, const V2& b) { return (a - b).norm() < 1e-12; }), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<V2> h(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 1e-15) --k;
    h[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 1e-15) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

std::vector<V2> frameFootprint(const ModuleSpec& spec, int frame, const Eigen::Isometry3d& T_world_frame) {
  std::vector<V2> pts;
  for (const Box& b : spec.frames.at(static_cast<size_t>(frame)).boxes)
    for (int c = 0; c < 8; ++c) {
      V3 p = b.center;
      for (int k = 0; k < 3; ++k) p[k] += ((c >> k) & 1 ? 0.5 : -0.5) * b.size[k];
      pts.push_back((T_world_frame * p).head<2>());
    }
  return convexHull2d(std::move(pts));
}

std::string drawSceneTopView(const SceneTopView& v) {
  if (v.spec == nullptr) throw std::invalid_argument("drawSceneTopView: no module spec");
  if (!(v.floor_x > 0 && v.floor_y > 0 && std::isfinite(v.floor_x) && std::isfinite(v.floor_y)))
    throw std::invalid_argument("drawSceneTopView: the floor size must be positive and finite");
  const ModuleSpec& spec = *v.spec;
  const Eigen::AlignedBox2d floor_box(V2(-v.floor_x / 2, -v.floor_y / 2), V2(v.floor_x / 2, v.floor_y / 2));

  // Footprints and obstacle outlines in world metres.
  struct Print {
    int module, frame;
    double z_top;
    std::vector<V2> hull;
  };
  std::vector<Print> prints;
  for (size_t m = 0; m < v.modules.size(); ++m)
    for (int f = 0; f < 2; ++f) {
      const Eigen::Isometry3d& T = v.modules[m].T_world_frame[static_cast<size_t>(f)];
      if (!finitePose(T)) throw std::invalid_argument("drawSceneTopView: module " + v.modules[m].id + " has a non-finite pose");
      double z_top = -1e300;
      for (const Box& b : spec.frames[static_cast<size_t>(f)].boxes)
        for (int c = 0; c < 8; ++c) {
          V3 p = b.center;
          for (int k = 0; k < 3; ++k) p[k] += ((c >> k) & 1 ? 0.5 : -0.5) * b.size[k];
          z_top = std::max(z_top, (T * p).z());
        }
      prints.push_back({static_cast<int>(m), f, z_top, frameFootprint(spec, f, T)});
    }
  std::stable_sort(prints.begin(), prints.end(), [](const Print& a, const Print& b) { return a.z_top < b.z_top; });
  std::vector<std::vector<V2>> obstacle_outlines;
  for (const TopViewObstacle& o : v.obstacles) {
    const Eigen::Rotation2Dd R(o.yaw);
    std::vector<V2> c;
    for (const V2& s : {V2(-1, -1), V2(1, -1), V2(1, 1), V2(-1, 1)})
      c.push_back(o.center.head<2>() + R * V2(s.x() * o.size.x() / 2, s.y() * o.size.y() / 2));
    obstacle_outlines.push_back(c);
  }

  // The world window.
  Eigen::AlignedBox2d world;
  if (v.zoom) {
    for (const Print& p : prints)
      for (const V2& q : p.hull) world.extend(q);
    for (const TopViewPath& p : v.paths)
      for (const V3& q : p.poses) world.extend(V2(q.head<2>()));
    for (const TopViewArrow& a : v.arrows) world.extend(a.from).extend(a.to);
    for (const TopViewPose& p : v.poses) world.extend(V2(p.pose.head<2>()));
    for (const auto& o : obstacle_outlines)
      for (const V2& q : o) world.extend(q);
    if (world.isEmpty()) world = floor_box;
    world.min() -= V2::Constant(v.zoom_margin);
    world.max() += V2::Constant(v.zoom_margin);
    // A long drive would make a sliver of a map: keep the window's sides within 1 : 2.5 of each other.
    for (int k = 0; k < 2; ++k) {
      const double want = world.sizes()[1 - k] / 2.5 - world.sizes()[k];
      if (want > 0) {
        world.min()[k] -= want / 2;
        world.max()[k] += want / 2;
      }
    }
    const Eigen::AlignedBox2d clipped = world.intersection(floor_box);
    if (!clipped.isEmpty()) world = clipped;
  } else {
    world = floor_box;
  }
  const V2 ext = world.sizes().cwiseMax(V2::Constant(1e-6));
  const double scale = std::min(v.max_width / ext.x(), v.max_height / ext.y());
  const double margin = 16;
  const double top = v.title.empty() ? margin : margin + 26;
  const V2 origin(margin - world.min().x() * scale, top + world.max().y() * scale);
  auto px = [&](const V2& p) { return V2(origin.x() + scale * p.x(), origin.y() - scale * p.y()); };
  auto pxs = [&](const std::vector<V2>& ps) {
    std::vector<V2> out;
    for (const V2& p : ps) out.push_back(px(p));
    return out;
  };
  auto rect = [](const Eigen::AlignedBox2d& b) {
    return std::vector<V2>{b.corner(Eigen::AlignedBox2d::BottomLeft), b.corner(Eigen::AlignedBox2d::BottomRight),
                           b.corner(Eigen::AlignedBox2d::TopRight), b.corner(Eigen::AlignedBox2d::TopLeft)};
  };

  detail::SvgCanvas cv;
  cv.raw("");  // the map group's opening tag, written when the final offset is known
  // The window's frame (off the floor: light hatching colour), then the floor clipped to the window.
  cv.polygon(pxs(rect(world)), "class=\"window\" fill=\"#eceff1\" stroke=\"none\"");
  const Eigen::AlignedBox2d visible_floor = world.intersection(floor_box);
  if (!visible_floor.isEmpty())
    cv.polygon(pxs(rect(visible_floor)), "class=\"floor\" data-size=\"" + formatNumber(v.floor_x) + " " +
                                             formatNumber(v.floor_y) + "\" fill=\"#fafafa\" stroke=\"#455a64\" stroke-width=\"1.5\"");
  // Grid lines every module edge when they are at least 6 px apart, else every 0.1 m / 1 m.
  {
    double pitch = spec.edge > 0 ? spec.edge : 0.1;
    while (pitch * scale < 6) pitch *= 10;
    std::string grid = "<g class=\"grid\" stroke=\"#e3e6e8\" stroke-width=\"0.6\">";
    const Eigen::AlignedBox2d g = visible_floor.isEmpty() ? world : visible_floor;
    for (double x = std::ceil(g.min().x() / pitch) * pitch; x <= g.max().x() + 1e-12; x += pitch) {
      const V2 a = px(V2(x, g.min().y())), b = px(V2(x, g.max().y()));
      grid += "<line x1=\"" + formatNumber(a.x(), 2) + "\" y1=\"" + formatNumber(a.y(), 2) + "\" x2=\"" + formatNumber(b.x(), 2) +
              "\" y2=\"" + formatNumber(b.y(), 2) + "\"/>";
    }
    for (double y = std::ceil(g.min().y() / pitch) * pitch; y <= g.max().y() + 1e-12; y += pitch) {
      const V2 a = px(V2(g.min().x(), y)), b = px(V2(g.max().x(), y));
      grid += "<line x1=\"" + formatNumber(a.x(), 2) + "\" y1=\"" + formatNumber(a.y(), 2) + "\" x2=\"" + formatNumber(b.x(), 2) +
              "\" y2=\"" + formatNumber(b.y(), 2) + "\"/>";
    }
    cv.raw(grid + "</g>");
  }
  for (size_t i = 0; i < v.obstacles.size(); ++i)
    cv.polygon(pxs(obstacle_outlines[i]), "class=\"obstacle\" data-name=\"" + xmlEscape(v.obstacles[i].name) +
                                               "\" fill=\"#90a4ae\" stroke=\"#37474f\" stroke-width=\"1.2\"");
  for (const Print& p : prints) {
    const TopViewModule& m = v.modules[static_cast<size_t>(p.module)];
    const Rgb fill = frameTone(m.color, p.frame);
    const std::string stroke = m.highlight ? "#111111" : fill.scaled(0.45).hex();
    cv.polygon(pxs(p.hull), "class=\"footprint" + std::string(m.highlight ? " highlight" : "") + "\" data-module=\"" +
                                xmlEscape(m.id) + "\" data-frame=\"" + xmlEscape(spec.frames[static_cast<size_t>(p.frame)].name) +
                                "\" data-z=\"" + formatNumber(p.z_top, 6) + "\" fill=\"" + fill.hex() + "\" stroke=\"" + stroke +
                                "\" stroke-width=\"" + (m.highlight ? "2.6" : "0.9") + "\"");
  }
  // Heading ticks: from each module's centre towards its active face (C0 for M²rBot, the way its wheels
  // drive forward), when that face's normal is horizontal.
  const int active = [&] {
    for (size_t f = 0; f < spec.faces.size(); ++f)
      if (spec.faces[f].role == FaceRole::Active) return static_cast<int>(f);
    return -1;
  }();
  for (const TopViewModule& m : v.modules) {
    if (active < 0) break;
    const FaceSpec& face = spec.faces[static_cast<size_t>(active)];
    const Eigen::Isometry3d T = m.T_world_frame[static_cast<size_t>(face.frame)] * face.T_frame_face;
    const V3 normal = T.linear().col(2);
    if (normal.head<2>().norm() < 0.5) continue;  // the face points up or down: no heading on the floor
    const V2 c = m.T_world_frame[0].translation().head<2>();
    const V2 tip = c + normal.head<2>().normalized() * spec.edge * 0.45;
    cv.polyline({px(c), px(tip)}, "class=\"heading\" data-module=\"" + xmlEscape(m.id) + "\" stroke=\"#263238\" stroke-width=\"1.2\"");
  }
  for (const TopViewPath& p : v.paths) {
    if (p.poses.size() < 2) continue;
    std::vector<V2> pts;
    for (const V3& q : p.poses) pts.push_back(px(V2(q.head<2>())));
    cv.polyline(pts, "class=\"drive-path\" data-module=\"" + xmlEscape(p.module) + "\" stroke=\"" + p.color +
                         "\" stroke-width=\"2.2\" stroke-linejoin=\"round\"" + (p.dashed ? " stroke-dasharray=\"6 4\"" : ""));
    for (const V2& q : {pts.front(), pts.back()}) {
      const double r = 3;
      cv.polygon({q + V2(-r, 0), q + V2(0, -r), q + V2(r, 0), q + V2(0, r)}, "class=\"path-end\" fill=\"" + p.color + "\"");
    }
  }
  for (const TopViewArrow& a : v.arrows) {
    const V2 f = px(a.from), t = px(a.to);
    const V2 d = (t - f).norm() > 1e-9 ? V2((t - f).normalized()) : V2(1, 0);
    const V2 n(-d.y(), d.x());
    cv.raw("<g class=\"arrow\">");
    cv.polyline({f, t - 8 * d}, "stroke=\"" + a.color + "\" stroke-width=\"2\"");
    cv.polygon({t, t - 10 * d + 4 * n, t - 10 * d - 4 * n}, "fill=\"" + a.color + "\"");
    // The label beside the arrow's middle (above it, or right of it), clear of a module the arrow points at
    // and of pose labels (written below their markers).
    if (!a.label.empty()) {
      const V2 side = std::abs(n.y()) >= std::abs(n.x()) ? (n.y() <= 0 ? n : V2(-n)) : (n.x() >= 0 ? n : V2(-n));
      const double off = std::max(14.0, 0.65 * spec.edge * scale + 8);
      cv.text((f + t) / 2 + off * side, a.label, 12, std::abs(side.y()) >= std::abs(side.x()) ? "middle" : "start",
              "fill=\"" + a.color + "\" stroke=\"#fff\" stroke-width=\"3\" paint-order=\"stroke\"");
    }
    cv.raw("</g>");
  }
  for (const TopViewPose& p : v.poses) {
    const V2 c = px(V2(p.pose.head<2>()));
    const V2 d(std::cos(p.pose.z()), -std::sin(p.pose.z()));  // px: y down
    const V2 n(-d.y(), d.x());
    cv.raw("<g class=\"pose-marker\" data-pose=\"" + formatNumber(p.pose.x()) + " " + formatNumber(p.pose.y()) + " " +
           formatNumber(p.pose.z()) + "\">");
    cv.polygon({c + 9 * d, c - 5 * d + 5 * n, c - 5 * d - 5 * n}, "fill=\"none\" stroke=\"" + p.color + "\" stroke-width=\"1.8\"");
    // The label below the marker, clear of a module standing there.
    if (!p.label.empty())
      cv.text(c + V2(0, 0.65 * spec.edge * scale + 10), p.label, 12, "middle",
              "fill=\"" + p.color + "\" stroke=\"#fff\" stroke-width=\"3\" paint-order=\"stroke\"");
    cv.raw("</g>");
  }
  if (v.module_labels)
    for (const Print& p : prints) {
      if (p.frame != 0) continue;
      const TopViewModule& m = v.modules[static_cast<size_t>(p.module)];
      if (spec.edge * scale < 14 || p.hull.empty()) continue;
      V2 c = V2::Zero();
      for (const V2& q : p.hull) c += q;
      c /= static_cast<double>(p.hull.size());
      cv.text(px(c), m.id, std::min(12.0, spec.edge * scale * 0.35), "middle",
              "class=\"module-label\" fill=\"#111\" stroke=\"#fff\" stroke-width=\"2.5\" paint-order=\"stroke\"");
    }
  cv.raw("</g>");

  double y = top + ext.y() * scale + 10;
  if (v.scale_bar) {
    const double len_m = scaleBarLength(ext.x() / 4);
    const double x0 = margin, x1 = margin + len_m * scale;
    cv.raw("<g class=\"scale-bar\" data-metres=\"" + formatNumber(len_m) + "\">");
    cv.polyline({V2(x0, y + 4), V2(x0, y + 10), V2(x1, y + 10), V2(x1, y + 4)}, "stroke=\"#222\" stroke-width=\"1.4\"");
    cv.text(V2(x1 + 8, y + 8), lengthText(len_m), 11.5, "start", "fill=\"#333\"");
    cv.raw("</g>");
    y += 22;
  }
  for (const std::string& note : v.notes) {
    cv.text(V2(margin, y + 6), note, 11.5, "start", "class=\"legend-note\" fill=\"#333\"");
    y += 16;
  }
  if (!v.title.empty()) cv.text(V2(margin, margin + 9), v.title, 15, "start", "class=\"title\" font-weight=\"bold\" fill=\"#111\"");
  // Labels may stick out left or above the map: shift everything so that the picture starts at the margin.
  const Eigen::AlignedBox2d b = cv.bounds();
  const V2 shift(std::max(0.0, margin - b.min().x()), std::max(0.0, margin - b.min().y()));
  const V2 o = origin + shift;
  cv.elements.front().markup = "<g class=\"map\" data-world=\"" + formatNumber(world.min().x()) + " " +
                               formatNumber(world.min().y()) + " " + formatNumber(world.max().x()) + " " +
                               formatNumber(world.max().y()) + "\" data-scale=\"" + formatNumber(scale) +
                               "\" data-origin=\"" + formatNumber(o.x()) + " " + formatNumber(o.y()) + "\">";
  const double width = std::ceil(std::max(margin + ext.x() * scale, b.max().x()) + shift.x() + margin);
  const double height = std::ceil(std::max(y, b.max().y()) + shift.y() + margin);
  std::string out;
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + formatNumber(width, 0) + "\" height=\"" + formatNumber(height, 0) +
         "\" viewBox=\"0 0 " + formatNumber(width, 0) + " " + formatNumber(height, 0) +
         "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n";
  out += "<title>" + xmlEscape(v.title.empty() ? std::string("scene, top view") : v.title) + "</title>\n";
  out += "<rect class=\"background\" x=\"0\" y=\"0\" width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  cv.write(out, shift);
  out += "</svg>\n";
  return out;
}

}  // namespace m2r::report
