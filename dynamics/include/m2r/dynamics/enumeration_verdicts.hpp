#pragma once
// The automatic model's verdicts for the enumeration's feasible level (topology/enumeration.hpp,
// docs/enumeration.md §5): the functions an EnumerationRequest calls to judge one configuration in each
// load case. topology enumerates and asks; this layer answers with the automatic model (static holding
// torques) and the floor contact statics. `m2r enumerate` and the Python module both set their requests
// up here.
#include "m2r/dynamics/trajectory.hpp"
#include "m2r/topology/enumeration.hpp"

namespace m2r::dynamics {

/// The standard motion of the Motion load case (docs/enumeration.md §5.3): the paper's sinusoid family
/// q_i = (π/2) A sin(B π t) with A = 0.02 and B = 0.25 1/s on every one of `joints` joints, over one period
/// (8 s) sampled every 0.5 s (17 instants).
JointTrajectory standardMotion(int joints);

/// Sets `req` up for its feasible level in `load_case` (nothing to do below that level): the gravity
/// (kStandardGravity), the load case, and the verdict function: the static holding torques at zero angles
/// (Cantilever), contact statics at zero angles (Floor) or along standardMotion() (Motion), one model per
/// call and one contact-statics workspace per search and model size. `exact`: every configuration's exact
/// load ratio, not only whether it is within the rating (Floor and Motion; the required-torque records and
/// the margins need it, a count does not).
void useLoadCase(EnumerationRequest& req, LoadCase load_case, bool exact);

}  // namespace m2r::dynamics
