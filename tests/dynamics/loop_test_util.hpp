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

/// σ_k / σ_1 of G(q), k its numerical rank (1 without loops): near a singular configuration some rows of G
/// are almost dependent without being dependent to the rank tolerance, and every constrained solve loses
/// about log10(σ_1/σ_k) digits there.
inline double keptConditioning(const Model& model, const Eigen::VectorXd& q) {
  LoopData ld(model);
  loopJacobian(model, ld, q);
  const int k = loopRank(model, ld);
  return k == 0 ? 1.0 : ld.singular_values[k - 1] / ld.singular_values[0];
}

/// Test states on the loops: at rest at q = 0 (every enumerated ring closes there; often a singular
/// configuration, where a q̇ with G q̇ = 0 need not be the velocity of any closed motion: Ġ q̇ may leave the
/// range of G), and projected random closed states (randomConsistentState) whose kept
/// rows of G are well conditioned (keptConditioning ≥ 1e-5). τ random in ±1.5 N m.
inline std::vector<State> loopTestStates(const Model& model, std::mt19937_64& rng, int random_states) {
  std::vector<State> out;
  State s = randomState(model.nq, rng);
  s.q.setZero();
  s.qd.setZero();
  out.push_back(s);
  for (int k = 0; k < random_states; ++k)
    if (randomConsistentState(model, rng, 0.5, s) && keptConditioning(model, s.q) >= 1e-5) out.push_back(s);
  return out;
}

/// The same assembly with its connections in reverse file order: the spanning tree (depth first from the
/// base, neighbours in file order) goes round each ring the other way and another dock closes it.
inline Assembly reversedConnections(const Assembly& a) {
  std::string text = "name: " + a.name + "-reversed\nmodules: [";
  for (int m = 0; m < a.size(); ++m) text += (m ? ", " : "") + a.ids[m];
  text += "]\nbase: " + a.ids[a.base] + "\nconnections:\n";
  for (auto c = a.connections.rbegin(); c != a.connections.rend(); ++c)
    text += "  - {active: " + a.ids[c->active] + ", passive: " + a.ids[c->passive] + ", face: " +
            a.spec->face(c->face).name + ", orientation: " + std::to_string(c->orientation) + "}\n";
  Assembly b = parseAssembly(text, a.name + "-reversed.yaml");
  b.T_world_base = a.T_world_base;
  return b;
}

}  // namespace m2r::dynamics::test
