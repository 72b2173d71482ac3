#pragma once
// A top view of a floor scene as an SVG document: the floor rectangle, box obstacles, the footprint of
// every module frame (the vertical projection of its collision boxes), drive paths as polylines, arrows and
// pose markers (docs/planner.md, "Using it"). World x points right and world y up on the picture; one
// metre is as long on both axes.
//
// Colours follow the assembly drawings (svg_assembly.hpp): one hue per module (paletteColor(color)), U_a
// light and U_b full (frameTone()). Highlighted modules get a thick dark outline. Elements carry classes
// and data attributes in SI units so that tests and other tools can read the picture back:
//   <g class="map" data-world="x_min y_min x_max y_max" data-scale="px per m" data-origin="px_x px_y">
//   polygon.floor, polygon.obstacle[data-name], polygon.footprint[data-module, data-frame, data-z],
//   polyline.drive-path[data-module], polyline.heading[data-module] (from the module's centre towards its
//   active face, the drive's forward direction for M²rBot), g.arrow, g.pose-marker[data-pose="x y yaw"].
// A world point (x, y) is at px (origin_x + scale x, origin_y - scale y).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "m2r/topology/module_spec.hpp"

namespace m2r::report {

/// One module at its pose: both frames in the world (U_a = frame 0, U_b = frame 1).
struct TopViewModule {
  std::string id;
  std::array<Eigen::Isometry3d, 2> T_world_frame = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  int color = 0;           ///< palette index (the module's index in the scene)
  bool highlight = false;  ///< drawn with a thick outline (the module that moves or docks)
};

/// A box standing on the floor: centre and full edge lengths (m), turned by yaw (rad) about world z.
struct TopViewObstacle {
  std::string name;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double yaw = 0;
};

/// A path on the floor: poses [x, y, yaw] (m, rad) joined by straight lines.
struct TopViewPath {
  std::string module;      ///< the module that travels it (data-module)
  std::vector<Eigen::Vector3d> poses;
  bool dashed = false;     ///< e.g. the straight docking approach
  std::string color = "#c2185b";
};

/// An arrow on the floor from `from` to `to` (m), with a label at its tip.
struct TopViewArrow {
  Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::Zero();
  std::string label;
  std::string color = "#1565c0";
};

/// A pose marker: a small triangle at (x, y) pointing along yaw, with a label.
struct TopViewPose {
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();
  std::string label;
  std::string color = "#2e7d32";
};

struct SceneTopView {
  const ModuleSpec* spec = nullptr;  ///< the module type of every module (required)
  double floor_x = 4, floor_y = 4;   ///< the floor rectangle [-x/2, x/2] x [-y/2, y/2], m
  std::vector<TopViewObstacle> obstacles;
  std::vector<TopViewModule> modules;
  std::vector<TopViewPath> paths;
  std::vector<TopViewArrow> arrows;
  std::vector<TopViewPose> poses;
  std::string title;                 ///< "" = none
  std::vector<std::string> notes;    ///< lines under the map
  /// Fit the map to what is drawn (modules, paths, arrows, poses, obstacles) plus `zoom_margin` m, clipped to
  /// the floor; false: the whole floor.
  bool zoom = true;
  double zoom_margin = 0.08;
  double max_width = 560, max_height = 420;  ///< px of the map
  bool module_labels = true;         ///< module ids on their U_a footprint (when it is at least 14 px wide)
  bool scale_bar = true;
};

/// The footprint of one module frame at a pose: the convex hull (counter-clockwise, seen from above) of the
/// vertical projections of every vertex of the frame's collision boxes (full size), m.
std::vector<Eigen::Vector2d> frameFootprint(const ModuleSpec& spec, int frame, const Eigen::Isometry3d& T_world_frame);

/// Convex hull of points in the plane, counter-clockwise, no collinear vertices (Andrew's monotone chain).
std::vector<Eigen::Vector2d> convexHull2d(std::vector<Eigen::Vector2d> points);

/// Draws the top view. Throws std::invalid_argument without a spec, for a non-positive floor size or
/// non-finite poses.
std::string drawSceneTopView(const SceneTopView& view);

}  // namespace m2r::report
