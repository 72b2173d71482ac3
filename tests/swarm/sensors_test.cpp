// The sensor models (swarm/sensors.hpp) on a test double of the physics (box_world_physics.hpp: modules and
// boxes in the floor plane, analytic ray casts), against plane geometry: ranges to walls, bearings and
// intensities by atan2 and the header's formula, the cones' edges, occlusion, the height test, noise
// statistics and the independence of each module's random stream.
#include "m2r/swarm/sensors.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <thread>

#include "box_world_physics.hpp"
#include "m2r/planner/floor_docking.hpp"

namespace m2r::swarm {
namespace {

using test::BoxWorldPhysics;

std::shared_ptr<const ModuleSpec> specWith(const std::function<void(ModuleSpec&)>& edit = {}) {
  auto spec = std::make_shared<ModuleSpec>(defaultModuleSpec());
  if (edit) edit(*spec);
  return spec;
}

SensorNoise noNoise() {
  SensorNoise n;
  n.ultrasonic = 0;
  n.infrared_bearing = 0;
  n.infrared_intensity = 0;
  n.dropout = 0;
  return n;
}

double wrap(double a) { return std::remainder(a, 2 * M_PI); }

Eigen::Vector3d dir(double angle) { return {std::cos(angle), std::sin(angle), 0}; }

struct Scene {
  std::shared_ptr<const ModuleSpec> spec;
  planner::WorldState world;
  explicit Scene(std::shared_ptr<const ModuleSpec> s) : spec(std::move(s)) { world.spec = spec; }
  int add(const Eigen::Isometry3d& T, double alpha = 0) {
    world.modules.push_back({"m" + std::to_string(world.size()), T, alpha});
    return world.size() - 1;
  }
  int addUpright(double x, double y, double yaw) { return add(planner::uprightPose(*spec, Pose2(x, y, yaw))); }
  void box(const Eigen::Vector3d& center, const Eigen::Vector3d& size, double yaw) {
    planner::Obstacle o;
    o.name = "box" + std::to_string(world.obstacles.size());
    o.center = center;
    o.size = size;
    o.yaw = yaw;
    world.obstacles.push_back(o);
  }
  /// A long thin wall whose near side faces `from` at perpendicular distance `distance`, its normal at world
  /// angle `angle` + pi (the wall lies across the direction `angle` from `from`).
  void wall(const Eigen::Vector3d& from, double angle, double distance) {
    const double thickness = 0.02;
    box(from + (distance + thickness / 2) * dir(angle), {thickness, 6.0, 0.2}, angle);
  }
  /// C0's centre of module m and the world angle of its normal (upright modules).
  Eigen::Vector3d c0(int m) const {
    return world.modules[static_cast<size_t>(m)].T_world_module * spec->face(spec->activeFace()).T_frame_face.translation();
  }
  double c0Angle(int m) const {
    const Eigen::Vector3d n = world.modules[static_cast<size_t>(m)].T_world_module.linear() *
                              spec->face(spec->activeFace()).T_frame_face.linear().col(2);
    return std::atan2(n.y(), n.x());
  }
  /// An upright module whose face C2 has its centre at `e` (at C0's height) with its outward normal at world
  /// angle `normal_angle`: C2 is U_b's -y side at edge/2 from the origin, so the origin lies edge/2 behind e.
  int addEmitter(const Eigen::Vector3d& e, double normal_angle) {
    const Eigen::Vector3d origin = e - spec->edge / 2 * dir(normal_angle);
    // The module's -y axis is (sin yaw, -cos yaw): along the normal for yaw = normal_angle + pi/2.
    Eigen::Isometry3d T = planner::uprightPose(*spec, Pose2(origin.x(), origin.y(), normal_angle + M_PI / 2));
    T.translation().z() += e.z() - T.translation().z();
    return add(T);
  }
  int c2() const { return spec->faceIndex("C2"); }
};

// ---- ModuleRng ----------------------------------------------------------------------------------------

TEST(ModuleRng, StreamsAreReproducibleAndDistinct) {
  ModuleRng a(42, 3), b(42, 3), other_module(42, 4), other_seed(43, 3);
  std::vector<double> va, vb, vm, vs;
  for (int i = 0; i < 64; ++i) {
    va.push_back(a.uniform());
    vb.push_back(b.uniform());
    vm.push_back(other_module.uniform());
    vs.push_back(other_seed.uniform());
  }
  EXPECT_EQ(va, vb);
  EXPECT_NE(va, vm);
  EXPECT_NE(va, vs);
  // Neighbouring modules of neighbouring seeds do not share a stream (SplitMix64 of both, not a sum).
  ModuleRng c(42, 4), d(43, 3);
  EXPECT_NE(c.uniform(), d.uniform());
}

TEST(ModuleRng, UniformGaussianAndBernoulliStatistics) {
  const std::uint64_t seed = 20261224;
  SCOPED_TRACE("seed " + std::to_string(seed));
  ModuleRng rng(seed, 0);
  const int n = 10000;
  double su = 0, sg = 0, sg2 = 0, sg4 = 0;
  int hits = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    const double g = rng.gaussian(2.0);
    sg += g;
    sg2 += g * g;
    sg4 += g * g * g * g;
    hits += rng.bernoulli(0.3);
  }
  EXPECT_NEAR(su / n, 0.5, 3 * std::sqrt(1.0 / 12 / n));
  const double mean = sg / n, var = sg2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 3 * 2.0 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(var), 2.0, 3 * 2.0 / std::sqrt(2.0 * n));
  // A normal's kurtosis is 3 (a uniform's 1.8): Box-Muller, not a rescaled uniform. Its standard error is
  // about sqrt(96 / n).
  EXPECT_NEAR(sg4 / n / (var * var), 3.0, 3 * std::sqrt(96.0 / n));
  EXPECT_NEAR(hits, 0.3 * n, 3 * std::sqrt(n * 0.3 * 0.7));
  for (int i = 0; i < 1000; ++i) {
    EXPECT_EQ(rng.gaussian(0), 0.0);
    EXPECT_FALSE(rng.bernoulli(0));
    EXPECT_TRUE(rng.bernoulli(1));
  }
}

