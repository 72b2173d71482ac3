// Assembly files: the schema, every class of bad file (docs/assembly-format.md), loops that close and loops that
// do not.
#include "m2r/topology/assembly.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <tuple>

#include "m2r/topology/docking.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/random_assembly.hpp"
#include "topology_test_util.hpp"

namespace m2r {
namespace {

using test::dataPath;
using test::expectInputError;

// ---- Valid files -------------------------------------------------------------------------------------

TEST(Assembly, SchemaOfDocsAssemblyFormat) {
  const std::string text = R"(name: two-branch
modules: [m1, m2, m3]    # ids; joint vectors follow this order
base: m2
base_pose: {xyz: [1, 2, 0.05], rpy: [0, 0, 1.5707963267948966]}
connections:             # C0 of `active` docked onto `face` of `passive`
  - {active: m2, passive: m1, face: C2, orientation: 0}
  - {active: m3, passive: m2, face: C3, orientation: 1}
)";
  const Assembly a = parseAssembly(text, "dir/two-branch.yaml");
  EXPECT_EQ(a.name, "two-branch");
  EXPECT_EQ(a.source, "dir/two-branch.yaml");
  EXPECT_EQ(a.ids, (std::vector<std::string>{"m1", "m2", "m3"}));
  EXPECT_EQ(a.base, 1);
  Eigen::Matrix4d expected_base;
  expected_base << 0, -1, 0, 1,  //
      1, 0, 0, 2,                //
      0, 0, 1, 0.05,             //
      0, 0, 0, 1;
  EXPECT_LT((a.T_world_base.matrix() - expected_base).cwiseAbs().maxCoeff(), 1e-15);
  ASSERT_EQ(a.connections.size(), 2u);
  EXPECT_EQ(a.connections[0].active, 1);
  EXPECT_EQ(a.connections[0].passive, 0);
  EXPECT_EQ(a.connections[0].face, a.spec->faceIndex("C2"));
  EXPECT_EQ(a.connections[0].orientation, 0);
  EXPECT_EQ(a.connections[0].line, 6);
  EXPECT_EQ(a.connections[1].face, a.spec->faceIndex("C3"));
  EXPECT_EQ(a.connections[1].orientation, 1);
  EXPECT_EQ(a.connections[1].line, 7);
  EXPECT_TRUE(a.isTree());
  EXPECT_EQ(a.tree_connections.size(), 2u);
  EXPECT_EQ(a.spec->name, defaultModuleSpec().name);
  // Placement at alpha = 0 in the base's frame, from Table 1 typed in the test: m1 is the passive module
  // of m2's dock, m3 the active module docked onto m2.
  Eigen::Isometry3d T_m2_m1, T_m3_m2;
  T_m2_m1.matrix() = test::table1(2, 0, 0.1);
  T_m3_m2.matrix() = test::table1(3, 1, 0.1);
  EXPECT_LT(test::poseDiff(a.T_base_module0[1], Eigen::Isometry3d::Identity()), 1e-15);
  EXPECT_LT(test::poseDiff(a.T_base_module0[0], T_m2_m1), 1e-15);
  EXPECT_LT(test::poseDiff(a.T_base_module0[2], T_m3_m2.inverse()), 1e-15);
  EXPECT_EQ(a.cells[0], Eigen::Vector3i(0, 1, 0));
  EXPECT_EQ(a.cells[1], Eigen::Vector3i(0, 0, 0));
}

// Optional keys: the name defaults to the file's stem, the base to the first module, the base pose to
// upright on the floor (U_a's origin at half an edge above z = 0); one module needs no connections.
TEST(Assembly, Defaults) {
  const Assembly a = parseAssembly("modules: [solo]\n", "some/dir/lonely.yaml");
  EXPECT_EQ(a.name, "lonely");
  EXPECT_EQ(a.base, 0);
  EXPECT_EQ(a.size(), 1);
  EXPECT_TRUE(a.connections.empty());
  EXPECT_TRUE(a.isTree());
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  expected.translation() = Eigen::Vector3d(0, 0, 0.05);
  EXPECT_LT(test::poseDiff(a.T_world_base, expected), 1e-15);
  const Assembly b = parseAssembly("modules: [m1]\nbase_pose: {rpy: [0, 0, 0.5]}\nconnections:\n", "x.yaml");
  EXPECT_NEAR(b.T_world_base.translation().z(), 0.05, 1e-15);
  EXPECT_NEAR(std::atan2(b.T_world_base.linear()(1, 0), b.T_world_base.linear()(0, 0)), 0.5, 1e-15);
}

// The file's writers produce files the reader reads back to the same assembly (random trees, random
// bases and base poses), in YAML and in JSON.
TEST(Assembly, YamlAndJsonRoundTrip) {
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    RandomAssemblyRequest req;
    req.modules = 1 + static_cast<int>(seed % 12);
    req.seed = seed;
    req.random_base_pose = true;
    const Assembly a = randomTreeAssembly(req);
    for (int format = 0; format < 2; ++format) {
      SCOPED_TRACE("seed " + std::to_string(seed) + (format ? " json" : " yaml"));
      const std::string text = format ? assemblyToJson(a) : assemblyToYaml(a);
      const Assembly b = parseAssembly(text, "roundtrip");
      EXPECT_EQ(b.name, a.name);
      EXPECT_EQ(b.ids, a.ids);
      EXPECT_EQ(b.base, a.base);
      EXPECT_LT(test::poseDiff(b.T_world_base, a.T_world_base), 1e-12) << text;
      ASSERT_EQ(b.connections.size(), a.connections.size());
      for (size_t k = 0; k < a.connections.size(); ++k) {
        EXPECT_EQ(b.connections[k].active, a.connections[k].active);
        EXPECT_EQ(b.connections[k].passive, a.connections[k].passive);
        EXPECT_EQ(b.connections[k].face, a.connections[k].face);
        EXPECT_EQ(b.connections[k].orientation, a.connections[k].orientation);
      }
      for (int m = 0; m < a.size(); ++m) EXPECT_LT(test::poseDiff(b.T_base_module0[m], a.T_base_module0[m]), 1e-12);
    }
  }
}

