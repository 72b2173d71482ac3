#pragma once
// The Python-side objects of the planner and the simulator: immutable values shared between Python objects.
#include <memory>

#include "m2r/planner/plan.hpp"
#include "m2r/planner/scene.hpp"
#include "m2r/swarm/recording.hpp"
#include "m2r/swarm/world.hpp"

namespace m2r::python {

/// m2r.Scene: a validated scene.
struct SceneHandle {
  std::shared_ptr<const planner::Scene> scene;
};

/// m2r.Plan: a plan and its actions.
struct PlanHandle {
  std::shared_ptr<const planner::Plan> plan;
};

/// m2r.World: a world of the swarm simulator.
struct WorldHandle {
  std::shared_ptr<const swarm::World> world;
};

/// m2r.Recording: a simulation recording.
struct RecordingHandle {
  std::shared_ptr<const swarm::Recording> recording;
};

}  // namespace m2r::python