TEST(SensorNoise, FromSpecTakesTheModuleFilesLevels) {
  SensorSpec s;
  s.ultrasonic.noise = 0.125;
  s.infrared.bearing_noise = 0.25;
  s.infrared.intensity_noise = 0.5;
  const SensorNoise n = SensorNoise::fromSpec(s);
  EXPECT_EQ(n.ultrasonic, 0.125);
  EXPECT_EQ(n.infrared_bearing, 0.25);
  EXPECT_EQ(n.infrared_intensity, 0.5);
  EXPECT_EQ(n.dropout, 0.0);
  SensorNoise bad;
  bad.dropout = 1.5;
  EXPECT_THROW(Sensors(defaultModuleSpec(), bad), std::invalid_argument);
  bad = SensorNoise{};
  bad.ultrasonic = -1;
  EXPECT_THROW(Sensors(defaultModuleSpec(), bad), std::invalid_argument);
}

// ---- Ultrasonic ----------------------------------------------------------------------------------------

// A wall at perpendicular distance D whose normal makes the angle phi with C0's normal: the ray at angle
// theta meets it at D / cos(theta - phi), so the nearest of the fan {-h, -h/2, 0, h/2, h} (5 rays) is
// D / cos of phi's distance to the nearest ray, and D / cos(phi) for a single ray on the axis.
TEST(Ultrasonic, RangeIsTheDistanceToAWallAcrossTheCone) {
  const auto spec = specWith();
  const double h = spec->sensors.ultrasonic.half_angle, D = 0.5;
  ASSERT_EQ(spec->sensors.ultrasonic.rays, 5);
  struct Case {
    double phi, expected;
  };
  const Case cases[] = {{0, D},
                        {h / 2, D},
                        {-h / 2, D},
                        {h, D},
                        {-h, D},
                        {h / 4, D / std::cos(h / 4)},
                        {-3 * h / 4, D / std::cos(h / 4)},
                        {h + 0.2, D / std::cos(0.2)},
                        {-(h + 0.3), D / std::cos(0.3)}};
  for (const Case& c : cases) {
    SCOPED_TRACE("phi " + std::to_string(c.phi));
    Scene scene(spec);
    const int m = scene.addUpright(0.3, -0.2, 0.4);
    scene.wall(scene.c0(m), scene.c0Angle(m) + c.phi, D);
    BoxWorldPhysics physics(scene.world);
    ModuleRng rng(1, m);
    const UltrasonicReading r = Sensors(*spec, noNoise()).ultrasonic(physics, m, rng);
    ASSERT_TRUE(r.valid);
    EXPECT_NEAR(r.range, c.expected, 1e-12 * D);
  }
  const auto one_ray = specWith([](ModuleSpec& s) { s.sensors.ultrasonic.rays = 1; });
  for (double phi = -0.5; phi <= 0.5; phi += 0.0625) {
    SCOPED_TRACE("one ray, phi " + std::to_string(phi));
    Scene scene(one_ray);
    const int m = scene.addUpright(-1.0, 0.5, -2.0);
    scene.wall(scene.c0(m), scene.c0Angle(m) + phi, D);
    BoxWorldPhysics physics(scene.world);
    ModuleRng rng(1, m);
    EXPECT_NEAR(Sensors(*one_ray, noNoise()).ultrasonic(physics, m, rng).range, D / std::cos(phi), 1e-12 * D);
  }
}

