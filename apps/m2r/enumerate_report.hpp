#pragma once
// The topology enumeration report (--report DIR): a self-contained HTML page with the counts table for
// n = 1..N at every level, growth plots, pictures of every non-isomorphic feasible configuration for small
// n, distributions (DOF, branches, depth, static torque margin), the best and worst margins, and the
// JSON/CSV behind it.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "enumerate_io.hpp"

namespace m2r::cli::enumerate {

struct ReportInput {
  std::shared_ptr<const ModuleSpec> spec;
  ModuleSymmetryGroup group;
  EnumerationLevel level = EnumerationLevel::Feasible;
  LoadCase load_case = LoadCase::Floor;               ///< of `runs` (level feasible)
  /// Level feasible: per load case, the runs n = 1..N whose required-rating histograms the curves plot.
  std::map<LoadCase, std::vector<RunSummary>> curves;
  std::vector<RunSummary> runs;                       ///< n = 1..N, in order
  std::map<int, std::vector<FoundAssembly>> gallery;  ///< n -> every configuration of the final level
  std::string command;                                ///< the command line, for the record
};

/// The assembly a NotableAssembly stands for: the representative based at its best base, upright.
Assembly notableAssembly(std::shared_ptr<const ModuleSpec> spec, const ModuleSymmetryGroup& group,
                         const NotableAssembly& note, const std::string& name);

/// Writes DIR/index.html, DIR/counts.json, DIR/counts.csv, DIR/distributions.json and one
/// DIR/gallery-nK.jsonl per gallery size (all through temp file + rename). Returns the page's path.
std::string writeReport(const std::string& dir, const ReportInput& input);

}  // namespace m2r::cli::enumerate
