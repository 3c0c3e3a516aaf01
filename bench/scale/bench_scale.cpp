// How the tick's cost grows with the problem (issue 15, "Scale"): the ProMP
// stage over primitives K in {5, 9, 20, 50}, basis functions m in {15, 25, 40}
// and channels N in {20, 40} (synthetic primitive sets, compile-time sizes,
// A = 10 alphas, O = 200 stored observations, H = 100 horizon samples, the
// controller's engine settings); the self-collision stage over pair tables of
// iCubNancy01 (its 256 checked pairs, random subsets of all 378, all 378;
// scale_robot.cpp); the IK and controller tick over IK variables (iCubNancy01's
// 38 and split-link variants with 44, 50 and 62: synthetic_robot.cpp).
// Not a ctest test (slow to build and run): `cmake --build build --target
// bench_scale`, then
//   ./build/bench/scale/bench_scale            us per stage, fitted exponents
//   toolchain/callgrind-scale.sh               the same cases in instructions
//   bench_scale --fit ROWS                     (the script's) exponents of instruction counts
//   bench_scale --ik-only                      (the script's) only the robots' IK ticks
// ProMP stages per observation (50 Hz, one motion per config, replayed
// kRepetitions times from a fresh init(); per observation the minimum over the
// repetitions, then the median / max over the motion's observations):
//   recognise  observe() while (task, alpha) may still change, or in which
//              they start to (the onset observation): S17 + S18 sums
//   predict    observe() once the task is final: S19-S23 conditioning (+ catch-up)
//   query      query() when not idle: the command and the H-sample horizon (S24-S26)
// Under valgrind one repetition, each call between CALLGRIND_ZERO_STATS and a
// dump named "scale <stage> <K> <N> <m> <i>" (callgrind-scale.sh groups them).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "prescient/multiple_tasks/promp_tables.hpp"
#include "scale/scale_common.hpp"

namespace {

using namespace prescient;
using scale::grind;
using scale::kRepetitions;
using scale::nowUs;
using scale::Stat;
using scale::stat;
using scale::Row;
constexpr double kDt = 0.02;


// log(cost) = c + sum_j e_j log(x_j), least squares; returns (c, e_1..) and the rms log residual.
struct Fit {
  Eigen::VectorXd b;
  double rms = 0;
  bool ok = false;
  double at(const std::vector<double>& x) const {
    double l = b(0);
    for (std::size_t j = 0; j < x.size(); ++j) l += b(Eigen::Index(j + 1)) * std::log(x[j]);
    return std::exp(l);
  }
};
Fit fitLog(const std::vector<std::vector<double>>& x, const std::vector<double>& y) {
  Fit f;
  if (x.empty() || x.size() < x[0].size() + 1) return f;
  const Eigen::Index n = Eigen::Index(x.size()), p = Eigen::Index(x[0].size()) + 1;
  Eigen::MatrixXd X(n, p);
  Eigen::VectorXd Y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    X(i, 0) = 1;
    for (Eigen::Index j = 1; j < p; ++j) X(i, j) = std::log(x[std::size_t(i)][std::size_t(j - 1)]);
    Y(i) = std::log(std::max(y[std::size_t(i)], 1e-3));
  }
  f.b = X.colPivHouseholderQr().solve(Y);
  f.rms = std::sqrt((X * f.b - Y).squaredNorm() / double(n));
  f.ok = true;
  return f;
}

// The ProMP fits: K, N, m separately and against K N m^2 (the goal: linear in it).
struct KnmCost {
  double K, N, M, cost;
};
// Returns the K, N, m fit.
Fit fitKnm(const char* label, const char* unit, const std::vector<KnmCost>& c) {
  std::vector<std::vector<double>> x3, x1;
  std::vector<double> y;
  for (const auto& r : c) {
    x3.push_back({r.K, r.N, r.M});
    x1.push_back({r.K * r.N * r.M * r.M});
    y.push_back(r.cost);
  }
  const Fit a = fitLog(x3, y), b = fitLog(x1, y);
  if (!a.ok || !b.ok) return a;
  std::printf("  %-18s %s ~ %.3g x K^%.2f N^%.2f m^%.2f (rms log residual %.2f);  ~ %.3g x (K N m^2)^%.2f (rms %.2f)\n", label, unit,
              std::exp(a.b(0)), a.b(1), a.b(2), a.b(3), a.rms, std::exp(b.b(0)), b.b(1), b.rms);
  return a;
}
Fit fit1(const char* label, const char* unit, const char* var, const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<std::vector<double>> xs;
  for (double v : x) xs.push_back({v});
  const Fit f = fitLog(xs, y);
  if (f.ok) std::printf("  %-18s %s ~ %.3g x %s^%.2f   (rms log residual %.2f, %zu points)\n", label, unit, std::exp(f.b(0)), var, f.b(1), f.rms, x.size());
  return f;
}
// Where cost c x^e reaches `budget`.
double reach(const Fit& f, double budget) { return f.ok && f.b(1) > 0 ? std::exp((std::log(budget) - f.b(0)) / f.b(1)) : INFINITY; }

