// The whole controller tick (link -> ProMP -> blend -> IK) over the replayed
// Multiple Tasks test motions (compensated; the replay's network, see
// tests/controller/replay_ticks.hpp), timed per stage from Output::times: median, p99, max,
// and the noise-robust worst case: every motion is replayed kRepetitions
// (5) times from a fresh init(), and robust_max is the maximum over all tick
// indices of the per-tick minimum over the repetitions
// (tests/support/tick_stats.hpp).
//   PRESCIENT_BENCH_MOTIONS=n  only the first n test motions (default: all)
//   PRESCIENT_BENCH_REPETITIONS=r  replays of the whole sequence (default 5)
//   PRESCIENT_BENCH_PREFETCH=0 without Controller::Settings::prefetch_prior
//   PRESCIENT_BENCH_CSV=FILE   every tick's per-stage minimum over the repetitions
//                              (motion, tick, link, promp, blend, ik, total, cpu; us)
//   PRESCIENT_BENCH_WARM=1     every tick is first run untimed on the saved
//                              controller bytes, which are then put back, and
//                              timed the second time: the tick with its code,
//                              tables and state in the cache (the same ticks,
//                              dry_tick_test); the difference to the default
//                              run is what the tick's cache misses cost
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "controller/replay_ticks.hpp"
#include "replay/replay.hpp"
#include "support/tick_stats.hpp"

namespace {

using prescient::test::ReplayTicks;
using prescient::test::TickSeries;

constexpr int kDefaultRepetitions = 5;

double threadCpuUs() {
  timespec c;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c);
  return static_cast<double>(c.tv_sec) * 1e6 + static_cast<double>(c.tv_nsec) * 1e-3;
}

const std::vector<ReplayTicks>& motions() {
  static const std::vector<ReplayTicks> m = [] {
    std::vector<ReplayTicks> r;
    const auto tests = prescient::hil::loadDatasetSplit(PRESCIENT_DATASETS_DIR, "multiple_tasks", "test");
    const char* env = std::getenv("PRESCIENT_BENCH_MOTIONS");
    const std::size_t n = env ? std::min<std::size_t>(tests.size(), std::strtoul(env, nullptr, 10)) : tests.size();
    for (std::size_t i = 0; i < n; ++i) r.emplace_back(tests[i].second);
    return r;
  }();
  return m;
}

