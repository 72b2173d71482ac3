// Isometric (orthographic) SVG drawings of assemblies: shaded collision boxes in painter's order, floor grid,
// shadows, frame and joint axes with hidden parts drawn faint, face and module labels, legend.
#include "m2r/report/svg_assembly.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "svg_canvas.hpp"

namespace m2r::report {

using detail::SvgCanvas;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

Rgb frameTone(int module, int frame) {
  const Rgb base = paletteColor(module);
  return frame == 0 ? base.mixed(Rgb{1, 1, 1}, 0.5) : base.scaled(0.92);
}

namespace {

int paletteIndex(const AssemblyDrawOptions& opt, int module) {
  return module < static_cast<int>(opt.colors.size()) ? opt.colors[static_cast<size_t>(module)] : module;
}

// Modules drawn smaller than this (edge, px) get no id or face labels: the text would cover them.
constexpr double kMinLabelledEdgePx = 14;

const char* kAxisColor[3] = {"#d62020", "#169c2c", "#1f4fd6"};  // x red, y green, z blue

struct PanelContext {
  const KinematicTree& tree;
  const KinematicsData& data;
  const AssemblyDrawOptions& opt;
  AssemblyScene scene;
  double scale;  // px per m
  double edge;   // m
  V3 light;      // unit, world, toward the light

