#include "m2r/topology/module_spec.hpp"

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <set>
#include <sstream>

#include "m2r/topology/input_file.hpp"
#include "m2r/topology/text.hpp"
#include "module_spec_floor.hpp"
#include "yaml_reader.hpp"

namespace m2r {

extern const char* const kDefaultModuleYaml;  // generated from modules/m2rbot.yaml

int ModuleSpec::faceIndex(const std::string& face_name) const {
  for (size_t i = 0; i < faces.size(); ++i)
    if (faces[i].name == face_name) return static_cast<int>(i);
  return -1;
}

int ModuleSpec::activeFace() const {
  for (size_t i = 0; i < faces.size(); ++i)
    if (faces[i].role == FaceRole::Active) return static_cast<int>(i);
  return -1;
}

namespace {

Eigen::Matrix3d readInertia(const detail::YamlReader& r, const YAML::Node& n, const std::string& what) {
  r.checkKeys(n, what, {"ixx", "iyy", "izz", "ixy", "ixz", "iyz"});
  Eigen::Matrix3d J;
  const double ixx = r.toDouble(r.require(n, "ixx", what), what + ".ixx");
  const double iyy = r.toDouble(r.require(n, "iyy", what), what + ".iyy");
  const double izz = r.toDouble(r.require(n, "izz", what), what + ".izz");
  const double ixy = r.toDouble(r.require(n, "ixy", what), what + ".ixy");
  const double ixz = r.toDouble(r.require(n, "ixz", what), what + ".ixz");
  const double iyz = r.toDouble(r.require(n, "iyz", what), what + ".iyz");
  J << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  // A physical inertia is positive definite and satisfies the triangle inequalities of its eigenvalues.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(J);
  const Eigen::Vector3d ev = es.eigenvalues();
  if (ev.minCoeff() <= 0 || ev(0) + ev(1) < ev(2) * (1 - 1e-12) || ev(0) + ev(2) < ev(1) * (1 - 1e-12) ||
      ev(1) + ev(2) < ev(0) * (1 - 1e-12)) {
    std::ostringstream os;
    os << what << ": not a physical inertia (principal moments " << ev.transpose()
       << " must be positive and satisfy the triangle inequality)";
    r.fail(n, os.str());
  }
  return J;
}

int readFrameRef(const detail::YamlReader& r, const YAML::Node& n, const std::string& what,
                 const ModuleSpec& spec) {
  const std::string name = r.toString(n, what);
  for (int i = 0; i < 2; ++i)
    if (spec.frames[static_cast<size_t>(i)].name == name) return i;
  r.fail(n, what + ": unknown frame '" + name + "' (expected '" + spec.frames[0].name + "' or '" +
                spec.frames[1].name + "')");
}

// The lattice model (docs/module-model.md, docs/enumeration.md §4): the module is a cube of side `edge`
// centred on the module origin, every face sits at the centre of one side of it with its normal and key
// direction along lattice axes, the orientation step is a quarter turn and a passive face lists distinct
// quarter turns 0..3. Then every dock moves a module by exactly one cell with a lattice rotation, which is
// what the kinematics' cells, the symmetry group and the enumeration rely on. Fails naming the key and value.
void checkLatticeModel(const detail::YamlReader& r, const YAML::Node& root, const ModuleSpec& spec) {
  auto fmt = [](double v) { return formatNumber(v); };
  auto axisAligned = [](const Eigen::Vector3d& v) {
    return std::abs(v.cwiseAbs().maxCoeff() - 1) <= 1e-9 && v.cwiseAbs().sum() - 1 <= 1e-9;
  };
  const double step = spec.orientation_step;
  if (std::abs(step - M_PI / 2) > 1e-9)
    r.fail(root["orientation_step"], "orientation_step: expected a quarter turn, 1.5707963267948966 rad (the faces are the "
                                     "sides of a cube), got " + fmt(step));
  const YAML::Node faces = root["faces"];
  std::set<std::array<long, 3>> sides;
  for (size_t i = 0; i < spec.faces.size(); ++i) {
    const FaceSpec& f = spec.faces[i];
    const std::string what = "faces[" + std::to_string(i) + "] (" + f.name + ")";
    const Eigen::Vector3d z = f.T_frame_face.linear().col(2), x = f.T_frame_face.linear().col(0);
    const Eigen::Vector3d o = f.T_frame_face.translation();
    if (!axisAligned(z))
      r.fail(faces[i]["normal"], what + ".normal: expected a lattice axis (+-x, +-y or +-z), got [" + fmt(z.x()) + ", " +
                                     fmt(z.y()) + ", " + fmt(z.z()) + "]");
    if (!axisAligned(x))
      r.fail(faces[i]["x_axis"], what + ".x_axis: expected a lattice axis (+-x, +-y or +-z), got [" + fmt(x.x()) + ", " +
                                     fmt(x.y()) + ", " + fmt(x.z()) + "]");
    const Eigen::Vector3d expected = z * (spec.edge / 2);
    if ((o - expected).cwiseAbs().maxCoeff() > 1e-9 * spec.edge)
      r.fail(faces[i]["origin"], what + ".origin: expected the centre of the cube's side, normal * edge/2 = [" + fmt(expected.x()) +
                                     ", " + fmt(expected.y()) + ", " + fmt(expected.z()) + "] with edge " + fmt(spec.edge) +
                                     ", got [" + fmt(o.x()) + ", " + fmt(o.y()) + ", " + fmt(o.z()) + "]");
    if (!sides.insert({std::lround(z.x()), std::lround(z.y()), std::lround(z.z())}).second)
      r.fail(faces[i]["normal"], what + ".normal: another face already sits on this side of the cube");
    std::set<int> seen;
    for (size_t k = 0; k < f.orientations.size(); ++k) {
      const int n = f.orientations[k];
      if (n > 3)
        r.fail(faces[i]["orientations"][k], what + ".orientations: expected quarter turns 0..3, got " + std::to_string(n));
      if (!seen.insert(n).second)
        r.fail(faces[i]["orientations"][k], what + ".orientations: " + std::to_string(n) + " is listed twice");
    }
  }
}

// An optional key of a mapping: `read` turns the node into the value, absent keeps `value` (the default).
template <class Read>
void optionalKey(const YAML::Node& map, const std::string& key, Read read) {
  if (const YAML::Node n = map[key]; n.IsDefined()) read(n);
}

// A cone half-angle about a face normal: in (0, pi/2] (a cone wider than a half space looks behind the face).
double halfAngle(const detail::YamlReader& r, const YAML::Node& n, const std::string& what) {
  const double v = r.toDouble(n, what);
  if (!(v > 0 && v <= M_PI / 2))
    r.fail(n, what + ": expected a half-angle in (0, pi/2] = (0, 1.5707963267948966] rad, got " +
                  detail::YamlReader::describe(n));
  return v;
}

// `sensors` (docs/module-model.md, "Sensors"): every key optional, absent keys keep SensorSpec's defaults.
// Sensor ranges and rates beyond any real sensor of a module this size: a value past them is a typo (a range
// in mm, a period for a rate), and a range sets how far the simulator's rays walk.
constexpr double kMaxSensorRange = 100.0;  // m
constexpr double kMaxSensorRate = 1000.0;  // Hz

double boundedPositive(const detail::YamlReader& r, const YAML::Node& n, const std::string& what, double max,
                       const char* unit) {
  const double v = r.positive(n, what);
  if (v > max)
    r.fail(n, what + ": expected at most " + formatNumber(max) + " " + unit + ", got " + detail::YamlReader::describe(n));
  return v;
}
double sensorRange(const detail::YamlReader& r, const YAML::Node& n, const std::string& what) {
  return boundedPositive(r, n, what, kMaxSensorRange, "m");
}
double sensorRate(const detail::YamlReader& r, const YAML::Node& n, const std::string& what) {
  return boundedPositive(r, n, what, kMaxSensorRate, "Hz");
}

void readSensors(const detail::YamlReader& r, const YAML::Node& root, SensorSpec& s) {
  const YAML::Node sensors = root["sensors"];
  if (!sensors.IsDefined()) return;
  r.checkKeys(sensors, "sensors", {"ultrasonic", "infrared", "micro_switch"});
  if (const YAML::Node u = sensors["ultrasonic"]; u.IsDefined()) {
    const std::string w = "sensors.ultrasonic";
    r.checkKeys(u, w, {"half_angle", "min_range", "max_range", "rays", "noise", "rate"});
    UltrasonicSpec& us = s.ultrasonic;
    optionalKey(u, "half_angle", [&](const YAML::Node& n) { us.half_angle = halfAngle(r, n, w + ".half_angle"); });
    optionalKey(u, "min_range", [&](const YAML::Node& n) { us.min_range = sensorRange(r, n, w + ".min_range"); });
    optionalKey(u, "max_range", [&](const YAML::Node& n) { us.max_range = sensorRange(r, n, w + ".max_range"); });
    optionalKey(u, "rays", [&](const YAML::Node& n) {
      const long rays = r.toInt(n, w + ".rays");
      if (rays < 1 || rays > 63 || rays % 2 == 0)
        r.fail(n, w + ".rays: expected an odd integer from 1 to 63 (one ray on the axis), got " +
                      detail::YamlReader::describe(n));
      us.rays = static_cast<int>(rays);
    });
    optionalKey(u, "noise", [&](const YAML::Node& n) { us.noise = r.nonNegative(n, w + ".noise"); });
    optionalKey(u, "rate", [&](const YAML::Node& n) { us.rate = sensorRate(r, n, w + ".rate"); });
    if (!(us.min_range < us.max_range)) {
      const YAML::Node at = u["max_range"].IsDefined() ? u["max_range"] : u["min_range"];
      r.fail(at, w + ": expected min_range < max_range, got min_range " + formatNumber(us.min_range) +
                     " and max_range " + formatNumber(us.max_range));
    }
  }
  if (const YAML::Node i = sensors["infrared"]; i.IsDefined()) {
    const std::string w = "sensors.infrared";
    r.checkKeys(i, w,
                {"receiver_half_angle", "emitter_half_angle", "max_range", "bearing_noise", "intensity_noise", "rate"});
    InfraredSpec& is = s.infrared;
    optionalKey(i, "receiver_half_angle",
                [&](const YAML::Node& n) { is.receiver_half_angle = halfAngle(r, n, w + ".receiver_half_angle"); });
    optionalKey(i, "emitter_half_angle",
                [&](const YAML::Node& n) { is.emitter_half_angle = halfAngle(r, n, w + ".emitter_half_angle"); });
    optionalKey(i, "max_range", [&](const YAML::Node& n) { is.max_range = sensorRange(r, n, w + ".max_range"); });
    optionalKey(i, "bearing_noise", [&](const YAML::Node& n) { is.bearing_noise = r.nonNegative(n, w + ".bearing_noise"); });
    optionalKey(i, "intensity_noise",
                [&](const YAML::Node& n) { is.intensity_noise = r.nonNegative(n, w + ".intensity_noise"); });
    optionalKey(i, "rate", [&](const YAML::Node& n) { is.rate = sensorRate(r, n, w + ".rate"); });
  }
  if (const YAML::Node m = sensors["micro_switch"]; m.IsDefined()) {
    r.checkKeys(m, "sensors.micro_switch", {"travel"});
    optionalKey(m, "travel",
                [&](const YAML::Node& n) { s.micro_switch.travel = r.positive(n, "sensors.micro_switch.travel"); });
  }
}

// `latch` (docs/module-model.md, "Latch"): every key optional, absent keys keep LatchSpec's defaults.
void readLatch(const detail::YamlReader& r, const YAML::Node& root, LatchSpec& l) {
  const YAML::Node latch = root["latch"];
  if (!latch.IsDefined()) return;
  r.checkKeys(latch, "latch", {"lock_time", "lateral_tolerance", "angular_tolerance"});
  optionalKey(latch, "lock_time", [&](const YAML::Node& n) { l.lock_time = r.positive(n, "latch.lock_time"); });
  optionalKey(latch, "lateral_tolerance",
              [&](const YAML::Node& n) { l.lateral_tolerance = r.positive(n, "latch.lateral_tolerance"); });
  optionalKey(latch, "angular_tolerance",
              [&](const YAML::Node& n) { l.angular_tolerance = r.positive(n, "latch.angular_tolerance"); });
}

}  // namespace

ModuleSpec parseModuleSpec(const std::string& text, const std::string& source) {
  const detail::YamlReader r(source);
  const YAML::Node root = r.parse(text);
  r.checkKeys(root, "module",
              {"name", "edge", "frames", "joint", "faces", "orientation_step", "collision_margin", "wheels",
               "frame_friction", "sensors", "latch"});
  ModuleSpec spec;
  spec.source = source;
  spec.name = r.toString(r.require(root, "name", "module"), "name");
  spec.edge = r.positive(r.require(root, "edge", "module"), "edge");

  const YAML::Node frames = r.require(root, "frames", "module");
  if (!frames.IsSequence() || frames.size() != 2)
    r.fail(frames, "frames: expected a list of exactly 2 frames (the joint's two sides), got " +
                       detail::YamlReader::describe(frames) +
                       (frames.IsSequence() ? " of " + std::to_string(frames.size()) : std::string()));
  for (size_t i = 0; i < 2; ++i) {
    const YAML::Node f = frames[i];
    const std::string what = "frames[" + std::to_string(i) + "]";
    r.checkKeys(f, what, {"name", "mass", "com", "inertia", "boxes"});
    FrameSpec& fs = spec.frames[i];
    fs.name = r.toString(r.require(f, "name", what), what + ".name");
    const YAML::Node mass = r.require(f, "mass", what);
    fs.mass = r.positive(mass, what + ".mass");
    if (fs.mass > kMaxFrameMass)
      r.fail(mass, what + ".mass: expected at most " + formatNumber(kMaxFrameMass) + " kg, got " + detail::YamlReader::describe(mass));
    fs.com = r.toVec3(r.require(f, "com", what), what + ".com");
    fs.inertia = readInertia(r, r.require(f, "inertia", what), what + ".inertia");
    const YAML::Node boxes = r.require(f, "boxes", what);
    if (!boxes.IsSequence()) r.fail(boxes, what + ".boxes: expected a list, got " + detail::YamlReader::describe(boxes));
    for (size_t b = 0; b < boxes.size(); ++b) {
      const std::string bw = what + ".boxes[" + std::to_string(b) + "]";
      r.checkKeys(boxes[b], bw, {"name", "center", "size"});
      Box box;
      box.name = r.toString(r.require(boxes[b], "name", bw), bw + ".name");
      box.center = r.toVec3(r.require(boxes[b], "center", bw), bw + ".center");
      box.size = r.toVec3(r.require(boxes[b], "size", bw), bw + ".size");
      if (box.size.minCoeff() <= 0) r.fail(boxes[b]["size"], bw + ".size: every edge must be positive");
      fs.boxes.push_back(box);
    }
  }
  if (spec.frames[0].name == spec.frames[1].name)
    r.fail(frames[1], "frames[1].name: duplicate frame name '" + spec.frames[1].name + "'");

  const YAML::Node j = r.require(root, "joint", "module");
  r.checkKeys(j, "joint", {"axis", "point", "lower", "upper", "effort", "velocity"});
  spec.joint.axis = r.toUnitVec3(r.require(j, "axis", "joint"), "joint.axis");
  spec.joint.point = r.toVec3(r.require(j, "point", "joint"), "joint.point");
  spec.joint.lower = r.toDouble(r.require(j, "lower", "joint"), "joint.lower");
  spec.joint.upper = r.toDouble(r.require(j, "upper", "joint"), "joint.upper");
  if (!(spec.joint.lower < spec.joint.upper))
    r.fail(j["upper"], "joint: expected lower < upper, got lower " + formatNumber(spec.joint.lower) +
                           " and upper " + formatNumber(spec.joint.upper));
  spec.joint.effort = r.positive(r.require(j, "effort", "joint"), "joint.effort");
  spec.joint.velocity = r.positive(r.require(j, "velocity", "joint"), "joint.velocity");

  const YAML::Node faces = r.require(root, "faces", "module");
  if (!faces.IsSequence() || faces.size() == 0)
    r.fail(faces, "faces: expected a non-empty list, got " + detail::YamlReader::describe(faces));
  std::set<std::string> face_names;
  int active = 0;
  for (size_t i = 0; i < faces.size(); ++i) {
    const YAML::Node f = faces[i];
    const std::string what = "faces[" + std::to_string(i) + "]";
    r.checkKeys(f, what, {"name", "frame", "role", "origin", "normal", "x_axis", "orientations"});
    FaceSpec fs;
    fs.name = r.toString(r.require(f, "name", what), what + ".name");
    if (!face_names.insert(fs.name).second) r.fail(f["name"], what + ".name: duplicate face '" + fs.name + "'");
    fs.frame = readFrameRef(r, r.require(f, "frame", what), what + ".frame", spec);
    const std::string role = r.toString(r.require(f, "role", what), what + ".role");
    if (role == "active") {
      fs.role = FaceRole::Active;
      if (++active > 1)
        r.fail(f["role"], what + ".role: expected exactly one active face, got 2 ('" +
                              spec.faces[static_cast<size_t>(spec.activeFace())].name + "' and '" + fs.name + "')");
    } else if (role == "passive") {
      fs.role = FaceRole::Passive;
    } else {
      r.fail(f["role"], what + ".role: expected 'active' or 'passive', got '" + messageValue(role) + "'");
    }
    const Eigen::Vector3d origin = r.toVec3(r.require(f, "origin", what), what + ".origin");
    const Eigen::Vector3d z = r.toUnitVec3(r.require(f, "normal", what), what + ".normal");
    const Eigen::Vector3d x = r.toUnitVec3(r.require(f, "x_axis", what), what + ".x_axis");
    if (std::abs(x.dot(z)) > 1e-9) r.fail(f["x_axis"], what + ".x_axis: must be perpendicular to the normal");
    fs.T_frame_face.linear().col(0) = x;
    fs.T_frame_face.linear().col(1) = z.cross(x);
    fs.T_frame_face.linear().col(2) = z;
    fs.T_frame_face.translation() = origin;
    if (fs.role == FaceRole::Passive) {
      const YAML::Node o = r.require(f, "orientations", what);
      if (!o.IsSequence() || o.size() == 0)
        r.fail(o, what + ".orientations: expected a non-empty list of integers, got " + detail::YamlReader::describe(o));
      for (size_t k = 0; k < o.size(); ++k) {
        const long n = r.toInt(o[k], what + ".orientations[" + std::to_string(k) + "]");
        if (n < 0) r.fail(o[k], what + ".orientations: expected integers >= 0");
        fs.orientations.push_back(static_cast<int>(n));
      }
    } else if (f["orientations"].IsDefined()) {
      r.fail(f["orientations"], what + ".orientations: only passive faces list orientations");
    }
    spec.faces.push_back(fs);
  }
  if (active != 1) r.fail(faces, "faces: expected exactly one active face, got " + std::to_string(active));

  spec.orientation_step = r.toDouble(r.require(root, "orientation_step", "module"), "orientation_step");
  spec.collision_margin = r.nonNegative(r.require(root, "collision_margin", "module"), "collision_margin");
  checkLatticeModel(r, root, spec);

  const YAML::Node w = r.require(root, "wheels", "module");
  r.checkKeys(w, "wheels", {"frame", "radius", "track", "max_speed", "max_acceleration", "friction", "contacts"});
  spec.wheels.frame = readFrameRef(r, r.require(w, "frame", "wheels"), "wheels.frame", spec);
  spec.wheels.radius = r.positive(r.require(w, "radius", "wheels"), "wheels.radius");
  spec.wheels.track = r.positive(r.require(w, "track", "wheels"), "wheels.track");
  spec.wheels.max_speed = r.positive(r.require(w, "max_speed", "wheels"), "wheels.max_speed");
  if (const YAML::Node a = w["max_acceleration"]; a.IsDefined())
    spec.wheels.max_acceleration = r.positive(a, "wheels.max_acceleration");
  detail::readFloorContact(r, root, spec);
  readSensors(r, root, spec.sensors);
  readLatch(r, root, spec.latch);
  return spec;
}

ModuleSpec loadModuleSpec(const std::string& path) {
  return parseModuleSpec(readInputFile(path, "module file", kMaxYamlFileBytes), path);
}

const std::string& defaultModuleYaml() {
  static const std::string text(kDefaultModuleYaml);
  return text;
}

const ModuleSpec& defaultModuleSpec() {
  static const ModuleSpec spec = parseModuleSpec(defaultModuleYaml(), "<builtin m2rbot.yaml>");
  return spec;
}

}  // namespace m2r