TEST(Ultrasonic, RangesAreClampedToTheSensorsInterval) {
  const auto spec = specWith();
  const UltrasonicSpec& us = spec->sensors.ultrasonic;
  struct Case {
    double distance, expected;
  };
  const Case cases[] = {{0.01, us.min_range}, {us.min_range, us.min_range}, {0.75, 0.75},
                        {us.max_range - 1e-3, us.max_range - 1e-3}, {us.max_range + 0.5, us.max_range}};
  for (const Case& c : cases) {
    SCOPED_TRACE("wall at " + std::to_string(c.distance));
    Scene scene(spec);
    const int m = scene.addUpright(0, 0, 0);
    scene.wall(scene.c0(m), scene.c0Angle(m), c.distance);
    BoxWorldPhysics physics(scene.world);
    ModuleRng rng(1, m);
    const UltrasonicReading r = Sensors(*spec, noNoise()).ultrasonic(physics, m, rng);
    ASSERT_TRUE(r.valid);
    EXPECT_NEAR(r.range, c.expected, 1e-12);
  }
  // Nothing at all: max_range.
  Scene empty(spec);
  const int m = empty.addUpright(0, 0, 0);
  BoxWorldPhysics physics(empty.world);
  ModuleRng rng(1, m);
  EXPECT_EQ(Sensors(*spec, SensorNoise::fromSpec(spec->sensors)).ultrasonic(physics, m, rng).range, us.max_range);
  // Another module ahead is an echo too: its footprint's near side, 0.3 m ahead of C0 (y = 0.05).
  Scene two(spec);
  const int a = two.addUpright(0, 0, 0);
  const int b = two.addUpright(0, 0.05 + 0.3 + 0.05, 0);
  BoxWorldPhysics both(two.world);
  ModuleRng rng2(1, a);
  EXPECT_NEAR(Sensors(*spec, noNoise()).ultrasonic(both, a, rng2).range, 0.3, 1e-12);
  EXPECT_TRUE(both.rayCast(two.c0(a), dir(two.c0Angle(a)), 1.0, a).module == b);
}

TEST(Ultrasonic, NoiseHasTheModuleFilesSigma) {
  const auto spec = specWith();
  const double sigma = spec->sensors.ultrasonic.noise, D = 0.5;
  ASSERT_GT(sigma, 0);
  Scene scene(spec);
  const int m = scene.addUpright(0, 0, 1.0);
  scene.wall(scene.c0(m), scene.c0Angle(m), D);
  BoxWorldPhysics physics(scene.world);
  const Sensors sensors(*spec, SensorNoise::fromSpec(spec->sensors));
  const std::uint64_t seed = 99;
  SCOPED_TRACE("seed " + std::to_string(seed));
  ModuleRng rng(seed, m);
  const int n = 10000;
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    const UltrasonicReading r = sensors.ultrasonic(physics, m, rng);
    ASSERT_TRUE(r.valid);
    s += r.range;
    s2 += r.range * r.range;
  }
  const double mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(mean, D, 3 * sigma / std::sqrt(n));
  EXPECT_NEAR(sd, sigma, 3 * sigma / std::sqrt(2.0 * n));
}

