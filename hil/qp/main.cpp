// prescient-qp: solves QPS files with the runtime's dense active-set QP solver.
//   prescient-qp FILE.QPS [--rho R] [--max-outer N] [--max-inner N] [--step-tol T]
//   prescient-qp --maros-meszaros DIR [--max-n N] [--rel-tol T] [solver options]
// The second form runs every *.QPS file of DIR with at most N variables (default 250) and
// compares the objective with the optimum published in DIR/00README.QP.
//   prescient-qp --sequence FILE [--count N] [--repeat R] [--cold] [--max-iterations N]
// The third form replays a QP-sequence file (docs/QP_SEQUENCE.md; bench/bench_qp --dump
// records the IK's) warm-started from QP to QP and prints time, iterations, allocations and
// the largest KKT residuals (hil/qp/sequence_replay.hpp).
// Exit codes, as the other host tools: 0 solved (optimal), 1 bad input or any other error
// (one "error: " line on stderr: a bad option value, an unreadable or malformed file, a
// problem above the size limits of qps_reader.hpp, out of memory), 2 usage, 3 the
// solver's status is not optimal (printed).
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <dirent.h>
#include <string>
#include <vector>
#include <algorithm>
#include <limits>
#include <new>
#include <stdexcept>

#include "qp_host.hpp"
#include "qps_reader.hpp"
#include "sequence_replay.hpp"

namespace {

using prescient::qp::host::HostResult;
using prescient::qp::host::HostSettings;
using prescient::qp::host::QpsError;
using prescient::qp::host::QpsTooLarge;

constexpr int kExitNotOptimal = 3;

int usage(FILE* to, int code) {
  std::fprintf(to,
               "usage: prescient-qp FILE.QPS [--rho R] [--max-outer N] [--max-inner N] [--step-tol T]\n"
               "       prescient-qp --maros-meszaros DIR [--max-n N] [--rel-tol T] [solver options]\n"
               "       prescient-qp --sequence FILE [--count N] [--repeat R] [--cold] [--max-iterations N]\n"
               "exit: 0 optimal, 1 bad input or error, 2 usage, 3 not optimal\n");
  return code;
}

// Option values: the whole text must be the number and it must lie in [lo, hi].
int intOption(const std::string& opt, const std::string& v, int lo, int hi) {
  int x = 0;
  const auto r = std::from_chars(v.data(), v.data() + v.size(), x);
  if (r.ec != std::errc() || r.ptr != v.data() + v.size() || x < lo || x > hi)
    throw std::invalid_argument(opt + ": '" + v + "' is not a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

double realOption(const std::string& opt, const std::string& v, double lo, double hi) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(x >= lo && x <= hi)) {
    char range[64];
    std::snprintf(range, sizeof range, "[%g, %g]", lo, hi);
    throw std::invalid_argument(opt + ": '" + v + "' is not a number in " + range);
  }
  return x;
}

std::string normalisedName(const std::string& file) {
  std::string base = file.substr(file.find_last_of('/') + 1);
  const std::size_t dot = base.find_last_of('.');
  if (dot != std::string::npos) base = base.substr(0, dot);
  std::string key;
  for (char ch : base) {
    if (ch != '_' && ch != '-') key += static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  }
  return key;
}

int runOne(const std::string& path, const HostSettings& hs) {
  const prescient::qp::host::QpsProblem q = prescient::qp::host::readQps(path);
  const auto t0 = std::chrono::steady_clock::now();
  const HostResult r = prescient::qp::host::solveQps(q, hs);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: n %d  equalities %ld  rows %ld  status %s  objective %.12e  iterations %ld  outer %d  rho %.3g  "
              "retries %d  primal_residual %.2e  stationarity %.2e  time %.1f ms\n",
              q.name.c_str(), q.n(), static_cast<long>(q.Aeq.rows()), static_cast<long>(q.A.rows()),
              prescient::qp::toString(r.status), r.objective, r.iterations, r.outer, r.rho, r.retries,
              r.primal_residual, r.stationarity, ms);
  return r.status == prescient::qp::Status::kOptimal ? 0 : kExitNotOptimal;
}

