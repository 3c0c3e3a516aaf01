// The whole IK tick (FK + Jacobians + FCL distances + QP) on a replayed
// reaching motion (right hand out and back, minimum-jerk, 4 s, repeated; see
// reaching_motion.hpp), timed per tick: median, p99, max, the per-stage
// medians, and the noise-robust worst case: the 4,000-tick sequence is
// replayed kRepetitions times from a fresh init(), and robust_max_us is the
// maximum over tick indices of the per-tick minimum over the repetitions
// (tests/support/tick_stats.hpp): the tick's own worst cost, with the shared
// machine's preemption / steal mostly removed.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <sys/resource.h>
#include <memory>
#include <vector>

#include "ik/reaching_motion.hpp"
#include "support/tick_stats.hpp"

namespace {

using prescient::ik::NancyIk;

constexpr int kTicks = 4000;
constexpr int kRepetitions = 5;

long minorFaults() {
  rusage u;
  getrusage(RUSAGE_THREAD, &u);
  return u.ru_minflt;
}

double threadCpuUs() {
  timespec c;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c);
  return static_cast<double>(c.tv_sec) * 1e6 + static_cast<double>(c.tv_nsec) * 1e-3;
}

void BM_IkTickReaching(benchmark::State& state) {
  auto ik = std::make_unique<NancyIk>();
  prescient::test::ReachingMotion motion;
  prescient::test::TickSeries total(kTicks), cpu(kTicks), qp(kTicks), coll(kTicks), kin(kTicks), integ(kTicks);
  for (auto* s : {&total, &cpu, &qp, &coll, &kin, &integ}) s->reserve(kRepetitions);
  std::vector<double> iters, first_tick, first_faults;
  iters.reserve(kTicks * kRepetitions);
  long n = 0;
  NancyIk::Result res;
  for (auto _ : state) {
    const long tick = n % kTicks;
    if (tick == 0) {  // a new repetition: the same sequence from a fresh init()
      state.PauseTiming();
      const bool ok = motion.reset(*ik);
      state.ResumeTiming();
      if (!ok) {
        state.SkipWithError("init failed");
        return;
      }
    }
    const auto& refs = motion.at(tick);
    // Thread CPU time too: excludes the time this thread was preempted (but not
    // hypervisor steal), so its maximum reflects the tick's work more closely.
    const long f0 = tick == 0 ? minorFaults() : 0;
    const double c0 = threadCpuUs();
    benchmark::DoNotOptimize(ik->step(refs, res));
    const double c1 = threadCpuUs();
    if (tick == 0) first_faults.push_back(static_cast<double>(minorFaults() - f0));
    const auto i = static_cast<std::size_t>(tick);
    cpu.add(i, c1 - c0);
    total.add(i, res.timing.total_us);
    qp.add(i, res.timing.qp_us);
    coll.add(i, res.timing.collision_us);
    kin.add(i, res.timing.tasks_us);
    integ.add(i, res.timing.integrate_us);
    iters.push_back(res.qp_iterations);
    if (tick == 0) first_tick.push_back(res.timing.total_us);
    ++n;
  }
  state.counters["median_us"] = total.median();
  state.counters["p99_us"] = total.p99();
  state.counters["max_us"] = total.max();
  state.counters["max_tick"] = static_cast<double>(total.maxTick());
  // The noise-robust worst case: max over ticks of the per-tick minimum.
  state.counters["robust_max_us"] = total.robustMax();
  state.counters["robust_max_tick"] = static_cast<double>(total.robustMaxTick());
  state.counters["robust_median_us"] = total.robustMedian();
  state.counters["robust_p99_us"] = total.robustP99();
  state.counters["cpu_median_us"] = cpu.median();
  state.counters["cpu_p99_us"] = cpu.p99();
  state.counters["cpu_max_us"] = cpu.max();
  state.counters["cpu_robust_max_us"] = cpu.robustMax();
  // Tick 0 of the first repetition (cold: first touch of the IK object's pages
  // and caches) vs the least of the later repetitions' tick 0 (warm).
  if (!first_tick.empty()) {
    state.counters["tick0_cold_us"] = first_tick.front();
    state.counters["tick0_warm_us"] =
        first_tick.size() > 1 ? *std::min_element(first_tick.begin() + 1, first_tick.end()) : first_tick.front();
    // Page faults (first touch) during tick 0: first repetition, and the most of the later ones.
    state.counters["tick0_cold_faults"] = first_faults.front();
    state.counters["tick0_warm_faults"] =
        first_faults.size() > 1 ? *std::max_element(first_faults.begin() + 1, first_faults.end()) : first_faults.front();
  }
  state.counters["qp_median_us"] = qp.median();
  state.counters["qp_robust_max_us"] = qp.robustMax();
  state.counters["collision_median_us"] = coll.median();
  state.counters["collision_robust_max_us"] = coll.robustMax();
  state.counters["tasks_median_us"] = kin.median();
  state.counters["tasks_robust_max_us"] = kin.robustMax();
  state.counters["integrate_median_us"] = integ.median();
  state.counters["integrate_robust_max_us"] = integ.robustMax();
  state.counters["qp_iters_median"] = prescient::test::quantile(iters, 0.5);
  state.counters["qp_iters_max"] = prescient::test::quantile(iters, 1.0);
  state.counters["repetitions"] = kRepetitions;
}
BENCHMARK(BM_IkTickReaching)->Iterations(kTicks * kRepetitions)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
