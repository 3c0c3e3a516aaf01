// `prescient-hil udp`: spawns the three roles, waits for them, scores the
// robot's series like the replay does (see udp.hpp).
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "prescient/multiple_tasks/promp_tables.hpp"
#include "udp/udp.hpp"
#include "udp/udp_internal.hpp"

namespace prescient::hil::udp {

using namespace detail;
using controller::ChannelVector;
using controller::kChannels;
namespace fs = std::filesystem;
namespace mt = generated::multiple_tasks;

double rightHandRms(const ChannelVector& rms) { return std::sqrt(rms.segment<3>(controller::kRHandX).squaredNorm() / 3.0); }

namespace {

constexpr double kPlantStartupS = 3.0;  // extra start-up margin with --plant: MJCF build, compile, 1 s of settling

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void onSignal(int) { g_interrupted = 1; }

// SIGINT/SIGTERM while the session runs: stop the children, then fail.
class SignalGuard {
 public:
  SignalGuard() {
    struct sigaction sa {};
    sa.sa_handler = onSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
    g_interrupted = 0;
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  ~Fd() { reset(); }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  void reset() {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

struct Child {
  std::string role;
  pid_t pid = -1;
  std::string log;
  bool done = false;
  int status = 0;
};

std::string lastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  if (last.rfind("error: ", 0) == 0) last = last.substr(7);
  return last;
}

std::string describe(const Child& c) {
  std::string s = c.role + " (pid " + std::to_string(c.pid) + ") ";
  if (WIFSIGNALED(c.status)) {
    const int sig = WTERMSIG(c.status);
    s += "was killed by signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
  } else {
    s += "exited with status " + std::to_string(WEXITSTATUS(c.status));
  }
  const std::string why = lastLine(c.log);
  if (!why.empty()) s += ": " + why;
  return s;
}

// fork + exec of `exe role args...`, its socket as fd 3, stdout/stderr to `log`.
// The child dies with the parent (PR_SET_PDEATHSIG), so no orphan survives a killed session.
pid_t spawn(const std::string& exe, const std::string& role, const std::vector<std::string>& args, int sock, const std::string& log) {
  std::vector<std::string> all = {exe, role};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : all) argv.push_back(s.data());
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const int log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) throw Error(log + ": cannot create: " + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) {
    const int e = errno;
    close(log_fd);
    throw Error(std::string("fork: ") + std::strerror(e));
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    (void)prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    dup2(log_fd, 1);
    dup2(log_fd, 2);
    if (sock == 3) {
      fcntl(3, F_SETFD, 0);
    } else {
      dup2(sock, 3);
    }
    const int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd >= 0) dup2(null_fd, 0);
    execv(exe.c_str(), argv.data());
    const char msg[] = "error: exec of the prescient-hil binary failed\n";
    (void)!write(2, msg, sizeof msg - 1);
    _exit(127);
  }
  close(log_fd);
  return pid;
}

void stopAll(std::vector<Child>& children) {
  for (auto& c : children)
    if (!c.done && c.pid > 0) kill(c.pid, SIGTERM);
  const std::int64_t give_up = monoNs() + 1000000000LL;
  for (;;) {
    bool alive = false;
    for (auto& c : children) {
      if (c.done || c.pid <= 0) continue;
      if (waitpid(c.pid, &c.status, WNOHANG) == c.pid) c.done = true;
      else alive = true;
    }
    if (!alive) return;
    if (monoNs() > give_up) break;
    usleep(10000);
  }
  for (auto& c : children)
    if (!c.done && c.pid > 0) {
      kill(c.pid, SIGKILL);
      (void)waitpid(c.pid, &c.status, 0);
      c.done = true;
    }
}

double kvNum(const std::map<std::string, std::string>& kv, const std::string& key, const std::string& file) {
  const auto it = kv.find(key);
  if (it == kv.end()) throw Error(file + ": no '" + key + "'");
  return std::strtod(it->second.c_str(), nullptr);
}

Spread kvSpread(const std::map<std::string, std::string>& kv, const std::string& name, const std::string& file) {
  return {kvNum(kv, name + "_median", file), kvNum(kv, name + "_p99", file), kvNum(kv, name + "_max", file)};
}

// The robot's series on the nominal grid (tick j at j * 10 ms): linear
// interpolation in the ticks' actual times, so late ticks count as late.
std::vector<ChannelVector> onNominalGrid(const std::vector<double>& t, const std::vector<ChannelVector>& v, double tick) {
  std::vector<ChannelVector> out(v.size());
  std::size_t k = 0;
  for (std::size_t j = 0; j < v.size(); ++j) {
    const double tj = static_cast<double>(j) * tick;
    while (k + 1 < t.size() && t[k + 1] <= tj) ++k;
    if (tj <= t[k] || k + 1 >= t.size()) {
      out[j] = v[k];
    } else {
      const double f = (tj - t[k]) / (t[k + 1] - t[k]);
      out[j] = (1 - f) * v[k] + f * v[k + 1];
    }
  }
  return out;
}

SessionRun readRun(const std::string& prefix) {
  SessionRun r;
  const std::string csv = prefix + "-robot.csv";
  std::ifstream in(csv);
  if (!in) throw Error(csv + ": missing");
  std::string line;
  std::getline(in, line);
  std::vector<double> t;
  std::vector<ChannelVector> ref, exec;
  while (std::getline(in, line)) {
    std::vector<double> f;
    const char* p = line.c_str();
    while (*p) {
      char* end = nullptr;
      f.push_back(std::strtod(p, &end));
      if (end == p) throw Error(csv + ": malformed line");
      p = *end == ',' ? end + 1 : end;
    }
    if (f.size() != 5 + 2 * kChannels) throw Error(csv + ": malformed line");
    t.push_back(f[1] * 1e-9);
    ChannelVector a, b;
    for (int c = 0; c < kChannels; ++c) {
      a[c] = f[5 + static_cast<std::size_t>(c)];
      b[c] = f[5 + kChannels + static_cast<std::size_t>(c)];
    }
    ref.push_back(a);
    exec.push_back(b);
  }
  if (t.empty()) throw Error(csv + ": no ticks");
  const double tick = replayTiming().tick;
  r.reference = onNominalGrid(t, ref, tick);
  r.executed = onNominalGrid(t, exec, tick);

  const std::string rf = prefix + "-robot.txt", of = prefix + "-operator.txt", xf = prefix + "-relay.txt";
  const auto rk = readKeyValues(rf), ok = readKeyValues(of), xk = readKeyValues(xf);
  auto u = [](double x) { return static_cast<std::uint64_t>(x); };
  r.ticks = static_cast<int>(kvNum(rk, "ticks", rf));
  r.robot_received = u(kvNum(rk, "received", rf));
  r.delivered = u(kvNum(rk, "delivered", rf));
  r.dropped = u(kvNum(rk, "dropped", rf));
  r.late = u(kvNum(rk, "late", rf));
  r.duplicate = u(kvNum(rk, "duplicate", rf));
  r.tau_b_final = kvNum(rk, "tau_b_final", rf);
  r.tau_b_ntp = kvNum(rk, "tau_b_ntp", rf);
  r.echoes_accepted = u(kvNum(rk, "echoes_accepted", rf));
  r.echoes_dropped = u(kvNum(rk, "echoes_dropped", rf));
  r.late_starts = u(kvNum(rk, "late_starts", rf));
  r.overruns = u(kvNum(rk, "overruns", rf));
  r.deadline_misses = u(kvNum(rk, "deadline_misses", rf));
  const int task = static_cast<int>(kvNum(rk, "task", rf));
  if (task >= 0 && task < mt::Sizes::kTasks) r.recognised = mt::kTaskNames[task];
  r.fallbacks = static_cast<int>(kvNum(rk, "fallbacks", rf));
  r.fallback_time = kvNum(rk, "fallback_time", rf);
  r.held = static_cast<int>(kvNum(rk, "held", rf));
  r.min_distance = kvNum(rk, "min_distance", rf);
  r.scheduling = rk.count("scheduling") ? rk.at("scheduling") : "";
  r.startup_slack_s = kvNum(rk, "startup_slack_s", rf);
  r.work_us = kvSpread(rk, "work_us", rf);
  r.tick_us = kvSpread(rk, "tick_us", rf);
  r.cycle_us = kvSpread(rk, "cycle_us", rf);
  r.receive_us = kvSpread(rk, "receive_us", rf);
  if (rk.count("warm_us_median")) r.warm_us = kvSpread(rk, "warm_us", rf);
  r.warm_late = u(kvNum(rk, "warm_late", rf));
  r.dry_runs = u(kvNum(rk, "dry_runs", rf));
  r.wake_late_us = kvSpread(rk, "wake_late_us", rf);
  if (rk.count("received_early")) r.received_early = u(kvNum(rk, "received_early", rf));
  if (rk.count("rerun_identical")) r.rerun_identical = u(kvNum(rk, "rerun_identical", rf));
  if (rk.count("rerun_differs")) r.rerun_differs = u(kvNum(rk, "rerun_differs", rf));
  for (int k = 0; rk.count("attribution_" + std::to_string(k)); ++k) r.attribution.push_back(rk.at("attribution_" + std::to_string(k)));
  if (rk.count("plant")) {
    SessionRun::Plant& p = r.plant;
    p.on = true;
    p.fell = kvNum(rk, "plant_fell", rf) != 0;
    p.fell_absolute = kvNum(rk, "plant_fell_absolute", rf) != 0;
    p.fall_rule = rk.at("plant_fall_rule");
    p.fall_time = kvNum(rk, "plant_fall_time", rf);
    p.max_drop_vs_command = kvNum(rk, "plant_max_drop_vs_command", rf);
    p.max_tilt_vs_command_deg = kvNum(rk, "plant_max_tilt_vs_command_deg", rf);
    p.max_root_drop = kvNum(rk, "plant_max_root_drop", rf);
    p.max_tilt_deg = kvNum(rk, "plant_max_tilt_deg", rf);
    p.slip_mm = kvNum(rk, "plant_slip_mm", rf);
    p.margin_min = kvNum(rk, "plant_margin_min", rf);
    p.margin_p1 = kvNum(rk, "plant_margin_p1", rf);
    p.ticks = static_cast<int>(kvNum(rk, "plant_ticks", rf));
    p.ticks_outside = static_cast<int>(kvNum(rk, "plant_ticks_outside", rf));
    p.ticks_below_1cm = static_cast<int>(kvNum(rk, "plant_ticks_below_1cm", rf));
    p.saturated_ticks = static_cast<int>(kvNum(rk, "plant_saturated_ticks", rf));
    p.track_rms_deg = kvNum(rk, "plant_track_rms_deg", rf);
    p.wall_s = kvNum(rk, "plant_wall_s", rf);
    p.step_us_max = kvNum(rk, "plant_step_us_max", rf);
  }
  r.sent = u(kvNum(ok, "sent", of));
  r.send_late_us = kvSpread(ok, "send_late_us", of);
  r.relay_received = u(kvNum(xk, "received", xf));
  r.relay_lost = u(kvNum(xk, "lost", xf));
  r.relay_duplicated = u(kvNum(xk, "duplicated", xf));
  r.relay_forwarded = u(kvNum(xk, "forwarded", xf));
  r.relay_overflow = u(kvNum(xk, "overflow", xf));
  r.relay_undecodable = u(kvNum(xk, "undecodable", xf));
  r.forward_late_us = kvSpread(xk, "forward_late_us", xf);
  return r;
}

// One real-time session: robot, relay, operator; returns what they wrote.
SessionRun runOne(const SessionOptions& o, const Demonstration& demo, const std::string& motion_file, bool compensation) {
  const std::string prefix = (fs::path(o.out_dir) / (compensation ? "comp" : "none")).string();
  for (const char* role : {"-robot.csv", "-robot.txt", "-relay.txt", "-operator.txt"}) fs::remove(prefix + role);
  int robot_port = 0, relay_port = 0, operator_port = 0;
  Fd robot_sock(boundUdpSocket(robot_port)), relay_sock(boundUdpSocket(relay_port)), operator_sock(boundUdpSocket(operator_port));
  const DelayModel& dm = o.delay;
  const int ticks = sessionTicks(demo, dm);
  // The plant's start-up (URDF -> MJCF, compile, 1 s of settling physics) comes before the epoch too.
  const double margin = o.start_margin + (o.plant.empty() ? 0.0 : kPlantStartupS);
  const std::int64_t epoch = monoNs() + static_cast<std::int64_t>(margin * 1e9);
  const std::int64_t until = (static_cast<std::int64_t>(ticks) + 5) * 10000000LL;
  auto crash = [&](const char* role) -> std::vector<std::string> {
    if (o.inject_crash == role) return {"--crash-at", "1"};
    return {};
  };
  std::vector<std::string> robot_args = {"--fd", "3", "--epoch-ns", fmt(epoch), "--ticks", fmt(ticks), "--tau-f", fmt(dm.tau_f),
                                         "--jitter", fmt(dm.jitter), "--tau-b", fmt(dm.tau_b), "--estimate-tau-b",
                                         dm.estimate_tau_b ? "1" : "0", "--measure-tau-b", dm.measure_tau_b ? "1" : "0", "--relay-port",
                                         fmt(relay_port), "--compensation", compensation ? "1" : "0", "--realtime",
                                         o.realtime ? "1" : "0", "--warm-us", fmt(o.warm_us), "--warm-mode", o.warm_mode, "--probe", o.probe ? "1" : "0", "--early-receive", o.early_receive ? "1" : "0", "--huge-pages", o.huge_pages ? "1" : "0", "--out", prefix + "-robot",
                                         "--motion-file", motion_file};
  if (!o.plant.empty()) robot_args.insert(robot_args.end(), {"--plant", o.plant, "--urdf", o.urdf});
  std::vector<std::string> relay_args = {"--fd", "3", "--to-port", fmt(robot_port), "--back-port", fmt(operator_port),
                                         "--tau-b-link", fmt(dm.trueTauB()), "--tau-b-link-std", fmt(dm.tau_b_link_std), "--epoch-ns", fmt(epoch), "--until-ns", fmt(until),
                                         "--tau-f", fmt(dm.tau_f), "--jitter", fmt(dm.jitter), "--loss", fmt(dm.loss), "--duplicate",
                                         fmt(dm.duplicate), "--rng-seed", std::to_string(motionSeed(dm, demo.name)), "--stats",
                                         prefix + "-relay.txt"};
  std::vector<std::string> operator_args = {"--fd", "3", "--to-port", fmt(relay_port), "--epoch-ns", fmt(epoch), "--motion-file",
                                            motion_file, "--duration", fmt(o.duration), "--stats", prefix + "-operator.txt"};
  {
    auto c = crash("robot");
    robot_args.insert(robot_args.end(), c.begin(), c.end());
    c = crash("relay");
    relay_args.insert(relay_args.end(), c.begin(), c.end());
    c = crash("operator");
    operator_args.insert(operator_args.end(), c.begin(), c.end());
  }

  SignalGuard guard;
  std::vector<Child> children;
  std::string failure;
  try {
    const struct {
      const char* role;
      const std::vector<std::string>* args;
      int sock;
    } roles[3] = {{"udp-robot", &robot_args, robot_sock.get()},
                  {"udp-relay", &relay_args, relay_sock.get()},
                  {"udp-operator", &operator_args, operator_sock.get()}};
    for (const auto& r : roles) {
      Child c;
      c.role = r.role;
      c.log = prefix + "-" + std::string(r.role + 4) + ".log";
      c.pid = spawn(o.exe, r.role, *r.args, r.sock, c.log);
      children.push_back(c);
    }
  } catch (const std::exception& e) {
    failure = e.what();
  }
  robot_sock.reset();
  relay_sock.reset();
  operator_sock.reset();
  {
    std::ofstream pids(prefix + "-pids.txt");
    for (const auto& c : children) pids << c.role << ' ' << c.pid << '\n';
  }
  const std::int64_t give_up = epoch + static_cast<std::int64_t>(ticks) * 10000000LL + 15000000000LL;
  if (o.progress) std::fprintf(stderr, "[udp] %s session: %.1f s of robot ticks after a %.1f s start-up margin\n",
                               compensation ? "compensated" : "uncompensated", ticks * 0.01, margin);
  while (failure.empty()) {
    bool alive = false;
    for (auto& c : children) {
      if (c.done) continue;
      const pid_t w = waitpid(c.pid, &c.status, WNOHANG);
      if (w == c.pid) {
        c.done = true;
        if (!(WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0)) failure = describe(c) + "; the other roles were stopped";
      } else if (w < 0 && errno != EINTR) {
        c.done = true;
        failure = c.role + ": waitpid: " + std::strerror(errno);
      } else {
        alive = true;
      }
      if (!failure.empty()) break;
    }
    if (!failure.empty() || !alive) break;
    if (g_interrupted) failure = "interrupted; the roles were stopped";
    else if (monoNs() > give_up) failure = "the session did not finish in time; the roles were stopped";
    else usleep(20000);
  }
  stopAll(children);
  if (!failure.empty()) throw Error("udp session: " + failure);
  return readRun(prefix);
}

}  // namespace

