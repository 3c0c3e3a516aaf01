// The whole IK tick (FK + Jacobians + FCL distances + QP) on a replayed
// reaching motion (right hand out and back, minimum-jerk, 4 s, repeated),
// timed per tick: median, p99, max, and the per-stage medians.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <cmath>
#include <vector>

#include "prescient/ik/icub_nancy01.hpp"

namespace {

using prescient::ik::NancyIk;
namespace gen = prescient::generated::icub_nancy01;

void BM_IkTickReaching(benchmark::State& state) {
  auto ik = std::make_unique<NancyIk>();
  if (ik->init(prescient::ik::icubSettings(), prescient::kinematics::Pose{}, prescient::ik::homePosture()) != prescient::ik::Status::kOk) {
    state.SkipWithError("init failed");
    return;
  }
  NancyIk::ReferencesT refs;
  const auto& k = ik->kinematics();
  refs.hand_position[0] = k.framePose(gen::kFrameLeftHand).p;
  const Eigen::Vector3d r0 = k.framePose(gen::kFrameRightHand).p, goal = r0 + Eigen::Vector3d(-0.10, -0.08, 0.12);
  refs.com_x = k.com().x();
  refs.waist_z = k.framePose(gen::kFrameRoot).p.z();
  refs.posture = prescient::ik::homePosture();
  std::vector<double> total, qp, coll, kin, integ, cpu;
  std::vector<int> iters;
  long tick = 0;
  NancyIk::Result res;
  for (auto _ : state) {
    const double t = (tick % 400) * 0.01, T = 2.0;
    const double u = t < T ? t / T : 2.0 - t / T;  // out and back
    const double s = u * u * u * (10 - 15 * u + 6 * u * u), sd = 30 * u * u * (1 - u) * (1 - u) / T * (t < T ? 1 : -1);
    refs.hand_position[1] = r0 + s * (goal - r0);
    refs.hand_velocity[1] = sd * (goal - r0);
    // Thread CPU time too: excludes the time this thread was preempted, so its
    // maximum reflects the tick's work rather than the shared machine.
    timespec c0, c1;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
    benchmark::DoNotOptimize(ik->step(refs, res));
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
    cpu.push_back((c1.tv_sec - c0.tv_sec) * 1e6 + (c1.tv_nsec - c0.tv_nsec) * 1e-3);
    total.push_back(res.timing.total_us);
    qp.push_back(res.timing.qp_us);
    coll.push_back(res.timing.collision_us);
    kin.push_back(res.timing.tasks_us);
    integ.push_back(res.timing.integrate_us);
    iters.push_back(res.qp_iterations);
    ++tick;
  }
  auto pct = [](std::vector<double> v, double p) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1)))];
  };
  state.counters["median_us"] = pct(total, 0.5);
  state.counters["p99_us"] = pct(total, 0.99);
  state.counters["max_us"] = pct(total, 1.0);
  state.counters["cpu_median_us"] = pct(cpu, 0.5);
  state.counters["cpu_p99_us"] = pct(cpu, 0.99);
  state.counters["cpu_max_us"] = pct(cpu, 1.0);
  state.counters["max_tick"] = static_cast<double>(std::max_element(total.begin(), total.end()) - total.begin());
  // Steady state: the maximum after the first 10 ticks (first-touch page faults
  // of the workspaces happen in the first tick).
  if (total.size() > 10) state.counters["max_after_10_us"] = *std::max_element(total.begin() + 10, total.end());
  state.counters["qp_median_us"] = pct(qp, 0.5);
  state.counters["collision_median_us"] = pct(coll, 0.5);
  state.counters["tasks_median_us"] = pct(kin, 0.5);
  state.counters["integrate_median_us"] = pct(integ, 0.5);
  std::vector<double> it(iters.begin(), iters.end());
  state.counters["qp_iters_median"] = pct(it, 0.5);
  state.counters["qp_iters_max"] = pct(it, 1.0);
}
BENCHMARK(BM_IkTickReaching)->Iterations(4000);

}  // namespace

BENCHMARK_MAIN();
