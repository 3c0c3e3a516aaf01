#include "qp_sequence.hpp"

#include <cstring>

#include "qps_reader.hpp"

namespace prescient::qp::host {
namespace {

constexpr char kMagic[8] = {'P', 'Q', 'P', 'S', 'E', 'Q', '\0', '\0'};
constexpr std::uint32_t kVersion = 1;
// Size limits of a reader (a corrupt header must not ask for gigabytes per record).
constexpr std::uint32_t kMaxN = 2000, kMaxRows = 20000;

void putU32(unsigned char* b, std::uint32_t x) {
  for (int i = 0; i < 4; ++i) b[i] = static_cast<unsigned char>(x >> (8 * i));
}
void putU64(unsigned char* b, std::uint64_t x) {
  for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(x >> (8 * i));
}
std::uint32_t getU32(const unsigned char* b) {
  std::uint32_t x = 0;
  for (int i = 0; i < 4; ++i) x |= static_cast<std::uint32_t>(b[i]) << (8 * i);
  return x;
}
std::uint64_t getU64(const unsigned char* b) {
  std::uint64_t x = 0;
  for (int i = 0; i < 8; ++i) x |= static_cast<std::uint64_t>(b[i]) << (8 * i);
  return x;
}
double getF64(const unsigned char* b) {
  const std::uint64_t u = getU64(b);
  double x;
  std::memcpy(&x, &u, 8);
  return x;
}

constexpr std::uint64_t kHeaderBytes = 8 + 4 * 4 + 8 + 4 + 4;  // magic, version, n, neq, nineq, count, max_iterations, reserved

}  // namespace

std::uint64_t sequenceHeaderBytes() { return kHeaderBytes; }

std::uint64_t sequenceRecordBytes(const SequenceHeader& h) {
  const std::uint64_t n = h.n, neq = h.neq, m = h.nineq;
  const std::uint64_t doubles = n * (n + 1) / 2 + n + neq * n + neq + 2 * n + m * n + 2 * m;
  return 8 + 8 * doubles;
}

SequenceWriter::SequenceWriter(const std::string& path, int n, int neq, int nineq, int max_iterations) : path_(path) {
  if (n <= 0 || neq < 0 || nineq < 0 || max_iterations < 0) throw QpsError(path + ": bad sequence sizes");
  header_.n = static_cast<std::uint32_t>(n);
  header_.neq = static_cast<std::uint32_t>(neq);
  header_.nineq = static_cast<std::uint32_t>(nineq);
  header_.max_iterations = static_cast<std::uint32_t>(max_iterations);
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) throw QpsError(path + ": cannot open for writing");
  writeHeader();  // count 0 for now; close() patches it
}

SequenceWriter::~SequenceWriter() {
  if (f_) std::fclose(f_);
}

void SequenceWriter::check(bool ok) {
  if (!ok) throw QpsError(path_ + ": record of the wrong shape");
}

void SequenceWriter::put(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, 8);
  unsigned char b[8];
  putU64(b, u);
  if (std::fwrite(b, 1, 8, f_) != 8) throw QpsError(path_ + ": write error");
}

void SequenceWriter::begin(std::uint32_t motion, std::uint32_t tick) {
  unsigned char b[8];
  putU32(b, motion);
  putU32(b + 4, tick);
  if (std::fwrite(b, 1, 8, f_) != 8) throw QpsError(path_ + ": write error");
  ++header_.count;
}

void SequenceWriter::close() {
  if (!f_) return;
  writeHeader();
  const int rc = std::fclose(f_);
  f_ = nullptr;
  if (rc != 0) throw QpsError(path_ + ": write error");
}

