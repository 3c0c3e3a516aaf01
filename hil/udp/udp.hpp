#pragma once
// The real link over UDP (issue 6): three processes of prescient-hil on the
// loopback interface, sharing CLOCK_MONOTONIC (so their clocks are exactly
// "synchronised") and one common epoch (operator time 0 = robot time 0):
//
//   udp-operator  streams one test motion's reference channels at 50 Hz in
//                 real time (absolute deadlines), link::encode'd, to the relay
//   udp-relay     the userspace delay relay (Linux netem is not available):
//                 draws each packet's fate from the replay's delay model with
//                 the replay's RNG stream for that motion (drawDatagramFate,
//                 motionSeed), holds it in a fixed-size timer queue and
//                 forwards it to the robot at receipt time + tau
//   udp-robot     the 100 Hz controller tick on absolute deadlines
//                 (clock_nanosleep TIMER_ABSTIME), every pending datagram
//                 received each tick with its kernel arrival time
//                 (SO_TIMESTAMPNS), deadline misses counted, the command
//                 series written out at the end
//
// `prescient-hil udp` (runSession) creates the three sockets bound to
// 127.0.0.1 port 0 (ephemeral: parallel sessions never collide), hands each
// child its socket as fd 3 and the peers' ports, waits for them, and scores
// the robot's series exactly as the replay scores its own (rmsSeen). The
// no-compensation baseline comes from the in-process replay of the same
// motion and seed, or (--baseline udp) from a second real-time session.
#include <cstdint>
#include <string>
#include <vector>

#include "replay/replay.hpp"

