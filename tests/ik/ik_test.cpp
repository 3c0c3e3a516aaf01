// Whole-body IK on iCubNancy01 (ik_test) and iCubGenova03 (ik_genova03_test, support/test_robot.hpp): tracking, feet and CoM held, limits never
// violated over 100,000 random ticks, self-collision rows that demonstrably
// prevent a collision, the hold fall-back on an infeasible QP, zero heap use.
#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "prescient/ik/icub_nancy01.hpp"
#include "support/test_robot.hpp"
#include "ik/reaching_motion.hpp"
#include "support/alloc_counter.hpp"

namespace {

using prescient::test::TestIk;
using prescient::kinematics::Pose;
namespace gen = prescient::test::gen;
using Refs = TestIk::ReferencesT;

struct Fixture {
  std::unique_ptr<TestIk> ik = std::make_unique<TestIk>();
  Refs refs;
  explicit Fixture(bool collision = true) {
    auto s = prescient::test::testSettings();
    s.self_collision = collision;
    EXPECT_EQ(ik->init(s, Pose{}, prescient::test::testHome()), prescient::ik::Status::kOk);
    const auto& k = ik->kinematics();
    refs.hand_position[0] = k.framePose(gen::kFrameLeftHand).p;
    refs.hand_position[1] = k.framePose(gen::kFrameRightHand).p;
    refs.com_x = k.com().x();
    refs.com_y = k.com().y();
    refs.waist_z = k.framePose(gen::kFrameRoot).p.z();
    refs.posture = prescient::test::testHome();
  }
  // Current (post-step) kinematics.
  prescient::test::TestKinematics now() const {
    prescient::test::TestKinematics k;
    EXPECT_EQ(k.update(ik->base(), ik->q()), prescient::kinematics::Status::kOk);
    return k;
  }
};

TEST(WholeBodyIk, ReachesReachableHandTargetHoldsFeetAndCom) {
  Fixture f;
  const auto k0 = f.now();
  const Eigen::Vector3d l0 = k0.framePose(gen::kFrameLeftSole).p, r0 = k0.framePose(gen::kFrameRightSole).p;
  f.refs.hand_position[1] += Eigen::Vector3d(-0.06, -0.04, 0.08);  // forward (x is back), inwards, up
  TestIk::Result res;
  double err_2s = 1e9, err_10s = 1e9, feet = 0, com = 0;
  for (int t = 0; t < 1000; ++t) {
    ASSERT_EQ(f.ik->step(f.refs, res), prescient::ik::Status::kOk) << "tick " << t << " qp " << prescient::qp::toString(res.qp_status);
    const auto k = f.now();
    feet = std::max({feet, (k.framePose(gen::kFrameLeftSole).p - l0).norm(), (k.framePose(gen::kFrameRightSole).p - r0).norm()});
    com = std::max(com, std::abs(k.com().x() - f.refs.com_x));
    if (t == 199) err_2s = (k.framePose(gen::kFrameRightHand).p - f.refs.hand_position[1]).norm();
    if (t == 999) err_10s = (k.framePose(gen::kFrameRightHand).p - f.refs.hand_position[1]).norm();
  }
  std::printf("[ik] reachable target: hand error after 2 s %.3g m, 10 s %.3g m; max feet drift over 10 s %.3g m; max |CoM x - ref| %.3g m\n",
              err_2s, err_10s, feet, com);
  EXPECT_LT(err_2s, 1e-3);
  EXPECT_LT(err_10s, 1e-3);
  EXPECT_LT(feet, 1e-6);
  EXPECT_LT(com, 1e-4);
}

TEST(WholeBodyIk, UnreachableTargetGivesCompromiseWithinLimits) {
  Fixture f;
  f.refs.hand_position[1] += Eigen::Vector3d(-2.0, 0.5, 1.0);
  TestIk::Result res;
  const double d0 = (f.now().framePose(gen::kFrameRightHand).p - f.refs.hand_position[1]).norm();
  double last = d0;
  for (int t = 0; t < 400; ++t) {
    ASSERT_EQ(f.ik->step(f.refs, res), prescient::ik::Status::kOk);
    for (int j = 0; j < gen::kDofs; ++j) {
      ASSERT_GE(f.ik->q()[j], gen::kJointTable[j].lower - 1e-9);
      ASSERT_LE(f.ik->q()[j], gen::kJointTable[j].upper + 1e-9);
    }
    last = (f.now().framePose(gen::kFrameRightHand).p - f.refs.hand_position[1]).norm();
  }
  std::printf("[ik] unreachable target: distance %.3f m -> %.3f m (arm stretched towards it)\n", d0, last);
  EXPECT_LT(last, d0 - 0.05);
}

// What is sent is q: the command step q(k+1) - q(k) must stay within
// vmax dt and q within the limits (issue 13, F3: the feet projection after the
// QP used to add up to 0.7% of vmax dt on the hips). Also checks the QP's own
// velocity and the feet.
TEST(WholeBodyIk, HundredThousandRandomTicksNeverViolateLimits) {
  Fixture f;
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n(0, 1);
  TestIk::Result res;
  const double dt = f.ik->settings().dt;
  double worst_pos = 0, worst_step = 0, worst_vel = 0, worst_feet = 0;
  int held = 0, ok = 0, clamped_ticks = 0, ratio_over = 0;
  double worst_ratio = 0;
  const auto home_refs = f.refs;
  const auto k0 = f.now();
  const Eigen::Vector3d sole0[2] = {k0.framePose(gen::kFrameLeftSole).p, k0.framePose(gen::kFrameRightSole).p};
  for (int t = 0; t < 100000; ++t) {
    if (t % 300 == 0) {
      f.refs = home_refs;
      for (int h = 0; h < 2; ++h) f.refs.hand_position[h] += 0.25 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      f.refs.waist_z += 0.05 * n(rng);
      f.refs.com_x += 0.02 * n(rng);
      for (int j = 0; j < gen::kDofs; ++j) f.refs.posture[j] += 0.5 * n(rng);
    }
    const TestIk::JointVector q_before = f.ik->q();
    const auto st = f.ik->step(f.refs, res);
    (st == prescient::ik::Status::kOk ? ok : held)++;
    if (res.step_clamped > 0) ++clamped_ticks;
    const auto& q = f.ik->q();
    const auto& v = f.ik->velocity();
    ASSERT_TRUE(q.allFinite() && v.allFinite()) << "tick " << t;
    bool over = false;
    for (int j = 0; j < gen::kDofs; ++j) {
      const double vmax = gen::kJointTable[j].max_velocity;
      const double step = std::abs(q[j] - q_before[j]);
      worst_pos = std::max({worst_pos, gen::kJointTable[j].lower - q[j], q[j] - gen::kJointTable[j].upper});
      worst_step = std::max(worst_step, step - vmax * dt);
      worst_ratio = std::max(worst_ratio, step / (vmax * dt));
      over = over || step > vmax * dt;
      worst_vel = std::max(worst_vel, std::abs(v[6 + j]) - vmax);
      ASSERT_LE(step, vmax * dt + 1e-12) << "tick " << t << " joint " << gen::kJointTable[j].name;
    }
    if (over) ++ratio_over;
    if (t % 10 == 0) {
      const auto k = f.now();
      worst_feet = std::max({worst_feet, (k.framePose(gen::kFrameLeftSole).p - sole0[0]).norm(),
                             (k.framePose(gen::kFrameRightSole).p - sole0[1]).norm()});
    }
  }
  std::printf("[ik] 100000 random ticks: %d solved, %d held; worst limit excess: position %.3g rad, command step %.3g rad "
              "(max step/(vmax dt) %.7f, %d ticks above 1 at rounding level), QP velocity %.3g rad/s; %d ticks with a step "
              "clamped after the feet projection; feet off their targets by at most %.3g m (every 10th tick)\n",
              ok, held, worst_pos, worst_step, worst_ratio, ratio_over, worst_vel, clamped_ticks, worst_feet);
  EXPECT_LE(worst_pos, 1e-9);
  EXPECT_LE(worst_step, 1e-12);
  EXPECT_LE(worst_vel, 1e-9);
  // The feet projection keeps its purpose: 1.82e-5 m before the F3 fix
  // (projection unbounded), 1.75e-5 m after (the legs' 2% margin; no clamp).
  EXPECT_LT(worst_feet, 5e-5);
  EXPECT_GT(ok, 90000);
}

// The last-resort clamp after the feet projection: without the legs' QP
// margin the projection exceeds vmax dt (as before the fix) and the clamp
// must keep every command step within it.
TEST(WholeBodyIk, StepClampHoldsTheVelocityLimitsWithoutTheLegsMargin) {
  auto ik = std::make_unique<TestIk>();
  auto s = prescient::test::testSettings();
  s.feet_velocity_margin = 0.0;
  ASSERT_EQ(ik->init(s, Pose{}, prescient::test::testHome()), prescient::ik::Status::kOk);
  Refs home;
  home.hand_position[0] = ik->kinematics().framePose(gen::kFrameLeftHand).p;
  home.hand_position[1] = ik->kinematics().framePose(gen::kFrameRightHand).p;
  home.com_x = ik->kinematics().com().x();
  home.waist_z = ik->kinematics().framePose(gen::kFrameRoot).p.z();
  home.posture = prescient::test::testHome();
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n(0, 1);
  Refs r = home;
  TestIk::Result res;
  long clamped = 0;
  double worst_feet = 0;
  const Eigen::Vector3d sole0 = ik->kinematics().framePose(gen::kFrameRightSole).p;
  for (int t = 0; t < 20000; ++t) {
    if (t % 300 == 0) {
      r = home;
      for (int h = 0; h < 2; ++h) r.hand_position[h] += 0.25 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      r.waist_z += 0.05 * n(rng);
      r.com_x += 0.02 * n(rng);
      for (int j = 0; j < gen::kDofs; ++j) r.posture[j] += 0.5 * n(rng);
    }
    const TestIk::JointVector q_before = ik->q();
    (void)ik->step(r, res);
    clamped += res.step_clamped;
    for (int j = 0; j < gen::kDofs; ++j)
      ASSERT_LE(std::abs(ik->q()[j] - q_before[j]), gen::kJointTable[j].max_velocity * s.dt + 1e-12) << "tick " << t << " " << gen::kJointTable[j].name;
    worst_feet = std::max(worst_feet, (ik->kinematics().framePose(gen::kFrameRightSole).p - sole0).norm());
  }
  std::printf("[ik] 20000 random ticks without the legs' margin: %ld joint steps clamped after the feet projection; right sole off by at most %.3g m\n",
              clamped, worst_feet);
  EXPECT_GT(clamped, 0);  // the clamp was needed, and it held
  EXPECT_LT(worst_feet, 5e-5);
}

// F3 on the clean reaching motion (the tick benchmark's): no command step
// beyond vmax dt, feet on their targets.
TEST(WholeBodyIk, ReachingMotionCommandStepsWithinVelocityLimits) {
  prescient::test::ReachingMotion motion;
  auto ik = std::make_unique<TestIk>();
  ASSERT_TRUE(motion.reset(*ik));
  const auto k0 = ik->kinematics();
  const Eigen::Vector3d sole0[2] = {k0.framePose(gen::kFrameLeftSole).p, k0.framePose(gen::kFrameRightSole).p};
  TestIk::Result res;
  const double dt = ik->settings().dt;
  double worst_ratio = 0, worst_feet = 0;
  int clamped = 0;
  for (int t = 0; t < 4 * prescient::test::ReachingMotion::kPeriodTicks; ++t) {
    const TestIk::JointVector q_before = ik->q();
    ASSERT_EQ(ik->step(motion.at(t), res), prescient::ik::Status::kOk) << t;
    clamped += res.step_clamped;
    for (int j = 0; j < gen::kDofs; ++j) {
      const double step = std::abs(ik->q()[j] - q_before[j]), vmax_dt = gen::kJointTable[j].max_velocity * dt;
      worst_ratio = std::max(worst_ratio, step / vmax_dt);
      ASSERT_LE(step, vmax_dt + 1e-12) << "tick " << t << " joint " << gen::kJointTable[j].name;
    }
    worst_feet = std::max({worst_feet, (ik->kinematics().framePose(gen::kFrameLeftSole).p - sole0[0]).norm(),
                           (ik->kinematics().framePose(gen::kFrameRightSole).p - sole0[1]).norm()});
  }
  std::printf("[ik] reaching motion, 1600 ticks: max command step / (vmax dt) %.7f, %d clamped joint steps, feet off by at most %.3g m\n",
              worst_ratio, clamped, worst_feet);
  EXPECT_LT(worst_feet, 1e-6);
}

// F5: references of any finite size (1e200, DBL_MAX) keep the IK solving and
// its QP within its usual work: every reference is saturated before the QP.
TEST(WholeBodyIk, HugeFiniteReferencesKeepTheQpSolvingWithinItsIterationCap) {
  const double huge[] = {1e200, -1e200, std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(), 1e12};
  for (const double x : huge) {
    Fixture f;
    TestIk::Result res;
    for (int field = 0; field < 6; ++field) {
      Refs r = f.refs;
      switch (field) {
        case 0: r.posture[gen::kJointNeckYaw] = x; break;
        case 1: r.posture_velocity[gen::kJointNeckYaw] = x; break;
        case 2: r.hand_position[1] = Eigen::Vector3d::Constant(x); break;
        case 3: r.hand_velocity[0] = Eigen::Vector3d::Constant(x); break;
        case 4: r.waist_z = x; r.waist_z_velocity = x; break;
        case 5: r.com_x = x; r.com_x_velocity = x; break;
      }
      int max_iterations = 0;
      for (int t = 0; t < 30; ++t) {
        const TestIk::JointVector q_before = f.ik->q();
        EXPECT_EQ(f.ik->step(r, res), prescient::ik::Status::kOk) << "value " << x << " field " << field << " tick " << t;
        max_iterations = std::max(max_iterations, res.qp_iterations);
        for (int j = 0; j < gen::kDofs; ++j) {
          ASSERT_LE(std::abs(f.ik->q()[j] - q_before[j]), gen::kJointTable[j].max_velocity * 0.01 + 1e-12);
          ASSERT_GE(f.ik->q()[j], gen::kJointTable[j].lower);
          ASSERT_LE(f.ik->q()[j], gen::kJointTable[j].upper);
        }
      }
      EXPECT_LE(max_iterations, f.ik->settings().qp_max_iterations) << "value " << x << " field " << field;
      EXPECT_LE(max_iterations, 60) << "value " << x << " field " << field;  // a well-scaled QP (typical: a few steps)
    }
  }
}

// Drives the right hand through the torso (to a point behind the chest) and
// the hands into each other; returns the minimum distance seen over all pairs.
double adversarialMinDistance(bool collision_rows, int* held_out) {
  Fixture f(collision_rows);
  TestIk::Result res;
  const auto k0 = f.now();
  const Eigen::Vector3d chest = k0.framePose(gen::kFrameChest).p;
  prescient::test::TestSelfCollision sc;
  EXPECT_EQ(sc.init(f.ik->settings().collision), prescient::collision::Status::kOk);
  prescient::test::TestSelfCollision::Rows rows;
  prescient::collision::Stats stats;
  // Pairs closer than d_s at home (the thighs, 6 mm) may not approach further.
  (void)sc.update(k0, rows, stats);
  std::vector<double> floor(gen::kCollisionPairs);
  for (int p = 0; p < gen::kCollisionPairs; ++p) {
    double d;
    Eigen::Vector3d a, b;
    sc.pairDistance(p, d, a, b);
    floor[p] = std::min(d, f.ik->settings().collision.safety_distance);
  }
  // The IK skips pairs with both capsules on the legs' closed chain; check the others.
  std::vector<bool> checked(gen::kCollisionPairs, true);
  {
    bool support[gen::kBodies] = {};
    for (int fr : {gen::kFrameLeftSole, gen::kFrameRightSole})
      for (int b = gen::kFrameTable[fr].body; b > 0; b = gen::kBodyTable[b].parent) support[b] = true;
    for (int p = 0; p < gen::kCollisionPairs; ++p)
      checked[p] = !(support[gen::kCapsuleTable[gen::kCollisionPairTable[p].a].body] && support[gen::kCapsuleTable[gen::kCollisionPairTable[p].b].body]);
  }
  double min_d = 1e9;
  int worst = -1;
  int held = 0;
  auto track = [&](int ticks) {
    for (int t = 0; t < ticks; ++t) {
      if (f.ik->step(f.refs, res) != prescient::ik::Status::kOk) ++held;
      const auto k = f.now();
      (void)sc.update(k, rows, stats);
      for (int p = 0; p < gen::kCollisionPairs; ++p) {
        double d;
        Eigen::Vector3d a, b;
        sc.pairDistance(p, d, a, b);
        if (checked[p] && d - floor[p] < min_d) {  // margin to the pair's own floor
          min_d = d - floor[p];
          worst = p;
        }
      }
    }
  };
  f.refs.hand_position[1] = chest + Eigen::Vector3d(0.10, -0.05, -0.02);  // behind the chest, towards the left
  track(300);
  f.refs.hand_position[0] = chest + Eigen::Vector3d(-0.12, 0.0, 0.0);       // both hands to one point in front
  f.refs.hand_position[1] = chest + Eigen::Vector3d(-0.12, 0.0, 0.0);
  track(300);
  if (held_out) *held_out = held;
  if (worst >= 0)
    std::printf("[ik]   closest checked pair (%s) %s - %s\n", collision_rows ? "with rows" : "without rows",
                gen::kCapsuleTable[gen::kCollisionPairTable[worst].a].link, gen::kCapsuleTable[gen::kCollisionPairTable[worst].b].link);
  return min_d;
}

TEST(WholeBodyIk, SelfCollisionRowsKeepPairsApart) {
  int held_on = 0, held_off = 0;
  const double ds = prescient::collision::Settings{}.safety_distance;
  const double with_rows = adversarialMinDistance(true, &held_on);
  const double without = adversarialMinDistance(false, &held_off);
  std::printf("[ik] adversarial targets: min over pairs of (d - min(d_s, d_home)) = %.4f m with collision rows (d_s = %.3f m, "
              "%d held ticks), %.4f m without\n",
              with_rows, ds, held_on, without);
  EXPECT_GE(with_rows, -1e-3);
  EXPECT_LT(without, -ds);  // without the rows the capsules interpenetrate
}

// Issue 12 (physics plant): with CoM y free the hand tasks swung the pelvis
// sideways (CoM y ~5 cm in 0.5 s, ZMP ~15 cm outside: the simulated robot
// rolled over a sole edge). Now CoM x and y are rate- and acceleration-limited
// equalities: on a fast sideways reach of both hands the cart-table ZMP of the
// integrated CoM (the oracle: central differences of a fresh Kinematics' CoM,
// p = c - (z_c/g) c'') stays inside the support polygon by the margin, and the
// hands still get there.
TEST(WholeBodyIk, ZmpStaysInsideThePolygonOnAFastSidewaysReach) {
  Fixture f;
  Eigen::Vector2d poly[8];
  const int m = f.ik->supportPolygon(poly, 8);
  const Eigen::Vector3d h0 = f.refs.hand_position[0], h1 = f.refs.hand_position[1];
  const Eigen::Vector3d step(0.05, -0.10, -0.05);  // both hands 10 cm sideways in 0.4 s, 5 cm forward and down
  const double com_y0 = f.refs.com_y;
  f.refs.com_y = com_y0 - 0.03;                    // and the CoM reference 3 cm sideways at once
  std::vector<Eigen::Vector3d> com;
  TestIk::Result res;
  const double dt = 0.01;
  double hand_err = 0;
  for (int t = 0; t < 300; ++t) {
    const double u = std::min(1.0, t * dt / 0.4), sm = u * u * u * (10 - 15 * u + 6 * u * u);
    f.refs.hand_position[0] = h0 + sm * step;
    f.refs.hand_position[1] = h1 + sm * step;
    ASSERT_EQ(f.ik->step(f.refs, res), prescient::ik::Status::kOk) << "tick " << t;
    const auto k = f.now();
    com.push_back(k.com());
    hand_err = std::max((k.framePose(gen::kFrameLeftHand).p - f.refs.hand_position[0]).norm(),
                        (k.framePose(gen::kFrameRightHand).p - f.refs.hand_position[1]).norm());
  }
  const double z = com.front().z() - f.now().framePose(gen::kFrameLeftSole).p.z();
  double min_inside = 1e9, max_vy = 0, max_a = 0;
  for (std::size_t k = 1; k + 1 < com.size(); ++k) {
    const Eigen::Vector2d acc = (com[k + 1] - 2 * com[k] + com[k - 1]).head<2>() / (dt * dt);
    const Eigen::Vector2d p = com[k].head<2>() - (z / 9.81) * acc;
    for (int e = 0; e < m; ++e) {
      const Eigen::Vector2d edge = poly[(e + 1) % m] - poly[e];
      const Eigen::Vector2d n = Eigen::Vector2d(edge.y(), -edge.x()).normalized();
      min_inside = std::min(min_inside, n.dot(poly[e]) - n.dot(p));
    }
    max_vy = std::max(max_vy, std::abs(com[k + 1].y() - com[k].y()) / dt);
    max_a = std::max(max_a, acc.norm());
  }
  std::printf("[ik] fast sideways reach: ZMP inside the polygon by min %.4f m; CoM y speed %.4f m/s, CoM acceleration %.3f m/s^2; "
              "CoM y %.4f m (ref %.4f); final hand error %.4f m\n",
              min_inside, max_vy, max_a, com.back().y(), f.refs.com_y, hand_err);
  const auto& s = f.ik->settings();
  // The rows bound the linearised CoM rate J_c nu; the integrated state's
  // finite differences add the second-order terms and the feet projection.
  EXPECT_LE(max_vy, s.max_com_speed * 1.05);
  EXPECT_LE(max_a, std::sqrt(2.0) * s.max_com_acceleration * 1.2);
  EXPECT_GE(min_inside, s.support_margin);  // ZMP offset <= (z/g) a ~ 2.5 cm; CoM >= ~6 cm inside laterally
  EXPECT_NEAR(com.back().y(), f.refs.com_y, 3e-3);  // the CoM band (min_load_share 0.3) stops it at 0.3 of the sole line, 2.6 mm short
  EXPECT_LT(hand_err, 0.02);
}

// Issue 12 (PutasideBox): a CoM reference over one sole is held between the
// soles, at min_load_share of the line from the right to the left sole centre
// (oracle: the soles' rectangles and FK, not the IK's own numbers).
TEST(WholeBodyIk, ComReferenceOverOneSoleIsHeldBetweenTheSoles) {
  Fixture f;
  const auto k0 = f.now();
  const auto& s = f.ik->settings();
  Eigen::Vector2d c[2];
  const int frames[2] = {gen::kFrameLeftSole, gen::kFrameRightSole};
  for (int i = 0; i < 2; ++i) {
    const auto& X = k0.framePose(frames[i]);
    c[i] = (X.p + X.R * Eigen::Vector3d(0.5 * (s.sole[i].x_min + s.sole[i].x_max), 0.5 * (s.sole[i].y_min + s.sole[i].y_max), 0)).head<2>();
  }
  const Eigen::Vector2d u = c[0] - c[1];
  for (double side : {+1.0, -1.0}) {
    Fixture g;
    g.refs.com_y = (side > 0 ? c[0] : c[1]).y();  // right over a sole centre
    TestIk::Result res;
    for (int t = 0; t < 400; ++t) ASSERT_EQ(g.ik->step(g.refs, res), prescient::ik::Status::kOk) << "tick " << t;
    const auto k = g.now();
    const double at = (k.com().head<2>() - c[1]).dot(u) / u.squaredNorm();
    std::printf("[ik] CoM reference over the %s sole: CoM at %.3f of the right-to-left sole line (bound %.2f)\n", side > 0 ? "left" : "right", at,
                s.min_load_share);
    EXPECT_NEAR(at, side > 0 ? 1.0 - s.min_load_share : s.min_load_share, 2e-3);
  }
}

// Issue 12 (PutasideBox, putaside_box_09 compensated): the CoM target was held at
// min_load_share of the sole line, but its approach braked at max_com_acceleration
// and the cart-table ZMP p = c - (z_c / g) cddot went to 0.03 of the line (3 % of
// the weight on the far foot, which then slid). Oracle: FK CoM of the integrated
// states, central differences over 20 ms, the soles' rectangles.
TEST(WholeBodyIk, ZmpKeepsEachFootsLoadShareWhenTheComReferenceJumpsOverASole) {
  auto worst = [](double zmp_share, double* com_share) {
    auto s = prescient::test::testSettings();
    s.min_zmp_share = zmp_share;
    auto ik = std::make_unique<TestIk>();
    EXPECT_EQ(ik->init(s, Pose{}, prescient::test::testHome()), prescient::ik::Status::kOk);
    const auto& k0 = ik->kinematics();
    Eigen::Vector2d c[2];
    const int frames[2] = {gen::kFrameLeftSole, gen::kFrameRightSole};
    for (int i = 0; i < 2; ++i) {
      const auto& X = k0.framePose(frames[i]);
      c[i] = (X.p + X.R * Eigen::Vector3d(0.5 * (s.sole[i].x_min + s.sole[i].x_max), 0.5 * (s.sole[i].y_min + s.sole[i].y_max), 0)).head<2>();
    }
    const double z_sole = k0.framePose(gen::kFrameLeftSole).p.z();
    const Eigen::Vector2d u = c[0] - c[1];
    Refs r;
    r.hand_position[0] = k0.framePose(gen::kFrameLeftHand).p;
    r.hand_position[1] = k0.framePose(gen::kFrameRightHand).p;
    r.com_x = k0.com().x();
    r.com_y = c[0].y();  // over the left sole centre
    r.waist_z = k0.framePose(gen::kFrameRoot).p.z();
    r.posture = prescient::test::testHome();
    std::vector<Eigen::Vector3d> com;
    TestIk::Result res;
    for (int t = 0; t < 300; ++t) {
      EXPECT_EQ(ik->step(r, res), prescient::ik::Status::kOk) << "tick " << t;
      com.push_back(ik->kinematics().com());
    }
    double share = 1;
    const double h = 2, dt = s.dt;
    for (std::size_t i = 2; i + 2 < com.size(); ++i) {
      const Eigen::Vector2d a = (com[i + 2] - 2 * com[i] + com[i - 2]).head<2>() / (h * h * dt * dt);
      const Eigen::Vector2d p = com[i].head<2>() - (com[i].z() - z_sole) / 9.81 * a;
      const double at = (p - c[1]).dot(u) / u.squaredNorm();
      share = std::min({share, at, 1 - at});
    }
    *com_share = 1 - (com.back().head<2>() - c[1]).dot(u) / u.squaredNorm();
    return share;
  };
  const double rho_z = prescient::test::testSettings().min_zmp_share;
  double com_with = 0, com_without = 0;
  const double with = worst(rho_z, &com_with), without = worst(0, &com_without);
  std::printf("[ik] CoM reference over the left sole: least ZMP load share %.3f with the ZMP band (bound %.2f), %.3f without; CoM ends at %.3f / %.3f\n",
              with, rho_z, without, com_with, com_without);
  EXPECT_GT(rho_z, 0);
  EXPECT_LT(without, rho_z - 0.02);  // the case the band is for
  EXPECT_GE(with, rho_z - 0.01);     // finite differences of the integrated state
  EXPECT_NEAR(com_with, prescient::test::testSettings().min_load_share, 5e-3);  // still reaches the CoM band's edge
}

// Issue 12 (PutasideBox, putaside_box_10 uncompensated): turning the upper body
// by yawing the pelvis on the fixed feet moved every leg joint; the lagging
// position-servoed legs pushed the loaded soles apart (2.9 mm of slip). The
// pelvis' yaw rate is bounded (the torso's yaw joint takes the fast part of the
// turn); a bound, not a cost: the hands still get there. Oracle: the root's
// yaw from FK of the integrated states, differenced per tick.
TEST(WholeBodyIk, PelvisYawRateIsBoundedInAFastTurnAndTheHandsStillArrive) {
  struct Run {
    double max_rate = 0, hand_err_turn = 0, hand_err_end = 0, torso_yaw = 0;
  };
  auto run = [](double bound) {
    auto s = prescient::test::testSettings();
    s.max_pelvis_yaw_rate = bound;
    auto ik = std::make_unique<TestIk>();
    EXPECT_EQ(ik->init(s, Pose{}, prescient::test::testHome()), prescient::ik::Status::kOk);
    const auto& k0 = ik->kinematics();
    const Eigen::Matrix3d R0 = k0.framePose(gen::kFrameRoot).R;
    const Eigen::Vector3d pivot = k0.framePose(gen::kFrameRoot).p;
    Refs r;
    const Eigen::Vector3d h0[2] = {k0.framePose(gen::kFrameLeftHand).p, k0.framePose(gen::kFrameRightHand).p};
    r.com_x = k0.com().x();
    r.com_y = k0.com().y();
    r.waist_z = pivot.z();
    r.posture = prescient::test::testHome();
    TestIk::Result res;
    Run out;
    double yaw_before = 0;
    for (int t = 0; t < 1000; ++t) {
      const double v = std::min(1.0, t / 100.0), sm = v * v * v * (10 - 15 * v + 6 * v * v);
      const Eigen::Matrix3d Rz = Eigen::AngleAxisd(0.3 * sm, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // the hands 0.3 rad about the root's vertical in 1 s
      for (int h = 0; h < 2; ++h) r.hand_position[h] = pivot + Rz * (h0[h] - pivot);
      EXPECT_EQ(ik->step(r, res), prescient::ik::Status::kOk) << "tick " << t;
      const auto& k = ik->kinematics();
      const Eigen::Matrix3d Rr = k.framePose(gen::kFrameRoot).R * R0.transpose();
      const double yaw = std::atan2(Rr(1, 0), Rr(0, 0));
      out.max_rate = std::max(out.max_rate, std::abs(yaw - yaw_before) / s.dt);
      yaw_before = yaw;
      double e = 0;
      for (int h = 0; h < 2; ++h) e = std::max(e, (k.framePose(h == 0 ? gen::kFrameLeftHand : gen::kFrameRightHand).p - r.hand_position[h]).norm());
      if (t < 100) out.hand_err_turn = std::max(out.hand_err_turn, e);
      out.torso_yaw = std::max(out.torso_yaw, std::abs(ik->q()[2]));  // joint 2: torso_yaw
      out.hand_err_end = e;
    }
    return out;
  };
  ASSERT_STREQ(prescient::test::TestRobot::joints()[2].name, "torso_yaw");
  const double bound = prescient::test::testSettings().max_pelvis_yaw_rate;
  const Run with = run(bound), without = run(0);
  std::printf("[ik] hands turned 0.3 rad about the vertical in 1 s: pelvis yaw rate max %.4f rad/s with the bound (%.2f), %.4f without; "
              "hand error during the turn %.4f / %.4f m, after 10 s %.2g / %.2g m; torso yaw max %.3f / %.3f rad\n",
              with.max_rate, bound, without.max_rate, with.hand_err_turn, without.hand_err_turn, with.hand_err_end, without.hand_err_end,
              with.torso_yaw, without.torso_yaw);
  EXPECT_GT(bound, 0);
  EXPECT_GT(without.max_rate, 2 * bound);  // the case the bound is for
  EXPECT_LE(with.max_rate, bound * 1.05);  // FK of the integrated state: the feet projection adds 2.9 % (Nancy), 3.4 % (Genova03)
  EXPECT_LT(with.hand_err_end, 1e-3);      // a bound slows the turn, it does not change where the hands converge
  EXPECT_GT(with.torso_yaw, 2 * without.torso_yaw);  // the torso takes the fast part of the turn
  EXPECT_LT(with.hand_err_turn, 0.03);  // the price: the hands lag more during the turn
}

// Issue 12 (PutasideBox): a deep squat with the hands straight down (the pelvis upright) puts the knees
// ahead of the CoM; the static gravity torque of every leg joint (recomputed
// here from FK: foot reaction at (c_x, y_sole), load share by the CoM's lateral
// position + 0.1) stays within support_torque_fraction (0.3 here) x its URDF effort plus
// the linearisation's slack, while the same squat without the rows exceeds it.
TEST(WholeBodyIk, DeepSquatKeepsTheStaticLegTorquesWithinTheirBound) {
  auto worst = [](bool rows, double* depth) {
    auto s = prescient::test::testSettings();
    constexpr double kFraction = 0.3;  // tighter than the default (0.6): the squat needs more, the rows must bind
    s.support_torque_fraction = rows ? kFraction : 0;
    auto ik = std::make_unique<TestIk>();
    EXPECT_EQ(ik->init(s, Pose{}, prescient::test::testHome()), prescient::ik::Status::kOk);
    Refs r;
    const auto& k0 = ik->kinematics();
    r.hand_position[0] = k0.framePose(gen::kFrameLeftHand).p;
    r.hand_position[1] = k0.framePose(gen::kFrameRightHand).p;
    r.com_x = k0.com().x();
    r.com_y = k0.com().y();
    const double z0 = k0.framePose(gen::kFrameRoot).p.z();
    r.posture = prescient::test::testHome();
    double ratio = 0;
    TestIk::Result res;
    for (int t = 0; t < 600; ++t) {
      const double u = std::min(1.0, t / 300.0), sm = u * u * u * (10 - 15 * u + 6 * u * u);
      r.waist_z = z0 - 0.30 * sm;  // 30 cm down in 3 s, the hands straight down with it, 6 cm back (x is back): the pelvis upright
      r.hand_position[0] = k0.framePose(gen::kFrameLeftHand).p + sm * Eigen::Vector3d(0.06, 0, -0.30);
      r.hand_position[1] = k0.framePose(gen::kFrameRightHand).p + sm * Eigen::Vector3d(0.06, 0, -0.30);

      EXPECT_EQ(ik->step(r, res), prescient::ik::Status::kOk) << "tick " << t;
      const auto& k = ik->kinematics();
      const double yl = k.framePose(gen::kFrameLeftSole).p.y(), yr = k.framePose(gen::kFrameRightSole).p.y();
      const double left = std::clamp((k.com().y() - yr) / (yl - yr), 0.0, 1.0);
      for (int j = 0; j < gen::kDofs; ++j) {
        const int b = gen::kJointTable[j].body;
        int foot = -1;
        for (int f = 0; f < 2; ++f)
          for (int x = gen::kFrameTable[f == 0 ? gen::kFrameLeftSole : gen::kFrameRightSole].body; x > 0; x = gen::kBodyTable[x].parent)
            if (x == b) foot = f;
        if (foot < 0) continue;
        const double share = std::min(1.0, (foot == 0 ? left : 1 - left) + 0.1);
        const Eigen::Vector3d& a = k.jointAxis(b);
        const Eigen::Vector3d& o = k.bodyPose(b).p;
        const double dy = k.framePose(foot == 0 ? gen::kFrameLeftSole : gen::kFrameRightSole).p.y() - o.y(), dx = k.com().x() - o.x();
        const double tau = share * k.totalMass() * 9.81 * (a.x() * dy - a.y() * dx);
        ratio = std::max(ratio, std::abs(tau) / kFraction / gen::kJointTable[j].max_effort);
      }
    }
    *depth = z0 - ik->kinematics().framePose(gen::kFrameRoot).p.z();
    return ratio;
  };
  double depth_rows = 0, depth_free = 0;
  const double with = worst(true, &depth_rows), without = worst(false, &depth_free);
  std::printf("[ik] 30 cm squat, hands down and back: worst static leg torque / bound %.3f with the rows (root down %.3f m), %.3f without (%.3f m)\n", with,
              depth_rows, without, depth_free);
  EXPECT_GT(without, 1.0);  // the case the rows are for
  EXPECT_LE(with, 1.02);
}

TEST(WholeBodyIk, InfeasibleQpHoldsPostureAndReportsIt) {
  Fixture f;
  TestIk::Result res;
  ASSERT_EQ(f.ik->step(f.refs, res), prescient::ik::Status::kOk);
  const auto q_before = f.ik->q();
  // A support margin of 30 cm: no CoM position can satisfy the polygon rows.
  f.ik->mutableSettings().support_margin = 0.3;
  EXPECT_EQ(f.ik->step(f.refs, res), prescient::ik::Status::kHeld);
  EXPECT_NE(res.qp_status, prescient::qp::Status::kOptimal);
  EXPECT_EQ(f.ik->q(), q_before);
  EXPECT_TRUE(f.ik->velocity().isZero());
  // NaN reference: held too, never integrated.
  f.ik->mutableSettings().support_margin = 0.01;
  f.refs.hand_position[0].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(f.ik->step(f.refs, res), prescient::ik::Status::kInvalidReference);
  EXPECT_EQ(f.ik->q(), q_before);
}

TEST(WholeBodyIk, ZeroAllocationsPerTick) {
  Fixture f;
  TestIk::Result res;
  std::size_t allocations = 0;
  int ok = 0;
  {
    prescient::test::CountingScope scope;
    Eigen::internal::set_is_malloc_allowed(false);
    for (int t = 0; t < 500; ++t) {
      f.refs.hand_position[1].z() += 0.0002;
      if (f.ik->step(f.refs, res) == prescient::ik::Status::kOk) ++ok;
    }
    Eigen::internal::set_is_malloc_allowed(true);
    allocations = scope.allocations();
  }
  std::printf("[ik] 500 ticks: %zu heap allocations\n", allocations);
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(ok, 500);
}

}  // namespace
