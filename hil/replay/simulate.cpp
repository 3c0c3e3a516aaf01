// The replay's simulation: the operator's packets, the network's fates, the
// controller's ticks and the feedback stream (simulate.hpp).
#include "replay/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "common/output.hpp"
#include "common/rng.hpp"
#include "prescient/multiple_tasks/promp_tables.hpp"

namespace prescient::hil {
namespace sim {

using namespace controller;
using tools::Rng;

constexpr std::int64_t kNs = 1000000000LL;

double trueStart(const Demonstration& d) {
  for (std::size_t i = 0; i < d.reference.size(); ++i) {
    const double l = (d.reference[i].segment<3>(kLHandX) - d.reference.front().segment<3>(kLHandX)).norm();
    const double r = (d.reference[i].segment<3>(kRHandX) - d.reference.front().segment<3>(kRHandX)).norm();
    if (std::max(l, r) > 5e-4) return d.time[i];
  }
  return d.time.back();
}

template <class Sizes>
Run simulate(const promp::PrimitiveSet<Sizes>& set, const char* const* names, const Demonstration& demo, const DelayModel& dm,
             bool compensation, ReplayStats* stats, Plant* plant, bool record, const OracleOptions* oracle, const MotionTruth* truth) {
  using C = Controller<Sizes>;
  auto ctl = std::make_unique<C>();
  typename C::Settings s = replaySettings<Sizes>(dm, compensation);
  if (compensation && oracle && oracle->mode != Oracle::kNone && truth && truth->task >= 0) {  // diagnostics (oracle.hpp)
    s.promp.oracle_task = truth->task;
    s.promp.oracle_alpha = oracle->grid_alpha ? truth->grid_alpha : truth->alpha;
    if (oracle->mode == Oracle::kTiming) s.promp.oracle_start = truth->start;
  }
  if (compensation && oracle && oracle->observation_std > 0) s.promp.observation_std.setConstant(oracle->observation_std);

  // The robot starts where the demonstration's IK started (its first posture),
  // the same in both runs; without a recorded posture, at home.
  const ik::NancyIk::JointVector q0 = demo.joints.empty() ? ik::homePosture() : demo.joints.front();
  const kinematics::Pose base0 = standingBase(q0);  // feet flat, as the demonstration's IK had them
  if (const Status st = ctl->init(set, s, base0, q0); st != Status::kOk) {
    throw codegen::CodegenError(demo.name + ": controller init failed (" + toString(st) + ")");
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
  const double true_start = trueStart(demo);
  Run run;
  const OperatorStream stream(demo);
  std::size_t next_packet = 0;  // the operator's next packet
  const link::Key key = link::insecureTestKey();
  link::FeedbackReceiver operator_side;
  {
    link::FeedbackReceiverSettings fs;
    fs.key = key;
    if (const link::InitStatus st = operator_side.init(fs); st != link::InitStatus::kOk)
      throw codegen::CodegenError(std::string("feedback receiver init failed (") + link::toString(st) + ")");
  }
  // A link freeze (DelayModel::freeze_*): what would arrive during it arrives at its end, at once.
  auto arrival = [&dm](double a) { return dm.freeze_s > 0 && a >= dm.freeze_at && a < dm.freeze_at + dm.freeze_s ? dm.freeze_at + dm.freeze_s : a; };
  std::unique_ptr<kinematics::NancyKinematics> plant_kin;
  if (plant) {
    plant->record = record;
    plant->reset(base0, q0);  // where the controller starts
    plant_kin = std::make_unique<kinematics::NancyKinematics>();
  }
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
    for (; next_packet < stream.times.size() && stream.times[next_packet] <= now; ++next_packet) {
      const double t = stream.times[next_packet];
      while (!back.empty() && back.begin()->first <= t) {
        (void)operator_side.receive(back.begin()->second.data(), back.begin()->second.size(),
                                    static_cast<std::int64_t>(std::llround(back.begin()->first * 1e9)));
        back.erase(back.begin());
      }
      const std::vector<std::uint8_t> b = testKeyedDatagram(stream.packet(next_packet, operator_side.echo()));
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
    if (compensation) {
      run.promp_on.push_back(ctl->engine().mode() == promp::Mode::kPredicting);
      run.promp_mean.push_back(out.reference.template segment<3>(kRHandX));  // overwritten below while predicting
    }
    if (compensation && ctl->engine().mode() == promp::Mode::kPredicting) {
      // The engine's posterior predictive spread of the right hand at the commanded
      // time now + tau_b: std sqrt(phi' Sigma^ phi) of the trajectory (no observation
      // noise), the error of its mean phi' mu^ and of the delayed reference against the operator then.
      const auto& e = ctl->engine();
      Eigen::Matrix<double, Sizes::kBasis, 1> phi;
      promp::evaluateBasis((now + out.tau_b_s - e.motionStart()) / e.motionDuration(), set.basis_width, phi);  // clamped to [0, 1]
      const ChannelVector truth_now = operatorReferenceAt(demo, now + dm.trueTauB());
      Eigen::Vector3d sd, err, del, cmd;
      for (int a = 0; a < 3; ++a) {
        const int c = kRHandX + a;
        sd[a] = std::sqrt(std::max(0.0, phi.dot(e.conditionedCovariance(c) * phi)));
        err[a] = e.conditionedMeans().col(c).dot(phi) - truth_now[c];
        del[a] = out.delayed[c] - truth_now[c];
        cmd[a] = out.reference[c] - truth_now[c];
      }
      run.promp_mean.back() = err + truth_now.segment<3>(kRHandX);
      auto& sp = run.spread;
      if (sp.ticks == 0) {
        sp.first_time = now;
        sp.first_std = sd;
        sp.first_err = err;
        sp.first_delayed = del;
      }
      ++sp.ticks;
      sp.std_sq += sd.cwiseProduct(sd);
      sp.err_sq += err.cwiseProduct(err);
      sp.delayed_sq += del.cwiseProduct(del);
      sp.command_sq += cmd.cwiseProduct(cmd);
      run.engine_task = e.task();
      run.engine_alpha = e.alpha();
      run.engine_start = e.motionStart();
    }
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
  run.reselections = ctl->prompCounters().reselections;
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

template Run simulate<generated::multiple_tasks::Sizes>(const promp::PrimitiveSet<generated::multiple_tasks::Sizes>&, const char* const*,
                                                        const Demonstration&, const DelayModel&, bool, ReplayStats*, Plant*, bool,
                                                        const OracleOptions*, const MotionTruth*);
template Run simulate<SmallSizes>(const promp::PrimitiveSet<SmallSizes>&, const char* const*, const Demonstration&, const DelayModel&, bool,
                                  ReplayStats*, Plant*, bool, const OracleOptions*, const MotionTruth*);

}  // namespace sim

using namespace sim;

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

// The operator's reference at operator time t (demo at 100 Hz, held after its end).
controller::ChannelVector operatorReferenceAt(const Demonstration& d, double t) {
  const double u = t / kTick;
  if (u <= 0) return d.reference.front();
  const std::size_t i = static_cast<std::size_t>(u);
  if (i + 1 >= d.reference.size()) return d.reference.back();
  const double f = u - static_cast<double>(i);
  return (1 - f) * d.reference[i] + f * d.reference[i + 1];
}

std::vector<double> packetTimes(const Demonstration& d) {
  // Accumulated, as the operator's clock ticks (sim::simulate, the UDP operator and the benchmarks send at exactly these).
  std::vector<double> times;
  const double T = d.time.back();
  for (double t = 0; t <= T + kTailStill + 1e-9; t += kPacketPeriod) times.push_back(t);
  return times;
}

link::Packet<controller::kChannels> operatorPacket(std::uint32_t sequence, std::int64_t operator_time_ns, const controller::ChannelVector& y,
                                                   const link::Echo& echo) {
  link::Packet<controller::kChannels> p;
  p.sequence = sequence;
  p.operator_time_ns = operator_time_ns;
  for (int c = 0; c < controller::kChannels; ++c) p.channels[c] = y[c];
  p.echo = echo;
  return p;
}

std::vector<std::uint8_t> testKeyedDatagram(const link::Packet<controller::kChannels>& p) {
  std::vector<std::uint8_t> b(link::packetBytes(controller::kChannels));
  (void)link::encode(p, link::insecureTestKey(), b.data(), b.size());
  return b;
}

OperatorStream::OperatorStream(const Demonstration& d) : demo(&d), times(packetTimes(d)) {}

link::Packet<controller::kChannels> OperatorStream::packet(std::size_t k, const link::Echo& echo) const {
  return operatorPacket(static_cast<std::uint32_t>(k), static_cast<std::int64_t>(std::llround(times[k] * 1e9)), operatorReferenceAt(*demo, times[k]),
                        echo);
}

unsigned long long motionSeed(const DelayModel& dm, const std::string& motion_name) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a: the same on every platform and standard library
  for (const unsigned char c : motion_name) h = (h ^ c) * 1099511628211ull;
  return dm.seed ^ h;
}

DatagramFate drawDatagramFate(tools::Rng& rng, const DelayModel& dm) {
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

}  // namespace prescient::hil
