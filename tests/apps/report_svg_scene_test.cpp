// Tests of the floor top view (apps/report/src/svg_scene.cpp): footprints against the module file's boxes,
// the map's scale and origin read back from the picture, paths, highlight, obstacles, well-formed XML.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "m2r/report/svg_scene.hpp"
#include "report_test_xml.hpp"

namespace m2r::report {
namespace {

using test::parsePoints;
using test::parseViewBox;
using test::parseXml;
using test::XmlNode;

double polygonArea(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const auto& u = p[i];
    const auto& w = p[(i + 1) % p.size()];
    a += u.x() * w.y() - w.x() * u.y();
  }
  return a / 2;
}

// An upright module at a floor pose: frame 0 at (x, y, edge / 2) turned by yaw; frame 1 turned by alpha
// about the joint axis (the module file's joint, as forward kinematics does it).
TopViewModule upright(const std::string& id, double x, double y, double yaw, double alpha, int color) {
  const ModuleSpec& spec = defaultModuleSpec();
  TopViewModule m;
  m.id = id;
  m.color = color;
  m.T_world_frame[0] = Eigen::Translation3d(x, y, spec.edge / 2) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  m.T_world_frame[1] = m.T_world_frame[0] * expRevolute(spec.joint.axis, spec.joint.point, alpha);
  return m;
}

/// An empty top view of the built-in module type on a floor_x by floor_y m floor.
SceneTopView viewOnFloor(double floor_x, double floor_y) {
  SceneTopView v;
  v.spec = &defaultModuleSpec();
  v.floor_x = floor_x;
  v.floor_y = floor_y;
  return v;
}

Eigen::Vector3d readTriple(const std::string& s) {
  std::istringstream in(s);
  Eigen::Vector3d v;
  in >> v.x() >> v.y() >> v.z();
  return v;
}

struct Map {
  double scale = 0;
  Eigen::Vector2d origin;
  Eigen::Vector2d world(const Eigen::Vector2d& px) const { return {(px.x() - origin.x()) / scale, (origin.y() - px.y()) / scale}; }
};

Map readMap(const XmlNode& root) {
  const auto maps = root.withClass("g", "map");
  EXPECT_EQ(maps.size(), 1u);
  Map m;
  m.scale = std::stod(maps.at(0)->attr("data-scale"));
  std::istringstream in(maps.at(0)->attr("data-origin"));
  in >> m.origin.x() >> m.origin.y();
  return m;
}

TEST(SvgSceneTest, ConvexHullOfASquareWithInnerPointsIsTheSquareCounterClockwise) {
  std::vector<Eigen::Vector2d> pts = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}, {0.2, 0.7}};
  const auto h = convexHull2d(pts);
  ASSERT_EQ(h.size(), 4u);
  EXPECT_NEAR(polygonArea(h), 1.0, 1e-15);  // positive: counter-clockwise
}

TEST(SvgSceneTest, FootprintOfAnUprightModuleIsInvariantUnderYawAndMovesWithIt) {
  // Oracles: a rigid motion in the plane keeps the hull's area, and every projected box vertex (computed
  // here from the module file) lies inside the hull.
  const ModuleSpec& spec = defaultModuleSpec();
  std::mt19937 rng(20261218);
  std::uniform_real_distribution<double> u(-1, 1);
  const auto ref0 = frameFootprint(spec, 0, upright("m", 0, 0, 0, 0, 0).T_world_frame[0]);
  const double area0 = polygonArea(ref0);
  // The footprint covers at least the cube's edge x edge square (every M²rBot frame holds a body box of
  // about the module's size) and fits in the cube's circumscribed square.
  EXPECT_GT(area0, 0.2 * spec.edge * spec.edge);
  EXPECT_LT(area0, 2.0 * spec.edge * spec.edge);
  for (int trial = 0; trial < 20; ++trial) {
    const double x = u(rng), y = u(rng), yaw = 3 * u(rng);
    SCOPED_TRACE("seed 20261218, trial " + std::to_string(trial));
    const auto fp = frameFootprint(spec, 0, upright("m", x, y, yaw, 0, 0).T_world_frame[0]);
    EXPECT_NEAR(polygonArea(fp), area0, 1e-12);
    // Every projected box vertex is inside (or on) the footprint.
    for (const Box& b : spec.frames[0].boxes)
      for (int c = 0; c < 8; ++c) {
        Eigen::Vector3d p = b.center;
        for (int k = 0; k < 3; ++k) p[k] += ((c >> k) & 1 ? 0.5 : -0.5) * b.size[k];
        const Eigen::Vector2d q = (upright("m", x, y, yaw, 0, 0).T_world_frame[0] * p).head<2>();
        for (size_t i = 0; i < fp.size(); ++i) {
          const Eigen::Vector2d e = fp[(i + 1) % fp.size()] - fp[i], r = q - fp[i];
          EXPECT_GE(e.x() * r.y() - e.y() * r.x(), -1e-12);
        }
      }
  }
}