TEST(Sensors, DropoutFrequency) {
  const auto spec = specWith();
  Scene scene(spec);
  const int m = scene.addUpright(0, 0, 0);
  scene.wall(scene.c0(m), scene.c0Angle(m), 0.4);
  BoxWorldPhysics physics(scene.world);
  SensorNoise noise = SensorNoise::fromSpec(spec->sensors);
  noise.dropout = 0.25;
  const Sensors sensors(*spec, noise);
  const std::uint64_t seed = 5;
  SCOPED_TRACE("seed " + std::to_string(seed));
  ModuleRng rng(seed, m);
  const int n = 10000;
  int lost_us = 0, lost_ir = 0;
  for (int i = 0; i < n; ++i) {
    lost_us += !sensors.ultrasonic(physics, m, rng).valid;
    const InfraredReading ir = sensors.infrared(physics, m, rng);
    lost_ir += !ir.valid;
    if (!ir.valid) {
      EXPECT_TRUE(ir.signals.empty());
    }
  }
  const double bound = 3 * std::sqrt(n * 0.25 * 0.75);
  EXPECT_NEAR(lost_us, 0.25 * n, bound);
  EXPECT_NEAR(lost_ir, 0.25 * n, bound);
}

TEST(Ultrasonic, InvalidWhenNotUpright) {
  const auto spec = specWith();
  Scene scene(spec);
  Eigen::Isometry3d lying = planner::uprightPose(*spec, Pose2(0, 0, 0));
  lying.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const int m = scene.add(lying);
  Eigen::Isometry3d tilted = planner::uprightPose(*spec, Pose2(1, 0, 0));
  tilted.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const int t = scene.add(tilted);
  BoxWorldPhysics physics(scene.world);
  const Sensors sensors(*spec, noNoise());
  ModuleRng rng(1, m);
  EXPECT_FALSE(sensors.ultrasonic(physics, m, rng).valid);
  EXPECT_TRUE(sensors.ultrasonic(physics, t, rng).valid) << "a tilt of 0.05 rad is still on its wheels";
}

// ---- Infrared -------------------------------------------------------------------------------------------

// Emitters at bearings and ranges across the receiver's cone: the bearing is the angle from C0's normal to
// the emitter (atan2 of the face centres), positive to the left; the intensity cos * cos / (d / 0.1)^2.
TEST(Infrared, BearingAndIntensityFollowTheGeometry) {
  const auto spec = specWith();
  const double betas[] = {-0.5, -0.3, 0, 0.2, 0.45};
  const double ranges[] = {0.2, 0.5, 0.9};
  const double tilts[] = {0, 0.4, -0.8};  // emitter turned away from the receiver, rad
  for (double beta : betas)
    for (double r : ranges)
      for (double tilt : tilts) {
        SCOPED_TRACE("beta " + std::to_string(beta) + " r " + std::to_string(r) + " tilt " + std::to_string(tilt));
        Scene scene(spec);
        const int rx = scene.addUpright(0.1, 0.2, 0.3);
        const Eigen::Vector3d c = scene.c0(rx);
        const double toward = scene.c0Angle(rx) + beta;
        const int tx = scene.addEmitter(c + r * dir(toward), toward + M_PI + tilt);
        BoxWorldPhysics physics(scene.world);
        ModuleRng rng(1, rx);
        const InfraredReading ir = Sensors(*spec, noNoise()).infrared(physics, rx, rng);
        ASSERT_TRUE(ir.valid);
        // Turned, the emitter's C1 or C3 may come into view too: C2 is the one asked about.
        std::vector<InfraredSignal> c2;
        for (const InfraredSignal& s : ir.signals)
          if (s.face == scene.c2()) c2.push_back(s);
        ASSERT_EQ(c2.size(), 1u);
        if (tilt == 0) {
          EXPECT_EQ(ir.signals.size(), 1u) << "C1 and C3 face sideways, beyond the emitter cone";
        }
        const InfraredSignal& s = c2[0];
        EXPECT_EQ(s.module, tx);
        // The oracle from the two face centres as placed in the world.
        const Eigen::Vector3d e = scene.world.modules[1].T_world_module * spec->face(scene.c2()).T_frame_face.translation();
        const double expected = wrap(std::atan2(e.y() - c.y(), e.x() - c.x()) - scene.c0Angle(rx));
        EXPECT_NEAR(s.bearing, expected, 1e-12);
        EXPECT_NEAR(s.bearing, beta, 1e-12);
        const double d = (e - c).norm();
        EXPECT_NEAR(d, r, 1e-12);
        EXPECT_NEAR(s.intensity, std::cos(beta) * std::cos(tilt) / ((d / 0.1) * (d / 0.1)), 1e-12);
      }
}

