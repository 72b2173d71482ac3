// The simulation loop (simulator.hpp; docs/swarm.md, "Executing a plan", "Self-assembly").
//
// Per step: deaths due now; the coordinator's ready actions start; every module with something to do reads
// its sensors and updates its controller (tbb::parallel_for; each module writes only its own slot and draws
// only from its own random stream, so the thread count changes nothing); then, in module order, the
// commands go to the physics, latch strokes, undocks and joint motions that end now take effect, and the
// physics steps once. A failed action (a controller that gave up, a stalled motor, a dead module, a lock
// that the physics refused) stops new actions from starting; once the running ones have ended, the planner
// re-plans from the scene as it stands.
#include "m2r/planner/seeds.hpp"
#include "m2r/swarm/simulator.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <set>

#include <nlohmann/json.hpp>

#include "m2r/planner/floor_docking.hpp"
#include "m2r/planner/replay.hpp"
#include "m2r/planner/world_collision.hpp"
#include "m2r/swarm/controller.hpp"
#include "m2r/swarm/coordinator.hpp"
#include "m2r/swarm/latch.hpp"
#include "m2r/swarm/recording.hpp"
#include "m2r/swarm/sensors.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::swarm {

namespace {

using Clock = std::chrono::steady_clock;
using planner::Action;
using planner::mixSeed;
using planner::ActionType;
using planner::Plan;

constexpr double kStallLimit = 2.0;        // s a motor may stay stalled before its set_joints fails
constexpr double kJointTolerance = 2e-3;   // rad: a joint waypoint counts as reached
constexpr double kAtPoseTolerance = 0.01;  // m: a module this close to its pre-dock pose needs no drive
constexpr double kAtYawTolerance = 0.05;   // rad
constexpr int kAllDocksUpTo = 12;          // modules: the mujoco physics declares every possible dock

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string mmText(double m) { return formatNumber(m * 1e3, 3) + " mm"; }

// A set_joints, undock or latch stroke the simulator runs itself (controllers only drive).
struct Running {
  enum class Kind { Controller, Latch, Undock, Joints } kind = Kind::Controller;
  int action = -1;
  int module = -1;                // Controller, Latch, Undock: the module (the active one for a dock)
  Connection dock;                // Controller (a dock task) and Latch: the dock to lock
  bool is_dock = false;           // Controller: a dock task (else a drive)
  double until = 0;               // Latch, Undock: end of the stroke; Controller: the latch stroke's end
  bool stroking = false;          // Controller: the latch stroke runs
  std::vector<int> modules;       // Joints: global indices in the action's assembly order
  std::size_t waypoint = 1;       // Joints: next joint-path waypoint
  double stalled_since = -1;      // Joints
  double deadline = 0;            // s: the action fails past it
};

// The canonical codes of the world's components (planner::configurationCode), one per component.
std::vector<std::string> componentCodes(const planner::WorldState& world, CanonicalForm& canonical) {
  std::vector<std::string> codes;
  for (const auto& comp : planner::components(world))
    codes.push_back(planner::configurationCode(canonical, *world.spec, planner::componentAssembly(world, comp)));
  return codes;
}

// Morton code of a position quantised on the floor: consecutive codes are near each other.
std::uint64_t mortonCode(double x, double y, const planner::FloorSpec& floor) {
  const auto q = [](double v, double size) {
    const double u = std::clamp(v / size + 0.5, 0.0, 1.0);
    return static_cast<std::uint32_t>(u * 65535.0);
  };
  const auto spread = [](std::uint64_t v) {
    v &= 0xffff;
    v = (v | (v << 8)) & 0x00ff00ffULL;
    v = (v | (v << 4)) & 0x0f0f0f0fULL;
    v = (v | (v << 2)) & 0x33333333ULL;
    v = (v | (v << 1)) & 0x55555555ULL;
    return v;
  };
  return spread(q(x, floor.size_x)) | (spread(q(y, floor.size_y)) << 1);
}

// Self-assembly's build sites: the world's floor as cells 0.15 m apart (centred on the floor's centre), each
// counting the bodies (modules, obstacles, the floor other groups' copies claim) whose centre is nearer than
// `room` plus the body's radius, so that a free cell is a place where the goal assembly fits around its
// first module whatever way it grows (planner::PlanRequest::build_site; docs/swarm.md, "Self-assembly").
class SiteGrid {
 public:
  SiteGrid(const planner::FloorSpec& floor, double room) : room_(room), hx_(floor.size_x / 2), hy_(floor.size_y / 2) {
    nx_ = std::max(1, static_cast<int>(std::floor(floor.size_x / kPitch)));
    ny_ = std::max(1, static_cast<int>(std::floor(floor.size_y / kPitch)));
    count_.assign(static_cast<size_t>(nx_) * static_cast<size_t>(ny_), 0);
  }
  // A body of radius r at p: +1 on every cell within room + r of it.
  void add(const Eigen::Vector2d& p, double r) {
    bodies_.push_back({p, r});
    const double reach = room_ + r;
    const int i0 = std::max(0, cellOf(p.x() - reach, nx_)), i1 = std::min(nx_ - 1, cellOf(p.x() + reach, nx_) + 1);
    const int j0 = std::max(0, cellOf(p.y() - reach, ny_)), j1 = std::min(ny_ - 1, cellOf(p.y() + reach, ny_) + 1);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j)
        if ((centre(i, j) - p).norm() < reach) ++count_[index(i, j)];
  }
  // With no free cell: the cell whose clearance (distance to the nearest body less its radius, at most
  // kOpen; the floor's edges count) less a tenth of its distance to p is largest, at least 0.3 m in from
  // the floor's edges: the most open floor near p. The bodies are binned in squares of kOpen, so each cell
  // looks at the squares around it.
  Eigen::Vector2d mostOpen(const Eigen::Vector2d& p) const {
    const int bx = std::max(1, static_cast<int>(std::ceil(2 * hx_ / kOpen))), by = std::max(1, static_cast<int>(std::ceil(2 * hy_ / kOpen)));
    const auto bin = [&](const Eigen::Vector2d& q) {
      return std::make_pair(std::clamp(static_cast<int>(std::floor((q.x() + hx_) / kOpen)), 0, bx - 1),
                            std::clamp(static_cast<int>(std::floor((q.y() + hy_) / kOpen)), 0, by - 1));
    };
    std::vector<std::vector<size_t>> bins(static_cast<size_t>(bx) * static_cast<size_t>(by));
    double r_max = 0;
    for (size_t k = 0; k < bodies_.size(); ++k) {
      const Body& b = bodies_[k];
      const auto [u, v] = bin(b.p);
      bins[static_cast<size_t>(u) * static_cast<size_t>(by) + static_cast<size_t>(v)].push_back(k);
      r_max = std::max(r_max, b.r);
    }
    const int reach = 1 + static_cast<int>(std::ceil(r_max / kOpen));  // squares a body's surface can be within kOpen from
    Eigen::Vector2d best = p;
    double best_score = -1e300;
    for (int i = 0; i < nx_; ++i)
      for (int j = 0; j < ny_; ++j) {
        const Eigen::Vector2d q = centre(i, j);
        if (std::abs(q.x()) > hx_ - 0.3 || std::abs(q.y()) > hy_ - 0.3) continue;
        double clear = std::min({kOpen, hx_ - std::abs(q.x()), hy_ - std::abs(q.y())});
        const auto [u, v] = bin(q);
        for (int du = -reach; du <= reach; ++du)
          for (int dv = -reach; dv <= reach; ++dv) {
            const int uu = u + du, vv = v + dv;
            if (uu < 0 || vv < 0 || uu >= bx || vv >= by) continue;
            for (size_t k : bins[static_cast<size_t>(uu) * static_cast<size_t>(by) + static_cast<size_t>(vv)])
              clear = std::min(clear, (bodies_[k].p - q).norm() - bodies_[k].r);
          }
        const double score = clear - 0.1 * (q - p).norm();
        if (score > best_score) best_score = score, best = q;
      }
    return best;
  }
  // The free cell nearest to p at least `room` in from the floor's edges, if any.
  std::optional<Eigen::Vector2d> nearestFree(const Eigen::Vector2d& p) const {
    std::optional<Eigen::Vector2d> best;
    double best_d = 1e300;
    for (int i = 0; i < nx_; ++i)
      for (int j = 0; j < ny_; ++j) {
        const Eigen::Vector2d q = centre(i, j);
        if (count_[index(i, j)] != 0 || std::abs(q.x()) > hx_ - room_ || std::abs(q.y()) > hy_ - room_) continue;
        const double d = (q - p).squaredNorm();
        if (d < best_d) best_d = d, best = q;
      }
    return best;
  }

 private:
  static constexpr double kPitch = 0.15;
  static constexpr double kOpen = 1.5;  // m: clearance beyond this counts as open floor (mostOpen)
  // Cell i's centre is (i - (n - 1) / 2) pitch: the cells are centred on the floor's centre.
  static int cellOf(double x, int n) { return static_cast<int>(std::floor(x / kPitch + 0.5 * (n - 1))); }
  Eigen::Vector2d centre(int i, int j) const {
    return {(i - 0.5 * (nx_ - 1)) * kPitch, (j - 0.5 * (ny_ - 1)) * kPitch};
  }
  size_t index(int i, int j) const { return static_cast<size_t>(i) * static_cast<size_t>(ny_) + static_cast<size_t>(j); }
  struct Body {
    Eigen::Vector2d p;
    double r;
  };
  double room_, hx_, hy_;
  int nx_ = 1, ny_ = 1;
  std::vector<int> count_;
  std::vector<Body> bodies_;
};

// The plans made during a run (a goal planned first, re-plans, self-assembly groups, drives around a
// blockage) must not depend on how busy the machine is, or the same seed would not give the same recording:
// the OMPL calls get iteration budgets (DriveRequest::max_iterations, JointPlanRequest::max_iterations)
// where the caller set none, and their time limits become a safety net well above what the budget takes.
// 1 000 iterations: a drive that no path allows gives up after about 0.01 s of RRTConnect with a trivial
// validity check, several times that among the FCL boxes of a crowded floor (Release, one core;
// docs/swarm.md, "Determinism"); a drive an open floor allows needs a few dozen.
constexpr unsigned kPlanningIterations = 1000;
constexpr double kPlanningSafetySeconds = 5.0;

