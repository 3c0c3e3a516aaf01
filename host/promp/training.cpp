#include "promp/training.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "common/csv.hpp"
#include "common/output.hpp"
#include "common/sha256.hpp"
#include "prescient/promp/basis.hpp"

namespace prescient::promp::training {
namespace {

using codegen::CodegenError;
using codegen::CsvOptions;
using codegen::NumericCsv;

[[noreturn]] void fail(const std::string& file, int line, const std::string& what) {
  throw CodegenError(file + ":" + std::to_string(line) + ": " + what);
}

std::vector<std::string> splitWords(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

double parseNumber(const std::string& tok, const std::string& file, int line, const std::string& what) {
  const char* b = tok.c_str();
  char* e = nullptr;
  const double v = std::strtod(b, &e);
  if (e == b || *e != '\0' || !std::isfinite(v)) fail(file, line, what + ": not a finite number: '" + tok + "'");
  return v;
}

int parseInt(const std::string& tok, const std::string& file, int line, const std::string& what) {
  const double v = parseNumber(tok, file, line, what);
  if (v != std::floor(v) || v < 0 || v > 1e7) fail(file, line, what + ": not a count: '" + tok + "'");
  return int(v);
}

// A count in [lo, hi] (F13: every numeric field is range-checked; README.md, "Ranges").
int parseIntIn(const std::string& tok, const std::string& file, int line, const std::string& what, int lo, int hi) {
  const int v = parseInt(tok, file, line, what);
  if (v < lo || v > hi) fail(file, line, what + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + tok);
  return v;
}

// A number in [lo, hi], or in (lo, hi] when lo_open.
double parseNumberIn(const std::string& tok, const std::string& file, int line, const std::string& what, double lo, double hi,
                     bool lo_open) {
  const double v = parseNumber(tok, file, line, what);
  if (v > hi || (lo_open ? !(v > lo) : !(v >= lo))) {
    std::ostringstream r;
    r << what << " must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "], got " << tok;
    fail(file, line, r.str());
  }
  return v;
}

constexpr int kMaxTasks = 1000, kMaxTrajectories = 1000, kMaxDemos = 1000;

bool isIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

}  // namespace

Spec parseSpec(const std::string& path) { return parseSpecText(codegen::readFile(path), path); }

Spec parseSpecText(const std::string& text, const std::string& path) {
  Spec spec;
  spec.path = path;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  std::vector<std::pair<std::vector<std::string>, int>> hands;
  while (std::getline(in, raw)) {
    ++line;
    const auto hash = raw.find('#');
    if (hash != std::string::npos) raw.erase(hash);
    const auto w = splitWords(raw);
    if (w.empty()) continue;
    const std::string& key = w[0];
    auto need = [&](std::size_t n) {
      if (w.size() != n + 1) fail(path, line, "'" + key + "' takes " + std::to_string(n) + " value(s)");
    };
    if (key == "set") {
      need(1);
      // It names the namespace prescient::generated::<set>: not a keyword, not reserved (F13).
      if (!codegen::isCppIdentifier(w[1]))
        fail(path, line, "set name must be a C++ identifier that is not a keyword or reserved: '" + w[1] + "'");
      spec.name = w[1];
    } else if (key == "sample_rate_hz") {
      need(1);
      spec.sample_rate_hz = parseNumber(w[1], path, line, key);
      if (spec.sample_rate_hz <= 0) fail(path, line, "sample_rate_hz must be positive");
      spec.sample_rate_hz = parseNumberIn(w[1], path, line, key, 1.0, 10000.0, false);
    } else if (key == "basis") {
      need(1);
      spec.basis = parseInt(w[1], path, line, key);
      if (spec.basis < 2) fail(path, line, "basis must be at least 2");
      spec.basis = parseIntIn(w[1], path, line, key, 2, 200);
    } else if (key == "basis_width") {
      need(1);
      if (w[1] == "default") {
        spec.basis_width = 0.0;
      } else {
        spec.basis_width = parseNumber(w[1], path, line, key);
        if (spec.basis_width <= 0) fail(path, line, "basis_width must be positive");
        spec.basis_width = parseNumberIn(w[1], path, line, key, 0.0, 10.0, true);
      }
    } else if (key == "ridge") {
      need(1);
      spec.ridge = parseNumber(w[1], path, line, key);
      if (spec.ridge < 0) fail(path, line, "ridge must be >= 0");
      spec.ridge = parseNumberIn(w[1], path, line, key, 0.0, 1e6, false);
    } else if (key == "cov_floor") {
      need(1);
      spec.cov_floor = parseNumber(w[1], path, line, key);
      if (spec.cov_floor <= 0) fail(path, line, "cov_floor must be positive");
      spec.cov_floor = parseNumberIn(w[1], path, line, key, 0.0, 1e6, true);
    } else if (key == "std_samples") {
      need(1);
      spec.std_samples = parseInt(w[1], path, line, key);
      if (spec.std_samples < 2) fail(path, line, "std_samples must be at least 2");
      spec.std_samples = parseIntIn(w[1], path, line, key, 2, 10001);
    } else if (key == "max_observations") {
      need(1);
      spec.max_observations = parseInt(w[1], path, line, key);
      if (spec.max_observations < 2) fail(path, line, "max_observations must be at least 2");
      spec.max_observations = parseIntIn(w[1], path, line, key, 2, 100000);
    } else if (key == "horizon") {
      need(1);
      spec.horizon = parseInt(w[1], path, line, key);
      if (spec.horizon < 1) fail(path, line, "horizon must be at least 1");
      spec.horizon = parseIntIn(w[1], path, line, key, 1, 100000);
    } else if (key == "onset_speed") {
      need(1);
      spec.onset_speed = parseNumber(w[1], path, line, key);
      if (spec.onset_speed <= 0) fail(path, line, "onset_speed must be positive");
      spec.onset_speed = parseNumberIn(w[1], path, line, key, 0.0, 1e6, true);
    } else if (key == "alpha_grid") {
      if (w.size() != 2 && w.size() != 3) fail(path, line, "alpha_grid needs <n> [<margin>]");
      spec.alpha_grid = parseInt(w[1], path, line, key);
      if (spec.alpha_grid < 2) fail(path, line, "alpha_grid needs at least 2 values");
      spec.alpha_grid = parseIntIn(w[1], path, line, key, 2, 1000);
      if (w.size() == 3) spec.alpha_margin = parseNumber(w[2], path, line, key);
      if (!(spec.alpha_margin >= 0) || spec.alpha_margin >= 1) fail(path, line, "alpha_grid margin must be in [0, 1)");
    } else if (key == "onset_window") {
      need(1);
      spec.onset_window = parseNumber(w[1], path, line, key);
      if (!(spec.onset_window >= 0) || spec.onset_window > 10) fail(path, line, "onset_window must be in [0, 10] seconds");
    } else if (key == "header") {
      need(1);
      spec.header_rows = parseIntIn(w[1], path, line, key, 0, 1000);
    } else if (key == "trajectory") {
      need(3);
      if (!isIdentifier(w[1])) fail(path, line, "trajectory name must be an identifier: '" + w[1] + "'");
      for (const auto& t : spec.trajectories)
        if (t.name == w[1]) fail(path, line, "duplicate trajectory '" + w[1] + "'");
      if (!codegen::isPlainName(w[3])) fail(path, line, "unit must be printable ASCII without '\"' or '\\': " + codegen::cppStringLiteral(w[3]));
      if (spec.trajectories.size() >= std::size_t(kMaxTrajectories)) fail(path, line, "more than " + std::to_string(kMaxTrajectories) + " trajectories");
      spec.trajectories.push_back({w[1], parseIntIn(w[2], path, line, "column", 0, 100000), w[3]});
    } else if (key == "hand") {
      need(3);
      hands.push_back({{w[1], w[2], w[3]}, line});
    } else if (key == "task") {
      if (w.size() < 2) fail(path, line, "'task' takes a name and its demonstration files");
      if (!isIdentifier(w[1])) fail(path, line, "task name must be an identifier: '" + w[1] + "'");
      if (w.size() < 4) fail(path, line, "task '" + w[1] + "' needs at least 2 demonstrations");
      for (const auto& t : spec.tasks)
        if (t.name == w[1]) fail(path, line, "duplicate task '" + w[1] + "'");
      if (w.size() - 2 > std::size_t(kMaxDemos)) fail(path, line, "task '" + w[1] + "' has more than " + std::to_string(kMaxDemos) + " demonstrations");
      if (spec.tasks.size() >= std::size_t(kMaxTasks)) fail(path, line, "more than " + std::to_string(kMaxTasks) + " tasks");
      spec.tasks.push_back({w[1], std::vector<std::string>(w.begin() + 2, w.end()), line});
    } else {
      fail(path, line, "unknown directive '" + key + "'");
    }
  }
  if (spec.name.empty()) fail(path, line, "missing 'set'");
  if (spec.sample_rate_hz <= 0) fail(path, line, "missing 'sample_rate_hz'");
  if (spec.basis == 0) fail(path, line, "missing 'basis'");
  if (spec.trajectories.empty()) fail(path, line, "no 'trajectory'");
  if (spec.tasks.empty()) fail(path, line, "no 'task'");
  if (hands.size() > 2) fail(path, hands[2].second, "at most 2 hands");
  for (const auto& [names, hl] : hands) {
    for (const auto& n : names) {
      int idx = -1;
      for (std::size_t i = 0; i < spec.trajectories.size(); ++i)
        if (spec.trajectories[i].name == n) idx = int(i);
      if (idx < 0) fail(path, hl, "hand coordinate '" + n + "' is not a trajectory");
      spec.hand_dims.push_back(idx);
    }
  }
  if (spec.basis_width == 0.0) spec.basis_width = defaultBasisWidth(spec.basis);
  if (spec.max_observations == 0) spec.max_observations = int(std::ceil(2.0 * spec.sample_rate_hz));  // <= 20000 (rate <= 10 kHz)
  // The emitted object and the engine built on it stay small (F13: "horizon 10000000" asked for 1.6 GB).
  int max_alphas = spec.alpha_grid;
  for (const TaskSpec& t : spec.tasks) max_alphas = std::max(max_alphas, int(t.demos.size()));
  const int K = int(spec.tasks.size()), N = int(spec.trajectories.size());
  const double set_bytes = primitiveSetBytes(K, N, spec.basis, max_alphas, spec.std_samples);
  const double engine = engineBytes(K, N, spec.basis, max_alphas, spec.max_observations, spec.horizon);
  auto mib = [](double b) {
    std::ostringstream r;
    r.precision(3);
    r << b / (1024.0 * 1024.0) << " MiB";
    return r.str();
  };
  if (set_bytes > kMaxTableBytes)
    fail(path, line, "the primitive set would take " + mib(set_bytes) + " (tasks x trajectories x (basis + basis^2 + std_samples)), more than " +
                         mib(kMaxTableBytes));
  if (engine > kMaxTableBytes)
    fail(path, line, "the engine would take " + mib(engine) + " (trajectories x (max_observations + horizon) + basis x horizon + ...), more than " +
                         mib(kMaxTableBytes));
  return spec;
}

double primitiveSetBytes(int tasks, int trajectories, int basis, int max_alphas, int std_samples) {
  const double K = tasks, N = trajectories, M = basis, A = max_alphas, S = std_samples;
  // basis_width, mean_duration[K], alphas[K][A], mean_weights, cov_weights, phase_std + the ints.
  return 8.0 * (1 + K + K * A + K * N * (M + M * M + S)) + 4.0 * (1 + 6 + K);
}

double engineBytes(int tasks, int trajectories, int basis, int max_alphas, int max_observations, int horizon) {
  const double K = tasks, N = trajectories, M = basis, A = max_alphas, O = max_observations, H = horizon;
  // obs_y_ (N x O), obs_t_ (O), phi_h_ (M x H), a horizon block (N x H), sigma_hat_ (N x M x M),
  // mu_hat_/means_by_row_ (2 x M x N), distance tables (K x (1 + A)), recent window (32 x (N + 1)).
  return 8.0 * (N * O + O + M * H + N * H + N * M * M + 2 * M * N + K * (1 + A) + 32 * (N + 1));
}

Demo readDemo(const std::string& path, const std::string& name, int header_rows, std::vector<std::string>* header) {
  const std::string text = codegen::readFile(path);
  CsvOptions options;
  options.header_rows = header_rows;
  options.min_rows = 2;
  const NumericCsv csv = codegen::parseNumericCsv(text, path, options);
  if (header) *header = csv.header;
  Demo d;
  d.name = name;
  d.sha256 = codegen::sha256Hex(text);
  d.rows = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      csv.values.data(), Eigen::Index(csv.rows()), Eigen::Index(csv.columns));
  return d;
}

