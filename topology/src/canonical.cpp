#include "m2r/topology/canonical.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "m2r/topology/errors.hpp"

namespace m2r {

std::vector<int> passiveFaces(const ModuleSpec& spec) {
  std::vector<int> out;
  for (size_t f = 0; f < spec.faces.size(); ++f)
    if (spec.faces[f].role == FaceRole::Passive) out.push_back(static_cast<int>(f));
  return out;
}

TreeDescription treeFromDocks(const ModuleSpec& spec, int n, const std::vector<LabelledDock>& docks,
                              std::vector<int>* order) {
  if (n < 1) throw std::invalid_argument("treeFromDocks: need at least one module");
  if (static_cast<int>(docks.size()) != n - 1)
    throw std::invalid_argument("treeFromDocks: a tree of " + std::to_string(n) + " modules has " +
                                std::to_string(n - 1) + " docks, got " + std::to_string(docks.size()));
  const std::vector<int> slots = passiveFaces(spec);
  std::vector<int> face_slot(spec.faces.size(), -1);
  for (size_t j = 0; j < slots.size(); ++j) face_slot[static_cast<size_t>(slots[j])] = static_cast<int>(j);
  std::vector<std::vector<int>> child(static_cast<size_t>(n), std::vector<int>(slots.size(), -1));
  std::vector<int> dock_of(static_cast<size_t>(n), -1);
  for (size_t k = 0; k < docks.size(); ++k) {
    const LabelledDock& d = docks[k];
    if (d.active < 0 || d.active >= n || d.passive < 0 || d.passive >= n || d.active == d.passive)
      throw std::invalid_argument("treeFromDocks: dock " + std::to_string(k) + " has bad module indices");
    if (d.label.face < 0 || d.label.face >= static_cast<int>(spec.faces.size()) || face_slot[d.label.face] < 0)
      throw std::invalid_argument("treeFromDocks: dock " + std::to_string(k) + " is not onto a passive face");
    if (dock_of[d.active] >= 0) throw std::invalid_argument("treeFromDocks: an active face is used twice");
    int& c = child[d.passive][face_slot[d.label.face]];
    if (c >= 0) throw std::invalid_argument("treeFromDocks: a passive face is used twice");
    c = d.active;
    dock_of[d.active] = static_cast<int>(k);
  }
  int root = -1;
  for (int i = 0; i < n; ++i)
    if (dock_of[i] < 0) root = i;
  TreeDescription t;
  std::vector<int> pos(static_cast<size_t>(n), -1);
  std::vector<int> stack{root};
  std::vector<int> orig;
  while (!stack.empty()) {
    const int m = stack.back();
    stack.pop_back();
    pos[m] = t.size();
    orig.push_back(m);
    if (m == root) {
      t.parent.push_back(-1);
      t.dock.push_back({});
    } else {
      const LabelledDock& d = docks[static_cast<size_t>(dock_of[m])];
      t.parent.push_back(pos[d.passive]);
      t.dock.push_back(d.label);
    }
    for (size_t j = slots.size(); j-- > 0;)
      if (child[m][j] >= 0) stack.push_back(child[m][j]);
  }
  if (t.size() != n) throw std::invalid_argument("treeFromDocks: the docks do not connect all modules");
  if (order) *order = orig;
  return t;
}

TreeDescription treeFromAssembly(const Assembly& a) {
  if (!a.isTree()) throw std::invalid_argument("treeFromAssembly: '" + a.name + "' has a loop");
  std::vector<LabelledDock> docks;
  for (const Connection& c : a.connections) docks.push_back({c.active, c.passive, {c.face, c.orientation}});
  return treeFromDocks(*a.spec, a.size(), docks);
}

std::vector<LabelledDock> docksOf(const TreeDescription& tree) {
  std::vector<LabelledDock> out;
  for (int i = 1; i < tree.size(); ++i) out.push_back({i, tree.parent[i], tree.dock[i]});
  return out;
}

namespace {
std::vector<std::vector<int>> childSlots(const TreeDescription& t, const std::vector<int>& face_slot, size_t nslots) {
  std::vector<std::vector<int>> child(static_cast<size_t>(t.size()), std::vector<int>(nslots, -1));
  for (int i = 1; i < t.size(); ++i) child[t.parent[i]][face_slot[t.dock[i].face]] = i;
  return child;
}

void emitPlain(const std::vector<std::vector<int>>& child, const TreeDescription& t, int v, Code& out) {
  for (int c : child[v]) {
    if (c < 0) {
      out.push_back(0);
    } else {
      out.push_back(static_cast<std::uint8_t>(1 + t.dock[c].orientation));
      emitPlain(child, t, c, out);
    }
  }
}

std::vector<int> faceSlots(const ModuleSpec& spec) {
  std::vector<int> face_slot(spec.faces.size(), -1);
  const std::vector<int> slots = passiveFaces(spec);
  for (size_t j = 0; j < slots.size(); ++j) face_slot[static_cast<size_t>(slots[j])] = static_cast<int>(j);
  return face_slot;
}

// Parses a code (bytes) into a tree; `at` names positions in messages.
TreeDescription decode(const std::vector<int>& slots, const Code& code, const std::string& source_text) {
  TreeDescription t;
  t.parent.push_back(-1);
  t.dock.push_back({});
  size_t pos = 0;
  // Explicit stack of (module, next slot).
  std::vector<std::pair<int, size_t>> stack{{0, 0}};
  while (!stack.empty()) {
    auto& [m, j] = stack.back();
    if (j == slots.size()) {
      stack.pop_back();
      continue;
    }
    if (pos >= code.size())
      throw InputError("slot string '" + source_text + "' ends early: expected " + std::to_string(slots.size()) +
                       " characters for every module");
    const std::uint8_t b = code[pos++];
    const int slot = static_cast<int>(j++);
    if (b == 0) continue;
    const int parent = m;
    t.parent.push_back(parent);
    t.dock.push_back({slots[static_cast<size_t>(slot)], b - 1});
    stack.emplace_back(t.size() - 1, 0);
  }
  if (pos != code.size())
    throw InputError("slot string '" + source_text + "' has " + std::to_string(code.size() - pos) +
                     " characters left after the last module");
  return t;
}
}  // namespace

Code plainCode(const ModuleSpec& spec, const TreeDescription& tree) {
  const std::vector<int> face_slot = faceSlots(spec);
  const auto child = childSlots(tree, face_slot, passiveFaces(spec).size());
  Code out;
  emitPlain(child, tree, 0, out);
  return out;
}

std::string slotString(const Code& code) {
  std::string s;
  for (std::uint8_t b : code) s.push_back(b == 0 ? '-' : static_cast<char>('0' + (b - 1)));
  return s;
}

TreeDescription parseSlotString(const ModuleSpec& spec, const std::string& text) {
  Code code;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '-') {
      code.push_back(0);
    } else if (c >= '0' && c <= '9') {
      code.push_back(static_cast<std::uint8_t>(1 + (c - '0')));
    } else {
      throw InputError("slot string '" + text + "': character " + std::to_string(i + 1) + " is '" +
                       std::string(1, c) + "', expected '-' or an orientation digit");
    }
  }
  const std::vector<int> slots = passiveFaces(spec);
  TreeDescription t = decode(slots, code, text);
  for (int i = 1; i < t.size(); ++i) {
    const auto& allowed = spec.face(t.dock[i].face).orientations;
    if (std::find(allowed.begin(), allowed.end(), t.dock[i].orientation) == allowed.end())
      throw InputError("slot string '" + text + "': orientation " + std::to_string(t.dock[i].orientation) +
                       " is not allowed on face " + spec.face(t.dock[i].face).name);
  }
  return t;
}

