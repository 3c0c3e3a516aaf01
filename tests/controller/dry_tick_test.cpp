// The UDP robot loop's warm step (hil/udp, --warm-mode dry, issue 15): before
// each deadline it saves the controller's bytes, runs the next tick ahead on
// them, and puts the bytes back into the same object. The real ticks must
// then be exactly those of a loop without the warm step: on a replayed
// Multiple Tasks motion (replay_ticks.hpp) every tick's joint commands,
// reference, mode, task, alpha, QP iterations and IK status are compared bit
// for bit, and the dry ticks must really have changed the state (else the
// restore is untested); the counters show no trace of the dry ticks.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <vector>

#include "controller/replay_ticks.hpp"
#include "replay/replay.hpp"

namespace {

using prescient::test::ReplayTicks;
using C = ReplayTicks::C;

bool sameBits(const C::Output& a, const C::Output& b) {
  return std::memcmp(a.q.data(), b.q.data(), sizeof(double) * static_cast<std::size_t>(a.q.size())) == 0 &&
         std::memcmp(a.reference.data(), b.reference.data(), sizeof(double) * static_cast<std::size_t>(a.reference.size())) == 0 &&
         std::memcmp(&a.alpha, &b.alpha, sizeof a.alpha) == 0 && a.mode == b.mode && a.task == b.task &&
         a.qp_iterations == b.qp_iterations && a.ik_status == b.ik_status && a.packets == b.packets;
}

TEST(DryTick, SavedRunAheadRestoredGivesTheSameTicks) {
  if (!std::filesystem::exists(std::filesystem::path(PRESCIENT_DATASETS_DIR) / "manifest.csv"))
    GTEST_SKIP() << "skipped: datasets not found at " << PRESCIENT_DATASETS_DIR << " (build the 'datasets' target)";
  const auto tests = prescient::hil::loadDatasetSplit(PRESCIENT_DATASETS_DIR, "multiple_tasks", "test");
  ASSERT_FALSE(tests.empty());
  const ReplayTicks motion(tests[0].second);
  auto ctl = std::make_unique<C>();
  auto out = std::make_unique<C::Output>();
  std::vector<C::Output> expected;
  ASSERT_TRUE(motion.run(*ctl, *out, [](int) {}, [&](int, const C::Output& o) { expected.push_back(o); }));

  // As the loop: after tick j (before tick j + 1's packets are received) the
  // tick at j + 1's deadline is run ahead on the saved bytes, which are then put back.
  auto warmed = std::make_unique<C>();
  auto dry_out = std::make_unique<C::Output>();
  std::vector<unsigned char> saved(sizeof(C));
  int changed = 0, mismatches = 0, first_mismatch = -1;
  ASSERT_TRUE(motion.run(*warmed, *out, [](int) {}, [&](int j, const C::Output& o) {
    if (!sameBits(o, expected[static_cast<std::size_t>(j)])) {
      if (first_mismatch < 0) first_mismatch = j;
      ++mismatches;
    }
    std::memcpy(saved.data(), static_cast<const void*>(warmed.get()), sizeof(C));
    (void)warmed->tick(static_cast<std::int64_t>(j + 1) * 10'000'000LL, *dry_out);
    changed += std::memcmp(saved.data(), static_cast<const void*>(warmed.get()), sizeof(C)) != 0;
    std::memcpy(static_cast<void*>(warmed.get()), saved.data(), sizeof(C));
  }));
  EXPECT_EQ(mismatches, 0) << "first at tick " << first_mismatch;
  EXPECT_EQ(changed, motion.ticks()) << "every dry tick changes the state (the restore is what is tested)";
  EXPECT_EQ(warmed->prompCounters().motions, ctl->prompCounters().motions);
  // The dry ticks left no trace in the counters either (the stage timers are the object's last bytes).
  EXPECT_EQ(warmed->ticks(), ctl->ticks());
  for (int stage = 0; stage < 5; ++stage) EXPECT_EQ(warmed->timer(stage).count(), ctl->timer(stage).count()) << "stage " << stage;
  EXPECT_EQ(warmed->linkCounters().delivered, ctl->linkCounters().delivered);
  EXPECT_EQ(warmed->linkCounters().late_delivered, ctl->linkCounters().late_delivered);
}

}  // namespace
