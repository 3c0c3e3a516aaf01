#pragma once
// The replay's simulation (replay.hpp describes the delay model): one motion
// through the simulated network into the real runtime controller, tick by
// tick, with the per-tick series that score.hpp turns into a MotionReport.
#include <string>
#include <vector>

#include "replay/replay.hpp"

namespace prescient::hil::sim {

constexpr double kTick = 0.01;             // robot loop [s]
constexpr double kPacketPeriod = 0.02;     // operator sends at 50 Hz (the paper's rate)
constexpr double kTailStill = 3.0;         // the operator stays still after the recording [s]

/// What one run of one motion produced, per robot tick (tick j at j x kTick).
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
  MotionReport::Spread spread;       // the compensated run's predictive spread (replay.hpp)
  // Per tick of the compensated run: the engine predicting, and its predictive mean of the right hand at now + tau_b.
  std::vector<char> promp_on;
  std::vector<Eigen::Vector3d> promp_mean;
  int engine_task = -1;              // at the engine's last predicting tick
  double engine_alpha = 0, engine_start = 0;
  std::uint32_t reselections = 0;
};

/// The motion's true start: the first sample at which a hand is 0.5 mm from
/// where it was at the first sample (5x the datasets' 0.1 mm sensor noise).
double trueStart(const Demonstration& d);

/// One motion through the network and Controller<Sizes> bound to `set`, with
/// compensation or without (plain delayed teleoperation). `stats` (may be
/// null) gets the tick times and link counters of a compensated run; `plant`
/// (may be null) plays the robot, recording its samples when `record`.
/// `oracle` (may be null; mode kNone: ignored) gives the engine `truth`'s
/// (task, alpha[, t0]) instead of its own recognition (oracle.hpp).
template <class Sizes>
Run simulate(const promp::PrimitiveSet<Sizes>& set, const char* const* names, const Demonstration& demo, const DelayModel& dm,
             bool compensation, ReplayStats* stats, Plant* plant = nullptr, bool record = false, const OracleOptions* oracle = nullptr,
             const MotionTruth* truth = nullptr);

}  // namespace prescient::hil::sim
