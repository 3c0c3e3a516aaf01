#pragma once
// The prescient controller: one call per 10 ms tick.
//
//   drain packets (link: reorder, tau_f per packet, S8)
//   -> reference guard: ranges and rates of every channel (reference_guard.hpp)
//   -> ProMP engine: onset, recognition (S17), time modulation (S18),
//      conditioning on every new delayed observation (S19-S23)
//   -> command = the predicted sample at operator time now + tau_b
//      (= t* + tau_f + tau_b, S24-S26), read from the horizon of the last
//      query so the robot keeps going through packet loss and jitter
//   -> blending delayed -> predicted (S27-S28), and back on a fall-back (S29),
//      as jump-free transitions (transition.hpp): every change of the
//      reference source (blend-in, blend-out, a restart on a (task, alpha)
//      re-selection, a re-conditioned prediction, start-up, hold) is absorbed
//      into a transient that starts at the command actually sent and decays
//      within the channel's acceleration and speed limits
//   -> whole-body IK with self-collision -> joint position commands.
//
// The delayed reference is played out from a jitter buffer (link/playout.hpp):
// interpolated between packets at now - L, L the 95 % quantile of tau_f, so it
// moves as the operator did instead of in a staircase of packets.
//
// With no packet for longer than the horizon, the command freezes and the
// IK brings the robot to a hold (velocity feed-forward zero). Bounded work per
// stage: link O(capacity) per packet and at most kMaxPacketsPerTick packets per
// tick; ProMP at most max_observations_per_tick engine observations per tick
// (jitter delivers packets in bursts: the rest wait, in order, in a fixed
// queue for the next ticks, 10 ms each, while the delayed reference uses the
// newest packet at once), each bounded as in promp/engine.hpp, plus one
// query; blend O(N); IK one QP with an iteration cap. No heap after init(); identical inputs give bit-identical outputs.
#include <chrono>
#include <cmath>
#include <cstdint>

#include "prescient/common/saturating.hpp"
#include "prescient/controller/benefit_gate.hpp"
#include "prescient/controller/reference_channels.hpp"
#include "prescient/controller/reference_guard.hpp"
#include "prescient/controller/stage_timer.hpp"
#include "prescient/controller/transition.hpp"
#include "prescient/ik/icub_nancy01.hpp"
#include "prescient/link/feedback.hpp"
#include "prescient/link/playout.hpp"
#include "prescient/link/receiver.hpp"
#include "prescient/promp/engine.hpp"

namespace prescient::controller {

enum class Mode : std::uint8_t {
  kWaiting = 0,    // no packet yet: holding the initial posture
  kDelayed,        // plain delayed teleoperation (no motion recognised, or after a fall-back)
  kBlendingIn,     // delayed -> predicted (S27-S28)
  kPredicting,     // the ProMP prediction drives the robot
  kBlendingOut,    // predicted -> delayed (S29 fall-back, or the motion ended)
  kHolding,        // no packet for longer than the horizon: frozen command
};
const char* toString(Mode m) noexcept;

enum class Status : std::uint8_t { kOk = 0, kNotInitialised, kInvalidArgument, kIkInitFailed, kPrompInitFailed, kLinkInitFailed };
const char* toString(Status s) noexcept;

struct StageTimes {
  double link_us = 0, promp_us = 0, blend_us = 0, ik_us = 0, total_us = 0;
};

/// The controller of a generated robot (`Robot`: generated/<robot>/robot.hpp's
/// traits: joints, frames by role, channel table, posture weights, soles, home)
/// with the ProMP tables `Sizes` (channel space: Sizes::kTrajectories ==
/// Robot::kChannels). The default robot is iCubNancy01, the shipped
/// configuration (explicitly instantiated in the runtime: controller.cpp).
template <class Sizes, class Robot = kinematics::NancyRobot, int kMaxCollisionRows = collision::kNancyMaxCollisionRows>
class Controller {
 public:
  using RobotT = Robot;
  static constexpr int kChannels = Robot::kChannels;
  using ChannelVector = ChannelVectorOf<Robot>;
  using Guard = ReferenceGuardT<kChannels>;
  static_assert(validChannelTable<Robot>(), "the robot's channel table must start with the runtime's Cartesian layout");
  static_assert(Sizes::kTrajectories == kChannels, "the primitive set must cover the reference channels");
  using Engine = promp::Engine<Sizes>;
  using Set = typename Engine::Set;
  using Ik = ik::WholeBodyIk<Robot, kMaxCollisionRows>;
  using JointVector = typename Ik::JointVector;
  static constexpr int kHorizon = Sizes::kHorizon;
  static constexpr int kMaxPacketsPerTick = 32;
  using PacketT = link::Packet<kChannels>;

