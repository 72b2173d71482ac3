#include "m2r/planner/dock_mapping.hpp"

#include <algorithm>
#include <functional>
#include <numeric>
#include <stdexcept>
#include <string>

namespace m2r::planner {
namespace {

// Every module's dock of its active face (parent, label), -1 when free; checks indices.
void parentsOf(int n, const std::vector<LabelledDock>& docks, std::vector<int>& parent, std::vector<DockLabel>& label,
               const char* what) {
  parent.assign(static_cast<size_t>(n), -1);
  label.assign(static_cast<size_t>(n), DockLabel{});
  for (const LabelledDock& d : docks) {
    if (d.active < 0 || d.active >= n || d.passive < 0 || d.passive >= n || d.active == d.passive) {
      throw std::invalid_argument(std::string(what) + ": a dock has module indices outside 0.." + std::to_string(n - 1));
    }
    if (parent[static_cast<size_t>(d.active)] >= 0) {
      throw std::invalid_argument(std::string(what) + ": module " + std::to_string(d.active) +
                                  " docks its active face twice");
    }
    parent[static_cast<size_t>(d.active)] = d.passive;
    label[static_cast<size_t>(d.active)] = d.label;
  }
}

// [v * num_faces + face] -> module docked there (and its N), -1 when free.
void childTable(int n, int num_faces, const std::vector<LabelledDock>& docks, std::vector<int>& child,
                std::vector<int>* orientation, const char* what) {
  child.assign(static_cast<size_t>(n) * static_cast<size_t>(num_faces), -1);
  if (orientation) orientation->assign(child.size(), 0);
  for (const LabelledDock& d : docks) {
    if (d.label.face < 0 || d.label.face >= num_faces) {
      throw std::invalid_argument(std::string(what) + ": a dock names face " + std::to_string(d.label.face));
    }
    const size_t i = static_cast<size_t>(d.passive) * static_cast<size_t>(num_faces) + static_cast<size_t>(d.label.face);
    if (child[i] >= 0) {
      throw std::invalid_argument(std::string(what) + ": face " + std::to_string(d.label.face) + " of module " +
                                  std::to_string(d.passive) + " holds two docks");
    }
    child[i] = d.active;
    if (orientation) (*orientation)[i] = d.label.orientation;
  }
}

}  // namespace

int keptDocks(const ModuleSymmetryGroup& group, const std::vector<LabelledDock>& current,
              const std::vector<LabelledDock>& goal, const ModuleMapping& mapping) {
  int kept = 0;
  for (const LabelledDock& d : current) {
    const int a = mapping.goal_of.at(static_cast<size_t>(d.active)), p = mapping.goal_of.at(static_cast<size_t>(d.passive));
    const DockLabel l = group.act(mapping.element.at(static_cast<size_t>(d.active)),
                                  mapping.element.at(static_cast<size_t>(d.passive)), d.label);
    for (const LabelledDock& e : goal) {
      if (e.active == a && e.passive == p && e.label == l) {
        ++kept;
        break;
      }
    }
  }
  return kept;
}

int keptExactBruteForce(const ModuleSymmetryGroup& group, int n, const std::vector<LabelledDock>& current,
                        const std::vector<LabelledDock>& goal) {
  if (n > 8) throw std::invalid_argument("keptExactBruteForce: n = " + std::to_string(n) + " is too large (at most 8)");
  ModuleMapping m;
  m.goal_of.resize(static_cast<size_t>(n));
  std::iota(m.goal_of.begin(), m.goal_of.end(), 0);
  const int H = group.order();
  int total = 1;
  for (int i = 0; i < n; ++i) total *= H;
  int best = 0;
  do {
    m.element.assign(static_cast<size_t>(n), 0);
    for (int code = 0; code < total; ++code) {
      int c = code;
      for (int i = 0; i < n; ++i) {
        m.element[static_cast<size_t>(i)] = c % H;
        c /= H;
      }
      best = std::max(best, keptDocks(group, current, goal, m));
    }
  } while (std::next_permutation(m.goal_of.begin(), m.goal_of.end()));
  return best;
}

DockMapper::DockMapper(const ModuleSymmetryGroup& group, int num_faces, int n, const std::vector<LabelledDock>& goal)
    : group_(group), num_faces_(num_faces), n_(n), H_(group.order()), goal_(goal) {
  std::vector<int> parent;
  std::vector<DockLabel> label;
  parentsOf(n, goal, parent, label, "DockMapper goal");
  childTable(n, num_faces, goal, goal_child_, &goal_orientation_, "DockMapper goal");
  M_.assign(static_cast<size_t>(n) * static_cast<size_t>(n) * static_cast<size_t>(H_), 0);
  C_ = M_;
  children_.resize(static_cast<size_t>(n));
  // How many goal assemblies have a dock: with one, every kept dock must lie in one connected subtree.
  std::vector<int> root(static_cast<size_t>(n));
  std::iota(root.begin(), root.end(), 0);
  const auto find = [&](int x) {
    while (root[static_cast<size_t>(x)] != x) x = root[static_cast<size_t>(x)] = root[static_cast<size_t>(root[static_cast<size_t>(x)])];
    return x;
  };
  for (const LabelledDock& d : goal) root[static_cast<size_t>(find(d.active))] = find(d.passive);
  std::vector<char> seen(static_cast<size_t>(n), 0);
  int docked_assemblies = 0;
  for (const LabelledDock& d : goal) {
    const int r = find(d.active);
    if (!seen[static_cast<size_t>(r)]) {
      seen[static_cast<size_t>(r)] = 1;
      ++docked_assemblies;
    }
  }
  single_goal_assembly_ = docked_assemblies <= 1;
}

int DockMapper::keptRelaxed(const std::vector<LabelledDock>& current) {
  const int n = n_;
  parentsOf(n, current, parent_, label_, "DockMapper current");
  // Cut every cycle of docks at one dock, counted as kept (an upper bound for it).
  int loops = 0;
  std::vector<int> state(static_cast<size_t>(n), 0), path;
  for (int s = 0; s < n; ++s) {
    if (state[static_cast<size_t>(s)] != 0) continue;
    path.clear();
    int u = s;
    while (u >= 0 && state[static_cast<size_t>(u)] == 0) {
      state[static_cast<size_t>(u)] = 1;
      path.push_back(u);
      u = parent_[static_cast<size_t>(u)];
    }
    if (u >= 0 && state[static_cast<size_t>(u)] == 1) {
      parent_[static_cast<size_t>(u)] = -1;
      ++loops;
    }
    for (int p : path) state[static_cast<size_t>(p)] = 2;
  }
  for (auto& c : children_) c.clear();
  for (int u = 0; u < n; ++u) {
    if (parent_[static_cast<size_t>(u)] >= 0) children_[static_cast<size_t>(parent_[static_cast<size_t>(u)])].push_back(u);
  }
  // Preorder of the forest; processed backwards, every child comes before its parent.
  order_.clear();
  std::vector<int> stack;
  for (int r = 0; r < n; ++r) {
    if (parent_[static_cast<size_t>(r)] >= 0) continue;
    stack.push_back(r);
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      order_.push_back(u);
      for (int c : children_[static_cast<size_t>(u)]) stack.push_back(c);
    }
  }
  F_.assign(static_cast<size_t>(n), 0);
  connected_ = 0;
  bestV_.assign(static_cast<size_t>(n), 0);
  bestG_.assign(static_cast<size_t>(n), 0);
  const size_t nf = static_cast<size_t>(num_faces_);
  for (size_t k = order_.size(); k-- > 0;) {
    const int u = order_[k];
    int best_u = -1;
    for (int v = 0; v < n; ++v) {
      for (int g = 0; g < H_; ++g) {
        int sum = 0;
        for (int c : children_[static_cast<size_t>(u)]) {
          int best = F_[static_cast<size_t>(c)];
          for (int gc = 0; gc < H_; ++gc) {
            const DockLabel l = group_.act(gc, g, label_[static_cast<size_t>(c)]);
            const size_t i = static_cast<size_t>(v) * nf + static_cast<size_t>(l.face);
            const int w = goal_child_[i];
            if (w < 0 || goal_orientation_[i] != l.orientation) continue;
            best = std::max(best, 1 + M_[(static_cast<size_t>(c) * static_cast<size_t>(n) + static_cast<size_t>(w)) *
                                             static_cast<size_t>(H_) + static_cast<size_t>(gc)]);
          }
          sum += best;
        }
        M_[(static_cast<size_t>(u) * static_cast<size_t>(n) + static_cast<size_t>(v)) * static_cast<size_t>(H_) +
           static_cast<size_t>(g)] = sum;
        // The same with unmatched children contributing nothing: one connected kept subtree rooted at u.
        int connected = 0;
        for (int c : children_[static_cast<size_t>(u)]) {
          int best = 0;
          for (int gc = 0; gc < H_; ++gc) {
            const DockLabel l = group_.act(gc, g, label_[static_cast<size_t>(c)]);
            const size_t i = static_cast<size_t>(v) * nf + static_cast<size_t>(l.face);
            const int w = goal_child_[i];
            if (w < 0 || goal_orientation_[i] != l.orientation) continue;
            best = std::max(best, 1 + C_[(static_cast<size_t>(c) * static_cast<size_t>(n) + static_cast<size_t>(w)) *
                                             static_cast<size_t>(H_) + static_cast<size_t>(gc)]);
          }
          connected += best;
        }
        C_[(static_cast<size_t>(u) * static_cast<size_t>(n) + static_cast<size_t>(v)) * static_cast<size_t>(H_) +
           static_cast<size_t>(g)] = connected;
        connected_ = std::max(connected_, connected);
        if (sum > best_u) {
          best_u = sum;
          bestV_[static_cast<size_t>(u)] = v;
          bestG_[static_cast<size_t>(u)] = g;
        }
      }
    }
    F_[static_cast<size_t>(u)] = best_u;
  }
  loops_ = loops;
  int kept = loops;
  assignment_.goal_of.assign(static_cast<size_t>(n), -1);
  assignment_.element.assign(static_cast<size_t>(n), 0);
  for (int r = 0; r < n; ++r) {
    if (parent_[static_cast<size_t>(r)] >= 0) continue;
    kept += F_[static_cast<size_t>(r)];
    reconstruct(r, bestV_[static_cast<size_t>(r)], bestG_[static_cast<size_t>(r)]);
  }
  return kept;
}

