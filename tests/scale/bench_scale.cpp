// How the tick's cost grows with the problem (issue 15, "Scale"): the ProMP
// stage over primitives K in {5, 9, 20, 50}, basis functions m in {15, 25, 40}
// and channels N in {20, 40} (synthetic primitive sets, compile-time sizes,
// A = 10 alphas, O = 200 stored observations, H = 100 horizon samples, the
// controller's engine settings), and the self-collision stage on the iCub's
// 256 checked pairs vs all 378 capsule pairs. Not a ctest test (slow to build
// and run): `cmake --build build --target bench_scale`, then
//   ./build/tests/scale/bench_scale            µs per stage, fitted exponents
//   toolchain/callgrind-scale.sh               the same cases in instructions
// ProMP stages per observation (50 Hz, one motion per config, replayed
// kRepetitions times from a fresh init(); per observation the minimum over the
// repetitions, then the median / max over the motion's observations):
//   recognise  observe() while (task, alpha) may still change: S17 + S18 sums
//   predict    observe() once the task is final: S19-S23 conditioning (+ catch-up)
//   query      query(): the command and the H-sample horizon (S24-S26)
// Under valgrind one repetition, each call between CALLGRIND_ZERO_STATS and a
// dump named "scale <stage> <K> <N> <m> <i>" (callgrind-scale.sh groups them).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "prescient/multiple_tasks/promp_tables.hpp"
#include "prescient/collision/icub_nancy01.hpp"
#include "prescient/controller/controller.hpp"
#include "prescient/promp/engine.hpp"
#include "promp/synthetic.hpp"

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define RUNNING_ON_VALGRIND 0
#define CALLGRIND_ZERO_STATS
#define CALLGRIND_DUMP_STATS_AT(x) (void)(x)
#endif

namespace {

using namespace prescient;
constexpr int kRepetitions = 5;
constexpr double kDt = 0.02;

double nowUs() {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Stat {
  double median = 0, max = 0;
};
Stat stat(std::vector<double> v) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  return {v[(v.size() - 1) / 2], v.back()};
}

struct Row {
  int K, N, M;
  Stat recognise, predict, query;
  double residualsPeak;  // S18 residuals in the costliest observation
};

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
  s.onsetSpeed = c.onsetSpeed;
  s.onsetWindowSeconds = c.onsetWindowSeconds;
  s.endSpeed = c.endSpeed;
  s.earlySeconds = c.earlySeconds;
  s.earlyMinDisplacement = c.earlyMinDisplacement;
  s.alphaUpdateSeconds = c.alphaUpdateSeconds;
  s.normalisedDistance = c.normalisedDistance;
  s.jointAlpha = c.jointAlpha;
  s.posteriorDivergence = c.posteriorDivergence;
  s.catchUpPerObservation = c.catchUpPerObservation;
  s.maxMeanDistance = 1e3;
  s.observationStd.setConstant(0.005);
  std::mt19937 rng(5);
  const int task = K / 2;
  const double duration = set->alphas[task][4] * set->meanDuration[task];
  const auto w = promp::test::sampleWeights<Sizes>(*set, task, rng);
  constexpr double kStill = 0.5;
  const int n = int((kStill + duration + 1.0) / kDt);
  std::vector<typename E::Vector> ys(n);
  for (int i = 0; i < n; ++i) ys[i] = promp::test::evaluate<Sizes>(*set, w, i * kDt, kStill, duration);
  // Per observation: stage (0 none, 1 recognise, 2 predict), min time of observe and query.
  std::vector<int> stage(n, 0);
  std::vector<double> tObs(n, 1e300), tQuery(n, 1e300), residuals(n, 0);
  const bool grind = RUNNING_ON_VALGRIND;
  const int reps = grind ? 1 : kRepetitions;
  char name[96];
  for (int r = 0; r < reps; ++r) {
    if (engine->init(*set, s) != promp::Status::kOk) std::printf("error: init K=%d N=%d m=%d\n", K, N, M);
    for (int i = 0; i < n; ++i) {
      const bool choosing = engine->mode() == promp::Mode::kRecognising ||
                            (engine->mode() == promp::Mode::kPredicting && !engine->taskFinal());
      const bool predicting = engine->mode() == promp::Mode::kPredicting && engine->taskFinal();
      stage[i] = choosing ? 1 : (predicting ? 2 : 0);
      const auto before = engine->counters().alphaResiduals;
      if (grind) {
        std::snprintf(name, sizeof name, "scale %s %d %d %d %d", stage[i] == 1 ? "recognise" : (stage[i] == 2 ? "predict" : "idle"), K,
                      N, M, i);
        CALLGRIND_ZERO_STATS;
      }
      const double t0 = nowUs();
      (void)engine->observe(i * kDt, ys[i]);
      const double t1 = nowUs();
      if (grind) CALLGRIND_DUMP_STATS_AT(name);
      residuals[i] = double(engine->counters().alphaResiduals - before);
      engine->idle();
      if (grind) {
        std::snprintf(name, sizeof name, "scale query %d %d %d %d", K, N, M, i);
        CALLGRIND_ZERO_STATS;
      }
      const double t2 = nowUs();
      (void)engine->queryAhead(1.5, 0.01, *pred);
      const double t3 = nowUs();
      if (grind) CALLGRIND_DUMP_STATS_AT(name);
      tObs[i] = std::min(tObs[i], t1 - t0);
      tQuery[i] = std::min(tQuery[i], t3 - t2);
    }
  }
  std::vector<double> rec, prd, qry;
  double peak = 0, peakRes = 0;
  for (int i = 0; i < n; ++i) {
    if (stage[i] == 1) rec.push_back(tObs[i]);
    if (stage[i] == 2) prd.push_back(tObs[i]);
    if (engine->mode() != promp::Mode::kIdle || stage[i] != 0) qry.push_back(tQuery[i]);
    if (stage[i] == 1 && tObs[i] > peak) peak = tObs[i], peakRes = residuals[i];
  }
  return {K, N, M, stat(rec), stat(prd), stat(qry), peakRes};
}

