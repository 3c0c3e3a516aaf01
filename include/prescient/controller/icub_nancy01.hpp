#pragma once
// The shipped configuration: the controller of iCubNancy01 on the Multiple
// Tasks ProMP tables, explicitly instantiated in the runtime library
// (src/controller/icub_nancy01.cpp) under the firmware flags.
#include "prescient/multiple_tasks/promp_tables.hpp"
#include "prescient/controller/controller.hpp"

namespace prescient::controller {

extern template class Controller<generated::multiple_tasks::Sizes, kinematics::NancyRobot, collision::kNancyMaxCollisionRows>;
using NancyController = Controller<generated::multiple_tasks::Sizes, kinematics::NancyRobot, collision::kNancyMaxCollisionRows>;

}  // namespace prescient::controller
