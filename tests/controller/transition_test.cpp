// Jump-free transitions (controller/transition.hpp) and the delayed
// reference's jitter buffer (link/playout.hpp), checked against what they
// promise: the command stays continuous in value and rate across any absorbed
// jump, every transient reaches exactly zero, and its peak acceleration and
// speed — sampled densely, not taken from the bound it was planned with —
// stay within the limits; the jitter buffer plays a reordered, bursty stream
// out as the smooth signal it was, and survives any timestamp.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <algorithm>
#include <random>
#include <vector>

#include "prescient/controller/transition.hpp"
#include "prescient/link/playout.hpp"
#include "support/alloc_counter.hpp"

namespace {

using prescient::controller::Transition;
using prescient::controller::TransitionLimits;
constexpr int N = 5;  // channels 0-2: one group (a hand), 3 and 4 alone
using V = Transition<N>::Vector;

Transition<N> make(const TransitionLimits& l) {
  Transition<N> t;
  const int group[N] = {7, 7, 7, -1, -1};
  const TransitionLimits limits[N] = {l, l, l, l, l};
  t.init(group, limits);
  return t;
}

// Peak |acceleration| and |speed| of the transient, by central differences of
// value() on a 1 ms grid (the hand group as a 3-vector norm), until it ends.
struct Peaks {
  double accel_group = 0, speed_group = 0, accel_single = 0, speed_single = 0, seconds = 0;
  double final_value = 0;
};
Peaks sample(Transition<N> t) {
  Peaks p;
  const double h = 1e-3;
  V a = t.value();
  t.advance(h);
  V b = t.value();
  for (int k = 0; k < 20000 && t.active(); ++k) {
    t.advance(h);
    const V c = t.value();
    const V acc = (c - 2 * b + a) / (h * h), vel = (c - a) / (2 * h);
    p.accel_group = std::max(p.accel_group, acc.head<3>().norm());
    p.speed_group = std::max(p.speed_group, vel.head<3>().norm());
    p.accel_single = std::max(p.accel_single, std::max(std::abs(acc(3)), std::abs(acc(4))));
    p.speed_single = std::max(p.speed_single, std::max(std::abs(vel(3)), std::abs(vel(4))));
    p.seconds += h;
    a = b;
    b = c;
  }
  p.final_value = t.value().cwiseAbs().maxCoeff();
  return p;
}

TEST(Transition, AbsorbKeepsTheCommandContinuousInValueAndRate) {
  auto t = make({0.5, 0.2, 10.0, 0.1, 4.0});
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 0.02);
  V target = V::Zero(), target_rate = V::Zero();
  for (int tick = 0; tick < 2000; ++tick) {
    const V before = target + t.value();
    const V before_rate = target_rate + t.rate();
    if (tick % 37 == 0) {  // the source jumps in value and rate
      V dy, dv;
      for (int i = 0; i < N; ++i) dy(i) = n(rng), dv(i) = 2 * n(rng);
      target += dy;
      target_rate += dv;
      t.absorb(dy, dv);
      EXPECT_LT(((target + t.value()) - before).cwiseAbs().maxCoeff(), 1e-12) << tick;
      EXPECT_LT(((target_rate + t.rate()) - before_rate).cwiseAbs().maxCoeff(), 1e-12) << tick;
    }
    t.advance(0.01);
    target += 0.01 * target_rate;
  }
}

