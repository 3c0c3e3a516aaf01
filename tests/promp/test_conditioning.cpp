// S13 basis and S19-S23 conditioning against independent dense computations.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>

#include "basis_oracle.hpp"
#include "prescient/promp/basis.hpp"
#include "prescient/promp/conditioning.hpp"

namespace {
using prescient::promp::conditionLower;
using prescient::promp::conditionScalar;
using prescient::promp::lowerTimesPhi;
using prescient::promp::symmetricFromLower;
using prescient::promp::evaluateBasis;
using prescient::promp::evaluateBasisDirect;
using prescient::promp::evaluateBasisSeries;
using prescient::promp::evaluateBasisWindow;

TEST(Basis, RecurrenceMatchesDirectFormula) {
  for (int m : {2, 5, 20, 25, 60}) {
    for (double widthFactor : {0.1, 0.3, 1.0, 3.0, 10.0}) {
      const double w = widthFactor / (m - 1);
      Eigen::VectorXd a(m), b(m);
      for (int i = 0; i <= 400; ++i) {
        const double v = -0.1 + 1.2 * i / 400.0;
        evaluateBasis(v, w, a);
        evaluateBasisDirect(v, w, b);
        ASSERT_NEAR(a.sum(), 1.0, 1e-12);
        ASSERT_LE((a - b).cwiseAbs().maxCoeff(), 1e-12) << "m " << m << " w " << w << " v " << v;
        ASSERT_GE(a.minCoeff(), 0.0);
      }
    }
  }
}

TEST(Basis, WindowOfSeventeenMatchesTheFullBasisWhenTheWidthIsAtMostTheSpacing) {
  // The S17/S18 residuals' basis: the 17 functions nearest v, normalised over
  // them, against the direct formula over all m (and 0 outside the window).
  for (int m : {17, 18, 25, 40}) {
    for (double widthFactor : {0.5, 1.0}) {
      const double w = widthFactor / (m - 1);
      Eigen::VectorXd b(m);
      Eigen::Matrix<double, 17, 1> win;
      for (int i = 0; i <= 2000; ++i) {
        const double v = -0.05 + 1.1 * i / 2000.0;
        const int lo = evaluateBasisWindow(v, w, m, win);
        ASSERT_GE(lo, 0);
        ASSERT_LE(lo, m - 17);
        evaluateBasisDirect(v, w, b);
        Eigen::VectorXd full(m);
        evaluateBasis(v, w, full);
        const double vc = v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
        for (int c = 0; c < m; ++c) {
          const bool inside = c >= lo && c < lo + 17;
          if (!inside) {  // every function left out is >= 8.5 spacings away
            ASSERT_GE(std::abs(c - vc * (m - 1)), 8.5 - 1e-9) << "m " << m << " v " << v << " c " << c;
          }
          ASSERT_NEAR(inside ? win(c - lo) : 0.0, b(c), 1e-12) << "m " << m << " w " << w << " v " << v << " c " << c;
          // and the full recurrence's values to rounding (what the residuals used before the window)
          ASSERT_NEAR(inside ? win(c - lo) : 0.0, full(c), 2e-15) << "m " << m << " w " << w << " v " << v << " c " << c;
        }
      }
    }
  }
}

TEST(Basis, SeriesMatchesDirectFormulaAlongTheHorizon) {
  for (int m : {3, 20, 25}) {
    for (double widthFactor : {0.25, 1.0, 3.0}) {
      const double w = widthFactor / (m - 1);
      for (double v0 : {-0.05, 0.0, 0.3, 0.95}) {
        for (double delta : {0.0, 0.001, 0.0025, 0.05}) {
          Eigen::MatrixXd series(m, 100);
          evaluateBasisSeries(v0, delta, w, series);
          Eigen::VectorXd b(m);
          for (int h = 0; h < 100; ++h) {
            evaluateBasisDirect(v0 + h * delta, w, b);
            ASSERT_LE((series.col(h) - b).cwiseAbs().maxCoeff(), 1e-12)
                << "m " << m << " w " << w << " v0 " << v0 << " delta " << delta << " h " << h;
          }
        }
      }
    }
  }
}

// Dense batch Gaussian conditioning on all observations at once (the oracle):
// mu^ = mu + Sigma Phi' (R + Phi Sigma Phi')^-1 (y - Phi mu), Sigma^ = Sigma - Sigma Phi' (.)^-1 Phi Sigma.
void batchCondition(const Eigen::VectorXd& mu, const Eigen::MatrixXd& sigma, const Eigen::MatrixXd& phi,
                    const Eigen::VectorXd& y, double var, Eigen::VectorXd& muOut, Eigen::MatrixXd& sigmaOut) {
  const Eigen::MatrixXd s = phi * sigma * phi.transpose() + var * Eigen::MatrixXd::Identity(phi.rows(), phi.rows());
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(s);
  const Eigen::MatrixXd sp = sigma * phi.transpose();
  muOut = mu + sp * ldlt.solve(y - phi * mu);
  sigmaOut = sigma - sp * ldlt.solve(sp.transpose());
}

template <int M>
void randomPrior(std::mt19937& rng, Eigen::Matrix<double, M, 1>& mu, Eigen::Matrix<double, M, M>& sigma) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Matrix<double, M, M> a;
  for (int i = 0; i < M; ++i) {
    mu(i) = g(rng);
    for (int j = 0; j < M; ++j) a(i, j) = g(rng);
  }
  sigma = 0.05 * a * a.transpose() / M + 1e-4 * Eigen::Matrix<double, M, M>::Identity();
  sigma = (0.5 * (sigma + sigma.transpose())).eval();  // a GEMM with FMA (aarch64) need not be bitwise symmetric
}

