// Tests of the plots (apps/report: plot_ticks, svg_plot).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Geometry>

#include "m2r/report/plot_ticks.hpp"
#include "m2r/report/svg_plot.hpp"
#include "report_test_xml.hpp"

namespace m2r::report {
namespace {

using test::parsePoints;
using test::parseXml;
using test::XmlNode;

struct Area {
  double x, y, w, h;     // px
  double x0, x1, y0, y1;  // data range (log10 of it on log axes)
};

Area plotArea(const XmlNode& root) {
  const auto rects = root.withClass("rect", "plot-area");
  EXPECT_EQ(rects.size(), 1u);
  const XmlNode& r = *rects.at(0);
  Area a{std::stod(r.attr("x")), std::stod(r.attr("y")), std::stod(r.attr("width")), std::stod(r.attr("height")), 0, 0, 0, 0};
  std::istringstream xr(r.attr("data-x-range")), yr(r.attr("data-y-range"));
  xr >> a.x0 >> a.x1;
  yr >> a.y0 >> a.y1;
  return a;
}

std::vector<Eigen::Vector2d> seriesPoints(const XmlNode& root) {
  std::vector<Eigen::Vector2d> pts;
  for (const XmlNode* p : root.withClass("polyline", "series"))
    for (const auto& q : parsePoints(p->attr("points"))) pts.push_back(q);
  return pts;
}

TEST(SvgPlot, DataExtremesMapToTheAxesBoxWithFixedRanges) {
  LinePlot plot;
  plot.title = "torque";
  plot.x = {"t [s]", 0.0, 10.0, false};
  plot.y = {"tau [N·m]", -1.5, 1.5, false};
  PlotSeries s{"m1", {}, {}, "", false, false};
  for (int i = 0; i <= 1000; ++i) {
    const double t = 0.01 * i;
    s.x.push_back(t);
    s.y.push_back(1.5 * std::sin(0.5 * M_PI * t));  // reaches +1.5 at t = 1 and -1.5 at t = 3
  }
  plot.series = {s};
  const auto root = parseXml(drawLinePlot(plot));
  const Area a = plotArea(*root);
  EXPECT_DOUBLE_EQ(a.x0, 0);
  EXPECT_DOUBLE_EQ(a.x1, 10);
  EXPECT_DOUBLE_EQ(a.y0, -1.5);
  EXPECT_DOUBLE_EQ(a.y1, 1.5);
  const auto pts = seriesPoints(*root);
  ASSERT_EQ(pts.size(), 1001u);
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (const auto& p : pts) xmin = std::min(xmin, p.x()), xmax = std::max(xmax, p.x()), ymin = std::min(ymin, p.y()), ymax = std::max(ymax, p.y());
  const double tol = 0.006;  // coordinates are written with 2 decimals
  EXPECT_NEAR(xmin, a.x, tol);
  EXPECT_NEAR(xmax, a.x + a.w, tol);
  EXPECT_NEAR(ymin, a.y, tol);            // the maximum of the data is at the top
  EXPECT_NEAR(ymax, a.y + a.h, tol);      // the minimum at the bottom
  EXPECT_NEAR(pts[100].y(), a.y, tol);    // t = 1: tau = +1.5
  EXPECT_NEAR(pts[300].y(), a.y + a.h, tol);
  EXPECT_NEAR(pts[500].x(), a.x + a.w / 2, tol);
}

TEST(SvgPlot, AutoRangeHoldsTheDataAndTicksFollowTheSameMap) {
  const unsigned seed = 4242;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 25; ++trial) {
    const double scale = std::pow(10.0, 6 * u(rng)), offset = 3 * scale * u(rng);
    LinePlot plot;
    plot.x.label = "x";
    plot.y.label = "y";
    for (int k = 0; k < 3; ++k) {
      PlotSeries s;
      s.name = "s" + std::to_string(k);
      for (int i = 0; i < 50; ++i) {
        s.x.push_back(i * scale);
        s.y.push_back(offset + scale * u(rng));
      }
      plot.series.push_back(s);
    }
    SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
    const auto root = parseXml(drawLinePlot(plot));
    const Area a = plotArea(*root);
    double ylo = 1e300, yhi = -1e300;
    for (const auto& s : plot.series)
      for (double v : s.y) ylo = std::min(ylo, v), yhi = std::max(yhi, v);
    EXPECT_LE(a.y0, ylo);
    EXPECT_GE(a.y1, yhi);
    EXPECT_LT(a.y1 - a.y0, 3 * (yhi - ylo));  // rounded out to ticks, not blown up
    const auto pts = seriesPoints(*root);
    EXPECT_EQ(pts.size(), 150u);
    for (const auto& p : pts) {
      EXPECT_GE(p.x(), a.x - 0.006);
      EXPECT_LE(p.x(), a.x + a.w + 0.006);
      EXPECT_GE(p.y(), a.y - 0.006);
      EXPECT_LE(p.y(), a.y + a.h + 0.006);
    }
    // Each y tick label sits where its value maps (text baseline 4 px below the tick).
    const auto ticks = root->withClass("text", "y-tick");
    EXPECT_GE(ticks.size(), 3u);
    EXPECT_LE(ticks.size(), 12u);
    for (const XmlNode* t : ticks) {
      const double v = std::stod(t->text);
      const double y = a.y + a.h - (v - a.y0) / (a.y1 - a.y0) * a.h + 4;
      EXPECT_NEAR(std::stod(t->attr("y")), y, 0.02 + 0.01 * a.h * std::abs(v) * 1e-3 / (a.y1 - a.y0))
          << "tick '" << t->text << "'";
    }
    EXPECT_EQ(root->all("g").size() > 0, true);
    const auto legend = root->withClass("g", "legend");
    ASSERT_EQ(legend.size(), 1u);
    EXPECT_EQ(legend[0]->all("text").size(), 3u);
  }
}

TEST(SvgPlot, LinesAreClippedToTheAxesAndBrokenAtNaN) {
  LinePlot plot;
  plot.x = {"x", 0.0, 1.0, false};
  plot.y = {"y", 0.0, 1.0, false};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  plot.series = {{"", {-1, 0.5, 2, 3, 4}, {0.5, 0.5, 0.5, nan, 0.7}, "", false, false},
                 {"", {0, 0.2, 0.4, 0.6}, {0.1, 0.2, nan, 0.3}, "", true, false}};
  const auto root = parseXml(drawLinePlot(plot));
  const Area a = plotArea(*root);
  const auto lines = root->withClass("polyline", "series");
  ASSERT_EQ(lines.size(), 2u);  // series 1: one clipped run (the point after NaN is off the axes); series 2: 0.0-0.2
  const auto p0 = parsePoints(lines[0]->attr("points"));
  ASSERT_EQ(p0.size(), 3u);
  EXPECT_NEAR(p0.front().x(), a.x, 0.006);       // clipped where x = -1..0.5 enters at x = 0
  EXPECT_NEAR(p0.back().x(), a.x + a.w, 0.006);  // and leaves at x = 1
  for (const auto& p : p0) EXPECT_NEAR(p.y(), a.y + a.h / 2, 0.006);
  EXPECT_EQ(parsePoints(lines[1]->attr("points")).size(), 2u);
  EXPECT_EQ(lines[1]->attr("stroke-dasharray"), "7 4");
}

TEST(SvgPlot, LogAxisPutsDecadesEvenly) {
  LinePlot plot;
  plot.x = {"n", std::nullopt, std::nullopt, false};
  plot.y = {"count", std::nullopt, std::nullopt, true};
  plot.series = {{"growth", {1, 2, 3, 4, 5, 6, 7}, {1, 10, 100, 1000, 1e4, 1e5, 1e6}, "", false, true}};
  const auto root = parseXml(drawLinePlot(plot));
  const Area a = plotArea(*root);
  EXPECT_DOUBLE_EQ(a.y0, 0);
  EXPECT_DOUBLE_EQ(a.y1, 6);
  const auto pts = seriesPoints(*root);
  ASSERT_EQ(pts.size(), 7u);
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(pts[static_cast<size_t>(k)].y(), a.y + a.h - k / 6.0 * a.h, 0.006);
  EXPECT_EQ(root->all("circle").size(), 7u);
  EXPECT_EQ(root->withClass("text", "y-tick").size(), 7u);
  LinePlot bad = plot;
  bad.y.min = -1;
  EXPECT_THROW(drawLinePlot(bad), std::invalid_argument);
  bad = plot;
  bad.series[0].x.pop_back();
  EXPECT_THROW(drawLinePlot(bad), std::invalid_argument);
}

TEST(SvgPlot, EqualAspectKeepsLengthsEqualOnBothAxes) {
  // A circle of radius 0.1 m drawn with equal aspect: its px width equals its px height.
  LinePlot plot;
  plot.x.label = "y [m]";
  plot.y.label = "z [m]";
  plot.equal_aspect = true;
  PlotSeries s;
  for (int i = 0; i <= 360; ++i) {
    s.x.push_back(0.3 + 0.1 * std::cos(i * M_PI / 180));
    s.y.push_back(0.1 + 0.1 * std::sin(i * M_PI / 180));
  }
  plot.series = {s};
  const auto root = parseXml(drawLinePlot(plot));
  const Area a = plotArea(*root);
  EXPECT_NEAR((a.x1 - a.x0) / a.w, (a.y1 - a.y0) / a.h, 1e-9);
  Eigen::AlignedBox2d box;
  for (const auto& p : seriesPoints(*root)) box.extend(p);
  EXPECT_NEAR(box.sizes().x(), box.sizes().y(), 0.05);
  EXPECT_GT(box.sizes().y(), 0.5 * a.h);  // and it is not drawn tiny
}

TEST(PlotTicks, NiceStepsInsideTheRange) {
  const unsigned seed = 99;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 500; ++trial) {
    const double scale = std::pow(10.0, 8 * u(rng));
    double lo = scale * 5 * u(rng), hi = lo + scale * (0.01 + std::abs(u(rng)));
    const AxisTicks t = linearTicks(lo, hi);
    SCOPED_TRACE("seed " + std::to_string(seed) + " lo " + std::to_string(lo) + " hi " + std::to_string(hi));
    EXPECT_LE(t.min, lo);
    EXPECT_GE(t.max, hi);
    ASSERT_GE(t.values.size(), 3u);
    EXPECT_LE(t.values.size(), 12u);
    EXPECT_EQ(t.values.size(), t.labels.size());
    const double step = t.values[1] - t.values[0];
    const double mant = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    EXPECT_TRUE(std::abs(mant - 1) < 1e-6 || std::abs(mant - 2) < 1e-6 || std::abs(mant - 2.5) < 1e-6 ||
                std::abs(mant - 5) < 1e-6 || std::abs(mant - 10) < 1e-6)
        << "step " << step;
    for (size_t i = 0; i < t.values.size(); ++i) {
      EXPECT_GE(t.values[i], t.min - 1e-9 * step);
      EXPECT_LE(t.values[i], t.max + 1e-9 * step);
      if (i) {
        EXPECT_NEAR(t.values[i] - t.values[i - 1], step, 1e-9 * step);
      }
      // The label reads back as the value (to the label's precision).
      EXPECT_NEAR(std::stod(t.labels[i]), t.values[i], 0.05 * step) << t.labels[i];
    }
  }
  EXPECT_THROW(linearTicks(0, std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(logTicks(0, 10), std::invalid_argument);
  const AxisTicks flat = linearTicks(2, 2);
  EXPECT_LT(flat.min, 2);
  EXPECT_GT(flat.max, 2);
}

TEST(Histogram, BinsCountLikeBruteForce) {
  const unsigned seed = 5;
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(3, 2);
  std::vector<double> v;
  for (int i = 0; i < 1000; ++i) v.push_back(g(rng));
  v.push_back(std::numeric_limits<double>::quiet_NaN());
  const HistogramBins h = histogramBins(v, 12);
  ASSERT_EQ(h.edges.size(), 13u);
  ASSERT_EQ(h.counts.size(), 12u);
  EXPECT_FALSE(h.integer);
  int total = 0;
  for (size_t b = 0; b < h.counts.size(); ++b) {
    int brute = 0;
    for (double x : v) {
      if (!std::isfinite(x)) continue;
      const bool last = b + 1 == h.counts.size();
      if (x >= h.edges[b] && (x < h.edges[b + 1] || (last && x <= h.edges[b + 1]))) ++brute;
    }
    EXPECT_EQ(h.counts[b], brute) << "bin " << b;
    total += h.counts[b];
  }
  EXPECT_EQ(total, 1000);

  const HistogramBins ints = histogramBins({2, 3, 3, 5, 5, 5});
  EXPECT_TRUE(ints.integer);
  EXPECT_EQ(ints.counts, (std::vector<int>{1, 2, 0, 3}));
  EXPECT_DOUBLE_EQ(ints.edges.front(), 1.5);

  Histogram hist;
  hist.title = "DOF";
  hist.x.label = "joints";
  hist.values = {2, 3, 3, 5, 5, 5};
  const auto root = parseXml(drawHistogram(hist));
  const auto bars = root->withClass("rect", "bar");
  ASSERT_EQ(bars.size(), 3u);  // empty bins draw nothing
  const Area a = plotArea(*root);
  for (const XmlNode* b : bars) {
    const int c = std::stoi(b->attr("data-count"));
    EXPECT_NEAR(std::stod(b->attr("height")), c / (a.y1 - a.y0) * a.h, 0.02);
    EXPECT_NEAR(std::stod(b->attr("y")) + std::stod(b->attr("height")), a.y + a.h, 0.02);
  }
}

TEST(BarChart, BarHeightsAreProportionalToValues) {
  BarChart chart;
  chart.title = "counts";
  chart.x_label = "n";
  chart.y.label = "assemblies";
  chart.categories = {"1", "2", "3", "4"};
  chart.series = {{"trees", {1, 3, 12, 55}, ""}, {"feasible", {1, 2, 7, 20}, ""}};
  chart.value_labels = true;
  const auto root = parseXml(drawBarChart(chart));
  const Area a = plotArea(*root);
  const auto bars = root->withClass("rect", "bar");
  ASSERT_EQ(bars.size(), 8u);
  for (const XmlNode* b : bars) {
    const double v = std::stod(b->attr("data-value"));
    EXPECT_NEAR(std::stod(b->attr("height")), (v - a.y0) / (a.y1 - a.y0) * a.h, 0.02);
  }
  EXPECT_EQ(root->withClass("text", "x-tick").size(), 4u);
  chart.series[0].values.pop_back();
  EXPECT_THROW(drawBarChart(chart), std::invalid_argument);
}

}  // namespace
}  // namespace m2r::report