  /// Engine settings close to the trainer's spec of the datasets (onset over
  /// 0.1 s, at 1 cm/s instead of its 2 cm/s), with the extensions of the paper's recognition that
  /// the HIL replay measured to help on every dataset (README, "Prediction"):
  /// early provisional prediction, alpha^ re-estimated on the growing window,
  /// std-normalised S17/S18 distances with (task, alpha) chosen together, and
  /// S29 against the conditioned prediction.
  static typename Engine::Settings defaultPrompSettings() noexcept {
    typename Engine::Settings p;
    // Onset at 1 cm/s over 0.1 s, half the trainer's 2 cm/s: the minimum-jerk
    // start is slow, so the 2 cm/s crossing came ~0.3 s after the true start;
    // the datasets' 0.1 mm noise moves ~1.4 mm/s over 0.1 s, far below. The
    // replay measured every ratio lower with it on all datasets and delays (issue 10).
    p.onset_speed = 0.01;
    p.onset_window_seconds = 0.1;
    p.end_speed = 0.01;
    p.early_seconds = 0.1;
    p.early_min_displacement = 0.003;  // 30x the datasets' 0.1 mm sensor noise
    p.alpha_update_seconds = 3.0;
    p.normalised_distance = true;
    p.max_mean_distance = 3.0;  // mean residual per sample and trajectory, in learned std (+ observation std)
    p.joint_alpha = true;
    p.posterior_divergence = true;
    // A restart's backlog over more observations, and most of it on the ticks
    // without a packet (50 Hz packets, 100 Hz ticks): an observation tick then
    // pushes once and conditions twice at most, the tick bound (issue 15;
    // docs/BENCHMARKS.md, "Tick cost"; the same choices: controller_test).
    p.catch_up_per_observation = 1;
    p.catch_up_per_idle = 3;
    p.defer_choice = true;  // the first choice right after the onset waits a call: bounds the tick (docs/BENCHMARKS.md, "Tick cost")
    return p;
  }

  struct Settings {
    double tick_s = 0.01;
    double tau_b_s = 0.75;        // backward delay + video jitter buffer (S7-S10), when configured
    bool estimate_tau_b = false;  // else tau_b = running median of tau_f (tau_b = tau_f,D)
    // tau_b measured over the feedback channel (link/feedback.hpp): the median
    // of the echoes' samples; until tau_b_measure.min_samples echoes have been
    // accepted, tau_b_s (configured) is used. Takes precedence over estimate_tau_b.
    bool measure_tau_b = false;
    link::TauBSettings tau_b_measure{};
    bool compensation = true;     // false: plain delayed teleoperation (the baseline)
    double overrun_budget_us = 1000.0;  // a tick longer than this is counted as an overrun
    int max_observations_per_tick = 1;  // ProMP observations per tick (50 Hz packets, 100 Hz ticks: 0.5 on average)
    // Prefetch the prior a coming (task, alpha) choice adopts while the rest of
    // the tick runs (Engine::prefetchPrior(); changes no result, only when its
    // tables reach the cache). Off: to measure what it saves (bench_controller).
    bool prefetch_prior = true;
    // Transitions (transition.hpp): peak transient acceleration and speed per
    // channel kind, minimum and maximum duration. Cartesian [m/s^2, m/s]: the
    // operators' own peak hand acceleration in the datasets is 0.4-0.9 m/s^2
    // (replay report), so the command stays within 2x of it in the median
    // motion; the replay measured 1.0 m/s^2 the largest that keeps Goals (the
    // slowest operators, 0.40 m/s^2 median) below 1.85x at every delay (1.1:
    // 1.94x, 1.5: 2.57x); 0.4 m/s leaves the 0.5 m/s (5 mm per tick) bound room
    // for the source's own speed (largest commanded step measured 2.5 mm; the
    // speed limit binds rarely). Postural [rad/s^2, rad/s]. S28's duration rule (10 ms
    // per mm) as a further lower bound is off (0): the bounds decide (the
    // replay measured it binding nowhere at these limits, and worse where it does).
    TransitionLimits cartesian_transition{1.0, 0.4, 0.0, 0.1, 4.0};
    TransitionLimits postural_transition{4.0, 1.0, 0.0, 0.1, 4.0};
    link::PlayoutSettings playout{};
    // The prediction is used only while its measured error beats the delayed
    // reference's (benefit_gate.hpp); closed, the controller blends back as on S29.
    BenefitGateSettings gate{};
    link::ReceiverSettings receiver{};  // its key is required: init() fails with kLinkInitFailed without one
    ReferenceGuardSettings guard{};  // plausibility of every delivered packet (reference_guard.hpp)
    typename Engine::Settings promp = defaultPrompSettings();
    ik::Settings<Robot::kDofs> ik = ik::robotSettings<Robot>();
  };

