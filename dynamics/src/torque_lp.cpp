#include "torque_lp.hpp"

#include <coin/ClpPrimalColumnDantzig.hpp>
#include <coin/ClpSimplex.hpp>
#include <coin/CoinFinite.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "m2r/topology/text.hpp"

namespace m2r::dynamics::detail {

void TorqueLpProblem::resize(int n, int m, int k, int l) {
  const double inf = std::numeric_limits<double>::infinity();
  tau0.setZero(n);
  A.setZero(n, m);
  rating.setOnes(n);
  E.setZero(k, m);
  e.setZero(k);
  G.setZero(l, m);
  g_lo.setConstant(l, -inf);
  g_hi.setConstant(l, inf);
  x_lo.setConstant(m, -inf);
  x_hi.setConstant(m, inf);
}

struct TorqueLp::Impl {
  ClpSimplex clp;
  TorqueLpSolution sol;
  double tolerance = 1e-10;
  // The column-major matrix and the bounds handed to CLP, rebuilt each call in the same buffers.
  std::vector<CoinBigIndex> start;
  std::vector<int> index;
  std::vector<double> value, col_lo, col_hi, obj, row_lo, row_hi;
  // The previous optimal basis and the sizes it belongs to.
  std::vector<unsigned char> basis;
  int basis_rows = -1, basis_cols = -1;
  int capacity = 0;  // columns of the LP handed to CLP (see solve())

  Impl() {
    clp.setLogLevel(0);
    clp.messageHandler()->setLogLevel(0);
    // Dantzig pricing for the primal simplex: these LPs are tiny (tens of rows), so the cheaper pricing wins
    // over steepest edge (benchmarks/contact_statics_bench.cpp, Motion and Cold).
    ClpPrimalColumnDantzig pricing;
    clp.setPrimalColumnPivotAlgorithm(pricing);
  }
};

TorqueLp::TorqueLp() : impl_(std::make_unique<Impl>()) {}
TorqueLp::~TorqueLp() = default;
TorqueLp::TorqueLp(TorqueLp&&) noexcept = default;
TorqueLp& TorqueLp::operator=(TorqueLp&&) noexcept = default;

void TorqueLp::setTolerance(double tolerance) {
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    throw std::invalid_argument("TorqueLp::setTolerance: expected a positive finite tolerance, got " +
                                formatNumber(tolerance));
  impl_->tolerance = tolerance;
}

const TorqueLpSolution& TorqueLp::solution() const { return impl_->sol; }

namespace {

double clpBound(double v) {
  if (v == std::numeric_limits<double>::infinity()) return COIN_DBL_MAX;
  if (v == -std::numeric_limits<double>::infinity()) return -COIN_DBL_MAX;
  return v;
}

void checkProblem(const TorqueLpProblem& p) {
  const auto n = p.tau0.size(), m = p.A.cols();
  auto fail = [](const std::string& what) { throw std::invalid_argument("TorqueLp::solve: " + what); };
  if (p.A.rows() != n) fail("A has " + std::to_string(p.A.rows()) + " rows, tau0 " + std::to_string(n));
  if (p.rating.size() != n) fail("rating has " + std::to_string(p.rating.size()) + " entries, tau0 " + std::to_string(n));
  if (p.E.rows() != p.e.size()) fail("E has " + std::to_string(p.E.rows()) + " rows, e " + std::to_string(p.e.size()));
  if (p.E.rows() > 0 && p.E.cols() != m)
    fail("E has " + std::to_string(p.E.cols()) + " columns, A " + std::to_string(m));
  if (p.G.rows() != p.g_lo.size() || p.G.rows() != p.g_hi.size())
    fail("G has " + std::to_string(p.G.rows()) + " rows, g_lo " + std::to_string(p.g_lo.size()) + ", g_hi " +
         std::to_string(p.g_hi.size()));
  if (p.G.rows() > 0 && p.G.cols() != m)
    fail("G has " + std::to_string(p.G.cols()) + " columns, A " + std::to_string(m));
  if (p.x_lo.size() != m || p.x_hi.size() != m)
    fail("x_lo/x_hi have " + std::to_string(p.x_lo.size()) + "/" + std::to_string(p.x_hi.size()) +
         " entries, A has " + std::to_string(m) + " columns");
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(p.rating[i] > 0) || !std::isfinite(p.rating[i]))
      fail("rating " + std::to_string(i) + " is " + formatNumber(p.rating[i]) + ", expected positive and finite");
}

}  // namespace