SimulateOptions deterministicPlanning(SimulateOptions o) {
  // No relaxed search before a plan (PlanRequest::relaxed_time_limit): its guides change which plan is
  // found, and the recordings of docs/swarm.md were made without it.
  o.planning.relaxed_time_limit = 0;
  if (o.planning.drive.max_iterations == 0) {
    o.planning.drive.max_iterations = kPlanningIterations;
    o.planning.drive.time_limit = std::max(o.planning.drive.time_limit, kPlanningSafetySeconds);
  }
  if (o.planning.joints.max_iterations == 0) {
    o.planning.joints.max_iterations = kPlanningIterations;
    o.planning.joints.time_limit = std::max(o.planning.joints.time_limit, kPlanningSafetySeconds);
  }
  return o;
}

class Simulation {
 public:
  Simulation(const World& world, const SimulateOptions& options)
      : world_(world), opt_(deterministicPlanning(options)), t0_(Clock::now()) {}

  SimResult run();

 private:
  // --- set-up and planning ---
  void resolveGoal();
  std::optional<Plan> planFromScene(const planner::Scene& scene, std::string& reason);
  // `top_up`: every action is done (topUpCopies, and the first planning's retries): partly built
  // assemblies that find no plan are taken apart.
  std::optional<Plan> planCopies(std::string& reason, std::vector<int>& action_groups,
                                 const std::set<int>& dropping = {}, bool top_up = false);
  // `groups`: the group of every action (planCopies); empty for a plan that is one whole (group 0).
  bool adoptPlan(const Plan& plan, std::string& reason, std::vector<int> groups = {});
  // The first module `a` needs to act (drive, latch, motor) that is dead, if any.
  std::optional<std::string> deadActor(const Action& a) const;
  // A coordinator for plan_ from the world as it stands, and the modules it reserves.
  void installCoordinator();
  void repairGroups();
  void recordReplan(const std::string& why);  // counts a re-plan and records its event
  // Calls the progress callback when its period has passed: the simulation at `t`, and what is being planned.
  void progress(double t, const std::string& planning = "");
  bool topUpCopies();
  bool replan();
  // --- actions ---
  void startAction(int k);
  void failAction(int k, const std::string& why);
  void finishAction(int k);
  std::optional<std::vector<planner::Pose2>> planDriveTo(int m, const planner::Pose2& goal, std::uint64_t salt,
                                                         const std::optional<planner::Pose2>& from = std::nullopt);
  std::optional<std::vector<planner::Pose2>> planEscapeTo(int m, const planner::Pose2& goal, std::uint64_t salt);
  void decideLatch(Running& r, double t);
  void stepRunning(double t);
  void applyDeaths(double t);
  // --- record ---
  void event(RecordedEvent e);
  void frame(double t);
  std::string dockText(const Connection& c) const;
  bool finalMatches();

  const World& world_;
  const SimulateOptions opt_;  // a copy: deterministicPlanning() adjusts the planning budgets
  Clock::time_point t0_;
  std::shared_ptr<const ModuleSpec> spec_;
  std::uint64_t seed_ = 1;
  double dt_ = 0.01, duration_ = 600;
  planner::WorldState start_;
  std::unique_ptr<Physics> physics_;
  std::unique_ptr<Sensors> sensors_;
  std::vector<ModuleController> controllers_;
  std::vector<ModuleRng> rngs_;
  std::vector<char> dead_, docked_;
  std::vector<char> reserved_;  // the module acts in the current plan: it does not wander meanwhile
  std::vector<int> busy_;  // action running on each module, -1 when none
  std::unique_ptr<RecordingWriter> recorder_;
  double next_frame_ = 0, record_period_ = 0.1;

  GoalSpec goal_;
  std::optional<Plan> plan_;
  std::unique_ptr<Coordinator> coordinator_;
  // Self-assembly (docs/swarm.md, "Self-assembly"): the merged plan's groups share no module, so a failure
  // re-plans its own group only (repairGroups) while the others go on.
  bool local_repair_ = false;
  std::vector<int> action_group_;   // group of every action of plan_
  // A serial number of every action of plan_, kept when a repair renumbers the plan: the seeds of the drives
  // an action plans derive from it, so that one group's repair does not change another group's drives.
  std::vector<std::uint64_t> action_serial_;
  std::uint64_t next_serial_ = 0;
  std::uint64_t planning_pass_ = 0;  // planCopies calls so far (the group plans' seeds)
  std::set<int> failed_groups_;     // groups with a failed action, waiting for their running actions to end
  std::vector<int> module_replans_; // per module: re-plans of the groups it failed in
  int next_group_ = 0;              // id of the next group planned
  // Self-assembly: the floor each planned group's copy will stand on (its modules' cubes in the pose its plan
  // ends in, world frame), by group id; the groups planned later keep off it (planCopies).
  std::map<int, std::vector<Eigen::Vector4d>> claims_;  // (x, y, z, yaw) per module
  std::set<int> disband_groups_;  // groups that take a partly built assembly apart (planCopies)
  int topups_ = 0;                  // re-plans of the modules left over when every action was done
  int actions_done_before_ = 0;     // actions done under the plans replaced so far (the progress line)
  double next_progress_ = 0;        // wall seconds of the next progress call
  std::map<int, Running> running_;  // by action
  bool ready_dirty_ = true;
  std::string failure_;  // the last action failure, one sentence
  std::string no_plan_;  // why the last planning attempt gave nothing
  std::string copies_note_;  // self-assembly: what the last planning could not cover (groups without a plan)
  int unplanned_groups_ = 0;  // self-assembly: groups the last planCopies formed and could not plan
  int over_budget_groups_ = 0;  // ... of which past their budget of evaluations (a larger one may plan them)
  std::set<std::vector<int>> failed_apart_;  // assemblies (components(): sorted modules) whose taking apart found no plan
  std::map<std::string, int> index_;
  SimResult result_;
};

std::string Simulation::dockText(const Connection& c) const {
  return start_.modules[static_cast<size_t>(c.active)].id + " C0 onto " +
         start_.modules[static_cast<size_t>(c.passive)].id + "." + spec_->face(c.face).name + " N=" +
         std::to_string(c.orientation);
}

void Simulation::event(RecordedEvent e) {
  if (recorder_) recorder_->event(e);
}

void Simulation::frame(double t) {
  if (!recorder_) return;
  const int n = physics_->moduleCount();
  std::vector<Eigen::Isometry3d> T(static_cast<size_t>(n));
  std::vector<double> alpha(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    T[static_cast<size_t>(i)] = physics_->T_world_module(i);
    alpha[static_cast<size_t>(i)] = physics_->alpha(i);
  }
  recorder_->frame(t, T, alpha);
}

void Simulation::resolveGoal() {
  if (opt_.plan) {
    goal_.kind = GoalSpec::Kind::Scene;
    goal_.scene = opt_.plan->goal;
    goal_.source = opt_.plan->goal.source;
  } else if (opt_.goal) {
    goal_ = *opt_.goal;
  } else {
    goal_ = world_.goal;
  }
}

std::optional<Plan> Simulation::planFromScene(const planner::Scene& scene, std::string& reason) {
  planner::PlanRequest request = opt_.planning;
  planner::PlanResult r;
  try {
    r = planner::planReconfiguration(scene, goal_.scene, request);
  } catch (const std::exception& e) {
    reason = std::string("the planner refused the scene: ") + e.what();
    return std::nullopt;
  }
  if (r.verdict != planner::PlanVerdict::Planned) {
    reason = std::string("no plan (") + planner::toString(r.verdict) + ")" + (r.reason.empty() ? "" : ": " + r.reason);
    return std::nullopt;
  }
  return r.plan;
}

