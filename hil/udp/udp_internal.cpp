#include "udp/udp_internal.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

namespace prescient::hil::udp::detail {

Args::Args(const char* role, const std::vector<std::string>& args) : role_(role) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i].rfind("--", 0) != 0) throw Error(role_ + ": unexpected argument '" + args[i] + "'");
    if (i + 1 >= args.size()) throw Error(role_ + ": option " + args[i] + " needs a value");
    values_[args[i]] = args[i + 1];
    ++i;
  }
}

const std::string& Args::str(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end()) throw Error(role_ + ": missing option " + key);
  return it->second;
}

double Args::num(const std::string& key) const {
  const std::string& v = str(key);
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0') throw Error(role_ + ": option " + key + ": not a number: '" + v + "'");
  return x;
}

std::int64_t Args::i64(const std::string& key) const {
  const std::string& v = str(key);
  char* end = nullptr;
  errno = 0;
  const long long x = std::strtoll(v.c_str(), &end, 10);
  if (end == v.c_str() || *end != '\0' || errno) throw Error(role_ + ": option " + key + ": not an integer: '" + v + "'");
  return x;
}

unsigned long long Args::u64(const std::string& key) const {
  const std::string& v = str(key);
  char* end = nullptr;
  errno = 0;
  const unsigned long long x = std::strtoull(v.c_str(), &end, 10);
  if (end == v.c_str() || *end != '\0' || errno) throw Error(role_ + ": option " + key + ": not an integer: '" + v + "'");
  return x;
}

std::int64_t monoNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

std::int64_t realtimeOffsetNs() {
  timespec a, r, b;
  clock_gettime(CLOCK_MONOTONIC, &a);
  clock_gettime(CLOCK_REALTIME, &r);
  clock_gettime(CLOCK_MONOTONIC, &b);
  const std::int64_t ma = static_cast<std::int64_t>(a.tv_sec) * 1000000000LL + a.tv_nsec;
  const std::int64_t mb = static_cast<std::int64_t>(b.tv_sec) * 1000000000LL + b.tv_nsec;
  const std::int64_t rt = static_cast<std::int64_t>(r.tv_sec) * 1000000000LL + r.tv_nsec;
  return rt - (ma + (mb - ma) / 2);
}

std::int64_t threadCpuNs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

namespace {
// The first unsigned number after `key` at a line start in b, or 0.
const char* lineAfter(const char* b, const char* key) {
  const std::size_t n = std::strlen(key);
  for (const char* p = b; p && *p; p = std::strchr(p, '\n')) {
    if (*p == '\n') ++p;
    if (std::strncmp(p, key, n) == 0) return p + n;
  }
  return nullptr;
}
}  // namespace

namespace {
// Column `cpu` of a per-CPU table (a header line of CPU names, then "NAME: n0 n1 ... [description]"), summed over its rows.
std::uint64_t perCpuColumn(int fd, int cpu, char* b, std::size_t capacity) {
  const ssize_t n = pread(fd, b, capacity - 1, 0);
  if (n <= 0) return 0;
  b[n] = '\0';
  std::uint64_t sum = 0;
  const char* p = std::strchr(b, '\n');
  while (p && *p) {
    ++p;
    const char* colon = std::strchr(p, ':');
    const char* eol = std::strchr(p, '\n');
    if (!colon || (eol && colon > eol)) break;
    const char* q = colon + 1;
    char* e = nullptr;
    for (int c = 0; c <= cpu; ++c) {
      const unsigned long long v = std::strtoull(q, &e, 10);
      if (e == q) break;  // a row with fewer columns (ERR, MIS)
      if (c == cpu) sum += v;
      q = e;
    }
    p = eol;
  }
  return sum;
}
}  // namespace

KernelCounts readKernelCounts(int stat_fd, int interrupts_fd, int softirqs_fd, int cpu) {
  KernelCounts k;
  char b[16384];
  if (stat_fd >= 0) {
    const ssize_t n = pread(stat_fd, b, sizeof b - 1, 0);
    if (n <= 0) return k;
    b[n] = '\0';
    // "cpu  user nice system idle iowait irq softirq steal ...": the 8th number.
    if (const char* p = lineAfter(b, "cpu ")) {
      char* e = nullptr;
      for (int f = 0; f < 8; ++f) {
        const unsigned long long v = std::strtoull(p, &e, 10);
        if (e == p) break;
        if (f == 7) k.steal = v;
        p = e;
      }
    }
    if (const char* p = lineAfter(b, "intr ")) k.intr = std::strtoull(p, nullptr, 10);
    if (const char* p = lineAfter(b, "softirq ")) k.softirq = std::strtoull(p, nullptr, 10);
  }
  if (interrupts_fd >= 0 && cpu >= 0) k.cpu_irq = perCpuColumn(interrupts_fd, cpu, b, sizeof b);
  if (softirqs_fd >= 0 && cpu >= 0) k.cpu_softirq = perCpuColumn(softirqs_fd, cpu, b, sizeof b);
  k.ok = true;
  return k;
}

