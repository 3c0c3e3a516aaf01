#include "replay/replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "common/output.hpp"
#include "common/rng.hpp"
#include "multiple_tasks/promp_tables.hpp"
#include "promp/training.hpp"

namespace prescient::hil {
namespace {

namespace gen = generated::icub_nancy01;
using namespace controller;

using tools::Rng;

constexpr double kTick = 0.01;             // robot loop [s]
constexpr double kPacketPeriod = 0.02;     // operator sends at 50 Hz (the paper's rate)
constexpr double kTailStill = 3.0;         // the operator stays still after the recording [s]
constexpr std::int64_t kNs = 1000000000LL;

// The operator's reference at operator time t (demo at 100 Hz, held after its end).
ChannelVector operatorAt(const Demonstration& d, double t) {
  const double u = t / kTick;
  if (u <= 0) return d.reference.front();
  const std::size_t i = static_cast<std::size_t>(u);
  if (i + 1 >= d.reference.size()) return d.reference.back();
  const double f = u - static_cast<double>(i);
  return (1 - f) * d.reference[i] + f * d.reference[i + 1];
}

struct Run {
  std::vector<ChannelVector> reference, executed;  // per robot tick
  std::vector<ChannelVector> newest;               // the newest packet's channels per tick (delayed reference without a jitter buffer)
  std::vector<ik::NancyIk::JointVector> q;         // joint commands per tick
  int first_packet_tick = -1;                      // first tick with a delivered packet
  double first_arrival_after_start = -1;           // robot time the first packet stamped at or after the true start arrived
  double max_jump = 0;                             // largest source jump the transition absorbed (hands) [m]
  int restarts_late = 0;                           // (task, alpha) restarts past half the motion
  double max_jump_late = 0;                        // largest absorbed jump of those [m]
  std::string recognised;
  int fallbacks = 0, held = 0;
  double min_distance = 1e9;
  double fallback_time = -1;
  double settled_time = -1;  // robot time the blend back after the first fall-back ended
  double onset_time = -1;    // robot time the engine first detected the motion's onset
  std::vector<ChannelVector> simulated;  // with a plant: FK of its posture, per robot tick
  PlantMetrics plant;
  std::vector<PlantSample> samples;
  std::vector<double> tau_b_s;       // per tick: the tau_b in use (compensated run)
  std::vector<char> tau_b_measured;  // per tick: it is the feedback channel's measurement
  link::TauBCounters tau_b_counters;
  double first_echo_time = -1;       // robot time the first echo was accepted (>= tau_f + tau_b)
  double tau_b_ntp_s = 0;            // the NTP-style estimate at the end (RTT / 2)
  std::vector<unsigned char> phase;  // per tick: the compensated run's Phase (phases.hpp)
};

// The motion's true start: the first sample at which a hand is 0.5 mm from
// where it was at the first sample (5x the datasets' 0.1 mm sensor noise).
double trueStart(const Demonstration& d) {
  for (std::size_t i = 0; i < d.reference.size(); ++i) {
    const double l = (d.reference[i].segment<3>(kLHandX) - d.reference.front().segment<3>(kLHandX)).norm();
    const double r = (d.reference[i].segment<3>(kRHandX) - d.reference.front().segment<3>(kRHandX)).norm();
    if (std::max(l, r) > 5e-4) return d.time[i];
  }
  return d.time.back();
}

template <class Sizes>
Run runOnce(const promp::PrimitiveSet<Sizes>& set, const char* const* names, const Demonstration& demo, const DelayModel& dm,
            bool compensation, ReplayStats* stats, Plant* plant = nullptr, bool record = false) {
  using C = Controller<Sizes>;
  auto ctl = std::make_unique<C>();
  const typename C::Settings s = replaySettings<Sizes>(dm, compensation);

  // The robot starts where the demonstration's IK started (its first posture),
  // the same in both runs; without a recorded posture, at home.
  const ik::NancyIk::JointVector q0 = demo.joints.empty() ? ik::homePosture() : demo.joints.front();
  const kinematics::Pose base0 = standingBase(q0);  // feet flat, as the demonstration's IK had them
  if (ctl->init(set, s, base0, q0) != Status::kOk) {
    throw codegen::CodegenError(demo.name + ": controller init failed");
  }
  int joint_of[kChannels];
  (void)postureJointMap<kinematics::NancyRobot>(joint_of);
  // Packets of this motion with their arrival times (same seed for both runs:
  // compensation and none see the same network). The operator's packets are
  // made when sent (operator time t), so that they echo the newest feedback
  // packet that had reached the operator by then; the forward fates are drawn
  // in packet order from `rng`, the feedback stream's from its own generator
  // (the forward network is the same with and without the feedback stream).
  Rng rng{motionSeed(dm, demo.name)};
  Rng rng_b{motionSeed(dm, demo.name) ^ 0x9e3779b97f4a7c15ull};
  std::multimap<double, std::vector<std::uint8_t>> net, back;  // in flight by arrival (equal arrivals: in send order)
  const double T = demo.time.back();
  const double true_start = trueStart(demo);
  Run run;
  std::uint32_t seq = 0;
  const link::Key key = link::insecureTestKey();
  link::FeedbackReceiver operator_side;
  {
    link::FeedbackReceiverSettings fs;
    fs.key = key;
    if (operator_side.init(fs) != link::InitStatus::kOk) throw codegen::CodegenError("feedback receiver init failed");
  }
  // A link freeze (DelayModel::freeze_*): what would arrive during it arrives at its end, at once.
  auto arrival = [&dm](double a) { return dm.freeze_s > 0 && a >= dm.freeze_at && a < dm.freeze_at + dm.freeze_s ? dm.freeze_at + dm.freeze_s : a; };
  std::unique_ptr<kinematics::NancyKinematics> plant_kin;
  if (plant) {
    plant->record = record;
    plant->reset(base0, q0);  // where the controller starts
    plant_kin = std::make_unique<kinematics::NancyKinematics>();
  }
  double t_next = 0;  // operator time of the next packet
  const double t_last = T + kTailStill + 1e-9;
  std::uint32_t reselections_before = 0;
  typename C::Output out;
  const int ticks = sessionTicks(demo, dm);
  std::uint32_t fallbacks_before = 0;
  bool predicted_once = false;
  double restart_end = -1;
  std::vector<std::uint8_t> fb(link::kFeedbackPacketBytes);
  for (int j = 0; j <= ticks; ++j) {
    const double now = j * kTick;
    const std::int64_t now_ns = static_cast<std::int64_t>(j) * (kNs / 100);
    // ---- the operator: feedback that has arrived, then the packets sent by now ----
    for (; t_next <= t_last && t_next <= now; t_next += kPacketPeriod) {
      const double t = t_next;
      while (!back.empty() && back.begin()->first <= t) {
        (void)operator_side.receive(back.begin()->second.data(), back.begin()->second.size(),
                                    static_cast<std::int64_t>(std::llround(back.begin()->first * 1e9)));
        back.erase(back.begin());
      }
      link::Packet<kChannels> p;
      p.sequence = seq++;
      p.operator_time_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
      const ChannelVector y = operatorAt(demo, t);
      for (int c = 0; c < kChannels; ++c) p.channels[c] = y[c];
      p.echo = operator_side.echo();
      std::vector<std::uint8_t> b(link::packetBytes(kChannels));
      (void)link::encode(p, key, b.data(), b.size());
      const DatagramFate fate = drawDatagramFate(rng, dm);
      if (fate.lost) continue;
      if (t >= true_start && (run.first_arrival_after_start < 0 || t + fate.tau < run.first_arrival_after_start))
        run.first_arrival_after_start = t + fate.tau;
      net.emplace(arrival(t + fate.tau), b);
      if (fate.duplicated) net.emplace(arrival(t + fate.tau + fate.duplicate_extra), b);
    }
    while (!net.empty() && net.begin()->first <= now) {
      (void)ctl->receive(net.begin()->second.data(), net.begin()->second.size(), static_cast<std::int64_t>(std::llround(net.begin()->first * 1e9)));
      net.erase(net.begin());
    }
    (void)ctl->tick(now_ns, out);
    if (plant) {  // the commands are the plant's set points; its posture is the executed one
      plant->step(out.q);
      (void)plant_kin->update(plant->base(), plant->q());
      run.simulated.push_back(channelsOf<kinematics::NancyRobot>(*plant_kin, plant->q(), joint_of));
    }
    // ---- the robot's feedback, through the return path's own delay model ----
    if (ctl->feedback(now_ns, fb.data(), fb.size()) == fb.size()) {
      const double tau = std::max(0.0, dm.trueTauB() + dm.tau_b_link_std * rng_b.normal());
      if (!(rng_b.uniform() < dm.loss)) back.emplace(now + tau, fb);
    }
    if (run.first_echo_time < 0 && ctl->tauBEstimator().counters().accepted > 0) run.first_echo_time = now;
    if (compensation) {
      run.tau_b_s.push_back(out.tau_b_s);
      run.tau_b_measured.push_back(out.tau_b_measured);
    }
    run.reference.push_back(out.reference);
    run.newest.push_back(out.newest);
    run.q.push_back(out.q);
    if (run.first_packet_tick < 0 && out.packets > 0) run.first_packet_tick = j;
    run.max_jump = std::max(run.max_jump, out.jump);
    const bool restarted = ctl->prompCounters().reselections > reselections_before;
    if (restarted) {
      reselections_before = ctl->prompCounters().reselections;
      if (ctl->engine().motionDuration() > 0 && now + s.tau_b_s - ctl->engine().motionStart() > 0.5 * ctl->engine().motionDuration()) {
        ++run.restarts_late;
        run.max_jump_late = std::max(run.max_jump_late, out.jump);
      }
    }
    run.executed.push_back(channelsOf<kinematics::NancyRobot>(ctl->ik().kinematics(), ctl->ik().q(), joint_of));
    if (out.ik_status != ik::Status::kOk) ++run.held;
    run.min_distance = std::min(run.min_distance, out.min_distance);
    if (out.task >= 0 && run.recognised.empty() && ctl->engine().taskFinal()) run.recognised = names[out.task];
    if (run.onset_time < 0 && ctl->engine().mode() != promp::Mode::kIdle) run.onset_time = now;
    if (compensation) {  // the phase split of the gap to the floor (phases.hpp)
      if (restarted && (out.mode == Mode::kBlendingIn || out.mode == Mode::kPredicting)) restart_end = now + out.transition_remaining_s;
      Phase ph = Phase::kAfter;
      if (out.mode == Mode::kBlendingIn) ph = Phase::kBlendIn;
      else if (out.mode == Mode::kPredicting) ph = now < restart_end ? Phase::kRestart : Phase::kPredicting;
      else if (out.mode == Mode::kBlendingOut) ph = Phase::kBlendOut;
      else if (!predicted_once && out.mode != Mode::kHolding) ph = run.onset_time < 0 ? Phase::kBeforeOnset : Phase::kDetected;
      predicted_once = predicted_once || ph == Phase::kBlendIn;
      run.phase.push_back(static_cast<unsigned char>(ph));
    }
    if (ctl->prompCounters().fallbacks > fallbacks_before) {
      fallbacks_before = ctl->prompCounters().fallbacks;
      if (run.fallback_time < 0) run.fallback_time = now;
    }
    if (run.fallback_time >= 0 && run.settled_time < 0 && out.mode == Mode::kDelayed && !out.transition_active) run.settled_time = now;
    if (stats && compensation) {
      stats->tick_us.push_back(out.times.total_us);
      const double st[5] = {out.times.link_us, out.times.promp_us, out.times.blend_us, out.times.ik_us, out.times.total_us};
      for (int i = 0; i < 5; ++i) stats->stage[i].add(st[i]);
    }
  }
  run.fallbacks = static_cast<int>(ctl->prompCounters().fallbacks);
  run.tau_b_counters = ctl->tauBEstimator().counters();
  run.tau_b_ntp_s = static_cast<double>(ctl->tauBEstimator().ntpEstimateNs()) * 1e-9;
  if (plant) {
    run.plant = plant->metrics();
    run.samples = plant->samples();
  }
  if (stats && compensation) {
    stats->overruns += ctl->overruns();
    stats->ticks += ctl->ticks();
    stats->dropped += ctl->linkCounters().dropped();
    stats->late += ctl->linkCounters().late;
    stats->received += ctl->linkCounters().received;
    stats->promp_late_used += ctl->prompCounters().late;
    stats->delivered += ctl->linkCounters().delivered + ctl->linkCounters().late_delivered;  // in order and late: all reach the controller
  }
  return run;
}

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

double handRms(const ChannelVector& rms) { return std::sqrt(rms.segment<3>(kRHandX).squaredNorm() / 3.0); }

}  // namespace

const std::vector<ReportChannel>& reportChannels() {
  static const std::vector<ReportChannel> c = {
      {kNeckYaw, "head yaw", 1.0, "rad"},          {kTorsoPitch, "torso pitch", 1.0, "rad"},
      {kTorsoRoll, "torso roll", 1.0, "rad"},      {kTorsoYaw, "torso yaw", 1.0, "rad"},
      {kRShoulderYaw, "r. shoulder yaw", 1.0, "rad"}, {kRElbow, "r. elbow", 1.0, "rad"},
      {kRWristProsup, "r. wrist prosup.", 1.0, "rad"}, {kRHandX, "r. hand x", 100.0, "cm"},
      {kRHandY, "r. hand y", 100.0, "cm"},         {kRHandZ, "r. hand z", 100.0, "cm"},
      {kComX, "CoM x", 100.0, "cm"},               {kComY, "CoM y", 100.0, "cm"},
      {kWaistZ, "waist z", 100.0, "cm"}};
  return c;
}

template <class Sizes>
std::vector<MotionReport> replay(const promp::PrimitiveSet<Sizes>& set, const char* const* names,
                                 const std::vector<std::pair<DemoInfo, Demonstration>>& tests, const ReplayOptions& o,
                                 ReplayStats& stats, Trace* trace) {
  std::vector<MotionReport> reports;
  int k = 0;
  for (const auto& [info, demo] : tests) {
    if (o.progress) std::fprintf(stderr, "\r[replay %d/%zu] %-48s", k + 1, tests.size(), info.file.c_str());
    const bool traced = trace && k == o.trace_index;
    const Run comp = runOnce(set, names, demo, o.delay, true, &stats, o.plant, traced);
    const Run none = runOnce(set, names, demo, o.delay, false, nullptr, o.plant);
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
        perfect[j] = from >= 0 && now >= from ? operatorAt(demo, now + o.delay.trueTauB()) : none.reference[j];
      }
      return perfect;
    };
    auto floorFrom = [&](double from) { return rmsOver(demo, perfectFrom(from), o.delay.trueTauB()); };
    const double promp_hold = static_cast<double>(replaySettings<Sizes>(o.delay, true).receiver.hold_ns) * 1e-9;
    const double former_hold = std::min(0.25, 2.0 * o.delay.sigma());
    const double detect = comp.onset_time >= 0 ? comp.onset_time - promp_hold : -1;
    r.rms_floor = floorFrom(comp.onset_time);
    r.rms_floor_unavoidable = floorFrom(comp.first_arrival_after_start);
    r.rms_floor_detect = floorFrom(detect);
    r.rms_floor_hold = floorFrom(detect >= 0 ? detect + former_hold : -1);
    {  // + the smoothness: the perfect predictor entered from the delayed reference at detection
       // through the controller's own transition (limits of replaySettings): what the blend-in costs
       // even with a perfect prediction
      const auto cs = replaySettings<Sizes>(o.delay, true);
      Transition<kChannels> tr;
      int group[kChannels];
      TransitionLimits limits[kChannels];
      for (int c = 0; c < kChannels; ++c) {
        group[c] = c >= kLHandX && c <= kLHandZ ? 0 : (c >= kRHandX && c <= kRHandZ ? 1 : -1);
        limits[c] = kChannelTable[c].kind == ChannelKind::kCartesian ? cs.cartesian_transition : cs.postural_transition;
      }
      tr.init(group, limits);
      const std::vector<ChannelVector> perfect = perfectFrom(detect);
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
      r.rms_floor_smooth = rmsOver(demo, smooth, o.delay.trueTauB());
    }
    r.phases = splitByPhase(demo, comp.phase, comp.reference, none.reference, perfectFrom(detect), o.delay.trueTauB(), kTick);
    r.rms_nocomp_newest = rmsOver(demo, none.newest, o.delay.trueTauB());
    {  // smoothness from the first packet on
      scoreSmoothness(r, demo, {&comp.reference, &comp.executed, &comp.q}, {&none.reference, &none.executed, &none.q},
                      static_cast<std::size_t>(std::max(0, comp.first_packet_tick)));
      r.max_jump = comp.max_jump;
      r.max_jump_late = comp.max_jump_late;
      r.restarts_late = comp.restarts_late;
    }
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
    if (traced) {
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
    reports.push_back(r);
    ++k;
  }
  if (o.progress) std::fprintf(stderr, "\r%-70s\r", "");
  return reports;
}

