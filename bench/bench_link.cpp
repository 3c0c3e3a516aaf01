// Cost of the link's authentication per packet, at the robot's channel count:
// encode (crypto_auth), decode (crypto_auth_verify + parsing) and the
// receiver's whole path (receive + drain) in steady state at 50 Hz.
//   build/bench/bench_link --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "prescient/controller/reference_channels.hpp"
#include "prescient/link/receiver.hpp"
#include "prescient/link/test_key.hpp"

namespace {

using namespace prescient::link;
constexpr int kN = prescient::controller::kChannels;

Packet<kN> packet(std::uint32_t seq) {
  Packet<kN> p;
  p.sequence = seq;
  p.operator_time_ns = static_cast<std::int64_t>(seq) * 20'000'000LL;
  for (int i = 0; i < kN; ++i) p.channels[i] = 0.01 * i + 1e-6 * seq;
  return p;
}

void BM_Encode(benchmark::State& state) {
  const Key key = insecureTestKey();
  std::vector<std::uint8_t> b(packetBytes(kN));
  std::uint32_t seq = 0;
  for (auto _ : state) {
    const auto p = packet(seq++);
    benchmark::DoNotOptimize(encode(p, key, b.data(), b.size()));
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::to_string(packetBytes(kN)) + " B packet");
}
BENCHMARK(BM_Encode);

void BM_DecodeVerify(benchmark::State& state) {
  const Key key = insecureTestKey();
  std::vector<std::uint8_t> b(packetBytes(kN));
  (void)encode(packet(1), key, b.data(), b.size());
  Packet<kN> q;
  for (auto _ : state) {
    benchmark::DoNotOptimize(decode<kN>(b.data(), b.size(), key, q));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_DecodeVerify);

void BM_EncodeAndVerify(benchmark::State& state) {
  const Key key = insecureTestKey();
  std::vector<std::uint8_t> b(packetBytes(kN));
  Packet<kN> q;
  std::uint32_t seq = 0;
  for (auto _ : state) {
    (void)encode(packet(seq++), key, b.data(), b.size());
    benchmark::DoNotOptimize(decode<kN>(b.data(), b.size(), key, q));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_EncodeAndVerify);

// receive() + drain() per packet, 50 Hz stream, tau_f 750 ms, 30 ms hold.
void BM_ReceiveAndDrain(benchmark::State& state) {
  const Key key = insecureTestKey();
  constexpr int kPackets = 4096;
  std::vector<std::vector<std::uint8_t>> bytes(kPackets, std::vector<std::uint8_t>(packetBytes(kN)));
  for (int k = 0; k < kPackets; ++k) (void)encode(packet(static_cast<std::uint32_t>(k)), key, bytes[k].data(), bytes[k].size());
  ReceiverSettings s;
  s.key = key;
  auto rx = std::make_unique<Receiver<kN, 64>>();
  if (rx->init(s) != InitStatus::kOk) state.SkipWithError("init");
  Delivered<kN> out[64];
  int k = 0;
  for (auto _ : state) {
    if (k == kPackets) {  // a fresh stream
      state.PauseTiming();
      (void)rx->init(s);
      k = 0;
      state.ResumeTiming();
    }
    const std::int64_t now = static_cast<std::int64_t>(k) * 20'000'000LL + 750'000'000LL;
    benchmark::DoNotOptimize(rx->receive(bytes[static_cast<std::size_t>(k)].data(), bytes[static_cast<std::size_t>(k)].size(), now));
    benchmark::DoNotOptimize(rx->drain(now, out, 64));
    ++k;
  }
  state.counters["delivered"] = static_cast<double>(rx->counters().delivered);
}
BENCHMARK(BM_ReceiveAndDrain);

}  // namespace

BENCHMARK_MAIN();
