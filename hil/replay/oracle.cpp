// The replay's oracle diagnostics (oracle.hpp).
#include "replay/oracle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/stats.hpp"
#include "promp/training.hpp"
#include "prescient/multiple_tasks/promp_tables.hpp"
#include "prescient/promp/basis.hpp"
#include "prescient/promp/conditioning.hpp"
#include "replay/replay.hpp"

namespace prescient::hil {

const char* toString(Oracle o) {
  switch (o) {
    case Oracle::kNone: return "none";
    case Oracle::kRecognition: return "recognition";
    case Oracle::kTiming: return "timing";
  }
  return "?";
}

template <class Sizes>
MotionTruth motionTruth(const promp::PrimitiveSet<Sizes>& set, const char* const* names, const DemoInfo& info, const Demonstration& demo,
                        const OracleOptions& o) {
  MotionTruth t;
  for (int k = 0; k < Sizes::kTasks; ++k)
    if (info.task == names[k]) t.task = k;
  if (t.task < 0 || demo.reference.size() < 3) return t;
  Eigen::MatrixXd y(static_cast<Eigen::Index>(demo.reference.size()), Sizes::kTrajectories);
  for (std::size_t i = 0; i < demo.reference.size(); ++i) y.row(static_cast<Eigen::Index>(i)) = demo.reference[i].transpose();
  const std::vector<int> hands(set.hand_dims, set.hand_dims + 3 * set.hand_count);
  const promp::training::MotionRange mr = promp::training::motionRange(y, hands, o.sample_rate_hz, o.onset_speed, demo.name, o.onset_window);
  t.first = mr.first;
  t.last = mr.last;
  t.start = demo.time[static_cast<std::size_t>(mr.first)];
  t.duration = static_cast<double>(mr.last - mr.first) / o.sample_rate_hz;  // as trainTask: (rows - 1) / rate
  t.alpha = t.duration / set.mean_duration[t.task];
  t.grid_alpha = set.alphas[t.task][0];
  for (int a = 1; a < set.alpha_count[t.task]; ++a)
    if (std::abs(set.alphas[t.task][a] - t.alpha) < std::abs(t.grid_alpha - t.alpha)) t.grid_alpha = set.alphas[t.task][a];
  return t;
}

template <class Sizes>
std::vector<controller::ChannelVector> posteriorSeries(const promp::PrimitiveSet<Sizes>& set, const MotionTruth& truth,
                                                       const Demonstration& demo, const Eigen::Matrix<double, Sizes::kTrajectories, 1>& obs_std,
                                                       const std::vector<double>& times) {
  constexpr int M = Sizes::kBasis, N = Sizes::kTrajectories;
  using Weights = Eigen::Matrix<double, M, 1>;
  using Cov = Eigen::Matrix<double, M, M>;
  if (truth.task < 0 || !(truth.duration > 0)) return {};
  std::vector<Weights> mu(N);
  std::vector<Cov> sigma(N);
  for (int n = 0; n < N; ++n) {
    mu[static_cast<std::size_t>(n)] = Eigen::Map<const Weights>(&set.mean_weights[truth.task][n][0]);
    sigma[static_cast<std::size_t>(n)] = Eigen::Map<const Eigen::Matrix<double, M, M, Eigen::RowMajor>>(&set.cov_weights[truth.task][n][0]);
  }
  Weights phi, s;
  for (int i = truth.first; i <= truth.last; ++i) {  // (S19)-(S23) on every recorded sample of the motion
    promp::evaluateBasis((demo.time[static_cast<std::size_t>(i)] - truth.start) / truth.duration, set.basis_width, phi);
    for (int n = 0; n < N; ++n)
      (void)promp::conditionScalar<M>(mu[static_cast<std::size_t>(n)], sigma[static_cast<std::size_t>(n)], phi,
                                      demo.reference[static_cast<std::size_t>(i)][n], obs_std(n) * obs_std(n), s);
  }
  std::vector<controller::ChannelVector> out(times.size());
  for (std::size_t j = 0; j < times.size(); ++j) {
    promp::evaluateBasis((times[j] - truth.start) / truth.duration, set.basis_width, phi);  // clamped to [0, 1] (S13)
    for (int n = 0; n < N; ++n) out[j][n] = mu[static_cast<std::size_t>(n)].dot(phi);
  }
  return out;
}

#define PRESCIENT_ORACLE_INSTANTIATE(S)                                                                                                  \
  template MotionTruth motionTruth<S>(const promp::PrimitiveSet<S>&, const char* const*, const DemoInfo&, const Demonstration&,        \
                                      const OracleOptions&);                                                                          \
  template std::vector<controller::ChannelVector> posteriorSeries<S>(const promp::PrimitiveSet<S>&, const MotionTruth&,                \
                                                                     const Demonstration&, const Eigen::Matrix<double, S::kTrajectories, 1>&, \
                                                                     const std::vector<double>&);
PRESCIENT_ORACLE_INSTANTIATE(generated::multiple_tasks::Sizes)
PRESCIENT_ORACLE_INSTANTIATE(SmallSizes)
#undef PRESCIENT_ORACLE_INSTANTIATE

}  // namespace prescient::hil