// Self-assembly (docs/swarm.md, "Self-assembly"): the components that already are copies of the goal
// assembly count; the free, living modules are ordered along a Morton curve of their floor positions and cut
// into groups of the assembly's size, as many as the copies still missing; each group is planned apart in a
// sub-scene of its own modules (the floor a rectangle around them and their build site, moved to the
// origin; the other modules, and the floor claimed by the copies planned before, its obstacles) and the
// plans are merged into one, whose groups run concurrently because they share no module. Assemblies that
// cannot become copies as they stand (walled in, held by dead modules) are taken apart by groups of their own.
//
// While a merged plan runs (a repair or a top-up), the modules its other groups still act on are not
// available and those groups count as copies in progress; `dropping` are the groups being re-planned, and as
// many groups are planned in their place.
// A module whose groups failed more than max_replans times is left out for good.
std::optional<Plan> Simulation::planCopies(std::string& reason, std::vector<int>& action_groups,
                                          const std::set<int>& dropping, bool top_up) {
  copies_note_.clear();
  unplanned_groups_ = 0;
  over_budget_groups_ = 0;
  const planner::WorldState now = physics_->worldState();
  CanonicalForm canonical(*spec_, deriveModuleSymmetry(*spec_));
  const std::string want = planner::configurationCode(canonical, *spec_, goal_.assembly);
  int complete = 0;
  for (const std::string& c : componentCodes(now, canonical))
    if (c == want) ++complete;
  std::vector<char> unavailable(static_cast<size_t>(now.size()), 0);
  std::set<int> in_progress;
  if (coordinator_)
    for (size_t a = 0; a < plan_->actions.size(); ++a) {
      const int g = action_group_[a];
      if (coordinator_->status(static_cast<int>(a)) == ActionStatus::Done || dropping.count(g)) continue;
      if (!disband_groups_.count(g)) in_progress.insert(g);
      for (int m : coordinator_->touches()[a]) unavailable[static_cast<size_t>(m)] = 1;
    }
  for (int m = 0; m < now.size(); ++m)
    if (!module_replans_.empty() && module_replans_[static_cast<size_t>(m)] > opt_.max_replans)
      unavailable[static_cast<size_t>(m)] = 1;
  action_groups.clear();
  const std::uint64_t pass = planning_pass_++;
  Plan merged;
  merged.start = planner::sceneFromWorld(now, "start");
  merged.start.source = world_.source;
  merged.goal.spec = spec_;
  merged.goal.floor = now.floor;
  merged.seed = opt_.planning.seed;
  const int k = goal_.assembly.size();
  int missing = goal_.count - complete - static_cast<int>(in_progress.size());
  // A repair plans as many groups as it drops: the units left over from earlier plannings (groups without a
  // plan) wait for the top-up at the end instead of costing their planning time again at every repair.
  if (!dropping.empty()) {
    int copies_dropped = 0;
    for (int g : dropping) copies_dropped += disband_groups_.count(g) ? 0 : 1;
    missing = std::min(missing, copies_dropped);
  }
  if (k <= 0) return merged;
  // The units a copy can be built from: free upright modules and partly built assemblies (components that
  // are not copies, no larger than a copy), none with a dead module; in Morton order of their first
  // module's position, gathered greedily into groups of exactly |A| modules.
  const std::vector<std::vector<int>> comps = planner::components(now);
  const std::vector<std::string> codes = componentCodes(now, canonical);
  std::vector<std::pair<std::uint64_t, int>> units;  // (Morton code, component index)
  int unit_modules = 0;
  // Assemblies (not copies) with a dead module and a living one whose latch could release it: their
  // living modules are freed by a plan of their own (the dead ones inert: PlanRequest::inert).
  std::vector<int> dead_partials;
  {
    const std::vector<int> comp_of = planner::componentOf(now);
    std::vector<char> living_latch(comps.size(), 0);  // by component: a dock whose active module is alive
    for (const Connection& cn : now.connections)
      if (!dead_[static_cast<size_t>(cn.active)]) living_latch[static_cast<size_t>(comp_of[static_cast<size_t>(cn.active)])] = 1;
    for (size_t ci = 0; ci < comps.size(); ++ci) {
      const auto& comp = comps[ci];  // sorted: the key of failed_apart_
      if (codes[ci] == want || !living_latch[ci] || failed_apart_.count(comp)) continue;
      bool any_dead = false, busy = false;
      for (int m : comp) {
        any_dead = any_dead || dead_[static_cast<size_t>(m)];
        busy = busy || unavailable[static_cast<size_t>(m)];
      }
      if (any_dead && !busy) dead_partials.push_back(static_cast<int>(ci));
    }
  }
  for (size_t ci = 0; ci < comps.size() && missing > 0; ++ci) {
    const auto& comp = comps[ci];
    if (codes[ci] == want || static_cast<int>(comp.size()) > k) continue;
    bool usable = true;
    for (int m : comp) usable = usable && !dead_[static_cast<size_t>(m)] && !unavailable[static_cast<size_t>(m)];
    if (comp.size() == 1)
      usable = usable && planner::isUpright(now.modules[static_cast<size_t>(comp[0])].T_world_module, 1e-6);
    if (!usable) continue;
    const auto& T = now.modules[static_cast<size_t>(comp[0])].T_world_module;
    units.emplace_back(mortonCode(T.translation().x(), T.translation().y(), now.floor), static_cast<int>(ci));
    unit_modules += static_cast<int>(comp.size());
  }
  std::sort(units.begin(), units.end());
  std::vector<std::vector<int>> group_comps;  // component indices per group
  {
    std::vector<int> open;
    int open_size = 0;
    std::vector<char> used(units.size(), 0);
    for (size_t u = 0; u < units.size() && static_cast<int>(group_comps.size()) < missing; ++u) {
      if (used[u]) continue;
      open = {units[u].second};
      open_size = static_cast<int>(comps[static_cast<size_t>(units[u].second)].size());
      used[u] = 1;
      for (size_t v = u + 1; v < units.size() && open_size < k; ++v) {
        const int sz = static_cast<int>(comps[static_cast<size_t>(units[v].second)].size());
        if (used[v] || open_size + sz > k) continue;
        open.push_back(units[v].second);
        open_size += sz;
        used[v] = 1;
      }
      if (open_size == k) group_comps.push_back(open);
    }
  }
  const int groups = static_cast<int>(group_comps.size());
  std::vector<std::vector<int>> group_modules(static_cast<size_t>(groups));
  for (int g = 0; g < groups; ++g)
    for (int ci : group_comps[static_cast<size_t>(g)])
      for (int m : comps[static_cast<size_t>(ci)]) group_modules[static_cast<size_t>(g)].push_back(m);
  if (missing <= 0 && dead_partials.empty()) return merged;
  if (groups <= 0 && dead_partials.empty()) {
    reason = "self-assembly: " + std::to_string(missing) + " more copies of " + std::to_string(k) +
             "-module assemblies are needed, and the free or partly built units hold " + std::to_string(unit_modules) +
             " living modules that make no group of " + std::to_string(k);
    return std::nullopt;
  }
  const planner::Scene whole = planner::sceneFromWorld(now, "now");
  std::vector<std::optional<planner::PlanResult>> results(static_cast<size_t>(groups));
  std::vector<Eigen::Vector2d> offsets(static_cast<size_t>(groups));
  std::vector<std::string> errors(static_cast<size_t>(groups));
  // Per group of this pass: (x, y, z, yaw) of its modules where its plan ends, world frame (claims_).
  std::vector<std::vector<Eigen::Vector4d>> pass_claims(static_cast<size_t>(groups));
  // The groups are planned one after the other, each with the whole planning time limit: the planner's OMPL
  // calls are serialised process-wide (planner/src/ompl_support.hpp), so groups planned in parallel spent
  // their wall-clock limits waiting for one another and timed out (52 of 85 groups of a 1 000-module run);
  // one at a time a group of ten free modules plans in a few hundredths of a second.
  const planner::PlanRequest request = opt_.planning;
  planner::Scene goal;
  goal.name = "copy";
  goal.spec = spec_;
  {
    planner::PlacedAssembly ga;
    ga.assembly = goal_.assembly;
    goal.assemblies.push_back(ga);
  }
  double spread = 0;
  try {
    planner::finalizeScene(goal);
    spread = planner::floorSpread(planner::worldFromScene(goal));
  } catch (const std::exception&) {
    // The planner reports the goal's problem for every group below.
  }
  // Build sites (SiteGrid): a group of free modules starts its copy at the free cell nearest its centroid.
  const double upright_z = planner::uprightPose(*spec_, planner::Pose2::Zero()).translation().z();
  // Two modules (or a module and a module's cube) whose centres are nearer than this may touch: cube against
  // cube, turned, an edge times the square root of 2, and a centimetre for the wheels and the physics.
  const double touching = spec_->edge * std::sqrt(2.0) + 0.01;
  const double body_radius = spec_->edge / std::sqrt(2.0);
  SiteGrid sites(now.floor, spread + spec_->edge);
  for (const auto& m : now.modules) sites.add(m.T_world_module.translation().head<2>(), body_radius);
  for (const planner::Obstacle& o : now.obstacles) sites.add(o.center.head<2>(), 0.5 * o.size.head<2>().norm());
  for (int h : in_progress)
    if (const auto it = claims_.find(h); it != claims_.end())
      for (const Eigen::Vector4d& q : it->second) sites.add(q.head<2>(), body_radius);
  // A top-up group with a partly built assembly that finds no plan: the assembly may have been walled in
  // where it grows (by finished copies, or bodies pushed there), which no plan of a few docks gets out of.
  // It is taken apart instead (a plan of the planner's undocks to free modules, a group of its own that
  // builds no copy), and its modules, free again, are grouped at the next top-up like any other.
  std::vector<char> disband(static_cast<size_t>(groups), 0);
  // What taking the assembly of `members` apart leaves: every dock whose active module is alive undone
  // (the parts that dead latches hold stay assemblies), side by side on a floor of their own.
  const auto apartGoal = [&](const std::vector<int>& members) {
    planner::WorldState w = now;
    std::vector<Connection> kept;
    for (const Connection& cn : w.connections)
      if (std::find(members.begin(), members.end(), cn.active) == members.end() || dead_[static_cast<size_t>(cn.active)])
        kept.push_back(cn);
    w.connections = kept;
    planner::Scene f;
    f.name = "taken apart";
    f.spec = spec_;
    double x = 0;
    for (const auto& part : planner::components(w)) {
      if (std::find(members.begin(), members.end(), part[0]) == members.end()) continue;
      planner::PlacedAssembly pa;
      pa.assembly = planner::componentAssembly(w, part);
      pa.x = x;
      pa.alpha = planner::componentAlpha(w, part);
      x += 2 * spec_->edge * static_cast<double>(part.size()) + 0.5;
      f.assemblies.push_back(std::move(pa));
    }
    f.floor = {2 * x + 2, 2 * x + 2};
    for (auto& pa : f.assemblies) pa.x -= x / 2;
    planner::finalizeScene(f);
    return f;
  };
  for (int ci : dead_partials) {
    group_comps.push_back({ci});
    group_modules.push_back(comps[static_cast<size_t>(ci)]);
    disband.push_back(1);
  }
  // A budget of evaluated successors (PlanRequest::max_evaluations), unless the caller set one: a group of
  // |A| free modules that plans at all mostly needs about |A| evaluations (each dock one), and a group that
  // fails would spend the whole time limit while the simulation waits. 4 |A| at first, four times more at
  // each top-up (docs/swarm.md, "Self-assembly").
  const int budget = opt_.planning.max_evaluations > 0
                         ? opt_.planning.max_evaluations
                         : static_cast<int>(std::min<std::int64_t>(std::int64_t{4} * k << (2 * std::min(topups_, 8)), 1000000));
  for (int g = 0; g < static_cast<int>(group_comps.size()); ++g) {
    if (g >= groups) {
      results.emplace_back();
      offsets.emplace_back(Eigen::Vector2d::Zero());
      errors.emplace_back();
      pass_claims.emplace_back();
    }
    planner::Scene sub;
    sub.name = "group " + std::to_string(g);
    sub.spec = spec_;
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300), centroid = Eigen::Vector2d::Zero();
    for (int m : group_modules[static_cast<size_t>(g)]) {
      const Eigen::Vector2d p = now.modules[static_cast<size_t>(m)].T_world_module.translation().head<2>();
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      centroid += p / static_cast<double>(group_modules[static_cast<size_t>(g)].size());
    }
    // A group of free modules only (a partly built unit grows where it stands): its build site, with room
    // for the copy, in its floor.
    std::optional<Eigen::Vector2d> site;
    if (group_comps[static_cast<size_t>(g)].size() == group_modules[static_cast<size_t>(g)].size()) {
      // The group's own modules count as bodies: they leave only to dock (planner/src/sequence.cpp, stage).
      site = sites.nearestFree(centroid);
      // No cell with room all round (a crowded floor): the most open floor near the centroid, where the
      // planner starts the copy as near as it can.
      if (!site) site = sites.mostOpen(centroid);
      const double r = spread + spec_->edge + 0.3;
      lo = lo.cwiseMin(*site - Eigen::Vector2d(r, r));
      hi = hi.cwiseMax(*site + Eigen::Vector2d(r, r));
    }
    // A square floor around the group: its extent plus room to build the assembly (or, taking one apart,
    // room to park its modules at the border: planner/src/sequence.cpp, parkingPose), within the world's floor.
    const double assembly_extent = spec_->edge * 2 * k + (disband[static_cast<size_t>(g)] ? 1.6 : 0.4);
    double sx = std::min(now.floor.size_x, (hi.x() - lo.x()) + assembly_extent);
    double sy = std::min(now.floor.size_y, (hi.y() - lo.y()) + assembly_extent);
    Eigen::Vector2d c = (lo + hi) / 2;
    c.x() = std::clamp(c.x(), -now.floor.size_x / 2 + sx / 2, now.floor.size_x / 2 - sx / 2);
    c.y() = std::clamp(c.y(), -now.floor.size_y / 2 + sy / 2, now.floor.size_y / 2 - sy / 2);
    offsets[static_cast<size_t>(g)] = c;
    sub.floor = {sx, sy};
    for (planner::Obstacle o : now.obstacles) {
      o.center.x() -= c.x();
      o.center.y() -= c.y();
      if (std::abs(o.center.x()) < sx / 2 + o.size.norm() && std::abs(o.center.y()) < sy / 2 + o.size.norm())
        sub.obstacles.push_back(o);
    }
    // A module's cube (edge l about its frame origin) at world pose (x, y, z, yaw) as an obstacle of the
    // group's plan, unless it lies off the group's floor or could touch one of the group's modules (centres
    // nearer than `touching`): a box touching the group would make its start invalid, and every drive of
    // that module with it.
    const auto& members = group_modules[static_cast<size_t>(g)];
    const auto addCube = [&](const Eigen::Vector4d& q, std::string name) {
      const Eigen::Vector2d p = q.head<2>() - c;
      if (std::abs(p.x()) > sx / 2 + spec_->edge || std::abs(p.y()) > sy / 2 + spec_->edge) return;
      for (int m : members)
        if ((now.modules[static_cast<size_t>(m)].T_world_module.translation().head<2>() - q.head<2>()).norm() < touching)
          return;
      planner::Obstacle o;
      o.name = std::move(name);
      const double e = 0.98 * spec_->edge;
      o.center = Eigen::Vector3d(p.x(), p.y(), q.z());
      o.size = Eigen::Vector3d(e, e, e);
      o.yaw = q.w();
      sub.obstacles.push_back(o);
    };
    // The modules of the world outside the group, on its floor, where they stand (the controllers resolve
    // the contacts of those left out).
    for (int m = 0; m < now.size(); ++m) {
      if (std::find(members.begin(), members.end(), m) != members.end()) continue;
      const auto& T = now.modules[static_cast<size_t>(m)].T_world_module;
      addCube({T.translation().x(), T.translation().y(), T.translation().z(), planner::floorPose(T).z()},
              "module " + now.modules[static_cast<size_t>(m)].id);
    }
    // The floor the other groups' copies will stand on (claims_ of the groups in progress, and of the groups
    // planned before this one in this pass): the same cubes, so that no copy is planned where another will
    // grow (without them the copies planned one after the other each took the nearest free floor, and a later
    // copy, or a partly built one, found the end it grows from walled in by a finished one). A claim is where
    // bodies will be, not where they are, so one a module of the group could touch is left out the same way.
    const auto claim = [&](const std::vector<Eigen::Vector4d>& cubes, const std::string& whose) {
      for (const Eigen::Vector4d& q : cubes)
        addCube(q, "the floor of " + whose + "'s copy, " + std::to_string(sub.obstacles.size() + 1));
    };
    for (int h : in_progress) {
      const auto it = claims_.find(h);
      if (it != claims_.end()) claim(it->second, "group " + std::to_string(h));
    }
    for (int h = 0; h < g; ++h) claim(pass_claims[static_cast<size_t>(h)], "group " + std::to_string(h) + " of this planning");
    for (int ci : group_comps[static_cast<size_t>(g)]) {
      planner::PlacedAssembly pa = whole.assemblies[static_cast<size_t>(ci)];  // sceneFromWorld: components() order
      pa.x -= c.x();
      pa.y -= c.y();
      pa.assembly.T_world_base.translation().x() -= c.x();
      pa.assembly.T_world_base.translation().y() -= c.y();
      sub.assemblies.push_back(std::move(pa));
    }
    planner::PlanRequest rq = request;
    if (site) rq.build_site = *site - c;
    const bool apart = disband[static_cast<size_t>(g)] != 0;
    for (int m : group_modules[static_cast<size_t>(g)])
      if (dead_[static_cast<size_t>(m)]) rq.inert.push_back(now.modules[static_cast<size_t>(m)].id);
    rq.seed = mixSeed(opt_.planning.seed, pass * 1000003 + static_cast<std::uint64_t>(g));
    rq.max_evaluations = budget;
    if (opt_.stop.eval()) {
      errors[static_cast<size_t>(g)] = "stopped before it was planned";
      continue;
    }
    progress(physics_->time(), apart ? "taking a partly built assembly apart"
                                     : "group " + std::to_string(g + 1) + " of " + std::to_string(groups));
    try {
      results[static_cast<size_t>(g)] =
          apart ? planner::planReconfiguration(sub, apartGoal(group_modules[static_cast<size_t>(g)]), rq)
                : planner::planReconfiguration(sub, goal, rq);
      const auto& r = results[static_cast<size_t>(g)];
      if (r && r->verdict == planner::PlanVerdict::Planned)
        for (const planner::WorldModule& m : planner::worldFromScene(r->final_scene).modules) {
          const planner::Pose2 f = planner::floorPose(m.T_world_module);
          pass_claims[static_cast<size_t>(g)].emplace_back(f.x() + c.x(), f.y() + c.y(), m.T_world_module.translation().z(), f.z());
          sites.add(pass_claims[static_cast<size_t>(g)].back().head<2>(), body_radius);
        }
      // ... and where its docking modules stand before their final approach (a copy finished there would
      // leave the face it was to dock onto out of reach).
      if (r && r->verdict == planner::PlanVerdict::Planned && !pass_claims[static_cast<size_t>(g)].empty())
        for (const Action& a : r->plan.actions)
          if (a.type == ActionType::Dock && !a.approach.empty()) {
            const planner::Pose2& p = a.approach.front();
            pass_claims[static_cast<size_t>(g)].emplace_back(p.x() + c.x(), p.y() + c.y(), upright_z, p.z());
            sites.add(pass_claims[static_cast<size_t>(g)].back().head<2>(), body_radius);
          }
    } catch (const std::exception& e) {
      errors[static_cast<size_t>(g)] = e.what();
    }
    const auto& r = results[static_cast<size_t>(g)];
    if (g < groups && top_up && (!r || r->verdict != planner::PlanVerdict::Planned))
      for (int ci : std::vector<int>(group_comps[static_cast<size_t>(g)]))  // a copy: the list grows
        if (comps[static_cast<size_t>(ci)].size() > 1) {
          group_comps.push_back({ci});
          group_modules.push_back(comps[static_cast<size_t>(ci)]);
          disband.push_back(1);
        }
  }
  int unplanned = 0;
  std::string first_unplanned;
  for (int g = 0; g < static_cast<int>(group_comps.size()); ++g) {
    const auto& r = results[static_cast<size_t>(g)];
    const bool apart = disband[static_cast<size_t>(g)] != 0;
    if (apart) {
      bool usable = r && r->verdict == planner::PlanVerdict::Planned;
      for (size_t a = 0; usable && a < r->plan.actions.size(); ++a) usable = !deadActor(r->plan.actions[a]);
      if (!usable) {  // it stays as it is, and is not tried again
        failed_apart_.insert(group_modules[static_cast<size_t>(g)]);  // one component, sorted
        continue;
      }
    }
    std::string ids;
    for (int m : group_modules[static_cast<size_t>(g)]) ids += (ids.empty() ? "" : ", ") + now.modules[static_cast<size_t>(m)].id;
    if (!r || r->verdict != planner::PlanVerdict::Planned) {
      // The other groups go on; the run says which could not be planned (copies_note_).
      ++unplanned;
      // Past its budget of evaluations, not its time limit: a larger budget may plan it (the time limit
      // depends on the machine's load, the budget does not).
      if (r && r->verdict == planner::PlanVerdict::NoPlanInTime && r->evaluated >= budget) ++over_budget_groups_;
      if (first_unplanned.empty())
        first_unplanned = "the group of " + ids + " (" +
                          (r ? std::string(planner::toString(r->verdict)) + (r->reason.empty() ? "" : ": " + r->reason)
                             : errors[static_cast<size_t>(g)]) +
                          ")";
      continue;
    }
    const Eigen::Vector2d c = offsets[static_cast<size_t>(g)];
    const int id = next_group_++;
    for (Action a : r->plan.actions) {
      for (auto& p : a.drive_path) p.head<2>() += c;
      for (auto& p : a.approach) p.head<2>() += c;
      merged.actions.push_back(std::move(a));
      action_groups.push_back(id);
    }
    merged.docks += r->plan.docks;
    merged.undocks += r->plan.undocks;
    if (apart) {  // builds no copy: no goal assembly, no mapping, no claim
      disband_groups_.insert(id);
      continue;
    }
    claims_[id] = pass_claims[static_cast<size_t>(g)];
    const std::string prefix = "g" + std::to_string(id) + ".";
    for (planner::PlacedAssembly pa : r->plan.goal.assemblies) {
      for (auto& id : pa.assembly.ids) id = prefix + id;
      merged.goal.assemblies.push_back(std::move(pa));
    }
    for (const auto& [from, to] : r->plan.mapping) merged.mapping[from] = prefix + to;
  }
  unplanned_groups_ = unplanned;
  if (unplanned > 0) {
    copies_note_ = "self-assembly: " + std::to_string(unplanned) + " of " + std::to_string(groups) +
                   " groups could not be planned, first " + first_unplanned;
    if (unplanned == groups && merged.actions.empty()) {
      reason = copies_note_;
      return std::nullopt;
    }
  }
  if (groups < missing)
    copies_note_ += std::string(copies_note_.empty() ? "" : "; ") + "self-assembly: " + std::to_string(unit_modules) +
                    " living modules in free or partly built units make " + std::to_string(groups) + " groups of " +
                    std::to_string(k) + " for " + std::to_string(missing) + " missing copies";
  return merged;
}

