#pragma once
// Hardware-in-the-loop replay: recorded test motions go through a simulated
// network (the paper's delay model, S5-S7) into the real runtime controller,
// tick by tick, faster than real time.
//   tau_f(t) = tau_f,D + N(0, sigma^2)  (S5-S6; sigma = 2/15 tau_f,D by default)
//   tau_b constant                       (S7)
// plus optional packet loss and duplication. What the operator sees at time t
// is the robot at t - tau_b; the error is that against the operator's own
// reference at t, for the robot's reference ("compensation" or plain delayed
// teleoperation, "no compensation") and for the executed posture (FK of the
// commanded joints).
#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/rng.hpp"
#include "datasets/datasets.hpp"
#include "plant/plant.hpp"
#include "prescient/controller/controller.hpp"
#include "prescient/link/test_key.hpp"
#include "replay/oracle.hpp"
#include "replay/phases.hpp"

namespace prescient::hil {

struct DelayModel {
  double tau_f = 0.75;      // deterministic forward delay tau_f,D [s]
  double jitter = -1;       // sigma [s]; < 0: (2/15) tau_f,D
  double tau_b = 0.75;      // backward delay + video jitter buffer [s]
  bool estimate_tau_b = false;
  bool measure_tau_b = false;  // the robot measures tau_b over the feedback channel (link/feedback.hpp)
  // The true return delay of the feedback stream (robot -> operator), drawn
  // per feedback packet as N(mean, std) clipped at 0; mean < 0: = tau_b (what
  // the robot is configured with). What the operator sees is scored at its mean.
  double tau_b_link = -1;
  double tau_b_link_std = 0;
  double trueTauB() const { return tau_b_link < 0 ? tau_b : tau_b_link; }
  double loss = 0;          // packet loss probability
  double duplicate = 0;     // packet duplication probability
  unsigned long long seed = 1;
  // Link freeze (adversarial case): packets that would arrive in robot time
  // [freeze_at, freeze_at + freeze_s) all arrive at its end, in one burst. 0: none.
  double freeze_at = 0, freeze_s = 0;
  double sigma() const { return jitter < 0 ? 2.0 / 15.0 * tau_f : jitter; }
};

/// Channels of the Table S2 report, in order.
struct ReportChannel {
  int channel;
  const char* label;
  double scale;  // to the report unit (cm for positions)
  const char* unit;
};
const std::vector<ReportChannel>& reportChannels();

/// Smoothness of a series on the robot's 10 ms tick grid, from the first
/// delivered packet on. Finite differences (dt = 10 ms, h = 5 ticks = 50 ms),
/// of the 3-D vector for a hand (norms), of the value for a joint:
///   step   |x_k - x_{k-1}|                                    [per tick]
///   speed  |x_{k+1} - x_{k-1}| / (2 dt)
///   accel  |x_{k+h} - 2 x_k + x_{k-h}| / (h dt)^2
///   jerk   |x_{k+2h} - 2 x_{k+h} + 2 x_{k-h} - x_{k-2h}| / (2 (h dt)^3)
struct Smoothness {
  double step = 0, speed = 0, accel = 0, jerk = 0;
  int ticks_over = 0;  // steps above the threshold (5 mm for hands)
};
Smoothness smoothness(const std::vector<Eigen::Vector3d>& x, std::size_t from, double threshold);

struct MotionReport;
/// A run's per-tick series (robot tick j at j x 10 ms): the commanded
/// reference, the executed channels and the joint commands (may be null).
struct RunSeries {
  const std::vector<controller::ChannelVector>* reference;
  const std::vector<controller::ChannelVector>* executed;
  const std::vector<ik::NancyIk::JointVector>* q;
};
/// Fills the smoothness fields of `r` (operator, commanded, executed, joints) from tick `from` on.
void scoreSmoothness(MotionReport& r, const Demonstration& demo, const RunSeries& comp, const RunSeries& none, std::size_t from);

/// One motion through the link and the controller, with and without compensation.
struct MotionReport {
  DemoInfo info;
  controller::ChannelVector rms_comp, rms_nocomp, rms_exec_comp, rms_exec_nocomp;  // SI units
  // Causal floor: the RMS of a perfect predictor that starts when the robot
  // detects the onset (the delayed reference before: nothing can know of the
  // motion earlier). No compensation can do better than this.
  controller::ChannelVector rms_floor;
  // The floor taken apart: a perfect predictor from the arrival of the first
  // packet stamped at or after the motion's true start (unavoidable), from the
  // robot's onset detection with a zero hold (+ detection), and with the
  // former 0.2 s reorder hold on top (+ hold).
  controller::ChannelVector rms_floor_unavoidable, rms_floor_detect, rms_floor_hold;
  // The detection floor entered smoothly: from the delayed reference at detection
  // to the perfect predictor through the controller's transition (its limits).
  controller::ChannelVector rms_floor_smooth = controller::ChannelVector::Zero();
  // The clairvoyant smooth floors (clairvoyant.hpp): the delayed reference until
  // detection, then the command that minimises the scored right-hand error knowing
  // the whole future, within part 1's bounds relaxed per axis (|step| <= 5 mm per
  // tick, |second difference over 50 ms| / (50 ms)^2 <= k x the operator's peak
  // acceleration), k = 2 and k = 4; right-hand channels only (the others zero).
  controller::ChannelVector rms_floor_clair2 = controller::ChannelVector::Zero(), rms_floor_clair4 = controller::ChannelVector::Zero();
  struct ClairvoyantDiagnostics {
    int problems = 0, polished = 0, iterations = 0;
    double primal_residual = 0, dual_residual = 0, relative_gap = 0;  // worst over the motion's problems
    double seconds = 0;  // wall time of the motion's QPs
  } clair;
  // The plain delayed baseline without the jitter buffer (the newest packet).
  controller::ChannelVector rms_nocomp_newest;
  // The oracle posterior floor (oracle.hpp): the delayed reference until this
  // robot's detection, then the true task's ProMP conditioned on the motion's
  // whole recording (non-causal), entered as a jump (zero hold) and through
  // the controller's transition (smooth); zero when the task is not in the set.
  controller::ChannelVector rms_floor_posterior = controller::ChannelVector::Zero(),
                            rms_floor_posterior_smooth = controller::ChannelVector::Zero();
  // The engine's own prediction as the command, perfect elsewhere: the delayed reference until
  // detection, then the right hand's predictive mean at now + tau_b on every tick the engine
  // predicts (zero hold, no transition) and the operator's future on the others (optimistic:
  // the prediction's own error, nothing of the blending's). Right-hand channels only.
  controller::ChannelVector rms_floor_promp_mean = controller::ChannelVector::Zero();
  Eigen::Vector3d posterior_fit_sq = Eigen::Vector3d::Zero();  // right hand: sum over the motion's range of (posterior - truth)^2
  int posterior_fit_samples = 0;
  // Scored samples, and those scored at or after the detection (t - tau_b >= detect),
  // with the right hand's sums of squared errors over the latter (compensated, none).
  int samples = 0, samples_after_detect = 0;
  Eigen::Vector3d post_sq_comp = Eigen::Vector3d::Zero(), post_sq_none = Eigen::Vector3d::Zero();
  // The engine's posterior predictive spread of the right hand at the commanded
  // time (now + tau_b), over the compensated run's ticks with the engine
  // predicting: sums of its std^2, of the squared error of its mean against the
  // operator then, of the delayed reference's and the command's (same instants);
  // `first_*` at the first such tick (the first prediction after the detection).
  struct Spread {
    int ticks = 0;
    Eigen::Vector3d std_sq = Eigen::Vector3d::Zero(), err_sq = Eigen::Vector3d::Zero(), delayed_sq = Eigen::Vector3d::Zero(),
                    command_sq = Eigen::Vector3d::Zero();
    double first_time = -1;  // robot time of the first prediction (-1: none)
    Eigen::Vector3d first_std = Eigen::Vector3d::Zero(), first_err = Eigen::Vector3d::Zero(), first_delayed = Eigen::Vector3d::Zero();
  } spread;
  // The (task, alpha, t0) the compensated run's engine predicted with (at its
  // last predicting tick; task -1: never predicted), the (task, alpha) re-selections,
  // and what the oracle (oracle.hpp) says they should be.
  int engine_task = -1;
  double engine_alpha = 0, engine_start = 0;
  std::uint32_t reselections = 0;
  MotionTruth truth;
  // Smoothness, hands [0] left [1] right: operator, commanded (compensation /
  // none), executed (FK of the joint commands; compensation / none).
  Smoothness op[2], cmd_comp[2], cmd_none[2], exec_comp[2], exec_none[2];
  // Joint commands: largest step / (v_max x 10 ms) over joints and ticks, and
  // the ticks where some joint's step exceeds its velocity limit x 10 ms.
  double joint_step_ratio_comp = 0, joint_step_ratio_none = 0;
  int joint_violations_comp = 0, joint_violations_none = 0;
  // Transitions: the largest reference jump absorbed (hands) and the (task,
  // alpha) restarts past half of the motion, with their largest jump.
  double max_jump = 0, max_jump_late = 0;
  int restarts_late = 0;
  std::string recognised;  // task name, or "" if none
  int fallbacks = 0;
  int held_ticks = 0;      // IK ticks held (QP infeasible)
  double min_distance = 1e9;
  // After a fall-back: RMS of the hands from fall-back + settle to the end.
  double tail_hand_rms_comp = 0, tail_hand_rms_nocomp = 0;
  double fallback_time = -1;
  // Settled: from when the blend back to the delayed reference has ended (robot time) + tau_b to the end.
  double settled_time = -1;
  double settled_hand_rms_comp = 0, settled_hand_rms_nocomp = 0;
  // With a plant (--plant): the executed posture simulated by it (rms_exec_*
  // stay the IK's own state), and what happened to the plant in each run.
  bool has_plant = false;
  controller::ChannelVector rms_sim_comp = controller::ChannelVector::Zero(), rms_sim_nocomp = controller::ChannelVector::Zero();
  PlantMetrics plant_comp, plant_nocomp;
  // tau_b in use in the compensated run (measure_tau_b: over the feedback
  // channel): the first robot time it was the measurement (-1: never), the
  // robot time the first echo arrived (no earlier than tau_f + tau_b: nothing
  // can be measured before), the largest |error| of the tau_b in use against
  // the true mean (DelayModel::trueTauB) from 2 s after the first echo on, the
  // value at the end, the NTP-style RTT / 2.
  double first_echo = -1;
  double tau_b_measured_from = -1, tau_b_max_err_after_2s = 0, tau_b_final = 0, tau_b_ntp = 0;
  std::uint64_t echoes_accepted = 0, echoes_dropped = 0;
  // The right hand's squared errors by phase of the compensated run (phases.hpp).
  PhaseSplit phases;
};

/// Time series of one motion for the plots (operator time grid).
struct Trace {
  std::vector<double> t;
  std::vector<controller::ChannelVector> ideal, delayed, compensated, executed;
  std::vector<controller::ChannelVector> simulated;  // with a plant: its executed posture (compensated run)
  std::vector<PlantSample> plant;                     // with a plant: its per-tick samples (compensated run, robot time)
};

struct ReplayStats {
  std::vector<double> tick_us;  // every tick of the compensated runs
  controller::StageTimer stage[5];
  std::uint64_t overruns = 0, ticks = 0;
  std::uint64_t dropped = 0, late = 0, delivered = 0;
  std::uint64_t received = 0, promp_late_used = 0, promp_observed = 0;  // ProMP observations: all observe() calls and the late ones used
};

/// A ProMP set of one task family, filled at run time (datasets other than
/// Multiple Tasks are trained in memory from their training demos).
using SmallSizes = promp::PrimitiveSizes<1, controller::kChannels, 25, 10, 101, 200, 100>;

/// The rows of one split ("train"/"test") of a dataset in the manifest.csv of
/// a folder written by `prescient-hil datasets`, in order. Throws when none.
std::vector<DemoInfo> readManifest(const std::string& dir, const std::string& dataset, const std::string& split);

/// The demonstrations of one split ("train"/"test") of a dataset folder written
/// by `prescient-hil datasets` (its manifest.csv). Throws when none.
std::vector<std::pair<DemoInfo, Demonstration>> loadDatasetSplit(const std::string& dir, const std::string& dataset,
                                                                 const std::string& split);

/// Trains the one-task ProMP family of `dataset` (its <dataset>.spec in the
/// datasets folder `dir`) in memory and fills runtime tables; `names` gets the task name.
std::unique_ptr<promp::PrimitiveSet<SmallSizes>> trainOneTaskSet(const std::string& dir, const std::string& dataset,
                                                                 std::vector<std::string>& names);

struct ReplayOptions {
  DelayModel delay;
  bool progress = true;
  int trace_index = 0;  // motion whose time series are kept for the plots (-1: none)
  Plant* plant = nullptr;  // when set: it plays the robot (reset per run, stepped after every tick)
  OracleOptions oracle;    // diagnostics (oracle.hpp): kNone unless --oracle
};

/// Replays every demo of `tests` through Controller<Sizes> bound to `set`.
template <class Sizes>
std::vector<MotionReport> replay(const promp::PrimitiveSet<Sizes>& set, const char* const* task_names,
                                 const std::vector<std::pair<DemoInfo, Demonstration>>& tests, const ReplayOptions& options,
                                 ReplayStats& stats, Trace* trace);

/// "The operator changes their mind": a test motion of `first` that switches
/// midway to a path no primitive has (the hand turns away and up).
std::pair<DemoInfo, Demonstration> changeOfMind(const std::pair<DemoInfo, Demonstration>& demo, double switch_fraction);

/// Table S2-style text report and CSV; plots as SVG into `out_dir`.
std::string formatReport(const std::string& title, const std::vector<MotionReport>& reports, const DelayModel& delay);
std::string reportCsv(const std::vector<MotionReport>& reports);
/// "Is part 5 reachable?" (oracle.cpp): the run's ratio against the detection, clairvoyant and
/// oracle posterior floors, the margin to `target_factor` x the detection floor in mm, and the
/// engine's predictive spread; `oracle` says what the run's engine was given.
std::string formatReachability(const std::vector<MotionReport>& reports, const OracleOptions& oracle, double target_factor = 1.15);
/// The report group of a motion ("bottle (free)", "box handling", "scenario1", ...).
std::string reportGroup(const MotionReport& r);
std::string svgPlot(const Trace& trace, const std::string& title, double tau_b);
/// The plotted time series as CSV: t, then ideal/delayed/compensated/executed of every channel (SI units).
std::string traceCsv(const Trace& trace);
std::string svgHistogram(const std::vector<double>& tick_us, const std::string& title);

/// RMS of the right hand's three coordinates of a per-channel RMS (SI units).
double handRms(const controller::ChannelVector& rms);
/// Hand RMS ratio compensated / uncompensated, averaged over motions, per coordinate (x, y, z of the right hand).
Eigen::Vector3d handRatio(const std::vector<MotionReport>& reports);
/// The same for the causal floor (perfect prediction from the detected onset) / uncompensated.
Eigen::Vector3d handFloorRatio(const std::vector<MotionReport>& reports);
/// The clairvoyant smooth floor under part 1's bounds exactly as replay_test reads them: at most
/// n - n/2 - 1 motions above 2x the operator's peak acceleration (4x), the rest 2x; per axis the
/// motions that gain most take 4x (a relaxation: still a lower bound).
Eigen::Vector3d clairvoyantMedianWorstRatio(const std::vector<MotionReport>& reports);
/// The same for any per-motion RMS member (numerator) over uncompensated.
Eigen::Vector3d handRatioOf(const std::vector<MotionReport>& reports, controller::ChannelVector MotionReport::*member);

// ---- The replay's building blocks, public so that the real link over UDP
// (hil/udp) streams, delays and scores a motion exactly as the replay does.

/// The floating-base pose at which the posture q stands with its left sole
/// where it is at home (base = identity, homePosture): flat on the floor. A
/// recorded first posture can lean (the IK settled on its first reference with
/// the feet flat and the root tilted); starting it at base = identity would put
/// the feet at that tilt (issue 12: the box tasks started on a sole edge).
kinematics::Pose standingBase(const ik::NancyIk::JointVector& q);

/// Robot tick [s], operator packet period (50 Hz) [s], and how long the
/// operator stays still after the recording [s].
struct ReplayTiming {
  double tick, packet_period, tail_still;
};
ReplayTiming replayTiming();

/// The operator's reference at operator time t (demo at 100 Hz, held after its end).
controller::ChannelVector operatorReferenceAt(const Demonstration& d, double t);

/// Operator times [s] of the packets the replay sends for `d`, in sequence order.
std::vector<double> packetTimes(const Demonstration& d);

/// One operator packet: `sequence`, stamped `operator_time_ns`, the channels of `y`, `echo`.
link::Packet<controller::kChannels> operatorPacket(std::uint32_t sequence, std::int64_t operator_time_ns, const controller::ChannelVector& y,
                                                   const link::Echo& echo = {});
/// A packet encoded with the published test key (link/test_key.hpp): one datagram.
std::vector<std::uint8_t> testKeyedDatagram(const link::Packet<controller::kChannels>& p);

/// The operator's packet stream of `d` as the replay sends it (and the UDP
/// operator, and the controller benchmark): packet k at operator time
/// times[k] (packetTimes), sequence k, the operator's reference then.
struct OperatorStream {
  explicit OperatorStream(const Demonstration& d);
  /// Packet k, stamped at times[k] rounded to the ns, carrying `echo`.
  link::Packet<controller::kChannels> packet(std::size_t k, const link::Echo& echo = {}) const;
  const Demonstration* demo;
  std::vector<double> times;
};

/// Seed of the network draws of one motion (the same for both replay runs).
unsigned long long motionSeed(const DelayModel& dm, const std::string& motion_name);

/// The network's treatment of one packet, drawn in the replay's order:
/// tau = max(0, tau_f,D + sigma N(0,1)); lost with probability `loss`; if
/// not lost, duplicated with probability `duplicate`, the copy arriving
/// `duplicate_extra` [s] after the original.
struct DatagramFate {
  double tau = 0;
  bool lost = false, duplicated = false;
  double duplicate_extra = 0;
};
DatagramFate drawDatagramFate(tools::Rng& rng, const DelayModel& dm);

/// Robot time [s] of the replay's last tick for `d` (ticks 0..ceil(end / tick)).
double sessionEnd(const Demonstration& d, const DelayModel& dm);
int sessionTicks(const Demonstration& d, const DelayModel& dm);

/// The controller settings the replay runs with.
template <class Sizes, class Robot = kinematics::NancyRobot>
typename controller::Controller<Sizes, Robot>::Settings replaySettings(const DelayModel& dm, bool compensation) {
  typename controller::Controller<Sizes, Robot>::Settings s;
  s.compensation = compensation;
  s.tau_b_s = dm.tau_b;
  s.estimate_tau_b = dm.estimate_tau_b;
  s.measure_tau_b = dm.measure_tau_b;
  // No reorder hold: the ProMP takes every packet at once (late ones too, their
  // updates commute) and the jitter buffer puts the delayed reference in order.
  s.receiver.hold_ns = 0;
  s.receiver.key = link::insecureTestKey();  // host tool: the published test key (link/test_key.hpp)
  return s;
}

/// What the operator sees at operator time t: the robot's per-tick series
/// (tick j at robot time j * tick) at t - tau_b.
controller::ChannelVector seenByOperator(const std::vector<controller::ChannelVector>& series, double t, double tau_b);

/// RMS over the demo's samples (from operator time `from`) of what the
/// operator sees against their own reference.
controller::ChannelVector rmsSeen(const Demonstration& d, const std::vector<controller::ChannelVector>& series, double tau_b,
                                  double from = 0);

}  // namespace prescient::hil
