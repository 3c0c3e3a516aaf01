// The run-time engine on synthetic tasks drawn from known weight
// distributions: recognition (S17), time modulation (S18), conditioning
// against a dense batch oracle (S19-S23), bad input, fall-back (S29), and
// zero heap allocations per observation and per query.
#include <gtest/gtest.h>

#include <algorithm>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <random>

#include "basis_oracle.hpp"
#include "prescient/promp/engine.hpp"
#include "support/alloc_counter.hpp"
#include "synthetic.hpp"

namespace {
using namespace prescient::promp;
using Sizes = PrimitiveSizes</*K*/ 5, /*N*/ 6, /*m*/ 15, /*A*/ 9, /*S*/ 21, /*O*/ 64, /*H*/ 20>;
using E = Engine<Sizes>;
using W = Eigen::Matrix<double, Sizes::kBasis, Sizes::kTrajectories>;
constexpr double kDt = 0.02;  // 50 Hz observations
constexpr double kStill = 0.5;

E::Settings syntheticSettings() {
  E::Settings s;
  s.onset_speed = 0.02;
  s.end_speed = 0.01;
  s.catch_up_per_observation = Sizes::kMaxObservations;
  s.observation_std.setConstant(0.005);
  return s;
}

struct Fixture : ::testing::Test {
  void SetUp() override {
    set = test::makeSyntheticSet<Sizes>(1234);
    engine = std::make_unique<E>();
    pred = std::make_unique<E::Prediction>();
    ASSERT_EQ(engine->init(*set, syntheticSettings()), Status::kOk);
  }
  /// Observation i of a motion of weights w and duration d starting at kStill.
  E::Vector at(const W& w, int i, double d) const { return test::evaluate<Sizes>(*set, w, i * kDt, kStill, d); }
  std::unique_ptr<PrimitiveSet<Sizes>> set;
  std::unique_ptr<E> engine;
  std::unique_ptr<E::Prediction> pred;
};

TEST_F(Fixture, RecognisesTaskAndRecoversTimeModulation) {
  std::mt19937 rng(99);
  const int trials = 300;
  int correctTask = 0, alphaWithinStep = 0, alphaExact = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const int k = trial % Sizes::kTasks;
    const int a = int(rng() % unsigned(set->alpha_count[k]));
    const double duration = set->alphas[k][a] * set->mean_duration[k];
    const W w = test::sampleWeights<Sizes>(*set, k, rng);
    ASSERT_EQ(engine->init(*set, syntheticSettings()), Status::kOk);
    for (int i = 0; i * kDt < kStill + 1.5 && engine->mode() != Mode::kPredicting; ++i)
      ASSERT_EQ(engine->observe(i * kDt, at(w, i, duration)), Status::kOk);
    ASSERT_EQ(engine->mode(), Mode::kPredicting) << "trial " << trial;
    EXPECT_NEAR(engine->motionStart(), kStill, 1e-9);
    if (engine->task() == k) ++correctTask;
    if (std::abs(engine->alpha() - set->alphas[k][a]) <= 0.05 + 1e-9) ++alphaWithinStep;
    if (engine->alphaIndex() == a) ++alphaExact;
  }
  RecordProperty("alpha_exact", alphaExact);
  EXPECT_GE(correctTask, int(0.99 * trials));
  EXPECT_GE(alphaWithinStep, int(0.99 * trials)) << "exact " << alphaExact;
}

TEST_F(Fixture, EngineConditioningEqualsBatchOracle) {
  std::mt19937 rng(5);
  const int k = 2, a = 6;
  const double duration = set->alphas[k][a] * set->mean_duration[k];
  const W w = test::sampleWeights<Sizes>(*set, k, rng);
  int i = 0;
  for (; i * kDt < kStill + 1.8; ++i) ASSERT_EQ(engine->observe(i * kDt, at(w, i, duration)), Status::kOk);
  ASSERT_EQ(engine->mode(), Mode::kPredicting);
  ASSERT_EQ(engine->task(), k);
  ASSERT_EQ(engine->backlog(), 0);
  const double t0 = engine->motionStart(), d = engine->motionDuration();
  const int first = int(std::lround(t0 / kDt));
  const int count = i - first;
  EXPECT_EQ(int(engine->counters().conditioned), count);
  constexpr int M = Sizes::kBasis;
  Eigen::MatrixXd phi(count, M);
  Eigen::Matrix<double, M, 1> b;
  for (int r = 0; r < count; ++r) {
    evaluateBasisDirect((first + r) * kDt - t0 < 0 ? 0.0 : ((first + r) * kDt - t0) / d, set->basis_width, b);
    phi.row(r) = b.transpose();
  }
  const double var = syntheticSettings().observation_std(0) * syntheticSettings().observation_std(0);
  for (int n = 0; n < Sizes::kTrajectories; ++n) {
    Eigen::VectorXd mu(M), y(count);
    Eigen::MatrixXd sigma(M, M);
    for (int c = 0; c < M; ++c) {
      mu(c) = set->mean_weights[k][n][c];
      for (int q = 0; q < M; ++q) sigma(c, q) = set->cov_weights[k][n][c * M + q];
    }
    for (int r = 0; r < count; ++r) y(r) = at(w, first + r, duration)(n);
    const Eigen::MatrixXd s = phi * sigma * phi.transpose() + var * Eigen::MatrixXd::Identity(count, count);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(s);
    const Eigen::MatrixXd sp = sigma * phi.transpose();
    const Eigen::VectorXd muB = mu + sp * ldlt.solve(y - phi * mu);
    const Eigen::MatrixXd sigmaB = sigma - sp * ldlt.solve(sp.transpose());
    EXPECT_LE((Eigen::VectorXd(engine->conditionedMeans().col(n)) - muB).cwiseAbs().maxCoeff(), 1e-9) << n;
    EXPECT_LE((Eigen::MatrixXd(engine->conditionedCovariance(n)) - sigmaB).cwiseAbs().maxCoeff(), 1e-9) << n;
  }
  // The query is Phi(t) mu^ (S24) at the asked time and along the horizon.
  ASSERT_EQ(engine->query(t0 + 0.3 * d, 0.05, *pred), Status::kOk);
  ASSERT_TRUE(pred->predicted);
  evaluateBasisDirect(0.3, set->basis_width, b);
  EXPECT_LE((pred->command - engine->conditionedMeans().transpose() * b).cwiseAbs().maxCoeff(), 1e-12);
  evaluateBasisDirect((0.3 * d + 20 * 0.05) / d, set->basis_width, b);
  EXPECT_LE((pred->horizon.col(19) - engine->conditionedMeans().transpose() * b).cwiseAbs().maxCoeff(), 1e-12);
  // ... and after conditioning on the true motion it predicts the rest well.
  ASSERT_EQ(engine->query(t0 + 0.8 * d, 0.0, *pred), Status::kOk);
  EXPECT_LE((pred->command - at(w, int(std::lround((t0 + 0.8 * d) / kDt)), duration)).cwiseAbs().maxCoeff(), 0.03);
}

