// The docking latch (latch.hpp; docs/swarm.md, "Latch"): misalignment of C0 with a passive face against
// the ideal dock of the topology's docking transform, the cycloidal stroke of the sine-acceleration groove,
// and the pin-hole test of a lock.
#include "m2r/swarm/latch.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "m2r/topology/docking.hpp"
#include "module_frames.hpp"

namespace m2r::swarm {

Misalignment dockMisalignment(const ModuleSpec& spec, const Eigen::Isometry3d& T_world_active, double alpha_active,
                              const Eigen::Isometry3d& T_world_passive, double alpha_passive, int face,
                              int orientation) {
  if (face < 0 || face >= static_cast<int>(spec.faces.size()) || spec.face(face).role != FaceRole::Passive)
    throw std::invalid_argument("dockMisalignment: face " + std::to_string(face) + " is not a passive face of " +
                                spec.name);
  const std::vector<int>& allowed = spec.face(face).orientations;
  if (std::find(allowed.begin(), allowed.end(), orientation) == allowed.end())
    throw std::invalid_argument("dockMisalignment: orientation " + std::to_string(orientation) + " is not allowed on " +
                                spec.face(face).name);
  const Eigen::Isometry3d T_world_face = detail::T_world_face(spec, T_world_passive, alpha_passive, face);
  // Where C0 would be docked: faces back to back, N steps about C0's normal (topology/docking.hpp).
  const Eigen::Isometry3d T_world_ideal = T_world_face * T_activeFace_passiveFace(spec, orientation).inverse();
  const Eigen::Isometry3d T_world_c0 = detail::T_world_face(spec, T_world_active, alpha_active, spec.activeFace());
  const Eigen::Vector3d normal = T_world_face.linear().col(2);
  const Eigen::Vector3d offset = T_world_c0.translation() - T_world_face.translation();
  Misalignment m;
  m.gap = offset.dot(normal);
  m.lateral = (offset - m.gap * normal).norm();
  m.angular = Eigen::AngleAxisd(T_world_ideal.linear().transpose() * T_world_c0.linear()).angle();
  return m;
}

double latchStroke(double t, double lock_time) {
  if (!(lock_time > 0) || !std::isfinite(lock_time))
    throw std::invalid_argument("latchStroke: lock_time must be positive and finite, got " + std::to_string(lock_time));
  if (std::isnan(t)) throw std::invalid_argument("latchStroke: t is not a number");
  const double u = std::clamp(t / lock_time, 0.0, 1.0);
  if (u == 1.0) return 1.0;  // exactly: sin(2 pi) rounds to -2.4e-16
  return u - std::sin(2 * M_PI * u) / (2 * M_PI);
}

bool latchHolds(const Misalignment& m, const LatchSpec& latch, double switch_travel) {
  return m.lateral <= latch.lateral_tolerance && m.angular <= latch.angular_tolerance &&
         std::abs(m.gap) <= switch_travel + latch.lateral_tolerance;
}

}  // namespace m2r::swarm
