// Line plots, bar charts and histograms (SVG).
#include "m2r/report/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "m2r/report/plot_ticks.hpp"
#include "m2r/report/svg_common.hpp"

namespace m2r::report {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* kFont = "DejaVu Sans, Helvetica, Arial, sans-serif";

std::string num(double v) { return formatNumber(v, 2); }

// A resolved axis: range and ticks in data units, mapping to px.
struct ResolvedAxis {
  AxisTicks ticks;
  bool log = false;
  double t(double v) const { return log ? std::log10(v) : v; }  // axis coordinate
  double t0() const { return t(ticks.min); }
  double t1() const { return t(ticks.max); }
  bool usable(double v) const { return std::isfinite(v) && (!log || v > 0); }
};

ResolvedAxis resolveAxis(const PlotAxis& axis, double lo, double hi, const char* which) {
  ResolvedAxis r;
  r.log = axis.log;
  if (axis.min && axis.max && !(*axis.min < *axis.max))
    throw std::invalid_argument(std::string("plot: ") + which + " axis range [" + formatNumber(*axis.min) + ", " +
                                formatNumber(*axis.max) + "] is empty; expected min < max");
  if (axis.log && ((axis.min && *axis.min <= 0) || (axis.max && *axis.max <= 0)))
    throw std::invalid_argument(std::string("plot: ") + which + " log axis needs a positive range, got min " +
                                (axis.min ? formatNumber(*axis.min) : "auto") + ", max " +
                                (axis.max ? formatNumber(*axis.max) : "auto"));
  if (!std::isfinite(lo) || !std::isfinite(hi)) {  // no data
    lo = axis.log ? 1 : 0;
    hi = axis.log ? 10 : 1;
  }
  if (axis.min) lo = *axis.min;
  if (axis.max) hi = *axis.max;
  if (lo > hi) std::swap(lo, hi);
  const bool fixed = axis.min && axis.max;
  if (axis.log) {
    r.ticks = logTicks(lo, hi, !fixed);
  } else {
    r.ticks = linearTicks(lo, hi, 6, !fixed);
  }
  if (axis.min && !fixed) r.ticks.min = *axis.min;
  if (axis.max && !fixed) r.ticks.max = *axis.max;
  // Drop ticks that a one-sided fixed end cut off.
  std::vector<double> v;
  std::vector<std::string> l;
  for (size_t i = 0; i < r.ticks.values.size(); ++i)
    if (r.ticks.values[i] >= r.ticks.min - 1e-12 * std::abs(r.ticks.min) &&
        r.ticks.values[i] <= r.ticks.max + 1e-12 * std::abs(r.ticks.max)) {
      v.push_back(r.ticks.values[i]);
      l.push_back(r.ticks.labels[i]);
    }
  r.ticks.values = v;
  r.ticks.labels = l;
  return r;
}

struct Frame {
  double left, top, w, h;  // plot area, px
  ResolvedAxis x, y;
  double X(double v) const { return left + (x.t(v) - x.t0()) / (x.t1() - x.t0()) * w; }
  double Y(double v) const { return top + h - (y.t(v) - y.t0()) / (y.t1() - y.t0()) * h; }
};

struct LegendItem {
  std::string name, color;
  bool dashed = false;
  bool box = false;  // a filled square (bars) rather than a line
};

// Layout of the margins round the plot area, from the labels that must fit.
struct Layout {
  double left, right, top, bottom;
};

Layout layoutFor(const std::string& title, const std::string& x_label, const std::string& y_label,
                 const ResolvedAxis& y, const std::vector<LegendItem>& legend) {
  Layout L{};
  double tick_w = 0;
  for (const auto& s : y.ticks.labels) tick_w = std::max(tick_w, estimateTextWidth(s, 11));
  L.left = 12 + (y_label.empty() ? 0 : 20) + tick_w + 8;
  L.bottom = 12 + 18 + (x_label.empty() ? 0 : 20);
  L.top = title.empty() ? 14 : 38;
  double legend_w = 0;
  for (const auto& it : legend) legend_w = std::max(legend_w, estimateTextWidth(it.name, 11.5));
  L.right = legend.empty() ? 18 : 18 + 30 + legend_w + 8;
  return L;
}

std::string header(double width, double height, const std::string& title) {
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(width) + "\" height=\"" + num(height) +
                  "\" viewBox=\"0 0 " + num(width) + " " + num(height) + "\" font-family=\"" + kFont + "\">\n";
  s += "<title>" + xmlEscape(title.empty() ? "plot" : title) + "</title>\n";
  s += "<rect class=\"background\" x=\"0\" y=\"0\" width=\"" + num(width) + "\" height=\"" + num(height) +
       "\" fill=\"#ffffff\"/>\n";
  if (!title.empty())
    s += "<text class=\"title\" x=\"" + num(width / 2) + "\" y=\"24\" font-size=\"15\" font-weight=\"bold\" "
         "text-anchor=\"middle\" fill=\"#111\">" + xmlEscape(title) + "</text>\n";
  return s;
}

// Plot-area box, grid, ticks and labels, axis titles.
std::string axes(const Frame& f, const std::string& x_label, const std::string& y_label, bool x_ticks = true) {
  std::string s;
  s += "<rect class=\"plot-area\" x=\"" + num(f.left) + "\" y=\"" + num(f.top) + "\" width=\"" + num(f.w) +
       "\" height=\"" + num(f.h) + "\" fill=\"#ffffff\" stroke=\"none\" data-x-range=\"" +
       formatNumber(f.x.t0(), 12) + " " + formatNumber(f.x.t1(), 12) + "\" data-y-range=\"" +
       formatNumber(f.y.t0(), 12) + " " + formatNumber(f.y.t1(), 12) + "\" data-x-log=\"" + (f.x.log ? "1" : "0") +
       "\" data-y-log=\"" + (f.y.log ? "1" : "0") + "\"/>\n";
  s += "<g class=\"grid\" stroke=\"#e4e4e4\" stroke-width=\"1\">\n";
  for (double v : f.y.ticks.values)
    s += "<line x1=\"" + num(f.left) + "\" x2=\"" + num(f.left + f.w) + "\" y1=\"" + num(f.Y(v)) + "\" y2=\"" +
         num(f.Y(v)) + "\"/>\n";
  if (x_ticks)
    for (double v : f.x.ticks.values)
      s += "<line x1=\"" + num(f.X(v)) + "\" x2=\"" + num(f.X(v)) + "\" y1=\"" + num(f.top) + "\" y2=\"" +
           num(f.top + f.h) + "\"/>\n";
  s += "</g>\n";
  s += "<g class=\"ticks\" font-size=\"11\" fill=\"#333\">\n";
  for (size_t i = 0; i < f.y.ticks.values.size(); ++i) {
    const double y = f.Y(f.y.ticks.values[i]);
    s += "<line x1=\"" + num(f.left - 5) + "\" x2=\"" + num(f.left) + "\" y1=\"" + num(y) + "\" y2=\"" + num(y) +
         "\" stroke=\"#444\"/>\n";
    s += "<text class=\"y-tick\" x=\"" + num(f.left - 8) + "\" y=\"" + num(y + 4) + "\" text-anchor=\"end\">" +
         xmlEscape(f.y.ticks.labels[i]) + "</text>\n";
  }
  if (x_ticks)
    for (size_t i = 0; i < f.x.ticks.values.size(); ++i) {
      const double x = f.X(f.x.ticks.values[i]);
      s += "<line x1=\"" + num(x) + "\" x2=\"" + num(x) + "\" y1=\"" + num(f.top + f.h) + "\" y2=\"" +
           num(f.top + f.h + 5) + "\" stroke=\"#444\"/>\n";
      s += "<text class=\"x-tick\" x=\"" + num(x) + "\" y=\"" + num(f.top + f.h + 18) + "\" text-anchor=\"middle\">" +
           xmlEscape(f.x.ticks.labels[i]) + "</text>\n";
    }
  s += "</g>\n";
  s += "<rect class=\"frame\" x=\"" + num(f.left) + "\" y=\"" + num(f.top) + "\" width=\"" + num(f.w) + "\" height=\"" +
       num(f.h) + "\" fill=\"none\" stroke=\"#444\" stroke-width=\"1\"/>\n";
  if (!x_label.empty())
    s += "<text class=\"x-label\" x=\"" + num(f.left + f.w / 2) + "\" y=\"" + num(f.top + f.h + 40) +
         "\" font-size=\"12.5\" text-anchor=\"middle\" fill=\"#222\">" + xmlEscape(x_label) + "</text>\n";
  if (!y_label.empty()) {
    const double x = 18, y = f.top + f.h / 2;
    s += "<text class=\"y-label\" x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"12.5\" text-anchor=\"middle\" "
         "fill=\"#222\" transform=\"rotate(-90 " + num(x) + " " + num(y) + ")\">" + xmlEscape(y_label) + "</text>\n";
  }
  return s;
}

std::string legendSvg(const Frame& f, const std::vector<LegendItem>& items) {
  if (items.empty()) return "";
  std::string s = "<g class=\"legend\" font-size=\"11.5\" fill=\"#222\">\n";
  const double x = f.left + f.w + 16;
  double y = f.top + 8;
  for (const LegendItem& it : items) {
    if (it.box) {
      s += "<rect x=\"" + num(x) + "\" y=\"" + num(y - 5) + "\" width=\"20\" height=\"10\" fill=\"" + it.color + "\"/>\n";
    } else {
      s += "<line x1=\"" + num(x) + "\" x2=\"" + num(x + 22) + "\" y1=\"" + num(y) + "\" y2=\"" + num(y) + "\" stroke=\"" +
           it.color + "\" stroke-width=\"2.2\"" + (it.dashed ? " stroke-dasharray=\"6 3\"" : "") + "/>\n";
    }
    s += "<text x=\"" + num(x + 30) + "\" y=\"" + num(y + 4) + "\">" + xmlEscape(it.name) + "</text>\n";
    y += 18;
  }
  s += "</g>\n";
  return s;
}

// Liang-Barsky: clip segment p0-p1 (px) to the box; false if nothing is left.
bool clipSegment(double& x0, double& y0, double& x1, double& y1, double xmin, double ymin, double xmax, double ymax) {
  double t0 = 0, t1 = 1;
  const double dx = x1 - x0, dy = y1 - y0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {x0 - xmin, xmax - x0, y0 - ymin, ymax - y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const double r = q[i] / p[i];
    if (p[i] < 0) t0 = std::max(t0, r);
    else t1 = std::min(t1, r);
    if (t0 > t1) return false;
  }
  const double ax = x0 + t0 * dx, ay = y0 + t0 * dy, bx = x0 + t1 * dx, by = y0 + t1 * dy;
  x0 = ax, y0 = ay, x1 = bx, y1 = by;
  return true;
}

std::string colorOf(const std::string& c, size_t i) { return c.empty() ? paletteColor(static_cast<int>(i)).hex() : c; }

void dataRange(const std::vector<double>& v, bool log, double& lo, double& hi) {
  for (double d : v)
    if (std::isfinite(d) && (!log || d > 0)) lo = std::min(lo, d), hi = std::max(hi, d);
}

}  // namespace