Eigen::MatrixXd selectTrajectories(const Demo& d, const Spec& spec) {
  Eigen::MatrixXd y(d.rows.rows(), Eigen::Index(spec.trajectories.size()));
  for (std::size_t n = 0; n < spec.trajectories.size(); ++n) {
    const int c = spec.trajectories[n].column;
    if (c >= d.rows.cols())
      throw CodegenError(d.name + ":1: column " + std::to_string(c) + " of trajectory '" + spec.trajectories[n].name +
                         "' is out of range (rows have " + std::to_string(d.rows.cols()) + " columns)");
    y.col(Eigen::Index(n)) = d.rows.col(c);
  }
  return y;
}

MotionRange motionRange(const Eigen::MatrixXd& y, const std::vector<int>& hand_dims, double rate,
                        double onset_speed, const std::string& what, double window) {
  const Eigen::Index r = y.rows();
  const Eigen::Index w = std::max<Eigen::Index>(1, Eigen::Index(std::llround(window * rate)));
  auto speed = [&](Eigen::Index i) {  // over rows [i, i + w]
    double best = 0.0;
    if (hand_dims.empty()) return (y.row(i + w) - y.row(i)).norm() * rate / double(w);
    for (std::size_t h = 0; h + 2 < hand_dims.size(); h += 3) {
      double s2 = 0.0;
      for (int c = 0; c < 3; ++c) {
        const double dd = y(i + w, hand_dims[h + c]) - y(i, hand_dims[h + c]);
        s2 += dd * dd;
      }
      best = std::max(best, s2);
    }
    return std::sqrt(best) * rate / double(w);
  };
  MotionRange m{-1, -1};
  for (Eigen::Index i = 0; i + w < r; ++i) {
    if (speed(i) > onset_speed) {
      if (m.first < 0) m.first = int(i);
      m.last = int(i + w);
    }
  }
  if (m.first < 0 || m.last - m.first < 2)
    throw CodegenError(what + ":1: the hand never moves faster than onset_speed: no motion to learn");
  return m;
}

