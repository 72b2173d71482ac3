#pragma once
// A module type as data: frames, joint, faces, wheels (docs/module-model.md).
//
// Every module has two rigid frames joined by one revolute joint. Frame 0 ("a", U_a for M²rBot) is the
// module frame; frame 1 ("b", U_b) turns relative to it by the motor angle alpha about the joint axis.
// At alpha = 0 both frames coincide with the module frame. Nothing in the algorithms depends on M²rBot:
// another module type is another file.
#include <array>
#include <string>
#include <vector>

#include "m2r/topology/se3.hpp"

namespace m2r {

/// A box of collision geometry, in its frame's coordinates.
struct Box {
  std::string name;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< m, in the frame
  Eigen::Vector3d size = Eigen::Vector3d::Zero();    ///< full edge lengths along the frame axes, m
};

/// One rigid frame of a module (U_a or U_b).
struct FrameSpec {
  std::string name;                                   ///< "a" or "b" in the shipped file
  double mass = 0;                                    ///< kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< centre of mass in the frame, m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the COM, frame axes, kg m^2
  std::vector<Box> boxes;                             ///< collision and visual geometry
};

/// The revolute joint: frame 1 relative to frame 0 is expRevolute(axis, point, alpha).
struct JointSpec {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();    ///< unit vector in the module frame
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< a point on the axis, m
  double lower = 0, upper = 0;                        ///< rad
  double effort = 0;                                  ///< motor rating, N m
  double velocity = 0;                                ///< speed limit, rad/s
  /// Twist [v; w] of the joint in the module frame (= in either frame, the axis is fixed by the motion).
  Vector6d twist() const {
    Vector6d s;
    s << -axis.cross(point), axis;
    return s;
  }
};

enum class FaceRole { Active, Passive };

/// A connection face. Its frame F has its origin at the face centre, z along the outward normal and x along
/// the face's key direction (the direction that orientation N = 0 aligns with the mating face's x).
struct FaceSpec {
  std::string name;          ///< "C0".."C3"
  int frame = 0;             ///< index of the frame the face sits on (0 = a, 1 = b)
  FaceRole role = FaceRole::Passive;
  Eigen::Isometry3d T_frame_face = Eigen::Isometry3d::Identity();
  std::vector<int> orientations;  ///< allowed N for a passive face
};

/// Where one wheel touches the floor (docs/module-model.md, "Floor contact").
struct WheelContact {
  std::string name;
  bool driven = false;                               ///< a driven wheel (true) or a passive caster
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< lowest point of the wheel, in the wheels' frame, m
};

/// Wheels of a mobile module (a differential drive on one frame).
struct WheelSpec {
  int frame = 0;
  double radius = 0;     ///< m
  double track = 0;      ///< distance between the driven wheels, m
  double max_speed = 0;  ///< m/s at the wheel rim
  /// Floor contact points of the wheels, in frame `frame` (`wheels.contacts`; default: see the docs).
  std::vector<WheelContact> contacts;
  double friction = 0.8;  ///< Coulomb coefficient wheel/floor (`wheels.friction`), dimensionless
  /// Rim acceleration limit of the driven wheels, m/s^2 (`wheels.max_acceleration`; the swarm simulator's
  /// wheel motors). Default 0.5.
  double max_acceleration = 0.5;
};

/// The sensors of a module (`sensors` in the module file; docs/module-model.md, "Sensors"): the ultrasonic
/// range finder and the infrared receiver sit on C0 and look along its outward normal; every passive face
/// carries an infrared emitter; the micro-switch on C0 closes on contact. Poses are C0's (active face) and
/// each passive face's frame; angles are half-angles of the cones about the face normal.
struct UltrasonicSpec {
  double half_angle = 0.2618;   ///< rad (15 deg): cone half-angle about C0's normal
  double min_range = 0.02;      ///< m: closer echoes read as min_range
  double max_range = 2.0;       ///< m: no echo reads as max_range
  int rays = 5;                 ///< ray casts spread evenly across the cone (odd: one on the axis)
  double noise = 0.003;         ///< m: standard deviation of the Gaussian range noise
  double rate = 20;             ///< Hz: readings per second
};
struct InfraredSpec {
  double receiver_half_angle = 0.5236;  ///< rad (30 deg): receiver cone about C0's normal
  double emitter_half_angle = 1.0472;   ///< rad (60 deg): each emitter's cone about its face normal
  double max_range = 1.0;               ///< m: beyond it nothing is received
  double bearing_noise = 0.01;          ///< rad: standard deviation of the bearing noise
  double intensity_noise = 0.02;        ///< relative standard deviation of the intensity
  double rate = 20;                     ///< Hz
};
struct MicroSwitchSpec {
  double travel = 0.002;  ///< m: the switch closes when C0 is this close to a surface ahead, faces parallel
};
struct SensorSpec {
  UltrasonicSpec ultrasonic;
  InfraredSpec infrared;
  MicroSwitchSpec micro_switch;
};

/// The docking latch of C0 (`latch` in the module file; docs/module-model.md, "Latch"): the latch motor
/// drives four shafts along a sine-acceleration groove into the partner's pin holes in `lock_time`; the lock
/// holds when, at the end of the stroke, C0's misalignment with the face is within the pin-hole tolerances.
/// The groove's end is a singular point: the lock holds any load without power. Release runs it backwards.
struct LatchSpec {
  double lock_time = 1.0;            ///< s for one stroke (lock or release)
  double lateral_tolerance = 0.004;  ///< m: offset of C0's centre from the face centre, in the face plane
  double angular_tolerance = 0.05;   ///< rad: angle between C0's frame and the ideal docked frame
};

struct ModuleSpec {
  std::string name;
  std::string source;                 ///< file it was read from ("<builtin>" for the shipped default)
  double edge = 0;                    ///< cube edge = lattice pitch l, m
  std::array<FrameSpec, 2> frames;
  JointSpec joint;
  std::vector<FaceSpec> faces;
  /// Rotation per orientation step N, rad, about the active face's outward normal.
  double orientation_step = 0;
  /// Boxes are shrunk by this much on every side for the collision check, so that touching faces
  /// (docked or merely adjacent) are not reported as a collision. m.
  double collision_margin = 0;
  WheelSpec wheels;
  /// Coulomb coefficient frame/floor (`frame_friction`): the collision boxes touching the floor.
  double frame_friction = 0.4;
  SensorSpec sensors;  ///< `sensors` (optional: these defaults)
  LatchSpec latch;     ///< `latch` (optional: these defaults)

  double mass() const { return frames[0].mass + frames[1].mass; }
  /// Index of the face with this name, or -1.
  int faceIndex(const std::string& face_name) const;
  /// Index of the one active face (the loader guarantees exactly one).
  int activeFace() const;
  const FaceSpec& face(int i) const { return faces.at(static_cast<size_t>(i)); }
};

/// Reads a module file (YAML). Throws InputError naming the file, line and value on bad input.
ModuleSpec loadModuleSpec(const std::string& path);
/// The largest mass of one frame a module file may give, kg (docs/module-model.md): far beyond any robot
/// module, small enough that the torques of 15 modules stay finite.
inline constexpr double kMaxFrameMass = 1e6;
/// Parses module YAML text; `source` names it in error messages.
ModuleSpec parseModuleSpec(const std::string& yaml_text, const std::string& source);
/// The M²rBot module shipped in modules/m2rbot.yaml (compiled into the library).
const ModuleSpec& defaultModuleSpec();
/// The text of modules/m2rbot.yaml as compiled in.
const std::string& defaultModuleYaml();

}  // namespace m2r
