// Per-tick instruction counts of the whole controller tick under callgrind,
// over replayed Multiple Tasks test motions (compensated; replay_ticks.hpp):
// counters zeroed right before each tick(), one dump "tick M J" (motion M,
// tick J) right after it. Run it through toolchain/callgrind-ticks.sh, which
// also splits every tick into stages at the controller's (and the IK's)
// stage clock reads. Outside valgrind the client requests are no-ops.
//   controller_tick_instructions [motions=all] [first=0]
// PRESCIENT_CHOICES=FILE (outside valgrind): every tick's mode, engine mode,
// task, alpha index, provisional/final, the engine's counters, a digest of
// the bits of every S17/S18 distance sum and the joint commands (%.17g) to
// FILE, one line per tick, to diff the recognition results, the sums and the
// command stream of two builds tick by tick.
#include <valgrind/callgrind.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <memory>

#include "controller/replay_ticks.hpp"
#include "replay/replay.hpp"

int main(int argc, char** argv) {
  using prescient::test::ReplayTicks;
  const auto tests = prescient::hil::loadDatasetSplit(PRESCIENT_DATASETS_DIR, "multiple_tasks", "test");
  const std::size_t first = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 0;
  std::size_t count = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : tests.size();
  if (first >= tests.size()) {
    std::fprintf(stderr, "error: first motion %zu of %zu\n", first, tests.size());
    return 2;
  }
  if (count == 0 || first + count > tests.size()) count = tests.size() - first;
  auto ctl = std::make_unique<ReplayTicks::C>();
  auto out = std::make_unique<ReplayTicks::C::Output>();
  char name[48];
  std::FILE* choices = nullptr;
  if (const char* f = std::getenv("PRESCIENT_CHOICES")) {
    choices = std::fopen(f, "w");
    if (!choices) {
      std::fprintf(stderr, "error: cannot write %s\n", f);
      return 2;
    }
  }
  long ticks = 0;
  for (std::size_t m = first; m < first + count; ++m) {
    const ReplayTicks motion(tests[m].second);
    std::printf("motion %zu %s %d ticks\n", m, tests[m].first.file.c_str(), motion.ticks());
    std::fflush(stdout);
    const bool ok = motion.run(
        *ctl, *out,
        [&](int j) {
          std::snprintf(name, sizeof name, "tick %zu %d", m, j);
          CALLGRIND_ZERO_STATS;
        },
        [&](int j, const ReplayTicks::C::Output& o) {
          CALLGRIND_DUMP_STATS_AT(name);
          if (!choices) return;
          const auto& e = ctl->engine();
          const auto& c = e.counters();
          std::fprintf(choices, "%zu %d %d %d %d %d %d %u %u %u %u %u", m, j, static_cast<int>(o.mode), static_cast<int>(e.mode()), e.task(),
                       e.alphaIndex(), e.taskFinal() ? 1 : 0, c.recognised, c.reselections, c.conditioned, c.fallbacks, c.motions);
          std::uint64_t digest = 1469598103934665603ull;  // FNV-1a over the sums' bits
          auto mix = [&digest](double v) {
            std::uint64_t b;
            std::memcpy(&b, &v, sizeof b);
            digest = (digest ^ b) * 1099511628211ull;
          };
          for (int k = 0; k < ReplayTicks::C::Engine::K; ++k) {
            mix(e.distance(k));
            for (int a = 0; a < ReplayTicks::C::Engine::A; ++a) mix(e.alphaDistance(k, a));
          }
          std::fprintf(choices, " %016llx", static_cast<unsigned long long>(digest));
          for (int q = 0; q < o.q.size(); ++q) std::fprintf(choices, " %.17g", o.q[q]);
          std::fprintf(choices, "\n");
        });
    if (!ok) {
      std::fprintf(stderr, "error: %s: controller init or tick failed\n", tests[m].first.file.c_str());
      return 1;
    }
    ticks += motion.ticks();
  }
  if (choices) std::fclose(choices);
  std::printf("controller_tick_instructions: %zu motions, %ld ticks%s\n", count, ticks, RUNNING_ON_VALGRIND ? " (under valgrind)" : "");
  return 0;
}
