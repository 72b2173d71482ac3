#pragma once
// The sequence search's duplicate detection (docs/planner.md, "The search"): a text of a world's docks,
// motor angles and inert modules. Two states get the same relabelled() text when one is the other with its
// modules relabelled (modules are identical) and re-described by elements of the module's symmetry group
// (symmetry.hpp: the same robot, its faces renamed, its docks' N and its motor angles read otherwise), so
// the search treats them as one state. Tested against a brute force over every relabelling and
// re-description (tests/planner/state_key_test.cpp).
//
// Where the logic meets topology's CanonicalForm (canonical.hpp): both take, bottom-up, each module's
// smallest text for each of its own symmetry elements. The enumeration's codes are fixed-length byte strings
// of dock structure alone; these texts also carry a motor angle and an inert mark per module, forests of
// several trees and docks whose free module is not chosen yet ('?', a predicted key), which is why they are
// written here.
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "m2r/topology/assembly.hpp"
#include "m2r/topology/symmetry.hpp"

namespace m2r::planner {

class StateKey {
 public:
  /// `joint_grid`: the angles the search turns joints to. An element that reads the motor angle as -alpha
  /// (axis_sign -1; M²rBot's half turn) is applied only when the grid and the joint's range are symmetric
  /// about 0: otherwise a re-described state would have other moves (a grid value v turns it to the
  /// physical -v), and merging it with the original could lose a plan.
  StateKey(const ModuleSpec& spec, const ModuleSymmetryGroup& group, const std::vector<double>& joint_grid);

  /// Docks and angles (to 10⁻⁶ rad) by module index: the same text only for the same labelled state.
  std::string labelled(const std::vector<Connection>& connections, const std::vector<double>& alpha) const;

  /// Up to relabelling and re-description. Each tree is written from its root (the one module whose C0 is
  /// free) as its smallest text over the root's elements; a module's text under element g is its angle read
  /// through g (and 'i' when inert), then, in the order of its faces' names under g, what is docked at each
  /// (face, N under both modules' elements, the child's smallest text over its elements). A connection whose
  /// active module is -1 (a dock predicted before its free module is chosen) is written '?'. The trees'
  /// texts are sorted. A component with a cycle (a ring: no free C0) is written by labelled(), so relabelled
  /// or re-described copies of a ring stay separate keys (more search, never a missed plan). `inert` may be
  /// empty (none).
  std::string relabelled(const std::vector<Connection>& connections, const std::vector<double>& alpha,
                         const std::vector<char>& inert = {}) const;

  /// Up to re-description only, module indices kept, with each module's attitude `up` (world up in its
  /// frame 0, read in the re-described frame M·G as G^T·up; to 10⁻⁶): the relaxed search's key, whose states
  /// differ by which index is where (docs/planner.md, "The relaxed search"). A ring is written by labelled()
  /// with its modules' `up` as they are.
  std::string redescribed(const std::vector<Connection>& connections, const std::vector<double>& alpha,
                          const std::vector<Eigen::Vector3d>& up) const;

  /// The group elements relabelled() and redescribed() apply (indices into the group's elements; 0, the identity, first).
  const std::vector<int>& elements() const { return elements_; }

 private:
  // The trees of the forest, each as its smallest text (a module's own part written by `module`(out, u, g)),
  // sorted; then the rings' modules, written by `rings`(key, docks, angles, in_ring).
  std::string write(const std::vector<Connection>& connections, const std::vector<double>& alpha,
                    const std::function<void(std::string&, int, int)>& module,
                    const std::function<void(std::string&, const std::vector<Connection>&, const std::vector<double>&,
                                             const std::vector<char>&)>& rings) const;

  ModuleSymmetryGroup group_;
  int num_faces_ = 0;
  std::vector<int> elements_;
};

}  // namespace m2r::planner