// The `support` key: floor (the default) or base; any other value, or a value that is not text, is refused
// with the file and the line; the writers write `support: base` and leave the default out.
TEST(Assembly, SupportKey) {
  const std::string body = "modules: [m1, m2]\nconnections:\n  - {active: m2, passive: m1, face: C2, orientation: 0}\n";
  EXPECT_EQ(parseAssembly(body, "x.yaml").support, AssemblySupport::Floor);
  EXPECT_EQ(parseAssembly("support: floor\n" + body, "x.yaml").support, AssemblySupport::Floor);
  const Assembly fixed = parseAssembly("support: base\n" + body, "x.yaml");
  EXPECT_EQ(fixed.support, AssemblySupport::Base);
  EXPECT_STREQ(toString(AssemblySupport::Base), "base");
  EXPECT_STREQ(toString(AssemblySupport::Floor), "floor");
  for (int format = 0; format < 2; ++format) {
    const std::string text = format ? assemblyToJson(fixed) : assemblyToYaml(fixed);
    EXPECT_NE(text.find("support"), std::string::npos) << text;
    EXPECT_EQ(parseAssembly(text, "roundtrip").support, AssemblySupport::Base) << text;
    const std::string floor_text = format ? assemblyToJson(parseAssembly(body, "x.yaml"))
                                          : assemblyToYaml(parseAssembly(body, "x.yaml"));
    EXPECT_EQ(floor_text.find("support"), std::string::npos) << floor_text;  // the default is not written
  }
  expectInputError([&] { parseAssembly("modules: [m1]\nsupport: ceiling\n", "s.yaml"); }, "s.yaml", 2,
                   {"support: unknown value 'ceiling'", "expected floor", "base"});
  expectInputError([&] { parseAssembly("modules: [m1]\nsupport: [base]\n", "s.yaml"); }, "s.yaml", 2, {"support"});
  expectInputError([&] { parseAssembly("modules: [m1]\nsupport: Base\n", "s.yaml"); }, "s.yaml", 2, {"'Base'"});
}

// ---- Loops ---------------------------------------------------------------------------------------------

