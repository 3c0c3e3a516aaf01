// The cold controller tick (issue 15, the real-time loop): the work per tick
// (receive + tick) of a replayed Multiple Tasks motion (compensated;
// replay_ticks.hpp) when, before each tick's receive, the caches are cooled
// as the real loop's 10 ms sleep and the other processes cool them, against
// the same ticks back to back. Measurable on a busy machine: the eviction is
// done by the benchmark itself, not left to whatever else runs.
//
// Cooling (the first argument of each benchmark), done after tick j-1 and
// before the receive of tick j; tick 0 is not sampled:
//   back_to_back  nothing (the warm tick: what bench_controller measures)
//   syscall       one system call: on a kernel with page-table isolation
//                 and no PCID (this VM: "Meltdown: Mitigation; PTI", no pcid
//                 flag) every kernel entry flushes the user TLB, as the loop's
//                 recvmsg/clock_nanosleep do
//   l1i           64 KiB of straight-line code (nops) executed: the L1i and
//                 the op cache hold none of the tick's code
//   l2            l1i + a 3 MiB buffer read line by line + the syscall: L1d,
//                 L1i, L2 (1 MiB here; the aarch64 target's L2 is taken as
//                 2-3 MiB) and the TLB hold nothing of the tick, the L3 does
//   llc           the same with PRESCIENT_EVICT_LLC_MIB (default 64 MiB, 2x a
//                 32 MiB Zen 5 L3; the VM reports no usable L3 size): also
//                 the L3 holds nothing of the tick (memory-cold)
//   sleep         clock_nanosleep 10 ms: the real loop's idle; what the other
//                 processes do meanwhile decides (machine-dependent)
// Preparation (the second argument), after the cooling and before the
// receive, i.e. what the loop's --warm step does shortly before the deadline:
//   none | warm (Controller::warm(): one load per line of the controller
//   object and of the ProMP tables the next tick uses) | dry_tick (the UDP
//   loop's --warm-mode dry: the controller's bytes saved, the next tick run
//   ahead on them, the bytes restored, then Controller::warm(); the real
//   ticks stay bit-identical, tests/controller/dry_tick_test.cpp)
// Counters: work_* (receive + tick, steady_clock around both) and tick_*
// (Output::times.total_us), median / p99 / max over repetitions x ticks and
// the robust values (per-tick minimum over the repetitions,
// tests/support/tick_stats.hpp), the 1-minute load average at the start.
//   PRESCIENT_BENCH_MOTIONS=n  the first n test motions (default 1: motion 0,
//                              bottle_table_00, the UDP session's motion)
//   PRESCIENT_BENCH_REPS=r     repetitions (default 3)
#include <benchmark/benchmark.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "controller/replay_ticks.hpp"
#include "replay/replay.hpp"
#include "support/tick_stats.hpp"

namespace {

using prescient::test::ReplayTicks;
using prescient::test::TickSeries;

enum class Cool { kBackToBack, kSyscall, kL1i, kL2, kLlc, kSleep };
enum class Prep { kNone, kWarm, kDryTick };

std::size_t envSize(const char* name, std::size_t fallback) {
  const char* e = std::getenv(name);
  return e ? std::strtoul(e, nullptr, 10) : fallback;
}

const std::vector<ReplayTicks>& motions() {
  static const std::vector<ReplayTicks> m = [] {
    std::vector<ReplayTicks> r;
    const auto tests = prescient::hil::loadDatasetSplit(PRESCIENT_DATASETS_DIR, "multiple_tasks", "test");
    const std::size_t n = std::min<std::size_t>(tests.size(), envSize("PRESCIENT_BENCH_MOTIONS", 1));
    for (std::size_t i = 0; i < n; ++i) r.emplace_back(tests[i].second);
    return r;
  }();
  return m;
}

// 64 KiB of nops on x86-64 (256 KiB on aarch64), executed once: twice the L1i.
__attribute__((noinline)) void codeSlide() { asm volatile(".rept 65536\n\tnop\n\t.endr" ::: "memory"); }

class Cooler {
 public:
  explicit Cooler(Cool c) : cool_(c) {
    const std::size_t mib = c == Cool::kL2 ? 3 : (c == Cool::kLlc ? envSize("PRESCIENT_EVICT_LLC_MIB", 64) : 0);
    buf_.assign(mib << 20, 1);  // every page faulted in now, not during the measurement
  }
  void operator()() {
    switch (cool_) {
      case Cool::kBackToBack:
        return;
      case Cool::kSyscall:
        (void)syscall(SYS_getppid);
        return;
      case Cool::kL1i:
        codeSlide();
        return;
      case Cool::kL2:
      case Cool::kLlc: {
        const unsigned char* p = buf_.data();
        unsigned s = 0;
        for (std::size_t i = 0; i < buf_.size(); i += 64) s += p[i];
        benchmark::DoNotOptimize(s);
        codeSlide();
        (void)syscall(SYS_getppid);
        return;
      }
      case Cool::kSleep: {
        timespec ts{0, 10'000'000};
        (void)clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, nullptr);
        return;
      }
    }
  }

