// The clairvoyant smooth floor's QP (hil/replay/clairvoyant.hpp) against an
// independent oracle: the same problem written out densely from its
// definition and solved by the project's dual active-set QP (a different
// method: Goldfarb-Idnani), on small instances with many active rows; plus
// the KKT conditions and weak duality checked on the result itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "prescient/qp/active_set_qp.hpp"
#include "replay/clairvoyant.hpp"

namespace {

using prescient::hil::ClairvoyantAxis;
using prescient::hil::solveClairvoyant;

// A reference with a jump the bounds cannot follow, noise, and fractional
// sample weights (as rmsSeen's interpolation gives when t - tau_b is off the grid).
ClairvoyantAxis instance(unsigned seed, int total, int first, int h, double step, double second) {
  std::mt19937 g(seed);
  std::normal_distribution<double> noise(0, 0.004);
  std::uniform_real_distribution<double> f(0, 1);
  ClairvoyantAxis p;
  for (int j = 0; j < first; ++j) p.fixed.push_back(0.002 * j);  // feasible: slope within the step bound, no curvature
  p.last = total - 1;
  p.max_step = step;
  p.h = h;
  p.max_second_difference = second;
  p.accel_from = 1 + h;
  for (int j = 0; j < total; ++j) {
    const double target = (j < total / 2 ? 0.0 : 0.12) + 0.03 * std::sin(0.4 * j) + noise(g);
    ClairvoyantAxis::Sample s;
    if (j + 1 < total && seed % 2 == 1) {
      const double w = 0.2 * f(g);  // off the grid
      s = {j, j + 1, 1 - w, w, target};
    } else {
      s = {j, j, 1.0, 0.0, target};
    }
    p.samples.push_back(s);
  }
  return p;
}

struct Oracle {
  Eigen::VectorXd x;  // the whole series
  double cost;
};

// The same QP written densely from the definition in clairvoyant.hpp.
Oracle dense(const ClairvoyantAxis& p) {
  using Qp = prescient::qp::ActiveSetQp<Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;
  const int first = p.first(), total = p.last + 1, n = total - first;
  // Rows over the whole series, then the fixed columns moved to the bounds.
  std::vector<Eigen::VectorXd> rows;
  std::vector<double> bound;
  for (int j = std::max(first, 1); j < total; ++j) {
    Eigen::VectorXd r = Eigen::VectorXd::Zero(total);
    r(j) = 1;
    r(j - 1) = -1;
    rows.push_back(r);
    bound.push_back(p.max_step);
  }
  for (int k = p.h; k + p.h < total; ++k) {
    if (k < p.accel_from || k + p.h < first) continue;
    Eigen::VectorXd r = Eigen::VectorXd::Zero(total);
    r(k + p.h) += 1;
    r(k) -= 2;
    r(k - p.h) += 1;
    rows.push_back(r);
    bound.push_back(p.max_second_difference);
  }
  Eigen::VectorXd fixed = Eigen::VectorXd::Zero(total);
  for (int j = 0; j < first; ++j) fixed(j) = p.fixed[j];
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(static_cast<int>(p.samples.size()), total);
  Eigen::VectorXd b(static_cast<int>(p.samples.size()));
  for (std::size_t i = 0; i < p.samples.size(); ++i) {
    W(static_cast<int>(i), p.samples[i].j0) += p.samples[i].w0;
    W(static_cast<int>(i), p.samples[i].j1) += p.samples[i].w1;
    b(static_cast<int>(i)) = p.samples[i].b;
  }
  const Eigen::MatrixXd Wf = W.rightCols(n);
  const Eigen::VectorXd bf = b - W * fixed;
  const int m = static_cast<int>(rows.size());
  Qp solver;
  solver.init(n, 0, m);
  Qp::Problem qp;
  qp.resize(n, 0, m);
  qp.H = Wf.transpose() * Wf;
  qp.g = -Wf.transpose() * bf;
  qp.lb.setConstant(-1e30);
  qp.ub.setConstant(1e30);
  for (int r = 0; r < m; ++r) {
    qp.A.row(r) = rows[r].tail(n).transpose();
    const double d = rows[r].head(first).dot(fixed.head(first));
    qp.lA(r) = -bound[r] - d;
    qp.uA(r) = bound[r] - d;
  }
  Qp::Solution s;
  s.resize(n, 0, m);
  solver.settings().max_iterations = 10000;
  EXPECT_EQ(solver.solve(qp, s), prescient::qp::Status::kOptimal);
  Oracle o;
  o.x = fixed;
  o.x.tail(n) = s.x;
  o.cost = (W * o.x - b).squaredNorm();
  return o;
}

class ClairvoyantQp : public ::testing::TestWithParam<unsigned> {};

TEST_P(ClairvoyantQp, MatchesTheDenseActiveSetOracle) {
  const unsigned seed = GetParam();
  // Bounds tight enough that the jump is followed at the step or the second-difference limit.
  const ClairvoyantAxis p = instance(seed, 60, 10, 1 + static_cast<int>(seed % 3), 0.006 + 0.002 * (seed % 2), 0.002 + 0.001 * (seed % 4));
  const auto r = solveClairvoyant(p);
  const Oracle o = dense(p);
  EXPECT_TRUE(r.polished) << "seed " << seed << " polish iterations " << r.polish_iterations << " admm " << r.iterations << " pr " << r.primal_residual << " dr " << r.dual_residual;
  EXPECT_GT(r.active_rows, 3) << "the instance must exercise the bounds";
  EXPECT_NEAR(r.cost, o.cost, 1e-10 * std::max(1.0, o.cost)) << "seed " << seed;
  for (int j = 0; j <= p.last; ++j) EXPECT_NEAR(r.x[j], o.x(j), 1e-8) << "seed " << seed << " tick " << j;
  // Weak duality and the KKT residuals of the result itself.
  EXPECT_LE(r.lower_bound, r.cost + 1e-12);
  EXPECT_NEAR(r.lower_bound, r.cost, 1e-10 * std::max(1.0, r.cost));
  EXPECT_LE(r.primal_residual, 1e-12);
  EXPECT_LE(r.dual_residual, 1e-9);
  // Feasible as defined (independently of the solver's rows).
  for (int j = p.first(); j <= p.last; ++j) EXPECT_LE(std::abs(r.x[j] - r.x[j - 1]), p.max_step + 1e-12);
  for (int k = std::max(p.accel_from, p.h); k + p.h <= p.last; ++k) {
    if (k + p.h < p.first()) continue;
    EXPECT_LE(std::abs(r.x[k + p.h] - 2 * r.x[k] + r.x[k - p.h]), p.max_second_difference + 1e-12);
  }
  for (int j = 0; j < p.first(); ++j) EXPECT_EQ(r.x[j], p.fixed[j]);
}

INSTANTIATE_TEST_SUITE_P(Seeds, ClairvoyantQp, ::testing::Range(1u, 13u));

TEST(ClairvoyantQp, WithoutActiveBoundsIsTheLeastSquaresFit) {
  ClairvoyantAxis p = instance(4, 40, 5, 2, 1.0, 1.0);  // bounds that never bind
  const auto r = solveClairvoyant(p);
  EXPECT_EQ(r.active_rows, 0);
  double fixed_cost = 0;
  for (const auto& s : p.samples) {  // weights 1 on the grid (even seed)
    if (s.j0 >= p.first()) EXPECT_NEAR(r.x[s.j0], s.b, 1e-9);
    else fixed_cost += (p.fixed[s.j0] - s.b) * (p.fixed[s.j0] - s.b);
  }
  EXPECT_NEAR(r.cost, fixed_cost, 1e-15);
}

TEST(ClairvoyantQp, UnscoredTickIsRefused) {
  ClairvoyantAxis p = instance(2, 30, 5, 2, 0.01, 0.01);
  p.samples.erase(p.samples.begin() + 20);
  EXPECT_THROW((void)solveClairvoyant(p), std::invalid_argument);
}

}  // namespace

namespace {
// Regression (the replay's first run): a tick scored only by a weight of
// rounding size makes the Hessian singular to rounding; the dual bound came out
// far above the cost. It must be refused, never reported.
TEST(ClairvoyantQp, NearlyUnscoredTickIsNotMisreported) {
  ClairvoyantAxis p = instance(2, 30, 5, 2, 0.01, 0.01);
  p.samples.back() = {p.last - 1, p.last, 1.0 - 1e-15, 1e-15, p.samples.back().b};
  p.samples[p.samples.size() - 2].j1 = p.samples[p.samples.size() - 2].j0;
  try {
    const auto r = solveClairvoyant(p);
    EXPECT_LE(r.lower_bound, r.cost * (1 + 1e-9));
  } catch (const std::runtime_error&) {
    SUCCEED();
  }
}
}  // namespace
