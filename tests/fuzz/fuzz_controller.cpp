// Fuzz target: the whole controller tick (Controller<multiple_tasks::Sizes>,
// the committed tables) fed packets and ticks. Input: a header (settings and
// the initial robot time) then (op, fields) records, at most kMaxTicks ticks:
//   op % 8 in {0, 1}  tick at now + 10 ms
//   op % 8 == 2       now += u32 microseconds, tick
//   op % 8 == 3       clock jump: now = any int64, tick
//   op % 8 == 4       packet stamped now - u16 * 0.1 ms (op bit 7: now + int16 * 0.1 ms),
//                     channels = the rest references + int8 steps (1 mm, 0.01 rad)
//                     accumulated over the packets (a motion)
//   op % 8 == 5       as 4 with channel u8 % 20 replaced by a raw double
//   op % 8 == 6       raw datagram: u8 length, bytes
//   op % 8 == 7       the previous packet again, new sequence, timestamp any int64
// Invariants after every tick: kOk, commands finite and within the position
// limits, the command step within the velocity limits (F3), the reference finite.
#include "fuzz_common.hpp"
#include "prescient/link/test_key.hpp"
#include "prescient/multiple_tasks/promp_tables.hpp"
#include "prescient/controller/controller.hpp"

#include <cmath>
#include <memory>

using namespace prescient;
using prescient::fuzz::addSat;
using prescient::fuzz::masked;

namespace {
namespace mt = generated::multiple_tasks;
using C = controller::Controller<mt::Sizes>;
using Robot = kinematics::NancyRobot;
constexpr int kN = controller::kChannels;
constexpr int kMaxTicks = 400;
constexpr std::int64_t kTick = 10'000'000;

// F1: a robot clock jump of more than 2^31 ticks (~248 days) while predicting
// crashes the tick. While known, robot and operator times stay within
// +-1e16 ns (116 days) so that no jump is that large. F2 (receiver time
// differences overflowing int64): while known, times stay within +-2^61 ns.
std::int64_t steer(std::int64_t t) {
  const std::int64_t bound = masked("F1") ? 10'000'000'000'000'000 : masked("F2") ? std::int64_t{1} << 61 : INT64_MAX;
  return t > bound ? bound : t < -bound ? -bound : t;
}

struct State {
  C ctl;
  C::Output out;
  C::Output first;
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static auto st = std::make_unique<State>();  // large: allocated once
  static const bool trace = std::getenv("PRESCIENT_FUZZ_TRACE") != nullptr;  // a line per tick
  fuzz::ByteReader in(data, size);
  const std::uint8_t flags = in.u8();
  C::Settings s;
  s.receiver.key = link::insecureTestKey();
  s.compensation = !(flags & 1);
  s.estimate_tau_b = (flags & 2) != 0;
  s.receiver.hold_ns = static_cast<std::int64_t>(in.u8()) * 2'000'000;  // 0 .. 0.5 s
  FUZZ_CHECK(st->ctl.init(mt::kSet, s, kinematics::Pose{}, ik::homePosture()) == controller::Status::kOk, "init");
  std::int64_t now = steer(static_cast<std::int64_t>(in.u32()) * kTick);
  FUZZ_CHECK(st->ctl.tick(now, st->first) == controller::Status::kOk, "first tick");
  controller::ChannelVector y = st->first.reference;  // the rest references
  C::JointVector q_prev = st->first.q;
  link::Packet<kN> last;
  for (int c = 0; c < kN; ++c) last.channels[c] = y[c];
  std::uint32_t seq = 0;
  int ticks = 0;
  auto send = [&](link::Packet<kN>& p) {
    p.sequence = seq++;
    std::uint8_t bytes[link::packetBytes(kN)];
    (void)link::encode(p, link::insecureTestKey(), bytes, sizeof bytes);
    (void)st->ctl.receive(bytes, sizeof bytes, now);
    last = p;
  };
  while (!in.empty() && ticks < kMaxTicks) {
    const std::uint8_t op = in.u8();
    bool tick = false;
    switch (op % 8) {
      case 0:
      case 1: now = steer(addSat(now, kTick)); tick = true; break;
      case 2: now = steer(addSat(now, static_cast<std::int64_t>(in.u32()) * 1000)); tick = true; break;
      case 3: now = steer(in.i64()); tick = true; break;
      case 4:
      case 5: {
        link::Packet<kN> p;
        p.operator_time_ns = (op & 0x80) ? steer(addSat(now, static_cast<std::int16_t>(in.u16()) * 100'000LL))
                                         : steer(addSat(now, -static_cast<std::int64_t>(in.u16()) * 100'000));
        for (int c = 0; c < kN; ++c) {
          const double unit = controller::kChannelTable[c].kind == controller::ChannelKind::kCartesian ? 0.001 : 0.01;
          y[c] += unit * static_cast<std::int8_t>(in.u8());
          p.channels[c] = y[c];
        }
        if (op % 8 == 5) {
          const int c = in.u8() % kN;
          const double v = in.f64();
          p.channels[c] = v;
          if (std::isfinite(v)) y[c] = v;
        }
        send(p);
        break;
      }
      case 6: {
        std::size_t got = 0;
        const std::uint8_t* b = in.take(in.u8(), got);
        std::uint8_t copy[256];
        for (std::size_t i = 0; i < got; ++i) copy[i] = b[i];
        (void)st->ctl.receive(copy, got, now);
        break;
      }
      case 7: {
        link::Packet<kN> p = last;
        p.operator_time_ns = steer(in.i64());
        send(p);
        break;
      }
    }
    if (!tick) continue;
    ++ticks;
    C::Output& o = st->out;
    FUZZ_CHECK(st->ctl.tick(now, o) == controller::Status::kOk, "tick %d", ticks);
    FUZZ_CHECK(controller::toString(o.mode) != nullptr, "mode");
    if (trace) std::fprintf(stderr, "tick %d now %lld mode %s task %d packets %d\n", ticks, static_cast<long long>(now), controller::toString(o.mode), o.task, o.packets);
    for (int j = 0; j < Robot::kDofs; ++j) {
      const auto& J = Robot::joints()[j];
      FUZZ_CHECK(std::isfinite(o.q[j]), "tick %d: q[%s] = %g", ticks, J.name, o.q[j]);
      FUZZ_CHECK(o.q[j] >= J.lower - 1e-9 && o.q[j] <= J.upper + 1e-9, "tick %d: q[%s] = %.17g outside [%g, %g]", ticks, J.name,
                 o.q[j], J.lower, J.upper);
      // F3: projectFeet moves the legs after the QP without the velocity bounds.
      if (!masked("F3")) {
        const double step = std::abs(o.q[j] - q_prev[j]), limit = J.max_velocity * s.ik.dt;
        FUZZ_CHECK(step <= limit * (1 + 1e-9) + 1e-12, "tick %d: q[%s] step %.17g > %.17g", ticks, J.name, step, limit);
      }
    }
    FUZZ_CHECK(o.reference.allFinite(), "tick %d: non-finite reference", ticks);
    q_prev = o.q;
  }
  return 0;
}
