// Trajectories: the sinusoid family's derivatives, the grid, and the CSV reader (good and bad files).
#include "m2r/dynamics/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>

#include "m2r/topology/errors.hpp"

namespace m2r::dynamics {
namespace {

TEST(Trajectory, SinusoidDerivativesMatchCentralDifferences) {
  SinusoidTrajectory traj;
  traj.A = Eigen::Vector3d(0.1, -0.5, 1.0);
  traj.B = Eigen::Vector3d(0.5, 0.25, 0.125);
  const double h = 1e-5;
  Eigen::VectorXd q(3), qd(3), qdd(3), qp(3), qm(3), dummy(3), qdp(3), qdm(3);
  for (double t : {0.0, 0.37, 2.5, 9.99}) {
    traj.evaluate(t, 1.0, q, qd, qdd);
    traj.evaluate(t + h, 1.0, qp, qdp, dummy);
    traj.evaluate(t - h, 1.0, qm, qdm, dummy);
    EXPECT_LT(((qp - qm) / (2 * h) - qd).cwiseAbs().maxCoeff(), 1e-8) << "t = " << t;
    EXPECT_LT(((qdp - qdm) / (2 * h) - qdd).cwiseAbs().maxCoeff(), 1e-8) << "t = " << t;
    EXPECT_NEAR(q[0], 0.5 * M_PI * 0.1 * std::sin(0.5 * M_PI * t), 1e-15);
  }
}

TEST(Trajectory, PaperGridHas1001Instants) {
  SinusoidTrajectory traj;
  traj.A = Eigen::VectorXd::Constant(2, 0.1);
  traj.B = Eigen::VectorXd::Constant(2, 0.5);
  const JointTrajectory s = sample(traj, 2.0);
  ASSERT_EQ(s.samples(), 1001);
  EXPECT_DOUBLE_EQ(s.t.back(), 10.0);
  EXPECT_NEAR(s.q(100, 0), 0.5 * M_PI * 0.2 * std::sin(0.5 * M_PI * 1.0), 1e-15);  // scale applies to A
}

TEST(Trajectory, CsvReadsRowsAndHeader) {
  const std::string text =
      "# a comment\n"
      "t,q1,q2,qd1,qd2,qdd1,qdd2\n"
      "0, 0.1, 0.2, 1, 2, 10, 20\n"
      "\n"
      "0.5,0.3,0.4,3,4,30,40\n";
  const JointTrajectory tr = parseTrajectoryCsv(text, "x.csv", 2);
  ASSERT_EQ(tr.samples(), 2);
  EXPECT_DOUBLE_EQ(tr.t[1], 0.5);
  EXPECT_DOUBLE_EQ(tr.q(1, 1), 0.4);
  EXPECT_DOUBLE_EQ(tr.qd(0, 1), 2);
  EXPECT_DOUBLE_EQ(tr.qdd(1, 0), 30);
}

void expectCsvError(const std::string& text, const std::string& pattern) {
  try {
    parseTrajectoryCsv(text, "bad.csv", 2);
    FAIL() << "expected InputError for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(pattern), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), "bad.csv");
  }
}

TEST(Trajectory, BadCsvNamesFileLineAndValue) {
  expectCsvError("0,1,2,3,4,5,6\n0.1,1,2,3,4,5\n", "bad.csv:2: expected 7 comma-separated numbers");
  expectCsvError("0,1,2,3,4,5,6\n0.1,1,2,x3,4,5,6\n", "bad.csv:2: column 4: expected a finite number, got 'x3'");
  expectCsvError("0,1,2,3,4,5,6\n0,1,2,3,4,5,6\n", "bad.csv:2: time 0 does not increase");
  expectCsvError("t,q1,q2\n", "bad.csv:1: header has 3 columns, expected 7");
  expectCsvError("0,1,2,3,4,5,nan\n", "bad.csv:1: column 7: expected a finite number, got 'nan'");
  expectCsvError("0,1,2,3,4,5,6,\n", "bad.csv:1: expected 7 comma-separated numbers");
  expectCsvError("# nothing\n", "bad.csv: no samples");
}

TEST(Trajectory, CsvSubnormalsAreNumbersOverflowIsNot) {
  const JointTrajectory t = parseTrajectoryCsv("0,1e-310,0,0,0,0,4.9e-324\n1e-320,0,0,0,0,0,0\n", "sub.csv", 2);
  EXPECT_EQ(t.q(0, 0), 1e-310);
  EXPECT_EQ(t.qdd(0, 1), 4.9e-324);
  EXPECT_EQ(t.t[1], 1e-320);
  expectCsvError("0,1,2,3,4,5,1e999\n", "bad.csv:1: column 7: expected a finite number, got '1e999'");
}

// Rows beyond kMaxTrajectorySamples are refused at the first row too many, naming its line.
TEST(Trajectory, CsvRowLimit) {
  std::string text;
  for (long k = 0; k < kMaxTrajectorySamples; ++k) text += std::to_string(k) + ",0,0,0\n";
  EXPECT_EQ(parseTrajectoryCsv(text, "max.csv", 1).samples(), kMaxTrajectorySamples);
  text += "1e9,0,0,0\n";
  try {
    parseTrajectoryCsv(text, "long.csv", 1);
    FAIL() << "accepted " << kMaxTrajectorySamples + 1 << " rows";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), kMaxTrajectorySamples + 1) << e.what();
    EXPECT_NE(std::string(e.what()).find("more than 1000000 rows"), std::string::npos) << e.what();
  }
}

TEST(Trajectory, SinusoidGridLimit) {
  SinusoidTrajectory s;
  s.A = Eigen::VectorXd::Zero(2);
  s.B = Eigen::VectorXd::Ones(2);
  s.dt = 0.01;
  s.t_end = 0.01 * (kMaxTrajectorySamples - 1);
  EXPECT_EQ(s.samples(), kMaxTrajectorySamples);
  s.t_end = 0.01 * kMaxTrajectorySamples;
  EXPECT_THROW(s.samples(), std::invalid_argument);
  for (const auto& [t_end, dt] : {std::pair{1e300, 1e-300}, std::pair{1e308, 4.9e-324}, std::pair{HUGE_VAL, 1.0},
                                  std::pair{1.0, std::nan("")}, std::pair{1.0, 0.0}}) {
    s.t_end = t_end;
    s.dt = dt;
    EXPECT_THROW(s.samples(), std::invalid_argument) << t_end << " / " << dt;
    EXPECT_THROW(sample(s), std::invalid_argument) << t_end << " / " << dt;
  }
  // Instants within the limit but too many values with many joints.
  s.A = Eigen::VectorXd::Zero(100);
  s.B = Eigen::VectorXd::Ones(100);
  s.dt = 0.01;
  s.t_end = 0.01 * (kMaxTrajectoryValues / 100);
  EXPECT_THROW(sample(s), std::invalid_argument);
}

TEST(Trajectory, MissingFileIsInputError) {
  EXPECT_THROW(loadTrajectoryCsv("/nonexistent/m2r.csv", 2), InputError);
}

}  // namespace
}  // namespace m2r::dynamics