// Just inside and just outside each limit: the receiver's cone, the emitter's cone, the range.
TEST(Infrared, ConeAndRangeEdges) {
  const auto spec = specWith();
  const InfraredSpec& is = spec->sensors.infrared;
  const double eps = 1e-4;
  auto seen = [&](double beta, double r, double tilt) {
    Scene scene(spec);
    const int rx = scene.addUpright(0, 0, -1.2);
    const double toward = scene.c0Angle(rx) + beta;
    const int tx = scene.addEmitter(scene.c0(rx) + r * dir(toward), toward + M_PI + tilt);
    BoxWorldPhysics physics(scene.world);
    ModuleRng rng(1, rx);
    const InfraredReading ir = Sensors(*spec, noNoise()).infrared(physics, rx, rng);
    // Turned far, the emitter's C1 or C3 may come into view: only C2 is asked about.
    return std::any_of(ir.signals.begin(), ir.signals.end(),
                       [&](const InfraredSignal& s) { return s.module == tx && s.face == scene.c2(); });
  };
  EXPECT_TRUE(seen(is.receiver_half_angle - eps, 0.5, 0));
  EXPECT_FALSE(seen(is.receiver_half_angle + eps, 0.5, 0));
  EXPECT_TRUE(seen(-is.receiver_half_angle + eps, 0.5, 0));
  EXPECT_FALSE(seen(-is.receiver_half_angle - eps, 0.5, 0));
  EXPECT_TRUE(seen(0, 0.5, is.emitter_half_angle - eps));
  EXPECT_FALSE(seen(0, 0.5, is.emitter_half_angle + eps));
  EXPECT_TRUE(seen(0, 0.5, -is.emitter_half_angle + eps));
  EXPECT_FALSE(seen(0, 0.5, -is.emitter_half_angle - eps));
  EXPECT_TRUE(seen(0, is.max_range - eps, 0));
  EXPECT_FALSE(seen(0, is.max_range + eps, 0));
  // Behind the receiver: never.
  EXPECT_FALSE(seen(M_PI, 0.3, 0));
}

TEST(Infrared, OccludedByABoxOrAModuleBetween) {
  const auto spec = specWith();
  const double r = 0.6;
  struct Case {
    const char* what;
    double along;   ///< box centre along the line, m from the receiver
    double aside;   ///< and off it
    double length;  ///< box length along the line
    bool seen;
  };
  const Case cases[] = {
      {"box midway", 0.3, 0, 0.05, false},
      {"box midway, beside the line", 0.3, 0.06, 0.05, true},
      {"box 3 cm short of the emitter", r - 0.02, 0, 0.02, false},
      {"box 5 mm short of the emitter (within the 1 cm slack)", r + 0.005, 0, 0.02, true},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.what);
    Scene scene(spec);
    const int rx = scene.addUpright(0, 0, 0.7);
    const double toward = scene.c0Angle(rx) + 0.1;
    const int tx = scene.addEmitter(scene.c0(rx) + r * dir(toward), toward + M_PI);
    scene.box(scene.c0(rx) + k.along * dir(toward) + k.aside * dir(toward + M_PI / 2), {k.length, 0.04, 0.1}, toward);
    BoxWorldPhysics physics(scene.world);
    ModuleRng rng(1, rx);
    const InfraredReading ir = Sensors(*spec, noNoise()).infrared(physics, rx, rng);
    const bool found = std::any_of(ir.signals.begin(), ir.signals.end(), [&](const InfraredSignal& s) { return s.module == tx; });
    EXPECT_EQ(found, k.seen);
  }
  // A module standing in the line of sight hides the emitter behind it.
  Scene scene(spec);
  const int rx = scene.addUpright(0, 0, 0);
  const double toward = scene.c0Angle(rx);
  const int tx = scene.addEmitter(scene.c0(rx) + r * dir(toward), toward + M_PI);
  scene.addUpright(scene.c0(rx).x(), scene.c0(rx).y() + 0.3, 0.3);
  BoxWorldPhysics physics(scene.world);
  ModuleRng rng(1, rx);
  for (const InfraredSignal& s : Sensors(*spec, noNoise()).infrared(physics, rx, rng).signals) EXPECT_NE(s.module, tx);
}