// (Re)writes the header at the start of the file and returns to its end.
void SequenceWriter::writeHeader() {
  unsigned char b[kHeaderBytes] = {};
  std::memcpy(b, kMagic, 8);
  putU32(b + 8, kVersion);
  putU32(b + 12, header_.n);
  putU32(b + 16, header_.neq);
  putU32(b + 20, header_.nineq);
  putU64(b + 24, header_.count);
  putU32(b + 32, header_.max_iterations);
  putU32(b + 36, 0);
  if (std::fseek(f_, 0, SEEK_SET) != 0 || std::fwrite(b, 1, kHeaderBytes, f_) != kHeaderBytes || std::fseek(f_, 0, SEEK_END) != 0 ||
      std::fflush(f_) != 0)
    throw QpsError(path_ + ": write error");
}

SequenceReader::SequenceReader(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "rb");
  if (!f_) throw QpsError(path + ": cannot open");
  unsigned char b[kHeaderBytes];
  if (std::fread(b, 1, kHeaderBytes, f_) != kHeaderBytes) throw QpsError(path + ": shorter than the sequence header");
  if (std::memcmp(b, kMagic, 8) != 0) throw QpsError(path + ": not a QP sequence (bad magic)");
  header_.version = getU32(b + 8);
  if (header_.version != kVersion) throw QpsError(path + ": unsupported sequence version " + std::to_string(header_.version));
  header_.n = getU32(b + 12);
  header_.neq = getU32(b + 16);
  header_.nineq = getU32(b + 20);
  header_.count = getU64(b + 24);
  header_.max_iterations = getU32(b + 32);
  if (header_.n == 0 || header_.n > kMaxN || header_.neq > kMaxRows || header_.nineq > kMaxRows)
    throw QpsError(path + ": sequence sizes beyond the limits (n 1.." + std::to_string(kMaxN) + ", rows <= " + std::to_string(kMaxRows) + ")");
  if (std::fseek(f_, 0, SEEK_END) != 0) throw QpsError(path + ": cannot seek");
  const long size = std::ftell(f_);
  const std::uint64_t rec = sequenceRecordBytes(header_);
  if (size < 0 || static_cast<std::uint64_t>(size) != kHeaderBytes + header_.count * rec)
    throw QpsError(path + ": size " + std::to_string(size) + " does not match " + std::to_string(header_.count) + " records of " +
                   std::to_string(rec) + " bytes");
  if (std::fseek(f_, static_cast<long>(kHeaderBytes), SEEK_SET) != 0) throw QpsError(path + ": cannot seek");
}

SequenceReader::~SequenceReader() {
  if (f_) std::fclose(f_);
}

bool SequenceReader::next(SequenceQp& q) {
  if (read_ >= header_.count) return false;
  const int n = static_cast<int>(header_.n), neq = static_cast<int>(header_.neq), m = static_cast<int>(header_.nineq);
  std::string buf(sequenceRecordBytes(header_), '\0');
  if (std::fread(buf.data(), 1, buf.size(), f_) != buf.size()) throw QpsError(path_ + ": truncated record");
  const auto* b = reinterpret_cast<const unsigned char*>(buf.data());
  q.motion = getU32(b);
  q.tick = getU32(b + 4);
  b += 8;
  auto f64 = [&]() {
    const double x = getF64(b);
    b += 8;
    return x;
  };
  q.H.resize(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = j; i < n; ++i) q.H(i, j) = q.H(j, i) = f64();
  q.g.resize(n);
  for (int i = 0; i < n; ++i) q.g(i) = f64();
  q.Aeq.resize(neq, n);
  for (int i = 0; i < neq; ++i)
    for (int j = 0; j < n; ++j) q.Aeq(i, j) = f64();
  q.beq.resize(neq);
  for (int i = 0; i < neq; ++i) q.beq(i) = f64();
  q.lb.resize(n);
  for (int i = 0; i < n; ++i) q.lb(i) = f64();
  q.ub.resize(n);
  for (int i = 0; i < n; ++i) q.ub(i) = f64();
  q.A.resize(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) q.A(i, j) = f64();
  q.lA.resize(m);
  for (int i = 0; i < m; ++i) q.lA(i) = f64();
  q.uA.resize(m);
  for (int i = 0; i < m; ++i) q.uA(i) = f64();
  ++read_;
  return true;
}

}  // namespace prescient::qp::host