// log(cost) = c + a log K + b log N + g log m, least squares over the configs.
void fit(const std::vector<Row>& rows, const char* label, double (*cost)(const Row&)) {
  Eigen::MatrixXd X(rows.size(), 4);
  Eigen::VectorXd y(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    X(i, 0) = 1;
    X(i, 1) = std::log(rows[i].K);
    X(i, 2) = std::log(rows[i].N);
    X(i, 3) = std::log(rows[i].M);
    y(i) = std::log(std::max(cost(rows[i]), 1e-3));
  }
  const Eigen::Vector4d b = X.colPivHouseholderQr().solve(y);
  const double rms = std::sqrt((X * b - y).squaredNorm() / double(rows.size()));
  std::printf("  %-18s cost ~ %.3g us x K^%.2f N^%.2f m^%.2f   (rms log residual %.2f)\n", label, std::exp(b(0)), b(1), b(2), b(3), rms);
}

// --- self-collision: the iCub's 256 checked pairs vs all 378 -------------------
using NancyRobot = kinematics::NancyRobot;
constexpr int kAllPairs = NancyRobot::kCapsules * (NancyRobot::kCapsules - 1) / 2;
const model::CollisionPair* allPairs() {
  static model::CollisionPair p[kAllPairs];
  int n = 0;
  for (int a = 0; a < NancyRobot::kCapsules; ++a)
    for (int b = a + 1; b < NancyRobot::kCapsules; ++b) p[n++] = {std::int16_t(a), std::int16_t(b)};
  return p;
}
struct AllPairsRobot : NancyRobot {
  static constexpr int kCollisionPairs = kAllPairs;
  static const model::CollisionPair* collisionPairs() { return allPairs(); }
};