  struct Output {
    JointVector q;                // joint position commands
    ChannelVector reference;      // the reference the IK tracked this tick
    ChannelVector delayed;        // the delayed reference y(t - L), played out from the jitter buffer
    ChannelVector newest;         // the newest delivered packet's channels (the delayed reference without a jitter buffer)
    Mode mode = Mode::kWaiting;
    int task = -1;                // recognised task, -1 if none
    double alpha = 0;             // time modulation (S18)
    double tau_f_s = 0;           // of the newest delivered packet
    double tau_b_s = 0;           // in use
    bool tau_b_measured = false;  // tau_b_s is the feedback channel's measurement
    int packets = 0;              // delivered this tick
    int packets_dropped = 0;      // of those, dropped by the reference guard (implausible)
    int packets_clamped = 0;      // of those, accepted with a posture clamped onto its joint limit
    int packets_old_epoch = 0;    // of those, late packets of an earlier link epoch (another time line): not used
    ik::Status ik_status = ik::Status::kOk;
    int qp_iterations = 0;        // the IK's QP steps this tick (bounded by ik.qp_max_iterations)
    double min_distance = 0;      // closest self-collision pair [m]
    double jump = 0;              // largest source jump absorbed this tick by the transition, over the hands [m]
    bool transition_active = false;
    double transition_remaining_s = 0;  // longest remaining time of the transient [s] (replay's phase split)
    StageTimes times;
  };

  Controller() noexcept = default;

  [[nodiscard]] Status init(const Set& set, const Settings& s, const kinematics::Pose& base, const JointVector& q) noexcept {
    initialised_ = false;
    if (!(s.tick_s > 0 && s.tick_s <= 1.0) || !(s.tau_b_s >= 0 && s.tau_b_s <= 3600.0) || s.max_observations_per_tick < 1)
      return Status::kInvalidArgument;
    settings_ = s;
    if (!postureJointMap<Robot>(joint_of_)) return Status::kInvalidArgument;
    if (engine_.init(set, s.promp) != promp::Status::kOk) return Status::kPrompInitFailed;
    if (ik_.init(s.ik, base, q) != ik::Status::kOk) return Status::kIkInitFailed;
    if (receiver_.init(s.receiver) != link::InitStatus::kOk) return Status::kLinkInitFailed;
    delay_.reset();  // in place: init() copies no member's whole state through its stack frame
    if (!taub_.init(s.tau_b_measure)) return Status::kInvalidArgument;
    feedback_seq_ = 0;
    last_feedback_ns_ = INT64_MIN;
    playout_.reset(s.playout);
    epoch_ = 0;
    gate_.init(s.gate);
    gate_motions_ = 0;
    rest_ = q;
    if (!guard_.template init<Robot>(s.guard, ik_.kinematics(), joint_of_)) return Status::kInvalidArgument;
    // The initial reference: what the robot does now; the first packet's
    // reference is reached by a transition (a ramp within the limits).
    command_ = channelsOf<Robot>(ik_.kinematics(), q, joint_of_);
    delayed_ = command_;
    newest_ = command_;
    predicted_ = command_;
    hold_ = command_;
    delayed_rate_.setZero();
    predicted_rate_.setZero();
    for (int c = 0; c < kChannels; ++c)
      transition_.configure(c, c >= kLHandX && c <= kLHandZ ? 0 : (c >= kRHandX && c <= kRHandZ ? 1 : -1),
                            Robot::channels()[c].kind == ChannelKind::kCartesian ? s.cartesian_transition : s.postural_transition);
    transition_.reset();
    source_ = Source::kHold;
    blend_end_ns_ = 0;
    mode_ = Mode::kWaiting;
    has_prediction_ = false;
    pending_head_ = pending_count_ = 0;
    observations_dropped_ = 0;
    prefetched_task_ = -1;
    prefetched_motion_ = 0;
    last_arrival_ns_ = 0;
    tau_f_ns_ = 0;
    overruns_ = 0;
    ticks_ = 0;
    for (auto& t : timers_) t.reset();
    initialised_ = true;
    return Status::kOk;
  }

