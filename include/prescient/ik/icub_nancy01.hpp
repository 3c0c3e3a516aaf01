#pragma once
// The whole-body IK of iCubNancy01 (explicitly instantiated in the runtime).
#include "prescient/collision/icub_nancy01.hpp"
#include "prescient/ik/whole_body_ik.hpp"

namespace prescient::ik {

extern template class WholeBodyIk<kinematics::NancyRobot, collision::kNancyMaxCollisionRows>;
using NancyIk = WholeBodyIk<kinematics::NancyRobot, collision::kNancyMaxCollisionRows>;

/// robotSettings<NancyRobot>(): the paper's posture weights by role of
/// codegen/robot/icub_posture.tsv, Nancy's sole rectangles.
Settings<kinematics::NancyRobot::kDofs> icubSettings() noexcept;

/// Home posture of the generated joint table (homePostureOf<NancyRobot>()).
NancyIk::JointVector homePosture() noexcept;

}  // namespace prescient::ik