void DockMapper::reconstruct(int u, int v, int g) {
  assignment_.goal_of[static_cast<size_t>(u)] = v;
  assignment_.element[static_cast<size_t>(u)] = g;
  const size_t nf = static_cast<size_t>(num_faces_), n = static_cast<size_t>(n_), H = static_cast<size_t>(H_);
  for (int c : children_[static_cast<size_t>(u)]) {
    int best = F_[static_cast<size_t>(c)], bw = -1, bg = 0;
    for (int gc = 0; gc < H_; ++gc) {
      const DockLabel l = group_.act(gc, g, label_[static_cast<size_t>(c)]);
      const size_t i = static_cast<size_t>(v) * nf + static_cast<size_t>(l.face);
      const int w = goal_child_[i];
      if (w < 0 || goal_orientation_[i] != l.orientation) continue;
      const int val = 1 + M_[(static_cast<size_t>(c) * n + static_cast<size_t>(w)) * H + static_cast<size_t>(gc)];
      if (val > best) {
        best = val;
        bw = w;
        bg = gc;
      }
    }
    if (bw >= 0) {
      reconstruct(c, bw, bg);
    } else {
      reconstruct(c, bestV_[static_cast<size_t>(c)], bestG_[static_cast<size_t>(c)]);
    }
  }
}

