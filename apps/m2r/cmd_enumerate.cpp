// m2r enumerate --modules N [--level descriptions|collision_free|non_isomorphic|feasible]
//               [--load-case floor|cantilever|motion] [--list OUT.jsonl] [--required-torque OUT.csv]
//               [--report DIR] [--threads K] [--checkpoint FILE] [--module FILE] [--json]
// Every assembly N identical modules can form, level by level (docs/enumeration.md). Feasibility asks the
// automatic model through the callables topology takes: m2r::dynamics static holding torques (cantilever),
// contact statics by LP on the floor (floor), the floor check along the standard motion (motion).
// Exit codes: 0 done, 2 bad input (flags, the module file, output paths, a checkpoint of another run),
// 1 internal error, 130 interrupted (the checkpoint, if any, is saved: run the same command again to resume).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "cli_common.hpp"
#include "enumerate_io.hpp"
#include "enumerate_mpi.hpp"
#include "enumerate_report.hpp"
#include "m2r/planner/builtin_spec.hpp"
#include "m2r/dynamics/enumeration_verdicts.hpp"
#include "m2r/topology/cpus.hpp"
#include "m2r/topology/errors.hpp"

namespace m2r::cli {

namespace {

namespace fs = std::filesystem;
using namespace enumerate;
using Clock = std::chrono::steady_clock;

struct EnumerateArgs {
  int modules = 0;
  std::string level = "feasible";
  std::string load_case = "floor";
  std::string list, report, checkpoint, module_file, required;
  int threads = 0;
  int shard_modules = 0;
  int stop_after = -1;
  bool json = false;
  bool no_progress = false;
  std::string command;
  // Which output flags were given (an empty value given is an error, not "off").
  bool list_given = false, report_given = false, checkpoint_given = false, required_given = false;
};

std::atomic<bool> g_stop{false};
extern "C" void onInterrupt(int) { g_stop.store(true); }

// Whether a run needs every exact load ratio: the required-torque CSV, the report's curves and margins,
// the list's margins. A plain count decides each configuration with as few LP calls as it can.
bool needsExact(const EnumerateArgs& args) { return !args.required.empty() || !args.report.empty() || !args.list.empty(); }

// Worker threads per process: --threads, or the CPUs this process may use shared by the ranks of its host.
int threadCount(const EnumerateArgs& args, int local_ranks) {
  if (args.threads > 0) return args.threads;
  return std::max(1, usableCpuCount() / std::max(1, local_ranks));
}

// What a checkpoint must have been made by: everything that decides what shard i computes.
Json runIdentity(const Enumerator& e, const std::string& module_content, int rank, int size) {
  Json j;
  j["m2r_version"] = M2R_VERSION;
  // The module by content only (the same file under another path name is the same run).
  j["module_content"] = contentHash(module_content);
  j["request"] = e.planFingerprint();
  j["load_case"] = e.request().level == EnumerationLevel::Feasible ? Json(loadCaseName(e.request().load_case)) : Json(nullptr);
  j["rank"] = std::to_string(rank) + " of " + std::to_string(size);
  return j;
}

// A one-line progress bar on stderr, only when stderr is a terminal.
class ProgressBar {
 public:
  ProgressBar(bool enabled, std::string what) : enabled_(enabled && ::isatty(STDERR_FILENO)), what_(std::move(what)), t0_(Clock::now()) {}
  void update(int done, int total) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double s = std::chrono::duration<double>(now - t0_).count();
    const double f = total > 0 ? static_cast<double>(done) / total : 1.0;
    const int width = 30, fill = static_cast<int>(f * width);
    std::ostringstream os;
    os << "\r" << what_ << " [" << std::string(static_cast<size_t>(fill), '#') << std::string(static_cast<size_t>(width - fill), '.')
       << "] " << done << "/" << total << " shards " << std::setw(3) << static_cast<int>(100 * f) << "%  " << std::fixed
       << std::setprecision(1) << s << " s";
    if (done > 0 && done < total) os << ", ~" << s / f * (1 - f) << " s left";
    os << "   ";
    std::cerr << os.str() << std::flush;
    shown_ = true;
  }
  void finish() {
    if (enabled_ && shown_) std::cerr << "\n";
  }

