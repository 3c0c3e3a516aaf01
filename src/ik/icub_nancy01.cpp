#include "prescient/ik/icub_nancy01.hpp"

#include <cstring>

namespace prescient::ik {

template class WholeBodyIk<kinematics::NancyRobot, collision::kNancyMaxCollisionRows>;

namespace {
bool startsWith(const char* s, const char* prefix) noexcept { return std::strncmp(s, prefix, std::strlen(prefix)) == 0; }
bool contains(const char* s, const char* part) noexcept { return std::strstr(s, part) != nullptr; }
}  // namespace

Settings<kinematics::NancyRobot::kDofs> icubSettings() noexcept {
  Settings<kinematics::NancyRobot::kDofs> s;
  for (int j = 0; j < kinematics::NancyRobot::kDofs; ++j) {
    const char* name = kinematics::NancyRobot::joints()[j].name;
    if (startsWith(name, "neck_")) s.w_posture[j] = 1.0;
    else if (startsWith(name, "torso_")) s.w_posture[j] = 0.72;
    else if (contains(name, "_elbow") || contains(name, "_wrist_") || contains(name, "_shoulder_yaw")) s.w_posture[j] = 0.11;
  }
  return s;
}

NancyIk::JointVector homePosture() noexcept {
  NancyIk::JointVector q;
  for (int j = 0; j < kinematics::NancyRobot::kDofs; ++j) q[j] = kinematics::NancyRobot::joints()[j].home;
  return q;
}

}  // namespace prescient::ik
