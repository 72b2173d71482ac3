// Scenes (planner/include/m2r/planner/scene.hpp, docs/scene-format.md): reading, the resting pose
// Trans(x, y, z) * Rz(yaw) * R_file, the round trip through sceneToYaml/sceneToJson, the shipped examples,
// and every kind of bad input with its file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "../support/temp_dir_test.hpp"
#include "../support/mutate_text.hpp"
#include "m2r/planner/scene.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/topology/collision.hpp"
#include "m2r/topology/kinematic_tree.hpp"
#include "m2r/topology/random_assembly.hpp"

namespace m2r::planner {
namespace {

namespace fs = std::filesystem;

// A folder of its own per test, removed afterwards.
class SceneFiles : public m2r::test::TempDirTest {};

const char* kChain3 = R"(name: chain3
modules: [c1, c2, c3]
connections:
  - {active: c2, passive: c1, face: C2, orientation: 0}
  - {active: c3, passive: c2, face: C2, orientation: 0}
)";

double poseError(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B) {
  return (A.matrix() - B.matrix()).cwiseAbs().maxCoeff();
}

// Lowest wheel point or box vertex of a placed assembly, m (0 when it rests on the floor).
double lowestPoint(const PlacedAssembly& pa) {
  const KinematicTree tree = buildKinematicTree(pa.assembly);
  KinematicsData data(tree);
  forwardKinematics(tree, data, pa.alpha);
  double z = std::numeric_limits<double>::infinity();
  for (int m = 0; m < pa.assembly.size(); ++m)
    for (int f = 0; f < 2; ++f)
      for (const FloorContact& c : frameFloorFeatures(*pa.assembly.spec, f))
        z = std::min(z, (data.T_world_frame[m][f] * c.p_world).z());
  return z;
}

TEST_F(SceneFiles, ReadsFileAndInlineAssembliesWithDefaults) {
  write("chain3.yaml", kChain3);
  const std::string path = write("s.yaml", R"(name: demo
floor: {size: [3, 2]}
obstacles:
  - {name: wall, center: [0, 0.8, 0.1], size: [1, 0.1, 0.2], yaw: 0}
assemblies:
  - file: chain3.yaml
    pose: {x: 0.5, y: -0.3, yaw: 1.5707963267948966}
    joints: {c2: 0.3}
  - assembly: {modules: [f1]}
  - assembly: {modules: [f2]}
    pose: {x: -0.5}
    joints: [-0.2]
)");
  const Scene s = loadScene(path);
  EXPECT_EQ(s.name, "demo");
  EXPECT_EQ(s.source, path);
  EXPECT_EQ(s.floor.size_x, 3.0);
  EXPECT_EQ(s.floor.size_y, 2.0);
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].name, "wall");
  EXPECT_EQ(s.obstacles[0].line, 4);
  ASSERT_EQ(s.assemblies.size(), 3u);
  EXPECT_EQ(s.moduleCount(), 5);
  EXPECT_EQ(s.find("c3"), std::make_pair(0, 2));
  EXPECT_EQ(s.find("f2"), std::make_pair(2, 0));
  EXPECT_EQ(s.find("nope"), std::make_pair(-1, -1));
  const PlacedAssembly& chain = s.assemblies[0];
  EXPECT_EQ(chain.line, 6);
  EXPECT_EQ(chain.alpha, Eigen::Vector3d(0, 0.3, 0));
  // Resting pose: base at (x, y), turned by yaw, lowest point on the floor.
  EXPECT_NEAR(chain.assembly.T_world_base.translation().x(), 0.5, 1e-15);
  EXPECT_NEAR(chain.assembly.T_world_base.translation().y(), -0.3, 1e-15);
  EXPECT_LT((chain.assembly.T_world_base.linear() -
             Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix()).norm(), 1e-15);
  EXPECT_NEAR(lowestPoint(chain), 0.0, 1e-12);
  // An upright module stands on its wheels, 0.052 m below its frame origin.
  const PlacedAssembly& f1 = s.assemblies[1];
  EXPECT_EQ(f1.assembly.name, "f1");
  EXPECT_EQ(f1.alpha, Eigen::VectorXd::Zero(1));
  EXPECT_EQ(f1.x, 0.0);
  EXPECT_EQ(f1.yaw, 0.0);
  EXPECT_NEAR(f1.assembly.T_world_base.translation().z(), 0.052, 1e-15);
  EXPECT_EQ(s.assemblies[2].alpha[0], -0.2);
  // Default floor.
  const Scene d = parseScene("assemblies: [{assembly: {modules: [a]}}]\n", "d.yaml");
  EXPECT_EQ(d.floor.size_x, 4.0);
  EXPECT_EQ(d.floor.size_y, 4.0);
  EXPECT_EQ(d.name, "d");
  EXPECT_TRUE(d.obstacles.empty());
}

