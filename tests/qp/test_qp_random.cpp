// Random feasible strictly convex QPs: KKT residuals from the data, a dense KKT solve on the
// reported active set, and brute-force active-set enumeration on small sizes.
#include <gtest/gtest.h>

#include <random>

#include "qp_oracle.hpp"

namespace prescient::qp::test {
namespace {

// The IK's shape: n = 38, 13 equalities, 38 bounds, 40 general rows.
using IkQp = ActiveSetQp<38, 13, 40>;

TEST(QpRandom, TenThousandIkSizedProblemsMeetKktAndDenseOracle) {
  std::mt19937_64 rng(20261213);
  // Two solver objects: one always cold, one warm-started from the previous (unrelated)
  // problem's active set, which exercises dropping a wrong initial working set.
  IkQp cold;
  cold.settings().warm_start = false;
  IkQp warm;
  IkQp::Problem p;
  IkQp::Solution s;
  int active_total = 0;
  int histogram[5] = {0, 0, 0, 0, 0};  // active inequalities: 0-4, 5-9, 10-14, 15-19, 20+
  double worst_stat = 0, worst_primal = 0, worst_comp = 0, worst_sign = 0, worst_x = 0, worst_obj = 0;
  constexpr int kProblems = 10000;
  for (int trial = 0; trial < kProblems; ++trial) {
    // Gradients from mild to strong: from a few active inequalities to a near-vertex.
    randomFeasibleQp<IkQp>(rng, p, 0.15, 0.002 * (1 + trial % 500));
    IkQp& solver = (trial % 2 == 0) ? cold : warm;
    const Status st = solver.solve(p, s);
    ASSERT_EQ(st, Status::kOptimal) << "trial " << trial;
    const DenseQp d = toDense<IkQp>(p);
    const Eigen::VectorXd x = s.x;
    const KktResiduals r = kktResiduals(d, x, allMultipliers<IkQp>(s));
    worst_stat = std::max(worst_stat, r.stationarity);
    worst_primal = std::max(worst_primal, r.primal);
    worst_comp = std::max(worst_comp, r.complementarity);
    worst_sign = std::max(worst_sign, r.dual_sign);
    ASSERT_LE(r.stationarity, 1e-8) << "trial " << trial;
    ASSERT_LE(r.primal, 1e-8) << "trial " << trial;
    ASSERT_LE(r.complementarity, 1e-8) << "trial " << trial;
    ASSERT_LE(r.dual_sign, 1e-8) << "trial " << trial;
    // The oracle: the test's own dense KKT solve on the reported active set.
    Eigen::VectorXd x_kkt;
    ASSERT_TRUE(denseKktSolve(d, reportedActiveSet<IkQp>(d, s), x_kkt)) << "trial " << trial;
    const double f_kkt = objective(d, x_kkt);
    worst_x = std::max(worst_x, (x_kkt - x).cwiseAbs().maxCoeff());
    worst_obj = std::max(worst_obj, std::fabs(f_kkt - s.objective) / (1.0 + std::fabs(f_kkt)));
    ASSERT_LE((x_kkt - x).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    ASSERT_LE(std::fabs(f_kkt - s.objective), 1e-9 * (1.0 + std::fabs(f_kkt))) << "trial " << trial;
    ASSERT_NEAR(objective(d, x), s.objective, 1e-9 * (1.0 + std::fabs(f_kkt)));
    active_total += s.active_count;
    histogram[std::min(4, (s.active_count - 13) / 5)]++;
  }
  std::printf("mean active set %.1f (13 equalities); worst stationarity %.2e primal %.2e complementarity %.2e "
              "sign %.2e |x - x_kkt| %.2e rel objective %.2e\n",
              static_cast<double>(active_total) / kProblems, worst_stat, worst_primal, worst_comp, worst_sign, worst_x,
              worst_obj);
  std::printf("active inequalities 0-4: %d, 5-9: %d, 10-14: %d, 15-19: %d, 20+: %d\n", histogram[0], histogram[1],
              histogram[2], histogram[3], histogram[4]);
  // The generator must actually produce active inequalities, or the test proves little.
  EXPECT_GT(histogram[0], 500);
  EXPECT_GT(histogram[2] + histogram[3], 2000);
  EXPECT_GT(histogram[4], 500);
}

template <int N, int NEq, int NIneq>
void bruteForceCompare(std::uint64_t seed, int problems, double inf_fraction) {
  using Qp = ActiveSetQp<N, NEq, NIneq>;
  std::mt19937_64 rng(seed);
  Qp solver;
  typename Qp::Problem p;
  typename Qp::Solution s;
  for (int trial = 0; trial < problems; ++trial) {
    randomFeasibleQp<Qp>(rng, p, inf_fraction, 0.1 + 0.2 * (trial % 20));
    const Status st = solver.solve(p, s);
    ASSERT_EQ(st, Status::kOptimal) << "trial " << trial;
    const DenseQp d = toDense<Qp>(p);
    Eigen::VectorXd x_best;
    const double f_best = bruteForceOptimum(d, &x_best);
    ASSERT_TRUE(std::isfinite(f_best));
    ASSERT_NEAR(s.objective, f_best, 1e-9 * (1.0 + std::fabs(f_best))) << "trial " << trial;
    ASSERT_LE((x_best - Eigen::VectorXd(s.x)).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
  }
}

TEST(QpRandom, BruteForceEnumerationSmall) {
  bruteForceCompare<4, 1, 3>(7, 1500, 0.15);
  bruteForceCompare<3, 0, 4>(8, 1500, 0.3);
  bruteForceCompare<5, 2, 3>(9, 500, 0.1);
}

}  // namespace
}  // namespace prescient::qp::test