Eigen::MatrixXd basisMatrix(int rows, int m, double width) {
  Eigen::MatrixXd phi(rows, m);
  Eigen::VectorXd b(m);
  for (int r = 0; r < rows; ++r) {
    evaluateBasis(rows > 1 ? double(r) / double(rows - 1) : 0.0, width, b);  // (S13)
    phi.row(r) = b.transpose();
  }
  return phi;
}

Eigen::VectorXd ridgeWeights(const Eigen::MatrixXd& phi, const Eigen::VectorXd& xi, double lambda) {
  // (S15) w = (Phi'Phi + lambda I)^-1 Phi' xi, as the least-squares solution of
  // [Phi; sqrt(lambda) I] w = [xi; 0] by column-pivoting Householder QR.
  const Eigen::Index r = phi.rows(), m = phi.cols();
  Eigen::MatrixXd a(r + m, m);
  a.topRows(r) = phi;
  a.bottomRows(m) = std::sqrt(lambda) * Eigen::MatrixXd::Identity(m, m);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(r + m);
  b.head(r) = xi;
  return a.colPivHouseholderQr().solve(b);
}

TrainedTask trainTask(const std::string& name, const std::vector<Eigen::MatrixXd>& demos, const Spec& spec,
                      const std::vector<std::string>& demo_names) {
  TrainedTask t;
  t.name = name;
  const int n = int(spec.trajectories.size());
  const int m = spec.basis;
  const int d = int(demos.size());
  if (d < 2) throw CodegenError(spec.path + ": task '" + name + "' needs at least 2 demonstrations");
  std::vector<double> durations;
  std::vector<std::vector<Eigen::VectorXd>> w(static_cast<std::size_t>(n));  // [traj][demo]
  for (int i = 0; i < d; ++i) {
    const MotionRange mr = motionRange(demos[std::size_t(i)], spec.hand_dims, spec.sample_rate_hz, spec.onset_speed,
                                       demo_names[std::size_t(i)], spec.onset_window);
    const int rows = mr.last - mr.first + 1;
    durations.push_back(double(rows - 1) / spec.sample_rate_hz);
    const Eigen::MatrixXd phi = basisMatrix(rows, m, spec.basis_width);  // phase v in [0, 1] per demo
    for (int k = 0; k < n; ++k) {
      const Eigen::VectorXd xi = demos[std::size_t(i)].col(k).segment(mr.first, rows);
      w[std::size_t(k)].push_back(ridgeWeights(phi, xi, spec.ridge));  // (S15)
    }
  }
  double sum = 0.0;
  for (double x : durations) sum += x;
  t.mean_duration = sum / d;
  for (double x : durations) t.alphas.push_back(x / t.mean_duration);  // S_alpha_k (S18)
  if (spec.alpha_grid > 0) {  // evenly spanning the demos' range (+ margin)
    const auto [lo, hi] = std::minmax_element(t.alphas.begin(), t.alphas.end());
    const double a0 = (1.0 - spec.alpha_margin) * *lo, a1 = (1.0 + spec.alpha_margin) * *hi;
    t.alphas.clear();
    for (int i = 0; i < spec.alpha_grid; ++i) t.alphas.push_back(a0 + (a1 - a0) * double(i) / double(spec.alpha_grid - 1));
  }
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd mu = Eigen::VectorXd::Zero(m);
    for (const auto& wi : w[std::size_t(k)]) mu += wi;
    mu /= d;  // (S16)
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(m, m);
    for (const auto& wi : w[std::size_t(k)]) cov += (wi - mu) * (wi - mu).transpose();
    cov /= d;                                              // (S16) 1/D
    cov = 0.5 * (cov + cov.transpose()).eval();            // symmetrise
    cov.diagonal().array() += spec.cov_floor;               // keep it PD when D <= m
    Eigen::VectorXd sd(spec.std_samples);
    Eigen::VectorXd b(m);
    for (int j = 0; j < spec.std_samples; ++j) {
      evaluateBasis(double(j) / double(spec.std_samples - 1), spec.basis_width, b);
      sd(j) = std::sqrt(std::max(0.0, b.dot(cov * b)));
    }
    t.mean.push_back(mu);
    t.cov.push_back(cov);
    t.phase_std.push_back(sd);
  }
  return t;
}

