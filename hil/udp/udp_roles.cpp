// The three processes of the real link over UDP (see udp.hpp).
#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <array>
#include <cstdarg>
#include <cstdio>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <new>
#include <string>
#include <type_traits>

#include "common/demo_csv.hpp"
#include "common/rng.hpp"
#include "common/stats.hpp"
#include "prescient/multiple_tasks/promp_tables.hpp"
#include "udp/udp.hpp"
#include "udp/udp_internal.hpp"
#ifdef PRESCIENT_HAVE_PLANT
#include "plant/mujoco_plant.hpp"
#endif

namespace prescient::hil::udp {

using namespace detail;
using controller::ChannelVector;
using controller::kChannels;

Spread spreadOf(std::vector<double> v) {
  Spread s;
  if (v.empty()) return s;
  s.median = tools::quantile(v, 0.5);
  s.p99 = tools::quantile(v, 0.99);
  s.max = tools::quantile(v, 1.0);
  return s;
}

Demonstration trimmed(Demonstration d, double duration) {
  if (!(duration > 0)) return d;
  std::size_t n = 0;
  while (n < d.time.size() && d.time[n] <= duration + 1e-9) ++n;
  if (n < 2) throw Error("--duration " + fmt(duration) + " s keeps fewer than 2 samples of " + d.name);
  d.time.resize(n);
  d.reference.resize(n);
  if (d.joints.size() > n) d.joints.resize(n);
  return d;
}

namespace {

constexpr std::int64_t kTickNs = 10000000;  // 100 Hz
constexpr std::size_t kPacket = link::packetBytes(kChannels);

std::vector<std::pair<std::string, std::string>> spreadKv(const std::string& name, const std::vector<double>& v) {
  const Spread s = spreadOf(v);
  return {{name + "_median", fmt(s.median)}, {name + "_p99", fmt(s.p99)}, {name + "_max", fmt(s.max)}};
}

void append(std::vector<std::pair<std::string, std::string>>& a, const std::vector<std::pair<std::string, std::string>>& b) {
  a.insert(a.end(), b.begin(), b.end());
}

// Every role sleeps on absolute deadlines; 1 ns timer slack instead of the default 50 us.
void tightTimers() { (void)prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL); }

void checkBeforeEpoch(const char* role, std::int64_t epoch_ns) {
  const std::int64_t slack = epoch_ns - monoNs();
  if (slack < 0)
    throw Error(std::string(role) + ": ready " + fmt(-slack * 1e-9) + " s after the session's epoch (start-up took longer than --start-margin)");
}

// Test only: the role dies 1 s into the session, as a crash would.
void maybeCrash(double crash_at_s, std::int64_t epoch_ns) {
  if (crash_at_s >= 0 && monoNs() - epoch_ns > static_cast<std::int64_t>(crash_at_s * 1e9)) std::abort();
}

// The robot loop's memory (issue 15): one anonymous region, 2 MiB-aligned and
// a multiple of 2 MiB, advised MADV_HUGEPAGE when `huge` (THP "madvise" mode:
// the kernel then backs it with 2 MiB pages if it has them: one TLB entry
// instead of ~370 for the controller, its checkpoints and tables), prefaulted.
// take() carves it in order; nothing is freed before the end.
class LoopRegion {
 public:
  static constexpr std::size_t kHuge = std::size_t{2} << 20;
  LoopRegion(std::size_t bytes, bool huge) : size_((bytes + kHuge - 1) / kHuge * kHuge) {
    raw_size_ = size_ + kHuge;
    raw_ = mmap(nullptr, raw_size_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw_ == MAP_FAILED) throw Error(std::string("udp-robot: mmap of the loop's memory: ") + std::strerror(errno));
    const std::uintptr_t r = reinterpret_cast<std::uintptr_t>(raw_);
    base_ = reinterpret_cast<unsigned char*>((r + kHuge - 1) / kHuge * kHuge);
    if (huge) (void)madvise(base_, size_, MADV_HUGEPAGE);
    std::memset(base_, 0, size_);  // fault it in now (as huge pages if advised and available)
  }
  ~LoopRegion() { munmap(raw_, raw_size_); }
  LoopRegion(const LoopRegion&) = delete;
  LoopRegion& operator=(const LoopRegion&) = delete;
  void* take(std::size_t bytes, std::size_t align) {
    used_ = (used_ + align - 1) / align * align;
    if (used_ + bytes > size_) throw Error("udp-robot: the loop's memory region is too small");
    void* p = base_ + used_;
    used_ += bytes;
    return p;
  }
  std::size_t size() const { return size_; }
  // AnonHugePages of the region's mapping (/proc/self/smaps), KiB.
  std::uint64_t hugeKiB() const {
    std::ifstream in("/proc/self/smaps");
    std::string line;
    bool inside = false;
    std::uint64_t kib = 0;
    const std::uintptr_t lo = reinterpret_cast<std::uintptr_t>(base_), hi = lo + size_;
    while (std::getline(in, line)) {
      unsigned long a = 0, b = 0;
      if (std::sscanf(line.c_str(), "%lx-%lx ", &a, &b) == 2) {  // a mapping's header line
        inside = a < hi && b > lo;
        continue;
      }
      unsigned long v = 0;
      if (inside && std::sscanf(line.c_str(), "AnonHugePages: %lu kB", &v) == 1) kib += v;
    }
    return kib;
  }

