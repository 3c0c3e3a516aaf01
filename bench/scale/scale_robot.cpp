// The scale sweep's robot axis (issue 15, "Scale"), one translation unit per
// robot (bench/scale/CMakeLists.txt compiles it once per
// PRESCIENT_SCALE_EXTRA): iCubNancy01 (0: 32 joints, 38 IK variables) or its
// split-link variant with that many more joints (scale_synthetic_robot +
// prescient-codegen robot, generated into the build tree). Per robot:
//   IK tick      WholeBodyIk::step() on a reaching motion (the right hand out
//                and back, minimum-jerk, 2 s each way, as bench_ik's), per
//                tick the min over kRepetitions replays from init(); stages
//                from Result::timing (tasks, collision, qp, integrate)
//   controller   the whole Controller tick on the Multiple Tasks tables over
//                the compensated replay of bottle_table_00 (needs the build's
//                datasets; skipped without them); stages from Output::times
// Under valgrind one replay (IK: the first 200 ticks, the hand going out),
// each step() / tick() between a zero and a dump named "scale ik|tick
// <variables> <pairs> 0 <i>"; callgrind-scale.sh runs the IK ticks apart
// (--ik-only) to split them at the IK's stage clock reads.
// With PRESCIENT_SCALE_EXTRA 0 also the self-collision stage on pair tables
// of iCubNancy01 (its 256 checked pairs, random subsets of all 378, all 378).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>

#include "prescient/collision/self_collision.hpp"
#include "prescient/controller/controller.hpp"
#include "prescient/ik/whole_body_ik.hpp"
#include "prescient/multiple_tasks/promp_tables.hpp"
#include "scale/scale_common.hpp"

#if PRESCIENT_SCALE_EXTRA == 0
#include "prescient/icub_nancy01/robot.hpp"
namespace scale_gen = prescient::generated::icub_nancy01;
#define PRESCIENT_SCALE_FN scaleRobot0
#define PRESCIENT_SCALE_LABEL "iCubNancy01"
#else
// PRESCIENT_SCALE_HEADER "prescient/icub_splitN/robot.hpp", PRESCIENT_SCALE_NS icub_splitN (CMake).
#include PRESCIENT_SCALE_HEADER
namespace scale_gen = prescient::generated::PRESCIENT_SCALE_NS;
#define PRESCIENT_SCALE_CAT2(a, b) a##b
#define PRESCIENT_SCALE_CAT(a, b) PRESCIENT_SCALE_CAT2(a, b)
#define PRESCIENT_SCALE_FN PRESCIENT_SCALE_CAT(scaleRobot, PRESCIENT_SCALE_EXTRA)
#define PRESCIENT_SCALE_STR2(x) #x
#define PRESCIENT_SCALE_STR(x) PRESCIENT_SCALE_STR2(x)
#define PRESCIENT_SCALE_LABEL "Nancy01 +" PRESCIENT_SCALE_STR(PRESCIENT_SCALE_EXTRA) " split"
#endif

#if defined(PRESCIENT_DATASETS_DIR)
#include "common/demo_csv.hpp"
#include "controller/replay_ticks.hpp"
#endif

