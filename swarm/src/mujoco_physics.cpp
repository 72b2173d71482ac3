// The MuJoCo physics (mujoco_physics.hpp; docs/swarm.md, "MuJoCo physics"): the world as one MJCF model,
// compiled by MuJoCo 2.2 from memory, stepped with its Euler integrator.
//
// Bodies and frames: every module is a body "<id>.a" with a free joint whose frame is the module frame
// (frame 0, U_a) — the inertial is given explicitly, so MuJoCo keeps the body frame as declared — and a child
// "<id>.b" at the identity with the hinge "<id>" through joint.point about joint.axis, so that the child's
// frame is frame 1 = expRevolute(axis, point, alpha) and the hinge position is alpha (as topology's
// exporter, topology/src/export_mjcf.cpp, names and places it). The wheels hang from the wheels' frame.
//
// Collision classes (contype / conaffinity bits): 1 the world's static geoms (floor, walls, obstacles),
// 2 the modules' boxes (shrunk by collision_margin on every side, as the planner and
// swarm/src/recording_check.cpp check them, with that margin as MuJoCo's geom margin: a contact starts
// within collision_margin, so a box meets a wall, an obstacle or the floor at its full size and two modules'
// shrunk boxes stop collision_margin apart, less MuJoCo's soft penetration, clear of the recording check;
// docked faces and neighbours face to face, 2 collision_margin apart in the model, make no contact),
// 4 the wheels and casters (they touch the floor only). Friction: module geoms have priority 1 over the floor
// and obstacles, so a contact takes the module geom's friction and condim: wheels.friction for the wheels,
// frame_friction for the boxes, condim 1 (frictionless) for the casters.
// Ray groups: 0 boxes, 1 wheels and casters, 2 walls and obstacles, 3 the floor plane. rayCast tests the geoms
// of groups 0-2 itself (mju_rayGeom, module boxes at their full size, distance 0 from inside a box), and a ray
// that meets the floor plane (z = 0) first meets nothing.
#include "m2r/swarm/mujoco_physics.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include "export_common.hpp"
#include "m2r/topology/docking.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/export_mjcf.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::swarm {

namespace {

// --- the model's own parameters (the module file has no field for them; docs/swarm.md says why) ---
constexpr double kGravity = 9.81;
constexpr double kWheelWidth = 0.006;        ///< m, cylinder length of a driven wheel
constexpr double kWheelMassFraction = 0.01;  ///< of the wheels' frame mass, per driven wheel
constexpr double kWheelArmature = 1e-4;      ///< kg m^2, rotor inertia of a wheel's geared motor seen at the wheel
constexpr double kWheelKv = 0.03;            ///< N m s/rad, wheel velocity servo gain (about 10 ms to track)
constexpr double kCasterRadius = 0.005;      ///< m
constexpr double kMotorLagAtRating = 0.02;   ///< rad of lag at which the joint servo reaches joint.effort
constexpr double kMotorArmature = 1e-3;      ///< kg m^2, the joint motor's geared rotor seen at the joint
constexpr double kMotorRampTime = 0.2;       ///< s the joint servo's setpoint takes to reach joint.velocity
constexpr double kStallTime = 0.1;           ///< s of saturated servo force before the motor counts as stalled
constexpr double kSettled = 0.01;            ///< rad/s: a motor whose setpoint is at the target and that turns
                                             ///< slower than this is Idle (its lag under load is < kMotorLagAtRating)
constexpr double kUprightCos = 0.995;        ///< cos of the tilt (0.1 rad) beyond which a module does not drive
constexpr double kWallHeight = 0.3;          ///< m, the floor's edges as walls
constexpr double kWallThickness = 0.05;      ///< m
constexpr int kRayGroupBoxes = 0, kRayGroupWheels = 1, kRayGroupStatic = 2, kRayGroupFloor = 3;
constexpr double kSwitchBack = 0.001;        ///< m behind C0's full face (past the margin) the switch rays start

/// How much a module box of the model is smaller than the module file's on every side (see the top).
double boxShrink(const ModuleSpec& spec) { return spec.collision_margin; }

/// The docks the model declares a weld for: the world's, then the candidates not already among them.
std::vector<Connection> declaredDocks(const planner::WorldState& world, const MujocoPhysicsOptions& options) {
  std::vector<Connection> docks = world.connections;
  const int n = world.size();
  for (const Connection& c : options.candidate_docks) {
    if (c.active < 0 || c.active >= n || c.passive < 0 || c.passive >= n || c.active == c.passive)
      throw std::invalid_argument("makeMujocoPhysics: candidate dock " + std::to_string(c.active) + " -> " +
                                  std::to_string(c.passive) + " names no pair of the world's " + std::to_string(n) +
                                  " modules");
    if (c.face < 0 || c.face >= static_cast<int>(world.spec->faces.size()) ||
        world.spec->face(c.face).role != FaceRole::Passive)
      throw std::invalid_argument("makeMujocoPhysics: candidate dock face " + std::to_string(c.face) +
                                  " is not a passive face");
    const bool known = std::any_of(docks.begin(), docks.end(), [&](const Connection& d) {
      return d.active == c.active && d.passive == c.passive && d.face == c.face && d.orientation == c.orientation;
    });
    if (!known) docks.push_back(c);
  }
  return docks;
}

std::string describeDock(const planner::WorldState& world, const Connection& c) {
  const ModuleSpec& spec = *world.spec;
  auto id = [&](int k) {
    return k >= 0 && k < world.size() ? world.modules[static_cast<size_t>(k)].id : "#" + std::to_string(k);
  };
  const std::string face = c.face >= 0 && c.face < static_cast<int>(spec.faces.size())
                               ? spec.face(c.face).name
                               : "face #" + std::to_string(c.face);
  return spec.face(spec.activeFace()).name + " of " + id(c.active) + " onto " + face + " of " + id(c.passive) +
         " (orientation " + std::to_string(c.orientation) + ")";
}

/// The numbers the model is made of, derived from the module file.
struct ModelParams {
  double wheel_mass = 0;    ///< kg per driven wheel (taken out of the wheels' frame)
  double wheel_force = 0;   ///< N m, a wheel servo's torque limit: the friction limit mu * m g / contacts * r
  double motor_kp = 0;      ///< N m/rad
  double motor_kv = 0;      ///< N m s/rad
  std::vector<int> driven;  ///< indices into wheels.contacts
  std::vector<int> casters;
};

ModelParams modelParams(const ModuleSpec& spec) {
  ModelParams p;
  const WheelSpec& w = spec.wheels;
  for (size_t i = 0; i < w.contacts.size(); ++i)
    (w.contacts[i].driven ? p.driven : p.casters).push_back(static_cast<int>(i));
  p.wheel_mass = kWheelMassFraction * spec.frames[static_cast<size_t>(w.frame)].mass;
  const double load = w.contacts.empty() ? 0.0 : spec.mass() * kGravity / static_cast<double>(w.contacts.size());
  p.wheel_force = w.friction * load * w.radius;
  p.motor_kp = spec.joint.effort / kMotorLagAtRating;
  // Critically damped on U_b alone about the hinge (plus the motor's armature).
  const FrameSpec& b = spec.frames[1];
  const Eigen::Vector3d d = b.com - spec.joint.point;
  const Eigen::Vector3d& u = spec.joint.axis;
  const double I_hinge =
      u.dot((b.inertia + b.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose())) * u);
  p.motor_kv = 2.0 * std::sqrt(p.motor_kp * (I_hinge + kMotorArmature));
  return p;
}

