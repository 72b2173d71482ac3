#pragma once
// Shared helpers of the dynamics tests: seeded random assemblies and states, relative errors, and a
// description of a failing case (the assembly as YAML plus the state) ready to paste into a test.
#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>

#include "m2r/dynamics/data.hpp"
#include "m2r/topology/random_assembly.hpp"

namespace m2r::dynamics::test {

/// Standard gravity half the time, else a random direction at 9.81 m/s², so that the base pose and gravity are
/// both exercised.
inline Eigen::Vector3d randomGravity(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  if (u(rng) < 0) return kStandardGravity;
  return Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized() * 9.81;
}

/// A random tree of `modules` modules with a random base module and base pose, from `seed`.
inline Assembly randomAssembly(int modules, std::uint64_t seed, bool chain = false) {
  RandomAssemblyRequest req;
  req.modules = modules;
  req.seed = seed;
  req.random_base = true;
  req.random_base_pose = true;
  req.chain = chain;
  return randomTreeAssembly(req);
}

struct State {
  Eigen::VectorXd q, qd, qdd, tau;
};

/// q in the joint range, q̇ in [-2, 2] rad/s, q̈ in [-5, 5] rad/s², τ in [-1.5, 1.5] N m.
inline State randomState(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  s.q.resize(n);
  s.qd.resize(n);
  s.qdd.resize(n);
  s.tau.resize(n);
  for (int i = 0; i < n; ++i) {
    s.q[i] = 0.5 * M_PI * u(rng);
    s.qd[i] = 2.0 * u(rng);
    s.qdd[i] = 5.0 * u(rng);
    s.tau[i] = 1.5 * u(rng);
  }
  return s;
}

inline std::string vec(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os.precision(17);
  for (int i = 0; i < v.size(); ++i) os << (i ? "," : "") << v[i];
  return os.str();
}

/// The failing case, ready to paste: seed, assembly YAML, state.
inline std::string describeCase(std::uint64_t seed, const Assembly& a, const State& s) {
  std::ostringstream os;
  os << "seed " << seed << "\n--- assembly\n"
     << assemblyToYaml(a) << "\n--- state\nq   = " << vec(s.q) << "\nqd  = " << vec(s.qd) << "\nqdd = " << vec(s.qdd)
     << "\ntau = " << vec(s.tau) << "\n";
  return os.str();
}

/// ‖a - b‖∞ / max(scale, ‖a‖∞, ‖b‖∞, 1e-300): the relative error of a against b at the given scale.
template <class A, class B>
double relErr(const A& a, const B& b, double scale = 0.0) {
  const double d = (a - b).cwiseAbs().maxCoeff();
  const double s = std::max({scale, a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), 1e-300});
  return d / s;
}

/// Scale of a product A x without cancellation: ‖ |A| |x| ‖∞, the natural reference for its rounding error.
inline double productScale(const Eigen::MatrixXd& A, const Eigen::VectorXd& x) {
  return (A.cwiseAbs() * x.cwiseAbs()).maxCoeff();
}

}  // namespace m2r::dynamics::test