template std::vector<MotionReport> replay<generated::multiple_tasks::Sizes>(
    const promp::PrimitiveSet<generated::multiple_tasks::Sizes>&, const char* const*,
    const std::vector<std::pair<DemoInfo, Demonstration>>&, const ReplayOptions&, ReplayStats&, Trace*);
template std::vector<MotionReport> replay<SmallSizes>(const promp::PrimitiveSet<SmallSizes>&, const char* const*,
                                                      const std::vector<std::pair<DemoInfo, Demonstration>>&,
                                                      const ReplayOptions&, ReplayStats&, Trace*);

std::pair<DemoInfo, Demonstration> changeOfMind(const std::pair<DemoInfo, Demonstration>& src, double switch_fraction) {
  auto [info, d] = src;
  info.scenario = "change_of_mind";
  info.file = info.file + " (changes mind at " + std::to_string(static_cast<int>(100 * switch_fraction)) + "%)";
  const std::size_t n = d.reference.size();
  const std::size_t s = static_cast<std::size_t>(switch_fraction * static_cast<double>(n));
  const ChannelVector at = d.reference[s];
  // From the switch on, the right hand leaves the primitive: 2 s minimum-jerk
  // move 20 cm up and 15 cm outwards, then stays there.
  const Eigen::Vector3d away(0.05, 0.15, 0.20);
  for (std::size_t i = s; i < n; ++i) {
    const double u = std::min(1.0, static_cast<double>(i - s) * kTick / 2.0);
    const double m = u * u * u * (10 - 15 * u + 6 * u * u);
    ChannelVector y = d.reference[i];
    y.segment<3>(kRHandX) = at.segment<3>(kRHandX) + m * away;
    d.reference[i] = y;
  }
  // The operator then stays there for 4 s (time for the fall-back to settle).
  for (int k = 0; k < 400; ++k) {
    d.time.push_back(d.time.back() + kTick);
    d.reference.push_back(d.reference.back());
    if (!d.joints.empty()) d.joints.push_back(d.joints.back());
  }
  return {info, d};
}

