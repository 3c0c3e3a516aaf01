#pragma once
// The kinematics of our robot, iCubNancy01 (explicitly instantiated in the runtime library).
#include "prescient/icub_nancy01/robot.hpp"
#include "prescient/kinematics/kinematics.hpp"

namespace prescient::kinematics {

using NancyRobot = generated::icub_nancy01::Robot;
extern template class Kinematics<NancyRobot>;
using NancyKinematics = Kinematics<NancyRobot>;

}  // namespace prescient::kinematics
