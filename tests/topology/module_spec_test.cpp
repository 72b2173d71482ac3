// The module as data: the shipped M2rBot file, and bad module files.
#include "m2r/topology/module_spec.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "m2r/topology/assembly.hpp"
#include "m2r/topology/errors.hpp"
#include "topology_test_util.hpp"

namespace m2r {
namespace {

using test::expectInputError;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The default module is the paper's: 1 kg, l = 0.1 m, joint -90..+90 deg, 1.5 N m, and the face reading
// of docs/module-model.md (C0 active on U_a at +y; C1 -x, C2 -y, C3 +x passive on U_b; 4 orientations each).
TEST(ModuleSpec, DefaultIsThePapersModule) {
  const ModuleSpec& s = defaultModuleSpec();
  EXPECT_DOUBLE_EQ(s.edge, 0.1);
  EXPECT_NEAR(s.mass(), 1.0, 1e-15);
  EXPECT_NEAR(s.joint.lower, -M_PI / 2, 1e-15);
  EXPECT_NEAR(s.joint.upper, M_PI / 2, 1e-15);
  EXPECT_DOUBLE_EQ(s.joint.effort, 1.5);
  EXPECT_GT(s.joint.velocity, 0);
  EXPECT_LT((s.joint.axis - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  EXPECT_LT(s.joint.point.norm(), 1e-15);
  EXPECT_NEAR(s.orientation_step, M_PI / 2, 1e-15);
  ASSERT_EQ(s.faces.size(), 4u);
  struct Expected {
    const char* name;
    int frame;
    FaceRole role;
    Eigen::Vector3d normal;
  };
  const Expected expected[] = {{"C0", 0, FaceRole::Active, {0, 1, 0}},
                               {"C1", 1, FaceRole::Passive, {-1, 0, 0}},
                               {"C2", 1, FaceRole::Passive, {0, -1, 0}},
                               {"C3", 1, FaceRole::Passive, {1, 0, 0}}};
  for (const Expected& e : expected) {
    SCOPED_TRACE(e.name);
    const int i = s.faceIndex(e.name);
    ASSERT_GE(i, 0);
    const FaceSpec& f = s.face(i);
    EXPECT_EQ(f.frame, e.frame);
    EXPECT_EQ(f.role, e.role);
    EXPECT_LT((f.T_frame_face.linear().col(2) - e.normal).norm(), 1e-15);
    EXPECT_LT((f.T_frame_face.translation() - e.normal * s.edge / 2).norm(), 1e-15) << "face centre not on the cube";
    EXPECT_LT((f.T_frame_face.linear().transpose() * f.T_frame_face.linear() - Eigen::Matrix3d::Identity()).norm(),
              1e-15);
    EXPECT_NEAR(f.T_frame_face.linear().determinant(), 1.0, 1e-15);
    if (e.role == FaceRole::Passive) {
      EXPECT_EQ(f.orientations, (std::vector<int>{0, 1, 2, 3}));
    }
  }
  EXPECT_EQ(s.activeFace(), s.faceIndex("C0"));
  EXPECT_EQ(s.faceIndex("C7"), -1);
  EXPECT_EQ(s.wheels.frame, 0);
}

// The library's compiled-in copy is the repository's modules/m2rbot.yaml.
TEST(ModuleSpec, CompiledInCopyIsTheRepositoryFile) {
  const std::string path = test::sourcePath("modules/m2rbot.yaml");
  EXPECT_EQ(defaultModuleYaml(), readFile(path));
  const ModuleSpec loaded = loadModuleSpec(path);
  const ModuleSpec& d = defaultModuleSpec();
  EXPECT_EQ(loaded.source, path);
  EXPECT_EQ(loaded.name, d.name);
  for (int f = 0; f < 2; ++f) {
    EXPECT_EQ(loaded.frames[f].mass, d.frames[f].mass);
    EXPECT_EQ(loaded.frames[f].inertia, d.frames[f].inertia);
    EXPECT_EQ(loaded.frames[f].boxes.size(), d.frames[f].boxes.size());
  }
}

// The file says each U-frame is a uniform solid half cube (0.1 x 0.05 x 0.1, 0.5 kg). Integrate that
// solid on a fine grid (midpoint rule, independent of the closed form) and compare COM and inertia.
TEST(ModuleSpec, FrameMassPropertiesAreUniformHalfCubes) {
  const ModuleSpec& s = defaultModuleSpec();
  const double l = s.edge;
  for (int f = 0; f < 2; ++f) {
    SCOPED_TRACE("frame " + s.frames[f].name);
    const double y0 = f == 0 ? 0.0 : -l / 2;  // U_a on the C0 (+y) side, U_b on the C2 (-y) side
    const int n = 60;
    const double m = s.frames[f].mass, dm = m / (n * n * n);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    Eigen::Matrix3d J_origin = Eigen::Matrix3d::Zero();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
          const Eigen::Vector3d p(-l / 2 + (i + 0.5) * l / n, y0 + (j + 0.5) * (l / 2) / n, -l / 2 + (k + 0.5) * l / n);
          c += dm * p;
          J_origin += dm * (p.squaredNorm() * Eigen::Matrix3d::Identity() - p * p.transpose());
        }
    c /= m;
    const Eigen::Matrix3d J_com = J_origin - m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    EXPECT_NEAR(s.frames[f].mass, 0.5, 1e-15);
    EXPECT_LT((s.frames[f].com - c).norm(), 1e-12);
    // The midpoint rule underestimates each integral of x^2 by m h^2 / 12 (h = l / n); a moment sums two
    // axes: 2.3e-7 here, against moments of 5e-4..8e-4 kg m^2.
    const double h = l / n;
    EXPECT_LT((s.frames[f].inertia - J_com).cwiseAbs().maxCoeff(), 1.2 * 2 * m * h * h / 12) << "expected\n" << J_com;
  }
}

// Every box lies inside the module's cube, so modules in different lattice cells cannot overlap at 0.
TEST(ModuleSpec, BoxesStayInsideTheCube) {
  const ModuleSpec& s = defaultModuleSpec();
  for (int f = 0; f < 2; ++f)
    for (const Box& b : s.frames[f].boxes) {
      SCOPED_TRACE(s.frames[f].name + "." + b.name);
      EXPECT_LE(((b.center.cwiseAbs() + b.size / 2).array() - s.edge / 2).maxCoeff(), 1e-15);
      EXPECT_GT(b.size.minCoeff(), 2 * s.collision_margin);
    }
  EXPECT_GT(s.collision_margin, 0);
}

// The shipped file lists every sensor and latch parameter with the value the header documents as the
// default (docs/module-model.md, "Sensors", "Latch"), so a file without them behaves as the shipped one.
TEST(ModuleSpec, ShippedSensorsAndLatchAreTheDefaults) {
  const ModuleSpec& s = defaultModuleSpec();
  const SensorSpec d;
  EXPECT_EQ(s.sensors.ultrasonic.half_angle, d.ultrasonic.half_angle);
  EXPECT_EQ(s.sensors.ultrasonic.min_range, d.ultrasonic.min_range);
  EXPECT_EQ(s.sensors.ultrasonic.max_range, d.ultrasonic.max_range);
  EXPECT_EQ(s.sensors.ultrasonic.rays, d.ultrasonic.rays);
  EXPECT_EQ(s.sensors.ultrasonic.noise, d.ultrasonic.noise);
  EXPECT_EQ(s.sensors.ultrasonic.rate, d.ultrasonic.rate);
  EXPECT_EQ(s.sensors.infrared.receiver_half_angle, d.infrared.receiver_half_angle);
  EXPECT_EQ(s.sensors.infrared.emitter_half_angle, d.infrared.emitter_half_angle);
  EXPECT_EQ(s.sensors.infrared.max_range, d.infrared.max_range);
  EXPECT_EQ(s.sensors.infrared.bearing_noise, d.infrared.bearing_noise);
  EXPECT_EQ(s.sensors.infrared.intensity_noise, d.infrared.intensity_noise);
  EXPECT_EQ(s.sensors.infrared.rate, d.infrared.rate);
  EXPECT_EQ(s.sensors.micro_switch.travel, d.micro_switch.travel);
  const LatchSpec l;
  EXPECT_EQ(s.latch.lock_time, l.lock_time);
  EXPECT_EQ(s.latch.lateral_tolerance, l.lateral_tolerance);
  EXPECT_EQ(s.latch.angular_tolerance, l.angular_tolerance);
  EXPECT_EQ(s.wheels.max_acceleration, WheelSpec{}.max_acceleration);
  // The documented figures: 15 and 30 deg cones, 60 deg emitters, 5 rays.
  EXPECT_NEAR(s.sensors.ultrasonic.half_angle, M_PI / 12, 1e-4);
  EXPECT_NEAR(s.sensors.infrared.receiver_half_angle, M_PI / 6, 1e-4);
  EXPECT_NEAR(s.sensors.infrared.emitter_half_angle, M_PI / 3, 1e-4);
  EXPECT_EQ(s.sensors.ultrasonic.rays, 5);
}

// The shipped text without the sensors, the latch and wheels.max_acceleration, as a file written before
// they existed.
std::string withoutSensorsAndLatch() {
  std::string text = defaultModuleYaml();
  const auto at = text.find("# Sensors (");
  EXPECT_NE(at, std::string::npos);
  text.erase(at);
  const auto acc = text.find("  max_acceleration:");
  EXPECT_NE(acc, std::string::npos);
  text.erase(acc, text.find('\n', acc) + 1 - acc);
  return text;
}

TEST(ModuleSpec, SensorsAndLatchAbsentKeepTheDefaults) {
  const std::string old = withoutSensorsAndLatch();
  ASSERT_EQ(old.find("sensors"), std::string::npos) << old;
  ASSERT_EQ(old.find("latch:"), std::string::npos) << old;
  ASSERT_EQ(old.find("max_acceleration"), std::string::npos) << old;
  const ModuleSpec s = parseModuleSpec(old, "old.yaml");
  const SensorSpec d;
  EXPECT_EQ(s.sensors.ultrasonic.half_angle, d.ultrasonic.half_angle);
  EXPECT_EQ(s.sensors.ultrasonic.rays, d.ultrasonic.rays);
  EXPECT_EQ(s.sensors.ultrasonic.max_range, d.ultrasonic.max_range);
  EXPECT_EQ(s.sensors.infrared.max_range, d.infrared.max_range);
  EXPECT_EQ(s.sensors.infrared.emitter_half_angle, d.infrared.emitter_half_angle);
  EXPECT_EQ(s.sensors.micro_switch.travel, d.micro_switch.travel);
  EXPECT_EQ(s.latch.lock_time, LatchSpec{}.lock_time);
  EXPECT_EQ(s.latch.lateral_tolerance, LatchSpec{}.lateral_tolerance);
  EXPECT_EQ(s.wheels.max_acceleration, 0.5);
  // A partial section keeps the defaults of the keys it leaves out.
  const ModuleSpec p = parseModuleSpec(old + "sensors:\n  ultrasonic: {rays: 7}\nlatch: {lock_time: 2}\n", "p.yaml");
  EXPECT_EQ(p.sensors.ultrasonic.rays, 7);
  EXPECT_EQ(p.sensors.ultrasonic.half_angle, d.ultrasonic.half_angle);
  EXPECT_EQ(p.sensors.infrared.max_range, d.infrared.max_range);
  EXPECT_EQ(p.latch.lock_time, 2.0);
  EXPECT_EQ(p.latch.angular_tolerance, LatchSpec{}.angular_tolerance);
}

// Every key is read: a file with other values gives exactly those values.
TEST(ModuleSpec, SensorsAndLatchValuesAreRead) {
  const std::string text = withoutSensorsAndLatch() +
                           "sensors:\n"
                           "  ultrasonic: {half_angle: 0.5, min_range: 0.05, max_range: 3.5, rays: 9, noise: 0, rate: 40}\n"
                           "  infrared: {receiver_half_angle: 0.25, emitter_half_angle: 1.5707963267948966, "
                           "max_range: 0.75, bearing_noise: 0.125, intensity_noise: 0.5, rate: 10}\n"
                           "  micro_switch: {travel: 0.005}\n"
                           "latch: {lock_time: 0.25, lateral_tolerance: 0.001, angular_tolerance: 0.125}\n";
  std::string with_acc = text;
  const std::string max_speed = "  max_speed: 0.15\n";
  const auto at = with_acc.find(max_speed);
  ASSERT_NE(at, std::string::npos);
  with_acc.insert(at + max_speed.size(), "  max_acceleration: 2.5\n");
  const ModuleSpec s = parseModuleSpec(with_acc, "round.yaml");
  EXPECT_EQ(s.sensors.ultrasonic.half_angle, 0.5);
  EXPECT_EQ(s.sensors.ultrasonic.min_range, 0.05);
  EXPECT_EQ(s.sensors.ultrasonic.max_range, 3.5);
  EXPECT_EQ(s.sensors.ultrasonic.rays, 9);
  EXPECT_EQ(s.sensors.ultrasonic.noise, 0.0);
  EXPECT_EQ(s.sensors.ultrasonic.rate, 40.0);
  EXPECT_EQ(s.sensors.infrared.receiver_half_angle, 0.25);
  EXPECT_EQ(s.sensors.infrared.emitter_half_angle, M_PI / 2);
  EXPECT_EQ(s.sensors.infrared.max_range, 0.75);
  EXPECT_EQ(s.sensors.infrared.bearing_noise, 0.125);
  EXPECT_EQ(s.sensors.infrared.intensity_noise, 0.5);
  EXPECT_EQ(s.sensors.infrared.rate, 10.0);
  EXPECT_EQ(s.sensors.micro_switch.travel, 0.005);
  EXPECT_EQ(s.latch.lock_time, 0.25);
  EXPECT_EQ(s.latch.lateral_tolerance, 0.001);
  EXPECT_EQ(s.latch.angular_tolerance, 0.125);
  EXPECT_EQ(s.wheels.max_acceleration, 2.5);
}

// ---- Bad module files --------------------------------------------------------------------------------

struct Variant {
  std::string text;
  int line = 0;  ///< 1-based line of the edit
};

/// The shipped module text with the first line that contains `from` edited (from -> to).
Variant variant(const std::string& from, const std::string& to) {
  std::istringstream in(defaultModuleYaml());
  std::string line, out;
  Variant v;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (v.line == 0) {
      const auto pos = line.find(from);
      if (pos != std::string::npos) {
        line.replace(pos, from.size(), to);
        v.line = n;
      }
    }
    out += line + "\n";
  }
  EXPECT_GT(v.line, 0) << "the module file has no line with '" << from << "'";
  v.text = out;
  return v;
}

int lineContaining(const std::string& text, const std::string& what, int after = 0) {
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line))
    if (++n > after && line.find(what) != std::string::npos) return n;
  ADD_FAILURE() << "no line with '" << what << "'";
  return 0;
}

