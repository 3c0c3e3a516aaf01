// The feedback stream and tau_b measured over it (issue 11, part 2): the
// feedback codec against an independent oracle (Python's struct + hmac,
// zlib.crc32), every class of bad feedback at the operator and of bad echoes
// at the robot dropped and counted, the estimate against a sorted-window
// oracle on a simulated asymmetric link, its fall-back, outlier rule and
// restart, and no allocation.
#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <limits>
#include <map>
#include <random>
#include <vector>

#include "prescient/link/feedback.hpp"
#include "prescient/link/test_key.hpp"
#include "support/alloc_counter.hpp"

namespace {

using namespace prescient::link;
constexpr std::int64_t kMs = 1'000'000;

const Key& key() {
  static const Key k = insecureTestKey();
  return k;
}

std::string hex(const std::uint8_t* p, std::size_t n) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += d[p[i] >> 4];
    s += d[p[i] & 15];
  }
  return s;
}

std::vector<std::uint8_t> fbBytes(std::uint32_t seq, std::int64_t t, std::uint8_t mode = 2, const Key& k = key()) {
  Feedback f;
  f.sequence = seq;
  f.robot_time_ns = t;
  f.mode = mode;
  f.posture_crc = 0x12345678u;
  std::vector<std::uint8_t> b(kFeedbackPacketBytes);
  EXPECT_EQ(encodeFeedback(f, k, b.data(), b.size()), b.size());
  return b;
}

void resign(std::vector<std::uint8_t>& b) { ASSERT_TRUE(detail::mac(key(), b.data(), b.size() - kMacBytes, b.data() + b.size() - kMacBytes)); }

TEST(Feedback, CodecMatchesTheIndependentOracle) {
  // Python: struct.pack("<4sBBBBIq", b"PRSC", 3, 2, 0, 0, 9, 987654321) + bytes([3,0,0,0]) +
  // struct.pack("<I", 0xdeadbeef), then hmac.new(key, m, hashlib.sha512).digest()[:32].
  Feedback f;
  f.sequence = 9;
  f.robot_time_ns = 987654321;
  f.mode = 3;
  f.posture_crc = 0xdeadbeefu;
  std::uint8_t b[kFeedbackPacketBytes];
  ASSERT_EQ(encodeFeedback(f, key(), b, sizeof b), sizeof b);
  EXPECT_EQ(sizeof b, 60u);
  EXPECT_EQ(hex(b, sizeof b),
            "505253430302000009000000b168de3a0000000003000000efbeadde1015d84eba4da26ffcbe30a6bc29eb11050ccebb435ea1668651b8cf732f7754");
  Feedback g;
  ASSERT_EQ(decodeFeedback(b, sizeof b, key(), g), DecodeStatus::kOk);
  EXPECT_EQ(g.sequence, 9u);
  EXPECT_EQ(g.robot_time_ns, 987654321);
  EXPECT_EQ(g.mode, 3);
  EXPECT_EQ(g.posture_crc, 0xdeadbeefu);
  // The posture digest: zlib.crc32 of the binary64 little-endian bytes of [0.5, -1.25, 2.0].
  const double q[3] = {0.5, -1.25, 2.0};
  EXPECT_EQ(detail::crc32Doubles(q, 3), 0xedb71e9cu);
  // Invalid mode, no key, small buffer: nothing encoded.
  f.mode = kMaxMode;
  EXPECT_EQ(encodeFeedback(f, key(), b, sizeof b), 0u);
  f.mode = 0;
  EXPECT_EQ(encodeFeedback(f, Key{}, b, sizeof b), 0u);
  EXPECT_EQ(encodeFeedback(f, key(), b, sizeof b - 1), 0u);
}

