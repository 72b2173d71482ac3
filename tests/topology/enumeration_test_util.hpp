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

/// Every tree description of n modules: breadth-first growth (add one module on any free passive face of
/// any module, any allowed orientation), deduplicated by plain code. Independent of the enumerator.
inline std::vector<TreeDescription> naiveDescriptions(const ModuleSpec& spec, int n) {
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
  return out;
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

/// Brute-force static torque at zero angles (the formula): for each module's joint,
/// tau = axis · sum over the bodies on the far side of the joint of (r_com - r_axis) x m g, in module
/// order. This is the torque gravity applies; the motor holds -tau (only |tau| matters here).
inline void bruteStaticTorques(const KinematicTree& tree, Eigen::VectorXd& tau) {
  KinematicsData data(tree);
  forwardKinematics(tree, data, Eigen::VectorXd::Zero(tree.numJoints()));
  const Eigen::Vector3d g(0, 0, -9.81);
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
/// for every module its cell, the world positions of its frames' centres of mass, box centres and sizes,
/// faces (with role) and the joint axis as an unoriented line, plus the world centre of every dock.
/// Minimised over which module sits at the origin and the 24 lattice rotations. Two assemblies are the
/// same robot exactly when their signatures are equal. Independent of the symmetry group.
using Signature = std::vector<std::vector<long>>;

inline std::vector<long> rounded(const Eigen::Vector3d& v, double unit) {
  return {std::lround(v.x() / unit), std::lround(v.y() / unit), std::lround(v.z() / unit)};
}

inline Signature geometricSignature(const ModuleSpec& spec, const std::vector<Eigen::Isometry3d>& T_root_module,
                                    const std::vector<LabelledDock>& docks, const std::array<Eigen::Matrix3i, 24>& rots) {
  const double unit = spec.edge * 1e-4;
  Signature best;
  const int n = static_cast<int>(T_root_module.size());
  for (int anchor = 0; anchor < n; ++anchor)
    for (const Eigen::Matrix3i& Ri : rots) {
      const Eigen::Matrix3d Q = Ri.cast<double>();
      auto map = [&](const Eigen::Vector3d& p_root) {
        return Eigen::Vector3d(Q * (p_root - T_root_module[anchor].translation()));
      };
      std::vector<std::vector<long>> modules;
      for (int m = 0; m < n; ++m) {
        const Eigen::Isometry3d& T = T_root_module[m];
        std::vector<std::vector<long>> feats;
        for (int f = 0; f < 2; ++f) {
          std::vector<long> c = rounded(map(T * spec.frames[f].com), unit);
          c.insert(c.begin(), 100 + f);
          feats.push_back(c);
          for (const Box& b : spec.frames[f].boxes) {
            std::vector<long> v = rounded(map(T * b.center), unit);
            const std::vector<long> s = rounded((Q * T.linear()).cwiseAbs() * b.size, unit);
            v.insert(v.end(), s.begin(), s.end());
            v.insert(v.begin(), 200 + f);
            feats.push_back(v);
          }
        }
        for (const FaceSpec& F : spec.faces) {
          std::vector<long> v = rounded(map(T * F.T_frame_face.translation()), unit);
          v.insert(v.begin(), F.role == FaceRole::Active ? 300 : 301);
          feats.push_back(v);
        }
        std::vector<long> ax1 = rounded(map(T * spec.joint.point) + Q * T.linear() * spec.joint.axis, unit);
        std::vector<long> ax2 = rounded(map(T * spec.joint.point) - Q * T.linear() * spec.joint.axis, unit);
        if (ax2 < ax1) std::swap(ax1, ax2);
        ax1.insert(ax1.end(), ax2.begin(), ax2.end());
        ax1.insert(ax1.begin(), 400);
        feats.push_back(ax1);
        std::sort(feats.begin(), feats.end());
        std::vector<long> flat;
        for (const auto& f : feats) flat.insert(flat.end(), f.begin(), f.end());
        modules.push_back(flat);
      }
      for (const LabelledDock& d : docks) {
        const Eigen::Isometry3d& T = T_root_module[d.active];
        const FaceSpec& A = spec.face(spec.activeFace());
        std::vector<long> v = rounded(map(T * A.T_frame_face.translation()), unit);
        v.insert(v.begin(), 500);
        modules.push_back(v);
      }
      std::sort(modules.begin(), modules.end());
      if (best.empty() || modules < best) best = modules;
    }
  return best;
}

/// Signature of a tree description.
inline Signature treeSignature(const ModuleSpec& spec, const TreeDescription& t, const std::array<Eigen::Matrix3i, 24>& rots) {
  return geometricSignature(spec, placements(spec, t), docksOf(t), rots);
}

}  // namespace m2r::test
