#pragma once
// Self-collision of an assembly at a joint vector (FCL): boxes of different modules must not overlap.
// Boxes shrink by the module file's collision_margin, so faces that touch (docked or merely adjacent in
// the lattice) are not a collision; the two frames of one module never count against each other.
#include <memory>
#include <vector>

#include "m2r/topology/forward_kinematics.hpp"

namespace m2r {

/// One overlapping pair of boxes.
struct CollisionPair {
  FrameRef frame_a, frame_b;
  int box_a = -1, box_b = -1;  ///< box index within the frame's spec
};

struct CollisionResult {
  bool collision = false;
  std::vector<CollisionPair> pairs;  ///< every overlapping pair (ordered by module, frame, box)
};

struct CollisionRequest {
  /// Stop at the first overlapping pair (enough for a yes/no answer).
  bool first_only = false;
};

/// Collision geometry of one tree, built once; check() may be called many times (not thread-safe:
/// one checker per thread).
class CollisionChecker {
 public:
  explicit CollisionChecker(const KinematicTree& tree);
  ~CollisionChecker();
  CollisionChecker(const CollisionChecker&) = delete;
  CollisionChecker& operator=(const CollisionChecker&) = delete;

  /// Self-collision at the poses in `data` (after forwardKinematics).
  CollisionResult check(const KinematicsData& data, const CollisionRequest& request = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Convenience: forward kinematics then check, for one joint vector.
CollisionResult checkSelfCollision(const KinematicTree& tree, const Eigen::VectorXd& alpha,
                                   const CollisionRequest& request = {});

}  // namespace m2r