TEST(Conditioning, SequentialEqualsBatch) {
  constexpr int M = 20;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix<double, M, 1> mu, s;
    Eigen::Matrix<double, M, M> sigma;
    randomPrior<M>(rng, mu, sigma);
    const Eigen::VectorXd mu0 = mu;
    const Eigen::MatrixXd sigma0 = sigma;
    const int t = 5 + trial * 3;
    const double var = 1e-3 * (1 + trial);
    Eigen::MatrixXd phi(t, M);
    Eigen::VectorXd y(t);
    Eigen::Matrix<double, M, 1> b;
    for (int i = 0; i < t; ++i) {
      evaluateBasis(u(rng), 1.0 / (M - 1), b);
      phi.row(i) = b.transpose();
      y(i) = u(rng) - 0.5;
      ASSERT_TRUE(conditionScalar<M>(mu, sigma, b, y(i), var, s));
    }
    Eigen::VectorXd muB;
    Eigen::MatrixXd sigmaB;
    batchCondition(mu0, sigma0, phi, y, var, muB, sigmaB);
    EXPECT_LE((Eigen::VectorXd(mu) - muB).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    EXPECT_LE((Eigen::MatrixXd(sigma) - sigmaB).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    EXPECT_EQ(Eigen::MatrixXd(sigma), Eigen::MatrixXd(sigma.transpose()));
  }
}

// 10,000 updates of one prior, in the full form (which must stay exactly
// symmetric) and on the lower triangle (the engine's): Sigma^ stays PSD to
// round-off, its diagonal non-negative (the clamp), mu finite.
TEST(Conditioning, StaysSymmetricPsdAfterTenThousandObservations) {
  constexpr int M = 25;
  for (const bool lower : {false, true}) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Eigen::Matrix<double, M, 1> mu, s, b;
    Eigen::Matrix<double, M, M> sigma;
    randomPrior<M>(rng, mu, sigma);
    for (int i = 0; i < 10000; ++i) {
      evaluateBasis(u(rng), 0.5 / (M - 1), b);
      if (lower) ASSERT_TRUE(conditionLower<M>(mu, sigma, sigma, b, u(rng), 1e-6, s));
      else ASSERT_TRUE(conditionScalar<M>(mu, sigma, b, u(rng), 1e-6, s));
    }
    if (!lower) ASSERT_EQ(Eigen::MatrixXd(sigma), Eigen::MatrixXd(sigma.transpose()));
    const Eigen::MatrixXd full = lower ? Eigen::MatrixXd(symmetricFromLower<M>(sigma)) : Eigen::MatrixXd(sigma);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(full);
    const double trace = full.trace();
    EXPECT_GT(trace, 0.0) << (lower ? "lower" : "full");
    EXPECT_GE(es.eigenvalues().minCoeff(), -1e-12 * trace) << (lower ? "lower" : "full");
    EXPECT_GE(full.diagonal().minCoeff(), 0.0) << (lower ? "lower" : "full");
    EXPECT_TRUE(mu.allFinite());
  }
}

TEST(Conditioning, RejectsNonPositiveInnovationVariance) {
  constexpr int M = 4;
  Eigen::Matrix<double, M, 1> mu = Eigen::Matrix<double, M, 1>::Ones(), s, b;
  Eigen::Matrix<double, M, M> sigma = Eigen::Matrix<double, M, M>::Zero();
  b.setConstant(0.25);
  EXPECT_FALSE(conditionScalar<M>(mu, sigma, b, 3.0, 0.0, s));
  EXPECT_EQ(mu, (Eigen::Matrix<double, M, 1>::Ones()));
}

// The engine's one-triangle form: the strict upper triangle is poisoned with
// NaN, so any read of it would show; against the full-matrix form and the
// dense batch oracle.
template <int M>
Eigen::Matrix<double, M, M> poisonUpper(Eigen::Matrix<double, M, M> a) {
  for (int j = 1; j < M; ++j)
    for (int i = 0; i < j; ++i) a(i, j) = std::numeric_limits<double>::quiet_NaN();
  return a;
}