TEST(Transition, EveryTransientEndsAtExactlyZeroWithinTheLimits) {
  const TransitionLimits l{0.5, 0.2, 10.0, 0.1, 4.0};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> e(-0.1, 0.1), v(-0.05, 0.05);
  for (int trial = 0; trial < 300; ++trial) {
    auto t = make(l);
    V dy, dv;
    for (int i = 0; i < N; ++i) dy(i) = e(rng), dv(i) = v(rng);
    t.absorb(dy, dv);
    double longest = 0;
    for (int i = 0; i < N; ++i) longest = std::max(longest, t.duration(i));
    // The paper's S28 duration (10 ms per mm) is a lower bound.
    EXPECT_GE(t.duration(0) + 1e-12, 10.0 * dy.head<3>().norm()) << trial;
    EXPECT_GE(t.duration(3) + 1e-12, 10.0 * std::abs(dy(3))) << trial;
    EXPECT_LE(longest, l.max_seconds);
    const Peaks p = sample(t);
    EXPECT_EQ(p.final_value, 0.0) << trial;
    EXPECT_LE(p.seconds, longest + 2e-3) << trial;
    EXPECT_LE(p.accel_group, l.acceleration * 1.01) << trial;
    EXPECT_LE(p.accel_single, l.acceleration * 1.01) << trial;
    // Speed: the transient's own (its initial rate is the source's rate jump).
    EXPECT_LE(p.speed_group, std::max(l.speed, dv.head<3>().norm()) * 1.01) << trial;
    EXPECT_LE(p.speed_single, std::max(l.speed, std::max(std::abs(dv(3)), std::abs(dv(4)))) * 1.01) << trial;
  }
}

TEST(Transition, AnyInputEndsWithinTheLongestTransitionAndNonFiniteIsIgnored) {
  auto t = make({0.5, 0.2, 10.0, 0.1, 4.0});
  V dy = V::Constant(1e6), dv = V::Constant(-1e6);
  t.absorb(dy, dv);
  EXPECT_TRUE(t.value().allFinite());
  for (int i = 0; i < N; ++i) EXPECT_LE(t.duration(i), 4.0);
  const V before = t.value();
  V bad = V::Zero();
  bad(2) = std::numeric_limits<double>::quiet_NaN();
  t.absorb(bad, V::Zero());
  EXPECT_EQ(t.value(), before);
  for (int k = 0; k < 401; ++k) t.advance(0.01);
  EXPECT_FALSE(t.active());
  EXPECT_EQ(t.value().cwiseAbs().maxCoeff(), 0.0);
}

TEST(Transition, NoHeap) {
  auto t = make({0.5, 0.2, 10.0, 0.1, 4.0});
  prescient::test::CountingScope count;
  for (int k = 0; k < 1000; ++k) {
    if (k % 50 == 0) t.absorb(V::Constant(0.01), V::Zero());
    t.advance(0.01);
    (void)t.value();
  }
  EXPECT_EQ(count.allocations(), 0u);
}

// ---- jitter buffer ----

using Buffer = prescient::link::PlayoutBuffer<1, 128>;
using Y = Buffer::Vector;

TEST(Playout, ReorderedBurstyStreamIsPlayedOutAsTheSmoothSignalItWas) {
  // The operator moves at 0.2 m/s; packets every 20 ms with 750 ms +- 100 ms delay.
  Buffer b;
  std::mt19937 rng(3);
  std::normal_distribution<double> jitter(0.0, 0.1);
  struct D {
    std::int64_t arrival, stamp;
  };
  std::vector<D> net;
  for (int k = 0; k < 600; ++k) {
    const std::int64_t t = k * 20'000'000LL;
    net.push_back({t + static_cast<std::int64_t>(std::max(0.0, 0.75 + jitter(rng)) * 1e9), t});
  }
  std::sort(net.begin(), net.end(), [](const D& a, const D& c) { return a.arrival < c.arrival; });
  const std::int64_t L = 915'000'000;  // ~ the 95 % quantile of the delay
  std::size_t next = 0;
  double prev = 0;
  bool have_prev = false;
  double max_step = 0;
  int too_late_expected = 0;
  for (int tick = 0; tick < 1400; ++tick) {
    const std::int64_t now = tick * 10'000'000LL;
    b.advance(now, L, 0.01);
    while (next < net.size() && net[next].arrival <= now) {
      if (b.started() && net[next].stamp < b.playTimeNs()) ++too_late_expected;
      b.insert(net[next].stamp, Y::Constant(0.2 * static_cast<double>(net[next].stamp) * 1e-9));
      ++next;
    }
    if (!b.started() && b.size() > 0) b.advance(now, L, 0.01);
    Y y, ydot;
    if (!b.sample(y, ydot)) continue;
    // A linear signal is reproduced exactly at the play-out time.
    EXPECT_NEAR(y(0), 0.2 * static_cast<double>(b.playTimeNs()) * 1e-9, 1e-12) << tick;
    if (have_prev) {
      EXPECT_GE(y(0), prev - 1e-15) << tick;  // never backwards
      max_step = std::max(max_step, y(0) - prev);
    }
    prev = y(0);
    have_prev = true;
  }
  // At most 10 % faster than the operator: 0.2 m/s x 1.1 x 10 ms = 2.2 mm per tick.
  EXPECT_LE(max_step, 0.2 * 1.1 * 0.01 + 1e-12);
  EXPECT_GT(max_step, 0.2 * 0.01 * 0.9);
  EXPECT_EQ(b.counters().too_late, static_cast<std::uint64_t>(too_late_expected));
}

