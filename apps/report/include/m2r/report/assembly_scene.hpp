#pragma once
// The geometry behind the assembly drawings: an orthographic camera, the collision boxes of every module
// frame as world-space faces, back-face culling and a painter's order that is right for any set of convex,
// non-interpenetrating faces (not just a sort by depth).
#include <array>
#include <vector>

#include "m2r/topology/forward_kinematics.hpp"

namespace m2r::report {

/// Orthographic camera looking along -toward_viewer, with world +z pointing up on the picture whenever the
/// view is not straight down or up. View-plane coordinates are metres: x to the right, y up (SVG flips y).
struct OrthoCamera {
  /// `toward_viewer` (world frame, any length > 0) points from the scene to the viewer; (1, 1, 1) is the
  /// classic isometric view. Throws std::invalid_argument for a zero or non-finite vector.
  explicit OrthoCamera(const Eigen::Vector3d& toward_viewer = Eigen::Vector3d(1, 1, 1));

  Eigen::Vector3d right, up, toward_viewer;  ///< unit vectors in the world frame, right x up = toward_viewer

  /// Projection of a world point onto the view plane, m.
  Eigen::Vector2d project(const Eigen::Vector3d& p_world) const { return {p_world.dot(right), p_world.dot(up)}; }
  /// Distance along toward_viewer, m: larger is nearer the viewer.
  double depth(const Eigen::Vector3d& p_world) const { return p_world.dot(toward_viewer); }
};

/// One rectangular side of one collision box, facing the viewer.
struct SceneFace {
  int module = -1;  ///< module index (assembly order)
  int frame = -1;   ///< 0 = U_a, 1 = U_b
  int box = -1;     ///< box index within the frame's spec
  int side = -1;    ///< 0..5: the box's -x, +x, -y, +y, -z, +z side (box axes = frame axes)
  std::array<Eigen::Vector3d, 4> p_world;  ///< corners, m, counter-clockwise seen from outside the box
  std::array<Eigen::Vector2d, 4> p_view;   ///< projected corners, m, counter-clockwise in the view plane
  Eigen::Vector3d n_world = Eigen::Vector3d::Zero();  ///< outward unit normal
  double facing = 0;  ///< n_world . toward_viewer, in (0, 1]

  /// Depth (OrthoCamera::depth) of the face's plane at view-plane point `s`.
  double depthAt(const OrthoCamera& camera, const Eigen::Vector2d& s) const;
  /// True if view-plane point `s` lies inside the projected face, at least `inset` m from its edges.
  bool covers(const Eigen::Vector2d& s, double inset = 0) const;
};

/// Every visible box side of an assembly at one pose, back to front.
struct AssemblyScene {
  OrthoCamera camera;
  std::vector<SceneFace> faces;  ///< front-facing sides only, in painter's order (draw in this order)
  int culled = 0;                ///< back-facing sides dropped

  /// True if some face lies in front of world point `p` on the viewer's line of sight through it (by more
  /// than `tolerance` m of depth). Used to hide labels and axis segments that a solid would cover.
  bool occluded(const Eigen::Vector3d& p_world, double tolerance = 1e-6) const;
};

/// Builds the scene: every collision box of both frames of every module, at the poses in `data` (after
/// forwardKinematics), seen by `camera`.
AssemblyScene buildAssemblyScene(const KinematicTree& tree, const KinematicsData& data, const OrthoCamera& camera);

/// Painter's order for convex faces: face j is drawn after face i whenever their projections overlap and j
/// is nearer at a point of the overlap (Newell's test on the intersection's centroid); a topological sort
/// of that relation, farthest first among free faces. Cycles (only possible when solids interpenetrate)
/// are broken at the farthest face. Returns a permutation of 0..faces.size()-1.
std::vector<int> painterOrder(const std::vector<SceneFace>& faces, const OrthoCamera& camera);

/// Area (m^2, >= 0) and centroid of the intersection of two convex counter-clockwise polygons.
struct PolygonOverlap {
  double area = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
};
PolygonOverlap convexOverlap(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b);

}  // namespace m2r::report
