#pragma once
// m2r.Scene: a validated scene (immutable), shared between Python objects and plans.
#include <memory>

#include "m2r/planner/scene.hpp"

namespace m2r::python {

struct SceneHandle {
  std::shared_ptr<const planner::Scene> scene;
};

}  // namespace m2r::python