 private:
  std::size_t size_ = 0, raw_size_ = 0, used_ = 0;
  void* raw_ = nullptr;
  unsigned char* base_ = nullptr;
};

// Touches the stack the loop will use (256 KiB below this frame), so that no
// stack page is first faulted inside the timed window.
__attribute__((noinline)) void prefaultStack() {
  volatile unsigned char pages[256 * 1024];
  for (std::size_t k = 0; k < sizeof pages; k += 4096) pages[k] = 0;
}

// memcpy with non-temporal stores: the checkpoint's copy does not take cache
// lines from the tick's working set (dst 16-byte aligned).
void streamCopy(void* dst, const void* src, std::size_t bytes) {
#if defined(__SSE2__)
  auto* d = static_cast<__m128i*>(dst);
  const auto* s = static_cast<const __m128i*>(src);
  const std::size_t n = bytes / 16;
  for (std::size_t k = 0; k < n; ++k) _mm_stream_si128(d + k, _mm_loadu_si128(s + k));
  _mm_sfence();
  std::memcpy(static_cast<unsigned char*>(dst) + n * 16, static_cast<const unsigned char*>(src) + n * 16, bytes - n * 16);
#else
  std::memcpy(dst, src, bytes);  // no portable non-temporal store elsewhere
#endif
}

std::string printf1(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string printf1(const char* format, ...) {
  char b[1024];
  va_list ap;
  va_start(ap, format);
  std::vsnprintf(b, sizeof b, format, ap);
  va_end(ap);
  return b;
}

std::string spreadText(const std::vector<double>& v) {
  if (v.empty()) return "no ticks";
  const Spread s = spreadOf(v);
  return printf1("median %.1f / p99 %.1f / max %.1f us over %zu ticks", s.median, s.p99, s.max, v.size());
}

// The robot loop's attribution of its slow ticks (issue 15), one line per
// finding, from the per-tick probes (see --probe in robotMain).
std::vector<std::string> attributionText(const std::vector<std::int64_t>& work_ns, const std::vector<std::int64_t>& cpu_ns,
                                         const std::vector<std::int32_t>& faults,
                                         const std::vector<std::int32_t>& nivcsw, const std::vector<std::int32_t>& nvcsw,
                                         const std::vector<std::int32_t>& migrated, const std::vector<std::int32_t>& cpu_irq,
                                         const std::vector<std::int32_t>& cpu_softirq, const std::vector<std::int64_t>& spin_ns,
                                         const std::vector<std::int64_t>& spin_gap_ns, const std::vector<std::int32_t>& spin_stalls,
                                         const std::vector<std::int64_t>& rerun_ns, const std::vector<std::int64_t>& rerun_cpu_ns,
                                         std::uint64_t rerun_identical, std::uint64_t rerun_differs, std::int64_t steal_ticks,
                                         std::int64_t goal_ns, std::int64_t stall_ns, bool rerun) {
  const std::size_t n = work_ns.size();
  auto us = [](std::int64_t ns) { return static_cast<double>(ns) * 1e-3; };
  // "wall = CPU": the thread's CPU clock advanced as much as the wall clock
  // (within 5 us + 5 %: the two clock reads' own system calls are inside it).
  auto cpuBehind = [&](std::size_t i) { return work_ns[i] - cpu_ns[i] > 5000 + work_ns[i] / 20; };
  auto preempted = [&](std::size_t i) { return nivcsw[i] > 0 || nvcsw[i] > 0 || migrated[i] != 0; };
  std::vector<double> all, cpu, clean, quiet;
  for (std::size_t i = 0; i < n; ++i) {
    all.push_back(us(work_ns[i]));
    cpu.push_back(us(cpu_ns[i]));
    if (!preempted(i) && !cpuBehind(i)) {
      clean.push_back(us(work_ns[i]));
      if (cpu_irq[i] == 0 && cpu_softirq[i] == 0) quiet.push_back(us(work_ns[i]));
    }
  }
  std::size_t with_faults = 0, irq_counted = 0;
  for (std::size_t i = 0; i < n; ++i) {
    with_faults += faults[i] > 0;
    irq_counted += cpu_irq[i] >= 0;
  }
  std::vector<std::string> t;
  t.push_back("work per tick, all ticks: " + spreadText(all) + "; the thread's CPU time over the same span: " + spreadText(cpu));
  t.push_back("work per tick, the ticks not preempted and with CPU time = wall time (within 5 us + 5 %): " + spreadText(clean) +
              (irq_counted == 0 ? std::string("; interrupts not counted (no warm step: their reads would delay the tick)")
                                : "; of those, without an interrupt or softirq on this CPU from before the spin to the window's end: " +
                                      spreadText(quiet)));
  // Said in the report: on this VM (a PVM guest, no steal accounting) a stall
  // of the vCPU the guest does not see is charged to the running thread as CPU
  // time (a loop of clock reads shows ms gaps with CPU time = wall time), so
  // "CPU time = wall time" does not clear the machine; the re-runs below do separate.
  t.push_back(printf1("CPU time = wall time in %zu of %zu windows; a vCPU stall the guest does not see is charged to the thread as CPU "
                      "time too, so this does not separate the machine from this code: the re-runs of the slow ticks (same work, "
                      "caches warm) below do",
                      clean.size(), n));
  for (const std::int64_t bound : {goal_ns, 2 * goal_ns}) {
    std::size_t over = 0, pre = 0, behind = 0, irq = 0, irq_spin_gap = 0, none = 0, reran = 0, faulted = 0;
    std::vector<double> re, re_cpu, orig;
    for (std::size_t i = 0; i < n; ++i) {
      if (work_ns[i] <= bound) continue;
      ++over;
      faulted += faults[i] > 0;
      if (preempted(i)) ++pre;
      else if (cpuBehind(i)) ++behind;
      else if (cpu_irq[i] > 0 || cpu_softirq[i] > 0) {
        ++irq;
        irq_spin_gap += spin_gap_ns[i] >= 5000;
      }
      else ++none;
      if (rerun_ns[i] >= 0) {
        ++reran;
        re.push_back(us(rerun_ns[i]));
        re_cpu.push_back(us(rerun_cpu_ns[i]));
        orig.push_back(us(work_ns[i]));
      }
    }
    std::string line = printf1("ticks over %.0f us: %zu; preempted in the guest (context switch or CPU change) %zu; CPU time behind the wall "
                               "time (the vCPU stopped, and the guest saw it) %zu; CPU time = wall time with an interrupt or softirq on this CPU "
                               "%zu (of them %zu with a gap >= 5 us in the spin, where it may have been instead); with none of these %zu "
                               "(page faults in the window: %zu of the %zu)",
                               us(bound), over, pre, behind, irq, irq_spin_gap, none, faulted, over);
    if (bound == goal_ns && rerun)
      line += printf1("; re-run right after (same state and datagrams, caches warm) %zu of them: %s, its CPU time %s; the originals %s", reran,
                      spreadText(re).c_str(), spreadText(re_cpu).c_str(), spreadText(orig).c_str());
    t.push_back(line);
  }
  if (rerun)
    t.push_back(printf1("re-runs bit-identical to the real tick (joint commands, reference, mode, task, alpha): %llu, different: %llu",
                        static_cast<unsigned long long>(rerun_identical), static_cast<unsigned long long>(rerun_differs)));
  double spun = 0, work_s = 0;
  std::int64_t max_gap = 0;
  std::size_t ticks_with_stall = 0;
  long stalls = 0;
  for (std::size_t i = 0; i < n; ++i) {
    spun += static_cast<double>(spin_ns[i]) * 1e-9;
    work_s += static_cast<double>(work_ns[i]) * 1e-9;
    max_gap = std::max(max_gap, spin_gap_ns[i]);
    stalls += spin_stalls[i];
    ticks_with_stall += spin_stalls[i] > 0;
  }
  if (spun > 0) {
    const double rate = static_cast<double>(stalls) / spun;
    t.push_back(printf1("the warm step's spin (only clock reads, %.3f s in all): %ld gaps >= %.0f us (%.0f per s of spinning; in %zu "
                        "ticks), longest %.1f us; at that rate the %.3f s of work would hold ~%.1f such stalls",
                        spun, stalls, us(stall_ns), rate, ticks_with_stall, us(max_gap), work_s, rate * work_s));
  }
  t.push_back(printf1("ticks with a page fault in the window: %zu of %zu", with_faults, n));
  t.push_back(steal_ticks >= 0 ? printf1("steal time over the run (/proc/stat, all CPUs): %.0f ms", static_cast<double>(steal_ticks) * 1e3 / static_cast<double>(sysconf(_SC_CLK_TCK)))
                               : std::string("steal time: /proc/stat not readable"));
  return t;
}

}  // namespace

// ---------------------------------------------------------------------------
// udp-operator --fd 3 --to-port P --epoch-ns E --motion-file F [--duration d] --stats S [--crash-at s]
int operatorMain(const std::vector<std::string>& args) {
  const Args a("udp-operator", args);
  const int fd = static_cast<int>(a.i64("--fd"));
  const sockaddr_in relay = loopback(static_cast<int>(a.i64("--to-port")));
  const std::int64_t epoch = a.i64("--epoch-ns");
  const double crash_at = a.num("--crash-at", -1);
  tightTimers();
  const Demonstration demo = trimmed(readDemo(a.str("--motion-file")), a.num("--duration", -1));
  // The replay's packets: same times (same accumulation), same contents.
  const OperatorStream stream(demo);
  const std::vector<double>& times = stream.times;
  // The packets are made when sent: they echo the newest feedback packet
  // that reached the operator (issue 11), so they are encoded in the loop.
  std::vector<link::Packet<kChannels>> packets(times.size());
  std::vector<std::int64_t> stamp(times.size());
  const link::Key key = link::insecureTestKey();
  for (std::size_t k = 0; k < times.size(); ++k) {
    packets[k] = stream.packet(k);
    stamp[k] = packets[k].operator_time_ns;
  }
  link::FeedbackReceiver feedback;
  {
    link::FeedbackReceiverSettings fs;
    fs.key = key;
    if (const link::InitStatus st = feedback.init(fs); st != link::InitStatus::kOk)
      throw Error(std::string("udp-operator: feedback receiver init failed (") + link::toString(st) + ")");
  }
  const bool stamps = enableArrivalStamps(fd);
  std::array<std::uint8_t, kPacket> bytes{};
  std::array<std::uint8_t, 512> in{};
  std::vector<double> late_us(times.size(), 0.0);
  checkBeforeEpoch("udp-operator", epoch);
  std::uint64_t sent = 0, send_failed = 0;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const std::int64_t due = epoch + stamp[k];
    sleepUntil(due);
    const std::int64_t wake = monoNs();
    late_us[k] = static_cast<double>(wake - due) * 1e-3;
    const std::int64_t offset = realtimeOffsetNs();
    for (;;) {  // the feedback that arrived since the last packet, with its kernel arrival time
      std::int64_t arrival = 0;
      bool truncated = false;
      const long got = receiveOne(fd, in.data(), in.size(), offset, wake, arrival, truncated);
      if (got < 0) break;
      (void)feedback.receive(in.data(), truncated ? in.size() : static_cast<std::size_t>(got), arrival - epoch);
    }
    packets[k].echo = feedback.echo();
    if (link::encode(packets[k], key, bytes.data(), bytes.size()) != kPacket) throw Error("udp-operator: encode failed");
    if (sendTo(fd, relay, bytes.data(), bytes.size())) ++sent;
    else ++send_failed;
    maybeCrash(crash_at, epoch);
  }
  const link::FeedbackCounters& fc = feedback.counters();
  std::vector<std::pair<std::string, std::string>> kv = {{"sent", fmt(static_cast<std::uint64_t>(sent))},
                                                         {"send_failed", fmt(static_cast<std::uint64_t>(send_failed))},
                                                         {"feedback_received", fmt(static_cast<std::uint64_t>(fc.received))},
                                                         {"feedback_accepted", fmt(static_cast<std::uint64_t>(fc.accepted))},
                                                         {"feedback_dropped", fmt(static_cast<std::uint64_t>(fc.dropped()))},
                                                         {"kernel_stamps", stamps ? "1" : "0"}};
  append(kv, spreadKv("send_late_us", late_us));
  writeKeyValues(a.str("--stats"), kv);
  return 0;
}