// Every ring of four: m2..m4 each dock C0 onto a passive face of the previous module, and m1's C0 closes
// the ring onto a passive face of m4. Brute force over all 12^4 choices, with the geometry taken from
// Table 1 as typed in the test: where the closing dock meets (position and orientation), the assembly
// must be accepted and report exactly that dock as its loop; where it does not, it must be rejected as a
// loop that does not meet (or, when two modules share a cell, as such).
TEST(Assembly, RingsOfFourBruteForce) {
  const auto spec = std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
  auto T = [](int k, int N) {
    Eigen::Isometry3d t;
    t.matrix() = test::table1(k, N, 0.1);
    return t;
  };
  int closing = 0, open = 0, shared_cell = 0;
  for (int c = 0; c < 12 * 12 * 12 * 12; ++c) {
    int k[4], N[4];
    for (int i = 0, code = c; i < 4; ++i, code /= 12) {
      k[i] = 1 + (code % 12) / 4;
      N[i] = code % 4;
    }
    // Poses of m1..m4 in m1's frame along the chain, and the pose of m4 the closing dock wants.
    Eigen::Isometry3d T_1[4];
    T_1[0] = Eigen::Isometry3d::Identity();
    for (int i = 1; i < 4; ++i) T_1[i] = T_1[i - 1] * T(k[i - 1], N[i - 1]).inverse();
    const Eigen::Isometry3d want4 = T(k[3], N[3]);
    const bool meets = test::poseDiff(want4, T_1[3]) < 1e-9;
    bool same_cell = false;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) same_cell |= (T_1[i].translation() - T_1[j].translation()).norm() < 1e-9;

    Assembly a;
    a.spec = spec;
    a.source = "ring";
    a.ids = {"m1", "m2", "m3", "m4"};
    for (int i = 0; i < 3; ++i) a.connections.push_back({i + 1, i, spec->faceIndex("C" + std::to_string(k[i])), N[i], 10 + i});
    a.connections.push_back({0, 3, spec->faceIndex("C" + std::to_string(k[3])), N[3], 13});
    SCOPED_TRACE("ring k = " + std::to_string(k[0]) + std::to_string(k[1]) + std::to_string(k[2]) +
                 std::to_string(k[3]) + " N = " + std::to_string(N[0]) + std::to_string(N[1]) + std::to_string(N[2]) +
                 std::to_string(N[3]));
    if (same_cell) {
      ++shared_cell;
      EXPECT_THROW(finalizeAssembly(a), InputError);
    } else if (meets) {
      ++closing;
      ASSERT_NO_THROW(finalizeAssembly(a));
      EXPECT_FALSE(a.isTree());
      EXPECT_EQ(a.loop_connections.size(), 1u);
      EXPECT_EQ(a.tree_connections.size(), 3u);
    } else {
      ++open;
      try {
        finalizeAssembly(a);
        ADD_FAILURE() << "a ring that does not close was accepted";
      } catch (const InputError& e) {  // (plain find, not regex: this runs 20 000 times)
        EXPECT_EQ(e.line(), 13);
        EXPECT_NE(std::string(e.what()).find("does not meet"), std::string::npos) << e.what();
      }
    }
  }
  // A ring of four exists (Fig. 2c's ring is the same idea with more modules), and most tries do not close.
  EXPECT_GT(closing, 0);
  EXPECT_GT(open, closing);
  // Three docks cannot bring a module back into a used cell (odd steps on the lattice, and m3 cannot
  // return onto m2's C0 side); the shared-cell branch is there so that such a case is not miscounted.
  EXPECT_EQ(shared_cell, 0);
  std::cout << "rings of four: " << closing << " close, " << open << " do not meet, " << shared_cell
            << " put two modules in one cell\n";
}

TEST(Assembly, RingFileIsAValidLoop) {
  const std::string path = dataPath("ring4.yaml");
  const Assembly a = loadAssembly(path);
  EXPECT_EQ(a.size(), 4);
  EXPECT_FALSE(a.isTree());
  ASSERT_EQ(a.loop_connections.size(), 1u);
  EXPECT_EQ(a.tree_connections.size(), 3u);
  // The four modules fill a 2x2 square of cells in one plane.
  std::set<std::tuple<int, int, int>> cells;
  for (const auto& c : a.cells) cells.insert({c.x(), c.y(), c.z()});
  EXPECT_EQ(cells.size(), 4u);
  Eigen::Vector3i lo = a.cells[0], hi = a.cells[0];
  for (const auto& c : a.cells) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  const Eigen::Vector3i extent = hi - lo;
  EXPECT_EQ(extent.sum(), 2) << extent.transpose();
  EXPECT_EQ(extent.maxCoeff(), 1) << extent.transpose();
  // Any module of the ring can be the base; the ring stays one loop.
  for (int base = 0; base < 4; ++base) {
    Assembly b = a;
    b.base = base;
    ASSERT_NO_THROW(finalizeAssembly(b));
    EXPECT_EQ(b.loop_connections.size(), 1u);
  }
}