TEST_F(SceneFiles, FileAttitudeThenSceneYaw) {
  // base_pose rpy [pi/2, 0, 0] (on its side) and xyz far away (ignored), then the scene's yaw on top.
  write("side.yaml", "modules: [s1]\nbase_pose: {xyz: [7, 8, 9], rpy: [1.5707963267948966, 0, 0]}\n");
  const Scene s = loadScene(write("s.yaml", "assemblies:\n  - {file: side.yaml, pose: {x: 0.1, y: 0.2, yaw: 0.5}}\n"));
  const PlacedAssembly& pa = s.assemblies[0];
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                   Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_LT((pa.assembly.T_world_base.linear() - expected).norm(), 1e-12);
  EXPECT_NEAR(pa.assembly.T_world_base.translation().x(), 0.1, 1e-15);
  EXPECT_NEAR(pa.assembly.T_world_base.translation().y(), 0.2, 1e-15);
  EXPECT_NEAR(lowestPoint(pa), 0.0, 1e-12);
  // On its side the module lies on a box face: its frame origin is half an edge above the floor.
  EXPECT_NEAR(pa.assembly.T_world_base.translation().z(), 0.05, 1e-12);
}

TEST_F(SceneFiles, LoadSceneOrAssembly) {
  const std::string a = write("chain3.yaml", kChain3);
  EXPECT_FALSE(isSceneText(kChain3));
  EXPECT_TRUE(isSceneText("assemblies: []"));
  EXPECT_TRUE(isSceneText("{\"assemblies\": [{\"assembly\": {\"modules\": [\"x\"]}}]}"));
  EXPECT_FALSE(isSceneText("[1, 2"));
  EXPECT_FALSE(isSceneText("- assemblies"));
  EXPECT_TRUE(isSceneText("\"\\x61ssemblies\": []"));  // the key spelled with an escape is still the key
  EXPECT_FALSE(isSceneText("modules: [a]\nname: \"\\x61\"\n"));
  const Scene s = loadSceneOrAssembly(a);
  ASSERT_EQ(s.assemblies.size(), 1u);
  EXPECT_EQ(s.assemblies[0].assembly.ids, (std::vector<std::string>{"c1", "c2", "c3"}));
  EXPECT_EQ(s.assemblies[0].x, 0.0);
  EXPECT_EQ(s.floor.size_x, 4.0);
  EXPECT_NEAR(s.assemblies[0].assembly.T_world_base.translation().z(), 0.052, 1e-15);
  const Scene t = loadSceneOrAssembly(write("t.yaml", "assemblies: [{assembly: {modules: [q]}, pose: {x: 1}}]\n"));
  EXPECT_EQ(t.assemblies[0].x, 1.0);
}

