#pragma once
// Oracles for the enumeration tests, written independently of topology/src/enumeration.cpp:
// a naive generator of every tree description (grow by one module anywhere, deduplicate by code), the
// brute-force static torque of a tree at zero angles, and a purely geometric signature of an assembly.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "m2r/topology/canonical.hpp"
#include "m2r/topology/docking.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/kinematic_tree.hpp"

namespace m2r::test {

inline std::shared_ptr<const ModuleSpec> builtinSpec() {
  return std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
}

// A module with six faces (active +y, passive on the other five), joint axis along y and mass spread
// evenly about the y axis: its group is the four quarter turns about y.
inline const char* kSixFaceModule = R"(name: hex
edge: 0.1
frames:
  - name: a
    mass: 0.5
    com: [0, 0.025, 0]
    inertia: {ixx: 4.0e-4, iyy: 5.0e-4, izz: 4.0e-4, ixy: 0, ixz: 0, iyz: 0}
    boxes:
      - {name: body, center: [0, 0.025, 0], size: [0.08, 0.05, 0.08]}
  - name: b
    mass: 0.5
    com: [0, -0.025, 0]
    inertia: {ixx: 4.0e-4, iyy: 5.0e-4, izz: 4.0e-4, ixy: 0, ixz: 0, iyz: 0}
    boxes:
      - {name: body, center: [0, -0.025, 0], size: [0.08, 0.05, 0.08]}
joint: {axis: [0, 1, 0], point: [0, 0, 0], lower: -1.5, upper: 1.5, effort: 1.5, velocity: 1}
faces:
  - {name: C0, frame: a, role: active,  origin: [0, 0.05, 0],  normal: [0, 1, 0],  x_axis: [1, 0, 0]}
  - {name: C1, frame: b, role: passive, origin: [-0.05, 0, 0], normal: [-1, 0, 0], x_axis: [0, -1, 0], orientations: [0, 1, 2, 3]}
  - {name: C2, frame: b, role: passive, origin: [0, -0.05, 0], normal: [0, -1, 0], x_axis: [1, 0, 0],  orientations: [0, 1, 2, 3]}
  - {name: C3, frame: b, role: passive, origin: [0.05, 0, 0],  normal: [1, 0, 0],  x_axis: [0, 1, 0],  orientations: [0, 1, 2, 3]}
  - {name: C4, frame: b, role: passive, origin: [0, 0, 0.05],  normal: [0, 0, 1],  x_axis: [0, 1, 0],  orientations: [0, 1, 2, 3]}
  - {name: C5, frame: b, role: passive, origin: [0, 0, -0.05], normal: [0, 0, -1], x_axis: [0, 1, 0],  orientations: [0, 1, 2, 3]}
orientation_step: 1.5707963267948966
collision_margin: 0.0005
wheels: {frame: a, radius: 0.02, track: 0.07, max_speed: 0.15}
)";

inline const ModuleSpec& sixFaceModule() {
  static const ModuleSpec spec = parseModuleSpec(kSixFaceModule, "six-face.yaml");
  return spec;
}