namespace {

// The spanning tree's docks of a generated assembly (module i docks its C0 onto its parent), not yet finalized.
Assembly treeDocks(std::shared_ptr<const ModuleSpec> spec, const TreeDescription& tree, int base,
                   const Eigen::Isometry3d& T_world_base, const std::string& name) {
  Assembly a;
  a.name = name;
  a.spec = std::move(spec);
  for (int i = 0; i < tree.size(); ++i) a.ids.push_back("m" + std::to_string(i + 1));
  a.base = base;
  a.T_world_base = T_world_base;
  for (int i = 1; i < tree.size(); ++i) a.connections.push_back(connectionOf({i, tree.parent[i], tree.dock[i]}));
  return a;
}

}  // namespace

Assembly treeAssembly(std::shared_ptr<const ModuleSpec> spec, const TreeDescription& tree, int base,
                      const Eigen::Isometry3d& T_world_base, const std::string& name) {
  Assembly a = treeDocks(std::move(spec), tree, base, T_world_base, name);
  finalizeAssembly(a);
  return a;
}

Assembly ringAssembly(std::shared_ptr<const ModuleSpec> spec, const RingDescription& ring,
                      const Eigen::Isometry3d& T_world_base, const std::string& name) {
  Assembly a = treeDocks(std::move(spec), ring.tree, 0, T_world_base, name);
  a.connections.push_back(connectionOf({0, ring.closing_module, ring.closing}));
  finalizeAssembly(a);
  return a;
}

std::vector<LabelledDock> applySymmetries(const ModuleSymmetryGroup& group, const std::vector<LabelledDock>& docks,
                                          const std::vector<int>& g) {
  std::vector<LabelledDock> out = docks;
  for (LabelledDock& d : out) d.label = group.act(g.at(d.active), g.at(d.passive), d.label);
  return out;
}

CanonicalForm::CanonicalForm(const ModuleSpec& spec, const ModuleSymmetryGroup& group)
    : spec_(spec), group_(group), slot_face_(passiveFaces(spec)), face_slot_(faceSlots(spec)) {
  const size_t p = slot_face_.size();
  H_ = static_cast<size_t>(group.order());
  inv_slot_.assign(H_, std::vector<int>(p, -1));
  for (size_t h = 0; h < H_; ++h)
    for (size_t j = 0; j < p; ++j) {
      const int new_face = group.elements[h].face_map[static_cast<size_t>(slot_face_[j])];
      inv_slot_[h][static_cast<size_t>(face_slot_[new_face])] = static_cast<int>(j);
    }
}

