// The prescient tick: zero heap per tick over a whole replayed motion,
// bit-identical outputs for identical inputs, bad packets counted and
// harmless, a hold when the link goes silent, and a golden command stream
// (the PX4 change-indicator pattern) that flags any behaviour change.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <utility>
#include <vector>

#include "common/demo_csv.hpp"
#include "controller/replay_ticks.hpp"
#include "common/output.hpp"
#include "prescient/multiple_tasks/promp_tables.hpp"
#include "prescient/controller/controller.hpp"
#include "prescient/link/test_key.hpp"
#include "replay/replay.hpp"
#include "support/alloc_counter.hpp"

namespace {

using namespace prescient;
namespace mt = generated::multiple_tasks;
namespace gen = generated::icub_nancy01;
using C = controller::Controller<mt::Sizes>;

C::Settings keyed() {
  C::Settings s;
  s.receiver.key = link::insecureTestKey();
  return s;
}

const hil::Demonstration& demo() {
  static const hil::Demonstration d = hil::readDemo(std::string(PRESCIENT_DATASETS_DIR) + "/multiple_tasks/test/bottle_table_00.csv");
  return d;
}

struct Datagram {
  std::int64_t arrival_ns;
  std::vector<std::uint8_t> bytes;
};

// 50 Hz packets, tau_f = 750 ms + N(0, 100 ms), seeded.
std::vector<Datagram> network(const hil::Demonstration& d, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> jitter(0.0, 0.1);
  std::vector<Datagram> net;
  std::uint32_t seq = 0;
  // The operator keeps streaming, still, for 3 s after the recording.
  for (std::size_t i = 0; i < d.reference.size() + 300; i += 2) {
    const link::Packet<controller::kChannels> p =
        hil::operatorPacket(seq++, static_cast<std::int64_t>(i) * 10'000'000LL, d.reference[std::min(i, d.reference.size() - 1)]);
    const std::vector<std::uint8_t> b = hil::testKeyedDatagram(p);
    net.push_back({p.operator_time_ns + static_cast<std::int64_t>(std::max(0.0, 0.75 + jitter(rng)) * 1e9), b});
  }
  std::stable_sort(net.begin(), net.end(), [](const Datagram& a, const Datagram& b) { return a.arrival_ns < b.arrival_ns; });
  return net;
}

struct RunResult {
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a over the joint commands' bytes
  std::vector<C::Output> outputs;
  std::size_t allocations = 0;
};

RunResult run(const std::vector<Datagram>& net, int ticks, bool count_allocations, bool keep = false) {
  auto ctl = std::make_unique<C>();
  C::Settings s;
  s.receiver.key = link::insecureTestKey();
  s.receiver.hold_ns = 0;  // as the replay: late packets go to the ProMP, the jitter buffer orders the delayed reference
  EXPECT_EQ(ctl->init(mt::kSet, s, kinematics::Pose{}, ik::homePosture()), controller::Status::kOk);
  RunResult r;
  auto out = std::make_unique<C::Output>();
  std::size_t next = 0;
  {
    prescient::test::CountingScope scope;
    if (!count_allocations) r.allocations = 0;
    for (int j = 0; j < ticks; ++j) {
      const std::int64_t now = static_cast<std::int64_t>(j) * 10'000'000LL;
      while (next < net.size() && net[next].arrival_ns <= now) {
        (void)ctl->receive(net[next].bytes.data(), net[next].bytes.size(), net[next].arrival_ns);
        ++next;
      }
      if (ctl->tick(now, *out) != controller::Status::kOk) ADD_FAILURE() << "tick " << j;
      const auto* bytes = reinterpret_cast<const unsigned char*>(out->q.data());
      for (std::size_t b = 0; b < sizeof(double) * gen::kDofs; ++b) r.hash = (r.hash ^ bytes[b]) * 1099511628211ull;
      if (keep) {
        Eigen::internal::set_is_malloc_allowed(true);
        r.outputs.push_back(*out);
      }
    }
    r.allocations = count_allocations ? scope.allocations() : 0;
  }
  return r;
}

TEST(Controller, ZeroAllocationsPerTickOverAWholeReplayedMotion) {
  const auto net = network(demo(), 7);
  const int ticks = static_cast<int>(demo().time.size()) + 250;
  const RunResult r = run(net, ticks, true);
  std::printf("[controller] %d ticks (receive + tick): %zu heap allocations\n", ticks, r.allocations);
  EXPECT_EQ(r.allocations, 0u);
}

TEST(Controller, IdenticalInputsGiveBitIdenticalOutputs) {
  const auto net = network(demo(), 7);
  const int ticks = static_cast<int>(demo().time.size()) + 250;
  const RunResult a = run(net, ticks, false), b = run(net, ticks, false);
  EXPECT_EQ(a.hash, b.hash);
  const RunResult c = run(network(demo(), 8), ticks, false);  // another network: another stream
  EXPECT_NE(a.hash, c.hash);
}

TEST(Controller, RecognisesAndPredictsThenReturnsToDelayed) {
  const auto net = network(demo(), 7);
  const RunResult r = run(net, static_cast<int>(demo().time.size()) + 700, false, true);
  bool predicted = false, back_to_delayed = false;
  int task = -1;
  double worst_step = 0;
  ik::NancyIk::JointVector q_before = ik::homePosture();
  for (const auto& o : r.outputs) {
    if (predicted && (o.mode == controller::Mode::kBlendingOut || o.mode == controller::Mode::kDelayed)) back_to_delayed = true;
    predicted = predicted || o.mode == controller::Mode::kPredicting;
    if (o.task >= 0) task = o.task;
    for (int j = 0; j < gen::kDofs; ++j) {
      ASSERT_GE(o.q[j], gen::kJointTable[j].lower - 1e-9);
      ASSERT_LE(o.q[j], gen::kJointTable[j].upper + 1e-9);
      // What is sent: the command step within vmax x tick (issue 13, F3).
      const double vmax_dt = gen::kJointTable[j].max_velocity * 0.01;
      worst_step = std::max(worst_step, std::abs(o.q[j] - q_before[j]) / vmax_dt);
      ASSERT_LE(std::abs(o.q[j] - q_before[j]), vmax_dt + 1e-12) << gen::kJointTable[j].name;
    }
    q_before = o.q;
  }
  std::printf("[controller] %zu ticks: max command step / (vmax x tick) %.7f\n", r.outputs.size(), worst_step);
  EXPECT_TRUE(predicted);
  ASSERT_GE(task, 0);
  EXPECT_STREQ(mt::kTaskNames[task], "bottle_table");
  EXPECT_TRUE(back_to_delayed);
  // The operator stops sending 3 s after the recording: the robot then holds.
  EXPECT_EQ(r.outputs.back().mode, controller::Mode::kHolding);
}

TEST(Controller, RefusesToStartWithoutALinkKey) {
  auto ctl = std::make_unique<C>();
  EXPECT_EQ(ctl->init(mt::kSet, C::Settings{}, kinematics::Pose{}, ik::homePosture()), controller::Status::kLinkInitFailed);
  C::Output out;
  EXPECT_EQ(ctl->tick(0, out), controller::Status::kNotInitialised);
}

TEST(Controller, PacketsWithAnotherKeyNeverReachTheController) {
  auto ctl = std::make_unique<C>();
  ASSERT_EQ(ctl->init(mt::kSet, keyed(), kinematics::Pose{}, ik::homePosture()), controller::Status::kOk);
  std::uint8_t other_bytes[link::kKeyBytes];
  for (std::size_t i = 0; i < link::kKeyBytes; ++i) other_bytes[i] = static_cast<std::uint8_t>(i + 1);
  link::Key other;
  ASSERT_EQ(link::Key::fromBytes(other_bytes, sizeof other_bytes, other), link::KeyStatus::kOk);
  C::Output out;
  for (int i = 0; i < 100; ++i) {
    const link::Packet<controller::kChannels> p = hil::operatorPacket(
        static_cast<std::uint32_t>(i), i * 20'000'000LL, demo().reference[0] + controller::ChannelVector::Constant(0.1));  // a move, if it were followed
    std::vector<std::uint8_t> b(link::packetBytes(controller::kChannels));
    ASSERT_EQ(link::encode(p, other, b.data(), b.size()), b.size());
    EXPECT_EQ(ctl->receive(b.data(), b.size(), p.operator_time_ns + 1'000'000), link::ReceiveStatus::kUnauthentic);
    ASSERT_EQ(ctl->tick(p.operator_time_ns + 10'000'000, out), controller::Status::kOk);
  }
  EXPECT_EQ(ctl->linkCounters().bad_mac, 100u);
  EXPECT_EQ(ctl->linkCounters().delivered, 0u);
  EXPECT_EQ(out.mode, controller::Mode::kWaiting);
  EXPECT_TRUE((out.q - ik::homePosture()).cwiseAbs().maxCoeff() < 1e-3);  // nothing moved
}

TEST(Controller, BadPacketsAreCountedAndHarmless) {
  auto ctl = std::make_unique<C>();
  ASSERT_EQ(ctl->init(mt::kSet, keyed(), kinematics::Pose{}, ik::homePosture()), controller::Status::kOk);
  link::Packet<controller::kChannels> p;
  for (int c = 0; c < controller::kChannels; ++c) p.channels[c] = demo().reference[0][c];
  std::vector<std::uint8_t> b(link::packetBytes(controller::kChannels));
  (void)link::encode(p, link::insecureTestKey(), b.data(), b.size());
  auto bad = b;
  bad[25] ^= 0x01;  // a channel byte: the MAC no longer verifies
  (void)ctl->receive(bad.data(), bad.size(), 0);
  (void)ctl->receive(b.data(), 7, 0);  // truncated
  p.sequence = 1;
  p.operator_time_ns = 60'000'000'000LL;  // from the future
  (void)link::encode(p, link::insecureTestKey(), b.data(), b.size());
  (void)ctl->receive(b.data(), b.size(), 0);
  p.sequence = 2;
  p.operator_time_ns = 0;
  p.channels[3] = std::numeric_limits<double>::quiet_NaN();
  (void)link::encode(p, link::insecureTestKey(), b.data(), b.size());
  (void)ctl->receive(b.data(), b.size(), 0);
  C::Output out;
  for (int j = 0; j < 50; ++j) ASSERT_EQ(ctl->tick(j * 10'000'000LL, out), controller::Status::kOk);
  const auto& c = ctl->linkCounters();
  EXPECT_EQ(c.bad_mac, 1u);
  EXPECT_EQ(c.truncated, 1u);
  EXPECT_EQ(c.future, 1u);
  EXPECT_EQ(c.non_finite, 1u);
  EXPECT_EQ(c.delivered, 0u);
  EXPECT_EQ(out.mode, controller::Mode::kWaiting);
  EXPECT_TRUE(out.q.allFinite());
  EXPECT_TRUE((out.q - ik::homePosture()).cwiseAbs().maxCoeff() < 1e-3);  // nothing moved
}

TEST(Controller, ABurstOfPacketsIsObservedAtMostTheBudgetPerTickAndNothingIsLost) {
  // 1 s of the motion's packets all arrive at once (a stalled link that
  // recovers): the delayed reference jumps to the newest at once, the ProMP
  // takes them in order, max_observations_per_tick per tick.
  auto ctl = std::make_unique<C>();
  C::Settings s;
  s.receiver.key = link::insecureTestKey();
  s.receiver.hold_ns = 0;
  ASSERT_EQ(ctl->init(mt::kSet, s, kinematics::Pose{}, ik::homePosture()), controller::Status::kOk);
  const int packets = 50;
  const std::int64_t arrival = 1'800'000'000LL;
  for (int i = 0; i < packets; ++i) {
    const std::vector<std::uint8_t> b = hil::testKeyedDatagram(hil::operatorPacket(
        static_cast<std::uint32_t>(i), static_cast<std::int64_t>(i) * 20'000'000LL, demo().reference[static_cast<std::size_t>(2 * i)]));
    ASSERT_EQ(ctl->receive(b.data(), b.size(), arrival), link::ReceiveStatus::kAccepted) << i;
  }
  C::Output out;
  const auto before = ctl->prompCounters();
  ASSERT_EQ(ctl->tick(arrival, out), controller::Status::kOk);
  EXPECT_EQ(out.packets, 32);  // kMaxPacketsPerTick drained per tick by the link
  EXPECT_EQ(out.newest, [&] {
    controller::ChannelVector y;
    for (int c = 0; c < controller::kChannels; ++c) y[c] = demo().reference[62][c];
    return y;
  }());  // the newest of the 32 at once
  EXPECT_EQ(ctl->pendingObservations(), 32 - s.max_observations_per_tick);
  int ticks = 1;
  while (ctl->pendingObservations() > 0 || ticks < 2) {
    const int pending = ctl->pendingObservations();
    ASSERT_EQ(ctl->tick(arrival + ticks * 10'000'000LL, out), controller::Status::kOk);
    ++ticks;
    const int consumed = pending + out.packets - ctl->pendingObservations();
    ASSERT_LE(consumed, s.max_observations_per_tick);
    ASSERT_GE(consumed, std::min(s.max_observations_per_tick, pending + out.packets));
    ASSERT_LT(ticks, 100);
  }
  EXPECT_EQ(ticks, (packets + s.max_observations_per_tick - 1) / s.max_observations_per_tick);
  EXPECT_EQ(ctl->observationsDropped(), 0u);
  // Every packet reached the engine once (accepted, not stale, not rejected).
  const auto& after = ctl->prompCounters();
  EXPECT_EQ(after.rejected_non_finite, before.rejected_non_finite);
  EXPECT_EQ(after.ignored_stale, before.ignored_stale);
  EXPECT_DOUBLE_EQ(ctl->engine().lastObservationTime(), (packets - 1) * 0.02);
}

TEST(Controller, SilentLinkLeadsToAHold) {
  auto net = network(demo(), 7);
  // Cut the link 2 s into the motion (operator time): nothing arrives after that.
  net.erase(std::remove_if(net.begin(), net.end(), [](const Datagram& d) { return d.arrival_ns > 2'750'000'000LL; }), net.end());
  const RunResult r = run(net, 1500, false, true);
  EXPECT_EQ(r.outputs.back().mode, controller::Mode::kHolding);
  // Held: the joints stop (the IK converges on the frozen reference).
  const auto& a = r.outputs[r.outputs.size() - 2].q;
  const auto& b = r.outputs.back().q;
  std::printf("[controller] silent link: mode %s, last joint step %.3g rad\n", controller::toString(r.outputs.back().mode),
              (b - a).cwiseAbs().maxCoeff());
  EXPECT_LT((b - a).cwiseAbs().maxCoeff(), 2e-5);  // < 2 mrad/s
}

// Compares a golden command stream with a fresh one: the same number of lines,
// every line the same number of comma-separated columns, and every field equal
// or a number within 2e-6 (last-digit rounding across builds). Returns the
// number of differences; the first few are described in `messages`.
int compareGolden(const std::string& golden, const std::string& now, std::vector<std::string>* messages = nullptr) {
  int diffs = 0;
  auto report = [&](const std::string& m) {
    if (diffs++ < 5 && messages) messages->push_back(m);
  };
  auto split = [](const std::string& text, char sep) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    for (std::size_t at; (at = text.find(sep, start)) != std::string::npos; start = at + 1) parts.push_back(text.substr(start, at - start));
    parts.push_back(text.substr(start));  // after the last separator ("" when the text ends with one)
    return parts;
  };
  const std::vector<std::string> g = split(golden, '\n'), n = split(now, '\n');
  if (golden.empty() || g.size() != n.size())
    report("golden has " + std::to_string(g.size() - 1) + " lines, the run " + std::to_string(n.size() - 1));
  for (std::size_t line = 0; line < std::min(g.size(), n.size()); ++line) {
    if (g[line] == n[line]) continue;
    const std::vector<std::string> ga = split(g[line], ','), na = split(n[line], ',');
    if (ga.size() != na.size()) {
      report("golden line " + std::to_string(line + 1) + ": " + std::to_string(ga.size()) + " columns, the run " + std::to_string(na.size()));
      continue;
    }
    for (std::size_t col = 0; col < ga.size(); ++col) {
      if (ga[col] == na[col]) continue;
      char* e1 = nullptr;
      char* e2 = nullptr;
      const double x = std::strtod(ga[col].c_str(), &e1), y = std::strtod(na[col].c_str(), &e2);
      if (ga[col].empty() || na[col].empty() || *e1 != 0 || *e2 != 0 || !(std::abs(x - y) <= 2e-6))
        report("golden line " + std::to_string(line + 1) + " column " + std::to_string(col + 1) + ": " + ga[col] + " -> " + na[col]);
    }
  }
  return diffs;
}

TEST(Controller, GoldenCommandStream) {
  // One replay's joint commands, every 10th tick, 6 decimals: a behaviour
  // change shows up as a diff. Update deliberately with PRESCIENT_UPDATE_GOLDEN=1.
  const auto net = network(demo(), 7);
  const RunResult r = run(net, static_cast<int>(demo().time.size()) + 250, false, true);
  std::ostringstream now;
  now.setf(std::ios::fixed);
  now.precision(6);
  now << "tick,mode,task";
  for (int j = 0; j < gen::kDofs; ++j) now << ",q_" << gen::kJointTable[j].name;
  now << "\n";
  for (std::size_t k = 0; k < r.outputs.size(); k += 10) {
    now << k << "," << controller::toString(r.outputs[k].mode) << "," << r.outputs[k].task;
    for (int j = 0; j < gen::kDofs; ++j) now << "," << r.outputs[k].q[j];
    now << "\n";
  }
  if (std::getenv("PRESCIENT_UPDATE_GOLDEN")) {
    std::ofstream(PRESCIENT_GOLDEN) << now.str();
    GTEST_SKIP() << "golden stream rewritten: " << PRESCIENT_GOLDEN;
  }
  std::ifstream in(PRESCIENT_GOLDEN);
  ASSERT_TRUE(in) << PRESCIENT_GOLDEN << " missing (run with PRESCIENT_UPDATE_GOLDEN=1)";
  std::stringstream golden;
  golden << in.rdbuf();
  std::vector<std::string> messages;
  const int diffs = compareGolden(golden.str(), now.str(), &messages);
  for (const std::string& m : messages) ADD_FAILURE() << m;
  EXPECT_EQ(diffs, 0) << "the command stream changed; if intended, run with PRESCIENT_UPDATE_GOLDEN=1 and commit";
}

TEST(Controller, LazyAlphaSumsGiveTheEagerRecognitionOnEveryTestMotion) {
  // Engine::Settings::lazy_alpha_sums only changes the work: on each of the 41
  // Multiple Tasks test motions (the tick benchmark's replays) every tick's
  // mode, task, alpha and joint commands are bit-identical to the eager S18
  // sums', with fewer S18 residuals evaluated.
  const auto tests = hil::loadDatasetSplit(PRESCIENT_DATASETS_DIR, "multiple_tasks", "test");
  ASSERT_EQ(tests.size(), 41u);
  using prescient::test::ReplayTicks;
  auto lazy = std::make_unique<ReplayTicks::C>();
  auto eager = std::make_unique<ReplayTicks::C>();
  std::vector<ReplayTicks::C::Output> expected;
  std::uint64_t lazyResiduals = 0, eagerResiduals = 0, lazyPeak = 0, eagerPeak = 0;  // S18 residuals: all, and the most in one tick
  int recognised = 0;
  for (const auto& [info, d] : tests) {
    const ReplayTicks motion(d);
    expected.clear();
    auto out = std::make_unique<ReplayTicks::C::Output>();
    std::uint64_t before = 0;
    ASSERT_TRUE(motion.run(
        *eager, *out, [&](int) { before = eager->prompCounters().alpha_residuals; },
        [&](int, const ReplayTicks::C::Output& o) {
          expected.push_back(o);
          eagerPeak = std::max<std::uint64_t>(eagerPeak, eager->prompCounters().alpha_residuals - before);
        },
        [](ReplayTicks::C::Settings& s) {
          s.promp.lazy_alpha_sums = false;
          s.promp.defer_choice = false;  // its timing follows the residuals computed ahead, which the lazy sums do not use
        }));
    int differing = 0;
    ASSERT_TRUE(motion.run(
        *lazy, *out, [&](int) { before = lazy->prompCounters().alpha_residuals; },
        [&](int j, const ReplayTicks::C::Output& o) {
          lazyPeak = std::max<std::uint64_t>(lazyPeak, lazy->prompCounters().alpha_residuals - before);
          const auto& e = expected[static_cast<std::size_t>(j)];
          const bool same = o.mode == e.mode && o.task == e.task &&
                            std::memcmp(&o.alpha, &e.alpha, sizeof o.alpha) == 0 &&
                            std::memcmp(o.q.data(), e.q.data(), sizeof(double) * gen::kDofs) == 0;
          if (!same && differing++ == 0)
            ADD_FAILURE() << info.file << " tick " << j << ": task " << o.task << " vs " << e.task << ", alpha " << o.alpha
                          << " vs " << e.alpha;
        },
        [](ReplayTicks::C::Settings& s) {
          s.promp.lazy_alpha_sums = true;
          s.promp.defer_choice = false;
        }));
    EXPECT_EQ(differing, 0) << info.file;
    EXPECT_EQ(lazy->prompCounters().recognised, eager->prompCounters().recognised) << info.file;
    EXPECT_EQ(lazy->prompCounters().reselections, eager->prompCounters().reselections) << info.file;
    lazyResiduals += lazy->prompCounters().alpha_residuals;
    eagerResiduals += eager->prompCounters().alpha_residuals;
    recognised += static_cast<int>(eager->prompCounters().recognised);
  }
  EXPECT_GT(recognised, 0);
  EXPECT_LT(lazyResiduals, eagerResiduals);  // (the peak per tick is not lower: printed, docs/BENCHMARKS.md)
  std::printf("S18 residuals over the 41 motions: lazy %llu (at most %llu in a tick), eager %llu (at most %llu)\n",
              static_cast<unsigned long long>(lazyResiduals), static_cast<unsigned long long>(lazyPeak),
              static_cast<unsigned long long>(eagerResiduals), static_cast<unsigned long long>(eagerPeak));
}

TEST(Controller, SpreadScheduleMakesTheSameChoicesWithBoundedWorkPerTick) {
  // The controller's engine schedule (defaultPrompSettings(): defer_choice,
  // one catch-up conditioning per observation and three per spare tick)
  // against the one before it (no deferral, two and two) on each of the 41
  // Multiple Tasks test motions: every S17/S18 sum is bit-identical on every
  // tick, and the engine makes the same sequence of (task, alpha, final)
  // choices, recognitions, restarts, fall-backs and motions, each at the
  // same tick or one tick later. Work per tick, counted by the engine
  // (pushes: S18 residuals / one push's; conditionings; priors copied):
  // a tick that computes two pushes conditions nothing and copies no prior,
  // one that computes one push does at most two of those, any other tick at
  // most five. The old schedule breaks that bound (the test can fail).
  const auto tests = hil::loadDatasetSplit(PRESCIENT_DATASETS_DIR, "multiple_tasks", "test");
  ASSERT_EQ(tests.size(), 41u);
  using prescient::test::ReplayTicks;
  using Eng = ReplayTicks::C::Engine;
  int push_residuals = 0;
  for (int k = 0; k < Eng::K; ++k) push_residuals += mt::kSet.alpha_count[k];
  struct Tick {
    int mode, task, alpha, final_, counts[4];
    std::uint64_t sums;
    bool operator!=(const Tick& o) const {
      return mode != o.mode || task != o.task || alpha != o.alpha || final_ != o.final_ || std::memcmp(counts, o.counts, sizeof counts) != 0;
    }
  };
  auto state = [](const Eng& e) {
    const auto& c = e.counters();
    Tick t{static_cast<int>(e.mode()), e.task(), e.alphaIndex(), e.taskFinal() ? 1 : 0,
           {static_cast<int>(c.recognised), static_cast<int>(c.reselections), static_cast<int>(c.fallbacks), static_cast<int>(c.motions)}, 1469598103934665603ull};
    auto mix = [&t](double v) {
      std::uint64_t b;
      std::memcpy(&b, &v, sizeof b);
      t.sums = (t.sums ^ b) * 1099511628211ull;
    };
    for (int k = 0; k < Eng::K; ++k) {
      mix(e.distance(k));
      for (int a = 0; a < Eng::A; ++a) mix(e.alphaDistance(k, a));
    }
    return t;
  };
  // Collapsed runs of the same choice state: (first tick, state).
  using Changes = std::vector<std::pair<int, Tick>>;
  auto run = [&](const ReplayTicks& motion, ReplayTicks::C& ctl, bool spread, std::vector<Tick>& ticks, Changes& changes,
                 std::vector<int>& modes, int& over_bound, int& two_push_ticks) {
    auto out = std::make_unique<ReplayTicks::C::Output>();
    typename Eng::Counters before{};
    return motion.run(
        ctl, *out, [&](int) { before = ctl.prompCounters(); },
        [&](int j, const ReplayTicks::C::Output& o) {
          const auto& c = ctl.prompCounters();
          const int pushes = static_cast<int>((c.alpha_residuals - before.alpha_residuals + push_residuals - 1) / push_residuals);
          const int other = static_cast<int>(c.conditioned - before.conditioned + c.priors - before.priors);
          if (pushes == 2) ++two_push_ticks;
          if (pushes > 2 || (pushes == 2 && other > 0) || (pushes == 1 && other > 2) || other > 5) {
            if (spread && over_bound == 0)
              ADD_FAILURE() << "tick " << j << ": " << pushes << " pushes, " << c.conditioned - before.conditioned << " conditionings, "
                            << c.priors - before.priors << " priors";
            ++over_bound;
          }
          const Tick t = state(ctl.engine());
          ticks.push_back(t);
          if (changes.empty() || changes.back().second != t) changes.push_back({j, t});
          modes.push_back(static_cast<int>(o.mode));
        },
        [spread](ReplayTicks::C::Settings& s) {
          if (spread) return;  // the controller's defaults
          s.promp.defer_choice = false;
          s.promp.catch_up_per_observation = 2;
          s.promp.catch_up_per_idle = -1;
        });
  };
  auto spread = std::make_unique<ReplayTicks::C>();
  auto before = std::make_unique<ReplayTicks::C>();
  int spread_over = 0, before_over = 0, spread_two = 0, before_two = 0, later = 0, choices = 0, mode_ticks = 0, ticks_all = 0;
  for (const auto& [info, d] : tests) {
    const ReplayTicks motion(d);
    std::vector<Tick> ts, tb;
    Changes cs, cb;
    std::vector<int> ms, mb;
    ASSERT_TRUE(run(motion, *before, false, tb, cb, mb, before_over, before_two));
    ASSERT_TRUE(run(motion, *spread, true, ts, cs, ms, spread_over, spread_two));
    ASSERT_EQ(ts.size(), tb.size());
    for (std::size_t j = 0; j < ts.size(); ++j) {
      ASSERT_EQ(ts[j].sums, tb[j].sums) << info.file << " tick " << j << ": an S17/S18 sum differs";
      mode_ticks += ms[j] != mb[j];
    }
    ticks_all += static_cast<int>(ts.size());
    ASSERT_EQ(cs.size(), cb.size()) << info.file << ": another number of choice changes";
    for (std::size_t i = 0; i < cs.size(); ++i) {
      EXPECT_FALSE(cs[i].second != cb[i].second) << info.file << " change " << i << " (tick " << cs[i].first << " vs " << cb[i].first << ")";
      EXPECT_GE(cs[i].first, cb[i].first) << info.file;
      EXPECT_LE(cs[i].first, cb[i].first + 1) << info.file;
      later += cs[i].first != cb[i].first;
    }
    choices += static_cast<int>(cs.size());
  }
  std::printf("spread schedule: %d choice-state changes, %d of them one tick later; controller mode differs on %d of %d ticks; "
              "ticks over the work bound %d (before: %d); two-push ticks %d (before: %d)\n",
              choices, later, mode_ticks, ticks_all, spread_over, before_over, spread_two, before_two);
  EXPECT_EQ(spread_over, 0);
  EXPECT_GT(before_over, 0) << "the old schedule never broke the bound: the bound tests nothing";
  EXPECT_GT(later, 0) << "no choice was deferred: defer_choice was not exercised";
}

TEST(Controller, GoldenComparisonFailsOnAnEmptyOrTruncatedGolden) {
  // The comparison used to stop at the shorter stream, so an empty or truncated
  // golden file (or a shorter run) passed. The committed file against itself:
  std::ifstream in(PRESCIENT_GOLDEN);
  ASSERT_TRUE(in) << PRESCIENT_GOLDEN;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string golden = ss.str();
  ASSERT_GT(std::count(golden.begin(), golden.end(), '\n'), 10);
  EXPECT_EQ(compareGolden(golden, golden), 0);
  const std::size_t half = golden.find('\n', golden.size() / 2) + 1;
  const std::size_t last_line = golden.rfind('\n', golden.size() - 2) + 1;
  std::string short_row = golden;  // the last row loses its last column
  short_row.erase(short_row.rfind(',', short_row.size() - 2), std::string::npos).append("\n");
  std::string long_row = golden;  // ... or gains one
  long_row.insert(long_row.size() - 1, ",0.000000");
  std::string blank_line = golden.substr(0, half) + "\n" + golden.substr(half);
  const std::vector<std::pair<std::string, std::string>> broken = {
      {"empty", ""},
      {"header only", golden.substr(0, golden.find('\n') + 1)},
      {"truncated at half", golden.substr(0, half)},
      {"last line dropped", golden.substr(0, last_line)},
      {"cut mid-line", golden.substr(0, golden.size() - 5)},
      {"short last row", short_row},
      {"long last row", long_row},
      {"blank line inserted", blank_line},
  };
  for (const auto& [what, g] : broken) {
    EXPECT_GT(compareGolden(g, golden), 0) << what << " golden passed";
    EXPECT_GT(compareGolden(golden, g), 0) << what << " run passed";
  }
  // Last-digit rounding is still tolerated.
  std::string rounded = golden;
  const std::size_t digit = rounded.find_last_of("0123456789", rounded.size() - 2);
  rounded[digit] = rounded[digit] == '9' ? '8' : static_cast<char>(rounded[digit] + 1);
  EXPECT_EQ(compareGolden(golden, rounded), 0);
}

}  // namespace
