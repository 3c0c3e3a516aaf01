#pragma once
// Host side: a reader for QPS files (the MPS format extended with QUADOBJ/QMATRIX, as in the
// Maros-Meszaros test set) into dense matrices, and the README table of published optima.
// Errors throw QpsError naming the file and line.
#include <Eigen/Core>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace prescient::qp::host {

struct QpsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The problem is valid but larger than the limits (the matrices are dense).
struct QpsTooLarge : QpsError {
  using QpsError::QpsError;
};

/// Size limits of the dense representation (F11: a 1 MB file with 60,000
/// columns asked for a 28.8 GB Q). The sparse entries read first are
/// proportional to the file's size; the dense matrices are allocated only
/// once these hold. Defaults: at most 5,000 columns, 20,000 rows, and
/// 8 (n^2 + rows n) bytes <= 256 MiB for Q, Aeq and A together.
struct QpsLimits {
  int max_columns = 5000;
  int max_rows = 20000;
  double max_dense_bytes = 256.0 * 1024 * 1024;
};

/// min c0 + c^T x + 1/2 x^T Q x  s.t.  Aeq x = beq, lA <= A x <= uA, lb <= x <= ub (dense).
/// Infinite sides are +-infinity.
struct QpsProblem {
  std::string name;
  std::vector<std::string> columns;
  Eigen::MatrixXd Q;
  Eigen::VectorXd c;
  double c0 = 0.0;  // objective constant: minus the RHS entry on the objective row
  Eigen::MatrixXd Aeq;
  Eigen::VectorXd beq;
  Eigen::MatrixXd A;
  Eigen::VectorXd lA, uA;
  Eigen::VectorXd lb, ub;
  int n() const { return static_cast<int>(c.size()); }
  /// Number of constraint rows in the file (equalities + ranged/one-sided rows).
  int rows() const { return static_cast<int>(Aeq.rows() + A.rows()); }
};

/// Reads a QPS file. Throws QpsError("<file>:<line>: <what>") on anything it cannot represent,
/// QpsTooLarge when it exceeds `limits`.
QpsProblem readQps(const std::string& path, const QpsLimits& limits = {});

/// The optimum column of 00README.QP, keyed by upper-case problem name.
std::map<std::string, double> readPublishedOptima(const std::string& readme_path);

}  // namespace prescient::qp::host