std::vector<LoadedTask> loadDemos(const Spec& spec, const std::string& data_root) {
  namespace fs = std::filesystem;
  const fs::path base = data_root.empty() ? fs::path(spec.path).parent_path() : fs::path(data_root);
  std::vector<LoadedTask> out;
  for (const TaskSpec& t : spec.tasks) {
    LoadedTask lt{t.name, {}};
    for (const std::string& f : t.demos) {
      const fs::path p = base / f;
      if (!fs::exists(p)) fail(spec.path, t.line, "demonstration '" + f + "' not found (looked at " + p.string() + ")");
      std::vector<std::string> header;
      lt.demos.push_back(readDemo(p.string(), f, spec.header_rows, &header));
      if (spec.header_rows > 0) {
        // The header names every channel: each trajectory's column must be "<name>[<unit>]".
        for (const TrajectorySpec& tr : spec.trajectories) {
          const std::string want = tr.name + "[" + tr.unit + "]";
          if (tr.column < 0 || std::size_t(tr.column) >= header.size() || header[std::size_t(tr.column)] != want)
            fail(p.string(), spec.header_rows,
                 "column " + std::to_string(tr.column) + ": expected channel '" + want + "', found '" +
                     (tr.column >= 0 && std::size_t(tr.column) < header.size() ? header[std::size_t(tr.column)] : std::string("(none)")) + "'");
        }
      }
    }
    out.push_back(std::move(lt));
  }
  return out;
}