 private:
  bool enabled_;
  std::string what_;
  Clock::time_point t0_, last_{};
  bool shown_ = false;
};

// The folder of the list's parts: removed when the run ends, unless it was interrupted with a checkpoint
// (which the parts of its finished shards belong to). On a failure it is removed too when this run made it
// or there is no checkpoint to resume from, so a failed run leaves only what was there before.
class PartsFolder {
 public:
  PartsFolder(std::string path, bool keep_on_failure) : path_(std::move(path)) {
    std::error_code ec;
    existed_ = fs::exists(path_, ec);
    keep_on_failure_ = keep_on_failure && existed_;
  }
  PartsFolder(const PartsFolder&) = delete;
  PartsFolder& operator=(const PartsFolder&) = delete;
  ~PartsFolder() {
    if (state_ == State::Interrupted || (state_ == State::Running && keep_on_failure_)) return;
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  void interrupted() { state_ = State::Interrupted; }
  void finished() { state_ = State::Finished; }

 private:
  enum class State { Running, Interrupted, Finished };
  std::string path_;
  bool existed_ = false, keep_on_failure_ = false;
  State state_ = State::Running;
};

struct Outcome {
  RunSummary summary;         // valid on rank 0
  bool interrupted = false;
  int shards_done = 0, shards_total = 0;
  std::vector<FoundAssembly> gallery;  // the run's assemblies when the report shows them (n <= 3)
};

// The report shows every assembly of the final level for n <= 3 (enumerate_report.hpp).
bool inGallery(int n, EnumerationLevel level) { return n <= 3 && level >= EnumerationLevel::NonIsomorphic; }

// One n, on every rank: this rank's shards (round robin) on its threads, checkpointed, then gathered and
// merged at rank 0.
Outcome runModules(const EnumerateArgs& args, std::shared_ptr<const ModuleSpec> spec, const std::string& module_content,
                   int n, EnumerationLevel level, LoadCase load_case, Communicator& comm) {
  const auto t0 = Clock::now();
  const bool to_file = !args.list.empty();
  const bool to_csv = !args.required.empty();
  const bool keep = !args.report.empty() && inGallery(n, level);
  EnumerationRequest req;
  req.modules = n;
  req.level = level;
  req.list = to_file || keep;
  req.shard_modules = args.shard_modules;
  req.required_torque = to_csv;
  dynamics::useLoadCase(req, load_case, needsExact(args));
  Enumerator e(spec, req);
  const int rank = comm.rank(), size = comm.size();
  const int threads = threadCount(args, comm.localSize());

  std::vector<int> mine;
  for (int i = rank; i < e.numShards(); i += size) mine.push_back(i);

  // Output paths are tried before any work: a bad one is exit 2 at once, not after hours.
  const std::string parts = args.list + ".parts";
  const std::string csv_parts = args.required + ".parts";
  std::optional<PartsFolder> parts_guard, csv_guard;
  // Rank 0 owns the shared folders (it concatenates the parts after every rank is done).
  if (to_file && rank == 0) parts_guard.emplace(parts, !args.checkpoint.empty());
  if (to_csv && rank == 0) csv_guard.emplace(csv_parts, !args.checkpoint.empty());
  for (const auto& [on, folder, target, what] : {std::tuple{to_file, parts, args.list, "list"}, std::tuple{to_csv, csv_parts, args.required, "required-torque CSV"}}) {
    if (!on) continue;
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec || !fs::is_directory(folder, ec))
      throw InputError(target, 0, std::string("cannot create the folder of the ") + what + "'s parts, " + folder + ": " +
                                         (ec ? ec.message() : std::string("not a folder")));
  }
  std::optional<Checkpoint> cp;
  if (!args.checkpoint.empty()) {
    const std::string path = size > 1 ? args.checkpoint + ".rank" + std::to_string(rank) + "-of-" + std::to_string(size) : args.checkpoint;
    cp.emplace(path, runIdentity(e, module_content, rank, size), e.numShards());
  }
  auto partPath = [&](int shard) { return (fs::path(parts) / ("s" + std::to_string(shard) + ".jsonl")).string(); };
  auto csvPath = [&](int shard) { return (fs::path(csv_parts) / ("s" + std::to_string(shard) + ".csv")).string(); };
  // A finished run's list is the concatenation of the parts, which are gone: it still stands for them when it
  // is the file this checkpoint recorded (same content hash).
  bool list_stands = false;
  if (to_file && cp && !cp->listHash().empty()) {
    std::error_code ec;
    list_stands = std::all_of(mine.begin(), mine.end(), [&](int i) { return cp->done(i); }) &&
                  fs::is_regular_file(args.list, ec) && contentHash(readFileBytes(args.list)) == cp->listHash();
    if (!list_stands) cp->setListHash("");
  }
  std::vector<int> todo;
  int already = 0;
  for (int i : mine) {
    if (cp && cp->done(i) && to_file && !list_stands && !fs::exists(partPath(i))) cp->forget(i);  // its list part is gone
    if (cp && cp->done(i) && to_csv && !fs::exists(csvPath(i))) cp->forget(i);  // its CSV part is gone
    if (cp && cp->done(i)) {
      ++already;
    } else {
      todo.push_back(i);
    }
  }