// Takes a plan for execution: checks that every module that must act in it can (is alive).
std::optional<std::string> Simulation::deadActor(const Action& a) const {
  std::vector<std::string> actors;
  if (a.type == ActionType::Drive) actors.push_back(a.module);
  if (a.type == ActionType::Dock || a.type == ActionType::Undock) actors.push_back(a.active);
  if (a.type == ActionType::SetJoints) actors = a.assembly;
  for (const std::string& id : actors) {
    const auto it = index_.find(id);
    if (it != index_.end() && dead_[static_cast<size_t>(it->second)]) return id;
  }
  return std::nullopt;
}

bool Simulation::adoptPlan(const Plan& plan, std::string& reason, std::vector<int> groups) {
  for (const Action& a : plan.actions)
    if (const auto id = deadActor(a)) {
      reason = "the plan needs module " + *id + " to " + planner::toString(a.type) + ", and it is dead";
      return false;
    }
  if (coordinator_)
    for (int k = 0; k < static_cast<int>(plan_->actions.size()); ++k)
      actions_done_before_ += coordinator_->status(k) == ActionStatus::Done;
  plan_ = plan;
  if (groups.empty()) groups.assign(plan_->actions.size(), 0);
  action_group_ = std::move(groups);
  action_serial_.clear();
  for (size_t k = 0; k < plan_->actions.size(); ++k) action_serial_.push_back(next_serial_++);
  failed_groups_.clear();
  installCoordinator();
  return true;
}

