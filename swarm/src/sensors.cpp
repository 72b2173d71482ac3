// The sensor models (sensors.hpp; docs/swarm.md, "Sensors"): the ultrasonic range finder, the infrared
// receiver with the passive faces' emitters and the micro-switch, all on C0, computed from the physics'
// queries plus each module's own seeded noise.
#include "m2r/swarm/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "m2r/planner/floor_docking.hpp"
#include "module_frames.hpp"

namespace m2r::swarm {
namespace {

// SplitMix64's output function (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// An emitter counts when its face's normal is horizontal to this (rad) and its centre at the receiver's
// height to kHeightTolerance (m): the beacons of the modules standing, or lying at the same height, on the
// floor. A face turned up or down is not seen in the plane of C0.
constexpr double kHorizontalTolerance = 0.1;
constexpr double kHeightTolerance = 0.01;
// A ray from the receiver to an emitter is blocked by anything it meets more than this short of the emitter.
constexpr double kOcclusionSlack = 0.01;
// Distance at which an emitter seen head-on reads intensity 1, m.
constexpr double kIntensityReference = 0.1;
// The noisy intensity factor (1 + sigma * g) is kept above this, so that an intensity stays > 0.
constexpr double kMinIntensityFactor = 1e-3;

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

void checkNoise(double value, const char* what) {
  if (!std::isfinite(value) || value < 0)
    throw std::invalid_argument(std::string("Sensors: noise ") + what + " must be finite and >= 0, got " +
                                std::to_string(value));
}

}  // namespace

ModuleRng::ModuleRng(std::uint64_t world_seed, int module)
    : engine_(splitMix64(splitMix64(world_seed) ^ static_cast<std::uint64_t>(static_cast<std::int64_t>(module)))) {}

double ModuleRng::uniform() {
  // The top 53 bits of one raw output: every double k / 2^53, k in [0, 2^53), equally likely.
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double ModuleRng::gaussian(double sigma) {
  // Box-Muller on two raw draws (not std::normal_distribution, whose algorithm the standard leaves open):
  // the same numbers on every standard library. Both draws are taken even for sigma = 0, so that the stream
  // a module reads does not depend on the noise levels.
  const double u1 = 1.0 - uniform();  // (0, 1]: log(u1) is finite
  const double u2 = uniform();
  if (sigma == 0) return 0;
  return sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

bool ModuleRng::bernoulli(double p) {
  const double u = uniform();
  return u < p;
}

SensorNoise SensorNoise::fromSpec(const SensorSpec& spec) {
  SensorNoise n;
  n.ultrasonic = spec.ultrasonic.noise;
  n.infrared_bearing = spec.infrared.bearing_noise;
  n.infrared_intensity = spec.infrared.intensity_noise;
  n.dropout = 0;
  return n;
}

Sensors::Sensors(const ModuleSpec& spec, const SensorNoise& noise) : spec_(spec), noise_(noise) {
  if (spec_.activeFace() < 0) throw std::invalid_argument("Sensors: the module spec has no active face");
  checkNoise(noise_.ultrasonic, "ultrasonic");
  checkNoise(noise_.infrared_bearing, "infrared_bearing");
  checkNoise(noise_.infrared_intensity, "infrared_intensity");
  if (!(noise_.dropout >= 0 && noise_.dropout <= 1))
    throw std::invalid_argument("Sensors: dropout must be a probability in [0, 1], got " +
                                std::to_string(noise_.dropout));
}

UltrasonicReading Sensors::ultrasonic(const Physics& physics, int module, ModuleRng& rng) const {
  const UltrasonicSpec& us = spec_.sensors.ultrasonic;
  UltrasonicReading reading;
  const Eigen::Isometry3d T_world_module = physics.T_world_module(module);
  // Tilted (beyond kHorizontalTolerance) or lying, the cone leaves the floor plane the ranges are measured in.
  if (!planner::isUpright(T_world_module, 1 - std::cos(kHorizontalTolerance))) return reading;
  if (rng.bernoulli(noise_.dropout)) return reading;
  const Eigen::Isometry3d T_world_c0 = detail::T_world_face(spec_, T_world_module, physics.alpha(module), spec_.activeFace());
  const Eigen::Vector3d origin = T_world_c0.translation();
  const Eigen::Vector3d normal = T_world_c0.linear().col(2);
  const Eigen::Vector3d up = T_world_module.linear().col(2);
  // `rays` directions spread evenly over [-half_angle, +half_angle] about C0's normal, in the floor plane.
  double nearest = us.max_range;
  bool echo = false;
  for (int k = 0; k < us.rays; ++k) {
    const double offset = us.rays == 1 ? 0.0 : us.half_angle * (2.0 * k / (us.rays - 1) - 1.0);
    const Eigen::Vector3d direction = Eigen::AngleAxisd(offset, up) * normal;
    const RayHit hit = physics.rayCast(origin, direction, us.max_range, module);
    if (hit.hit && hit.distance < nearest) {
      nearest = hit.distance;
      echo = true;
    }
  }
  const double noise = rng.gaussian(noise_.ultrasonic);
  reading.valid = true;
  reading.range = echo ? std::clamp(nearest + noise, us.min_range, us.max_range) : us.max_range;
  return reading;
}

InfraredReading Sensors::infrared(const Physics& physics, int module, ModuleRng& rng) const {
  const InfraredSpec& is = spec_.sensors.infrared;
  InfraredReading reading;
  if (rng.bernoulli(noise_.dropout)) return reading;
  reading.valid = true;
  const Eigen::Isometry3d T_world_module = physics.T_world_module(module);
  const Eigen::Isometry3d T_world_c0 = detail::T_world_face(spec_, T_world_module, physics.alpha(module), spec_.activeFace());
  const Eigen::Vector3d receiver = T_world_c0.translation();
  const Eigen::Vector3d normal = T_world_c0.linear().col(2);
  const Eigen::Vector3d up = T_world_module.linear().col(2);
  const double max_normal_z = std::sin(kHorizontalTolerance);
  // A face centre lies edge/2 from its module's origin (the lattice model, docs/module-model.md): this
  // radius finds every emitter within max_range.
  const double search = is.max_range + spec_.edge;
  for (const int other : physics.modulesNear(receiver.head<2>(), search)) {
    if (other == module) continue;
    const Eigen::Isometry3d T_world_other = physics.T_world_module(other);
    const double alpha_other = physics.alpha(other);
    for (int face = 0; face < static_cast<int>(spec_.faces.size()); ++face) {
      if (spec_.face(face).role != FaceRole::Passive) continue;
      const Eigen::Isometry3d T_world_emitter = detail::T_world_face(spec_, T_world_other, alpha_other, face);
      const Eigen::Vector3d emitter = T_world_emitter.translation();
      const Eigen::Vector3d emitter_normal = T_world_emitter.linear().col(2);
      if (std::abs(emitter_normal.z()) > max_normal_z) continue;
      if (std::abs(emitter.z() - receiver.z()) > kHeightTolerance) continue;
      const Eigen::Vector3d to_emitter = emitter - receiver;
      const double d = to_emitter.norm();
      if (!(d > 0) || d > is.max_range) continue;
      const double receiver_angle = angleBetween(normal, to_emitter);
      if (receiver_angle > is.receiver_half_angle) continue;
      const double emitter_angle = angleBetween(emitter_normal, -to_emitter);
      if (emitter_angle > is.emitter_half_angle) continue;
      const RayHit hit = physics.rayCast(receiver, to_emitter / d, d, module);
      if (hit.hit && hit.distance < d - kOcclusionSlack && hit.module != other) continue;
      InfraredSignal s;
      s.module = other;
      s.face = face;
      // About the module's z: positive when the emitter lies to the left of C0's normal.
      const double bearing = std::atan2(up.dot(normal.cross(to_emitter)), normal.dot(to_emitter));
      s.bearing = bearing + rng.gaussian(noise_.infrared_bearing);
      const double ratio = d / kIntensityReference;
      const double intensity = std::cos(receiver_angle) * std::cos(emitter_angle) / (ratio * ratio);
      const double factor = std::max(1.0 + rng.gaussian(noise_.infrared_intensity), kMinIntensityFactor);
      s.intensity = intensity * factor;
      reading.signals.push_back(s);
    }
  }
  std::sort(reading.signals.begin(), reading.signals.end(), [](const InfraredSignal& a, const InfraredSignal& b) {
    if (a.intensity != b.intensity) return a.intensity > b.intensity;
    if (a.module != b.module) return a.module < b.module;
    return a.face < b.face;
  });
  return reading;
}

bool Sensors::microSwitch(const Physics& physics, int module) const {
  return physics.activeFaceContact(module, spec_.sensors.micro_switch.travel);
}

SensorReadings Sensors::read(const Physics& physics, int module, ModuleRng& rng) const {
  SensorReadings r;
  r.t = physics.time();
  r.ultrasonic = ultrasonic(physics, module, rng);
  r.infrared = infrared(physics, module, rng);
  r.micro_switch = microSwitch(physics, module);
  r.odometry = planner::floorPose(physics.T_world_module(module));  // = Physics::pose2
  return r;
}

}  // namespace m2r::swarm
