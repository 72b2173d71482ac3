// Tests of the assembly drawings (apps/report: assembly_scene, painter_order, svg_assembly).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "m2r/report/svg_assembly.hpp"
#include "m2r/topology/collision.hpp"
#include "m2r/topology/random_assembly.hpp"
#include "report_test_xml.hpp"

namespace m2r::report {
namespace {

using test::parseViewBox;
using test::parsePoints;
using test::parseXml;
using test::XmlNode;

std::shared_ptr<const ModuleSpec> builtinSpec() {
  return std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
}

Assembly singleModule() {
  Assembly a;
  a.name = "one";
  a.spec = builtinSpec();
  a.ids = {"solo"};
  a.T_world_base.translation() = Eigen::Vector3d(0, 0, a.spec->edge / 2);
  finalizeAssembly(a);
  return a;
}

struct Drawn {
  std::string svg;
  std::unique_ptr<XmlNode> root;
};

Drawn draw(const KinematicTree& tree, const Eigen::VectorXd& q, const AssemblyDrawOptions& opt) {
  KinematicsData data(tree);
  forwardKinematics(tree, data, q);
  Drawn d;
  d.svg = drawAssemblySvg(tree, data, opt);
  d.root = parseXml(d.svg);  // throws (fails the test) if the SVG is not well-formed
  return d;
}

AssemblyDrawOptions everything() {
  AssemblyDrawOptions o;
  o.face_labels = true;
  o.frame_axes = true;
  o.axis_labels = true;
  o.joint_axes = true;
  o.title = "a <title> & \"quotes\"";
  return o;
}

// Oracle for the number of drawn sides: a box side is drawn iff its outward normal has a positive
// component towards the viewer. Computed here from the module file and the joint rotation, not from FK.
int expectedFrontSides(const ModuleSpec& spec, double alpha, const Eigen::Vector3d& d) {
  const Eigen::Matrix3d R_b = Eigen::AngleAxisd(alpha, spec.joint.axis.normalized()).toRotationMatrix();
  int count = 0;
  for (int f = 0; f < 2; ++f)
    for (const Box& b : spec.frames[static_cast<size_t>(f)].boxes) {
      (void)b;
      for (int axis = 0; axis < 3; ++axis)
        for (double sign : {-1.0, 1.0}) {
          Eigen::Vector3d n = Eigen::Vector3d::Zero();
          n[axis] = sign;
          if (f == 1) n = R_b * n;
          if (n.dot(d.normalized()) > 1e-9) ++count;
        }
    }
  return count;
}

TEST(SvgAssembly, SingleModuleDrawsExactlyTheFrontSidesOfEveryBox) {
  const Assembly a = singleModule();
  const KinematicTree tree = buildKinematicTree(a);
  AssemblyDrawOptions opt;
  opt.floor_grid = false;
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(-1, 2, 0.5), Eigen::Vector3d(0.3, -1, 2),
                                  Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(0, 0, 1)}) {
    for (double alpha : {0.0, 0.4, -1.1}) {
      SCOPED_TRACE("view " + std::to_string(d.x()) + "," + std::to_string(d.y()) + "," + std::to_string(d.z()) +
                   " alpha " + std::to_string(alpha));
      opt.views = {{d, ""}};
      Eigen::VectorXd q(1);
      q << alpha;
      const Drawn dr = draw(tree, q, opt);
      const auto faces = dr.root->withClass("polygon", "face");
      const int expected = expectedFrontSides(a.spec.operator*(), alpha, d);
      EXPECT_EQ(static_cast<int>(faces.size()), expected);
      // U_a is not turned: each of its boxes shows one side per non-zero component of d.
      int n_a = 0;
      for (const XmlNode* f : faces) n_a += f->attr("data-frame") == "a";
      EXPECT_EQ(n_a, static_cast<int>(a.spec->frames[0].boxes.size()) * static_cast<int>((d.array().abs() > 1e-12).count()));
    }
  }
}

TEST(SvgAssembly, IsWellFormedWithEveryOptionAndEscapesText) {
  const Assembly a = loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/two-branch.yaml");
  const KinematicTree tree = buildKinematicTree(a);
  AssemblyDrawOptions opt = everything();
  opt.views = {{Eigen::Vector3d(1, 1, 1), "iso"}, {Eigen::Vector3d(-1, 0.5, 0.7), "other <side>"}};
  const Drawn d = draw(tree, Eigen::VectorXd::Constant(a.size(), 0.3), opt);
  EXPECT_EQ(d.root->name, "svg");
  EXPECT_EQ(d.root->attr("xmlns"), "http://www.w3.org/2000/svg");
  ASSERT_EQ(d.root->all("title").size(), 1u);
  EXPECT_EQ(d.root->all("title")[0]->text, "a <title> & \"quotes\"");
  int captions = 0;
  for (const XmlNode* t : d.root->withClass("text", "caption")) captions += t->text == "other <side>";
  EXPECT_EQ(captions, 1);
}