const TorqueLpSolution& TorqueLp::solve(const TorqueLpProblem& p) {
  checkProblem(p);
  Impl& I = *impl_;
  const int n = static_cast<int>(p.tau0.size());
  const int m = static_cast<int>(p.A.cols());
  const int k = static_cast<int>(p.E.rows());
  const int l = static_cast<int>(p.G.rows());
  // Rows: E (k), G (l), then per joint i the two rows  A_i x - r_i s <= -τ0_i  and  -A_i x - r_i s <= τ0_i.
  const int rows = k + l + 2 * n;
  // Columns: s, then x, then empty columns fixed at 0 up to the most columns any call has had: problems
  // of the same row count then have the same size, and each solve starts from the previous optimal basis
  // even when the number of unknowns changed (another assembly of the same module count).
  I.capacity = std::max(I.capacity, m + 1);
  const int cols = I.capacity;
  I.start.clear();
  I.index.clear();
  I.value.clear();
  I.col_lo.assign(static_cast<size_t>(cols), 0.0);
  I.col_hi.assign(static_cast<size_t>(cols), 0.0);
  I.obj.assign(static_cast<size_t>(cols), 0.0);
  I.start.push_back(0);
  for (int i = 0; i < n; ++i) {
    I.index.push_back(k + l + 2 * i);
    I.value.push_back(-p.rating[i]);
    I.index.push_back(k + l + 2 * i + 1);
    I.value.push_back(-p.rating[i]);
  }
  I.col_hi[0] = COIN_DBL_MAX;
  I.obj[0] = 1;
  for (int j = 0; j < m; ++j) {
    I.start.push_back(static_cast<CoinBigIndex>(I.index.size()));
    for (int r = 0; r < k; ++r)
      if (const double v = p.E(r, j); v != 0) {
        I.index.push_back(r);
        I.value.push_back(v);
      }
    for (int r = 0; r < l; ++r)
      if (const double v = p.G(r, j); v != 0) {
        I.index.push_back(k + r);
        I.value.push_back(v);
      }
    for (int i = 0; i < n; ++i)
      if (const double v = p.A(i, j); v != 0) {
        I.index.push_back(k + l + 2 * i);
        I.value.push_back(v);
        I.index.push_back(k + l + 2 * i + 1);
        I.value.push_back(-v);
      }
    I.col_lo[static_cast<size_t>(j + 1)] = clpBound(p.x_lo[j]);
    I.col_hi[static_cast<size_t>(j + 1)] = clpBound(p.x_hi[j]);
  }
  for (int j = m + 1; j <= cols; ++j) I.start.push_back(static_cast<CoinBigIndex>(I.index.size()));

  I.row_lo.resize(static_cast<size_t>(rows));
  I.row_hi.resize(static_cast<size_t>(rows));
  for (int r = 0; r < k; ++r) I.row_lo[static_cast<size_t>(r)] = I.row_hi[static_cast<size_t>(r)] = p.e[r];
  for (int r = 0; r < l; ++r) {
    I.row_lo[static_cast<size_t>(k + r)] = clpBound(p.g_lo[r]);
    I.row_hi[static_cast<size_t>(k + r)] = clpBound(p.g_hi[r]);
  }
  for (int i = 0; i < n; ++i) {
    I.row_lo[static_cast<size_t>(k + l + 2 * i)] = -COIN_DBL_MAX;
    I.row_hi[static_cast<size_t>(k + l + 2 * i)] = -p.tau0[i];
    I.row_lo[static_cast<size_t>(k + l + 2 * i + 1)] = -COIN_DBL_MAX;
    I.row_hi[static_cast<size_t>(k + l + 2 * i + 1)] = p.tau0[i];
  }

  ClpSimplex& clp = I.clp;
  clp.loadProblem(cols, rows, I.start.data(), I.index.data(), I.value.data(), I.col_lo.data(), I.col_hi.data(),
                  I.obj.data(), I.row_lo.data(), I.row_hi.data());
  // No scaling: the rows are already in N and N m of similar size, and CLP's geometric scaling took a third
  // of the time of a 10-module solve (perf, benchmarks/contact_statics_bench.cpp).
  clp.scaling(0);
  clp.setPrimalTolerance(I.tolerance);
  clp.setDualTolerance(I.tolerance);
  clp.setLogLevel(0);
  TorqueLpSolution& sol = I.sol;
  sol.warm = I.basis_rows == rows && I.basis_cols == cols;
  if (sol.warm) clp.copyinStatus(I.basis.data());
  // From the previous optimal basis the dual simplex repairs what changed (the bounds τ0 and the columns);
  // from the slack basis the primal simplex was faster on 10-module cases (benchmarks/contact_statics_bench).
  if (sol.warm)
    clp.dual();
  else
    clp.primal();
  int status = clp.status();
  sol.iterations = clp.numberIterations();
  if (status != 0 && status != 1) {
    // Neither optimal nor proven infeasible from this start: once more from the slack basis, with primal.
    clp.allSlackBasis(true);
    clp.primal();
    status = clp.status();
    sol.iterations += clp.numberIterations();
  }
  if (status == 0) {
    sol.status = TorqueLpStatus::Optimal;
    const double* x = clp.primalColumnSolution();
    sol.x = Eigen::Map<const Eigen::VectorXd>(x + 1, m);
    sol.s = x[0];
    sol.tau.noalias() = p.A * sol.x;
    sol.tau += p.tau0;
    // Row duals of a minimization: <= 0 on an active <= row. The s column's reduced cost is
    // 1 + Σ r_i (y_i+ + y_i-) = 0 when s is basic, so w_i = -r_i (y_i+ + y_i-) sums to 1.
    const double* y = clp.dualRowSolution();
    sol.weight.resize(n);
    for (int i = 0; i < n; ++i) sol.weight[i] = std::max(0.0, -p.rating[i] * (y[k + l + 2 * i] + y[k + l + 2 * i + 1]));
    I.basis.assign(clp.statusArray(), clp.statusArray() + rows + cols);
    I.basis_rows = rows;
    I.basis_cols = cols;
  } else {
    sol.status = status == 1 ? TorqueLpStatus::Infeasible : TorqueLpStatus::Failed;
    sol.s = std::numeric_limits<double>::infinity();
    sol.x.resize(0);
    sol.tau.resize(0);
    sol.weight.resize(0);
    // The last basis of an infeasibility proof is still a fair start for the next, similar problem
    // (a trajectory through instants that tip); after a failure start afresh.
    if (status == 1) {
      I.basis.assign(clp.statusArray(), clp.statusArray() + rows + cols);
      I.basis_rows = rows;
      I.basis_cols = cols;
    } else {
      I.basis_rows = I.basis_cols = -1;
    }
  }
  return sol;
}

}  // namespace m2r::dynamics::detail
