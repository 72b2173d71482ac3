#pragma once
// Axis ranges and tick marks for plots: "nice" steps of 1, 2, 2.5 or 5 times a power of ten (Heckbert,
// Graphics Gems 1990), and decades for logarithmic axes.
#include <string>
#include <vector>

namespace m2r::report {

struct AxisTicks {
  double min = 0, max = 1;      ///< the axis range (data units), min < max
  std::vector<double> values;   ///< tick positions inside [min, max], increasing
  std::vector<std::string> labels;  ///< one per value
};

/// Ticks for data in [lo, hi] on a linear axis, about `target` of them. With `expand` the range grows to
/// the enclosing ticks; otherwise it is [lo, hi] exactly. A degenerate range (lo == hi) is widened round
/// the value. Non-finite bounds throw std::invalid_argument.
AxisTicks linearTicks(double lo, double hi, int target = 6, bool expand = true);

/// Ticks for data in [lo, hi] (lo > 0) on a log10 axis: one per decade (with 2 and 5 in between when the
/// range spans fewer than three decades). With `expand` the range grows to whole decades.
AxisTicks logTicks(double lo, double hi, bool expand = true);

/// The "nice" number near x (> 0): 1, 2, 2.5, 5 or 10 times a power of ten; rounded or the next above.
double niceNumber(double x, bool round);

}  // namespace m2r::report
