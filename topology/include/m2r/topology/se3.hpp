#pragma once
// Rigid-body algebra used across m2r: SE(3) poses, twists and wrenches.
//
// Conventions (docs/conventions.md):
//  * A pose T_a_b (Eigen::Isometry3d) maps coordinates in frame b to frame a.
//  * A twist is V = [v; w] (linear first, as in the paper), a wrench F = [f; n].
//  * Ad_T maps a twist expressed in frame b to frame a when T = T_a_b:
//      Ad_T = [[R, p^ R], [0, R]].
//  * ad_V is the Lie bracket on twists: ad_V = [[w^, v^], [0, w^]], ad*_V = ad_V^T.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace m2r {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Skew-symmetric matrix of w: hat(w) * x == w.cross(x).
inline Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

/// Adjoint of T = T_a_b: a twist in b -> the same twist in a (6x6).
inline Matrix6d adjoint(const Eigen::Isometry3d& T) {
  Matrix6d ad;
  const Eigen::Matrix3d R = T.linear();
  ad.topLeftCorner<3, 3>() = R;
  ad.topRightCorner<3, 3>() = hat(T.translation()) * R;
  ad.bottomLeftCorner<3, 3>().setZero();
  ad.bottomRightCorner<3, 3>() = R;
  return ad;
}

/// Lie bracket matrix ad_V (6x6) of a twist V = [v; w].
inline Matrix6d adTwist(const Vector6d& V) {
  Matrix6d ad;
  const Eigen::Matrix3d wh = hat(V.tail<3>());
  ad.topLeftCorner<3, 3>() = wh;
  ad.topRightCorner<3, 3>() = hat(V.head<3>());
  ad.bottomLeftCorner<3, 3>().setZero();
  ad.bottomRightCorner<3, 3>() = wh;
  return ad;
}

/// Rotation by `angle` (rad) about the unit vector `axis`.
inline Eigen::Matrix3d rotation(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

/// exp of the twist s*theta for a revolute twist s = [-w x p; w] with |w| = 1:
/// rotation by theta about the line through p along w.
inline Eigen::Isometry3d expRevolute(const Eigen::Vector3d& w, const Eigen::Vector3d& p, double theta) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation(w, theta);
  T.translation() = p - T.linear() * p;
  return T;
}

/// Pose from a translation and roll-pitch-yaw angles (URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)).
inline Eigen::Isometry3d poseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  // Quarter turns given as 1.5707963267948966 should give exact zeros, not 6e-17, so that lattice
  // positions read and compare exactly.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (std::abs(T.linear()(r, c)) < 1e-15) T.linear()(r, c) = 0.0;
  T.translation() = xyz;
  return T;
}

/// Roll-pitch-yaw of a rotation matrix (inverse of poseFromXyzRpy's rotation; pitch in [-pi/2, pi/2]).
Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R);

/// Spatial inertia (6x6, for twists [v; w]) of a body of mass m whose COM is at c and whose rotational
/// inertia about the COM is Jc, all expressed in the same frame.
inline Matrix6d spatialInertia(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& Jc) {
  Matrix6d I;
  const Eigen::Matrix3d ch = hat(c);
  I.topLeftCorner<3, 3>() = m * Eigen::Matrix3d::Identity();
  I.topRightCorner<3, 3>() = -m * ch;
  I.bottomLeftCorner<3, 3>() = m * ch;
  I.bottomRightCorner<3, 3>() = Jc - m * ch * ch;
  return I;
}

}  // namespace m2r
