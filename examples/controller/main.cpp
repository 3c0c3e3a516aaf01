// A robot-side program on the installed prescient package: the controller
// driven by packets. An operator (simulated here) streams the 20 reference
// channels at 50 Hz over a link with 300 ms of delay; the robot hands each
// datagram to receive() as it arrives and calls tick() every 10 ms, then sends
// the joint commands to its motors (printed here).
#include <cmath>
#include <cstdint>
#include <cstdio>

#include <prescient/multiple_tasks/promp_tables.hpp>  // ProMP tables made by prescient-codegen promp
#include <prescient/controller/controller.hpp>
#include <prescient/link/test_key.hpp>  // NOT A SECRET: a real robot's key comes from its configuration

using namespace prescient;
using Controller = controller::Controller<generated::multiple_tasks::Sizes>;
using controller::kChannels;

int main() {
  // init(): everything the controller needs is allocated here, nothing later.
  static Controller robot;  // large (ProMP state, QP workspace): not on the stack
  Controller::Settings settings;
  settings.receiver.key = link::insecureTestKey();
  const Controller::JointVector home = ik::homePosture();
  if (robot.init(generated::multiple_tasks::kSet, settings, kinematics::Pose{}, home) != controller::Status::kOk) return 1;

  // The operator's channels at rest: those of the robot's home posture.
  kinematics::NancyKinematics kin;
  int joint_of[kChannels];
  if (!controller::postureJointMap<kinematics::NancyRobot>(joint_of) || kin.update(kinematics::Pose{}, home) != kinematics::Status::kOk)
    return 1;
  const controller::ChannelVector rest = controller::channelsOf<kinematics::NancyRobot>(kin, home, joint_of);

  const std::int64_t delay_ns = 300'000'000;  // one way, operator -> robot
  const double reach = 0.05;                  // the operator's right hand moves 5 cm forward in 2 s
  static Controller::Output out;
  std::uint8_t datagram[link::packetBytes(kChannels)];
  int rejected = 0;
  for (int k = 0; k < 500; ++k) {  // 5 s of 10 ms ticks, robot clock = operator clock
    const std::int64_t now_ns = k * 10'000'000LL;
    if (k % 2 == 0 && now_ns >= delay_ns) {  // receive(): the packet sent delay_ns ago arrives now
      link::Packet<kChannels> p;
      p.sequence = static_cast<std::uint32_t>(k / 2);
      p.operator_time_ns = now_ns - delay_ns;
      const double u = std::fmin(1.0, p.operator_time_ns * 1e-9 / 2.0);
      for (int c = 0; c < kChannels; ++c) p.channels[c] = rest(c);
      p.channels[controller::kRHandX] += reach * u * u * u * (10 - 15 * u + 6 * u * u);  // minimum jerk
      const std::size_t n = link::encode(p, settings.receiver.key, datagram, sizeof datagram);
      if (robot.receive(datagram, n, now_ns) != link::ReceiveStatus::kAccepted) ++rejected;
    }
    if (robot.tick(now_ns, out) != controller::Status::kOk) return 1;  // tick(): one 10 ms step
    if (k % 100 == 99)
      std::printf("t %.1f s: mode %-11s right hand reference %+.4f m, r_elbow command %.4f rad\n", (k + 1) * 0.01,
                  controller::toString(out.mode), out.reference(controller::kRHandX) - rest(controller::kRHandX),
                  out.q(generated::icub_nancy01::kJointRElbow));
  }
  const double left = std::fabs(out.reference(controller::kRHandX) - rest(controller::kRHandX) - reach);
  std::printf("packets rejected %d, ticks %llu, hand reference %.1f mm from the operator's goal\n", rejected,
              static_cast<unsigned long long>(robot.ticks()), left * 1e3);
  return rejected == 0 && left < 1e-3 ? 0 : 2;
}