std::string vec(const Eigen::Vector3d& v) { return detail::xmlVec(v); }
std::string num(double v) { return formatNumber(v); }

std::string fullInertia(const Eigen::Matrix3d& J) {
  return num(J(0, 0)) + " " + num(J(1, 1)) + " " + num(J(2, 2)) + " " + num(J(0, 1)) + " " + num(J(0, 2)) + " " +
         num(J(1, 2));
}

Eigen::Matrix3d steiner(double m, const Eigen::Vector3d& c) {
  return m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
}

/// Driven wheel centre in the wheels' frame: its lowest point raised by the radius.
Eigen::Vector3d wheelCentre(const ModuleSpec& spec, int contact) {
  return spec.wheels.contacts[static_cast<size_t>(contact)].point + Eigen::Vector3d(0, 0, spec.wheels.radius);
}

/// Mass, COM and inertia about the COM of frame `f` without the driven wheels that hang from it (so that the
/// module's total mass, COM and inertia stay the module file's).
void frameWithoutWheels(const ModuleSpec& spec, const ModelParams& p, int f, double& mass, Eigen::Vector3d& com,
                        Eigen::Matrix3d& inertia) {
  const FrameSpec& fs = spec.frames[static_cast<size_t>(f)];
  mass = fs.mass;
  com = fs.com;
  inertia = fs.inertia;
  if (f != spec.wheels.frame || p.driven.empty()) return;
  Eigen::Matrix3d J = fs.inertia + steiner(fs.mass, fs.com);  // about the frame origin
  Eigen::Vector3d first = fs.mass * fs.com;
  const double r = spec.wheels.radius, mw = p.wheel_mass;
  const Eigen::Matrix3d Iw = Eigen::Vector3d(mw * r * r / 2, mw * (3 * r * r + kWheelWidth * kWheelWidth) / 12,
                                             mw * (3 * r * r + kWheelWidth * kWheelWidth) / 12)
                                 .asDiagonal();
  for (int k : p.driven) {
    const Eigen::Vector3d c = wheelCentre(spec, k);
    J -= Iw + steiner(mw, c);
    first -= mw * c;
    mass -= mw;
  }
  com = first / mass;
  inertia = J - steiner(mass, com);
}

struct Names {
  std::set<std::string> used;
  std::string add(const std::string& name) {
    if (!used.insert(name).second)
      throw InputError(
          "the mujoco physics names its bodies and joints after the module ids, and two ids give the "
          "same name '" +
          messageValue(name) + "'; rename a module");
    return name;
  }
};

std::string wheelName(const std::string& id, const ModuleSpec& spec, int contact) {
  return id + "." + spec.wheels.contacts[static_cast<size_t>(contact)].name;
}

std::string geomClass(int contype, int conaffinity, int group) {
  return "contype=\"" + std::to_string(contype) + "\" conaffinity=\"" + std::to_string(conaffinity) + "\" group=\"" +
         std::to_string(group) + "\"";
}