// Only horizontal faces at C0's height are beacons in the plane: the face's normal within 0.1 rad of the
// floor plane, its centre within 1 cm of C0's height.
TEST(Infrared, HeightAndHorizontalNormal) {
  // A 90 deg emitter cone, so that only the height test can refuse a face turned up.
  const auto spec = specWith([](ModuleSpec& s) { s.sensors.infrared.emitter_half_angle = M_PI / 2; });
  const double r = 0.4;
  auto signalsFrom = [&](const std::function<Eigen::Isometry3d(Scene&, const Eigen::Vector3d&, double)>& place,
                         double alpha) {
    Scene scene(spec);
    const int rx = scene.addUpright(0, 0, 0);
    const double toward = scene.c0Angle(rx);
    const Eigen::Vector3d e = scene.c0(rx) + r * dir(toward);
    const int tx = scene.add(place(scene, e, toward), alpha);
    BoxWorldPhysics physics(scene.world);
    ModuleRng rng(1, rx);
    int n = 0;
    for (const InfraredSignal& s : Sensors(*spec, noNoise()).infrared(physics, rx, rng).signals) n += s.module == tx;
    return n;
  };
  // C2 facing the receiver, its centre raised by dz.
  auto facing = [](double dz) {
    return [dz](Scene& scene, const Eigen::Vector3d& e, double toward) {
      const int i = scene.addEmitter(e + Eigen::Vector3d(0, 0, dz), toward + M_PI);
      const Eigen::Isometry3d T = scene.world.modules[static_cast<size_t>(i)].T_world_module;
      scene.world.modules.pop_back();
      return T;
    };
  };
  EXPECT_EQ(signalsFrom(facing(0), 0), 1);
  EXPECT_EQ(signalsFrom(facing(0.008), 0), 1);
  EXPECT_EQ(signalsFrom(facing(-0.008), 0), 1);
  EXPECT_EQ(signalsFrom(facing(0.015), 0), 0);
  EXPECT_EQ(signalsFrom(facing(-0.015), 0), 0);
  // U_b (which carries C2) turned by alpha about the joint axis tilts C2's normal by alpha: 0.08 rad is
  // still horizontal, 0.15 rad is not (its centre moves 0.05 sin(alpha) < 1 cm in both cases).
  EXPECT_EQ(signalsFrom(facing(0), 0.08), 1);
  EXPECT_EQ(signalsFrom(facing(0), -0.08), 1);
  EXPECT_EQ(signalsFrom(facing(0), 0.15), 0);
  EXPECT_EQ(signalsFrom(facing(0), -0.15), 0);
  // The module lying with C2 turned up, C2's centre right in front of the receiver at its height: no beacon.
  auto turned_up = [](Scene& scene, const Eigen::Vector3d& e, double) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();  // -y -> +z
    T.translation() = e - scene.spec->edge / 2 * Eigen::Vector3d::UnitZ();
    return T;
  };
  EXPECT_EQ(signalsFrom(turned_up, 0), 0);
}

// C0 carries the receiver, not an emitter: a module facing the receiver with its C0 sends nothing.
TEST(Infrared, TheActiveFaceIsNoEmitter) {
  const auto spec = specWith();
  Scene scene(spec);
  const int rx = scene.addUpright(0, 0, 0);
  // Facing back: yaw pi puts C0 at -y of its origin.
  const Eigen::Vector3d c = scene.c0(rx);
  scene.addUpright(c.x(), c.y() + 0.4 + spec->edge / 2, M_PI);
  BoxWorldPhysics physics(scene.world);
  ModuleRng rng(1, rx);
  EXPECT_TRUE(Sensors(*spec, noNoise()).infrared(physics, rx, rng).signals.empty());
}

