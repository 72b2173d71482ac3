#pragma once
// Seeded random floating-base states (floating_base.hpp's coordinates) for the floating-base tests.
#include <random>
#include <sstream>
#include <string>

#include "m2r/dynamics/floating_base.hpp"
#include "test_util.hpp"

namespace m2r::dynamics::test {

/// q = [p (each in [-1, 1] m); a uniformly random unit quaternion (x, y, z, w); α in ±π/2], v with the root
/// twist in [-2, 2] and α̇ in [-2, 2], a with every entry in [-5, 5], tau = [a random root wrench in
/// [-1, 1]; τ in [-1.5, 1.5]].
struct FloatingState {
  Eigen::VectorXd q, v, a, tau;
};

/// A module type whose joint axis is oblique and off the frame origin: the general (Rodrigues, 6-vector
/// twist) path of every algorithm instead of the M²rBot one.
inline std::shared_ptr<const ModuleSpec> obliqueJointSpec() {
  auto spec = std::make_shared<ModuleSpec>(defaultModuleSpec());
  spec->joint.axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  spec->joint.point = Eigen::Vector3d(0.01, -0.02, 0.015);
  return spec;
}

inline FloatingState randomFloatingState(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> gauss;
  const State s = randomState(n, rng);
  FloatingState f;
  f.q.resize(7 + n);
  f.v.resize(6 + n);
  f.a.resize(6 + n);
  f.tau.resize(6 + n);
  for (int i = 0; i < 3; ++i) f.q[i] = u(rng);
  Eigen::Vector4d quat(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
  f.q.segment<4>(3) = quat.normalized();
  for (int i = 0; i < 6; ++i) {
    f.v[i] = 2.0 * u(rng);
    f.a[i] = 5.0 * u(rng);
    f.tau[i] = u(rng);
  }
  f.q.tail(n) = s.q;
  f.v.tail(n) = s.qd;
  f.a.tail(n) = s.qdd;
  f.tau.tail(n) = s.tau;
  return f;
}

/// The failing case, ready to paste: seed, assembly YAML, floating state.
inline std::string describeFloatingCase(std::uint64_t seed, const Assembly& a, const FloatingState& s) {
  std::ostringstream os;
  os << "seed " << seed << "\n--- assembly\n"
     << assemblyToYaml(a) << "\n--- floating state\nq   = " << vec(s.q) << "\nv   = " << vec(s.v)
     << "\na   = " << vec(s.a) << "\ntau = " << vec(s.tau) << "\n";
  return os.str();
}

}  // namespace m2r::dynamics::test
