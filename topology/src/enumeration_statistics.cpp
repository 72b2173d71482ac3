// Counts and distributions of the enumeration: merging shard results (in a fixed order, so that the result
// does not depend on threads or ranks) and the distributions over feasible trees (docs/enumeration.md §5).
#include <algorithm>
#include <cmath>

#include "enumeration_internal.hpp"

namespace m2r {

EnumerationCounts& EnumerationCounts::operator+=(const EnumerationCounts& o) {
  descriptions += o.descriptions;
  collision_free += o.collision_free;
  non_isomorphic += o.non_isomorphic;
  feasible += o.feasible;
  rings += o.rings;
  feasible_rings += o.feasible_rings;
  return *this;
}

void EnumerationStats::merge(const EnumerationStats& o) {
  for (const auto& [k, v] : o.dof) dof[k] += v;
  for (const auto& [k, v] : o.branches) branches[k] += v;
  for (const auto& [k, v] : o.depth) depth[k] += v;
  for (const auto& [k, v] : o.margin_percent) margin_percent[k] += v;
  for (const auto& [k, v] : o.required_mNm) required_mNm[k] += v;
  if (o.best && (!best || o.best->margin > best->margin)) best = o.best;
  if (o.worst && (!worst || o.worst->margin < worst->margin)) worst = o.worst;
}

ShardResult mergeResults(const std::vector<const ShardResult*>& parts) {
  ShardResult out;
  for (const ShardResult* p : parts) {
    if (p->status != RunStatus::Complete) out.status = RunStatus::Stopped;
    out.counts += p->counts;
    out.stats.merge(p->stats);
    out.static_checks += p->static_checks;
    out.screen_mismatches += p->screen_mismatches;
    out.attitudes += p->attitudes;
    out.lp_calls += p->lp_calls;
    out.screened_unstable += p->screened_unstable;
    out.screened_exact += p->screened_exact;
    out.screened_bound += p->screened_bound;
    out.screened_ambiguous += p->screened_ambiguous;
    out.required.insert(out.required.end(), p->required.begin(), p->required.end());
    out.found.insert(out.found.end(), p->found.begin(), p->found.end());
  }
  return out;
}

namespace detail {

void recordFeasible(EnumerationStats& st, const TreeDescription& t, const NotableAssembly& note, bool with_margin) {
  const int n = t.size();
  // Distributions over the undirected module tree.
  std::vector<int> degree(static_cast<size_t>(n), 0);
  std::vector<std::vector<int>> adj(static_cast<size_t>(n));
  for (int i = 1; i < n; ++i) {
    ++degree[static_cast<size_t>(i)];
    ++degree[static_cast<size_t>(t.parent[i])];
    adj[static_cast<size_t>(i)].push_back(t.parent[i]);
    adj[static_cast<size_t>(t.parent[i])].push_back(i);
  }
  const int branches = static_cast<int>(std::count(degree.begin(), degree.end(), 1));
  std::vector<int> dist(static_cast<size_t>(n), -1);
  std::vector<int> queue{note.base};
  dist[static_cast<size_t>(note.base)] = 0;
  for (size_t q = 0; q < queue.size(); ++q)
    for (int v : adj[static_cast<size_t>(queue[q])])
      if (dist[static_cast<size_t>(v)] < 0) {
        dist[static_cast<size_t>(v)] = dist[static_cast<size_t>(queue[q])] + 1;
        queue.push_back(v);
      }
  ++st.branches[branches];
  ++st.depth[*std::max_element(dist.begin(), dist.end())];
  if (!with_margin) return;
  ++st.margin_percent[std::min(95, static_cast<int>(std::floor(note.margin * 20.0)) * 5)];
  if (!st.best || note.margin > st.best->margin) st.best = note;
  if (!st.worst || note.margin < st.worst->margin) st.worst = note;
}

}  // namespace detail
}  // namespace m2r
