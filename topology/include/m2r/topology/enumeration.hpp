#pragma once
// Enumeration of every assembly n identical modules can form (docs/enumeration.md).
//
// Levels, each a subset of the one before:
//   descriptions    rooted plane trees: the module with a free active face is the root, every other module
//                   docks its active face onto a passive face of its parent with an allowed orientation;
//   collision_free  descriptions whose modules, at zero joint angles, sit in distinct lattice cells and pass
//                   the FCL self-collision check;
//   non_isomorphic  one representative (canonical.hpp) per physically distinct robot;
//   feasible        non-isomorphic trees that hold themselves in the request's load case (LoadCase): resting
//                   on the floor on a module's wheels, stable, contact-statics load ratio s* <= 1 (Floor; rings
//                   are judged too), the same along the standard motion (Motion), or with one module's U_a fixed
//                   upright, nothing else touching the floor, the static holding torques within the rating
//                   (Cantilever); for the best base.
// and rings: non-isomorphic single-loop assemblies (n docks) that close at zero joint angles.
//
// The search grows descriptions one module at a time in preorder, keeps occupied lattice cells in a fixed
// grid and prunes a branch as soon as a module lands in an occupied cell (branches that collide are still
// counted as descriptions, in closed form). Representatives are generated in an orderly way: a dock whose
// orientation is not the smallest its child's symmetries can give is never grown further (a representative
// never has one), and each finished tree is kept only if its code is the canonical code, so no set of seen
// robots is ever stored. The search is cut into shards (the subtrees below the states where the k-th
// module is placed) that run independently on any thread or process, in a fixed order.
//
// Sources: closed-form counts in enumeration_closed_form.cpp, the lattice tables and the search in
// enumeration_lattice.cpp and enumeration_search.cpp, rings in enumeration_rings.cpp, feasibility in
// enumeration_feasibility.cpp (cantilever) and enumeration_floor.cpp (floor, motion), counts and distributions in enumeration_statistics.cpp, the shard plan and
// the thread pool in enumeration_runner.cpp (all in topology/src).
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "m2r/topology/canonical.hpp"
#include "m2r/topology/floor_contact.hpp"
#include "m2r/topology/kinematic_tree.hpp"
#include "m2r/topology/termination.hpp"

