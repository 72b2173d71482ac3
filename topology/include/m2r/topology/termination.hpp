#pragma once
// How long-running algorithms (the enumeration today; the planner and the simulator next) are told to stop,
// and how they say how they ended. The shape is OMPL's ompl::base::PlannerTerminationCondition: a callable
// the algorithm polls, plus helpers that build the usual ones and combine them.
//
//   TerminationCondition stop = TerminationCondition::after(std::chrono::seconds(30)) ||
//                               TerminationCondition::whenSet(interrupted);
//   const ShardResult r = enumerate(enumerator, {.termination = stop});
//   if (r.status == RunStatus::Stopped) ...   // partial: the shards that finished
//
// An algorithm polls eval() at points where stopping leaves it consistent (for the enumeration: every
// ~1000 search nodes), so a stop takes effect within a short, bounded time, never at once.
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>

namespace m2r {

/// How a long-running computation ended.
enum class RunStatus {
  Complete,  ///< it did all it was asked to do; the result is whole
  Stopped,   ///< its termination condition became true first; the result holds only what finished
  Failed,    ///< it could not do what it was asked (an algorithm that can fail says when in its docs)
};
/// "complete", "stopped", "failed".
const char* statusName(RunStatus status);

/// A condition an algorithm polls to know whether it must stop. Copies share their state: terminate() on
/// one copy is seen by all. eval() may be called from several threads at once when the callable is
/// thread-safe (every helper below is).
class TerminationCondition {
 public:
  using Fn = std::function<bool()>;

  /// Never true (until terminate()).
  TerminationCondition();
  /// True when `fn` returns true (or after terminate()). An empty `fn` never terminates.
  explicit TerminationCondition(Fn fn);

  /// Whether the computation should stop now.
  bool eval() const { return state_->terminated.load(std::memory_order_relaxed) || (state_->fn && state_->fn()); }
  explicit operator bool() const { return eval(); }
  /// From now on eval() is true, in this object and every copy of it.
  void terminate() const { state_->terminated.store(true, std::memory_order_relaxed); }

  /// Never terminates (OMPL plannerNonTerminatingCondition).
  static TerminationCondition never() { return TerminationCondition(); }
  /// Terminates at once (OMPL plannerAlwaysTerminatingCondition).
  static TerminationCondition always();
  /// True once `flag` is true (e.g. set by a signal handler). `flag` must outlive every copy.
  static TerminationCondition whenSet(const std::atomic<bool>& flag);
  /// True once `duration` has passed since this call (steady clock; OMPL timedPlannerTerminationCondition).
  static TerminationCondition after(std::chrono::steady_clock::duration duration);
  /// True once the steady clock reaches `deadline`.
  static TerminationCondition at(std::chrono::steady_clock::time_point deadline);

 private:
  struct State {
    Fn fn;
    std::atomic<bool> terminated{false};
  };
  std::shared_ptr<State> state_;
};

/// True when either is true (OMPL plannerOrTerminationCondition).
TerminationCondition operator||(const TerminationCondition& a, const TerminationCondition& b);
/// True when both are true (OMPL plannerAndTerminationCondition).
TerminationCondition operator&&(const TerminationCondition& a, const TerminationCondition& b);

}  // namespace m2r
