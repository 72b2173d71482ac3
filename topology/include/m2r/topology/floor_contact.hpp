#pragma once
// An assembly resting on the floor: drop it vertically onto z = 0, collect what touches, judge whether it
// stands (docs/statics.md, "Resting on the floor").
#include <array>
#include <string>
#include <vector>

#include "m2r/topology/forward_kinematics.hpp"

namespace m2r {

/// What kind of geometry touches the floor.
enum class FloorFeature {
  Wheel,      ///< a wheel contact point of the module file (`wheels.contacts`)
  BoxCorner,  ///< a vertex of a collision box (full size, not shrunk by the collision margin)
};

/// One point of the assembly on the floor.
struct FloorContact {
  FloorFeature feature = FloorFeature::Wheel;
  int module = -1;  ///< module index, assembly order
  int frame = -1;   ///< 0 = a (U_a), 1 = b (U_b)
  int body = -1;    ///< link body holding that frame (tree order, KinematicTree::bodies)
  /// Wheel: index into spec.wheels.contacts. BoxCorner: 8 * box index (in the frame's `boxes`) + corner,
  /// corner bit k set = the + side along box axis k.
  int index = -1;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  ///< after resting (z within the tolerance of 0), m
  double mu = 0;    ///< Coulomb coefficient: spec.wheels.friction or spec.frame_friction
};

enum class FloorStatus {
  Stable,      ///< COM projection strictly inside the support polygon (margin > margin_tolerance)
  Tips,        ///< the support polygon has an area but the COM projection is not strictly inside it
  OnePoint,    ///< all contacts coincide: a point supports nothing
  Collinear,   ///< all contacts on one line: no area to stand on
  NoGeometry,  ///< the module type has neither wheel contacts nor boxes: nothing can touch the floor
};

/// A short lower-case name: "stable", "tips", "one point", "collinear", "no geometry".
const char* toString(FloorStatus status);

struct RestOnFloorRequest {
  /// A wheel point or box vertex within this height of the lowest one is in the contact set, m.
  double contact_tolerance = 1e-6;
  /// Stable needs margin > this, m; also the distance within which contacts count as collinear.
  double margin_tolerance = 1e-9;
  /// Settling, rad (0: off, the base attitude is kept). An assembly that does not stand after the drop is
  /// turned about what it tips on (its support line, the tipping edge, or its single point) the way its
  /// centre of mass goes down, until the next candidate touches the floor, and judged again; up to 8 such
  /// turns whose angles add up to at most this. What a joint turn does to a robot lying on the floor: the
  /// part that would go through the floor lifts the assembly onto an edge, and it rocks onto its next
  /// support (docs/statics.md, "Settling").
  double max_settle_tilt = 0;
};

struct RestOnFloorResult {
  FloorStatus status = FloorStatus::NoGeometry;
  bool stable = false;                                   ///< status == Stable
  std::string reason;                                    ///< one sentence for a user, for every status
  /// The base's frame 0 after resting: the assembly's T_world_base lowered by `drop` (and turned by the settling).
  Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();
  double drop = 0;                                       ///< how far the assembly moved down, m (< 0: up)
  double tilt = 0;                                       ///< the settling turns' angles added up, rad
  /// Module order, frame a before b, within a frame its wheel points before its box corners.
  std::vector<FloorContact> contacts;
  /// Support polygon: indices into `contacts`, counter-clockwise seen from above, no repeated or collinear
  /// vertex. 1 entry for OnePoint, the 2 ends for Collinear.
  std::vector<int> hull;
  Eigen::Vector3d p_world_com = Eigen::Vector3d::Zero(); ///< after resting, m
  /// Signed distance of the COM's floor projection to the support polygon's boundary, m: > 0 inside
  /// (distance to the nearest edge), < 0 outside (minus the distance to the polygon). For OnePoint and
  /// Collinear: minus the distance to the point or segment.
  double margin = 0;
  /// The support edge it tips about (indices into `contacts`), when not Stable: the hull edge nearest to
  /// the COM projection (of two edges meeting at the nearest vertex, the one whose line the projection is
  /// farther outside). Stable: the nearest edge. OnePoint: the point twice. NoGeometry: {-1, -1}.
  std::array<int, 2> edge = {-1, -1};
};

/// Rests the assembly of `tree` on the floor at motor angles `alpha` (rad, assembly order): forward
/// kinematics with the assembly's base attitude, then a vertical translation so that the lowest wheel point
/// or box vertex is at z = 0, then (request.max_settle_tilt > 0) the settling turns. `data` holds the rested poses afterwards (every pose and COM moved by
/// -drop along z). Expected outcomes (tipping, degenerate support) are statuses, never exceptions.
/// Throws std::invalid_argument when alpha has the wrong size, a tolerance is negative or not finite, or the
/// poses are not finite (an overflowing base pose: callers with user input check that first).
RestOnFloorResult restOnFloor(const KinematicTree& tree, KinematicsData& data, const Eigen::VectorXd& alpha,
                              const RestOnFloorRequest& request = {});

/// Floor-contact candidates of a module frame in that frame's coordinates: its wheel points (if it carries
/// the wheels), then its box vertices, with the FloorContact fields feature, frame, index and mu filled.
std::vector<FloorContact> frameFloorFeatures(const ModuleSpec& spec, int frame);

}  // namespace m2r
