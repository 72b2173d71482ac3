#include "m2r/topology/kinematic_tree.hpp"

#include <utility>
#include <vector>

#include "m2r/topology/docking.hpp"

namespace m2r {

std::string KinematicTree::frameName(const FrameRef& f) const {
  return assembly->ids[f.module] + "." + spec().frames[f.frame].name;
}

namespace {

struct RigidEdge {
  FrameRef to;
  Eigen::Isometry3d T_from_to;
};

}  // namespace

KinematicTree buildKinematicTree(const Assembly& assembly) {
  return buildKinematicTree(std::make_shared<const Assembly>(assembly));
}

KinematicTree buildKinematicTree(std::shared_ptr<const Assembly> assembly_ptr) {
  const Assembly& a = *assembly_ptr;
  const ModuleSpec& spec = *a.spec;
  const int n = a.size();
  const int active_frame = spec.face(spec.activeFace()).frame;

  KinematicTree tree;
  tree.assembly = assembly_ptr;
  tree.body_of_module.assign(n, -1);
  tree.body_of_frame.assign(n, {-1, -1});
  tree.slot_of_frame.assign(n, {-1, -1});

  // Docks of the spanning tree weld frames together.
  std::vector<std::array<std::vector<RigidEdge>, 2>> welds(n);
  for (int k : a.tree_connections) {
    const Connection& c = a.connections[k];
    const FrameRef fa{c.active, active_frame}, fp{c.passive, spec.face(c.face).frame};
    const Eigen::Isometry3d T = T_activeUFrame_passiveUFrame(spec, c.face, c.orientation);
    welds[fa.module][fa.frame].push_back({fp, T});
    welds[fp.module][fp.frame].push_back({fa, T.inverse()});
  }

  const Vector6d twist = spec.joint.twist();
  std::vector<bool> joint_used(n, false);

  // Creates the body whose reference frame is `ref` (not its subtree) and returns its index.
  auto makeBody = [&](FrameRef ref, int parent, int module, int sign, const Eigen::Isometry3d& T_parent_joint) {
        const int id = static_cast<int>(tree.bodies.size());
        tree.bodies.emplace_back();
        {
          LinkBody& b = tree.bodies.back();
          b.parent = parent;
          b.module = module;
          b.sign = sign;
          b.T_parent_joint = T_parent_joint;
          b.twist = module >= 0 ? twist : Vector6d::Zero();
          // Breadth-first over welds, in file order.
          b.frames.push_back(ref);
          b.T_body_frame.push_back(Eigen::Isometry3d::Identity());
          tree.body_of_frame[ref.module][ref.frame] = id;
          tree.slot_of_frame[ref.module][ref.frame] = 0;
          for (size_t i = 0; i < b.frames.size(); ++i) {
            const FrameRef f = b.frames[i];
            for (const RigidEdge& e : welds[f.module][f.frame]) {
              if (tree.body_of_frame[e.to.module][e.to.frame] >= 0) continue;
              tree.body_of_frame[e.to.module][e.to.frame] = id;
              tree.slot_of_frame[e.to.module][e.to.frame] = static_cast<int>(b.frames.size());
              b.T_body_frame.push_back(b.T_body_frame[i] * e.T_from_to);
              b.frames.push_back(e.to);
            }
          }
          // Mass properties: COM of the frames, inertia about it with the parallel-axis term that the
          // paper's Eq. 6 omits.
          for (size_t i = 0; i < b.frames.size(); ++i) {
            const FrameSpec& fs = spec.frames[b.frames[i].frame];
            b.mass += fs.mass;
            b.com += fs.mass * (b.T_body_frame[i] * fs.com);
          }
          b.com /= b.mass;
          for (size_t i = 0; i < b.frames.size(); ++i) {
            const FrameSpec& fs = spec.frames[b.frames[i].frame];
            const Eigen::Matrix3d R = b.T_body_frame[i].linear();
            const Eigen::Vector3d d = b.T_body_frame[i] * fs.com - b.com;
            b.inertia += R * fs.inertia * R.transpose() +
                         fs.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
          }
        }
        if (module >= 0) tree.body_of_module[module] = id;
        return id;
      };
  // The bodies depth first (pre-order) from the base: children through every not yet used joint of a module
  // with a frame in the body, in frame order. An explicit stack, so that a chain of 10^5 modules cannot
  // overflow the call stack.
  std::vector<std::pair<int, size_t>> stack;  // (body, next frame of it to look at)
  stack.emplace_back(makeBody(FrameRef{a.base, 0}, -1, -1, +1, Eigen::Isometry3d::Identity()), 0);
  while (!stack.empty()) {
    const int id = stack.back().first;
    const size_t i = stack.back().second++;
    if (i >= tree.bodies[id].frames.size()) {
      stack.pop_back();
      continue;
    }
    const FrameRef f = tree.bodies[id].frames[i];
    if (joint_used[f.module]) continue;
    joint_used[f.module] = true;
    const FrameRef other{f.module, 1 - f.frame};
    const Eigen::Isometry3d T_pj = tree.bodies[id].T_body_frame[i];
    tree.bodies[id].children.push_back(static_cast<int>(tree.bodies.size()));
    stack.emplace_back(makeBody(other, id, f.module, f.frame == 0 ? +1 : -1, T_pj), 0);
  }

  for (int k : a.loop_connections) {
    const Connection& c = a.connections[k];
    tree.loops.push_back({k, FrameRef{c.active, active_frame}, FrameRef{c.passive, spec.face(c.face).frame},
                          T_activeUFrame_passiveUFrame(spec, c.face, c.orientation)});
  }
  return tree;
}

}  // namespace m2r
