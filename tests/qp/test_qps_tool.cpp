// prescient-qp as a tool (issue 13 F11): size limits before any dense
// allocation, one "error: " line and exit 1 for every bad input, exit codes
// 0 optimal / 2 usage / 3 not optimal. Inputs are generated into a temporary folder.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <cstdlib>
#include <vector>

#include "ik_shaped_qp.hpp"
#include "qp_sequence.hpp"
#include "qps_reader.hpp"

namespace {

namespace fs = std::filesystem;
using prescient::qp::host::QpsLimits;
using prescient::qp::host::QpsTooLarge;

struct ToolRun {
  int exit_code;    // -1 when killed by a signal (an abort from an uncaught exception)
  std::string err;  // stderr
  std::string out;
};

// A temporary folder, removed at exit.
struct TmpDir {
  fs::path path;
  TmpDir() : path(fs::temp_directory_path() / ("qps_tool_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TmpDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

fs::path dir() {
  static const TmpDir d;
  return d.path;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

ToolRun run(const std::string& args) {
  const std::string cmd = std::string(PRESCIENT_QP_EXE) + " " + args + " >" + (dir() / "out.txt").string() + " 2>" + (dir() / "err.txt").string();
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir() / "err.txt"), slurp(dir() / "out.txt")};
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = dir() / name;
  std::ofstream(p) << text;
  return p;
}

// HS21 (Maros-Meszaros), optimum -99.96.
const char* kHs21 = R"(NAME          HS21
ROWS
  N OBJ.FUNC
  G R------1
COLUMNS
    C------1  R------1  0.100000e+02
    C------2  R------1  -.100000e+01
RHS
    RHS       OBJ.FUNC  0.100000e+03
    RHS       R------1  0.100000e+02
BOUNDS
 LO BOUNDS    C------1  0.200000e+01
 UP BOUNDS    C------1  0.500000e+02
 LO BOUNDS    C------2  -.500000e+02
 UP BOUNDS    C------2  0.500000e+02
QUADOBJ
    C------1  C------1  0.200000e-01
    C------2  C------2  0.200000e+01
ENDATA
)";

// The reported input: ~1 MB, 60,000 columns (a dense Q of 28.8 GB).
std::string wideQps(int columns) {
  std::string s = "NAME WIDE\nROWS\n N OBJ\n G R1\nCOLUMNS\n";
  for (int j = 0; j < columns; ++j) s += "    X" + std::to_string(j) + "  R1  1.0\n";
  s += "RHS\n    RHS  R1  1.0\nQUADOBJ\n    X0  X0  1.0\nENDATA\n";
  return s;
}

void expectBadInput(const ToolRun& r, const std::string& needle, const std::string& what) {
  EXPECT_EQ(r.exit_code, 1) << what << ": " << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << what << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": " << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << what << ": '" << needle << "' not in " << r.err;
  std::printf("[prescient-qp] %-14s -> exit %d: %s", what.c_str(), r.exit_code, r.err.c_str());
}

TEST(QpsTool, SixtyThousandColumnsIsAClearErrorNotABadAlloc) {
  const fs::path f = write("wide.QPS", wideQps(60000));
  EXPECT_GT(fs::file_size(f), 900000u);
  const ToolRun r = run(f.string());
  expectBadInput(r, "wide.QPS:", "60000 columns");
  EXPECT_NE(r.err.find("60000 columns, more than the limit of 5000"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("28.8 GB"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
}

TEST(QpsTool, LimitsAreCheckedBeforeTheDenseMatrices) {
  // In-process: the reader throws QpsTooLarge naming the line of the first column over the limit.
  const fs::path f = write("w10.QPS", wideQps(10));
  QpsLimits small;
  small.max_columns = 4;
  try {
    (void)prescient::qp::host::readQps(f.string(), small);
    ADD_FAILURE() << "no error";
  } catch (const QpsTooLarge& e) {
    EXPECT_NE(std::string(e.what()).find("w10.QPS:10: 10 columns, more than the limit of 4"), std::string::npos) << e.what();
  }
  QpsLimits bytes;
  bytes.max_dense_bytes = 8.0 * (10 * 10 + 10) - 1;  // one byte short of Q and A
  EXPECT_THROW((void)prescient::qp::host::readQps(f.string(), bytes), QpsTooLarge);
  bytes.max_dense_bytes += 1;
  EXPECT_EQ(prescient::qp::host::readQps(f.string(), bytes).n(), 10);
}

TEST(QpsTool, ExitCodes) {
  const fs::path good = write("hs21.QPS", kHs21);
  ToolRun r = run(good.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("status optimal"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("objective -9.99600000"), std::string::npos) << r.out;

  expectBadInput(run((dir() / "missing.QPS").string()), "missing.QPS: cannot open", "missing file");
  expectBadInput(run(write("noend.QPS", "NAME X\nROWS\n N OBJ\n").string()), "noend.QPS:3: missing ENDATA", "no ENDATA");
  expectBadInput(run(write("nan.QPS", std::string(kHs21).replace(std::string(kHs21).find("0.100000e+02"), 12, "nan")).string()),
                 "nan.QPS:6: bad number 'nan'", "bad number");
  expectBadInput(run(good.string() + " --max-outer abc"), "--max-outer: 'abc' is not a whole number", "bad option");
  expectBadInput(run(good.string() + " --rho -1"), "--rho: '-1' is not a number", "negative rho");
  expectBadInput(run(good.string() + " --bogus"), "unknown option --bogus", "unknown option");
  expectBadInput(run("--maros-meszaros " + (dir() / "nodir").string()), "nodir", "missing set");
  EXPECT_EQ(run("").exit_code, 2);
  EXPECT_EQ(run("--help").exit_code, 0);
  // Infeasible bounds inside a feasible-looking file: solved, not optimal.
  std::string infeasible = kHs21;
  infeasible.replace(infeasible.find("RHS       R------1  0.100000e+02"), 32, "RHS       R------1  0.100000e+05");
  r = run(write("infeasible.QPS", infeasible).string());
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_EQ(r.out.find("status optimal"), std::string::npos) << r.out;
}

}  // namespace

// ---- --sequence (docs/QP_SEQUENCE.md) ----------------------------------------------------
// A generated sequence (the drifting IK-shaped QP of ik_shaped_qp.hpp, two "motions") written
// with the writer, read back bit-exactly, then replayed by the tool: exit 0, no allocation in
// solve(), and every QP solved to KKT accuracy.
TEST(QpsTool, SequenceRoundTripAndReplay) {
  using Gen = prescient::qp::test::DriftingIkQp<38>;
  Gen gen(7, 0.5);
  Gen::Qp::Problem p;
  const fs::path file = dir() / "seq.qpseq";
  std::vector<Gen::Qp::Problem> written;
  {
    prescient::qp::host::SequenceWriter w(file.string(), 38, Gen::kEq, Gen::kIneq, 200);
    for (int k = 0; k < 60; ++k) {
      gen.tick(p);
      w.add(static_cast<std::uint32_t>(k / 30), static_cast<std::uint32_t>(k % 30), p);
      written.push_back(p);
    }
    w.close();
  }
  EXPECT_EQ(fs::file_size(file), prescient::qp::host::sequenceHeaderBytes() +
                                     60 * prescient::qp::host::sequenceRecordBytes({1, 38, Gen::kEq, Gen::kIneq, 60, 200}));
  prescient::qp::host::SequenceReader r(file.string());
  EXPECT_EQ(r.header().count, 60u);
  EXPECT_EQ(r.header().max_iterations, 200u);
  prescient::qp::host::SequenceQp q;
  int k = 0;
  while (r.next(q)) {
    const auto& w = written[static_cast<std::size_t>(k)];
    EXPECT_EQ(q.motion, static_cast<std::uint32_t>(k / 30));
    EXPECT_EQ(q.tick, static_cast<std::uint32_t>(k % 30));
    // The file keeps the lower triangle: the reader mirrors it.
    const Eigen::MatrixXd h = w.H.selfadjointView<Eigen::Lower>();
    EXPECT_EQ(q.H, h);
    EXPECT_EQ(q.g, w.g);
    EXPECT_EQ(q.Aeq, w.Aeq);
    EXPECT_EQ(q.beq, w.beq);
    EXPECT_EQ(q.lb, w.lb);
    EXPECT_EQ(q.ub, w.ub);
    EXPECT_EQ(q.A, w.A);
    EXPECT_EQ(q.lA, w.lA);  // -inf sides too
    EXPECT_EQ(q.uA, w.uA);
    ++k;
  }
  EXPECT_EQ(k, 60);
  const ToolRun t = run("--sequence " + file.string());
  EXPECT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("60 solves"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("allocations in solve(): 0 "), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("not optimal: 0 "), std::string::npos) << t.out;
  // The largest stationarity residual is printed; it must be at rounding level.
  const std::size_t at = t.out.find("stationarity ");
  ASSERT_NE(at, std::string::npos) << t.out;
  EXPECT_LT(std::strtod(t.out.c_str() + at + 13, nullptr), 1e-12) << t.out;
}

TEST(QpsTool, SequenceBadFiles) {
  const fs::path good = dir() / "seq_small.qpseq";
  {
    prescient::qp::host::SequenceWriter w(good.string(), 2, 0, 0, 0);
    prescient::qp::ActiveSetQp<2, 0, 0>::Problem p;
    p.H.setIdentity();
    p.g.setOnes();
    p.lb.setConstant(-1);
    p.ub.setConstant(1);
    w.add(0, 0, p);
    w.close();
  }
  EXPECT_EQ(run("--sequence " + good.string()).exit_code, 0);
  // Truncated: the size no longer matches the count.
  const std::string bytes = slurp(good);
  const fs::path cut = write("seq_cut.qpseq", bytes.substr(0, bytes.size() - 8));
  ToolRun t = run("--sequence " + cut.string());
  EXPECT_EQ(t.exit_code, 1);
  EXPECT_EQ(t.err.rfind("error: ", 0), 0u) << t.err;
  // Not a sequence at all.
  t = run("--sequence " + write("seq_bad.qpseq", "NAME x\n" + std::string(100, 'x')).string());
  EXPECT_EQ(t.exit_code, 1);
  EXPECT_NE(t.err.find("bad magic"), std::string::npos) << t.err;
  // Absurd sizes in the header are refused before anything is allocated.
  std::string huge = bytes;
  huge[12] = '\xff';
  huge[13] = '\xff';
  t = run("--sequence " + write("seq_huge.qpseq", huge).string());
  EXPECT_EQ(t.exit_code, 1);
  EXPECT_NE(t.err.find("limits"), std::string::npos) << t.err;
}
