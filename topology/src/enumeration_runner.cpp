// The runner of the enumeration: levels by name, the shard plan (Enumerator), its fingerprint for
// checkpoints, and the thread pool that runs shards (docs/enumeration.md §4, §7).
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "enumeration_internal.hpp"
#include "m2r/topology/cpus.hpp"
#include "m2r/topology/errors.hpp"

namespace m2r {

const char* levelName(EnumerationLevel level) {
  switch (level) {
    case EnumerationLevel::Descriptions: return "descriptions";
    case EnumerationLevel::CollisionFree: return "collision_free";
    case EnumerationLevel::NonIsomorphic: return "non_isomorphic";
    case EnumerationLevel::Feasible: return "feasible";
  }
  return "?";
}

EnumerationLevel parseLevel(const std::string& name) {
  for (auto l : {EnumerationLevel::Descriptions, EnumerationLevel::CollisionFree, EnumerationLevel::NonIsomorphic,
                 EnumerationLevel::Feasible})
    if (name == levelName(l)) return l;
  throw InputError("enumeration level '" + name +
                   "' is unknown (expected descriptions, collision_free, non_isomorphic or feasible)");
}

const char* loadCaseName(LoadCase c) {
  switch (c) {
    case LoadCase::Floor: return "floor";
    case LoadCase::Cantilever: return "cantilever";
    case LoadCase::Motion: return "motion";
  }
  return "?";
}

LoadCase parseLoadCase(const std::string& name) {
  for (auto c : {LoadCase::Floor, LoadCase::Cantilever, LoadCase::Motion})
    if (name == loadCaseName(c)) return c;
  throw InputError("load case '" + name + "' is unknown (expected floor, cantilever or motion)");
}

int requiredTorqueBin(double required_Nm) {
  if (!std::isfinite(required_Nm)) return -1;
  // A value within 1e-9 N·m above a whole mN·m counts in that bin: the LP and the screen may differ by that.
  const double k = std::max(0.0, std::ceil(1000.0 * required_Nm - 1e-6));
  return k >= 2147483647.0 ? 2147483647 : static_cast<int>(k);
}

std::string shardModulesRange(int modules) {
  if (modules < 4) return "0 (automatic)";
  return "0 (automatic) or 2.." + std::to_string(modules - 2);
}

void checkShardModules(int modules, int shard_modules) {
  if (shard_modules == kNoShards || shard_modules == 0 || (shard_modules >= 2 && shard_modules <= modules - 2)) return;
  throw InputError("modules in a shard's start: expected " + shardModulesRange(modules) + " for " + std::to_string(modules) +
                   " modules (a shard needs two modules below its cut), got " + std::to_string(shard_modules));
}

Enumerator::Enumerator(std::shared_ptr<const ModuleSpec> spec, EnumerationRequest request)
    : spec_(std::move(spec)), request_(std::move(request)) {
  if (!spec_) throw std::invalid_argument("Enumerator: no module spec");
  if (request_.modules < 1 || request_.modules > 15)
    throw InputError("enumeration of " + std::to_string(request_.modules) +
                     " modules: expected 1..15 modules (counts beyond 15 overflow 64 bits)");
  const bool feasible = request_.level == EnumerationLevel::Feasible;
  const bool cantilever = request_.load_case == LoadCase::Cantilever;
  if (feasible && cantilever && !request_.static_torques)
    throw std::invalid_argument("Enumerator: level feasible in the cantilever load case needs a static torque function");
  if (feasible && !cantilever && !request_.floor_verdict)
    throw std::invalid_argument(std::string("Enumerator: level feasible in the ") + loadCaseName(request_.load_case) +
                                " load case needs a floor verdict function");
  if (feasible && !cantilever && request_.required_torque && !request_.exact_load_ratio)
    throw std::invalid_argument("Enumerator: required-torque records need exact load ratios");
  if (feasible && !request_.gravity.allFinite())
    throw std::invalid_argument("Enumerator: level feasible needs the gravity of the static torque function");
  if (!(request_.rest.contact_tolerance >= 0 && std::isfinite(request_.rest.contact_tolerance)) ||
      !(request_.rest.margin_tolerance >= 0 && std::isfinite(request_.rest.margin_tolerance)))
    throw std::invalid_argument("Enumerator: the floor tolerances must be finite and >= 0");
  checkShardModules(request_.modules, request_.shard_modules);
  group_ = deriveModuleSymmetry(*spec_);
  boxes_inside_cells_ = detail::boxesInsideCells(*spec_);
  impl_ = std::make_unique<Impl>();
  detail::buildLatticeTables(*impl_, *spec_, group_, request_.modules);
  detail::buildCompletionTables(*impl_);
  const int n = request_.modules;
  int cut = request_.shard_modules;
  // Automatic cut: 12, 192, 3520 or 69120 shards (cut 2..5 for M²rBot); a few thousand keep two threads
  // busy to the end and checkpoints small.
  if (cut == 0) cut = n >= 10 ? 5 : std::clamp(n - 3, 2, 4);
  // Shards only make sense when there is a search below them (at least two modules left to place); the
  // automatic cut for n < 4 is none.
  cut_ = cut >= 2 && cut <= n - 2 ? cut : -1;
  detail::Search search(*impl_, request_, group_, spec_, boxes_inside_cells_);
  search.plan(cut_, &shards_, &prelude_);
}

Enumerator::~Enumerator() = default;

ShardResult Enumerator::runShard(int shard, const TerminationCondition& termination) const {
  if (shard < 0 || shard >= numShards())
    throw std::out_of_range("Enumerator::runShard: shard " + std::to_string(shard) + " of " + std::to_string(numShards()));
  detail::Search search(*impl_, request_, group_, spec_, boxes_inside_cells_);
  return search.run(shards_[static_cast<size_t>(shard)], termination);
}

namespace {

// FNV-1a over a text: stable across runs, platforms and compilers (std::hash is none of these).
std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// Every field of the module, numbers in hexadecimal floating point (exact).
std::string moduleText(const ModuleSpec& s) {
  std::ostringstream os;
  os << std::hexfloat;
  auto v = [&](const Eigen::Vector3d& x) { os << x.x() << ',' << x.y() << ',' << x.z() << ';'; };
  os << s.name << '|' << s.edge << '|';
  for (const FrameSpec& f : s.frames) {
    os << f.name << '|' << f.mass << '|';
    v(f.com);
    for (int i = 0; i < 9; ++i) os << f.inertia(i) << ',';
    for (const Box& b : f.boxes) {
      os << b.name << ':';
      v(b.center);
      v(b.size);
    }
    os << '|';
  }
  v(s.joint.axis);
  v(s.joint.point);
  os << s.joint.lower << ',' << s.joint.upper << ',' << s.joint.effort << ',' << s.joint.velocity << '|';
  for (const FaceSpec& f : s.faces) {
    os << f.name << ':' << f.frame << ':' << (f.role == FaceRole::Active ? 'a' : 'p') << ':';
    for (int i = 0; i < 16; ++i) os << f.T_frame_face.matrix()(i) << ',';
    for (int o : f.orientations) os << o << ',';
    os << '|';
  }
  os << s.orientation_step << '|' << s.collision_margin << '|' << s.wheels.frame << ',' << s.wheels.radius << ','
     << s.wheels.track << ',' << s.wheels.max_speed;
  return os.str();
}

}  // namespace

std::string Enumerator::planFingerprint() const {
  std::string plan;
  for (const auto& s : shards_) {
    plan += std::to_string(s.size()) + ':';
    for (auto d : s) plan += static_cast<char>('a' + d + 1);
  }
  std::ostringstream os;
  os << spec_->name << "/module-" << std::hex << fnv1a(moduleText(*spec_)) << std::dec << "/n" << request_.modules
     << "/" << levelName(request_.level) << (request_.list ? "/list" : "") << "/cut" << cut_;
  if (request_.level == EnumerationLevel::Feasible) {
    std::ostringstream g;
    g << std::hexfloat << request_.gravity.x() << ',' << request_.gravity.y() << ',' << request_.gravity.z();
    os << "/gravity-" << std::hex << fnv1a(g.str()) << std::dec;
    os << "/" << loadCaseName(request_.load_case);
    if (request_.load_case != LoadCase::Cantilever) {
      std::ostringstream r;
      r << std::hexfloat << request_.rest.contact_tolerance << ',' << request_.rest.margin_tolerance;
      os << "/rest-" << std::hex << fnv1a(r.str()) << std::dec << (request_.exact_load_ratio ? "/exact" : "/decide");
    }
    if (request_.required_torque) os << "/required";
  }
  if (request_.explicit_descriptions) os << "/explicit";
  if (request_.always_fcl) os << "/fcl";
  if (request_.verify_static_screen) os << "/verify";
  if (request_.verify_floor_screen) os << "/verify-floor";
  os << "/g" << group_.order() << "/shards" << shards_.size() << "-" << std::hex << fnv1a(plan);
  return os.str();
}

// The pool is TBB's (a task arena of exactly the requested size, one task per shard): it hands shards to
// idle threads, and when a task throws it cancels the tasks not yet started and rethrows the first
// exception, unchanged, in the calling thread. The `failed` flag below makes the shards already running
// stop at their next poll too, so an error ends the run within a short time.
ShardResult runEnumeration(const Enumerator& e, std::span<const int> shards, const RunOptions& options,
                           const EnumerationCallbacks& callbacks) {
  if (options.threads < 0 || options.threads > kMaxEnumerationThreads)
    throw std::invalid_argument("runEnumeration: threads must be 0 (every usable CPU) or 1.." +
                                std::to_string(kMaxEnumerationThreads) + ", got " + std::to_string(options.threads));
  for (int s : shards)
    if (s < 0 || s >= e.numShards())
      throw std::out_of_range("runEnumeration: shard " + std::to_string(s) + " of " + std::to_string(e.numShards()));
  const int threads = options.threads > 0 ? options.threads : usableCpuCount();
  const size_t count = shards.size();
  std::vector<std::optional<ShardResult>> results(count);
  std::mutex mu;
  int done = 0;
  std::atomic<bool> failed{false};
  const TerminationCondition stop = options.termination || TerminationCondition::whenSet(failed);
  auto runOne = [&](size_t i) {
    if (stop.eval()) return;
    try {
      ShardResult r = e.runShard(shards[i], stop);
      if (r.status != RunStatus::Complete) return;
      std::lock_guard<std::mutex> lock(mu);
      if (failed.load()) return;
      if (callbacks.on_shard_done) callbacks.on_shard_done(shards[i], r);
      if (!options.keep_found) r.found.clear();
      results[i] = std::move(r);
      ++done;
      if (callbacks.on_progress) callbacks.on_progress(done, static_cast<int>(count));
    } catch (...) {
      failed.store(true);
      throw;
    }
  };
  if (count > 0) {
    // The arena's size is the thread count; the global limit is raised to it (TBB caps its workers at the
    // CPUs it sees otherwise), so that `threads` means what it says.
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    tbb::task_arena arena(threads);
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<size_t>(0, count, 1),
          [&](const tbb::blocked_range<size_t>& range) {
            for (size_t i = range.begin(); i != range.end(); ++i) runOne(i);
          },
          tbb::simple_partitioner());
    });
  }
  std::vector<const ShardResult*> parts;
  for (const auto& r : results)
    if (r) parts.push_back(&*r);
  ShardResult merged = mergeResults(parts);
  merged.status = done == static_cast<int>(count) ? RunStatus::Complete : RunStatus::Stopped;
  return merged;
}

ShardResult enumerate(const Enumerator& e, const RunOptions& options) {
  std::vector<int> all(static_cast<size_t>(e.numShards()));
  for (int i = 0; i < e.numShards(); ++i) all[static_cast<size_t>(i)] = i;
  const ShardResult shards = runEnumeration(e, all, options);
  return mergeResults({&e.prelude(), &shards});
}

}  // namespace m2r
