// S27-S29 blending against the paper's formula evaluated directly.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "prescient/blend/blend.hpp"
#include "support/alloc_counter.hpp"

namespace {
using prescient::blend::Blender;
using prescient::blend::sigmoidWeight;
using prescient::blend::Status;
using V = Blender<3>::Vector;

double paperBeta(int i, int dy) { return 1.0 / (1.0 + std::exp(-12.0 * (double(i) / dy - 0.5))); }

TEST(Sigmoid, FollowsS28AndEndsOnTheTarget) {
  for (int dy : {1, 7, 100, 1234}) {
    double prev = -1.0;
    for (int i = 0; i < dy; ++i) {
      EXPECT_NEAR(sigmoidWeight(i, dy), paperBeta(i, dy), 1e-15);
      EXPECT_GT(sigmoidWeight(i, dy), prev);
      prev = sigmoidWeight(i, dy);
    }
    EXPECT_EQ(sigmoidWeight(dy, dy), 1.0);
    EXPECT_NEAR(sigmoidWeight(dy / 2, dy), paperBeta(dy / 2, dy), 1e-15);
  }
  EXPECT_EQ(sigmoidWeight(0, 0), 1.0);
  EXPECT_NEAR(sigmoidWeight(0, 10), 1.0 / (1.0 + std::exp(6.0)), 1e-15);
}

TEST(Blender, DelayedToPredictedLastsOneTickPerMillimetre) {
  Blender<3> b;
  const V delayed(0.10, 0.20, 30.0), predicted(0.15, 0.20, 27.5);   // 50 mm, 0 mm, 2.5 deg
  const V perUnit(1000.0, 1000.0, 10.0);                            // m -> mm; deg -> 0.1 deg
  ASSERT_EQ(b.start(delayed, predicted, perUnit), Status::kOk);
  EXPECT_EQ(b.ticks(0), 50);
  EXPECT_EQ(b.ticks(1), 0);
  EXPECT_EQ(b.ticks(2), 25);  // 2.5 deg = 25 tenths of a degree
  V out;
  for (int i = 0; i <= 50; ++i) {
    // both references keep moving during the blend
    const V d = delayed + V::Constant(0.001 * i), p = predicted + V::Constant(0.002 * i);
    ASSERT_EQ(b.step(d, p, out), Status::kOk);
    const double beta0 = i < 50 ? paperBeta(i, 50) : 1.0;
    EXPECT_NEAR(out(0), (1 - beta0) * d(0) + beta0 * p(0), 1e-15) << i;
    EXPECT_NEAR(out(1), p(1), 1e-15);  // no difference: straight to the prediction
    const double beta2 = i < 25 ? paperBeta(i, 25) : 1.0;
    EXPECT_NEAR(out(2), (1 - beta2) * d(2) + beta2 * p(2), 1e-13) << i;
  }
  EXPECT_TRUE(b.done());
}

TEST(Blender, FallbackFromLastPredictionToDelayedWithCapAndBadInput) {
  Blender<3> b;
  V out;
  EXPECT_EQ(b.step(V::Zero(), V::Zero(), out), Status::kNotStarted);
  const V lastPredicted(0.5, 0.0, 0.0), delayed(0.0, 0.0, 0.0);
  EXPECT_EQ(b.start(lastPredicted, delayed, V::Constant(-1.0)), Status::kInvalidArgument);
  V nan = delayed;
  nan(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(b.start(lastPredicted, nan, V::Constant(1000.0)), Status::kInvalidArgument);
  ASSERT_EQ(b.start(lastPredicted, delayed, V::Constant(1000.0), 200), Status::kOk);
  EXPECT_EQ(b.ticks(0), 200);  // 500 mm capped at 200 ticks
  prescient::test::CountingScope scope;
  int steps = 0;
  while (!b.done()) {
    ASSERT_EQ(b.step(lastPredicted, delayed, out), Status::kOk);
    ++steps;
  }
  EXPECT_EQ(steps, 200);
  ASSERT_EQ(b.step(lastPredicted, delayed, out), Status::kOk);
  EXPECT_EQ(out, delayed);
  EXPECT_EQ(b.step(lastPredicted, nan, out), Status::kInvalidArgument);
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace
