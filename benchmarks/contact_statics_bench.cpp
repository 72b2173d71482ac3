// Contact statics on the floor (dynamics/contact_statics.hpp): one contactStatics() call (rest on the floor,
// build the LP, solve it with CLP, residual check by RNEA) for 10-module assemblies, and the ring.
// docs/performance.md, "Contact statics".
//
// Names: <variant>/<case>. Variants: Warm = one ContactStaticsData per assembly, the same call repeated (the
// LP starts from its own optimal basis: the solver's fixed cost); Motion = the same with the angles
// changing from call to call (what a trajectory check does); Verdict = Motion with verdict_only (the
// certificate before the LP); Shared = one ContactStaticsData for all the
// case's assemblies (same sizes: what a sweep over assemblies does); Cold = a fresh ContactStaticsData per
// call (includes its construction); MakeData = that construction alone. Cases: tree10 = 16 seeded random 10-module trees, upright base at zero angles, that
// have an equilibrium on the floor, cycled; snake10 = a straight 10-module snake upright on its wheels;
// snake10_flat = the same upside down (every body on box corners); ring = examples/assemblies/ring.yaml.
// Counters: modules, contacts (mean over the case's assemblies).
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>

#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/topology/random_assembly.hpp"

namespace {

using namespace m2r;
using namespace m2r::dynamics;

struct Case {
  std::vector<Model> models;
  std::vector<Eigen::VectorXd> q;
  double contacts = 0, modules = 0;
};

Model modelOf(const Assembly& a) { return buildModel(std::make_shared<const KinematicTree>(buildKinematicTree(a))); }

std::string snakeYaml(int n, const std::string& rpy) {
  std::string y = "name: snake\nmodules: [";
  for (int i = 1; i <= n; ++i) y += (i > 1 ? ", s" : "s") + std::to_string(i);
  y += "]\nbase: s1\nbase_pose: {xyz: [0, 0, 0.1], rpy: " + rpy + "}\nconnections:\n";
  for (int i = 2; i <= n; ++i)
    y += "  - {active: s" + std::to_string(i) + ", passive: s" + std::to_string(i - 1) + ", face: C2, orientation: 0}\n";
  return y;
}

void add(Case& c, Model model) {
  ContactStaticsData data(model);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
  const ContactStaticsResult r = contactStatics(model, data, q);
  c.contacts += static_cast<double>(r.rest.contacts.size());
  c.modules += model.nq;
  c.models.push_back(std::move(model));
  c.q.push_back(q);
}

Case makeCase(const std::string& name) {
  Case c;
  if (name == "tree10") {
    for (std::uint64_t seed = 1; c.models.size() < 16 && seed < 1000; ++seed) {
      RandomAssemblyRequest req;
      req.modules = 10;
      req.seed = seed;
      Model m = modelOf(randomTreeAssembly(req));
      ContactStaticsData data(m);
      if (std::isfinite(contactStatics(m, data, Eigen::VectorXd::Zero(10)).load_ratio)) add(c, std::move(m));
    }
  } else if (name == "snake10") {
    add(c, modelOf(parseAssembly(snakeYaml(10, "[0, 0, 0]"), "snake10")));
  } else if (name == "snake10_flat") {
    add(c, modelOf(parseAssembly(snakeYaml(10, "[3.141592653589793, 0, 0]"), "snake10_flat")));
  } else {
    add(c, modelOf(loadAssembly(std::string(M2R_SOURCE_DIR_BENCH) + "/examples/assemblies/ring.yaml")));
  }
  const double k = static_cast<double>(c.models.size());
  c.contacts /= k;
  c.modules /= k;
  return c;
}

Case& getCase(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Case>> cases;
  auto& c = cases[name];
  if (!c) c = std::make_unique<Case>(makeCase(name));
  return *c;
}

void tag(benchmark::State& state, const Case& c) {
  state.counters["modules"] = c.modules;
  state.counters["contacts"] = c.contacts;
}

void BM_Warm(benchmark::State& state, const std::string& name) {
  Case& c = getCase(name);
  std::vector<ContactStaticsData> data;
  for (const Model& m : c.models) data.emplace_back(m);
  size_t i = 0;
  double sink = 0;
  for (auto _ : state) {
    const ContactStaticsResult r = contactStatics(c.models[i], data[i], c.q[i]);
    sink += r.load_ratio;
    benchmark::DoNotOptimize(sink);
    i = (i + 1) % c.models.size();
  }
  tag(state, c);
}

void BM_Cold(benchmark::State& state, const std::string& name) {
  Case& c = getCase(name);
  size_t i = 0;
  double sink = 0;
  for (auto _ : state) {
    ContactStaticsData data(c.models[i]);
    const ContactStaticsResult r = contactStatics(c.models[i], data, c.q[i]);
    sink += r.load_ratio;
    benchmark::DoNotOptimize(sink);
    i = (i + 1) % c.models.size();
  }
  tag(state, c);
}

/// One ContactStaticsData for every model of the case (they have the same sizes): the LP warm-starts from
/// the previous assembly's basis whenever the sizes agree, as in an enumeration over same-size assemblies.
void BM_Shared(benchmark::State& state, const std::string& name) {
  Case& c = getCase(name);
  ContactStaticsData data(c.models[0]);
  size_t i = 0;
  double sink = 0;
  for (auto _ : state) {
    const ContactStaticsResult r = contactStatics(c.models[i], data, c.q[i]);
    sink += r.load_ratio;
    benchmark::DoNotOptimize(sink);
    i = (i + 1) % c.models.size();
  }
  tag(state, c);
}

/// One ContactStaticsData per assembly, the angles changing from call to call: 16 instants per assembly
/// (seeded), each turning a random third of the joints by up to ±0.3 rad, kept only if the assembly still has
/// an equilibrium on the floor there (most such changes tip an upright assembly; the ones kept mostly turn
/// joints with vertical axes). The warm start as a trajectory check uses it, with a changing LP.
void motion(benchmark::State& state, const std::string& name, bool verdict_only) {
  Case& c = getCase(name);
  std::vector<ContactStaticsData> data;
  std::vector<std::vector<Eigen::VectorXd>> qs(c.models.size());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  double changed = 0, instants = 0;
  for (size_t m = 0; m < c.models.size(); ++m) {
    data.emplace_back(c.models[m]);
    const int n = c.models[m].nq;
    const ContactStaticsResult r0 = contactStatics(c.models[m], data[m], Eigen::VectorXd::Zero(n));
    for (int tries = 0; tries < 3000 && qs[m].size() < 16; ++tries) {
      Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
      for (int i = 0; i < n; ++i)
        if (rng() % 3 == 0) q[i] = u(rng);
      const ContactStaticsResult r = contactStatics(c.models[m], data[m], q);
      if (!std::isfinite(r.load_ratio)) continue;
      qs[m].push_back(q);
      changed += std::abs(r.load_ratio - r0.load_ratio) > 1e-9;
      instants += 1;
    }
    if (qs[m].empty()) qs[m].push_back(Eigen::VectorXd::Zero(n));
  }
  ContactStaticsRequest request;
  request.verdict_only = verdict_only;
  size_t i = 0, k = 0;
  double sink = 0, calls = 0, certified = 0;
  for (auto _ : state) {
    const ContactStaticsResult r = contactStatics(c.models[i], data[i], qs[i][k], request);
    sink += r.load_ratio;
    benchmark::DoNotOptimize(sink);
    calls += 1;
    certified += r.certified;
    if (++k == qs[i].size()) {
      k = 0;
      i = (i + 1) % c.models.size();
    }
  }
  tag(state, c);
  state.counters["instants"] = instants;
  state.counters["s_changed"] = instants > 0 ? changed / instants : 0;  // share whose s* differs from q = 0
  if (verdict_only) state.counters["certified"] = calls > 0 ? certified / calls : 0;  // share without the LP
}

void BM_Motion(benchmark::State& state, const std::string& name) { motion(state, name, false); }

/// Motion with ContactStaticsRequest::verdict_only: the certificate tried before the LP (docs/statics.md,
/// "A certificate before the LP"); `certified` = the share of calls it decided.
void BM_Verdict(benchmark::State& state, const std::string& name) { motion(state, name, true); }

/// Only the construction of a ContactStaticsData (part of every cold call).
void BM_MakeData(benchmark::State& state, const std::string& name) {
  Case& c = getCase(name);
  for (auto _ : state) {
    ContactStaticsData data(c.models[0]);
    benchmark::DoNotOptimize(data.solver.get());
  }
  tag(state, c);
}

}  // namespace

#define M2R_CONTACT_BENCH(variant, name)                                                                  \
  BENCHMARK_CAPTURE(BM_##variant, name, std::string(#name))                                               \
      ->Unit(benchmark::kMicrosecond)                                                                      \
      ->Repetitions(5)                                                                                     \
      ->ReportAggregatesOnly(true)
M2R_CONTACT_BENCH(Warm, tree10);
M2R_CONTACT_BENCH(Cold, tree10);
M2R_CONTACT_BENCH(Shared, tree10);
M2R_CONTACT_BENCH(Motion, tree10);
M2R_CONTACT_BENCH(Verdict, tree10);
M2R_CONTACT_BENCH(MakeData, tree10);
M2R_CONTACT_BENCH(Warm, snake10);
M2R_CONTACT_BENCH(Motion, snake10);
M2R_CONTACT_BENCH(Verdict, snake10);
M2R_CONTACT_BENCH(Warm, snake10_flat);
M2R_CONTACT_BENCH(Cold, snake10_flat);
M2R_CONTACT_BENCH(Warm, ring);

BENCHMARK_MAIN();
