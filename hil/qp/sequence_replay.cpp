#include "sequence_replay.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "prescient/qp/active_set_qp.hpp"
#include "qp_sequence.hpp"
#include "qps_reader.hpp"
#include "support/alloc_counter.hpp"

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define PRESCIENT_TOGGLE_COLLECT() CALLGRIND_TOGGLE_COLLECT
#else
#define PRESCIENT_TOGGLE_COLLECT() ((void)0)
#endif

namespace prescient::qp::host {
namespace {

struct Stats {
  std::vector<double> us;
  std::vector<int> iterations;
  std::size_t allocations = 0;
  std::uint64_t not_optimal = 0, relaxed = 0;
  double stationarity = 0, primal = 0, dual_sign = 0, complementarity = 0;
  std::uint64_t worst_qp = 0;
  double active_bounds = 0, active_general = 0;  // summed over the solves
};

template <class M>
void copyInto(const SequenceQp& q, typename M::Problem& p) {
  p.H = q.H;
  p.g = q.g;
  p.Aeq = q.Aeq;
  p.beq = q.beq;
  p.lb = q.lb;
  p.ub = q.ub;
  p.A = q.A;
  p.lA = q.lA;
  p.uA = q.uA;
}

// KKT residuals of (x, y, z) for
//   H x + g + Aeq^T y + z_b + A^T z_g = 0,  z >= 0 at an upper side, <= 0 at a lower one.
template <class Qp>
void kkt(const typename Qp::Problem& p, const typename Qp::Solution& s, double inf, Stats& st, std::uint64_t index) {
  Eigen::VectorXd r = p.H.template selfadjointView<Eigen::Lower>() * s.x + p.g + p.Aeq.transpose() * s.y_eq + s.z_bound +
                      p.A.transpose() * s.z_general;
  const double scale = 1.0 + p.g.template lpNorm<Eigen::Infinity>();
  const double stat = r.template lpNorm<Eigen::Infinity>() / scale;
  if (stat > st.stationarity) {
    st.stationarity = stat;
    st.worst_qp = index;
  }
  st.primal = std::max(st.primal, s.primal_residual);
  auto side = [&](double z, double val, double lo, double hi) {
    // z > 0 pushes towards the upper side: it must be active there (and vice versa).
    double sign = 0, comp = 0;
    if (z > 0) {
      comp = hi < inf ? std::fabs(z * (hi - val)) : std::fabs(z);
      if (!(hi < inf)) sign = z;
    } else if (z < 0) {
      comp = lo > -inf ? std::fabs(z * (val - lo)) : std::fabs(z);
      if (!(lo > -inf)) sign = -z;
    }
    st.dual_sign = std::max(st.dual_sign, sign);
    st.complementarity = std::max(st.complementarity, comp);
  };
  for (int i = 0; i < s.x.size(); ++i) side(s.z_bound(i), s.x(i), p.lb(i), p.ub(i));
  const Eigen::VectorXd ax = p.A * s.x;
  for (int i = 0; i < ax.size(); ++i) side(s.z_general(i), ax(i), p.lA(i), p.uA(i));
}

template <class Qp>
void run(const std::string& path, const SequenceOptions& o, Stats& st) {
  auto solver = std::make_unique<Qp>();
  auto p = std::make_unique<typename Qp::Problem>();
  auto s = std::make_unique<typename Qp::Solution>();
  SequenceQp q;
  for (int pass = 0; pass < o.repeat; ++pass) {
    SequenceReader reader(path);
    const SequenceHeader& h = reader.header();
    if constexpr (Qp::kDynamic) {
      solver->init(static_cast<int>(h.n), static_cast<int>(h.neq), static_cast<int>(h.nineq));
      p->resize(static_cast<int>(h.n), static_cast<int>(h.neq), static_cast<int>(h.nineq));
      s->resize(static_cast<int>(h.n), static_cast<int>(h.neq), static_cast<int>(h.nineq));
    }
    solver->settings().warm_start = !o.cold;
    if (o.max_iterations >= 0) solver->settings().max_iterations = o.max_iterations;
    else if (h.max_iterations > 0) solver->settings().max_iterations = static_cast<int>(h.max_iterations);
    solver->resetWarmStart();
    std::uint32_t motion = ~std::uint32_t{0};
    for (std::uint64_t k = 0; k < o.count && reader.next(q); ++k) {
      if (q.motion != motion) solver->resetWarmStart();  // the IK is initialised per motion
      motion = q.motion;
      copyInto<Qp>(q, *p);
      prescient::test::CountingScope count;
      PRESCIENT_TOGGLE_COLLECT();
      const auto t0 = std::chrono::steady_clock::now();
      const Status status = solver->solve(*p, *s);
      const auto t1 = std::chrono::steady_clock::now();
      PRESCIENT_TOGGLE_COLLECT();
      st.allocations += count.allocations();
      st.us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      st.iterations.push_back(s->iterations);
      if (status != Status::kOptimal) {
        ++st.not_optimal;
        solver->resetWarmStart();  // as the IK does when it holds
      }
      if (s->tolerance_relaxations > 0) ++st.relaxed;
      for (int a = 0; a < s->active_count; ++a) {
        const int c = s->active_set(a);
        if (c >= p->g.size() + p->beq.size()) st.active_general += 1;
        else if (c >= p->beq.size()) st.active_bounds += 1;
      }
      if (pass == 0 && status == Status::kOptimal) kkt<Qp>(*p, *s, solver->settings().infinity, st, k);
    }
  }
}

template <class T>
T quantile(std::vector<T> v, double q) {
  if (v.empty()) return T{};
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - (q > 0 ? 1 : 0));
  return v[i];
}

}  // namespace

