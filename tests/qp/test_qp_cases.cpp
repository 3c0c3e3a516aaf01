// Degenerate, infeasible and invalid problems; warm start; the iteration cap; allocations;
// the Eigen::Dynamic host instantiation.
#include <gtest/gtest.h>

#include <random>

#include "ik_shaped_qp.hpp"
#include "qp_oracle.hpp"
#include "support/alloc_counter.hpp"

namespace prescient::qp::test {
namespace {

template <class Qp>
void expectKkt(const typename Qp::Problem& p, const typename Qp::Solution& s, double tol = 1e-8) {
  const DenseQp d = toDense<Qp>(p);
  const KktResiduals r = kktResiduals(d, Eigen::VectorXd(s.x), allMultipliers<Qp>(s));
  EXPECT_LE(r.stationarity, tol);
  EXPECT_LE(r.primal, tol);
  EXPECT_LE(r.complementarity, tol);
  EXPECT_LE(r.dual_sign, tol);
}

// ---- degeneracy ----------------------------------------------------------------------------

TEST(QpDegenerate, DuplicateScaledAndMirroredRowsGiveTheSameOptimum) {
  // A random problem, then the same problem with each general row repeated three ways: an exact
  // duplicate, a mirrored copy (-a, [-u, -l]) and a scaled copy (2a, [2l, 2u]). The optimum must
  // not move; the brute-force optimum of the original problem is the oracle.
  using Small = ActiveSetQp<5, 1, 3>;
  using Big = ActiveSetQp<5, 1, 12>;
  std::mt19937_64 rng(11);
  Small small;
  Big big;
  Small::Problem ps;
  Small::Solution ss;
  Big::Problem pb;
  Big::Solution sb;
  int with_duplicate_active = 0;
  for (int trial = 0; trial < 300; ++trial) {
    randomFeasibleQp<Small>(rng, ps, 0.1, 0.2 + 0.01 * trial);
    pb.H = ps.H;
    pb.g = ps.g;
    pb.Aeq = ps.Aeq;
    pb.beq = ps.beq;
    pb.lb = ps.lb;
    pb.ub = ps.ub;
    for (int i = 0; i < 3; ++i) {
      pb.A.row(i) = ps.A.row(i);
      pb.lA(i) = ps.lA(i);
      pb.uA(i) = ps.uA(i);
      pb.A.row(3 + i) = ps.A.row(i);
      pb.lA(3 + i) = ps.lA(i);
      pb.uA(3 + i) = ps.uA(i);
      pb.A.row(6 + i) = -ps.A.row(i);
      pb.lA(6 + i) = -ps.uA(i);
      pb.uA(6 + i) = -ps.lA(i);
      pb.A.row(9 + i) = 2.0 * ps.A.row(i);
      pb.lA(9 + i) = 2.0 * ps.lA(i);
      pb.uA(9 + i) = 2.0 * ps.uA(i);
    }
    ASSERT_EQ(small.solve(ps, ss), Status::kOptimal);
    ASSERT_EQ(big.solve(pb, sb), Status::kOptimal) << "trial " << trial;
    const double f_best = bruteForceOptimum(toDense<Small>(ps));
    EXPECT_NEAR(sb.objective, f_best, 1e-9 * (1.0 + std::fabs(f_best))) << "trial " << trial;
    EXPECT_LE((sb.x - ss.x).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
    expectKkt<Big>(pb, sb);
    for (int i = 0; i < 3; ++i) with_duplicate_active += (ss.side(1 + 5 + i) != ActiveSide::kInactive);
  }
  EXPECT_GT(with_duplicate_active, 100);  // the duplicated rows were active often
}

TEST(QpDegenerate, RedundantRowsThroughOneVertex) {
  // min 1/2 |x - (3, 3)|^2  s.t.  x1 <= 1, x2 <= 1, x1 + x2 <= 2, x1 - x2 <= 0, 2 x1 + x2 <= 3,
  // x1 + 2 x2 <= 3: six rows through the optimum (1, 1) in two dimensions.
  using Qp = ActiveSetQp<2, 0, 6>;
  Qp qp;
  Qp::Problem p;
  Qp::Solution s;
  p.H.setIdentity();
  p.g << -3.0, -3.0;
  p.lb.setConstant(-kInf);
  p.ub.setConstant(kInf);
  p.A << 1, 0, 0, 1, 1, 1, 1, -1, 2, 1, 1, 2;
  p.lA.setConstant(-kInf);
  p.uA << 1, 1, 2, 0, 3, 3;
  ASSERT_EQ(qp.solve(p, s), Status::kOptimal);
  EXPECT_NEAR(s.x(0), 1.0, 1e-12);
  EXPECT_NEAR(s.x(1), 1.0, 1e-12);
  EXPECT_NEAR(s.objective, 0.5 * 8.0 - 9.0, 1e-12);
  EXPECT_LE(s.active_count, 2);  // a basis, not every touching row
  expectKkt<Qp>(p, s, 1e-12);
  // Warm-started on the same data: still optimal, one iteration.
  ASSERT_EQ(qp.solve(p, s), Status::kOptimal);
  EXPECT_EQ(s.iterations, 1);
}

TEST(QpDegenerate, EqualBoundsAreEqualities) {
  // Fixed variable (lb = ub) and a general row with lA = uA: sign-free multipliers.
  using Qp = ActiveSetQp<3, 0, 2>;
  Qp qp;
  Qp::Problem p;
  Qp::Solution s;
  p.H.setIdentity();
  p.g << -1.0, 2.0, -3.0;
  p.lb << 0.5, -kInf, -kInf;
  p.ub << 0.5, kInf, kInf;
  p.A << 0, 1, 1, 1, 0, -1;
  p.lA << 1.0, -kInf;
  p.uA << 1.0, 10.0;
  ASSERT_EQ(qp.solve(p, s), Status::kOptimal);
  EXPECT_NEAR(s.x(0), 0.5, 1e-14);
  EXPECT_NEAR(s.x(1) + s.x(2), 1.0, 1e-14);
  EXPECT_EQ(s.side(0), ActiveSide::kEquality);
  EXPECT_EQ(s.side(3), ActiveSide::kEquality);
  // Oracle: x1 + x2 = 1 minimising 1/2 (x1^2 + x2^2) + 2 x1 - 3 x2 -> x1 = -2, x2 = 3.
  EXPECT_NEAR(s.x(1), -2.0, 1e-12);
  EXPECT_NEAR(s.x(2), 3.0, 1e-12);
  // The multiplier of the fixed variable is -(x0 + g0) = 0.5 (positive even though "lower" = "upper").
  EXPECT_NEAR(s.z_bound(0), 0.5, 1e-12);
  expectKkt<Qp>(p, s, 1e-12);
}

TEST(QpDegenerate, RankDeficientConsistentEqualities) {
  // Aeq = [r0; r1; r0 + r1; r0] with consistent right-hand sides; the oracle is the same
  // problem with only [r0; r1].
  using Full = ActiveSetQp<6, 4, 3>;
  using Reduced = ActiveSetQp<6, 2, 3>;
  std::mt19937_64 rng(5);
  Full full;
  Reduced reduced;
  Full::Problem pf;
  Full::Solution sf;
  Reduced::Problem pr;
  Reduced::Solution sr;
  for (int trial = 0; trial < 200; ++trial) {
    randomFeasibleQp<Reduced>(rng, pr, 0.1, 0.1 + 0.02 * trial);
    pf.H = pr.H;
    pf.g = pr.g;
    pf.lb = pr.lb;
    pf.ub = pr.ub;
    pf.A = pr.A;
    pf.lA = pr.lA;
    pf.uA = pr.uA;
    pf.Aeq.row(0) = pr.Aeq.row(0);
    pf.Aeq.row(1) = pr.Aeq.row(1);
    pf.Aeq.row(2) = pr.Aeq.row(0) + pr.Aeq.row(1);
    pf.Aeq.row(3) = pr.Aeq.row(0);
    pf.beq << pr.beq(0), pr.beq(1), pr.beq(0) + pr.beq(1), pr.beq(0);
    ASSERT_EQ(reduced.solve(pr, sr), Status::kOptimal);
    ASSERT_EQ(full.solve(pf, sf), Status::kOptimal) << "trial " << trial;
    EXPECT_LE((sf.x - sr.x).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    EXPECT_NEAR(sf.objective, sr.objective, 1e-9 * (1.0 + std::fabs(sr.objective)));
    expectKkt<Full>(pf, sf);
  }
}

TEST(QpDegenerate, DependentEqualitiesAndFixedBoundsMoreThanN) {
  // More equality-type rows than variables (the setup's one-at-a-time path).
  using Qp = ActiveSetQp<2, 3, 0>;
  Qp qp;
  Qp::Problem p;
  Qp::Solution s;
  p.H.setIdentity();
  p.g << 1.0, 1.0;
  p.Aeq << 1, 0, 0, 1, 1, 1;
  p.beq << 1, 2, 3;
  p.lb << 1, 2;
  p.ub << 1, 2;
  ASSERT_EQ(qp.solve(p, s), Status::kOptimal);
  EXPECT_NEAR(s.x(0), 1.0, 1e-14);
  EXPECT_NEAR(s.x(1), 2.0, 1e-14);
  expectKkt<Qp>(p, s, 1e-12);
}

// ---- infeasibility -------------------------------------------------------------------------

TEST(QpInfeasible, SmallContradictions) {
  using Qp = ActiveSetQp<2, 2, 2>;
  Qp qp;
  Qp::Problem base;
  Qp::Solution s;
  base.H.setIdentity();
  base.g.setZero();
  base.Aeq.setZero();  // 0 x = 0: trivially consistent, dependent rows
  base.beq.setZero();
  base.lb.setConstant(-kInf);
  base.ub.setConstant(kInf);
  base.A.setZero();
  base.lA.setConstant(-kInf);
  base.uA.setConstant(kInf);
  {  // the trivial problem is fine
    ASSERT_EQ(qp.solve(base, s), Status::kOptimal);
  }
  {  // 0 <= x <= 1, x1 + x2 >= 3
    Qp::Problem p = base;
    p.lb.setZero();
    p.ub.setOnes();
    p.A.row(0) << 1, 1;
    p.lA(0) = 3.0;
    EXPECT_EQ(qp.solve(p, s), Status::kInfeasible);
  }
  {  // x1 + x2 = 5, x <= 1
    Qp::Problem p = base;
    p.Aeq.row(0) << 1, 1;
    p.beq(0) = 5.0;
    p.ub.setOnes();
    EXPECT_EQ(qp.solve(p, s), Status::kInfeasible);
  }
  {  // x1 - x2 >= 1 and x2 - x1 >= 1
    Qp::Problem p = base;
    p.A << 1, -1, -1, 1;
    p.lA << 1, 1;
    EXPECT_EQ(qp.solve(p, s), Status::kInfeasible);
  }
  {  // inconsistent dependent equalities: x1 + x2 = 1 and x1 + x2 = 2
    Qp::Problem p = base;
    p.Aeq << 1, 1, 1, 1;
    p.beq << 1, 2;
    EXPECT_EQ(qp.solve(p, s), Status::kInfeasible);
  }
  {  // 0 x = 1
    Qp::Problem p = base;
    p.beq(0) = 1.0;
    EXPECT_EQ(qp.solve(p, s), Status::kInfeasible);
  }
  {  // after all that, a feasible problem on the same object still solves (warm state reset)
    Qp::Problem p = base;
    p.g << -1, -1;
    p.ub.setConstant(0.25);
    ASSERT_EQ(qp.solve(p, s), Status::kOptimal);
    EXPECT_NEAR(s.x(0), 0.25, 1e-14);
  }
}

TEST(QpInfeasible, RandomIkSizedProblemsWithAnImpossibleRow) {
  // A random feasible problem plus one row that asks for more than the box allows:
  //   sum_j |a_j| max(|lb_j|, |ub_j|) + 1 <= a^T x  is impossible within the bounds.
  using Qp = ActiveSetQp<38, 13, 40>;
  std::mt19937_64 rng(99);
  Qp qp;
  Qp::Problem p;
  Qp::Solution s;
  for (int trial = 0; trial < 200; ++trial) {
    randomFeasibleQp<Qp>(rng, p, 0.0, 0.05 + 0.01 * trial);
    const int row = trial % 40;
    double reach = 0.0;
    for (int j = 0; j < 38; ++j) reach += std::fabs(p.A(row, j)) * std::max(std::fabs(p.lb(j)), std::fabs(p.ub(j)));
    p.lA(row) = reach + 1.0;
    p.uA(row) = kInf;
    EXPECT_EQ(qp.solve(p, s), Status::kInfeasible) << "trial " << trial;
  }
}

// ---- input checking ------------------------------------------------------------------------

TEST(QpInput, InvalidDataIsReportedNotSolved) {
  using Qp = ActiveSetQp<3, 1, 2>;
  std::mt19937_64 rng(3);
  Qp qp;
  Qp::Problem good;
  Qp::Solution s;
  randomFeasibleQp<Qp>(rng, good);
  ASSERT_EQ(qp.solve(good, s), Status::kOptimal);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto expectInvalid = [&](auto&& edit) {
    Qp::Problem p = good;
    edit(p);
    EXPECT_EQ(qp.solve(p, s), Status::kInvalidInput);
  };
  expectInvalid([&](Qp::Problem& p) { p.H(1, 0) = nan; });
  expectInvalid([&](Qp::Problem& p) { p.g(2) = nan; });
  expectInvalid([&](Qp::Problem& p) { p.A(1, 1) = kInf; });
  expectInvalid([&](Qp::Problem& p) { p.Aeq(0, 2) = nan; });
  expectInvalid([&](Qp::Problem& p) { p.beq(0) = kInf; });
  expectInvalid([&](Qp::Problem& p) { p.lb(0) = nan; });
  expectInvalid([&](Qp::Problem& p) { p.uA(1) = nan; });
  expectInvalid([&](Qp::Problem& p) { p.lb(1) = p.ub(1) + 1.0; });
  expectInvalid([&](Qp::Problem& p) { p.lA(0) = p.uA(0) + 1e-6; });
  expectInvalid([&](Qp::Problem& p) { p.lb(2) = kInf; });
  expectInvalid([&](Qp::Problem& p) { p.uA(0) = -1e30; });
  expectInvalid([&](Qp::Problem& p) { p.H = -p.H; });                      // negative definite
  expectInvalid([&](Qp::Problem& p) { p.H.setZero(); p.H(0, 0) = 1.0; });  // singular
  // The solver object is still usable.
  EXPECT_EQ(qp.solve(good, s), Status::kOptimal);
}

TEST(QpInput, InfiniteAndHugeBoundsAreAbsent) {
  using Qp = ActiveSetQp<6, 1, 4>;
  std::mt19937_64 rng(17);
  Qp qp;
  qp.settings().warm_start = false;
  Qp::Problem p;
  Qp::Solution s_inf, s_huge;
  for (int trial = 0; trial < 60; ++trial) {
    randomFeasibleQp<Qp>(rng, p, 0.4, 0.5);
    ASSERT_EQ(qp.solve(p, s_inf), Status::kOptimal);
    Qp::Problem q = p;
    for (int j = 0; j < 6; ++j) {
      if (std::isinf(q.lb(j))) q.lb(j) = -1e20;
      if (std::isinf(q.ub(j))) q.ub(j) = 3e25;
    }
    for (int j = 0; j < 4; ++j) {
      if (std::isinf(q.lA(j))) q.lA(j) = -1e300;
      if (std::isinf(q.uA(j))) q.uA(j) = 1e20;
    }
    ASSERT_EQ(qp.solve(q, s_huge), Status::kOptimal);
    EXPECT_EQ(s_inf.x, s_huge.x);
    EXPECT_EQ(s_inf.active_count, s_huge.active_count);
    const double f_best = bruteForceOptimum(toDense<Qp>(p));
    EXPECT_NEAR(s_inf.objective, f_best, 1e-9 * (1.0 + std::fabs(f_best)));
  }
}

// ---- iteration cap -------------------------------------------------------------------------

TEST(QpIterationLimit, ReturnsTheLastDualFeasibleIterate) {
  using Qp = ActiveSetQp<38, 13, 40>;
  std::mt19937_64 rng(23);
  Qp qp;
  qp.settings().warm_start = false;
  Qp::Problem p;
  Qp::Solution s;
  int limited = 0;
  for (int trial = 0; trial < 50; ++trial) {
    randomFeasibleQp<Qp>(rng, p, 0.1, 1.0);
    qp.settings().max_iterations = 1000;
    ASSERT_EQ(qp.solve(p, s), Status::kOptimal);
    const int needed = s.iterations;
    qp.settings().max_iterations = needed / 2;
    if (needed < 4) continue;
    ASSERT_EQ(qp.solve(p, s), Status::kIterationLimit);
    ++limited;
    EXPECT_LE(s.iterations, needed / 2);
    ASSERT_TRUE(s.x.allFinite());
    // The iterate is dual feasible: x = x(lambda) satisfies stationarity with right-signed
    // multipliers; only primal feasibility is missing (and reported).
    const DenseQp d = toDense<Qp>(p);
    const KktResiduals r = kktResiduals(d, Eigen::VectorXd(s.x), allMultipliers<Qp>(s));
    EXPECT_LE(r.stationarity, 1e-8);
    EXPECT_LE(r.dual_sign, 1e-8);
    EXPECT_NEAR(r.primal, s.primal_residual, 1e-12);
    EXPECT_GT(s.primal_residual, 0.0);
  }
  EXPECT_GT(limited, 40);
}

// ---- warm start ----------------------------------------------------------------------------

TEST(QpWarmStart, DriftingIkProblemSameAnswerFewerIterations) {
  using Gen = DriftingIkQp<38>;
  using Qp = Gen::Qp;
  Gen gen(7);
  Qp warm;
  Qp cold;
  cold.settings().warm_start = false;
  Qp::Problem p;
  Qp::Solution sw, sc;
  long it_warm = 0, it_cold = 0;
  for (int tick = 0; tick < 400; ++tick) {
    gen.tick(p);
    ASSERT_EQ(warm.solve(p, sw), Status::kOptimal) << "tick " << tick;
    ASSERT_EQ(cold.solve(p, sc), Status::kOptimal) << "tick " << tick;
    EXPECT_LE((sw.x - sc.x).cwiseAbs().maxCoeff(), 1e-9) << "tick " << tick;
    EXPECT_NEAR(sw.objective, sc.objective, 1e-10 * (1.0 + std::fabs(sc.objective)));
    if (tick > 0) {
      it_warm += sw.iterations;
      it_cold += sc.iterations;
    }
  }
  std::printf("iterations per solve: warm %.2f, cold %.2f\n", it_warm / 399.0, it_cold / 399.0);
  EXPECT_LT(it_warm * 4, it_cold);
  // Same data twice: the second, warm solve only confirms the active set.
  ASSERT_EQ(warm.solve(p, sw), Status::kOptimal);
  EXPECT_EQ(sw.iterations, 1);
  EXPECT_LE((sw.x - sc.x).cwiseAbs().maxCoeff(), 1e-12);
  // resetWarmStart forgets it.
  warm.resetWarmStart();
  ASSERT_EQ(warm.solve(p, sw), Status::kOptimal);
  EXPECT_EQ(sw.iterations, sc.iterations);
}

TEST(QpWarmStart, ResolveReusesFactorsForNewGradientAndBounds) {
  // Same H, Aeq, A; new g, beq and bounds: resolve() must agree with a fresh cold solve.
  using Qp = ActiveSetQp<38, 13, 40>;
  std::mt19937_64 rng(77);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Qp reuse;
  Qp fresh;
  fresh.settings().warm_start = false;
  Qp::Problem p;
  Qp::Solution sr, sf;
  long it_reuse = 0, it_fresh = 0;
  for (int trial = 0; trial < 40; ++trial) {
    randomFeasibleQp<Qp>(rng, p, 0.1, 0.05 + 0.02 * trial);
    ASSERT_EQ(reuse.solve(p, sr), Status::kOptimal);
    for (int step = 0; step < 10; ++step) {
      for (int j = 0; j < 38; ++j) p.g(j) += 0.05 * gauss(rng);
      for (int j = 0; j < 38; ++j) {  // widen the box a little: the problem stays feasible
        p.lb(j) -= 0.01 * std::fabs(gauss(rng));
        p.ub(j) += 0.01 * std::fabs(gauss(rng));
      }
      ASSERT_EQ(reuse.resolve(p, sr), Status::kOptimal);
      ASSERT_EQ(fresh.solve(p, sf), Status::kOptimal);
      EXPECT_LE((sr.x - sf.x).cwiseAbs().maxCoeff(), 1e-9);
      expectKkt<Qp>(p, sr);
      it_reuse += sr.iterations;
      it_fresh += sf.iterations;
    }
  }
  EXPECT_LT(it_reuse * 3, it_fresh);
}

// ---- allocations ---------------------------------------------------------------------------

TEST(QpAllocations, SolveNeverAllocates) {
  using Qp = ActiveSetQp<38, 13, 40>;
  std::mt19937_64 rng(31);
  Qp qp;
  std::vector<Qp::Problem> problems(60);
  for (std::size_t i = 0; i < problems.size(); ++i) {
    randomFeasibleQp<Qp>(rng, problems[i], 0.15, 0.01 + 0.05 * static_cast<double>(i));
    Qp::Problem& p = problems[i];
    if (i % 10 == 9) {  // some infeasible ones
      p.lA(0) = 1e6;
      p.uA(0) = kInf;
    }
    if (i % 10 == 8) {  // more equality-type rows than variables: x = 0 is the only point
      p.lb.setZero();
      p.ub.setZero();
      p.beq.setZero();
      p.lA = p.lA.cwiseMin(0.0);
      p.uA = p.uA.cwiseMax(0.0);
    }
  }
  using Gen = DriftingIkQp<38>;
  Gen gen(3);
  Qp::Problem drifting;
  Qp::Solution s;
  int statuses[5] = {0, 0, 0, 0, 0};
  {
    prescient::test::CountingScope count;
    Eigen::internal::set_is_malloc_allowed(false);
    for (std::size_t i = 0; i < problems.size(); ++i) {
      const Status st = qp.solve(problems[i], s);
      statuses[static_cast<int>(st)]++;
      if (st != Status::kOptimal) std::printf("problem %zu: %s\n", i, toString(st));
    }
    for (int tick = 0; tick < 100; ++tick) {
      gen.tick(drifting);
      statuses[static_cast<int>(qp.solve(drifting, s))]++;
    }
    for (int k = 0; k < 20; ++k) {
      drifting.g *= 0.9;
      statuses[static_cast<int>(qp.resolve(drifting, s))]++;
    }
    qp.settings().max_iterations = 2;
    statuses[static_cast<int>(qp.solve(problems[0], s))]++;
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(count.allocations(), 0u);
  }
  EXPECT_GT(statuses[static_cast<int>(Status::kOptimal)], 100);
  EXPECT_EQ(statuses[static_cast<int>(Status::kInfeasible)], 6);
  EXPECT_EQ(statuses[static_cast<int>(Status::kIterationLimit)], 1);
}

// ---- host instantiation --------------------------------------------------------------------

TEST(QpDynamic, DynamicSizesMatchFixedSizes) {
  using Fixed = ActiveSetQp<7, 2, 5>;
  using Dyn = ActiveSetQp<Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;
  std::mt19937_64 rng(41);
  Fixed fixed;
  Dyn dyn;
  dyn.init(7, 2, 5);
  Fixed::Problem pf;
  Fixed::Solution sf;
  Dyn::Problem pd;
  Dyn::Solution sd;
  pd.resize(7, 2, 5);
  sd.resize(7, 2, 5);
  for (int trial = 0; trial < 300; ++trial) {
    randomFeasibleQp<Fixed>(rng, pf, 0.15, 0.1 + 0.01 * trial);
    pd.H = pf.H;
    pd.g = pf.g;
    pd.Aeq = pf.Aeq;
    pd.beq = pf.beq;
    pd.lb = pf.lb;
    pd.ub = pf.ub;
    pd.A = pf.A;
    pd.lA = pf.lA;
    pd.uA = pf.uA;
    const Status a = fixed.solve(pf, sf);
    const Status b = dyn.solve(pd, sd);
    ASSERT_EQ(a, Status::kOptimal);
    ASSERT_EQ(b, Status::kOptimal);
    EXPECT_LE((Eigen::VectorXd(sf.x) - sd.x).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(sf.active_count, sd.active_count);
    expectKkt<Dyn>(pd, sd);
  }
  // Wrong-sized data is invalid input, not a crash.
  Dyn::Problem wrong;
  wrong.resize(6, 2, 5);
  EXPECT_EQ(dyn.solve(wrong, sd), Status::kInvalidInput);
  Dyn::Solution unsized;  // a Solution not resized to the solver is refused, not written past
  EXPECT_EQ(dyn.solve(pd, unsized), Status::kInvalidInput);
}

TEST(QpStatus, Names) {
  EXPECT_STREQ(toString(Status::kOptimal), "optimal");
  EXPECT_STREQ(toString(Status::kInfeasible), "infeasible");
  EXPECT_STREQ(toString(Status::kIterationLimit), "iteration_limit");
  EXPECT_STREQ(toString(Status::kNumericalFailure), "numerical_failure");
  EXPECT_STREQ(toString(Status::kInvalidInput), "invalid_input");
}

}  // namespace
}  // namespace prescient::qp::test