int runSet(const std::string& dir, int max_n, double rel_tol, const HostSettings& hs) {
  const auto optima = prescient::qp::host::readPublishedOptima(dir + "/00README.QP");
  std::vector<std::string> files;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name.size() > 4 && name.substr(name.size() - 4) == ".QPS") files.push_back(name);
    }
    closedir(d);
  } else {
    throw QpsError(dir + ": cannot open directory");
  }
  std::sort(files.begin(), files.end());
  int considered = 0, solved = 0;
  std::printf("%-10s %5s %5s  %-17s %20s %20s %9s %9s %6s %9s\n", "problem", "n", "rows", "status", "objective",
              "published", "rel.err", "iters", "outer", "ms");
  prescient::qp::host::QpsLimits limits;
  for (const std::string& f : files) {
    prescient::qp::host::QpsProblem q;
    try {
      q = prescient::qp::host::readQps(dir + "/" + f, limits);
    } catch (const QpsTooLarge& e) {
      if (max_n >= limits.max_columns) std::printf("%-10s skipped: %s\n", f.substr(0, f.size() - 4).c_str(), e.what());
      continue;  // else larger than max_n anyway
    }
    if (q.n() > max_n) continue;
    ++considered;
    const auto it = optima.find(normalisedName(f));
    const auto t0 = std::chrono::steady_clock::now();
    const HostResult r = prescient::qp::host::solveQps(q, hs);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    double rel = NAN;
    bool ok = false;
    if (it != optima.end() && r.status == prescient::qp::Status::kOptimal) {
      rel = std::fabs(r.objective - it->second) / std::max(1.0, std::fabs(it->second));
      ok = rel <= rel_tol;
    }
    solved += ok ? 1 : 0;
    std::printf("%-10s %5d %5d  %-17s %20.12e %20.8e %9.2e %9ld %6d %9.1f %s\n", f.substr(0, f.size() - 4).c_str(), q.n(), q.rows(),
                prescient::qp::toString(r.status), r.objective, it != optima.end() ? it->second : NAN, rel,
                r.iterations, r.outer, ms, ok ? "ok" : "FAILED");
  }
  std::printf("solved %d of %d files with n <= %d to %.0e relative (|f - f*| <= tol max(1, |f*|))\n", solved,
              considered, max_n, rel_tol);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  HostSettings hs;
  std::string file, set_dir, sequence;
  prescient::qp::host::SequenceOptions so;
  int max_n = 250;
  double rel_tol = 1e-6;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) return usage(stderr, 2);
  // Everything is caught here (F11: a bad_alloc used to abort the process).
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&]() -> const std::string& {
        if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
        return args[++i];
      };
      constexpr int kIntMax = std::numeric_limits<int>::max();
      if (a == "--rho") hs.rho = realOption(a, value(), 0.0, 1e12);
      else if (a == "--max-outer") hs.max_outer = intOption(a, value(), 1, kIntMax);
      else if (a == "--max-inner") hs.max_inner = intOption(a, value(), 1, kIntMax);
      else if (a == "--step-tol") hs.step_tolerance = realOption(a, value(), 0.0, 1.0);
      else if (a == "--max-n") max_n = intOption(a, value(), 1, kIntMax);
      else if (a == "--rel-tol") rel_tol = realOption(a, value(), 0.0, 1e12);
      else if (a == "--maros-meszaros") set_dir = value();
      else if (a == "--sequence") sequence = value();
      else if (a == "--count") so.count = static_cast<std::uint64_t>(intOption(a, value(), 1, kIntMax));
      else if (a == "--repeat") so.repeat = intOption(a, value(), 1, 1000);
      else if (a == "--cold") so.cold = true;
      else if (a == "--max-iterations") so.max_iterations = intOption(a, value(), 1, kIntMax);
      else if (a == "-h" || a == "--help") return usage(stdout, 0);
      else if (!a.empty() && a[0] == '-') throw std::invalid_argument("unknown option " + a);
      else if (file.empty()) file = a;
      else throw std::invalid_argument("more than one file given");
    }
    if (!sequence.empty()) {
      if (!file.empty() || !set_dir.empty()) throw std::invalid_argument("--sequence takes no other input");
      return prescient::qp::host::replaySequence(sequence, so);
    }
    if (file.empty() == set_dir.empty()) throw std::invalid_argument("give either FILE.QPS or --maros-meszaros DIR");
    return set_dir.empty() ? runOne(file, hs) : runSet(set_dir, max_n, rel_tol, hs);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory (input %s)\n", set_dir.empty() ? file.c_str() : set_dir.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "error: unknown exception\n");
  }
  return 1;
}