/// Every tree description of n modules: breadth-first growth (add one module on any free passive face of
/// any module, any allowed orientation), deduplicated by plain code. Independent of the enumerator.
/// Cached per module face layout and n (several tests of one binary share the lists).
inline const std::vector<TreeDescription>& naiveDescriptions(const ModuleSpec& spec, int n) {
  std::string key = std::to_string(n);
  for (const FaceSpec& f : spec.faces) {
    key += "|" + f.name + (f.role == FaceRole::Active ? "a" : "p");
    for (int o : f.orientations) key += std::to_string(o);
  }
  static std::map<std::string, std::vector<TreeDescription>> cache;
  auto hit = cache.find(key);
  if (hit != cache.end()) return hit->second;
  std::map<Code, TreeDescription> level;
  TreeDescription root;
  root.parent = {-1};
  root.dock = {DockLabel{}};
  level.emplace(plainCode(spec, root), root);
  const std::vector<int> faces = passiveFaces(spec);
  for (int size = 1; size < n; ++size) {
    std::map<Code, TreeDescription> next;
    for (const auto& [code, t] : level) {
      for (int m = 0; m < t.size(); ++m)
        for (int f : faces) {
          bool used = false;
          for (int i = 1; i < t.size(); ++i) used = used || (t.parent[i] == m && t.dock[i].face == f);
          if (used) continue;
          for (int N : spec.face(f).orientations) {
            std::vector<LabelledDock> docks = docksOf(t);
            docks.push_back({t.size(), m, {f, N}});
            const TreeDescription grown = treeFromDocks(spec, t.size() + 1, docks);
            next.emplace(plainCode(spec, grown), grown);
          }
        }
    }
    level.swap(next);
  }
  std::vector<TreeDescription> out;
  for (auto& [code, t] : level) out.push_back(t);
  return cache.emplace(key, std::move(out)).first->second;
}

/// Module placements in the root frame at zero angles by chaining Table 1 (docking.hpp), independent of
/// the enumerator's lattice tables.
inline std::vector<Eigen::Isometry3d> placements(const ModuleSpec& spec, const TreeDescription& t) {
  std::vector<Eigen::Isometry3d> T(static_cast<size_t>(t.size()), Eigen::Isometry3d::Identity());
  for (int i = 1; i < t.size(); ++i)
    T[i] = T[t.parent[i]] * T_active_passive(spec, t.dock[i].face, t.dock[i].orientation).inverse();
  return T;
}

inline bool distinctCells(const ModuleSpec& spec, const TreeDescription& t) {
  std::set<std::array<long, 3>> cells;
  for (const Eigen::Isometry3d& T : placements(spec, t)) {
    const Eigen::Vector3d c = T.translation() / spec.edge;
    if (!cells.insert({std::lround(c.x()), std::lround(c.y()), std::lround(c.z())}).second) return false;
  }
  return true;
}

/// The gravity of bruteStaticTorques (world frame, m/s²), for EnumerationRequest::gravity.
inline const Eigen::Vector3d kGravity(0, 0, -9.81);

/// Brute-force static torque at zero angles (the formula of docs/enumeration.md §5): for each module's joint,
/// tau = axis · sum over the bodies on the far side of the joint of (r_com - r_axis) x m g, in module
/// order. This is the torque gravity applies; the motor holds -tau (only |tau| matters here).
inline void bruteStaticTorques(const KinematicTree& tree, Eigen::VectorXd& tau) {
  KinematicsData data(tree);
  forwardKinematics(tree, data, Eigen::VectorXd::Zero(tree.numJoints()));
  const Eigen::Vector3d g = kGravity;
  tau.setZero(tree.numJoints());
  for (int m = 0; m < tree.numJoints(); ++m) {
    const int b = tree.body_of_module[m];
    const Eigen::Isometry3d& T = data.T_world_frame[m][0];
    const Eigen::Vector3d axis = T.linear() * tree.spec().joint.axis;
    const Eigen::Vector3d point = T * tree.spec().joint.point;
    for (int c = 0; c < tree.numBodies(); ++c) {
      bool far = false;
      for (int a = c; a >= 0; a = tree.bodies[a].parent) far = far || a == b;
      if (!far) continue;
      tau[m] += axis.dot((data.p_world_com[c] - point).cross(tree.bodies[c].mass * g));
    }
  }
}

/// Purely geometric signature of an assembly at zero angles, up to proper rigid motions of the lattice:
/// for every module the world positions of its frames' centres of mass, box centres and sizes, faces
/// (with role) and the joint axis as an unoriented line, plus the world centre of every dock. Minimised
/// over which module sits at the origin and the 24 lattice rotations (or the 24 improper ones, for a
/// mirror image). Two assemblies are the same robot exactly when their signatures are equal. Independent
/// of the symmetry group.
using Signature = std::vector<std::vector<long>>;