std::string drawLinePlot(const LinePlot& plot) {
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (const PlotSeries& s : plot.series) {
    if (s.x.size() != s.y.size())
      throw std::invalid_argument("drawLinePlot: series '" + s.name + "' has " + std::to_string(s.x.size()) +
                                  " x values and " + std::to_string(s.y.size()) + " y values; expected equal counts");
    // The y range only counts points whose x is on the x axis.
    for (size_t i = 0; i < s.x.size(); ++i) {
      const double x = s.x[i], y = s.y[i];
      if (!std::isfinite(x) || !std::isfinite(y) || (plot.x.log && x <= 0) || (plot.y.log && y <= 0)) continue;
      xlo = std::min(xlo, x), xhi = std::max(xhi, x);
      if ((plot.x.min && x < *plot.x.min) || (plot.x.max && x > *plot.x.max)) continue;
      ylo = std::min(ylo, y), yhi = std::max(yhi, y);
    }
  }
  for (const ReferenceLine& r : plot.y_references)
    if (std::isfinite(r.value) && (!plot.y.log || r.value > 0)) ylo = std::min(ylo, r.value), yhi = std::max(yhi, r.value);
  const ResolvedAxis xa = resolveAxis(plot.x, xlo, xhi, "x");
  const ResolvedAxis ya = resolveAxis(plot.y, ylo, yhi, "y");
  std::vector<LegendItem> legend;
  for (size_t i = 0; i < plot.series.size(); ++i)
    if (!plot.series[i].name.empty()) legend.push_back({plot.series[i].name, colorOf(plot.series[i].color, i), plot.series[i].dashed});
  const Layout L = layoutFor(plot.title, plot.x.label, plot.y.label, ya, legend);
  Frame f{L.left, L.top, std::max(40.0, plot.width - L.left - L.right), std::max(40.0, plot.height - L.top - L.bottom), xa, ya};
  if (plot.equal_aspect && !plot.x.log && !plot.y.log && !plot.x.min && !plot.x.max && !plot.y.min && !plot.y.max) {
    // Same data units per px on both axes: widen the range that is short for its side, then re-tick it.
    const double ux = (f.x.ticks.max - f.x.ticks.min) / f.w, uy = (f.y.ticks.max - f.y.ticks.min) / f.h;
    auto widen = [](ResolvedAxis& a, double span) {
      const double mid = (a.ticks.min + a.ticks.max) / 2;
      a.ticks = linearTicks(mid - span / 2, mid + span / 2, 6, false);
    };
    if (ux > uy) widen(f.y, ux * f.h);
    else widen(f.x, uy * f.w);
  }

  std::string s = header(plot.width, plot.height, plot.title);
  s += axes(f, plot.x.label, plot.y.label);
  for (const ReferenceLine& r : plot.y_references) {
    if (!ya.usable(r.value) || r.value < ya.ticks.min || r.value > ya.ticks.max) continue;
    const double y = f.Y(r.value);
    s += "<line class=\"reference\" x1=\"" + num(f.left) + "\" x2=\"" + num(f.left + f.w) + "\" y1=\"" + num(y) +
         "\" y2=\"" + num(y) + "\" stroke=\"" + r.color + "\" stroke-width=\"1.3\" stroke-dasharray=\"7 4\"/>\n";
    if (!r.label.empty())
      s += "<text x=\"" + num(f.left + f.w - 6) + "\" y=\"" + num(y - 5) + "\" font-size=\"11\" text-anchor=\"end\" "
           "fill=\"" + r.color + "\">" + xmlEscape(r.label) + "</text>\n";
  }
  const double bx0 = f.left, by0 = f.top, bx1 = f.left + f.w, by1 = f.top + f.h;
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const PlotSeries& ser = plot.series[i];
    const std::string color = colorOf(ser.color, i);
    const std::string style = "class=\"series\" data-series=\"" + xmlEscape(ser.name) + "\" fill=\"none\" stroke=\"" +
                              color + "\" stroke-width=\"1.8\" stroke-linejoin=\"round\"" +
                              (ser.dashed ? " stroke-dasharray=\"7 4\"" : "");
    // Runs of consecutive usable points, each clipped segment by segment to the plot area.
    std::string pts;
    double lx = kNaN, ly = kNaN;  // end of the current run, px
    auto flush = [&] {
      if (pts.find(' ') != std::string::npos) s += "<polyline points=\"" + pts + "\" " + style + "/>\n";
      pts.clear();
    };
    bool prev_ok = false;
    double px = 0, py = 0;
    for (size_t k = 0; k < ser.x.size(); ++k) {
      const bool ok = xa.usable(ser.x[k]) && ya.usable(ser.y[k]);
      if (!ok) {
        flush();
        prev_ok = false;
        continue;
      }
      const double cx = f.X(ser.x[k]), cy = f.Y(ser.y[k]);
      if (prev_ok) {
        double x0 = px, y0 = py, x1 = cx, y1 = cy;
        if (clipSegment(x0, y0, x1, y1, bx0, by0, bx1, by1)) {
          if (pts.empty() || std::abs(x0 - lx) > 1e-9 || std::abs(y0 - ly) > 1e-9) {
            flush();
            pts = num(x0) + "," + num(y0);
          }
          pts += " " + num(x1) + "," + num(y1);
          lx = x1, ly = y1;
        } else {
          flush();
        }
      }
      px = cx, py = cy;
      prev_ok = true;
    }
    flush();
    if (ser.markers) {
      s += "<g class=\"markers\" fill=\"" + color + "\">\n";
      for (size_t k = 0; k < ser.x.size(); ++k) {
        if (!xa.usable(ser.x[k]) || !ya.usable(ser.y[k])) continue;
        const double cx = f.X(ser.x[k]), cy = f.Y(ser.y[k]);
        if (cx < bx0 - 1e-9 || cx > bx1 + 1e-9 || cy < by0 - 1e-9 || cy > by1 + 1e-9) continue;
        s += "<circle cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"3\"/>\n";
      }
      s += "</g>\n";
    }
  }
  s += legendSvg(f, legend);
  s += "</svg>\n";
  return s;
}

