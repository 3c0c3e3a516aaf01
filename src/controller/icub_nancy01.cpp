// The shipped configuration compiled with the firmware flags (-fno-exceptions
// -fno-rtti -Werror -fstack-usage), on the host and on the aarch64 target.
#include "prescient/controller/icub_nancy01.hpp"

namespace prescient::controller {

template class Controller<generated::multiple_tasks::Sizes, kinematics::NancyRobot, collision::kNancyMaxCollisionRows>;

}  // namespace prescient::controller