// ---- Bad files (docs/assembly-format.md) ------------------------------------------------------------------------

struct BadFile {
  const char* file;
  int line;  ///< expected line; -1: not checked (the problem is not on one line)
  std::vector<std::string> patterns;
};

void PrintTo(const BadFile& b, std::ostream* os) { *os << b.file << " (line " << b.line << ")"; }

class BadAssemblyFile : public testing::TestWithParam<BadFile> {};

TEST_P(BadAssemblyFile, ReportsFileLineAndValue) {
  const BadFile& p = GetParam();
  const std::string path = dataPath(std::string("bad/") + p.file);
  expectInputError([&] { loadAssembly(path); }, path, p.line, p.patterns);
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, BadAssemblyFile,
    testing::Values(
        BadFile{"empty.yaml", 0, {"empty"}}, BadFile{"comment_only.yaml", 0, {"empty"}},
        BadFile{"syntax_error2.yaml", 6, {"YAML syntax error"}},
        BadFile{"top_level_list.yaml", 1, {"mapping", "list"}},
        BadFile{"missing_modules.yaml", -1, {"missing key 'modules'"}},
        BadFile{"missing_face.yaml", 5, {"connections\\[1\\]", "missing key 'face'"}},
        BadFile{"missing_orientation.yaml", 4, {"connections\\[0\\]", "missing key 'orientation'"}},
        BadFile{"orientation_not_a_number.yaml", 4, {"orientation", "integer", "'x'"}},
        BadFile{"orientation_list.yaml", 4, {"orientation", "integer", "list"}},
        BadFile{"modules_not_a_list.yaml", 2, {"modules", "list", "'m1'"}},
        BadFile{"connections_not_a_list.yaml", 3, {"connections", "list", "'m2-m1'"}},
        BadFile{"connection_not_a_mapping.yaml", 4, {"connections\\[0\\]", "mapping", "'m2 onto m1'"}},
        BadFile{"base_pose_short.yaml", 3, {"base_pose\\.xyz", "3 numbers", "list of 2"}},
        BadFile{"base_pose_not_number.yaml", 5, {"base_pose\\.rpy\\[1\\]", "number", "'zero'"}},
        BadFile{"unknown_module.yaml", 5, {"connections\\[1\\]\\.passive", "unknown module id 'm9'"}},
        BadFile{"duplicate_id.yaml", 5, {"duplicate module id 'm1'"}},
        BadFile{"unknown_face.yaml", 4, {"unknown face 'C7'", "C1, C2, C3"}},
        BadFile{"active_face_as_passive.yaml", 4, {"'C0'", "active face", "passive face"}},
        BadFile{"orientation_4.yaml", 4, {"orientation: 4 ", "0, 1, 2, 3"}},
        BadFile{"orientation_minus_1.yaml", 4, {"orientation: -1 ", "0, 1, 2, 3"}},
        BadFile{"orientation_1_5.yaml", 4, {"orientation", "integer", "'1\\.5'"}},
        BadFile{"active_face_twice.yaml", 5, {"C0 of 'm2'", "twice", "line 4"}},
        BadFile{"passive_face_twice.yaml", 5, {"C3 of 'm1'", "twice", "line 4"}},
        BadFile{"self_dock.yaml", 5, {"'m1'", "docked to itself"}},
        BadFile{"disconnected.yaml", -1, {"disconnected", "m3, m4"}},
        BadFile{"disconnected_single.yaml", -1, {"disconnected", "m2"}},
        BadFile{"unknown_base.yaml", 3, {"base", "unknown module id 'm7'"}},
        BadFile{"unknown_top_level_key.yaml", 3, {"unknown key 'conections'", "connections"}},
        BadFile{"unknown_connection_key.yaml", 4, {"unknown key 'orientaton'"}},
        BadFile{"duplicate_key.yaml", 6, {"duplicate key 'connections'"}},
        BadFile{"duplicate_key_in_connection.yaml", 4, {"duplicate key 'face'"}},
        BadFile{"same_cell.yaml", 9, {"'m1' and 'm5'", "same lattice cell"}},
        // From m5, m1 is the module placed into an occupied cell, by the dock on line 6.
        BadFile{"same_cell_base_last.yaml", 6, {"'m5' and 'm1'|'m1' and 'm5'", "same lattice cell"}},
        BadFile{"base_pose_far.yaml", 3, {"base_pose\\.xyz", "1000000\\.0000000002", "limit of 1000000 m"}},
        BadFile{"base_pose_1e16.yaml", 4, {"base_pose\\.xyz", "\\[1e\\+16, 0, 0\\.05\\]", "limit"}},
        BadFile{"id_control_char.yaml", 2, {"modules\\[1\\]", "'m\\\\x01'", "U\\+0001"}},
        BadFile{"id_invalid_utf8.yaml", 3, {"modules\\[1\\]", "'m\\\\xFF2'", "not valid UTF-8"}},
        BadFile{"name_newline.yaml", 2, {"name", "'two\\\\x0Alines'", "U\\+000A"}},
        BadFile{"loop_open.yaml", 8, {"loop", "C0 of m1 onto C1 of m3", "does not meet"}},
        BadFile{"loop_twisted.yaml", 9, {"loop", "C0 of m1 onto C1 of m4 \\(orientation 2\\)", "does not meet",
                                         "different orientation"}}),
    [](const testing::TestParamInfo<BadFile>& info) {
      std::string name = info.param.file;
      name = name.substr(0, name.find('.'));
      for (char& ch : name)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return name;
    });

