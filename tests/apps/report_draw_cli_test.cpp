// `m2r draw` as a user runs it: files written, exit codes for bad input (apps/m2r/cmd_draw.cpp).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cli_run.hpp"
#include "m2r/report/assembly_scene.hpp"
#include "report_test_xml.hpp"

namespace m2r::test {
namespace {

const std::string kTwoBranch = "examples/assemblies/two-branch.yaml";

TEST(DrawCli, WritesAWellFormedPictureOfAnAssembly) {
  const auto dir = tempDir("draw");
  const std::string out = (dir / "sub" / "tb.svg").string();
  const CliResult r = runM2r("draw " + kTwoBranch + " --q 0.1,0.2,0.3,0,0.2,0.1 --module-frames --joint-axes --labels -o '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(out), std::string::npos);
  const auto root = parseXml(readText(out));
  EXPECT_EQ(root->name, "svg");
  EXPECT_GT(root->withClass("polygon", "face").size(), 20u);
  EXPECT_EQ(root->withClass("text", "module-label").size(), 6u);
  EXPECT_FALSE(root->withClass("text", "face-label").empty());
  EXPECT_FALSE(root->withClass("g", "frame-axes").empty());
  EXPECT_FALSE(root->withClass("g", "joint-axes").empty());
  // Two views make two panels with their captions; a --view before FILE takes one value, not FILE too.
  const CliResult r2 = runM2r("draw --view 1,1,1 " + kTwoBranch + " --view=-1,-1,1 --no-grid -o '" + out + "'");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const auto root2 = parseXml(readText(out));
  EXPECT_EQ(root2->withClass("text", "caption").size(), 2u);
  EXPECT_TRUE(root2->withClass("g", "floor").empty());
  std::filesystem::remove_all(dir);
}

TEST(DrawCli, ModuleOnlyShowsFramesFacesAndJointAxis) {
  const auto dir = tempDir("draw_module");
  const std::string out = (dir / "module.svg").string();
  const CliResult r = runM2r("draw --module-only -o '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto root = parseXml(readText(out));
  std::set<std::string> faces, frames;
  for (const XmlNode* t : root->withClass("text", "face-label")) faces.insert(t->text);
  for (const XmlNode* t : root->withClass("text", "frame-label")) frames.insert(t->allText());
  EXPECT_EQ(faces, (std::set<std::string>{"C0", "C1", "C2", "C3"}));  // each face is seen in some panel
  EXPECT_EQ(frames, (std::set<std::string>{"Ua", "Ub"}));            // "U" with a subscript tspan
  EXPECT_EQ(root->withClass("text", "caption").size(), 3u);
  EXPECT_FALSE(root->withClass("g", "joint-axes").empty());
  std::set<std::string> tones;
  for (const XmlNode* f : root->withClass("polygon", "face")) tones.insert(f->attr("data-frame"));
  EXPECT_EQ(tones, (std::set<std::string>{"a", "b"}));
  std::filesystem::remove_all(dir);
}

// --support floor: the rested assembly with one arrow per contact of `m2r check`, at its world point and
// with its force (data attributes), the arrow tips where the points project (px offsets between tips are
// the default isometric camera's projection at one scale), the floor line, the scale legend, the verdict.
TEST(DrawCli, SupportFloorDrawsTheContactForcesOfCheck) {
  const auto dir = tempDir("draw_floor");
  const std::string out = (dir / "floor.svg").string();
  for (const std::string& q : {std::string("0,0,0,0,1.5,0"), std::string("0,0,0,0,0,0")}) {
    SCOPED_TRACE(q);
    const CliResult r = runM2r("draw " + kTwoBranch + " --support floor --q " + q + " -o '" + out + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const CliResult c = runM2r("check " + kTwoBranch + " --support floor --q " + q + " --json");
    ASSERT_EQ(c.exit_code, 0) << c.err;
    const auto j = nlohmann::json::parse(c.out);
    const std::string svg = readText(out);
    const auto root = parseXml(svg);
    const auto arrows = root->withClass("g", "force");
    ASSERT_EQ(arrows.size(), j["contacts"].size());
    auto triple = [](const std::string& text) {
      Eigen::Vector3d v;
      char comma;
      std::istringstream in(text);
      in >> v.x() >> comma >> v.y() >> comma >> v.z();
      return v;
    };
    auto json3 = [](const nlohmann::json& a) { return Eigen::Vector3d(a[0].get<double>(), a[1].get<double>(), a[2].get<double>()); };
    const report::OrthoCamera cam(Eigen::Vector3d(1, 1, 1));
    std::vector<Eigen::Vector2d> tips, views;
    for (size_t k = 0; k < arrows.size(); ++k) {
      const Eigen::Vector3d p = triple(arrows[k]->attr("data-point")), f = triple(arrows[k]->attr("data-force"));
      EXPECT_LT((p - json3(j["contacts"][k]["point"])).norm(), 1e-12) << k;
      EXPECT_LT((f - json3(j["contacts"][k]["force"])).norm(), 1e-9) << k;
      const auto heads = arrows[k]->withClass("polygon", "force-head");
      if (heads.empty()) {  // a zero force (the LP leaves some contacts unloaded): a dot at the point
        EXPECT_EQ(arrows[k]->withClass("polygon", "force-dot").size(), 1u) << k;
        continue;
      }
      tips.push_back(parsePoints(heads[0]->attr("points"))[0]);
      const Eigen::Vector2d s = cam.project(p);
      views.emplace_back(s.x(), -s.y());
    }
    ASSERT_GE(tips.size(), 2u);
    // One scale for every tip: fitted on the pair farthest apart, checked on every tip.
    size_t far = 1;
    for (size_t k = 1; k < tips.size(); ++k)
      if ((views[k] - views[0]).norm() > (views[far] - views[0]).norm()) far = k;
    const double scale = (tips[far] - tips[0]).norm() / (views[far] - views[0]).norm();
    EXPECT_GT(scale, 100);  // px per m: the drawing's scale, about 1000
    for (size_t k = 1; k < tips.size(); ++k)
      EXPECT_LT((tips[k] - tips[0] - scale * (views[k] - views[0])).norm(), 0.1) << k;
    EXPECT_EQ(root->withClass("polyline", "floor-line").size(), 1u);
    EXPECT_EQ(root->withClass("g", "force-scale").size(), 1u);
    EXPECT_NE(svg.find("stands (stable"), std::string::npos);
    EXPECT_NE(svg.find("load ratio s* = "), std::string::npos);
  }
  // Balanced on an edge: no equilibrium, no arrows, said so.
  const CliResult e = runM2r("draw " + kTwoBranch + " --support floor --q 1.5,0,0,0,0,0 -o '" + out + "'");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const std::string svg = readText(out);
  EXPECT_NE(svg.find("does not stand"), std::string::npos);
  EXPECT_NE(svg.find("no equilibrium"), std::string::npos);
  EXPECT_TRUE(parseXml(svg)->withClass("g", "force").empty());
  // The default draws the file's pose with no forces.
  ASSERT_EQ(runM2r("draw " + kTwoBranch + " -o '" + out + "'").exit_code, 0);
  EXPECT_TRUE(parseXml(readText(out))->withClass("g", "forces").empty());
  std::filesystem::remove_all(dir);
}

TEST(DrawCli, BadInputExitsWithCode2AndSaysWhy) {
  const auto dir = tempDir("draw_bad");
  const std::string out = (dir / "x.svg").string();
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"draw -o '" + out + "'", "expected an assembly FILE"},
      {"draw --module-only " + kTwoBranch + " -o '" + out + "'", "expected no assembly FILE"},
      {"draw " + kTwoBranch + " --q 0,0,0 -o '" + out + "'", "expected 6 values"},
      {"draw " + kTwoBranch + " --q 0,0,0,0,0,2 -o '" + out + "'", "outside the joint limits"},
      {"draw " + kTwoBranch + " --view 0,0,0 -o '" + out + "'", "non-zero direction"},
      {"draw " + kTwoBranch + " --view 1,x,1 -o '" + out + "'", "--view"},
      {"draw examples/assemblies/no-such-file.yaml -o '" + out + "'", "no-such-file.yaml"},
      {"draw " + kTwoBranch, "--output"},
      {"draw --module-only --q 3 -o '" + out + "'", "outside the joint limits"},
  };
  for (const Case& c : cases) {
    const CliResult r = runM2r(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE((r.err + r.out).find(c.expect), std::string::npos) << c.args << "\nstderr: " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace m2r::test
