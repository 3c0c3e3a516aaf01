#include "qps_reader.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <unordered_map>

namespace prescient::qp::host {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Row {
  char type;  // 'E', 'L', 'G'
  double rhs = 0.0;
  double range = 0.0;
  bool has_range = false;
  std::vector<std::pair<int, double>> entries;  // (column, value)
};

std::vector<std::string> tokens(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  std::string t;
  while (in >> t) out.push_back(t);
  return out;
}

std::string upper(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

}  // namespace

QpsProblem readQps(const std::string& path, const QpsLimits& limits) {
  std::ifstream in(path);
  if (!in) throw QpsError(path + ": cannot open");
  int line_no = 0;
  auto fail = [&](const std::string& what) -> QpsError {
    return QpsError(path + ":" + std::to_string(line_no) + ": " + what);
  };
  auto number = [&](const std::string& s) {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
      throw fail("bad number '" + s + "'");
    }
    return v;
  };

  QpsProblem p;
  std::string objective_row;
  std::unordered_map<std::string, int> row_index;    // constraint rows
  std::unordered_map<std::string, int> free_rows;    // N rows other than the objective
  std::vector<Row> rows;
  std::unordered_map<std::string, int> col_index;
  std::vector<double> cost;
  std::vector<std::vector<std::pair<int, double>>> columns_entries;
  struct QEntry {
    int i, j;
    double v;
  };
  std::vector<QEntry> q_entries;
  bool q_full = false;  // QMATRIX lists both triangles; QUADOBJ/QSECTION only one
  std::vector<double> lb, ub;
  std::vector<bool> lb_set;
  std::string section;
  bool ended = false;
  int first_column_over = 0;  // line of the first column beyond limits.max_columns
  int first_row_over = 0;

