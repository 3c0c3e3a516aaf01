// The machine's own stalls (issue 15): under SCHED_FIFO, a loop that only
// reads clocks (CLOCK_MONOTONIC, the TSC, the thread's CPU time) for a few
// seconds; every gap between two iterations longer than 20 us is the
// machine's (interrupts, the hypervisor), never this code's. For each gap it
// prints what the thread's CPU clock, the TSC, the context switches and the
// interrupt count (/proc/stat, all CPUs) saw: a gap with CPU time = wall time
// and no interrupt is a stall the guest cannot see and charges to the thread.
// Not run by ctest or CI. ./build/bench/stall_probe [seconds, default 0.8]
// (SCHED_FIFO spinning: keep it under ~0.9 s, the kernel's RT throttling
// stops a FIFO task for 50 ms per second beyond that.)
#include <fcntl.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>
#include <x86intrin.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

std::int64_t ns(clockid_t c) {
  timespec t;
  clock_gettime(c, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

long interrupts(int fd) {
  char b[16384];
  const ssize_t n = pread(fd, b, sizeof b - 1, 0);
  if (n <= 0) return -1;
  b[n] = '\0';
  const char* p = std::strstr(b, "\nintr ");
  return p ? std::atol(p + 6) : -1;
}

struct Gap {
  std::int64_t wall, cpu;
  double tsc;
  long involuntary, irq;
};

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 0.8;
  sched_param sp{};
  sp.sched_priority = 50;
  const bool fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
  (void)mlockall(MCL_CURRENT | MCL_FUTURE);
  const int stat = open("/proc/stat", O_RDONLY | O_CLOEXEC);
  // The TSC's rate against CLOCK_MONOTONIC over 50 ms.
  const std::int64_t a = ns(CLOCK_MONOTONIC);
  const std::uint64_t ta = __rdtsc();
  while (ns(CLOCK_MONOTONIC) - a < 50000000) {
  }
  const double ghz = static_cast<double>(__rdtsc() - ta) / static_cast<double>(ns(CLOCK_MONOTONIC) - a);
  std::vector<Gap> gaps;
  gaps.reserve(1 << 16);
  rusage ru{};
  getrusage(RUSAGE_THREAD, &ru);
  long ivcsw = ru.ru_nivcsw, irq = interrupts(stat), iterations = 0;
  const std::int64_t end = ns(CLOCK_MONOTONIC) + static_cast<std::int64_t>(seconds * 1e9);
  std::int64_t pm = ns(CLOCK_MONOTONIC), pc = ns(CLOCK_THREAD_CPUTIME_ID);
  std::uint64_t pt = __rdtsc();
  for (;;) {
    std::int64_t m = ns(CLOCK_MONOTONIC);
    std::uint64_t t = __rdtsc();
    std::int64_t c = ns(CLOCK_THREAD_CPUTIME_ID);
    ++iterations;
    if (m - pm > 20000 && gaps.size() < gaps.capacity()) {
      getrusage(RUSAGE_THREAD, &ru);
      const long i = interrupts(stat);
      gaps.push_back({m - pm, c - pc, static_cast<double>(t - pt) / ghz, ru.ru_nivcsw - ivcsw, i - irq});
      ivcsw = ru.ru_nivcsw;
      irq = i;
      m = ns(CLOCK_MONOTONIC);  // the bookkeeping's own time is not a gap
      t = __rdtsc();
      c = ns(CLOCK_THREAD_CPUTIME_ID);
    }
    pm = m;
    pc = c;
    pt = t;
    if (m > end) break;
  }
  std::printf("%s, %.2f s, %ld iterations (%.0f ns each), TSC %.3f GHz; gaps > 20 us: %zu\n", fifo ? "SCHED_FIFO 50" : "SCHED_OTHER (FIFO refused)",
              seconds, iterations, seconds * 1e9 / static_cast<double>(iterations), ghz, gaps.size());
  std::sort(gaps.begin(), gaps.end(), [](const Gap& x, const Gap& y) { return x.wall > y.wall; });
  std::size_t charged = 0, charged_quiet = 0;
  for (const Gap& g : gaps) {
    const bool full = g.cpu > g.wall * 8 / 10;
    charged += full;
    charged_quiet += full && g.irq == 0 && g.involuntary == 0;
  }
  std::printf("of them, CPU time >= 0.8 x wall time: %zu (with no interrupt on any CPU and no context switch: %zu)\n", charged, charged_quiet);
  std::printf("longest gaps:      wall us      TSC us      CPU us  invol. switches  interrupts (all CPUs)\n");
  for (std::size_t k = 0; k < std::min<std::size_t>(20, gaps.size()); ++k)
    std::printf("             %10.1f  %10.1f  %10.1f  %15ld  %10ld\n", gaps[k].wall * 1e-3, gaps[k].tsc * 1e-3, gaps[k].cpu * 1e-3, gaps[k].involuntary,
                gaps[k].irq);
  return 0;
}
