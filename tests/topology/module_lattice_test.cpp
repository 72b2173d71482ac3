// The module file's lattice model (topology/src/module_spec.cpp, checkLatticeModel): a file whose faces are
// not on its cube of side `edge`, or whose docks are not quarter turns, is refused at load with the file, the
// line, the key and the value; the shipped module and the six-face test module pass.
#include <gtest/gtest.h>

#include <regex>

#include "enumeration_test_util.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/module_spec.hpp"

namespace m2r {
namespace {

// The line (1-based) of the first occurrence of `needle` in `text`.
int lineOf(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  return at == std::string::npos ? -1 : 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

void expectRefused(const std::string& from, const std::string& to, const std::vector<std::string>& says) {
  std::string text = defaultModuleYaml();
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const int line = lineOf(text, to);
  try {
    parseModuleSpec(text, "odd.yaml");
    ADD_FAILURE() << "accepted: " << to;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "odd.yaml") << e.what();
    if (from.rfind("edge:", 0) != 0) {
      EXPECT_EQ(e.line(), line) << e.what();
    }
    for (const std::string& s : says) EXPECT_NE(std::string(e.what()).find(s), std::string::npos) << "'" << s << "' not in: " << e.what();
  }
}

TEST(ModuleLattice, ShippedModulesPass) {
  EXPECT_NO_THROW(parseModuleSpec(defaultModuleYaml(), "m2rbot.yaml"));
  EXPECT_NO_THROW(test::sixFaceModule());
}

// An edge that disagrees with the faces: they lie on a cube of side 0.1, not 0.05 or 0.2.
TEST(ModuleLattice, AnEdgeThatDisagreesWithTheFacesIsRefused) {
  expectRefused("edge: 0.1 ", "edge: 0.05 ", {"faces[0] (C0).origin", "[0, 0.025, 0]", "edge 0.05", "got [0, 0.05, 0]"});
  expectRefused("edge: 0.1 ", "edge: 0.2 ", {"origin", "edge 0.2"});
}

TEST(ModuleLattice, FacesOffTheirSideOrTurnedAreRefused) {
  expectRefused("origin: [-0.05, 0, 0]", "origin: [-0.05, 0.01, 0]", {"faces[1] (C1).origin", "0.01"});
  expectRefused("origin: [0.05, 0, 0],  normal: [1, 0, 0],  x_axis: [0, 1, 0]",
                "origin: [0.05, 0, 0],  normal: [1, 0, 0],  x_axis: [0, 0.6, 0.8]", {"faces[3] (C3).x_axis", "0.6"});
  expectRefused("origin: [0.05, 0, 0],  normal: [1, 0, 0]", "origin: [0.05, 0, 0],  normal: [0.6, 0, 0.8]",
                {"faces[3] (C3).normal", "lattice axis"});
  // Two faces on one side of the cube.
  expectRefused("origin: [0.05, 0, 0],  normal: [1, 0, 0],  x_axis: [0, 1, 0]",
                "origin: [-0.05, 0, 0],  normal: [-1, 0, 0],  x_axis: [0, 1, 0]", {"faces[3] (C3).normal", "another face"});
}

TEST(ModuleLattice, DocksMustBeDistinctQuarterTurns) {
  expectRefused("orientation_step: 1.5707963267948966", "orientation_step: 1.0471975511965976", {"orientation_step", "quarter turn"});
  expectRefused("x_axis: [0, -1, 0], orientations: [0, 1, 2, 3]", "x_axis: [0, -1, 0], orientations: [0, 1, 4]",
                {"faces[1] (C1).orientations", "0..3", "4"});
  expectRefused("x_axis: [0, -1, 0], orientations: [0, 1, 2, 3]", "x_axis: [0, -1, 0], orientations: [0, 1, 1]",
                {"faces[1] (C1).orientations", "twice"});
}

}  // namespace
}  // namespace m2r