TEST(Scene, TippingAssembliesAreNotBadInput) {
  // Search seeded random trees and joint angles for an assembly that does not stand; the scene loads anyway.
  const std::uint64_t seed = 12;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5 * M_PI, 0.5 * M_PI);
  bool found = false;
  for (int trial = 0; trial < 400 && !found; ++trial) {
    RandomAssemblyRequest req;
    req.modules = 5;
    req.seed = seed * 1000 + trial;
    Scene s;
    PlacedAssembly pa;
    pa.assembly = randomTreeAssembly(req);
    pa.alpha = Eigen::VectorXd(5);
    for (int i = 0; i < 5; ++i) pa.alpha[i] = u(rng);
    const KinematicTree tree = buildKinematicTree(pa.assembly);
    if (checkSelfCollision(tree, pa.alpha, {.first_only = true}).collision) continue;
    KinematicsData data(tree);
    if (restOnFloor(tree, data, pa.alpha).stable) continue;
    s.assemblies.push_back(pa);
    EXPECT_NO_THROW(finalizeScene(s)) << "seed " << seed << " trial " << trial;
    Scene back = parseScene(sceneToYaml(s), "tips.yaml");
    EXPECT_EQ(back.assemblies[0].alpha, pa.alpha);
    found = true;
  }
  EXPECT_TRUE(found) << "seed " << seed;
}

// Random valid scenes: random trees placed 1.2 m apart with random yaw, joints (no self-collision) and an
// attitude from a random quarter-turn roll; obstacles in the free corners.
Scene randomScene(std::mt19937_64& rng, std::uint64_t seed) {
  std::uniform_real_distribution<double> u(-1, 1);
  Scene s;
  s.name = "random";
  s.floor = {5, 5};
  for (int k = 0; k < 4; ++k) {
    RandomAssemblyRequest req;
    req.modules = 1 + static_cast<int>(seed % 3) + k % 2;
    req.seed = seed * 10 + k;
    PlacedAssembly pa;
    pa.assembly = randomTreeAssembly(req);
    for (auto& id : pa.assembly.ids) id = "k" + std::to_string(k) + "_" + id;
    pa.x = -1.2 + 1.2 * (k % 3) + 0.1 * u(rng);
    pa.y = -0.6 + 1.2 * (k / 3) + 0.1 * u(rng);
    pa.yaw = M_PI * u(rng);
    pa.assembly.T_world_base = poseFromXyzRpy(
        Eigen::Vector3d::Zero(), Eigen::Vector3d(M_PI / 2 * std::floor(2 * (1 + u(rng))), 0, 0));
    const KinematicTree tree = buildKinematicTree(pa.assembly);
    do {
      pa.alpha = Eigen::VectorXd(pa.assembly.size());
      for (int i = 0; i < pa.alpha.size(); ++i) pa.alpha[i] = 0.5 * M_PI * u(rng);
    } while (checkSelfCollision(tree, pa.alpha, {.first_only = true}).collision);
    s.assemblies.push_back(pa);
  }
  Obstacle o;
  o.name = "box one";
  o.center = Eigen::Vector3d(2.0, 2.0, 0.1);
  o.size = Eigen::Vector3d(0.3, 0.2, 0.2);
  o.yaw = u(rng);
  s.obstacles.push_back(o);
  finalizeScene(s);
  return s;
}

void expectSameScene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.floor.size_x, b.floor.size_x);
  EXPECT_EQ(a.floor.size_y, b.floor.size_y);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (size_t k = 0; k < a.obstacles.size(); ++k) {
    EXPECT_EQ(a.obstacles[k].name, b.obstacles[k].name);
    EXPECT_EQ(a.obstacles[k].center, b.obstacles[k].center);
    EXPECT_EQ(a.obstacles[k].size, b.obstacles[k].size);
    EXPECT_EQ(a.obstacles[k].yaw, b.obstacles[k].yaw);
  }
  ASSERT_EQ(a.assemblies.size(), b.assemblies.size());
  for (size_t k = 0; k < a.assemblies.size(); ++k) {
    const PlacedAssembly& p = a.assemblies[k];
    const PlacedAssembly& q = b.assemblies[k];
    EXPECT_EQ(p.assembly.ids, q.assembly.ids);
    EXPECT_EQ(p.assembly.base, q.assembly.base);
    EXPECT_EQ(p.x, q.x);
    EXPECT_EQ(p.y, q.y);
    EXPECT_EQ(p.yaw, q.yaw);
    EXPECT_EQ(p.alpha, q.alpha);
    EXPECT_LT(poseError(p.assembly.T_world_base, q.assembly.T_world_base), 1e-12);
    ASSERT_EQ(p.assembly.connections.size(), q.assembly.connections.size());
    for (size_t c = 0; c < p.assembly.connections.size(); ++c) {
      const Connection& x = p.assembly.connections[c];
      const Connection& y = q.assembly.connections[c];
      EXPECT_EQ(std::tie(x.active, x.passive, x.face, x.orientation), std::tie(y.active, y.passive, y.face, y.orientation));
    }
  }
}