void expectBadModule(const Variant& v, int line, const std::vector<std::string>& patterns) {
  SCOPED_TRACE("variant edited at line " + std::to_string(v.line));
  expectInputError([&] { parseModuleSpec(v.text, "variant.yaml"); }, "variant.yaml", line, patterns);
}

TEST(ModuleSpecErrors, NonUnitAxis) {
  const Variant v = variant("axis: [1, 0, 0]", "axis: [1, 1, 0]");
  expectBadModule(v, v.line, {"joint\\.axis", "unit vector", "1\\.414"});
}

TEST(ModuleSpecErrors, NegativeMass) {
  const Variant v = variant("mass: 0.5", "mass: -0.5");
  expectBadModule(v, v.line, {"frames\\[0\\]\\.mass", "positive", "'-0\\.5'"});
}

TEST(ModuleSpecErrors, ZeroMassOfSecondFrame) {
  const int first = lineContaining(defaultModuleYaml(), "mass: 0.5");
  std::string text = defaultModuleYaml();
  const int second = lineContaining(text, "mass: 0.5", first);
  // Edit the second occurrence.
  std::istringstream in(text);
  std::string line, out;
  for (int n = 1; std::getline(in, line); ++n) {
    if (n == second) line.replace(line.find("mass: 0.5"), 9, "mass: 0");
    out += line + "\n";
  }
  expectBadModule({out, second}, second, {"frames\\[1\\]\\.mass", "positive", "'0'"});
}