TEST_F(Fixture, BadInputIsRejectedCountedAndNeverConditioned) {
  std::mt19937 rng(8);
  const int k = 1;
  const double duration = set->mean_duration[k];
  const W w = test::sampleWeights<Sizes>(*set, k, rng);
  int i = 0;
  for (; i * kDt < kStill + 1.2; ++i) ASSERT_EQ(engine->observe(i * kDt, at(w, i, duration)), Status::kOk);
  ASSERT_EQ(engine->mode(), Mode::kPredicting);
  const auto conditioned = engine->counters().conditioned;
  const E::Means before = engine->conditionedMeans();
  E::Vector bad = at(w, i, duration);
  bad(3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(engine->observe(i * kDt, bad), Status::kRejectedNonFinite);
  bad(3) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(engine->observe(i * kDt, bad), Status::kRejectedNonFinite);
  EXPECT_EQ(engine->observe(std::numeric_limits<double>::quiet_NaN(), at(w, i, duration)), Status::kRejectedNonFinite);
  EXPECT_EQ(engine->counters().rejected_non_finite, 3u);
  // older than (or as old as) the last accepted observation: ignored and counted
  EXPECT_EQ(engine->observe((i - 1) * kDt, at(w, i, duration)), Status::kIgnoredStale);
  EXPECT_EQ(engine->observe((i - 5) * kDt, at(w, i - 5, duration)), Status::kIgnoredStale);
  EXPECT_EQ(engine->counters().ignored_stale, 2u);
  EXPECT_EQ(engine->counters().conditioned, conditioned);
  EXPECT_EQ(engine->conditionedMeans(), before);
  EXPECT_EQ(engine->mode(), Mode::kPredicting);
  // the time stamp may also come in nanoseconds
  EXPECT_EQ(engine->observeNs(std::int64_t(std::llround(i * kDt * 1e9)), at(w, i, duration)), Status::kOk);
  EXPECT_EQ(engine->counters().conditioned, conditioned + 1);
  // queries past the motion's end are clamped to phase 1 and flagged
  ASSERT_EQ(engine->query(kStill + 2.0 * duration, 0.01, *pred), Status::kOk);
  EXPECT_TRUE(pred->phase_clamped);
  EXPECT_DOUBLE_EQ(pred->phase, 1.0);
  ASSERT_EQ(engine->query(kStill + 0.5 * duration, 0.001, *pred), Status::kOk);
  EXPECT_FALSE(pred->phase_clamped);
  EXPECT_EQ(engine->query(1.0, -0.1, *pred), Status::kInvalidArgument);
  // observations past phase 1 are flagged and not conditioned
  const double d = engine->motionDuration();
  const auto clampedBefore = engine->counters().phase_clamped;
  for (++i; i * kDt < kStill + d + 0.3; ++i) ASSERT_EQ(engine->observe(i * kDt, at(w, i, duration)), Status::kOk);
  EXPECT_GT(engine->counters().phase_clamped, clampedBefore);
}

TEST_F(Fixture, NoTaskCloseEnoughStaysDelayed) {
  std::mt19937 rng(3);
  W w = test::sampleWeights<Sizes>(*set, 0, rng);
  w.array() += 0.4;  // 40 cm away from every task's mean
  int i = 0;
  for (; i * kDt < kStill + 1.5; ++i) ASSERT_EQ(engine->observe(i * kDt, at(w, i, 2.0)), Status::kOk);
  EXPECT_EQ(engine->mode(), Mode::kDelayed);
  EXPECT_EQ(engine->counters().unrecognised, 1u);
  EXPECT_EQ(engine->task(), -1);
  ASSERT_EQ(engine->queryAhead(0.5, 0.01, *pred), Status::kOk);
  EXPECT_FALSE(pred->predicted);
  const E::Vector last = at(w, i - 1, 2.0);
  EXPECT_EQ(pred->command, last);  // the delayed reference
  EXPECT_EQ(E::Vector(pred->horizon.col(Sizes::kHorizon - 1)), last);
}

TEST_F(Fixture, DivergenceFallsBackAndNextMotionPredictsAgain) {
  std::mt19937 rng(11);
  const int k = 3;
  const double duration = set->mean_duration[k];
  const W w = test::sampleWeights<Sizes>(*set, k, rng);
  int i = 0;
  for (; i * kDt < kStill + 1.2; ++i) ASSERT_EQ(engine->observe(i * kDt, at(w, i, duration)), Status::kOk);
  ASSERT_EQ(engine->mode(), Mode::kPredicting);
  // the hand leaves the learned envelope (std + 5 cm) by 6 cm: fall back (S29)
  E::Vector y = at(w, i, duration);
  const double phase = (i * kDt - engine->motionStart()) / engine->motionDuration();
  const double sd = set->phase_std[k][1][int(phase * (Sizes::kStdSamples - 1))];
  Eigen::Matrix<double, Sizes::kBasis, 1> b;
  evaluateBasis(phase, set->basis_width, b);
  double mean = 0;
  for (int c = 0; c < Sizes::kBasis; ++c) mean += set->mean_weights[k][1][c] * b(c);
  y(1) = mean + sd + 0.08;
  ASSERT_EQ(engine->observe(i * kDt, y), Status::kOk);
  EXPECT_EQ(engine->mode(), Mode::kDelayed);
  EXPECT_EQ(engine->counters().fallbacks, 1u);
  // stays delayed while moving, then idle once the hand is still
  ++i;
  for (int j = 0; j < 10; ++j, ++i) ASSERT_EQ(engine->observe(i * kDt, at(w, i, duration)), Status::kOk);
  EXPECT_EQ(engine->mode(), Mode::kDelayed);
  const E::Vector rest = at(w, i, duration) + E::Vector::Constant(0.01);
  for (int j = 0; j < 40; ++j, ++i) ASSERT_EQ(engine->observe(i * kDt, rest), Status::kOk);
  EXPECT_EQ(engine->mode(), Mode::kIdle);
  // a second motion (same weights, from a new start) is recognised again
  const double start2 = i * kDt;
  for (int j = 0; j * kDt < 1.2; ++j, ++i)
    ASSERT_EQ(engine->observe(i * kDt, test::evaluate<Sizes>(*set, w, i * kDt, start2, duration)), Status::kOk);
  EXPECT_EQ(engine->mode(), Mode::kPredicting);
  EXPECT_EQ(engine->task(), k);
  EXPECT_EQ(engine->counters().motions, 2u);
}

// Dense batch conditioning (S19-S23 on all observations at once) of task k's
// prior on the observations y(first .. last) of weights w: the oracle of the
// engine's sequential, restarted and out-of-order conditioning.
void expectBatchPosteriorOn(const PrimitiveSet<Sizes>& set, const E& engine, int k, const std::vector<int>& used,
                            const std::function<E::Vector(int)>& obs, double var) {
  const double t0 = engine.motionStart(), d = engine.motionDuration();
  const int count = static_cast<int>(used.size());
  constexpr int M = Sizes::kBasis;
  Eigen::MatrixXd phi(count, M);
  Eigen::Matrix<double, M, 1> b;
  for (int r = 0; r < count; ++r) {
    const double t_star = used[static_cast<std::size_t>(r)] * kDt - t0;
    evaluateBasisDirect(t_star < 0 ? 0.0 : t_star / d, set.basis_width, b);
    phi.row(r) = b.transpose();
  }
  for (int n = 0; n < Sizes::kTrajectories; ++n) {
    Eigen::VectorXd mu(M), y(count);
    Eigen::MatrixXd sigma(M, M);
    for (int c = 0; c < M; ++c) {
      mu(c) = set.mean_weights[k][n][c];
      for (int q = 0; q < M; ++q) sigma(c, q) = set.cov_weights[k][n][c * M + q];
    }
    for (int r = 0; r < count; ++r) y(r) = obs(used[static_cast<std::size_t>(r)])(n);
    const Eigen::MatrixXd s = phi * sigma * phi.transpose() + var * Eigen::MatrixXd::Identity(count, count);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(s);
    const Eigen::MatrixXd sp = sigma * phi.transpose();
    const Eigen::VectorXd muB = mu + sp * ldlt.solve(y - phi * mu);
    const Eigen::MatrixXd sigmaB = sigma - sp * ldlt.solve(sp.transpose());
    EXPECT_LE((Eigen::VectorXd(engine.conditionedMeans().col(n)) - muB).cwiseAbs().maxCoeff(), 1e-9) << n;
    EXPECT_LE((Eigen::MatrixXd(engine.conditionedCovariance(n)) - sigmaB).cwiseAbs().maxCoeff(), 1e-9) << n;
  }
}

void expectBatchPosterior(const PrimitiveSet<Sizes>& set, const E& engine, int k, int first, int last,
                          const std::function<E::Vector(int)>& obs, double var) {
  std::vector<int> used;
  for (int r = first; r <= last; ++r) used.push_back(r);
  expectBatchPosteriorOn(set, engine, k, used, obs, var);
}

TEST_F(Fixture, PosteriorIsThePriorTableUntilTheFirstConditioningThenTheBatchOracle) {
  // A choice no longer copies the prior's covariance: until the first
  // conditioning the posterior is read from the table (conditionedCovariance(),
  // the S29 posterior test), and the first conditioning reads it there and
  // writes the posterior's triangle.
  std::mt19937 rng(21);
  const int k = 3, a = 2;
  const double duration = set->alphas[k][a] * set->mean_duration[k];
  const W w = test::sampleWeights<Sizes>(*set, k, rng);
  E::Settings s = syntheticSettings();
  s.catch_up_per_observation = 0;  // the recognition tick conditions nothing: the prior stays
  s.posterior_divergence = true;
  s.fallback_margin = 1.0;
  ASSERT_EQ(engine->init(*set, s), Status::kOk);
  int i = 0;
  for (; engine->mode() != Mode::kPredicting && i * kDt < kStill + 1.5; ++i)
    ASSERT_EQ(engine->observe(i * kDt, at(w, i, duration)), Status::kOk);
  ASSERT_EQ(engine->mode(), Mode::kPredicting);
  ASSERT_EQ(engine->task(), k);
  EXPECT_EQ(engine->counters().conditioned, 0u);
  constexpr int M = Sizes::kBasis;
  for (int n = 0; n < Sizes::kTrajectories; ++n) {
    const E::Covariance c = engine->conditionedCovariance(n);
    for (int r = 0; r < M; ++r)
      for (int q = 0; q < M; ++q) ASSERT_EQ(c(r, q), set->cov_weights[k][n][r * M + q]) << n << " " << r << " " << q;
  }
  // the next observation is conditioned from the prior (the S29 test reads it first)
  ASSERT_EQ(engine->observe(i * kDt, at(w, i, duration)), Status::kOk);
  ASSERT_EQ(engine->mode(), Mode::kPredicting);
  EXPECT_EQ(engine->counters().conditioned, 1u);
  EXPECT_EQ(engine->counters().fallbacks, 0u);
  const double var = s.observation_std(0) * s.observation_std(0);
  expectBatchPosteriorOn(*set, *engine, k, {i}, [&](int r) { return at(w, r, duration); }, var);
  for (int n = 0; n < Sizes::kTrajectories; ++n) {
    const E::Covariance c = engine->conditionedCovariance(n);
    EXPECT_EQ(c, c.transpose()) << n;
  }
}

TEST_F(Fixture, InitRejectsAPriorCovarianceThatIsNotBitwiseSymmetric) {
  // The engine reads one triangle of Sigma_w: a table whose triangles differ is refused.
  set->cov_weights[2][1][3 * Sizes::kBasis + 5] = std::nextafter(set->cov_weights[2][1][5 * Sizes::kBasis + 3], 1.0);
  EXPECT_EQ(engine->init(*set, syntheticSettings()), Status::kInvalidArgument);
  set->cov_weights[2][1][3 * Sizes::kBasis + 5] = set->cov_weights[2][1][5 * Sizes::kBasis + 3];
  EXPECT_EQ(engine->init(*set, syntheticSettings()), Status::kOk);
}

E::Settings extendedSettings() {
  E::Settings s = syntheticSettings();
  s.early_seconds = 0.1;
  s.early_min_displacement = 0.005;
  s.alpha_update_seconds = 2.0;
  s.normalised_distance = true;
  s.max_mean_distance = 1e3;  // std units; the synthetic tasks are far apart anyway
  s.joint_alpha = true;
  s.posterior_divergence = true;
  s.fallback_margin = 0.05;
  return s;
}

TEST_F(Fixture, EarlyPredictionIsProvisionalAndItsRestartsEqualTheBatchOracle) {
  // Before T_obs the engine already predicts with the best (task, alpha) so
  // far, re-selected as observations come; the task is fixed at T_obs and
  // alpha^ keeps being re-estimated until alpha_update_seconds. Every change
  // restarts from the new prior and re-conditions the stored observations
  // (newest first): whatever the path, the posterior must equal the dense
  // batch conditioning of the final (task, alpha)'s prior on all of them.
  std::mt19937 rng(77);
  int provisional = 0, finalCorrect = 0, restarts = 0;
  const int trials = 40;
  for (int trial = 0; trial < trials; ++trial) {
    const int k = trial % Sizes::kTasks;
    const int a = int(rng() % unsigned(set->alpha_count[k]));
    const double duration = set->alphas[k][a] * set->mean_duration[k];
    const W w = test::sampleWeights<Sizes>(*set, k, rng);
    // Odd trials as the controller runs it: a windowed onset, a bounded
    // catch-up, and the spare-tick work in between observations.
    E::Settings s = extendedSettings();
    if (trial % 2) {
      s.onset_window_seconds = 0.1;
      s.catch_up_per_observation = 2;
      s.alpha_update_seconds = 1.2;  // the last restart's backlog is done by the end
    }
    ASSERT_EQ(engine->init(*set, s), Status::kOk);
    int i = 0;
    bool early = false;
    for (; i * kDt < kStill + 1.6; ++i) {
      ASSERT_EQ(engine->observe(i * kDt, at(w, i, duration)), Status::kOk);
      if (trial % 2) engine->idle();  // the spare-tick work moves work, not results
      if (engine->mode() == Mode::kPredicting && !engine->taskFinal()) {
        early = true;
        EXPECT_LT(i * kDt - engine->motionStart(), 1.0 + 1e-9);  // before T_obs
        ASSERT_EQ(engine->query(i * kDt + 0.5, kDt, *pred), Status::kOk);
        EXPECT_TRUE(pred->predicted);
      }
    }
    provisional += early;
    ASSERT_EQ(engine->mode(), Mode::kPredicting) << "trial " << trial;
    ASSERT_TRUE(engine->taskFinal());
    EXPECT_EQ(engine->counters().recognised, 1u);
    finalCorrect += engine->task() == k;
    restarts += int(engine->counters().reselections);
    ASSERT_EQ(engine->backlog(), 0);
    const int first = int(std::lround(engine->motionStart() / kDt));
    expectBatchPosterior(*set, *engine, engine->task(), first, i - 1, [&](int r) { return at(w, r, duration); },
                         extendedSettings().observation_std(0) * extendedSettings().observation_std(0));
  }
  std::printf("[engine] early prediction in %d of %d motions, final task right in %d, %d restarts in all\n", provisional, trials,
              finalCorrect, restarts);
  EXPECT_EQ(provisional, trials);
  EXPECT_GE(finalCorrect, trials - 1);
  EXPECT_GT(restarts, 0) << "no re-selection happened: the restart path was not exercised";
}

TEST_F(Fixture, LateObservationsCountAsIfTheyHadComeInOrder) {
  // Jitter reorders the observations (sigma = 3 samples = 60 ms): the newest
  // go to observe(), those overtaken to observeLate(). Whatever the order, the
  // posterior equals the dense batch conditioning, in time order, of every
  // observation the engine used (all from the motion's start t0 on, but for
  // those that came late while no motion was under way yet).
  std::mt19937 rng(91);
  int late_used = 0, fell_back = 0;
  const int trials = 30;
  for (int trial = 0; trial < trials; ++trial) {
    const int k = trial % Sizes::kTasks;
    const int a = int(rng() % unsigned(set->alpha_count[k]));
    const double duration = set->alphas[k][a] * set->mean_duration[k];
    const W w = test::sampleWeights<Sizes>(*set, k, rng);
    E::Settings s = extendedSettings();
    s.onset_window_seconds = 0.1;
    s.catch_up_per_observation = 2;
    s.alpha_update_seconds = 1.2;
    ASSERT_EQ(engine->init(*set, s), Status::kOk);
    const int n = int((kStill + 1.6) / kDt);
    std::normal_distribution<double> jitter(0.0, 3.0);
    std::vector<std::pair<double, int>> arrivals;
    for (int i = 0; i < n; ++i) arrivals.push_back({i + std::abs(jitter(rng)), i});
    std::sort(arrivals.begin(), arrivals.end());
    int newest = -1;
    std::vector<int> ignored;
    for (const auto& [arrival, i] : arrivals) {
      (void)arrival;
      if (i > newest) {
        ASSERT_EQ(engine->observe(i * kDt, at(w, i, duration)), Status::kOk);
        newest = i;
      } else if (engine->observeLate(i * kDt, at(w, i, duration)) != Status::kOk) {
        ignored.push_back(i);
      }
      engine->idle();
    }
    // The thinned in-order stream may lead to a wrong provisional alpha and an
    // S29 fall-back (a time-ordered decision): such a motion has no posterior to compare.
    if (engine->counters().fallbacks > 0) {
      ++fell_back;
      continue;
    }
    ASSERT_EQ(engine->mode(), Mode::kPredicting) << "trial " << trial;
    ASSERT_EQ(engine->backlog(), 0);
    late_used += int(engine->counters().late);
    const int first = int(std::lround(engine->motionStart() / kDt));
    std::vector<int> used;
    for (int r = first; r < n; ++r)
      if (std::find(ignored.begin(), ignored.end(), r) == ignored.end()) used.push_back(r);
    expectBatchPosteriorOn(*set, *engine, engine->task(), used, [&](int r) { return at(w, r, duration); },
                           s.observation_std(0) * s.observation_std(0));
  }
  std::printf("[engine] %d late observations used over %d motions (%d fell back)\n", late_used, trials, fell_back);
  EXPECT_LE(fell_back, 2);
  EXPECT_GT(late_used, 20 * trials) << "too few late observations: the out-of-order path was not exercised";
}

TEST_F(Fixture, WithoutEarlyPredictionNothingIsPredictedBeforeTobs) {
  std::mt19937 rng(78);
  const int k = 1;
  const W w = test::sampleWeights<Sizes>(*set, k, rng);
  for (int i = 0; i * kDt < kStill + 0.99; ++i) {
    ASSERT_EQ(engine->observe(i * kDt, at(w, i, set->mean_duration[k])), Status::kOk);
    EXPECT_NE(engine->mode(), Mode::kPredicting) << i;
  }
}

TEST_F(Fixture, WindowedOnsetIgnoresSensorNoiseThatTriggersPerSampleSpeed) {
  // 0.3 mm of white noise per coordinate at 50 Hz: per-sample speeds reach
  // ~4 cm/s, over a 0.1 s window only ~1 cm/s, below the 2 cm/s onset.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.0003);
  auto run = [&](double window) {
    E::Settings s = syntheticSettings();
    s.onset_window_seconds = window;
    EXPECT_EQ(engine->init(*set, s), Status::kOk);
    const E::Vector rest = E::Vector::Constant(0.1);
    for (int i = 0; i < 1500; ++i) {  // 30 s at rest
      E::Vector y = rest;
      for (int n = 0; n < Sizes::kTrajectories; ++n) y(n) += noise(rng);
      EXPECT_EQ(engine->observe(i * kDt, y), Status::kOk);
    }
    return engine->counters().motions;
  };
  EXPECT_GT(run(0.0), 0u) << "the noise is too weak to show anything";
  EXPECT_EQ(run(0.1), 0u);
  // A real motion still starts, at the window's start (the trainer's rule).
  E::Settings s = syntheticSettings();
  s.onset_window_seconds = 0.1;
  ASSERT_EQ(engine->init(*set, s), Status::kOk);
  const W w = test::sampleWeights<Sizes>(*set, 0, rng);
  int onsetRow = -1;
  for (int i = 0; i * kDt < kStill + 1.5; ++i) {
    ASSERT_EQ(engine->observe(i * kDt, at(w, i, set->mean_duration[0])), Status::kOk);
    if (onsetRow < 0 && engine->mode() != Mode::kIdle) onsetRow = i;
  }
  ASSERT_GE(onsetRow, 0);
  EXPECT_EQ(engine->counters().motions, 1u);
  // t0 is the newest observation at least 0.1 s before the detecting one.
  EXPECT_NEAR(engine->motionStart(), (onsetRow - 5) * kDt, 1e-9);
  EXPECT_GE(engine->motionStart(), kStill - 1e-9 - 5 * kDt);
}

TEST_F(Fixture, PosteriorDivergenceFollowsTheConditionedPrediction) {
  std::mt19937 rng(12);
  const int k = 2;
  const double duration = set->mean_duration[k];
  const W w = test::sampleWeights<Sizes>(*set, k, rng);
  E::Settings s = extendedSettings();
  s.alpha_update_seconds = 0.0;
  ASSERT_EQ(engine->init(*set, s), Status::kOk);
  int i = 0;
  for (; i * kDt < kStill + 1.3; ++i) ASSERT_EQ(engine->observe(i * kDt, at(w, i, duration)), Status::kOk);
  ASSERT_EQ(engine->mode(), Mode::kPredicting);
  ASSERT_TRUE(engine->taskFinal());
  // The conditioned mean and std of hand coordinate 1 at the next observation.
  const double phase = (i * kDt - engine->motionStart()) / engine->motionDuration();
  Eigen::Matrix<double, Sizes::kBasis, 1> b;
  evaluateBasis(phase, set->basis_width, b);
  const double mean = engine->conditionedMeans().col(1).dot(b);
  const double sd = std::sqrt(b.dot(engine->conditionedCovariance(1) * b));
  E::Vector y = at(w, i, duration);
  y(1) = mean + sd + 0.04;  // inside std + 5 cm: still predicting
  ASSERT_EQ(engine->observe(i * kDt, y), Status::kOk);
  EXPECT_EQ(engine->mode(), Mode::kPredicting);
  ++i;
  evaluateBasis((i * kDt - engine->motionStart()) / engine->motionDuration(), set->basis_width, b);
  y = at(w, i, duration);
  y(1) = engine->conditionedMeans().col(1).dot(b) + std::sqrt(b.dot(engine->conditionedCovariance(1) * b)) + 0.06;
  ASSERT_EQ(engine->observe(i * kDt, y), Status::kOk);
  EXPECT_EQ(engine->mode(), Mode::kDelayed);
  EXPECT_EQ(engine->counters().fallbacks, 1u);
}

TEST_F(Fixture, ZeroAllocationsPerObservationAndQuery) {
  std::mt19937 rng(21);
  const int k = 4;
  const double duration = set->mean_duration[k];
  const W w = test::sampleWeights<Sizes>(*set, k, rng);
  std::vector<E::Vector> ys;  // prepared before counting
  for (int i = 0; i * kDt < kStill + duration + 1.5; ++i) ys.push_back(at(w, i, duration));
  // ... with the controller's extensions (early prediction, restarts, windowed onset)
  E::Settings s = extendedSettings();
  s.onset_window_seconds = 0.1;
  s.catch_up_per_observation = 8;
  ASSERT_EQ(engine->init(*set, s), Status::kOk);
  prescient::test::CountingScope scope;
  Eigen::internal::set_is_malloc_allowed(false);
  bool sawPredicting = false, sawIdleAfter = false;
  for (std::size_t i = 0; i < ys.size(); ++i) {
    ASSERT_EQ(engine->observe(double(i) * kDt, ys[i]), Status::kOk);
    engine->idle();
    ASSERT_EQ(engine->queryAhead(0.3, 0.01, *pred), Status::kOk);
    ASSERT_EQ(engine->queryAhead(0.3, 0.01, *pred, E::Horizon::kOnDemand), Status::kOk);
    (void)pred->column(int(i % Sizes::kHorizon));
    sawPredicting = sawPredicting || engine->mode() == Mode::kPredicting;
    sawIdleAfter = sawPredicting && engine->mode() == Mode::kIdle;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_TRUE(sawPredicting);
  EXPECT_TRUE(sawIdleAfter);
}

// The replay's oracle diagnostics (Settings::oracle_*): the given task wins
// every choice even against the S17 best, with the given alpha (not in
// S_alpha) and t0, and no re-selection; out-of-range values are rejected.
TEST_F(Fixture, OracleSettingsGiveTheTaskAlphaAndStart) {
  std::mt19937 rng(7);
  const int k = 1, wrong = 3;
  const double duration = set->alphas[k][0] * set->mean_duration[k];
  const W w = test::sampleWeights<Sizes>(*set, k, rng);
  E::Settings s = syntheticSettings();
  s.oracle_task = wrong;
  s.oracle_alpha = 0.987654;
  s.oracle_start = kStill - 0.03;
  s.fallback_margin = 10.0;  // the wrong task's prior is far from the motion: no S29 fall-back here
  ASSERT_EQ(engine->init(*set, s), Status::kOk);
  int i = 0;
  for (; i * kDt < kStill + 1.5; ++i) ASSERT_EQ(engine->observe(i * kDt, at(w, i, duration)), Status::kOk);
  ASSERT_EQ(engine->mode(), Mode::kPredicting);
  EXPECT_EQ(engine->task(), wrong);
  EXPECT_LT(engine->distance(k), engine->distance(wrong));  // S17 would have chosen otherwise
  EXPECT_EQ(engine->alpha(), 0.987654);
  EXPECT_EQ(engine->motionDuration(), 0.987654 * set->mean_duration[wrong]);
  EXPECT_EQ(engine->motionStart(), kStill - 0.03);
  EXPECT_EQ(engine->counters().reselections, 0u);
  ASSERT_EQ(engine->queryAhead(0.5, 0.01, *pred), Status::kOk);
  EXPECT_TRUE(pred->predicted);
  // Off by default; out of range rejected.
  E::Settings bad = syntheticSettings();
  bad.oracle_task = Sizes::kTasks;
  EXPECT_EQ(engine->init(*set, bad), Status::kInvalidArgument);
  bad = syntheticSettings();
  bad.oracle_alpha = 1.0;  // without a task
  EXPECT_EQ(engine->init(*set, bad), Status::kInvalidArgument);
  bad = syntheticSettings();
  bad.oracle_start = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(engine->init(*set, bad), Status::kInvalidArgument);
}

TEST_F(Fixture, OnDemandHorizonIsBitIdenticalToTheFullOne) {
  // query(..., Horizon::kOnDemand) leaves the horizon's columns for
  // Prediction::column() to compute when read: the command and every column
  // are the bits query(..., Horizon::kAll) gives, read in any order, and no
  // column is computed before it is read.
  std::mt19937 rng(8);
  const int k = 1;
  const double duration = set->mean_duration[k];
  const W w = test::sampleWeights<Sizes>(*set, k, rng);
  E::Settings s = extendedSettings();
  s.onset_window_seconds = 0.1;
  s.catch_up_per_observation = 2;
  ASSERT_EQ(engine->init(*set, s), Status::kOk);
  auto lazy = std::make_unique<E::Prediction>();
  constexpr int H = Sizes::kHorizon;
  int compared = 0;
  for (int i = 0; i * kDt < kStill + duration + 1.0; ++i) {
    ASSERT_EQ(engine->observe(i * kDt, at(w, i, duration)), Status::kOk);
    const double t = i * kDt + 0.4;
    ASSERT_EQ(engine->query(t, 0.03, *pred, E::Horizon::kAll), Status::kOk);
    ASSERT_EQ(engine->query(t, 0.03, *lazy, E::Horizon::kOnDemand), Status::kOk);
    ASSERT_EQ(lazy->predicted, pred->predicted);
    ASSERT_EQ(lazy->phase_clamped, pred->phase_clamped);
    ASSERT_EQ(std::memcmp(lazy->command.data(), pred->command.data(), sizeof(double) * Sizes::kTrajectories), 0) << i;
    if (!lazy->predicted) continue;
    for (int h = 0; h < H; ++h) ASSERT_FALSE(lazy->ready[h]) << "column " << h << " computed before it was read";
    for (int j = 0; j < H; ++j) {
      const int h = (7 * j + i) % H;  // scrambled order, every column once (7 and 20 coprime)
      const E::Vector c = lazy->column(h);
      ASSERT_TRUE(lazy->ready[h]);
      const E::Vector e = pred->horizon.col(h);
      ASSERT_EQ(std::memcmp(c.data(), e.data(), sizeof(double) * Sizes::kTrajectories), 0) << "observation " << i << " column " << h;
      ++compared;
    }
  }
  EXPECT_GT(compared, 50 * H);
}

TEST(EngineInit, RejectsBadSettingsAndTables) {
  auto set = test::makeSyntheticSet<Sizes>(1);
  auto engine = std::make_unique<E>();
  E::Vector y = E::Vector::Zero();
  EXPECT_EQ(engine->observe(0.0, y), Status::kNotInitialised);
  E::Settings s = syntheticSettings();
  s.observation_std(2) = 0.0;
  EXPECT_EQ(engine->init(*set, s), Status::kInvalidArgument);
  s = syntheticSettings();
  s.recognition_seconds = -1.0;
  EXPECT_EQ(engine->init(*set, s), Status::kInvalidArgument);
  set->alpha_count[2] = 0;
  EXPECT_EQ(engine->init(*set, syntheticSettings()), Status::kInvalidArgument);
  set->alpha_count[2] = 3;
  set->hand_dims[1] = Sizes::kTrajectories;
  EXPECT_EQ(engine->init(*set, syntheticSettings()), Status::kInvalidArgument);
  set->hand_dims[1] = 1;
  EXPECT_EQ(engine->init(*set, syntheticSettings()), Status::kOk);
  EXPECT_EQ(engine->observe(0.0, y), Status::kOk);
}

}  // namespace

namespace {

TEST(LazyAlphaSums, SameChoicesAndSameSumsAsTheEagerOnes) {
  // lazy_alpha_sums leaves the S18 sums far from the best behind and catches
  // them up from the stored observations only when a choice could need them.
  // Against the eager engine on the same stream, observation by observation:
  // the same mode, task, alpha, restarts and counters; every current sum is
  // bit-identical, every lagging one a lower bound. Variants: the raw and the
  // normalised distance, joint and task-first choice, late observations, a
  // storage that fills (O reached before T_obs), noisy motions off the tasks.
  const auto set = test::makeSyntheticSet<Sizes>(4321);
  auto lazy = std::make_unique<E>();
  auto eager = std::make_unique<E>();
  std::mt19937 rng(2024);
  std::uint64_t lazyResiduals = 0, eagerResiduals = 0;
  int caughtUp = 0, lagging = 0;
  for (int trial = 0; trial < 48; ++trial) {
    E::Settings s = syntheticSettings();
    s.early_seconds = 0.1;
    s.early_min_displacement = 0.005;
    s.alpha_update_seconds = 2.0;
    s.normalised_distance = trial % 2 == 0;
    s.joint_alpha = trial % 4 < 2;
    s.max_mean_distance = s.normalised_distance ? 1e3 : 1.0;
    s.catch_up_per_observation = 2;
    s.onset_window_seconds = 0.1;
    if (trial % 8 == 7) s.recognition_seconds = 2.5;  // O = 64 observations are stored before T_obs
    s.lazy_alpha_sums = true;
    if (trial % 3 == 0) s.lazy_alpha_ratio = 1.0;     // the tightest bound: the most catching up
    if (trial % 4 == 3) s.lazy_alpha_budget = 8;      // a small per-call budget: current sums wait too
    E::Settings e = s;
    e.lazy_alpha_sums = false;
    ASSERT_EQ(lazy->init(*set, s), Status::kOk);
    ASSERT_EQ(eager->init(*set, e), Status::kOk);
    const int k = trial % Sizes::kTasks;
    const int a = int(rng() % unsigned(set->alpha_count[k]));
    const double duration = set->alphas[k][a] * set->mean_duration[k] * (trial % 5 == 4 ? 1.3 : 1.0);
    W w = test::sampleWeights<Sizes>(*set, k, rng);
    if (trial % 6 == 5) w += 0.3 * test::sampleWeights<Sizes>(*set, (k + 1) % Sizes::kTasks, rng);  // between two tasks
    const int n = int((kStill + 3.0) / kDt);
    std::normal_distribution<double> jitter(0.0, 2.0), noise(0.0, 0.003);
    std::vector<std::pair<double, int>> arrivals;
    for (int i = 0; i < n; ++i) arrivals.push_back({i + (trial % 2 ? std::abs(jitter(rng)) : 0.0), i});
    std::sort(arrivals.begin(), arrivals.end());
    std::vector<E::Vector> ys(n);
    for (int i = 0; i < n; ++i) {
      ys[i] = test::evaluate<Sizes>(*set, w, i * kDt, kStill, duration);
      for (int c = 0; c < Sizes::kTrajectories; ++c) ys[i](c) += noise(rng);
    }
    bool wasCurrent[Sizes::kTasks][Sizes::kMaxAlphas];
    for (auto& row : wasCurrent) std::fill(std::begin(row), std::end(row), true);
    int newest = -1;
    for (const auto& [arrival, i] : arrivals) {
      (void)arrival;
      const bool inOrder = i > newest;
      if (inOrder) newest = i;
      const Status sl = inOrder ? lazy->observe(i * kDt, ys[i]) : lazy->observeLate(i * kDt, ys[i]);
      const Status se = inOrder ? eager->observe(i * kDt, ys[i]) : eager->observeLate(i * kDt, ys[i]);
      ASSERT_EQ(sl, se);
      lazy->idle();
      eager->idle();
      ASSERT_EQ(lazy->mode(), eager->mode()) << "trial " << trial << " observation " << i;
      ASSERT_EQ(lazy->task(), eager->task()) << "trial " << trial << " observation " << i;
      ASSERT_EQ(lazy->alphaIndex(), eager->alphaIndex()) << "trial " << trial << " observation " << i;
      ASSERT_EQ(lazy->counters().reselections, eager->counters().reselections);
      ASSERT_EQ(lazy->counters().conditioned, eager->counters().conditioned);
      ASSERT_EQ(lazy->counters().fallbacks, eager->counters().fallbacks);
      ASSERT_TRUE(lazy->conditionedMeans() == eager->conditionedMeans()) << "trial " << trial << " observation " << i;
      for (int kk = 0; kk < Sizes::kTasks; ++kk)
        for (int aa = 0; aa < set->alpha_count[kk]; ++aa) {
          const bool current = lazy->alphaSumCurrent(kk, aa);
          if (current) {
            ASSERT_EQ(lazy->alphaDistance(kk, aa), eager->alphaDistance(kk, aa)) << "trial " << trial << " (" << kk << ", " << aa << ")";
            if (!wasCurrent[kk][aa]) ++caughtUp;
          } else {
            ASSERT_LE(lazy->alphaDistance(kk, aa), eager->alphaDistance(kk, aa));
            ++lagging;
          }
          wasCurrent[kk][aa] = current;
        }
    }
    lazyResiduals += lazy->counters().alpha_residuals;
    eagerResiduals += eager->counters().alpha_residuals;
  }
  std::printf("[lazy S18] residuals lazy %llu, eager %llu; %d lagging sum-observations, %d catch-ups\n",
              static_cast<unsigned long long>(lazyResiduals), static_cast<unsigned long long>(eagerResiduals), lagging, caughtUp);
  EXPECT_LT(lazyResiduals, eagerResiduals);
  EXPECT_GT(lagging, 0) << "no sum was ever left behind: the lazy path was not exercised";
  EXPECT_GT(caughtUp, 0) << "no lagging sum was ever caught up: the catch-up path was not exercised";
}

}  // namespace

namespace {

TEST(DeferChoice, TheSameChoicesOneCallLaterAndNoCallPushesTwiceAndAdopts) {
  // defer_choice moves a provisional (task, alpha) choice whose observe()
  // already computed two pushes' S17/S18 residuals (the onset window's last
  // observation and this one) to the next call. Against the engine without
  // it, call by call (observe(), observeLate() for jittered ones, idle()
  // after none, some or each deferring observation): every S17/S18 sum bit-identical after
  // every call; the same sequence of (mode, task, alpha, final) states and
  // counters, each change at the same call or one call later; no call of the
  // deferring engine both computes two pushes and copies a prior or
  // conditions (the engine without it does: the test can fail); a choice
  // made by idle() leaves the posterior bit for bit as the choice made at
  // once; at the end of each motion both posteriors agree to rounding.
  const auto set = test::makeSyntheticSet<Sizes>(8765);
  auto spread = std::make_unique<E>();
  auto eager = std::make_unique<E>();
  std::mt19937 rng(4242);
  int push_residuals = 0;
  for (int k = 0; k < Sizes::kTasks; ++k) push_residuals += set->alpha_count[k];
  int deferred = 0, by_idle = 0, eager_heavy = 0;
  struct State {
    int mode, task, alpha, final_;
    std::uint32_t recognised, reselections, fallbacks, motions;
    bool operator==(const State& o) const {
      return mode == o.mode && task == o.task && alpha == o.alpha && final_ == o.final_ && recognised == o.recognised &&
             reselections == o.reselections && fallbacks == o.fallbacks && motions == o.motions;
    }
  };
  auto state = [](const E& e) {
    const auto& c = e.counters();
    return State{int(e.mode()), e.task(), e.alphaIndex(), e.taskFinal() ? 1 : 0, c.recognised, c.reselections, c.fallbacks, c.motions};
  };
  for (int trial = 0; trial < 40; ++trial) {
    E::Settings s = extendedSettings();
    s.onset_window_seconds = 0.1;
    s.early_min_displacement = 0.001;  // the choice as soon as the onset window is in: right after its two-push call
    s.catch_up_per_observation = trial % 4 >= 2 ? 1 : 2;  // and the controller's split: one per observation, three per spare call
    s.catch_up_per_idle = trial % 4 >= 2 ? 3 : -1;
    s.normalised_distance = trial % 2 == 0;
    s.max_mean_distance = s.normalised_distance ? 1e3 : 1.0;
    s.defer_choice = true;
    E::Settings e = s;
    e.defer_choice = false;
    ASSERT_EQ(spread->init(*set, s), Status::kOk);
    ASSERT_EQ(eager->init(*set, e), Status::kOk);
    const int k = trial % Sizes::kTasks;
    const int a = int(rng() % unsigned(set->alpha_count[k]));
    const double duration = set->alphas[k][a] * set->mean_duration[k];
    const W w = test::sampleWeights<Sizes>(*set, k, rng);
    const int n = int((kStill + 3.0) / kDt);
    std::normal_distribution<double> jitter(0.0, 1.5), noise(0.0, 0.002);
    std::vector<std::pair<double, int>> arrivals;
    for (int i = 0; i < n; ++i) arrivals.push_back({i + (trial % 4 == 3 ? std::abs(jitter(rng)) : 0.0), i});
    std::sort(arrivals.begin(), arrivals.end());
    std::vector<E::Vector> ys(n);
    for (int i = 0; i < n; ++i) {
      ys[i] = test::evaluate<Sizes>(*set, w, i * kDt, kStill, duration);
      for (int c = 0; c < Sizes::kTrajectories; ++c) ys[i](c) += noise(rng);
    }
    std::vector<std::pair<int, State>> cs, ce;  // (call, state) at each change
    int call = 0, newest = -1;
    auto step = [&](const std::function<void(E&)>& f) {
      const E::Counters before = spread->counters();
      f(*spread);
      const E::Counters eager_before = eager->counters();
      f(*eager);
      const auto& c = spread->counters();
      const int pushes = int((c.alpha_residuals - before.alpha_residuals + unsigned(push_residuals) - 1) / unsigned(push_residuals));
      EXPECT_LE(pushes, 2) << "trial " << trial << " call " << call;
      if (pushes == 2) {
        EXPECT_EQ(c.priors, before.priors) << "trial " << trial << " call " << call << ": two pushes and a prior";
        EXPECT_EQ(c.conditioned, before.conditioned) << "trial " << trial << " call " << call << ": two pushes and a conditioning";
      }
      const auto& ec = eager->counters();
      if ((ec.alpha_residuals - eager_before.alpha_residuals + unsigned(push_residuals) - 1) / unsigned(push_residuals) == 2 &&
          ec.priors > eager_before.priors)
        ++eager_heavy;
      for (int kk = 0; kk < Sizes::kTasks; ++kk) {
        ASSERT_EQ(spread->distance(kk), eager->distance(kk)) << "trial " << trial << " call " << call;
        for (int aa = 0; aa < set->alpha_count[kk]; ++aa)
          ASSERT_EQ(spread->alphaDistance(kk, aa), eager->alphaDistance(kk, aa)) << "trial " << trial << " call " << call;
      }
      const State ts = state(*spread), te = state(*eager);
      if (cs.empty() || !(cs.back().second == ts)) cs.push_back({call, ts});
      if (ce.empty() || !(ce.back().second == te)) ce.push_back({call, te});
      ++call;
    };
    for (const auto& [arrival, i] : arrivals) {
      (void)arrival;
      const bool in_order = i > newest;
      if (in_order) newest = i;
      const Mode before_mode = spread->mode();
      step([&](E& en) { (void)(in_order ? en.observe(i * kDt, ys[i]) : en.observeLate(i * kDt, ys[i])); });
      if (before_mode == Mode::kRecognising && spread->mode() == Mode::kRecognising && eager->mode() == Mode::kPredicting) ++deferred;
      // Spare calls: trial % 3 == 0 none, 1 after a quarter of the observations, 2 right after each deferral.
      const bool was_deferred = spread->mode() == Mode::kRecognising && eager->mode() == Mode::kPredicting;
      if ((trial % 3 == 1 && rng() % 4 == 0) || (trial % 3 == 2 && was_deferred)) {
        step([](E& en) { en.idle(); });
        if (was_deferred && spread->mode() == Mode::kPredicting) {
          ++by_idle;  // the idle() made the deferred choice and ran both catch-up batches: as if chosen at once
          ASSERT_TRUE(spread->conditionedMeans() == eager->conditionedMeans()) << "trial " << trial;
          ASSERT_EQ(spread->backlog(), eager->backlog()) << "trial " << trial;
        }
      }
    }
    ASSERT_EQ(cs.size(), ce.size()) << "trial " << trial;
    for (std::size_t c = 0; c < cs.size(); ++c) {
      EXPECT_TRUE(cs[c].second == ce[c].second) << "trial " << trial << " change " << c;
      EXPECT_GE(cs[c].first, ce[c].first) << "trial " << trial << " change " << c;
      EXPECT_LE(cs[c].first, ce[c].first + 1) << "trial " << trial << " change " << c;
    }
    if (spread->mode() == Mode::kPredicting && eager->mode() == Mode::kPredicting && spread->backlog() == 0 && eager->backlog() == 0) {
      EXPECT_LT((spread->conditionedMeans() - eager->conditionedMeans()).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    }
  }
  std::printf("[defer_choice] %d choices deferred, made by idle() %d; the engine without it: %d calls with two pushes and a prior\n",
              deferred, by_idle, eager_heavy);
  EXPECT_GT(deferred, 0) << "no choice was deferred: the path was not exercised";
  EXPECT_GT(by_idle, 0);
  EXPECT_GT(deferred, by_idle) << "no deferred choice was made by an observe()";
  EXPECT_GT(eager_heavy, 0) << "the engine without defer_choice never pushed twice and adopted: the bound tests nothing";
}

}  // namespace
