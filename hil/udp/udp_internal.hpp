#pragma once
// Shared plumbing of the UDP roles and the session (POSIX sockets, clocks,
// the key=value result files). Host-side: throws std::runtime_error.
#include <netinet/in.h>
#include <sys/socket.h>

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/error.hpp"

namespace prescient::hil::udp::detail {

using Error = host::Error;  // the host tools' error (common/error.hpp)

/// `--key value` pairs of a role's command line (every option takes a value).
class Args {
 public:
  Args(const char* role, const std::vector<std::string>& args);
  bool has(const std::string& key) const { return values_.count(key) != 0; }
  const std::string& str(const std::string& key) const;
  double num(const std::string& key) const;
  double num(const std::string& key, double fallback) const { return has(key) ? num(key) : fallback; }
  std::int64_t i64(const std::string& key) const;
  unsigned long long u64(const std::string& key) const;

 private:
  std::string role_;
  std::map<std::string, std::string> values_;
};

/// CLOCK_MONOTONIC [ns].
std::int64_t monoNs();
/// CLOCK_REALTIME - CLOCK_MONOTONIC [ns], read back to back.
std::int64_t realtimeOffsetNs();
/// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) until `t_ns` (EINTR resumed).
void sleepUntil(std::int64_t t_ns);

/// CLOCK_THREAD_CPUTIME_ID [ns] (a system call here: ~1.4 us on the VM).
std::int64_t threadCpuNs();

/// What the kernel counted, for the robot loop's attribution of slow ticks
/// (issue 15): /proc/stat's interrupt and softirq totals (all CPUs) and the
/// steal time of all CPUs [USER_HZ ticks]; the interrupts (/proc/interrupts:
/// every row, timer, IPIs and devices) and softirqs (/proc/softirqs) of one
/// CPU. Read through file descriptors opened once (pread: no allocation).
struct KernelCounts {
  std::uint64_t intr = 0, softirq = 0, steal = 0, cpu_irq = 0, cpu_softirq = 0;
  bool ok = false;
};
/// stat_fd: /proc/stat, interrupts_fd: /proc/interrupts, softirqs_fd:
/// /proc/softirqs (any may be -1); cpu: the column of the per-CPU files.
KernelCounts readKernelCounts(int stat_fd, int interrupts_fd, int softirqs_fd, int cpu);

/// 127.0.0.1:port.
sockaddr_in loopback(int port);
/// A UDP socket bound to 127.0.0.1:0 (close-on-exec); `port` gets the ephemeral port.
int boundUdpSocket(int& port);
/// Asks the kernel for SO_TIMESTAMPNS arrival stamps (false if refused).
bool enableArrivalStamps(int fd);

/// One non-blocking recvmsg: returns bytes (>= 0), -1 when nothing is pending;
/// throws on socket errors. `arrival_mono_ns` gets the kernel's arrival stamp
/// converted to CLOCK_MONOTONIC with `rt_offset_ns`, or `fallback_ns` when
/// there is none or it is implausible (after `fallback_ns`, or > 1 s before).
long receiveOne(int fd, std::uint8_t* buf, std::size_t capacity, std::int64_t rt_offset_ns, std::int64_t fallback_ns,
                std::int64_t& arrival_mono_ns, bool& truncated);
/// Up to kMax datagrams in one non-blocking recvmmsg (one system call where
/// receiveOne needs one per datagram plus the one that finds none), each with
/// its arrival stamp as receiveOne gives it. Returns how many (0: none
/// pending); throws on socket errors.
struct ReceiveBatch {
  static constexpr int kMax = 16;
  static constexpr std::size_t kCapacity = 2048;
  std::uint8_t bytes[kMax][kCapacity];
  std::size_t size[kMax];
  std::int64_t arrival_mono_ns[kMax];
  bool truncated[kMax];
};
int receiveBatch(int fd, ReceiveBatch& b, std::int64_t rt_offset_ns, std::int64_t fallback_ns);
/// sendto 127.0.0.1:port; false on a transient failure (ENOBUFS/EAGAIN), throws on others.
bool sendTo(int fd, const sockaddr_in& to, const std::uint8_t* bytes, std::size_t size);

/// key=value lines, written to a temporary sibling and renamed (never read half-written).
void writeKeyValues(const std::string& path, const std::vector<std::pair<std::string, std::string>>& kv);
std::map<std::string, std::string> readKeyValues(const std::string& path);

std::string fmt(double v);  // round-trip exact
std::string fmt(std::uint64_t v);
std::string fmt(std::int64_t v);
std::string fmt(int v);

}  // namespace prescient::hil::udp::detail