template <class Robot>
void runCollision(const char* label) {
  using Kin = kinematics::Kinematics<Robot>;
  using SC = collision::SelfCollision<Robot, collision::kNancyMaxCollisionRows>;
  auto kin = std::make_unique<Kin>();
  auto sc = std::make_unique<SC>();
  auto rows = std::make_unique<typename SC::Rows>();
  if (sc->init({}) != collision::Status::kOk) std::printf("error: collision init\n");
  std::mt19937_64 rng(21);
  const auto* joints = Robot::joints();
  std::vector<double> us;
  double queried = 0, close = 0;
  const bool grind = RUNNING_ON_VALGRIND;
  char name[64];
  for (int p = 0; p < (grind ? 50 : 500); ++p) {
    typename Kin::JointVector q;
    for (int j = 0; j < Robot::kDofs; ++j)  // near home: 30 % of each joint's range around its middle
      q[j] = 0.5 * (joints[j].lower + joints[j].upper) +
             0.15 * (joints[j].upper - joints[j].lower) * std::uniform_real_distribution<double>(-1, 1)(rng);
    if (kin->update(kinematics::Pose{}, q) != kinematics::Status::kOk) continue;
    collision::Stats st;
    double best = 1e300;
    for (int r = 0; r < (grind ? 1 : kRepetitions); ++r) {
      if (grind) {
        std::snprintf(name, sizeof name, "scale collision-%d %d 0 0 %d", Robot::kCollisionPairs, Robot::kCollisionPairs, p);
        CALLGRIND_ZERO_STATS;
      }
      const double t0 = nowUs();
      (void)sc->update(*kin, *rows, st);
      best = std::min(best, nowUs() - t0);
      if (grind) CALLGRIND_DUMP_STATS_AT(name);
    }
    us.push_back(best);
    queried += st.queried;
    close += st.close;
  }
  const Stat s = stat(us);
  std::printf("  %-24s pairs %3d: median %7.1f us, max %7.1f us; FCL queries per update %.1f, close pairs %.1f\n", label,
              Robot::kCollisionPairs, s.median, s.max, queried / double(us.size()), close / double(us.size()));
}

}  // namespace

int main() {
  std::vector<Row> rows;
  std::printf("ProMP stage per observation, us (min over %d replays per observation; median / max over the motion)\n", kRepetitions);
  std::printf("   K  N   m | recognise med    max  (S18 residuals at max) | predict med    max | query med    max\n");
  auto add = [&](Row r) {
    rows.push_back(r);
    std::printf("  %2d %2d %3d | %13.1f %6.1f  (%4.0f)                | %11.1f %6.1f | %9.1f %6.1f\n", r.K, r.N, r.M, r.recognise.median,
                r.recognise.max, r.residualsPeak, r.predict.median, r.predict.max, r.query.median, r.query.max);
    std::fflush(stdout);
  };
#define PRESCIENT_SCALE_M(K, N) add(runPromp<K, N, 15>()), add(runPromp<K, N, 25>()), add(runPromp<K, N, 40>())
#define PRESCIENT_SCALE_N(K) PRESCIENT_SCALE_M(K, 20), PRESCIENT_SCALE_M(K, 40)
  PRESCIENT_SCALE_N(5);
  PRESCIENT_SCALE_N(9);
  PRESCIENT_SCALE_N(20);
  PRESCIENT_SCALE_N(50);
  std::printf("fitted exponents (log-log least squares over the %zu configs):\n", rows.size());
  fit(rows, "recognise max", [](const Row& r) { return r.recognise.max; });
  fit(rows, "recognise median", [](const Row& r) { return r.recognise.median; });
  fit(rows, "predict median", [](const Row& r) { return r.predict.median; });
  fit(rows, "predict max", [](const Row& r) { return r.predict.max; });
  fit(rows, "query median", [](const Row& r) { return r.query.median; });
  std::printf("self-collision update per posture (500 random postures near home, min over %d):\n", kRepetitions);
  runCollision<NancyRobot>("iCub checked pairs");
  runCollision<AllPairsRobot>("all capsule pairs");
  return 0;
}
