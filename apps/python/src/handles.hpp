#pragma once
// The Python-side objects that wrap library values: an assembly with its kinematic tree built once.
#include <memory>

#include "m2r/topology/assembly.hpp"
#include "m2r/topology/kinematic_tree.hpp"

namespace m2r::python {

/// m2r.Assembly: a validated assembly (immutable) and its kinematic tree, built on first use.
struct AssemblyHandle {
  explicit AssemblyHandle(std::shared_ptr<const Assembly> a) : assembly(std::move(a)) {}
  std::shared_ptr<const Assembly> assembly;
  std::shared_ptr<const KinematicTree> tree() const {
    if (!tree_) tree_ = std::make_shared<const KinematicTree>(buildKinematicTree(assembly));
    return tree_;
  }

 private:
  mutable std::shared_ptr<const KinematicTree> tree_;
};

}  // namespace m2r::python