inline std::vector<long> rounded(const Eigen::Vector3d& v, double unit) {
  return {std::lround(v.x() / unit), std::lround(v.y() / unit), std::lround(v.z() / unit)};
}

inline Signature geometricSignature(const ModuleSpec& spec, const std::vector<Eigen::Isometry3d>& T_root_module,
                                    const std::vector<LabelledDock>& docks, const std::array<Eigen::Matrix3i, 24>& rots) {
  using V = Eigen::Matrix<long, 3, 1>;
  const double unit = spec.edge * 1e-4;
  auto r = [&](const Eigen::Vector3d& v) { return V(std::lround(v.x() / unit), std::lround(v.y() / unit), std::lround(v.z() / unit)); };
  // Features in the root frame, as integers: (tag, point, second vector, kind of second vector).
  struct Feat {
    long tag;
    V a, b;
    int b_kind;  // 0 none, 1 size (transforms with |Q|), 2 point (unordered with a)
  };
  const int n = static_cast<int>(T_root_module.size());
  std::vector<std::vector<Feat>> feats(static_cast<size_t>(n) + 1);
  for (int m = 0; m < n; ++m) {
    const Eigen::Isometry3d& T = T_root_module[m];
    for (int f = 0; f < 2; ++f) {
      feats[m].push_back({100 + f, r(T * spec.frames[f].com), V::Zero(), 0});
      for (const Box& b : spec.frames[f].boxes)
        feats[m].push_back({200 + f, r(T * b.center), r(T.linear().cwiseAbs() * b.size), 1});
    }
    for (const FaceSpec& F : spec.faces)
      feats[m].push_back({F.role == FaceRole::Active ? 300L : 301L, r(T * F.T_frame_face.translation()), V::Zero(), 0});
    const Eigen::Vector3d p = T * spec.joint.point, w = T.linear() * spec.joint.axis;
    feats[m].push_back({400, r(p + w), r(p - w), 2});
  }
  for (const LabelledDock& d : docks)
    feats[n].push_back({500, r(T_root_module[d.active] * spec.face(spec.activeFace()).T_frame_face.translation()), V::Zero(), 0});
  Signature best;
  Signature cur(static_cast<size_t>(n) + docks.size());
  for (int anchor = 0; anchor < n; ++anchor) {
    const V A = r(T_root_module[anchor].translation());
    for (const Eigen::Matrix3i& Ri : rots) {
      const Eigen::Matrix<long, 3, 3> Q = Ri.cast<long>(), Qa = Q.cwiseAbs();
      size_t slot = 0;
      for (int m = 0; m <= n; ++m) {
        std::vector<std::array<long, 7>> list;
        for (const Feat& f : feats[m]) {
          V a = Q * (f.a - A), b = f.b;
          if (f.b_kind == 1) b = Qa * f.b;
          if (f.b_kind == 2) {
            b = Q * (f.b - A);
            if (std::lexicographical_compare(b.data(), b.data() + 3, a.data(), a.data() + 3)) std::swap(a, b);
          }
          list.push_back({f.tag, a[0], a[1], a[2], b[0], b[1], b[2]});
        }
        std::sort(list.begin(), list.end());
        if (m < n) {
          auto& out = cur[slot++];
          out.clear();
          for (const auto& x : list) out.insert(out.end(), x.begin(), x.end());
        } else {
          for (const auto& x : list) cur[slot++].assign(x.begin(), x.end());
        }
      }
      std::sort(cur.begin(), cur.end());
      if (best.empty() || cur < best) best = cur;
    }
  }
  return best;
}

/// Signature of a tree description.
inline Signature treeSignature(const ModuleSpec& spec, const TreeDescription& t, const std::array<Eigen::Matrix3i, 24>& rots) {
  return geometricSignature(spec, placements(spec, t), docksOf(t), rots);
}

}  // namespace m2r::test
