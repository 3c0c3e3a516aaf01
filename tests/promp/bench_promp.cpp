// Google Benchmark: the sizes, N = 20 trajectories, m = 25 basis
// functions, K = 9 tasks (|S_alpha| = 10, H = 100). Targets: conditioning of
// all N on one observation <= 10 us; the S17 recognition update over K tasks
// <= 2 us; a query of the command plus H = 100 samples <= 10 us.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "engine_access.hpp"
#include "prescient/promp/engine.hpp"
#include "synthetic.hpp"

namespace {
using namespace prescient::promp;
using Sizes = PrimitiveSizes</*K*/ 9, /*N*/ 20, /*m*/ 25, /*A*/ 10, /*S*/ 101, /*O*/ 120, /*H*/ 100>;
using E = Engine<Sizes>;
constexpr double kDt = 0.01;

struct Setup {
  std::unique_ptr<PrimitiveSet<Sizes>> set;
  std::unique_ptr<E> engine = std::make_unique<E>();
  std::unique_ptr<E::Prediction> pred = std::make_unique<E::Prediction>();
  E::Vector y0;
  double t = 0.0;
  int i = 0;
  /// An engine predicting task 4 on a very long motion (so every observation is conditioned).
  explicit Setup(bool predicting) {
    set = test::makeSyntheticSet<Sizes>(77);
    for (int k = 0; k < Sizes::kTasks; ++k) set->mean_duration[k] = 1.0e7;  // phase stays < 1 for any iteration count
    Eigen::Matrix<double, Sizes::kBasis, 1> phi;
    evaluateBasis(0.0, set->basis_width, phi);
    for (int n = 0; n < Sizes::kTrajectories; ++n) {
      y0(n) = 0;
      for (int c = 0; c < Sizes::kBasis; ++c) y0(n) += set->mean_weights[4][n][c] * phi(c);
    }
    E::Settings s;
    s.catch_up_per_observation = 0;
    if (!predicting) s.recognition_seconds = 1e9;
    if (engine->init(*set, s) != Status::kOk) std::abort();
    if (predicting) {
      while (engine->mode() != Mode::kPredicting) next();
      if (engine->task() != 4) std::abort();
    }
  }
  /// The hand jitters by +-3 mm at 100 Hz: "moving", close to task 4's start.
  const E::Vector& next() {
    static E::Vector y;
    y = y0;
    y.head<6>().array() += (i % 2 ? 0.003 : -0.003);
    t += kDt;
    ++i;
    if (engine->observe(t, y) != Status::kOk) std::abort();
    return y;
  }
};

void BM_ConditionAllTrajectories(benchmark::State& state) {  // (S19-S23), one observation, N = 20
  Setup s(true);
  double t_star = 1.0;
  const E::Vector y = s.y0;
  for (auto _ : state) {
    prescient::promp::EngineAccess::stepCondition(*s.engine, t_star, y);
    t_star += kDt;
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ConditionAllTrajectories);

void BM_RecognitionUpdateKTasks(benchmark::State& state) {  // (S17), one observation, K = 9
  Setup s(true);
  double t_star = 0.0;
  const E::Vector y = s.y0;
  for (auto _ : state) {
    prescient::promp::EngineAccess::stepRecognitionDistance(*s.engine, t_star, y);
    t_star += kDt;
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_RecognitionUpdateKTasks);

void BM_QueryCommandPlusHorizon100(benchmark::State& state) {  // (S24-S26)
  Setup s(true);
  // a realistic 4 s motion: the horizon (1 s at 100 Hz) spans a quarter of the phase
  const double t = s.engine->motionStart() + 0.3 * s.engine->motionDuration();
  const double step = kDt * s.engine->motionDuration() / 4.0;
  for (auto _ : state) {
    if (s.engine->query(t, step, *s.pred) != Status::kOk) std::abort();
    benchmark::DoNotOptimize(s.pred->horizon.data());
  }
}
BENCHMARK(BM_QueryCommandPlusHorizon100);

void BM_ObservePredicting(benchmark::State& state) {  // whole observe(): S17 + S29 + S19-S23
  Setup s(true);
  for (auto _ : state) benchmark::DoNotOptimize(s.next().data());
}
BENCHMARK(BM_ObservePredicting);

void BM_ObserveRecognising(benchmark::State& state) {  // whole observe(): S17 + S18 over K x |S_alpha|
  auto s = std::make_unique<Setup>(false);
  int n = 0;
  for (auto _ : state) {
    if (++n == Sizes::kMaxObservations - 4) {  // restart the motion before the window fills
      state.PauseTiming();
      s = std::make_unique<Setup>(false);
      n = 0;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(s->next().data());
  }
}
BENCHMARK(BM_ObserveRecognising);

}  // namespace


namespace {
void BM_BasisEvaluation25(benchmark::State& state) {
  Eigen::Matrix<double, 25, 1> phi;
  double v = 0.0;
  for (auto _ : state) {
    prescient::promp::evaluateBasis(v, 1.0 / 24, phi);
    v += 0.001;
    if (v > 1) v = 0;
    benchmark::DoNotOptimize(phi.data());
  }
}
BENCHMARK(BM_BasisEvaluation25);
void BM_HorizonProductLazy(benchmark::State& state) {
  Eigen::Matrix<double, 25, 20> mu = Eigen::Matrix<double, 25, 20>::Random();
  Eigen::Matrix<double, 25, 100> phi = Eigen::Matrix<double, 25, 100>::Random();
  Eigen::Matrix<double, 20, 100> out;
  for (auto _ : state) {
    out.noalias() = mu.transpose().lazyProduct(phi);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_HorizonProductLazy);
}  // namespace

namespace {
void BM_BasisSeries25x100(benchmark::State& state) {
  Eigen::Matrix<double, 25, 100> phi;
  for (auto _ : state) {
    prescient::promp::evaluateBasisSeries(0.2, 0.0025, 1.0 / 24, phi);
    benchmark::DoNotOptimize(phi.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_BasisSeries25x100);
}  // namespace

namespace {
}  // namespace
BENCHMARK_MAIN();