void CanonicalForm::computeRootCodes(const TreeDescription& t) {
  n_ = t.size();
  const size_t p = slot_face_.size();
  const size_t n = static_cast<size_t>(n_);
  L_ = p * n;
  codes_.resize(n * H_ * L_);
  len_.assign(n, static_cast<int>(p));
  children_.assign(n * p, -1);
  for (int i = 1; i < n_; ++i) children_[static_cast<size_t>(t.parent[i]) * p + static_cast<size_t>(face_slot_[t.dock[i].face])] = i;
  for (int i = n_ - 1; i >= 1; --i) len_[t.parent[i]] += len_[i];
  for (int v = n_ - 1; v >= 0; --v) {
    for (size_t h = 0; h < H_; ++h) {
      std::uint8_t* out = code(v, static_cast<int>(h));
      size_t pos = 0;
      for (size_t jn = 0; jn < p; ++jn) {
        const int c = children_[static_cast<size_t>(v) * p + static_cast<size_t>(inv_slot_[h][jn])];
        if (c < 0) {
          out[pos++] = 0;
          continue;
        }
        const size_t lc = static_cast<size_t>(len_[c]);
        int best = 0;
        std::uint8_t best_byte = static_cast<std::uint8_t>(1 + group_.act(0, static_cast<int>(h), t.dock[c]).orientation);
        for (size_t hc = 1; hc < H_; ++hc) {
          const std::uint8_t b = static_cast<std::uint8_t>(1 + group_.act(static_cast<int>(hc), static_cast<int>(h), t.dock[c]).orientation);
          if (b < best_byte || (b == best_byte && std::memcmp(code(c, static_cast<int>(hc)), code(c, best), lc) < 0)) {
            best = static_cast<int>(hc);
            best_byte = b;
          }
        }
        out[pos++] = best_byte;
        std::memcpy(out + pos, code(c, best), lc);
        pos += lc;
      }
    }
  }
}

Code CanonicalForm::rootCode(int h) const { return Code(code(0, h), code(0, h) + len_[0]); }

void CanonicalForm::plainInto(const TreeDescription& t, Code& out) const {
  // Uses children_ of the last computeRootCodes(t).
  const size_t p = slot_face_.size();
  out.clear();
  std::vector<std::pair<int, size_t>> stack{{0, 0}};
  stack.reserve(static_cast<size_t>(n_));
  while (!stack.empty()) {
    auto& [v, j] = stack.back();
    if (j == p) {
      stack.pop_back();
      continue;
    }
    const int c = children_[static_cast<size_t>(v) * p + j++];
    if (c < 0) {
      out.push_back(0);
    } else {
      out.push_back(static_cast<std::uint8_t>(1 + t.dock[c].orientation));
      stack.emplace_back(c, 0);
    }
  }
}

const Code& CanonicalForm::canonicalCode(const TreeDescription& tree) {
  computeRootCodes(tree);
  const size_t L = static_cast<size_t>(len_[0]);
  int best = 0;
  for (size_t h = 1; h < H_; ++h)
    if (std::memcmp(code(0, static_cast<int>(h)), code(0, best), L) < 0) best = static_cast<int>(h);
  canonical_.assign(code(0, best), code(0, best) + L);
  return canonical_;
}

bool CanonicalForm::isCanonical(const TreeDescription& tree) {
  computeRootCodes(tree);
  const size_t L = static_cast<size_t>(len_[0]);
  // The plain code is never below code(0, 0) (that is a minimum over choices that include the plain one),
  // so the tree is canonical exactly when it equals code(0, 0) and no other root element does better.
  for (size_t h = 1; h < H_; ++h)
    if (std::memcmp(code(0, static_cast<int>(h)), code(0, 0), L) < 0) return false;
  plainInto(tree, plain_);
  return std::memcmp(plain_.data(), code(0, 0), L) == 0;
}

TreeDescription CanonicalForm::canonicalTree(const TreeDescription& tree) {
  const Code c = canonicalCode(tree);
  return decode(slot_face_, c, slotString(c));
}

Code CanonicalForm::ringCode(const RingDescription& ring) {
  const TreeDescription& t = ring.tree;
  std::vector<LabelledDock> all = docksOf(t);
  all.push_back({0, ring.closing_module, ring.closing});
  // The loop: the closing module and its ancestors up to the root.
  std::vector<int> loop;
  for (int m = ring.closing_module; m >= 0; m = t.parent[m]) loop.push_back(m);
  Code best;
  bool have = false;
  for (int s : loop) {
    std::vector<LabelledDock> docks;
    for (const LabelledDock& d : all)
      if (d.active != s) docks.push_back(d);
    const TreeDescription cut = treeFromDocks(spec_, t.size(), docks);
    const Code& c = canonicalCode(cut);
    if (!have || c < best) {
      best = c;
      have = true;
    }
  }
  return best;
}

bool CanonicalForm::isCanonicalRing(const RingDescription& ring) {
  const Code c = ringCode(ring);
  return c == plainCode(spec_, ring.tree);
}

}  // namespace m2r