int DockMapper::lowerBound(const std::vector<LabelledDock>& current) {
  int kept = keptRelaxed(current);
  if (single_goal_assembly_) kept = std::min(kept, connected_ + loops_);
  return std::max(0, static_cast<int>(current.size()) + goalDocks() - 2 * kept);
}

std::optional<ModuleMapping> findIsomorphism(const ModuleSymmetryGroup& group, int num_faces, int n,
                                             const std::vector<LabelledDock>& current,
                                             const std::vector<LabelledDock>& goal) {
  if (current.size() != goal.size()) return std::nullopt;
  std::vector<int> cp, gp, cchild, gchild, gor;
  std::vector<DockLabel> cl, gl;
  parentsOf(n, current, cp, cl, "findIsomorphism current");
  parentsOf(n, goal, gp, gl, "findIsomorphism goal");
  childTable(n, num_faces, current, cchild, nullptr, "findIsomorphism current");
  childTable(n, num_faces, goal, gchild, &gor, "findIsomorphism goal");
  const size_t nf = static_cast<size_t>(num_faces);
  auto childCount = [&](const std::vector<int>& table, int u) {
    int k = 0;
    for (size_t f = 0; f < nf; ++f) k += table[static_cast<size_t>(u) * nf + f] >= 0 ? 1 : 0;
    return k;
  };
  // Components (undirected) of both.
  auto componentsOf = [&](const std::vector<int>& parent) {
    std::vector<int> comp(static_cast<size_t>(n));
    std::iota(comp.begin(), comp.end(), 0);
    std::function<int(int)> find = [&](int x) {
      while (comp[static_cast<size_t>(x)] != x) x = comp[static_cast<size_t>(x)] = comp[static_cast<size_t>(comp[static_cast<size_t>(x)])];
      return x;
    };
    for (int u = 0; u < n; ++u) {
      if (parent[static_cast<size_t>(u)] >= 0) comp[static_cast<size_t>(find(u))] = find(parent[static_cast<size_t>(u)]);
    }
    std::vector<std::vector<int>> out;
    std::vector<int> index(static_cast<size_t>(n), -1);
    for (int u = 0; u < n; ++u) {
      const int r = find(u);
      if (index[static_cast<size_t>(r)] < 0) {
        index[static_cast<size_t>(r)] = static_cast<int>(out.size());
        out.emplace_back();
      }
      out[static_cast<size_t>(index[static_cast<size_t>(r)])].push_back(u);
    }
    return out;
  };
  const auto ccomps = componentsOf(cp), gcomps = componentsOf(gp);
  auto edgesIn = [](const std::vector<int>& comp, const std::vector<int>& parent) {
    int e = 0;
    for (int u : comp) e += parent[static_cast<size_t>(u)] >= 0 ? 1 : 0;
    return e;
  };
  // Modules of a component that can be cut to a root: the free-C0 module of a tree, every cycle module of
  // a ring (the cycle is found by following parents from any module).
  auto rootsOf = [&](const std::vector<int>& comp, const std::vector<int>& parent) {
    std::vector<int> roots;
    for (int u : comp)
      if (parent[static_cast<size_t>(u)] < 0) roots.push_back(u);
    if (!roots.empty()) return roots;
    std::vector<int> seen(static_cast<size_t>(n), 0);
    int u = comp.front();
    while (!seen[static_cast<size_t>(u)]) {
      seen[static_cast<size_t>(u)] = 1;
      u = parent[static_cast<size_t>(u)];
    }
    const int start = u;
    do {
      roots.push_back(u);
      u = parent[static_cast<size_t>(u)];
    } while (u != start);
    return roots;
  };

  ModuleMapping mapping;
  mapping.goal_of.assign(static_cast<size_t>(n), -1);
  mapping.element.assign(static_cast<size_t>(n), 0);
  std::vector<char> goal_used(static_cast<size_t>(n), 0);
  std::vector<char> gcomp_used(gcomps.size(), 0);
  for (const auto& cc : ccomps) {
    const int ce = edgesIn(cc, cp);
    if (ce > static_cast<int>(cc.size())) return std::nullopt;  // more than one loop: not a tree or a ring
    const std::vector<int> croots = rootsOf(cc, cp);
    bool matched = false;
    for (size_t gi = 0; gi < gcomps.size() && !matched; ++gi) {
      const auto& gc = gcomps[gi];
      if (gcomp_used[gi] || gc.size() != cc.size() || edgesIn(gc, gp) != ce) continue;
      const int groot = rootsOf(gc, gp).front();
      for (int croot : croots) {
        if (matched) break;
        // Preorder of the current component from croot, with croot's own dock (a ring's cut) left out.
        std::vector<int> pre;
        std::vector<int> stack{croot};
        while (!stack.empty()) {
          const int u = stack.back();
          stack.pop_back();
          pre.push_back(u);
          for (size_t f = 0; f < nf; ++f) {
            const int c = cchild[static_cast<size_t>(u) * nf + f];
            if (c >= 0 && c != croot) stack.push_back(c);
          }
        }
        const bool ring = cp[static_cast<size_t>(croot)] >= 0;
        std::function<bool(size_t)> extend = [&](size_t k) -> bool {
          if (k == pre.size()) {
            if (!ring) return true;
            // The cut dock must be the goal's cut dock.
            const int a = croot, p = cp[static_cast<size_t>(croot)];
            const DockLabel l = group.act(mapping.element[static_cast<size_t>(a)], mapping.element[static_cast<size_t>(p)],
                                          cl[static_cast<size_t>(a)]);
            const int ga = mapping.goal_of[static_cast<size_t>(a)];
            return gp[static_cast<size_t>(ga)] == mapping.goal_of[static_cast<size_t>(p)] && gl[static_cast<size_t>(ga)] == l;
          }
          const int u = pre[k];
          const int p = cp[static_cast<size_t>(u)];
          for (int g = 0; g < group.order(); ++g) {
            int w = -1;
            if (k == 0) {
              w = groot;
            } else {
              const DockLabel l = group.act(g, mapping.element[static_cast<size_t>(p)], cl[static_cast<size_t>(u)]);
              const size_t i = static_cast<size_t>(mapping.goal_of[static_cast<size_t>(p)]) * nf + static_cast<size_t>(l.face);
              if (gchild[i] < 0 || gor[i] != l.orientation) continue;
              w = gchild[i];
            }
            if (goal_used[static_cast<size_t>(w)]) continue;
            const int cu = childCount(cchild, u) - (ring && k > 0 && u == cp[static_cast<size_t>(croot)] ? 1 : 0);
            const int gw = childCount(gchild, w) - (ring && gp[static_cast<size_t>(groot)] == w ? 1 : 0);
            if (cu != gw) continue;
            mapping.goal_of[static_cast<size_t>(u)] = w;
            mapping.element[static_cast<size_t>(u)] = g;
            goal_used[static_cast<size_t>(w)] = 1;
            if (extend(k + 1)) return true;
            goal_used[static_cast<size_t>(w)] = 0;
            mapping.goal_of[static_cast<size_t>(u)] = -1;
          }
          return false;
        };
        if (extend(0)) {
          matched = true;
          gcomp_used[gi] = 1;
        }
      }
    }
    if (!matched) return std::nullopt;
  }
  return mapping;
}

}  // namespace m2r::planner
