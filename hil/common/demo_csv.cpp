#include "common/demo_csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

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

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : line) {
    if (ch == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (ch != '\r') {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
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
  std::ifstream in(path);
  if (!in) throw CodegenError(path + ": cannot open demonstration");
  Demonstration d;
  d.name = path;
  std::string line;
  if (!std::getline(in, line)) throw CodegenError(path + ":1: empty file (no header)");
  const std::vector<std::string> header = split(line);
  const std::vector<std::string> full = expectedColumns(true);
  const bool with_joints = header.size() == full.size();
  const std::vector<std::string> expected = expectedColumns(with_joints);
  for (std::size_t c = 0; c < expected.size(); ++c) {
    if (c >= header.size())
      throw CodegenError(path + ":1: channel '" + expected[c] + "' missing (header has " + std::to_string(header.size()) + " columns)");
    if (header[c] != expected[c])
      throw CodegenError(path + ":1: column " + std::to_string(c + 1) + ": expected channel '" + expected[c] + "', found '" + header[c] + "'");
  }
  if (header.size() != expected.size())
    throw CodegenError(path + ":1: unexpected extra column '" + header[expected.size()] + "'");
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> f = split(line);
    if (f.size() != expected.size())
      throw CodegenError(path + ":" + std::to_string(lineno) + ": ragged row: " + std::to_string(f.size()) + " fields, header has " +
                         std::to_string(expected.size()));
    std::vector<double> v(f.size());
    for (std::size_t c = 0; c < f.size(); ++c) {
      const char* b = f[c].data();
      const char* e = b + f[c].size();
      const auto res = std::from_chars(b, e, v[c]);
      if (res.ec != std::errc() || res.ptr != e || !std::isfinite(v[c]))
        throw CodegenError(path + ":" + std::to_string(lineno) + ": channel '" + expected[c] + "': not a finite number: '" + f[c] + "'");
    }
    if (!d.time.empty() && !(v[0] > d.time.back()))
      throw CodegenError(path + ":" + std::to_string(lineno) + ": channel 'time[s]': time does not increase");
    d.time.push_back(v[0]);
    ChannelVector y;
    for (int c = 0; c < controller::kChannels; ++c) y[c] = v[1 + static_cast<std::size_t>(c)];
    d.reference.push_back(y);
    if (with_joints) {
      JointVector q;
      for (int j = 0; j < gen::kDofs; ++j) {
        q[j] = v[1 + controller::kChannels + static_cast<std::size_t>(j)];
        const auto& J = gen::kJointTable[j];
        if (q[j] < J.lower - 1e-9 || q[j] > J.upper + 1e-9)
          throw CodegenError(path + ":" + std::to_string(lineno) + ": channel 'q_" + J.name + "': " + codegen::formatDouble(q[j]) +
                             " rad is outside the joint limits [" + codegen::formatDouble(J.lower) + ", " + codegen::formatDouble(J.upper) + "]");
      }
      d.joints.push_back(q);
    }
  }
  if (d.time.empty()) throw CodegenError(path + ":2: no samples");
  return d;
}

}  // namespace prescient::hil
