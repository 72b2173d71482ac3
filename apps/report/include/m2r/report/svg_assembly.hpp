#pragma once
// Pictures of assemblies: every collision box of every module frame as a shaded solid, seen
// orthographically (isometric by default), returned as an SVG document in a std::string.
//
// Colours: one hue per module (paletteColor(module index)); U_a (frame 0) in a light tone, U_b (frame 1)
// in a full tone of that hue. Sides are shaded by a light from the viewer's upper left. Frame axes are
// x red, y green, z blue. Everything that a solid would hide (axes, the joint axis) is drawn faint.
#include <string>
#include <vector>

#include "m2r/report/assembly_scene.hpp"
#include "m2r/report/svg_common.hpp"

namespace m2r::report {

/// One view of the assembly: a panel of the picture.
struct AssemblyView {
  Eigen::Vector3d toward_viewer = Eigen::Vector3d(1, 1, 1);  ///< world frame, scene to viewer
  std::string caption;                                       ///< printed under the panel ("" = none)
};

/// A force acting at a world point, drawn as an arrow whose tip is at the point (a floor contact force
/// pushes the robot from below: the arrow comes up out of the floor), docs/statics.md.
struct ForceArrow {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  ///< where it acts, m
  Eigen::Vector3d force = Eigen::Vector3d::Zero();    ///< world frame, N
};

struct AssemblyDrawOptions {
  std::vector<AssemblyView> views = {AssemblyView{}};  ///< panels, left to right (at least one)
  double pixels_per_metre = 1000;  ///< drawing scale (px per m); reduced to honour the limits below
  double max_panel_width = 900;    ///< px
  double max_panel_height = 700;   ///< px
  /// Module ids on the largest visible side of each module (module and face labels are left out when a
  /// module edge is drawn shorter than 14 px: they would hide the cubes).
  bool module_labels = true;
  /// Frame names instead ("U_a", "U_b" for a single module, "m1.a" otherwise), on each frame's largest
  /// visible side; replaces module_labels.
  bool frame_labels = false;
  bool face_labels = false;        ///< C0..C3 (the spec's face names) on visible faces, with their outline
  bool frame_axes = false;         ///< x/y/z arrows of U_a (solid) and U_b (thin) of every module
  bool axis_labels = false;        ///< "x_a", "y_b", ... at the arrow tips (readable for a single module)
  bool joint_axes = false;         ///< each module's joint axis, dash-dotted, with a +alpha arrow
  bool floor_grid = true;          ///< the floor z = 0 with lattice lines of pitch l (edge) between cells
  bool shadows = true;             ///< vertical shadows of the boxes on the floor
  bool legend = true;              ///< module colour swatches (U_a / U_b) under the panels
  std::string title;               ///< printed above the panels ("" = none)
  /// Force arrows (group "forces", one "force" group per entry with data-point and data-force in SI
  /// units; a zero force is a small dot). Their length is force * metres_per_newton, in the scene's metres.
  std::vector<ForceArrow> forces;
  /// Arrow length per newton, m/N; <= 0: the largest force is drawn 1.5 module edges long. The legend
  /// (when `forces` is not empty) shows a scale arrow of a round number of newtons.
  double metres_per_newton = 0;
  /// The floor's outline under the footprint as a dark line ("floor-line"), visible edge-on in side views
  /// where the grid is not drawn.
  bool floor_line = false;
  std::vector<std::string> notes;  ///< lines printed under the legend ("legend-note" class)
  /// Palette index of each module (assembly order) for its hue; empty or too short: the module index. A
  /// part of a larger scene keeps its modules' scene colours this way (the plan report, svg_scene.hpp).
  std::vector<int> colors;
};

/// Draws the assembly at the poses in `data` (after forwardKinematics). The viewBox fits every drawn
/// element with a margin; coordinates are px, y down. Throws std::invalid_argument for no views or a zero
/// view direction.
std::string drawAssemblySvg(const KinematicTree& tree, const KinematicsData& data,
                            const AssemblyDrawOptions& options = {});

/// One panel with its own joint vector (motor angles alpha, rad, assembly order).
struct AssemblyPanel {
  Eigen::VectorXd alpha;
  AssemblyView view;
};

/// Draws several panels, each at its own joint vector (options.views is ignored).
std::string drawAssemblyPanelsSvg(const KinematicTree& tree, const std::vector<AssemblyPanel>& panels,
                                  const AssemblyDrawOptions& options = {});

/// Tone of a module frame in the drawings: paletteColor(module), light for frame 0 (U_a), full for frame 1.
Rgb frameTone(int module, int frame);

}  // namespace m2r::report
