// Enumeration (topology/enumeration.hpp) as `m2r enumerate`: counts per level, and an iterator over the
// representatives that runs the search shard by shard. The feasible level's load cases (floor, cantilever,
// motion) are set up by m2r::dynamics::useLoadCase, as for `m2r enumerate`.
#include <deque>
#include <map>

#include "bindings.hpp"
#include "handles.hpp"
#include "m2r/dynamics/enumeration_verdicts.hpp"
#include "m2r/topology/enumeration.hpp"

namespace m2r::python {

using namespace pybind11::literals;

namespace {

EnumerationRequest makeRequest(int modules, const std::string& level, const std::string& load_case, bool list,
                               bool required_torque) {
  EnumerationRequest req;
  req.modules = modules;
  req.level = parseLevel(level);
  req.list = list;
  req.required_torque = required_torque;
  // The same set-up as `m2r enumerate` (dynamics/enumeration_verdicts.hpp); the required-torque records and
  // the list's margins need every exact load ratio, a count does not.
  dynamics::useLoadCase(req, parseLoadCase(load_case), required_torque || list);
  return req;
}

std::shared_ptr<ModuleSpec> specArg(const py::object& module) {
  if (module.is_none()) return std::make_shared<ModuleSpec>(defaultModuleSpec());
  return module.cast<std::shared_ptr<ModuleSpec>>();
}

py::dict countsDict(const EnumerationCounts& c) {
  return py::dict("descriptions"_a = c.descriptions, "collision_free"_a = c.collision_free,
                  "non_isomorphic"_a = c.non_isomorphic, "feasible"_a = c.feasible, "rings"_a = c.rings,
                  "feasible_rings"_a = c.feasible_rings);
}

/// m2r.Representative: one assembly of the final level.
struct Representative {
  std::string kind;  // "tree" or "ring"
  std::string slots;
  AssemblyHandle assembly;
  double margin = 0;
};

Representative representative(const FoundAssembly& f) {
  return Representative{f.kind == FoundAssembly::Kind::Ring ? "ring" : "tree", f.slots,
                        AssemblyHandle(std::make_shared<const Assembly>(f.assembly)), f.margin};
}

py::dict requiredDict(const RequiredTorque& r) {
  return py::dict("ring"_a = r.ring, "slots"_a = r.slots, "load_ratio"_a = r.load_ratio, "rating"_a = r.rating,
                  "required"_a = r.load_ratio * r.rating, "base"_a = r.base, "stable"_a = r.stable);
}

// The search for a request, planned (its prelude run) with the GIL released: for large n the prelude takes
// a while. The request's functions call no Python.
std::unique_ptr<Enumerator> makeEnumerator(std::shared_ptr<const ModuleSpec> spec, EnumerationRequest req) {
  py::gil_scoped_release release;
  return std::make_unique<Enumerator>(std::move(spec), std::move(req));
}

// Runs a whole enumeration (the prelude and every shard) with the GIL released; Ctrl-C stops it
// (KeyboardInterrupt).
ShardResult runAll(const Enumerator& e, int threads) {
  InterruptGuard guard;
  ShardResult total;
  {
    py::gil_scoped_release release;
    RunOptions o;
    o.threads = threads;
    o.termination = guard.condition();
    total = enumerate(e, o);
  }
  guard.raiseIfInterrupted();
  return total;
}

/// m2r.RepresentativeIterator: the prelude's assemblies, then each shard's, run one shard at a time.
class RepresentativeIterator {
 public:
  RepresentativeIterator(std::shared_ptr<const ModuleSpec> spec, EnumerationRequest req)
      : enumerator_(makeEnumerator(std::move(spec), std::move(req))) {
    for (const FoundAssembly& f : enumerator_->prelude().found) buffer_.push_back(f);
  }
  Representative next() {
    while (buffer_.empty()) {
      if (shard_ >= enumerator_->numShards()) throw py::stop_iteration();
      InterruptGuard guard;
      ShardResult r;
      {
        py::gil_scoped_release release;
        r = enumerator_->runShard(shard_, guard.condition());
      }
      guard.raiseIfInterrupted();
      ++shard_;
      for (FoundAssembly& f : r.found) buffer_.push_back(std::move(f));
    }
    FoundAssembly f = std::move(buffer_.front());
    buffer_.pop_front();
    return representative(f);
  }
  int shards() const { return enumerator_->numShards(); }