// Trains a one-task family in memory and fills the runtime tables.
std::unique_ptr<promp::PrimitiveSet<SmallSizes>> trainOneTaskSet(const std::string& dir, const std::string& dataset,
                                                                 std::vector<std::string>& names) {
  namespace pt = promp::training;
  const pt::Spec spec = pt::parseSpec(dir + "/" + dataset + ".spec");
  const pt::TrainedSet t = pt::trainSet(spec, pt::loadDemos(spec, dir));
  if (t.tasks.size() != 1 || t.basis != 25 || static_cast<int>(t.trajectories.size()) != controller::kChannels ||
      t.stdSamples != 101 || t.maxObservations != 200 || t.horizon != 100 || t.maxAlphas > 10)
    throw codegen::CodegenError(dir + "/" + dataset + ".spec: the replay's in-memory set needs 1 task, m = 25, 20 trajectories");
  auto set = std::make_unique<promp::PrimitiveSet<SmallSizes>>();
  set->basisWidth = t.basisWidth;
  set->handCount = static_cast<int>(t.handDims.size() / 3);
  for (std::size_t i = 0; i < t.handDims.size(); ++i) set->handDims[i] = t.handDims[i];
  const pt::TrainedTask& k = t.tasks[0];
  set->meanDuration[0] = k.meanDuration;
  set->alphaCount[0] = static_cast<int>(k.alphas.size());
  for (std::size_t a = 0; a < k.alphas.size(); ++a) set->alphas[0][a] = k.alphas[a];
  for (int n = 0; n < controller::kChannels; ++n) {
    for (int m = 0; m < 25; ++m) set->meanWeights[0][n][m] = k.mean[static_cast<std::size_t>(n)][m];
    for (int i = 0; i < 25; ++i)
      for (int j = 0; j < 25; ++j) set->covWeights[0][n][i * 25 + j] = k.cov[static_cast<std::size_t>(n)](i, j);
    for (int s = 0; s < 101; ++s) set->phaseStd[0][n][s] = k.phaseStd[static_cast<std::size_t>(n)][s];
  }
  names = {k.name};
  return set;
}