TEST(SvgSceneTest, MapPointsReadBackToWorldCoordinates) {
  const ModuleSpec& spec = defaultModuleSpec();
  SceneTopView v = viewOnFloor(2, 1.5);
  v.zoom = false;
  v.modules = {upright("m1", 0.3, -0.2, 0.4, 0, 0), upright("m2", -0.5, 0.4, -1.2, 0.8, 1)};
  v.modules[1].highlight = true;
  v.obstacles = {{"wall", Eigen::Vector3d(0.6, 0.5, 0.1), Eigen::Vector3d(0.4, 0.05, 0.2), 0.3}};
  TopViewPath path;
  path.module = "m2";
  path.poses = {Eigen::Vector3d(-0.5, 0.4, -1.2), Eigen::Vector3d(-0.5, 0.4, 0), Eigen::Vector3d(0.1, 0.4, 0)};
  v.paths = {path};
  v.poses = {{Eigen::Vector3d(0.1, 0.4, 0), "pre-dock"}};
  v.arrows = {{Eigen::Vector2d(0.3, 0.0), Eigen::Vector2d(0.3, 0.2), "n"}};
  v.title = "two modules & a <wall>";
  const std::string svg = drawSceneTopView(v);
  const auto root = parseXml(svg);
  const Map map = readMap(*root);
  ASSERT_GT(map.scale, 0);

  // The floor rectangle.
  const auto floors = root->withClass("polygon", "floor");
  ASSERT_EQ(floors.size(), 1u);
  const auto fp = parsePoints(floors[0]->attr("points"));
  ASSERT_EQ(fp.size(), 4u);
  EXPECT_NEAR(map.world(fp[0]).x(), -1.0, 1e-2);
  EXPECT_NEAR(map.world(fp[0]).y(), -0.75, 1e-2);
  EXPECT_NEAR(map.world(fp[2]).x(), 1.0, 1e-2);
  EXPECT_NEAR(map.world(fp[2]).y(), 0.75, 1e-2);

  // Two footprints per module, each the library's footprint to the 2-decimal px rounding.
  const auto prints = root->withClass("polygon", "footprint");
  ASSERT_EQ(prints.size(), 4u);
  for (const XmlNode* p : prints) {
    const int m = p->attr("data-module") == "m1" ? 0 : 1;
    const int f = p->attr("data-frame") == spec.frames[0].name ? 0 : 1;
    const auto expected = frameFootprint(spec, f, v.modules[static_cast<size_t>(m)].T_world_frame[static_cast<size_t>(f)]);
    const auto pts = parsePoints(p->attr("points"));
    ASSERT_EQ(pts.size(), expected.size());
    for (size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR((map.world(pts[i]) - expected[i]).norm(), 0, 0.01 / map.scale);
    EXPECT_EQ(p->hasClass("highlight"), m == 1) << p->attr("data-module");
  }
  // Heading ticks point from each module's centre towards its C0 (module +y, the wheels' forward): at yaw θ
  // that is (-sin θ, cos θ).
  const auto headings = root->withClass("polyline", "heading");
  ASSERT_EQ(headings.size(), 2u);
  for (const XmlNode* h : headings) {
    const int m = h->attr("data-module") == "m1" ? 0 : 1;
    const double yaw = m == 0 ? 0.4 : -1.2;
    const auto hp = parsePoints(h->attr("points"));
    ASSERT_EQ(hp.size(), 2u);
    const Eigen::Vector2d d = (map.world(hp[1]) - map.world(hp[0])).normalized();
    EXPECT_NEAR((d - Eigen::Vector2d(-std::sin(yaw), std::cos(yaw))).norm(), 0, 0.05) << h->attr("data-module");
  }
  // The obstacle's corners.
  const auto obstacles = root->withClass("polygon", "obstacle");
  ASSERT_EQ(obstacles.size(), 1u);
  EXPECT_EQ(obstacles[0]->attr("data-name"), "wall");
  const auto op = parsePoints(obstacles[0]->attr("points"));
  ASSERT_EQ(op.size(), 4u);
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& q : op) centre += map.world(q) / 4;
  EXPECT_NEAR((centre - Eigen::Vector2d(0.6, 0.5)).norm(), 0, 0.01);
  EXPECT_NEAR((map.world(op[1]) - map.world(op[0])).norm(), 0.4, 0.01);
  // The drive path.
  const auto paths = root->withClass("polyline", "drive-path");
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_EQ(paths[0]->attr("data-module"), "m2");
  const auto pp = parsePoints(paths[0]->attr("points"));
  ASSERT_EQ(pp.size(), 3u);
  for (size_t i = 0; i < 3; ++i) EXPECT_NEAR((map.world(pp[i]) - path.poses[i].head<2>()).norm(), 0, 0.01 / map.scale);
  // The pose marker and the arrow.
  const auto markers = root->withClass("g", "pose-marker");
  ASSERT_EQ(markers.size(), 1u);
  EXPECT_NEAR((readTriple(markers[0]->attr("data-pose")) - Eigen::Vector3d(0.1, 0.4, 0)).norm(), 0, 1e-12);
  EXPECT_EQ(root->withClass("g", "arrow").size(), 1u);
  // The title is escaped and the whole picture inside the viewBox.
  EXPECT_NE(svg.find("two modules &amp; a &lt;wall&gt;"), std::string::npos);
  const Eigen::Vector4d vb = parseViewBox(root->attr("viewBox"));
  for (const XmlNode* p : root->all("polygon"))
    for (const auto& q : parsePoints(p->attr("points"))) {
      EXPECT_GE(q.x(), vb[0]);
      EXPECT_GE(q.y(), vb[1]);
      EXPECT_LE(q.x(), vb[0] + vb[2]);
      EXPECT_LE(q.y(), vb[1] + vb[3]);
    }
}