  if (cp) {
    cp->save();  // creates it (a path that cannot be written fails here) and marks the start
    if (rank == 0)
      std::cerr << "m2r enumerate: n = " << n << ": " << already << " of " << mine.size() << " shards done before, "
                << todo.size() << " to run; checkpoint " << cp->path() << std::endl;
  }
  ProgressBar bar(rank == 0 && !args.no_progress, "m2r enumerate n=" + std::to_string(n));
  int finished_here = 0;
  auto last_save = Clock::now();
  std::map<int, ShardResult> results;  // without checkpoint: this run's results
  EnumerationCallbacks cb;
  cb.on_shard_done = [&](int shard, const ShardResult& r) {
    if (to_file) writeListPart(partPath(shard), r.found);
    if (to_csv) writeRequiredPart(csvPath(shard), n, load_case, r.required);
    ShardResult slim = r;
    slim.found.clear();
    slim.required.clear();
    if (cp) {
      cp->add(shard, slim);
      if (Clock::now() - last_save > std::chrono::seconds(2)) {
        cp->save();
        last_save = Clock::now();
      }
    } else {
      results[shard] = std::move(slim);
    }
    ++finished_here;
    if (args.stop_after >= 0 && finished_here >= args.stop_after) g_stop.store(true);
  };
  cb.on_progress = [&](int done, int) { bar.update(already + done, static_cast<int>(mine.size())); };
  RunOptions opt;
  opt.threads = threads;
  opt.keep_found = false;
  opt.termination = TerminationCondition::whenSet(g_stop);
  bar.update(already, static_cast<int>(mine.size()));
  const ShardResult ran = runEnumeration(e, todo, opt, cb);
  bar.finish();
  if (cp) cp->save();

