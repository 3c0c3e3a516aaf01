#include "prescient/ik/icub_nancy01.hpp"

namespace prescient::ik {

template class WholeBodyIk<kinematics::NancyRobot, collision::kNancyMaxCollisionRows>;

Settings<kinematics::NancyRobot::kDofs> icubSettings() noexcept { return robotSettings<kinematics::NancyRobot>(); }

NancyIk::JointVector homePosture() noexcept { return homePostureOf<kinematics::NancyRobot>(); }

}  // namespace prescient::ik