// Triangle inequality of the principal moments: ixx + iyy < izz is no rigid body.
TEST(ModuleSpecErrors, NonPhysicalInertia) {
  const Variant v = variant("izz: 5.208333333333334e-4", "izz: 5.0e-3");
  const int inertia = lineContaining(v.text, "inertia:");
  try {
    parseModuleSpec(v.text, "variant.yaml");
    ADD_FAILURE() << "non-physical inertia accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "variant.yaml");
    EXPECT_GE(e.line(), inertia) << e.what();
    EXPECT_LE(e.line(), v.line) << e.what();
    EXPECT_TRUE(std::regex_search(std::string(e.what()), std::regex("frames\\[0\\]\\.inertia.*not a physical inertia")))
        << e.what();
    EXPECT_TRUE(std::regex_search(std::string(e.what()), std::regex("0\\.005"))) << e.what();
  }
}

TEST(ModuleSpecErrors, NegativeDefiniteInertia) {
  const Variant v = variant("ixx: 5.208333333333334e-4", "ixx: -5.2e-4");
  expectInputError([&] { parseModuleSpec(v.text, "variant.yaml"); }, "variant.yaml", -1,
                   {"frames\\[0\\]\\.inertia", "not a physical inertia", "-0\\.00052"});
}

TEST(ModuleSpecErrors, TwoActiveFaces) {
  const Variant v = variant("{name: C1, frame: b, role: passive,", "{name: C1, frame: b, role: active,");
  // C1 has orientations; an active face may not list them, so drop them for this variant.
  Variant w = v;
  const auto pos = w.text.find(", orientations: [0, 1, 2, 3]}", w.text.find("{name: C1"));
  ASSERT_NE(pos, std::string::npos);
  w.text.replace(pos, std::string(", orientations: [0, 1, 2, 3]}").size(), "}");
  // The problem sits on the second active face's line.
  expectBadModule(w, w.line, {"exactly one active face", "got 2", "C1"});
}