  /// A datagram arrived (any time between ticks; robot clock).
  link::ReceiveStatus receive(const std::uint8_t* bytes, std::size_t size, std::int64_t now_ns) noexcept {
    return receiver_.receive(bytes, size, now_ns);
  }

  /// The robot -> operator feedback packet for now (robot time, mode, CRC-32
  /// of the joint commands; link/feedback.hpp), to send after tick(). Returns
  /// the bytes written (link::kFeedbackPacketBytes) or 0 (capacity, not initialised).
  std::size_t feedback(std::int64_t now_ns, std::uint8_t* out, std::size_t capacity) noexcept {
    if (!initialised_) return 0;
    link::Feedback f;
    f.sequence = feedback_seq_;
    f.robot_time_ns = now_ns;
    f.mode = static_cast<std::uint8_t>(mode_);
    const JointVector q = ik_.q();
    f.posture_crc = link::detail::crc32Doubles(q.data(), static_cast<int>(q.size()));
    const std::size_t n = link::encodeFeedback(f, settings_.receiver.key, out, capacity);
    if (n == 0) return 0;
    ++feedback_seq_;
    last_feedback_ns_ = now_ns;
    return n;
  }
  /// tau_b over the feedback channel (samples, NTP estimate, counters).
  const link::TauBEstimator<128>& tauBEstimator() const noexcept { return taub_; }

  /// The 10 ms tick at robot time `now_ns`.
  [[nodiscard]] Status tick(std::int64_t now_ns, Output& out) noexcept;

  /// Idle-time cache warming before a tick (issue 15, the real-time loop's
  /// cold tick): reads one byte per cache line of this object and of the
  /// ProMP tables the next tick uses (Engine::warm()). Changes no state;
  /// bounded (sizeof(*this) / 64 + the tables' lines). The digest is only there
  /// so the loads cannot be dropped.
  std::uint64_t warm() const noexcept { return Engine::touchLines(this, sizeof(*this)) + engine_.warm(); }

  const link::ReceiverCounters& linkCounters() const noexcept { return receiver_.counters(); }
  /// Packets the reference guard clamped or dropped, by class and channel.
  const typename Guard::Counters& guardCounters() const noexcept { return guard_.counters(); }
  const Guard& guard() const noexcept { return guard_; }
  const typename Engine::Counters& prompCounters() const noexcept { return engine_.counters(); }
  const Engine& engine() const noexcept { return engine_; }
  /// The benefit gate (predicted vs delayed error, measured per packet).
  const BenefitGate<512>& benefitGate() const noexcept { return gate_; }
  const Ik& ik() const noexcept { return ik_; }
  std::uint64_t overruns() const noexcept { return overruns_; }
  /// Observations waiting for a later tick's ProMP budget, and those dropped
  /// (oldest first) when more than kPending waited.
  int pendingObservations() const noexcept { return pending_count_; }
  std::uint64_t observationsDropped() const noexcept { return observations_dropped_; }
  std::uint64_t ticks() const noexcept { return ticks_; }
  /// Stage timers: 0 link, 1 promp, 2 blend, 3 ik, 4 total.
  const StageTimer& timer(int stage) const noexcept { return timers_[stage]; }
  Mode mode() const noexcept { return mode_; }