SessionResult runSession(const SessionOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (o.dataset != "multiple_tasks")
    throw Error("udp: --dataset " + o.dataset + ": the robot process runs the committed Multiple Tasks tables; only multiple_tasks is supported");
  if (o.out_dir.empty()) throw Error("udp: no output folder");
  if (!(o.start_margin >= 0.05 && o.start_margin <= 30)) throw Error("udp: --start-margin must be within [0.05, 30] s");
  if (!o.inject_crash.empty() && o.inject_crash != "robot" && o.inject_crash != "relay" && o.inject_crash != "operator")
    throw Error("udp: --inject-crash takes robot, relay or operator");
  if (!o.plant.empty() && (o.plant != "mujoco" || o.urdf.empty())) throw Error("udp: --plant mujoco needs a URDF (--urdf)");
  if (access(o.exe.c_str(), X_OK) != 0) throw Error("udp: " + o.exe + ": not executable");
  const auto tests = loadDatasetSplit(o.data_dir, o.dataset, "test");
  const std::pair<DemoInfo, Demonstration>* pick = nullptr;
  const bool is_index = !o.motion.empty() && o.motion.find_first_not_of("0123456789") == std::string::npos;
  if (is_index) {
    const std::size_t i = std::stoul(o.motion);
    if (i >= tests.size())
      throw Error("udp: --motion " + o.motion + ": the test split has " + std::to_string(tests.size()) + " motions (0.." +
                  std::to_string(tests.size() - 1) + ")");
    pick = &tests[i];
  } else {
    for (const auto& t : tests) {
      const fs::path f(t.first.file);
      if (t.first.file == o.motion || f.filename() == o.motion || f.stem() == o.motion) {
        pick = &t;
        break;
      }
    }
  }
  std::pair<DemoInfo, Demonstration> chosen;
  if (pick) {
    chosen = *pick;
  } else {
    // A demonstration file outside the manifest.
    if (!fs::exists(o.motion)) throw Error("udp: --motion " + o.motion + ": no such test motion (index, name like bottle_table_00, or file)");
    chosen.second = readDemo(o.motion);
    chosen.first = DemoInfo{o.dataset, "test", "", "file", 0, o.motion, chosen.second.time.back()};
  }
  chosen.second = trimmed(chosen.second, o.duration);
  const Demonstration& demo = chosen.second;
  // The operator reads the same file (demo.name, relative to the datasets folder
  // for a manifest motion, also seeds the replay's network).
  const std::string motion_file = pick ? (fs::path(o.data_dir) / chosen.first.file).string() : o.motion;
  fs::create_directories(o.out_dir);

  SessionResult r;
  r.info = chosen.first;
  // The in-process replay of the same motion and seed: the reference numbers.
  {
    ReplayOptions ro;
    ro.delay = o.delay;
    ro.progress = false;
    ro.trace_index = -1;
    ReplayStats stats;
    r.replay = replay(mt::kSet, mt::kTaskNames, {chosen}, ro, stats, nullptr).front();
    r.replay_delivered = stats.delivered;
    r.replay_dropped = stats.dropped;
    r.replay_late = stats.late;
  }
  r.comp = runOne(o, demo, motion_file, true);
  const double tau_b = o.delay.trueTauB();  // what the operator sees: the true return delay
  r.udp.info = chosen.first;
  r.udp.rms_comp = rmsSeen(demo, r.comp.reference, tau_b);
  r.udp.rms_exec_comp = rmsSeen(demo, r.comp.executed, tau_b);
  r.udp.recognised = r.comp.recognised;
  r.udp.fallbacks = r.comp.fallbacks;
  r.udp.held_ticks = r.comp.held;
  r.udp.min_distance = r.comp.min_distance;
  r.udp.fallback_time = r.comp.fallback_time;
  r.udp.tau_b_final = r.comp.tau_b_final;
  r.udp.tau_b_ntp = r.comp.tau_b_ntp;
  r.udp.echoes_accepted = r.comp.echoes_accepted;
  r.udp.echoes_dropped = r.comp.echoes_dropped;
  if (o.udp_baseline) {
    r.none = runOne(o, demo, motion_file, false);
    r.udp.rms_nocomp = rmsSeen(demo, r.none.reference, tau_b);
    r.udp.rms_exec_nocomp = rmsSeen(demo, r.none.executed, tau_b);
    r.baseline = "a second UDP session without compensation";
  } else {
    r.udp.rms_nocomp = r.replay.rms_nocomp;
    r.udp.rms_exec_nocomp = r.replay.rms_exec_nocomp;
    r.baseline = "the in-process replay of the same motion and seed";
  }
  // Smoothness of what the UDP robot commanded and executed (from its first tick).
  scoreSmoothness(r.udp, demo, {&r.comp.reference, &r.comp.executed, nullptr},
                  o.udp_baseline ? RunSeries{&r.none.reference, &r.none.executed, nullptr} : RunSeries{&r.comp.reference, &r.comp.executed, nullptr},
                  0);
  if (!o.udp_baseline) {
    for (int h = 0; h < 2; ++h) {
      r.udp.cmd_none[h] = r.replay.cmd_none[h];
      r.udp.exec_none[h] = r.replay.exec_none[h];
    }
    r.udp.joint_step_ratio_none = r.replay.joint_step_ratio_none;
    r.udp.joint_violations_none = r.replay.joint_violations_none;
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

std::string formatSession(const SessionResult& r, const SessionOptions& o) {
  std::ostringstream s;
  char line[640];
  s << formatReport("prescient real link over UDP, dataset " + o.dataset + ", motion " + r.info.file, {r.udp}, o.delay);
  s << "(compensation: the UDP session; no compensation: " << r.baseline << ")\n";
  std::snprintf(line, sizeof line, "\nUDP session vs in-process replay, same motion and seed, compensated (what the operator sees):\n"
                                   "%-17s %-4s %10s %10s %8s | %10s %10s\n",
                "channel", "unit", "UDP", "replay", "UDP/rep.", "exec. UDP", "exec. rep.");
  s << line;
  for (const ReportChannel& c : reportChannels()) {
    const double a = r.udp.rms_comp[c.channel] * c.scale, b = r.replay.rms_comp[c.channel] * c.scale;
    std::snprintf(line, sizeof line, "%-17s %-4s %10.3f %10.3f %8.3f | %10.3f %10.3f\n", c.label, c.unit, a, b, b > 0 ? a / b : 0.0,
                  r.udp.rms_exec_comp[c.channel] * c.scale, r.replay.rms_exec_comp[c.channel] * c.scale);
    s << line;
  }
  const double hu = rightHandRms(r.udp.rms_comp), hr = rightHandRms(r.replay.rms_comp);
  std::snprintf(line, sizeof line,
                "right hand RMS over x/y/z: UDP %.3f cm, replay %.3f cm (UDP/replay %.3f); no compensation %.3f cm\n"
                "recognised: UDP '%s', replay '%s' (truth '%s'); fall-backs UDP %d, replay %d\n",
                100 * hu, 100 * hr, hr > 0 ? hu / hr : 0.0, 100 * rightHandRms(r.udp.rms_nocomp), r.udp.recognised.c_str(),
                r.replay.recognised.c_str(), r.info.task.c_str(), r.udp.fallbacks, r.replay.fallbacks);
  s << line;
  auto runText = [&](const char* name, const SessionRun& x) {
    std::snprintf(line, sizeof line,
                  "\n%s session:\n"
                  "  operator: %llu packets sent at 50 Hz (send lateness median %.0f us, p99 %.0f us, max %.0f us)\n"
                  "  relay: %llu received, %llu lost by the model, %llu duplicated, %llu forwarded, %llu queue overflows, %llu undecodable "
                  "(forwarding lateness median %.0f us, p99 %.0f us, max %.0f us)\n"
                  "  robot: %llu datagrams received, %llu delivered, %llu dropped (%llu late, %llu duplicates)\n",
                  name, static_cast<unsigned long long>(x.sent), x.send_late_us.median, x.send_late_us.p99, x.send_late_us.max,
                  static_cast<unsigned long long>(x.relay_received), static_cast<unsigned long long>(x.relay_lost),
                  static_cast<unsigned long long>(x.relay_duplicated), static_cast<unsigned long long>(x.relay_forwarded),
                  static_cast<unsigned long long>(x.relay_overflow), static_cast<unsigned long long>(x.relay_undecodable),
                  x.forward_late_us.median, x.forward_late_us.p99, x.forward_late_us.max, static_cast<unsigned long long>(x.robot_received),
                  static_cast<unsigned long long>(x.delivered), static_cast<unsigned long long>(x.dropped),
                  static_cast<unsigned long long>(x.late), static_cast<unsigned long long>(x.duplicate));
    s << line;
    std::snprintf(line, sizeof line,
                  "  robot loop: %d ticks at 100 Hz on absolute deadlines, %s; deadline misses %llu (started > 1 ms late %llu, "
                  "ended after the next deadline %llu)\n"
                  "  wake-up lateness median %.0f us, p99 %.0f us, max %.0f us; work per tick (receive + tick) median %.1f us, "
                  "p99 %.1f us, max %.1f us; controller tick median %.1f us, p99 %.1f us, max %.1f us\n",
                  x.ticks + 1, x.scheduling.c_str(), static_cast<unsigned long long>(x.deadline_misses),
                  static_cast<unsigned long long>(x.late_starts), static_cast<unsigned long long>(x.overruns), x.wake_late_us.median,
                  x.wake_late_us.p99, x.wake_late_us.max, x.work_us.median, x.work_us.p99, x.work_us.max, x.tick_us.median, x.tick_us.p99,
                  x.tick_us.max);
    s << line;
    std::snprintf(line, sizeof line,
                  "  of the work, the receive (system calls, decode) median %.1f us, p99 %.1f us, max %.1f us; whole cycle (+ feedback send, "
                  "recording) median %.1f us, p99 %.1f us, max %.1f us\n",
                  x.receive_us.median, x.receive_us.p99, x.receive_us.max, x.cycle_us.median, x.cycle_us.p99, x.cycle_us.max);
    s << line;
    if (o.warm_us > 0) {
      std::snprintf(line, sizeof line, "  warm step (%s, from %.0f us before each deadline, not in the work per tick) median %.1f us, p99 %.1f us, max %.1f us; ended "
                    "after the deadline %llu; dry runs %.2f per tick\n",
                    o.warm_mode.c_str(), o.warm_us, x.warm_us.median, x.warm_us.p99, x.warm_us.max, static_cast<unsigned long long>(x.warm_late),
                    x.ticks >= 0 ? static_cast<double>(x.dry_runs) / (x.ticks + 1) : 0.0);
      s << line;
    }
    if (!x.attribution.empty()) {
      s << "  attribution of the work per tick (probes on both sides of the window; per tick in " << (&x == &r.comp ? "comp" : "none") << "-robot-ticks.csv):\n";
      for (const std::string& a : x.attribution) s << "    " << a << "\n";
    }
    if (x.plant.on) {
      const SessionRun::Plant& p = x.plant;
      std::snprintf(line, sizeof line,
                    "  plant (%s, stepped after each tick's timed window, max %.0f us): %s; vs the commanded root: drop %.1f cm, tilt %.1f deg; "
                    "absolute: drop %.1f cm, tilt %.1f deg%s; slip %.2f mm; CoP margin min %.2f cm, p1 %.2f cm, outside %d, < 1 cm %d of %d "
                    "ticks; torque-saturated ticks %d; joint tracking RMS %.3f deg; physics %.2f s\n",
                    o.plant.c_str(), p.step_us_max, p.fell ? ("FELL (" + p.fall_rule + " at " + fmt(p.fall_time) + " s)").c_str() : "no fall",
                    100 * p.max_drop_vs_command, p.max_tilt_vs_command_deg, 100 * p.max_root_drop, p.max_tilt_deg,
                    p.fell_absolute ? " (a fall by the absolute rule)" : "", p.slip_mm, 100 * p.margin_min, 100 * p.margin_p1, p.ticks_outside,
                    p.ticks_below_1cm, p.ticks, p.saturated_ticks, p.track_rms_deg, p.wall_s);
      s << line;
    }
  };
  runText("compensated", r.comp);
  std::snprintf(line, sizeof line, "  (the in-process replay's robot, same network: %llu delivered, %llu dropped (%llu late))\n",
                static_cast<unsigned long long>(r.replay_delivered), static_cast<unsigned long long>(r.replay_dropped),
                static_cast<unsigned long long>(r.replay_late));
  s << line;
  if (o.udp_baseline) runText("uncompensated", r.none);
  std::snprintf(line, sizeof line, "wall time %.1f s\n", r.wall_s);
  s << line;
  return s.str();
}

}  // namespace prescient::hil::udp
