// The lattice tables of the enumeration, built once per request from the module file: for every lattice
// rotation of a parent and every passive slot, the child's cell offset and rotation, the gauge of each
// dock, the dock that closes a ring (docs/enumeration.md §4, §6). Every dock must move the child by
// exactly one cell with a lattice rotation: that is what keeps the search's cell indices in its grid.
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "enumeration_internal.hpp"
#include "m2r/topology/docking.hpp"
#include "m2r/topology/errors.hpp"

namespace m2r::detail {

namespace {

// `v` (units of edge) as an integer vector when it is one unit lattice step, else throws naming the dock.
Eigen::Vector3i unitStep(const ModuleSpec& spec, const Eigen::Vector3d& v, int face, int N, const char* what) {
  const Eigen::Vector3d r = v.array().round().matrix();
  const Eigen::Vector3i step(static_cast<int>(r.x()), static_cast<int>(r.y()), static_cast<int>(r.z()));
  if ((v - r).cwiseAbs().maxCoeff() > 1e-9 || step.cwiseAbs().sum() != 1) {
    std::ostringstream os;
    os << "the dock onto face " << spec.face(face).name << " with orientation " << N << " puts " << what << " at ("
       << v.x() << ", " << v.y() << ", " << v.z() << ") edges = " << (v * spec.edge).transpose()
       << " m, expected one neighbouring lattice cell (edge " << spec.edge
       << " m): the faces must lie on the module's cube (docs/module-model.md)";
    throw InputError(spec.source, 0, os.str());
  }
  return step;
}

}  // namespace

void buildLatticeTables(Enumerator::Impl& t, const ModuleSpec& spec, const ModuleSymmetryGroup& group, int n) {
  t.n = n;
  t.slot_face = passiveFaces(spec);
  t.p = static_cast<int>(t.slot_face.size());
  if (t.p < 1 || t.p > kMaxSlots)
    throw InputError(spec.source, 0, "enumeration supports 1 to " + std::to_string(kMaxSlots) + " passive faces, the module has " + std::to_string(t.p));
  t.orients.clear();
  for (int f : t.slot_face) {
    std::vector<int> o = spec.face(f).orientations;
    std::sort(o.begin(), o.end());
    o.erase(std::unique(o.begin(), o.end()), o.end());
    if (o.empty() || o.front() < 0 || o.back() >= kMaxOrient)
      throw InputError(spec.source, 0, "face " + spec.face(f).name + ": enumeration supports orientations 0.." +
                                           std::to_string(kMaxOrient - 1) + " (quarter turns)");
    t.orients.push_back(o);
  }
  t.S = 2 * n + 3;
  t.S2 = t.S * t.S;
  t.origin = (n + 1) * (1 + t.S + t.S2);
  const auto& rots = latticeRotations();
  auto lin = [&](const Eigen::Vector3i& v) { return v.x() + t.S * v.y() + t.S2 * v.z(); };
  const double l = spec.edge;
  std::optional<Eigen::Vector3i> c0;
  for (int j = 0; j < t.p; ++j) {
    const int face = t.slot_face[static_cast<size_t>(j)];
    std::optional<Eigen::Vector3i> off_j;
    for (int N : t.orients[static_cast<size_t>(j)]) {
      const Eigen::Isometry3d T_ap = T_active_passive(spec, face, N);
      const Eigen::Isometry3d T_pc = T_ap.inverse();
      const int rc = latticeRotationIndex(T_pc.linear());
      if (rc < 0)
        throw InputError(spec.source, 0, "the dock onto face " + spec.face(face).name + " with orientation " +
                                             std::to_string(N) + " turns the child by a rotation that is not a lattice rotation");
      const Eigen::Vector3i off = unitStep(spec, T_pc.translation() / l, face, N, "the child");
      const Eigen::Vector3i front = unitStep(spec, T_ap.translation() / l, face, N, "the module in front of the active face");
      if ((off_j && *off_j != off) || (c0 && *c0 != front))
        throw InputError(spec.source, 0, "the docks onto face " + spec.face(face).name +
                                             " do not agree on the child's cell: the faces must lie on the module's cube");
      off_j = off;
      c0 = front;
      for (int r = 0; r < 24; ++r) {
        t.offset[r][j] = rots[r] * off;
        t.delta[r][j] = lin(t.offset[r][j]);
        t.child_rot[r][j][N] = static_cast<std::int8_t>(latticeRotationProduct(r, rc));
      }
      // Gauge: N is the smallest orientation the child's symmetries can give this dock.
      int best = N;
      for (int h = 0; h < group.order(); ++h) best = std::min(best, group.act(h, 0, {face, N}).orientation);
      t.gauge_ok[j][N] = best == N;
    }
  }
  for (int r = 0; r < 24; ++r) {
    t.c0_delta[r] = lin(rots[r] * *c0);
    t.close_dock[r] = {-1, 0};
  }
  // A module w in front of an active face closes a loop when its pose relative to the active module is a dock.
  for (int j = 0; j < t.p; ++j)
    for (int N : t.orients[static_cast<size_t>(j)]) {
      const int r = latticeRotationIndex(T_active_passive(spec, t.slot_face[static_cast<size_t>(j)], N).linear());
      if (t.close_dock[r].face < 0) t.close_dock[r] = {t.slot_face[static_cast<size_t>(j)], N};
    }
}

bool boxesInsideCells(const ModuleSpec& spec) {
  const double half = spec.edge / 2;
  for (const FrameSpec& f : spec.frames)
    for (const Box& b : f.boxes) {
      const Eigen::Vector3d hi = b.center.cwiseAbs() + (b.size / 2).array().matrix() -
                                 Eigen::Vector3d::Constant(spec.collision_margin);
      if (hi.maxCoeff() >= half - 1e-12 * spec.edge) return false;
    }
  return true;
}

}  // namespace m2r::detail
