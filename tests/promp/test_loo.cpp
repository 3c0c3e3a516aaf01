// Leave-one-out on the real PutasideBox demonstrations through the runtime
// engine (train on 9, test on the 10th, all ten folds): the Table S1-style RMS
// error must fall as observations arrive, and the S30 1 s / 2 s ahead errors
// must beat the delayed reference (the truth shifted by 1 s / 2 s).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <memory>

#include "promp/loo.hpp"
#include "prescient/putaside_box/promp_tables.hpp"
#include "support/shared_data.hpp"

namespace {
namespace gen = prescient::generated::putaside_box;
namespace pe = prescient::hil::promp_eval;
using Engine = prescient::promp::Engine<gen::Sizes>;

pe::Report runFolds(double fallback_margin, const std::string& dir) {
  pe::pt::Spec spec = pe::pt::parseSpec(std::string(PRESCIENT_SOURCE_DIR) + "/codegen/promp/specs/putaside_box.spec");
  Engine::Settings s;
  s.onset_speed = spec.onset_speed;
  s.catch_up_per_observation = gen::kMaxObservations;
  s.fallback_margin = fallback_margin;
  return pe::runLeaveOneOut<gen::Sizes>(spec, pe::pt::loadDemos(spec, dir), s);
}

TEST(LeaveOneOut, PutasideBoxErrorsFallWithObservationsAndBeatTheDelayedReference) {
  PRESCIENT_REQUIRE_SHARED(p1, "demos/PutasideBox/p1.csv");
  const pe::Report r = runFolds(1e9, std::filesystem::path(p1).parent_path().string());
  std::printf("%s", pe::formatReport(r, 1000.0, "mm").c_str());
  ASSERT_EQ(r.folds.size(), 10u);
  int recognised = 0;
  for (const auto& f : r.folds) {
    recognised += f.recognised ? 1 : 0;
    EXPECT_NEAR(f.recognitionTime, 1.0, 0.02) << f.demo;  // n_obs: about 1 s
  }
  EXPECT_EQ(recognised, 10);
  const pe::FoldResult& m = r.mean;
  EXPECT_GT(m.rms[0], m.rms[1]) << "no obs > after recognition";
  EXPECT_GT(m.rms[1], m.rms[2]) << "after recognition > after 1/4";
  EXPECT_GT(m.rms[2], m.rms[3]) << "after 1/4 > after 1/2";
  EXPECT_LT(m.ahead[0], m.delayed[0]) << "1 s ahead";
  EXPECT_LT(m.ahead[1], m.delayed[1]) << "2 s ahead";
  // Time modulation: alpha^ within 0.15 of the test demo's own alpha on most folds.
  int close = 0;
  for (const auto& f : r.folds) close += std::abs(f.alphaHat - f.alphaTrue) < 0.15 ? 1 : 0;
  EXPECT_GE(close, 5);
}

// The committed constexpr tables drive the engine directly (no training at run
// time): on a demonstration they were trained on, the prediction after half of
// the motion follows the rest of it closely, with no allocation.
TEST(CommittedTables, PredictTheirOwnDemonstration) {
  PRESCIENT_REQUIRE_SHARED(p7, "demos/PutasideBox/p7.csv");
  static_assert(gen::kTasks == 1 && gen::kTrajectories == 6 && gen::kBasis == 20, "PutasideBox set sizes");
  const pe::pt::Demo demo = pe::pt::readDemo(p7, "p7.csv");
  auto engine = std::make_unique<Engine>();
  Engine::Settings s;
  s.catch_up_per_observation = gen::kMaxObservations;
  ASSERT_EQ(engine->init(gen::Traits::set, s), prescient::promp::Status::kOk);
  const int cols[6] = {70, 71, 72, 98, 99, 100};
  auto row = [&](int r) {
    Engine::Vector y;
    for (int n = 0; n < 6; ++n) y(n) = demo.rows(r, cols[n]);
    return y;
  };
  const int rows = int(demo.rows.rows());
  auto pred = std::make_unique<Engine::Prediction>();
  int r = 0;
  for (; r < rows / 2; ++r) ASSERT_EQ(engine->observe(r / gen::kSampleRateHz, row(r)), prescient::promp::Status::kOk);
  ASSERT_EQ(engine->mode(), prescient::promp::Mode::kPredicting);
  EXPECT_EQ(engine->task(), 0);
  double worst = 0;
  for (int q = r; q < rows; q += 10) {
    ASSERT_EQ(engine->query(q / gen::kSampleRateHz, 1.0 / gen::kSampleRateHz, *pred), prescient::promp::Status::kOk);
    worst = std::max(worst, (pred->command - row(q)).cwiseAbs().maxCoeff());
  }
  std::printf("committed tables on p7.csv: worst coordinate error over the second half %.1f mm\n", worst * 1000);
  EXPECT_LT(worst, 0.08) << "worst coordinate error (m) over the second half";
}

}  // namespace
