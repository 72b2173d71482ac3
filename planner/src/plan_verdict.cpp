#include "m2r/planner/sequence.hpp"

namespace m2r::planner {

const char* toString(PlanVerdict verdict) {
  switch (verdict) {
    case PlanVerdict::Planned: return "planned";
    case PlanVerdict::GoalInfeasible: return "goal infeasible";
    case PlanVerdict::Unreachable: return "unreachable";
    case PlanVerdict::NoPlanInTime: return "no plan in time";
    case PlanVerdict::Mismatch: return "mismatch";
  }
  return "?";
}

}  // namespace m2r::planner
