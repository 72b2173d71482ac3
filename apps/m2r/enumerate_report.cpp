#include "enumerate_report.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "m2r/report/html_report.hpp"
#include "m2r/report/svg_assembly.hpp"
#include "m2r/report/svg_common.hpp"
#include "m2r/report/svg_plot.hpp"
#include "m2r/report/viewer_data.hpp"

namespace m2r::cli::enumerate {

namespace {

std::string num(std::uint64_t v) { return std::to_string(v); }

// The viewer's slider step for the pictured assemblies: 15° (13 samples over ±90°) keeps the page of many
// assemblies small (docs/viewer.md, "Sizes").
constexpr double kViewerJointStep = 15 * M_PI / 180;

std::string picture(const Assembly& a, const std::string& title) {
  const KinematicTree tree = buildKinematicTree(a);
  KinematicsData data(tree);
  forwardKinematics(tree, data, Eigen::VectorXd::Zero(a.size()));
  report::AssemblyDrawOptions opt;
  opt.max_panel_width = 260;
  opt.max_panel_height = 220;
  opt.legend = false;
  opt.module_labels = a.size() <= 4;
  opt.title = title;
  return report::inlineSvg(report::drawAssemblySvg(tree, data, opt));
}

report::BarChart histogramChart(const std::string& title, const std::string& x_label,
                                const std::map<int, std::uint64_t>& h, const std::string& suffix = "") {
  report::BarChart c;
  c.title = title;
  c.x_label = x_label;
  c.y.label = "configurations";
  report::BarSeries s;
  s.name = "";
  for (const auto& [k, v] : h) {
    c.categories.push_back(std::to_string(k) + suffix);
    s.values.push_back(static_cast<double>(v));
  }
  c.series.push_back(s);
  c.value_labels = h.size() <= 12;
  c.width = 520;
  c.height = 320;
  return c;
}

}  // namespace

Assembly notableAssembly(std::shared_ptr<const ModuleSpec> spec, const ModuleSymmetryGroup& group,
                         const NotableAssembly& note, const std::string& name) {
  const TreeDescription t = parseSlotString(*spec, note.slots);
  std::vector<int> g(static_cast<size_t>(t.size()), 0);
  g.at(static_cast<size_t>(note.base)) = note.base_symmetry;
  const std::vector<LabelledDock> docks = applySymmetries(group, docksOf(t), g);
  Assembly a;
  a.name = name;
  a.spec = std::move(spec);
  for (int i = 0; i < t.size(); ++i) a.ids.push_back("m" + std::to_string(i + 1));
  a.base = note.base;
  a.T_world_base = Eigen::Isometry3d::Identity();
  a.T_world_base.translation().z() = a.spec->edge / 2;
  for (const LabelledDock& d : docks) a.connections.push_back(connectionOf(d));
  finalizeAssembly(a);
  return a;
}

std::string writeReport(const std::string& dir, const ReportInput& in) {
  namespace fs = std::filesystem;
  const ModuleSpec& spec = *in.spec;
  const bool feasible = in.level == EnumerationLevel::Feasible;
  const bool noniso = in.level >= EnumerationLevel::NonIsomorphic;
  const int N = in.runs.empty() ? 0 : in.runs.back().modules;
  // The pictured assemblies in order, rested on the floor at zero angles: picture K links to view.html#K,
  // one viewer page for them all (written at the end).
  std::vector<report::ViewerAssembly> viewer;
  const auto viewed = [&viewer](const Assembly& a, const std::string& name) {
    viewer.push_back({a, Eigen::VectorXd::Zero(a.size()), AssemblySupport::Floor, name});
    return "view.html#" + std::to_string(viewer.size() - 1);
  };

  // ---- data files
  Json counts = Json::array();
  std::ostringstream csv;
  csv << "modules,descriptions,closed_form,collision_free,non_isomorphic,feasible,rings,seconds\n";
  for (const RunSummary& r : in.runs) {
    counts.push_back(summaryJson(r));
    const Json j = summaryJson(r);
    auto cell = [](const Json& v) { return v.is_null() ? std::string() : v.dump(); };
    csv << r.modules << "," << r.result.counts.descriptions << "," << closedFormDescriptions(r.modules) << ","
        << cell(j["collision_free"]) << "," << cell(j["non_isomorphic"]) << "," << cell(j["feasible"]) << ","
        << cell(j["rings"]) << "," << r.seconds << "\n";
  }
  writeFileAtomic((fs::path(dir) / "counts.json").string(), counts.dump(2) + "\n");
  writeFileAtomic((fs::path(dir) / "counts.csv").string(), csv.str());
  Json dist;
  if (!in.runs.empty()) {
    dist = shardToJson(in.runs.back().result);
    dist.erase("hash");  // the checkpoint record's guard, not a distribution
  }
  dist["modules"] = N;
  writeFileAtomic((fs::path(dir) / "distributions.json").string(), dist.dump(2) + "\n");
  for (const auto& [n, found] : in.gallery) writeListPart((fs::path(dir) / ("gallery-n" + std::to_string(n) + ".jsonl")).string(), found);

  // ---- page
  report::HtmlReport page("Topology enumeration: " + spec.name + ", n = 1.." + std::to_string(N));
  std::string group_text;
  for (const ModuleSymmetry& s : in.group.elements) {
    const Eigen::Matrix3i R = latticeRotations()[s.rotation];
    std::ostringstream os;
    os << "[" << R.row(0) << "; " << R.row(1) << "; " << R.row(2) << "]";
    group_text += (group_text.empty() ? "" : ", ") + os.str();
  }
  double total_seconds = 0;
  for (const RunSummary& r : in.runs) total_seconds += r.seconds;
  page.keyValues({{"module type", spec.name + " (" + spec.source + ")"},
                  {"symmetry group (derived from the module file)", std::to_string(in.group.order()) + " elements: " + group_text},
                  {"level", levelName(in.level)},
                  {"load case", !feasible ? std::string("not computed")
                                : in.load_case == LoadCase::Cantilever
                                    ? std::string(kCantileverLoadCase) + ": one module's U_a fixed upright on the floor, nothing else touches it, zero joint angles, every joint within " + report::formatNumber(spec.joint.effort, 3) + " N·m"
                                    : std::string(loadCaseName(in.load_case)) + ": resting on the floor on a module's wheels (U_a upright), stable, contact-statics load ratio s* <= 1 (" +
                                          report::formatNumber(spec.joint.effort, 3) + " N·m)" + (in.load_case == LoadCase::Motion ? " along the standard motion (docs/enumeration.md §5.3)" : " at zero joint angles")},
                  {"time", report::formatNumber(total_seconds, 2) + " s in total"},
                  {"command", in.command}});
  page.paragraph("Definitions: docs/enumeration.md. A description is a rooted plane tree of docks (the root is the module "
                 "with a free active face); collision-free ones put every module in its own lattice cell at zero angles "
                 "and pass FCL; non-isomorphic ones are one representative per physically distinct robot (relabelling and "
                 "the module's symmetries, mirror images distinct); feasible ones hold themselves statically on the best base.");

  page.heading("Counts", 2, "counts-heading");
  report::HtmlTable table;
  table.id = "counts";
  table.caption = "Assemblies of n modules at every level (empty: level not computed)";
  table.header = {"n", "descriptions", "closed form C(3n,n)/(2n+1)·4^(n-1)", "collision-free", "non-isomorphic", "feasible", "rings", "seconds"};
  for (const RunSummary& r : in.runs) {
    const Json j = summaryJson(r);
    auto cell = [](const Json& v) { return v.is_null() ? std::string() : v.dump(); };
    table.rows.push_back({std::to_string(r.modules), num(r.result.counts.descriptions), num(closedFormDescriptions(r.modules)),
                          cell(j["collision_free"]), cell(j["non_isomorphic"]), cell(j["feasible"]), cell(j["rings"]),
                          report::formatNumber(r.seconds, 3)});
  }
  page.table(table);
  page.link("counts.json", "counts.json");
  page.link("counts.csv", "counts.csv");

  // Growth.
  {
    report::LinePlot plot;
    plot.title = "Growth with the number of modules";
    plot.x.label = "modules n";
    plot.y.label = "assemblies";
    plot.y.log = true;
    auto series = [&](const std::string& name, auto get, bool on) {
      if (!on) return;
      report::PlotSeries s;
      s.name = name;
      s.markers = true;
      for (const RunSummary& r : in.runs) {
        const double v = static_cast<double>(get(r.result.counts));
        s.x.push_back(r.modules);
        s.y.push_back(v > 0 ? v : std::nan(""));
      }
      plot.series.push_back(s);
    };
    series("descriptions", [](const EnumerationCounts& c) { return c.descriptions; }, true);
    series("collision-free", [](const EnumerationCounts& c) { return c.collision_free; }, in.level >= EnumerationLevel::CollisionFree);
    series("non-isomorphic", [](const EnumerationCounts& c) { return c.non_isomorphic; }, noniso);
    series("feasible", [](const EnumerationCounts& c) { return c.feasible; }, feasible);
    series("rings", [](const EnumerationCounts& c) { return c.rings; }, noniso);
    if (in.runs.size() >= 2) page.figure(report::inlineSvg(report::drawLinePlot(plot)), "Counts per level (log scale); rings start at n = 4.");
  }

  // Required motor rating: per load case and n, how many configurations a motor of a given rating holds.
  if (feasible && !in.curves.empty()) {
    page.heading("Feasible configurations as a function of the motor rating", 2, "required-torque");
    page.paragraph("Each configuration needs one number, the required rating s* x rating (its best base; docs/enumeration.md "
                   "§5.4); the curve counts the configurations whose required rating is at most the abscissa. At the module's "
                   "rating (" + report::formatNumber(spec.joint.effort, 3) + " N·m, the paper's 1.5 N·m for M²rBot; dashed) "
                   "it is the feasible count. The required rating scales linearly with the module mass and, at fixed mass, "
                   "with the edge (static loads only), so other masses and edges rescale the abscissa.");
    for (const auto& [lc, runs] : in.curves) {
      report::LinePlot plot;
      plot.title = std::string("Required motor rating, ") + loadCaseName(lc) + " load case";
      plot.x.label = "motor rating [N·m]";
      plot.y.label = "feasible configurations";
      plot.y.log = true;
      plot.x.min = 0;
      double x_max = 2 * spec.joint.effort, y_max = 1;
      for (const RunSummary& r : runs) {
        const auto& h = r.result.stats.required_mNm;
        if (h.empty()) continue;
        report::PlotSeries s;
        s.name = "n = " + std::to_string(r.modules);
        std::uint64_t cum = 0;
        for (const auto& [bin, count] : h) {
          if (bin < 0) continue;
          const double x = bin / 1000.0;
          if (cum > 0) {
            s.x.push_back(x);
            s.y.push_back(static_cast<double>(cum));
          }
          cum += count;
          s.x.push_back(x);
          s.y.push_back(static_cast<double>(cum));
          x_max = std::max(x_max, x);
        }
        y_max = std::max(y_max, static_cast<double>(cum));
        if (!s.x.empty()) plot.series.push_back(s);
      }
      for (report::PlotSeries& s : plot.series) {  // flat to the right end
        s.x.push_back(x_max);
        s.y.push_back(s.y.back());
      }
      report::PlotSeries mark;
      mark.name = report::formatNumber(spec.joint.effort, 3) + " N·m (module rating)";
      mark.dashed = true;
      mark.color = "#444444";
      mark.x = {spec.joint.effort, spec.joint.effort};
      mark.y = {1, y_max};
      plot.series.push_back(mark);
      if (plot.series.size() > 1)
        page.figure(report::inlineSvg(report::drawLinePlot(plot)),
                    std::string("Cumulative count of non-isomorphic configurations") + (lc == LoadCase::Floor ? " (trees and rings)" : " (trees)") +
                        " that a motor of the given rating holds, " + loadCaseName(lc) + " load case, per n.");
    }
  }

  // Distributions of the largest n.
  if (noniso && !in.runs.empty()) {
    const EnumerationStats& st = in.runs.back().result.stats;
    page.heading("Distributions for n = " + std::to_string(N), 2, "distributions");
    page.link("distributions.json", "distributions.json");
    if (!st.dof.empty())
      page.figure(report::inlineSvg(report::drawBarChart(histogramChart("Mobility at zero angles (trees and rings)", "DOF", st.dof))),
                  "Trees have one DOF per module; a ring loses the rank of its loop's joint twists.");
    if (feasible) {
      if (!st.branches.empty())
        page.figure(report::inlineSvg(report::drawBarChart(histogramChart("Branches of feasible trees", "modules with one dock", st.branches))));
      if (!st.depth.empty())
        page.figure(report::inlineSvg(report::drawBarChart(histogramChart("Depth of feasible trees from the best base", "docks to the farthest module", st.depth))));
      if (!st.margin_percent.empty())
        page.figure(report::inlineSvg(report::drawBarChart(histogramChart("Static torque margin at the best base", "margin (1 - max|τ|/rating), from", st.margin_percent, "%"))),
                    "Bins of 5 %: 0 % means a joint at its rating, 100 % a robot that loads no motor.");
    }
  }

  // Best and worst margins.
  if (feasible) {
    page.heading("Best and worst static margins", 2, "margins");
    report::HtmlTable m;
    m.id = "margins";
    m.header = {"n", "best margin", "best configuration", "best base", "worst margin", "worst configuration", "worst base"};
    for (const RunSummary& r : in.runs) {
      const auto& b = r.result.stats.best;
      const auto& w = r.result.stats.worst;
      if (!b || !w) continue;
      m.rows.push_back({std::to_string(r.modules), report::formatNumber(b->margin, 4), b->slots, "m" + std::to_string(b->base + 1),
                        report::formatNumber(w->margin, 4), w->slots, "m" + std::to_string(w->base + 1)});
    }
    page.table(m);
    std::vector<report::HtmlFigure> figs;
    for (const RunSummary& r : in.runs) {
      if (r.modules < 2 || !r.result.stats.best) continue;
      for (const auto& [tag, note] : {std::pair{"best", *r.result.stats.best}, std::pair{"worst", *r.result.stats.worst}}) {
        const Assembly a = notableAssembly(in.spec, in.group, note, "n" + std::to_string(r.modules) + "-" + tag);
        const std::string caption = std::string(tag) + ", n = " + std::to_string(r.modules) + ": margin " +
                                    report::formatNumber(note.margin, 3) + ", base m" + std::to_string(note.base + 1);
        figs.push_back({picture(a, ""), caption, viewed(a, caption)});
      }
    }
    if (!figs.empty()) page.gallery(figs, "notable");
  }

  // Every configuration of the final level for small n.
  if (!in.gallery.empty()) {
    page.heading(std::string("Every ") + (feasible ? "non-isomorphic feasible" : levelName(in.level)) + " configuration for small n", 2, "gallery-heading");
    for (const auto& [n, found] : in.gallery) {
      page.heading("n = " + std::to_string(n) + " (" + std::to_string(found.size()) + ")", 3);
      std::vector<report::HtmlFigure> figs;
      for (const FoundAssembly& f : found) {
        std::string caption = f.slots;
        if (f.kind == FoundAssembly::Kind::Ring) caption += " (ring)";
        if (feasible) caption += " · base " + f.assembly.ids[f.assembly.base] + " · margin " + report::formatNumber(f.margin, 3);
        figs.push_back({picture(f.assembly, ""), caption, viewed(f.assembly, "n = " + std::to_string(n) + ": " + caption)});
      }
      page.gallery(figs, "gallery-n" + std::to_string(n));
      page.link("gallery-n" + std::to_string(n) + ".jsonl", "gallery-n" + std::to_string(n) + ".jsonl (assembly JSON, one per line)");
    }
  }
  // One viewer page for every pictured assembly (the viewer's script is inlined once, not per picture).
  if (!viewer.empty()) {
    report::ViewerOptions opt;
    opt.title = "Enumeration: the pictured configurations";
    opt.joint_step = kViewerJointStep;
    const report::ViewerJson view = report::assemblyViewerData(viewer, "index.html", opt);
    writeFileAtomic((fs::path(dir) / "view.html").string(), report::viewerPage(view));
  }
  const std::string path = (fs::path(dir) / "index.html").string();
  writeFileAtomic(path, page.str());
  return path;
}

}  // namespace m2r::cli::enumerate
