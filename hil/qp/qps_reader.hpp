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

/// Reads a QPS file. Throws QpsError("<file>:<line>: <what>") on anything it cannot represent.
QpsProblem readQps(const std::string& path);

/// The optimum column of 00README.QP, keyed by upper-case problem name.
std::map<std::string, double> readPublishedOptima(const std::string& readme_path);

}  // namespace prescient::qp::host
