// Runtime properties of the kinematics that need no oracle library (so they
// also run cross-compiled under qemu): zero heap use after construction,
// non-finite input rejected, Jacobians consistent with finite differences of
// the FK itself, and the home posture is what the generator's table says.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "prescient/kinematics/icub_nancy01.hpp"
#include "support/alloc_counter.hpp"

namespace {

using prescient::kinematics::NancyKinematics;
using prescient::kinematics::Pose;
using prescient::kinematics::Status;
namespace gen = prescient::generated::icub_nancy01;

NancyKinematics::JointVector randomQ(std::mt19937_64& rng) {
  NancyKinematics::JointVector q;
  for (int j = 0; j < gen::kDofs; ++j) {
    std::uniform_real_distribution<double> u(gen::kJointTable[j].lower, gen::kJointTable[j].upper);
    q[j] = u(rng);
  }
  return q;
}

TEST(Kinematics, ZeroAllocationsOver1000EvaluationsAfterInit) {
  std::mt19937_64 rng(7);
  std::vector<NancyKinematics::JointVector> qs;
  for (int i = 0; i < 1000; ++i) qs.push_back(randomQ(rng));
  auto kin = std::make_unique<NancyKinematics>();  // init: the only allocation
  NancyKinematics::FrameJacobian J;
  NancyKinematics::PointJacobian Jc;
  Pose base;
  double sink = 0;
  std::size_t allocations = 0;
  {
    prescient::test::CountingScope scope;
    Eigen::internal::set_is_malloc_allowed(false);
    for (const auto& q : qs) {
      if (kin->update(base, q) != Status::kOk) ADD_FAILURE();
      for (int f = 0; f < gen::kFrames; ++f) {
        if (kin->frameJacobian(f, J) != Status::kOk) ADD_FAILURE();
        sink += J(0, 6);
      }
      if (kin->comJacobian(Jc) != Status::kOk) ADD_FAILURE();
      sink += Jc(2, 8) + kin->com().x();
    }
    Eigen::internal::set_is_malloc_allowed(true);
    allocations = scope.allocations();
  }
  std::printf("[alloc] 1000 x (FK + %d frame Jacobians + CoM Jacobian): %zu heap allocations (checksum %.6f)\n", gen::kFrames,
              allocations, sink);
  EXPECT_EQ(allocations, 0u);
}

TEST(Kinematics, CountingAllocatorSeesAllocations) {
  // The counter must be able to fail: an allocation inside a scope is counted.
  prescient::test::CountingScope scope;
  auto* p = new std::vector<int>(100);
  delete p;
  EXPECT_GE(scope.allocations(), 2u);
}

TEST(Kinematics, RejectsNonFiniteInputAndKeepsPreviousResults) {
  NancyKinematics kin;
  NancyKinematics::FrameJacobian J;
  EXPECT_EQ(kin.frameJacobian(0, J), Status::kNotUpdated);
  NancyKinematics::JointVector q = NancyKinematics::JointVector::Zero();
  Pose base;
  ASSERT_EQ(kin.update(base, q), Status::kOk);
  const Eigen::Vector3d hand = kin.framePose(gen::kFrameRightHand).p;
  q[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(kin.update(base, q), Status::kNonFiniteInput);
  EXPECT_EQ(kin.framePose(gen::kFrameRightHand).p, hand);
  base.p.x() = std::numeric_limits<double>::infinity();
  q[5] = 0;
  EXPECT_EQ(kin.update(base, q), Status::kNonFiniteInput);
  EXPECT_EQ(kin.frameJacobian(gen::kFrames, J), Status::kBadIndex);
}

// The IK re-anchors its base from the left sole's pose in the base frame,
// computed along the leg's chain only: it must be the whole forward pass's
// frame pose bit for bit (the command stream depends on it), for every frame.
TEST(Kinematics, ChainFramePoseIsTheForwardPassBitForBit) {
  std::mt19937_64 rng(5);
  NancyKinematics kin;
  for (int trial = 0; trial < 200; ++trial) {
    const NancyKinematics::JointVector q = randomQ(rng);
    Pose base;  // the identity (the IK's use) on even trials, a general pose on odd ones
    if (trial % 2 == 1) {
      base.R = Eigen::AngleAxisd(0.7 * trial, Eigen::Vector3d(3, -1, 2).normalized()).toRotationMatrix();
      base.p = Eigen::Vector3d(0.3, 0.1 * trial, -0.4);
    }
    ASSERT_EQ(kin.update(base, q), Status::kOk);
    for (int f = 0; f < gen::kFrames; ++f) {
      const Pose chain = kin.chainFramePose(f, base, q);
      for (int i = 0; i < 9; ++i) ASSERT_EQ(chain.R.data()[i], kin.framePose(f).R.data()[i]) << "frame " << f << " trial " << trial;
      for (int i = 0; i < 3; ++i) ASSERT_EQ(chain.p[i], kin.framePose(f).p[i]) << "frame " << f << " trial " << trial;
    }
  }
  // A bad index gives the base pose (and touches nothing).
  Pose base;
  base.p = Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(kin.chainFramePose(-1, base, randomQ(rng)).p, base.p);
  EXPECT_EQ(kin.chainFramePose(gen::kFrames, base, randomQ(rng)).p, base.p);
}

TEST(Kinematics, FrameJacobianMatchesFiniteDifferencesOfFk) {
  std::mt19937_64 rng(11);
  NancyKinematics kin;
  NancyKinematics::FrameJacobian J;
  const double h = 1e-6;
  double max_err = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const NancyKinematics::JointVector q = randomQ(rng);
    Pose base;
    base.R = Eigen::AngleAxisd(0.3 * trial, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    base.p = Eigen::Vector3d(0.1, -0.2, 0.5);
    ASSERT_EQ(kin.update(base, q), Status::kOk);
    for (int f = 0; f < gen::kFrames; ++f) {
      ASSERT_EQ(kin.frameJacobian(f, J), Status::kOk);
      for (int j = 0; j < gen::kDofs; ++j) {
        NancyKinematics::JointVector qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        NancyKinematics a, b;
        ASSERT_EQ(a.update(base, qp), Status::kOk);
        ASSERT_EQ(b.update(base, qm), Status::kOk);
        const Eigen::Vector3d v = (a.framePose(f).p - b.framePose(f).p) / (2 * h);
        const Eigen::Matrix3d dR = (a.framePose(f).R - b.framePose(f).R) / (2 * h);
        const Eigen::Matrix3d W = dR * kin.framePose(f).R.transpose();  // [w]x
        const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
        max_err = std::max(max_err, (J.block<3, 1>(0, 6 + j) - v).cwiseAbs().maxCoeff());
        max_err = std::max(max_err, (J.block<3, 1>(3, 6 + j) - w).cwiseAbs().maxCoeff());
      }
    }
  }
  EXPECT_LE(max_err, 1e-7);
}

TEST(Kinematics, HomePostureFeetBelowHandsBelowHead) {
  NancyKinematics::JointVector q;
  for (int j = 0; j < gen::kDofs; ++j) q[j] = gen::kJointTable[j].home;
  NancyKinematics kin;
  ASSERT_EQ(kin.update(Pose{}, q), Status::kOk);
  const double head = kin.framePose(gen::kFrameHead).p.z();
  const double hand = kin.framePose(gen::kFrameRightHand).p.z();
  const double sole = kin.framePose(gen::kFrameRightSole).p.z();
  EXPECT_GT(head, hand);
  EXPECT_GT(hand, sole);
  // Soles of the standing iCub are about half a metre below the root link.
  EXPECT_LT(sole, -0.4);
  EXPECT_GT(sole, -0.7);
  // The iCub root frame has x backwards, y to the robot's right, z up.
  EXPECT_GT(kin.framePose(gen::kFrameRightHand).p.y(), kin.framePose(gen::kFrameLeftHand).p.y());
  EXPECT_GT(kin.framePose(gen::kFrameRightSole).p.y(), kin.framePose(gen::kFrameLeftSole).p.y());
}

}  // namespace
