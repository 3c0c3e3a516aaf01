// Per-tick instruction counts of the IK tick under callgrind: the reaching
// motion of bench_ik (reaching_motion.hpp), one callgrind dump per tick
// ("tick N"), counters zeroed right before each step(). Run it through
// toolchain/callgrind-ticks.sh; outside valgrind the client requests are
// no-ops and it just runs the ticks.
//   ik_tick_instructions [ticks=4000]
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstdlib>
#include <memory>

#include "ik/reaching_motion.hpp"

int main(int argc, char** argv) {
  const long ticks = argc > 1 ? std::atol(argv[1]) : 4000;
  if (ticks <= 0) {
    std::fprintf(stderr, "usage: %s [ticks > 0]\n", argv[0]);
    return 2;
  }
  auto ik = std::make_unique<prescient::ik::NancyIk>();
  prescient::test::ReachingMotion motion;
  if (!motion.reset(*ik)) {
    std::fprintf(stderr, "error: IK init failed\n");
    return 1;
  }
  prescient::ik::NancyIk::Result res;
  int held = 0, max_iterations = 0;
  char name[32];
  for (long tick = 0; tick < ticks; ++tick) {
    const auto& refs = motion.at(tick);
    std::snprintf(name, sizeof name, "tick %ld", tick);
    CALLGRIND_ZERO_STATS;
    const auto status = ik->step(refs, res);
    CALLGRIND_DUMP_STATS_AT(name);
    if (status != prescient::ik::Status::kOk) ++held;
    if (res.qp_iterations > max_iterations) max_iterations = res.qp_iterations;
  }
  std::printf("ik_tick_instructions: %ld ticks, %d held, max %d QP iterations%s\n", ticks, held, max_iterations,
              RUNNING_ON_VALGRIND ? " (under valgrind)" : "");
  return 0;
}