namespace m2r {

enum class EnumerationLevel { Descriptions = 0, CollisionFree = 1, NonIsomorphic = 2, Feasible = 3 };
/// "descriptions", "collision_free", "non_isomorphic", "feasible".
const char* levelName(EnumerationLevel level);
/// Inverse of levelName(); throws InputError "enumeration level 'NAME' is unknown (expected ...)".
EnumerationLevel parseLevel(const std::string& name);

/// Static gravity torques of a tree assembly at zero joint angles: one per module in assembly order, N·m,
/// written into `tau` (resized by the callee). The tree's base is fixed to the world at
/// assembly.T_world_base, under the gravity EnumerationRequest::gravity names. Called from several threads
/// at once: it must be thread-safe. The enumeration takes it from above (m2r::dynamics, wired in by the
/// apps layer) so that topology does not link dynamics.
using StaticTorqueFn = std::function<void(const KinematicTree& tree, Eigen::VectorXd& tau)>;

/// Most worker threads a run takes (RunOptions::threads, `m2r enumerate --threads`). Far more than any
/// machine m2r runs on has cores; a larger request is a mistake, not a wish for speed.
inline constexpr int kMaxEnumerationThreads = 256;

/// The name of the cantilever load case (the base fixed, nothing else touches the floor).
inline constexpr const char* kCantileverLoadCase = "cantilever";

/// What the level `feasible` asks of a configuration (docs/enumeration.md §5):
///   Floor       resting on the floor on its base module's wheels (U_a upright) at zero angles, stable, with
///               the contact-statics load ratio s* <= 1, for the best attitude;
///   Cantilever  the base fixed upright, nothing else touching the floor, the static holding torques within
///               the rating, for the best base;
///   Motion      like Floor, along the standard motion (docs/enumeration.md §5.3) at every sampled instant.
enum class LoadCase { Floor, Cantilever, Motion };
/// "floor", "cantilever", "motion".
const char* loadCaseName(LoadCase c);
/// Inverse of loadCaseName(); throws InputError "load case 'NAME' is unknown (expected floor, cantilever or motion)".
LoadCase parseLoadCase(const std::string& name);

/// The floor (or motion) verdict of one placement: what m2r::dynamics::contactStatics() (or the motion check)
/// says about the assembly resting on the floor with the attitude of tree.assembly->T_world_base at zero
/// joint angles (for Motion: along the standard motion from there). The assembly is the class member the
/// floor judges (docs/enumeration.md §5.2: every module re-described so that its lowest side is down),
/// based at module 0.
struct FloorVerdict {
  bool stable = false;  ///< restOnFloor's verdict (Motion: at every instant)
  /// s* = min over admissible contact forces of max_i |tau_i| / rating_i (Motion: the worst instant's);
  /// +infinity when no equilibrium exists. Reported also when not stable, if an equilibrium exists.
  double load_ratio = std::numeric_limits<double>::infinity();
};
/// Called from several threads at once: must be thread-safe. The apps layer wires in m2r::dynamics (the LP),
/// so that topology does not link dynamics. The request's `rest` tolerances must be the ones it uses.
/// `workspace` belongs to the calling search (one per shard, empty at its start, never shared between
/// threads): the function may keep a reusable solver workspace there. Because each shard starts empty and
/// calls in a fixed order, results that depend on a warm start are the same for any thread or rank count.
using FloorVerdictFn = std::function<FloorVerdict(const KinematicTree& tree, std::shared_ptr<void>& workspace)>;

struct EnumerationRequest {
  int modules = 1;
  EnumerationLevel level = EnumerationLevel::Feasible;
  /// Deliver every assembly of the final level (collision_free and above) in ShardResult::found.
  bool list = false;
  /// The load case of level Feasible (the library's default is Cantilever; `m2r enumerate` defaults to Floor).
  LoadCase load_case = LoadCase::Cantilever;
  /// Required for level Feasible with the Cantilever load case.
  StaticTorqueFn static_torques;
  /// Required for level Feasible with the Floor or Motion load case.
  FloorVerdictFn floor_verdict;
  /// The contact and stability tolerances floor_verdict applies (its restOnFloor request): the floor screen
  /// (docs/enumeration.md §5.2) predicts its verdict with them.
  RestOnFloorRequest rest;
  /// Floor/Motion: find the exact s* of the best attitude of every configuration (the margins, the
  /// required-torque records and their histogram need it). Without it a configuration is decided as soon as
  /// one attitude is proven feasible (fewer LP calls); the margin statistics are then not kept.
  bool exact_load_ratio = true;
  /// Deliver one RequiredTorque record per non-isomorphic configuration in ShardResult::required.
  bool required_torque = false;
  /// Test switch (Floor/Motion): call floor_verdict for every candidate attitude and compare it with the
  /// floor screen; disagreements are counted in ShardResult::screen_mismatches and the function is obeyed.
  bool verify_floor_screen = false;
  /// Gravity in the world frame (z up, the floor is z = 0), m/s²: the gravity `static_torques` applies.
  /// The static screen (docs/enumeration.md §5) predicts the function's torques with it; the function
  /// decides. Required (finite) for level Feasible; the apps layer passes m2r::dynamics::kStandardGravity.
  Eigen::Vector3d gravity = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// Modules placed in a shard's starting state: 0 picks one from `modules`, kNoShards runs everything in
  /// the prelude, 2..modules-2 cuts there (a shard needs two modules below its cut). Any other value is an
  /// InputError (checkShardModules).
  int shard_modules = 0;
  /// Test switch: grow colliding branches module by module instead of counting them in closed form, and
  /// take no shortcut at the last module (slow; the generator's reference).
  bool explicit_descriptions = false;
  /// Test switch: check every collision-free candidate with FCL even when the module's boxes provably
  /// stay inside their own lattice cells.
  bool always_fcl = false;
  /// Test switch: call static_torques for every candidate base, not only for the best one the static
  /// screen finds (docs/enumeration.md §5), and count disagreements in ShardResult::screen_mismatches.
  bool verify_static_screen = false;
};

/// Counts per level; levels that were not computed stay 0 (EnumerationResult says which were).
struct EnumerationCounts {
  std::uint64_t descriptions = 0, collision_free = 0, non_isomorphic = 0, feasible = 0, rings = 0;
  /// Rings that pass the Floor load case (Floor only; Cantilever and Motion do not judge rings).
  std::uint64_t feasible_rings = 0;
  EnumerationCounts& operator+=(const EnumerationCounts& o);
  bool operator==(const EnumerationCounts&) const = default;
};

/// A configuration worth remembering (best and worst static margins).
struct NotableAssembly {
  std::string slots;       ///< slotString() of the representative (docs/enumeration.md §1)
  int base = -1;           ///< preorder index of the best base
  int base_symmetry = 0;   ///< symmetry element the base is re-described by to stand upright
  double margin = 0;       ///< 1 - max_i |tau_i| / rating at that base
};

/// Distributions for the report. Histograms map a value to a count.
struct EnumerationStats {
  std::map<int, std::uint64_t> dof;              ///< over non-isomorphic trees and rings: mobility at zero angles
  std::map<int, std::uint64_t> branches;         ///< over feasible trees: modules with exactly one dock
  std::map<int, std::uint64_t> depth;            ///< over feasible trees: docks from the best base to the farthest module
  std::map<int, std::uint64_t> margin_percent;   ///< over feasible trees: floor(100 * margin) in steps of 5
  /// Over every judged configuration (non-isomorphic trees; rings too for Floor): the required motor rating
  /// s* x rating in whole mN·m rounded up (requiredTorqueBin()), -1 for none (no base, unstable, no
  /// equilibrium). Cumulated, it is the feasible count as a function of the rating. Kept when the load
  /// ratios are exact (always for Cantilever; EnumerationRequest::exact_load_ratio otherwise).
  std::map<int, std::uint64_t> required_mNm;
  std::optional<NotableAssembly> best, worst;    ///< largest and smallest margin (first found on ties)
  void merge(const EnumerationStats& o);
};

/// The bin of EnumerationStats::required_mNm for a required rating in N·m: ceil(1000 * required - 1e-6) (a
/// value within 1e-9 N·m above a whole mN·m counts in that bin: LP and screen values differ by that much),
/// -1 when not finite.
int requiredTorqueBin(double required_Nm);

/// The load one configuration needs (EnumerationRequest::required_torque).
struct RequiredTorque {
  bool ring = false;
  std::string slots;           ///< slotString() of the representative (a ring: of its tree)
  double load_ratio = std::numeric_limits<double>::infinity();  ///< s* at the best base (+inf: none)
  double rating = 0;           ///< the module's motor rating, N·m (required rating = load_ratio * rating)
  int base = -1;               ///< preorder index of the best base (-1: none)
  int base_symmetry = 0;       ///< its symmetry element (docs/enumeration.md §5)
  bool stable = false;         ///< Floor/Motion: the best base's attitude is stable; Cantilever: a base exists
};

/// One assembly of the final level.
struct FoundAssembly {
  enum class Kind { Tree, Ring } kind = Kind::Tree;
  std::string slots;             ///< slotString() of the tree (for a ring: of the tree without its closing dock)
  Assembly assembly;             ///< ids m1..mn in preorder; for feasible trees based at the best base, upright
  double margin = 0;             ///< feasible trees: static margin at the best base
};

/// What one shard (or a merge of several) found. `status` is Complete when every part ran to its end;
/// Stopped when the termination condition ended a part first (a stopped shard contributes nothing: its
/// counts are dropped, never half-counted).
struct ShardResult {
  RunStatus status = RunStatus::Complete;
  EnumerationCounts counts;
  EnumerationStats stats;
  std::vector<FoundAssembly> found;   ///< in enumeration order (request.list)
  std::uint64_t static_checks = 0;    ///< calls of the static-torque function
  std::uint64_t screen_mismatches = 0;  ///< trees where the static (or floor) screen and the function disagreed
  std::vector<RequiredTorque> required;  ///< in enumeration order (request.required_torque)
  /// Floor/Motion: what the floor screen did (docs/enumeration.md §5.2). Attitudes are candidate placements
  /// with distinct world up; each is either decided by the screen or passed to floor_verdict (lp_calls).
  std::uint64_t attitudes = 0;            ///< candidate attitudes considered
  std::uint64_t lp_calls = 0;             ///< calls of floor_verdict
  std::uint64_t screened_unstable = 0;    ///< attitudes rejected as unstable by the lattice geometry
  std::uint64_t screened_exact = 0;       ///< attitudes whose s* the screen knows exactly (one loaded body, bounds meet)
  std::uint64_t screened_bound = 0;       ///< attitudes decided by a bound on s* (or not needed), no LP
  std::uint64_t screened_ambiguous = 0;   ///< attitudes too close to a tolerance for the screen: asked the LP
};

/// EnumerationRequest::shard_modules: no shards, everything runs in the prelude.
inline constexpr int kNoShards = -1;
/// The values a user may give for the shard cut with `modules` modules, as text: "0 (automatic) or 2..N-2"
/// ("0 (automatic)" alone when N < 4).
std::string shardModulesRange(int modules);
/// Throws InputError (naming no flag; the caller adds it) unless `shard_modules` is kNoShards or in
/// shardModulesRange(modules).
void checkShardModules(int modules, int shard_modules);

/// The search for one request, cut into shards. Built once; runShard() may be called from many threads.
class Enumerator {
 public:
  /// Plans the shards (and runs the prelude, which for small n is the whole search). Throws InputError
  /// when modules is outside 1..15 (counts beyond n = 15 overflow 64 bits), shard_modules is out of range
  /// (checkShardModules) or the module is not a lattice
  /// module (docs/enumeration.md §4), std::invalid_argument when level Feasible comes without
  /// static_torques or a finite gravity.
  Enumerator(std::shared_ptr<const ModuleSpec> spec, EnumerationRequest request);
  ~Enumerator();
  Enumerator(const Enumerator&) = delete;
  Enumerator& operator=(const Enumerator&) = delete;