TEST(Scene, YamlAndJsonRoundTrip) {
  const std::uint64_t seed = 2718;
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 15; ++trial) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
    const Scene s = randomScene(rng, seed + trial);
    const std::string yaml = sceneToYaml(s);
    const Scene y = parseScene(yaml, "round.yaml");
    expectSameScene(s, y);
    const Scene j = parseScene(sceneToJson(s), "round.json");
    expectSameScene(s, j);
    // Written again, the text is the same (a fixed point).
    EXPECT_EQ(sceneToYaml(y), yaml);
    // Same world.
    const WorldState w1 = worldFromScene(s), w2 = worldFromScene(y);
    ASSERT_EQ(w1.size(), w2.size());
    for (int i = 0; i < w1.size(); ++i)
      EXPECT_LT(poseError(w1.modules[i].T_world_module, w2.modules[i].T_world_module), 1e-12);
  }
}

TEST(Scene, ShippedExamplesLoad) {
  for (const auto& e : fs::directory_iterator(fs::path(M2R_SOURCE_DIR) / "examples" / "scenes")) {
    SCOPED_TRACE(e.path().string());
    const Scene s = loadScene(e.path().string());
    EXPECT_GT(s.moduleCount(), 0);
    expectSameScene(s, parseScene(sceneToYaml(s), s.name));
  }
  const Scene six = loadScene(std::string(M2R_SOURCE_DIR) + "/examples/scenes/six-free.yaml");
  EXPECT_EQ(six.assemblies.size(), 6u);
  EXPECT_EQ(six.moduleCount(), 6);
  const Scene cat = loadScene(std::string(M2R_SOURCE_DIR) + "/examples/scenes/caterpillar.yaml");
  ASSERT_EQ(cat.assemblies.size(), 1u);
  EXPECT_EQ(cat.moduleCount(), 6);
  // All upright on their wheels: every module's frame origin 0.052 m above the floor, z axis up.
  for (const WorldModule& m : worldFromScene(cat).modules) {
    EXPECT_NEAR(m.T_world_module.translation().z(), 0.052, 1e-12) << m.id;
    EXPECT_NEAR(m.T_world_module.linear()(2, 2), 1.0, 1e-12) << m.id;
  }
  const Scene obs = loadScene(std::string(M2R_SOURCE_DIR) + "/examples/scenes/obstacles.yaml");
  EXPECT_EQ(obs.obstacles.size(), 2u);
}