namespace prescient::hil::udp {

struct SessionOptions {
  std::string dataset = "multiple_tasks";
  std::string data_dir;         // datasets folder (manifest.csv)
  std::string motion = "0";     // index into the test split, name (bottle_table_00) or file
  DelayModel delay;
  double duration = -1;         // > 0: stream only the first `duration` s of the motion
  double start_margin = 1.0;    // children start-up time before the common epoch [s]
  bool realtime = true;         // try SCHED_FIFO + mlockall in the robot (reported either way)
  // The robot wakes this long before each deadline, warms its caches and
  // spins to the deadline, so the tick does not start cold (issue 15). 0: off
  // (--warm 0). Default 0.5 ms. warm_mode "dry": the datagrams already pending
  // are received first (early_receive), then the tick is run ahead on the
  // controller's saved state and the state restored (code, tables, stack and
  // object all cached), repeated while another run fits before the deadline,
  // then Controller::warm(); "touch": Controller::warm() only (one load per
  // line of the controller object and of the ProMP tables the next tick uses).
  // Neither counts in the work per tick (the window's receive + tick).
  double warm_us = 500;
  std::string warm_mode = "dry";
  // The robot's attribution probes of its slow ticks (issue 15; robotMain's --probe): on by default.
  bool probe = true;
  // The robot's loop (issue 15): receive the pending datagrams in the warm
  // step (the dry runs then run the tick's own work ahead; the window's
  // receive is then usually empty), and its memory in huge pages. Both on by default.
  bool early_receive = true;
  bool huge_pages = true;
  bool udp_baseline = false;    // no-compensation baseline from a second UDP session
  std::string exe = "/proc/self/exe";  // the prescient-hil binary the roles run in
  std::string out_dir;          // children's logs and series; report.txt
  // "mujoco": the robot process steps a MuJoCo plant (hil/plant, the replay's
  // --plant model) with its joint commands after each tick's timed window and
  // reports falls, slip and CoP margin. Empty: no plant.
  std::string plant;
  std::string urdf;             // the plant's URDF (prescient-hil's default: iCubNancy01)
  std::string inject_crash;     // test only: "operator" | "relay" | "robot" aborts 1 s in
  bool progress = true;
};

/// Quantiles of a sample (us).
struct Spread {
  double median = 0, p99 = 0, max = 0;
};
Spread spreadOf(std::vector<double> v);

/// One real-time session (one robot run) and what its processes counted.
struct SessionRun {
  std::vector<controller::ChannelVector> reference, executed;  // per tick, resampled on the nominal tick grid
  std::string recognised;
  int fallbacks = 0, held = 0;
  double min_distance = 1e9;
  double tau_b_final = 0, tau_b_ntp = 0;  // the robot's tau_b in use at the end, its NTP-style RTT/2 (issue 11)
  std::uint64_t echoes_accepted = 0, echoes_dropped = 0;
  double fallback_time = -1;
  // operator
  std::uint64_t sent = 0;
  Spread send_late_us;
  // relay
  std::uint64_t relay_received = 0, relay_lost = 0, relay_duplicated = 0, relay_forwarded = 0, relay_overflow = 0,
                relay_undecodable = 0;
  Spread forward_late_us;
  // robot
  std::uint64_t robot_received = 0, delivered = 0, dropped = 0, late = 0, duplicate = 0;
  int ticks = 0;
  std::uint64_t late_starts = 0;  // tick started more than 1 ms after its deadline
  std::uint64_t overruns = 0;     // tick ended after the next deadline
  std::uint64_t deadline_misses = 0;  // ticks with either
  Spread work_us;                 // wake-up to end of the tick: receive + controller tick, nothing else
  Spread receive_us;              // of the work: wake-up to the end of the receive loop
  Spread cycle_us;                // wake-up to end of the cycle: + the feedback send and the tool's recording
  Spread warm_us;                 // the warm step (when on), before the deadline
  std::uint64_t warm_late = 0;
  std::uint64_t dry_runs = 0;     // dry runs of the warm step (--warm-mode dry), all ticks    // warm steps that ended after the deadline (the tick then starts late)
  Spread tick_us;                 // the controller's own total per tick
  Spread wake_late_us;            // wake-up - deadline
  std::string scheduling;         // what the robot got (SCHED_FIFO or not, mlockall)
  std::vector<std::string> attribution;  // the probes' findings on the slow ticks (one line each; empty with --probe off)
  std::uint64_t received_early = 0;      // datagrams received in the warm step (--early-receive)
  std::uint64_t rerun_identical = 0, rerun_differs = 0;  // re-runs of the slow ticks: bit-identical to the real tick or not
  double startup_slack_s = 0;     // robot ready this long before the epoch
  // With a plant (SessionOptions::plant): what the robot process's plant reported.
  struct Plant {
    bool on = false;
    bool fell = false, fell_absolute = false;  // the replay's rules (plant/plant.hpp)
    std::string fall_rule;
    double fall_time = -1, max_drop_vs_command = 0, max_tilt_vs_command_deg = 0, max_root_drop = 0, max_tilt_deg = 0;
    double slip_mm = 0, margin_min = 0, margin_p1 = 0;
    int ticks = 0, ticks_outside = 0, ticks_below_1cm = 0, saturated_ticks = 0;
    double track_rms_deg = 0, wall_s = 0, step_us_max = 0;
  } plant;
};

struct SessionResult {
  DemoInfo info;
  MotionReport udp;      // compensated from the UDP session; no-compensation from `baseline`
  MotionReport replay;   // in-process replay of the same motion and seed (both runs)
  SessionRun comp, none;  // none: only with udp_baseline
  std::uint64_t replay_delivered = 0, replay_dropped = 0, replay_late = 0;  // the replay's link counters (compensated run)
  std::string baseline;  // "in-process replay" | "UDP session"
  double wall_s = 0;
};

/// Runs the session(s); throws std::runtime_error with one line on any failure
/// (children are killed and reaped first).
SessionResult runSession(const SessionOptions& o);

/// The Table S2-style report, the UDP-vs-replay comparison, link counters,
/// deadline misses and tick times.
std::string formatSession(const SessionResult& r, const SessionOptions& o);

/// Hand RMS (right hand, over x/y/z) of a report channel vector [m].
double rightHandRms(const controller::ChannelVector& rms);

/// The motion, trimmed to its first `duration` s when duration > 0.
Demonstration trimmed(Demonstration d, double duration);

// The three roles (hidden subcommands udp-operator, udp-relay, udp-robot).
int operatorMain(const std::vector<std::string>& args);
int relayMain(const std::vector<std::string>& args);
int robotMain(const std::vector<std::string>& args);

}  // namespace prescient::hil::udp
