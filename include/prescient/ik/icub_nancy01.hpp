#pragma once
// The whole-body IK of iCubNancy01 (explicitly instantiated in the runtime).
#include "prescient/collision/icub_nancy01.hpp"
#include "prescient/ik/whole_body_ik.hpp"

namespace prescient::ik {

extern template class WholeBodyIk<kinematics::NancyRobot, collision::kNancyMaxCollisionRows>;
using NancyIk = WholeBodyIk<kinematics::NancyRobot, collision::kNancyMaxCollisionRows>;

/// The paper's settings for iCub: posture weights head (neck_*) 1, torso
/// (torso_*) 0.72, elbow and wrist (*_elbow, *_wrist_*) 0.11 — plus the
/// shoulder rotation (*_shoulder_yaw, a retargeted arm-posture channel) at 0.11.
Settings<kinematics::NancyRobot::kDofs> icubSettings() noexcept;

/// Home posture of the generated joint table.
NancyIk::JointVector homePosture() noexcept;

}  // namespace prescient::ik