std::vector<std::pair<DemoInfo, Demonstration>> loadDatasetSplit(const std::string& dir, const std::string& dataset, const std::string& split) {
  const std::string manifest = dir + "/manifest.csv";
  std::ifstream in(manifest);
  if (!in) throw codegen::CodegenError(manifest + ": not found (build the 'datasets' target, or pass --data)");
  std::string line;
  std::getline(in, line);
  std::vector<std::pair<DemoInfo, Demonstration>> out;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    if (f.size() < 7 || f[0] != dataset || f[1] != split) continue;
    DemoInfo info{f[0], f[1], f[2], f[3], std::stoi(f[4]), f[5], std::stod(f[6])};
    Demonstration d = readDemo(dir + "/" + info.file);
    d.name = info.file;  // relative: the motion's network seed must not depend on where the datasets are
    out.push_back({info, std::move(d)});
  }
  if (out.empty()) throw codegen::CodegenError(manifest + ": no " + split + " motions of dataset '" + dataset + "'");
  return out;
}

ReplayTiming replayTiming() { return {kTick, kPacketPeriod, kTailStill}; }

kinematics::Pose standingBase(const ik::NancyIk::JointVector& q) {
  namespace gen = generated::icub_nancy01;
  auto k = std::make_unique<kinematics::NancyKinematics>();
  (void)k->update(kinematics::Pose{}, ik::homePosture());
  const kinematics::Pose home_sole = k->framePose(gen::kFrameLeftSole);
  (void)k->update(kinematics::Pose{}, q);
  const kinematics::Pose& sole = k->framePose(gen::kFrameLeftSole);  // in the base frame
  kinematics::Pose b;
  b.R = home_sole.R * sole.R.transpose();
  b.p = home_sole.p - b.R * sole.p;
  return b;
}

ChannelVector operatorReferenceAt(const Demonstration& d, double t) { return operatorAt(d, t); }

