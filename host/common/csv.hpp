#pragma once
// The one reader of numeric CSV files on the host: the ProMP trainer's
// demonstrations (host/promp/training.cpp), the HIL tools' demonstration
// format (hil/common/demo_csv.cpp) and the Xsens recordings the datasets are
// retargeted from (hil/datasets/retarget.cpp) all go through it; each adds
// only the checks of its own schema (column names, time, joint limits, widths).
//
// Format: comma-separated; `header_rows` lines at the top, the last of which
// names the columns (one name per column); then one row per line, every row
// as wide as the first (and as the header), every field a finite number in
// C form ("1", "-2.5e-07", optionally surrounded by blanks; no hex, no nan/inf).
// A '\r' before the newline is ignored. An empty (or blank) row is an error.
//
// Every error is one CodegenError line naming the file, the line, the column
// (counted from 0, as the ProMP spec's `trajectory` lines count them), the
// column's header name when there is one, and what is wrong:
//   d1.csv:2: column 4 'l_hand_x[m]': non-finite value 'nan'
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace prescient::codegen {

struct NumericCsv {
  std::string path;                 ///< as given, named in every message
  std::vector<std::string> header;  ///< the last header row's names (empty without header rows)
  std::size_t columns = 0;
  std::vector<double> values;  ///< row-major, rows() x columns
  std::vector<int> lines;      ///< the file line (1-based) of each row

  std::size_t rows() const { return lines.size(); }
  double at(std::size_t row, std::size_t column) const { return values[row * columns + column]; }
  /// "<path>:<line>: column <c>[ '<name>']" (the name when the header has one).
  std::string where(int line, std::size_t column) const;
  /// Throws CodegenError("<where(line of row, column)>: <what>").
  [[noreturn]] void fail(std::size_t row, std::size_t column, const std::string& what) const;
};

struct CsvOptions {
  int header_rows = 0;
  std::size_t min_rows = 1;  ///< fewer data rows is an error
  /// Called with the header's names before any data row is parsed, so a schema
  /// complaint about the header (a missing channel) comes before a complaint
  /// about the rows it explains (all of them too short). The NumericCsv has
  /// path and header set. May throw (use where(header_rows, c)).
  std::function<void(const NumericCsv&)> checkHeader;
};

/// Parses `text` (the contents of `path`) as above.
NumericCsv parseNumericCsv(const std::string& text, const std::string& path, const CsvOptions& options = {});
/// Reads `path` (codegen::readFile) and parses it.
NumericCsv readNumericCsv(const std::string& path, const CsvOptions& options = {});

}  // namespace prescient::codegen
