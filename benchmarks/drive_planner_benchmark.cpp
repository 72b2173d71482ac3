// The drive-to-dock planner through ompl::tools::Benchmark (docs/performance.md, "Drive planning"): one
// fixed problem — a free module crosses a cluttered 2 x 2 m floor to the pre-dock pose in front of a parked
// module's face — set up exactly as planDrive() sets it up (planner/src/ompl_support.hpp, makeDriveSetup),
// solved by RRTConnect, PRM, RRTstar and KPIECE1. Each solved run is then made executable the way
// planDrive() does it (checked shortcutting, turn + segment conversion, re-check), and the run records that
// path's length, turn, duration and conversion time beside OMPL's own properties. The log is OMPL's
// standard format: ompl_benchmark_statistics.py LOG -d OUT.db, then Planner Arena.
//
//   m2r_bench_drive_planner [LOG] [--runs N] [--time SECONDS] [--seed S]
//   (default build/drive_planner_benchmark.log, 10 runs, 1 s, seed 1)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/RandomNumbers.h>

#include "m2r/planner/drive_planner.hpp"
#include "drive_footprint.hpp"  // tests/planner: the footprint and the box obstacles
#include "ompl_support.hpp"

namespace {

using m2r::planner::Pose2;

// The obstacles and the 0.08 x 0.05 m footprint are the planner tests' (tests/planner/drive_footprint.hpp),
// so that the turn resolution of drive_planner.hpp holds here as it does there.
using m2r::planner::test::Box;
using m2r::planner::test::kHalfLong;
using m2r::planner::test::overlaps;

int usage(const char* why) {
  std::cerr << why << "\nusage: m2r_bench_drive_planner [LOG] [--runs N] [--time SECONDS] [--seed S]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string log = "build/drive_planner_benchmark.log";
  unsigned runs = 10;
  double time_limit = 1.0;
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    try {
      if (arg == "--runs") {
        runs = static_cast<unsigned>(std::stoul(value()));
      } else if (arg == "--time") {
        time_limit = std::stod(value());
      } else if (arg == "--seed") {
        seed = std::stoull(value());
      } else if (!arg.empty() && arg[0] != '-') {
        log = arg;
      } else {
        return usage(("unknown option " + arg).c_str());
      }
    } catch (const std::exception&) {
      return usage(("bad value for " + arg).c_str());
    }
  }
  if (runs == 0 || !(time_limit > 0.0) || !std::isfinite(time_limit))
    return usage("--runs and --time must be positive");

  // The floor: the parked module (0.1 m cube) at the far corner, its C0 face towards -x; seven boxes from a
  // fixed generator between the start and the dock, none on the start or the pre-dock pose.
  const double kPi = std::numbers::pi;
  const Box parked{0.75, 0.65, 0.85, 0.75};
  const double standoff = 0.05;  // m from the face to the pre-dock pose's front (PlanRequest::standoff)
  const Pose2 start(-0.85, -0.85, kPi / 2);
  const Pose2 goal(parked.x0 - standoff - kHalfLong, 0.70, 0.0);  // facing +x, towards the face
  m2r::planner::DriveRequest request{.seed = seed, .time_limit = time_limit, .bounds = Eigen::Vector4d(-1, -1, 1, 1)};
  std::vector<Box> boxes{parked};
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> pos(-0.7, 0.6), size(0.08, 0.35);
  while (boxes.size() < 8) {
    const double x = pos(rng), y = pos(rng), w = size(rng), h = size(rng);
    const Box box{x - w / 2, y - h / 2, x + w / 2, y + h / 2};
    if (overlaps(start, box, 0.1) || overlaps(goal, box, 0.1)) continue;
    boxes.push_back(box);
  }
  const double grow = request.resolution;  // a path checked at the resolution is then free in between
  const m2r::planner::PoseValidityFn valid = [&boxes, grow](const Pose2& pose) {
    for (const Box& box : boxes)
      if (overlaps(pose, box, grow)) return false;
    return true;
  };

