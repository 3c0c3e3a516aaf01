// Run: build/bench/bench_qp   (or --benchmark_filter=38 for one size)
//      build/bench/bench_qp --dump FILE [--motions N]
// The second form records the IK's QPs instead (host-tools build only): every tick of the
// compensated replay of the Multiple Tasks test motions (the first N, default all 41; the
// replay's network tau_f = tau_b = 750 ms, sigma = 100 ms, as tests/controller/replay_ticks.hpp)
// is written to FILE in the QP-sequence format (docs/QP_SEQUENCE.md), for
// `prescient-qp --sequence FILE`. Keep FILE out of the repository (about 12 KB per QP).
// Benchmark: the IK-shaped QP (n = 32 and n = 38, 13 equalities, n bounds, 40 general rows,
// H = J^T J + 1e-2 I) whose data drift by ~1 % every tick; the solver is warm-started from the
// previous tick's active set. Each solve is timed on its own (the drift is not timed); the
// program prints median, p99 and max over the samples, iterations and allocations per solve.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "qp/ik_shaped_qp.hpp"
#include "support/alloc_counter.hpp"

#if defined(PRESCIENT_QP_DUMP)
#include <cstring>
#include <exception>
#include <memory>
#include <string>

#include "controller/replay_ticks.hpp"
#include "qp_sequence.hpp"
#endif

namespace {

template <int N>
void BM_DriftingIkQp(benchmark::State& state) {
  using Gen = prescient::qp::test::DriftingIkQp<N>;
  using Qp = typename Gen::Qp;
  const bool warm = state.range(0) != 0;
  const double task_error = static_cast<double>(state.range(1)) / 100.0;
  Gen gen(42, task_error);
  Qp solver;
  solver.settings().warm_start = warm;
  typename Qp::Problem p;
  typename Qp::Solution s;
  for (int i = 0; i < 200; ++i) {  // reach the stationary regime, warm the caches
    gen.tick(p);
    benchmark::DoNotOptimize(solver.solve(p, s));
  }
  std::vector<double> samples_us;
  samples_us.reserve(static_cast<std::size_t>(state.max_iterations));
  long iterations = 0, active_ineq = 0, not_optimal = 0, max_iter = 0;
  std::size_t allocations = 0;
  for (auto _ : state) {
    gen.tick(p);
    prescient::test::CountingScope count;
    const auto t0 = std::chrono::steady_clock::now();
    const prescient::qp::Status st = solver.solve(p, s);
    const auto t1 = std::chrono::steady_clock::now();
    allocations += count.allocations();
    benchmark::DoNotOptimize(st);
    const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
    state.SetIterationTime(us * 1e-6);
    samples_us.push_back(us);
    iterations += s.iterations;
    max_iter = std::max<long>(max_iter, s.iterations);
    active_ineq += s.active_count - Gen::kEq;
    if (st != prescient::qp::Status::kOptimal) ++not_optimal;
  }
  std::sort(samples_us.begin(), samples_us.end());
  const std::size_t k = samples_us.size();
  const double median = samples_us[k / 2];
  const double p99 = samples_us[std::min(k - 1, (k * 99) / 100)];
  const double worst = samples_us.back();
  const double solves = static_cast<double>(k);
  state.counters["median_us"] = median;
  state.counters["p99_us"] = p99;
  state.counters["max_us"] = worst;
  state.counters["iter_per_solve"] = static_cast<double>(iterations) / solves;
  state.counters["active_ineq"] = static_cast<double>(active_ineq) / solves;
  state.counters["allocs_per_solve"] = static_cast<double>(allocations) / solves;
  state.counters["not_optimal"] = static_cast<double>(not_optimal);
  std::printf("n=%d task_error=%.2f %s: %zu solves  median %.1f us  p99 %.1f us  max %.1f us  iterations/solve %.2f (max %ld)  "
              "active inequalities %.1f  allocations/solve %.2f  non-optimal %ld\n",
              N, task_error, warm ? "warm" : "cold", k, median, p99, worst, static_cast<double>(iterations) / solves, max_iter,
              static_cast<double>(active_ineq) / solves, static_cast<double>(allocations) / solves, not_optimal);
}

// Args: {warm start, task error x 100}. The task error sets how many inequalities are active:
// n = 32 with 2.00 and n = 38 with 0.50 give ~18-19 active inequalities (the reference
// shape); n = 38 with 2.00 is a harder variant with ~24 active.
BENCHMARK_TEMPLATE(BM_DriftingIkQp, 32)
    ->Args({1, 200})
    ->Args({0, 200})
    ->Iterations(20000)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_DriftingIkQp, 38)
    ->Args({1, 50})
    ->Args({0, 50})
    ->Args({1, 200})
    ->Iterations(20000)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

#if defined(PRESCIENT_QP_DUMP)
int dump(const std::string& path, std::size_t max_motions) {
  using prescient::test::ReplayTicks;
  using Ik = ReplayTicks::C::Ik;
  const auto tests = prescient::hil::loadDatasetSplit(PRESCIENT_DATASETS_DIR, "multiple_tasks", "test");
  const std::size_t motions = std::min(max_motions, tests.size());
  auto ctl = std::make_unique<ReplayTicks::C>();
  auto out = std::make_unique<ReplayTicks::C::Output>();
  prescient::qp::host::SequenceWriter w(path, Ik::kN, Ik::kEq, Ik::kIneq, prescient::ik::Settings<Ik::kDofs>{}.qp_max_iterations);
  for (std::size_t k = 0; k < motions; ++k) {
    const ReplayTicks r(tests[k].second);
    const bool ok = r.run(
        *ctl, *out, [](int) {},
        [&](int j, const ReplayTicks::C::Output&) { w.add(static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(j), ctl->ik().qpProblem()); });
    if (!ok) {
      std::fprintf(stderr, "error: %s: controller init or tick failed\n", tests[k].second.name.c_str());
      return 1;
    }
    std::fprintf(stderr, "%s: %d ticks\n", tests[k].second.name.c_str(), r.ticks());
  }
  const std::uint64_t count = w.count();
  w.close();
  std::printf("%s: %llu QPs of %zu motions (n %d, equalities %d, general rows %d)\n", path.c_str(),
              static_cast<unsigned long long>(count), motions, Ik::kN, Ik::kEq, Ik::kIneq);
  return 0;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) != "--dump") continue;
#if defined(PRESCIENT_QP_DUMP)
    if (i + 1 >= argc) {
      std::fprintf(stderr, "usage: bench_qp --dump FILE [--motions N]\n");
      return 2;
    }
    std::size_t motions = ~std::size_t{0};
    for (int j = 1; j + 1 < argc; ++j)
      if (std::string(argv[j]) == "--motions") motions = std::strtoul(argv[j + 1], nullptr, 10);
    try {
      return dump(argv[i + 1], motions);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 1;
    }
#else
    std::fprintf(stderr, "error: --dump needs the host tools (PRESCIENT_HOST_TOOLS)\n");
    return 1;
#endif
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
