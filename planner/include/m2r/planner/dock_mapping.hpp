#pragma once
// Which docks a mapping of modules can keep (docs/planner.md, "The search: which docks to keep, which to
// change"): the bound behind the sequence search's heuristic, and the isomorphism that names the goal
// position of every physical module in a finished plan.
//
// Modules are identical and each may be re-described by an element of the module's symmetry group H
// (topology/symmetry.hpp). A mapping sends current module u to goal module pi(u) re-described by g_u; a
// current dock (a -> p, label d) is KEPT when the goal has the dock (pi(a) -> pi(p), act(g_a, g_p, d)).
// K = the most docks any bijective mapping keeps. Every plan undocks at least |E_cur| - K docks and docks
// at least |E_goal| - K, so h = |E_cur| + |E_goal| - 2K is a lower bound on docks + undocks.
//
// Exact K is a maximum common sub-configuration problem. keptRelaxed() computes an upper bound K_r >= K
// in O(n_cur n_goal |H|^2 p): injectivity is enforced inside each connected group of kept docks (a
// module's children sit on distinct passive faces and map to distinct goal faces, so a kept subtree is
// mapped injectively), not across groups. h with K_r is therefore still a lower bound, and it is consistent:
// adding or removing one dock changes K_r by at most one (docs/planner.md gives the argument).
#include <optional>
#include <vector>

#include "m2r/topology/canonical.hpp"

namespace m2r::planner {

/// A mapping of current modules onto goal modules: goal_of[u] = pi(u), element[u] = g_u (index into H).
struct ModuleMapping {
  std::vector<int> goal_of;
  std::vector<int> element;
};

/// Docks of `current` kept by `mapping` onto `goal` (see the header comment).
int keptDocks(const ModuleSymmetryGroup& group, const std::vector<LabelledDock>& current,
              const std::vector<LabelledDock>& goal, const ModuleMapping& mapping);

/// The exact K by brute force over every permutation and every symmetry assignment: (n! |H|^n) mappings,
/// for tests (n <= 6). Throws std::invalid_argument for n > 8.
int keptExactBruteForce(const ModuleSymmetryGroup& group, int n, const std::vector<LabelledDock>& current,
                        const std::vector<LabelledDock>& goal);

/// The relaxed bound K_r >= K for one goal, evaluated for many current dock sets (the search's heuristic).
/// Holds scratch buffers: one per thread.
class DockMapper {
 public:
  /// `goal`: the goal's docks over goal modules 0..n-1 (trees or rings: every module docks its active face
  /// at most once and every passive face holds at most one module).
  DockMapper(const ModuleSymmetryGroup& group, int num_faces, int n, const std::vector<LabelledDock>& goal);

  /// K_r for a current dock set over modules 0..n-1. A current loop (a cycle of docks) adds its closing
  /// dock to K_r unconditionally (the cycle is cut there for the tree recursion), which keeps K_r >= K.
  int keptRelaxed(const std::vector<LabelledDock>& current);
  /// The most docks ONE connected group of current docks can keep (computed by the last keptRelaxed()):
  /// the exact maximum common connected sub-configuration of the current trees and the goal. Loops of the
  /// current configuration are cut as in keptRelaxed() and not counted here.
  int keptConnected() const { return connected_; }
  /// |E_cur| + |E_goal| - 2 K, never negative, with K = K_r; when the goal has at most one assembly with
  /// docks, K = min(K_r, keptConnected() + current loops). The second bound holds for the sequence search's
  /// action model, in which two assemblies of several modules never merge (only single modules drive and
  /// dock): docks never undocked that end in one goal assembly form one connected subtree of one current
  /// assembly (docs/planner.md, "The bound").
  int lowerBound(const std::vector<LabelledDock>& current);
  /// The assignment the last keptRelaxed() call chose: every current module's (goal module, element), not
  /// necessarily injective across kept groups.
  const ModuleMapping& relaxedAssignment() const { return assignment_; }

  int goalDocks() const { return static_cast<int>(goal_.size()); }

 private:
  void reconstruct(int u, int v, int g);

  const ModuleSymmetryGroup& group_;
  int num_faces_ = 0, n_ = 0, H_ = 1;
  std::vector<LabelledDock> goal_;
  std::vector<int> goal_child_;          // [v * num_faces + face] -> goal module docked there, -1
  std::vector<int> goal_orientation_;    // same index -> its N
  // Scratch.
  std::vector<int> parent_, order_;
  std::vector<DockLabel> label_;
  std::vector<std::vector<int>> children_;
  std::vector<int> M_;                   // [(u * n + v) * H + g]
  std::vector<int> C_;                   // same index: one connected kept subtree rooted at u
  int connected_ = 0, loops_ = 0;
  bool single_goal_assembly_ = true;
  std::vector<int> F_, bestV_, bestG_;
  ModuleMapping assignment_;
};

/// A mapping that keeps every current dock and sends the current configuration onto the goal exactly (the
/// two are the same robot up to relabelling and symmetry), or nullopt. Components are matched one by one
/// (a tree by its root, the one module with a free active face; a ring by each of its cycle docks cut in
/// turn), modules in preorder with backtracking over the symmetry elements: for the small n of a plan.
std::optional<ModuleMapping> findIsomorphism(const ModuleSymmetryGroup& group, int num_faces, int n,
                                             const std::vector<LabelledDock>& current,
                                             const std::vector<LabelledDock>& goal);

}  // namespace m2r::planner