TEST(Infrared, SignalsByIntensityThenModule) {
  const auto spec = specWith();
  Scene scene(spec);
  const int rx = scene.addUpright(0, 0, 0);
  const Eigen::Vector3d c = scene.c0(rx);
  const double n = scene.c0Angle(rx);
  // Each in clear sight of the receiver: 'far' passes 'mid' 7 cm aside.
  const int far = scene.addEmitter(c + 0.8 * dir(n - 0.48), n - 0.48 + M_PI);
  // Two emitters in the same place (the test double lets bodies overlap): equal intensities, by module.
  const int twin_a = scene.addEmitter(c + 0.4 * dir(n + 0.35), n + 0.35 + M_PI);
  const int twin_b = scene.addEmitter(c + 0.4 * dir(n + 0.35), n + 0.35 + M_PI);
  const int mid = scene.addEmitter(c + 0.4 * dir(n - 0.3), n - 0.3 + M_PI);
  const int near = scene.addEmitter(c + 0.25 * dir(n + 0.02), n + 0.02 + M_PI);
  BoxWorldPhysics physics(scene.world);
  ModuleRng rng(1, rx);
  const InfraredReading ir = Sensors(*spec, noNoise()).infrared(physics, rx, rng);
  ASSERT_EQ(ir.signals.size(), 5u);
  EXPECT_EQ(ir.signals[0].module, near);
  EXPECT_EQ(ir.signals[1].module, mid);
  EXPECT_EQ(ir.signals[2].module, twin_a);
  EXPECT_EQ(ir.signals[3].module, twin_b);
  EXPECT_EQ(ir.signals[2].intensity, ir.signals[3].intensity);
  EXPECT_EQ(ir.signals[4].module, far);
  for (size_t i = 1; i < ir.signals.size(); ++i) EXPECT_GE(ir.signals[i - 1].intensity, ir.signals[i].intensity);
}

TEST(Infrared, NoiseOnBearingAndIntensity) {
  const auto spec = specWith();
  Scene scene(spec);
  const int rx = scene.addUpright(0, 0, 0.2);
  const double toward = scene.c0Angle(rx) + 0.1;
  const double r = 0.3;
  scene.addEmitter(scene.c0(rx) + r * dir(toward), toward + M_PI);
  BoxWorldPhysics physics(scene.world);
  const SensorNoise noise = SensorNoise::fromSpec(spec->sensors);
  const Sensors sensors(*spec, noise);
  const double intensity = std::cos(0.1) / ((r / 0.1) * (r / 0.1));
  const std::uint64_t seed = 17;
  SCOPED_TRACE("seed " + std::to_string(seed));
  ModuleRng rng(seed, rx);
  const int n = 10000;
  double sb = 0, sb2 = 0, si = 0, si2 = 0;
  for (int i = 0; i < n; ++i) {
    const InfraredReading ir = sensors.infrared(physics, rx, rng);
    ASSERT_EQ(ir.signals.size(), 1u);
    const double b = ir.signals[0].bearing - 0.1, q = ir.signals[0].intensity / intensity - 1;
    ASSERT_GT(ir.signals[0].intensity, 0);
    sb += b;
    sb2 += b * b;
    si += q;
    si2 += q * q;
  }
  const double mb = sb / n, mi = si / n;
  EXPECT_NEAR(mb, 0, 3 * noise.infrared_bearing / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sb2 / n - mb * mb), noise.infrared_bearing, 3 * noise.infrared_bearing / std::sqrt(2.0 * n));
  EXPECT_NEAR(mi, 0, 3 * noise.infrared_intensity / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(si2 / n - mi * mi), noise.infrared_intensity, 3 * noise.infrared_intensity / std::sqrt(2.0 * n));
}

// ---- Micro-switch and read() -----------------------------------------------------------------------------

TEST(MicroSwitch, ClosesWithinTheModuleFilesTravel) {
  auto closed = [](double travel, double distance) {
    const auto spec = specWith([&](ModuleSpec& s) { s.sensors.micro_switch.travel = travel; });
    Scene scene(spec);
    const int m = scene.addUpright(0, 0, 0.5);
    scene.wall(scene.c0(m), scene.c0Angle(m), distance);
    BoxWorldPhysics physics(scene.world);
    return Sensors(*spec, noNoise()).microSwitch(physics, m);
  };
  EXPECT_TRUE(closed(0.002, 0.001));
  EXPECT_FALSE(closed(0.002, 0.003));
  EXPECT_TRUE(closed(0.005, 0.003));
}

