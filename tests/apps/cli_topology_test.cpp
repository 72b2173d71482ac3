// The m2r CLI's topology commands (validate, kinematics, export), run as a subprocess: exit codes, the JSON
// contract, and that the printed numbers are the library's.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "cli_run.hpp"
#include "m2r/topology/collision.hpp"
#include "m2r/topology/forward_kinematics.hpp"

namespace m2r {
namespace {

using test::runM2r;
const std::string kExamples = "examples/assemblies/";

TEST(CliValidate, EveryExampleIsValidAndSummarised) {
  for (const char* name : {"two-branch", "quadruped", "snake", "ring"}) {
    const auto r = runM2r("validate " + kExamples + name + ".yaml");
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
    EXPECT_NE(r.out.find("modules:     6"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("link bodies: 7"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(std::string(name) == "ring" ? "structure:   loop" : "structure:   tree"), std::string::npos) << r.out;
  }
  const auto j = runM2r("validate " + kExamples + "ring.yaml --json");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const auto v = nlohmann::json::parse(j.out);
  EXPECT_EQ(v["structure"], "loop");
  EXPECT_EQ(v["loops"], 1);
  EXPECT_EQ(v["base"], "r1");
}

TEST(CliValidate, BadFilesExitTwoWithFileLineAndValue) {
  const auto dir = test::tempDir("cli_bad");
  const std::string bad = (dir / "bad.yaml").string();
  {
    std::ofstream out(bad);
    out << "name: x\nmodules: [a, b]\nconnections:\n  - {active: b, passive: a, face: C7, orientation: 0}\n";
  }
  const auto r = runM2r("validate '" + bad + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(bad + ":4:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("C7"), std::string::npos) << r.err;
  const auto missing = runM2r("validate /nonexistent/file.yaml");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/file.yaml"), std::string::npos) << missing.err;
  std::filesystem::remove_all(dir);
}

TEST(CliFlags, HelpIsZeroAndUnknownFlagsAreTwo) {
  EXPECT_EQ(runM2r("--help").exit_code, 0);
  for (const char* sub : {"validate", "kinematics", "export"}) {
    const auto h = runM2r(std::string(sub) + " --help");
    EXPECT_EQ(h.exit_code, 0) << sub;
    EXPECT_NE(h.out.find("FILE"), std::string::npos) << h.out;
  }
  EXPECT_EQ(runM2r("validate " + kExamples + "snake.yaml --no-such-flag").exit_code, 2);
  EXPECT_EQ(runM2r("no-such-command").exit_code, 2);
  EXPECT_EQ(runM2r("").exit_code, 2);
  const auto q = runM2r("kinematics " + kExamples + "snake.yaml --q 0,0,abc,0,0,0");
  EXPECT_EQ(q.exit_code, 2);
  EXPECT_NE(q.err.find("--q"), std::string::npos) << q.err;
  EXPECT_NE(q.err.find("abc"), std::string::npos) << q.err;
  const auto n = runM2r("kinematics " + kExamples + "snake.yaml --q 0,0");
  EXPECT_EQ(n.exit_code, 2);
  EXPECT_NE(n.err.find("expected 6 values"), std::string::npos) << n.err;
  const auto lim = runM2r("kinematics " + kExamples + "snake.yaml --q 0,0,2.0,0,0,0");
  EXPECT_EQ(lim.exit_code, 2);
  EXPECT_NE(lim.err.find("limits"), std::string::npos) << lim.err;
  EXPECT_EQ(runM2r("export " + kExamples + "snake.yaml --format step -o /tmp/x").exit_code, 2);
}

// The JSON contract: exact names and shapes, and the numbers equal the library's forward kinematics.
TEST(CliKinematics, JsonContractMatchesLibrary) {
  const std::uint64_t seed = 5150;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  for (const char* name : {"two-branch", "quadruped", "ring"}) {
    const Assembly a = loadAssembly(kExamples + name + ".yaml");
    const KinematicTree tree = buildKinematicTree(a);
    Eigen::VectorXd q(a.size());
    std::string qs;
    for (int i = 0; i < a.size(); ++i) {
      q[i] = angle(rng);
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g", q[i]);
      qs += (i ? "," : "") + std::string(buf);
    }
    SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed) + " q " + qs);
    const auto r = runM2r("kinematics " + kExamples + name + ".yaml --q " + qs + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_TRUE(j.contains("modules") && j.contains("bodies") && j.contains("collision"));
    ASSERT_TRUE(j["collision"].is_boolean());
    KinematicsData data(tree);
    forwardKinematics(tree, data, q);
    ASSERT_EQ(j["modules"].size(), static_cast<size_t>(a.size()));
    for (int m = 0; m < a.size(); ++m) {
      const auto& jm = j["modules"][m];
      EXPECT_EQ(jm["id"], a.ids[m]);
      for (int f = 0; f < 2; ++f) {
        const auto& T = jm[f == 0 ? "T_world_a" : "T_world_b"];
        ASSERT_EQ(T.size(), 4u);
        for (int r4 = 0; r4 < 4; ++r4) {
          ASSERT_EQ(T[r4].size(), 4u);
          for (int c = 0; c < 4; ++c) EXPECT_DOUBLE_EQ(T[r4][c].get<double>(), data.T_world_frame[m][f].matrix()(r4, c));
        }
      }
    }
    ASSERT_EQ(j["bodies"].size(), static_cast<size_t>(tree.numBodies()));
    for (int k = 0; k < tree.numBodies(); ++k) {
      const auto& b = j["bodies"][k];
      ASSERT_EQ(b["frames"].size(), tree.bodies[k].frames.size());
      EXPECT_EQ(b["frames"][0], tree.frameName(tree.bodies[k].frames[0]));
      EXPECT_DOUBLE_EQ(b["mass"].get<double>(), tree.bodies[k].mass);
      ASSERT_EQ(b["com"].size(), 3u);
      for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(b["com"][c].get<double>(), data.p_world_com[k][c]);
    }
  }
}

// The CLI's collision flag is the library's FCL check, and both outcomes occur on seeded random states.
TEST(CliKinematics, CollisionFlagIsTheLibrarysCheck) {
  const std::uint64_t seed = 31337;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-M_PI / 2, M_PI / 2);
  int collisions = 0, free = 0;
  for (const char* name : {"quadruped", "snake", "two-branch"}) {
    const Assembly a = loadAssembly(kExamples + name + ".yaml");
    const KinematicTree tree = buildKinematicTree(a);
    for (int s = 0; s < 8; ++s) {
      Eigen::VectorXd q(a.size());
      std::string qs;
      for (int i = 0; i < a.size(); ++i) {
        q[i] = s == 0 ? 0.0 : angle(rng);
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.17g", q[i]);
        qs += (i ? "," : "") + std::string(buf);
      }
      const bool expected = checkSelfCollision(tree, q).collision;
      if (s == 0) {
        EXPECT_FALSE(expected) << name << " collides at zero angles";
      }
      const auto r = runM2r("kinematics " + kExamples + name + ".yaml --q " + qs + " --json");
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const auto j = nlohmann::json::parse(r.out);
      EXPECT_EQ(j["collision"].get<bool>(), expected) << name << " seed " << seed << " q " << qs;
      EXPECT_EQ(j["collision_pairs"].empty(), !expected);
      (expected ? collisions : free)++;
    }
  }
  EXPECT_GT(collisions, 0) << "no sample collided: the comparison above proves little";
  EXPECT_GT(free, 0);
}

TEST(CliExport, WritesUrdfAndMjcfAtomically) {
  const auto dir = test::tempDir("cli_export");
  for (const char* format : {"urdf", "mjcf"}) {
    const std::string out = (dir / "sub" / (std::string("robot.") + format)).string();
    const auto r = runM2r("export " + kExamples + "two-branch.yaml --format " + format + " -o '" + out + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string text = test::readText(out);
    EXPECT_NE(text.find(std::string(format) == "urdf" ? "<robot name=\"two-branch\">" : "<mujoco model=\"two-branch\">"),
              std::string::npos);
    for (const auto& e : std::filesystem::directory_iterator(dir / "sub"))
      EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << "temporary file left behind: " << e.path();
  }
  const auto ring = runM2r("export " + kExamples + "ring.yaml --format urdf -o '" + (dir / "ring.urdf").string() + "'");
  EXPECT_EQ(ring.exit_code, 2);
  EXPECT_NE(ring.err.find("loop"), std::string::npos) << ring.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "ring.urdf"));
  // MJCF closes the loop with a weld equality.
  const auto mjcf = runM2r("export " + kExamples + "ring.yaml --format mjcf -o '" + (dir / "ring.xml").string() + "'");
  ASSERT_EQ(mjcf.exit_code, 0) << mjcf.err;
  const std::string xml = test::readText((dir / "ring.xml").string());
  EXPECT_NE(xml.find("<equality>"), std::string::npos);
  EXPECT_NE(xml.find("<weld name=\""), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace m2r
