#include "m2r/planner/state_key.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <functional>
#include <utility>

#include "m2r/topology/symmetry.hpp"

namespace m2r::planner {
namespace {

void appendInt(std::string& out, long long v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
  out += ',';
}

// An angle to 10⁻⁶ rad (the joint grid's index; llround is odd, so -alpha writes as minus alpha's text).
long long micro(double alpha) { return std::llround(alpha * 1e6); }

// Whether every value has its negative among the values (to 10⁻⁹ rad).
bool symmetricAboutZero(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [&](double v) {
    return std::any_of(values.begin(), values.end(), [&](double w) { return std::abs(v + w) <= 1e-9; });
  });
}

}  // namespace

StateKey::StateKey(const ModuleSpec& spec, const ModuleSymmetryGroup& group, const std::vector<double>& joint_grid)
    : group_(group), num_faces_(static_cast<int>(spec.faces.size())) {
  const bool flips = symmetricAboutZero(joint_grid) && std::abs(spec.joint.lower + spec.joint.upper) <= 1e-9;
  for (int g = 0; g < group.order(); ++g)
    if (group.elements[static_cast<size_t>(g)].axis_sign > 0 || flips) elements_.push_back(g);
}

std::string StateKey::labelled(const std::vector<Connection>& connections, const std::vector<double>& alpha) const {
  std::vector<std::array<int, 4>> docks;
  docks.reserve(connections.size());
  for (const Connection& c : connections) docks.push_back({c.active, c.passive, c.face, c.orientation});
  std::sort(docks.begin(), docks.end());
  std::string key;
  key.reserve(docks.size() * 8 + alpha.size() * 4);
  for (const auto& d : docks) {
    for (int v : d) appendInt(key, v);
    key += ';';
  }
  key += '|';
  for (double a : alpha) appendInt(key, micro(a));
  return key;
}

std::string StateKey::relabelled(const std::vector<Connection>& connections, const std::vector<double>& alpha,
                                 const std::vector<char>& inert) const {
  return write(connections, alpha, [&](std::string& out, int u, int g) {
    appendInt(out, group_.elements[static_cast<size_t>(g)].axis_sign * micro(alpha[static_cast<size_t>(u)]));
    if (!inert.empty() && inert[static_cast<size_t>(u)]) out += 'i';
  }, [&](std::string& key, const std::vector<Connection>& ring, const std::vector<double>& ring_alpha, const std::vector<char>&) {
    key += labelled(ring, ring_alpha);
  });
}

std::string StateKey::redescribed(const std::vector<Connection>& connections, const std::vector<double>& alpha,
                                  const std::vector<Eigen::Vector3d>& up) const {
  // Up in the frame M·G is G^T·up.
  const auto upText = [&](std::string& out, const Eigen::Vector3d& v, int g) {
    const Eigen::Vector3d w =
        latticeRotations()[static_cast<size_t>(group_.elements[static_cast<size_t>(g)].rotation)].cast<double>().transpose() * v;
    for (int i = 0; i < 3; ++i) appendInt(out, micro(w[i]));
  };
  return write(connections, alpha, [&](std::string& out, int u, int g) {
    out += 'm';
    appendInt(out, u);
    appendInt(out, group_.elements[static_cast<size_t>(g)].axis_sign * micro(alpha[static_cast<size_t>(u)]));
    upText(out, up[static_cast<size_t>(u)], g);
  }, [&](std::string& key, const std::vector<Connection>& ring, const std::vector<double>& ring_alpha,
         const std::vector<char>& in_ring) {
    key += labelled(ring, ring_alpha);
    key += '^';
    for (size_t u = 0; u < in_ring.size(); ++u)
      if (in_ring[u]) upText(key, up[u], 0);
  });
}

std::string StateKey::write(const std::vector<Connection>& connections, const std::vector<double>& alpha,
                            const std::function<void(std::string&, int, int)>& module,
                            const std::function<void(std::string&, const std::vector<Connection>&,
                                                     const std::vector<double>&, const std::vector<char>&)>& rings) const {
  const int n = static_cast<int>(alpha.size());
  const int nf = num_faces_;
  const int ng = static_cast<int>(elements_.size());
  // child[u * nf + f]: the module docked at face f of u (-1: predicted, any free module; -2: none).
  std::vector<int> child(static_cast<size_t>(n * nf), -2), orientation(static_cast<size_t>(n * nf), 0);
  std::vector<char> c0_used(static_cast<size_t>(n), 0), written(static_cast<size_t>(n), 0);
  for (const Connection& c : connections) {
    const size_t slot = static_cast<size_t>(c.passive * nf + c.face);
    child[slot] = c.active;
    orientation[slot] = c.orientation;
    if (c.active >= 0) c0_used[static_cast<size_t>(c.active)] = 1;
  }
  // text(u, k): u's subtree with u described by elements_[k], each child by its best element. Memoized:
  // every (module, element) is written once, so a chain costs n·|H|² texts, not |H|^n.
  std::vector<std::string> memo(static_cast<size_t>(n * ng));
  std::vector<char> done(static_cast<size_t>(n * ng), 0);
  std::function<const std::string&(int, int)> text = [&](int u, int k) -> const std::string& {
    const size_t at = static_cast<size_t>(u * ng + k);
    if (done[at]) return memo[at];
    written[static_cast<size_t>(u)] = 1;
    const int g = elements_[static_cast<size_t>(k)];
    std::string out = "(";
    module(out, u, g);
    std::vector<std::pair<int, std::string>> docked;  // (face under g, its best text)
    for (int f = 0; f < nf; ++f) {
      const size_t slot = static_cast<size_t>(u * nf + f);
      if (child[slot] == -2) continue;
      std::string best;
      int best_face = -1;
      for (int kc = 0; kc < ng; ++kc) {
        const DockLabel d = group_.act(elements_[static_cast<size_t>(kc)], g, {f, orientation[slot]});
        std::string t = "f";
        appendInt(t, d.face);
        appendInt(t, d.orientation);
        if (child[slot] < 0) {
          t += '?';
        } else {
          t += text(child[slot], kc);
        }
        if (best_face < 0 || t < best) {
          best = std::move(t);
          best_face = d.face;
        }
      }
      docked.emplace_back(best_face, std::move(best));
    }
    std::sort(docked.begin(), docked.end());
    for (const auto& d : docked) out += d.second;
    out += ')';
    memo[at] = std::move(out);
    done[at] = 1;
    return memo[at];
  };
  std::vector<std::string> trees;
  for (int u = 0; u < n; ++u) {
    if (c0_used[static_cast<size_t>(u)]) continue;
    std::string best = text(u, 0);
    for (int k = 1; k < ng; ++k) best = std::min(best, text(u, k));
    trees.push_back(std::move(best));
  }
  std::sort(trees.begin(), trees.end());
  std::string key;
  for (const std::string& t : trees) key += t;
  // The rings' modules, if any, by index.
  std::vector<Connection> rest;
  for (const Connection& c : connections)
    if (!written[static_cast<size_t>(c.passive)]) rest.push_back(c);
  if (!rest.empty()) {
    std::vector<double> ring_alpha;
    std::vector<char> in_ring(static_cast<size_t>(n), 0);
    for (int u = 0; u < n; ++u) {
      in_ring[static_cast<size_t>(u)] = written[static_cast<size_t>(u)] ? 0 : 1;
      ring_alpha.push_back(written[static_cast<size_t>(u)] ? 0.0 : alpha[static_cast<size_t>(u)]);
    }
    key += '#';
    rings(key, rest, ring_alpha, in_ring);
  }
  return key;
}

}  // namespace m2r::planner