TEST(ModuleSpecErrors, NoActiveFace) {
  Variant v = variant("{name: C0, frame: a, role: active,", "{name: C0, frame: a, role: passive, orientations: [0],");
  expectInputError([&] { parseModuleSpec(v.text, "variant.yaml"); }, "variant.yaml", -1,
                   {"exactly one active face", "got 0"});
}

TEST(ModuleSpecErrors, UnknownFrameNameOnAFace) {
  const Variant v = variant("{name: C0, frame: a,", "{name: C0, frame: c,");
  expectBadModule(v, v.line, {"faces\\[0\\]\\.frame", "unknown frame 'c'", "'a' or 'b'"});
}

TEST(ModuleSpecErrors, UnknownFrameNameOnTheWheels) {
  const int wheels = lineContaining(defaultModuleYaml(), "wheels:");
  std::istringstream in(defaultModuleYaml());
  std::string line, out;
  int edited = 0;
  for (int n = 1; std::getline(in, line); ++n) {
    if (n > wheels && !edited && line.find("frame: a") != std::string::npos) {
      line.replace(line.find("frame: a"), 8, "frame: U_a");
      edited = n;
    }
    out += line + "\n";
  }
  ASSERT_GT(edited, 0);
  expectBadModule({out, edited}, edited, {"wheels\\.frame", "unknown frame 'U_a'"});
}

