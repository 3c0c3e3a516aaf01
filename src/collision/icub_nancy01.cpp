#include "prescient/collision/icub_nancy01.hpp"

namespace prescient::collision {

template class SelfCollision<kinematics::NancyRobot, kNancyMaxCollisionRows>;

}  // namespace prescient::collision