 private:
  using Clock = std::chrono::steady_clock;
  static double us(Clock::time_point a, Clock::time_point b) noexcept {
    return std::chrono::duration<double, std::micro>(b - a).count();
  }
  bool predictedAt(double operator_time, ChannelVector& y) noexcept {
    // Sample of the stored horizon at `operator_time` (linear interpolation).
    if (!has_prediction_) return false;
    // Compared in double before any cast: any time jump (e.g. a boot clock
    // switched to Unix time, > 2^31 ticks) or a NaN lands in a branch, never in
    // an out-of-range int (issue 13, F1).
    const double u = (operator_time - prediction_.time) / prediction_.step;
    if (!(u < static_cast<double>(kHorizon))) return false;  // past the horizon (or NaN): no prediction left
    if (u <= 0) {
      y = prediction_.command;
      return true;
    }
    const int i = static_cast<int>(u);  // 0 <= i < kHorizon
    const double f = u - i;
    // The horizon's columns are computed when first read (the query leaves them: Horizon::kOnDemand).
    const ChannelVector a = i == 0 ? prediction_.command : ChannelVector(prediction_.column(i - 1));
    const ChannelVector b = prediction_.column(i);
    y = (1 - f) * a + f * b;
    return true;
  }
  /// The prediction at `operator_time` and its rate (one tick ahead, one-sided).
  bool predictedWithRate(double operator_time, ChannelVector& y, ChannelVector& ydot) noexcept {
    if (!predictedAt(operator_time, y)) return false;
    ChannelVector next;
    ydot = predictedAt(operator_time + settings_.tick_s, next) ? ChannelVector((next - y) / settings_.tick_s) : ChannelVector::Zero();
    return true;
  }
  /// Engine::prefetchPrior() of the likeliest next prior, once per motion and task.
  void prefetchPrior() noexcept {
    const int likely = engine_.likelyTask();
    if (likely >= 0 && (likely != prefetched_task_ || engine_.counters().motions != prefetched_motion_)) {
      engine_.prefetchPrior(likely);
      prefetched_task_ = likely;
      prefetched_motion_ = engine_.counters().motions;
    }
  }
  /// L: the tau_f quantile, plus the receiver's reorder hold (a packet is delivered that much after it arrived).
  std::int64_t playoutDelayNs() const noexcept {
    return link::saturatingAdd(delay_.quantile(settings_.playout.quantile), settings_.receiver.hold_ns);
  }

