// link::SequenceWindow (the replay protection of receiver.hpp and the echo
// window of feedback.hpp) against an independent oracle: the set of every
// sequence number marked, in unwrapped 64-bit numbers. A number is seen when
// it was marked and lies within kSize of the highest marked; behind when it
// lies kSize or more below it (marking it does nothing); new otherwise.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <set>

#include "prescient/link/sequence_window.hpp"

namespace {

using prescient::link::SequenceWindow;
using Class = SequenceWindow<256>::Class;

struct Oracle {
  std::set<std::int64_t> marked;
  std::int64_t highest = 0;
  bool started = false;
  Class classify(std::int64_t s) const {
    if (!started || s > highest) return Class::kNew;
    if (highest - s >= 256) return Class::kBehind;
    return marked.count(s) ? Class::kSeen : Class::kNew;
  }
  void mark(std::int64_t s) {
    if (started && highest - s >= 256) return;  // behind the window: not marked
    if (!started || s > highest) highest = s;
    started = true;
    marked.insert(s);
  }
};

TEST(SequenceWindow, MatchesTheSetOracleOverRandomStreamsAcrossTheWrap) {
  std::mt19937_64 rng(7);
  for (int run = 0; run < 20; ++run) {
    SequenceWindow<256> w;
    Oracle o;
    // Start just below the uint32 wrap on half of the runs.
    std::int64_t base = run % 2 ? 0x100000000LL - 300 : 1000;
    std::int64_t head = base;
    for (int i = 0; i < 5000; ++i) {
      // Mostly in order, some reordering, duplicates, old ones and jumps ahead.
      const int kind = static_cast<int>(rng() % 10);
      std::int64_t s = head;
      if (kind < 6) s = ++head;
      else if (kind < 8) s = head - static_cast<std::int64_t>(rng() % 300);
      else if (kind == 8) s = head - static_cast<std::int64_t>(rng() % 5);
      else head = s = head + 1 + static_cast<std::int64_t>(rng() % 400);
      if (o.started && s < o.highest - (1LL << 30)) continue;  // the oracle's numbers are unwrapped only near the head
      const auto seq = static_cast<std::uint32_t>(s & 0xffffffffLL);
      ASSERT_EQ(static_cast<int>(w.classify(seq)), static_cast<int>(o.classify(s))) << "run " << run << " step " << i << " seq " << s;
      if (rng() % 3 != 0) {  // not every packet is accepted
        w.mark(seq);
        o.mark(s);
        ASSERT_EQ(w.highest(), static_cast<std::uint32_t>(o.highest & 0xffffffffLL));
      }
    }
  }
}

TEST(SequenceWindow, ResetForgetsEveryNumber) {
  SequenceWindow<256> w;
  EXPECT_FALSE(w.started());
  EXPECT_EQ(w.classify(5), Class::kNew);
  w.mark(5);
  EXPECT_EQ(w.classify(5), Class::kSeen);
  EXPECT_EQ(w.classify(4), Class::kNew);
  w.mark(5 + 256);
  EXPECT_EQ(w.classify(5), Class::kBehind);
  EXPECT_EQ(w.classify(6), Class::kNew);  // within the window, never marked
  w.reset();
  EXPECT_FALSE(w.started());
  EXPECT_EQ(w.classify(5 + 256), Class::kNew);
  w.mark(3);  // the window starts again at 3: 261 is ahead, not seen
  EXPECT_EQ(w.classify(5 + 256), Class::kNew);
  EXPECT_EQ(w.classify(3), Class::kSeen);
}

}  // namespace
