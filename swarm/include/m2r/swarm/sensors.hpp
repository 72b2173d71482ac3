#pragma once
// What a module senses (docs/swarm.md, "Sensors"; parameters in the module file, SensorSpec): the
// ultrasonic range finder on C0, the infrared receiver on C0 with the emitters on every passive face, and
// the micro-switch on C0. Each reading is computed from the physics' queries (Physics::rayCast,
// modulesNear, activeFaceContact) plus seeded noise; a module's controller sees only its own readings.
//
// The infrared emitters are modulated with their module's id and face (as docking beacons are), so a
// receiver tells its partner's emitter from the others.
#include <cstdint>
#include <random>
#include <vector>

#include "m2r/swarm/physics.hpp"

namespace m2r::swarm {

/// The random stream of one module: seeded from the world's seed and the module's index (SplitMix64), so a
/// module's noise does not depend on the others, the thread count or the order of evaluation.
class ModuleRng {
 public:
  ModuleRng(std::uint64_t world_seed, int module);
  double gaussian(double sigma);  ///< N(0, sigma^2); 0 when sigma is 0
  double uniform();               ///< [0, 1)
  bool bernoulli(double p);       ///< true with probability p
 private:
  std::mt19937_64 engine_;
};

/// Noise levels and faults of the sensors (the world file's `noise` and `faults.sensor_dropout` over the
/// module file's defaults).
struct SensorNoise {
  double ultrasonic = 0.003;         ///< m
  double infrared_bearing = 0.01;    ///< rad
  double infrared_intensity = 0.02;  ///< relative
  double dropout = 0;                ///< probability that one reading of a sensor is lost
  static SensorNoise fromSpec(const SensorSpec& spec);
};

struct UltrasonicReading {
  bool valid = false;   ///< false: no reading (dropout, or not upright: the sensor points off the floor plane)
  double range = 0;     ///< m, in [min_range, max_range]; max_range when no echo
};

struct InfraredSignal {
  int module = -1;       ///< the emitter's module (its code)
  int face = -1;         ///< and face index
  double bearing = 0;    ///< rad, in C0's frame, about the module's z: positive to the left of C0's normal
  double intensity = 0;  ///< cos(receiver angle) * cos(emitter angle) / (d / 0.1 m)^2, with noise; > 0
};

struct InfraredReading {
  bool valid = false;                  ///< false on dropout
  std::vector<InfraredSignal> signals; ///< every emitter in both cones, in range and not occluded, by intensity
};

struct SensorReadings {
  double t = 0;                  ///< s, when read
  UltrasonicReading ultrasonic;
  InfraredReading infrared;
  bool micro_switch = false;
  Pose2 odometry = Pose2::Zero();  ///< the module's own pose estimate (x, y, module-frame yaw)
};

/// The sensor models of one module type.
class Sensors {
 public:
  Sensors(const ModuleSpec& spec, const SensorNoise& noise);
  UltrasonicReading ultrasonic(const Physics& physics, int module, ModuleRng& rng) const;
  InfraredReading infrared(const Physics& physics, int module, ModuleRng& rng) const;
  bool microSwitch(const Physics& physics, int module) const;
  /// All three plus the odometry (the physics' pose; docs/swarm.md says why it is exact).
  SensorReadings read(const Physics& physics, int module, ModuleRng& rng) const;
  const SensorSpec& spec() const { return spec_.sensors; }

 private:
  ModuleSpec spec_;
  SensorNoise noise_;
};

}  // namespace m2r::swarm
