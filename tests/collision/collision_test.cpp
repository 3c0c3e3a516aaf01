// Self-collision rows: FCL distances against an independent closed-form
// segment distance and against fcl::distance itself, the damper row's
// predicted d-dot against finite differences, the sphere pre-filter never
// hiding a close pair, and zero heap use per update.
#include <gtest/gtest.h>

#include <fcl/narrowphase/distance.h>

#include <random>

#include "prescient/collision/icub_nancy01.hpp"
#include "support/test_robot.hpp"
#include "support/alloc_counter.hpp"

namespace {

using prescient::test::TestSelfCollision;
using prescient::test::TestKinematics;
using prescient::kinematics::Pose;
namespace gen = prescient::test::gen;

// Test-side closed form (Lumelsky-style clamped minimisation), written
// independently of FCL: minimise |P(s) - Q(t)| over the unit square by
// checking the interior stationary point and the four edges.
double segSeg(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  auto pointSeg = [](const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const Eigen::Vector3d d = b - a;
    const double l2 = d.squaredNorm();
    const double t = l2 > 0 ? std::clamp((x - a).dot(d) / l2, 0.0, 1.0) : 0.0;
    return (x - (a + t * d)).norm();
  };
  double best = std::min({pointSeg(p0, q0, q1), pointSeg(p1, q0, q1), pointSeg(q0, p0, p1), pointSeg(q1, p0, p1)});
  const Eigen::Vector3d u = p1 - p0, v = q1 - q0, w = p0 - q0;
  const double a = u.dot(u), b = u.dot(v), c = v.dot(v), d = u.dot(w), e = v.dot(w), den = a * c - b * b;
  if (den > 1e-14) {
    const double s = (b * e - c * d) / den, t = (a * e - b * d) / den;
    if (s >= 0 && s <= 1 && t >= 0 && t <= 1) best = std::min(best, ((p0 + s * u) - (q0 + t * v)).norm());
  }
  return best;
}

TestKinematics::JointVector randomQ(std::mt19937_64& rng) {
  TestKinematics::JointVector q;
  for (int j = 0; j < gen::kDofs; ++j)
    q[j] = std::uniform_real_distribution<double>(gen::kJointTable[j].lower, gen::kJointTable[j].upper)(rng);
  return q;
}

TEST(SelfCollision, DistancesMatchClosedFormAndFclDistance) {
  std::mt19937_64 rng(21);
  TestKinematics kin;
  TestSelfCollision sc;
  ASSERT_EQ(sc.init({}), prescient::collision::Status::kOk);
  TestSelfCollision::Rows rows;
  prescient::collision::Stats stats;
  double max_closed = 0, max_fcl = 0, max_witness = 0;
  fcl::DistanceRequestd req;
  req.enable_nearest_points = true;
  req.enable_signed_distance = false;
  for (int trial = 0; trial < 300; ++trial) {
    ASSERT_EQ(kin.update(Pose{}, randomQ(rng)), prescient::kinematics::Status::kOk);
    (void)sc.update(kin, rows, stats);
    for (int k = 0; k < gen::kCollisionPairs; ++k) {
      const auto& p = gen::kCollisionPairTable[k];
      double d;
      Eigen::Vector3d pa, pb;
      sc.pairDistance(k, d, pa, pb);
      Eigen::Vector3d a0, a1, b0, b1;
      sc.segment(p.a, a0, a1);
      sc.segment(p.b, b0, b1);
      const double ref = segSeg(a0, a1, b0, b1) - gen::kCapsuleTable[p.a].radius - gen::kCapsuleTable[p.b].radius;
      max_closed = std::max(max_closed, std::abs(d - ref));
      if (ref > 1e-6) {
        // The public entry point gives the same answer (it dispatches to the same routine).
        fcl::Capsuled ca(gen::kCapsuleTable[p.a].radius, (a1 - a0).norm()), cb(gen::kCapsuleTable[p.b].radius, (b1 - b0).norm());
        auto place = [](const Eigen::Vector3d& s0, const Eigen::Vector3d& s1) {
          fcl::Transform3d T = fcl::Transform3d::Identity();
          const Eigen::Vector3d z = (s1 - s0).normalized(), x = z.unitOrthogonal();
          T.linear().col(0) = x;
          T.linear().col(1) = z.cross(x);
          T.linear().col(2) = z;
          T.translation() = 0.5 * (s0 + s1);
          return T;
        };
        fcl::DistanceResultd res;
        res.clear();
        fcl::distance(&ca, place(a0, a1), &cb, place(b0, b1), req, res);
        max_fcl = std::max(max_fcl, std::abs(res.min_distance - d));
        // Witness points are on the surfaces: d = |pb - pa|.
        max_witness = std::max(max_witness, std::abs((pb - pa).norm() - d));
      }
    }
  }
  std::printf("[collision] max |FCL - closed form| %.3g m, max |capsuleCapsuleDistance - fcl::distance| %.3g m, witness %.3g m\n",
              max_closed, max_fcl, max_witness);
  EXPECT_LE(max_closed, 1e-9);
  EXPECT_LE(max_fcl, 1e-9);
  EXPECT_LE(max_witness, 1e-9);
}

TEST(SelfCollision, SpherePrefilterNeverHidesAClosePair) {
  std::mt19937_64 rng(22);
  TestKinematics kin;
  TestSelfCollision sc;
  ASSERT_EQ(sc.init({}), prescient::collision::Status::kOk);
  TestSelfCollision::Rows rows;
  prescient::collision::Stats stats;
  long queried = 0, close_total = 0;
  for (int trial = 0; trial < 500; ++trial) {
    ASSERT_EQ(kin.update(Pose{}, randomQ(rng)), prescient::kinematics::Status::kOk);
    (void)sc.update(kin, rows, stats);
    int close = 0;
    for (int k = 0; k < gen::kCollisionPairs; ++k) {
      double d;
      Eigen::Vector3d pa, pb;
      sc.pairDistance(k, d, pa, pb);
      if (d < sc.settings().influence_distance) ++close;
    }
    EXPECT_EQ(stats.close, close);
    queried += stats.queried;
    close_total += close;
  }
  std::printf("[collision] %d pairs; per random posture: %.1f FCL queries after the sphere test, %.1f pairs within d_i\n",
              gen::kCollisionPairs, queried / 500.0, close_total / 500.0);
}

TEST(SelfCollision, DamperRowPredictsDistanceRate) {
  std::mt19937_64 rng(23);
  TestKinematics kin, kin2;
  TestSelfCollision sc, sc2;
  ASSERT_EQ(sc.init({}), prescient::collision::Status::kOk);
  ASSERT_EQ(sc2.init({}), prescient::collision::Status::kOk);
  TestSelfCollision::Rows rows, rows2;
  prescient::collision::Stats stats;
  int checked = 0;
  double max_err = 0;
  for (int trial = 0; trial < 400 && checked < 200; ++trial) {
    const TestKinematics::JointVector q = randomQ(rng);
    ASSERT_EQ(kin.update(Pose{}, q), prescient::kinematics::Status::kOk);
    (void)sc.update(kin, rows, stats);
    for (int r = 0; r < rows.count; ++r) {
      if (rows.distance[r] < 0.002) continue;  // the normal is ill-defined at contact
      TestKinematics::VelocityVector nu = TestKinematics::VelocityVector::Zero();
      for (int j = 0; j < gen::kDofs; ++j) nu[6 + j] = std::normal_distribution<double>(0, 1)(rng);
      const double h = 1e-7;
      ASSERT_EQ(kin2.update(Pose{}, q + h * nu.tail<gen::kDofs>()), prescient::kinematics::Status::kOk);
      (void)sc2.update(kin2, rows2, stats);
      double d2;
      Eigen::Vector3d pa, pb;
      sc2.pairDistance(rows.pair[r], d2, pa, pb);
      const double predicted = rows.A.row(r).dot(nu), fd = (d2 - rows.distance[r]) / h;
      max_err = std::max(max_err, std::abs(predicted - fd) / std::max(1.0, std::abs(fd)));
      ++checked;
    }
  }
  std::printf("[collision] %d damper rows: max relative |n^T(J_B - J_A) nu - dd/dt| = %.3g\n", checked, max_err);
  EXPECT_GT(checked, 20);
  EXPECT_LE(max_err, 1e-4);
}

TEST(SelfCollision, ZeroAllocationsPerUpdate) {
  std::mt19937_64 rng(24);
  std::vector<TestKinematics::JointVector> qs;
  for (int i = 0; i < 500; ++i) qs.push_back(randomQ(rng));
  auto kin = std::make_unique<TestKinematics>();
  auto sc = std::make_unique<TestSelfCollision>();
  auto rows = std::make_unique<TestSelfCollision::Rows>();
  ASSERT_EQ(sc->init({}), prescient::collision::Status::kOk);
  prescient::collision::Stats stats;
  int total_rows = 0;
  std::size_t allocations = 0;
  {
    prescient::test::CountingScope scope;
    Eigen::internal::set_is_malloc_allowed(false);
    for (const auto& q : qs) {
      if (kin->update(Pose{}, q) != prescient::kinematics::Status::kOk) ADD_FAILURE();
      (void)sc->update(*kin, *rows, stats);
      total_rows += rows->count;
    }
    Eigen::internal::set_is_malloc_allowed(true);
    allocations = scope.allocations();
  }
  std::printf("[collision] 500 updates (%d rows in all): %zu heap allocations\n", total_rows, allocations);
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(total_rows, 0);
}

TEST(SelfCollision, RejectsBadSettingsAndUseBeforeInit) {
  TestSelfCollision sc;
  TestKinematics kin;
  TestSelfCollision::Rows rows;
  prescient::collision::Stats stats;
  EXPECT_EQ(sc.update(kin, rows, stats), prescient::collision::Status::kNotInitialised);
  prescient::collision::Settings bad;
  bad.safety_distance = 0.1;
  bad.influence_distance = 0.05;
  EXPECT_EQ(sc.init(bad), prescient::collision::Status::kBadSettings);
  ASSERT_EQ(sc.init({}), prescient::collision::Status::kOk);
  EXPECT_EQ(sc.update(kin, rows, stats), prescient::collision::Status::kKinematicsNotUpdated);
}

}  // namespace
