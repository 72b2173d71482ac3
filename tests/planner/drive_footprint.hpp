#pragma once
// The drive planner's test geometry, shared by tests/planner/drive_planner_test.cpp and the drive benchmark
// (benchmarks/drive_planner_benchmark.cpp, which adds tests/planner to its include path): axis-aligned box
// obstacles and the module's rectangular footprint, with a separating-axis test of their own (not the
// library's collision code), so that the benchmark's problem is the one the tests check.
#include <Eigen/Core>
#include <cmath>

#include "m2r/planner/drive_planner.hpp"

namespace m2r::planner::test {

/// An axis-aligned box on the floor, m.
struct Box {
  double x0, y0, x1, y1;
};

/// The module's footprint: a rectangle centred at the pose, half-lengths along its heading and across it
/// (its corners are 0.047 m from the centre, inside the 0.05 m the turn resolution of drive_planner.hpp
/// assumes; the M2rBot cube's 0.1 x 0.1 m plan would reach 0.071 m).
constexpr double kHalfLong = 0.04;
constexpr double kHalfWide = 0.025;

/// Separating axes of an oriented rectangle and an axis-aligned box: the two box axes and the two
/// rectangle axes. `grow` widens the box on every side.
inline bool overlaps(const Pose2& pose, const Box& box, double grow) {
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  const Eigen::Vector2d u(c, s);   // heading
  const Eigen::Vector2d v(-s, c);  // across
  const Eigen::Vector2d centre(pose.x(), pose.y());
  const Eigen::Vector2d box_centre(0.5 * (box.x0 + box.x1), 0.5 * (box.y0 + box.y1));
  const Eigen::Vector2d box_half(0.5 * (box.x1 - box.x0) + grow, 0.5 * (box.y1 - box.y0) + grow);
  const Eigen::Vector2d d = centre - box_centre;
  // box axes
  if (std::abs(d.x()) > box_half.x() + kHalfLong * std::abs(c) + kHalfWide * std::abs(s)) return false;
  if (std::abs(d.y()) > box_half.y() + kHalfLong * std::abs(s) + kHalfWide * std::abs(c)) return false;
  // rectangle axes
  if (std::abs(d.dot(u)) > kHalfLong + box_half.x() * std::abs(u.x()) + box_half.y() * std::abs(u.y())) return false;
  if (std::abs(d.dot(v)) > kHalfWide + box_half.x() * std::abs(v.x()) + box_half.y() * std::abs(v.y())) return false;
  return true;
}

}  // namespace m2r::planner::test