// Every drawn point (polygon and polyline vertices, text anchors) lies inside the viewBox, and the
// viewBox is not much larger than the drawing (auto-fit).
TEST(SvgAssembly, ViewBoxHoldsEveryProjectedVertexAndFitsTightly) {
  const unsigned seed = 20240611;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-1.2, 1.2), dir(-1, 1);
  for (int trial = 0; trial < 30; ++trial) {
    RandomAssemblyRequest req;
    req.modules = 1 + trial % 10;
    req.seed = seed + static_cast<unsigned>(trial);
    const Assembly a = randomTreeAssembly(req);
    const KinematicTree tree = buildKinematicTree(a);
    Eigen::VectorXd q(a.size());
    for (int i = 0; i < a.size(); ++i) q[i] = angle(rng);
    Eigen::Vector3d d(dir(rng), dir(rng), dir(rng));
    if (d.norm() < 0.1) d = Eigen::Vector3d(1, 1, 1);
    AssemblyDrawOptions opt = trial % 2 ? everything() : AssemblyDrawOptions{};
    opt.views = {{d, "caption"}};
    SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial) + " modules " +
                 std::to_string(a.size()) + "\n" + assemblyToYaml(a));
    const Drawn dr = draw(tree, q, opt);
    const Eigen::Vector4d vb = parseViewBox(dr.root->attr("viewBox"));
    EXPECT_EQ(vb[0], 0);
    EXPECT_EQ(vb[1], 0);
    EXPECT_EQ(std::stod(dr.root->attr("width")), vb[2]);
    EXPECT_EQ(std::stod(dr.root->attr("height")), vb[3]);
    Eigen::AlignedBox2d drawn_faces;
    int points = 0;
    for (const std::string kind : {"polygon", "polyline"})
      for (const XmlNode* e : dr.root->all(kind))
        for (const Eigen::Vector2d& p : parsePoints(e->attr("points"))) {
          ++points;
          EXPECT_GE(p.x(), vb[0]);
          EXPECT_GE(p.y(), vb[1]);
          EXPECT_LE(p.x(), vb[0] + vb[2]);
          EXPECT_LE(p.y(), vb[1] + vb[3]);
          if (e->hasClass("face")) drawn_faces.extend(p);
        }
    for (const XmlNode* t : dr.root->all("text")) {
      const double x = std::stod(t->attr("x")), y = std::stod(t->attr("y"));
      EXPECT_TRUE(x >= 0 && x <= vb[2] && y >= 0 && y <= vb[3]) << "text '" << t->allText() << "' at " << x << "," << y;
    }
    ASSERT_GT(points, 0);
    // Tight: the solids span a good part of the picture (the rest is grid, labels, legend, margins).
    EXPECT_GT(drawn_faces.sizes().x(), 0.25 * vb[2]);
    EXPECT_LT(drawn_faces.min().x(), 0.5 * vb[2]);
  }
}