void checkWorld(const planner::WorldState& world, const MujocoPhysicsOptions& options) {
  if (!world.spec) throw std::invalid_argument("makeMujocoPhysics: the world has no module spec");
  if (!(options.timestep > 0) || !std::isfinite(options.timestep))
    throw std::invalid_argument("makeMujocoPhysics: timestep must be a positive number of seconds, got " +
                                formatNumber(options.timestep));
  if (world.size() > options.max_modules)
    throw InputError("the mujoco physics simulates at most " + std::to_string(options.max_modules) +
                     " modules, the world has " + std::to_string(world.size()) + " (use --physics planar)");
  if (world.spec->wheels.radius <= 0)
    throw InputError(world.spec->source, 0, "the mujoco physics needs wheels (wheels.radius > 0)");
}

/// MuJoCo 2.2 allocates its contact and constraint buffers once, the constraint matrix as njmax x njmax, so
/// they are sized from the module count rather than left to its defaults (too small for a few modules, and
/// its automatic stack is some njmax^2 numbers): 24 contacts per module (an upright module at rest has 6, one
/// lying on the floor about 12, and neighbours add box-box contacts) and 4 rows per contact (a pyramidal
/// friction cone of condim 3), 6 per weld, 2 per joint limit. Overflowing them is an error of step().
struct MemorySize {
  int nconmax = 0, njmax = 0, nv = 0;
  long nstack = 0;
};
MemorySize memorySize(const ModuleSpec& spec, int modules, int welds) {
  MemorySize s;
  s.nconmax = 16 + 24 * modules;
  s.njmax = 32 + 4 * s.nconmax + 6 * welds + 2 * modules;
  s.nv = modules * (6 + 1 + static_cast<int>(std::count_if(spec.wheels.contacts.begin(), spec.wheels.contacts.end(),
                                                            [](const WheelContact& c) { return c.driven; })));
  // The solver's scratch (Newton: a dense nv x nv Hessian and its factor, a few vectors per row), with room.
  s.nstack = 500000 + 50L * s.njmax + 20L * s.nv * s.nv;
  return s;
}

