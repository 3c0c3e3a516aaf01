#pragma once
// The replayed reaching motion of the IK tick benchmarks: the right hand goes
// out and back (minimum-jerk, 2 s each way, 4 s period) from where it is after
// init(); the other references hold the initial posture. Deterministic: the
// same tick index gives the same references, so re-initialising the IK and
// replaying gives the same tick sequence (bench_ik's per-tick minimum over
// repetitions, the callgrind driver's per-tick instruction counts).
#include <Eigen/Core>

#include "prescient/ik/icub_nancy01.hpp"
#include "support/test_robot.hpp"

namespace prescient::test {

class ReachingMotion {
 public:
  static constexpr int kPeriodTicks = 400;

  /// Initialises `ik` at home and records the references; false if init fails.
  bool reset(test::TestIk& ik) {
    namespace gen = test::gen;
    if (ik.init(testSettings(), kinematics::Pose{}, testHome()) != ik::Status::kOk) return false;
    const auto& k = ik.kinematics();
    refs_ = test::TestIk::ReferencesT{};
    refs_.hand_position[0] = k.framePose(gen::kFrameLeftHand).p;
    r0_ = k.framePose(gen::kFrameRightHand).p;
    goal_ = r0_ + Eigen::Vector3d(-0.10, -0.08, 0.12);
    refs_.com_x = k.com().x();
    refs_.waist_z = k.framePose(gen::kFrameRoot).p.z();
    refs_.posture = testHome();
    return true;
  }

  /// The references of tick `tick` (0-based since reset()).
  const test::TestIk::ReferencesT& at(long tick) {
    const double t = static_cast<double>(tick % kPeriodTicks) * 0.01, T = 2.0;
    const double u = t < T ? t / T : 2.0 - t / T;  // out and back
    const double s = u * u * u * (10 - 15 * u + 6 * u * u), sd = 30 * u * u * (1 - u) * (1 - u) / T * (t < T ? 1 : -1);
    refs_.hand_position[1] = r0_ + s * (goal_ - r0_);
    refs_.hand_velocity[1] = sd * (goal_ - r0_);
    return refs_;
  }

 private:
  test::TestIk::ReferencesT refs_;
  Eigen::Vector3d r0_ = Eigen::Vector3d::Zero(), goal_ = Eigen::Vector3d::Zero();
};

}  // namespace prescient::test