// Oracle for the painter's order: at sample points, the last face drawn that covers the point must be the
// face nearest to the viewer there (a ray cast), on random collision-free assemblies and views.
TEST(AssemblyScene, PainterOrderAgreesWithRayCasting) {
  const unsigned seed = 777;
  std::mt19937 rng(seed);
  // |alpha| < 0.6: beyond about 39 degrees U_b's base plate box reaches into U_a's box of the same module
  // (the boxes are a coarse model; the checker ignores pairs within a module), and solids that interpenetrate
  // have no painter's order.
  std::uniform_real_distribution<double> angle(-0.6, 0.6), dir(-1, 1);
  int checked_points = 0, scenes = 0;
  for (int trial = 0; trial < 60 && scenes < 40; ++trial) {
    RandomAssemblyRequest req;
    req.modules = 2 + trial % 9;
    req.seed = seed * 31 + static_cast<unsigned>(trial);
    const Assembly a = randomTreeAssembly(req);
    const KinematicTree tree = buildKinematicTree(a);
    Eigen::VectorXd q(a.size());
    for (int i = 0; i < a.size(); ++i) q[i] = angle(rng);
    KinematicsData data(tree);
    forwardKinematics(tree, data, q);
    CollisionChecker checker(tree);
    if (checker.check(data, {.first_only = true}).collision) continue;
    ++scenes;
    Eigen::Vector3d d(dir(rng), dir(rng), dir(rng));
    if (d.norm() < 0.1) d = Eigen::Vector3d(1, -1, 1);
    const OrthoCamera cam(d);
    const AssemblyScene scene = buildAssemblyScene(tree, data, cam);
    Eigen::AlignedBox2d box;
    for (const SceneFace& f : scene.faces)
      for (const auto& p : f.p_view) box.extend(p);
    const int n = 40;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const Eigen::Vector2d s = box.min() + Eigen::Vector2d((i + 0.5) / n * box.sizes().x(), (j + 0.37) / n * box.sizes().y());
        int top = -1, nearest = -1;
        double nearest_depth = -1e300;
        for (int k = 0; k < static_cast<int>(scene.faces.size()); ++k) {
          const SceneFace& f = scene.faces[static_cast<size_t>(k)];
          if (!f.covers(s, 1e-7)) continue;
          top = k;  // drawn later = on top
          const double t = f.depthAt(cam, s);
          if (t > nearest_depth) nearest_depth = t, nearest = k;
        }
        if (top < 0) continue;
        ++checked_points;
        const double top_depth = scene.faces[static_cast<size_t>(top)].depthAt(cam, s);
        // Boxes may overlap by up to the collision margin (0.5 mm) without counting as a collision.
        EXPECT_NEAR(top_depth, nearest_depth, 1e-3)
            << "seed " << seed << " trial " << trial << " view " << d.transpose() << " q " << q.transpose()
            << " point " << s.transpose() << ": face " << top << " drawn on top, face " << nearest << " is nearer\n"
            << assemblyToYaml(a);
      }
  }
  EXPECT_GE(scenes, 20);
  EXPECT_GT(checked_points, 10000);
}

TEST(AssemblyScene, ConvexOverlapOfSquaresIsTheirIntersection) {
  auto square = [](double x, double y, double s) {
    return std::vector<Eigen::Vector2d>{{x, y}, {x + s, y}, {x + s, y + s}, {x, y + s}};
  };
  const PolygonOverlap o = convexOverlap(square(0, 0, 2), square(1, 1, 2));
  EXPECT_NEAR(o.area, 1.0, 1e-12);
  EXPECT_NEAR(o.centroid.x(), 1.5, 1e-12);
  EXPECT_NEAR(o.centroid.y(), 1.5, 1e-12);
  EXPECT_NEAR(convexOverlap(square(0, 0, 1), square(1, 0, 1)).area, 0.0, 1e-12);  // edge contact only
  EXPECT_NEAR(convexOverlap(square(0, 0, 1), square(3, 3, 1)).area, 0.0, 1e-12);
}

TEST(AssemblyScene, BackFacesAreCulledAndCameraIsRightHanded) {
  const Assembly a = singleModule();
  const KinematicTree tree = buildKinematicTree(a);
  KinematicsData data(tree);
  forwardKinematics(tree, data, Eigen::VectorXd::Zero(1));
  const OrthoCamera cam(Eigen::Vector3d(2, 1, 3));
  EXPECT_NEAR(cam.right.cross(cam.up).dot(cam.toward_viewer), 1.0, 1e-12);
  EXPECT_GT(cam.up.z(), 0);  // world z points up on the picture
  const AssemblyScene scene = buildAssemblyScene(tree, data, cam);
  const int boxes = static_cast<int>(a.spec->frames[0].boxes.size() + a.spec->frames[1].boxes.size());
  EXPECT_EQ(static_cast<int>(scene.faces.size()) + scene.culled, 6 * boxes);
  for (const SceneFace& f : scene.faces) EXPECT_GT(f.n_world.dot(cam.toward_viewer), 0);
  EXPECT_THROW(OrthoCamera(Eigen::Vector3d::Zero()), std::invalid_argument);
  AssemblyDrawOptions none;
  none.views.clear();
  EXPECT_THROW(drawAssemblySvg(tree, data, none), std::invalid_argument);
}

