#pragma once
// Internals of the enumeration shared by its source files (topology/src/enumeration_*.cpp): the tables
// built once per request (Enumerator::Impl) and the search workspace, one per thread (Search).
#include <array>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "m2r/topology/enumeration.hpp"
#include "m2r/topology/symmetry.hpp"

namespace m2r {

// Exact counts of closed-form completions exceed 64 bits in intermediate products.
__extension__ typedef unsigned __int128 u128;

namespace detail {
inline constexpr int kMaxSlots = 8;   // passive faces per module the tables hold
inline constexpr int kMaxOrient = 4;  // orientations 0..3: quarter turns (the loader checks the module file)
// Largest disagreement between the static screen and the static torque function, relative to the motor
// rating, that still counts as agreement (both compute the same sums in double precision).
inline constexpr double kScreenTolerance = 1e-9;
}  // namespace detail

struct Enumerator::Impl {
  int n = 0;
  int p = 0;                                   // passive slots per module
  std::vector<int> slot_face;
  std::vector<std::vector<int>> orients;       // per slot, allowed N (ascending, distinct, 0..kMaxOrient-1)
  int S = 0, S2 = 0;                           // grid side and side^2
  int origin = 0;                              // linear index of the root's cell
  int delta[24][detail::kMaxSlots] = {};       // linear cell offset of slot j's child for parent rotation r
  Eigen::Vector3i offset[24][detail::kMaxSlots];  // same, as a vector (units of edge; one unit axis vector)
  std::int8_t child_rot[24][detail::kMaxSlots][detail::kMaxOrient] = {};
  int c0_delta[24] = {};                       // cell in front of the active face
  DockLabel close_dock[24];                    // dock that closes active -> module of relative rotation r
  bool gauge_ok[detail::kMaxSlots][detail::kMaxOrient] = {};
  std::vector<int> slot_type;                  // slots grouped by orientation count, for closed-form counts
  std::vector<int> type_orients;
  // pow_[t][c][k]: coefficient of x^k in T_t(x)^c, the number of ways to grow k modules into c free slots of
  // type t (with everything below them).
  std::vector<std::vector<std::vector<u128>>> pow_;
};

namespace detail {

/// The lattice tables of `t` for n modules (enumeration_lattice.cpp). Throws InputError (naming the module
/// file) when a dock does not move the child by exactly one lattice cell with a lattice rotation, so that
/// every cell index the search computes stays inside its grid.
void buildLatticeTables(Enumerator::Impl& t, const ModuleSpec& spec, const ModuleSymmetryGroup& group, int n);
/// The closed-form completion counts of `t` (enumeration_closed_form.cpp); needs the slot types.
void buildCompletionTables(Enumerator::Impl& t);
/// Number of ways to grow exactly k more modules into the free slots counted by `type_count`.
std::uint64_t completions(const Enumerator::Impl& t, const int* type_count, int k);
/// Enumerator::boxesInsideCells() (enumeration_lattice.cpp).
bool boxesInsideCells(const ModuleSpec& spec);

/// Adds one feasible tree (standing on note.base) to the distributions over feasible trees and, when
/// `with_margin`, to the margin histogram and the best/worst margins (enumeration_statistics.cpp).
void recordFeasible(EnumerationStats& stats, const TreeDescription& t, const NotableAssembly& note, bool with_margin = true);

/// Ambiguity band of the floor screen, m: a quantity of the lattice geometry this close to a tolerance of
/// restOnFloor is left to the floor verdict function instead of being decided by the screen (both compute
/// the same geometry in double precision; docs/enumeration.md §5.2).
inline constexpr double kFloorAmbiguity = 1e-11;
/// Hull points this close to an edge line (but not on it, within 1e-12) make the screen ambiguous too:
/// restOnFloor drops points within its margin tolerance of a line, the screen within 1e-12.
inline constexpr double kHullAmbiguity = 1e-8;
/// Load ratios: a screen value within this of 1 is left to the LP, and an LP value outside the screen's
/// bounds by more than this is a mismatch (the LP's own tolerances are far smaller).
inline constexpr double kLoadAmbiguity = 1e-7;

/// A placed module of the search.
struct Mod {
  int rot = 0;
  int cell = 0;
  Eigen::Vector3i pos = Eigen::Vector3i::Zero();
  int parent = -1;
  int slot = -1;
  int N = 0;
  bool collided = false;
};

/// The search workspace: one per thread. The depth-first search lives in enumeration_search.cpp, rings in
/// enumeration_rings.cpp and feasibility in enumeration_feasibility.cpp.
class Search {
 public:
  Search(const Enumerator::Impl& t, const EnumerationRequest& req, const ModuleSymmetryGroup& group,
         std::shared_ptr<const ModuleSpec> spec, bool boxes_inside);

  /// Planning: records the decision path of every state where module `cut` has just been placed into
  /// `shards` and counts everything else into `out` (the prelude).
  void plan(int cut, std::vector<std::vector<std::int8_t>>* shards, ShardResult* out);
  /// Runs the subtree below one decision path.
  ShardResult run(const std::vector<std::int8_t>& path, const TerminationCondition& termination);

