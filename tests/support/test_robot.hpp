#pragma once
// The robot a robot-generic runtime test runs on: iCubNancy01, or iCubGenova03
// when the test is built with PRESCIENT_TEST_ROBOT_GENOVA03 (the same test
// source on the second generated robot: tests/ik, tests/collision).
#if defined(PRESCIENT_TEST_ROBOT_GENOVA03)
#include "prescient/icub_genova03/robot.hpp"
#else
#include "prescient/icub_nancy01/robot.hpp"
#endif
#include "prescient/collision/icub_nancy01.hpp"
#include "prescient/ik/whole_body_ik.hpp"

namespace prescient::test {

#if defined(PRESCIENT_TEST_ROBOT_GENOVA03)
namespace gen = generated::icub_genova03;
#else
namespace gen = generated::icub_nancy01;
#endif
using TestRobot = gen::Robot;
using TestKinematics = kinematics::Kinematics<TestRobot>;
using TestSelfCollision = collision::SelfCollision<TestRobot, collision::kNancyMaxCollisionRows>;
using TestIk = ik::WholeBodyIk<TestRobot, collision::kNancyMaxCollisionRows>;
/// The generated robot's IK settings (posture weights by role, its soles) and home posture.
inline ik::Settings<TestRobot::kDofs> testSettings() noexcept { return ik::robotSettings<TestRobot>(); }
inline TestIk::JointVector testHome() noexcept { return ik::homePostureOf<TestRobot>(); }

}  // namespace prescient::test
