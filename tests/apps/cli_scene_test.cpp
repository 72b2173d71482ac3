// m2r validate on scene files (docs/scene-format.md), run as a subprocess: every shipped scene is valid and
// summarised assembly by assembly, the JSON numbers are the library's (loadScene, contactStatics), and bad
// scenes exit 2 naming the file and the line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/planner/scene.hpp"
#include "m2r/topology/kinematic_tree.hpp"

namespace m2r {
namespace {

using test::runM2r;

std::vector<std::string> shippedScenes() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(std::string(M2R_SOURCE_DIR) + "/examples/scenes"))
    if (e.path().extension() == ".yaml") out.push_back("examples/scenes/" + e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(CliValidateScene, EveryShippedSceneIsValidAndSummarised) {
  const auto files = shippedScenes();
  ASSERT_GE(files.size(), 3u);
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    const auto r = runM2r("validate " + f);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(f + ": valid scene"), std::string::npos) << r.out;
    const planner::Scene scene = planner::loadScene(std::string(M2R_SOURCE_DIR) + "/" + f);
    for (size_t k = 0; k < scene.assemblies.size(); ++k)
      EXPECT_NE(r.out.find("[" + std::to_string(k) + "] '" + scene.assemblies[k].assembly.name + "'"), std::string::npos)
          << r.out;

    const auto j = runM2r("validate " + f + " --json");
    ASSERT_EQ(j.exit_code, 0) << j.err;
    const auto v = nlohmann::json::parse(j.out);
    EXPECT_EQ(v["valid"], true);
    EXPECT_EQ(v["kind"], "scene");
    EXPECT_EQ(v["modules"], scene.moduleCount());
    ASSERT_EQ(v["assemblies"].size(), scene.assemblies.size());
    for (size_t k = 0; k < scene.assemblies.size(); ++k) {
      const planner::PlacedAssembly& pa = scene.assemblies[k];
      const auto& e = v["assemblies"][k];
      EXPECT_EQ(e["ids"].get<std::vector<std::string>>(), pa.assembly.ids);
      EXPECT_EQ(e["modules"], pa.assembly.size());
      EXPECT_EQ(e["docks"], pa.assembly.connections.size());
      EXPECT_EQ(e["structure"], pa.assembly.isTree() ? "tree" : "loop");
      EXPECT_EQ(e["pose"]["x"].get<double>(), pa.x);
      EXPECT_EQ(e["pose"]["yaw"].get<double>(), pa.yaw);
      // The statics are the library's on the same resting assembly.
      const dynamics::Model model = dynamics::buildModel(buildKinematicTree(pa.assembly));
      dynamics::ContactStaticsData data(model);
      const auto st = dynamics::contactStatics(model, data, pa.alpha);
      EXPECT_EQ(e["resting"]["status"], toString(st.rest.status));
      EXPECT_EQ(e["statics"]["status"], dynamics::toString(st.status));
      if (std::isfinite(st.load_ratio)) {
        EXPECT_NEAR(e["statics"]["load_ratio"].get<double>(), st.load_ratio, 1e-12);
      }
    }
  }
}

TEST(CliValidateScene, ShippedScenesStand) {
  // Free upright modules and the caterpillar on its wheels stand, with the motors far from their rating.
  for (const char* f : {"six-free", "caterpillar"}) {
    const auto j = runM2r(std::string("validate examples/scenes/") + f + ".yaml --json");
    ASSERT_EQ(j.exit_code, 0) << j.err;
    const auto v = nlohmann::json::parse(j.out);
    for (const auto& e : v["assemblies"]) {
      EXPECT_EQ(e["resting"]["status"], "stable") << f;
      EXPECT_EQ(e["statics"]["status"], "feasible") << f;
      EXPECT_LE(e["statics"]["load_ratio"].get<double>(), 1.0) << f;
    }
  }
  const auto six = nlohmann::json::parse(runM2r("validate examples/scenes/six-free.yaml --json").out);
  EXPECT_EQ(six["assemblies"].size(), 6u);
  const auto cat = nlohmann::json::parse(runM2r("validate examples/scenes/caterpillar.yaml --json").out);
  ASSERT_EQ(cat["assemblies"].size(), 1u);
  EXPECT_EQ(cat["assemblies"][0]["modules"], 6);
  EXPECT_EQ(cat["assemblies"][0]["docks"], 5);
  EXPECT_EQ(cat["assemblies"][0]["structure"], "tree");
}

TEST(CliValidateScene, BadScenesExitTwoWithFileAndLine) {
  const auto dir = test::tempDir("cli_scene_bad");
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"overlap.yaml", "assemblies:\n  - {assembly: {modules: [a]}}\n  - {assembly: {modules: [b]}, pose: {x: 0.05}}\n",
       ":3: assemblies[1] ('b') intersects assemblies[0] ('a')"},
      {"typo.yaml", "name: t\nassemblies:\n  - assembly: {modules: [a]}\n    pos: {x: 1}\n", ":4: assemblies[0]: unknown key 'pos'"},
      {"joints.yaml", "assemblies:\n  - assembly: {modules: [a]}\n    joints: [3]\n", ":3: assemblies[0].joints[0] ('a'): 3 rad"},
      {"outside.yaml", "floor: {size: [1, 1]}\nassemblies:\n  - assembly: {modules: [a]}\n    pose: {x: 0.48}\n",
       ":3: assemblies[0] ('a') at x 0.48, y 0 is (partly) outside the floor"},
  };
  for (const auto& [name, text, fragment] : cases) {
    SCOPED_TRACE(name);
    const std::string path = (dir / name).string();
    std::ofstream(path) << text;
    for (const char* json : {"", " --json"}) {
      const auto r = runM2r("validate '" + path + "'" + json);
      EXPECT_EQ(r.exit_code, 2) << r.out;
      EXPECT_NE(r.err.find(path + fragment), std::string::npos) << r.err;
      EXPECT_TRUE(r.out.empty()) << r.out;
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace m2r
