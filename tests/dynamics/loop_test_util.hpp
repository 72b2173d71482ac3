#pragma once
// Loop assemblies for the closed-loop tests: the example ring and the enumerator's non-isomorphic rings
// (topology/enumeration.hpp), and consistent random states on them (projected onto the constraints).
#include <random>
#include <string>
#include <vector>

#include "m2r/dynamics/loop_constraints.hpp"
#include "m2r/topology/enumeration.hpp"
#include "test_util.hpp"

namespace m2r::dynamics::test {

inline Assembly exampleRing() {
  return loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/ring.yaml");
}

/// Every non-isomorphic ring of n modules the enumerator lists (upright on its first module).
inline std::vector<Assembly> enumeratedRings(int n) {
  EnumerationRequest req;
  req.modules = n;
  req.level = EnumerationLevel::NonIsomorphic;
  req.list = true;
  Enumerator e(std::make_shared<ModuleSpec>(defaultModuleSpec()), req);
  RunOptions opt;
  opt.threads = 1;
  const ShardResult r = enumerate(e, opt);
  std::vector<Assembly> rings;
  for (const FoundAssembly& f : r.found)
    if (f.kind == FoundAssembly::Kind::Ring) rings.push_back(f.assembly);
  return rings;
}

/// A random state on the loops: q starts from `spread` · uniform(−1, 1) rad about zero (where every
/// enumerated ring closes) and is projected onto r(q) = 0, q̇ (uniform ±2 rad/s) onto G q̇ = 0. Returns false
/// when the projection does not converge (the caller draws again).
inline bool randomConsistentState(const Model& model, std::mt19937_64& rng, double spread, State& s) {
  s = randomState(model.nq, rng);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < model.nq; ++i) s.q[i] = spread * u(rng);
  LoopData ld(model);
  const LoopProjectionResult p = projectOntoLoops(model, ld, s.q, &s.qd);
  return p.status == LoopProjectionStatus::Converged && s.q.cwiseAbs().maxCoeff() < 0.5 * M_PI;
}

}  // namespace m2r::dynamics::test
