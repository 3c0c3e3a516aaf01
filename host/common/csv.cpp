#include "common/csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>

#include "common/output.hpp"

namespace prescient::codegen {
namespace {

// The cells of one line: split at every ',' (a trailing ',' makes an empty last cell).
std::vector<std::string> splitCells(const std::string& line) {
  std::vector<std::string> out(1);
  for (char ch : line) {
    if (ch == ',')
      out.emplace_back();
    else
      out.back() += ch;
  }
  return out;
}

std::string trimBlanks(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return std::string();
  const auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

}  // namespace

std::string NumericCsv::where(int line, std::size_t column) const {
  std::string w = path + ":" + std::to_string(line) + ": column " + std::to_string(column);
  if (column < header.size()) w += " '" + header[column] + "'";
  return w;
}

void NumericCsv::fail(std::size_t row, std::size_t column, const std::string& what) const {
  throw CodegenError(where(lines.at(row), column) + ": " + what);
}

NumericCsv parseNumericCsv(const std::string& text, const std::string& path, const CsvOptions& options) {
  NumericCsv csv;
  csv.path = path;
  auto fail = [&](int line, const std::string& what) { throw CodegenError(path + ":" + std::to_string(line) + ": " + what); };
  std::size_t pos = 0;
  int line = 0;
  int first_row_line = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string raw = text.substr(pos, end - pos);
    pos = end + 1;
    ++line;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    if (line <= options.header_rows) {
      if (line == options.header_rows) {
        csv.header = splitCells(raw);
        if (options.checkHeader) options.checkHeader(csv);
      }
      continue;
    }
    if (raw.find_first_not_of(" \t") == std::string::npos) fail(line, "empty row");
    const std::vector<std::string> cells = splitCells(raw);
    if (csv.lines.empty()) {
      csv.columns = options.header_rows > 0 ? csv.header.size() : cells.size();
      first_row_line = line;
    }
    if (cells.size() != csv.columns)
      fail(line, "ragged row: " + std::to_string(cells.size()) + " columns, " +
                     (options.header_rows > 0 ? "the header (line " + std::to_string(options.header_rows) + ") has "
                                             : "row 1 (line " + std::to_string(first_row_line) + ") has ") +
                     std::to_string(csv.columns));
    csv.lines.push_back(line);
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string tok = trimBlanks(cells[c]);
      // A leading '+' is C's (strtod's) and numpy's "%+e"; from_chars does not take it.
      const char* b = tok.data() + (tok.size() > 1 && tok[0] == '+' && tok[1] != '-' && tok[1] != '+' ? 1 : 0);
      const char* e = tok.data() + tok.size();
      double v = 0.0;
      const auto res = std::from_chars(b, e, v);
      if (res.ec == std::errc::result_out_of_range && res.ptr == e) csv.fail(csv.rows() - 1, c, "out of the range of a double: '" + tok + "'");
      if (tok.empty() || res.ec != std::errc() || res.ptr != e) csv.fail(csv.rows() - 1, c, "not a number: '" + tok + "'");
      if (!std::isfinite(v)) csv.fail(csv.rows() - 1, c, "non-finite value '" + tok + "'");
      csv.values.push_back(v);
    }
  }
  if (line < options.header_rows)
    fail(std::max(line, 1), line == 0 ? std::string("empty file (no header)")
                                      : "the file ends within its " + std::to_string(options.header_rows) + " header rows");
  if (csv.rows() < options.min_rows)
    fail(std::max(line, 1), std::to_string(csv.rows()) + " data rows, at least " + std::to_string(options.min_rows) + " needed");
  return csv;
}

NumericCsv readNumericCsv(const std::string& path, const CsvOptions& options) {
  return parseNumericCsv(readFile(path), path, options);
}

}  // namespace prescient::codegen