TEST(SvgAssembly, FaceLabelsOnlyOnVisibleFreeFaces) {
  const Assembly one = singleModule();
  const KinematicTree tree1 = buildKinematicTree(one);
  AssemblyDrawOptions opt;
  opt.face_labels = true;
  // A lone module has nothing in front of its faces: labelled = faces whose normal faces the viewer.
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(-1, -1, 1), Eigen::Vector3d(1, -1, 0.5)}) {
    opt.views = {{d, ""}};
    const Drawn dr = draw(tree1, Eigen::VectorXd::Zero(1), opt);
    std::set<std::string> labelled, expected;
    for (const XmlNode* t : dr.root->withClass("text", "face-label")) labelled.insert(t->text);
    for (const FaceSpec& f : one.spec->faces)
      if ((f.T_frame_face.linear().col(2)).dot(d.normalized()) > 0.12) expected.insert(f.name);
    EXPECT_EQ(labelled, expected) << "view " << d.transpose();
  }
  // In an assembly, docked faces are hidden inside: neither the passive face nor the active C0 is labelled.
  const Assembly a = loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/two-branch.yaml");
  const KinematicTree tree = buildKinematicTree(a);
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(-1, -1, 1), Eigen::Vector3d(1, -1, -1)}) {
    opt.views = {{d, ""}};
    const Drawn dr = draw(tree, Eigen::VectorXd::Zero(a.size()), opt);
    std::set<std::pair<std::string, std::string>> labelled;
    for (const XmlNode* t : dr.root->withClass("text", "face-label")) labelled.insert({t->attr("data-module"), t->text});
    EXPECT_FALSE(labelled.empty());
    for (const Connection& c : a.connections) {
      EXPECT_FALSE(labelled.count({a.ids[static_cast<size_t>(c.passive)], a.spec->face(c.face).name}))
          << a.describe(c) << " view " << d.transpose();
      EXPECT_FALSE(labelled.count({a.ids[static_cast<size_t>(c.active)], a.spec->face(a.spec->activeFace()).name}))
          << a.describe(c) << " view " << d.transpose();
    }
  }
}

TEST(SvgAssembly, EveryModuleLabelledOnceAndColouredInTwoTonesOfItsHue) {
  const Assembly a = loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/quadruped.yaml");
  const KinematicTree tree = buildKinematicTree(a);
  const Drawn dr = draw(tree, Eigen::VectorXd::Zero(a.size()), AssemblyDrawOptions{});
  std::multiset<std::string> labels;
  for (const XmlNode* t : dr.root->withClass("text", "module-label")) labels.insert(t->text);
  for (const std::string& id : a.ids) EXPECT_EQ(labels.count(id), 1u) << id;
  EXPECT_EQ(labels.size(), a.ids.size());
  // Each side's fill is its frame tone times a shade in (0, 1]: the channel ratios of the tone survive.
  std::set<std::string> tones;
  for (const XmlNode* f : dr.root->withClass("polygon", "face")) {
    const int m = a.indexOf(f->attr("data-module"));
    ASSERT_GE(m, 0);
    const int fr = f->attr("data-frame") == "a" ? 0 : 1;
    const Rgb tone = frameTone(m, fr), fill = Rgb::fromHex(f->attr("fill"));
    const double k = (fill.r + fill.g + fill.b) / (tone.r + tone.g + tone.b);
    EXPECT_GT(k, 0.3);
    EXPECT_LE(k, 1.0 + 1e-9);
    EXPECT_NEAR(fill.r, k * tone.r, 3.0 / 255) << f->attr("fill") << " vs tone " << tone.hex();
    EXPECT_NEAR(fill.g, k * tone.g, 3.0 / 255);
    EXPECT_NEAR(fill.b, k * tone.b, 3.0 / 255);
    tones.insert(tone.hex());
  }
  EXPECT_EQ(tones.size(), 2 * a.ids.size());  // U_a and U_b of every module differ, and modules differ

  // Drawn tiny (edge 10 px), the cubes carry no labels.
  AssemblyDrawOptions tiny;
  tiny.pixels_per_metre = 100;
  const Drawn small = draw(tree, Eigen::VectorXd::Zero(a.size()), tiny);
  EXPECT_TRUE(small.root->withClass("text", "module-label").empty());
  EXPECT_EQ(small.root->withClass("polygon", "face").size(), dr.root->withClass("polygon", "face").size());
}