  const EnumerationRequest& request() const { return request_; }
  const ModuleSpec& spec() const { return *spec_; }
  const ModuleSymmetryGroup& symmetry() const { return group_; }
  /// True when every collision box, shrunk by the collision margin, lies inside its module's own lattice
  /// cell at zero angles for every dock, so that distinct cells already mean no FCL collision.
  bool boxesInsideCells() const { return boxes_inside_cells_; }

  /// Number of shards; shard ids are 0..numShards()-1 in enumeration order.
  int numShards() const { return static_cast<int>(shards_.size()); }
  /// What the search found while cutting itself into shards (small cases finish here). Count it once.
  const ShardResult& prelude() const { return prelude_; }
  /// Runs one shard. Thread-safe (each call uses its own workspace). `termination` is polled every ~1000
  /// search nodes; when it becomes true the shard is abandoned and an empty result with status Stopped
  /// returned. Exceptions of the static torque function pass through.
  ShardResult runShard(int shard, const TerminationCondition& termination = TerminationCondition::never()) const;
  /// Stable fingerprint of the shard plan for checkpoints: every field of the module (geometry, masses,
  /// joint, faces, at full precision), the request (modules, level, list, shard cut, gravity, test
  /// switches) and the shard plan itself. Equal fingerprints mean shard i is the same work.
  std::string planFingerprint() const;

