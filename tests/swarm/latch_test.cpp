// The docking latch (swarm/latch.hpp): the cycloidal stroke by finite differences, the misalignment against
// the topology's docking transform (zero at every exact dock, known offsets and turns when perturbed), and
// the pin-hole test at its boundaries.
#include "m2r/swarm/latch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "m2r/topology/docking.hpp"
#include "m2r/topology/se3.hpp"

namespace m2r::swarm {
namespace {

// ---- latchStroke ----------------------------------------------------------------------------------------

TEST(LatchStroke, EndsAndMidpoint) {
  for (double T : {0.25, 1.0, 3.0}) {
    SCOPED_TRACE("lock_time " + std::to_string(T));
    EXPECT_EQ(latchStroke(0, T), 0.0);
    EXPECT_EQ(latchStroke(T, T), 1.0);
    EXPECT_NEAR(latchStroke(T / 2, T), 0.5, 1e-15);
    EXPECT_EQ(latchStroke(-1, T), 0.0) << "before the stroke";
    EXPECT_EQ(latchStroke(2 * T, T), 1.0) << "after the stroke";
  }
  EXPECT_THROW(latchStroke(0.5, 0), std::invalid_argument);
  EXPECT_THROW(latchStroke(0.5, -1), std::invalid_argument);
  EXPECT_THROW(latchStroke(0.5, std::nan("")), std::invalid_argument);
  EXPECT_THROW(latchStroke(std::nan(""), 1), std::invalid_argument);
}

// Velocity and acceleration by finite differences: zero at both ends (one-sided differences shrink with the
// step, as for s ~ (2 pi)^2 u^3 / 6 near the ends), and inside equal to the derivatives of the
// sine-acceleration profile, v = (1 - cos 2 pi u) / T and a = 2 pi sin(2 pi u) / T^2.
TEST(LatchStroke, VelocityAndAccelerationVanishAtBothEnds) {
  const double T = 0.8;
  auto s = [&](double t) { return latchStroke(t, T); };
  double previous_a0 = 0;
  for (double h : {1e-2 * T, 1e-3 * T, 1e-4 * T}) {
    SCOPED_TRACE("h " + std::to_string(h));
    const double v0 = (s(h) - s(0)) / h, v1 = (s(T) - s(T - h)) / h;
    const double a0 = (s(2 * h) - 2 * s(h) + s(0)) / (h * h), a1 = (s(T) - 2 * s(T - h) + s(T - 2 * h)) / (h * h);
    const double u = h / T;
    // Bounds from the Taylor series: |v| <= (2 pi)^2 u^2 / (6 T) * 1.01, |a| <= (2 pi)^2 u / T^2 * 1.01.
    EXPECT_LE(std::abs(v0), 4 * M_PI * M_PI * u * u / 6 / T * 1.01);
    EXPECT_LE(std::abs(v1), 4 * M_PI * M_PI * u * u / 6 / T * 1.01 + 1e-9);
    EXPECT_LE(std::abs(a0), 4 * M_PI * M_PI * u / (T * T) * 1.01);
    EXPECT_LE(std::abs(a1), 4 * M_PI * M_PI * u / (T * T) * 1.01 + 1e-4);
    if (previous_a0 > 0) {
      EXPECT_LT(a0, previous_a0 / 5) << "the end acceleration goes to 0 with h";
    }
    previous_a0 = a0;
  }
  const double h = 1e-5;
  for (double u : {0.1, 0.25, 0.5, 0.7, 0.9}) {
    SCOPED_TRACE("u " + std::to_string(u));
    const double t = u * T;
    const double v = (s(t + h) - s(t - h)) / (2 * h), a = (s(t + h) - 2 * s(t) + s(t - h)) / (h * h);
    EXPECT_NEAR(v, (1 - std::cos(2 * M_PI * u)) / T, 1e-8);
    EXPECT_NEAR(a, 2 * M_PI * std::sin(2 * M_PI * u) / (T * T), 1e-3);
  }
}

TEST(LatchStroke, Monotone) {
  const double T = 1.3;
  double previous = latchStroke(0, T);
  for (int k = 1; k <= 10000; ++k) {
    const double s = latchStroke(T * k / 10000, T);
    ASSERT_GE(s, previous) << "at t = " << T * k / 10000;
    ASSERT_LE(s, 1.0);
    previous = s;
  }
}

// ---- dockMisalignment -----------------------------------------------------------------------------------

Eigen::Isometry3d randomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return T;
}

// The exact dock from the topology: T_world_active(frame a) = T_world_passive(frame of the face) *
// T_activeUFrame_passiveUFrame^-1 (topology/docking.hpp), C0 sitting on the active module's frame a.
struct Dock {
  Eigen::Isometry3d T_world_passive, T_world_active;
  double alpha_passive, alpha_active;
};

Dock exactDock(const ModuleSpec& spec, int face, int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(spec.joint.lower, spec.joint.upper);
  Dock d;
  d.T_world_passive = randomPose(rng);
  d.alpha_passive = angle(rng);
  d.alpha_active = angle(rng);
  const Eigen::Isometry3d T_world_passive_frame =
      spec.face(face).frame == 0 ? d.T_world_passive
                                 : d.T_world_passive * expRevolute(spec.joint.axis, spec.joint.point, d.alpha_passive);
  d.T_world_active = T_world_passive_frame * T_activeUFrame_passiveUFrame(spec, face, n).inverse();
  return d;
}

Misalignment of(const ModuleSpec& spec, const Dock& d, int face, int n) {
  return dockMisalignment(spec, d.T_world_active, d.alpha_active, d.T_world_passive, d.alpha_passive, face, n);
}

TEST(DockMisalignment, ZeroAtEveryExactDock) {
  const ModuleSpec& spec = defaultModuleSpec();
  ASSERT_EQ(spec.face(spec.activeFace()).frame, 0) << "the test builds the dock from the active module's frame a";
  const std::uint64_t seed = 2024;
  std::mt19937_64 rng(seed);
  int docks = 0;
  for (int face = 0; face < static_cast<int>(spec.faces.size()); ++face) {
    if (spec.face(face).role != FaceRole::Passive) continue;
    for (int n : spec.face(face).orientations)
      for (int trial = 0; trial < 5; ++trial) {
        SCOPED_TRACE("face " + spec.face(face).name + " N " + std::to_string(n) + " trial " + std::to_string(trial) +
                     " seed " + std::to_string(seed));
        const Dock d = exactDock(spec, face, n, rng);
        const Misalignment m = of(spec, d, face, n);
        EXPECT_LT(m.lateral, 1e-12);
        EXPECT_LT(m.angular, 1e-12);
        EXPECT_LT(std::abs(m.gap), 1e-12);
        // Another N is the wrong dock: a quarter turn or more about the face normal.
        for (int other : spec.face(face).orientations) {
          if (other == n) continue;
          const double turn = std::abs(std::remainder((other - n) * M_PI / 2, 2 * M_PI));
          EXPECT_NEAR(of(spec, d, face, other).angular, turn, 1e-9) << "N " << other;
        }
        ++docks;
      }
  }
  EXPECT_EQ(docks, 12 * 5) << "M2rBot's 12 connection modes";
}

// C0 moved by a known offset in the face plane, along the normal, and turned about its own normal or
// about the vertical through its centre: exactly that lateral offset, gap and angle.
TEST(DockMisalignment, KnownOffsetsAndTurns) {
  const ModuleSpec& spec = defaultModuleSpec();
  const std::uint64_t seed = 77;
  std::mt19937_64 rng(seed);
  const FaceSpec& c0 = spec.face(spec.activeFace());
  for (int face = 0; face < static_cast<int>(spec.faces.size()); ++face) {
    if (spec.face(face).role != FaceRole::Passive) continue;
    for (int n : spec.face(face).orientations) {
      SCOPED_TRACE("face " + spec.face(face).name + " N " + std::to_string(n) + " seed " + std::to_string(seed));
      const Dock d = exactDock(spec, face, n, rng);
      const Eigen::Isometry3d T_world_c0 = d.T_world_active * c0.T_frame_face;
      const Eigen::Vector3d x = T_world_c0.linear().col(0), y = T_world_c0.linear().col(1), z = T_world_c0.linear().col(2);
      auto moved = [&](const Eigen::Isometry3d& T_world_world) {
        Dock p = d;
        p.T_world_active = T_world_world * d.T_world_active;
        return of(spec, p, face, n);
      };
      auto translation = [](const Eigen::Vector3d& v) {
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.translation() = v;
        return T;
      };
      // In the face plane (C0's x and y span it at a dock): lateral 5 mm, no gap, no turn.
      const Misalignment lateral = moved(translation(0.003 * x - 0.004 * y));
      EXPECT_NEAR(lateral.lateral, 0.005, 1e-12);
      EXPECT_NEAR(lateral.gap, 0, 1e-12);
      EXPECT_LT(lateral.angular, 1e-12);
      // Along C0's normal, which points into the passive face: backing off by 2 mm is a gap of +2 mm.
      const Misalignment apart = moved(translation(-0.002 * z));
      EXPECT_NEAR(apart.gap, 0.002, 1e-12);
      EXPECT_NEAR(apart.lateral, 0, 1e-12);
      const Misalignment pressed = moved(translation(0.001 * z));
      EXPECT_NEAR(pressed.gap, -0.001, 1e-12);
      // Turned about C0's normal through its centre by 0.03 rad: angular 0.03, centre unmoved.
      const Eigen::Vector3d c = T_world_c0.translation();
      const Misalignment roll = moved(expRevolute(z, c, 0.03));
      EXPECT_NEAR(roll.angular, 0.03, 1e-9);
      EXPECT_NEAR(roll.lateral, 0, 1e-12);
      EXPECT_NEAR(roll.gap, 0, 1e-12);
      // A yaw error: turned about the world vertical through C0's centre.
      const Misalignment yaw = moved(expRevolute(Eigen::Vector3d::UnitZ(), c, -0.04));
      EXPECT_NEAR(yaw.angular, 0.04, 1e-9);
      EXPECT_NEAR(yaw.lateral, 0, 1e-12);
      // Both: offset and turn are read independently.
      const Misalignment both = moved(translation(0.002 * y) * expRevolute(x, c, 0.02));
      EXPECT_NEAR(both.lateral, 0.002, 1e-12);
      EXPECT_NEAR(both.angular, 0.02, 1e-9);
    }
  }
}

TEST(DockMisalignment, RefusesAFaceOrOrientationTheModuleDoesNotHave) {
  const ModuleSpec& spec = defaultModuleSpec();
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  EXPECT_THROW(dockMisalignment(spec, I, 0, I, 0, spec.activeFace(), 0), std::invalid_argument);
  EXPECT_THROW(dockMisalignment(spec, I, 0, I, 0, -1, 0), std::invalid_argument);
  EXPECT_THROW(dockMisalignment(spec, I, 0, I, 0, static_cast<int>(spec.faces.size()), 0), std::invalid_argument);
  EXPECT_THROW(dockMisalignment(spec, I, 0, I, 0, spec.faceIndex("C1"), 4), std::invalid_argument);
}

// ---- latchHolds -----------------------------------------------------------------------------------------

TEST(LatchHolds, AtTheToleranceBoundaries) {
  const LatchSpec latch = defaultModuleSpec().latch;
  const double travel = defaultModuleSpec().sensors.micro_switch.travel;
  const double up = 1 + 1e-9;
  auto holds = [&](double lateral, double angular, double gap) {
    return latchHolds(Misalignment{lateral, angular, gap}, latch, travel);
  };
  EXPECT_TRUE(holds(0, 0, 0));
  EXPECT_TRUE(holds(latch.lateral_tolerance, 0, 0));
  EXPECT_FALSE(holds(latch.lateral_tolerance * up, 0, 0));
  EXPECT_TRUE(holds(0, latch.angular_tolerance, 0));
  EXPECT_FALSE(holds(0, latch.angular_tolerance * up, 0));
  const double gap = travel + latch.lateral_tolerance;
  EXPECT_TRUE(holds(0, 0, gap));
  EXPECT_FALSE(holds(0, 0, gap * up));
  EXPECT_TRUE(holds(0, 0, -gap));
  EXPECT_FALSE(holds(0, 0, -gap * up));
  EXPECT_TRUE(holds(latch.lateral_tolerance, latch.angular_tolerance, gap)) << "every limit at once";
  // From a real pose: a dock 3 mm off sideways holds, 5 mm off does not (tolerance 4 mm).
  const ModuleSpec& spec = defaultModuleSpec();
  std::mt19937_64 rng(3);
  const int face = spec.faceIndex("C2");
  const Dock d = exactDock(spec, face, 0, rng);
  const Eigen::Vector3d x = (d.T_world_active * spec.face(spec.activeFace()).T_frame_face).linear().col(0);
  for (double off : {0.003, 0.005}) {
    Dock p = d;
    p.T_world_active.pretranslate(off * x);
    EXPECT_EQ(latchHolds(of(spec, p, face, 0), latch, travel), off <= latch.lateral_tolerance) << off;
  }
}

}  // namespace
}  // namespace m2r::swarm
