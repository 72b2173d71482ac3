#include "m2r/topology/docking.hpp"

#include <cmath>

namespace m2r {
namespace {
// Quarter turns should give exact 0 entries (not 6e-17) so that lattice cells, Table 1 and printed
// poses compare and read exactly.
void snapTinyToZero(Eigen::Isometry3d& T) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      if (std::abs(T.linear()(r, c)) < 1e-15) T.linear()(r, c) = 0.0;
    if (std::abs(T.translation()(r)) < 1e-15) T.translation()(r) = 0.0;
  }
}
}  // namespace

Eigen::Isometry3d T_activeFace_passiveFace(const ModuleSpec& spec, int orientation) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation(Eigen::Vector3d::UnitZ(), orientation * spec.orientation_step) *
               rotation(Eigen::Vector3d::UnitX(), M_PI);
  snapTinyToZero(T);
  return T;
}

Eigen::Isometry3d T_active_passive(const ModuleSpec& spec, int passive_face, int orientation) {
  const FaceSpec& A = spec.face(spec.activeFace());
  const FaceSpec& P = spec.face(passive_face);
  Eigen::Isometry3d T = A.T_frame_face * T_activeFace_passiveFace(spec, orientation) * P.T_frame_face.inverse();
  snapTinyToZero(T);
  return T;
}

}  // namespace m2r
