#include "m2r/report/plot_ticks.hpp"

#include <cmath>
#include <stdexcept>

#include "m2r/report/svg_common.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::report {

double niceNumber(double x, bool round) {
  const double e = std::floor(std::log10(x));
  const double f = x / std::pow(10.0, e);
  double nf;
  if (round) nf = f < 1.5 ? 1 : (f < 2.25 ? 2 : (f < 3.5 ? 2.5 : (f < 7.5 ? 5 : 10)));
  else nf = f <= 1 ? 1 : (f <= 2 ? 2 : (f <= 2.5 ? 2.5 : (f <= 5 ? 5 : 10)));
  return nf * std::pow(10.0, e);
}

namespace {

std::string tickLabel(double v, double step) {
  if (v == 0) return "0";
  const double a = std::abs(v);
  const int step_exp = static_cast<int>(std::floor(std::log10(step) + 1e-9));
  const double mantissa = step / std::pow(10.0, step_exp);
  const int extra = std::abs(mantissa - std::round(mantissa)) > 1e-6 ? 1 : 0;  // steps of 2.5
  if (a >= 1e6 || a < 1e-4) {
    // Scientific, with as many digits as the step resolves.
    const int digits = std::max(0, static_cast<int>(std::floor(std::log10(a) + 1e-9)) - step_exp + extra);
    return formatScientific(v, std::min(digits, 15));
  }
  const int decimals = std::max(0, -step_exp + extra);
  return formatNumber(v, decimals);
}

}  // namespace

AxisTicks linearTicks(double lo, double hi, int target, bool expand) {
  if (!std::isfinite(lo) || !std::isfinite(hi))
    throw std::invalid_argument("linearTicks: expected finite bounds, got [" + formatNumber(lo) + ", " +
                                formatNumber(hi) + "]");
  if (lo > hi) std::swap(lo, hi);
  if (hi - lo <= 1e-12 * std::max(1.0, std::abs(lo))) {
    const double w = lo == 0 ? 1.0 : 0.1 * std::abs(lo);
    lo -= w;
    hi += w;
  }
  target = std::max(2, target);
  const double step = niceNumber(niceNumber(hi - lo, false) / (target - 1), true);
  AxisTicks t;
  if (expand) {
    t.min = std::floor(lo / step + 1e-9) * step;
    t.max = std::ceil(hi / step - 1e-9) * step;
  } else {
    t.min = lo;
    t.max = hi;
  }
  const double first = std::ceil(t.min / step - 1e-9) * step;
  for (int k = 0;; ++k) {
    double v = first + k * step;
    if (v > t.max + 1e-9 * step) break;
    if (std::abs(v) < 1e-12 * step) v = 0;
    t.values.push_back(v);
    t.labels.push_back(tickLabel(v, step));
  }
  return t;
}

AxisTicks logTicks(double lo, double hi, bool expand) {
  if (!(lo > 0) || !std::isfinite(lo) || !std::isfinite(hi))
    throw std::invalid_argument("logTicks: expected finite bounds with lo > 0, got [" + formatNumber(lo) + ", " +
                                formatNumber(hi) + "]");
  if (lo > hi) std::swap(lo, hi);
  double e0 = std::log10(lo), e1 = std::log10(hi);
  if (expand) {
    e0 = std::floor(e0 + 1e-9);
    e1 = std::ceil(e1 - 1e-9);
  }
  if (e1 - e0 < 1e-9) {
    e0 = std::floor(e0) - (expand ? 0 : 0.5);
    e1 = e0 + 1;
  }
  AxisTicks t;
  t.min = std::pow(10.0, e0);
  t.max = std::pow(10.0, e1);
  const bool fine = e1 - e0 < 3;
  for (int e = static_cast<int>(std::floor(e0)); e <= static_cast<int>(std::ceil(e1)); ++e) {
    for (double m : {1.0, 2.0, 5.0}) {
      if (m != 1.0 && !fine) continue;
      const double v = m * std::pow(10.0, e);
      if (v < t.min * (1 - 1e-9) || v > t.max * (1 + 1e-9)) continue;
      t.values.push_back(v);
      t.labels.push_back(v >= 1e6 || v < 1e-3 ? formatScientific(v, 0) : formatNumber(v, 3));
    }
  }
  return t;
}

}  // namespace m2r::report