TEST(Sensors, ReadIsTheThreeSensorsAndThePose) {
  const auto spec = specWith();
  Scene scene(spec);
  const int m = scene.addUpright(0.4, -0.3, 2.5);
  scene.wall(scene.c0(m), scene.c0Angle(m) + 0.1, 0.3);
  scene.addEmitter(scene.c0(m) + 0.2 * dir(scene.c0Angle(m) - 0.2), scene.c0Angle(m) - 0.2 + M_PI);
  BoxWorldPhysics physics(scene.world);
  physics.step(0.25);
  const Sensors sensors(*spec, SensorNoise::fromSpec(spec->sensors));
  ModuleRng a(3, m), b(3, m);
  const SensorReadings r = sensors.read(physics, m, a);
  EXPECT_EQ(r.t, 0.25);
  EXPECT_EQ(r.odometry, planner::floorPose(physics.T_world_module(m)));  // Physics::pose2
  EXPECT_NEAR(r.odometry.z(), 2.5, 1e-12);
  const UltrasonicReading us = sensors.ultrasonic(physics, m, b);
  const InfraredReading ir = sensors.infrared(physics, m, b);
  EXPECT_EQ(r.ultrasonic.range, us.range);
  ASSERT_EQ(r.infrared.signals.size(), 1u);
  ASSERT_EQ(ir.signals.size(), 1u);
  EXPECT_EQ(r.infrared.signals[0].bearing, ir.signals[0].bearing);
  EXPECT_EQ(r.micro_switch, sensors.microSwitch(physics, m));
  EXPECT_FALSE(r.micro_switch);
}

// ---- Determinism ----------------------------------------------------------------------------------------

// Every module reads from its own stream: the readings of a crowd are the same, bit for bit, whether the
// modules are read in order, in reverse, or by four threads at once.
TEST(Sensors, ReadingsIndependentOfEvaluationOrderAndThreads) {
  const auto spec = specWith();
  Scene scene(spec);
  std::mt19937_64 place(7);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 5; ++j) scene.addUpright(0.25 * i, 0.25 * j, yaw(place));
  scene.box({0.6, -0.3, 0.05}, {1.5, 0.1, 0.1}, 0);
  BoxWorldPhysics physics(scene.world);
  SensorNoise noise = SensorNoise::fromSpec(spec->sensors);
  noise.dropout = 0.1;
  const Sensors sensors(*spec, noise);
  const std::uint64_t seed = 11;
  const int n = scene.world.size(), reads = 20;
  auto run = [&](int m) {
    std::vector<double> out;
    ModuleRng rng(seed, m);
    for (int k = 0; k < reads; ++k) {
      const SensorReadings r = sensors.read(physics, m, rng);
      out.push_back(r.ultrasonic.valid ? r.ultrasonic.range : -1);
      out.push_back(r.infrared.valid ? static_cast<double>(r.infrared.signals.size()) : -1);
      for (const InfraredSignal& s : r.infrared.signals) {
        out.push_back(s.module * 10 + s.face);
        out.push_back(s.bearing);
        out.push_back(s.intensity);
      }
    }
    return out;
  };
  std::vector<std::vector<double>> forward(static_cast<size_t>(n)), backward(forward), threaded(forward);
  for (int m = 0; m < n; ++m) forward[static_cast<size_t>(m)] = run(m);
  for (int m = n - 1; m >= 0; --m) backward[static_cast<size_t>(m)] = run(m);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int m = t; m < n; m += 4) threaded[static_cast<size_t>(m)] = run(m);
    });
  for (std::thread& t : threads) t.join();
  int signals = 0, echoes = 0;
  for (int m = 0; m < n; ++m) {
    SCOPED_TRACE("module " + std::to_string(m) + ", seed " + std::to_string(seed));
    EXPECT_EQ(forward[static_cast<size_t>(m)], backward[static_cast<size_t>(m)]);
    EXPECT_EQ(forward[static_cast<size_t>(m)], threaded[static_cast<size_t>(m)]);
    signals += static_cast<int>(forward[static_cast<size_t>(m)].size()) > 2 * reads;
    echoes += forward[static_cast<size_t>(m)][0] > 0 && forward[static_cast<size_t>(m)][0] < spec->sensors.ultrasonic.max_range;
  }
  EXPECT_GT(signals, n / 4) << "the crowd should see each other's beacons";
  EXPECT_GT(echoes, n / 4);
}

}  // namespace
}  // namespace m2r::swarm
