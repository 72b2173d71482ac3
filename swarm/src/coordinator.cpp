// The plan's dependency graph and the bookkeeping of its execution (coordinator.hpp).
//
// The plan's graph is simulated along its actions (docks added, undocks removed; poses are not needed:
// membership only), and each action touches the modules of the components it acts on just before it; a
// drive to a dock touches what the dock touches (coordinator.hpp).
// Action i depends on every earlier action that touches one of its modules; found per module (the last
// actions that touched it), so the cost is the sum of the dependency lists, not actions squared.
#include "m2r/swarm/coordinator.hpp"

#include <algorithm>
#include <set>

#include "m2r/topology/errors.hpp"

namespace m2r::swarm {

namespace {

// Components of the graph of `n` modules and `connections` (union-find), as a component id per module.
std::vector<int> componentIds(int n, const std::vector<Connection>& connections) {
  std::vector<int> parent(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) parent[static_cast<size_t>(i)] = i;
  const auto find = [&](int x) {
    while (parent[static_cast<size_t>(x)] != x) {
      parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
      x = parent[static_cast<size_t>(x)];
    }
    return x;
  };
  for (const Connection& c : connections) {
    const int a = find(c.active), b = find(c.passive);
    if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  }
  std::vector<int> id(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) id[static_cast<size_t>(i)] = find(i);
  return id;
}

}  // namespace

Coordinator::Coordinator(const planner::Plan& plan, const planner::WorldState& start) : plan_(plan) {
  const size_t n_actions = plan_.actions.size();
  const int n = start.size();
  const ModuleSpec* spec = start.spec.get();
  std::vector<Connection> connections = start.connections;
  const auto index = [&](size_t k, const std::string& id, const char* role) {
    const int m = start.indexOf(id);
    if (m < 0)
      throw InputError(plan_.start.source, 0,
                       "action " + std::to_string(k + 1) + " (" + planner::toString(plan_.actions[k].type) + "): " +
                           role + " '" + id + "' is not a module of the world");
    return m;
  };
  touches_.resize(n_actions);
  // Component membership is recomputed only after a graph change.
  std::vector<int> comp = componentIds(n, connections);
  bool dirty = false;
  const auto members = [&](std::vector<int> seeds) {
    if (dirty) {
      comp = componentIds(n, connections);
      dirty = false;
    }
    std::set<int> roots;
    for (int s : seeds) roots.insert(comp[static_cast<size_t>(s)]);
    std::vector<int> out;
    for (int i = 0; i < n; ++i)
      if (roots.count(comp[static_cast<size_t>(i)])) out.push_back(i);
    return out;
  };
  for (size_t k = 0; k < n_actions; ++k) {
    const planner::Action& a = plan_.actions[k];
    switch (a.type) {
      case planner::ActionType::SetJoints: {
        if (a.assembly.empty())
          throw InputError(plan_.start.source, 0, "action " + std::to_string(k + 1) + " (set_joints) names no module");
        std::vector<int> seeds;
        for (const std::string& id : a.assembly) seeds.push_back(index(k, id, "module"));
        touches_[k] = members(seeds);
        break;
      }
      case planner::ActionType::Undock: {
        const int m = index(k, a.active, "active module");
        touches_[k] = members({m});
        const auto it = std::find_if(connections.begin(), connections.end(),
                                     [&](const Connection& c) { return c.active == m; });
        if (it != connections.end()) {
          connections.erase(it);
          dirty = true;
        }
        break;
      }
      case planner::ActionType::Dock: {
        const int m = index(k, a.active, "active module");
        const int p = index(k, a.passive, "passive module");
        touches_[k] = members({m, p});
        Connection c;
        c.active = m;
        c.passive = p;
        c.face = spec ? spec->faceIndex(a.face) : -1;
        c.orientation = a.orientation;
        connections.push_back(c);
        dirty = true;
        break;
      }
      case planner::ActionType::Drive: touches_[k] = {index(k, a.module, "module")}; break;
    }
  }
  // A drive that brings its module to its next action, a dock, ends at the pre-dock pose beside the partner's
  // assembly: it touches what the dock touches, so that it waits for the actions on that assembly (another
  // module docking there, the assembly moving its joints) instead of parking in their way.
  for (size_t k = 0; k < n_actions; ++k) {
    const planner::Action& a = plan_.actions[k];
    if (a.type != planner::ActionType::Drive) continue;
    const int m = touches_[k][0];
    for (size_t j = k + 1; j < n_actions; ++j) {
      if (!std::binary_search(touches_[j].begin(), touches_[j].end(), m)) continue;
      const planner::Action& next = plan_.actions[j];
      if (next.type == planner::ActionType::Dock && start.indexOf(next.active) == m) touches_[k] = touches_[j];
      break;
    }
  }
  // Dependencies: per module, every earlier action that touched it.
  std::vector<std::vector<int>> by_module(static_cast<size_t>(n));
  depends_on_.resize(n_actions);
  dependents_.resize(n_actions);
  for (size_t k = 0; k < n_actions; ++k) {
    std::vector<int> deps;
    for (int m : touches_[k]) {
      auto& list = by_module[static_cast<size_t>(m)];
      deps.insert(deps.end(), list.begin(), list.end());
      list.push_back(static_cast<int>(k));
    }
    std::sort(deps.begin(), deps.end());
    deps.erase(std::unique(deps.begin(), deps.end()), deps.end());
    for (int d : deps) dependents_[static_cast<size_t>(d)].push_back(static_cast<int>(k));
    depends_on_[k] = std::move(deps);
  }
  status_.assign(n_actions, ActionStatus::Waiting);
  pending_.resize(n_actions);
  for (size_t k = 0; k < n_actions; ++k) pending_[k] = static_cast<int>(depends_on_[k].size());
}

std::vector<int> Coordinator::ready() const {
  std::vector<int> out;
  if (failed_ > 0 && !local_failures_) return out;  // after a failure nothing new starts: the simulator re-plans
  for (size_t k = 0; k < status_.size(); ++k)
    if (status_[k] == ActionStatus::Waiting && pending_[k] == 0) out.push_back(static_cast<int>(k));
  return out;
}

void Coordinator::start(int action) {
  ActionStatus& s = status_.at(static_cast<size_t>(action));
  if (s == ActionStatus::Waiting) s = ActionStatus::Running;
}

void Coordinator::finish(int action, bool ok) {
  ActionStatus& s = status_.at(static_cast<size_t>(action));
  if (s == ActionStatus::Done || s == ActionStatus::Failed) return;
  s = ok ? ActionStatus::Done : ActionStatus::Failed;
  if (!ok) {
    ++failed_;
    return;
  }
  ++done_;
  for (int d : dependents_[static_cast<size_t>(action)]) --pending_[static_cast<size_t>(d)];
}

ActionStatus Coordinator::status(int action) const { return status_.at(static_cast<size_t>(action)); }

bool Coordinator::done() const { return done_ == static_cast<int>(status_.size()); }

bool Coordinator::failed() const { return failed_ > 0; }

}  // namespace m2r::swarm
