#pragma once
// Line plots, bar charts and histograms as SVG documents (std::string): trajectories, torque curves,
// growth curves, distributions. Axes carry ticks, labels with units (write them into the label: "t [s]"),
// a title and a legend. The plot area is the <rect class="plot-area"> of the output, whose
// data-x-range / data-y-range attributes give the data range it spans (log axes: log10 of it).
#include <optional>
#include <string>
#include <vector>

namespace m2r::report {

struct PlotAxis {
  std::string label;           ///< with its unit, e.g. "torque [N·m]"
  std::optional<double> min;   ///< fixed lower end (data units); unset: from the data, rounded to a tick
  std::optional<double> max;   ///< fixed upper end
  bool log = false;            ///< log10 axis; values <= 0 are left out
};

struct PlotSeries {
  std::string name;            ///< legend entry ("" = not in the legend)
  std::vector<double> x, y;    ///< same length; a non-finite value breaks the line there
  std::string color;           ///< "#rrggbb"; "" = paletteColor(series index)
  bool dashed = false;
  bool markers = false;        ///< a dot at every point
};

/// A horizontal line across the plot (a motor rating, a limit).
struct ReferenceLine {
  double value = 0;            ///< y, data units
  std::string label;
  std::string color = "#888888";
};

struct LinePlot {
  std::string title;
  PlotAxis x, y;
  std::vector<PlotSeries> series;
  std::vector<ReferenceLine> y_references;
  /// One data unit is as long on x as on y (paths in space, e.g. a COM's y-z track in m): the shorter
  /// range is widened about its middle. Only for linear axes without fixed ranges.
  bool equal_aspect = false;
  double width = 640, height = 380;  ///< px, the whole picture
};

/// Draws the series as polylines clipped to the plot area. Throws std::invalid_argument when a series'
/// x and y differ in length or a fixed axis range is empty or (for log axes) not positive.
std::string drawLinePlot(const LinePlot& plot);

struct BarSeries {
  std::string name;
  std::vector<double> values;  ///< one per category; non-finite = no bar
  std::string color;           ///< "" = paletteColor(series index)
};

/// Grouped bars, one group per category.
struct BarChart {
  std::string title;
  std::string x_label;
  PlotAxis y;                  ///< the bars start at 0 (log: at the axis minimum)
  std::vector<std::string> categories;
  std::vector<BarSeries> series;
  bool value_labels = false;   ///< print each bar's value above it
  double width = 640, height = 380;
};
std::string drawBarChart(const BarChart& chart);

/// Bin edges and counts of a histogram.
struct HistogramBins {
  std::vector<double> edges;   ///< bins + 1 increasing edges
  std::vector<int> counts;     ///< values in [edges[i], edges[i+1]) (the last bin includes its right edge)
  bool integer = false;        ///< one bin per integer value, edges at k - 1/2
};

/// Bins finite `values`: `bins` > 0 equal bins over [min, max] (or the given range); bins == 0: one bin per
/// integer when every value is an integer and they span at most 60, else Sturges' rule. Values outside a
/// given range are not counted.
HistogramBins histogramBins(const std::vector<double>& values, int bins = 0, std::optional<double> min = {},
                            std::optional<double> max = {});

struct Histogram {
  std::string title;
  PlotAxis x;                  ///< label; min/max fix the binned range; log is ignored
  std::string y_label = "count";
  std::vector<double> values;
  int bins = 0;                ///< see histogramBins
  std::string color = "#1f77b4";
  double width = 640, height = 380;
};
std::string drawHistogram(const Histogram& histogram);

}  // namespace m2r::report
