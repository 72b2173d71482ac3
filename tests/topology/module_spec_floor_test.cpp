// The module file's floor-contact keys: wheel contact points, friction coefficients, defaults, bad values.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "m2r/topology/errors.hpp"
#include "m2r/topology/module_spec.hpp"
#include "topology_test_util.hpp"

namespace m2r {
namespace {

using test::expectInputError;

// The shipped text with the first occurrence of `from` replaced; `line` is where it was (1-based).
struct Variant {
  std::string text;
  int line = 0;
};

Variant variant(const std::string& from, const std::string& to, const std::string& base = defaultModuleYaml()) {
  const size_t at = base.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the module text";
  if (at == std::string::npos) return {base, 0};
  Variant v{base, 1 + static_cast<int>(std::count(base.begin(), base.begin() + static_cast<long>(at), '\n'))};
  v.text.replace(at, from.size(), to);
  return v;
}

// The shipped text without the floor-contact keys: the wheels' `friction` and `contacts` and the top-level
// `frame_friction` lines removed, as in a module file written before they existed.
std::string withoutFloorKeys() {
  std::istringstream in(defaultModuleYaml());
  std::string line, out;
  bool in_contacts = false;
  while (std::getline(in, line)) {
    const bool indented_list = line.rfind("    - ", 0) == 0;
    if (line.rfind("  contacts:", 0) == 0) {
      in_contacts = true;
      continue;
    }
    if (in_contacts && (indented_list || line.rfind("  #", 0) == 0)) continue;
    in_contacts = false;
    if (line.rfind("  friction:", 0) == 0 || line.rfind("frame_friction:", 0) == 0) continue;
    if (line.rfind("  # Lowest points", 0) == 0 || line.rfind("  # an upright", 0) == 0 ||
        line.rfind("  # COM lies", 0) == 0)
      continue;
    out += line + "\n";
  }
  return out;
}

void expectBad(const Variant& v, const std::vector<std::string>& patterns) {
  SCOPED_TRACE("variant edited at line " + std::to_string(v.line));
  expectInputError([&] { parseModuleSpec(v.text, "variant.yaml"); }, "variant.yaml", v.line, patterns);
}

// The shipped M²rBot: two driven wheels and two casters under U_a, 2 mm below the cube, straddling the
// joint axis (docs/module-model.md, "Floor contact"); wheel and frame friction as documented.
TEST(ModuleSpecFloor, ShippedWheelContacts) {
  const ModuleSpec& s = defaultModuleSpec();
  ASSERT_EQ(s.wheels.contacts.size(), 4u);
  int driven = 0;
  for (const WheelContact& w : s.wheels.contacts) {
    SCOPED_TRACE(w.name);
    driven += w.driven;
    EXPECT_DOUBLE_EQ(std::abs(w.point.x()), 0.035);  // track / 2
    EXPECT_DOUBLE_EQ(std::abs(w.point.y()), 0.025);
    EXPECT_DOUBLE_EQ(w.point.z(), -0.052);
    EXPECT_EQ(w.point.y() > 0, w.driven) << "driven wheels forward (+y), casters behind";
  }
  EXPECT_EQ(driven, 2);
  EXPECT_EQ(s.wheels.frame, 0);
  EXPECT_DOUBLE_EQ(s.wheels.friction, 0.8);
  EXPECT_DOUBLE_EQ(s.frame_friction, 0.4);
}

// A file written before the floor keys loads, with the documented defaults, which are the shipped values.
TEST(ModuleSpecFloor, OldFileLoadsWithDefaults) {
  const std::string old = withoutFloorKeys();
  ASSERT_EQ(old.find("contacts"), std::string::npos) << old;
  ASSERT_EQ(old.find("friction"), std::string::npos) << old;
  const ModuleSpec s = parseModuleSpec(old, "old.yaml");
  const ModuleSpec& d = defaultModuleSpec();
  ASSERT_EQ(s.wheels.contacts.size(), d.wheels.contacts.size());
  for (size_t i = 0; i < s.wheels.contacts.size(); ++i) {
    EXPECT_EQ(s.wheels.contacts[i].name, d.wheels.contacts[i].name);
    EXPECT_EQ(s.wheels.contacts[i].driven, d.wheels.contacts[i].driven);
    EXPECT_LT((s.wheels.contacts[i].point - d.wheels.contacts[i].point).norm(), 1e-15);
  }
  EXPECT_EQ(s.wheels.friction, 0.8);
  EXPECT_EQ(s.frame_friction, 0.4);
}

TEST(ModuleSpecFloor, CoefficientsOverride) {
  const Variant v = variant("friction: 0.8", "friction: 1.25");
  const Variant w = variant("frame_friction: 0.4", "frame_friction: 0", v.text);
  const ModuleSpec s = parseModuleSpec(w.text, "v.yaml");
  EXPECT_EQ(s.wheels.friction, 1.25);
  EXPECT_EQ(s.frame_friction, 0.0);
}

TEST(ModuleSpecFloorErrors, NegativeWheelFriction) {
  expectBad(variant("friction: 0.8", "friction: -0.1"), {"wheels\\.friction", ">= 0", "'-0\\.1'"});
}

TEST(ModuleSpecFloorErrors, NonFiniteFrameFriction) {
  expectBad(variant("frame_friction: 0.4", "frame_friction: nan"), {"frame_friction", "finite", "'nan'"});
  expectBad(variant("frame_friction: 0.4", "frame_friction: inf"), {"frame_friction", "finite", "'inf'"});
  expectBad(variant("frame_friction: 0.4", "frame_friction: -2"), {"frame_friction", ">= 0", "'-2'"});
}

TEST(ModuleSpecFloorErrors, WheelPointNotUnderTheFrame) {
  // Inside the cube instead of below it.
  expectBad(variant("point: [-0.035, 0.025, -0.052]", "point: [-0.035, 0.025, -0.04]"),
            {"wheels\\.contacts\\[0\\]\\.point", "below frame 'a'", "z < -0\\.05", "\\[-0\\.035, 0\\.025, -0\\.04\\]"});
  // Touching the cube's bottom is not below it: the upright module would stand on its boxes too.
  expectBad(variant("point: [0.035, 0.025, -0.052]", "point: [0.035, 0.025, -0.05]"),
            {"wheels\\.contacts\\[1\\]\\.point", "below frame 'a'"});
  // Outside the cube's footprint.
  expectBad(variant("point: [-0.035, -0.025, -0.052]", "point: [-0.035, -0.07, -0.052]"),
            {"wheels\\.contacts\\[2\\]\\.point", "under the module's cube", "edge/2 = 0\\.05", "-0\\.07"});
  // Far below.
  expectBad(variant("point: [0.035, -0.025, -0.052]", "point: [0.035, -0.025, -0.5]"),
            {"wheels\\.contacts\\[3\\]\\.point", "at most edge/2 below", "-0\\.5"});
  // Not a number.
  expectBad(variant("point: [0.035, -0.025, -0.052]", "point: [0.035, -0.025, inf]"),
            {"wheels\\.contacts\\[3\\]\\.point\\[2\\]", "finite"});
}

TEST(ModuleSpecFloorErrors, BadWheelContactEntries) {
  expectBad(variant("kind: driven,  point: [-0.035", "kind: motor,  point: [-0.035"),
            {"wheels\\.contacts\\[0\\]\\.kind", "'driven' or 'passive'", "'motor'"});
  expectBad(variant("name: driven_right", "name: driven_left"),
            {"wheels\\.contacts\\[1\\]\\.name", "duplicate", "driven_left"});
  expectBad(variant("{name: caster_left,  kind: passive,", "{name: caster_left,  kind: passive, radius: 1,"),
            {"wheels\\.contacts\\[2\\]", "unknown key 'radius'"});
  Variant v = variant("max_speed: 0.15", "max_speed: 0.15\n  contacts: 3", withoutFloorKeys());
  ++v.line;
  expectBad(v, {"wheels\\.contacts", "expected a list", "'3'"});
}

// Without explicit contacts the default layout needs the track to fit under the cube.
TEST(ModuleSpecFloorErrors, DefaultContactsNeedATrackThatFits) {
  Variant v{withoutFloorKeys(), 0};
  v = variant("track: 0.07", "track: 0.3", v.text);
  expectBad(v, {"wheels\\.track", "default wheel contact 'driven_left'", "under the module's cube", "-0\\.15"});
}

}  // namespace
}  // namespace m2r
