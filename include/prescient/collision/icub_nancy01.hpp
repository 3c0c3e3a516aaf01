#pragma once
// Self-collision of iCubNancy01 with the IK's row capacity (explicitly instantiated).
#include "prescient/collision/self_collision.hpp"
#include "prescient/kinematics/icub_nancy01.hpp"

namespace prescient::collision {

/// Rows reserved for collision dampers in the IK's QP.
inline constexpr int kNancyMaxCollisionRows = 16;
extern template class SelfCollision<kinematics::NancyRobot, kNancyMaxCollisionRows>;
using NancySelfCollision = SelfCollision<kinematics::NancyRobot, kNancyMaxCollisionRows>;

}  // namespace prescient::collision
