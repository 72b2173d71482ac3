// libFuzzer target: the trajectory CSV reader (parseTrajectoryCsv, dynamics/include/m2r/dynamics/trajectory.hpp)
// on any bytes, for joint counts 1..6 (the seeds in tests/data have various counts). Rejected input must raise
// m2r::InputError; anything else is a bug. An accepted trajectory has n joints in each matrix, one row per
// sample, and t strictly increasing, as the header promises.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "m2r/dynamics/trajectory.hpp"
#include "m2r/topology/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (int joints = 1; joints <= 6; ++joints) {
    try {
      const m2r::dynamics::JointTrajectory traj = m2r::dynamics::parseTrajectoryCsv(text, "fuzz.csv", joints);
      const int n = traj.samples();
      if (traj.q.rows() != n || traj.qd.rows() != n || traj.qdd.rows() != n) std::abort();
      if (traj.joints() != joints || traj.qd.cols() != joints || traj.qdd.cols() != joints) std::abort();
      for (int k = 1; k < n; ++k)
        if (!(traj.t[static_cast<size_t>(k)] > traj.t[static_cast<size_t>(k - 1)])) std::abort();
    } catch (const m2r::InputError&) {
      // expected
    }
  }
  return 0;
}
