#pragma once
// The symmetry group of a module type, derived from its module file (docs/enumeration.md §2).
//
// A symmetry is a proper rotation G of the cubic lattice about the module origin that maps the module onto
// itself: every face onto a face of the same frame and role (and its allowed orientations onto allowed
// orientations), the joint axis onto itself up to sign (the axis line onto itself), each frame's centre of
// mass and inertia onto themselves and each frame's collision boxes onto that frame's boxes. Replacing a
// module by its copy rotated by G ("re-describing it in the frame M' = M·G") changes the names of its faces
// and the orientation numbers of its docks but not the robot. Reflections are never symmetries: mirror
// images are different robots.
#include <array>
#include <string>
#include <vector>

#include "m2r/topology/module_spec.hpp"

namespace m2r {

/// The 24 proper rotations of the cube, as integer matrices with entries in {-1, 0, 1}. Index 0 is the
/// identity; the order is fixed (lexicographic in the row-major entries after the identity).
const std::array<Eigen::Matrix3i, 24>& latticeRotations();
/// Index of R in latticeRotations(), or -1 when R is not a lattice rotation (entries compared within tol).
int latticeRotationIndex(const Eigen::Matrix3d& R, double tol = 1e-9);
/// Index of latticeRotations()[a] * latticeRotations()[b].
int latticeRotationProduct(int a, int b);
/// Index of the inverse (transpose) of latticeRotations()[a].
int latticeRotationInverse(int a);

/// A dock as the enumeration sees it: the active face of one module onto passive face `face` of another,
/// orientation N.
struct DockLabel {
  int face = -1;
  int orientation = 0;
  bool operator==(const DockLabel&) const = default;
};

/// One symmetry of the module.
struct ModuleSymmetry {
  int rotation = 0;            ///< index into latticeRotations(): G, in the module frame, about its origin
  std::vector<int> face_map;   ///< face f of the module is called face_map[f] in the frame M·G
  int axis_sign = +1;          ///< G·axis = axis_sign·axis (so the motor angle reads axis_sign·alpha in M·G)
};

/// The symmetry group of a module type, with its action on docks.
struct ModuleSymmetryGroup {
  std::vector<ModuleSymmetry> elements;  ///< elements[0] is the identity
  /// Every other lattice rotation with the first reason it is not a symmetry (for docs and tests).
  std::vector<std::pair<int, std::string>> rejected;
  int num_faces = 0;
  int max_orientation = 0;  ///< 1 + the largest orientation number any passive face allows

  int order() const { return static_cast<int>(elements.size()); }
  /// The same dock after re-describing the active module by element `g_active` and the passive module by
  /// element `g_passive`: the (face, N) with T_active_passive(face, N) = G_a^-1 · T_active_passive(d) · G_p.
  DockLabel act(int g_active, int g_passive, DockLabel d) const {
    return table_[index(g_active, g_passive, d.face, d.orientation)];
  }

  // Filled by deriveModuleSymmetry().
  std::vector<DockLabel> table_;
  size_t index(int ga, int gp, int face, int n) const {
    return ((static_cast<size_t>(ga) * elements.size() + static_cast<size_t>(gp)) * static_cast<size_t>(num_faces) +
            static_cast<size_t>(face)) * static_cast<size_t>(max_orientation) + static_cast<size_t>(n);
  }
};

/// Derives the symmetry group of `spec` by testing all 24 lattice rotations against the module file (see
/// the header comment). Tolerances: positions 1e-9·edge, inertias 1e-9·|J|. Throws InputError (naming the
/// module file) when the module's docks do not keep modules on the cubic lattice of pitch `edge`, since
/// then neither lattice rotations nor the enumeration apply.
ModuleSymmetryGroup deriveModuleSymmetry(const ModuleSpec& spec);

/// Checks that every dock T_active_passive(face, N) of `spec` is a lattice rotation with a translation of
/// whole multiples of the edge. Throws InputError naming the module file and the first dock that is not.
void requireLatticeModule(const ModuleSpec& spec);

}  // namespace m2r