TEST(Scene, MutatedScenesAreValidOrInputErrors) {
  // A cheap in-tree fuzz: seeded byte mutations of the shipped scenes either load or raise InputError naming
  // the file; nothing else escapes (no yaml-cpp exception, no std::invalid_argument, no crash).
  std::vector<std::string> texts;
  for (const char* f : {"six-free", "caterpillar", "obstacles"}) {
    std::ifstream in(std::string(M2R_SOURCE_DIR) + "/examples/scenes/" + f + ".yaml");
    texts.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::string source = std::string(M2R_SOURCE_DIR) + "/examples/scenes/fuzz-input.yaml";
  test::expectMutationsLoadOrRefuse(texts, "{}[]:,-#'\" \n0123456789.eE+xyzabc_", source, 777, 1500,
                                    [&](const std::string& t) { return parseScene(t, source).moduleCount(); });
}

struct BadCase {
  std::string name;
  std::string text;
  int line;                 ///< expected line in the scene file
  std::string fragment;     ///< expected part of the message
};

TEST_F(SceneFiles, BadInputNamesFileLineAndValue) {
  write("chain3.yaml", kChain3);
  write("broken.yaml", "modules: [b1, b2]\nconnections:\n  - {active: b2, passive: b1, face: C9, orientation: 0}\n");
  write("held.yaml", "modules: [h1]\nsupport: base\n");
  const std::vector<BadCase> cases = {
      {"unknown top key", "name: x\ncolour: red\nassemblies: [{assembly: {modules: [a]}}]\n", 2, "unknown key 'colour'"},
      {"unknown pose key", "assemblies:\n  - assembly: {modules: [a]}\n    pose: {x: 0, z: 1}\n", 3, "unknown key 'z'"},
      {"unknown entry key", "assemblies:\n  - assembly: {modules: [a]}\n    speed: 3\n", 3, "unknown key 'speed'"},
      {"floor size type", "floor: {size: big}\nassemblies: [{assembly: {modules: [a]}}]\n", 1, "'big'"},
      {"floor size zero", "floor: {size: [0, 4]}\nassemblies: [{assembly: {modules: [a]}}]\n", 1, "positive number, got '0'"},
      {"floor size negative", "floor:\n  size: [4, -1]\nassemblies: [{assembly: {modules: [a]}}]\n", 2, "'-1'"},
      {"pose not finite", "assemblies:\n  - assembly: {modules: [a]}\n    pose: {x: .nan}\n", 3, "finite number, got '.nan'"},
      {"pose infinite", "assemblies:\n  - assembly: {modules: [a]}\n    pose: {yaw: 1e999}\n", 3, "'1e999'"},
      {"pose wrong type", "assemblies:\n  - assembly: {modules: [a]}\n    pose: {x: [1]}\n", 3, "expected a number"},
      {"joint out of limits", "assemblies:\n  - assembly: {modules: [a, b], connections: [{active: b, passive: a, face: C2, orientation: 0}]}\n    joints: [0, 2]\n",
       3, "2 rad is outside the joint limits"},
      {"joint map out of limits", "assemblies:\n  - file: chain3.yaml\n    joints:\n      c3: -1.6\n", 4, "-1.6 rad is outside"},
      {"joint unknown id", "assemblies:\n  - file: chain3.yaml\n    joints: {c9: 0.1}\n", 3, "unknown module id 'c9'"},
      {"joint count", "assemblies:\n  - file: chain3.yaml\n    joints: [0, 0]\n", 3, "expected 3 angles"},
      {"joint not a number", "assemblies:\n  - file: chain3.yaml\n    joints: [0, zero, 0]\n", 3, "'zero'"},
      {"joints scalar", "assemblies:\n  - file: chain3.yaml\n    joints: 0.1\n", 3, "expected a list of angles"},
      {"obstacle size zero", "obstacles:\n  - {name: w, center: [1, 1, 0.1], size: [0.1, 0, 0.2]}\nassemblies: [{assembly: {modules: [a]}}]\n",
       2, "positive edge lengths, got [0.1, 0, 0.2]"},
      {"obstacle without size", "obstacles:\n  - {name: w, center: [1, 1, 0.1]}\nassemblies: [{assembly: {modules: [a]}}]\n", 2,
       "missing key 'size'"},
      {"obstacle outside", "obstacles:\n  - {name: w, center: [1.9, 0, 0.1], size: [0.4, 0.2, 0.2]}\nassemblies: [{assembly: {modules: [a]}}]\n",
       2, "outside the floor"},
      {"obstacle names", "obstacles:\n  - {name: w, center: [1, 0, 0.1], size: [0.1, 0.1, 0.1]}\n  - {name: w, center: [-1, 0, 0.1], size: [0.1, 0.1, 0.1]}\nassemblies: [{assembly: {modules: [a]}}]\n",
       3, "also used by another obstacle (line 2)"},
      {"assembly outside", "assemblies:\n  - {assembly: {modules: [a]}}\n  - assembly: {modules: [b]}\n    pose: {x: 1.97}\n", 3,
       "outside the floor"},
      {"assemblies intersect", "assemblies:\n  - {assembly: {modules: [a]}, pose: {x: 0.3}}\n  - {assembly: {modules: [b]}, pose: {x: 0.35}}\n",
       3, "intersects assemblies[0] ('a') (line 2)"},
      {"assembly in obstacle", "obstacles:\n  - {name: crate, center: [0.5, 0, 0.1], size: [0.2, 0.2, 0.2]}\nassemblies:\n  - {assembly: {modules: [a]}, pose: {x: 0.4}}\n",
       4, "intersects obstacle 'crate' (line 2)"},
      {"support base inline", "assemblies:\n  - assembly: {modules: [a], support: base}\n", 2, "support: base"},
      {"support base file", "assemblies:\n  - file: held.yaml\n", 2, "support: base"},
      {"duplicate ids", "assemblies:\n  - {assembly: {modules: [a]}}\n  - {assembly: {modules: [b]}, pose: {x: 1}}\n  - {file: chain3.yaml, pose: {y: 1}}\n  - {assembly: {modules: [c2]}, pose: {x: -1}}\n",
       5, "'c2' of assemblies[3] ('c2') is also in assemblies[2] ('chain3') (line 4)"},
      {"both file and inline", "assemblies:\n  - {file: chain3.yaml, assembly: {modules: [a]}}\n", 2, "got both"},
      {"neither", "assemblies:\n  - {pose: {x: 1}}\n", 2, "got neither"},
      {"missing file", "assemblies:\n  - file: nowhere.yaml\n", 2, "nowhere.yaml"},
      {"bad assembly file", "assemblies:\n  - file: broken.yaml\n", 2, "broken.yaml:3: connections[0].face: unknown face 'C9'"},
      {"inline bad face", "assemblies:\n  - assembly:\n      modules: [b1, b2]\n      connections:\n        - {active: b2, passive: b1, face: C7, orientation: 0}\n",
       5, "unknown face 'C7'"},
      {"inline disconnected", "assemblies:\n  - assembly: {modules: [p, q]}\n", 2, "disconnected"},
      {"inline duplicate id", "assemblies:\n  - assembly: {modules: [p, p]}\n", 2, "duplicate module id 'p'"},
      {"no assemblies", "name: empty\nassemblies: []\n", 2, "non-empty list"},
      {"assemblies missing", "name: empty\n", 1, "missing key 'assemblies'"},
      {"entry not a map", "assemblies:\n  - 3\n", 2, "expected a mapping"},
      {"bad module path", "module: nothing.yaml\nassemblies: [{assembly: {modules: [a]}}]\n", 1, "nothing.yaml"},
      {"yaml syntax", "assemblies: [{assembly: {modules: [a]}\n", 0, "YAML syntax error"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = write("bad.yaml", c.text);
    try {
      loadScene(path);
      ADD_FAILURE() << "no error for:\n" << c.text;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(e.file(), path) << msg;
      if (c.line > 0) {
        EXPECT_EQ(e.line(), c.line) << msg;
        EXPECT_EQ(msg.rfind(path + ":" + std::to_string(c.line) + ": ", 0), 0u) << msg;
      } else {
        EXPECT_EQ(msg.rfind(path + ":", 0), 0u) << msg;
      }
      EXPECT_NE(msg.find(c.fragment), std::string::npos) << msg;
    }
  }
}

}  // namespace
}  // namespace m2r::planner