std::vector<double> packetTimes(const Demonstration& d) {
  // The same floating-point accumulation as runOnce's packet loop.
  std::vector<double> times;
  const double T = d.time.back();
  for (double t = 0; t <= T + kTailStill + 1e-9; t += kPacketPeriod) times.push_back(t);
  return times;
}

unsigned long long motionSeed(const DelayModel& dm, const std::string& motion_name) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a: the same on every platform and standard library
  for (const unsigned char c : motion_name) h = (h ^ c) * 1099511628211ull;
  return dm.seed ^ h;
}

DatagramFate drawDatagramFate(Rng& rng, const DelayModel& dm) {
  DatagramFate f;
  f.tau = std::max(0.0, dm.tau_f + dm.sigma() * rng.normal());
  f.lost = rng.uniform() < dm.loss;
  if (f.lost) return f;
  f.duplicated = rng.uniform() < dm.duplicate;
  if (f.duplicated) f.duplicate_extra = 0.005 * rng.uniform();
  return f;
}

double sessionEnd(const Demonstration& d, const DelayModel& dm) { return d.time.back() + kTailStill + dm.tau_f + std::max(dm.tau_b, dm.trueTauB()) + 0.5; }

int sessionTicks(const Demonstration& d, const DelayModel& dm) { return static_cast<int>(std::ceil(sessionEnd(d, dm) / kTick)); }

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

Eigen::Vector3d handFloorRatio(const std::vector<MotionReport>& reports) { return handRatioOf(reports, &MotionReport::rms_floor); }

