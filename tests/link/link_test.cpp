// The operator link: codec round trip and every corruption detected, the
// reorder buffer against a sorted reference, drops counted, tau_f (S8).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "prescient/link/receiver.hpp"
#include "support/alloc_counter.hpp"

namespace {

using namespace prescient::link;
constexpr int kN = 6;
using P = Packet<kN>;

P makePacket(std::uint32_t seq, std::int64_t t) {
  P p;
  p.sequence = seq;
  p.operator_time_ns = t;
  for (int i = 0; i < kN; ++i) p.channels[i] = 0.001 * seq + i;
  return p;
}

std::vector<std::uint8_t> bytes(const P& p) {
  std::vector<std::uint8_t> b(packetBytes(kN));
  EXPECT_EQ(encode(p, b.data(), b.size()), b.size());
  return b;
}

TEST(Link, Crc32KnownAnswer) {
  const char* s = "123456789";  // the standard check value of CRC-32/IEEE
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(s), 9), 0xCBF43926u);
}

TEST(Link, RoundTripIsBitExact) {
  P p = makePacket(7, -123456789012345);
  p.channels[2] = -0.0;
  p.channels[3] = 1e-308;
  const auto b = bytes(p);
  P q;
  ASSERT_EQ(decode<kN>(b.data(), b.size(), q), DecodeStatus::kOk);
  EXPECT_EQ(q.sequence, 7u);
  EXPECT_EQ(q.operator_time_ns, -123456789012345);
  for (int i = 0; i < kN; ++i) EXPECT_EQ(detail::doubleBits(q.channels[i]), detail::doubleBits(p.channels[i]));
}

TEST(Link, EverySingleBitFlipIsRejected) {
  const auto good = bytes(makePacket(3, 1000));
  int rejected = 0, total = 0;
  for (std::size_t byte = 0; byte < good.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      auto b = good;
      b[byte] ^= static_cast<std::uint8_t>(1u << bit);
      P q;
      ++total;
      if (decode<kN>(b.data(), b.size(), q) != DecodeStatus::kOk) ++rejected;
    }
  }
  EXPECT_EQ(rejected, total);
}

TEST(Link, MalformedPacketsNameWhatIsWrong) {
  auto good = bytes(makePacket(1, 5));
  P q;
  EXPECT_EQ(decode<kN>(good.data(), good.size() - 1, q), DecodeStatus::kTruncated);
  EXPECT_EQ(decode<kN>(good.data(), 3, q), DecodeStatus::kTruncated);
  EXPECT_EQ(decode<kN>(nullptr, 0, q), DecodeStatus::kTruncated);
  auto v = good;
  v[4] = 2;
  EXPECT_EQ(decode<kN>(v.data(), v.size(), q), DecodeStatus::kWrongVersion);
  auto m = good;
  m[0] = 'X';
  EXPECT_EQ(decode<kN>(m.data(), m.size(), q), DecodeStatus::kBadMagic);
  // A well-formed packet for another channel set.
  Packet<kN + 1> other;
  std::vector<std::uint8_t> o(packetBytes(kN + 1));
  ASSERT_GT(encode(other, o.data(), o.size()), 0u);
  EXPECT_EQ(decode<kN>(o.data(), o.size(), q), DecodeStatus::kWrongChannelCount);
  // NaN and inf channels: valid CRC, still rejected.
  P nan = makePacket(2, 6);
  nan.channels[4] = std::numeric_limits<double>::quiet_NaN();
  auto nb = bytes(nan);
  EXPECT_EQ(decode<kN>(nb.data(), nb.size(), q), DecodeStatus::kNonFinite);
  EXPECT_STREQ(toString(DecodeStatus::kBadCrc), "bad CRC");
}

TEST(Link, ReorderBufferDeliversInTimestampOrderAndCountsDrops) {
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
  arrivals.push_back({arrivals[20].at + 2, corrupt, 0});                             // bad CRC
  arrivals.push_back({5'000'000'000LL, bytes(makePacket(9999, 9'000'000'000LL)), 0});  // from the future
  std::sort(arrivals.begin(), arrivals.end(), [](const Arrival& a, const Arrival& b) { return a.at < b.at; });

  ReceiverSettings s;
  s.hold_ns = 250'000'000;  // long enough here to undo most of the jitter
  auto rx = std::make_unique<Receiver<kN, 64>>(s);
  std::vector<Delivered<kN>> out(64);
  std::vector<std::int64_t> delivered;
  std::size_t next = 0;
  std::size_t allocations = 0;
  {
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
    }
  }
  EXPECT_TRUE(std::is_sorted(delivered.begin(), delivered.end()));
  EXPECT_TRUE(std::adjacent_find(delivered.begin(), delivered.end()) == delivered.end());
  const auto& c = rx->counters();
  std::printf("[link] 500 packets at 50 Hz, tau_f 750 +- 100 ms, hold 250 ms: delivered %llu, late %llu, duplicate %llu, "
              "bad CRC %llu, future %llu\n",
              static_cast<unsigned long long>(c.delivered), static_cast<unsigned long long>(c.late),
              static_cast<unsigned long long>(c.duplicate), static_cast<unsigned long long>(c.bad_crc),
              static_cast<unsigned long long>(c.future));
  EXPECT_EQ(c.duplicate, 1u);
  EXPECT_EQ(c.bad_crc, 1u);
  EXPECT_EQ(c.future, 1u);
  EXPECT_EQ(c.delivered + c.late, 500u);
  EXPECT_EQ(c.received, 503u);
  // With sigma = 100 ms, packets 20 ms apart overtake each other by more than
  // the 250 ms hold a few percent of the time (P(N(0, 141 ms) > 250 ms) ~ 4%).
  EXPECT_LT(c.late, 50u);
  (void)allocations;
}

TEST(Link, ReceiverItselfDoesNotAllocate) {
  auto rx = std::make_unique<Receiver<kN, 64>>();
  std::vector<std::vector<std::uint8_t>> packets;
  for (int k = 0; k < 200; ++k) packets.push_back(bytes(makePacket(static_cast<std::uint32_t>(k), k * 20'000'000LL)));
  Delivered<kN> out[64];
  prescient::test::CountingScope scope;
  int got = 0;
  for (int k = 0; k < 200; ++k) {
    const std::int64_t now = k * 20'000'000LL + 700'000'000LL;
    (void)rx->receive(packets[static_cast<std::size_t>(k)].data(), packets[static_cast<std::size_t>(k)].size(), now);
    got += rx->drain(now, out, 64);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(got, 190);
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