// Names in a module file are text like ids in an assembly (docs/assembly-format.md, "Names"); awkward but
// valid ones are kept as written.
TEST(ModuleSpecErrors, NamesThatAreNotText) {
  const Variant face = variant("name: C1", "name: \"C\\x7F1\"");
  expectBadModule(face, face.line, {"faces\\[1\\]\\.name", "'C\\\\x7F1'", "U\\+007F"});
  const Variant box = variant("name: body", "name: \"bo\\ndy\"");
  expectBadModule(box, box.line, {"boxes\\[0\\]\\.name", "U\\+000A"});
  const Variant raw = variant("name: M2rBot", "name: M2r\xC3(Bot");
  expectBadModule(raw, raw.line, {"name", "not valid UTF-8"});
  const Variant ok = variant("name: M2rBot", "name: \"M\xC2\xB2r <&> --\"");
  EXPECT_EQ(parseModuleSpec(ok.text, "ok.yaml").name, "M\xC2\xB2r <&> --");
}

TEST(ModuleSpecErrors, SubnormalIsANumber) {
  const Variant v = variant("collision_margin: 0.0005", "collision_margin: 4.9e-324");
  EXPECT_EQ(parseModuleSpec(v.text, "sub.yaml").collision_margin, 4.9e-324);
}

