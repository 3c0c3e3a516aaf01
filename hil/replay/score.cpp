// The replay's scoring (score.hpp): RMS of what the operator sees, the causal
// floors, smoothness, the tau_b measurement and the fall-back tails.
#include "replay/score.hpp"

#include "replay/clairvoyant.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>

namespace prescient::hil {
namespace {

using namespace controller;
using sim::kTick;

// What the operator sees at operator time t: the robot at t - tau_b.
ChannelVector seen(const std::vector<ChannelVector>& series, double t, double tau_b) {
  const double u = (t - tau_b) / kTick;
  if (u <= 0) return series.front();
  const std::size_t i = static_cast<std::size_t>(u);
  if (i + 1 >= series.size()) return series.back();
  const double f = u - static_cast<double>(i);
  return (1 - f) * series[i] + f * series[i + 1];
}

ChannelVector rmsOver(const Demonstration& d, const std::vector<ChannelVector>& series, double tau_b, double from = 0) {
  ChannelVector sum = ChannelVector::Zero();
  int n = 0;
  for (std::size_t i = 0; i < d.time.size(); ++i) {
    if (d.time[i] < from) continue;
    const ChannelVector e = seen(series, d.time[i], tau_b) - d.reference[i];
    sum += e.cwiseProduct(e);
    ++n;
  }
  return n ? ChannelVector((sum / n).cwiseSqrt()) : sum;
}

// The clairvoyant smooth floors of the right hand (clairvoyant.hpp) into r.rms_floor_clair2/4:
// `delayed` before the detection instant `detect` (robot time, < 0: never), then the
// QP's optimum; samples weighted exactly as rmsOver interpolates. Needs r.op (smoothness).
void clairvoyantFloors(MotionReport& r, const Demonstration& d, const std::vector<ChannelVector>& delayed, double detect, int from,
                       double tau_b) {
  const int size = static_cast<int>(delayed.size());
  int jd = size;
  if (detect >= 0)
    for (int j = 0; j < size; ++j)
      if (static_cast<double>(j) * kTick >= detect) {
        jd = j;
        break;
      }
  const double op = std::max(r.op[0].accel, r.op[1].accel);
  constexpr int h = 5;
  const double H = h * kTick;
  for (int c = kRHandX; c <= kRHandZ; ++c) {
    ClairvoyantAxis p;
    p.max_step = 0.005;
    p.h = h;
    p.accel_from = from + h;  // smoothness(): centres k >= from + h
    p.last = 0;
    for (std::size_t i = 0; i < d.time.size(); ++i) {  // as seen(): the robot's series at t - tau_b
      const double u = (d.time[i] - tau_b) / kTick;
      ClairvoyantAxis::Sample s;
      s.b = d.reference[i][c];
      if (u <= 0) {
        s = {0, 0, 1.0, 0.0, s.b};
      } else {
        const int k = static_cast<int>(u);
        const double f = u - k;
        // A weight below 1e-9 (t - tau_b on the grid up to rounding) is snapped to the
        // grid: a tick scored only with it would make the QP's Hessian singular to
        // rounding (the dual bound needs its inverse); the score moves by < 1e-9 x a step.
        if (k + 1 >= size) s = {size - 1, size - 1, 1.0, 0.0, s.b};
        else if (f < 1e-9) s = {k, k, 1.0, 0.0, s.b};
        else if (f > 1.0 - 1e-9) s = {k + 1, k + 1, 1.0, 0.0, s.b};
        else s = {k, k + 1, 1.0 - f, f, s.b};
      }
      p.last = std::max(p.last, s.w1 != 0.0 ? s.j1 : s.j0);
      p.samples.push_back(s);
    }
    const int n = static_cast<int>(d.time.size());
    for (const int k : {2, 4}) {
      double& out = (k == 2 ? r.rms_floor_clair2 : r.rms_floor_clair4)[c];
      if (jd > p.last || n == 0) {  // never detected while scored: the delayed reference throughout
        out = rmsOver(d, delayed, tau_b)[c];
        continue;
      }
      p.fixed.resize(static_cast<std::size_t>(jd));
      for (int j = 0; j < jd; ++j) p.fixed[static_cast<std::size_t>(j)] = delayed[static_cast<std::size_t>(j)][c];
      p.max_second_difference = k * op * H * H;
      const auto t0 = std::chrono::steady_clock::now();
      const ClairvoyantResult res = solveClairvoyant(p);
      r.clair.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      out = std::sqrt(std::max(0.0, res.lower_bound) / n);  // the dual bound: a lower bound however converged (gap reported)
      auto& dg = r.clair;
      ++dg.problems;
      dg.polished += res.polished;
      dg.iterations += res.iterations;
      dg.primal_residual = std::max(dg.primal_residual, res.primal_residual);
      dg.dual_residual = std::max(dg.dual_residual, res.dual_residual);
      dg.relative_gap = std::max(dg.relative_gap, std::abs(res.cost - res.lower_bound) / std::max(res.cost, 1e-300));
    }
  }
}

}  // namespace

double handRms(const ChannelVector& rms) { return std::sqrt(rms.segment<3>(kRHandX).squaredNorm() / 3.0); }

namespace sim {

MotionReport scoreMotion(const DemoInfo& info, const Demonstration& demo, const Run& comp, const Run& none, const ReplayOptions& o,
                         double promp_hold, const std::vector<ChannelVector>& posterior) {
  MotionReport r;
  r.info = info;
  for (std::size_t j = 0; j < comp.tau_b_s.size(); ++j) {
    if (comp.tau_b_measured[j] && r.tau_b_measured_from < 0) r.tau_b_measured_from = static_cast<double>(j) * kTick;
    if (comp.first_echo_time >= 0 && static_cast<double>(j) * kTick >= comp.first_echo_time + 2.0) r.tau_b_max_err_after_2s = std::max(r.tau_b_max_err_after_2s, std::abs(comp.tau_b_s[j] - o.delay.trueTauB()));
  }
  r.first_echo = comp.first_echo_time;
  r.tau_b_final = comp.tau_b_s.empty() ? 0 : comp.tau_b_s.back();
  r.tau_b_ntp = comp.tau_b_ntp_s;
  r.echoes_accepted = comp.tau_b_counters.accepted;
  r.echoes_dropped = comp.tau_b_counters.dropped();
  r.rms_comp = rmsOver(demo, comp.reference, o.delay.trueTauB());
  r.rms_nocomp = rmsOver(demo, none.reference, o.delay.trueTauB());
  r.rms_exec_comp = rmsOver(demo, comp.executed, o.delay.trueTauB());
  r.rms_exec_nocomp = rmsOver(demo, none.executed, o.delay.trueTauB());
  // The causal floors: delayed until a perfect predictor can know of the
  // motion (the instant `from`, robot time), then the operator's own future.
  auto perfectFrom = [&](double from) {
    std::vector<ChannelVector> perfect(none.reference.size());
    for (std::size_t j = 0; j < perfect.size(); ++j) {
      const double now = static_cast<double>(j) * kTick;
      perfect[j] = from >= 0 && now >= from ? operatorReferenceAt(demo, now + o.delay.trueTauB()) : none.reference[j];
    }
    return perfect;
  };
  auto floorFrom = [&](double from) { return rmsOver(demo, perfectFrom(from), o.delay.trueTauB()); };
  const double former_hold = std::min(0.25, 2.0 * o.delay.sigma());
  const double detect = comp.onset_time >= 0 ? comp.onset_time - promp_hold : -1;
  r.rms_floor = floorFrom(comp.onset_time);
  r.rms_floor_unavoidable = floorFrom(comp.first_arrival_after_start);
  r.rms_floor_detect = floorFrom(detect);
  r.rms_floor_hold = floorFrom(detect >= 0 ? detect + former_hold : -1);
  // + the smoothness: a predictor's series entered from the delayed reference at detection
  // through the controller's own transition (limits of replaySettings): what the blend-in costs
  // even with that prediction
  auto smoothFrom = [&](const std::vector<ChannelVector>& perfect) {
    const auto cs = replaySettings<SmallSizes>(o.delay, true);  // the transition limits do not depend on the sizes
    Transition<kChannels> tr;
    int group[kChannels];
    TransitionLimits limits[kChannels];
    for (int c = 0; c < kChannels; ++c) {
      group[c] = c >= kLHandX && c <= kLHandZ ? 0 : (c >= kRHandX && c <= kRHandZ ? 1 : -1);
      limits[c] = kChannelTable[c].kind == ChannelKind::kCartesian ? cs.cartesian_transition : cs.postural_transition;
    }
    tr.init(group, limits);
    std::vector<ChannelVector> smooth(perfect.size());
    bool switched = false;
    for (std::size_t j = 0; j < perfect.size(); ++j) {
      const double now = static_cast<double>(j) * kTick;
      if (detect >= 0 && now >= detect && !switched && j + 1 < perfect.size()) {
        switched = true;
        const ChannelVector dy = perfect[j] - none.reference[j];
        const ChannelVector dv = ((perfect[j + 1] - perfect[j]) - (none.reference[j + 1] - none.reference[j])) / kTick;
        tr.absorb(dy, dv);
      }
      smooth[j] = perfect[j] + tr.value();
      tr.advance(kTick);
    }
    return smooth;
  };
  r.rms_floor_smooth = rmsOver(demo, smoothFrom(perfectFrom(detect)), o.delay.trueTauB());
  if (posterior.size() == none.reference.size()) {  // the oracle posterior from detection (oracle.hpp)
    std::vector<ChannelVector> p(posterior.size());
    for (std::size_t j = 0; j < p.size(); ++j)
      p[j] = detect >= 0 && static_cast<double>(j) * kTick >= detect ? posterior[j] : none.reference[j];
    r.rms_floor_posterior = rmsOver(demo, p, o.delay.trueTauB());
    r.rms_floor_posterior_smooth = rmsOver(demo, smoothFrom(p), o.delay.trueTauB());
  }
  if (comp.promp_on.size() == none.reference.size()) {  // the engine's predictive mean as the command (replay.hpp)
    std::vector<ChannelVector> p = perfectFrom(detect);
    for (std::size_t j = 0; j < p.size(); ++j)
      if (detect >= 0 && static_cast<double>(j) * kTick >= detect && comp.promp_on[j]) p[j].segment<3>(kRHandX) = comp.promp_mean[j];
    const ChannelVector rms = rmsOver(demo, p, o.delay.trueTauB());
    r.rms_floor_promp_mean.segment<3>(kRHandX) = rms.segment<3>(kRHandX);
  }
  // Samples scored at or after the detection, and the right hand's squared errors there.
  for (std::size_t i = 0; i < demo.time.size(); ++i) {
    ++r.samples;
    if (!(detect >= 0 && demo.time[i] - o.delay.trueTauB() >= detect)) continue;
    ++r.samples_after_detect;
    const Eigen::Vector3d ec = (seen(comp.reference, demo.time[i], o.delay.trueTauB()) - demo.reference[i]).segment<3>(kRHandX);
    const Eigen::Vector3d en = (seen(none.reference, demo.time[i], o.delay.trueTauB()) - demo.reference[i]).segment<3>(kRHandX);
    r.post_sq_comp += ec.cwiseProduct(ec);
    r.post_sq_none += en.cwiseProduct(en);
  }
  r.spread = comp.spread;
  r.engine_task = comp.engine_task;
  r.engine_alpha = comp.engine_alpha;
  r.engine_start = comp.engine_start;
  r.reselections = comp.reselections;
  {  // smoothness from the first packet on (the clairvoyant floors' bounds need the operator's)
    scoreSmoothness(r, demo, {&comp.reference, &comp.executed, &comp.q}, {&none.reference, &none.executed, &none.q},
                    static_cast<std::size_t>(std::max(0, comp.first_packet_tick)));
    r.max_jump = comp.max_jump;
    r.max_jump_late = comp.max_jump_late;
    r.restarts_late = comp.restarts_late;
  }
  clairvoyantFloors(r, demo, none.reference, detect, std::max(0, comp.first_packet_tick), o.delay.trueTauB());
  r.phases = splitByPhase(demo, comp.phase, comp.reference, none.reference, perfectFrom(detect), o.delay.trueTauB(), kTick);
  r.rms_nocomp_newest = rmsOver(demo, none.newest, o.delay.trueTauB());
  if (o.plant) {
    r.has_plant = true;
    r.rms_sim_comp = rmsOver(demo, comp.simulated, o.delay.trueTauB());
    r.rms_sim_nocomp = rmsOver(demo, none.simulated, o.delay.trueTauB());
    r.plant_comp = comp.plant;
    r.plant_nocomp = none.plant;
  }
  r.recognised = comp.recognised;
  r.fallbacks = comp.fallbacks;
  r.held_ticks = comp.held;
  r.min_distance = comp.min_distance;
  r.fallback_time = comp.fallback_time;
  if (comp.fallback_time >= 0) {
    // From when the operator sees the fall-back (robot time f,
    // seen tau_b later) to the end: blend back and settling included.
    const double from = comp.fallback_time + o.delay.trueTauB();
    r.tail_hand_rms_comp = handRms(rmsOver(demo, comp.reference, o.delay.trueTauB(), from));
    r.tail_hand_rms_nocomp = handRms(rmsOver(demo, none.reference, o.delay.trueTauB(), from));
    r.settled_time = comp.settled_time;
    if (comp.settled_time >= 0) {
      const double settled = comp.settled_time + o.delay.trueTauB();
      r.settled_hand_rms_comp = handRms(rmsOver(demo, comp.reference, o.delay.trueTauB(), settled));
      r.settled_hand_rms_nocomp = handRms(rmsOver(demo, none.reference, o.delay.trueTauB(), settled));
    }
  }
  return r;
}

void traceMotion(Trace* trace, const Demonstration& demo, const Run& comp, const Run& none, const ReplayOptions& o) {
  for (std::size_t i = 0; i < demo.time.size(); ++i) {
    const double t = demo.time[i];
    trace->t.push_back(t);
    trace->ideal.push_back(demo.reference[i]);
    trace->delayed.push_back(seen(none.reference, t, o.delay.trueTauB()));
    trace->compensated.push_back(seen(comp.reference, t, o.delay.trueTauB()));
    trace->executed.push_back(seen(comp.executed, t, o.delay.trueTauB()));
    if (o.plant) trace->simulated.push_back(seen(comp.simulated, t, o.delay.trueTauB()));
  }
  trace->plant = comp.samples;
}

}  // namespace sim

ChannelVector seenByOperator(const std::vector<ChannelVector>& series, double t, double tau_b) { return seen(series, t, tau_b); }

ChannelVector rmsSeen(const Demonstration& d, const std::vector<ChannelVector>& series, double tau_b, double from) {
  return rmsOver(d, series, tau_b, from);
}

Eigen::Vector3d handRatio(const std::vector<MotionReport>& reports) {
  Eigen::Vector3d comp = Eigen::Vector3d::Zero(), none = Eigen::Vector3d::Zero();
  for (const auto& r : reports) {
    comp += r.rms_comp.segment<3>(kRHandX);
    none += r.rms_nocomp.segment<3>(kRHandX);
  }
  return comp.cwiseQuotient(none);
}

Eigen::Vector3d handRatioOf(const std::vector<MotionReport>& reports, ChannelVector MotionReport::*member) {
  Eigen::Vector3d num = Eigen::Vector3d::Zero(), none = Eigen::Vector3d::Zero();
  for (const auto& r : reports) {
    num += (r.*member).segment<3>(kRHandX);
    none += r.rms_nocomp.segment<3>(kRHandX);
  }
  return num.cwiseQuotient(none);
}

Eigen::Vector3d clairvoyantMedianWorstRatio(const std::vector<MotionReport>& reports) {
  // The median motion's ratio is the sorted (n / 2)-th (replay_test): at most
  // n - n / 2 - 1 motions may be above 2x; those (per axis: a relaxation) are
  // the ones that gain most from 4x.
  const std::size_t n = reports.size(), above = n > 0 ? n - n / 2 - 1 : 0;
  Eigen::Vector3d out;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> gain;
    double num = 0, den = 0;
    for (const auto& r : reports) {
      num += r.rms_floor_clair2[kRHandX + a];
      den += r.rms_nocomp[kRHandX + a];
      gain.push_back(r.rms_floor_clair2[kRHandX + a] - r.rms_floor_clair4[kRHandX + a]);
    }
    std::sort(gain.begin(), gain.end(), std::greater<double>());
    for (std::size_t i = 0; i < above && i < gain.size(); ++i) num -= gain[i];
    out[a] = den > 0 ? num / den : 0.0;
  }
  return out;
}

