// m2r_render_samples OUT_DIR: writes a plot, a histogram and an HTML report (table, plots, a gallery of
// the example assemblies) made with m2r::report, for the render test to open in a browser.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "m2r/report/html_report.hpp"
#include "m2r/report/svg_assembly.hpp"
#include "m2r/report/svg_plot.hpp"

namespace fs = std::filesystem;
using namespace m2r;
using namespace m2r::report;

static void write(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
  if (!out) {
    std::fprintf(stderr, "render_samples: cannot write %s\n", p.c_str());
    std::exit(1);
  }
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const fs::path dir = argv[1];
  fs::create_directories(dir);

  LinePlot torque;
  torque.title = "Joint torques";
  torque.x = {"t [s]", 0.0, 10.0, false};
  torque.y.label = "τ [N·m]";
  for (int j = 0; j < 3; ++j) {
    PlotSeries s;
    s.name = "m" + std::to_string(j + 1);
    for (int i = 0; i <= 1000; ++i) {
      const double t = 0.01 * i;
      s.x.push_back(t);
      s.y.push_back((1.2 - 0.4 * j) * std::sin(M_PI * t / (2 << j)));
    }
    torque.series.push_back(s);
  }
  torque.y_references = {{1.5, "rating 1.5 N·m", "#c0392b"}, {-1.5, "", "#c0392b"}};
  const std::string plot_svg = drawLinePlot(torque);
  write(dir / "plot.svg", plot_svg);

  Histogram hist;
  hist.title = "Static torque margin";
  hist.x.label = "margin [N·m]";
  for (int i = 0; i < 400; ++i) hist.values.push_back(1.5 * std::fabs(std::sin(0.37 * i)) * std::cos(0.011 * i));
  const std::string hist_svg = drawHistogram(hist);
  write(dir / "hist.svg", hist_svg);

  HtmlReport page("m2r render test");
  page.paragraph("Plots, a table and assembly drawings made by m2r::report.");
  HtmlTable table;
  table.id = "counts";
  table.caption = "example table";
  table.header = {"n", "descriptions", "feasible"};
  table.rows = {{"1", "1", "1"}, {"2", "12", "12"}, {"3", "228", "201"}};
  page.heading("Counts").table(table);
  page.heading("Plots").figure(plot_svg, "torques").figure(hist_svg, "margins");
  std::vector<HtmlFigure> gallery;
  // Every example assembly, in name order (render_test.sh expects one picture per file).
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(M2R_SOURCE_DIR) / "examples" / "assemblies"))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    const std::string name = file.stem().string();
    const Assembly a = loadAssembly(file.string());
    const KinematicTree tree = buildKinematicTree(a);
    KinematicsData data(tree);
    forwardKinematics(tree, data, Eigen::VectorXd::Zero(a.size()));
    AssemblyDrawOptions opt;
    opt.pixels_per_metre = 600;
    opt.legend = false;
    gallery.push_back({drawAssemblySvg(tree, data, opt), name});
  }
  page.heading("Assemblies").gallery(gallery, "pictures");
  write(dir / "report.html", page.str());
  std::printf("render_samples: wrote plot.svg, hist.svg, report.html (%zu pictures) to %s\n", gallery.size(), dir.c_str());
  return 0;
}