std::string buildMjcf(const planner::WorldState& world, const MujocoPhysicsOptions& options,
                      const std::vector<Connection>& docks) {
  const ModuleSpec& spec = *world.spec;
  const ModelParams p = modelParams(spec);
  const WheelSpec& wheels = spec.wheels;
  const double shrink = boxShrink(spec);
  const int n = world.size();
  const MemorySize size = memorySize(spec, n, static_cast<int>(docks.size()));
  Names names;
  std::ostringstream os;
  os << "<!-- Generated by m2r's mujoco physics (swarm/src/mujoco_physics.cpp): " << n
     << " modules, frame 0 of each the body <id>.a, the hinge <id> its motor angle alpha [rad]. -->\n"
     << "<mujoco model=\"m2r-swarm\">\n"
     << "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
     << "  <option timestep=\"" << num(options.timestep) << "\" gravity=\"0 0 " << num(-kGravity)
     << "\" integrator=\"Euler\"/>\n"
     << "  <size nconmax=\"" << size.nconmax << "\" njmax=\"" << size.njmax << "\" nstack=\"" << size.nstack
     << "\"/>\n"
     << "  <worldbody>\n";
  const double hx = world.floor.size_x / 2, hy = world.floor.size_y / 2;
  os << "    <geom name=\"floor\" type=\"plane\" size=\"" << num(hx + kWallThickness) << " " << num(hy + kWallThickness)
     << " 0.1\" rgba=\"0.9 0.9 0.9 1\" " << geomClass(1, 6, kRayGroupFloor) << "/>\n";
  names.add("floor");
  // The floor's edges: four walls just outside the rectangle, overlapping at the corners.
  const double t = kWallThickness;
  const struct {
    const char* name;
    Eigen::Vector3d centre, half;
  } walls[] = {
      {"wall_+x", {hx + t / 2, 0, kWallHeight / 2}, {t / 2, hy + t, kWallHeight / 2}},
      {"wall_-x", {-hx - t / 2, 0, kWallHeight / 2}, {t / 2, hy + t, kWallHeight / 2}},
      {"wall_+y", {0, hy + t / 2, kWallHeight / 2}, {hx + t, t / 2, kWallHeight / 2}},
      {"wall_-y", {0, -hy - t / 2, kWallHeight / 2}, {hx + t, t / 2, kWallHeight / 2}},
  };
  for (const auto& w : walls) {
    os << "    <geom name=\"" << names.add(w.name) << "\" type=\"box\" size=\"" << vec(w.half) << "\" pos=\""
       << vec(w.centre) << "\" rgba=\"0.6 0.6 0.6 0.3\" " << geomClass(1, 2, kRayGroupStatic) << "/>\n";
  }
  for (size_t i = 0; i < world.obstacles.size(); ++i) {
    const planner::Obstacle& o = world.obstacles[i];
    os << "    <!-- obstacle " << xmlCommentText(o.name) << " -->\n"
       << "    <geom name=\"" << names.add("obstacle:" + std::to_string(i)) << "\" type=\"box\" size=\""
       << vec(o.size / 2) << "\" pos=\"" << vec(o.center) << "\" quat=\""
       << detail::xmlQuat(Eigen::AngleAxisd(o.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix())
       << "\" rgba=\"0.5 0.5 0.5 1\" " << geomClass(1, 2, kRayGroupStatic) << "/>\n";
  }
  const JointSpec& joint = spec.joint;
  const std::string box_class = geomClass(2, 2, kRayGroupBoxes);
  const std::string wheel_class = geomClass(4, 0, kRayGroupWheels);
  for (int k = 0; k < n; ++k) {
    const planner::WorldModule& wm = world.modules[static_cast<size_t>(k)];
    const std::string& id = wm.id;
    // One frame's inertial, boxes and (if it carries them) wheels and casters, at `pad`.
    auto frame = [&](int f, const std::string& pad) {
      double mass = 0;
      Eigen::Vector3d com;
      Eigen::Matrix3d inertia;
      frameWithoutWheels(spec, p, f, mass, com, inertia);
      os << pad << "<inertial pos=\"" << vec(com) << "\" mass=\"" << num(mass) << "\" fullinertia=\""
         << fullInertia(inertia) << "\"/>\n";
      const FrameSpec& fs = spec.frames[static_cast<size_t>(f)];
      for (const Box& box : fs.boxes) {
        const Eigen::Vector3d half = (box.size / 2).array() - shrink;
        os << pad << "<geom name=\"" << xmlEscape(names.add(id + "." + fs.name + "." + box.name))
           << "\" type=\"box\" size=\"" << vec(half.cwiseMax(1e-6)) << "\" pos=\"" << vec(box.center) << "\" rgba=\""
           << detail::frameColor({k, f}) << "\" mass=\"0\" friction=\"" << num(spec.frame_friction)
           << " 0.005 0.0001\" priority=\"1\" margin=\"" << num(shrink) << "\" " << box_class << "/>\n";
      }
      if (f != wheels.frame) return;
      for (int c : p.casters) {
        const Eigen::Vector3d centre =
            wheels.contacts[static_cast<size_t>(c)].point + Eigen::Vector3d(0, 0, kCasterRadius);
        os << pad << "<geom name=\"" << xmlEscape(names.add(wheelName(id, spec, c))) << "\" type=\"sphere\" size=\""
           << num(kCasterRadius) << "\" pos=\"" << vec(centre)
           << "\" rgba=\"0.2 0.2 0.2 1\" mass=\"0\" condim=\"1\" friction=\"0 0 0\" priority=\"1\" " << wheel_class
           << "/>\n";
      }
      const double r = wheels.radius, mw = p.wheel_mass, h = kWheelWidth / 2;
      for (int c : p.driven) {
        const std::string name = xmlEscape(names.add(wheelName(id, spec, c)));
        os << pad << "<body name=\"" << name << "\" pos=\"" << vec(wheelCentre(spec, c))
           << "\">\n"
           // Axis -x: a positive wheel speed rolls the module forward (+y).
           << pad << "  <joint name=\"" << name << "\" type=\"hinge\" axis=\"-1 0 0\" armature=\""
           << num(kWheelArmature) << "\"/>\n"
           << pad << "  <inertial pos=\"0 0 0\" mass=\"" << num(mw) << "\" diaginertia=\"" << num(mw * r * r / 2) << " "
           << num(mw * (3 * r * r + 4 * h * h) / 12) << " " << num(mw * (3 * r * r + 4 * h * h) / 12) << "\"/>\n"
           << pad << "  <geom name=\"" << xmlEscape(names.add(wheelName(id, spec, c) + ".tyre"))
           << "\" type=\"cylinder\" size=\"" << num(r) << "\" fromto=\"" << num(-h) << " 0 0 " << num(h)
           << " 0 0\" rgba=\"0.1 0.1 0.1 1\" mass=\"0\" friction=\"" << num(wheels.friction)
           << " 0.005 0.0001\" priority=\"1\" " << wheel_class << "/>\n"
           << pad << "</body>\n";
      }
    };
    os << "    <body name=\"" << xmlEscape(names.add(id + ".a")) << "\" pos=\"" << vec(wm.T_world_module.translation())
       << "\" quat=\"" << detail::xmlQuat(wm.T_world_module.linear()) << "\">\n"
       << "      <freejoint name=\"" << xmlEscape(names.add(id + ".free")) << "\"/>\n";
    frame(0, "      ");
    os << "      <body name=\"" << xmlEscape(names.add(id + ".b")) << "\" pos=\"0 0 0\">\n"
       << "        <joint name=\"" << xmlEscape(names.add(id)) << "\" type=\"hinge\" pos=\"" << vec(joint.point)
       << "\" axis=\"" << vec(joint.axis) << "\" range=\"" << num(joint.lower) << " " << num(joint.upper)
       << "\" limited=\"true\" armature=\"" << num(kMotorArmature) << "\"/>\n";
    frame(1, "        ");
    os << "      </body>\n"
       << "    </body>\n";
  }
  os << "  </worldbody>\n";
  if (!docks.empty()) {
    // One weld per dock: body2 (the passive face's frame) held at the docked pose in body1 (the active
    // module's frame 0), relpose = T_activeUFrame_passiveUFrame (topology/docking.hpp).
    os << "  <equality>\n";
    const int active_face = spec.activeFace();
    for (size_t i = 0; i < docks.size(); ++i) {
      const Connection& c = docks[i];
      const Eigen::Isometry3d T = T_activeUFrame_passiveUFrame(spec, c.face, c.orientation);
      const int fa = spec.face(active_face).frame, fp = spec.face(c.face).frame;
      const bool active = i < world.connections.size();
      os << "    <!-- " << xmlCommentText(describeDock(world, c)) << " -->\n"
         << "    <weld name=\"dock:" << i << "\" body1=\""
         << xmlEscape(world.modules[static_cast<size_t>(c.active)].id + (fa == 0 ? ".a" : ".b")) << "\" body2=\""
         << xmlEscape(world.modules[static_cast<size_t>(c.passive)].id + (fp == 0 ? ".a" : ".b")) << "\" relpose=\""
         << vec(T.translation()) << " " << detail::xmlQuat(T.linear()) << "\" solref=\"" << kMjcfWeldSolref
         << "\" solimp=\"" << kMjcfWeldSolimp << "\" active=\"" << (active ? "true" : "false") << "\"/>\n";
    }
    os << "  </equality>\n";
  }
  os << "  <actuator>\n";
  for (int k = 0; k < n; ++k) {
    const std::string id = xmlEscape(world.modules[static_cast<size_t>(k)].id);
    // A position servo with velocity feed-forward (ctrl = setpoint + kv/kp * setpoint rate):
    // force = kp (setpoint - alpha) + kv (setpoint rate - alpha rate), clamped to the rating.
    os << "    <general name=\"" << id << ".motor\" joint=\"" << id << "\" gainprm=\"" << num(p.motor_kp)
       << "\" biastype=\"affine\" biasprm=\"0 " << num(-p.motor_kp) << " " << num(-p.motor_kv) << "\" forcerange=\""
       << num(-joint.effort) << " " << num(joint.effort) << "\"/>\n";
    for (int c : p.driven) {
      const std::string w = xmlEscape(wheelName(world.modules[static_cast<size_t>(k)].id, spec, c));
      os << "    <velocity name=\"" << w << ".motor\" joint=\"" << w << "\" kv=\"" << num(kWheelKv)
         << "\" forcerange=\"" << num(-p.wheel_force) << " " << num(p.wheel_force) << "\"/>\n";
    }
  }
  os << "  </actuator>\n</mujoco>\n";
  return os.str();
}

/// Compiles MJCF text through MuJoCo's virtual file system.
mjModel* compile(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* file = "m2r_swarm_world.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("mujoco physics: cannot make MuJoCo's in-memory file");
  const int i = mj_findFileVFS(vfs.get(), file);
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(file, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!m) throw std::runtime_error(std::string("mujoco physics: MuJoCo rejected the model: ") + error);
  return m;
}

class MujocoPhysics final : public Physics {
 public:
  MujocoPhysics(const planner::WorldState& world, const MujocoPhysicsOptions& options)
      : world_(world), docks_(declaredDocks(world, options)), params_(modelParams(*world.spec)) {
    m_ = compile(buildMjcf(world, options, docks_));
    d_ = mj_makeData(m_);
    const ModuleSpec& spec = *world.spec;
    const int n = world.size();
    body_module_.assign(static_cast<size_t>(m_->nbody), -1);
    modules_.resize(static_cast<size_t>(n));
    for (int k = 0; k < n; ++k) {
      Module& md = modules_[static_cast<size_t>(k)];
      const std::string& id = world.modules[static_cast<size_t>(k)].id;
      md.body[0] = lookup(mjOBJ_BODY, id + ".a");
      md.body[1] = lookup(mjOBJ_BODY, id + ".b");
      const int hinge = lookup(mjOBJ_JOINT, id);
      md.qadr = m_->jnt_qposadr[hinge];
      md.dadr = m_->jnt_dofadr[hinge];
      md.motor = lookup(mjOBJ_ACTUATOR, id + ".motor");
      for (int c : params_.driven) {
        const std::string w = wheelName(id, spec, c);
        md.wheel_act.push_back(lookup(mjOBJ_ACTUATOR, w + ".motor"));
        body_module_[static_cast<size_t>(lookup(mjOBJ_BODY, w))] = k;
      }
      body_module_[static_cast<size_t>(md.body[0])] = k;
      body_module_[static_cast<size_t>(md.body[1])] = k;
      const double alpha = world.modules[static_cast<size_t>(k)].alpha;
      d_->qpos[md.qadr] = alpha;
      md.target = md.setpoint = alpha;
      d_->ctrl[md.motor] = alpha;
      // The driven wheels in contact order: the one on the module's left (-x) first.
      if (params_.driven.size() == 2 && spec.wheels.contacts[static_cast<size_t>(params_.driven[0])].point.x() >
                                            spec.wheels.contacts[static_cast<size_t>(params_.driven[1])].point.x())
        std::swap(md.wheel_act[0], md.wheel_act[1]);
    }
    geom_obstacle_.assign(static_cast<size_t>(m_->ngeom), -1);
    for (size_t i = 0; i < world.obstacles.size(); ++i)
      geom_obstacle_[static_cast<size_t>(lookup(mjOBJ_GEOM, "obstacle:" + std::to_string(i)))] = static_cast<int>(i);
    timestep_ = m_->opt.timestep;
    geom_box_.assign(static_cast<size_t>(m_->ngeom), 0);
    for (int g = 0; g < m_->ngeom; ++g) geom_box_[static_cast<size_t>(g)] = m_->geom_group[g] == kRayGroupBoxes;
    refreshDocked();
    mj_step1(m_, d_);
  }
  ~MujocoPhysics() override {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  MujocoPhysics(const MujocoPhysics&) = delete;
  MujocoPhysics& operator=(const MujocoPhysics&) = delete;

  const char* name() const override { return "mujoco"; }
  int moduleCount() const override { return world_.size(); }

  void setWheels(int module, const WheelCommand& command) override {
    Module& md = at(module);
    if (!std::isfinite(command.left) || !std::isfinite(command.right))
      throw std::invalid_argument("mujoco physics: wheel speeds of module " + std::to_string(module) + " are " +
                                  formatNumber(command.left) + ", " + formatNumber(command.right));
    if (md.dead) return;
    const double v = world_.spec->wheels.max_speed;
    md.command[0] = std::clamp(command.left, -v, v);
    md.command[1] = std::clamp(command.right, -v, v);
  }

  void setJointTarget(int module, double alpha) override {
    Module& md = at(module);
    const JointSpec& j = world_.spec->joint;
    if (!std::isfinite(alpha))
      throw std::invalid_argument("mujoco physics: joint target of module " + std::to_string(module) + " is " +
                                  formatNumber(alpha));
    const double target = std::clamp(alpha, j.lower, j.upper);
    if (md.dead) return;
    if (md.stalled && target == md.target) return;  // a stalled motor stays stalled on the same target
    if (md.stalled) {
      md.stalled = false;
      md.setpoint = d_->qpos[md.qadr];
      md.saturated_for = 0;
    }
    md.target = target;
  }

  void lock(const Connection& c) override {
    int found = -1;
    for (size_t i = 0; i < docks_.size(); ++i) {
      const Connection& d = docks_[i];
      if (d.active == c.active && d.passive == c.passive && d.face == c.face && d.orientation == c.orientation)
        found = static_cast<int>(i);
    }
    if (found < 0)
      throw std::logic_error("mujoco physics: lock of " + describeDock(world_, c) +
                             ", a dock the model does not declare (MujocoPhysicsOptions::candidate_docks)");
    if (m_->eq_active[found]) return;
    for (size_t i = 0; i < docks_.size(); ++i) {
      if (!m_->eq_active[i]) continue;
      const Connection& d = docks_[i];
      if (d.active == c.active)
        throw std::logic_error("mujoco physics: lock of " + describeDock(world_, c) + ": C0 is already docked (" +
                               describeDock(world_, d) + ")");
      if (d.passive == c.passive && d.face == c.face)
        throw std::logic_error("mujoco physics: lock of " + describeDock(world_, c) + ": the face is taken (" +
                               describeDock(world_, d) + ")");
    }
    m_->eq_active[found] = 1;
    refreshDocked();
  }

  void release(int active) override {
    at(active);
    for (size_t i = 0; i < docks_.size(); ++i)
      if (docks_[i].active == active) m_->eq_active[i] = 0;
    refreshDocked();
  }

  void kill(int module) override {
    // Its controls go to zero for good: the wheel servos hold zero speed (the geared drive is not back-driven)
    // and the joint servo holds the angle it has, taking no new target.
    Module& md = at(module);
    md.dead = true;
    md.stalled = false;
    md.command[0] = md.command[1] = md.rim[0] = md.rim[1] = 0;
    for (int a : md.wheel_act) d_->ctrl[a] = 0;
    md.target = md.setpoint = d_->qpos[md.qadr];
    md.setpoint_rate = 0;
    d_->ctrl[md.motor] = md.setpoint;
  }

  void step(double dt) override {
    if (!(dt > 0) || !std::isfinite(dt))
      throw std::invalid_argument("mujoco physics: step of " + formatNumber(dt) + " s (expected > 0)");
    // n equal MuJoCo steps of at most the timestep that make dt exactly.
    const double steps = std::ceil(dt / timestep_ - 1e-9);
    if (!(steps < 1e9))
      throw std::invalid_argument("mujoco physics: step of " + formatNumber(dt) + " s is more than 1e9 timesteps");
    const long n = std::max(1L, static_cast<long>(steps));
    double h = dt / static_cast<double>(n);
    if (std::abs(h - timestep_) <= 1e-12 * timestep_) h = timestep_;
    if (h != m_->opt.timestep) {
      // The constraints' reference (MuJoCo's solref safety clamp) depends on the timestep: recompute them.
      m_->opt.timestep = h;
      mj_step1(m_, d_);
    }
    for (long s = 0; s < n; ++s) {
      control(h);
      mj_step2(m_, d_);
      mj_step1(m_, d_);
      for (int w : {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC, mjWARN_CONTACTFULL, mjWARN_CNSTRFULL})
        if (d_->warning[w].number > 0)
          throw std::runtime_error("mujoco physics: MuJoCo warning " + std::to_string(w) +
                                   " at t = " + formatNumber(d_->time) + " s (the simulation diverged or overflowed)");
      watchMotors(h);
    }
    time_ += dt;
    d_->time = time_;
  }

  double time() const override { return time_; }

  Eigen::Isometry3d T_world_module(int module) const override { return bodyPose(at(module).body[0]); }
  double alpha(int module) const override { return d_->qpos[at(module).qadr]; }

  MotorState motorState(int module) const override {
    const Module& md = at(module);
    if (md.stalled) return MotorState::Stalled;
    if (md.dead) return MotorState::Idle;
    if (md.setpoint == md.target && std::abs(d_->qvel[md.dadr]) < kSettled &&
        std::abs(d_->qpos[md.qadr] - md.target) <= kMotorLagAtRating)
      return MotorState::Idle;
    return MotorState::Moving;
  }

  double speed(int module) const override {
    mjtNum v[6];
    mj_objectVelocity(m_, d_, mjOBJ_XBODY, at(module).body[0], v, 0);
    return std::hypot(v[3], v[4]);
  }

  std::vector<Connection> connections() const override {
    std::vector<Connection> out;
    for (size_t i = 0; i < docks_.size(); ++i)
      if (m_->eq_active[i]) out.push_back(docks_[i]);
    return out;
  }

  planner::WorldState worldState() const override {
    planner::WorldState w = world_;
    for (int k = 0; k < world_.size(); ++k) {
      w.modules[static_cast<size_t>(k)].T_world_module = T_world_module(k);
      w.modules[static_cast<size_t>(k)].alpha = alpha(k);
    }
    w.connections = connections();
    return w;
  }

  RayHit rayCast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range,
                 int ignore) const override {
    RayHit hit;
    hit.distance = max_range;
    if (!(max_range > 0) || !origin.allFinite() || !direction.allFinite() || !(direction.norm() >= 1e-12)) return hit;
    // The floor plane ends the ray: nothing lies below it.
    double reach = max_range;
    if (direction.z() < 0) reach = std::min(reach, origin.z() / -direction.z());
    double best = std::numeric_limits<double>::infinity();
    int best_geom = -1;
    for (int g = 0; g < m_->ngeom; ++g) {
      const int group = m_->geom_group[g];
      if (group != kRayGroupBoxes && group != kRayGroupWheels && group != kRayGroupStatic) continue;
      const int module = body_module_[static_cast<size_t>(m_->geom_bodyid[g])];
      if (module >= 0 && module == ignore) continue;
      const double d = m_->geom_type[g] == mjGEOM_BOX
                           ? boxDistance(g, origin, direction)
                           : mju_rayGeom(d_->geom_xpos + 3 * g, d_->geom_xmat + 9 * g, m_->geom_size + 3 * g,
                                         origin.data(), direction.data(), m_->geom_type[g]);
      if (d >= 0 && d < best) {
        best = d;
        best_geom = g;
      }
    }
    if (best_geom < 0 || best > reach) return hit;
    hit.hit = true;
    hit.module = body_module_[static_cast<size_t>(m_->geom_bodyid[best_geom])];
    hit.obstacle = geom_obstacle_[static_cast<size_t>(best_geom)];
    hit.distance = best;
    return hit;
  }

  std::vector<int> modulesNear(const Eigen::Vector2d& xy, double radius) const override {
    std::vector<int> out;
    for (int k = 0; k < world_.size(); ++k) {
      const mjtNum* p = d_->xpos + 3 * modules_[static_cast<size_t>(k)].body[0];
      if (std::hypot(p[0] - xy.x(), p[1] - xy.y()) <= radius) out.push_back(k);
    }
    return out;
  }

  bool activeFaceContact(int module, double travel) const override {
    const ModuleSpec& spec = *world_.spec;
    const FaceSpec& c0 = spec.face(spec.activeFace());
    const Eigen::Isometry3d T = bodyPose(at(module).body[static_cast<size_t>(c0.frame)]) * c0.T_frame_face;
    const Eigen::Vector3d normal = T.linear().col(2);
    // A fan of five rays over the face: its centre and four points a bit inside its edges, each cast from
    // behind the face (past the collision margin, as the planar physics does): pressed against a body, the
    // face itself lies inside it (MuJoCo's contacts are soft, and the model's boxes are shrunk).
    const double s = 0.3 * spec.edge;
    const double back = spec.collision_margin + kSwitchBack;
    const double offsets[5][2] = {{0, 0}, {s, 0}, {-s, 0}, {0, s}, {0, -s}};
    for (const auto& o : offsets) {
      const Eigen::Vector3d origin = T * Eigen::Vector3d(o[0], o[1], 0) - back * normal;
      const RayHit h = rayCast(origin, normal, back + travel, module);
      if (h.hit) return true;
    }
    return false;
  }

 private:
  struct Module {
    int body[2] = {-1, -1};
    int qadr = -1, dadr = -1;
    int motor = -1;
    std::vector<int> wheel_act;  ///< left, right
    double command[2] = {0, 0};  ///< rim speed targets, m/s
    double rim[2] = {0, 0};      ///< ramped rim speed set on the servos, m/s
    double target = 0;           ///< motor angle target, rad
    double setpoint = 0;         ///< the servo's setpoint, moving towards target at joint.velocity
    double setpoint_rate = 0;    ///< rad/s
    double saturated_for = 0;    ///< s
    bool stalled = false;
    bool dead = false;
    bool docked = false;
  };

  int lookup(mjtObj type, const std::string& name) const {
    const int id = mj_name2id(m_, type, name.c_str());
    if (id < 0) throw std::logic_error("mujoco physics: the compiled model has no '" + name + "'");
    return id;
  }
  Module& at(int module) {
    if (module < 0 || module >= world_.size())
      throw std::out_of_range("mujoco physics: no module " + std::to_string(module));
    return modules_[static_cast<size_t>(module)];
  }
  const Module& at(int module) const { return const_cast<MujocoPhysics*>(this)->at(module); }

  Eigen::Isometry3d bodyPose(int body) const {
    const mjtNum* q = d_->xquat + 4 * body;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(d_->xpos[3 * body], d_->xpos[3 * body + 1], d_->xpos[3 * body + 2]);
    return T;
  }

  void refreshDocked() {
    for (Module& md : modules_) md.docked = false;
    for (size_t i = 0; i < docks_.size(); ++i) {
      if (!m_->eq_active[i]) continue;
      modules_[static_cast<size_t>(docks_[i].active)].docked = true;
      modules_[static_cast<size_t>(docks_[i].passive)].docked = true;
    }
  }

  /// Sets the servos for the next MuJoCo step of dt.
  void control(double dt) {
    const WheelSpec& wheels = world_.spec->wheels;
    const double dv = wheels.max_acceleration * dt;
    const double velocity = world_.spec->joint.velocity;
    for (Module& md : modules_) {
      if (md.dead) continue;
      const bool drives = !md.docked && d_->xmat[9 * md.body[wheels.frame] + 8] >= kUprightCos;
      for (size_t w = 0; w < md.wheel_act.size() && w < 2; ++w) {
        const double want = drives ? md.command[w] : 0.0;
        md.rim[w] += std::clamp(want - md.rim[w], -dv, dv);
        d_->ctrl[md.wheel_act[w]] = md.rim[w] / wheels.radius;
      }
      if (!md.stalled) {
        // Trapezoidal profile: up to joint.velocity, accelerating and braking at kMotorRampTime per velocity.
        const double accel = velocity / kMotorRampTime;
        const double e = md.target - md.setpoint;
        const double want = std::copysign(std::min(velocity, std::sqrt(2 * accel * std::abs(e))), e);
        const double rate = md.setpoint_rate + std::clamp(want - md.setpoint_rate, -accel * dt, accel * dt);
        if (std::abs(e) <= std::abs(rate) * dt || std::abs(e) < 1e-12) {
          md.setpoint = md.target;
          md.setpoint_rate = 0;
        } else {
          md.setpoint += rate * dt;
          md.setpoint_rate = rate;
        }
      } else {
        md.setpoint_rate = 0;
      }
      d_->ctrl[md.motor] = md.setpoint + params_.motor_kv / params_.motor_kp * md.setpoint_rate;
    }
  }

  /// A motor whose servo force has stayed beyond its rating for kStallTime stalls: it holds where it is.
  void watchMotors(double dt) {
    const double effort = world_.spec->joint.effort;
    for (Module& md : modules_) {
      if (md.dead || md.stalled) continue;
      const double q = d_->qpos[md.qadr], qd = d_->qvel[md.dadr];
      const double force = params_.motor_kp * (md.setpoint - q) + params_.motor_kv * (md.setpoint_rate - qd);
      md.saturated_for = std::abs(force) > effort ? md.saturated_for + dt : 0.0;
      if (md.saturated_for >= kStallTime - 1e-12) {
        md.stalled = true;
        md.setpoint = q;
        md.setpoint_rate = 0;
      }
    }
  }

  /// Distance along the ray to a box geom, a module's as the module file gives it (the model's is shrunk,
  /// boxShrink): 0 from inside it, -1 when the ray misses it.
  double boxDistance(int geom, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
    const double grow = geom_box_[static_cast<size_t>(geom)] ? boxShrink(*world_.spec) : 0.0;
    mjtNum size[3];
    for (int i = 0; i < 3; ++i) size[i] = m_->geom_size[3 * geom + i] + grow;
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d_->geom_xmat + 9 * geom);
    const Eigen::Map<const Eigen::Vector3d> c(d_->geom_xpos + 3 * geom);
    const Eigen::Vector3d local = R.transpose() * (origin - c);
    if ((local.array().abs() <= Eigen::Array3d(size[0], size[1], size[2])).all()) return 0;
    return mju_rayGeom(d_->geom_xpos + 3 * geom, d_->geom_xmat + 9 * geom, size, origin.data(), direction.data(),
                       mjGEOM_BOX);
  }

  planner::WorldState world_;
  std::vector<Connection> docks_;
  ModelParams params_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::vector<Module> modules_;
  std::vector<int> body_module_;    ///< module of each MuJoCo body, -1 for the world
  std::vector<int> geom_obstacle_;  ///< obstacle index of each geom, -1 otherwise
  std::vector<char> geom_box_;      ///< a module's (shrunk) box
  double timestep_ = 0;  ///< s, options.timestep
  double time_ = 0;      ///< s, the sum of the step() calls' dt
};

}  // namespace

std::string worldToMjcf(const planner::WorldState& world, const MujocoPhysicsOptions& options) {
  checkWorld(world, options);
  return buildMjcf(world, options, declaredDocks(world, options));
}

std::unique_ptr<Physics> makeMujocoPhysics(const planner::WorldState& world, const MujocoPhysicsOptions& options) {
  checkWorld(world, options);
  return std::make_unique<MujocoPhysics>(world, options);
}

}  // namespace m2r::swarm