void scoreSmoothness(MotionReport& r, const Demonstration& demo, const RunSeries& comp, const RunSeries& none, std::size_t from) {
  auto hand = [](const std::vector<ChannelVector>& v, int c0) {
    std::vector<Eigen::Vector3d> x(v.size());
    for (std::size_t j = 0; j < v.size(); ++j) x[j] = v[j].segment<3>(c0);
    return x;
  };
  std::vector<ChannelVector> op(comp.reference->size());
  for (std::size_t j = 0; j < op.size(); ++j) op[j] = operatorAt(demo, static_cast<double>(j) * kTick);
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

namespace {
struct Agg {
  double mean = 0, std = 0;
};
Agg agg(const std::vector<double>& v) {
  Agg a;
  if (v.empty()) return a;
  for (double x : v) a.mean += x;
  a.mean /= static_cast<double>(v.size());
  for (double x : v) a.std += (x - a.mean) * (x - a.mean);
  a.std = std::sqrt(a.std / static_cast<double>(v.size()));
  return a;
}
std::string groupOf(const MotionReport& r) {
  if (r.info.dataset == "multiple_tasks") {
    if (r.info.task.rfind("bottle", 0) == 0) return "bottle (" + r.info.scenario + ")";
    return "box handling";
  }
  return r.info.scenario.rfind("scenario", 0) == 0 ? r.info.scenario : r.info.dataset;
}
}  // namespace

static double medianOf(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
static double maxOf(const std::vector<double>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }

// Smoothness block of one group of motions: median / worst over the motions.
static std::string smoothnessBlock(const std::vector<const MotionReport*>& rs) {
  std::ostringstream o;
  char line[512];
  o << "smoothness from the first packet (step per 10 ms tick; speed over 20 ms, acceleration and jerk over 50 ms;\n"
       "central differences of the hand position), median / worst over motions:\n";
  std::snprintf(line, sizeof line, "%-26s %15s %15s %17s %17s %12s\n", "series", "step [mm]", "speed [m/s]", "accel [m/s^2]", "jerk [m/s^3]",
                "ticks > 5 mm");
  o << line;
  const struct {
    const char* label;
    Smoothness (MotionReport::*member)[2];
  } series[] = {{"operator", &MotionReport::op},
                {"commanded (compensation)", &MotionReport::cmd_comp},
                {"commanded (none)", &MotionReport::cmd_none},
                {"executed (compensation)", &MotionReport::exec_comp},
                {"executed (none)", &MotionReport::exec_none}};
  for (int h = 1; h >= 0; --h) {
    for (const auto& s : series) {
      std::vector<double> step, speed, accel, jerk;
      int over = 0;
      for (const auto* r : rs) {
        const Smoothness& m = (r->*s.member)[h];
        step.push_back(1000 * m.step);
        speed.push_back(m.speed);
        accel.push_back(m.accel);
        jerk.push_back(m.jerk);
        over += m.ticks_over;
      }
      std::snprintf(line, sizeof line, "%-2s %-23s %6.2f / %6.2f %6.3f / %6.3f %7.2f / %7.2f %7.1f / %7.1f %12d\n", h ? "r." : "l.",
                    s.label, medianOf(step), maxOf(step), medianOf(speed), maxOf(speed), medianOf(accel), maxOf(accel), medianOf(jerk),
                    maxOf(jerk), over);
      o << line;
    }
  }
  for (int comp = 1; comp >= 0; --comp) {
    std::vector<double> ratio;
    for (const auto* r : rs) {
      const double op = std::max(r->op[1].accel, r->op[0].accel);
      const auto& c = comp ? r->cmd_comp : r->cmd_none;
      ratio.push_back(op > 0 ? std::max(c[1].accel, c[0].accel) / op : 0);
    }
    std::snprintf(line, sizeof line, "commanded hand peak acceleration / the operator's (%s): median %.2f, worst %.2f\n",
                  comp ? "compensation" : "none", medianOf(ratio), maxOf(ratio));
    o << line;
  }
  std::vector<double> jc, jn, jump, jump_late;
  int vc = 0, vn = 0, late = 0;
  for (const auto* r : rs) {
    jc.push_back(r->joint_step_ratio_comp);
    jn.push_back(r->joint_step_ratio_none);
    vc += r->joint_violations_comp;
    vn += r->joint_violations_none;
    jump.push_back(1000 * r->max_jump);
    jump_late.push_back(1000 * r->max_jump_late);
    late += r->restarts_late;
  }
  std::snprintf(line, sizeof line,
                "joint commands: largest step / (velocity limit x 10 ms) %.4f (compensation), %.4f (none); ticks above the limit: %d, %d\n",
                maxOf(jc), maxOf(jn), vc, vn);
  o << line;
  std::snprintf(line, sizeof line,
                "transitions: largest reference jump absorbed (hands) median %.1f mm, worst %.1f mm; (task, alpha) restarts past half "
                "the motion: %d (largest jump %.1f mm), each blended, none sent as a step\n",
                medianOf(jump), maxOf(jump), late, maxOf(jump_late));
  o << line;
  return o.str();
}
namespace {
// The paper's Table S2 layout: the 13 channels as rows; box handling and
// bottle reaching side by side, each with compensation / no compensation (RMS
// of what the operator sees against their own reference, mean +- std over the
// motions of the group). Box handling: every primitive that is not a bottle
// reach (pick/place, PutasideBox); bottle reaching: bottle_*.
std::string formatTableS2(const std::vector<MotionReport>& reports) {
  std::vector<const MotionReport*> box, bottle;
  for (const auto& r : reports) (r.info.task.rfind("bottle", 0) == 0 ? bottle : box).push_back(&r);
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "\n== Table S2 layout ==  RMS of what the operator sees, mean +- std over motions\n%-17s %-4s | %-37s | %-37s\n",
                "", "", ("box handling (" + std::to_string(box.size()) + " motions)").c_str(),
                ("bottle reaching (" + std::to_string(bottle.size()) + " motions)").c_str());
  o << line;
  std::snprintf(line, sizeof line, "%-17s %-4s | %18s %18s | %18s %18s\n", "channel", "unit", "compensation", "no compensation",
                "compensation", "no compensation");
  o << line;
  auto cell = [](const std::vector<const MotionReport*>& g, const ReportChannel& c, bool comp) {
    char b[32];
    if (g.empty()) return std::string(18 - 1, ' ') + "-";
    std::vector<double> v;
    for (const auto* r : g) v.push_back((comp ? r->rms_comp : r->rms_nocomp)[c.channel] * c.scale);
    const Agg a = agg(v);
    std::snprintf(b, sizeof b, "%8.3f +- %6.3f", a.mean, a.std);
    return std::string(b);
  };
  for (const ReportChannel& c : reportChannels()) {
    std::snprintf(line, sizeof line, "%-17s %-4s | %s %s | %s %s\n", c.label, c.unit, cell(box, c, true).c_str(), cell(box, c, false).c_str(),
                  cell(bottle, c, true).c_str(), cell(bottle, c, false).c_str());
    o << line;
  }
  return o.str();
}
}  // namespace
std::string reportGroup(const MotionReport& r) { return groupOf(r); }

std::string formatReport(const std::string& title, const std::vector<MotionReport>& reports, const DelayModel& dm) {
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%s: %zu test motions, tau_f,D = %.0f ms, sigma = %.0f ms, tau_b = %.0f ms\n", title.c_str(),
                reports.size(), dm.tau_f * 1000, dm.sigma() * 1000, dm.tau_b * 1000);
  o << line;
  if (dm.tau_b_link >= 0 || dm.measure_tau_b) {
    double first = 0, first_echo = 0, err = 0, fin_lo = 1e9, fin_hi = -1e9, ntp_lo = 1e9, ntp_hi = -1e9;
    std::uint64_t acc = 0, drop = 0;
    int never = 0;
    for (const auto& r : reports) {
      if (r.tau_b_measured_from < 0) ++never;
      first = std::max(first, r.tau_b_measured_from);
      first_echo = std::max(first_echo, r.first_echo);
      err = std::max(err, r.tau_b_max_err_after_2s);
      fin_lo = std::min(fin_lo, r.tau_b_final);
      fin_hi = std::max(fin_hi, r.tau_b_final);
      ntp_lo = std::min(ntp_lo, r.tau_b_ntp);
      ntp_hi = std::max(ntp_hi, r.tau_b_ntp);
      acc += r.echoes_accepted;
      drop += r.echoes_dropped;
    }
    std::snprintf(line, sizeof line,
                  "tau_b: true return delay %.0f ms (std %.0f ms), robot configured %.0f ms, %s; in use at the end %.1f-%.1f ms, "
                  "max |tau_b in use - true| from 2 s after the first echo on %.1f ms (first echo at %.2f s at the latest), measurement in use from %.2f s at the latest (%d motions never); "
                  "NTP-style RTT/2 %.1f-%.1f ms; echoes accepted %llu, dropped %llu\n",
                  dm.trueTauB() * 1000, dm.tau_b_link_std * 1000, dm.tau_b * 1000,
                  dm.measure_tau_b ? "measured over the feedback channel" : (dm.estimate_tau_b ? "median of tau_f" : "configured"),
                  fin_lo * 1000, fin_hi * 1000, err * 1000, first_echo, first, never, ntp_lo * 1000, ntp_hi * 1000,
                  static_cast<unsigned long long>(acc), static_cast<unsigned long long>(drop));
    o << line;
  }
  std::map<std::string, std::vector<const MotionReport*>> groups;
  for (const auto& r : reports) groups[groupOf(r)].push_back(&r);
  groups["all"] = {};
  for (const auto& r : reports) groups["all"].push_back(&r);
  for (const auto& [g, rs] : groups) {
    std::snprintf(line, sizeof line, "\n== %s (%zu motions) ==  RMS of what the operator sees, mean +- std over motions\n", g.c_str(), rs.size());
    o << line;
    std::snprintf(line, sizeof line, "%-17s %-4s %17s %17s %7s | %17s %17s\n", "channel", "unit", "compensation", "no compensation",
                  "ratio", "executed (comp.)", "executed (none)");
    o << line;
    for (const ReportChannel& c : reportChannels()) {
      std::vector<double> a, b, ea, eb;
      for (const auto* r : rs) {
        a.push_back(r->rms_comp[c.channel] * c.scale);
        b.push_back(r->rms_nocomp[c.channel] * c.scale);
        ea.push_back(r->rms_exec_comp[c.channel] * c.scale);
        eb.push_back(r->rms_exec_nocomp[c.channel] * c.scale);
      }
      const Agg A = agg(a), B = agg(b), EA = agg(ea), EB = agg(eb);
      std::snprintf(line, sizeof line, "%-17s %-4s %8.3f +- %6.3f %8.3f +- %6.3f %7.2f | %8.3f +- %6.3f %8.3f +- %6.3f\n", c.label, c.unit,
                    A.mean, A.std, B.mean, B.std, B.mean > 0 ? A.mean / B.mean : 0.0, EA.mean, EA.std, EB.mean, EB.std);
      o << line;
    }
    o << smoothnessBlock(rs);
  }
  int recognised_ok = 0, fallbacks = 0;
  for (const auto& r : reports) {
    if (r.recognised == r.info.task) ++recognised_ok;
    fallbacks += r.fallbacks > 0;
  }
  std::snprintf(line, sizeof line, "\nrecognised as the right primitive: %d of %zu motions; fall-backs in %d motions\n", recognised_ok,
                reports.size(), fallbacks);
  o << line;
  const Eigen::Vector3d ratio = handRatio(reports);
  std::snprintf(line, sizeof line, "right hand RMS ratio compensated / uncompensated (mean over motions): x %.3f  y %.3f  z %.3f\n",
                ratio.x(), ratio.y(), ratio.z());
  o << line;
  const Eigen::Vector3d newest = handRatioOf(reports, &MotionReport::rms_nocomp_newest);
  std::snprintf(line, sizeof line,
                "baselines: plain delayed teleoperation through the jitter buffer (the 'no compensation' column) vs the newest packet "
                "(no jitter buffer): newest / jitter buffer x %.3f  y %.3f  z %.3f\n",
                newest.x(), newest.y(), newest.z());
  o << line;
  const Eigen::Vector3d fu = handRatioOf(reports, &MotionReport::rms_floor_unavoidable);
  const Eigen::Vector3d fd = handRatioOf(reports, &MotionReport::rms_floor_detect);
  const Eigen::Vector3d fh = handRatioOf(reports, &MotionReport::rms_floor_hold);
  const Eigen::Vector3d fs = handRatioOf(reports, &MotionReport::rms_floor_smooth);
  const Eigen::Vector3d floor = handFloorRatio(reports);
  o << "floors of that ratio, a perfect predictor from ...\n";
  const struct {
    const char* label;
    const Eigen::Vector3d* v;
  } floors[] = {{"the first packet after the true start arrives (unavoidable)", &fu},
                {"+ this robot's onset detection, zero hold", &fd},
                {"+ the former 0.2 s reorder hold", &fh},
                {"+ detection, entered through the transition limits (smooth)", &fs},
                {"the onset as this run's controller detected it", &floor}};
  for (const auto& f : floors) {
    std::snprintf(line, sizeof line, "  %-62s x %.3f  y %.3f  z %.3f\n", f.label, f.v->x(), f.v->y(), f.v->z());
    o << line;
  }
  std::snprintf(line, sizeof line,
                "compensated / floor: x %.2f y %.2f z %.2f times the detection floor, x %.2f y %.2f z %.2f times the unavoidable floor\n",
                ratio.x() / fd.x(), ratio.y() / fd.y(), ratio.z() / fd.z(), ratio.x() / fu.x(), ratio.y() / fu.y(), ratio.z() / fu.z());
  o << line;
  std::snprintf(line, sizeof line, "compensated / smooth detection floor: x %.2f y %.2f z %.2f\n", ratio.x() / fs.x(), ratio.y() / fs.y(),
                ratio.z() / fs.z());
  o << line;
  {
    std::vector<const PhaseSplit*> splits;
    for (const auto& r : reports) splits.push_back(&r.phases);
    o << phaseBlock(splits);
  }
  o << formatTableS2(reports);
  return o.str();
}