std::string drawBarChart(const BarChart& chart) {
  const size_t nc = chart.categories.size();
  for (const BarSeries& b : chart.series)
    if (b.values.size() != nc)
      throw std::invalid_argument("drawBarChart: series '" + b.name + "' has " + std::to_string(b.values.size()) +
                                  " values for " + std::to_string(nc) + " categories; expected one per category");
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const BarSeries& b : chart.series) dataRange(b.values, chart.y.log, lo, hi);
  if (!chart.y.log && std::isfinite(lo)) lo = std::min(lo, 0.0), hi = std::max(hi, 0.0);
  const ResolvedAxis ya = resolveAxis(chart.y, lo, hi, "y");
  ResolvedAxis xa;  // categories: axis coordinate = slot index
  xa.ticks.min = 0;
  xa.ticks.max = std::max<double>(1, static_cast<double>(nc));
  std::vector<LegendItem> legend;
  if (chart.series.size() > 1 || (chart.series.size() == 1 && !chart.series[0].name.empty()))
    for (size_t i = 0; i < chart.series.size(); ++i)
      legend.push_back({chart.series[i].name, colorOf(chart.series[i].color, i), false, true});
  const Layout L = layoutFor(chart.title, chart.x_label, chart.y.label, ya, legend);
  Frame f{L.left, L.top, std::max(40.0, chart.width - L.left - L.right), std::max(40.0, chart.height - L.top - L.bottom), xa, ya};
  std::string s = header(chart.width, chart.height, chart.title);
  s += axes(f, chart.x_label, chart.y.label, false);
  const double slot = f.w / std::max<double>(1, static_cast<double>(nc));
  const size_t ns = std::max<size_t>(1, chart.series.size());
  const double bar_w = slot * 0.8 / static_cast<double>(ns);
  const double base = ya.log ? ya.ticks.min : std::clamp(0.0, ya.ticks.min, ya.ticks.max);
  // Category labels, thinned so that they do not overlap.
  double widest = 0;
  for (const auto& c : chart.categories) widest = std::max(widest, estimateTextWidth(c, 11));
  const size_t every = std::max<size_t>(1, static_cast<size_t>(std::ceil((widest + 6) / std::max(slot, 1.0))));
  s += "<g class=\"ticks\" font-size=\"11\" fill=\"#333\">\n";
  for (size_t c = 0; c < nc; c += every)
    s += "<text class=\"x-tick\" x=\"" + num(f.left + (c + 0.5) * slot) + "\" y=\"" + num(f.top + f.h + 18) +
         "\" text-anchor=\"middle\">" + xmlEscape(chart.categories[c]) + "</text>\n";
  s += "</g>\n";
  for (size_t i = 0; i < chart.series.size(); ++i) {
    const std::string color = colorOf(chart.series[i].color, i);
    s += "<g class=\"bars\" data-series=\"" + xmlEscape(chart.series[i].name) + "\" fill=\"" + color + "\">\n";
    for (size_t c = 0; c < nc; ++c) {
      const double v = chart.series[i].values[c];
      if (!ya.usable(v)) continue;
      const double vc = std::clamp(v, ya.ticks.min, ya.ticks.max);
      const double y0 = f.Y(base), y1 = f.Y(vc);
      const double x = f.left + c * slot + slot * 0.1 + static_cast<double>(i) * bar_w;
      s += "<rect class=\"bar\" x=\"" + num(x) + "\" y=\"" + num(std::min(y0, y1)) + "\" width=\"" + num(bar_w) +
           "\" height=\"" + num(std::abs(y1 - y0)) + "\" data-value=\"" + formatNumber(v, 12) + "\"/>\n";
      if (chart.value_labels)
        s += "<text x=\"" + num(x + bar_w / 2) + "\" y=\"" + num(std::min(y0, y1) - 4) +
             "\" font-size=\"10\" text-anchor=\"middle\" fill=\"#333\">" + xmlEscape(formatNumber(v, 3)) + "</text>\n";
    }
    s += "</g>\n";
  }
  s += legendSvg(f, legend);
  s += "</svg>\n";
  return s;
}

