#include "m2r/topology/termination.hpp"

namespace m2r {

const char* statusName(RunStatus status) {
  switch (status) {
    case RunStatus::Complete: return "complete";
    case RunStatus::Stopped: return "stopped";
    case RunStatus::Failed: return "failed";
  }
  return "?";
}

TerminationCondition::TerminationCondition() : state_(std::make_shared<State>()) {}

TerminationCondition::TerminationCondition(Fn fn) : state_(std::make_shared<State>()) { state_->fn = std::move(fn); }

TerminationCondition TerminationCondition::always() {
  TerminationCondition c;
  c.terminate();
  return c;
}

TerminationCondition TerminationCondition::whenSet(const std::atomic<bool>& flag) {
  const std::atomic<bool>* f = &flag;
  return TerminationCondition([f] { return f->load(std::memory_order_relaxed); });
}

TerminationCondition TerminationCondition::after(std::chrono::steady_clock::duration duration) {
  return at(std::chrono::steady_clock::now() + duration);
}

TerminationCondition TerminationCondition::at(std::chrono::steady_clock::time_point deadline) {
  return TerminationCondition([deadline] { return std::chrono::steady_clock::now() >= deadline; });
}

TerminationCondition operator||(const TerminationCondition& a, const TerminationCondition& b) {
  return TerminationCondition([a, b] { return a.eval() || b.eval(); });
}

TerminationCondition operator&&(const TerminationCondition& a, const TerminationCondition& b) {
  return TerminationCondition([a, b] { return a.eval() && b.eval(); });
}

}  // namespace m2r
