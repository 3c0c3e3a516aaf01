// One translation unit built with `pkg-config --cflags --libs prescient` against
// the installed package (ctest package_pkgconfig_test): the generated include
// root, libsodium (a keyed packet round trip), and FCL, kinematics and the QP
// (the IK of the generated robot, initialised) must all come from the .pc file.
#include <cstdint>
#include <cstdio>

#include <prescient/icub_nancy01/robot.hpp>
#include <prescient/common/version.hpp>
#include <prescient/ik/icub_nancy01.hpp>
#include <prescient/link/packet.hpp>
#include <prescient/link/test_key.hpp>

using namespace prescient;

int main() {
  std::printf("%s\n", version());
  link::Packet<3> p;
  p.sequence = 7;
  p.channels[1] = 0.5;
  std::uint8_t bytes[link::packetBytes(3)];
  const link::Key key = link::insecureTestKey();
  const std::size_t n = link::encode(p, key, bytes, sizeof bytes);
  link::Packet<3> back;
  if (n != sizeof bytes || link::decode(bytes, n, key, back) != link::DecodeStatus::kOk || back.channels[1] != 0.5) {
    std::printf("packet round trip failed\n");
    return 1;
  }
  static ik::NancyIk solver;
  if (solver.init(ik::icubSettings(), kinematics::Pose{}, ik::homePosture()) != ik::Status::kOk) {
    std::printf("ik init failed\n");
    return 2;
  }
  std::printf("packet round trip ok; ik of %d joints initialised\n", generated::icub_nancy01::Robot::kDofs);
  return 0;
}