  V2 px(const V3& p_world) const {
    const V2 s = scene.camera.project(p_world);
    return {s.x() * scale, -s.y() * scale};
  }
};

std::vector<V3> boxCorners(const Eigen::Isometry3d& T, const Box& box) {
  std::vector<V3> c;
  for (int i = 0; i < 8; ++i) {
    V3 p = box.center;
    for (int a = 0; a < 3; ++a) p[a] += ((i >> a) & 1 ? 0.5 : -0.5) * box.size[a];
    c.push_back(T * p);
  }
  return c;
}

// Andrew's monotone chain, counter-clockwise.
std::vector<V2> convexHull(std::vector<V2> p) {
  std::sort(p.begin(), p.end(), [](const V2& a, const V2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  auto cross = [](const V2& o, const V2& a, const V2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<V2> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// The (x, y) extent of every collision-box corner of the assembly.
Eigen::AlignedBox2d footprint(const PanelContext& c) {
  Eigen::AlignedBox2d xy;
  const ModuleSpec& spec = c.tree.spec();
  for (int m = 0; m < c.tree.numJoints(); ++m)
    for (int f = 0; f < 2; ++f)
      for (const Box& b : spec.frames[static_cast<size_t>(f)].boxes)
        for (const V3& p : boxCorners(c.data.T_world_frame[static_cast<size_t>(m)][static_cast<size_t>(f)], b))
          xy.extend(V2(p.x(), p.y()));
  return xy;
}

void drawFloor(const PanelContext& c, SvgCanvas& cv) {
  const OrthoCamera& cam = c.scene.camera;
  if (!c.opt.floor_grid || cam.toward_viewer.z() < 0.05) return;
  const Eigen::AlignedBox2d xy = footprint(c);
  if (xy.isEmpty()) return;
  const double l = c.edge;
  const V3 base = c.tree.assembly->T_world_base.translation();
  // The floor reaches a little beyond the footprint; its lines run between lattice cells, at
  // base + (k + 1/2) l.
  const double pad = 0.45 * l;
  const double x0 = xy.min().x() - pad, x1 = xy.max().x() + pad, y0 = xy.min().y() - pad, y1 = xy.max().y() + pad;
  cv.raw("<g class=\"floor\">");
  cv.polygon({c.px(V3(x0, y0, 0)), c.px(V3(x1, y0, 0)), c.px(V3(x1, y1, 0)), c.px(V3(x0, y1, 0))},
             "fill=\"#f3f2ec\" stroke=\"#dedcd2\" stroke-width=\"0.8\"");
  const std::string line = "stroke=\"#c9c7bd\" stroke-width=\"0.8\"";
  for (int k = static_cast<int>(std::ceil((x0 - base.x()) / l - 0.5)); base.x() + (k + 0.5) * l <= x1; ++k)
    cv.polyline({c.px(V3(base.x() + (k + 0.5) * l, y0, 0)), c.px(V3(base.x() + (k + 0.5) * l, y1, 0))}, line);
  for (int k = static_cast<int>(std::ceil((y0 - base.y()) / l - 0.5)); base.y() + (k + 0.5) * l <= y1; ++k)
    cv.polyline({c.px(V3(x0, base.y() + (k + 0.5) * l, 0)), c.px(V3(x1, base.y() + (k + 0.5) * l, 0))}, line);
  cv.raw("</g>");

  if (!c.opt.shadows) return;
  const ModuleSpec& spec = c.tree.spec();
  cv.raw("<g class=\"shadows\" opacity=\"0.13\">");
  for (int m = 0; m < c.tree.numJoints(); ++m)
    for (int f = 0; f < 2; ++f)
      for (const Box& b : spec.frames[static_cast<size_t>(f)].boxes) {
        std::vector<V2> foot;
        bool above = false;
        for (const V3& p : boxCorners(c.data.T_world_frame[static_cast<size_t>(m)][static_cast<size_t>(f)], b)) {
          foot.emplace_back(p.x(), p.y());
          above = above || p.z() > 1e-9;
        }
        if (!above) continue;
        std::vector<V2> pts;
        for (const V2& q : convexHull(foot)) pts.push_back(c.px(V3(q.x(), q.y(), 0)));
        cv.polygon(pts, "fill=\"#000\"");
      }
  cv.raw("</g>");
}

void drawFaces(const PanelContext& c, SvgCanvas& cv) {
  cv.raw("<g class=\"solids\" stroke-linejoin=\"round\">");
  for (const SceneFace& f : c.scene.faces) {
    const double lambert = std::max(0.0, f.n_world.dot(c.light));
    const double shade = 0.58 + 0.42 * lambert;
    const int hue = paletteIndex(c.opt, f.module);
    const Rgb fill = frameTone(hue, f.frame).scaled(shade);
    const Rgb stroke = frameTone(hue, f.frame).scaled(0.45);
    std::vector<V2> pts;
    for (const V3& p : f.p_world) pts.push_back(c.px(p));
    cv.polygon(pts, "class=\"face\" data-module=\"" + xmlEscape(c.tree.assembly->ids[static_cast<size_t>(f.module)]) +
                        "\" data-frame=\"" + xmlEscape(c.tree.spec().frames[static_cast<size_t>(f.frame)].name) +
                        "\" fill=\"" + fill.hex() + "\" stroke=\"" + stroke.hex() + "\" stroke-width=\"0.9\"");
  }
  cv.raw("</g>");
}

// A 3D segment split into runs that are visible and runs that a solid hides; hidden runs drawn faint.
void drawSegment3d(const PanelContext& c, SvgCanvas& cv, const V3& a, const V3& b, const std::string& color,
                   double width, const std::string& dash) {
  const int n = 48;
  std::vector<bool> vis(n);
  for (int i = 0; i < n; ++i) vis[static_cast<size_t>(i)] = !c.scene.occluded(a + (b - a) * ((i + 0.5) / n), 1e-6);
  int start = 0;
  for (int i = 1; i <= n; ++i) {
    if (i < n && vis[static_cast<size_t>(i)] == vis[static_cast<size_t>(start)]) continue;
    const V3 p0 = a + (b - a) * (static_cast<double>(start) / n), p1 = a + (b - a) * (static_cast<double>(i) / n);
    const bool visible = vis[static_cast<size_t>(start)];
    std::string attrs = "stroke=\"" + color + "\" stroke-width=\"" + formatNumber(visible ? width : width * 0.7, 2) +
                        "\" stroke-linecap=\"round\"";
    if (!dash.empty()) attrs += " stroke-dasharray=\"" + dash + "\"";
    if (!visible) attrs += " stroke-opacity=\"0.35\" class=\"hidden-line\"";
    cv.polyline({c.px(p0), c.px(p1)}, attrs);
    start = i;
  }
}

void arrowHead(const PanelContext& c, SvgCanvas& cv, const V3& from, const V3& tip, const std::string& color,
               double size_px) {
  const V2 t = c.px(tip), f = c.px(from);
  V2 d = t - f;
  const std::string opacity = c.scene.occluded(tip, 1e-6) ? " fill-opacity=\"0.35\"" : "";
  if (d.norm() < 2.0) {  // pointing (almost) at the viewer: a dot
    const double r = size_px * 0.35;
    std::vector<V2> pts;
    for (int i = 0; i < 12; ++i) pts.push_back(t + r * V2(std::cos(i * M_PI / 6), std::sin(i * M_PI / 6)));
    cv.polygon(pts, "fill=\"" + color + "\"" + opacity);
    return;
  }
  d.normalize();
  const V2 nrm(-d.y(), d.x());
  cv.polygon({t, t - d * size_px + nrm * size_px * 0.42, t - d * size_px - nrm * size_px * 0.42},
             "fill=\"" + color + "\"" + opacity);
}

std::string subscripted(const std::string& base, const std::string& sub) {
  return xmlEscape(base) + "<tspan font-size=\"75%\" dy=\"0.3em\">" + xmlEscape(sub) + "</tspan>";
}

void drawFrameAxes(const PanelContext& c, SvgCanvas& cv) {
  if (!c.opt.frame_axes) return;
  const double len = 0.78 * c.edge;
  const double font = std::clamp(0.13 * c.edge * c.scale, 9.0, 14.0);
  const ModuleSpec& spec = c.tree.spec();
  cv.raw("<g class=\"frame-axes\">");
  for (int m = 0; m < c.tree.numJoints(); ++m) {
    const auto& T = c.data.T_world_frame[static_cast<size_t>(m)];
    for (int f = 0; f < 2; ++f) {
      const V3 o = T[static_cast<size_t>(f)].translation();
      for (int a = 0; a < 3; ++a) {
        const V3 e = T[static_cast<size_t>(f)].linear().col(a);
        // The frames share their origin; where an axis of U_b coincides with U_a's, draw it once.
        const bool same_as_a = f == 1 && (e - T[0].linear().col(a)).norm() < 1e-9 &&
                               (o - T[0].translation()).norm() < 1e-9;
        if (same_as_a) continue;
        const double w = f == 0 ? 2.0 : 1.3;
        const V3 tip = o + len * e;
        drawSegment3d(c, cv, o, tip, kAxisColor[a], w, f == 0 ? "" : "5 2.5");
        arrowHead(c, cv, o, tip, kAxisColor[a], f == 0 ? 9 : 7.5);
        if (!c.opt.axis_labels) continue;
        const std::string axis_name(1, static_cast<char>('x' + a));
        const bool shared = f == 0 && (T[1].linear().col(a) - e).norm() < 1e-9 && (T[1].translation() - o).norm() < 1e-9;
        std::string sub = spec.frames[static_cast<size_t>(f)].name;
        if (shared) sub += "," + spec.frames[1].name;
        V2 dir = c.px(tip) - c.px(o);
        dir = dir.norm() > 1e-9 ? dir.normalized() : V2(1, 0);
        const V2 at = c.px(tip) + dir * (font * 0.9) + V2(0, 0);
        cv.text(at, axis_name + sub, font, "middle",
                "font-style=\"italic\" fill=\"" + std::string(kAxisColor[a]) +
                    "\" stroke=\"#fff\" stroke-width=\"3\" paint-order=\"stroke\"",
                subscripted(axis_name, sub));
      }
    }
  }
  cv.raw("</g>");
}

void drawJointAxes(const PanelContext& c, SvgCanvas& cv) {
  if (!c.opt.joint_axes) return;
  const JointSpec& joint = c.tree.spec().joint;
  const std::string color = "#222";
  const double font = std::clamp(0.13 * c.edge * c.scale, 9.0, 14.0);
  cv.raw("<g class=\"joint-axes\">");
  for (int m = 0; m < c.tree.numJoints(); ++m) {
    const Eigen::Isometry3d& Ta = c.data.T_world_frame[static_cast<size_t>(m)][0];
    const V3 p = Ta * joint.point;
    const V3 a = (Ta.linear() * joint.axis).normalized();
    const double reach = 0.85 * c.edge;
    drawSegment3d(c, cv, p - reach * a, p + reach * a, color, 1.5, "7 3 1.5 3");
    // +alpha: a right-handed arc round the axis near its + end, with an arrowhead.
    V3 u1 = a.unitOrthogonal();
    const V3 u2 = a.cross(u1);
    const V3 centre = p + 0.72 * c.edge * a;
    const double r = 0.11 * c.edge;
    std::vector<V3> arc;
    const int n = 28;
    for (int i = 0; i <= n; ++i) {
      const double th = 1.5 * M_PI * i / n;
      arc.push_back(centre + r * (std::cos(th) * u1 + std::sin(th) * u2));
    }
    for (int i = 0; i + 1 < static_cast<int>(arc.size()) - 1; ++i)
      drawSegment3d(c, cv, arc[static_cast<size_t>(i)], arc[static_cast<size_t>(i + 1)], color, 1.2, "");
    arrowHead(c, cv, arc[arc.size() - 3], arc.back(), color, 7);
    if (c.opt.axis_labels) {
      const V2 at = c.px(centre + 1.9 * r * u1);
      cv.text(at, "+α", font, "middle", "font-style=\"italic\" fill=\"#222\" stroke=\"#fff\" stroke-width=\"3\" paint-order=\"stroke\"");
      const V2 end = c.px(p - reach * a);  // at the - end: the + end carries the frame's x label
      const V2 dir = (end - c.px(p)).norm() > 1e-9 ? (end - c.px(p)).normalized() : V2(1, 0);
      cv.text(end + dir * font * 1.6, "joint axis", font * 0.9, "middle",
              "fill=\"#222\" stroke=\"#fff\" stroke-width=\"3\" paint-order=\"stroke\"");
    }
  }
  cv.raw("</g>");
}

void drawFaceLabels(const PanelContext& c, SvgCanvas& cv, std::vector<V2>& taken) {
  if (!c.opt.face_labels || c.edge * c.scale < kMinLabelledEdgePx) return;
  const ModuleSpec& spec = c.tree.spec();
  const double font = std::clamp(0.15 * c.edge * c.scale, 8.0, 15.0);
  const double half = 0.2 * c.edge;  // outline of the face, kept inside narrow faces (the arms)
  cv.raw("<g class=\"face-labels\">");
  for (int m = 0; m < c.tree.numJoints(); ++m) {
    for (int fi = 0; fi < static_cast<int>(spec.faces.size()); ++fi) {
      const Eigen::Isometry3d T = T_world_face(c.tree, c.data, m, fi);
      const V3 o = T.translation(), x = T.linear().col(0), y = T.linear().col(1), n = T.linear().col(2);
      if (n.dot(c.scene.camera.toward_viewer) < 0.12) continue;
      const V3 lift = 1e-4 * c.edge * n;
      if (c.scene.occluded(o + lift, 1e-7)) continue;
      const FaceSpec& face = spec.face(fi);
      const bool active = face.role == FaceRole::Active;
      const std::string stroke = "#1b1b1b";
      std::vector<V2> square;
      for (const auto& [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
        square.push_back(c.px(o + lift + half * (sx * x + sy * y)));
      cv.polygon(square, std::string("class=\"face-outline\" fill=\"") + (active ? "#ffffff" : "none") +
                             "\" fill-opacity=\"0.35\" stroke=\"" + stroke + "\" stroke-width=\"1.1\"" +
                             (active ? "" : " stroke-dasharray=\"4 2.5\""));
      // Key direction (face x): the side that orientation N = 0 lines up with the mating face's x.
      const V3 k0 = o + lift + half * x;
      cv.polygon({c.px(k0 + 0.07 * c.edge * x), c.px(k0 + 0.04 * c.edge * y), c.px(k0 - 0.04 * c.edge * y)},
                 "fill=\"" + stroke + "\"");
      taken.push_back(c.px(o + lift));
      cv.text(c.px(o + lift), face.name, font, "middle",
              "class=\"face-label\" data-module=\"" + xmlEscape(c.tree.assembly->ids[static_cast<size_t>(m)]) +
                  "\" font-weight=\"bold\" fill=\"#111\" stroke=\"#fff\" stroke-width=\"2.5\" "
              "paint-order=\"stroke\"");
    }
  }
  cv.raw("</g>");
}

// Where a label of frames `frames` of module m reads best: the visible sample points of its sides, weighted
// by projected area, away from px points already labelled. Returns false if nothing of it is visible.
bool labelSpot(const PanelContext& c, int m, int frames_mask, const std::vector<V2>& taken, double keep_away_px,
               V3& at) {
  const int n = 5;
  double best = 0;
  for (const SceneFace& f : c.scene.faces) {
    if (f.module != m || !((frames_mask >> f.frame) & 1)) continue;
    std::vector<V3> free;
    V3 sum = V3::Zero();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double u = 0.12 + 0.76 * i / (n - 1), v = 0.12 + 0.76 * j / (n - 1);
        const V3 p = (1 - u) * (1 - v) * f.p_world[0] + u * (1 - v) * f.p_world[1] + u * v * f.p_world[2] +
                     (1 - u) * v * f.p_world[3];
        if (c.scene.occluded(p + 1e-6 * f.n_world, 1e-7)) continue;
        const V2 q = c.px(p);
        bool near = false;
        for (const V2& t : taken) near = near || (q - t).norm() < keep_away_px;
        if (near) continue;
        free.push_back(p);
        sum += p;
      }
    const int visible = static_cast<int>(free.size());
    if (visible == 0) continue;
    // The free sample nearest the middle of the free part (their mean may lie in a taken spot).
    const V3 mean = sum / visible;
    V3 spot = free.front();
    for (const V3& p : free)
      if ((p - mean).norm() < (spot - mean).norm()) spot = p;
    const V2 a = c.px(f.p_world[0]), b = c.px(f.p_world[1]), d = c.px(f.p_world[3]);
    const double area = std::abs((b - a).x() * (d - a).y() - (b - a).y() * (d - a).x());
    const double score = area * visible / (n * n);
    if (score > best) {
      best = score;
      at = spot;
    }
  }
  return best > 0;
}

void drawModuleLabels(const PanelContext& c, SvgCanvas& cv, const std::vector<V2>& taken) {
  if (!c.opt.module_labels && !c.opt.frame_labels) return;
  if (c.edge * c.scale < kMinLabelledEdgePx) return;  // too small to read: the legend names the colours
  const double font = std::clamp(0.2 * c.edge * c.scale, 8.0, 17.0);
  const auto& ids = c.tree.assembly->ids;
  const ModuleSpec& spec = c.tree.spec();
  const std::string style =
      "font-weight=\"bold\" fill=\"#111\" stroke=\"#fff\" stroke-width=\"3\" stroke-opacity=\"0.85\" "
      "paint-order=\"stroke\"";
  cv.raw("<g class=\"module-labels\">");
  for (int m = 0; m < c.tree.numJoints(); ++m) {
    const std::string& id = ids[static_cast<size_t>(m)];
    if (c.opt.frame_labels) {
      for (int f = 0; f < 2; ++f) {
        const std::string& fname = spec.frames[static_cast<size_t>(f)].name;
        V3 at;
        if (!labelSpot(c, m, 1 << f, taken, 2.2 * font, at)) continue;
        if (c.tree.numJoints() == 1) {
          cv.text(c.px(at), "U_" + fname, font, "middle", "class=\"frame-label\" " + style,
                  subscripted("U", fname));
        } else {
          cv.text(c.px(at), id + "." + fname, font * 0.85, "middle", "class=\"frame-label\" " + style);
        }
      }
      continue;
    }
    V3 at;
    if (labelSpot(c, m, 3, taken, 2.2 * font, at)) {
      cv.text(c.px(at), id, font, "middle", "class=\"module-label\" " + style);
    } else {  // entirely hidden: at its centre, faint, so it can still be found
      cv.text(c.px(c.data.T_world_frame[static_cast<size_t>(m)][0].translation()), id, font * 0.85, "middle",
              "class=\"module-label hidden-label\" font-style=\"italic\" fill=\"#555\" fill-opacity=\"0.7\"");
    }
  }
  cv.raw("</g>");
}

Eigen::AlignedBox2d projectedExtent(const KinematicTree& tree, const KinematicsData& data, const OrthoCamera& cam) {
  Eigen::AlignedBox2d box;
  const ModuleSpec& spec = tree.spec();
  for (int m = 0; m < tree.numJoints(); ++m)
    for (int f = 0; f < 2; ++f)
      for (const Box& b : spec.frames[static_cast<size_t>(f)].boxes)
        for (const V3& p : boxCorners(data.T_world_frame[static_cast<size_t>(m)][static_cast<size_t>(f)], b))
          box.extend(cam.project(p));
  if (box.isEmpty()) box.extend(V2::Zero());
  return box;
}

// The scene length of a force arrow per newton: options.metres_per_newton, or the largest force 1.5 edges.
double metresPerNewton(const AssemblyDrawOptions& opt, double edge) {
  if (opt.metres_per_newton > 0) return opt.metres_per_newton;
  double largest = 0;
  for (const ForceArrow& f : opt.forces) largest = std::max(largest, f.force.norm());
  return largest > 0 && std::isfinite(largest) ? 1.5 * edge / largest : 0;
}

// The floor's outline under the footprint (the same rectangle as the grid's), as a dark line: in a side
// view it is the floor seen edge-on.
void drawFloorLine(const PanelContext& c, SvgCanvas& cv) {
  if (!c.opt.floor_line) return;
  Eigen::AlignedBox2d xy = footprint(c);
  for (const ForceArrow& f : c.opt.forces) xy.extend(V2(f.p_world.x(), f.p_world.y()));
  if (xy.isEmpty()) return;
  const double pad = 0.45 * c.edge;
  const double x0 = xy.min().x() - pad, x1 = xy.max().x() + pad, y0 = xy.min().y() - pad, y1 = xy.max().y() + pad;
  std::vector<V2> ring = {c.px(V3(x0, y0, 0)), c.px(V3(x1, y0, 0)), c.px(V3(x1, y1, 0)), c.px(V3(x0, y1, 0))};
  ring.push_back(ring.front());
  cv.polyline(ring, "class=\"floor-line\" stroke=\"#6b6860\" stroke-width=\"1.6\"");
}

void drawForces(const PanelContext& c, SvgCanvas& cv) {
  if (c.opt.forces.empty()) return;
  const double mpn = metresPerNewton(c.opt, c.edge);
  const std::string color = "#c2185b";
  cv.raw("<g class=\"forces\">");
  for (const ForceArrow& f : c.opt.forces) {
    auto v3 = [](const V3& v) { return formatNumber(v.x()) + "," + formatNumber(v.y()) + "," + formatNumber(v.z()); };
    cv.raw("<g class=\"force\" data-point=\"" + v3(f.p_world) + "\" data-force=\"" + v3(f.force) + "\">");
    const V3 tail = f.p_world - mpn * f.force;
    const V2 t = c.px(f.p_world);
    if ((c.px(tail) - t).norm() < 3) {  // zero (or pointing at the viewer): a dot at the point
      std::vector<V2> pts;
      for (int i = 0; i < 12; ++i) pts.push_back(t + 2.5 * V2(std::cos(i * M_PI / 6), std::sin(i * M_PI / 6)));
      cv.polygon(pts, "class=\"force-dot\" fill=\"" + color + "\"");
    } else {
      const V2 d = (t - c.px(tail)).normalized(), n(-d.y(), d.x());
      const double head = std::min(9.0, 0.45 * (t - c.px(tail)).norm());
      const double shaft = 1 - head / (t - c.px(tail)).norm();  // the shaft stops where the head begins
      drawSegment3d(c, cv, tail, tail + shaft * (f.p_world - tail), color, 2.2, "");
      cv.polygon({t, t - d * head + n * head * 0.42, t - d * head - n * head * 0.42},
                 "class=\"force-head\" fill=\"" + color + "\"");
    }
    cv.raw("</g>");
  }
  cv.raw("</g>");
}

// A round number of newtons near half the largest force: 1, 2 or 5 times a power of ten.
double roundNewtons(double largest) {
  if (!(largest > 0) || !std::isfinite(largest)) return 1;
  const double target = 0.5 * largest;
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= target) return m * p;
  return p;
}

SvgCanvas drawPanel(const KinematicTree& tree, const KinematicsData& data, const AssemblyView& view,
                    const AssemblyDrawOptions& opt, double scale) {
  const OrthoCamera cam(view.toward_viewer);
  PanelContext c{tree, data, opt, buildAssemblyScene(tree, data, cam), scale, tree.spec().edge, V3::Zero()};
  // Light from the viewer's upper left, so that the three sides of a cube seen isometrically differ.
  c.light = (0.55 * cam.toward_viewer + 0.7 * cam.up - 0.4 * cam.right).normalized();
  SvgCanvas cv;
  drawFloor(c, cv);
  drawFloorLine(c, cv);
  drawFaces(c, cv);
  std::vector<V2> taken;  // px anchors of labels already placed
  drawFaceLabels(c, cv, taken);
  drawJointAxes(c, cv);
  drawFrameAxes(c, cv);
  drawModuleLabels(c, cv, taken);
  drawForces(c, cv);
  return cv;
}

struct PanelInput {
  const KinematicsData* data;
  AssemblyView view;
};

std::string compose(const KinematicTree& tree, const std::vector<PanelInput>& panels, const AssemblyDrawOptions& opt) {
  if (panels.empty()) throw std::invalid_argument("drawAssemblySvg: expected at least one view, got none");
  const double edge = tree.spec().edge > 0 ? tree.spec().edge : 0.1;
  // One scale for every panel, so that the panels compare.
  double scale = opt.pixels_per_metre;
  for (const PanelInput& p : panels) {
    const Eigen::AlignedBox2d ext = projectedExtent(tree, *p.data, OrthoCamera(p.view.toward_viewer));
    const V2 size = ext.sizes() + V2::Constant(1.2 * edge);  // room for the grid margin, axes and labels
    scale = std::min({scale, opt.max_panel_width / size.x(), opt.max_panel_height / size.y()});
  }
  const double margin = 14, gap = 28;
  SvgCanvas all;
  double x = margin;
  double top = margin;
  if (!opt.title.empty()) top += 26;
  std::vector<std::pair<SvgCanvas, Eigen::AlignedBox2d>> drawn;
  double panel_h = 0;
  for (const PanelInput& p : panels) {
    SvgCanvas cv = drawPanel(tree, *p.data, p.view, opt, scale);
    Eigen::AlignedBox2d b = cv.bounds();
    if (b.isEmpty()) b.extend(V2::Zero());
    panel_h = std::max(panel_h, b.sizes().y());
    drawn.emplace_back(std::move(cv), b);
  }
  const bool captions = std::any_of(panels.begin(), panels.end(), [](const PanelInput& p) { return !p.view.caption.empty(); });
  for (size_t i = 0; i < drawn.size(); ++i) {
    const auto& [cv, b] = drawn[i];
    // Panels share a top line; each is centred in its own column.
    const V2 offset(x - b.min().x(), top - b.min().y() + (panel_h - b.sizes().y()) / 2);
    all.append(cv, offset);
    if (!panels[i].view.caption.empty())
      all.text(V2(x + b.sizes().x() / 2, top + panel_h + 16), panels[i].view.caption, 12, "middle",
               "class=\"caption\" fill=\"#444\"");
    x += b.sizes().x() + gap;
  }
  double width = x - gap + margin;
  double y = top + panel_h + (captions ? 30 : 8);
  if (opt.legend) {
    const int n = tree.numJoints();
    const double sw = 12, font = 12;
    const std::string a_name = tree.spec().frames[0].name, b_name = tree.spec().frames[1].name;
    const std::string note = "light: frame " + a_name + " (U_" + a_name + ") · dark: frame " + b_name + " (U_" +
                             b_name + ")";
    double lx = margin;
    if (n <= 24) {
      for (int m = 0; m < n; ++m) {
        const std::string& id = tree.assembly->ids[static_cast<size_t>(m)];
        const double item_w = 2 * sw + 6 + estimateTextWidth(id, font) + 16;
        if (lx + item_w > std::max(width, 360.0) - margin && lx > margin) {
          lx = margin;
          y += 20;
        }
        for (int f = 0; f < 2; ++f) {
          const double x0 = lx + f * sw;
          all.polygon({V2(x0, y), V2(x0 + sw, y), V2(x0 + sw, y + sw), V2(x0, y + sw)},
                      "class=\"swatch\" fill=\"" + frameTone(paletteIndex(opt, m), f).hex() + "\" stroke=\"" +
                          frameTone(paletteIndex(opt, m), f).scaled(0.45).hex() + "\" stroke-width=\"0.8\"");
        }
        all.text(V2(lx + 2 * sw + 5, y + sw / 2), id, font, "start", "fill=\"#222\"");
        lx += item_w;
      }
      y += 22;
    }
    all.text(V2(margin, y + 6), note, 11.5, "start", "class=\"legend-note\" fill=\"#555\"");
    y += 16;
  }
  if (!opt.forces.empty()) {  // the arrows' scale: a horizontal arrow of a round number of newtons
    double largest = 0;
    for (const ForceArrow& f : opt.forces) largest = std::max(largest, f.force.norm());
    const double mpn = metresPerNewton(opt, edge);
    const double newtons = roundNewtons(largest);
    const double len = std::max(4.0, newtons * mpn * scale);
    const double yy = y + 10;
    all.raw("<g class=\"force-scale\" data-newtons=\"" + formatNumber(newtons) + "\" data-px=\"" +
            formatNumber(newtons * mpn * scale) + "\">");
    all.polyline({V2(margin, yy), V2(margin + len - 7, yy)}, "stroke=\"#c2185b\" stroke-width=\"2.2\"");
    all.polygon({V2(margin + len, yy), V2(margin + len - 8, yy - 3.4), V2(margin + len - 8, yy + 3.4)},
                "fill=\"#c2185b\"");
    all.text(V2(margin + len + 8, yy), "= " + formatNumber(newtons) + " N (contact forces, floor on robot)", 11.5,
             "start", "class=\"legend-note\" fill=\"#555\"");
    all.raw("</g>");
    y += 22;
  }
  for (const std::string& note : opt.notes) {
    all.text(V2(margin, y + 6), note, 11.5, "start", "class=\"legend-note\" fill=\"#333\"");
    y += 16;
  }
  if (!opt.title.empty()) all.text(V2(margin, margin + 9), opt.title, 15, "start", "class=\"title\" font-weight=\"bold\" fill=\"#111\"");
  const Eigen::AlignedBox2d b = all.bounds();
  width = std::max(width, b.max().x() + margin);
  const double height = std::max(y + margin, b.max().y() + margin);
  std::string out;
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + formatNumber(std::ceil(width), 0) + "\" height=\"" +
         formatNumber(std::ceil(height), 0) + "\" viewBox=\"0 0 " + formatNumber(std::ceil(width), 0) + " " +
         formatNumber(std::ceil(height), 0) + "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n";
  out += "<title>" + xmlEscape(opt.title.empty() ? (tree.assembly->name.empty() ? "assembly" : tree.assembly->name)
                                                 : opt.title) + "</title>\n";
  out += "<rect class=\"background\" x=\"0\" y=\"0\" width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  all.write(out, V2::Zero());
  out += "</svg>\n";
  return out;
}

}  // namespace

std::string drawAssemblySvg(const KinematicTree& tree, const KinematicsData& data, const AssemblyDrawOptions& options) {
  std::vector<PanelInput> panels;
  for (const AssemblyView& v : options.views) panels.push_back({&data, v});
  return compose(tree, panels, options);
}

std::string drawAssemblyPanelsSvg(const KinematicTree& tree, const std::vector<AssemblyPanel>& panels,
                                  const AssemblyDrawOptions& options) {
  std::vector<KinematicsData> datas;
  datas.reserve(panels.size());
  for (const AssemblyPanel& p : panels) {
    datas.emplace_back(tree);
    forwardKinematics(tree, datas.back(), p.alpha);
  }
  std::vector<PanelInput> in;
  for (size_t i = 0; i < panels.size(); ++i) in.push_back({&datas[i], panels[i].view});
  return compose(tree, in, options);
}

}  // namespace m2r::report