  Outcome out;
  const bool complete = ran.status == RunStatus::Complete;
  out.shards_total = e.numShards();
  std::map<int, ShardResult> merged;
  if (size == 1) {
    // One process: no round trip through JSON.
    out.interrupted = !complete;
    out.shards_done = already + finished_here;
    merged = cp ? cp->results() : std::move(results);
  } else {
    // Gather every rank's shard results at rank 0.
    Json mine_json;
    mine_json["complete"] = complete;
    mine_json["done"] = already + finished_here;
    Json done = Json::object();
    for (const auto& [shard, r] : cp ? cp->results() : results)
      if (shard % size == rank) done[std::to_string(shard)] = shardToJson(r);
    mine_json["shards"] = done;
    const std::vector<std::string> all = comm.gather(mine_json.dump());
    if (rank != 0) {
      out.interrupted = !complete;
      return out;
    }
    for (const std::string& text : all) {
      const Json j = Json::parse(text);
      if (!j["complete"].get<bool>()) out.interrupted = true;
      out.shards_done += j["done"].get<int>();
      for (auto it = j["shards"].begin(); it != j["shards"].end(); ++it)
        merged[std::stoi(it.key())] = shardFromJson(it.value(), "rank result", std::stoi(it.key()));
    }
  }
  if (out.interrupted) {
    if (parts_guard && cp) parts_guard->interrupted();
    if (csv_guard && cp) csv_guard->interrupted();
    return out;
  }
  std::vector<const ShardResult*> ordered{&e.prelude()};
  for (const auto& [shard, r] : merged) ordered.push_back(&r);
  out.summary.result = mergeResults(ordered);
  if (cp) {
    // Resumed records add up to every description, C(pn, n)/((p-1)n+1)·a^(n-1) (docs/enumeration.md §1),
    // checked when every passive face allows the same number a of orientations (p <= 3, a <= 4: no overflow).
    int p = 0;
    std::set<size_t> a;
    for (const FaceSpec& f : spec->faces)
      if (f.role == FaceRole::Passive) {
        ++p;
        a.insert(f.orientations.size());
      }
    if (a.size() == 1 && p <= 3 && *a.begin() <= 4) {
      const std::uint64_t expected = closedFormDescriptions(n, p, static_cast<int>(*a.begin()));
      if (out.summary.result.counts.descriptions != expected)
        throw InputError(cp->path(), 0, "the checkpoint's shard records add up to " + std::to_string(out.summary.result.counts.descriptions) +
                                            " descriptions, but " + std::to_string(n) + " modules of this module have " +
                                            std::to_string(expected) + " (docs/enumeration.md §1): the checkpoint was edited");
    }
  }
  out.summary.result.found.clear();
  // n <= 3 has no shards (a shard needs two modules below its cut): the prelude holds every assembly.
  if (keep) out.gallery = e.prelude().found;
  if (to_file && !(list_stands && todo.empty())) {
    // The prelude's assemblies come first (they exist only when there are no shards), then the shards'.
    std::vector<std::string> files;
    const std::string prelude = (fs::path(parts) / "prelude.jsonl").string();
    writeListPart(prelude, e.prelude().found);
    files.push_back(prelude);
    for (int i = 0; i < e.numShards(); ++i) files.push_back(partPath(i));
    concatenateParts(files, args.list);
    if (cp && size == 1) {
      cp->setListHash(contentHash(readFileBytes(args.list)));
      cp->save();
    }
  }
  if (to_csv) {
    std::vector<std::string> files;
    const std::string prelude = (fs::path(csv_parts) / "prelude.csv").string();
    writeRequiredPart(prelude, n, load_case, e.prelude().required);
    files.push_back(prelude);
    for (int i = 0; i < e.numShards(); ++i) files.push_back(csvPath(i));
    concatenateParts(files, args.required, kRequiredTorqueHeader);
  }
  if (parts_guard) parts_guard->finished();  // removed now
  parts_guard.reset();
  if (csv_guard) csv_guard->finished();
  csv_guard.reset();
  out.summary.modules = n;
  out.summary.level = level;
  out.summary.load_case = load_case;
  out.summary.exact_load_ratio = load_case == LoadCase::Cantilever || req.exact_load_ratio;
  out.summary.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  out.summary.shards = e.numShards();
  out.summary.threads = threads;
  out.summary.ranks = size;
  out.summary.symmetry_order = e.symmetry().order();
  out.summary.module_type = spec->name;
  return out;
}

// An interruption while the report's smaller runs are computed.
struct Interrupted {};

// A smaller n for the report, on this process only, once: its counts, and its assemblies when the gallery
// shows them. Throws InputError when interrupted (the report is not written then).
RunSummary runLocal(std::shared_ptr<const ModuleSpec> spec, int n, EnumerationLevel level, LoadCase load_case, int threads,
                    std::vector<FoundAssembly>* found) {
  const auto t0 = Clock::now();
  EnumerationRequest req;
  req.modules = n;
  req.level = level;
  req.list = found != nullptr;
  dynamics::useLoadCase(req, load_case, true);
  Enumerator e(spec, req);
  RunOptions opt;
  opt.threads = threads;
  opt.termination = TerminationCondition::whenSet(g_stop);
  RunSummary s;
  s.result = m2r::enumerate(e, opt);
  if (s.result.status != RunStatus::Complete) throw Interrupted{};
  if (found) *found = s.result.found;
  s.result.found.clear();
  s.modules = n;
  s.level = level;
  s.load_case = load_case;
  s.exact_load_ratio = true;
  s.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  s.shards = e.numShards();
  s.threads = threads;
  s.symmetry_order = e.symmetry().order();
  s.module_type = spec->name;
  return s;
}

void printText(const RunSummary& s) {
  const Json j = summaryJson(s);
  auto row = [&](const char* name, const Json& v) {
    std::cout << "  " << std::left << std::setw(16) << name << std::right << std::setw(14) << (v.is_null() ? "-" : v.dump()) << "\n";
  };
  std::cout << "m2r enumerate: " << s.modules << " modules (" << s.module_type << ", symmetry group of order "
            << s.symmetry_order << "), level " << levelName(s.level);
  if (s.level == EnumerationLevel::Feasible) std::cout << ", " << loadCaseName(s.load_case) << " load case";
  std::cout << "\n";
  row("descriptions", j["descriptions"]);
  row("collision_free", j["collision_free"]);
  row("non_isomorphic", j["non_isomorphic"]);
  row("feasible", j["feasible"]);
  row("rings", j["rings"]);
  if (!j["feasible_rings"].is_null()) row("feasible_rings", j["feasible_rings"]);
  if (j.contains("lp_calls"))
    std::cout << "  floor screen: " << j["attitudes"].dump() << " attitudes, " << j["lp_calls"].dump() << " LP calls, "
              << j["screened_unstable"].dump() << " unstable, " << j["screened_exact"].dump() << " exact, "
              << j["screened_bound"].dump() << " by bounds, " << j["screened_ambiguous"].dump() << " ambiguous\n";
  if (s.result.stats.best)
    std::cout << "  best margin  " << s.result.stats.best->margin << " (" << s.result.stats.best->slots << ", base m"
              << s.result.stats.best->base + 1 << ")\n  worst margin " << s.result.stats.worst->margin << " ("
              << s.result.stats.worst->slots << ", base m" << s.result.stats.worst->base + 1 << ")\n";
  std::cout << "  " << std::fixed << std::setprecision(2) << s.seconds << " s, " << s.shards << " shards, " << s.threads
            << " thread(s) x " << s.ranks << " process(es)\n";
}

// A filesystem error on one of the user's paths (--list, --checkpoint, --report) is bad input.
InputError pathError(const fs::filesystem_error& e) {
  std::string path = e.path1().string();
  if (!e.path2().empty()) path += " -> " + e.path2().string();
  return InputError(path, 0, "cannot use this path: " + e.code().message());
}

// Every output target the flags name, before any work: a bad one is exit 2 at once, not after the run.
void checkOutputs(const EnumerateArgs& args) {
  if (args.list_given) {
    checkOutputPath(args.list, "--list");
    const std::string parts = args.list + ".parts";
    std::error_code ec;
    if (fs::exists(parts, ec) && !fs::is_directory(parts, ec))
      throw InputError(args.list, 0, "--list: the folder of the list's parts, " + parts + ", exists and is not a folder");
  }
  if (args.checkpoint_given) checkOutputPath(args.checkpoint, "--checkpoint");
  if (args.required_given) {
    checkOutputPath(args.required, "--required-torque");
    const std::string parts = args.required + ".parts";
    std::error_code ec;
    if (fs::exists(parts, ec) && !fs::is_directory(parts, ec))
      throw InputError(args.required, 0, "--required-torque: the folder of the CSV's parts, " + parts + ", exists and is not a folder");
  }
  if (args.report_given) checkOutputFolder(args.report, "--report", {});
}

int runEnumerate(const EnumerateArgs& args) {
  const auto t0 = Clock::now();
  EnumerationLevel level;
  try {
    level = parseLevel(args.level);
  } catch (const InputError& e) {
    throw InputError(std::string("--level: ") + e.what());
  }
  LoadCase load_case;
  try {
    load_case = parseLoadCase(args.load_case);
  } catch (const InputError& e) {
    throw InputError(std::string("--load-case: ") + e.what());
  }
  if (args.modules < 1 || args.modules > 15)
    throw InputError("--modules: expected 1..15 modules, got " + std::to_string(args.modules));
  if (args.required_given && level != EnumerationLevel::Feasible)
    throw InputError("--required-torque: the required rating is computed at level feasible, got --level " + args.level);
  if (args.threads < 0 || args.threads > kMaxEnumerationThreads)
    throw InputError("--threads: expected 0 (every usable CPU) or 1.." + std::to_string(kMaxEnumerationThreads) + ", got " +
                     std::to_string(args.threads));
  if (args.shard_modules < 0)
    throw InputError("--shard-modules: expected " + shardModulesRange(args.modules) + ", got " + std::to_string(args.shard_modules));
  try {
    checkShardModules(args.modules, args.shard_modules);
  } catch (const InputError& e) {
    throw InputError(std::string("--shard-modules: ") + e.what());
  }
  checkOutputs(args);
  if (!args.list.empty() && level == EnumerationLevel::Descriptions)
    throw InputError("--list: descriptions with two modules in one cell are not valid assemblies; use --level collision_free or higher");
  std::shared_ptr<const ModuleSpec> spec;
  std::string module_content;
  if (!args.module_file.empty()) {
    spec = std::make_shared<const ModuleSpec>(loadModuleSpec(args.module_file));
    module_content = readFileBytes(args.module_file);
  } else {
    spec = planner::builtinSpecPtr();
    module_content = defaultModuleYaml();
  }
  // The report folder is made now (a path that cannot be made fails at once) and removed again, when this
  // run made it and it is still empty, if the run does not get to write the report.
  struct MadeFolder {
    std::string path;
    ~MadeFolder() {
      std::error_code ec;
      if (!path.empty()) fs::remove(path, ec);  // only an empty folder
    }
  } made_report;
  if (!args.report.empty()) {
    std::error_code ec;
    if (!fs::exists(args.report, ec)) made_report.path = args.report;
    fs::create_directories(args.report, ec);
    if (ec || !fs::is_directory(args.report, ec))
      throw InputError(args.report, 0, "--report: cannot create the report folder: " + (ec ? ec.message() : std::string("not a folder")));
  }
  std::unique_ptr<Communicator> comm = makeCommunicator();
  auto interrupted = [&](const std::string& when) {
    if (comm->rank() == 0)
      std::cerr << "m2r enumerate: interrupted " << when << "; "
                << (args.checkpoint.empty() ? "nothing was saved (use --checkpoint FILE to resume later)"
                                            : "checkpoint saved in " + args.checkpoint + ": run the same command to resume")
                << std::endl;
    comm.reset();
    return 130;
  };
  try {
    std::signal(SIGINT, onInterrupt);
    std::signal(SIGTERM, onInterrupt);
    Outcome main = runModules(args, spec, module_content, args.modules, level, load_case, *comm);
    if (main.interrupted) return interrupted("after " + std::to_string(main.shards_done) + " of " + std::to_string(main.shards_total) + " shards");
    if (comm->rank() == 0) {
      main.summary.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      if (!args.report.empty()) {
        ReportInput in;
        in.spec = spec;
        in.group = deriveModuleSymmetry(*spec);
        in.level = level;
        in.load_case = load_case;
        in.command = args.command;
        // Each smaller n once (counts and, for n <= 3, the gallery); N itself is the run above.
        const int threads = threadCount(args, 1);
        for (int n = 1; n < args.modules; ++n) {
          in.runs.push_back(runLocal(spec, n, level, load_case, threads, inGallery(n, level) ? &in.gallery[n] : nullptr));
          std::cerr << "m2r enumerate: report: n = " << n << " enumerated in " << std::fixed << std::setprecision(2)
                    << in.runs.back().seconds << " s" << std::defaultfloat << std::endl;
        }
        in.runs.push_back(main.summary);
        if (inGallery(args.modules, level)) in.gallery[args.modules] = main.gallery;
        // The required-rating curves: this load case's from the runs above, and the other static case's
        // (floor <-> cantilever; a motion run adds both) from one more pass per n.
        if (level == EnumerationLevel::Feasible) {
          in.curves[load_case] = in.runs;
          std::vector<LoadCase> others;
          if (load_case != LoadCase::Floor) others.push_back(LoadCase::Floor);
          if (load_case != LoadCase::Cantilever) others.push_back(LoadCase::Cantilever);
          for (LoadCase other : others)
            for (int n = 1; n <= args.modules; ++n) {
              in.curves[other].push_back(runLocal(spec, n, level, other, threads, nullptr));
              std::cerr << "m2r enumerate: report: the " << loadCaseName(other) << " load case for n = " << n << " in " << std::fixed
                        << std::setprecision(2) << in.curves[other].back().seconds << " s" << std::defaultfloat << std::endl;
            }
        }
        const std::string page = writeReport(args.report, in);
        made_report.path.clear();
        std::cerr << "m2r enumerate: report written to " << page << std::endl;
      }
      if (args.json) {
        printJson(summaryJson(main.summary));
      } else {
        printText(main.summary);
        if (!args.list.empty()) std::cout << "  list: " << args.list << "\n";
      }
    }
    comm.reset();
    return 0;
  } catch (const Interrupted&) {
    return interrupted("while enumerating the smaller n of the report (the report was not written)");
  } catch (const fs::filesystem_error& fe) {
    const InputError e = pathError(fe);
    if (comm->size() > 1) {
      std::cerr << "m2r: error (rank " << comm->rank() << "): " << e.what() << std::endl;
      comm->abort(2);
    }
    throw e;
  } catch (const InputError& e) {
    if (comm->size() > 1) {
      std::cerr << "m2r: error (rank " << comm->rank() << "): " << e.what() << std::endl;
      comm->abort(2);
    }
    throw;
  } catch (const std::exception& e) {
    if (comm->size() > 1) {
      std::cerr << "m2r: internal error (rank " << comm->rank() << "): " << e.what() << std::endl;
      comm->abort(1);
    }
    throw;
  }
}

}  // namespace

void addEnumerateCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("enumerate", "Count (and list) every assembly N identical modules can form, level by level");
  auto args = std::make_shared<EnumerateArgs>();
  sub->add_option("--modules", args->modules, "Number of modules N (1..15)")->required();
  sub->add_option("--level", args->level, "Stop at this level: descriptions, collision_free, non_isomorphic or feasible (default)");
  sub->add_option("--load-case", args->load_case,
                  "Feasibility on the floor (default), as a cantilever from the base, or along the standard motion: floor, cantilever or motion");
  sub->add_option("--list", args->list, "Write every assembly of the final level to this file, one assembly JSON per line");
  sub->add_option("--required-torque", args->required,
                  "Write the required motor rating (s* x rating) of every non-isomorphic configuration to this CSV (level feasible)");
  sub->add_option("--report", args->report, "Write an HTML enumeration report for n = 1..N (with its JSON/CSV) into this folder");
  sub->add_option("--threads", args->threads, "Worker threads per process, at most 256 (default 0: the CPUs this process may use, shared between the processes of a host)");
  sub->add_option("--checkpoint", args->checkpoint, "Save finished shards here and resume from it (per rank under MPI: FILE.rankR-of-K)");
  sub->add_option("--module", args->module_file, "Module file (default: the built-in M2rBot, modules/m2rbot.yaml)");
  sub->add_option("--shard-modules", args->shard_modules,
                  "Modules placed in a shard's starting state: 0 (default: from N) or 2..N-2");
  sub->add_option("--stop-after", args->stop_after, "Testing: stop as if interrupted after this many shards finished here")->group("");
  sub->add_flag("--no-progress", args->no_progress, "No progress bar (it is shown only when stderr is a terminal)");
  sub->add_flag("--json", args->json, "Print the counts as JSON");
  sub->callback([args, &exit_code, &app, sub] {
    args->list_given = sub->get_option("--list")->count() > 0;
    args->report_given = sub->get_option("--report")->count() > 0;
    args->checkpoint_given = sub->get_option("--checkpoint")->count() > 0;
    args->required_given = sub->get_option("--required-torque")->count() > 0;
    std::string cmd = "m2r enumerate --modules " + std::to_string(args->modules) + " --level " + args->level + " --load-case " + args->load_case;
    if (!args->required.empty()) cmd += " --required-torque " + args->required;
    if (!args->list.empty()) cmd += " --list " + args->list;
    if (!args->report.empty()) cmd += " --report " + args->report;
    args->command = cmd;
    (void)app;
    exit_code = runEnumerate(*args);
  });
}

}  // namespace m2r::cli