TEST(SvgAssembly, HiddenAxisSegmentsAreFaint) {
  // The z axis of a lone module starts at its centre, inside the cube: the part inside is hidden, the part
  // above the top face is visible.
  const Assembly a = singleModule();
  const KinematicTree tree = buildKinematicTree(a);
  AssemblyDrawOptions opt;
  opt.frame_axes = true;
  const Drawn dr = draw(tree, Eigen::VectorXd::Zero(1), opt);
  int hidden_blue = 0, visible_blue = 0;
  for (const XmlNode* l : dr.root->all("polyline")) {
    if (l->attr("stroke") != "#1f4fd6") continue;
    (l->hasClass("hidden-line") ? hidden_blue : visible_blue)++;
  }
  EXPECT_GE(hidden_blue, 1);
  EXPECT_GE(visible_blue, 1);
}

// Force arrows: one "force" group per force, its head's tip at the force's point, its tail at
// point - force * metres_per_newton, seen through the same camera (px = scale * projection, y down); the
// legend's scale arrow is a round number of newtons at the same px per newton; a zero force is a dot.
TEST(SvgAssembly, ForceArrowsPointAtTheirPointsToScale) {
  const Assembly a = singleModule();
  const KinematicTree tree(buildKinematicTree(a));
  const Eigen::Vector3d c = a.T_world_base.translation();
  AssemblyDrawOptions opt;
  opt.floor_line = true;
  opt.notes = {"stable: margin 0.01 m"};
  const std::vector<Eigen::Vector3d> points = {c + Eigen::Vector3d(0.04, 0.03, -0.05), c + Eigen::Vector3d(-0.04, 0.03, -0.05),
                                               c + Eigen::Vector3d(-0.04, -0.03, -0.05), c + Eigen::Vector3d(0.04, -0.03, -0.05)};
  const std::vector<Eigen::Vector3d> forces = {{0.3, 0, 2.5}, {0, -0.2, 1.5}, {0, 0, 0}, {0.1, 0.1, 3.8}};
  for (size_t i = 0; i < points.size(); ++i) opt.forces.push_back({points[i], forces[i]});
  const Drawn d = draw(tree, Eigen::VectorXd::Zero(1), opt);
  const auto groups = d.root->withClass("g", "force");
  ASSERT_EQ(groups.size(), 4u);
  EXPECT_EQ(d.root->withClass("polygon", "force-dot").size(), 1u);
  EXPECT_EQ(d.root->withClass("polyline", "floor-line").size(), 1u);
  const auto scale_legend = d.root->withClass("g", "force-scale");
  ASSERT_EQ(scale_legend.size(), 1u);
  const double newtons = std::stod(scale_legend[0]->attr("data-newtons"));
  EXPECT_EQ(newtons, 1.0);  // half the largest force (|f| = 3.80 N) rounded down to 1, 2 or 5 x 10^k
  const double px_per_newton = std::stod(scale_legend[0]->attr("data-px")) / newtons;
  // The largest force is drawn 1.5 edges long by default: px per newton = 1.5 l * scale / |f|max.
  const OrthoCamera cam(Eigen::Vector3d(1, 1, 1));
  auto view = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d s = cam.project(p);
    return Eigen::Vector2d(s.x(), -s.y());
  };
  std::vector<Eigen::Vector2d> tips;
  std::vector<int> with_head;
  for (size_t i = 0; i < groups.size(); ++i) {
    const auto heads = groups[i]->withClass("polygon", "force-head");
    if (forces[i].isZero()) {
      EXPECT_TRUE(heads.empty());
      continue;
    }
    ASSERT_EQ(heads.size(), 1u);
    tips.push_back(parsePoints(heads[0]->attr("points"))[0]);
    with_head.push_back(static_cast<int>(i));
    // The tail: the first point of the first shaft piece, at scale from the tip.
    const auto shaft = groups[i]->all("polyline");
    ASSERT_FALSE(shaft.empty());
    const Eigen::Vector2d tail = parsePoints(shaft[0]->attr("points"))[0];
    const Eigen::Vector2d expect = view(forces[i]) * px_per_newton;  // tip - tail, px
    EXPECT_NEAR((tips.back() - tail - expect).norm(), 0, 0.05) << "force " << i;
  }
  // Tips sit at the points: the px offsets between tips are the scene's, at the drawing's scale.
  const double px_per_m = px_per_newton * forces[3].norm() / (1.5 * a.spec->edge);
  for (size_t k = 1; k < tips.size(); ++k) {
    const Eigen::Vector2d expect = (view(points[with_head[k]]) - view(points[with_head[0]])) * px_per_m;
    EXPECT_NEAR((tips[k] - tips[0] - expect).norm(), 0, 0.05) << k;
  }
  EXPECT_NE(d.svg.find("stable: margin 0.01 m"), std::string::npos);
}

}  // namespace
}  // namespace m2r::report