std::string reportCsv(const std::vector<MotionReport>& reports) {
  std::ostringstream o;
  o << "dataset,split,task,scenario,file,recognised,fallbacks,held_ticks,min_distance_m";
  o << ",op_r_step_m,op_r_accel,cmd_comp_r_step_m,cmd_comp_r_speed,cmd_comp_r_accel,cmd_comp_r_jerk,cmd_comp_r_ticks_over_5mm"
       ",cmd_none_r_step_m,cmd_none_r_accel,exec_comp_r_step_m,exec_comp_r_accel,joint_step_ratio_comp,joint_step_ratio_none"
       ",max_jump_m,restarts_late";
  for (const ReportChannel& c : reportChannels()) {
    const std::string n = std::string(kChannelTable[c.channel].name);
    o << ",comp_" << n << ",nocomp_" << n << ",exec_comp_" << n << ",exec_nocomp_" << n;
  }
  o << "\n";
  for (const auto& r : reports) {
    o << r.info.dataset << "," << r.info.split << "," << r.info.task << "," << r.info.scenario << "," << r.info.file << ","
      << r.recognised << "," << r.fallbacks << "," << r.held_ticks << "," << r.min_distance;
    o << "," << r.op[1].step << "," << r.op[1].accel << "," << r.cmd_comp[1].step << "," << r.cmd_comp[1].speed << ","
      << r.cmd_comp[1].accel << "," << r.cmd_comp[1].jerk << "," << r.cmd_comp[1].ticks_over << "," << r.cmd_none[1].step << ","
      << r.cmd_none[1].accel << "," << r.exec_comp[1].step << "," << r.exec_comp[1].accel << "," << r.joint_step_ratio_comp << ","
      << r.joint_step_ratio_none << "," << r.max_jump << "," << r.restarts_late;
    for (const ReportChannel& c : reportChannels())
      o << "," << r.rms_comp[c.channel] << "," << r.rms_nocomp[c.channel] << "," << r.rms_exec_comp[c.channel] << ","
        << r.rms_exec_nocomp[c.channel];
    o << "\n";
  }
  return o.str();
}

