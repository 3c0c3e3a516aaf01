// BenefitGate (benefit_gate.hpp): scoring against an independent oracle (the
// exponential averages computed here from the same samples), closing only on
// evidence, staying closed, the sorted ring and its bounds.
#include "prescient/controller/benefit_gate.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace prescient::controller {
namespace {

using Gate = BenefitGate<64>;
using H = Gate::Hands;
constexpr std::int64_t kMs = 1000000;

H at(double v) { return H::Constant(v); }

TEST(BenefitGate, AveragesMatchTheOracleAndClosesOnlyWhenPredictionLoses) {
  BenefitGateSettings s;
  Gate g;
  g.init(s);
  g.reset();
  double mp = 0, md = 0;
  int n = 0;
  for (int k = 0; k < 40; ++k) {
    const std::int64_t t = k * 10 * kMs;
    // prediction 1 cm off per dimension, delayed 2 cm off: the prediction wins
    g.record(t, at(0.01), at(0.02));
    g.observe(t, at(0.0));
    const double ep = 6 * 1e-4, ed = 6 * 4e-4, w = n == 0 ? 1.0 : s.weight;
    mp += w * (ep - mp);
    md += w * (ed - md);
    ++n;
    EXPECT_NEAR(g.msPredicted(), mp, 1e-15);
    EXPECT_NEAR(g.msDelayed(), md, 1e-15);
    EXPECT_TRUE(g.open());
  }
  // now the prediction is 3 cm off and the delayed 1 cm: the gate closes, and stays closed
  int closed_at = -1;
  for (int k = 40; k < 200; ++k) {
    const std::int64_t t = k * 10 * kMs;
    g.record(t, at(0.03), at(0.01));
    g.observe(t, at(0.0));
    if (!g.open() && closed_at < 0) closed_at = k;
  }
  EXPECT_GT(closed_at, 40);
  EXPECT_FALSE(g.open());
  EXPECT_EQ(g.counters().closings, 1u);
  for (int k = 200; k < 260; ++k) {  // the prediction good again: open_ratio 0, the gate stays closed
    g.record(k * 10 * kMs, at(0.0), at(0.05));
    g.observe(k * 10 * kMs, at(0.0));
  }
  EXPECT_FALSE(g.open());
  g.reset();
  EXPECT_TRUE(g.open());
}

TEST(BenefitGate, NoEvidenceNoClosingAndSmallDifferencesIgnored) {
  BenefitGateSettings s;
  Gate g;
  g.init(s);
  for (int k = 0; k < s.min_samples - 1; ++k) {
    g.record(k * 10 * kMs, at(1.0), at(0.0));
    g.observe(k * 10 * kMs, at(0.0));
  }
  EXPECT_TRUE(g.open()) << "closed before min_samples";
  g.reset();
  for (int k = 0; k < 100; ++k) {  // 1 mm worse than a perfect delayed reference: below the floor
    g.record(k * 10 * kMs, at(0.001), at(0.0));
    g.observe(k * 10 * kMs, at(0.0));
  }
  EXPECT_TRUE(g.open());
}

TEST(BenefitGate, MatchesOnlyNearbyUnusedEntriesAndKeepsTheRingSorted) {
  BenefitGateSettings s;
  Gate g;
  g.init(s);
  g.record(100 * kMs, at(0.0), at(0.0));
  g.record(90 * kMs, at(0.0), at(0.0));  // out of order: ignored
  EXPECT_EQ(g.counters().out_of_order, 1u);
  g.observe(120 * kMs, at(0.0));  // 20 ms away: no match
  EXPECT_EQ(g.counters().unmatched, 1u);
  g.observe(103 * kMs, at(0.0));
  EXPECT_EQ(g.counters().matched, 1u);
  g.observe(100 * kMs, at(0.0));  // a duplicate packet: the entry is used
  EXPECT_EQ(g.counters().unmatched, 2u);
  for (int k = 0; k < 1000; ++k) g.record((200 + 10 * k) * kMs, at(0.0), at(0.0));  // bounded ring: oldest overwritten
  g.observe((200 + 10 * 999) * kMs, at(0.0));
  g.observe(200 * kMs, at(0.0));  // overwritten long ago
  EXPECT_EQ(g.counters().matched, 2u);
  g.observe(INT64_MIN, at(0.0));  // extreme times: no overflow, no match
  g.observe(INT64_MAX, at(0.0));
  g.observe(100 * kMs, H::Constant(std::nan("")));
  EXPECT_EQ(g.counters().matched, 2u);
}

TEST(BenefitGate, DisabledIsAlwaysOpen) {
  BenefitGateSettings s;
  s.enabled = false;
  Gate g;
  g.init(s);
  for (int k = 0; k < 100; ++k) {
    g.record(k * 10 * kMs, at(1.0), at(0.0));
    g.observe(k * 10 * kMs, at(0.0));
  }
  EXPECT_TRUE(g.open());
}

}  // namespace
}  // namespace prescient::controller