TEST(SvgSceneTest, ZoomFitsTheContentAndKeepsOneMetreEqualOnBothAxes) {
  const ModuleSpec& spec = defaultModuleSpec();
  SceneTopView v = viewOnFloor(4, 4);
  v.modules = {upright("m1", 0, 0, 0, 0, 0), upright("m2", 0.3, 0, 0, 0, 1)};
  const auto root = parseXml(drawSceneTopView(v));
  std::istringstream in(root->withClass("g", "map").at(0)->attr("data-world"));
  double x0, y0, x1, y1;
  in >> x0 >> y0 >> x1 >> y1;
  // The window holds both modules plus the margin, far less than the 4 m floor.
  EXPECT_LT(x0, -spec.edge / 2);
  EXPECT_GT(x1, 0.3 + spec.edge / 2);
  EXPECT_LT(x1 - x0, 1.0);
  // Equal aspect: a footprint of a yaw-0 module is as wide as it is deep in metres, whatever the window.
  const Map map = readMap(*root);
  for (const XmlNode* p : root->withClass("polygon", "footprint")) {
    Eigen::AlignedBox2d b;
    for (const auto& q : parsePoints(p->attr("points"))) b.extend(map.world(q));
    const int f = p->attr("data-frame") == spec.frames[0].name ? 0 : 1;
    Eigen::AlignedBox2d expected;
    for (const auto& q : frameFootprint(spec, f, v.modules[0].T_world_frame[static_cast<size_t>(f)])) expected.extend(q);
    EXPECT_NEAR(b.sizes().x(), expected.sizes().x(), 0.02 / map.scale);
    EXPECT_NEAR(b.sizes().y(), expected.sizes().y(), 0.02 / map.scale);
  }
}

TEST(SvgSceneTest, RefusesMissingSpecAndBadFloor) {
  SceneTopView v;
  EXPECT_THROW(drawSceneTopView(v), std::invalid_argument);
  v.spec = &defaultModuleSpec();
  v.floor_x = 0;
  EXPECT_THROW(drawSceneTopView(v), std::invalid_argument);
  v.floor_x = 1;
  v.modules = {upright("m1", std::nan(""), 0, 0, 0, 0)};
  EXPECT_THROW(drawSceneTopView(v), std::invalid_argument);
}

}  // namespace
}  // namespace m2r::report
