#include "prescient/kinematics/icub_nancy01.hpp"

namespace prescient::kinematics {

template class Kinematics<NancyRobot>;

}  // namespace prescient::kinematics