HistogramBins histogramBins(const std::vector<double>& values, int bins, std::optional<double> min,
                            std::optional<double> max) {
  HistogramBins h;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  bool all_integer = true;
  size_t n = 0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    if ((min && v < *min) || (max && v > *max)) continue;
    lo = std::min(lo, v), hi = std::max(hi, v);
    all_integer = all_integer && v == std::round(v);
    ++n;
  }
  if (min) lo = *min;
  if (max) hi = *max;
  if (n == 0 && !(min && max)) {
    lo = 0;
    hi = 1;
  }
  if (bins < 0) throw std::invalid_argument("histogramBins: expected bins >= 0, got " + std::to_string(bins));
  if (bins == 0 && all_integer && n > 0 && hi - lo <= 60) {
    h.integer = true;
    const long a = std::lround(std::ceil(lo)), b = std::lround(std::floor(hi));
    for (long k = a; k <= b + 1; ++k) h.edges.push_back(static_cast<double>(k) - 0.5);
  } else {
    if (bins == 0) bins = std::max(1, static_cast<int>(std::ceil(std::log2(std::max<size_t>(n, 1)) + 1)));
    if (hi <= lo) hi = lo + 1;
    for (int i = 0; i <= bins; ++i) h.edges.push_back(lo + (hi - lo) * i / bins);
    h.edges.back() = hi;  // exactly, so that the largest value is counted
  }
  h.counts.assign(h.edges.size() - 1, 0);
  for (double v : values) {
    if (!std::isfinite(v) || v < h.edges.front() || v > h.edges.back()) continue;
    size_t k = static_cast<size_t>(std::upper_bound(h.edges.begin(), h.edges.end(), v) - h.edges.begin());
    k = k == 0 ? 0 : k - 1;
    if (k >= h.counts.size()) k = h.counts.size() - 1;  // the right edge belongs to the last bin
    ++h.counts[k];
  }
  return h;
}