// --fit ROWS: the instruction counts of callgrind-scale.sh, one case a line:
//   stage a b c median max covariate
// (ProMP: a b c = K N m; collision-P: a = IK variables, b = pairs, covariate =
// mean close pairs; ik*, tick*: a = IK variables, b = pairs).
int fitInstructions(const char* path) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "error: %s: cannot open\n", path);
    return 2;
  }
  struct R {
    std::string stage;
    double a, b, c, median, max, cov;
  };
  std::vector<R> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    R r;
    if (ss >> r.stage >> r.a >> r.b >> r.c >> r.median >> r.max >> r.cov) rows.push_back(r);
  }
  // The ProMP cases as the us table (thousands of Ir).
  std::map<std::string, std::pair<double, double>> at;
  for (const auto& r : rows) at[r.stage + " " + std::to_string(int(r.a)) + " " + std::to_string(int(r.b)) + " " + std::to_string(int(r.c))] = {r.median, r.max};
  std::printf("ProMP stage per observation, thousands of Ir (median / max over the motion)\n");
  std::printf("   K  N   m | recognise med    max | predict med    max | query med    max\n");
  for (int K : {5, 9, 20, 50})
    for (int N : {20, 40})
      for (int M : {15, 25, 40}) {
        const std::string k = " " + std::to_string(K) + " " + std::to_string(N) + " " + std::to_string(M);
        const auto rc = at["recognise" + k], pr = at["predict" + k], qr = at["query" + k];
        std::printf("  %2d %2d %3d | %13.0f %6.0f | %11.0f %6.0f | %9.0f %6.0f\n", K, N, M, rc.first / 1e3, rc.second / 1e3, pr.first / 1e3,
                    pr.second / 1e3, qr.first / 1e3, qr.second / 1e3);
      }
  std::printf("fitted exponents of the instruction counts (log-log least squares):\n");
  for (const char* st : {"recognise", "predict", "query"})
    for (int useMax = 0; useMax < 2; ++useMax) {
      std::vector<KnmCost> c;
      for (const auto& r : rows)
        if (r.stage == st) c.push_back({r.a, r.b, r.c, useMax ? r.max : r.median});
      const std::string label = std::string(st) + (useMax ? " max" : " median");
      fitKnm(label.c_str(), "Ir", c);
    }
  {
    std::vector<double> x, y;
    for (const auto& r : rows)
      if (r.stage.rfind("collision-", 0) == 0 && r.cov > 0) x.push_back(r.cov), y.push_back(r.median);
    fit1("collision median", "Ir", "close", x, y);
  }
  for (const char* st : {"ik", "ik.tasks", "ik.collision", "ik.qp", "ik.integrate", "tick", "tick.promp", "tick.ik"})
    for (int useMax = 0; useMax < 2; ++useMax) {
      std::vector<double> x, y;
      for (const auto& r : rows)
        if (r.stage == st) x.push_back(r.a), y.push_back(useMax ? r.max : r.median);
      const std::string label = std::string(st) + (useMax ? " max" : " median");
      fit1(label.c_str(), "Ir", "n", x, y);
    }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--fit") == 0) return fitInstructions(argv[2]);
  if (argc == 2 && std::strcmp(argv[1], "--ik-only") == 0) {
    scale::g_ik_only = true;
    for (auto* r : {&scale::scaleRobot0, &scale::scaleRobot6, &scale::scaleRobot12, &scale::scaleRobot24}) (void)r();
    return 0;
  }
  if (argc != 1) {
    std::fprintf(stderr, "usage: bench_scale [--fit ROWS | --ik-only]\n");
    return 2;
  }
  std::vector<Row> rows;
  std::printf("ProMP stage per observation, us (min over %d replays per observation; median / max over the motion)\n", kRepetitions);
  std::printf("   K  N   m | recognise med    max  (S18 residuals at max) | predict med    max | query med    max\n");
  auto add = [&](Row r) {
    rows.push_back(r);
    std::printf("  %2d %2d %3d | %13.1f %6.1f  (%4.0f)                | %11.1f %6.1f | %9.1f %6.1f\n", r.K, r.N, r.M, r.recognise.median,
                r.recognise.max, r.residualsPeak, r.predict.median, r.predict.max, r.query.median, r.query.max);
    std::fflush(stdout);
  };
  for (auto* k : {&scale::prompRows5, &scale::prompRows9, &scale::prompRows20, &scale::prompRows50})
    for (const Row& r : k()) add(r);
  std::printf("fitted exponents (log-log least squares over the %zu configs):\n", rows.size());
  auto knm = [&](double (*cost)(const Row&)) {
    std::vector<KnmCost> c;
    for (const Row& r : rows) c.push_back({double(r.K), double(r.N), double(r.M), cost(r)});
    return c;
  };
  const Fit recMax = fitKnm("recognise max", "us", knm([](const Row& r) { return r.recognise.max; }));
  fitKnm("recognise median", "us", knm([](const Row& r) { return r.recognise.median; }));
  const Fit prdMax = fitKnm("predict max", "us", knm([](const Row& r) { return r.predict.max; }));
  fitKnm("predict median", "us", knm([](const Row& r) { return r.predict.median; }));
  const Fit qryMax = fitKnm("query max", "us", knm([](const Row& r) { return r.query.max; }));
  fitKnm("query median", "us", knm([](const Row& r) { return r.query.median; }));

  std::printf("self-collision update per posture on iCubNancy01's pair tables (500 random postures near home, min over %d):\n", kRepetitions);
  std::printf("  %-22s pairs | FCL queries  close  penetrating | median us   max us | us per close pair\n", "table");
  const auto coll = scale::collisionRows();
  std::vector<double> cx, cy;
  for (const auto& c : coll) {
    std::printf("  %-22s   %3d | %11.1f %6.1f %12.1f | %9.1f %8.1f | %6.2f\n", c.label, c.pairs, c.queried, c.close, c.penetrating, c.us.median,
                c.us.max, c.us.median / std::max(1e-9, c.close));
    cx.push_back(c.close);
    cy.push_back(c.us.median);
  }
  const Fit collFit = fit1("collision median", "us", "close", cx, cy);

  std::printf("IK variables n: the IK tick on a reaching motion (%d ticks, min over %d) and the controller tick on the replayed "
              "bottle_table_00 (min over %d); us, median / max over the ticks\n",
              800, kRepetitions, kRepetitions);
  std::printf("  %-18s  n joints caps pairs close | IK total med    max | tasks collision    qp integrate (med) | QP it med max | "
              "tick med    max  promp med  ik med    max\n", "robot");
  std::vector<scale::RobotRow> robots = {scale::scaleRobot0(), scale::scaleRobot6(), scale::scaleRobot12(), scale::scaleRobot24()};
  std::vector<double> nx, ikMed, ikMax, qpMed, tasksMed, tickIkMed, tickIkMax;
  for (const auto& r : robots) {
    std::printf("  %-18s %2d %6d %4d %5d %5.1f | %12.1f %6.1f | %5.1f %9.1f %5.1f %9.1f       | %6.0f %3.0f  | ", r.label, r.variables, r.dofs,
                r.capsules, r.pairs, r.close_pairs, r.ik_total.median, r.ik_total.max, r.ik_tasks.median, r.ik_collision.median,
                r.ik_qp.median, r.ik_integrate.median, r.qp_iterations_median, r.qp_iterations_max);
    if (r.controller)
      std::printf("%8.1f %6.1f %10.1f %7.1f %6.1f%s\n", r.tick_total.median, r.tick_total.max, r.tick_promp.median, r.tick_ik.median, r.tick_ik.max,
                  r.tick_ik_not_ok ? "  (IK not ok on some ticks)" : "");
    else
      std::printf("(no datasets: controller not run)\n");
    if (r.ik_held) std::printf("    %s: IK held on %d ticks\n", r.label, r.ik_held);
    nx.push_back(r.variables);
    ikMed.push_back(r.ik_total.median);
    ikMax.push_back(r.ik_total.max);
    qpMed.push_back(r.ik_qp.median);
    tasksMed.push_back(r.ik_tasks.median);
    tickIkMed.push_back(r.tick_ik.median);
    tickIkMax.push_back(r.tick_ik.max);
  }
  const Fit ikMedFit = fit1("IK median", "us", "n", nx, ikMed);
  const Fit ikMaxFit = fit1("IK max", "us", "n", nx, ikMax);
  fit1("IK tasks median", "us", "n", nx, tasksMed);
  fit1("IK qp median", "us", "n", nx, qpMed);
  Fit tickIkMaxFit;
  if (robots[0].controller) {
    fit1("tick.ik median", "us", "n", nx, tickIkMed);
    tickIkMaxFit = fit1("tick.ik max", "us", "n", nx, tickIkMax);
  }
  // Where the 10 ms budget runs out: one stage grown along its axis, the rest of
  // iCubNancy01's tick (its controller tick max minus that stage) unchanged.
  const double tickMax = robots[0].controller ? robots[0].tick_total.max : robots[0].ik_total.max + recMax.at({5 * 20 * 25 * 25.0});
  std::printf("where the 10 ms budget runs out (one axis grown, the rest of iCubNancy01's tick, max %.0f us, unchanged; fits extrapolated):\n",
              tickMax);
  const double kBudget = 1e4;
  {
    // The worst observation plus a query, from the K, N, m fits, against K at a given N, m (bisection in log K).
    auto prompMax = [&](double K, double N, double M) { return recMax.at({K, N, M}) + prdMax.at({K, N, M}) + qryMax.at({K, N, M}); };
    auto kAt = [&](double N, double M) {
      double lo = 0, hi = 30;  // log K
      for (int i = 0; i < 100; ++i) {
        const double mid = 0.5 * (lo + hi);
        (prompMax(std::exp(mid), N, M) < kBudget - tickMax ? lo : hi) = mid;
      }
      return std::exp(lo);
    };
    namespace mt = generated::multiple_tasks;
    std::printf("  ProMP recognise max + predict max + query max = 10 ms - %.0f us at K ~ %.0f (N = m = 40), K ~ %.0f (the Multiple "
                "Tasks set's N = %d, m = %d; it has K = %d)\n",
                tickMax, kAt(40, 40), kAt(mt::Sizes::kTrajectories, mt::Sizes::kBasis), mt::Sizes::kTrajectories, mt::Sizes::kBasis,
                mt::Sizes::kTasks);
  }
  std::printf("  self-collision median = 10 ms - %.0f us at ~%.0f close pairs (iCubNancy01 near home: %.0f of 256 checked)\n", tickMax,
              reach(collFit, kBudget - tickMax), coll[0].close);
  std::printf("  IK max = 10 ms - (tick max - IK max) at n ~ %.0f variables (IK median: n ~ %.0f)\n",
              reach(ikMaxFit, kBudget - (tickMax - robots[0].ik_total.max)), reach(ikMedFit, kBudget - (tickMax - robots[0].ik_total.max)));
  {
    // The fit covers n = 38..62, where the per-row work (Jacobians, KKT rows) dominates; the QP's
    // dense factorisation is O(n^3): the bound if everything of the biggest robot's IK grew so.
    const scale::RobotRow& big = robots.back();
    std::printf("  IK max, were all of it O(n^3) from the n = %d robot's %.0f us: n ~ %.0f variables\n", big.variables, big.ik_total.max,
                big.variables * std::cbrt((kBudget - (tickMax - robots[0].ik_total.max)) / big.ik_total.max));
  }
  if (tickIkMaxFit.ok)
    std::printf("  controller tick.ik max = 10 ms - (tick max - its IK max) at n ~ %.0f variables\n",
                reach(tickIkMaxFit, kBudget - (tickMax - robots[0].tick_ik.max)));
  return 0;
}