namespace prescient::scale {
namespace {

using Robot = scale_gen::Robot;
constexpr int kRows = 16;  // the IK's collision row capacity (collision::kNancyMaxCollisionRows)
using Ik = ik::WholeBodyIk<Robot, kRows>;
constexpr int kIkTicks = 800;  // two periods of the reaching motion

struct Reaching {
  typename Ik::ReferencesT refs;
  Eigen::Vector3d r0, goal;
  bool reset(Ik& ik) {
    if (ik.init(ik::robotSettings<Robot>(), kinematics::Pose{}, ik::homePostureOf<Robot>()) != ik::Status::kOk) return false;
    const auto& k = ik.kinematics();
    refs = typename Ik::ReferencesT{};
    refs.hand_position[0] = k.framePose(Robot::kFrameLeftHand).p;
    r0 = k.framePose(Robot::kFrameRightHand).p;
    goal = r0 + Eigen::Vector3d(-0.10, -0.08, 0.12);
    refs.com_x = k.com().x();
    refs.waist_z = k.framePose(Robot::kFrameRoot).p.z();
    refs.posture = ik::homePostureOf<Robot>();
    return true;
  }
  const typename Ik::ReferencesT& at(long tick) {
    const double t = double(tick % 400) * 0.01, T = 2.0;
    const double u = t < T ? t / T : 2.0 - t / T;
    const double s = u * u * u * (10 - 15 * u + 6 * u * u), sd = 30 * u * u * (1 - u) * (1 - u) / T * (t < T ? 1 : -1);
    refs.hand_position[1] = r0 + s * (goal - r0);
    refs.hand_velocity[1] = sd * (goal - r0);
    return refs;
  }
};

void runIk(RobotRow& row) {
  auto ik = std::make_unique<Ik>();
  Reaching motion;
  const int ticks = grind() ? 200 : kIkTicks, reps = grind() ? 1 : kRepetitions;
  std::vector<double> total(ticks, 1e300), tasks(ticks, 1e300), coll(ticks, 1e300), qp(ticks, 1e300), integ(ticks, 1e300), iters(ticks);
  typename Ik::Result res;
  char name[80];
  for (int r = 0; r < reps; ++r) {
    if (!motion.reset(*ik)) {
      std::printf("error: %s: IK init failed\n", row.label);
      return;
    }
    for (int i = 0; i < ticks; ++i) {
      const auto& refs = motion.at(i);
      std::snprintf(name, sizeof name, "scale ik %d %d 0 %d", row.variables, row.pairs, i);
      CALLGRIND_ZERO_STATS;
      const ik::Status st = ik->step(refs, res);
      CALLGRIND_DUMP_STATS_AT(name);
      if (r == 0 && st != ik::Status::kOk) ++row.ik_held;
      total[i] = std::min(total[i], res.timing.total_us);
      tasks[i] = std::min(tasks[i], res.timing.tasks_us);
      coll[i] = std::min(coll[i], res.timing.collision_us);
      qp[i] = std::min(qp[i], res.timing.qp_us);
      integ[i] = std::min(integ[i], res.timing.integrate_us);
      iters[i] = res.qp_iterations;
    }
  }
  row.ik_total = stat(total);
  row.ik_tasks = stat(tasks);
  row.ik_collision = stat(coll);
  row.ik_qp = stat(qp);
  row.ik_integrate = stat(integ);
  const Stat it = stat(iters);
  row.qp_iterations_median = it.median;
  row.qp_iterations_max = it.max;
}

// Self-collision on random postures near home: mean close pairs per update.
template <class R>
CollisionRow runCollision(const char* label, const char* key) {
  using Kin = kinematics::Kinematics<R>;
  using SC = collision::SelfCollision<R, kRows>;
  auto kin = std::make_unique<Kin>();
  auto sc = std::make_unique<SC>();
  auto rows = std::make_unique<typename SC::Rows>();
  CollisionRow out;
  out.label = label;
  out.pairs = R::kCollisionPairs;
  if (sc->init({}) != collision::Status::kOk) std::printf("error: collision init\n");
  std::mt19937_64 rng(21);
  const auto* joints = R::joints();
  std::vector<double> us;
  char name[80];
  for (int p = 0; p < (grind() ? 50 : 500); ++p) {
    typename Kin::JointVector q;
    for (int j = 0; j < R::kDofs; ++j)  // near home: 30 % of each joint's range around its middle
      q[j] = 0.5 * (joints[j].lower + joints[j].upper) +
             0.15 * (joints[j].upper - joints[j].lower) * std::uniform_real_distribution<double>(-1, 1)(rng);
    if (kin->update(kinematics::Pose{}, q) != kinematics::Status::kOk) continue;
    collision::Stats st;
    double best = 1e300;
    for (int r = 0; r < (grind() ? 1 : kRepetitions); ++r) {
      std::snprintf(name, sizeof name, "scale %s-%d %d %d 0 %d", key, R::kCollisionPairs, R::kDofs + 6, R::kCollisionPairs, p);
      CALLGRIND_ZERO_STATS;
      const double t0 = nowUs();
      (void)sc->update(*kin, *rows, st);
      best = std::min(best, nowUs() - t0);
      CALLGRIND_DUMP_STATS_AT(name);
    }
    us.push_back(best);
    out.queried += st.queried;
    out.close += st.close;
    out.penetrating += st.penetrating;
  }
  const double n = std::max<double>(1, us.size());
  out.queried /= n;
  out.close /= n;
  out.penetrating /= n;
  out.us = stat(us);
  // The covariate of the instruction fit (callgrind-scale.sh): close pairs per update.
  std::printf("covariate %s-%d %d %d 0 close %.3f\n", key, R::kCollisionPairs, R::kDofs + 6, R::kCollisionPairs, out.close);
  return out;
}

#if defined(PRESCIENT_DATASETS_DIR)
void runController(RobotRow& row) {
  using Ctl = controller::Controller<generated::multiple_tasks::Sizes, Robot, kRows>;
  const std::string path = std::string(PRESCIENT_DATASETS_DIR) + "/multiple_tasks/test/bottle_table_00.csv";
  if (!std::filesystem::exists(path)) return;
  const test::ReplayTicks replay(hil::readDemo(path));
  auto ctl = std::make_unique<Ctl>();
  auto out = std::make_unique<typename Ctl::Output>();
  const int n = replay.ticks(), reps = grind() ? 1 : kRepetitions;
  std::vector<double> total(n, 1e300), promp(n, 1e300), ikt(n, 1e300);
  char name[80];
  for (int r = 0; r < reps; ++r) {
    int notOk = 0;
    const bool ok = replay.run(
        *ctl, *out,
        [&](int j) {
          std::snprintf(name, sizeof name, "scale tick %d %d 0 %d", row.variables, row.pairs, j);
          CALLGRIND_ZERO_STATS;
        },
        [&](int j, const typename Ctl::Output& o) {
          CALLGRIND_DUMP_STATS_AT(name);
          total[j] = std::min(total[j], o.times.total_us);
          promp[j] = std::min(promp[j], o.times.promp_us);
          ikt[j] = std::min(ikt[j], o.times.ik_us);
          if (o.ik_status != ik::Status::kOk) ++notOk;
        });
    if (!ok) {
      std::printf("error: %s: controller init or tick failed\n", row.label);
      return;
    }
    row.tick_ik_not_ok = notOk;
  }
  row.controller = true;
  row.ticks = n;
  row.tick_total = stat(total);
  row.tick_promp = stat(promp);
  row.tick_ik = stat(ikt);
}
#endif

#if PRESCIENT_SCALE_EXTRA == 0
// A seeded random subset of all capsule pairs of iCubNancy01 (all of them for kCount = 378).
constexpr int kCapsules = Robot::kCapsules, kAllPairs = kCapsules * (kCapsules - 1) / 2;
template <int kCount>
const model::CollisionPair* pairSubset() {
  static model::CollisionPair p[kCount];
  static bool made = false;
  if (!made) {
    std::vector<model::CollisionPair> all;
    for (int a = 0; a < kCapsules; ++a)
      for (int b = a + 1; b < kCapsules; ++b) all.push_back({std::int16_t(a), std::int16_t(b)});
    std::mt19937 rng(7);
    std::shuffle(all.begin(), all.end(), rng);
    std::sort(all.begin(), all.begin() + kCount, [](auto x, auto y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
    std::copy(all.begin(), all.begin() + kCount, p);
    made = true;
  }
  return p;
}
template <int kCount>
struct SubsetRobot : Robot {
  static constexpr int kCollisionPairs = kCount;
  static const model::CollisionPair* collisionPairs() { return pairSubset<kCount>(); }
};
#endif

}  // namespace

RobotRow PRESCIENT_SCALE_FN() {
  RobotRow row;
  row.label = PRESCIENT_SCALE_LABEL;
  row.dofs = Robot::kDofs;
  row.variables = Robot::kDofs + 6;
  row.capsules = Robot::kCapsules;
  row.pairs = Robot::kCollisionPairs;
  // Under valgrind the IK ticks run alone (--ik-only: split at their clock reads), the rest without them.
  if (!g_ik_only) row.close_pairs = runCollision<Robot>(row.label, "collision.robot").close;
  if (!grind() || g_ik_only) runIk(row);
#if defined(PRESCIENT_DATASETS_DIR)
  if (!g_ik_only) runController(row);
#endif
  return row;
}

#if PRESCIENT_SCALE_EXTRA == 0
std::vector<CollisionRow> collisionRows() {
  return {runCollision<Robot>("iCub checked pairs", "collision"), runCollision<SubsetRobot<48>>("random subset of all", "collision"),
          runCollision<SubsetRobot<96>>("random subset of all", "collision"), runCollision<SubsetRobot<192>>("random subset of all", "collision"),
          runCollision<SubsetRobot<288>>("random subset of all", "collision"), runCollision<SubsetRobot<kAllPairs>>("all capsule pairs", "collision")};
}
#endif

}  // namespace prescient::scale
