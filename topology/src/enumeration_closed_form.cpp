// Closed-form counts of the enumeration: the number of tree descriptions of n modules, and the number of
// ways to complete a partial description, with which the search counts colliding branches without
// growing them (docs/enumeration.md §1, §4).
#include <algorithm>

#include "enumeration_internal.hpp"

namespace m2r {

std::uint64_t closedFormDescriptions(int n, int p, int a) {
  if (n < 1) return 0;
  // C(pn, n) / ((p-1)n + 1) exactly, in 128-bit arithmetic.
  u128 c = 1;
  for (int i = 1; i <= n; ++i) c = c * static_cast<unsigned>(p * n - n + i) / static_cast<unsigned>(i);
  c /= static_cast<unsigned>((p - 1) * n + 1);
  for (int i = 1; i < n; ++i) c *= static_cast<unsigned>(a);
  return static_cast<std::uint64_t>(c);
}

namespace detail {

void buildCompletionTables(Enumerator::Impl& t) {
  const int n = t.n;
  // Slots grouped by their number of orientations a_t; T_t(x) = 1 + a_t x prod_j T_{type(j)}(x), iterated
  // to degree n, counts the subtrees that can grow from one free slot of type t.
  t.slot_type.clear();
  t.type_orients.clear();
  for (int j = 0; j < t.p; ++j) {
    const int a = static_cast<int>(t.orients[static_cast<size_t>(j)].size());
    auto it = std::find(t.type_orients.begin(), t.type_orients.end(), a);
    if (it == t.type_orients.end()) {
      t.type_orients.push_back(a);
      t.slot_type.push_back(static_cast<int>(t.type_orients.size()) - 1);
    } else {
      t.slot_type.push_back(static_cast<int>(it - t.type_orients.begin()));
    }
  }
  using Poly = std::vector<u128>;
  const size_t D = static_cast<size_t>(n) + 1;
  auto mul = [&](const Poly& a, const Poly& b) {
    Poly c(D, 0);
    for (size_t i = 0; i < D; ++i)
      if (a[i])
        for (size_t k = 0; i + k < D; ++k) c[i + k] += a[i] * b[k];
    return c;
  };
  const size_t types = t.type_orients.size();
  std::vector<Poly> T(types, Poly(D, 0));
  for (auto& poly : T) poly[0] = 1;
  for (int it = 0; it <= n; ++it) {
    Poly prod(D, 0);
    prod[0] = 1;
    for (int j = 0; j < t.p; ++j) prod = mul(prod, T[static_cast<size_t>(t.slot_type[static_cast<size_t>(j)])]);
    for (size_t ty = 0; ty < types; ++ty) {
      Poly next(D, 0);
      next[0] = 1;
      for (size_t k = 0; k + 1 < D; ++k) next[k + 1] = static_cast<unsigned>(t.type_orients[ty]) * prod[k];
      T[ty] = next;
    }
  }
  // Powers T_t^c for every count c of free slots a state can have (at most p per module).
  const size_t maxc = static_cast<size_t>(t.p) * static_cast<size_t>(n) + 1;
  t.pow_.assign(types, {});
  for (size_t ty = 0; ty < types; ++ty) {
    Poly cur(D, 0);
    cur[0] = 1;
    for (size_t c = 0; c <= maxc; ++c) {
      t.pow_[ty].push_back(cur);
      cur = mul(cur, T[ty]);
    }
  }
}

std::uint64_t completions(const Enumerator::Impl& t, const int* type_count, int k) {
  const size_t types = t.type_orients.size();
  if (types == 1) return static_cast<std::uint64_t>(t.pow_[0][static_cast<size_t>(type_count[0])][static_cast<size_t>(k)]);
  std::vector<u128> acc = t.pow_[0][static_cast<size_t>(type_count[0])];
  for (size_t ty = 1; ty < types; ++ty) {
    const auto& b = t.pow_[ty][static_cast<size_t>(type_count[ty])];
    std::vector<u128> c(acc.size(), 0);
    for (size_t i = 0; i < acc.size(); ++i)
      for (size_t j = 0; i + j < acc.size(); ++j) c[i + j] += acc[i] * b[j];
    acc = c;
  }
  return static_cast<std::uint64_t>(acc[static_cast<size_t>(k)]);
}

}  // namespace detail
}  // namespace m2r