 private:
  // ---- enumeration_search.cpp
  void reset();
  void pushSlots(int m);
  std::pair<int, int> popSlot();
  void unpopSlot(std::pair<int, int> s);
  void place(int m, int j, int N);
  void unplace();
  bool stopRequested();
  void dfs();
  void lastModule();
  TreeDescription& currentTree();
  bool fclCollisionFree();
  bool finishTree();
  Eigen::Isometry3d upright() const;
  // ---- enumeration_rings.cpp
  void checkRing(const TreeDescription& t);
  int loopRank(const RingDescription& ring) const;
  // ---- enumeration_feasibility.cpp
  void computeMoments(const TreeDescription& t);
  Eigen::Matrix3d baseRotation(int b, int h) const;
  double screen(int b, const Eigen::Matrix3d& R_root_world, Eigen::VectorXd& tau_abs) const;
  Assembly baseAssembly(const TreeDescription& t, int b, int h) const;
  void fillDerived(Assembly& a, int b, int h) const;
  double confirm(const TreeDescription& t, int b, int h, Eigen::VectorXd& tau_abs);
  void checkFeasible(const TreeDescription& t);
  void recordRequired(bool ring, const TreeDescription& t, double ratio, int b, int h, bool stable);
  // ---- enumeration_floor.cpp
  struct Attitude {
    int b = 0, h = 0;       // the first base (preorder) and symmetry element giving this world up
    Eigen::Vector3i up;     // world up in the root frame
    bool ambiguous = false, stable = false, known = false;
    double lb = 0, ub = 0;  // bounds on s* from the screen (lb == ub: exact); the LP's value once known
    double zmin = 0;        // height of the lowest wheel point or box vertex above the root's origin, m
    std::array<std::int8_t, 16> g{};  // symmetry element each module is re-described by (its lowest side down)
  };
  void buildFloorFeatures();
  void floorAttitudes();
  void screenAttitude(Attitude& a, bool tree_bounds);
  double floorVerdict(const TreeDescription& t, const RingDescription* ring, Attitude& a);
  Assembly memberAssembly(const TreeDescription& t, const RingDescription* ring, const Attitude& a, int base,
                          const Eigen::Isometry3d& T_world_base, const std::string& name) const;
  void checkFloor(const TreeDescription& t, const RingDescription* ring);

  const Enumerator::Impl& t_;
  const EnumerationRequest& req_;
  const ModuleSymmetryGroup& group_;
  std::shared_ptr<const ModuleSpec> spec_;
  CanonicalForm canon_;
  EnumerationLevel level_;
  int n_ = 0;
  bool need_fcl_ = false;
  std::vector<Mod> mods_;
  std::vector<std::int8_t> owner_;
  std::vector<std::vector<int>> children_;
  std::vector<int> type_count_;
  std::vector<std::pair<int, int>> stack_;
  std::vector<std::int8_t> path_;
  int placed_ = 1;
  int collisions_ = 0;
  int gauge_bad_ = 0;
  int cut_ = -1;
  std::vector<std::vector<std::int8_t>>* shards_ = nullptr;
  ShardResult* out_ = nullptr;
  const TerminationCondition* termination_ = nullptr;
  unsigned poll_ = 0;
  bool aborted_ = false;
  TreeDescription tree_;
  Eigen::VectorXd tau_, screened_, confirmed_;
  std::vector<std::string> ids_;
  std::vector<double> sub_m_, bs_m_;
  std::vector<Eigen::Vector3d> sub_h_, bs_h_, axis_, point_;
  std::vector<int> size_;
  struct CandidateSlot {
    int b, h;
    double screened;
  };
  std::vector<CandidateSlot> cands_;
  std::vector<Eigen::Vector3i> ups_seen_;
  // floor screen: per lattice rotation, every floor feature of the module (both frames) in the module frame
  std::vector<std::vector<Eigen::Vector3d>> feat_pos_;
  std::vector<int> feat_frame_;
  // per lattice rotation r and up direction d (+x, -x, +y, -y, +z, -z in the root frame): the symmetry element
  // that puts the module's lowest feature lowest, and that feature's height
  std::array<std::array<std::int8_t, 6>, 24> low_h_{};
  std::array<std::array<double, 6>, 24> low_z_{};
  std::vector<Attitude> atts_;
  std::shared_ptr<void> floor_ws_;  // the floor verdict function's workspace for this search (one shard)
  std::vector<Eigen::Vector2d> pts_, kpts_;
  std::vector<Eigen::Vector3d> pts3_;
  std::vector<int> pt_body_, pt_mod_, pt_frame_, cnt_, cnt_sub_, carrier_, bfs_;
  std::vector<double> grp_m_;
  std::vector<Eigen::Vector3d> grp_h_, frame_h_;
};

}  // namespace detail
}  // namespace m2r