TrainedSet trainSet(const Spec& spec, const std::vector<LoadedTask>& loaded) {
  TrainedSet s;
  s.spec_path = spec.path;
  s.name = spec.name;
  s.basis = spec.basis;
  s.basis_width = spec.basis_width;
  s.sample_rate_hz = spec.sample_rate_hz;
  s.std_samples = spec.std_samples;
  s.max_observations = spec.max_observations;
  s.horizon = spec.horizon;
  s.trajectories = spec.trajectories;
  s.hand_dims = spec.hand_dims;
  for (const LoadedTask& lt : loaded) {
    std::vector<Eigen::MatrixXd> ys;
    std::vector<std::string> names;
    for (const Demo& d : lt.demos) {
      ys.push_back(selectTrajectories(d, spec));
      names.push_back(d.name);
    }
    s.tasks.push_back(trainTask(lt.name, ys, spec, names));
    for (const TaskSpec& t : spec.tasks)
      if (t.name == lt.name) s.tasks.back().line = t.line;
    s.max_alphas = std::max(s.max_alphas, int(s.tasks.back().alphas.size()));
  }
  return s;
}

namespace {
std::string quoted(const std::string& s) { return codegen::cppStringLiteral(s); }

// `where` names the file and element; entry i is reported as where[i] (F10).
void emitList(std::ostringstream& o, const Eigen::VectorXd& v, const std::string& indent, const std::string& where) {
  o << indent << "{";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i % 4 == 0) o << "\n" << indent << "  ";
    o << (std::isfinite(v(i)) ? codegen::formatDouble(v(i)) : codegen::formatDouble(v(i), where + "[" + std::to_string(i) + "]"))
      << (i + 1 < v.size() ? ", " : "");
  }
  o << "}";
}
}  // namespace