 private:
  std::shared_ptr<Enumerator> enumerator_;
  std::deque<FoundAssembly> buffer_;
  int shard_ = 0;
};

}  // namespace

void bindEnumeration(py::module_& m) {
  m.def("closed_form_descriptions", &closedFormDescriptions, "n"_a, "p"_a = 3, "a"_a = 4,
        "Number of tree descriptions of n modules: C(pn, n)/((p-1)n+1) a^(n-1).");

  m.def("enumerate_counts", [](int n, const std::string& level, const std::string& load_case, const py::object& module,
                               int threads) {
    auto spec = specArg(module);
    const auto e = makeEnumerator(spec, makeRequest(n, level, load_case, false, false));
    return countsDict(runAll(*e, threads).counts);
  }, "n"_a, "level"_a = "feasible", "load_case"_a = "floor", "module"_a = py::none(), "threads"_a = 0,
        "Counts per level for n modules (as `m2r enumerate --modules N --json`): descriptions, collision_free, "
        "non_isomorphic, feasible, rings, feasible_rings (0 for levels not computed). Releases the GIL; Ctrl-C "
        "raises KeyboardInterrupt.");

  m.def("required_torques", [](int n, const std::string& load_case, const py::object& module, int threads) {
    auto spec = specArg(module);
    const auto e = makeEnumerator(spec, makeRequest(n, "feasible", load_case, false, true));
    const ShardResult total = runAll(*e, threads);
    py::list out;
    for (const RequiredTorque& r : total.required) out.append(requiredDict(r));
    return out;
  }, "n"_a, "load_case"_a = "floor", "module"_a = py::none(), "threads"_a = 0,
        "One record per judged configuration (non-isomorphic trees; rings too for floor), as `m2r enumerate "
        "--required-torque`: ring, slots, load_ratio (s* at the best base), rating, required (= s* x rating, "
        "N m), base, stable. A configuration is feasible at rating R when stable and required <= R.");

  py::class_<Representative>(m, "Representative", "One assembly of an enumeration's final level.")
      .def_readonly("kind", &Representative::kind, "'tree' or 'ring'")
      .def_readonly("slots", &Representative::slots, "slot string (docs/enumeration.md)")
      .def_readonly("assembly", &Representative::assembly, "ids m1..mn in preorder")
      .def_readonly("margin", &Representative::margin, "feasible trees: static margin at the best base")
      .def("__repr__", [](const Representative& r) { return "<m2r.Representative " + r.kind + " " + r.slots + ">"; });

  py::class_<RepresentativeIterator>(m, "RepresentativeIterator")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &RepresentativeIterator::next)
      .def_property_readonly("shards", &RepresentativeIterator::shards);
  m.def("representatives", [](int n, const std::string& level, const std::string& load_case, const py::object& module) {
    if (parseLevel(level) == EnumerationLevel::Descriptions)
      throw InputError("enumeration level 'descriptions' has no representatives (expected collision_free, "
                       "non_isomorphic or feasible)");
    return RepresentativeIterator(specArg(module), makeRequest(n, level, load_case, true, false));
  }, "n"_a, "level"_a = "non_isomorphic", "load_case"_a = "floor", "module"_a = py::none(),
        "An iterator over the assemblies of the final level (as `m2r enumerate --list`), in enumeration order; "
        "the search runs one shard at a time as the iterator advances (GIL released, Ctrl-C honoured).");
}

}  // namespace m2r::python