void sleepUntil(std::int64_t t_ns) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(t_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(t_ns % 1000000000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

sockaddr_in loopback(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

int boundUdpSocket(int& port) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw Error(std::string("socket(AF_INET, SOCK_DGRAM): ") + std::strerror(errno));
  // Room for a burst (the relay forwards up to ~2 tau_f of packets at once after a stall).
  const int rcvbuf = 1 << 20;
  (void)setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_in a = loopback(0);
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    const int e = errno;
    close(fd);
    throw Error(std::string("bind(127.0.0.1:0): ") + std::strerror(e));
  }
  socklen_t len = sizeof a;
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    const int e = errno;
    close(fd);
    throw Error(std::string("getsockname: ") + std::strerror(e));
  }
  port = ntohs(a.sin_port);
  return fd;
}

bool enableArrivalStamps(int fd) {
  const int on = 1;
  return setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) == 0;
}

long receiveOne(int fd, std::uint8_t* buf, std::size_t capacity, std::int64_t rt_offset_ns, std::int64_t fallback_ns,
                std::int64_t& arrival_mono_ns, bool& truncated) {
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) * 2];
  for (;;) {
    iovec iov{buf, capacity};
    msghdr m{};
    m.msg_iov = &iov;
    m.msg_iovlen = 1;
    m.msg_control = control;
    m.msg_controllen = sizeof control;
    const ssize_t n = recvmsg(fd, &m, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return -1;
      if (errno == EINTR) continue;
      throw Error(std::string("recvmsg: ") + std::strerror(errno));
    }
    truncated = (m.msg_flags & MSG_TRUNC) != 0;
    arrival_mono_ns = fallback_ns;
    for (cmsghdr* c = CMSG_FIRSTHDR(&m); c != nullptr; c = CMSG_NXTHDR(&m, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts;
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        const std::int64_t stamp = static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec - rt_offset_ns;
        if (stamp <= fallback_ns && stamp > fallback_ns - 1000000000LL) arrival_mono_ns = stamp;
      }
    }
    return static_cast<long>(n);
  }
}

int receiveBatch(int fd, ReceiveBatch& b, std::int64_t rt_offset_ns, std::int64_t fallback_ns) {
  constexpr int kMax = ReceiveBatch::kMax;
  alignas(cmsghdr) char control[kMax][CMSG_SPACE(sizeof(timespec)) * 2];
  iovec iov[kMax];
  mmsghdr m[kMax];
  for (int k = 0; k < kMax; ++k) {
    iov[k] = iovec{b.bytes[k], ReceiveBatch::kCapacity};
    m[k] = mmsghdr{};
    m[k].msg_hdr.msg_iov = &iov[k];
    m[k].msg_hdr.msg_iovlen = 1;
    m[k].msg_hdr.msg_control = control[k];
    m[k].msg_hdr.msg_controllen = sizeof control[k];
  }
  int n = -1;
  for (;;) {
    n = recvmmsg(fd, m, kMax, MSG_DONTWAIT, nullptr);
    if (n >= 0) break;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
    if (errno == EINTR) continue;
    throw Error(std::string("recvmmsg: ") + std::strerror(errno));
  }
  for (int k = 0; k < n; ++k) {
    b.size[k] = m[k].msg_len;
    b.truncated[k] = (m[k].msg_hdr.msg_flags & MSG_TRUNC) != 0;
    b.arrival_mono_ns[k] = fallback_ns;
    for (cmsghdr* c = CMSG_FIRSTHDR(&m[k].msg_hdr); c != nullptr; c = CMSG_NXTHDR(&m[k].msg_hdr, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts;
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        const std::int64_t stamp = static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec - rt_offset_ns;
        if (stamp <= fallback_ns && stamp > fallback_ns - 1000000000LL) b.arrival_mono_ns[k] = stamp;
      }
    }
  }
  return n;
}

bool sendTo(int fd, const sockaddr_in& to, const std::uint8_t* bytes, std::size_t size) {
  for (;;) {
    const ssize_t n = sendto(fd, bytes, size, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    if (n == static_cast<ssize_t>(size)) return true;
    if (n >= 0) throw Error("sendto: short datagram");
    if (errno == EINTR) continue;
    if (errno == ENOBUFS || errno == EAGAIN || errno == EWOULDBLOCK) return false;
    throw Error(std::string("sendto 127.0.0.1:") + std::to_string(ntohs(to.sin_port)) + ": " + std::strerror(errno));
  }
}

void writeKeyValues(const std::string& path, const std::vector<std::pair<std::string, std::string>>& kv) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream o(tmp);
    for (const auto& [k, v] : kv) o << k << '=' << v << '\n';
    if (!o) throw Error(tmp + ": cannot write");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw Error(path + ": cannot rename: " + std::strerror(errno));
}

std::map<std::string, std::string> readKeyValues(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": missing (the role did not finish)");
  std::map<std::string, std::string> kv;
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return kv;
}

std::string fmt(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string fmt(std::uint64_t v) { return std::to_string(v); }
std::string fmt(std::int64_t v) { return std::to_string(v); }
std::string fmt(int v) { return std::to_string(v); }

}  // namespace prescient::hil::udp::detail