std::string emitHeader(const TrainedSet& s, const std::string& banner_text) {
  const int k = int(s.tasks.size()), n = int(s.trajectories.size()), m = s.basis;
  const std::string file = s.spec_path.empty() ? "promp set '" + s.name + "'" : s.spec_path;
  // Names go into the namespace, string literals and // comments.
  if (!codegen::isCppIdentifier(s.name)) throw CodegenError(file + ": set " + quoted(s.name) + ": not a usable C++ identifier");
  for (const TrainedTask& t : s.tasks)
    if (!codegen::isPlainName(t.name)) throw CodegenError(file + ": task " + quoted(t.name) + ": name must be printable ASCII without '\"' or '\\'");
  for (const TrajectorySpec& t : s.trajectories)
    if (!codegen::isPlainName(t.name) || !codegen::isPlainName(t.unit))
      throw CodegenError(file + ": trajectory " + quoted(t.name) + " [" + quoted(t.unit) + "]: name and unit must be printable ASCII without '\"' or '\\'");
  auto task = [&](int i) {
    const TrainedTask& t = s.tasks[std::size_t(i)];
    return (t.line > 0 && !s.spec_path.empty() ? file + ":" + std::to_string(t.line) : file) + ": task '" + t.name + "'";
  };
  auto traj = [&](int i, int j) { return task(i) + " / trajectory '" + s.trajectories[std::size_t(j)].name + "'"; };
  std::ostringstream o;
  o << banner_text;
  o << "// ProMP primitive set '" << s.name << "': " << k << " task(s) x " << n << " trajectories x " << m
    << " basis functions.\n#pragma once\n\n#include \"prescient/promp/primitive_set.hpp\"\n\n";
  o << "namespace prescient::generated::" << s.name << " {\n\n";
  o << "inline constexpr int kTasks = " << k << ";\n";
  o << "inline constexpr int kTrajectories = " << n << ";\n";
  o << "inline constexpr int kBasis = " << m << ";\n";
  o << "inline constexpr int kMaxAlphas = " << s.max_alphas << ";\n";
  o << "inline constexpr int kStdSamples = " << s.std_samples << ";\n";
  o << "inline constexpr int kMaxObservations = " << s.max_observations << ";\n";
  o << "inline constexpr int kHorizon = " << s.horizon << ";\n";
  o << "inline constexpr double kSampleRateHz = " << codegen::formatDouble(s.sample_rate_hz, file + ": sample_rate_hz") << ";\n";
  o << "inline constexpr double kBasisWidth = " << codegen::formatDouble(s.basis_width, file + ": basis_width") << ";\n\n";
  o << "using Sizes = ::prescient::promp::PrimitiveSizes<kTasks, kTrajectories, kBasis, kMaxAlphas, kStdSamples,\n"
       "                                                 kMaxObservations, kHorizon>;\n\n";
  o << "inline constexpr const char* kTaskNames[kTasks] = {";
  for (int i = 0; i < k; ++i) o << (i ? ", " : "") << quoted(s.tasks[std::size_t(i)].name);
  o << "};\ninline constexpr const char* kTrajectoryNames[kTrajectories] = {";
  for (int i = 0; i < n; ++i) o << (i ? ", " : "") << quoted(s.trajectories[std::size_t(i)].name);
  o << "};\ninline constexpr const char* kTrajectoryUnits[kTrajectories] = {";
  for (int i = 0; i < n; ++i) o << (i ? ", " : "") << quoted(s.trajectories[std::size_t(i)].unit);
  o << "};\n\n";
  o << "inline constexpr ::prescient::promp::PrimitiveSet<Sizes> kSet = {\n";
  o << "  /* basis_width */ " << codegen::formatDouble(s.basis_width, file + ": basis_width") << ",\n";
  o << "  /* hand_count */ " << s.hand_dims.size() / 3 << ",\n  /* hand_dims */ {";
  for (std::size_t i = 0; i < s.hand_dims.size(); ++i) o << (i ? ", " : "") << s.hand_dims[i];
  o << "},\n  /* mean_duration (s) */ {";
  for (int i = 0; i < k; ++i) o << (i ? ", " : "") << codegen::formatDouble(s.tasks[std::size_t(i)].mean_duration, task(i) + ": mean_duration");
  o << "},\n  /* alpha_count */ {";
  for (int i = 0; i < k; ++i) o << (i ? ", " : "") << s.tasks[std::size_t(i)].alphas.size();
  o << "},\n  /* alphas (S18) */ {";
  for (int i = 0; i < k; ++i) {
    const auto& a = s.tasks[std::size_t(i)].alphas;
    o << (i ? ",\n    " : "\n    ") << "{";
    for (std::size_t j = 0; j < a.size(); ++j)
      o << (j ? ", " : "") << codegen::formatDouble(a[j], task(i) + ": alphas[" + std::to_string(j) + "]");
    o << "}";
  }
  o << "},\n  /* mean_weights (S16) */ {";
  for (int i = 0; i < k; ++i) {
    o << (i ? "," : "") << "\n   {";
    for (int j = 0; j < n; ++j) {
      o << (j ? "," : "") << "\n    // " << s.tasks[std::size_t(i)].name << " / " << s.trajectories[std::size_t(j)].name
        << "\n";
      emitList(o, s.tasks[std::size_t(i)].mean[std::size_t(j)], "    ", traj(i, j) + ": mean_weights");
    }
    o << "}";
  }
  o << "},\n  /* cov_weights (S16), row-major */ {";
  for (int i = 0; i < k; ++i) {
    o << (i ? "," : "") << "\n   {";
    for (int j = 0; j < n; ++j) {
      const Eigen::MatrixXd& c = s.tasks[std::size_t(i)].cov[std::size_t(j)];
      Eigen::VectorXd flat(m * m);
      for (int r = 0; r < m; ++r)
        for (int q = 0; q < m; ++q) flat(r * m + q) = c(r, q);
      o << (j ? "," : "") << "\n    // " << s.tasks[std::size_t(i)].name << " / " << s.trajectories[std::size_t(j)].name
        << "\n";
      emitList(o, flat, "    ", traj(i, j) + ": cov_weights (row-major)");
    }
    o << "}";
  }
  o << "},\n  /* phase_std */ {";
  for (int i = 0; i < k; ++i) {
    o << (i ? "," : "") << "\n   {";
    for (int j = 0; j < n; ++j) {
      o << (j ? "," : "") << "\n";
      emitList(o, s.tasks[std::size_t(i)].phase_std[std::size_t(j)], "    ", traj(i, j) + ": phase_std");
    }
    o << "}";
  }
  o << "}};\n\n";
  o << "/// Traits of this set: the runtime engine is promp::Engine<Traits::Sizes>, init(Traits::set, ...).\n";
  o << "struct Traits {\n  using Sizes = " << s.name << "::Sizes;\n";
  o << "  static constexpr const ::prescient::promp::PrimitiveSet<Sizes>& set = kSet;\n";
  o << "  static constexpr const char* const* task_names = kTaskNames;\n";
  o << "  static constexpr const char* const* trajectory_names = kTrajectoryNames;\n";
  o << "  static constexpr const char* const* trajectory_units = kTrajectoryUnits;\n";
  o << "  static constexpr double sample_rate_hz = kSampleRateHz;\n};\n\n";
  o << "}  // namespace prescient::generated::" << s.name << "\n";
  return o.str();
}

}  // namespace prescient::promp::training