  const m2r::planner::DriveLimits limits;
  // The same problem through planDrive() once: the direct turn-drive-turn path collides, so OMPL runs.
  const m2r::planner::DriveResult once = m2r::planner::planDrive(start, goal, valid, limits, request);
  std::cout << "planDrive: " << m2r::planner::toString(once.status) << " by '" << once.planner << "', "
            << once.path.size() << " poses, " << once.length << " m, " << once.turn << " rad, " << once.duration
            << " s of driving, planned in " << once.planning_seconds << " s" << std::endl;

  ompl::RNG::setSeed(m2r::planner::detail::omplSeed(seed));
  ompl::geometric::SimpleSetupPtr setup = m2r::planner::detail::makeDriveSetup(start, goal, valid, request);
  const ompl::base::SpaceInformationPtr& si = setup->getSpaceInformation();
  ompl::tools::Benchmark benchmark(*setup, "drive to dock (m2r planDrive setup, 8 boxes, 2 x 2 m floor)");
  for (const char* name : {"RRTConnect", "PRM", "RRTstar", "KPIECE1"})
    benchmark.addPlanner(m2r::planner::detail::makePlanner(name, si));
  benchmark.addExperimentParameter("resolution", "REAL", std::to_string(request.resolution));
  benchmark.addExperimentParameter("m2r_seed", "INTEGER", std::to_string(seed));
  // After each run: planDrive's path from the run's solution (OMPL's own simplification is off, below).
  benchmark.setPostRunEvent([&](const ompl::base::PlannerPtr& planner, ompl::tools::Benchmark::RunProperties& run) {
    const ompl::base::ProblemDefinitionPtr& pdef = planner->getProblemDefinition();
    bool converted = false;
    double length = 0, turn = 0, duration = 0;
    const auto t0 = std::chrono::steady_clock::now();
    if (pdef->hasExactSolution()) {
      const auto* path = pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>();
      std::string reason;
      const std::optional<std::vector<Pose2>> drive =
          m2r::planner::detail::executableDrive(si, *path, start, goal, valid, request, reason);
      if (drive) {
        converted = true;
        for (std::size_t k = 1; k < drive->size(); ++k) {
          length += ((*drive)[k].head<2>() - (*drive)[k - 1].head<2>()).norm();
          turn += std::abs(m2r::planner::angleDiff((*drive)[k].z(), (*drive)[k - 1].z()));
        }
        duration = m2r::planner::driveDuration(*drive, limits);
      }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run["drive converted BOOLEAN"] = converted ? "1" : "0";
    run["drive length REAL"] = std::to_string(length);
    run["drive turn REAL"] = std::to_string(turn);
    run["drive duration REAL"] = std::to_string(duration);
    run["drive conversion time REAL"] = std::to_string(seconds);
  });

  ompl::tools::Benchmark::Request benchmark_request(time_limit, 1024.0, runs, 0.05, false, false, false);
  std::cout << "drive to dock: " << runs << " runs x 4 planners, " << time_limit << " s each, seed " << seed
            << std::endl;
  const auto t0 = std::chrono::steady_clock::now();
  benchmark.benchmark(benchmark_request);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!benchmark.saveResultsToFile(log.c_str())) {
    std::cerr << "cannot write " << log << "\n";
    return 1;
  }
  // One line per planner: solved runs, median planning time, median executable duration.
  for (const auto& experiment : benchmark.getRecordedExperimentData().planners) {
    std::vector<double> times, durations;
    int solved = 0;
    for (const auto& run : experiment.runs) {
      const auto exact = run.find("solved BOOLEAN");
      const auto converted = run.find("drive converted BOOLEAN");
      if (exact == run.end() || exact->second != "1" || converted == run.end() || converted->second != "1") continue;
      ++solved;
      times.push_back(std::stod(run.at("time REAL")));
      durations.push_back(std::stod(run.at("drive duration REAL")));
    }
    const auto median = [](std::vector<double> v) {
      if (v.empty()) return std::nan("");
      std::sort(v.begin(), v.end());
      return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    };
    std::cout << experiment.name << ": " << solved << "/" << experiment.runs.size() << " solved and executable, median "
              << median(times) << " s planning, median drive " << median(durations) << " s\n";
  }
  std::cout << "total " << total << " s; log " << log << "\n";
  return 0;
}