namespace prescient::hil {
namespace {

using controller::kRHandX;

// The part 1 mix of the clairvoyant floors per motion and axis (as
// clairvoyantMedianWorstRatio): the n - n/2 - 1 motions that gain most from 4x take it.
std::vector<Eigen::Vector3d> clairvoyantMix(const std::vector<MotionReport>& reports) {
  const std::size_t n = reports.size(), above = n > 0 ? n - n / 2 - 1 : 0;
  std::vector<Eigen::Vector3d> out(n);
  for (int a = 0; a < 3; ++a) {
    std::vector<std::size_t> idx(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = i;
    auto gain = [&](std::size_t i) { return reports[i].rms_floor_clair2[kRHandX + a] - reports[i].rms_floor_clair4[kRHandX + a]; };
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t x, std::size_t y) { return gain(x) > gain(y); });
    for (std::size_t r = 0; r < n; ++r) {
      const std::size_t i = idx[r];
      out[i][a] = (r < above ? reports[i].rms_floor_clair4 : reports[i].rms_floor_clair2)[kRHandX + a];
    }
  }
  return out;
}

// The uniform post-detection RMS error E [m] (the same on every motion) that,
// added to per-motion base RMS values `base` (their error over all samples),
// gives the ratio `target` on axis a:
//   sum_m sqrt(base_m^2 + (n_post,m / n_m) E^2) / sum_m rms_none,m = target.
// Exact for the detection floor (zero error after detection) and, by the
// clairvoyant QP's optimality over a convex set (<c* - y, c - c*> >= 0), a
// lower bound on ||c - y||^2 - ||c* - y||^2 >= ||c - c*||^2 for the distance
// of any part-1 command c from the clairvoyant optimum c*. -1: unreachable.
double uniformError(const std::vector<MotionReport>& reports, const std::vector<double>& base, int a, double target) {
  double none = 0;
  for (const auto& r : reports) none += r.rms_nocomp[kRHandX + a];
  auto ratio = [&](double e) {
    double s = 0;
    for (std::size_t i = 0; i < reports.size(); ++i) {
      const auto& r = reports[i];
      const double f = r.samples > 0 ? static_cast<double>(r.samples_after_detect) / r.samples : 0.0;
      s += std::sqrt(base[i] * base[i] + f * e * e);
    }
    return none > 0 ? s / none : 0.0;
  };
  if (ratio(0) > target) return -1;
  double lo = 0, hi = 1.0;
  if (ratio(hi) < target) return hi;
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ratio(mid) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double median(const std::vector<double>& v) { return tools::quantile(v, 0.5); }  // the tools' one definition

}  // namespace

std::string formatReachability(const std::vector<MotionReport>& reports, const OracleOptions& oracle, double target_factor) {
  std::ostringstream o;
  char line[1024];
  auto mm3 = [&](const char* label, const Eigen::Vector3d& v) {  // a negative value: none (the ratio is below the base)
    char f[3][16];
    for (int a = 0; a < 3; ++a) {
      if (v[a] < 0) std::snprintf(f[a], sizeof f[a], "%6s", "none");
      else std::snprintf(f[a], sizeof f[a], "%6.1f", 1e3 * v[a]);
    }
    std::snprintf(line, sizeof line, "  %-86s x %s  y %s  z %s mm\n", label, f[0], f[1], f[2]);
    o << line;
  };
  auto r3 = [&](const char* label, const Eigen::Vector3d& v) {
    std::snprintf(line, sizeof line, "  %-86s x %6.3f  y %6.3f  z %6.3f\n", label, v.x(), v.y(), v.z());
    o << line;
  };
  o << "\nis part 5 reachable? (oracle diagnostics, right hand)\n";
  int label_ok = 0, predicted = 0, alpha_ok = 0, start_ok = 0, known = 0;
  std::uint32_t reselections = 0;
  for (const auto& r : reports) {
    if (r.truth.task < 0) continue;
    ++known;
    reselections += r.reselections;
    if (r.engine_task < 0) continue;
    ++predicted;
    label_ok += r.engine_task == r.truth.task;
    const double want = oracle.grid_alpha ? r.truth.grid_alpha : r.truth.alpha;
    alpha_ok += std::abs(r.engine_alpha - want) < 1e-12;
    start_ok += std::abs(r.engine_start - r.truth.start) < 1e-9;
  }
  std::snprintf(line, sizeof line,
                "recognition: %s%s; of %d motions with their task in the set, %d predicted, with the labelled task %d, with the true alpha "
                "(%s) %d, from the true start %d; (task, alpha) re-selections %u\n",
                toString(oracle.mode),
                oracle.mode == Oracle::kNone ? " (the controller's own: S17/S18, the onset's t0)"
                                             : (oracle.mode == Oracle::kRecognition ? " (given: the label and the true alpha; t0 the engine's onset)"
                                                                                    : " (given: the label, the true alpha and t0 = the true start)"),
                known, predicted, label_ok, oracle.grid_alpha ? "nearest in S_alpha" : "duration / mean duration", alpha_ok, start_ok, reselections);
  o << line;
  if (oracle.observation_std > 0) {
    std::snprintf(line, sizeof line, "conditioning (S20) with observation std %.4g on every trajectory (not the controller's)\n", oracle.observation_std);
    o << line;
  }
  const Eigen::Vector3d ratio = handRatio(reports);
  const Eigen::Vector3d fd = handRatioOf(reports, &MotionReport::rms_floor_detect);
  const Eigen::Vector3d cm = clairvoyantMedianWorstRatio(reports);
  const Eigen::Vector3d fp = handRatioOf(reports, &MotionReport::rms_floor_posterior);
  const Eigen::Vector3d fps = handRatioOf(reports, &MotionReport::rms_floor_posterior_smooth);
  const Eigen::Vector3d target = target_factor * fd;
  r3("ratio compensated / uncompensated (this run)", ratio);
  r3("detection floor (perfect predictor from detection, zero hold)", fd);
  char label[96];
  std::snprintf(label, sizeof label, "part 5's target (%.2f x the detection floor)", target_factor);
  r3(label, target);
  r3("clairvoyant smooth floor (part 1 exactly)", cm);
  r3("oracle posterior floor: the true task's ProMP given the whole recording, from detection", fp);
  r3("  the same entered through the transition limits", fps);
  const Eigen::Vector3d fm = handRatioOf(reports, &MotionReport::rms_floor_promp_mean);
  r3("the engine's predictive mean as the command where it predicts, perfect elsewhere", fm);
  r3("this run / the detection floor", ratio.cwiseQuotient(fd));
  r3("the engine's predictive mean as the command / the detection floor", fm.cwiseQuotient(fd));
  r3("oracle posterior floor / the detection floor", fp.cwiseQuotient(fd));
  {
    Eigen::Vector3d fit = Eigen::Vector3d::Zero();
    int n = 0;
    for (const auto& r : reports) {
      fit += r.posterior_fit_sq;
      n += r.posterior_fit_samples;
    }
    mm3("oracle posterior vs the recording over the motions' ranges (RMS: the basis' limit)", n ? Eigen::Vector3d((fit / n).cwiseSqrt()) : fit);
  }
  // The margin in mm: uniform post-detection RMS errors that reproduce a ratio.
  const std::vector<Eigen::Vector3d> mix = clairvoyantMix(reports);
  Eigen::Vector3d budget, clair_eq, from_clair, run_eq, post_fp, mean_eq;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> det, clair, post;
    for (std::size_t i = 0; i < reports.size(); ++i) {
      det.push_back(reports[i].rms_floor_detect[kRHandX + a]);
      clair.push_back(mix[i][a]);
    }
    budget[a] = uniformError(reports, det, a, target[a]);
    clair_eq[a] = uniformError(reports, det, a, cm[a]);
    from_clair[a] = uniformError(reports, clair, a, target[a]);
    run_eq[a] = uniformError(reports, det, a, ratio[a]);
    post_fp[a] = uniformError(reports, det, a, fp[a]);
    mean_eq[a] = uniformError(reports, det, a, fm[a]);
  }
  o << "the margin in mm: the post-detection RMS error (the same on every motion) whose ratio is ...\n";
  mm3("... part 5's target: the largest any command may have", budget);
  mm3("... the clairvoyant smooth floor's: what part 1's bounds alone cost", clair_eq);
  mm3("... the target, from the clairvoyant optimum: a part-1 command's largest RMS distance from it", from_clair);
  mm3("... this run's", run_eq);
  mm3("... the oracle posterior floor's", post_fp);
  mm3("... the engine's predictive mean's (as the command where it predicts, perfect elsewhere)", mean_eq);
  {
    Eigen::Vector3d comp = Eigen::Vector3d::Zero(), none = Eigen::Vector3d::Zero();
    int n = 0;
    for (const auto& r : reports) {
      comp += r.post_sq_comp;
      none += r.post_sq_none;
      n += r.samples_after_detect;
    }
    if (n) {
      mm3("post-detection RMS error, pooled: this run's command", (comp / n).cwiseSqrt());
      mm3("post-detection RMS error, pooled: the delayed reference", (none / n).cwiseSqrt());
    }
  }
  {
    MotionReport::Spread s;
    std::vector<double> fs[3], fe[3], fdl[3];
    int motions = 0;
    for (const auto& r : reports) {
      s.ticks += r.spread.ticks;
      s.std_sq += r.spread.std_sq;
      s.err_sq += r.spread.err_sq;
      s.delayed_sq += r.spread.delayed_sq;
      s.command_sq += r.spread.command_sq;
      if (r.spread.ticks == 0) continue;
      ++motions;
      for (int a = 0; a < 3; ++a) {
        fs[a].push_back(r.spread.first_std[a]);
        fe[a].push_back(std::abs(r.spread.first_err[a]));
        fdl[a].push_back(std::abs(r.spread.first_delayed[a]));
      }
    }
    std::snprintf(line, sizeof line,
                  "the engine's posterior predictive spread at the commanded time (now + tau_b), %d ticks of %d motions with the engine "
                  "predicting (trajectory std sqrt(phi' Sigma phi), no observation noise):\n",
                  s.ticks, motions);
    o << line;
    if (s.ticks > 0) {
      const double n = s.ticks;
      mm3("RMS over the ticks: predictive std", (s.std_sq / n).cwiseSqrt());
      mm3("RMS over the ticks: error of the predictive mean", (s.err_sq / n).cwiseSqrt());
      mm3("RMS over the ticks: error of the delayed reference (same instants)", (s.delayed_sq / n).cwiseSqrt());
      mm3("RMS over the ticks: error of the command sent", (s.command_sq / n).cwiseSqrt());
      mm3("first prediction after detection, median over motions: predictive std", {median(fs[0]), median(fs[1]), median(fs[2])});
      mm3("first prediction after detection, median over motions: |error of the mean|", {median(fe[0]), median(fe[1]), median(fe[2])});
      mm3("first prediction after detection, median over motions: |error of the delayed reference|",
          {median(fdl[0]), median(fdl[1]), median(fdl[2])});
    }
  }
  return o.str();
}

}  // namespace prescient::hil