Eigen::Vector3d handFloorRatio(const std::vector<MotionReport>& reports) { return handRatioOf(reports, &MotionReport::rms_floor); }

void scoreSmoothness(MotionReport& r, const Demonstration& demo, const RunSeries& comp, const RunSeries& none, std::size_t from) {
  auto hand = [](const std::vector<ChannelVector>& v, int c0) {
    std::vector<Eigen::Vector3d> x(v.size());
    for (std::size_t j = 0; j < v.size(); ++j) x[j] = v[j].segment<3>(c0);
    return x;
  };
  std::vector<ChannelVector> op(comp.reference->size());
  for (std::size_t j = 0; j < op.size(); ++j) op[j] = operatorReferenceAt(demo, static_cast<double>(j) * kTick);
  for (int h = 0; h < 2; ++h) {
    const int c0 = h == 0 ? kLHandX : kRHandX;
    r.op[h] = smoothness(hand(op, c0), from, 0.005);
    r.cmd_comp[h] = smoothness(hand(*comp.reference, c0), from, 0.005);
    r.cmd_none[h] = smoothness(hand(*none.reference, c0), from, 0.005);
    r.exec_comp[h] = smoothness(hand(*comp.executed, c0), from, 0.005);
    r.exec_none[h] = smoothness(hand(*none.executed, c0), from, 0.005);
  }
  auto joints = [&](const RunSeries& run, double& worst, int& violations) {
    if (!run.q) return;
    const auto* jt = kinematics::NancyRobot::joints();
    const auto& q = *run.q;
    for (std::size_t j = std::max<std::size_t>(from, 1); j < q.size(); ++j) {
      bool over = false;
      for (int i = 0; i < kinematics::NancyRobot::kDofs; ++i) {
        const double ratio = std::abs(q[j][i] - q[j - 1][i]) / (jt[i].max_velocity * kTick);
        worst = std::max(worst, ratio);
        over = over || ratio > 1.0 + 1e-9;
      }
      violations += over;
    }
  };
  joints(comp, r.joint_step_ratio_comp, r.joint_violations_comp);
  joints(none, r.joint_step_ratio_none, r.joint_violations_none);
}

Smoothness smoothness(const std::vector<Eigen::Vector3d>& x, std::size_t from, double threshold) {
  Smoothness s;
  constexpr int h = 5;
  const double dt = kTick, H = h * kTick;
  const std::size_t n = x.size();
  for (std::size_t k = from; k < n; ++k) {
    if (k > from) {
      const double step = (x[k] - x[k - 1]).norm();
      s.step = std::max(s.step, step);
      if (step > threshold) ++s.ticks_over;
    }
    if (k >= from + 1 && k + 1 < n) s.speed = std::max(s.speed, (x[k + 1] - x[k - 1]).norm() / (2 * dt));
    if (k >= from + h && k + h < n) s.accel = std::max(s.accel, (x[k + h] - 2 * x[k] + x[k - h]).norm() / (H * H));
    if (k >= from + 2 * h && k + 2 * h < n)
      s.jerk = std::max(s.jerk, (x[k + 2 * h] - 2 * x[k + h] + 2 * x[k - h] - x[k - 2 * h]).norm() / (2 * H * H * H));
  }
  return s;
}

}  // namespace prescient::hil