TEST(Conditioning, LowerTriangleTimesPhiEqualsTheFullProduct) {
  constexpr int M = 25;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.05, 1.05);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix<double, M, 1> mu, phi, s;
    Eigen::Matrix<double, M, M> sigma;
    randomPrior<M>(rng, mu, sigma);
    evaluateBasis(u(rng), (trial % 2 ? 0.5 : 1.0) / (M - 1), phi);
    lowerTimesPhi<M>(poisonUpper<M>(sigma), phi, s);
    const Eigen::Matrix<double, M, 1> dense = sigma * phi;  // Eigen's product, every column
    ASSERT_TRUE(s.allFinite());
    EXPECT_LE((s - dense).cwiseAbs().maxCoeff(), 1e-15 * (1.0 + dense.cwiseAbs().maxCoeff())) << trial;
  }
}

TEST(Conditioning, LowerTriangleEqualsFullFormAndBatch) {
  for (int width_case = 0; width_case < 2; ++width_case) {
    constexpr int M = 25;
    std::mt19937 rng(42 + width_case);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int trial = 0; trial < 10; ++trial) {
      Eigen::Matrix<double, M, 1> mu, s;
      Eigen::Matrix<double, M, M> sigma;
      randomPrior<M>(rng, mu, sigma);
      const Eigen::VectorXd mu0 = mu;
      const Eigen::MatrixXd sigma0 = sigma;
      Eigen::Matrix<double, M, 1> mu_full = mu;
      Eigen::Matrix<double, M, M> sigma_full = sigma, lower = poisonUpper<M>(sigma);
      const int t = 5 + trial * 4;
      const double var = 1e-3 * (1 + trial);
      Eigen::MatrixXd phi(t, M);
      Eigen::VectorXd y(t);
      Eigen::Matrix<double, M, 1> b;
      for (int i = 0; i < t; ++i) {
        evaluateBasis(u(rng), (width_case ? 0.5 : 1.0) / (M - 1), b);
        phi.row(i) = b.transpose();
        y(i) = u(rng) - 0.5;
        ASSERT_TRUE(conditionLower<M>(mu, lower, lower, b, y(i), var, s));
        ASSERT_TRUE(conditionScalar<M>(mu_full, sigma_full, b, y(i), var, s));
      }
      const Eigen::Matrix<double, M, M> full = symmetricFromLower<M>(lower);
      ASSERT_TRUE(full.allFinite());  // the poisoned triangle was never read into it
      for (int j = 1; j < M; ++j)
        for (int i = 0; i < j; ++i) ASSERT_TRUE(std::isnan(lower(i, j))) << "wrote the upper triangle";
      EXPECT_LE((mu - mu_full).cwiseAbs().maxCoeff(), 1e-12) << trial;
      EXPECT_LE((full - sigma_full).cwiseAbs().maxCoeff(), 1e-12) << trial;
      Eigen::VectorXd muB;
      Eigen::MatrixXd sigmaB;
      batchCondition(mu0, sigma0, phi, y, var, muB, sigmaB);
      EXPECT_LE((Eigen::VectorXd(mu) - muB).cwiseAbs().maxCoeff(), 1e-9) << trial;
      EXPECT_LE((Eigen::MatrixXd(full) - sigmaB).cwiseAbs().maxCoeff(), 1e-9) << trial;
    }
  }
}

TEST(Conditioning, LowerTriangleFromThePriorEqualsCopyThenInPlaceBitForBit) {
  // The engine's first conditioning after a (task, alpha) choice reads the
  // prior table and writes the posterior: the same bits as copying it first.
  constexpr int M = 25;
  std::mt19937 rng(3);
  Eigen::Matrix<double, M, 1> mu, mu2, s, b;
  Eigen::Matrix<double, M, M> prior;
  randomPrior<M>(rng, mu, prior);
  mu2 = mu;
  evaluateBasis(0.37, 1.0 / (M - 1), b);
  Eigen::Matrix<double, M, M> out = Eigen::Matrix<double, M, M>::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Matrix<double, M, M> copy = prior;
  ASSERT_TRUE(conditionLower<M>(mu, prior, out, b, 0.2, 4e-4, s));
  ASSERT_TRUE(conditionLower<M>(mu2, copy, copy, b, 0.2, 4e-4, s));
  EXPECT_EQ(mu, mu2);
  EXPECT_EQ(symmetricFromLower<M>(out), symmetricFromLower<M>(copy));
  // a failed update (d <= 0) leaves mu and writes the prior's triangle
  const Eigen::Matrix<double, M, 1> before = mu;
  Eigen::Matrix<double, M, M> zero = Eigen::Matrix<double, M, M>::Zero(), out2 = poisonUpper<M>(Eigen::Matrix<double, M, M>::Ones());
  EXPECT_FALSE(conditionLower<M>(mu, zero, out2, b, 0.2, 0.0, s));
  EXPECT_EQ(mu, before);
  EXPECT_EQ(symmetricFromLower<M>(out2), zero);
}

}  // namespace