  Settings settings_;
  bool initialised_ = false;
  int joint_of_[kChannels] = {};
  JointVector rest_ = JointVector::Zero();
  link::Receiver<kChannels, 64> receiver_;
  Guard guard_;
  link::DelayEstimator<101> delay_;
  link::TauBEstimator<128> taub_;
  std::uint32_t feedback_seq_ = 0;
  std::uint32_t epoch_ = 0;  // the link epoch of the time line in use
  std::int64_t last_feedback_ns_ = INT64_MIN;  // robot time of the newest feedback sent
  link::PlayoutBuffer<kChannels, 128> playout_;
  BenefitGate<512> gate_;  // 5.12 s of ticks: >= tau_f + tau_b
  std::uint32_t gate_motions_ = 0;
  static typename BenefitGate<512>::Hands handsOf(const ChannelVector& y) noexcept {
    typename BenefitGate<512>::Hands h;
    h << y.template segment<3>(kLHandX), y.template segment<3>(kRHandX);
    return h;
  }
  enum class Source : std::uint8_t { kHold, kDelayed, kPredicted };
  Source source_ = Source::kHold;
  Transition<kChannels> transition_;
  std::int64_t blend_end_ns_ = 0;  // robot time the blend at the last change of source ends
  link::Delivered<kChannels> delivered_[kMaxPacketsPerTick];
  struct Observation {
    std::int64_t operator_time_ns;
    ChannelVector y;
    bool late;  // overtaken by jitter: observeLate() (S17-S23 commute)
  };
  static constexpr int kPending = 2 * kMaxPacketsPerTick;
  Observation pending_[kPending];
  int pending_head_ = 0, pending_count_ = 0;
  std::uint64_t observations_dropped_ = 0;
  int prefetched_task_ = -1;  // the prior last prefetched (Engine::prefetchPrior()), in motion prefetched_motion_
  std::uint32_t prefetched_motion_ = 0;
  Engine engine_;
  typename Engine::Prediction prediction_;
  bool has_prediction_ = false;
  Ik ik_;
  typename Ik::ReferencesT refs_;
  typename Ik::Result ik_result_;
  ChannelVector command_ = ChannelVector::Zero(), previous_command_ = ChannelVector::Zero();
  ChannelVector delayed_ = ChannelVector::Zero(), predicted_ = ChannelVector::Zero(), hold_ = ChannelVector::Zero();
  ChannelVector delayed_rate_ = ChannelVector::Zero(), predicted_rate_ = ChannelVector::Zero(), newest_ = ChannelVector::Zero();
  Mode mode_ = Mode::kWaiting;
  std::int64_t last_arrival_ns_ = 0, tau_f_ns_ = 0;
  std::uint64_t overruns_ = 0, ticks_ = 0;
  StageTimer timers_[5];
};

// ---------------------------------------------------------------------------

template <class Sizes, class Robot, int kMaxCollisionRows>
Status Controller<Sizes, Robot, kMaxCollisionRows>::tick(std::int64_t now_ns, Output& out) noexcept {
  if (!initialised_) return Status::kNotInitialised;
  const auto t0 = Clock::now();
  const double now = static_cast<double>(now_ns) * 1e-9;
  const double dt = settings_.tick_s;

  // ---- link: drain in timestamp order; the jitter buffer plays the delayed reference out ----
  // In-order packets first, then those overtaken by jitter (late: older than
  // one already delivered). Both condition the ProMP (its updates commute) and
  // fill the jitter buffer where still ahead of the play-out time.
  const int n_in_order = receiver_.drain(now_ns, delivered_, kMaxPacketsPerTick);
  const int n = n_in_order + receiver_.drainLate(delivered_ + n_in_order, kMaxPacketsPerTick - n_in_order);
  playout_.advance(now_ns, playoutDelayNs(), dt);
  ChannelVector delayed_before = delayed_, delayed_rate_before = delayed_rate_;
  const bool playing_before = playout_.sample(delayed_before, delayed_rate_before);
  int accepted = 0, dropped_now = 0, clamped_now = 0;
  int old_epoch_now = 0;
  for (int i = 0; i < n; ++i) {
    const PacketT& p = delivered_[i].packet;
    const bool late = i >= n_in_order;
    // A new link epoch (a clock step the receiver could not hide, e.g. both
    // clocks stepping together): the operator times are another time line.
    // The jitter buffer and the ProMP start again from this packet; the
    // delayed reference's jump is absorbed by the transition below.
    if (delivered_[i].epoch != epoch_) {
      if (late || delivered_[i].epoch < epoch_) {  // from a time line already left (never: drain() goes in epoch order)
        ++old_epoch_now;
        continue;
      }
      epoch_ = delivered_[i].epoch;
      playout_.restart();
      engine_.restartTimeline();
      gate_.reset();  // its records are stamped in the old time line
      pending_count_ = 0;
      has_prediction_ = false;
    }
    // The echo of the feedback stream: a tau_b sample (authentic, fresh, new packet).
    if (settings_.measure_tau_b)
      (void)taub_.add(p.echo, p.operator_time_ns, delivered_[i].correction_ns, delivered_[i].arrival_ns, last_feedback_ns_);
    ChannelVector y;
    // Plausibility (issue 13, F4/F5): a dropped packet is as if never received.
    const GuardResult g = guard_.check(p.operator_time_ns, p.channels, y);
    if (dropped(g)) {
      ++dropped_now;
      continue;
    }
    ++accepted;
    if (g == GuardResult::kClamped) ++clamped_now;
    if (!late) newest_ = y;
    playout_.insert(p.operator_time_ns, y);
    if (!late) tau_f_ns_ = delivered_[i].tau_f_ns;  // (S8)
    delay_.add(delivered_[i].tau_f_ns);
    last_arrival_ns_ = delivered_[i].arrival_ns;  // any packet that arrives shows the link alive (late ones too; robot clock steps included)
    if (!settings_.compensation) continue;
    gate_.observe(p.operator_time_ns, handsOf(y));  // scores what was sent for this operator time
    if (pending_count_ == kPending) {  // a burst longer than the queue: the oldest goes
      pending_head_ = (pending_head_ + 1) % kPending;
      --pending_count_;
      ++observations_dropped_;
    }
    pending_[(pending_head_ + pending_count_) % kPending] = Observation{p.operator_time_ns, y, late};
    ++pending_count_;
  }
  if (!playout_.started() && playout_.size() > 0) playout_.advance(now_ns, playoutDelayNs(), dt);  // the first packet starts it
  const bool playing = playout_.sample(delayed_, delayed_rate_);
  const auto t1 = Clock::now();

  // ---- ProMP: one observation per delivered packet, late ones too (S17-S23) ----
  const bool observed = pending_count_ > 0;
  for (int k = 0; k < settings_.max_observations_per_tick && pending_count_ > 0; ++k) {
    const Observation& o = pending_[pending_head_];
    (void)(o.late ? engine_.observeLateNs(o.operator_time_ns, o.y) : engine_.observeNs(o.operator_time_ns, o.y));
    pending_head_ = (pending_head_ + 1) % kPending;
    --pending_count_;
  }
  if (!observed && settings_.compensation) engine_.idle();  // the engine's deferred work on a tick without packets
  // The prior a coming (task, alpha) choice will adopt, fetched while the rest
  // of this tick runs (issue 15: the choice tick's cold data cost ~10 us of it).
  // Once per motion and task; changes no result.
  if (settings_.compensation && settings_.prefetch_prior) prefetchPrior();
  const bool measured = settings_.measure_tau_b && taub_.valid();
  const double tau_b = measured ? static_cast<double>(taub_.estimateNs()) * 1e-9
                                : (!settings_.measure_tau_b && settings_.estimate_tau_b && delay_.valid() ? static_cast<double>(delay_.median()) * 1e-9
                                                                                                          : settings_.tau_b_s);
  const bool predicting = settings_.compensation && engine_.mode() == promp::Mode::kPredicting;
  // The prediction before this tick's re-query, at the time it is sampled now.
  ChannelVector predicted_before = predicted_, predicted_rate_before = predicted_rate_;
  const bool had_predicted = predictedWithRate(now + tau_b, predicted_before, predicted_rate_before);
  if (predicting && (observed || !has_prediction_)) {
    // (S24-S26) the sample at t* + tau_f + tau_b = now + tau_b in operator time.
    has_prediction_ = engine_.query(now + tau_b, dt, prediction_, Engine::Horizon::kOnDemand) == promp::Status::kOk && prediction_.predicted;
  }
  if (!predicting) has_prediction_ = false;
  const bool have_predicted = predicting && predictedWithRate(now + tau_b, predicted_, predicted_rate_);
  // The benefit gate: a new motion starts it afresh; each prediction is recorded for scoring.
  if (engine_.counters().motions != gate_motions_) {
    gate_motions_ = engine_.counters().motions;
    gate_.reset((delay_.valid() ? static_cast<double>(delay_.median()) * 1e-9 : settings_.tau_b_s) + tau_b);
  }
  if (have_predicted) gate_.record(link::saturatingAdd(now_ns, static_cast<std::int64_t>(tau_b * 1e9)), handsOf(predicted_), handsOf(delayed_));
  const bool usable = have_predicted && gate_.open();
  const auto t2 = Clock::now();

  // ---- mode and reference source (S27-S29) ----
  // Stale: the newest accepted packet arrived longer than the horizon ago, or
  // the robot clock went back by more than a tick since (its age is unknown).
  // Saturating: any int64 clock values (issue 13, F1).
  const std::int64_t age_ns = saturatingSub(now_ns, last_arrival_ns_);
  const std::int64_t horizon_ns = static_cast<std::int64_t>(kHorizon * dt * 1e9);  // tick_s <= 1 s (init)
  const bool stale = mode_ != Mode::kWaiting && (age_ns > horizon_ns || age_ns < -static_cast<std::int64_t>(dt * 1e9));
  previous_command_ = command_;
  // Blending in/out lasts as long as the transition planned at the change of
  // source (the small re-planned transients of re-conditioning do not extend it).
  const bool transiting = now_ns < blend_end_ns_;
  switch (mode_) {
    case Mode::kWaiting:
    case Mode::kHolding:
      if (accepted > 0 && playing) mode_ = Mode::kDelayed;
      break;
    case Mode::kDelayed:
      if (usable) mode_ = Mode::kBlendingIn;
      break;
    case Mode::kBlendingIn:
    case Mode::kPredicting:
      // Fall-back (S29), the end of the motion, or the gate closed: back to the delayed reference.
      if (!usable) mode_ = Mode::kBlendingOut;
      else if (mode_ == Mode::kBlendingIn && !transiting) mode_ = Mode::kPredicting;
      break;
    case Mode::kBlendingOut:
      if (!transiting) mode_ = Mode::kDelayed;
      break;
  }
  if ((stale || guard_.holdRequested()) && mode_ != Mode::kWaiting && mode_ != Mode::kHolding) {
    mode_ = Mode::kHolding;
    hold_ = command_;  // no packet for longer than the horizon: stop where the robot was told to be
  }
  if (!playing && (mode_ == Mode::kDelayed || mode_ == Mode::kBlendingOut)) mode_ = Mode::kHolding;  // (never: a packet started it)
  const Source source = mode_ == Mode::kWaiting || mode_ == Mode::kHolding
                            ? Source::kHold
                            : (mode_ == Mode::kBlendingIn || mode_ == Mode::kPredicting ? Source::kPredicted : Source::kDelayed);
  // The source's value now, and what the previous tick's source would give now:
  // their difference is a jump the transition absorbs (the command stays continuous).
  const ChannelVector& target = source == Source::kHold ? hold_ : (source == Source::kDelayed ? delayed_ : predicted_);
  const ChannelVector target_rate =
      source == Source::kHold ? ChannelVector::Zero() : (source == Source::kDelayed ? delayed_rate_ : predicted_rate_);
  ChannelVector before = hold_, before_rate = ChannelVector::Zero();
  if (source_ == Source::kDelayed && playing_before) {
    before = delayed_before;
    before_rate = delayed_rate_before;
  } else if (source_ == Source::kPredicted && had_predicted) {
    before = predicted_before;
    before_rate = predicted_rate_before;
  } else if (source_ != Source::kHold) {
    before = command_ - transition_.value();  // (never: a source in use has a value)
  }
  const ChannelVector jump = target - before, jump_rate = target_rate - before_rate;
  out.jump = 0;
  if (!(jump.cwiseAbs().maxCoeff() == 0.0 && jump_rate.cwiseAbs().maxCoeff() == 0.0)) {
    // A blend back because the gate closed (the prediction still there) is not urgent: gentler.
    const bool closing = source != source_ && source == Source::kDelayed && have_predicted && !usable;
    transition_.absorb(jump, jump_rate, closing ? gate_.closingAccelerationScale() : 1.0);
    out.jump = std::max(jump.template segment<3>(kLHandX).norm(), jump.template segment<3>(kRHandX).norm());
  }
  if (source != source_) blend_end_ns_ = link::saturatingAdd(now_ns, static_cast<std::int64_t>(transition_.remaining() * 1e9));
  source_ = source;
  command_ = target + transition_.value();
  out.transition_active = transition_.active();
  out.transition_remaining_s = transition_.remaining();
  transition_.advance(dt);
  const bool frozen = (mode_ == Mode::kWaiting || mode_ == Mode::kHolding) && !out.transition_active;
  const ChannelVector rate = frozen ? ChannelVector::Zero() : ChannelVector((command_ - previous_command_) / dt);
  const auto t3 = Clock::now();

  // ---- whole-body IK with self-collision ----
  toIkReferences<Robot>(command_, rate, joint_of_, rest_, refs_);
  out.ik_status = ik_.step(refs_, ik_result_);
  const auto t4 = Clock::now();

  out.q = ik_.q();
  out.reference = command_;
  out.delayed = delayed_;
  out.newest = newest_;
  out.mode = mode_;
  out.task = settings_.compensation ? engine_.task() : -1;
  out.alpha = engine_.alpha();
  out.tau_f_s = static_cast<double>(tau_f_ns_) * 1e-9;
  out.tau_b_s = tau_b;
  out.tau_b_measured = measured;
  out.packets = n;
  out.packets_dropped = dropped_now;
  out.packets_clamped = clamped_now;
  out.packets_old_epoch = old_epoch_now;
  out.min_distance = ik_result_.min_distance;
  out.qp_iterations = ik_result_.qp_iterations;
  out.times.link_us = us(t0, t1);
  out.times.promp_us = us(t1, t2);
  out.times.blend_us = us(t2, t3);
  out.times.ik_us = us(t3, t4);
  out.times.total_us = us(t0, Clock::now());
  timers_[0].add(out.times.link_us);
  timers_[1].add(out.times.promp_us);
  timers_[2].add(out.times.blend_us);
  timers_[3].add(out.times.ik_us);
  timers_[4].add(out.times.total_us);
  if (out.times.total_us > settings_.overrun_budget_us) ++overruns_;
  ++ticks_;
  return Status::kOk;
}

}  // namespace prescient::controller
