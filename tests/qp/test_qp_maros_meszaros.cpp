// The Maros-Meszaros QP test set (read from ../shared at test time, skipped when absent):
// the published optima of 00README.QP are the oracle. Also the QPS reader's error reports.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <dirent.h>
#include <fstream>
#include <string>
#include <vector>

#include "qp_host.hpp"
#include "qps_reader.hpp"
#include "support/shared_data.hpp"

namespace prescient::qp::host {
namespace {

struct Named {
  const char* file;
  const char* key;
  double published;  // 00README.QP, OPT column
};

// The seven problems the issue names, with the optimum copied from 00README.QP.
const Named kNamed[] = {
    {"HS21.QPS", "HS21", -9.9960000e+01},   {"HS35.QPS", "HS35", 1.1111111e-01},
    {"HS51.QPS", "HS51", 8.8817842e-16},    {"HS76.QPS", "HS76", -4.6818182e+00},
    {"HS118.QPS", "HS118", 6.6482045e+02},  {"GENHS28.QPS", "GENHS28", 9.2717369e-01},
    {"ZECEVIC2.QPS", "ZECEVIC2", -4.1250000e+00},
};

bool matches(double f, double published) { return std::fabs(f - published) <= 1e-6 * std::max(1.0, std::fabs(published)); }

TEST(MarosMeszaros, NamedProblemsMatchPublishedOptimum) {
  PRESCIENT_REQUIRE_SHARED(readme, "qp/maros-meszaros/00README.QP");
  const auto optima = readPublishedOptima(readme);
  for (const Named& p : kNamed) {
    PRESCIENT_REQUIRE_SHARED(path, std::string("qp/maros-meszaros/") + p.file);
    ASSERT_EQ(optima.count(p.key), 1u) << p.key;
    EXPECT_EQ(optima.at(p.key), p.published) << p.key;
    const QpsProblem q = readQps(path);
    const HostResult r = solveQps(q);
    ASSERT_EQ(r.status, Status::kOptimal) << p.file;
    EXPECT_TRUE(matches(r.objective, p.published)) << p.file << ": " << r.objective << " vs " << p.published;
    EXPECT_LE(r.primal_residual, 1e-8) << p.file;
    EXPECT_LE(r.stationarity, 1e-6) << p.file;
  }
}

TEST(MarosMeszaros, ObjectiveConstantAndRangesAreRead) {
  // HS21: objective row RHS 100 -> constant -100; one G row. ZECEVIC2: Q = diag(0, 4) is only
  // positive semidefinite (proximal path).
  PRESCIENT_REQUIRE_SHARED(hs21, "qp/maros-meszaros/HS21.QPS");
  const QpsProblem a = readQps(hs21);
  EXPECT_EQ(a.c0, -100.0);
  EXPECT_EQ(a.n(), 2);
  EXPECT_EQ(a.Q(0, 0), 0.02);
  EXPECT_EQ(a.lA(0), 10.0);
  EXPECT_TRUE(std::isinf(a.uA(0)));
  PRESCIENT_REQUIRE_SHARED(hs118, "qp/maros-meszaros/HS118.QPS");
  const QpsProblem b = readQps(hs118);
  ASSERT_EQ(b.A.rows(), 17);
  EXPECT_EQ(b.lA(0), -7.0);  // G row with RANGES 13: [-7, 6]
  EXPECT_EQ(b.uA(0), 6.0);
  PRESCIENT_REQUIRE_SHARED(zecevic2, "qp/maros-meszaros/ZECEVIC2.QPS");
  const HostResult r = solveQps(readQps(zecevic2));
  EXPECT_GT(r.rho, 0.0);
  EXPECT_GT(r.outer, 1);
}

TEST(MarosMeszaros, EveryFileWithAtMost250VariablesMatches) {
  PRESCIENT_REQUIRE_SHARED(readme, "qp/maros-meszaros/00README.QP");
  const std::string dir = readme.substr(0, readme.find_last_of('/'));
  const auto optima = readPublishedOptima(readme);
  std::vector<std::string> files;
  DIR* d = opendir(dir.c_str());
  ASSERT_NE(d, nullptr);
  while (dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() > 4 && name.substr(name.size() - 4) == ".QPS") files.push_back(name);
  }
  closedir(d);
  int considered = 0, solved = 0;
  for (const std::string& f : files) {
    const QpsProblem q = readQps(dir + "/" + f);
    if (q.n() > 250) continue;
    ++considered;
    std::string key;
    for (char ch : f.substr(0, f.size() - 4)) {
      if (ch != '_' && ch != '-') key += ch;
    }
    ASSERT_EQ(optima.count(key), 1u) << key;
    const HostResult r = solveQps(q);
    const bool ok = r.status == Status::kOptimal && matches(r.objective, optima.at(key));
    EXPECT_TRUE(ok) << f << ": " << toString(r.status) << " " << r.objective << " vs " << optima.at(key);
    solved += ok ? 1 : 0;
  }
  std::printf("solved %d of %d files with n <= 250\n", solved, considered);
  EXPECT_GT(considered, 0);
}

std::string writeTemp(const std::string& text) {
  char name[] = "/tmp/prescient_qps_XXXXXX";
  const int fd = mkstemp(name);
  EXPECT_GE(fd, 0);
  std::FILE* f = fdopen(fd, "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return name;
}

TEST(QpsReader, BadInputNamesFileAndLine) {
  const std::string ok_head = "NAME T\nROWS\n N OBJ\n L R1\nCOLUMNS\n    X1 OBJ 1.0 R1 1.0\n";
  struct Case {
    std::string text;
    std::string expect;
  } cases[] = {
      {ok_head + "RHS\n    RHS R1 abc\nENDATA\n", ":8: bad number 'abc'"},
      {ok_head + "RHS\n    RHS R9 1.0\nENDATA\n", ":8: unknown row 'R9'"},
      {ok_head + "BOUNDS\n BV BND X1 1\nENDATA\n", ":8: bound type 'BV' is not supported"},
      {ok_head + "QUADOBJ\n    X1 X7 1.0\nENDATA\n", ":8: unknown column 'X7'"},
      {ok_head + "FOO\nENDATA\n", ":7: unknown section 'FOO'"},
      {ok_head, "missing ENDATA"},
  };
  for (const Case& c : cases) {
    const std::string path = writeTemp(c.text);
    try {
      (void)readQps(path);
      ADD_FAILURE() << "no error for: " << c.expect;
    } catch (const QpsError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(c.expect), std::string::npos) << what;
    }
    std::remove(path.c_str());
  }
  // A well-formed file round-trips: min x1 + 1/2 x1^2 s.t. x1 <= 1 with x1 >= 0 -> 0.
  const std::string path = writeTemp(ok_head + "RHS\n    RHS R1 1.0\nQUADOBJ\n    X1 X1 1.0\nENDATA\n");
  const QpsProblem q = readQps(path);
  std::remove(path.c_str());
  const HostResult r = solveQps(q);
  EXPECT_EQ(r.status, Status::kOptimal);
  EXPECT_NEAR(r.objective, 0.0, 1e-14);
}

}  // namespace
}  // namespace prescient::qp::host
