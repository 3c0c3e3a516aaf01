#include "common/demo_csv.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "common/csv.hpp"
#include "common/output.hpp"

namespace prescient::hil {
namespace {

namespace gen = generated::icub_nancy01;
using codegen::CodegenError;

std::vector<std::string> expectedColumns(bool with_joints) {
  std::vector<std::string> cols = {"time[s]"};
  for (const auto& c : controller::kChannelTable) cols.push_back(std::string(c.name) + "[" + c.unit + "]");
  if (with_joints)
    for (int j = 0; j < gen::kDofs; ++j) cols.push_back(std::string("q_") + gen::kJointTable[j].name + "[rad]");
  return cols;
}

}  // namespace

std::string demoHeader(bool with_joints) {
  std::string h;
  for (const auto& c : expectedColumns(with_joints)) h += (h.empty() ? "" : ",") + c;
  return h;
}

std::string formatDemo(const Demonstration& d, const std::string& name) {
  const bool with_joints = !d.joints.empty();
  const std::vector<std::string> columns = expectedColumns(with_joints);
  std::string out = demoHeader(with_joints) + "\n";
  for (std::size_t i = 0; i < d.time.size(); ++i) {
    // The element: the line it would be written on and the channel (F10).
    auto num = [&](double v, std::size_t col) {
      return std::isfinite(v) ? codegen::formatDouble(v)
                              : codegen::formatDouble(v, name + ":" + std::to_string(i + 2) + ": channel '" + columns[col] + "'");
    };
    out += num(d.time[i], 0);
    for (int c = 0; c < controller::kChannels; ++c) out += "," + num(d.reference[i][c], std::size_t(1 + c));
    if (with_joints)
      for (int j = 0; j < gen::kDofs; ++j) out += "," + num(d.joints[i][j], std::size_t(1 + controller::kChannels + j));
    out += "\n";
  }
  return out;
}

Demonstration readDemo(const std::string& path) {
  const std::vector<std::string> full = expectedColumns(true);
  std::vector<std::string> expected;
  codegen::CsvOptions options;
  options.header_rows = 1;
  options.min_rows = 1;
  // The header first: with every joint column or with the references only.
  options.checkHeader = [&](const codegen::NumericCsv& csv) {
    const std::vector<std::string>& header = csv.header;
    expected = expectedColumns(header.size() == full.size());
    for (std::size_t c = 0; c < expected.size(); ++c) {
      if (c >= header.size())
        throw CodegenError(path + ":1: channel '" + expected[c] + "' missing (header has " + std::to_string(header.size()) + " columns)");
      if (header[c] != expected[c])
        throw CodegenError(path + ":1: column " + std::to_string(c) + ": expected channel '" + expected[c] + "', found '" + header[c] + "'");
    }
    if (header.size() != expected.size())
      throw CodegenError(path + ":1: column " + std::to_string(expected.size()) + ": unexpected extra column '" + header[expected.size()] + "'");
  };
  const codegen::NumericCsv csv = codegen::readNumericCsv(path, options);
  const bool with_joints = csv.columns == full.size();
  Demonstration d;
  d.name = path;
  for (std::size_t r = 0; r < csv.rows(); ++r) {
    const double t = csv.at(r, 0);
    if (!d.time.empty() && !(t > d.time.back())) csv.fail(r, 0, "time does not increase (" + codegen::formatDouble(t) + " s after " + codegen::formatDouble(d.time.back()) + " s)");
    d.time.push_back(t);
    ChannelVector y;
    for (int c = 0; c < controller::kChannels; ++c) y[c] = csv.at(r, 1 + static_cast<std::size_t>(c));
    d.reference.push_back(y);
    if (with_joints) {
      JointVector q;
      for (int j = 0; j < gen::kDofs; ++j) {
        const std::size_t col = 1 + controller::kChannels + static_cast<std::size_t>(j);
        q[j] = csv.at(r, col);
        const auto& J = gen::kJointTable[j];
        if (q[j] < J.lower - 1e-9 || q[j] > J.upper + 1e-9)
          csv.fail(r, col, codegen::formatDouble(q[j]) + " rad is outside the joint limits [" + codegen::formatDouble(J.lower) + ", " +
                               codegen::formatDouble(J.upper) + "]");
      }
      d.joints.push_back(q);
    }
  }
  return d;
}

}  // namespace prescient::hil
