#pragma once
// Shared by the scale sweep's translation units (bench_scale.cpp: the ProMP
// stage, the fits and main(); scale_robot.cpp: one per robot, the IK, the
// controller tick and the self-collision stage).
#include <algorithm>
#include <chrono>
#include <vector>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define RUNNING_ON_VALGRIND 0
#define CALLGRIND_ZERO_STATS
#define CALLGRIND_DUMP_STATS_AT(x) (void)(x)
#endif

namespace prescient::scale {

inline constexpr int kRepetitions = 5;

/// Under valgrind the sweep takes no time stamps of its own: callgrind-scale.sh
/// dumps before every steady_clock::now() to split the IK and controller ticks
/// at their stage clock reads, so only the runtime's own reads may call it.
inline bool grind() { return RUNNING_ON_VALGRIND; }
inline double nowUs() {
  if (grind()) return 0;
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// bench_scale --ik-only (callgrind-scale.sh's second run, with a dump at
/// every clock read): only the robots' IK ticks.
inline bool g_ik_only = false;

struct Stat {
  double median = 0, max = 0;
};
inline Stat stat(std::vector<double> v) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  return {v[(v.size() - 1) / 2], v.back()};
}

/// One ProMP config: per-observation us of each stage, S18 residuals at the costliest observation.
struct Row {
  int K, N, M;
  Stat recognise, predict, query;
  double residualsPeak;  // S18 residuals in the costliest observation
};
/// The ProMP configs of one K (scale_promp.cpp, one translation unit per K:
/// with all 24 engines and the collision stage in one unit, the all-pairs
/// collision instantiation compiled to 7x the instructions for the same work).
std::vector<Row> prompRows5();
std::vector<Row> prompRows9();
std::vector<Row> prompRows20();
std::vector<Row> prompRows50();

/// One robot of the IK-variable axis.
struct RobotRow {
  const char* label = "";
  int dofs = 0, variables = 0, capsules = 0, pairs = 0;
  Stat ik_total, ik_tasks, ik_collision, ik_qp, ik_integrate;  // IK tick on the reaching motion [us]
  double qp_iterations_median = 0, qp_iterations_max = 0;
  int ik_held = 0;
  double close_pairs = 0;                      // mean close pairs per IK tick
  bool controller = false;                     // the controller tick ran (datasets present)
  Stat tick_total, tick_promp, tick_ik;        // controller tick on a replayed motion [us]
  int tick_ik_not_ok = 0, ticks = 0;
};

/// The robots: iCubNancy01 (32 joints) and its split-link variants (+6, +12, +24 joints).
RobotRow scaleRobot0();
RobotRow scaleRobot6();
RobotRow scaleRobot12();
RobotRow scaleRobot24();

/// Self-collision per posture on a pair table (label, pairs, mean FCL queries
/// and close pairs per update, median / max us).
struct CollisionRow {
  const char* label = "";
  int pairs = 0;
  double queried = 0, close = 0, penetrating = 0;
  Stat us;
};
/// iCubNancy01: its 256 checked pairs, seeded random subsets of all 378
/// capsule pairs and all 378.
std::vector<CollisionRow> collisionRows();

}  // namespace prescient::scale
