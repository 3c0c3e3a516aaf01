// The scale sweep's ProMP axis for one K (PRESCIENT_SCALE_K; see bench_scale.cpp):
// the six (N, m) configs, each a synthetic primitive set replayed as one motion.
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "prescient/controller/controller.hpp"
#include "prescient/multiple_tasks/promp_tables.hpp"
#include "prescient/promp/engine.hpp"
#include "promp/synthetic.hpp"
#include "scale/scale_common.hpp"

namespace prescient::scale {
namespace {

constexpr double kDt = 0.02;

template <int K, int N, int M>
Row runPromp() {
  using Sizes = promp::PrimitiveSizes<K, N, M, 10, 101, 200, 100>;
  using E = promp::Engine<Sizes>;
  const auto set = promp::test::makeSyntheticSet<Sizes>(17 + K + N + M, 0.01, 10);
  auto engine = std::make_unique<E>();
  auto pred = std::make_unique<typename E::Prediction>();
  // The controller's engine settings (controller::defaultPrompSettings), the
  // distance bound opened for the synthetic set's units.
  typename E::Settings s;
  const auto c = controller::Controller<generated::multiple_tasks::Sizes>::defaultPrompSettings();
  s.onset_speed = c.onset_speed;
  s.onset_window_seconds = c.onset_window_seconds;
  s.end_speed = c.end_speed;
  s.early_seconds = c.early_seconds;
  s.early_min_displacement = c.early_min_displacement;
  s.alpha_update_seconds = c.alpha_update_seconds;
  s.normalised_distance = c.normalised_distance;
  s.joint_alpha = c.joint_alpha;
  s.posterior_divergence = c.posterior_divergence;
  s.catch_up_per_observation = c.catch_up_per_observation;
  s.max_mean_distance = 1e3;
  s.observation_std.setConstant(0.005);
  std::mt19937 rng(5);
  const int task = K / 2;
  const double duration = set->alphas[task][4] * set->mean_duration[task];
  const auto w = promp::test::sampleWeights<Sizes>(*set, task, rng);
  constexpr double kStill = 0.5;
  const int n = int((kStill + duration + 1.0) / kDt);
  std::vector<typename E::Vector> ys(n);
  for (int i = 0; i < n; ++i) ys[i] = promp::test::evaluate<Sizes>(*set, w, i * kDt, kStill, duration);
  // Per observation: stage (0 none, 1 recognise, 2 predict), min time of observe and query.
  std::vector<int> stage(n, 0);
  std::vector<double> tObs(n, 1e300), tQuery(n, 1e300), residuals(n, 0);
  const int reps = grind() ? 1 : kRepetitions;
  std::vector<char> queried(n, 0);
  char nameRec[96], nameOther[96], nameQuery[96];
  for (int r = 0; r < reps; ++r) {
    if (engine->init(*set, s) != promp::Status::kOk) std::printf("error: init K=%d N=%d m=%d\n", K, N, M);
    for (int i = 0; i < n; ++i) {
      auto choosing = [&] {
        return engine->mode() == promp::Mode::kRecognising || (engine->mode() == promp::Mode::kPredicting && !engine->taskFinal());
      };
      const bool choosingBefore = choosing();
      const bool predicting = engine->mode() == promp::Mode::kPredicting && engine->taskFinal();
      const auto before = engine->counters().alpha_residuals;
      // The stage is known after the call (the onset observation starts recognising): both names ready.
      std::snprintf(nameRec, sizeof nameRec, "scale recognise %d %d %d %d", K, N, M, i);
      std::snprintf(nameOther, sizeof nameOther, "scale %s %d %d %d %d", predicting ? "predict" : "idle", K, N, M, i);
      CALLGRIND_ZERO_STATS;
      const double t0 = nowUs();
      (void)engine->observe(i * kDt, ys[i]);
      const double t1 = nowUs();
      const bool rec = choosingBefore || choosing();
      CALLGRIND_DUMP_STATS_AT(rec ? nameRec : nameOther);
      stage[i] = rec ? 1 : (predicting ? 2 : 0);
      residuals[i] = double(engine->counters().alpha_residuals - before);
      engine->idle();
      queried[i] = engine->mode() != promp::Mode::kIdle;
      std::snprintf(nameQuery, sizeof nameQuery, "scale %s %d %d %d %d", queried[i] ? "query" : "query-idle", K, N, M, i);
      CALLGRIND_ZERO_STATS;
      const double t2 = nowUs();
      (void)engine->queryAhead(1.5, 0.01, *pred);
      const double t3 = nowUs();
      CALLGRIND_DUMP_STATS_AT(nameQuery);
      tObs[i] = std::min(tObs[i], t1 - t0);
      tQuery[i] = std::min(tQuery[i], t3 - t2);
    }
  }
  std::vector<double> rec, prd, qry;
  double peak = 0, peakRes = 0;
  for (int i = 0; i < n; ++i) {
    if (stage[i] == 1) rec.push_back(tObs[i]);
    if (stage[i] == 2) prd.push_back(tObs[i]);
    if (queried[i]) qry.push_back(tQuery[i]);
    if (stage[i] == 1 && tObs[i] > peak) peak = tObs[i], peakRes = residuals[i];
  }
  return {K, N, M, stat(rec), stat(prd), stat(qry), peakRes};
}

}  // namespace

#define PRESCIENT_SCALE_CAT2(a, b) a##b
#define PRESCIENT_SCALE_CAT(a, b) PRESCIENT_SCALE_CAT2(a, b)
std::vector<Row> PRESCIENT_SCALE_CAT(prompRows, PRESCIENT_SCALE_K)() {
  constexpr int K = PRESCIENT_SCALE_K;
  return {runPromp<K, 20, 15>(), runPromp<K, 20, 25>(), runPromp<K, 20, 40>(),
          runPromp<K, 40, 15>(), runPromp<K, 40, 25>(), runPromp<K, 40, 40>()};
}

}  // namespace prescient::scale
