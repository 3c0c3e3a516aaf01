// Fuzz target: the robot-side receiver over a sequence of events, read from
// the input as (op, fields) records:
//   op % 6 == 0  time step: now += u16 * 10 us
//   op % 6 == 1  clock jump: now = any int64
//   op % 6 == 2  valid packet, timestamp now + int32 microseconds
//   op % 6 == 3  valid packet, any int64 timestamp
//   op % 6 == 4  raw datagram: u8 length, then that many bytes
//   op % 6 == 5  drain (also after every event with its low bit set)
// A valid packet: u32 sequence (op bit 7: the previous sequence + 1), then a
// channel pattern byte; channels are small numbers or, bit 0 of the pattern,
// one raw 8-byte double at channel pattern % kChannels.
// Invariants: delivered packets in timestamp order, never one from beyond the
// future tolerance, tau_f = arrival - timestamp exactly (checked in 128-bit
// arithmetic: no overflow), counters consistent with the calls made, and the
// held count within capacity.
#include "fuzz_common.hpp"
#include "prescient/link/test_key.hpp"
#include "prescient/controller/reference_channels.hpp"
#include "prescient/link/receiver.hpp"

#include <cmath>

using namespace prescient;
using prescient::fuzz::addSat;
using prescient::fuzz::masked;

namespace {
constexpr int kN = controller::kChannels;
constexpr int kCap = 64;
using Rx = link::Receiver<kN, kCap>;

// F2: int64 time differences in the receiver overflow for timestamps far
// from the robot clock. While known, the harness keeps every time within
// +-2^61 ns (73 years) of zero so that no difference can overflow.
std::int64_t steer(std::int64_t t) {
  constexpr std::int64_t kBound = std::int64_t{1} << 61;
  if (!masked("F2")) return t;
  return t > kBound ? kBound : t < -kBound ? -kBound : t;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::ByteReader in(data, size);
  link::ReceiverSettings settings;
  settings.hold_ns = static_cast<std::int64_t>(in.u16()) * 100'000;  // 0 .. 6.5 s
  settings.future_tolerance_ns = static_cast<std::int64_t>(in.u16()) * 100'000;
  settings.key = link::insecureTestKey();
  static Rx rx;  // static: the receiver is large; reset per input
  rx = Rx();
  FUZZ_CHECK(rx.init(settings) == link::InitStatus::kOk, "receiver init");
  std::int64_t now = steer(in.i64());
  std::uint32_t seq = 0;
  std::uint64_t calls = 0, accepted = 0, delivered = 0;
  bool has_last = false;
  std::uint32_t last_epoch = 0;
  std::int64_t last_ts = 0;
  static link::Delivered<kN> out[kCap];
  int events = 0;
  while (!in.empty() && events++ < 4096) {
    const std::uint8_t op = in.u8();
    switch (op % 6) {
      case 0: now = steer(addSat(now, static_cast<std::int64_t>(in.u16()) * 10'000)); break;
      case 1: now = steer(in.i64()); break;
      case 2:
      case 3: {
        link::Packet<kN> p;
        seq = (op & 0x80) ? seq + 1 : in.u32();
        p.sequence = seq;
        p.operator_time_ns = steer(op % 6 == 2 ? addSat(now, static_cast<std::int64_t>(static_cast<std::int32_t>(in.u32())) * 1000)
                                               : in.i64());
        const std::uint8_t pattern = in.u8();
        for (int c = 0; c < kN; ++c) p.channels[c] = 0.001 * static_cast<double>((pattern + c) % 17);
        if (pattern & 1) p.channels[pattern % kN] = in.f64();
        std::uint8_t bytes[link::packetBytes(kN)];
        (void)link::encode(p, link::insecureTestKey(), bytes, sizeof bytes);
        ++calls;
        if (rx.receive(bytes, sizeof bytes, now) == link::ReceiveStatus::kAccepted) {
          ++accepted;
          FUZZ_CHECK(std::isfinite(p.channels[pattern % kN]), "a non-finite channel was accepted");
          FUZZ_CHECK(p.operator_time_ns <= addSat(now, settings.future_tolerance_ns), "a packet from the future was accepted");
        }
        break;
      }
      case 4: {
        std::size_t got = 0;
        const std::uint8_t* b = in.take(in.u8(), got);
        std::uint8_t copy[256];
        for (std::size_t i = 0; i < got; ++i) copy[i] = b[i];
        ++calls;
        if (rx.receive(copy, got, now) == link::ReceiveStatus::kAccepted) ++accepted;
        break;
      }
      default: break;
    }
    if (op % 6 == 5 || (op & 1)) {
      const int n = rx.drain(now, out, kCap);
      FUZZ_CHECK(n >= 0 && n <= kCap, "drain returned %d", n);
      for (int i = 0; i < n; ++i) {
        const auto& d = out[i];
        // Timestamp order holds within one epoch, and epochs never go back: a
        // resync (a clock step of either side, receiver.hpp F6) or an operator
        // restart starts a new one, after the packets held from before (N3).
        if (has_last) FUZZ_CHECK(d.epoch >= last_epoch, "delivered epoch went back from %u to %u", last_epoch, d.epoch);
        if (d.epoch != last_epoch) has_last = false;
        last_epoch = d.epoch;
        if (has_last) FUZZ_CHECK(d.packet.operator_time_ns >= last_ts, "delivered out of timestamp order");
        has_last = true;
        last_ts = d.packet.operator_time_ns;
        const __int128 tau = static_cast<__int128>(d.arrival_ns) - d.packet.operator_time_ns;
        FUZZ_CHECK(tau == d.tau_f_ns, "tau_f %lld is not arrival - timestamp", static_cast<long long>(d.tau_f_ns));
        for (int c = 0; c < kN; ++c) FUZZ_CHECK(std::isfinite(d.packet.channels[c]), "non-finite channel delivered");
      }
      delivered += static_cast<std::uint64_t>(n);
      const int nl = rx.drainLate(out, kCap);  // overtaken packets, straight away (for the ProMP)
      FUZZ_CHECK(nl >= 0 && nl <= kCap, "drainLate returned %d", nl);
      for (int i = 0; i < nl; ++i)
        for (int c = 0; c < kN; ++c) FUZZ_CHECK(std::isfinite(out[i].packet.channels[c]), "non-finite channel delivered late");
    }
    const auto& k = rx.counters();
    FUZZ_CHECK(k.received == calls, "received %llu of %llu", (unsigned long long)k.received, (unsigned long long)calls);
    FUZZ_CHECK(k.delivered == delivered, "delivered counter");
    FUZZ_CHECK(k.delivered + k.late_delivered <= k.received, "more delivered than received");
    FUZZ_CHECK(rx.held() >= 0 && rx.held() <= kCap, "held %d", rx.held());
  }
  if (std::getenv("PRESCIENT_FUZZ_TRACE")) {
    const auto& k = rx.counters();
    std::fprintf(stderr, "calls %llu accepted %llu delivered %llu held %d future %llu late %llu bad_crc %llu\n", (unsigned long long)calls,
                 (unsigned long long)accepted, (unsigned long long)delivered, rx.held(), (unsigned long long)k.future,
                 (unsigned long long)k.late, (unsigned long long)k.bad_mac);
  }
  return 0;
}
