#pragma once
// Connection structures of identical modules and their canonical form (docs/enumeration.md §1, §3).
//
// A tree description is a rooted plane tree: the root is the one module whose active face is free; every
// other module docks its active face onto a passive face of its parent with an orientation N. Modules are
// numbered in preorder (children in the module file's order of passive faces), so a description has no
// module labels left: two labelled assemblies with the same structure give the same description.
//
// Its *code* is the preorder sequence of slot bytes, one per passive face of every module: 0 for a free
// face, 1 + N for a child docked there, followed at once by the child's own slots. Two descriptions are the
// same robot when a relabelling and a re-description of modules by symmetries of the module
// (symmetry.hpp) maps one onto the other; the canonical code is the lexicographically smallest code over
// all those re-descriptions, computed bottom-up (each module's best code for each of its own symmetries
// depends only on its subtree). The canonical description is the one whose plain code is the canonical code.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "m2r/topology/assembly.hpp"
#include "m2r/topology/symmetry.hpp"

namespace m2r {

/// A tree of modules in preorder. parent[0] = -1; parent[i] < i for i > 0; dock[i] is the dock of module
/// i's active face onto passive face dock[i].face of parent[i] (dock[0] unused).
struct TreeDescription {
  std::vector<int> parent;
  std::vector<DockLabel> dock;
  int size() const { return static_cast<int>(parent.size()); }
  bool operator==(const TreeDescription&) const = default;
};

/// A single-loop assembly: a tree plus the dock of the root's active face onto passive face `closing.face`
/// of module `closing_module`.
struct RingDescription {
  TreeDescription tree;
  int closing_module = -1;
  DockLabel closing;
};

/// One labelled dock: the active face of module `active` onto `face` of module `passive`, orientation N.
struct LabelledDock {
  int active = -1, passive = -1;
  DockLabel label;
};

/// The assembly's dock for a labelled one (C0 of `active` on `label.face` of `passive`, orientation `label.orientation`).
inline Connection connectionOf(const LabelledDock& d) {
  Connection c;
  c.active = d.active;
  c.passive = d.passive;
  c.face = d.label.face;
  c.orientation = d.label.orientation;
  return c;
}

using Code = std::vector<std::uint8_t>;

/// Passive faces of a module type in file order: slot j of a module is face passiveFaces(spec)[j].
std::vector<int> passiveFaces(const ModuleSpec& spec);

/// The tree of `n` modules given by `docks` (exactly n-1 docks, one module with a free active face, every
/// passive face used at most once, connected), renumbered in preorder. Throws std::invalid_argument
/// otherwise. If `order` is not null it receives, for each preorder position, the original module index.
TreeDescription treeFromDocks(const ModuleSpec& spec, int n, const std::vector<LabelledDock>& docks,
                              std::vector<int>* order = nullptr);
/// The description of a tree assembly (its base and pose are not part of it).
TreeDescription treeFromAssembly(const Assembly& assembly);
/// The labelled docks of a description (module i is preorder position i).
std::vector<LabelledDock> docksOf(const TreeDescription& tree);

/// Plain code of a description (see the header comment); 3·n bytes for a module with 3 passive faces.
Code plainCode(const ModuleSpec& spec, const TreeDescription& tree);
/// The code as text: '-' for a free face, the digit N for a child (docs/enumeration.md §1). Example, two
/// modules, the second on C1 of the first with N = 0: "0-----".
std::string slotString(const Code& code);
/// Parses slotString() output back into a description. Throws InputError naming the offending character.
TreeDescription parseSlotString(const ModuleSpec& spec, const std::string& text);

/// Builds the assembly of a tree (ids m1..mn in preorder, connections in preorder) with the given base
/// (preorder index) and base pose, validated by finalizeAssembly().
Assembly treeAssembly(std::shared_ptr<const ModuleSpec> spec, const TreeDescription& tree, int base,
                      const Eigen::Isometry3d& T_world_base, const std::string& name);
/// Same for a ring: the closing dock comes last.
Assembly ringAssembly(std::shared_ptr<const ModuleSpec> spec, const RingDescription& ring,
                      const Eigen::Isometry3d& T_world_base, const std::string& name);

/// Re-describes module m of a labelled dock list by symmetry element g[m] (g.size() = number of modules).
std::vector<LabelledDock> applySymmetries(const ModuleSymmetryGroup& group, const std::vector<LabelledDock>& docks,
                                          const std::vector<int>& g);

/// Canonical forms of trees and rings for one module type. Holds scratch buffers: one per thread. Keeps a
/// reference to `spec` (which must outlive it) and a copy of `group`.
class CanonicalForm {
 public:
  CanonicalForm(const ModuleSpec& spec, const ModuleSymmetryGroup& group);

  /// Canonical code of the tree's isomorphism class.
  const Code& canonicalCode(const TreeDescription& tree);
  /// True when plainCode(tree) is the canonical code (the tree is its class's representative).
  bool isCanonical(const TreeDescription& tree);
  /// The representative of the tree's class.
  TreeDescription canonicalTree(const TreeDescription& tree);
  /// Canonical code of a ring's isomorphism class: the smallest canonical code of the trees obtained by
  /// removing one loop dock (each loop module's active dock in turn).
  Code ringCode(const RingDescription& ring);
  /// True when plainCode(ring.tree) is ringCode(ring) (the ring is its class's representative).
  bool isCanonicalRing(const RingDescription& ring);

  /// Bottom-up minimum codes of `tree` for each symmetry element h of its root: rootCode(h) is the
  /// smallest code with the root re-described by element h.
  void computeRootCodes(const TreeDescription& tree);
  Code rootCode(int h) const;

 private:
  const std::uint8_t* code(int v, int h) const { return codes_.data() + (static_cast<size_t>(v) * H_ + static_cast<size_t>(h)) * L_; }
  std::uint8_t* code(int v, int h) { return codes_.data() + (static_cast<size_t>(v) * H_ + static_cast<size_t>(h)) * L_; }
  void plainInto(const TreeDescription& t, Code& out) const;

  const ModuleSpec& spec_;
  ModuleSymmetryGroup group_;                     // a copy: small, and callers may pass a temporary
  std::vector<int> slot_face_;                   // slot -> face index
  std::vector<int> face_slot_;                   // face index -> slot (-1 for the active face)
  std::vector<std::vector<int>> inv_slot_;       // [h][new slot] -> old slot
  size_t H_ = 1, L_ = 0;                          // group order; code capacity per (module, h)
  int n_ = 0;
  // Scratch, reused across calls.
  std::vector<std::uint8_t> codes_;               // [module][h] -> L_ bytes, the first len_[module] used
  std::vector<int> len_;                          // code length of each module's subtree
  std::vector<int> children_;                     // [module * slots + slot] -> child or -1
  Code canonical_, plain_;
};

}  // namespace m2r