// Both sides of the base-distance bound: 1e6 m is accepted (and the geometry there is exact to the lattice
// check's 1e-9 m), the next double beyond it is refused, in files and in code.
TEST(AssemblyLimits, BaseDistanceBound) {
  const auto at = [](const std::string& x) {
    return "modules: [m1, m2]\nbase_pose: {xyz: [" + x + ", 0, 0]}\n"
           "connections:\n  - {active: m2, passive: m1, face: C2, orientation: 0}\n";
  };
  const Assembly a = parseAssembly(at("1e6"), "far.yaml");
  EXPECT_EQ(a.T_world_base.translation().x(), 1e6);
  EXPECT_EQ(a.cells[1].cwiseAbs().sum(), 1);  // the dock still moves m2 by exactly one cell
  expectInputError([&] { parseAssembly(at("-1000000.0000000002"), "far.yaml"); }, "far.yaml", 2,
                   {"base_pose\\.xyz", "-1000000\\.0000000002", "limit of 1000000 m"});
  expectInputError([&] { parseAssembly(at("1e22"), "far.yaml"); }, "far.yaml", 2, {"1e\\+22"});
  Assembly b = a;
  b.source = "";
  b.T_world_base.translation() = Eigen::Vector3d(0, 0, 1e16);
  expectInputError([&] { finalizeAssembly(b); }, "", 0, {"1e\\+16 m from the world origin", "limit"});
}

TEST(AssemblyLimits, ModuleCount) {
  EXPECT_EQ(kMaxAssemblyModules, 200000);
  Assembly a;
  a.spec = std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
  a.ids.resize(static_cast<size_t>(kMaxAssemblyModules) + 1, "m");
  expectInputError([&] { finalizeAssembly(a); }, "", 0, {"200001 modules", "limit of 200000"});
}

// Numbers: subnormal values are numbers (std::stod refuses them), overflowing ones are not.
TEST(AssemblyNumbers, SubnormalIsANumber) {
  const Assembly a = parseAssembly("modules: [m1]\nbase_pose: {xyz: [1e-310, 0, 0.05], rpy: [0, 4.9e-324, 0]}\n", "sub.yaml");
  EXPECT_EQ(a.T_world_base.translation().x(), 1e-310);
  expectInputError([] { parseAssembly("modules: [m1]\nbase_pose: {xyz: [1e400, 0, 0.05]}\n", "over.yaml"); }, "over.yaml", 2,
                   {"base_pose\\.xyz\\[0\\]", "finite number", "'1e400'"});
}