// ---------------------------------------------------------------------------
// udp-relay --fd 3 --to-port P --back-port O --epoch-ns E --until-ns U --tau-f s --jitter s --loss p --duplicate p
//           --tau-b-link s [--tau-b-link-std s]
//           --rng-seed n --stats S [--crash-at s]
int relayMain(const std::vector<std::string>& args) {
  const Args a("udp-relay", args);
  const int fd = static_cast<int>(a.i64("--fd"));
  const sockaddr_in robot = loopback(static_cast<int>(a.i64("--to-port")));
  // The return path (issue 11): robot feedback (type 2) goes to the operator
  // after its own delay, N(tau_b_link, std) clipped at 0, from its own RNG stream.
  const sockaddr_in operator_addr = loopback(static_cast<int>(a.i64("--back-port")));
  const double tau_b_link = a.num("--tau-b-link"), tau_b_link_std = a.num("--tau-b-link-std", 0);
  const std::int64_t epoch = a.i64("--epoch-ns");
  const std::int64_t until = epoch + a.i64("--until-ns");
  DelayModel dm;
  dm.tau_f = a.num("--tau-f");
  dm.jitter = a.num("--jitter");
  dm.loss = a.num("--loss");
  dm.duplicate = a.num("--duplicate");
  const double crash_at = a.num("--crash-at", -1);
  tools::Rng rng{a.u64("--rng-seed")};
  tools::Rng rng_b{a.u64("--rng-seed") ^ 0x9e3779b97f4a7c15ull};  // as the replay's feedback stream
  tightTimers();
  const bool stamps = enableArrivalStamps(fd);

  // The timer queue: fixed slots, an index array kept sorted by due time
  // (equal times keep their insertion order, as the replay's stable_sort).
  constexpr int kSlots = 1024;
  constexpr std::size_t kMaxDatagram = 512;
  struct Slot {
    std::int64_t due = 0;
    std::size_t size = 0;
    bool back = false;  // feedback: to the operator
    std::array<std::uint8_t, kMaxDatagram> bytes{};
  };
  std::vector<Slot> slots(kSlots);
  std::vector<int> order(kSlots), free_slots(kSlots);
  int queued = 0, free_count = kSlots;
  for (int i = 0; i < kSlots; ++i) free_slots[static_cast<std::size_t>(i)] = kSlots - 1 - i;
  std::uint64_t received = 0, undecodable = 0, lost = 0, duplicated = 0, forwarded = 0, overflow = 0, missing = 0, send_failed = 0;
  std::uint64_t feedback_forwarded = 0, feedback_received = 0, feedback_lost = 0;
  std::vector<double> forward_late_us;
  forward_late_us.reserve(1 << 16);
  auto enqueue = [&](std::int64_t due, const std::uint8_t* b, std::size_t n, bool back = false) {
    if (free_count == 0) {
      ++overflow;
      return;
    }
    const int s = free_slots[static_cast<std::size_t>(--free_count)];
    slots[static_cast<std::size_t>(s)].due = due;
    slots[static_cast<std::size_t>(s)].size = n;
    slots[static_cast<std::size_t>(s)].back = back;
    std::memcpy(slots[static_cast<std::size_t>(s)].bytes.data(), b, n);
    int i = queued;
    while (i > 0 && slots[static_cast<std::size_t>(order[static_cast<std::size_t>(i - 1)])].due > due) {
      order[static_cast<std::size_t>(i)] = order[static_cast<std::size_t>(i - 1)];
      --i;
    }
    order[static_cast<std::size_t>(i)] = s;
    ++queued;
  };
  std::uint32_t next_seq = 0;
  std::array<std::uint8_t, kMaxDatagram> buf{};
  checkBeforeEpoch("udp-relay", epoch);
  for (;;) {
    std::int64_t now = monoNs();
    if (now >= until) break;
    const std::int64_t wake = queued ? std::min(until, slots[static_cast<std::size_t>(order[0])].due) : until;
    const std::int64_t wait = std::max<std::int64_t>(0, wake - now);
    timespec ts{static_cast<time_t>(wait / 1000000000LL), static_cast<long>(wait % 1000000000LL)};
    pollfd p{fd, POLLIN, 0};
    const int r = ppoll(&p, 1, &ts, nullptr);
    if (r < 0 && errno != EINTR) throw Error(std::string("udp-relay: ppoll: ") + std::strerror(errno));
    now = monoNs();
    if (r > 0 && (p.revents & (POLLERR | POLLNVAL))) throw Error("udp-relay: socket error");
    if (r > 0 && (p.revents & POLLIN)) {
      const std::int64_t offset = realtimeOffsetNs();
      std::int64_t arrival = 0;
      bool truncated = false;
      long n;
      while ((n = receiveOne(fd, buf.data(), buf.size(), offset, now, arrival, truncated)) >= 0) {
        ++received;
        // The relay has no key (a network): it reads the sequence number without authenticating.
        link::Header pk;
        const std::size_t size = static_cast<std::size_t>(n);
        if (truncated || link::readHeaderUnauthenticated(buf.data(), size, pk) != link::DecodeStatus::kOk) {
          // Not ours to judge: delayed by tau_f,D without a draw, so the
          // operator's packets keep the replay's RNG stream.
          ++undecodable;
          enqueue(arrival + static_cast<std::int64_t>(dm.tau_f * 1e9), buf.data(), std::min(size, buf.size()));
          continue;
        }
        if (pk.type == static_cast<std::uint8_t>(link::PacketType::kRobotFeedback)) {
          --received;  // "received" counts the operator's packets; the return path has its own counters
          ++feedback_received;
          const double tau = std::max(0.0, tau_b_link + tau_b_link_std * rng_b.normal());
          if (rng_b.uniform() < dm.loss) {
            ++feedback_lost;
            continue;
          }
          enqueue(arrival + static_cast<std::int64_t>(std::llround(tau * 1e9)), buf.data(), size, true);
          continue;
        }
        DatagramFate fate;
        if (pk.sequence >= next_seq) {
          // Packets the relay never saw still consume their draws (stream kept aligned by sequence).
          while (next_seq < pk.sequence) {
            (void)drawDatagramFate(rng, dm);
            ++next_seq;
            ++missing;
          }
          fate = drawDatagramFate(rng, dm);
          ++next_seq;
        } else {
          fate.tau = dm.tau_f;  // an old sequence number again (never on loopback): no draw
        }
        if (fate.lost) {
          ++lost;
          continue;
        }
        const std::int64_t due = arrival + static_cast<std::int64_t>(std::llround(fate.tau * 1e9));
        enqueue(due, buf.data(), size);
        if (fate.duplicated) {
          ++duplicated;
          enqueue(due + static_cast<std::int64_t>(std::llround(fate.duplicate_extra * 1e9)), buf.data(), size);
        }
      }
    }
    while (queued > 0 && slots[static_cast<std::size_t>(order[0])].due <= now) {
      const int s = order[0];
      const Slot& slot = slots[static_cast<std::size_t>(s)];
      if (sendTo(fd, slot.back ? operator_addr : robot, slot.bytes.data(), slot.size)) ++(slot.back ? feedback_forwarded : forwarded);
      else ++send_failed;
      if (forward_late_us.size() < forward_late_us.capacity()) forward_late_us.push_back(static_cast<double>(now - slot.due) * 1e-3);
      for (int i = 1; i < queued; ++i) order[static_cast<std::size_t>(i - 1)] = order[static_cast<std::size_t>(i)];
      --queued;
      free_slots[static_cast<std::size_t>(free_count++)] = s;
      now = monoNs();
    }
    maybeCrash(crash_at, epoch);
  }
  std::vector<std::pair<std::string, std::string>> kv = {
      {"received", fmt(static_cast<std::uint64_t>(received))},   {"undecodable", fmt(static_cast<std::uint64_t>(undecodable))},
      {"lost", fmt(static_cast<std::uint64_t>(lost))},           {"duplicated", fmt(static_cast<std::uint64_t>(duplicated))},
      {"forwarded", fmt(static_cast<std::uint64_t>(forwarded))}, {"overflow", fmt(static_cast<std::uint64_t>(overflow))},
      {"missing", fmt(static_cast<std::uint64_t>(missing))},     {"send_failed", fmt(static_cast<std::uint64_t>(send_failed))},
      {"feedback_received", fmt(static_cast<std::uint64_t>(feedback_received))},
      {"feedback_lost", fmt(static_cast<std::uint64_t>(feedback_lost))},
      {"feedback_forwarded", fmt(static_cast<std::uint64_t>(feedback_forwarded))},
      {"still_queued", fmt(queued)},                             {"kernel_stamps", stamps ? "1" : "0"}};
  append(kv, spreadKv("forward_late_us", forward_late_us));
  writeKeyValues(a.str("--stats"), kv);
  return 0;
}

