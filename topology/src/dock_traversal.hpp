#pragma once
// The one depth-first traversal of an assembly's docks, shared by the file loader (which places modules and
// checks loop closures) and the enumerator (which rebuilds the spanning tree of a generated assembly).
#include <utility>
#include <vector>

#include "m2r/topology/assembly.hpp"

namespace m2r::detail {

/// Walks the docks of `a` depth first from module `root`, neighbours in connection (file) order, each dock once.
/// Calls `visit(m, k, other, discovers)` for dock k seen from the already reached module m: `other` is the module
/// at its far end, and `discovers` says whether the dock reaches `other` for the first time (a spanning-tree dock)
/// or closes a loop. Iterative, so deep chains cannot overflow the stack.
template <class Visit>
void traverseDocks(const Assembly& a, int root, Visit&& visit) {
  const size_t n = a.ids.size();
  std::vector<std::vector<int>> incident(n);
  for (size_t k = 0; k < a.connections.size(); ++k) {
    incident[static_cast<size_t>(a.connections[k].active)].push_back(static_cast<int>(k));
    incident[static_cast<size_t>(a.connections[k].passive)].push_back(static_cast<int>(k));
  }
  std::vector<bool> reached(n, false), used(a.connections.size(), false);
  reached[static_cast<size_t>(root)] = true;
  std::vector<std::pair<int, size_t>> stack{{root, 0}};  // (module, next incident dock to look at)
  while (!stack.empty()) {
    auto& [m, next] = stack.back();
    if (next >= incident[static_cast<size_t>(m)].size()) {
      stack.pop_back();
      continue;
    }
    const int k = incident[static_cast<size_t>(m)][next++];
    if (used[static_cast<size_t>(k)]) continue;
    used[static_cast<size_t>(k)] = true;
    const Connection& c = a.connections[static_cast<size_t>(k)];
    const int other = c.active == m ? c.passive : c.active;
    const bool discovers = !reached[static_cast<size_t>(other)];
    reached[static_cast<size_t>(other)] = true;
    const int from = m;  // `m` refers into the stack, which the push below may reallocate
    if (discovers) stack.emplace_back(other, 0);
    visit(from, k, other, discovers);
  }
}

}  // namespace m2r::detail