TEST(ModuleSpecErrors, RoleNeitherActiveNorPassive) {
  const Variant v = variant("role: passive", "role: pasive");
  expectBadModule(v, v.line, {"role", "'pasive'"});
}

TEST(ModuleSpecErrors, FaceKeyNotPerpendicularToNormal) {
  const Variant v = variant("normal: [0, 1, 0],  x_axis: [1, 0, 0]", "normal: [0, 1, 0],  x_axis: [0, 1, 0]");
  expectBadModule(v, v.line, {"faces\\[0\\]\\.x_axis", "perpendicular"});
}

TEST(ModuleSpecErrors, JointLimitsReversed) {
  const Variant v = variant("lower: -1.5707963267948966", "lower: 2");
  expectInputError([&] { parseModuleSpec(v.text, "variant.yaml"); }, "variant.yaml", -1,
                   {"lower < upper", "lower 2"});
}

TEST(ModuleSpecErrors, NegativeEdge) {
  const Variant v = variant("edge: 0.1", "edge: -0.1");
  expectBadModule(v, v.line, {"edge", "'-0\\.1'"});
}

TEST(ModuleSpecErrors, UnknownKey) {
  const Variant v = variant("collision_margin:", "collision_margn:");
  expectBadModule(v, v.line, {"unknown key 'collision_margn'"});
}

TEST(ModuleSpecErrors, BoxWithZeroEdge) {
  const Variant v = variant("size: [0.08, 0.05, 0.1]", "size: [0.08, 0, 0.1]");
  expectBadModule(v, v.line, {"boxes\\[0\\]\\.size", "positive"});
}

TEST(ModuleSpecErrors, OneFrameOnly) {
  const std::string text = "name: x\nedge: 0.1\nframes:\n  - {name: a}\n";
  expectInputError([&] { parseModuleSpec(text, "one-frame.yaml"); }, "one-frame.yaml", 4,
                   {"exactly 2 frames", "of 1"});
}

TEST(ModuleSpecErrors, MissingKey) {
  const std::string text = "name: x\nedge: 0.1\n";
  expectInputError([&] { parseModuleSpec(text, "short.yaml"); }, "short.yaml", -1, {"missing key 'frames'"});
}

TEST(ModuleSpecErrors, UnreadableAndEmptyFiles) {
  const std::string missing = test::dataPath("no-such-module.yaml");
  expectInputError([&] { loadModuleSpec(missing); }, missing, 0, {"cannot read"});
  const std::string empty = test::dataPath("bad/empty.yaml");
  expectInputError([&] { loadModuleSpec(empty); }, empty, 0, {"empty"});
}