TEST(Feedback, OperatorDropsAndCountsEveryBadClass) {
  FeedbackReceiver rx;
  FeedbackReceiverSettings s;
  EXPECT_EQ(rx.init(s), InitStatus::kNoKey);
  s.key = key();
  ASSERT_EQ(rx.init(s), InitStatus::kOk);
  const std::int64_t now = 10'000 * kMs;
  EXPECT_FALSE(rx.echo().present);
  // accepted (sequence near the wrap)
  EXPECT_EQ(rx.receive(fbBytes(0xfffffffeu, now - 400 * kMs).data(), kFeedbackPacketBytes, now), FeedbackStatus::kAccepted);
  EXPECT_TRUE(rx.echo().present);
  EXPECT_EQ(rx.echo().robot_time_ns, now - 400 * kMs);
  EXPECT_EQ(rx.echo().arrival_ns, now);
  // bad MAC: another key, and a flipped bit of the body
  std::uint8_t kb[kKeyBytes];
  std::copy(kInsecureTestKeyBytes, kInsecureTestKeyBytes + kKeyBytes, kb);
  kb[0] ^= 1;
  Key other;
  ASSERT_EQ(Key::fromBytes(kb, sizeof kb, other), KeyStatus::kOk);
  EXPECT_EQ(rx.receive(fbBytes(0xffffffffu, now - 390 * kMs, 2, other).data(), kFeedbackPacketBytes, now), FeedbackStatus::kUnauthentic);
  auto flipped = fbBytes(0xffffffffu, now - 390 * kMs);
  flipped[21] ^= 0x10;  // the posture digest
  EXPECT_EQ(rx.receive(flipped.data(), flipped.size(), now), FeedbackStatus::kUnauthentic);
  // undecodable: truncated
  EXPECT_EQ(rx.receive(flipped.data(), flipped.size() - 1, now), FeedbackStatus::kUndecodable);
  // malformed, correctly signed: mode out of range, reserved trailer byte
  auto mode = fbBytes(0xffffffffu, now - 390 * kMs);
  mode[kHeaderBytes] = kMaxMode;
  resign(mode);
  EXPECT_EQ(rx.receive(mode.data(), mode.size(), now), FeedbackStatus::kMalformed);
  auto res = fbBytes(0xffffffffu, now - 390 * kMs);
  res[kHeaderBytes + 2] = 1;
  resign(res);
  EXPECT_EQ(rx.receive(res.data(), res.size(), now), FeedbackStatus::kMalformed);
  // stale (and an int64 difference that would overflow), future
  EXPECT_EQ(rx.receive(fbBytes(0xffffffffu, now - 5'000 * kMs).data(), kFeedbackPacketBytes, now), FeedbackStatus::kStale);
  EXPECT_EQ(rx.receive(fbBytes(0xffffffffu, std::numeric_limits<std::int64_t>::min()).data(), kFeedbackPacketBytes, now),
            FeedbackStatus::kStale);
  EXPECT_EQ(rx.receive(fbBytes(0xffffffffu, now + 60 * kMs).data(), kFeedbackPacketBytes, now), FeedbackStatus::kFuture);
  EXPECT_EQ(rx.receive(fbBytes(0xffffffffu, std::numeric_limits<std::int64_t>::max()).data(), kFeedbackPacketBytes, now),
            FeedbackStatus::kFuture);
  // old: a duplicate and one older than the order window
  EXPECT_EQ(rx.receive(fbBytes(0xfffffffeu, now - 400 * kMs).data(), kFeedbackPacketBytes, now), FeedbackStatus::kOld);
  EXPECT_EQ(rx.receive(fbBytes(0xfffffffeu - 64, now - 1040 * kMs).data(), kFeedbackPacketBytes, now), FeedbackStatus::kOld);
  // the sequence wraps: 0xffffffff, then 0, 1 are newer
  EXPECT_EQ(rx.receive(fbBytes(0xffffffffu, now - 390 * kMs).data(), kFeedbackPacketBytes, now + kMs), FeedbackStatus::kAccepted);
  EXPECT_EQ(rx.receive(fbBytes(0u, now - 380 * kMs).data(), kFeedbackPacketBytes, now + 2 * kMs), FeedbackStatus::kAccepted);
  EXPECT_EQ(rx.echo().sequence, 0u);
  // regression: a newer sequence with an older robot time, an older one with a newer time
  EXPECT_EQ(rx.receive(fbBytes(1u, now - 385 * kMs).data(), kFeedbackPacketBytes, now + 3 * kMs), FeedbackStatus::kRegression);
  EXPECT_EQ(rx.receive(fbBytes(0xfffffff0u, now - 300 * kMs).data(), kFeedbackPacketBytes, now + 3 * kMs), FeedbackStatus::kRegression);
  EXPECT_EQ(rx.echo().robot_time_ns, now - 380 * kMs);
  // a reordered older feedback in the window is echoed (the most recent arrival), the newest stays
  EXPECT_EQ(rx.receive(fbBytes(0xfffffff0u, now - 500 * kMs).data(), kFeedbackPacketBytes, now + 4 * kMs), FeedbackStatus::kAccepted);
  EXPECT_EQ(rx.echo().sequence, 0xfffffff0u);
  EXPECT_EQ(rx.echo().arrival_ns, now + 4 * kMs);
  EXPECT_EQ(rx.newest().sequence, 0u);
  const FeedbackCounters& c = rx.counters();
  EXPECT_EQ(c.accepted, 4u);
  EXPECT_EQ(c.bad_mac, 2u);
  EXPECT_EQ(c.undecodable, 1u);
  EXPECT_EQ(c.malformed, 2u);
  EXPECT_EQ(c.stale, 2u);
  EXPECT_EQ(c.future, 2u);
  EXPECT_EQ(c.old, 2u);
  EXPECT_EQ(c.regression, 2u);
  EXPECT_EQ(c.accepted + c.dropped(), c.received);
}

Echo echo(std::uint32_t seq, std::int64_t t0, std::int64_t o1) {
  Echo e;
  e.present = true;
  e.sequence = seq;
  e.robot_time_ns = t0;
  e.arrival_ns = o1;
  return e;
}

TEST(TauB, EveryBadEchoClassIsDroppedAndCounted) {
  TauBEstimator<64> est;
  TauBSettings s;
  ASSERT_TRUE(est.init(s));
  const std::int64_t t0 = 100'000 * kMs, o1 = t0 + 400 * kMs, o2 = o1 + 5 * kMs, r3 = o2 + 750 * kMs;
  constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min(), kMax = std::numeric_limits<std::int64_t>::max();
  EXPECT_EQ(est.add(Echo{}, o2, 0, r3, t0), EchoStatus::kNone);
  EXPECT_EQ(est.add(echo(10, t0, o1), o2, 0, r3, t0), EchoStatus::kAccepted);
  EXPECT_EQ(est.lastSampleNs(), 400 * kMs);
  EXPECT_EQ(est.lastRttNs(), 1150 * kMs);
  EXPECT_EQ(est.add(echo(10, t0, o1), o2 + 20 * kMs, 0, r3 + 20 * kMs, t0), EchoStatus::kRepeated);
  EXPECT_EQ(est.add(echo(10 - 256, t0 - 2560 * kMs, o1 - 2560 * kMs), o2, 0, r3, t0), EchoStatus::kOld);  // behind the window
  EXPECT_EQ(est.add(echo(8, t0 - 20 * kMs, o1 - 20 * kMs), o2, 0, r3, t0), EchoStatus::kAccepted);  // reordered, in the window: used
  EXPECT_EQ(est.add(echo(8, t0 - 20 * kMs, o1 - 20 * kMs), o2, 0, r3, t0), EchoStatus::kRepeated);
  // wrap: int64 differences that would overflow
  EXPECT_EQ(est.add(echo(11, kMin, o1), o2, 0, r3, t0), EchoStatus::kWrap);
  EXPECT_EQ(est.add(echo(11, t0, kMax), o2, 0, r3, t0), EchoStatus::kWrap);
  EXPECT_EQ(est.add(echo(11, t0, o1), o2, kMax, r3, t0), EchoStatus::kWrap);
  // future: a feedback the robot has not sent yet, one after the echo arrived,
  // an operator arrival after the echoing packet was sent, a negative delay
  EXPECT_EQ(est.add(echo(11, t0 + 10 * kMs, o1 + 10 * kMs), o2 + 20 * kMs, 0, r3 + 20 * kMs, t0), EchoStatus::kFuture);
  EXPECT_EQ(est.add(echo(11, r3 + kMs, r3 + 400 * kMs), r3 + 500 * kMs, 0, r3, r3 + kMs), EchoStatus::kFuture);
  EXPECT_EQ(est.add(echo(11, t0, o2 + 100 * kMs), o2, 0, r3, t0), EchoStatus::kFuture);
  EXPECT_EQ(est.add(echo(11, t0, t0 - 100 * kMs), o2, 0, r3, t0), EchoStatus::kFuture);
  // stale: a sample beyond max_delay_ns
  EXPECT_EQ(est.add(echo(11, t0 - 5'000 * kMs, o1), o2, 0, r3, t0), EchoStatus::kStale);
  const TauBCounters& c = est.counters();
  EXPECT_EQ(c.none, 1u);
  EXPECT_EQ(c.accepted, 2u);
  EXPECT_EQ(c.repeated, 2u);
  EXPECT_EQ(c.old, 1u);
  EXPECT_EQ(c.wrap, 3u);
  EXPECT_EQ(c.future, 4u);
  EXPECT_EQ(c.stale, 1u);
  EXPECT_EQ(c.echoes, c.accepted + c.none + c.repeated + c.dropped());
  EXPECT_EQ(est.samples(), 2);
  EXPECT_FALSE(est.valid());  // the configured tau_b until min_samples
}

// A simulated link: feedback every 10 ms with return delay N(tau_b, sb), the
// operator's packets every 20 ms echo the newest feedback arrived, forward
// delay N(tau_f, sf) (reordering included). Feeds every operator packet's echo
// to the estimator in arrival order; returns the estimate after `seconds`.
struct Sim {
  double tau_b, sb, tau_f, sf;
  unsigned seed;
};

TEST(TauB, MeasuresTheReturnDelayBelowAndAboveTheForwardDelay) {
  for (const Sim& sim : {Sim{0.400, 0.020, 0.750, 0.100, 1u}, Sim{1.100, 0.020, 0.750, 0.100, 2u}, Sim{1.100, 0.0, 0.750, 0.0, 3u}}) {
    std::mt19937_64 rng(sim.seed);
    std::normal_distribution<double> nb(sim.tau_b, sim.sb), nf(sim.tau_f, sim.sf);
    TauBEstimator<64> est;
    TauBSettings s;
    ASSERT_TRUE(est.init(s));
    std::map<std::int64_t, Echo> at_operator;                         // feedback arrivals at the operator
    std::multimap<std::int64_t, std::pair<std::int64_t, Echo>> at_robot;  // operator packets: arrival -> (o2, echo)
    std::deque<std::int64_t> accepted;                                 // oracle: the accepted samples
    Echo newest;
    std::int64_t last_sent = std::numeric_limits<std::int64_t>::min();
    int first_valid_echoes = -1;
    std::int64_t first_echo = -1;  // robot time the first echo arrived (>= tau_f + tau_b: nothing earlier can measure)
    for (std::int64_t now = 0; now <= 5'000 * kMs; now += 10 * kMs) {
      // robot: echoes arrived by now, then a feedback packet
      while (!at_robot.empty() && at_robot.begin()->first <= now) {
        const auto& a = *at_robot.begin();
        const std::uint64_t before = est.counters().accepted;
        (void)est.add(a.second.second, a.second.first, 0, a.first, last_sent);
        if (est.counters().accepted > before) accepted.push_back(est.lastSampleNs());
        if (accepted.size() > 64) accepted.pop_front();
        if (first_valid_echoes < 0 && est.valid()) first_valid_echoes = static_cast<int>(est.counters().accepted);
        at_robot.erase(at_robot.begin());
      }
      const std::int64_t fb_arrival = now + static_cast<std::int64_t>(std::max(0.0, nb(rng)) * 1e9);
      at_operator[fb_arrival] = echo(static_cast<std::uint32_t>(now / (10 * kMs)), now, fb_arrival);
      last_sent = now;
      // operator, every 20 ms: the newest feedback arrived by now
      if ((now / (10 * kMs)) % 2 == 0) {
        for (auto it = at_operator.begin(); it != at_operator.end() && it->first <= now;) {
          newest = it->second;  // the most recent arrival (as FeedbackReceiver)
          it = at_operator.erase(it);
        }
        at_robot.emplace(now + static_cast<std::int64_t>(std::max(0.0, nf(rng)) * 1e9), std::make_pair(now, newest));
      }
      if (first_echo < 0 && est.counters().accepted > 0) first_echo = now;
      if (first_echo >= 0 && now == first_echo + 2'000 * kMs) {
        ASSERT_TRUE(est.valid()) << est.counters().accepted << " " << est.counters().future << " " << est.counters().repeated << " " << est.counters().old;
        EXPECT_NEAR(static_cast<double>(est.estimateNs()) * 1e-9, sim.tau_b, 0.010) << sim.tau_b;
      }
    }
    EXPECT_EQ(first_valid_echoes, s.min_samples);
    EXPECT_GE(first_echo, static_cast<std::int64_t>((sim.tau_b + sim.tau_f - 4 * (sim.sb + sim.sf)) * 1e9));
    // The estimate is the upper median of the last 64 accepted samples (sorted oracle).
    std::vector<std::int64_t> w(accepted.begin(), accepted.end());
    std::sort(w.begin(), w.end());
    EXPECT_EQ(est.estimateNs(), w[w.size() / 2]);
    // NTP-style RTT / 2 assumes a symmetric path: it lands halfway between tau_f and tau_b.
    EXPECT_NEAR(static_cast<double>(est.ntpEstimateNs()) * 1e-9, 0.5 * (sim.tau_b + sim.tau_f), 0.04) << sim.tau_b;
    EXPECT_EQ(est.counters().dropped(), est.counters().outlier);  // a clean link: no bad echo
  }
}

TEST(TauB, OutliersAreDroppedAndARunOfThemRestartsTheWindow) {
  TauBEstimator<64> est;
  TauBSettings s;
  ASSERT_TRUE(est.init(s));
  std::uint32_t seq = 0;
  std::int64_t t0 = 0;
  auto feed = [&](std::int64_t tau_b) {
    t0 += 20 * kMs;
    const std::int64_t o1 = t0 + tau_b, o2 = o1 + 5 * kMs;
    return est.add(echo(seq++, t0, o1), o2, 0, o2 + 750 * kMs, t0);
  };
  for (int i = 0; i < 40; ++i) ASSERT_EQ(feed(400 * kMs + (i % 5) * kMs), EchoStatus::kAccepted);
  EXPECT_EQ(feed(2'000 * kMs), EchoStatus::kOutlier);  // one spike: dropped
  EXPECT_EQ(est.estimateNs(), 402 * kMs);
  // The return delay steps to 900 ms: outliers until outlier_run in a row (the
  // spike began the run), then the run replaces the window.
  int outliers = 0;
  while (feed(900 * kMs) == EchoStatus::kOutlier) ++outliers;
  EXPECT_EQ(outliers, s.outlier_run - 2);
  EXPECT_EQ(est.counters().restarts, 1u);
  EXPECT_EQ(est.counters().outlier, static_cast<std::uint64_t>(s.outlier_run - 1));
  EXPECT_EQ(est.estimateNs(), 900 * kMs);
  EXPECT_TRUE(est.valid());
}

TEST(TauB, SettingsAreValidated) {
  TauBEstimator<64> est;
  TauBSettings s;
  s.min_samples = 0;
  EXPECT_FALSE(est.init(s));
  s = TauBSettings{};
  s.min_samples = 65;
  EXPECT_FALSE(est.init(s));
  s = TauBSettings{};
  s.outlier_run = 0;
  EXPECT_FALSE(est.init(s));
  s = TauBSettings{};
  s.outlier_sigmas = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(est.init(s));
  EXPECT_TRUE(est.init(TauBSettings{}));
}

TEST(TauB, NoAllocation) {
  TauBEstimator<64> est;
  ASSERT_TRUE(est.init(TauBSettings{}));
  FeedbackReceiver rx;
  FeedbackReceiverSettings fs;
  fs.key = key();
  ASSERT_EQ(rx.init(fs), InitStatus::kOk);
  std::uint8_t b[kFeedbackPacketBytes];
  prescient::test::CountingScope scope;
  for (int k = 0; k < 300; ++k) {
    const std::int64_t t0 = k * 10 * kMs;
    Feedback f;
    f.sequence = static_cast<std::uint32_t>(k);
    f.robot_time_ns = t0;
    (void)encodeFeedback(f, key(), b, sizeof b);
    (void)rx.receive(b, sizeof b, t0 + 400 * kMs);
    (void)est.add(rx.echo(), t0 + 405 * kMs, 0, t0 + 1155 * kMs + (k % 7 == 0 ? 3'000 * kMs : 0), t0);
    (void)est.estimateNs();
    (void)est.ntpEstimateNs();
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(est.counters().accepted, 200u);
}

}  // namespace