std::string traceCsv(const Trace& tr) {
  std::ostringstream o;
  o << "t_s";
  for (const char* series : {"ideal", "delayed", "compensated", "executed"})
    for (int c = 0; c < kChannels; ++c) o << ',' << series << '_' << kChannelTable[c].name;
  o << '\n';
  char buf[32];
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.2f", tr.t[i]);
    o << buf;
    for (const auto* s : {&tr.ideal, &tr.delayed, &tr.compensated, &tr.executed})
      for (int c = 0; c < kChannels; ++c) {
        std::snprintf(buf, sizeof buf, ",%.6g", (*s)[i][c]);
        o << buf;
      }
    o << '\n';
  }
  return o.str();
}

std::string svgPlot(const Trace& tr, const std::string& title, double tau_b) {
  std::ostringstream o;
  const int W = 900, Hp = 200, top = 40, left = 60, gap = 30, panels = 4;
  const int channels[3] = {kRHandX, kRHandY, kRHandZ};
  const char* labels[panels] = {"right hand x [cm]", "right hand y [cm]", "right hand z [cm]",
                                "right hand speed [m/s] (over one 10 ms sample)"};
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << top + panels * (Hp + gap) + 20
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
  o << "<text x='" << left << "' y='20' font-size='14'>" << title << " (what the operator sees; tau_b = " << tau_b * 1000 << " ms)</text>\n";
  if (tr.t.empty()) return o.str() + "</svg>\n";
  const double t0 = tr.t.front(), t1 = tr.t.back();
  const std::vector<ChannelVector>* series[3] = {&tr.ideal, &tr.delayed, &tr.compensated};
  auto value = [&](int p, const std::vector<ChannelVector>& s, std::size_t i) {
    if (p < 3) return s[i][channels[p]] * 100;
    if (i == 0) return 0.0;
    return (s[i].segment<3>(kRHandX) - s[i - 1].segment<3>(kRHandX)).norm() / std::max(1e-9, tr.t[i] - tr.t[i - 1]);
  };
  for (int p = 0; p < panels; ++p) {
    double lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < tr.t.size(); ++i)
      for (const auto* s : series) {
        lo = std::min(lo, value(p, *s, i));
        hi = std::max(hi, value(p, *s, i));
      }
    if (p == 3) lo = 0;
    if (hi - lo < 1e-6) hi = lo + 1;
    const int y0 = top + p * (Hp + gap);
    auto X = [&](double t) { return left + (W - left - 20) * (t - t0) / (t1 - t0); };
    auto Y = [&](double v) { return y0 + Hp - Hp * (v - lo) / (hi - lo); };
    o << "<rect x='" << left << "' y='" << y0 << "' width='" << W - left - 20 << "' height='" << Hp << "' fill='none' stroke='#999'/>\n";
    o << "<text x='" << left + 5 << "' y='" << y0 + 14 << "'>" << labels[p] << "  [" << lo << ", " << hi << "]</text>\n";
    const char* colors[3] = {"black", "#d62728", "#1f77b4"};
    for (int k = 0; k < 3; ++k) {
      o << "<polyline fill='none' stroke='" << colors[k] << "' stroke-width='" << (k == 0 ? 2 : 1.5) << "' points='";
      for (std::size_t i = 0; i < tr.t.size(); i += (p == 3 ? 1 : 2)) o << X(tr.t[i]) << "," << Y(value(p, *series[k], i)) << " ";
      o << "'/>\n";
    }
  }
  const int ly = top + panels * (Hp + gap) + 5;
  o << "<text x='" << left << "' y='" << ly << "'><tspan fill='black'>ideal (operator)</tspan>   <tspan fill='#d62728'>delayed (no "
    << "compensation)</tspan>   <tspan fill='#1f77b4'>compensated (prescient)</tspan>   time axis " << t0 << "-" << t1 << " s</text>\n";
  return o.str() + "</svg>\n";
}

std::string svgHistogram(const std::vector<double>& v, const std::string& title) {
  std::ostringstream o;
  const int W = 700, H = 300, left = 60, bins = 50;
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  const double hi = s.empty() ? 1 : s[std::min(s.size() - 1, static_cast<std::size_t>(0.999 * s.size()))];
  std::vector<int> h(bins, 0);
  for (double x : v) h[static_cast<std::size_t>(std::min(bins - 1.0, std::floor(x / hi * bins)))]++;
  const int mx = *std::max_element(h.begin(), h.end());
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H + 60 << "' font-family='sans-serif' font-size='12'>\n"
    << "<rect width='100%' height='100%' fill='white'/>\n<text x='" << left << "' y='20' font-size='14'>" << title << "</text>\n";
  for (int b = 0; b < bins; ++b) {
    const double bh = mx ? static_cast<double>(H - 40) * h[b] / mx : 0;
    o << "<rect x='" << left + b * (W - left - 20) / bins << "' y='" << 30 + (H - 40) - bh << "' width='" << (W - left - 20) / bins - 1
      << "' height='" << bh << "' fill='#1f77b4'/>\n";
  }
  const double med = s.empty() ? 0 : s[s.size() / 2];
  o << "<text x='" << left << "' y='" << H + 10 << "'>0 us</text><text x='" << W - 120 << "' y='" << H + 10 << "'>" << hi
    << " us (p99.9)</text>\n<text x='" << left << "' y='" << H + 35 << "'>" << v.size() << " ticks, median " << med << " us, max "
    << (s.empty() ? 0 : s.back()) << " us</text>\n</svg>\n";
  return o.str();
}

}  // namespace prescient::hil
