// The controller on both generated robots without host tools (so it also runs
// on the aarch64 target under qemu): the shipped configuration (iCubNancy01,
// explicitly instantiated in the runtime) and iCubGenova03, on the Multiple
// Tasks tables, driven by a synthetic operator: 50 Hz keyed packets, 0.75 s
// forward delay, the robot's own home channels with the right hand moving
// 8 cm out and back (minimum jerk). Oracle: the robot's forward kinematics
// against the delayed operator reference it must follow, the joint limits and
// vmax steps of its generated joint table, zero heap per tick.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "prescient/icub_genova03/robot.hpp"
#include "prescient/controller/icub_nancy01.hpp"
#include "prescient/link/test_key.hpp"
#include "support/alloc_counter.hpp"

namespace {

using namespace prescient;
namespace mt = generated::multiple_tasks;

struct Result {
  double tracking = 0;   // max |FK right hand - commanded right hand| (the IK) [m]
  double delayed = 0;    // max |delayed reference's right hand - operator's right hand at now - L| [m]
  double worst_step = 0;
  bool within_limits = true;
  double final_error = 0;  // |FK right hand - operator's final (home) hand| at the last tick [m]
  int ik_not_ok = 0, delayed_ticks = 0;
  std::size_t allocations = 0;
};

template <class Ctl>
Result drive() {
  using R = typename Ctl::RobotT;
  auto ctl = std::make_unique<Ctl>();
  auto out = std::make_unique<typename Ctl::Output>();
  typename Ctl::Settings s;
  s.receiver.key = link::insecureTestKey();
  s.compensation = false;  // the synthetic motion is no learned task: plain delayed teleoperation
  const auto home = ik::homePostureOf<R>();
  EXPECT_EQ(ctl->init(mt::kSet, s, kinematics::Pose{}, home), controller::Status::kOk);
  int joint_of[R::kChannels];
  EXPECT_TRUE(controller::postureJointMap<R>(joint_of));
  const typename Ctl::ChannelVector y0 = controller::channelsOf<R>(ctl->ik().kinematics(), home, joint_of);
  const Eigen::Vector3d offset(-0.06, -0.04, 0.05);
  auto hand = [&](double t) {  // operator's right hand at operator time t: out over 2 s, back over 2 s
    const double u = t < 0 ? 0 : (t < 2 ? t / 2 : (t < 4 ? 2 - t / 2 : 0));
    return Eigen::Vector3d(y0.template segment<3>(controller::kRHandX) + u * u * u * (10 - 15 * u + 6 * u * u) * offset);
  };
  constexpr double kTauF = 0.75;
  std::vector<std::uint8_t> bytes(link::packetBytes(R::kChannels));
  Result r;
  auto q_before = home;
  {
    test::CountingScope scope;
    std::uint32_t seq = 0;
    for (int j = 0; j < 800; ++j) {
      const std::int64_t now = static_cast<std::int64_t>(j) * 10'000'000LL;
      if (j % 2 == 0 && j * 0.01 >= kTauF) {  // the packet sent kTauF ago arrives now
        link::Packet<R::kChannels> p;
        p.sequence = seq++;
        const double t_op = j * 0.01 - kTauF;
        p.operator_time_ns = static_cast<std::int64_t>(std::llround(t_op * 1e9));
        typename Ctl::ChannelVector y = y0;
        y.template segment<3>(controller::kRHandX) = hand(t_op);
        for (int c = 0; c < R::kChannels; ++c) p.channels[c] = y[c];
        EXPECT_GT(link::encode(p, link::insecureTestKey(), bytes.data(), bytes.size()), 0u);
        (void)ctl->receive(bytes.data(), bytes.size(), now);
      }
      EXPECT_EQ(ctl->tick(now, *out), controller::Status::kOk);
      if (out->ik_status != ik::Status::kOk) ++r.ik_not_ok;
      if (out->mode == controller::Mode::kDelayed) ++r.delayed_ticks;
      for (int q = 0; q < R::kDofs; ++q) {
        const model::Joint& J = R::joints()[q];
        r.within_limits = r.within_limits && out->q[q] >= J.lower - 1e-9 && out->q[q] <= J.upper + 1e-9;
        r.worst_step = std::max(r.worst_step, std::abs(out->q[q] - q_before[q]) / (J.max_velocity * 0.01));
      }
      q_before = out->q;
      // After the start-up transient: the hand follows the delayed operator
      // (play-out delay L: the quantile of a constant tau_f is tau_f, plus the receiver's hold).
      if (j * 0.01 >= kTauF + 0.5) {
        const double lag = kTauF + static_cast<double>(s.receiver.hold_ns) * 1e-9;  // L = tau_f quantile + the reorder hold
        const Eigen::Vector3d fk = ctl->ik().kinematics().framePose(R::kFrameRightHand).p;
        r.tracking = std::max(r.tracking, (fk - out->reference.template segment<3>(controller::kRHandX)).norm());
        r.delayed = std::max(r.delayed, (out->delayed.template segment<3>(controller::kRHandX) - hand(j * 0.01 - lag)).norm());
      }
    }
    r.allocations = scope.allocations();
  }
  r.final_error = (ctl->ik().kinematics().framePose(R::kFrameRightHand).p - hand(10.0)).norm();
  return r;
}

template <class Ctl>
void check(const char* name) {
  const Result r = drive<Ctl>();
  std::printf("[controller %s] max |FK hand - commanded hand| %.4f m, max |delayed hand - operator hand(t - L)| %.4f m, final %.5f m, max step / (vmax dt) %.4f, %d delayed ticks, IK not ok %d, "
              "%zu heap allocations\n",
              name, r.tracking, r.delayed, r.final_error, r.worst_step, r.delayed_ticks, r.ik_not_ok, r.allocations);
  EXPECT_LT(r.tracking, 0.005);
  EXPECT_LT(r.delayed, 0.015);  // measured 8.8 mm on both robots: the jitter buffer's start-up, not the robot
  EXPECT_LT(r.final_error, 1e-3);
  EXPECT_TRUE(r.within_limits);
  EXPECT_LE(r.worst_step, 1.0 + 1e-9);
  EXPECT_GT(r.delayed_ticks, 600);
  EXPECT_EQ(r.ik_not_ok, 0);
  EXPECT_EQ(r.allocations, 0u);
}

TEST(ControllerRobots, ShippedNancyConfigurationFollowsTheDelayedOperator) { check<controller::NancyController>("icub_nancy01"); }

TEST(ControllerRobots, Genova03FollowsTheDelayedOperator) {
  check<controller::Controller<mt::Sizes, generated::icub_genova03::Robot>>("icub_genova03");
}

}  // namespace
