// The controller on a second generated robot, iCubGenova03 (issue 14): the
// Multiple Tasks ProMP tables (channel space, trained on the datasets made
// with iCubNancy01) drive Genova03's whole-body IK through the HIL replay's
// compensated run of a test motion (controller/replay_ticks.hpp). Oracle: the
// robot's own forward kinematics against the reference it was sent, and the
// same replay on iCubNancy01 as the yardstick of tracking.
#include <gtest/gtest.h>

#include <memory>

#include "common/demo_csv.hpp"
#include "controller/replay_ticks.hpp"
#include "prescient/icub_genova03/robot.hpp"
#include "support/alloc_counter.hpp"

namespace {

using namespace prescient;
namespace mt = generated::multiple_tasks;
namespace genova = generated::icub_genova03;
using Genova = controller::Controller<mt::Sizes, genova::Robot>;
using Nancy = controller::Controller<mt::Sizes>;

const hil::Demonstration& demo() {
  static const hil::Demonstration d = hil::readDemo(std::string(PRESCIENT_DATASETS_DIR) + "/multiple_tasks/test/bottle_table_00.csv");
  return d;
}

struct RunStats {
  bool ok = false, predicted = false;
  int task = -1, ik_not_ok = 0, ticks = 0;
  double hand_rms = 0;        // |FK hand - commanded hand reference|, RMS over ticks and both hands [m]
  double worst_step = 0;      // max |q(k+1) - q(k)| / (vmax dt)
  double min_distance = 1e9;  // closest self-collision pair over the run [m]
  bool within_limits = true;
  std::size_t allocations = 0;
};

template <class Ctl>
RunStats replay() {
  using R = typename Ctl::RobotT;
  const test::ReplayTicks ticks(demo());
  auto ctl = std::make_unique<Ctl>();
  auto out = std::make_unique<typename Ctl::Output>();
  RunStats r;
  auto q_before = ik::homePostureOf<R>();
  double sum = 0;
  {
    test::CountingScope scope;
    r.ok = ticks.run(*ctl, *out, [](int) {}, [&](int, const typename Ctl::Output& o) {
      r.predicted = r.predicted || o.mode == controller::Mode::kPredicting;
      if (o.task >= 0) r.task = o.task;
      if (o.ik_status != ik::Status::kOk) ++r.ik_not_ok;
      r.min_distance = std::min(r.min_distance, o.min_distance);
      const auto& k = ctl->ik().kinematics();
      sum += (k.framePose(R::kFrameLeftHand).p - o.reference.template segment<3>(controller::kLHandX)).squaredNorm() +
             (k.framePose(R::kFrameRightHand).p - o.reference.template segment<3>(controller::kRHandX)).squaredNorm();
      for (int j = 0; j < R::kDofs; ++j) {
        const model::Joint& J = R::joints()[j];
        r.within_limits = r.within_limits && o.q[j] >= J.lower - 1e-9 && o.q[j] <= J.upper + 1e-9;
        r.worst_step = std::max(r.worst_step, std::abs(o.q[j] - q_before[j]) / (J.max_velocity * 0.01));
      }
      q_before = o.q;
      ++r.ticks;
    });
    r.allocations = scope.allocations();
  }
  r.hand_rms = std::sqrt(sum / (2.0 * std::max(1, r.ticks)));
  return r;
}

TEST(Genova03Controller, UsesTheGeneratedConfigurationOfGenova03) {
  // Its own sole rectangles (from its foot meshes: x -2.9..12.7 cm, not Nancy's
  // -4.3..11.3), posture weights by role and channel -> joint map.
  const auto s = Genova::Settings{}.ik;
  for (int f = 0; f < 2; ++f) {
    EXPECT_EQ(s.sole[f].x_min, genova::kSoleTable[f].x_min);
    EXPECT_EQ(s.sole[f].y_max, genova::kSoleTable[f].y_max);
  }
  EXPECT_NEAR(genova::kSoleTable[0].x_min, -0.029, 0.001);
  EXPECT_NEAR(genova::kSoleTable[0].x_max, 0.127, 0.001);
  EXPECT_NE(genova::kSoleTable[0].x_min, generated::icub_nancy01::kSoleTable[0].x_min);
  // Each foot its own y range: the right foot is the left one mirrored.
  EXPECT_NEAR(genova::kSoleTable[1].y_min, -genova::kSoleTable[0].y_max, 1e-6);
  EXPECT_NEAR(genova::kSoleTable[1].y_max, -genova::kSoleTable[0].y_min, 1e-6);
  EXPECT_EQ(s.w_posture[genova::kJointNeckPitch], 1.0);
  EXPECT_EQ(s.w_posture[genova::kJointTorsoRoll], 0.72);
  EXPECT_EQ(s.w_posture[genova::kJointLElbow], 0.11);
  EXPECT_EQ(s.w_posture[genova::kJointLHipPitch], 0.0);
  EXPECT_EQ(genova::kChannelTable[controller::kTorsoRoll].joint, genova::kJointTorsoRoll);
}

TEST(Genova03Controller, ReplaysAMultipleTasksMotionLikeNancy) {
  const RunStats g = replay<Genova>(), n = replay<Nancy>();
  std::printf("[genova03] %d ticks: task %d, predicted %d, IK not ok %d ticks, hand |FK - reference| RMS %.4f m (Nancy %.4f m), "
              "max step / (vmax dt) %.4f, min pair distance %.4f m (Nancy %.4f m), %zu heap allocations\n",
              g.ticks, g.task, g.predicted, g.ik_not_ok, g.hand_rms, n.hand_rms, g.worst_step, g.min_distance, n.min_distance, g.allocations);
  ASSERT_TRUE(g.ok);
  EXPECT_TRUE(g.predicted);
  EXPECT_EQ(g.task, n.task);  // recognition runs in channel space: the robot does not change it
  EXPECT_TRUE(g.within_limits);
  EXPECT_LE(g.worst_step, 1.0 + 1e-9);
  EXPECT_EQ(g.ik_not_ok, 0);
  EXPECT_GT(g.min_distance, 0.0);
  EXPECT_LT(g.hand_rms, 2.0 * n.hand_rms + 0.005);
  EXPECT_EQ(g.allocations, 0u);
}

}  // namespace