  auto column = [&](const std::string& name) -> int {
    const auto it = col_index.find(name);
    if (it == col_index.end()) throw fail("unknown column '" + name + "'");
    return it->second;
  };
  auto addRowValue = [&](const std::string& row, int col, double v) {
    if (row == objective_row) {
      cost[static_cast<std::size_t>(col)] += v;
      return;
    }
    if (free_rows.count(row)) return;
    const auto it = row_index.find(row);
    if (it == row_index.end()) throw fail("unknown row '" + row + "'");
    rows[static_cast<std::size_t>(it->second)].entries.emplace_back(col, v);
  };

  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '*') continue;
    const std::vector<std::string> t = tokens(line);
    if (t.empty()) continue;
    if (!std::isspace(static_cast<unsigned char>(line[0]))) {  // a section header
      section = upper(t[0]);
      if (section == "NAME") {
        p.name = t.size() > 1 ? t[1] : "";
      } else if (section == "ENDATA") {
        ended = true;
        break;
      } else if (section == "QMATRIX") {
        q_full = true;
      } else if (section != "ROWS" && section != "COLUMNS" && section != "RHS" && section != "RANGES" &&
                 section != "BOUNDS" && section != "QUADOBJ" && section != "QSECTION") {
        throw fail("unknown section '" + t[0] + "'");
      }
      if (section == "BOUNDS" || section == "QUADOBJ" || section == "QMATRIX" || section == "QSECTION" ||
          section == "RHS") {
        lb.resize(cost.size(), 0.0);
        ub.resize(cost.size(), kInf);
        lb_set.resize(cost.size(), false);
      }
      continue;
    }
    if (section == "ROWS") {
      if (t.size() != 2) throw fail("ROWS entry needs a type and a name");
      const std::string type = upper(t[0]);
      if (type == "N") {
        if (objective_row.empty()) objective_row = t[1];
        else free_rows.emplace(t[1], 0);
      } else if (type == "E" || type == "L" || type == "G") {
        if (row_index.count(t[1]) || t[1] == objective_row) throw fail("duplicate row '" + t[1] + "'");
        row_index.emplace(t[1], static_cast<int>(rows.size()));
        if (static_cast<long>(rows.size()) == limits.max_rows && first_row_over == 0) first_row_over = line_no;
        Row r;
        r.type = type[0];
        rows.push_back(r);
      } else {
        throw fail("unknown row type '" + t[0] + "'");
      }
    } else if (section == "COLUMNS") {
      if (t.size() >= 2 && upper(t[1]) == "'MARKER'") throw fail("integer markers are not supported");
      if (t.size() != 3 && t.size() != 5) throw fail("COLUMNS entry needs 3 or 5 fields");
      auto it = col_index.find(t[0]);
      int col = 0;
      if (it == col_index.end()) {
        col = static_cast<int>(cost.size());
        if (col == limits.max_columns && first_column_over == 0) first_column_over = line_no;
        col_index.emplace(t[0], col);
        p.columns.push_back(t[0]);
        cost.push_back(0.0);
      } else {
        col = it->second;
      }
      for (std::size_t k = 1; k + 1 < t.size(); k += 2) addRowValue(t[k], col, number(t[k + 1]));
    } else if (section == "RHS" || section == "RANGES") {
      // Optional set name: an odd field count means it is present.
      const std::size_t first = (t.size() % 2 == 1) ? 1 : 0;
      if (t.size() - first != 2 && t.size() - first != 4) throw fail(section + " entry needs 2 or 4 value fields");
      for (std::size_t k = first; k + 1 < t.size(); k += 2) {
        const double v = number(t[k + 1]);
        if (section == "RHS" && t[k] == objective_row) {
          p.c0 = -v;  // the RHS of the objective row is minus the objective constant
          continue;
        }
        if (free_rows.count(t[k])) continue;
        const auto r = row_index.find(t[k]);
        if (r == row_index.end()) throw fail("unknown row '" + t[k] + "'");
        Row& row = rows[static_cast<std::size_t>(r->second)];
        if (section == "RHS") {
          row.rhs = v;
        } else {
          row.range = v;
          row.has_range = true;
        }
      }
    } else if (section == "BOUNDS") {
      const std::string type = upper(t[0]);
      const bool no_value = type == "FR" || type == "MI" || type == "PL";
      const std::size_t want = no_value ? 3 : 4;
      std::string col_name;
      std::string value;
      if (t.size() == want) {
        col_name = t[2];
        if (!no_value) value = t[3];
      } else if (t.size() == want - 1) {
        col_name = t[1];
        if (!no_value) value = t[2];
      } else {
        throw fail("bad BOUNDS entry");
      }
      const auto j = static_cast<std::size_t>(column(col_name));
      if (type == "UP") {
        ub[j] = number(value);
        // Common MPS convention: a negative upper bound on a variable whose lower bound was
        // not given makes the lower bound -infinity.
        if (ub[j] < 0.0 && !lb_set[j] && lb[j] == 0.0) lb[j] = -kInf;
      } else if (type == "LO") {
        lb[j] = number(value);
        lb_set[j] = true;
      } else if (type == "FX") {
        lb[j] = ub[j] = number(value);
        lb_set[j] = true;
      } else if (type == "FR") {
        lb[j] = -kInf;
        ub[j] = kInf;
        lb_set[j] = true;
      } else if (type == "MI") {
        lb[j] = -kInf;
        lb_set[j] = true;
      } else if (type == "PL") {
        ub[j] = kInf;
      } else {
        throw fail("bound type '" + t[0] + "' is not supported (integer or semi-continuous)");
      }
    } else if (section == "QUADOBJ" || section == "QMATRIX" || section == "QSECTION") {
      if (t.size() != 3) throw fail("quadratic entry needs 3 fields");
      q_entries.push_back({column(t[0]), column(t[1]), number(t[2])});
    } else {
      throw fail("data before any section");
    }
  }
  if (!ended) throw QpsError(path + ":" + std::to_string(line_no) + ": missing ENDATA");
  if (objective_row.empty()) throw QpsError(path + ": no objective (N) row");
  const int n = static_cast<int>(cost.size());
  if (n == 0) throw QpsError(path + ": no columns");
  lb.resize(static_cast<std::size_t>(n), 0.0);
  ub.resize(static_cast<std::size_t>(n), kInf);
  // Limits before any dense allocation.
  {
    const double nn = n, nr = static_cast<double>(rows.size());
    const double bytes = 8.0 * (nn * nn + nr * nn);
    auto gb = [](double b) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.3g GB", b / 1e9);
      return std::string(buf);
    };
    if (n > limits.max_columns)
      throw QpsTooLarge(path + ":" + std::to_string(first_column_over) + ": " + std::to_string(n) + " columns, more than the limit of " +
                        std::to_string(limits.max_columns) + " (the dense Q alone would need " + gb(8.0 * nn * nn) + ")");
    if (static_cast<long>(rows.size()) > limits.max_rows)
      throw QpsTooLarge(path + ":" + std::to_string(first_row_over) + ": " + std::to_string(rows.size()) + " constraint rows, more than the limit of " +
                        std::to_string(limits.max_rows));
    if (bytes > limits.max_dense_bytes)
      throw QpsTooLarge(path + ": " + std::to_string(n) + " columns x " + std::to_string(rows.size()) + " rows: the dense Q and A would need " +
                        gb(bytes) + ", more than the limit of " + gb(limits.max_dense_bytes));
  }

  p.c = Eigen::Map<const Eigen::VectorXd>(cost.data(), n);
  p.lb = Eigen::Map<const Eigen::VectorXd>(lb.data(), n);
  p.ub = Eigen::Map<const Eigen::VectorXd>(ub.data(), n);
  for (int j = 0; j < n; ++j) {
    if (p.lb(j) > p.ub(j)) throw QpsError(path + ": column '" + p.columns[static_cast<std::size_t>(j)] + "' has lower bound above upper bound");
  }
  p.Q = Eigen::MatrixXd::Zero(n, n);
  for (const QEntry& e : q_entries) {
    if (q_full) {
      p.Q(e.i, e.j) += e.v;
    } else {
      p.Q(e.i, e.j) += e.v;
      if (e.i != e.j) p.Q(e.j, e.i) += e.v;
    }
  }
  if (q_full) p.Q = 0.5 * (p.Q + p.Q.transpose()).eval();

  int neq = 0;
  int nineq = 0;
  for (const Row& r : rows) ((r.type == 'E' && !r.has_range) ? neq : nineq)++;
  p.Aeq = Eigen::MatrixXd::Zero(neq, n);
  p.beq.resize(neq);
  p.A = Eigen::MatrixXd::Zero(nineq, n);
  p.lA.resize(nineq);
  p.uA.resize(nineq);
  int ie = 0;
  int ii = 0;
  for (const Row& r : rows) {
    if (r.type == 'E' && !r.has_range) {
      for (const auto& [col, v] : r.entries) p.Aeq(ie, col) += v;
      p.beq(ie++) = r.rhs;
      continue;
    }
    for (const auto& [col, v] : r.entries) p.A(ii, col) += v;
    double lo = -kInf;
    double hi = kInf;
    const double R = std::fabs(r.range);
    if (r.type == 'E') {  // ranged equality: the sign of R says which side
      lo = r.range >= 0.0 ? r.rhs : r.rhs - R;
      hi = r.range >= 0.0 ? r.rhs + R : r.rhs;
    } else if (r.type == 'L') {
      hi = r.rhs;
      if (r.has_range) lo = r.rhs - R;
    } else {
      lo = r.rhs;
      if (r.has_range) hi = r.rhs + R;
    }
    p.lA(ii) = lo;
    p.uA(ii) = hi;
    ++ii;
  }
  return p;
}

std::map<std::string, double> readPublishedOptima(const std::string& readme_path) {
  std::ifstream in(readme_path);
  if (!in) throw QpsError(readme_path + ": cannot open");
  std::map<std::string, double> out;
  std::string line;
  while (std::getline(in, line)) {
    const std::vector<std::string> t = tokens(line);
    // NAME M N NZ QN QNZ OPT
    if (t.size() != 7) continue;
    bool counts = true;
    for (std::size_t k = 1; k <= 5; ++k) {
      for (char ch : t[k]) counts = counts && std::isdigit(static_cast<unsigned char>(ch));
    }
    if (!counts) continue;
    char* end = nullptr;
    const double opt = std::strtod(t[6].c_str(), &end);
    if (end == t[6].c_str() || *end != '\0') continue;
    std::string key;
    for (char ch : t[0]) {
      if (ch != '_' && ch != '-') key += static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    }
    out[key] = opt;
  }
  return out;
}

}  // namespace prescient::qp::host
