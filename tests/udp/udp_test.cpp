// The real link over UDP (issue 6): one Multiple Tasks test motion streamed in
// real time by an operator process through the userspace delay relay to the
// robot process's 100 Hz loop; the compensated right-hand error the operator
// sees must be within 20% of the in-process replay's on the same motion and
// seed (compared on the hand RMS over x/y/z: per-coordinate numbers are
// printed, they carry the robot loop's real timing noise). A crashing role
// gives one error and leaves no process behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "udp/udp.hpp"

namespace {

using namespace prescient::hil;
namespace fs = std::filesystem;

bool haveDatasets() { return fs::exists(fs::path(PRESCIENT_DATASETS_DIR) / "manifest.csv"); }

udp::SessionOptions options(const std::string& out) {
  udp::SessionOptions o;
  o.data_dir = PRESCIENT_DATASETS_DIR;
  o.exe = PRESCIENT_HIL_EXE;
  o.out_dir = (fs::path(PRESCIENT_TEST_TMP) / out).string();
  o.motion = "bottle_table_00";  // 6.5 s + 3 s still + tau_f + tau_b + 0.5 s: an 11.5 s session
  o.delay.tau_f = 0.75;
  o.delay.tau_b = 0.75;
  o.delay.jitter = 0.1;
  o.progress = false;
  return o;
}

TEST(UdpSession, CompensatedErrorWithin20PercentOfTheReplay) {
  if (!haveDatasets()) GTEST_SKIP() << "skipped: datasets not found at " << PRESCIENT_DATASETS_DIR << " (build the 'datasets' target)";
  const udp::SessionOptions o = options("session");
  const udp::SessionResult r = udp::runSession(o);
  std::printf("%s", udp::formatSession(r, o).c_str());
  using prescient::controller::kRHandX;
  for (int k = 0; k < 3; ++k)
    std::printf("[udp] right hand %c compensated RMS: UDP %.3f cm, replay %.3f cm\n", "xyz"[k], 100 * r.udp.rms_comp[kRHandX + k],
                100 * r.replay.rms_comp[kRHandX + k]);
  const double u = udp::rightHandRms(r.udp.rms_comp), p = udp::rightHandRms(r.replay.rms_comp);
  std::printf("[udp] right hand RMS over x/y/z: UDP %.3f cm, replay %.3f cm, ratio %.3f; deadline misses %llu of %d ticks; "
              "work per tick median %.1f us, p99 %.1f us, max %.1f us; wall %.1f s\n",
              100 * u, 100 * p, u / p, static_cast<unsigned long long>(r.comp.deadline_misses), r.comp.ticks + 1, r.comp.work_us.median,
              r.comp.work_us.p99, r.comp.work_us.max, r.wall_s);
  // The link carried the motion: every packet the model did not lose reached the robot.
  EXPECT_GT(r.comp.sent, 400u);
  EXPECT_EQ(r.comp.relay_received, r.comp.sent);
  EXPECT_EQ(r.comp.relay_forwarded + r.comp.relay_lost, r.comp.relay_received + r.comp.relay_duplicated);
  EXPECT_EQ(r.comp.robot_received, r.comp.relay_forwarded);
  EXPECT_GT(r.comp.delivered, 400u);
  // The same network as the replay's (same draws): about the same packets reach the ProMP
  // (a packet on a tick boundary may go either way with real timing).
  std::printf("[udp] delivered to the controller: UDP %llu, replay %llu\n", static_cast<unsigned long long>(r.comp.delivered),
              static_cast<unsigned long long>(r.replay_delivered));
  EXPECT_NEAR(static_cast<double>(r.comp.delivered), static_cast<double>(r.replay_delivered), 0.05 * static_cast<double>(r.replay_delivered));
  // The robot loop (issue 15): the warm step received most datagrams ahead of
  // the deadline (--early-receive, the default), the attribution is in the
  // report, and every slow tick run again on the same state and datagrams
  // gave the real tick's output bit for bit.
  EXPECT_GT(r.comp.received_early, r.comp.robot_received / 2);
  EXPECT_LE(r.comp.received_early, r.comp.robot_received);
  EXPECT_FALSE(r.comp.attribution.empty());
  EXPECT_EQ(r.comp.rerun_differs, 0u);
  std::printf("[udp] slow ticks re-run: %llu bit-identical, %llu different; datagrams received in the warm step %llu of %llu\n",
              static_cast<unsigned long long>(r.comp.rerun_identical), static_cast<unsigned long long>(r.comp.rerun_differs),
              static_cast<unsigned long long>(r.comp.received_early), static_cast<unsigned long long>(r.comp.robot_received));
  // The robot ran the replay's ticks.
  EXPECT_EQ(r.comp.ticks, sessionTicks(readDemo((fs::path(PRESCIENT_DATASETS_DIR) / r.info.file).string()), o.delay));
  ASSERT_GT(p, 0);
  EXPECT_LE(std::abs(u - p), 0.2 * p) << "UDP " << 100 * u << " cm vs replay " << 100 * p << " cm";
}

int runCli(const std::vector<std::string>& args, std::string& err) {
  const std::string log = (fs::path(PRESCIENT_TEST_TMP) / "cli.err").string();
  fs::create_directories(PRESCIENT_TEST_TMP);
  std::string cmd = std::string("'") + PRESCIENT_HIL_EXE + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " >/dev/null 2>'" + log + "'";
  const int st = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  err = ss.str();
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(UdpSession, BadInputIsOneErrorLine) {
  std::string err;
  EXPECT_EQ(runCli({"udp", "--tau-f", "soon"}, err), 1);
  EXPECT_EQ(err, "error: --tau-f: bad duration 'soon' (e.g. 750ms or 0.75s)\n");
  EXPECT_EQ(runCli({"udp", "--loss", "1.5"}, err), 1);
  EXPECT_EQ(err.rfind("error: --loss", 0), 0u) << err;
  if (!haveDatasets()) return;
  EXPECT_EQ(runCli({"udp", "--data", PRESCIENT_DATASETS_DIR, "--motion", "999", "--out", PRESCIENT_TEST_TMP "/bad"}, err), 1);
  EXPECT_EQ(err.rfind("error: udp: --motion 999: the test split has 41 motions", 0), 0u) << err;
  EXPECT_EQ(runCli({"udp-robot", "--fd", "3"}, err), 1);
  EXPECT_EQ(err, "error: udp-robot: missing option --epoch-ns\n");
}

TEST(UdpSession, ACrashingRoleStopsTheOthers) {
  if (!haveDatasets()) GTEST_SKIP() << "skipped: datasets not found at " << PRESCIENT_DATASETS_DIR;
  udp::SessionOptions o = options("crash");
  o.start_margin = 0.3;
  o.inject_crash = "relay";
  std::string what;
  try {
    (void)udp::runSession(o);
  } catch (const std::exception& e) {
    what = e.what();
  }
  std::printf("[udp] injected relay crash: %s\n", what.c_str());
  EXPECT_NE(what.find("udp-relay (pid "), std::string::npos) << what;
  EXPECT_NE(what.find("killed by signal 6"), std::string::npos) << what;
  EXPECT_EQ(what.find('\n'), std::string::npos);
  // No role survives: every pid the session started is gone (reaped).
  std::ifstream pids(fs::path(o.out_dir) / "comp-pids.txt");
  std::string role;
  int pid = 0, n = 0;
  while (pids >> role >> pid) {
    ++n;
    EXPECT_EQ(kill(pid, 0), -1) << role << " " << pid << " still exists";
    EXPECT_EQ(errno, ESRCH);
  }
  EXPECT_EQ(n, 3);
}

}  // namespace
