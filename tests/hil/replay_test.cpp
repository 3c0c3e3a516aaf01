// The HIL replay on the generated datasets at the paper's Table S2 setting
// (tau_f,D = 750 ms, sigma = 100 ms, tau_b = 750 ms): compensation must beat
// plain delayed teleoperation on the right hand, in training-like motions and
// in motions not seen in training; an operator who changes their mind
// triggers the fall-back and the error settles back to the delayed level.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "common/output.hpp"
#include "prescient/multiple_tasks/promp_tables.hpp"
#include "replay/replay.hpp"

namespace {

using namespace prescient::hil;
namespace mt = prescient::generated::multiple_tasks;

std::vector<std::pair<DemoInfo, Demonstration>> tests(const std::string& dataset) {
  return loadDatasetSplit(PRESCIENT_DATASETS_DIR, dataset, "test");
}

// What a humanoid can execute (issue 10): from the first packet on, no tick
// moves a commanded hand by more than 5 mm (0.5 m/s), the commanded hands'
// peak acceleration is at most 2x the operator's in the median motion and 4x
// in the worst, and no joint command steps beyond its velocity limit x 10 ms —
// with compensation and without (the delayed reference is played out from the
// jitter buffer, not a staircase of packets).
void expectExecutable(const std::vector<MotionReport>& reports, const std::string& dataset) {
  std::vector<double> ratio_comp, ratio_none;
  for (const auto& r : reports) {
    for (int h = 0; h < 2; ++h) {
      EXPECT_LE(r.cmd_comp[h].step, 0.005) << dataset << " " << r.info.file << " hand " << h << " (compensation)";
      EXPECT_LE(r.cmd_none[h].step, 0.005) << dataset << " " << r.info.file << " hand " << h << " (none)";
      EXPECT_EQ(r.cmd_comp[h].ticks_over, 0) << dataset << " " << r.info.file;
    }
    const double op = std::max(r.op[0].accel, r.op[1].accel);
    ASSERT_GT(op, 0) << r.info.file;
    ratio_comp.push_back(std::max(r.cmd_comp[0].accel, r.cmd_comp[1].accel) / op);
    ratio_none.push_back(std::max(r.cmd_none[0].accel, r.cmd_none[1].accel) / op);
    EXPECT_EQ(r.joint_violations_comp, 0) << dataset << " " << r.info.file << " worst step ratio " << r.joint_step_ratio_comp;
    EXPECT_EQ(r.joint_violations_none, 0) << dataset << " " << r.info.file << " worst step ratio " << r.joint_step_ratio_none;
  }
  for (auto* v : {&ratio_comp, &ratio_none}) {
    std::sort(v->begin(), v->end());
    const double median = (*v)[v->size() / 2], worst = v->back();
    std::printf("[replay] %s commanded-hand peak acceleration / operator's: median %.2f, worst %.2f (%s)\n", dataset.c_str(), median,
                worst, v == &ratio_comp ? "compensation" : "none");
    EXPECT_LE(median, 2.0) << dataset;
    EXPECT_LE(worst, 4.0) << dataset;
  }
}

TEST(Replay, CompensationBeatsDelayedTeleoperationOnMultipleTasks) {
  const auto t = tests("multiple_tasks");
  ASSERT_EQ(t.size(), 41u);
  ReplayOptions o;
  o.progress = false;
  ReplayStats stats;
  const auto reports = replay(mt::kSet, mt::kTaskNames, t, o, stats, nullptr);
  const Eigen::Vector3d ratio = handRatio(reports);
  const Eigen::Vector3d floor = handFloorRatio(reports);
  std::printf("[replay] multiple_tasks right-hand RMS ratio (compensated / none): %.3f %.3f %.3f; causal floor %.3f %.3f %.3f\n",
              ratio.x(), ratio.y(), ratio.z(), floor.x(), floor.y(), floor.z());
  // Measured 0.74 / 0.71 / 0.62 (README; 0.73 / 0.70 / 0.59 before the posture layer): a regression guard with some slack.
  EXPECT_LT(ratio.maxCoeff(), 0.85);
  expectExecutable(reports, "multiple_tasks");
  // No causal predictor beats a perfect one that starts when the robot detects
  // the onset (before it, both command the delayed reference): per motion and
  // hand coordinate, up to the interpolation between ticks.
  for (const auto& r : reports)
    for (int c = 0; c < 3; ++c) {
      const int ch = prescient::controller::kRHandX + c;
      EXPECT_LE(r.rms_floor[ch], r.rms_comp[ch] + 1e-4) << r.info.file << " coordinate " << c;
      EXPECT_LT(r.rms_floor[ch], r.rms_nocomp[ch]) << r.info.file << " coordinate " << c;
    }
  // Identical inputs, identical report: the replay is deterministic.
  ReplayStats again;
  const auto second = replay(mt::kSet, mt::kTaskNames, {t[0], t[25]}, o, again, nullptr);
  EXPECT_EQ(second[0].rms_comp, reports[0].rms_comp);
  EXPECT_EQ(second[1].rms_comp, reports[25].rms_comp);
}

TEST(Replay, OperatorChangingTheirMindFallsBackToDelayed) {
  const auto t = tests("multiple_tasks");
  const auto* bottle = &t[0];
  for (const auto& x : t)
    if (x.first.task == "bottle_table" && x.first.scenario == "free") {
      bottle = &x;
      break;
    }
  ReplayOptions o;
  o.progress = false;
  ReplayStats stats;
  Trace trace;
  const auto r = replay(mt::kSet, mt::kTaskNames, {changeOfMind(*bottle, 0.45)}, o, stats, &trace);
  ASSERT_EQ(r.size(), 1u);
  std::printf("[replay] change of mind: %d fall-back(s) at robot t = %.2f s; after it RMS %.2f cm (comp) vs %.2f cm (none)\n",
              r[0].fallbacks, r[0].fallback_time, 100 * r[0].tail_hand_rms_comp, 100 * r[0].tail_hand_rms_nocomp);
  EXPECT_GE(r[0].fallbacks, 1);
  // Once the blend back has ended, the error is the no-compensation level, not above it.
  std::printf("[replay] change of mind, settled (from t = %.2f s): %.2f cm (comp) vs %.2f cm (none)\n", r[0].settled_time,
              100 * r[0].settled_hand_rms_comp, 100 * r[0].settled_hand_rms_nocomp);
  ASSERT_GE(r[0].settled_time, r[0].fallback_time);
  EXPECT_LE(r[0].settled_hand_rms_comp, 1.05 * r[0].settled_hand_rms_nocomp);
  // Settled: at the end, what the operator sees equals their own reference as
  // closely as plain delayed teleoperation does (both converge on the hold).
  const auto& end_comp = trace.compensated.back();
  const auto& end_ideal = trace.ideal.back();
  EXPECT_LT((end_comp.segment<3>(prescient::controller::kRHandX) - end_ideal.segment<3>(prescient::controller::kRHandX)).norm(), 0.005);
}

TEST(Replay, NotSeenInTrainingObstaclesAndGoalsStillGain) {
  // These sets are trained in memory from the datasets' training demos.
  for (const char* dataset : {"obstacles", "goals"}) {
    const auto t = tests(dataset);
    ASSERT_FALSE(t.empty()) << dataset;
    std::vector<std::string> names;
    const auto set = trainOneTaskSet(PRESCIENT_DATASETS_DIR, dataset, names);
    std::vector<const char*> cnames = {names[0].c_str()};
    ReplayOptions o;
    o.progress = false;
    ReplayStats stats;
    const auto reports = replay(*set, cnames.data(), t, o, stats, nullptr);
    const Eigen::Vector3d ratio = handRatio(reports);
    std::printf("[replay] %s (test motions not in training): right-hand RMS ratio %.3f %.3f %.3f\n", dataset, ratio.x(), ratio.y(),
                ratio.z());
    EXPECT_LT(ratio.maxCoeff(), 0.95) << dataset;  // measured 0.65-0.86 (README)
    expectExecutable(reports, dataset);
  }
}

// The oracle diagnostics (replay/oracle.hpp): the true task and duration of a
// motion are measured by the trainer's rule, so on the training demonstrations
// their mean is the set's learned mean duration; with --oracle the compensated
// run's engine predicts with the motion's labelled task and that alpha (and,
// with timing, from its true start) on every motion, never re-selecting; the
// uncompensated run is untouched. One motion of each task.
TEST(Replay, OracleGivesTheEngineTheLabelledTaskAndTheTrueAlpha) {
  OracleOptions oracle;  // the datasets' spec: onset 2 cm/s over 0.1 s at 100 Hz
  {
    const auto train = loadDatasetSplit(PRESCIENT_DATASETS_DIR, "multiple_tasks", "train");
    double sum[mt::kTasks] = {};
    int count[mt::kTasks] = {};
    for (const auto& [info, demo] : train) {
      const MotionTruth t = motionTruth(mt::kSet, mt::kTaskNames, info, demo, oracle);
      ASSERT_GE(t.task, 0) << info.file;
      EXPECT_STREQ(mt::kTaskNames[t.task], info.task.c_str());
      sum[t.task] += t.duration;
      ++count[t.task];
    }
    for (int k = 0; k < mt::kTasks; ++k) {
      ASSERT_GT(count[k], 0) << mt::kTaskNames[k];
      EXPECT_NEAR(sum[k] / count[k], mt::kSet.mean_duration[k], 1e-9) << mt::kTaskNames[k];
    }
  }
  std::vector<std::pair<DemoInfo, Demonstration>> one_each;
  for (const auto& x : tests("multiple_tasks"))
    if (std::none_of(one_each.begin(), one_each.end(), [&](const auto& y) { return y.first.task == x.first.task; })) one_each.push_back(x);
  ASSERT_EQ(static_cast<int>(one_each.size()), mt::kTasks);
  ReplayOptions base;
  base.progress = false;
  ReplayStats stats;
  const auto own = replay(mt::kSet, mt::kTaskNames, one_each, base, stats, nullptr);
  for (const Oracle mode : {Oracle::kRecognition, Oracle::kTiming}) {
    ReplayOptions o = base;
    o.oracle.mode = mode;
    const auto reports = replay(mt::kSet, mt::kTaskNames, one_each, o, stats, nullptr);
    ASSERT_EQ(reports.size(), one_each.size());
    for (std::size_t i = 0; i < reports.size(); ++i) {
      const MotionReport& r = reports[i];
      ASSERT_GE(r.truth.task, 0) << r.info.file;
      EXPECT_EQ(r.engine_task, r.truth.task) << toString(mode) << " " << r.info.file;
      EXPECT_EQ(r.recognised, r.info.task) << toString(mode) << " " << r.info.file;
      EXPECT_EQ(r.engine_alpha, r.truth.alpha) << toString(mode) << " " << r.info.file;
      EXPECT_EQ(r.reselections, 0u) << toString(mode) << " " << r.info.file;
      if (mode == Oracle::kTiming) EXPECT_EQ(r.engine_start, r.truth.start) << r.info.file;
      else EXPECT_EQ(r.engine_start, own[i].engine_start) << r.info.file;  // the engine's own onset
      EXPECT_EQ(r.rms_nocomp, own[i].rms_nocomp) << r.info.file;         // the baseline is not the oracle's
    }
  }
  // The nearest alpha of S_alpha instead of the true one.
  ReplayOptions g = base;
  g.oracle.mode = Oracle::kRecognition;
  g.oracle.grid_alpha = true;
  const auto grid = replay(mt::kSet, mt::kTaskNames, {one_each[0]}, g, stats, nullptr);
  const MotionTruth& t = grid[0].truth;
  EXPECT_EQ(grid[0].engine_alpha, t.grid_alpha);
  for (int a = 0; a < mt::kSet.alpha_count[t.task]; ++a)
    EXPECT_LE(std::abs(t.grid_alpha - t.alpha), std::abs(mt::kSet.alphas[t.task][a] - t.alpha));
}

}  // namespace