void BM_ControllerTickReplay(benchmark::State& state) {
  const auto& ms = motions();
  std::vector<std::size_t> offset;
  std::size_t ticks = 0;
  for (const auto& m : ms) {
    offset.push_back(ticks);
    ticks += static_cast<std::size_t>(m.ticks());
  }
  const char* names[] = {"link", "promp", "blend", "ik", "total", "cpu"};
  std::vector<TickSeries> s(6, TickSeries(ticks));
  const char* reps_env = std::getenv("PRESCIENT_BENCH_REPETITIONS");
  const int repetitions = reps_env && std::atoi(reps_env) > 0 ? std::atoi(reps_env) : kDefaultRepetitions;
  for (auto& x : s) x.reserve(static_cast<std::size_t>(repetitions));
  auto ctl = std::make_unique<ReplayTicks::C>();
  auto out = std::make_unique<ReplayTicks::C::Output>();
  const char* warm_env = std::getenv("PRESCIENT_BENCH_WARM");
  const int warm_mode = warm_env ? std::atoi(warm_env) : 0;
  const bool warm = warm_mode == 1;
  volatile std::uint64_t sink = 0;
  std::vector<unsigned char> saved(warm ? sizeof(ReplayTicks::C) : 0);
  auto dry_out = std::make_unique<ReplayTicks::C::Output>();
  std::uint64_t overruns = 0;
  bool ok = true;
  for (auto _ : state) {
    for (int rep = 0; rep < repetitions; ++rep) {
      for (std::size_t k = 0; k < ms.size(); ++k) {
        double c0 = 0;
        ok = ms[k].run(
                 *ctl, *out,
                 [&](int j) {
                   if (warm) {  // the same tick, run once and undone (dry_tick_test)
                     std::memcpy(saved.data(), static_cast<const void*>(ctl.get()), sizeof(ReplayTicks::C));
                     (void)ctl->tick(static_cast<std::int64_t>(j) * 10'000'000LL, *dry_out);
                     std::memcpy(static_cast<void*>(ctl.get()), saved.data(), sizeof(ReplayTicks::C));
                   }
                   if (warm_mode == 2) {  // data only: the object and every ProMP table, not the code
                     const auto& set = prescient::generated::multiple_tasks::kSet;
                     sink = sink + ctl->warm() + ReplayTicks::C::Engine::touchLines(&set, sizeof(set));
                   }
                   c0 = threadCpuUs();
                 },
                 [&](int j, const ReplayTicks::C::Output& o) {
                   const double c1 = threadCpuUs();
                   const std::size_t i = offset[k] + static_cast<std::size_t>(j);
                   const double v[6] = {o.times.link_us, o.times.promp_us, o.times.blend_us, o.times.ik_us, o.times.total_us, c1 - c0};
                   for (int t = 0; t < 6; ++t) s[t].add(i, v[t]);
                 },
                 [&](ReplayTicks::C::Settings& st) {
                   if (const char* e = std::getenv("PRESCIENT_LAZY_ALPHA")) st.promp.lazy_alpha_sums = std::atoi(e) != 0;
                   if (const char* e = std::getenv("PRESCIENT_BENCH_PREFETCH")) st.prefetch_prior = std::atoi(e) != 0;
                 }) &&
             ok;
        overruns += ctl->overruns();
      }
    }
  }
  if (!ok) state.SkipWithError("controller init or tick failed");
  for (int t = 0; t < 6; ++t) {
    const std::string n = names[t];
    state.counters[n + "_median_us"] = s[t].median();
    state.counters[n + "_p99_us"] = s[t].p99();
    state.counters[n + "_max_us"] = s[t].max();
    state.counters[n + "_robust_max_us"] = s[t].robustMax();
  }
  // Where the worst ticks are: motion index and tick within it.
  auto where = [&](std::size_t i) {
    std::size_t k = 0;
    while (k + 1 < offset.size() && offset[k + 1] <= i) ++k;
    return std::make_pair(k, i - (offset.empty() ? 0 : offset[k]));
  };
  const auto raw = where(s[4].maxTick()), rob = where(s[4].robustMaxTick());
  state.counters["total_max_motion"] = static_cast<double>(raw.first);
  state.counters["total_max_tick"] = static_cast<double>(raw.second);
  state.counters["total_robust_max_motion"] = static_cast<double>(rob.first);
  state.counters["total_robust_max_tick"] = static_cast<double>(rob.second);
  // That tick's stages (each its minimum over the repetitions, as the total's).
  for (int t = 0; t < 4; ++t)
    state.counters[std::string("total_robust_max_") + names[t] + "_us"] = s[t].perTickMin()[s[4].robustMaxTick()];
  state.counters["warm_rerun"] = warm ? 1 : 0;
  if (const char* csv = std::getenv("PRESCIENT_BENCH_CSV")) {
    if (std::FILE* f = std::fopen(csv, "w")) {
      std::fprintf(f, "motion,tick,link,promp,blend,ik,total,cpu\n");
      for (std::size_t i = 0; i < ticks; ++i) {
        const auto w = where(i);
        std::fprintf(f, "%zu,%zu", w.first, w.second);
        for (int t = 0; t < 6; ++t) std::fprintf(f, ",%.3f", s[t].perTickMin()[i]);
        std::fprintf(f, "\n");
      }
      std::fclose(f);
    }
  }
  state.counters["total_robust_median_us"] = s[4].robustMedian();
  state.counters["total_robust_p99_us"] = s[4].robustP99();
  state.counters["motions"] = static_cast<double>(ms.size());
  state.counters["ticks_per_repetition"] = static_cast<double>(ticks);
  state.counters["repetitions"] = repetitions;
  state.counters["overruns"] = static_cast<double>(overruns);
}
BENCHMARK(BM_ControllerTickReplay)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