void Simulation::installCoordinator() {
  coordinator_ = std::make_unique<Coordinator>(*plan_, physics_->worldState());
  coordinator_->setLocalFailures(local_repair_);
  reserved_.assign(static_cast<size_t>(physics_->moduleCount()), 0);
  for (const auto& touched : coordinator_->touches())
    for (int m : touched) reserved_[static_cast<size_t>(m)] = 1;
  ready_dirty_ = true;
}

void Simulation::recordReplan(const std::string& why) {
  ++result_.replans;
  RecordedEvent e;
  e.t = physics_->time();
  e.type = "replan";
  e.detail = why;
  event(e);
}

void Simulation::progress(double t, const std::string& planning) {
  if (!opt_.progress || secondsSince(t0_) < next_progress_) return;
  next_progress_ = secondsSince(t0_) + opt_.progress_period;
  SimProgress p;
  p.sim_seconds = t;
  p.wall_seconds = secondsSince(t0_);
  p.duration = duration_;
  if (coordinator_) {
    p.actions_done = p.actions_total = actions_done_before_;
    p.actions_total += static_cast<int>(plan_->actions.size());
    for (int k = 0; k < static_cast<int>(plan_->actions.size()); ++k)
      if (coordinator_->status(k) == ActionStatus::Done) ++p.actions_done;
  }
  p.docks = result_.docks;
  p.planning = planning;
  opt_.progress(p);
}

// Self-assembly's local repair: every failed group whose actions have all stopped is dropped from the plan
// and its modules (with any left over) are planned again into groups, while the other groups' actions, the
// running ones included, carry on. The plan is rebuilt from the actions not yet done and the new groups'
// actions, and so is the coordinator (from the world as it stands: the running actions have not changed the
// graph yet, the done ones have); the running actions keep running under their new indices.
void Simulation::repairGroups() {
  std::set<int> still_running;
  for (const auto& [k, r] : running_) still_running.insert(action_group_[static_cast<size_t>(k)]);
  std::set<int> dropping;
  for (int g : failed_groups_)
    if (!still_running.count(g)) dropping.insert(g);
  if (dropping.empty()) return;
  recordReplan(failure_);
  // Every module the dropped groups acted on counts one more failed re-plan.
  if (module_replans_.empty()) module_replans_.assign(static_cast<size_t>(physics_->moduleCount()), 0);
  std::set<int> failed_modules;
  for (size_t a = 0; a < plan_->actions.size(); ++a)
    if (dropping.count(action_group_[a]))
      for (int m : coordinator_->touches()[a]) failed_modules.insert(m);
  for (int m : failed_modules) ++module_replans_[static_cast<size_t>(m)];

  std::vector<int> fresh_groups;
  std::string reason;
  std::optional<Plan> fresh = planCopies(reason, fresh_groups, dropping);
  Plan next;
  next.start = plan_->start;
  next.goal = plan_->goal;
  next.goal.assemblies.clear();
  next.seed = plan_->seed;
  std::vector<int> groups;
  std::vector<std::uint64_t> serials;
  std::map<int, int> renumbered;  // old action index -> new, for the actions kept
  for (size_t a = 0; a < plan_->actions.size(); ++a) {
    const auto k = static_cast<int>(a);
    const ActionStatus st = coordinator_->status(k);
    actions_done_before_ += st == ActionStatus::Done;
    if (st == ActionStatus::Done || st == ActionStatus::Failed || dropping.count(action_group_[a])) continue;
    renumbered[k] = static_cast<int>(next.actions.size());
    next.actions.push_back(plan_->actions[a]);
    groups.push_back(action_group_[a]);
    serials.push_back(action_serial_[a]);
  }
  // The goal copies and the mapping of the groups kept ("g<id>." prefixes), then the new ones.
  const auto groupOf = [](const std::string& goal_id) {
    return goal_id.size() > 1 && goal_id[0] == 'g' ? std::atoi(goal_id.c_str() + 1) : -1;
  };
  for (const auto& pa : plan_->goal.assemblies)
    if (!pa.assembly.ids.empty() && !dropping.count(groupOf(pa.assembly.ids.front()))) next.goal.assemblies.push_back(pa);
  for (const auto& [from, to] : plan_->mapping)
    if (!dropping.count(groupOf(to))) next.mapping[from] = to;
  if (fresh) {
    for (const Action& a : fresh->actions) {
      next.actions.push_back(a);
      serials.push_back(next_serial_++);
    }
    groups.insert(groups.end(), fresh_groups.begin(), fresh_groups.end());
    for (const auto& pa : fresh->goal.assemblies) next.goal.assemblies.push_back(pa);
    for (const auto& [from, to] : fresh->mapping) next.mapping[from] = to;
  } else {
    no_plan_ = reason;
  }
  for (const Action& a : next.actions) {
    next.docks += a.type == ActionType::Dock;
    next.undocks += a.type == ActionType::Undock;
  }
  // Running actions keep their state under their new index.
  std::map<int, Running> running;
  for (auto& [k, r] : running_) {
    const int nk = renumbered.at(k);
    r.action = nk;
    running[nk] = std::move(r);
  }
  for (int& b : busy_)
    if (b >= 0) {
      const auto it = renumbered.find(b);
      b = it == renumbered.end() ? -1 : it->second;
    }
  running_ = std::move(running);
  for (int g : dropping) failed_groups_.erase(g);
  action_group_ = std::move(groups);
  action_serial_ = std::move(serials);
  plan_ = std::move(next);
  installCoordinator();
  for (const auto& [k, r] : running_) coordinator_->start(k);
}

// Self-assembly, every action done and copies still missing: the modules left over (groups that could not
// be planned, or dropped) are planned again, at most max_replans times. True when a new plan runs.
bool Simulation::topUpCopies() {
  std::string reason;
  // A planning that planned nothing, some of its groups past their budgets of evaluations, is tried again at
  // once with the next, larger budget (each try is a top-up).
  while (topups_ < opt_.max_replans && !finalMatches() && !opt_.stop.eval()) {
    ++topups_;
    std::vector<int> fresh_groups;
    reason.clear();
    std::optional<Plan> fresh = planCopies(reason, fresh_groups, {}, true);
    if (fresh && !fresh->actions.empty()) {
      recordReplan("every action done and copies still missing: the modules left over are planned again");
      return adoptPlan(*fresh, reason, fresh_groups);
    }
    if (over_budget_groups_ == 0 || opt_.planning.max_evaluations > 0) break;
  }
  // The run ends here: it says why (a planning that formed no group leaves its reason only here).
  if (copies_note_.empty()) copies_note_ = reason;
  return false;
}

bool Simulation::replan() {
  if (result_.replans >= opt_.max_replans) {
    no_plan_ = "no re-plan left (at most " + std::to_string(opt_.max_replans) + ")";
    return false;
  }
  recordReplan(failure_);
  // A plan that is one whole (self-assembly re-plans its groups in repairGroups).
  std::optional<Plan> plan;
  std::string reason;
  planner::Scene now;
  try {
    now = planner::sceneFromWorld(physics_->worldState(), "now");
  } catch (const std::exception& ex) {
    reason = ex.what();
  }
  if (reason.empty()) plan = planFromScene(now, reason);
  if (plan && adoptPlan(*plan, reason)) return true;
  no_plan_ = reason;
  return false;
}

// A module pressed against a body (its pose in collision, so planDrive refuses the start) first backs off
// straight, or moves forward, by a few centimetres, and plans from there: the path is that straight step
// (not collision-checked: the physics resolves the contact it leaves) and the drive planned after it.
std::optional<std::vector<planner::Pose2>> Simulation::planEscapeTo(int m, const planner::Pose2& goal,
                                                                  std::uint64_t salt) {
  if (auto path = planDriveTo(m, goal, salt)) return path;
  const planner::Pose2 here = physics_->pose2(m);
  const double heading = here.z() + planner::forwardYaw(*spec_);
  const Eigen::Vector2d forward(std::cos(heading), std::sin(heading));
  for (const double step : {-0.03, -0.06, 0.03}) {
    planner::Pose2 from = here;
    from.head<2>() += step * forward;
    if (auto rest = planDriveTo(m, goal, salt + 1, from)) {
      std::vector<planner::Pose2> path = {here};
      path.insert(path.end(), rest->begin(), rest->end());
      return path;
    }
  }
  return std::nullopt;
}

