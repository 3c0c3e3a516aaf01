// `prescient-hil summary`: what the committed generated robot tables hold
// (joints, limits, capsules, collision pairs) and the FK of the home posture,
// computed by the runtime's kinematics.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common/subcommand.hpp"
#include "prescient/kinematics/icub_nancy01.hpp"

namespace {

namespace gen = prescient::generated::icub_nancy01;
using prescient::kinematics::NancyKinematics;

constexpr double kDeg = 180.0 / M_PI;

int runSummary(const std::vector<std::string>&) {
  std::printf("Robot %s (generated/prescient/icub_nancy01): %d actuated joints, %d bodies, %d frames, %d capsules, %d self-collision pairs\n\n",
              gen::kRobotName, gen::kDofs, gen::kBodies, gen::kFrames, gen::kCapsules, gen::kCollisionPairs);
  std::printf("%-3s %-18s %9s %9s %9s %9s %8s\n", "#", "joint", "lower", "upper", "vmax", "effort", "home");
  std::printf("%-3s %-18s %9s %9s %9s %9s %8s\n", "", "", "[deg]", "[deg]", "[deg/s]", "[Nm]", "[deg]");
  for (int j = 0; j < gen::kDofs; ++j) {
    const auto& J = gen::kJointTable[j];
    std::printf("%-3d %-18s %9.1f %9.1f %9.0f %9.2f %8.1f\n", j, J.name, J.lower * kDeg, J.upper * kDeg, J.max_velocity * kDeg,
                J.max_effort, J.home * kDeg);
  }
  double mass = 0;
  for (int b = 0; b < gen::kBodies; ++b) mass += gen::kBodyTable[b].mass;
  std::printf("\nTotal mass %.3f kg\n\nCapsules (body frame):\n", mass);
  std::printf("%-14s %-14s %8s %8s\n", "link", "body", "r [cm]", "len [cm]");
  for (int c = 0; c < gen::kCapsules; ++c) {
    const auto& C = gen::kCapsuleTable[c];
    const double len = std::sqrt(std::pow(C.p1[0] - C.p0[0], 2) + std::pow(C.p1[1] - C.p0[1], 2) + std::pow(C.p1[2] - C.p0[2], 2));
    std::printf("%-14s %-14s %8.2f %8.2f\n", C.link, gen::kBodyTable[C.body].name, C.radius * 100, len * 100);
  }
  std::printf("\nSelf-collision pairs checked: %d (pruning counts: generated/prescient/icub_nancy01/report.md)\n", gen::kCollisionPairs);

  NancyKinematics kin;
  NancyKinematics::JointVector q;
  for (int j = 0; j < gen::kDofs; ++j) q[j] = gen::kJointTable[j].home;
  if (kin.update(prescient::kinematics::Pose{}, q) != prescient::kinematics::Status::kOk) {
    std::fprintf(stderr, "error: home posture is not finite\n");
    return 1;
  }
  std::printf("\nFK of the home posture (root_link at the origin, iCub root frame: x back, y right, z up):\n");
  std::printf("%-12s %-16s %9s %9s %9s %9s %9s %9s\n", "frame", "link", "x [m]", "y [m]", "z [m]", "roll", "pitch", "yaw");
  for (int f = 0; f < gen::kFrames; ++f) {
    const auto& X = kin.framePose(f);
    const Eigen::Vector3d rpy(std::atan2(X.R(2, 1), X.R(2, 2)), std::asin(-std::max(-1.0, std::min(1.0, X.R(2, 0)))),
                              std::atan2(X.R(1, 0), X.R(0, 0)));
    static const char* roles[] = {"LeftHand", "RightHand", "LeftSole", "RightSole", "Head", "Chest", "Root"};
    std::printf("%-12s %-16s %9.4f %9.4f %9.4f %9.1f %9.1f %9.1f\n", f < 7 ? roles[f] : "?", gen::kFrameTable[f].name, X.p.x(), X.p.y(),
                X.p.z(), rpy.x() * kDeg, rpy.y() * kDeg, rpy.z() * kDeg);
  }
  const Eigen::Vector3d c = kin.com();
  std::printf("%-12s %-16s %9.4f %9.4f %9.4f\n", "CoM", "(whole body)", c.x(), c.y(), c.z());
  return 0;
}

const prescient::tools::Subcommand kSummary{"summary", "print the generated robot (joints, limits, capsules, pairs) and home FK",
                                            &runSummary};

}  // namespace