  struct Impl;

 private:
  std::shared_ptr<const ModuleSpec> spec_;
  EnumerationRequest request_;
  ModuleSymmetryGroup group_;
  bool boxes_inside_cells_ = false;
  int cut_ = -1;                                   // modules placed in a shard's start, -1: no shards
  std::vector<std::vector<std::int8_t>> shards_;   // decision paths
  ShardResult prelude_;
  std::unique_ptr<Impl> impl_;
};

/// Callbacks of runEnumeration(). All are called with a lock held (never concurrently). An exception a
/// callback throws ends the run like an exception of the search (see runEnumeration()).
struct EnumerationCallbacks {
  /// A shard finished (any order). Its result is also merged into the returned total.
  std::function<void(int shard, const ShardResult& result)> on_shard_done;
  /// Progress: shards of this call finished so far out of `total` (the number of shards passed).
  std::function<void(int done, int total)> on_progress;
};

struct RunOptions {
  /// Worker threads, the calling thread included: 1..kMaxEnumerationThreads, or 0 for usableCpuCount()
  /// (m2r/topology/cpus.hpp). Other values throw std::invalid_argument.
  int threads = 0;
  /// Keep found assemblies in the merged result (else only the callbacks see them).
  bool keep_found = true;
  /// Polled before every shard and inside running shards; when true, they are abandoned.
  TerminationCondition termination;
};

/// Runs exactly the shards listed in `shards` (none when it is empty) on a TBB task arena of
/// options.threads threads. Returns the merged result of the shards that finished, in the order of
/// `shards` (the prelude is not included), so found assemblies come in enumeration order whatever the
/// thread count when `shards` is ascending. Status Complete when every listed shard finished, Stopped when
/// the termination condition ended some first (the callbacks saw exactly the ones that finished).
///
/// Errors: the first exception thrown by any shard or callback stops the other workers (their running
/// shards are abandoned at the next poll, no new shard starts) and is rethrown here, on the calling thread,
/// as the same exception. std::out_of_range for a shard id outside 0..numShards()-1.
ShardResult runEnumeration(const Enumerator& enumerator, std::span<const int> shards, const RunOptions& options,
                           const EnumerationCallbacks& callbacks = {});

/// The whole enumeration: the prelude and every shard, merged in shard order (status Stopped when the
/// termination condition ended it first).
ShardResult enumerate(const Enumerator& enumerator, const RunOptions& options = {});

/// Merges shard results in the given order (deterministic). Status: Stopped if any part is not Complete.
ShardResult mergeResults(const std::vector<const ShardResult*>& parts);

/// The closed form of the number of tree descriptions of n modules with `p` passive faces and `a`
/// orientations on each: the number of p-ary plane trees, C(pn, n)/((p-1)n+1), times a^(n-1). For M²rBot
/// (p = 3, a = 4): C(3n, n)/(2n+1)·4^(n-1).
std::uint64_t closedFormDescriptions(int n, int p = 3, int a = 4);

}  // namespace m2r