 private:
  Cool cool_;
  std::vector<unsigned char> buf_;
};

void BM_ColdTick(benchmark::State& state, Cool cool, Prep prep) {
  const auto& ms = motions();
  const std::size_t reps = std::max<std::size_t>(1, envSize("PRESCIENT_BENCH_REPS", 3));
  std::vector<std::size_t> offset;
  std::size_t ticks = 0;
  for (const auto& m : ms) {
    offset.push_back(ticks);
    ticks += static_cast<std::size_t>(m.ticks()) - 1;  // tick 0 not sampled
  }
  TickSeries work(ticks), tick(ticks);
  work.reserve(reps);
  tick.reserve(reps);
  Cooler cooler(cool);
  auto ctl = std::make_unique<ReplayTicks::C>();
  auto out = std::make_unique<ReplayTicks::C::Output>();
  auto scratch = std::make_unique<ReplayTicks::C::Output>();
  std::unique_ptr<unsigned char[]> backup(prep == Prep::kDryTick ? new unsigned char[sizeof(ReplayTicks::C)] : nullptr);
  double load = 0;
  (void)getloadavg(&load, 1);
  std::uint64_t digest = 0;
  bool ok = true;
  using Clock = std::chrono::steady_clock;
  for (auto _ : state) {
    for (std::size_t rep = 0; rep < reps; ++rep) {
      for (std::size_t k = 0; k < ms.size(); ++k) {
        Clock::time_point start{};
        ok = ms[k].run(
                 *ctl, *out, [](int) {},
                 [&](int j, const ReplayTicks::C::Output& o) {
                   const auto end = Clock::now();
                   if (j > 0) {
                     const std::size_t i = offset[k] + static_cast<std::size_t>(j) - 1;
                     work.add(i, std::chrono::duration<double, std::micro>(end - start).count());
                     tick.add(i, o.times.total_us);
                   }
                   // Cool and prepare for tick j + 1, whose receive follows this call.
                   cooler();
                   if (prep == Prep::kDryTick) {  // the next tick run ahead and undone: what it touches is cached
                     std::memcpy(static_cast<void*>(backup.get()), static_cast<const void*>(ctl.get()), sizeof(ReplayTicks::C));
                     (void)ctl->tick(static_cast<std::int64_t>(j + 1) * 10'000'000LL, *scratch);
                     std::memcpy(static_cast<void*>(ctl.get()), static_cast<const void*>(backup.get()), sizeof(ReplayTicks::C));
                   }
                   if (prep != Prep::kNone) digest += ctl->warm();
                   start = Clock::now();
                 }) &&
             ok;
      }
    }
  }
  benchmark::DoNotOptimize(digest);
  if (!ok) state.SkipWithError("controller init or tick failed");
  state.counters["work_median_us"] = work.median();
  state.counters["work_p99_us"] = work.p99();
  state.counters["work_max_us"] = work.max();
  state.counters["work_robust_median_us"] = work.robustMedian();
  state.counters["work_robust_p99_us"] = work.robustP99();
  state.counters["work_robust_max_us"] = work.robustMax();
  state.counters["tick_median_us"] = tick.median();
  state.counters["tick_p99_us"] = tick.p99();
  state.counters["tick_max_us"] = tick.max();
  state.counters["load1"] = load;
  state.counters["repetitions"] = static_cast<double>(reps);
  state.counters["ticks"] = static_cast<double>(ticks);  // sampled, per repetition
}

BENCHMARK_CAPTURE(BM_ColdTick, back_to_back, Cool::kBackToBack, Prep::kNone)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ColdTick, syscall, Cool::kSyscall, Prep::kNone)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ColdTick, l1i, Cool::kL1i, Prep::kNone)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ColdTick, l2, Cool::kL2, Prep::kNone)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ColdTick, l2_warm, Cool::kL2, Prep::kWarm)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ColdTick, llc, Cool::kLlc, Prep::kNone)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ColdTick, llc_warm, Cool::kLlc, Prep::kWarm)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ColdTick, llc_dry_tick, Cool::kLlc, Prep::kDryTick)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ColdTick, sleep, Cool::kSleep, Prep::kNone)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ColdTick, sleep_warm, Cool::kSleep, Prep::kWarm)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ColdTick, sleep_dry_tick, Cool::kSleep, Prep::kDryTick)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