// Ids with YAML's special characters, XML's and non-ASCII UTF-8 survive assemblyToYaml -> parseAssembly
// (and JSON), unchanged.
TEST(Assembly, YamlRoundTripOfAwkwardIds) {
  const std::vector<std::string> ids = {"a: b", "#c", "- d", "[e]", "{f}", "g, h", "'i'", "\"j\"", "k&l<m>", "--n--",
                                         "yes", "null", "~", "0x10", "1e3", " lead", "trail ", "m\xC3\xBC\xE2\x86\x92",
                                         "\xF0\x9F\xA4\x96", "*alias", "&anchor", "!tag", "%pct", "@at", "`bt`", "|", ">"};
  Assembly a;
  a.spec = std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
  a.name = "name: with # and --";
  a.ids = ids;
  a.base = 3;
  a.T_world_base = poseFromXyzRpy(Eigen::Vector3d(0.1, -2.5e-310, 0.05), Eigen::Vector3d(0, 0, 0.3));
  // A chain: module i docks its C0 onto C2 of module i - 1 (straight along y, no cell clash).
  for (int i = 1; i < static_cast<int>(ids.size()); ++i) a.connections.push_back({i, i - 1, a.spec->faceIndex("C2"), 0, 0});
  finalizeAssembly(a);
  for (int format = 0; format < 2; ++format) {
    const std::string text = format ? assemblyToJson(a) : assemblyToYaml(a);
    SCOPED_TRACE(text);
    const Assembly b = parseAssembly(text, "awkward.yaml");
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.ids, a.ids);
    EXPECT_EQ(b.base, a.base);
    EXPECT_EQ(b.T_world_base.translation(), a.T_world_base.translation());
    EXPECT_LT(test::poseDiff(b.T_world_base, a.T_world_base), 1e-15);
    ASSERT_EQ(b.connections.size(), a.connections.size());
    for (size_t k = 0; k < a.connections.size(); ++k) {
      EXPECT_EQ(b.connections[k].active, a.connections[k].active);
      EXPECT_EQ(b.connections[k].passive, a.connections[k].passive);
    }
  }
}

// An unclosed flow mapping: the parser notices at the start of the next line; either line is fine.
TEST(AssemblyErrors, SyntaxErrorInFlowMapping) {
  const std::string path = dataPath("bad/syntax_error.yaml");
  try {
    loadAssembly(path);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_GE(e.line(), 5) << e.what();
    EXPECT_LE(e.line(), 6) << e.what();
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  }
}

TEST(AssemblyErrors, UnreadableFile) {
  const std::string missing = dataPath("bad/does-not-exist.yaml");
  expectInputError([&] { loadAssembly(missing); }, missing, 0, {"cannot read"});
  const std::string dir = dataPath("bad");
  expectInputError([&] { loadAssembly(dir); }, dir, 0, {"directory"});
  // A file without read permission (meaningless as root, who reads it anyway).
  const std::filesystem::path locked = std::filesystem::path(testing::TempDir()) / "m2r_locked_assembly.yaml";
  {
    std::ofstream(locked) << "modules: [m1]\n";
  }
  std::filesystem::permissions(locked, std::filesystem::perms::none);
  if (std::ifstream(locked).good()) {
    std::cout << "running as a user who reads files without permission: unreadable-file case not exercised\n";
  } else {
    expectInputError([&] { loadAssembly(locked.string()); }, locked.string(), 0, {"cannot read"});
  }
  std::filesystem::permissions(locked, std::filesystem::perms::owner_all);
  std::filesystem::remove(locked);
}

// Assemblies built in code go through the same checks (they carry no file, so no file in the message).
TEST(AssemblyErrors, BuiltInCode) {
  const auto spec = std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
  Assembly a;
  a.spec = spec;
  a.ids = {"m1", "m2"};
  a.connections = {{1, 0, spec->faceIndex("C2"), 0, 0}};
  EXPECT_NO_THROW(finalizeAssembly(a));
  Assembly b = a;
  b.base = 2;
  expectInputError([&] { finalizeAssembly(b); }, "", 0, {"base"});
  b = a;
  b.connections[0].orientation = 4;
  expectInputError([&] { finalizeAssembly(b); }, "", 0, {"orientation 4", "C2"});
  b = a;
  b.connections[0].face = spec->activeFace();
  expectInputError([&] { finalizeAssembly(b); }, "", 0, {"not a passive face"});
  b = a;
  b.connections[0].passive = 7;
  expectInputError([&] { finalizeAssembly(b); }, "", 0, {"out of range"});
  b = a;
  b.connections[0].passive = 1;
  expectInputError([&] { finalizeAssembly(b); }, "", 0, {"'m2'", "itself"});
  b = a;
  b.ids.clear();
  b.connections.clear();
  expectInputError([&] { finalizeAssembly(b); }, "", 0, {"no modules"});
  b = a;
  b.spec = nullptr;
  expectInputError([&] { finalizeAssembly(b); }, "", 0, {"module type"});
}

}  // namespace
}  // namespace m2r