// ---------------------------------------------------------------------------
// udp-robot --fd 3 --epoch-ns E --ticks K --tau-f s --jitter s --tau-b s --estimate-tau-b 0|1 --relay-port P [--measure-tau-b 0|1]
//           --compensation 0|1 --realtime 0|1 --out PREFIX [--crash-at s]
//           [--motion-file F] [--plant mujoco --urdf U]
// The robot starts at the motion's first posture, feet flat (standingBase, as
// the replay), or at home without --motion-file. With --plant, the replay's
// MuJoCo plant starts there too and is stepped with the tick's joint commands
// after the tick's timed window (the tick's work and lateness do not include
// it); its falls, slip and CoP margin go into PREFIX.txt (plant_*).
// Writes PREFIX.csv (per tick: nominal index, actual time, lateness, work,
// controller total, reference and executed channels) and PREFIX.txt (counters).
int robotMain(const std::vector<std::string>& args) {
  namespace mt = generated::multiple_tasks;
  using C = controller::Controller<mt::Sizes>;
  const Args a("udp-robot", args);
  const int fd = static_cast<int>(a.i64("--fd"));
  const std::int64_t epoch = a.i64("--epoch-ns");
  const int ticks = static_cast<int>(a.i64("--ticks"));
  if (ticks < 1 || ticks > 1000000) throw Error("udp-robot: --ticks out of range");
  DelayModel dm;
  dm.tau_f = a.num("--tau-f");
  dm.jitter = a.num("--jitter");
  dm.tau_b = a.num("--tau-b");
  dm.estimate_tau_b = a.i64("--estimate-tau-b") != 0;
  dm.measure_tau_b = a.has("--measure-tau-b") && a.i64("--measure-tau-b") != 0;
  const sockaddr_in relay = loopback(static_cast<int>(a.i64("--relay-port")));
  const bool compensation = a.i64("--compensation") != 0;
  const bool realtime = a.i64("--realtime") != 0;
  const std::int64_t warm_ns = static_cast<std::int64_t>(a.num("--warm-us", 0) * 1e3);
  const std::string warm_mode = a.has("--warm-mode") ? a.str("--warm-mode") : "dry";
  if (warm_mode != "dry" && warm_mode != "touch") throw Error("udp-robot: --warm-mode dry|touch, not '" + warm_mode + "'");
  const bool dry_run = warm_ns > 0 && warm_mode == "dry";
  const std::string out_prefix = a.str("--out");
  const double crash_at = a.num("--crash-at", -1);
  // The attribution probes (issue 15): the thread's CPU clock, its context
  // switches and CPU, and the kernel's interrupt counts, read on both sides of
  // the timed window (never inside it: the window holds only its two
  // CLOCK_MONOTONIC reads, as without the probes), and the gaps of the warm
  // step's spin (a loop of clock reads: any gap there is the machine's, not
  // this code's). `--probe 0`: none of it.
  const bool probe = a.num("--probe", 1) != 0;
  // --early-receive 1 (with the warm step): the datagrams already pending at
  // the warm step's start are received there (decode, MAC, into the
  // controller), the dry runs then run this tick's own work ahead, and the
  // window starts with a final non-blocking receive that is usually empty.
  // Every datagram still reaches the controller before the tick it did before
  // (those arriving up to the deadline), in the same order, with the same
  // arrival stamps.
  const bool early_receive = warm_ns > 0 && a.num("--early-receive", 1) != 0;
  // --huge-pages 1: the loop's memory (the controller, its checkpoints, a copy
  // of the primitive tables, the receive batches) in one 2 MiB-aligned region
  // advised MADV_HUGEPAGE (THP is "madvise" here), prefaulted.
  const bool huge_pages = a.num("--huge-pages", 1) != 0;
  tightTimers();
  const bool stamps = enableArrivalStamps(fd);

  // ---- start-up: everything the loop touches is allocated here ----
  ik::NancyIk::JointVector q0 = ik::homePosture();
  kinematics::Pose base0;
  if (a.has("--motion-file")) {
    const Demonstration demo = readDemo(a.str("--motion-file"));
    if (!demo.joints.empty()) q0 = demo.joints.front();
    base0 = standingBase(q0);  // feet flat, where the replay starts
  }
  const std::string plant_name = a.has("--plant") ? a.str("--plant") : "";
#ifdef PRESCIENT_HAVE_PLANT
  std::unique_ptr<MujocoPlant> plant;
  if (plant_name == "mujoco") {
    plant = std::make_unique<MujocoPlant>(plant::buildMjcf(nancyMjcfOptions(a.str("--urdf"))));
    plant->reset(base0, q0);  // where the controller starts
    plant->reserve(ticks + 1);
  } else if (!plant_name.empty()) {
    throw Error("udp-robot: unknown plant '" + plant_name + "' (known: mujoco)");
  }
#else
  if (!plant_name.empty()) throw Error("udp-robot: built without the MuJoCo plant (hil/plant)");
#endif
  std::vector<double> plant_us(static_cast<std::size_t>(ticks) + 1, 0.0);
  // The loop's memory: one region (see --huge-pages), carved in order.
  using Set = std::remove_cv_t<std::remove_reference_t<decltype(mt::kSet)>>;
  const std::size_t region_bytes = 3 * sizeof(C) + sizeof(Set) + 2 * sizeof(ReceiveBatch) + 2 * sizeof(C::Output) + 8 * 64;
  LoopRegion region(region_bytes, huge_pages);
  C* const ctl = new (region.take(sizeof(C), alignof(C))) C();
  Set* const set = new (region.take(sizeof(Set), alignof(Set))) Set(mt::kSet);  // the same values, next to the controller
  unsigned char* const saved = static_cast<unsigned char*>(region.take(sizeof(C), 64));
  unsigned char* const post = static_cast<unsigned char*>(region.take(sizeof(C), 64));
  ReceiveBatch* const batch = new (region.take(sizeof(ReceiveBatch), alignof(ReceiveBatch))) ReceiveBatch();
  ReceiveBatch* const early_batch = new (region.take(sizeof(ReceiveBatch), alignof(ReceiveBatch))) ReceiveBatch();
  C::Output* const dry_out = new (region.take(sizeof(C::Output), alignof(C::Output))) C::Output();
  C::Output* const rerun_out = new (region.take(sizeof(C::Output), alignof(C::Output))) C::Output();
  const controller::Status init = ctl->init(*set, replaySettings<mt::Sizes>(dm, compensation), base0, q0);
  if (init != controller::Status::kOk) throw Error(std::string("udp-robot: controller init failed (") + controller::toString(init) + ")");
  int joint_of[kChannels];
  (void)controller::postureJointMap<kinematics::NancyRobot>(joint_of);
  const std::size_t n = static_cast<std::size_t>(ticks) + 1;
  std::vector<ChannelVector> reference(n, ChannelVector::Zero()), executed(n, ChannelVector::Zero());
  std::vector<std::int64_t> actual_ns(n, 0), late_ns(n, 0), work_ns(n, 0), receive_ns(n, 0), cycle_ns(n, 0), warm_spent_ns(n, 0);
  // The warm step's dry run (--warm-mode dry): the controller's bytes are saved
  // here, the next tick run on it ahead of time, and the bytes put back into
  // the same object, so that every line the tick's code and data use is
  // cached when the real tick starts, and the real tick computes exactly what
  // it would have (bit for bit: tests/controller/dry_tick_test.cpp). A byte
  // checkpoint, not a copy: the Controller is not copyable (the IK's
  // self-collision holds its FCL capsules in place); its bytes go back to the
  // address they came from, and it owns no heap memory.
  std::array<std::uint8_t, ReceiveBatch::kCapacity> last_datagram{};
  std::size_t last_size = 0;
  std::vector<double> ctl_us(n, 0.0);
  std::vector<int> early_count(n, 0);
  std::array<std::uint8_t, link::kFeedbackPacketBytes> fb{};
  std::vector<double> tau_b_s(n, 0.0);
  std::uint64_t feedback_sent = 0;
  C::Output out;
  // Per tick, the probes (see --probe): thread CPU time across the window,
  // involuntary / voluntary context switches, CPU change, interrupts and
  // softirqs (all CPUs; softirqs of this CPU), the longest gap of the spin and
  // its length, and the re-run of a slow tick (below).
  std::vector<std::int64_t> sleep_late_ns(n, 0), cpu_ns(n, 0), spin_ns(n, 0), spin_gap_ns(n, 0), rerun_ns(n, -1), rerun_cpu_ns(n, -1);
  std::vector<std::int32_t> spin_stalls(n, 0), minflt(n, 0), nivcsw(n, 0), nvcsw(n, 0), migrated(n, 0), cpu_irq(n, 0), cpu_softirq(n, 0);
  const int stat_fd = probe ? open("/proc/stat", O_RDONLY | O_CLOEXEC) : -1;
  const int interrupts_fd = probe ? open("/proc/interrupts", O_RDONLY | O_CLOEXEC) : -1;
  const int softirqs_fd = probe ? open("/proc/softirqs", O_RDONLY | O_CLOEXEC) : -1;
  // A tick whose work exceeds the goal (issue 15: 100 us) is run once more
  // right after its cycle, outside every timed span, on the same state (the
  // dry run's checkpoint, which is the state at the deadline) and the same
  // datagrams: its time says what the tick's own code costs with its caches
  // warm, and its output must be bit-identical (checked and counted).
  constexpr std::int64_t kGoalNs = 100000;
  constexpr std::int64_t kStallNs = 50000;  // a spin gap this long counts as a stall of the machine
  const bool rerun = probe && dry_run;
  std::uint64_t rerun_identical = 0, rerun_differs = 0;
  const KernelCounts run_k0 = probe ? readKernelCounts(stat_fd, -1, -1, -1) : KernelCounts{};
  std::string scheduling = "SCHED_OTHER";
  if (realtime) {
    sched_param sp{};
    sp.sched_priority = 50;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) scheduling = "SCHED_FIFO 50";
    else scheduling += std::string(" (SCHED_FIFO refused: ") + std::strerror(errno) + ")";
    // The stack the loop will use, faulted in now (a new stack page inside
    // the window would be a page fault there); MCL_FUTURE: anything mapped later stays locked too.
    prefaultStack();
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) scheduling += ", memory locked";
    else scheduling += std::string(", mlockall refused: ") + std::strerror(errno);
  } else {
    scheduling += " (--no-rt)";
  }
  if (!stamps) scheduling += ", no kernel arrival stamps (arrival = wake-up)";
  scheduling += ", loop memory " + fmt(static_cast<std::uint64_t>(region.size() >> 10)) + " KiB" +
                (huge_pages ? " advised MADV_HUGEPAGE (" + fmt(region.hugeKiB()) + " KiB in huge pages)" : " in 4 KiB pages");
  if (early_receive) scheduling += ", pending datagrams received in the warm step";
  if (warm_ns > 0)
    scheduling += ", caches warmed " + fmt(static_cast<double>(warm_ns) * 1e-3) + " us before each deadline (" +
                  (dry_run ? "dry run of the tick on the saved state, restored; then Controller::warm()" : "Controller::warm()") + ")";
  const double slack = static_cast<double>(epoch - monoNs()) * 1e-9;
  checkBeforeEpoch("udp-robot", epoch);

  // ---- the 100 Hz loop: no allocation, no output ----
  std::uint64_t received = 0, received_early = 0, late_starts = 0, overruns = 0, misses = 0;
  int held = 0, task = -1;
  double min_distance = 1e9, fallback_time = -1;
  std::uint32_t fallbacks_before = 0;
  std::uint64_t warm_digest = 0, warm_late = 0, dry_runs = 0;
  constexpr int kMaxDryRuns = 16;
  constexpr int kMaxReceivePerTick = 64;
  std::int64_t probe_reserve = probe ? 50000 : 0;
  // Every pending datagram, one recvmmsg per ReceiveBatch::kMax, into the
  // controller in the kernel's order with its kernel arrival stamp; the last
  // batch stays in `into` (the re-run's datagrams when there was one batch).
  auto receiveAll = [&](ReceiveBatch& into, std::int64_t offset, std::int64_t now, int& batches, int& got_last) {
    int total = 0;
    batches = 0;
    got_last = 0;
    for (int k = 0; k < kMaxReceivePerTick; k += ReceiveBatch::kMax) {
      const int got = receiveBatch(fd, into, offset, now);
      ++batches;
      got_last = got;
      total += got;
      for (int g = 0; g < got; ++g) (void)ctl->receive(into.bytes[g], into.size[g], into.arrival_mono_ns[g] - epoch);
      if (dry_run && got > 0) {
        last_size = into.size[got - 1];
        std::memcpy(last_datagram.data(), into.bytes[got - 1], last_size);
      }
      if (got < ReceiveBatch::kMax) break;
    }
    return total;
  };
  for (int j = 0; j <= ticks; ++j) {
    const std::int64_t deadline = epoch + static_cast<std::int64_t>(j) * kTickNs;
    const std::size_t i = static_cast<std::size_t>(j);
    KernelCounts k0;
    int cpu0 = -1;
    int early_batches = 0, early_got = 0;
    if (warm_ns > 0) {  // wake early, warm the caches, spin to the deadline (the tick starts warm); not in the work per tick
      sleepUntil(deadline - warm_ns);
      const std::int64_t w0 = monoNs();
      sleep_late_ns[i] = w0 - (deadline - warm_ns);
      if (early_receive) {
        // The datagrams that are already here go to the controller now (the
        // same calls, in the same order, with the same kernel arrival stamps as
        // at the deadline), so the dry runs below run this very tick ahead.
        const std::int64_t offset = realtimeOffsetNs();
        early_count[i] = receiveAll(*early_batch, offset, w0, early_batches, early_got);
        received_early += static_cast<std::uint64_t>(early_count[i]);
      }
      // The dry run again while another fits (twice the last one's time)
      // before the deadline (the time would be spun away anyway): the last
      // one ends at most ~two (warm, so shorter) runs before the deadline, leaving the other processes little
      // time to cool the caches again. Bounded: kMaxDryRuns.
      for (int r = 0; dry_run && r < kMaxDryRuns; ++r) {
        const std::int64_t r0 = monoNs();
        // Non-temporal stores: the checkpoint's own 472 KiB take no cache
        // lines from the tick's working set (measured: p99 -12 us, max -70 us).
        streamCopy(saved, ctl, sizeof(C));
        // The receive path too (decode, MAC, windows): the newest datagram once more (a duplicate).
        if (last_size > 0 && early_count[i] == 0) (void)ctl->receive(last_datagram.data(), last_size, deadline - epoch);
        (void)ctl->tick(deadline - epoch, *dry_out);
        std::memcpy(static_cast<void*>(ctl), saved, sizeof(C));
        const std::int64_t r1 = monoNs();
        ++dry_runs;
        if (r1 + 2 * (r1 - r0) + probe_reserve >= deadline) break;  // room for one more, with a margin for its spread (and the probes' read)
      }
      warm_digest += ctl->warm();
      const std::int64_t w1 = monoNs();
      warm_spent_ns[i] = w1 - w0;
      warm_late += w1 > deadline;
      // The kernel's counts before the window, read here (~25-60 us) rather
      // than at the deadline: the spin then shows whether anything happened
      // between them and the window (a gap), and the tick starts on time.
      if (probe) {
        cpu0 = sched_getcpu();
        k0 = readKernelCounts(-1, interrupts_fd, softirqs_fd, cpu0);
        // The dry runs leave the last read's time + 10 us for it (at most 100 us).
        probe_reserve = std::min<std::int64_t>(monoNs() - w1 + 10000, 100000);
      }
      const std::int64_t s0 = monoNs();
      std::int64_t prev = s0, gap = 0;
      std::int32_t gaps = 0;
      for (std::int64_t t = monoNs(); t < deadline; t = monoNs()) {
        gap = std::max(gap, t - prev);
        gaps += t - prev >= kStallNs;
        prev = t;
      }
      spin_ns[i] = std::max<std::int64_t>(0, deadline - s0);
      spin_gap_ns[i] = gap;
      spin_stalls[i] = gaps;
    } else {
      sleepUntil(deadline);
      sleep_late_ns[i] = monoNs() - deadline;
      // No spin to hide the kernel counts' reads (25-70 us) in: not counted
      // (they would delay the tick and cool its caches).
      if (probe) cpu0 = sched_getcpu();
    }
    // The probes' "before" side next to the window: context switches, then the CPU clock.
    rusage ru0{};
    std::int64_t c0 = 0;
    if (probe) {
      (void)getrusage(RUSAGE_THREAD, &ru0);
      c0 = threadCpuNs();
    }
    const std::int64_t wake = monoNs();
    const std::int64_t offset = realtimeOffsetNs();
    int batches = 0, batch_got = 0;
    // Usually the only system call of the tick (with --early-receive usually empty).
    received += static_cast<std::uint64_t>(receiveAll(*batch, offset, wake, batches, batch_got));
    const std::int64_t received_at = monoNs();
    (void)ctl->tick(wake - epoch, out);
    const std::int64_t end = monoNs();  // the work per tick: receive + tick, nothing else
    if (probe) {  // the "after" side, innermost first
      cpu_ns[i] = threadCpuNs() - c0;
      rusage ru1{};
      (void)getrusage(RUSAGE_THREAD, &ru1);
      const int cpu1 = sched_getcpu();
      const KernelCounts k1 = k0.ok ? readKernelCounts(-1, interrupts_fd, softirqs_fd, cpu0) : KernelCounts{};
      nivcsw[i] = static_cast<std::int32_t>(ru1.ru_nivcsw - ru0.ru_nivcsw);
      nvcsw[i] = static_cast<std::int32_t>(ru1.ru_nvcsw - ru0.ru_nvcsw);
      minflt[i] = static_cast<std::int32_t>(ru1.ru_minflt - ru0.ru_minflt + ru1.ru_majflt - ru0.ru_majflt);
      migrated[i] = cpu1 != cpu0;
      cpu_irq[i] = k0.ok && k1.ok ? static_cast<std::int32_t>(k1.cpu_irq - k0.cpu_irq) : -1;
      cpu_softirq[i] = k0.ok && k1.ok ? static_cast<std::int32_t>(k1.cpu_softirq - k0.cpu_softirq) : -1;
    }
    // The feedback stream (issue 11): robot time, mode, posture digest, via the relay.
    if (ctl->feedback(wake - epoch, fb.data(), fb.size()) == fb.size() && sendTo(fd, relay, fb.data(), fb.size())) ++feedback_sent;
    tau_b_s[i] = out.tau_b_s;
    reference[i] = out.reference;
    executed[i] = controller::channelsOf<kinematics::NancyRobot>(ctl->ik().kinematics(), ctl->ik().q(), joint_of);
    if (out.ik_status != ik::Status::kOk) ++held;
    min_distance = std::min(min_distance, out.min_distance);
    if (out.task >= 0 && task < 0) task = out.task;
    if (ctl->prompCounters().fallbacks > fallbacks_before) {
      fallbacks_before = ctl->prompCounters().fallbacks;
      if (fallback_time < 0) fallback_time = j * 0.01;
    }
    const std::int64_t done = monoNs();  // + the feedback send and this tool's recording
    if (rerun && end - wake > kGoalNs && batches == 1 && monoNs() + 2000000 < deadline + kTickNs - warm_ns) {
      // The slow tick once more (see rerun above): the saved state is the one
      // at the deadline (the dry runs put it back; with --early-receive it
      // holds the datagrams received in the warm step); the batch still holds
      // this tick's datagrams (one recvmmsg). After it, the real state goes back.
      std::memcpy(post, static_cast<const void*>(ctl), sizeof(C));
      std::memcpy(static_cast<void*>(ctl), saved, sizeof(C));
      const std::int64_t rc0 = threadCpuNs(), r0 = monoNs();
      for (int g = 0; g < batch_got; ++g) (void)ctl->receive(batch->bytes[g], batch->size[g], batch->arrival_mono_ns[g] - epoch);
      (void)ctl->tick(wake - epoch, *rerun_out);
      const std::int64_t r1 = monoNs(), rc1 = threadCpuNs();
      rerun_ns[i] = r1 - r0;
      rerun_cpu_ns[i] = rc1 - rc0;
      const bool same = std::memcmp(rerun_out->q.data(), out.q.data(), sizeof(double) * static_cast<std::size_t>(out.q.size())) == 0 &&
                        std::memcmp(rerun_out->reference.data(), out.reference.data(), sizeof(double) * kChannels) == 0 &&
                        rerun_out->mode == out.mode && rerun_out->task == out.task &&
                        std::memcmp(&rerun_out->alpha, &out.alpha, sizeof(double)) == 0;
      ++(same ? rerun_identical : rerun_differs);
      std::memcpy(static_cast<void*>(ctl), post, sizeof(C));
    }
    actual_ns[i] = wake - epoch;
    late_ns[i] = wake - deadline;
    work_ns[i] = end - wake;
    receive_ns[i] = received_at - wake;
    cycle_ns[i] = done - wake;
    ctl_us[i] = out.times.total_us;
    const bool late = wake - deadline > 1000000;
    const bool overrun = done > deadline + kTickNs;
    late_starts += late;
    overruns += overrun;
    misses += late || overrun;
#ifdef PRESCIENT_HAVE_PLANT
    if (plant) {  // after the timed window: the physics does not count as the tick's work
      plant->step(out.q);
      plant_us[i] = static_cast<double>(monoNs() - done) * 1e-3;
    }
#endif
    maybeCrash(crash_at, epoch);
  }

  // ---- after the session ----
  {
    const std::string path = out_prefix + ".csv";
    std::ofstream o(path + ".tmp");
    o << "tick,actual_ns,late_ns,work_ns,controller_us";
    for (int c = 0; c < kChannels; ++c) o << ",ref_" << controller::kChannelTable[c].name;
    for (int c = 0; c < kChannels; ++c) o << ",exec_" << controller::kChannelTable[c].name;
    o << '\n';
    for (std::size_t i = 0; i < n; ++i) {
      o << i << ',' << actual_ns[i] << ',' << late_ns[i] << ',' << work_ns[i] << ',' << fmt(ctl_us[i]);
      for (int c = 0; c < kChannels; ++c) o << ',' << fmt(reference[i][c]);
      for (int c = 0; c < kChannels; ++c) o << ',' << fmt(executed[i][c]);
      o << '\n';
    }
    o.close();
    if (!o || std::rename((path + ".tmp").c_str(), path.c_str()) != 0) throw Error(path + ": cannot write");
  }
  if (probe) {
    const std::string path = out_prefix + "-ticks.csv";
    std::ofstream o(path + ".tmp");
    o << "tick,sleep_late_ns,late_ns,work_ns,receive_ns,cpu_ns,page_faults,nivcsw,nvcsw,migrated,cpu_irq,cpu_softirq,early_datagrams,warm_ns,spin_ns,spin_gap_ns,spin_stalls,"
         "rerun_ns,rerun_cpu_ns,controller_us\n";
    for (std::size_t i = 0; i < n; ++i)
      o << i << ',' << sleep_late_ns[i] << ',' << late_ns[i] << ',' << work_ns[i] << ',' << receive_ns[i] << ',' << cpu_ns[i] << ',' << minflt[i] << ',' << nivcsw[i] << ',' << nvcsw[i]
        << ',' << migrated[i] << ',' << cpu_irq[i] << ',' << cpu_softirq[i] << ',' << early_count[i] << ',' << warm_spent_ns[i] << ','
        << spin_ns[i] << ',' << spin_gap_ns[i] << ',' << spin_stalls[i] << ',' << rerun_ns[i] << ',' << rerun_cpu_ns[i] << ','
        << fmt(ctl_us[i]) << '\n';
    o.close();
    if (!o || std::rename((path + ".tmp").c_str(), path.c_str()) != 0) throw Error(path + ": cannot write");
  }
  std::vector<std::string> attribution;
  if (probe) {
    const KernelCounts run_k1 = readKernelCounts(stat_fd, -1, -1, -1);
    std::size_t late_ticks = 0, late_sleep = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (late_ns[i] <= 1000000) continue;
      ++late_ticks;
      late_sleep += sleep_late_ns[i] > late_ns[i] / 2;
    }
    attribution = attributionText(work_ns, cpu_ns, minflt, nivcsw, nvcsw, migrated, cpu_irq, cpu_softirq, spin_ns, spin_gap_ns, spin_stalls, rerun_ns,
                                  rerun_cpu_ns, rerun_identical, rerun_differs, run_k1.ok && run_k0.ok ? static_cast<std::int64_t>(run_k1.steal - run_k0.steal) : -1,
                                  kGoalNs, kStallNs, rerun);
    attribution.push_back(printf1("ticks started > 1 ms late: %zu, of them %zu because the sleep itself (clock_nanosleep, before any of this loop's "
                                  "work) woke more than half of it late",
                                  late_ticks, late_sleep));
  }
  for (const int f : {stat_fd, interrupts_fd, softirqs_fd})
    if (f >= 0) close(f);
  const auto& lc = ctl->linkCounters();
  std::vector<double> work_us(n), late_us(n), cycle_us(n), warm_us(n), receive_us(n);
  for (std::size_t i = 0; i < n; ++i) {
    receive_us[i] = static_cast<double>(receive_ns[i]) * 1e-3;
    work_us[i] = static_cast<double>(work_ns[i]) * 1e-3;
    cycle_us[i] = static_cast<double>(cycle_ns[i]) * 1e-3;
    warm_us[i] = static_cast<double>(warm_spent_ns[i]) * 1e-3;
    late_us[i] = static_cast<double>(late_ns[i]) * 1e-3;
  }
  std::vector<std::pair<std::string, std::string>> kv = {
      {"ticks", fmt(ticks)},
      {"received", fmt(static_cast<std::uint64_t>(received + received_early))},
      {"delivered", fmt(static_cast<std::uint64_t>(lc.delivered + lc.late_delivered))},
      {"dropped", fmt(static_cast<std::uint64_t>(lc.dropped()))},
      {"late", fmt(static_cast<std::uint64_t>(lc.late))},
      {"duplicate", fmt(static_cast<std::uint64_t>(lc.duplicate))},
      {"late_starts", fmt(static_cast<std::uint64_t>(late_starts))},
      {"overruns", fmt(static_cast<std::uint64_t>(overruns))},
      {"deadline_misses", fmt(static_cast<std::uint64_t>(misses))},
      {"task", fmt(task)},
      {"fallbacks", fmt(static_cast<std::uint64_t>(ctl->prompCounters().fallbacks))},
      {"fallback_time", fmt(fallback_time)},
      {"held", fmt(held)},
      {"min_distance", fmt(min_distance)},
      {"scheduling", scheduling},
      {"warm_digest", fmt(warm_digest)},
      {"warm_late", fmt(warm_late)},
      {"dry_runs", fmt(dry_runs)},
      {"received_early", fmt(received_early)},
      {"rerun_identical", fmt(rerun_identical)},
      {"rerun_differs", fmt(rerun_differs)},
      {"startup_slack_s", fmt(slack)},
      {"feedback_sent", fmt(static_cast<std::uint64_t>(feedback_sent))},
      {"tau_b_final", fmt(tau_b_s.back())},
      {"tau_b_ntp", fmt(static_cast<double>(ctl->tauBEstimator().ntpEstimateNs()) * 1e-9)},
      {"echoes_accepted", fmt(static_cast<std::uint64_t>(ctl->tauBEstimator().counters().accepted))},
      {"echoes_dropped", fmt(static_cast<std::uint64_t>(ctl->tauBEstimator().counters().dropped()))}};
  append(kv, spreadKv("work_us", work_us));
  append(kv, spreadKv("tick_us", ctl_us));
  append(kv, spreadKv("cycle_us", cycle_us));
  append(kv, spreadKv("receive_us", receive_us));
  if (warm_ns > 0) append(kv, spreadKv("warm_us", warm_us));
  append(kv, spreadKv("wake_late_us", late_us));