std::optional<std::vector<planner::Pose2>> Simulation::planDriveTo(int m, const planner::Pose2& goal,
                                                                 std::uint64_t salt,
                                                                 const std::optional<planner::Pose2>& start) {
  const planner::WorldState whole = physics_->worldState();
  const planner::Pose2 from = start ? *start : physics_->pose2(m);
  // A detour around a blockage stays near the way: the box of start and goal grown by 1 m, within the floor.
  // On a crowded floor the whole floor would let RRTConnect spend its budget far away.
  const double hx = whole.floor.size_x / 2, hy = whole.floor.size_y / 2;
  const Eigen::Vector4d bounds(std::max(-hx, std::min(from.x(), goal.x()) - 1.0),
                               std::max(-hy, std::min(from.y(), goal.y()) - 1.0),
                               std::min(hx, std::max(from.x(), goal.x()) + 1.0),
                               std::min(hy, std::max(from.y(), goal.y()) + 1.0));
  // The collision world of the drive: the modules whose frame origin lies within 0.3 m of that box (a module
  // reaches less than 0.1 m from its origin, so none farther can touch the driving one), in their order, with
  // the docks among them. Every check of the drive then costs what the neighbourhood costs, not the swarm.
  planner::WorldState world;
  world.spec = whole.spec;
  world.floor = whole.floor;
  world.obstacles = whole.obstacles;
  std::vector<int> local(whole.modules.size(), -1);
  for (int k = 0; k < whole.size(); ++k) {
    const Eigen::Vector3d p = whole.modules[static_cast<size_t>(k)].T_world_module.translation();
    if (k != m && (p.x() < bounds[0] - 0.3 || p.y() < bounds[1] - 0.3 || p.x() > bounds[2] + 0.3 ||
                   p.y() > bounds[3] + 0.3))
      continue;
    local[static_cast<size_t>(k)] = world.size();
    world.modules.push_back(whole.modules[static_cast<size_t>(k)]);
  }
  for (Connection c : whole.connections) {
    if (local[static_cast<size_t>(c.active)] < 0 || local[static_cast<size_t>(c.passive)] < 0) continue;
    c.active = local[static_cast<size_t>(c.active)];
    c.passive = local[static_cast<size_t>(c.passive)];
    world.connections.push_back(c);
  }
  const int me = local[static_cast<size_t>(m)];
  planner::WorldCollisionChecker checker(*spec_, world.floor, world.obstacles);
  const double forward_yaw = planner::forwardYaw(*spec_);
  // planDrive's yaw is the direction of travel; plans use the module frame's yaw (drive_planner.hpp).
  const auto toDrive = [&](const planner::Pose2& p) { return planner::Pose2(p.x(), p.y(), p.z() + forward_yaw); };
  const auto fromDrive = [&](const planner::Pose2& p) { return planner::Pose2(p.x(), p.y(), p.z() - forward_yaw); };
  const double alpha = world.modules[static_cast<size_t>(me)].alpha;
  const auto probe = checker.probeModule(world, alpha, {me});
  const planner::PoseValidityFn valid = [&](const planner::Pose2& p) {
    return !probe.check(planner::uprightPose(*spec_, fromDrive(p))).collision;
  };
  planner::DriveLimits limits;
  limits.max_speed = spec_->wheels.max_speed;
  limits.track = spec_->wheels.track;
  planner::DriveRequest request = opt_.planning.drive;
  request.seed = mixSeed(seed_, salt);
  request.time_limit = std::max(request.time_limit, 0.2);
  request.bounds = bounds;
  // The probe's clearance skips the checks of open floor; the answers, and so the paths, are the same.
  request.clearance = [&](const planner::Pose2& p) { return probe.clearance(planner::uprightPose(*spec_, fromDrive(p))); };
  request.clearance_reach = probe.reach();
  planner::DriveResult r;
  try {
    r = planner::planDrive(toDrive(from), toDrive(goal), valid, limits, request);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (!r.solved) return std::nullopt;
  std::vector<planner::Pose2> path;
  for (const auto& p : r.path) path.push_back(fromDrive(p));
  path.front() = from;
  path.back() = goal;
  return path;
}

void Simulation::failAction(int k, const std::string& why) {
  const auto it = running_.find(k);
  if (it != running_.end()) {
    const Running& r = it->second;
    if (r.kind == Running::Kind::Joints) {
      for (int m : r.modules) {
        physics_->setJointTarget(m, physics_->alpha(m));  // hold where it stands
        busy_[static_cast<size_t>(m)] = -1;
      }
    } else if (r.module >= 0) {
      busy_[static_cast<size_t>(r.module)] = -1;
      if (r.kind == Running::Kind::Controller) controllers_[static_cast<size_t>(r.module)].assign(Task{});
    }
    running_.erase(it);
  }
  coordinator_->finish(k, false);
  failed_groups_.insert(action_group_[static_cast<size_t>(k)]);
  const Action& a = plan_->actions[static_cast<size_t>(k)];
  failure_ = "action " + std::to_string(k + 1) + " (" + planner::toString(a.type) + ") failed at t = " +
             formatNumber(physics_->time(), 3) + " s: " + why;
  ready_dirty_ = true;
}

void Simulation::finishAction(int k) {
  const auto it = running_.find(k);
  if (it != running_.end()) {
    const Running& r = it->second;
    for (int m : r.modules) busy_[static_cast<size_t>(m)] = -1;
    if (r.module >= 0) busy_[static_cast<size_t>(r.module)] = -1;
    if (r.kind == Running::Kind::Controller && r.module >= 0) controllers_[static_cast<size_t>(r.module)].assign(Task{});
    running_.erase(it);
  }
  coordinator_->finish(k, true);
  ready_dirty_ = true;
}

void Simulation::startAction(int k) {
  const Action& a = plan_->actions[static_cast<size_t>(k)];
  const double t = physics_->time();
  coordinator_->start(k);
  Running r;
  r.action = k;
  r.deadline = t + 4 * a.duration + 30;
  const auto idx = [&](const std::string& id) { return index_.at(id); };
  switch (a.type) {
    case ActionType::Drive: {
      const int m = idx(a.module);
      if (dead_[static_cast<size_t>(m)]) return failAction(k, "module " + a.module + " is dead");
      if (docked_[static_cast<size_t>(m)]) return failAction(k, "module " + a.module + " is docked and cannot drive");
      Task task;
      task.kind = Task::Kind::Drive;
      task.action = k;
      task.path = a.drive_path;
      // A module that is not where the plan's drive starts (it was pushed, or the plan was made for another
      // moment) gets a drive planned from where it stands to the same end.
      const planner::Pose2 here = physics_->pose2(m);
      if (!task.path.empty() && ((here.head<2>() - task.path.front().head<2>()).norm() > 2 * kAtPoseTolerance ||
                                 std::abs(planner::angleDiff(here.z(), task.path.front().z())) > 2 * kAtYawTolerance)) {
        if (auto path = planDriveTo(m, task.path.back(), action_serial_[static_cast<size_t>(k)] * 7919 + 2))
          task.path = *path;
        else
          return failAction(k, "no drive from " + a.module + "'s pose to the end of its planned drive");
      }
      controllers_[static_cast<size_t>(m)].assign(task);
      r.kind = Running::Kind::Controller;
      r.module = m;
      break;
    }
    case ActionType::Dock: {
      const int m = idx(a.active), p = idx(a.passive);
      if (dead_[static_cast<size_t>(m)]) return failAction(k, "module " + a.active + " is dead");
      r.module = m;
      r.dock.active = m;
      r.dock.passive = p;
      r.dock.face = spec_->faceIndex(a.face);
      r.dock.orientation = a.orientation;
      if (a.approach.size() < 2) {  // the faces already touch (the dock that closes a loop): the stroke only
        r.kind = Running::Kind::Latch;
        r.until = t + spec_->latch.lock_time;
        break;
      }
      Task task;
      task.kind = Task::Kind::Dock;
      task.action = k;
      task.passive = p;
      task.face = r.dock.face;
      task.orientation = a.orientation;
      task.pre_dock = a.approach.front();
      task.docked = a.approach.back();
      // The approach as the partner stands now (it may have been pushed, or parked within its drive's
      // tolerance): the planner's floor dock of that face in the world as it stands, when it still gives the
      // plan's N; else the plan's poses.
      if (const auto fd = planner::floorDock(physics_->worldState(), p, r.dock.face,
                                             (a.approach.front() - a.approach.back()).head<2>().norm(), 1e-3);
          fd && fd->orientation == a.orientation) {
        task.pre_dock = fd->pre_dock;
        task.docked = fd->docked;
      }
      const planner::Pose2 here = physics_->pose2(m);
      if ((here.head<2>() - task.pre_dock.head<2>()).norm() < kAtPoseTolerance &&
          std::abs(planner::angleDiff(here.z(), task.pre_dock.z())) < kAtYawTolerance) {
        task.path = {task.pre_dock};
      } else if (auto path = planDriveTo(m, task.pre_dock, action_serial_[static_cast<size_t>(k)] * 7919 + 1)) {
        task.path = *path;
      } else {
        return failAction(k, "no drive from " + a.active + "'s pose to the pre-dock pose");
      }
      controllers_[static_cast<size_t>(m)].assign(task);
      r.kind = Running::Kind::Controller;
      r.is_dock = true;
      break;
    }
    case ActionType::Undock: {
      const int m = idx(a.active);
      if (dead_[static_cast<size_t>(m)]) return failAction(k, "module " + a.active + " is dead: its latch cannot run");
      r.kind = Running::Kind::Undock;
      r.module = m;
      r.until = t + spec_->latch.lock_time;
      break;
    }
    case ActionType::SetJoints: {
      r.kind = Running::Kind::Joints;
      for (const std::string& id : a.assembly) {
        const int m = idx(id);
        if (dead_[static_cast<size_t>(m)]) return failAction(k, "module " + id + " is dead: its motor cannot move");
        r.modules.push_back(m);
      }
      if (a.joint_path.size() < 2) {
        coordinator_->finish(k, true);
        ready_dirty_ = true;
        return;
      }
      for (size_t j = 0; j < r.modules.size(); ++j)
        physics_->setJointTarget(r.modules[j], a.joint_path[1][static_cast<Eigen::Index>(j)]);
      break;
    }
  }
  for (int m : r.modules) busy_[static_cast<size_t>(m)] = k;
  if (r.module >= 0) busy_[static_cast<size_t>(r.module)] = k;
  running_[k] = std::move(r);
}

// The end of a latch stroke: the lock holds when the misalignment at this instant (the physics' true poses)
// is within the pin-hole tolerances and the dock-failure fault does not strike.
void Simulation::decideLatch(Running& r, double t) {
  const Connection& c = r.dock;
  const Misalignment mis = dockMisalignment(*spec_, physics_->T_world_module(c.active), physics_->alpha(c.active),
                                            physics_->T_world_module(c.passive), physics_->alpha(c.passive), c.face,
                                            c.orientation);
  bool holds = latchHolds(mis, spec_->latch, spec_->sensors.micro_switch.travel);
  std::string why;
  if (!holds) {
    why = "misaligned: lateral " + mmText(mis.lateral) + ", angular " + formatNumber(mis.angular, 4) + " rad, gap " +
          mmText(mis.gap);
  } else if (world_.faults.dock_failure > 0 && rngs_[static_cast<size_t>(c.active)].bernoulli(world_.faults.dock_failure)) {
    holds = false;
    why = "dock-failure fault";
  }
  if (holds) {
    try {
      physics_->lock(c);
    } catch (const std::exception& e) {
      holds = false;
      why = std::string("the physics could not lock it: ") + e.what();
    }
  }
  RecordedEvent e;
  e.t = t;
  e.active = start_.modules[static_cast<size_t>(c.active)].id;
  e.passive = start_.modules[static_cast<size_t>(c.passive)].id;
  e.face = spec_->face(c.face).name;
  e.orientation = c.orientation;
  const int k = r.action;
  const bool controlled = r.kind == Running::Kind::Controller;
  ModuleController& ctl = controllers_[static_cast<size_t>(c.active)];
  if (holds) {
    e.type = "dock";
    event(e);
    ++result_.docks;
    docked_[static_cast<size_t>(c.active)] = docked_[static_cast<size_t>(c.passive)] = 1;
    if (controlled) ctl.latchResult(true);
    finishAction(k);
    return;
  }
  e.type = "dock_failed";
  e.detail = why;
  event(e);
  ++result_.dock_failures;
  if (!controlled) return failAction(k, "the lock of " + dockText(c) + " failed (" + why + ")");
  r.stroking = false;
  ctl.latchResult(false);
  if (ctl.state() == ControllerState::Failed)
    failAction(k, "the lock of " + dockText(c) + " failed " + std::to_string(ctl.retries()) + " times (last: " + why + ")");
}

void Simulation::stepRunning(double t) {
  std::vector<int> keys;
  for (const auto& [k, r] : running_) keys.push_back(k);
  for (int k : keys) {
    auto it = running_.find(k);
    if (it == running_.end()) continue;
    Running& r = it->second;
    const Action& a = plan_->actions[static_cast<size_t>(k)];
    if (t > r.deadline && !(r.kind == Running::Kind::Controller && r.stroking)) {
      std::string state;
      if (r.kind == Running::Kind::Controller) {
        const ModuleController& ctl = controllers_[static_cast<size_t>(r.module)];
        const planner::Pose2 p = physics_->pose2(r.module);
        state = "; " + start_.modules[static_cast<size_t>(r.module)].id + " is " + toString(ctl.state()) + " at (" +
                formatNumber(p.x(), 3) + ", " + formatNumber(p.y(), 3) + ", " + formatNumber(p.z(), 3) + ")";
      }
      failAction(k, "not done within " + formatNumber(4 * a.duration + 30, 3) + " s (4 x its planned " +
                        formatNumber(a.duration, 3) + " s + 30 s)" + state);
      continue;
    }
    switch (r.kind) {
      case Running::Kind::Controller: {
        ModuleController& ctl = controllers_[static_cast<size_t>(r.module)];
        if (r.stroking) {
          if (t >= r.until) decideLatch(r, t);
        } else if (ctl.state() == ControllerState::Done) {
          finishAction(k);
        } else if (ctl.state() == ControllerState::Failed) {
          failAction(k, "the controller of " + start_.modules[static_cast<size_t>(r.module)].id + " gave up");
        }
        break;
      }
      case Running::Kind::Latch:
        if (t >= r.until) decideLatch(r, t);
        break;
      case Running::Kind::Undock:
        if (t >= r.until) {
          RecordedEvent e;
          e.t = t;
          e.type = "undock";
          e.active = a.active;
          e.passive = a.passive;
          e.face = a.face;
          e.orientation = a.orientation;
          for (const Connection& c : physics_->connections())
            if (c.active == r.module) {
              e.passive = start_.modules[static_cast<size_t>(c.passive)].id;
              e.face = spec_->face(c.face).name;
              e.orientation = c.orientation;
            }
          physics_->release(r.module);
          event(e);
          ++result_.undocks;
          docked_.assign(docked_.size(), 0);
          for (const Connection& c : physics_->connections())
            docked_[static_cast<size_t>(c.active)] = docked_[static_cast<size_t>(c.passive)] = 1;
          finishAction(k);
        }
        break;
      case Running::Kind::Joints: {
        bool stalled = false, reached = true;
        const Eigen::VectorXd& target = a.joint_path[r.waypoint];
        for (size_t j = 0; j < r.modules.size(); ++j) {
          const int m = r.modules[j];
          if (physics_->motorState(m) == MotorState::Stalled) stalled = true;
          if (std::abs(physics_->alpha(m) - target[static_cast<Eigen::Index>(j)]) > kJointTolerance) reached = false;
        }
        if (stalled) {
          if (r.stalled_since < 0) {
            r.stalled_since = t;
            RecordedEvent e;
            e.t = t;
            e.type = "stall";
            for (int m : r.modules)
              if (physics_->motorState(m) == MotorState::Stalled) {
                e.module = start_.modules[static_cast<size_t>(m)].id;
                break;
              }
            e.detail = "set_joints action " + std::to_string(k + 1);
            event(e);
          } else if (t - r.stalled_since > kStallLimit) {
            failAction(k, "a motor stalled for more than " + formatNumber(kStallLimit) + " s");
            break;
          }
        } else {
          r.stalled_since = -1;
        }
        if (reached) {
          ++r.waypoint;
          if (r.waypoint >= a.joint_path.size()) {
            finishAction(k);
            break;
          }
          for (size_t j = 0; j < r.modules.size(); ++j)
            physics_->setJointTarget(r.modules[j], a.joint_path[r.waypoint][static_cast<Eigen::Index>(j)]);
        }
        break;
      }
    }
  }
}

void Simulation::applyDeaths(double t) {
  for (const ModuleDeath& d : world_.faults.deaths) {
    const auto it = index_.find(d.module);
    if (it == index_.end() || d.time > t) continue;
    const int m = it->second;
    if (dead_[static_cast<size_t>(m)]) continue;
    dead_[static_cast<size_t>(m)] = 1;
    controllers_[static_cast<size_t>(m)].kill();
    physics_->kill(m);
    physics_->setWheels(m, {});
    RecordedEvent e;
    e.t = t;
    e.type = "death";
    e.module = d.module;
    event(e);
    // An action the dead module takes part in fails (a dead passive module of a dock is only a body).
    const int k = busy_[static_cast<size_t>(m)];
    if (k >= 0 && coordinator_) {
      const Running& r = running_.at(k);
      const bool passive_only = r.kind != Running::Kind::Joints && r.module != m;
      if (!passive_only) failAction(k, "module " + d.module + " died at t = " + formatNumber(d.time, 3) + " s");
    }
  }
}

bool Simulation::finalMatches() {
  const planner::WorldState now = physics_->worldState();
  CanonicalForm canonical(*spec_, deriveModuleSymmetry(*spec_));
  std::vector<std::string> have = componentCodes(now, canonical);
  if (goal_.kind == GoalSpec::Kind::Copies) {
    const std::string want = planner::configurationCode(canonical, *spec_, goal_.assembly);
    return std::count(have.begin(), have.end(), want) >= goal_.count;
  }
  std::vector<std::string> want;
  for (const auto& pa : goal_.scene.assemblies)
    want.push_back(planner::configurationCode(canonical, *spec_, pa.assembly));
  std::sort(have.begin(), have.end());
  std::sort(want.begin(), want.end());
  return have == want;
}

SimResult Simulation::run() {
  seed_ = opt_.seed.value_or(world_.simulation.seed);
  duration_ = opt_.duration.value_or(world_.simulation.duration);
  dt_ = world_.simulation.time_step;
  record_period_ = 1.0 / world_.simulation.record_rate;
  result_.seed = seed_;
  result_.physics = toString(opt_.physics);
  start_ = planner::worldFromScene(world_.scene);
  spec_ = start_.spec;
  const int n = start_.size();
  for (int i = 0; i < n; ++i) index_[start_.modules[static_cast<size_t>(i)].id] = i;
  result_.modules = n;

  if (opt_.plan) {
    std::set<std::string> plan_ids, world_ids;
    for (const auto& pa : opt_.plan->start.assemblies) plan_ids.insert(pa.assembly.ids.begin(), pa.assembly.ids.end());
    for (const auto& m : start_.modules) world_ids.insert(m.id);
    if (plan_ids != world_ids) {
      std::string missing;
      for (const auto& id : plan_ids)
        if (!world_ids.count(id)) missing += (missing.empty() ? "" : ", ") + id;
      for (const auto& id : world_ids)
        if (!plan_ids.count(id)) missing += (missing.empty() ? "" : ", ") + id;
      throw InputError(opt_.plan->start.source, 0,
                       "the plan's start modules are not the world's (" + world_.source + "): " + missing +
                           " in one and not the other");
    }
  }
  resolveGoal();
  std::vector<Connection> candidates;
  if (opt_.plan)
    for (const Action& a : opt_.plan->actions)
      if (a.type == ActionType::Dock)
        candidates.push_back({index_.at(a.active), index_.at(a.passive), spec_->faceIndex(a.face), a.orientation, 0});
  dead_.assign(static_cast<size_t>(n), 0);
  docked_.assign(static_cast<size_t>(n), 0);
  busy_.assign(static_cast<size_t>(n), -1);
  for (const Connection& c : start_.connections)
    docked_[static_cast<size_t>(c.active)] = docked_[static_cast<size_t>(c.passive)] = 1;

  // Planning before the physics exists needs only the scene (the mujoco physics declares the plan's docks).
  std::optional<Plan> first = opt_.plan;
  std::string reason;
  bool planning_failed = false;
  if (!first && goal_.kind == GoalSpec::Kind::Scene) {
    first = planFromScene(world_.scene, reason);
    if (!first) planning_failed = true;
    if (first)
      for (const Action& a : first->actions)
        if (a.type == ActionType::Dock)
          candidates.push_back({index_.at(a.active), index_.at(a.passive), spec_->faceIndex(a.face), a.orientation, 0});
  }
  // MuJoCo cannot add a weld to a compiled model, so a re-plan's new docks must be declared now: in a small
  // world every dock there could be (12 modules: 1 584 welds, all inactive until locked), else the plan's.
  if (opt_.physics == PhysicsKind::Mujoco && n <= kAllDocksUpTo) {
    candidates.clear();
    for (int a = 0; a < n; ++a)
      for (int p = 0; p < n; ++p) {
        if (a == p) continue;
        for (int f = 0; f < static_cast<int>(spec_->faces.size()); ++f) {
          if (spec_->face(f).role != FaceRole::Passive) continue;
          for (int o : spec_->face(f).orientations) candidates.push_back({a, p, f, o, 0});
        }
      }
  }
  physics_ = makePhysics(opt_.physics, start_, candidates);
  SensorNoise noise = SensorNoise::fromSpec(spec_->sensors);
  if (world_.noise.ultrasonic) noise.ultrasonic = *world_.noise.ultrasonic;
  if (world_.noise.infrared_bearing) noise.infrared_bearing = *world_.noise.infrared_bearing;
  if (world_.noise.infrared_intensity) noise.infrared_intensity = *world_.noise.infrared_intensity;
  noise.dropout = world_.faults.sensor_dropout;
  sensors_ = std::make_unique<Sensors>(*spec_, noise);
  controllers_.reserve(static_cast<size_t>(n));
  rngs_.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    controllers_.emplace_back(*spec_, i);
    rngs_.emplace_back(seed_, i);
  }
  if (!opt_.record.empty()) {
    RecordingHeader h;
    h.physics = physics_->name();
    h.seed = seed_;
    h.time_step = dt_;
    h.record_period = record_period_;
    for (const auto& m : start_.modules) h.modules.push_back(m.id);
    h.scene = world_.scene;
    h.module_yaml = world_.module_yaml;
    recorder_ = std::make_unique<RecordingWriter>(opt_.record, h);
  }
  std::vector<int> first_groups;
  if (goal_.kind == GoalSpec::Kind::Copies) {
    local_repair_ = true;
    first = planCopies(reason, first_groups);
    // No group planned within its first budget of evaluations: planned again with the top-ups' larger
    // budgets before the run is given up.
    while (!first && over_budget_groups_ > 0 && opt_.planning.max_evaluations <= 0 && topups_ < opt_.max_replans &&
           !opt_.stop.eval()) {
      ++topups_;
      recordReplan("no group could be planned within its budget: planned again with a larger one");
      first = planCopies(reason, first_groups, {}, true);
    }
    if (!first) planning_failed = true;
  }
  if (first && !adoptPlan(*first, reason, first_groups)) planning_failed = true;

  const Behaviour behaviour = world_.simulation.behaviour;
  std::vector<SensorReadings> readings(static_cast<size_t>(n));
  std::vector<ControllerOutput> outputs(static_cast<size_t>(n));
  std::vector<char> active(static_cast<size_t>(n), 0);
  std::vector<WheelCommand> last(static_cast<size_t>(n));
  tbb::task_arena arena(opt_.threads > 0 ? opt_.threads : tbb::task_arena::automatic);
  std::string status, why;
  frame(0);
  next_frame_ = record_period_;
  const auto stepsDone = [&](double t) { return t >= duration_ - 1e-9; };
  const auto periodOf = [&](double rate) {
    return std::max<std::int64_t>(1, std::llround(1.0 / (rate * dt_)));
  };
  const std::int64_t us_period = periodOf(spec_->sensors.ultrasonic.rate);
  const std::int64_t ir_period = periodOf(spec_->sensors.infrared.rate);
  std::vector<std::int64_t> next_us(static_cast<size_t>(n), 0), next_ir(static_cast<size_t>(n), 0);
  std::int64_t step = 0;
  while (true) {
    const double t = physics_->time();
    if (planning_failed && !opt_.stop.eval()) {
      status = "failed";
      why = reason;
      break;
    }
    if (coordinator_ && coordinator_->done()) {
      if (local_repair_ && topUpCopies()) continue;
      status = "completed";
      break;
    }
    if (opt_.stop.eval()) {
      status = "stopped";
      why = "stopped at t = " + formatNumber(t, 3) + " s";
      break;
    }
    if (stepsDone(t)) {
      status = coordinator_ ? "timeout" : "no_goal";
      why = coordinator_ ? "the duration limit of " + formatNumber(duration_) + " s was reached" : "";
      break;
    }
    applyDeaths(t);
    if (local_repair_ && coordinator_ && !failed_groups_.empty()) {
      repairGroups();
    } else if (coordinator_ && coordinator_->failed() && running_.empty()) {
      if (!replan()) {
        status = "failed";
        why = failure_ + "; " + no_plan_;
        break;
      }
      continue;
    }
    if (coordinator_ && ready_dirty_) {
      ready_dirty_ = false;
      for (int k : coordinator_->ready())
        if (!running_.count(k) && !failed_groups_.count(action_group_[static_cast<size_t>(k)])) startAction(k);
      if (coordinator_->done()) continue;
    }
    // Sense and decide, in parallel: each module only its own slot.
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<size_t>(i);
      const ControllerState s = controllers_[u].state();
      const bool resting = s == ControllerState::Idle || s == ControllerState::Done || s == ControllerState::Failed ||
                           s == ControllerState::Dead;
      const bool wanders = behaviour == Behaviour::Wander && s == ControllerState::Idle && !docked_[u] && !dead_[u] &&
                           (reserved_.empty() || !reserved_[u]);
      active[u] = !resting || wanders;
    }
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, n, 64), [&](const tbb::blocked_range<int>& range) {
        for (int i = range.begin(); i < range.end(); ++i) {
          const auto u = static_cast<size_t>(i);
          if (!active[u]) continue;
          // Each sensor at its own rate (SensorSpec: ultrasonic.rate, infrared.rate), the modules' reading
          // instants staggered by their index; between readings the last one holds. The infrared receiver
          // is read only while docking (the controller uses it nowhere else), the micro-switch only in the
          // approach; the odometry every step.
          SensorReadings& rd = readings[u];
          const ControllerState s = controllers_[u].state();
          rd.t = t;
          rd.odometry = physics_->pose2(i);
          if (step + i >= next_us[u]) {
            rd.ultrasonic = sensors_->ultrasonic(*physics_, i, rngs_[u]);
            next_us[u] = step + i - (step + i) % us_period + us_period;
          }
          const bool docking = s == ControllerState::Align || s == ControllerState::Approach ||
                               s == ControllerState::BackOff || s == ControllerState::Latching;
          if (!docking) {
            rd.infrared = InfraredReading{};
            next_ir[u] = 0;
          } else if (step + i >= next_ir[u]) {
            rd.infrared = sensors_->infrared(*physics_, i, rngs_[u]);
            next_ir[u] = step + i - (step + i) % ir_period + ir_period;
          }
          rd.micro_switch = s == ControllerState::Approach && sensors_->microSwitch(*physics_, i);
          outputs[u] = controllers_[u].update(t, dt_, rd, behaviour, &rngs_[u]);
        }
      });
    });
    // Apply, in module order.
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<size_t>(i);
      const WheelCommand cmd = active[u] ? outputs[u].wheels : WheelCommand{};
      if (cmd.left != last[u].left || cmd.right != last[u].right) {
        physics_->setWheels(i, cmd);
        last[u] = cmd;
      }
      if (!active[u]) continue;
      ControllerOutput& out = outputs[u];
      const int k = busy_[u];
      if (out.start_latch && k >= 0) {
        Running& r = running_.at(k);
        r.stroking = true;
        r.until = t + spec_->latch.lock_time;
        RecordedEvent e;
        e.t = t;
        e.type = "switch";
        e.module = start_.modules[u].id;
        event(e);
      }
      if (out.request_path) {
        const Task& task = controllers_[u].task();
        const planner::Pose2 goal = task.kind == Task::Kind::Dock ? task.pre_dock : task.path.back();
        if (auto path = planEscapeTo(i, goal, static_cast<std::uint64_t>(t / dt_) * 131 + u))
          controllers_[u].newPath(*path);
        else
          controllers_[u].newPath({});
      }
      out = ControllerOutput{};
    }
    stepRunning(t);
    physics_->step(dt_);
    ++step;
    for (int i = 0; i < n; ++i) result_.distance_m += physics_->speed(i) * dt_;
    const double t1 = physics_->time();
    if (t1 >= next_frame_ - 1e-9) {
      frame(t1);
      next_frame_ += record_period_;
    }
    progress(t1);
  }
  result_.status = status;
  result_.completed = status == "completed";
  result_.reason = why;
  if (!copies_note_.empty() && result_.reason.find(copies_note_) == std::string::npos)
    result_.reason += (result_.reason.empty() ? "" : "; ") + copies_note_;
  result_.sim_seconds = physics_->time();
  result_.final_scene = planner::sceneFromWorld(physics_->worldState(), "final");
  result_.final_scene.spec = spec_;
  result_.modules = physics_->moduleCount();
  if (goal_.kind != GoalSpec::Kind::None) {
    try {
      result_.final_matches_goal = finalMatches();
    } catch (const std::invalid_argument& e) {  // a configuration the canonical form does not cover
      result_.final_matches_goal = false;
      result_.reason += std::string(result_.reason.empty() ? "" : "; ") + "the final configuration cannot be compared: " +
                        e.what();
    }
  }
  result_.wall_seconds = secondsSince(t0_);
  if (recorder_) {
    frame(result_.sim_seconds);
    // The end line holds the metrics without the wall time, so that a recording depends on the seed, the
    // world and the physics only (byte-identical whatever the thread count or the machine's load).
    nlohmann::ordered_json end = nlohmann::ordered_json::parse(resultToJson(result_));
    end.erase("wall_seconds");
    recorder_->finish(result_.sim_seconds, end.dump());
  }
  return result_;
}

}  // namespace

SimResult simulate(const World& world, const SimulateOptions& options) {
  Simulation sim(world, options);
  return sim.run();
}

std::string resultToJson(const SimResult& r) {
  nlohmann::ordered_json j;
  j["completed"] = r.completed;
  j["status"] = r.status;
  j["reason"] = r.reason;
  j["sim_seconds"] = r.sim_seconds;
  j["wall_seconds"] = r.wall_seconds;
  j["modules"] = r.modules;
  j["docks"] = r.docks;
  j["undocks"] = r.undocks;
  j["dock_failures"] = r.dock_failures;
  j["replans"] = r.replans;
  j["distance_m"] = r.distance_m;
  if (r.final_matches_goal) {
    j["final_matches_goal"] = *r.final_matches_goal;
  } else {
    j["final_matches_goal"] = nullptr;
  }
  j["physics"] = r.physics;
  j["seed"] = r.seed;
  return j.dump();
}

}  // namespace m2r::swarm