// Issue 11, part 2: the robot measures tau_b over the feedback channel. With a
// true return delay below and above tau_f,D (400 / 1100 ms, 20 ms jitter;
// tau_f,D 750 ms, sigma 100 ms) and the robot configured with 750 ms, the tau_b
// in use is within 10 ms of the true mean from 2 s after the first echo on,
// and the hand ratios stay within 2 % of those with the true tau_b configured
// (a short check on 4 motions; the full dataset is in the README).
TEST(Replay, MeasuredTauBTracksTheTrueReturnDelay) {
  auto all = tests("multiple_tasks");
  ASSERT_GE(all.size(), 30u);
  const std::vector<std::pair<DemoInfo, Demonstration>> t = {all[0], all[9], all[18], all[27]};
  for (const double true_tau_b : {0.400, 1.100}) {
    ReplayOptions truth, measured;
    truth.progress = measured.progress = false;
    truth.delay.tau_b = true_tau_b;
    measured.delay.tau_b = 0.750;
    measured.delay.measure_tau_b = true;
    for (ReplayOptions* o : {&truth, &measured}) {
      o->delay.tau_b_link = true_tau_b;
      o->delay.tau_b_link_std = 0.020;
    }
    ReplayStats s1, s2;
    const auto a = replay(mt::kSet, mt::kTaskNames, t, truth, s1, nullptr);
    const auto b = replay(mt::kSet, mt::kTaskNames, t, measured, s2, nullptr);
    for (const auto& r : b) {
      EXPECT_GE(r.first_echo, 0.75 + true_tau_b - 0.3) << r.info.file;  // nothing comes back before tau_f + tau_b
      EXPECT_GE(r.tau_b_measured_from, 0) << r.info.file;
      EXPECT_LE(r.tau_b_max_err_after_2s, 0.010) << r.info.file << " true tau_b " << true_tau_b;
      EXPECT_NEAR(r.tau_b_final, true_tau_b, 0.010) << r.info.file;
      EXPECT_GT(r.echoes_accepted, 100u);
      EXPECT_LE(r.echoes_dropped, 3u);  // outliers of the 20 ms jitter at most
      // NTP-style RTT/2 assumes symmetry: it is halfway between tau_f,D and tau_b, not tau_b.
      EXPECT_NEAR(r.tau_b_ntp, 0.5 * (0.75 + true_tau_b), 0.05) << r.info.file;
    }
    const Eigen::Vector3d ra = handRatio(a), rb = handRatio(b);
    std::printf("[replay] true tau_b %.0f ms: hand ratio configured-true %.4f %.4f %.4f, measured %.4f %.4f %.4f\n", true_tau_b * 1e3,
                ra.x(), ra.y(), ra.z(), rb.x(), rb.y(), rb.z());
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(rb[c] / ra[c], 1.0, 0.02) << "coordinate " << c << " true tau_b " << true_tau_b;
  }
}
