// `m2r draw` as a user runs it: files written, exit codes for bad input (apps/m2r/cmd_draw.cpp).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "cli_run.hpp"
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