#ifdef PRESCIENT_HAVE_PLANT
  if (plant) {
    const PlantMetrics& m = plant->metrics();
    const std::vector<std::pair<std::string, std::string>> pk = {
        {"plant", plant_name},
        {"plant_fell", m.fell ? "1" : "0"},
        {"plant_fall_rule", m.fall_rule.empty() ? "-" : m.fall_rule},
        {"plant_fall_time", fmt(m.fall_time)},
        {"plant_max_drop_vs_command", fmt(m.max_drop_vs_command)},
        {"plant_max_tilt_vs_command_deg", fmt(m.max_tilt_vs_command_deg)},
        {"plant_fell_absolute", m.fell_absolute ? "1" : "0"},
        {"plant_max_root_drop", fmt(m.max_root_drop)},
        {"plant_max_tilt_deg", fmt(m.max_tilt_deg)},
        {"plant_slip_mm", fmt(m.slipMax())},
        {"plant_margin_min", fmt(m.marginMin())},
        {"plant_margin_p1", fmt(m.marginQuantile(0.01))},
        {"plant_ticks", fmt(m.ticks)},
        {"plant_ticks_outside", fmt(m.ticksOutside())},
        {"plant_ticks_below_1cm", fmt(m.ticksBelow(0.01))},
        {"plant_saturated_ticks", fmt(m.saturated_ticks)},
        {"plant_track_rms_deg", fmt(m.trackRms() * 180 / M_PI)},
        {"plant_wall_s", fmt(m.wall_s)}};
    append(kv, pk);
    append(kv, spreadKv("plant_step_us", plant_us));
  }
#endif
  for (std::size_t k = 0; k < attribution.size(); ++k) kv.emplace_back("attribution_" + std::to_string(k), attribution[k]);
  writeKeyValues(out_prefix + ".txt", kv);
  return 0;
}

}  // namespace prescient::hil::udp