TEST(Playout, AGapSlowsTheReferenceToAStopWithoutAStep) {
  Buffer b;
  double prev = 0, prev_step = 0;
  bool have = false;
  double max_step_change = 0;
  for (int tick = 0; tick < 600; ++tick) {
    const std::int64_t now = tick * 10'000'000LL;
    b.advance(now, 500'000'000, 0.01);
    // Packets every 20 ms with a fixed 0.5 s delay, none stamped in [2 s, 3 s).
    if (tick % 2 == 0 && now >= 500'000'000) {
      const std::int64_t stamp = now - 500'000'000;
      if (stamp < 2'000'000'000LL || stamp >= 3'000'000'000LL) b.insert(stamp, Y::Constant(0.1 * static_cast<double>(stamp) * 1e-9));
    }
    if (!b.started() && b.size() > 0) b.advance(now, 500'000'000, 0.01);
    Y y, ydot;
    if (!b.sample(y, ydot)) continue;
    if (have) {
      const double step = y(0) - prev;
      EXPECT_GE(step, -1e-15);
      EXPECT_LE(step, 0.1 * 1.1 * 0.01 + 1e-12);
      max_step_change = std::max(max_step_change, std::abs(step - prev_step));
      prev_step = step;
    }
    prev = y(0);
    have = true;
  }
  // The reference decelerates over ticks (brake), never stops dead: the
  // step changes by a fraction of a normal step (1 mm) per tick.
  EXPECT_LT(max_step_change, 0.5 * 0.1 * 0.01);
  EXPECT_GT(b.counters().inserted, 200u);
}

TEST(Playout, ExtremeTimestampsNeitherCrashNorMoveTheReference) {
  Buffer b;
  const std::int64_t lo = std::numeric_limits<std::int64_t>::min(), hi = std::numeric_limits<std::int64_t>::max();
  b.insert(0, Y::Constant(1.0));
  b.advance(0, 0, 0.01);
  b.insert(lo, Y::Constant(5.0));  // from the distant past: too late
  EXPECT_EQ(b.counters().too_late, 1u);
  b.insert(0, Y::Constant(9.0));  // the same stamp twice
  EXPECT_EQ(b.counters().duplicate, 1u);
  for (const std::int64_t now : {hi, lo, std::int64_t{0}, hi - 1}) {
    b.advance(now, lo, 0.01);
    b.advance(now, hi, 0.01);
    Y y, ydot;
    ASSERT_TRUE(b.sample(y, ydot));
    EXPECT_EQ(y(0), 1.0);
    EXPECT_TRUE(ydot.allFinite());
  }
  for (int k = 0; k < 300; ++k) b.insert(hi - 300 + k, Y::Constant(2.0));  // a flood: the oldest go
  EXPECT_EQ(b.size(), 128);
  EXPECT_GT(b.counters().overflow, 0u);
}

}  // namespace
