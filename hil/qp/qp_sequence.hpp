#pragma once
// The QP-sequence file (docs/QP_SEQUENCE.md): a run of QPs of one shape
//   min 1/2 x^T H x + g^T x  s.t.  Aeq x = beq,  lb <= x <= ub,  lA <= A x <= uA,
// recorded from the IK tick by tick (bench/bench_qp --dump) and replayed warm by
// `prescient-qp --sequence FILE`, so any solver can be run on exactly the IK's QPs.
// Host only (throws QpsError on a malformed file).
#include <Eigen/Core>

#include <cstdint>
#include <cstdio>
#include <string>

namespace prescient::qp::host {

struct SequenceHeader {
  std::uint32_t version = 1;
  std::uint32_t n = 0, neq = 0, nineq = 0;
  std::uint64_t count = 0;             // number of QP records
  std::uint32_t max_iterations = 0;    // the recorder's Settings::max_iterations (0: default)
};

/// One record: the QP and where it came from (warm starts are reset when `motion` changes).
struct SequenceQp {
  std::uint32_t motion = 0, tick = 0;
  Eigen::MatrixXd H;  // n x n, symmetric (the file stores its lower triangle)
  Eigen::VectorXd g;
  Eigen::MatrixXd Aeq;
  Eigen::VectorXd beq, lb, ub;
  Eigen::MatrixXd A;
  Eigen::VectorXd lA, uA;
};

/// Bytes of the file header and of one record.
std::uint64_t sequenceHeaderBytes();
std::uint64_t sequenceRecordBytes(const SequenceHeader& h);

/// Writes a sequence: the constructor writes the header with count 0, add() appends
/// records, close() patches the count. Throws QpsError on an I/O error or a record of the wrong shape.
class SequenceWriter {
 public:
  SequenceWriter(const std::string& path, int n, int neq, int nineq, int max_iterations);
  ~SequenceWriter();
  SequenceWriter(const SequenceWriter&) = delete;
  SequenceWriter& operator=(const SequenceWriter&) = delete;
  template <class Problem>
  void add(std::uint32_t motion, std::uint32_t tick, const Problem& p) {
    begin(motion, tick);
    writeLower(p.H);
    writeVector(p.g);
    writeRows(p.Aeq);
    writeVector(p.beq);
    writeVector(p.lb);
    writeVector(p.ub);
    writeRows(p.A);
    writeVector(p.lA);
    writeVector(p.uA);
  }
  std::uint64_t count() const { return header_.count; }
  /// Patches the record count into the header and closes the file (the destructor only closes).
  void close();

 private:
  void writeHeader();
  void begin(std::uint32_t motion, std::uint32_t tick);
  template <class M>
  void writeLower(const M& h) {
    check(h.rows() == header_.n && h.cols() == header_.n);
    for (int j = 0; j < h.cols(); ++j)
      for (int i = j; i < h.rows(); ++i) put(h(i, j));
  }
  template <class M>
  void writeRows(const M& a) {
    check(a.cols() == header_.n);
    for (int i = 0; i < a.rows(); ++i)
      for (int j = 0; j < a.cols(); ++j) put(a(i, j));
  }
  template <class V>
  void writeVector(const V& v) {
    for (int i = 0; i < v.size(); ++i) put(v(i));
  }
  void put(double x);
  void check(bool ok);
  std::string path_;
  std::FILE* f_ = nullptr;
  SequenceHeader header_;
};

/// Reads a sequence record by record (the file is not loaded at once).
class SequenceReader {
 public:
  explicit SequenceReader(const std::string& path);
  ~SequenceReader();
  SequenceReader(const SequenceReader&) = delete;
  SequenceReader& operator=(const SequenceReader&) = delete;
  const SequenceHeader& header() const { return header_; }
  /// Reads the next record into q (sized on first use); false at the end.
  bool next(SequenceQp& q);

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  SequenceHeader header_;
  std::uint64_t read_ = 0;
};

}  // namespace prescient::qp::host
