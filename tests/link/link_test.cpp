// The operator link: the authenticated codec against an independent HMAC
// oracle (Python's hmac/hashlib, RFC 4231), every corruption detected, the
// reorder buffer against a sorted reference, replay protection, the late
// queue, overflow-safe times (F2), recovery from a bad timestamp and from
// clock steps within the header's stated bound (F6), exact datagram length
// and reserved byte (F12), drops counted, tau_f (S8).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include "prescient/link/feedback.hpp"
#include "prescient/link/receiver.hpp"
#include "prescient/link/test_key.hpp"
#include "support/alloc_counter.hpp"

namespace {

using namespace prescient::link;
constexpr int kN = 6;
using P = Packet<kN>;
using Rx = Receiver<kN, 64>;
constexpr std::int64_t kMs = 1'000'000;

const Key& key() {
  static const Key k = insecureTestKey();
  return k;
}

P makePacket(std::uint32_t seq, std::int64_t t) {
  P p;
  p.sequence = seq;
  p.operator_time_ns = t;
  for (int i = 0; i < kN; ++i) p.channels[i] = 0.001 * seq + i;
  return p;
}

std::vector<std::uint8_t> bytes(const P& p, const Key& k = key(), PacketType type = PacketType::kOperatorReference) {
  std::vector<std::uint8_t> b(packetBytes(kN));
  EXPECT_EQ(encode(p, k, b.data(), b.size(), type), b.size());
  return b;
}

// Re-signs a modified packet with the test key (what an authentic but buggy sender would send).
void resign(std::vector<std::uint8_t>& b) { ASSERT_TRUE(detail::mac(key(), b.data(), b.size() - kMacBytes, b.data() + b.size() - kMacBytes)); }

ReceiverSettings keyed() {
  ReceiverSettings s;
  s.key = key();
  return s;
}

std::unique_ptr<Rx> makeRx(const ReceiverSettings& s = keyed()) {
  auto rx = std::make_unique<Rx>();
  EXPECT_EQ(rx->init(s), InitStatus::kOk);
  return rx;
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

// ---------------------------------------------------------------------------
// Codec and MAC

TEST(Link, MacIsHmacSha512TruncatedTo256Bits) {
  // RFC 4231 test case 2 (key "Jefe": HMAC zero-pads the key, so "Jefe" and
  // "Jefe" + 28 zero bytes are the same key), HMAC-SHA-512's first 32 bytes.
  std::uint8_t k[kKeyBytes] = {'J', 'e', 'f', 'e'};
  Key jefe;
  ASSERT_EQ(Key::fromBytes(k, sizeof k, jefe), KeyStatus::kOk);
  const char* msg = "what do ya want for nothing?";
  std::uint8_t tag[kMacBytes];
  ASSERT_TRUE(detail::mac(jefe, reinterpret_cast<const std::uint8_t*>(msg), std::strlen(msg), tag));
  EXPECT_EQ(hex(tag, kMacBytes), "164b7a7bfcf819e2e395fbe73b56e0a387bd64222e831fd610270cd7ea250554");
}

TEST(Link, EncodedBytesMatchTheIndependentOracle) {
  // Expected bytes from Python: struct.pack of the documented layout +
  // hmac.new(key, m, hashlib.sha512).digest()[:32].
  P p;
  p.sequence = 7;
  p.operator_time_ns = -123456789012345;
  const double v[kN] = {0.5, -1.25, 2.0, -0.0, 1e-308, 3.75};
  std::copy(v, v + kN, p.channels);
  const auto b = bytes(p);
  EXPECT_EQ(hex(b.data(), b.size()),
            "5052534303010600070000008720f279b78fffff000000000000e03f000000000000f4bf00000000000000400000000000000080d2e81978d63007"
            "000000000000000e40000000000000000000000000000000000000000000000000572d706f14e7682913474ef295b513fbba1bb9e44f67274592d9e2"
            "fbc74889c9");
  P q;
  ASSERT_EQ(decode<kN>(b.data(), b.size(), key(), q), DecodeStatus::kOk);
  EXPECT_EQ(q.sequence, 7u);
  EXPECT_EQ(q.operator_time_ns, -123456789012345);
  for (int i = 0; i < kN; ++i) EXPECT_EQ(detail::doubleBits(q.channels[i]), detail::doubleBits(p.channels[i]));
  EXPECT_FALSE(q.echo.present);
  // With an echo (issue 11): flags 1, feedback sequence, robot time, operator arrival.
  p.echo.present = true;
  p.echo.sequence = 0xfffffffeu;
  p.echo.robot_time_ns = -5;
  p.echo.arrival_ns = 1234567890123;
  const auto e = bytes(p);
  EXPECT_EQ(hex(e.data(), e.size()),
            "5052534303010600070000008720f279b78fffff000000000000e03f000000000000f4bf00000000000000400000000000000080d2e81978d63007"
            "000000000000000e4001000000fefffffffbffffffffffffffcb04fb711f010000d2753594aac090902e5e8e9623b174d0856fc6dd1afc75be6a"
            "39c32ffa69999a");
  ASSERT_EQ(decode<kN>(e.data(), e.size(), key(), q), DecodeStatus::kOk);
  EXPECT_TRUE(q.echo.present);
  EXPECT_EQ(q.echo.sequence, 0xfffffffeu);
  EXPECT_EQ(q.echo.robot_time_ns, -5);
  EXPECT_EQ(q.echo.arrival_ns, 1234567890123);
}

TEST(Link, KeysAreValidatedAndNoKeyEncodesNothing) {
  Key k;
  EXPECT_FALSE(k.valid());
  std::uint8_t zero[kKeyBytes] = {};
  EXPECT_EQ(Key::fromBytes(zero, sizeof zero, k), KeyStatus::kAllZero);
  EXPECT_EQ(Key::fromBytes(kInsecureTestKeyBytes, 31, k), KeyStatus::kWrongSize);
  EXPECT_EQ(Key::fromBytes(nullptr, 32, k), KeyStatus::kWrongSize);
  EXPECT_FALSE(k.valid());
  std::vector<std::uint8_t> b(packetBytes(kN));
  EXPECT_EQ(encode(makePacket(1, 1), Key{}, b.data(), b.size()), 0u);
  EXPECT_EQ(encode(makePacket(1, 1), key(), b.data(), b.size() - 1), 0u);
  P q;
  b = bytes(makePacket(1, 1));
  EXPECT_EQ(decode<kN>(b.data(), b.size(), Key{}, q), DecodeStatus::kBadMac);
  EXPECT_STREQ(toString(KeyStatus::kAllZero), "key is all zero (not provisioned)");
}

TEST(Link, EverySingleBitFlipIsRejected) {
  const auto good = bytes(makePacket(3, 1000));
  int rejected = 0, total = 0, bad_mac = 0;
  for (std::size_t byte = 0; byte < good.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      auto b = good;
      b[byte] ^= static_cast<std::uint8_t>(1u << bit);
      P q;
      ++total;
      const DecodeStatus s = decode<kN>(b.data(), b.size(), key(), q);
      if (s != DecodeStatus::kOk) ++rejected;
      if (s == DecodeStatus::kBadMac) ++bad_mac;
    }
  }
  EXPECT_EQ(rejected, total);
  // Magic (32 bits), version (8), type (8: it sets the trailer's length) and
  // count (8) are framing; every other bit is the MAC's.
  EXPECT_EQ(bad_mac, total - 56);
}

TEST(Link, AnotherKeyIsBadMac) {
  std::uint8_t kb[kKeyBytes];
  std::copy(kInsecureTestKeyBytes, kInsecureTestKeyBytes + kKeyBytes, kb);
  kb[31] ^= 1;
  Key other;
  ASSERT_EQ(Key::fromBytes(kb, sizeof kb, other), KeyStatus::kOk);
  const auto b = bytes(makePacket(1, 5), other);
  P q;
  EXPECT_EQ(decode<kN>(b.data(), b.size(), key(), q), DecodeStatus::kBadMac);
}

TEST(Link, MalformedPacketsNameWhatIsWrong) {
  auto good = bytes(makePacket(1, 5));
  P q;
  EXPECT_EQ(decode<kN>(good.data(), good.size() - 1, key(), q), DecodeStatus::kTruncated);
  EXPECT_EQ(decode<kN>(good.data(), 3, key(), q), DecodeStatus::kTruncated);
  EXPECT_EQ(decode<kN>(nullptr, 0, key(), q), DecodeStatus::kTruncated);
  // F12: a datagram longer than one packet, even with the packet intact at its start.
  auto longer = good;
  longer.push_back(0);
  EXPECT_EQ(decode<kN>(longer.data(), longer.size(), key(), q), DecodeStatus::kTooLong);
  auto v = good;
  v[4] = 1;  // the old CRC format
  EXPECT_EQ(decode<kN>(v.data(), v.size(), key(), q), DecodeStatus::kWrongVersion);
  auto m = good;
  m[0] = 'X';
  EXPECT_EQ(decode<kN>(m.data(), m.size(), key(), q), DecodeStatus::kBadMagic);
  // F12: a non-zero reserved byte, correctly signed.
  auto r = good;
  r[7] = 0x5a;
  resign(r);
  EXPECT_EQ(decode<kN>(r.data(), r.size(), key(), q), DecodeStatus::kBadReserved);
  // Another stream's packet (the feedback type), correctly signed.
  std::uint8_t fb[kFeedbackPacketBytes];
  ASSERT_EQ(encodeFeedback(Feedback{}, key(), fb, sizeof fb), sizeof fb);
  EXPECT_EQ(decode<kN>(fb, sizeof fb, key(), q), DecodeStatus::kWrongType);
  // The operator layout stamped with the feedback type: the type sets the length.
  const auto wrong = bytes(makePacket(1, 5), key(), PacketType::kRobotFeedback);
  EXPECT_EQ(decode<kN>(wrong.data(), wrong.size(), key(), q), DecodeStatus::kTooLong);
  // A malformed echo, correctly signed: unknown flag bits, or "no echo" with non-zero fields.
  auto flags = good;
  flags[kHeaderBytes + 8 * kN] = 2;
  resign(flags);
  EXPECT_EQ(decode<kN>(flags.data(), flags.size(), key(), q), DecodeStatus::kBadTrailer);
  auto residue = good;
  residue[kHeaderBytes + 8 * kN + 12] = 1;
  resign(residue);
  EXPECT_EQ(decode<kN>(residue.data(), residue.size(), key(), q), DecodeStatus::kBadTrailer);
  // A well-formed packet for another channel set.
  Packet<kN + 1> other;
  std::vector<std::uint8_t> o(packetBytes(kN + 1));
  ASSERT_GT(encode(other, key(), o.data(), o.size()), 0u);
  EXPECT_EQ(decode<kN>(o.data(), o.size(), key(), q), DecodeStatus::kWrongChannelCount);
  // NaN and inf channels: authentic, still rejected.
  P nan = makePacket(2, 6);
  nan.channels[4] = std::numeric_limits<double>::quiet_NaN();
  auto nb = bytes(nan);
  EXPECT_EQ(decode<kN>(nb.data(), nb.size(), key(), q), DecodeStatus::kNonFinite);
  // Every status has its own name.
  std::vector<std::string> names;
  for (int s = 0; s <= static_cast<int>(DecodeStatus::kBadTrailer); ++s) names.push_back(toString(static_cast<DecodeStatus>(s)));
  std::sort(names.begin(), names.end());
  EXPECT_TRUE(std::adjacent_find(names.begin(), names.end()) == names.end());
  EXPECT_EQ(std::count(names.begin(), names.end(), std::string("?")), 0);
  EXPECT_STREQ(toString(DecodeStatus::kTooLong), "longer than a packet");
  EXPECT_STREQ(toString(DecodeStatus::kBadReserved), "reserved byte not zero");
}

TEST(Link, HeaderCanBeReadWithoutTheKeyForRelays) {
  const auto b = bytes(makePacket(42, 77));
  Header h;
  ASSERT_EQ(readHeaderUnauthenticated(b.data(), b.size(), h), DecodeStatus::kOk);
  EXPECT_EQ(h.sequence, 42u);
  EXPECT_EQ(h.time_ns, 77);
  EXPECT_EQ(h.type, 1);
  EXPECT_EQ(h.values, kN);
  EXPECT_EQ(readHeaderUnauthenticated(b.data(), b.size() + 0 - 1, h), DecodeStatus::kTruncated);
}

// ---------------------------------------------------------------------------
// Receiver: init, counters per class

TEST(Link, ReceiverRefusesToStartWithoutAKeyOrWithBadSettings) {
  Rx rx;
  EXPECT_EQ(rx.init(ReceiverSettings{}), InitStatus::kNoKey);
  const auto b = bytes(makePacket(0, 0));
  EXPECT_EQ(rx.receive(b.data(), b.size(), 0), ReceiveStatus::kNotInitialised);
  EXPECT_EQ(rx.counters().not_initialised, 1u);
  ReceiverSettings s = keyed();
  s.max_age_ns = 0;
  EXPECT_EQ(rx.init(s), InitStatus::kInvalidSettings);
  s = keyed();
  s.resync_packets = 0;
  EXPECT_EQ(rx.init(s), InitStatus::kInvalidSettings);
  EXPECT_EQ(rx.init(keyed()), InitStatus::kOk);
  EXPECT_EQ(rx.receive(b.data(), b.size(), 0), ReceiveStatus::kAccepted);
  EXPECT_STREQ(toString(InitStatus::kNoKey), "no valid link key");
}

TEST(Link, ReceiverCountsEveryRejectionClass) {
  auto rx = makeRx();
  const auto good = bytes(makePacket(0, 0));
  auto longer = good;
  longer.push_back(0);
  auto reserved = good;
  reserved[7] = 1;
  resign(reserved);
  auto forged = good;
  forged[30] ^= 4;
  EXPECT_EQ(rx->receive(longer.data(), longer.size(), 0), ReceiveStatus::kUndecodable);
  EXPECT_EQ(rx->receive(reserved.data(), reserved.size(), 0), ReceiveStatus::kUndecodable);
  EXPECT_EQ(rx->receive(forged.data(), forged.size(), 0), ReceiveStatus::kUnauthentic);
  EXPECT_EQ(rx->receive(good.data(), good.size(), 0), ReceiveStatus::kAccepted);
  EXPECT_EQ(rx->receive(good.data(), good.size(), 1), ReceiveStatus::kDuplicate);
  const auto& c = rx->counters();
  EXPECT_EQ(c.too_long, 1u);
  EXPECT_EQ(c.bad_reserved, 1u);
  EXPECT_EQ(c.bad_mac, 1u);
  EXPECT_EQ(c.duplicate, 1u);
  EXPECT_EQ(c.received, 5u);
  EXPECT_EQ(c.dropped(), 4u);
}

// ---------------------------------------------------------------------------
// F2: overflow-safe times

TEST(Link, SaturatingDifferencesMatchWideArithmetic) {
  const std::int64_t edge[] = {INT64_MIN, INT64_MIN + 1, -1'000'000'000'000'000'000LL, -1, 0, 1, 1'000'000'000'000'000'000LL, INT64_MAX - 1, INT64_MAX};
  std::mt19937_64 rng(5);
  std::vector<std::int64_t> vals(std::begin(edge), std::end(edge));
  for (int i = 0; i < 200; ++i) vals.push_back(static_cast<std::int64_t>(rng()));
  auto clamp = [](__int128 v) {
    return static_cast<std::int64_t>(std::min<__int128>(std::max<__int128>(v, INT64_MIN), INT64_MAX));
  };
  for (std::int64_t a : vals)
    for (std::int64_t b : vals) {
      ASSERT_EQ(saturatingSub(a, b), clamp(static_cast<__int128>(a) - b)) << a << " " << b;
      ASSERT_EQ(saturatingAdd(a, b), clamp(static_cast<__int128>(a) + b)) << a << " " << b;
    }
}

TEST(Link, ExtremeTimestampsAreRejectedNotOverflowed) {
  // F2: a first packet stamped INT64_MIN was accepted with tau_f = -9.2e18.
  auto rx = makeRx();
  auto b = bytes(makePacket(0, INT64_MIN));
  EXPECT_EQ(rx->receive(b.data(), b.size(), 1'000'000'000), ReceiveStatus::kStale);
  b = bytes(makePacket(1, INT64_MAX));
  EXPECT_EQ(rx->receive(b.data(), b.size(), 1'000'000'000), ReceiveStatus::kFuture);
  b = bytes(makePacket(2, INT64_MIN));
  EXPECT_EQ(rx->receive(b.data(), b.size(), INT64_MAX), ReceiveStatus::kStale);
  b = bytes(makePacket(3, INT64_MAX));
  EXPECT_EQ(rx->receive(b.data(), b.size(), INT64_MIN), ReceiveStatus::kFuture);
  b = bytes(makePacket(4, 0));
  EXPECT_EQ(rx->receive(b.data(), b.size(), INT64_MIN), ReceiveStatus::kFuture);
  Delivered<kN> out[4];
  EXPECT_EQ(rx->drain(INT64_MAX, out, 4), 0);
  EXPECT_EQ(rx->counters().stale, 2u);
  EXPECT_EQ(rx->counters().future, 3u);
  // A packet 1 ns inside the age bound is accepted, its tau_f exact.
  b = bytes(makePacket(5, 0));
  const std::int64_t now = rx->settings().max_age_ns;
  EXPECT_EQ(rx->receive(b.data(), b.size(), now), ReceiveStatus::kAccepted);
  ASSERT_EQ(rx->drain(INT64_MAX, out, 4), 1);
  EXPECT_EQ(out[0].tau_f_ns, now);
  b = bytes(makePacket(6, 0));
  EXPECT_EQ(rx->receive(b.data(), b.size(), now + 1), ReceiveStatus::kStale);
}

// ---------------------------------------------------------------------------
// Replay protection: time window, then sequence window

TEST(Link, ReplaysAreRejectedByTheSequenceAndTheTimeWindow) {
  auto rx = makeRx();
  std::vector<std::vector<std::uint8_t>> sent;
  Delivered<kN> out[64];
  for (int k = 0; k < 400; ++k) {
    sent.push_back(bytes(makePacket(static_cast<std::uint32_t>(k), k * 20 * kMs)));
    const std::int64_t now = k * 20 * kMs + 100 * kMs;
    ASSERT_EQ(rx->receive(sent.back().data(), sent.back().size(), now), ReceiveStatus::kAccepted) << k;
    (void)rx->drain(now, out, 64);
  }
  const std::int64_t now = 399 * 20 * kMs + 110 * kMs;
  // Within the sequence window (256 packets): a duplicate, whatever its time.
  EXPECT_EQ(rx->receive(sent[399].data(), sent[399].size(), now), ReceiveStatus::kDuplicate);
  EXPECT_EQ(rx->receive(sent[300].data(), sent[300].size(), now), ReceiveStatus::kDuplicate);
  // Older than the time window: stale (checked first).
  EXPECT_EQ(rx->receive(sent[100].data(), sent[100].size(), now), ReceiveStatus::kStale);
  // Behind the sequence window but fresh in time and not newer than the stream: replayed.
  const auto old_seq = bytes(makePacket(10, 399 * 20 * kMs - 500 * kMs));
  EXPECT_EQ(rx->receive(old_seq.data(), old_seq.size(), now), ReceiveStatus::kReplayed);
  // A sequence restart (operator restarted): fresh and newer than the stream: accepted.
  const auto restart = bytes(makePacket(0, 400 * 20 * kMs));
  EXPECT_EQ(rx->receive(restart.data(), restart.size(), now), ReceiveStatus::kAccepted);
  EXPECT_EQ(rx->receive(restart.data(), restart.size(), now), ReceiveStatus::kDuplicate);
  const auto& c = rx->counters();
  EXPECT_EQ(c.duplicate, 3u);
  EXPECT_EQ(c.stale, 1u);
  EXPECT_EQ(c.replayed, 1u);
  EXPECT_EQ(c.sequence_restarts, 1u);
}

// ---------------------------------------------------------------------------
// Reorder buffer and late queue

TEST(Link, ReorderBufferDeliversInTimestampOrderAndHandsLatePacketsOn) {
  // 50 Hz packets with tau_f = 750 ms + N(0, 100 ms): heavy reordering.
  std::mt19937_64 rng(41);
  std::normal_distribution<double> jitter(0.0, 0.1e9);
  struct Arrival {
    std::int64_t at;
    std::vector<std::uint8_t> b;
    std::int64_t ts;
  };
  std::vector<Arrival> arrivals;
  for (int k = 0; k < 500; ++k) {
    const std::int64_t ts = k * 20'000'000LL;
    arrivals.push_back({ts + 750'000'000LL + static_cast<std::int64_t>(jitter(rng)), bytes(makePacket(static_cast<std::uint32_t>(k), ts)), ts});
  }
  arrivals.push_back({arrivals[10].at + 1, arrivals[10].b, arrivals[10].ts});  // duplicate
  auto corrupt = arrivals[20].b;
  corrupt[30] ^= 0x10;
  arrivals.push_back({arrivals[20].at + 2, corrupt, 0});                             // bad MAC
  arrivals.push_back({5'000'000'000LL, bytes(makePacket(9999, 9'000'000'000LL)), 0});  // from the future
  std::sort(arrivals.begin(), arrivals.end(), [](const Arrival& a, const Arrival& b) { return a.at < b.at; });

  ReceiverSettings s = keyed();
  s.hold_ns = 250'000'000;  // long enough here to undo most of the jitter
  auto rx = makeRx(s);
  std::vector<Delivered<kN>> out(64);
  std::vector<std::int64_t> delivered, late;
  std::size_t next = 0;
  for (std::int64_t now = 0; now < 12'000'000'000LL; now += 10'000'000LL) {  // 100 Hz loop
    while (next < arrivals.size() && arrivals[next].at <= now) {
      (void)rx->receive(arrivals[next].b.data(), arrivals[next].b.size(), now);
      ++next;
    }
    const int n = rx->drain(now, out.data(), 64);
    for (int i = 0; i < n; ++i) {
      delivered.push_back(out[i].packet.operator_time_ns);
      EXPECT_EQ(out[i].tau_f_ns, out[i].arrival_ns - out[i].packet.operator_time_ns);  // (S8)
    }
    const int m = rx->drainLate(out.data(), 64);
    for (int i = 0; i < m; ++i) {
      late.push_back(out[i].packet.operator_time_ns);
      EXPECT_LE(out[i].packet.operator_time_ns, delivered.back());  // older than one already delivered
      EXPECT_EQ(out[i].tau_f_ns, out[i].arrival_ns - out[i].packet.operator_time_ns);
    }
  }
  EXPECT_TRUE(std::is_sorted(delivered.begin(), delivered.end()));
  EXPECT_TRUE(std::adjacent_find(delivered.begin(), delivered.end()) == delivered.end());
  const auto& c = rx->counters();
  std::printf("[link] 500 packets at 50 Hz, tau_f 750 +- 100 ms, hold 250 ms: delivered %llu, late %llu (handed on), duplicate %llu, "
              "bad MAC %llu, future %llu, suspects %llu\n",
              static_cast<unsigned long long>(c.delivered), static_cast<unsigned long long>(c.late),
              static_cast<unsigned long long>(c.duplicate), static_cast<unsigned long long>(c.bad_mac),
              static_cast<unsigned long long>(c.future), static_cast<unsigned long long>(c.suspects));
  EXPECT_EQ(c.duplicate, 1u);
  EXPECT_EQ(c.bad_mac, 1u);
  EXPECT_EQ(c.future, 1u);
  EXPECT_EQ(c.delivered + c.late, 500u);
  EXPECT_EQ(c.late_delivered, c.late);
  EXPECT_EQ(late.size(), c.late);
  EXPECT_EQ(c.late_overflow, 0u);
  EXPECT_EQ(c.received, 503u);
  EXPECT_EQ(c.resyncs, 0u);
  EXPECT_EQ(c.outlier, 0u);
  // Every packet exactly once, through one of the two doors.
  std::vector<std::int64_t> all = delivered;
  all.insert(all.end(), late.begin(), late.end());
  std::sort(all.begin(), all.end());
  ASSERT_EQ(all.size(), 500u);
  for (int k = 0; k < 500; ++k) EXPECT_EQ(all[static_cast<std::size_t>(k)], k * 20'000'000LL);
  // P(N(0, 141 ms) > 250 ms) ~ 4%.
  EXPECT_LT(c.late, 50u);
  EXPECT_GT(c.late, 0u);
}

TEST(Link, LateQueueIsFifoAndCountsItsOverflow) {
  auto rx = makeRx();
  Delivered<kN> out[64];
  auto b = bytes(makePacket(1000, 10'000 * kMs));
  ASSERT_EQ(rx->receive(b.data(), b.size(), 10'100 * kMs), ReceiveStatus::kAccepted);
  ASSERT_EQ(rx->drain(10'200 * kMs, out, 64), 1);
  // 40 older packets (sequence numbers before the delivered one): late.
  for (int k = 0; k < 40; ++k) {
    b = bytes(makePacket(static_cast<std::uint32_t>(960 + k), (9'200 + 20 * k) * kMs));
    ASSERT_EQ(rx->receive(b.data(), b.size(), 10'210 * kMs + k), ReceiveStatus::kLate) << k;
  }
  EXPECT_EQ(rx->lateQueued(), Rx::kLateCapacity);
  EXPECT_EQ(rx->counters().late, 40u);
  EXPECT_EQ(rx->counters().late_overflow, 40u - Rx::kLateCapacity);
  EXPECT_EQ(rx->drain(20'000 * kMs, out, 64), 0);  // drain() never hands out late packets
  ASSERT_EQ(rx->drainLate(out, 5), 5);
  EXPECT_EQ(out[0].packet.sequence, 960u + 8u);  // the oldest 8 went
  for (int i = 1; i < 5; ++i) EXPECT_EQ(out[i].packet.sequence, out[i - 1].packet.sequence + 1);
  EXPECT_EQ(rx->drainLate(out, 64), Rx::kLateCapacity - 5);
  EXPECT_EQ(rx->drainLate(out, 64), 0);
}

TEST(Link, ReceiverItselfDoesNotAllocate) {
  auto rx = makeRx();
  std::vector<std::vector<std::uint8_t>> packets;
  for (int k = 0; k < 200; ++k) packets.push_back(bytes(makePacket(static_cast<std::uint32_t>(k), k * 20'000'000LL)));
  const auto glitch = bytes(makePacket(1000, 0));
  Delivered<kN> out[64];
  prescient::test::CountingScope scope;
  int got = 0;
  for (int k = 0; k < 200; ++k) {
    const std::int64_t now = k * 20'000'000LL + 700'000'000LL;
    // Every path: accepted, late (a reordered pair), suspect, duplicate, bad MAC.
    const int j = k % 10 == 5 ? k + 1 : k % 10 == 6 ? k - 1 : k;
    (void)rx->receive(packets[static_cast<std::size_t>(j)].data(), packets[static_cast<std::size_t>(j)].size(), now);
    if (k == 100) (void)rx->receive(glitch.data(), glitch.size(), now);
    (void)rx->receive(packets[static_cast<std::size_t>(j)].data(), packets[static_cast<std::size_t>(j)].size(), now);
    got += rx->drain(now, out, 64);
    got += rx->drainLate(out, 64);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(got, 190);
}

// ---------------------------------------------------------------------------
// F6: recovery from one bad timestamp and from clock steps

struct Scenario {
  int packets = 400;
  std::int64_t period = 20 * kMs;
  std::function<std::int64_t(std::int64_t)> delay = [](std::int64_t) { return 430 * kMs; };  // true send time -> delay
  double jitter_ns = 5e6;
  std::int64_t step_at = -1;         // true time of a clock step
  std::int64_t operator_step = 0;    // added to operator stamps from step_at (operator clock)
  std::int64_t robot_step = 0;       // added to the robot clock from step_at (robot clock)
  int glitch_seq = -1;               // this packet is stamped its arrival + glitch_ahead
  std::int64_t glitch_ahead = 50 * kMs;
};

struct Outcome {
  std::map<std::uint32_t, std::int64_t> delivered_at;  // seq -> true time drain() delivered it
  std::map<std::uint32_t, std::int64_t> arrived_at;    // seq -> true arrival
  std::vector<std::int64_t> delivered_times;           // operator times in drain() order (corrected)
  std::vector<std::int64_t> delivered_raw;             // the packets' own times
  std::vector<std::pair<std::uint32_t, std::int64_t>> delivered_epoch_time;  // (epoch, time) in drain() order
  std::vector<std::int64_t> tau_f;
  std::vector<std::uint32_t> late_seqs;
  ReceiverCounters c;
  std::int64_t correction = 0;
};

Outcome simulate(const Scenario& sc, const ReceiverSettings& s = keyed()) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> jit(0.0, 1.0);
  struct Dg {
    std::int64_t at;
    std::uint32_t seq;
    std::vector<std::uint8_t> b;
  };
  std::vector<Dg> net;
  for (int k = 0; k < sc.packets; ++k) {
    const std::int64_t t = 1'000 * kMs + k * sc.period;  // true send time
    const std::int64_t at = t + sc.delay(t) + static_cast<std::int64_t>(sc.jitter_ns * jit(rng));
    std::int64_t stamp = t + (sc.step_at >= 0 && t >= sc.step_at ? sc.operator_step : 0);
    if (k == sc.glitch_seq) stamp = at + (sc.step_at >= 0 && at >= sc.step_at ? sc.robot_step : 0) + sc.glitch_ahead;
    net.push_back({at, static_cast<std::uint32_t>(k), bytes(makePacket(static_cast<std::uint32_t>(k), stamp))});
  }
  std::stable_sort(net.begin(), net.end(), [](const Dg& a, const Dg& b) { return a.at < b.at; });
  auto robot = [&](std::int64_t t) { return t + (sc.step_at >= 0 && t >= sc.step_at ? sc.robot_step : 0); };
  auto rx = makeRx(s);
  Outcome o;
  Delivered<kN> out[64];
  std::size_t next = 0;
  const std::int64_t end = net.back().at + 2'000 * kMs;
  for (std::int64_t now = 0; now < end; now += 10 * kMs) {
    while (next < net.size() && net[next].at <= now) {
      o.arrived_at[net[next].seq] = net[next].at;
      (void)rx->receive(net[next].b.data(), net[next].b.size(), robot(net[next].at));
      ++next;
    }
    const int n = rx->drain(robot(now), out, 64);
    for (int i = 0; i < n; ++i) {
      o.delivered_at[out[i].packet.sequence] = now;
      o.delivered_times.push_back(out[i].packet.operator_time_ns);
      o.delivered_raw.push_back(out[i].packet.operator_time_ns - out[i].correction_ns);
      o.delivered_epoch_time.emplace_back(out[i].epoch, out[i].packet.operator_time_ns);
      o.tau_f.push_back(out[i].tau_f_ns);
    }
    const int m = rx->drainLate(out, 64);
    for (int i = 0; i < m; ++i) o.late_seqs.push_back(out[i].packet.sequence);
  }
  o.c = rx->counters();
  o.correction = rx->clockCorrectionNs();
  return o;
}

// The header's bound: normal delivery resumes within resync_after + 2 periods
// of the first packet of the new epoch arriving (+ 4 sigma of jitter, + the
// hold and one tick before drain() hands it out).
std::int64_t recoveryBound(const Scenario& sc, const ReceiverSettings& s = keyed()) {
  return s.resync_after_ns + 2 * sc.period + static_cast<std::int64_t>(4 * sc.jitter_ns) + s.hold_ns + 10 * kMs;
}

TEST(LinkF6, OneGlitchedPacketMidStreamCostsNoGenuinePacket) {
  // F6: one packet stamped now + 50 ms (inside the future tolerance) made the
  // next 24 genuine packets late.
  Scenario sc;
  sc.glitch_seq = 200;
  const Outcome o = simulate(sc);
  std::printf("[link] glitch now+50 ms at tau_f 430 ms: delivered %llu, late %llu, outlier %llu, suspects %llu\n",
              static_cast<unsigned long long>(o.c.delivered), static_cast<unsigned long long>(o.c.late),
              static_cast<unsigned long long>(o.c.outlier), static_cast<unsigned long long>(o.c.suspects));
  EXPECT_EQ(o.c.late, 0u);
  EXPECT_EQ(o.c.outlier, 1u);
  EXPECT_EQ(o.c.delivered, static_cast<std::uint64_t>(sc.packets - 1));
  EXPECT_EQ(o.delivered_at.count(200), 0u);
  EXPECT_TRUE(std::is_sorted(o.delivered_times.begin(), o.delivered_times.end()));
  EXPECT_EQ(o.c.resyncs, 0u);
  // The scenario does show F6 without the suspect rule: the genuine packets
  // stamped before the glitch's time become late (480 ms / 20 ms = 24 before
  // this change; the regression resync now cuts that to about 200 ms / 20 ms).
  ReceiverSettings off = keyed();
  off.ahead_sigmas = 1e12;
  off.ahead_min_ns = 1'000'000'000'000;
  const Outcome bad = simulate(sc, off);
  std::printf("[link] the same without the suspect rule: late %llu, resyncs %llu\n", static_cast<unsigned long long>(bad.c.late),
              static_cast<unsigned long long>(bad.c.resyncs));
  EXPECT_GE(bad.c.late, 8u);
  EXPECT_LE(bad.c.late, 12u);
}

TEST(LinkF6, GlitchesAheadByAnyAmountInsideTheToleranceCostNoGenuinePacket) {
  for (std::int64_t ahead : {-300 * kMs, -100 * kMs, 0 * kMs, 20 * kMs, 50 * kMs}) {
    Scenario sc;
    sc.glitch_seq = 150;
    sc.glitch_ahead = ahead;  // stamped arrival + ahead: 130 .. 480 ms ahead of the stream
    const Outcome o = simulate(sc);
    EXPECT_EQ(o.c.late, 0u) << ahead;
    EXPECT_EQ(o.c.outlier, 1u) << ahead;
    EXPECT_EQ(o.c.delivered, static_cast<std::uint64_t>(sc.packets - 1)) << ahead;
  }
}

TEST(LinkF6, AGlitchedFirstPacketIsRecoveredFromWithinTheBound) {
  Scenario sc;
  sc.glitch_seq = 0;  // no delay reference yet: it is accepted, the stream then regresses
  const Outcome o = simulate(sc);
  EXPECT_EQ(o.c.resyncs, 1u);
  const std::int64_t first = o.arrived_at.at(1);
  for (const auto& [seq, at] : o.arrived_at) {
    if (seq == 0) continue;
    const bool by_drain = o.delivered_at.count(seq) > 0;
    const bool by_late = std::count(o.late_seqs.begin(), o.late_seqs.end(), seq) > 0;
    EXPECT_TRUE(by_drain != by_late) << seq;  // every genuine packet reaches the controller once
    if (at >= first + recoveryBound(sc) - keyed().hold_ns - 10 * kMs) {
      EXPECT_TRUE(by_drain) << seq;
    }
  }
  EXPECT_LE(o.c.late, 24u);
}

struct StepCase {
  const char* name;
  std::int64_t operator_step, robot_step;
};

class LinkClockStep : public ::testing::TestWithParam<StepCase> {};

TEST_P(LinkClockStep, DeliveryResumesWithinTheBoundAndTimesStayContinuous) {
  const StepCase& c = GetParam();
  Scenario sc;
  sc.step_at = 4'000 * kMs;  // after 150 packets: the reference is established
  sc.operator_step = c.operator_step;
  sc.robot_step = c.robot_step;
  const Outcome o = simulate(sc);
  // The first packet sent after the step, and its arrival.
  std::int64_t first_new = INT64_MAX;
  for (const auto& [seq, at] : o.arrived_at)
    if (1'000 * kMs + seq * sc.period >= sc.step_at) first_new = std::min(first_new, at);
  int missing_after = 0, lost = 0;
  for (const auto& [seq, at] : o.arrived_at) {
    const bool by_drain = o.delivered_at.count(seq) > 0;
    if (!by_drain && std::count(o.late_seqs.begin(), o.late_seqs.end(), seq) == 0) ++lost;
    if (at >= first_new + recoveryBound(sc) - keyed().hold_ns - 10 * kMs && !by_drain) ++missing_after;
  }
  std::printf("[link] %s: resyncs %llu, correction %.3f s, lost %d, late %llu, stale %llu, future %llu\n", c.name,
              static_cast<unsigned long long>(o.c.resyncs), o.correction * 1e-9, lost, static_cast<unsigned long long>(o.c.late),
              static_cast<unsigned long long>(o.c.stale), static_cast<unsigned long long>(o.c.future));
  EXPECT_EQ(missing_after, 0) << "packets arriving later than the bound after the step not delivered";
  EXPECT_EQ(o.c.resyncs, 1u);
  // Lost: at most the run before the resync (resync_after / period + 2 packets).
  EXPECT_LE(lost, static_cast<int>(keyed().resync_after_ns / sc.period) + 2);
  // The correction is the step, so tau_f stays the delay and delivered times
  // continue in the robot's clock: across an operator step they stay in order;
  // a robot clock step moves them with the robot's clock (the packets' own times stay in order).
  EXPECT_NEAR(static_cast<double>(o.correction), static_cast<double>(c.robot_step - c.operator_step), 30.0 * kMs);
  if (c.robot_step == 0) {
    EXPECT_TRUE(std::is_sorted(o.delivered_times.begin(), o.delivered_times.end()));
  } else {
    EXPECT_TRUE(std::is_sorted(o.delivered_raw.begin(), o.delivered_raw.end()));
  }
  for (std::int64_t tau : o.tau_f) EXPECT_NEAR(static_cast<double>(tau), 430.0 * kMs, 60.0 * kMs);
  // Whatever the step, the stream is ordered by (epoch, time), and the resync is one epoch.
  EXPECT_TRUE(std::is_sorted(o.delivered_epoch_time.begin(), o.delivered_epoch_time.end()));
  EXPECT_EQ(o.delivered_epoch_time.back().first, 1u);
}

// N3 (found by fuzz_receiver): both clocks step together (the offset is
// unchanged, so no correction in the end), with packets from before the step still held
// when the new stream arrives. The held packet goes first in its own epoch,
// and the new stream follows in the next one: ordered by (epoch, time), while
// the times alone step back (which the consumer can tell from the epoch).
TEST(LinkF6, BothClocksSteppingTogetherStartANewEpochAfterTheHeldPackets) {
  for (std::int64_t step : {-5'000 * kMs, -3'600'000 * kMs, 5'000 * kMs}) {
    Scenario sc;
    sc.step_at = 4'000 * kMs;
    sc.operator_step = step;
    sc.robot_step = step;
    ReceiverSettings s = keyed();
    s.hold_ns = 300 * kMs;  // several packets held across the step
    const Outcome o = simulate(sc, s);
    ASSERT_FALSE(o.delivered_epoch_time.empty());
    EXPECT_TRUE(std::is_sorted(o.delivered_epoch_time.begin(), o.delivered_epoch_time.end())) << step;
    // Packets in flight at the step arrive with the robot's new clock but the
    // operator's old one: a run of anomalies and a resync that corrects by the
    // step, then the packets sent after it a second one that undoes it.
    EXPECT_EQ(o.c.resyncs, 2u) << step;
    EXPECT_EQ(o.delivered_epoch_time.back().first, static_cast<std::uint32_t>(o.c.resyncs)) << step;
    EXPECT_NEAR(static_cast<double>(o.correction), 0.0, 30.0 * kMs) << step;
    if (step < 0) {
      EXPECT_FALSE(std::is_sorted(o.delivered_times.begin(), o.delivered_times.end())) << "times alone step back";
    }
    std::uint64_t late = o.late_seqs.size();
    EXPECT_EQ(o.c.delivered + late + o.c.stale + o.c.future, static_cast<std::uint64_t>(sc.packets)) << step;
  }
}

INSTANTIATE_TEST_SUITE_P(F6, LinkClockStep,
                         ::testing::Values(StepCase{"operator clock back 5 s", -5'000 * kMs, 0},
                                           StepCase{"operator clock back 2 s", -2'000 * kMs, 0},
                                           StepCase{"operator clock forward 5 s", 5'000 * kMs, 0},
                                           StepCase{"robot clock back 5 s", 0, -5'000 * kMs},
                                           StepCase{"robot clock forward 5 s", 0, 5'000 * kMs}),
                         [](const ::testing::TestParamInfo<StepCase>& i) {
                           std::string s = i.param.name;
                           for (char& ch : s) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return s;
                         });

TEST(LinkF6, AStalledLinkIsNotAClockStep) {
  // 1 s without delivery, then the queued packets in a burst (50: within the
  // reorder buffer's 64): no resync, all delivered.
  Scenario sc;
  sc.delay = [](std::int64_t t) { return t >= 4'000 * kMs && t < 5'000 * kMs ? 5'000 * kMs - t + 430 * kMs : 430 * kMs; };
  sc.jitter_ns = 0;
  const Outcome o = simulate(sc);
  EXPECT_EQ(o.c.resyncs, 0u);
  EXPECT_EQ(o.c.outlier, 0u);
  EXPECT_EQ(o.c.delivered, static_cast<std::uint64_t>(sc.packets));
  EXPECT_EQ(o.correction, 0);
}

TEST(LinkF6, ARealDropOfTheDelayIsFollowedNotCorrected) {
  // tau_f 750 -> 100 ms (a route change): packets overtake the older ones; the
  // early ones are suspects vindicated by their successors; no resync.
  Scenario sc;
  sc.delay = [](std::int64_t t) { return t >= 4'000 * kMs ? 100 * kMs : 750 * kMs; };
  const Outcome o = simulate(sc);
  std::printf("[link] delay drop 750 -> 100 ms: delivered %llu, late %llu, suspects %llu, vindicated %llu, outlier %llu\n",
              static_cast<unsigned long long>(o.c.delivered), static_cast<unsigned long long>(o.c.late),
              static_cast<unsigned long long>(o.c.suspects), static_cast<unsigned long long>(o.c.vindicated),
              static_cast<unsigned long long>(o.c.outlier));
  EXPECT_EQ(o.c.resyncs, 0u);
  EXPECT_EQ(o.correction, 0);
  EXPECT_EQ(o.c.delivered + o.c.late + o.c.outlier, static_cast<std::uint64_t>(sc.packets));
  EXPECT_LE(o.c.outlier, 2u);
  // One second after the drop, everything arrives through drain() with tau_f ~ 100 ms.
  ASSERT_GT(o.tau_f.size(), 50u);
  for (std::size_t i = o.tau_f.size() - 50; i < o.tau_f.size(); ++i) EXPECT_NEAR(static_cast<double>(o.tau_f[i]), 100.0 * kMs, 30.0 * kMs);
}

TEST(Link, DelayEstimatorFindsTheDeterministicPart) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> jitter(0.0, 0.1e9);
  DelayEstimator<101> est;
  for (int k = 0; k < 1000; ++k) est.add(750'000'000LL + static_cast<std::int64_t>(jitter(rng)));
  std::printf("[link] tau_f,D estimate (median of 101): %.1f ms (true 750 ms, sigma 100 ms)\n", est.median() / 1e6);
  EXPECT_NEAR(est.median() / 1e6, 750.0, 25.0);
}

}  // namespace