int replaySequence(const std::string& path, const SequenceOptions& o) {
  SequenceHeader h;
  {
    SequenceReader reader(path);
    h = reader.header();
  }
  Stats st;
  // The IK's shape runs on the fixed-size instantiation the robot runs; others on Dynamic.
  const bool ik_shape = h.n == 38 && h.neq == 13 && h.nineq == 24;
  if (ik_shape) run<ActiveSetQp<38, 13, 24>>(path, o, st);
  else run<ActiveSetQp<Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>>(path, o, st);
  const std::size_t solves = st.us.size();
  std::printf("%s: %zu solves (%llu QPs x %d passes, %s, %s sizes n %u neq %u nineq %u)\n", path.c_str(), solves,
              static_cast<unsigned long long>(std::min<std::uint64_t>(h.count, o.count)), o.repeat, o.cold ? "cold" : "warm",
              ik_shape ? "fixed" : "dynamic", h.n, h.neq, h.nineq);
  if (solves == 0) return 0;
  std::printf("time [us]: median %.2f  p99 %.2f  max %.2f  mean %.2f\n", quantile(st.us, 0.5), quantile(st.us, 0.99),
              quantile(st.us, 1.0), [&] {
                double a = 0;
                for (double x : st.us) a += x;
                return a / static_cast<double>(solves);
              }());
  double mean_it = 0;
  for (int x : st.iterations) mean_it += x;
  std::printf("iterations: median %d  p99 %d  p99.9 %d  max %d  mean %.2f\n", quantile(st.iterations, 0.5), quantile(st.iterations, 0.99),
              quantile(st.iterations, 0.999), quantile(st.iterations, 1.0), mean_it / static_cast<double>(solves));
  std::printf("active at the solution (mean): bounds %.2f  general rows %.2f (plus the equalities)\n", st.active_bounds / static_cast<double>(solves),
              st.active_general / static_cast<double>(solves));
  std::printf("allocations in solve(): %zu  not optimal: %llu  tolerance relaxed: %llu\n", st.allocations,
              static_cast<unsigned long long>(st.not_optimal), static_cast<unsigned long long>(st.relaxed));
  std::printf("KKT (max over the optimal solves of the first pass): stationarity %.2e (QP %llu; |Hx+g+A^T y|_inf / (1+|g|_inf))  "
              "primal %.2e  dual sign %.2e  complementarity %.2e\n",
              st.stationarity, static_cast<unsigned long long>(st.worst_qp), st.primal, st.dual_sign, st.complementarity);
  return st.not_optimal == 0 ? 0 : 3;
}

}  // namespace prescient::qp::host