std::string drawHistogram(const Histogram& hist) {
  const HistogramBins bins = histogramBins(hist.values, hist.bins, hist.x.min, hist.x.max);
  int top = 0;
  for (int c : bins.counts) top = std::max(top, c);
  PlotAxis yaxis{hist.y_label, 0.0, std::nullopt, false};
  const ResolvedAxis ya = resolveAxis(yaxis, 0, std::max(1, top), "y");
  PlotAxis xaxis = hist.x;
  xaxis.log = false;
  xaxis.min = bins.edges.front();
  xaxis.max = bins.edges.back();
  ResolvedAxis xa = resolveAxis(xaxis, bins.edges.front(), bins.edges.back(), "x");
  if (bins.integer) {  // ticks on the integers
    const double span = bins.edges.back() - bins.edges.front();
    const double step = std::max(1.0, niceNumber(span / 8, true));
    xa.ticks.values.clear();
    xa.ticks.labels.clear();
    for (double v = std::ceil((bins.edges.front() + 0.5) / step) * step; v <= bins.edges.back(); v += step) {
      xa.ticks.values.push_back(v);
      xa.ticks.labels.push_back(formatNumber(v, 0));
    }
  }
  const Layout L = layoutFor(hist.title, hist.x.label, hist.y_label, ya, {});
  Frame f{L.left, L.top, std::max(40.0, hist.width - L.left - L.right), std::max(40.0, hist.height - L.top - L.bottom), xa, ya};
  std::string s = header(hist.width, hist.height, hist.title);
  s += axes(f, hist.x.label, hist.y_label);
  s += "<g class=\"bars\" fill=\"" + hist.color + "\" stroke=\"#ffffff\" stroke-width=\"0.8\">\n";
  for (size_t i = 0; i < bins.counts.size(); ++i) {
    if (bins.counts[i] == 0) continue;
    const double x0 = f.X(bins.edges[i]), x1 = f.X(bins.edges[i + 1]);
    const double y0 = f.Y(0), y1 = f.Y(std::min<double>(bins.counts[i], ya.ticks.max));
    s += "<rect class=\"bar\" x=\"" + num(x0) + "\" y=\"" + num(y1) + "\" width=\"" + num(x1 - x0) + "\" height=\"" +
         num(y0 - y1) + "\" data-count=\"" + std::to_string(bins.counts[i]) + "\"/>\n";
  }
  s += "</g>\n</svg>\n";
  return s;
}

}  // namespace m2r::report