// A bad module file named by an assembly is reported against the module file, not the assembly.
TEST(ModuleSpecErrors, BadModuleNamedByAnAssembly) {
  const Variant v = variant("axis: [1, 0, 0]", "axis: [0, 0, 2]");
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "m2r_module_spec_test";
  std::filesystem::create_directories(dir);
  const std::string module_path = (dir / "bad_axis.yaml").string();
  {
    std::ofstream out(module_path);
    out << v.text;
  }
  expectInputError([&] { loadModuleSpec(module_path); }, module_path, v.line, {"joint\\.axis", "unit vector", "2\\.0"});
  // Relative module paths resolve against the assembly's folder.
  const std::string assembly_path = (dir / "uses_bad_module.yaml").string();
  expectInputError([&] { parseAssembly("modules: [m1]\nmodule: bad_axis.yaml\n", assembly_path); },
                   (dir / "bad_axis.yaml").string(), v.line, {"joint\\.axis"});
  expectInputError([&] { parseAssembly("modules: [m1]\nmodule: missing.yaml\n", assembly_path); },
                   (dir / "missing.yaml").string(), 0, {"cannot read the module file"});
}

// Hostile sensor, latch and wheel values: each refused at its own line, naming the key and the value.
TEST(ModuleSpecErrors, BadSensorValues) {
  struct Case {
    const char* from;
    const char* to;
    std::vector<std::string> patterns;
  };
  const Case cases[] = {
      {"half_angle: 0.2618", "half_angle: 0", {"sensors\\.ultrasonic\\.half_angle", "\\(0, pi/2\\]", "'0'"}},
      {"half_angle: 0.2618", "half_angle: 1.6", {"sensors\\.ultrasonic\\.half_angle", "pi/2", "'1\\.6'"}},
      {"half_angle: 0.2618", "half_angle: -0.1", {"sensors\\.ultrasonic\\.half_angle", "'-0\\.1'"}},
      {"half_angle: 0.2618", "half_angle: nan", {"sensors\\.ultrasonic\\.half_angle", "finite", "'nan'"}},
      {"min_range: 0.02", "min_range: 0", {"sensors\\.ultrasonic\\.min_range", "positive", "'0'"}},
      {"max_range: 2.0", "max_range: inf", {"sensors\\.ultrasonic\\.max_range", "finite", "'inf'"}},
      {"max_range: 2.0", "max_range: 0.01",
       {"sensors\\.ultrasonic", "min_range < max_range", "min_range 0\\.02", "max_range 0\\.01"}},
      {"max_range: 2.0", "max_range: 0.02", {"min_range < max_range", "max_range 0\\.02"}},
      {"rays: 5", "rays: 4", {"sensors\\.ultrasonic\\.rays", "odd integer from 1 to 63", "'4'"}},
      {"rays: 5", "rays: 0", {"sensors\\.ultrasonic\\.rays", "'0'"}},
      {"rays: 5", "rays: 65", {"sensors\\.ultrasonic\\.rays", "'65'"}},
      {"rays: 5", "rays: -3", {"sensors\\.ultrasonic\\.rays", "'-3'"}},
      {"rays: 5", "rays: 2.5", {"sensors\\.ultrasonic\\.rays", "integer", "'2\\.5'"}},
      {"noise: 0.003", "noise: -0.001", {"sensors\\.ultrasonic\\.noise", ">= 0", "'-0\\.001'"}},
      {"rate: 20", "rate: 0", {"sensors\\.ultrasonic\\.rate", "positive", "'0'"}},
      // Upper bounds: 100 m for a range, 1000 Hz for a rate (topology/src/module_spec.cpp, kMaxSensorRange).
      {"max_range: 2.0", "max_range: 100.5", {"sensors\\.ultrasonic\\.max_range", "at most 100 m", "'100\\.5'"}},
      {"max_range: 2.0", "max_range: 1e9", {"sensors\\.ultrasonic\\.max_range", "at most 100 m", "'1e9'"}},
      {"min_range: 0.02", "min_range: 200", {"sensors\\.ultrasonic\\.min_range", "at most 100 m", "'200'"}},
      {"rate: 20", "rate: 1000.5", {"sensors\\.ultrasonic\\.rate", "at most 1000 Hz", "'1000\\.5'"}},
      {"max_range: 1.0", "max_range: 101", {"sensors\\.infrared\\.max_range", "at most 100 m", "'101'"}},
      {"rate: 20                   # [Hz]", "rate: 5000", {"sensors\\.infrared\\.rate", "at most 1000 Hz", "'5000'"}},
      {"receiver_half_angle: 0.5236", "receiver_half_angle: 2",
       {"sensors\\.infrared\\.receiver_half_angle", "pi/2", "'2'"}},
      {"emitter_half_angle: 1.0472", "emitter_half_angle: 0",
       {"sensors\\.infrared\\.emitter_half_angle", "'0'"}},
      {"max_range: 1.0", "max_range: -1", {"sensors\\.infrared\\.max_range", "positive", "'-1'"}},
      {"bearing_noise: 0.01", "bearing_noise: nan", {"sensors\\.infrared\\.bearing_noise", "finite", "'nan'"}},
      {"intensity_noise: 0.02", "intensity_noise: -1", {"sensors\\.infrared\\.intensity_noise", "'-1'"}},
      {"rate: 20                   # [Hz]", "rate: [20]", {"sensors\\.infrared\\.rate", "a number", "a list"}},
      {"travel: 0.002", "travel: 0", {"sensors\\.micro_switch\\.travel", "positive", "'0'"}},
      {"lock_time: 1.0", "lock_time: 0", {"latch\\.lock_time", "positive", "'0'"}},
      {"lock_time: 1.0", "lock_time: -inf", {"latch\\.lock_time", "finite", "'-inf'"}},
      {"lateral_tolerance: 0.004", "lateral_tolerance: -0.004", {"latch\\.lateral_tolerance", "'-0\\.004'"}},
      {"angular_tolerance: 0.05", "angular_tolerance: 0", {"latch\\.angular_tolerance", "positive", "'0'"}},
      {"max_acceleration: 0.5", "max_acceleration: 0", {"wheels\\.max_acceleration", "positive", "'0'"}},
      {"max_acceleration: 0.5", "max_acceleration: nan", {"wheels\\.max_acceleration", "finite", "'nan'"}},
      {"  ultrasonic:", "  ultrasonics:", {"sensors: unknown key 'ultrasonics'", "ultrasonic, infrared, micro_switch"}},
      {"    rays: 5", "    ray: 5", {"sensors\\.ultrasonic: unknown key 'ray'"}},
      {"    travel: 0.002", "    travel: 0.002\n    force: 1", {"sensors\\.micro_switch: unknown key 'force'"}},
      {"  lock_time: 1.0", "  lock_tim: 1.0", {"latch: unknown key 'lock_tim'"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.from) + " -> " + c.to);
    Variant v = variant(c.from, c.to);
    // The added key of the micro-switch case sits on the line after the edit.
    if (std::string(c.to).find("force") != std::string::npos) ++v.line;
    expectBadModule(v, v.line, c.patterns);
  }
}

// The bounds themselves are accepted.
TEST(ModuleSpec, SensorRangesAndRatesAtTheirBoundsAreRead) {
  std::string text = variant("rate: 20", "rate: 1000").text;
  const auto at = text.find("max_range: 2.0");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 14, "max_range: 100");
  const ModuleSpec s = parseModuleSpec(text, "bounds.yaml");
  EXPECT_EQ(s.sensors.ultrasonic.max_range, 100.0);
  EXPECT_EQ(s.sensors.ultrasonic.rate, 1000.0);
}

TEST(ModuleSpecErrors, SensorSectionsThatAreNotMappings) {
  const std::string old = withoutSensorsAndLatch();
  const int last = static_cast<int>(std::count(old.begin(), old.end(), '\n'));
  expectBadModule({old + "sensors: 3\n", last + 1}, last + 1, {"sensors: expected a mapping", "'3'"});
  expectBadModule({old + "latch: [1]\n", last + 1}, last + 1, {"latch: expected a mapping", "a list"});
  expectBadModule({old + "sensors:\n  infrared: 0.5\n", last + 2}, last + 2,
                  {"sensors\\.infrared: expected a mapping", "'0\\.5'"});
}

}  // namespace
}  // namespace m2r
