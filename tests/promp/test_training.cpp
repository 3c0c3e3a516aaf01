// Host-side training (S13-S16), the spec format, the `promp` code generator
// (bad input, determinism, regeneration of the committed tables).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "common/csv.hpp"
#include "common/output.hpp"
#include "basis_oracle.hpp"
#include "prescient/promp/basis.hpp"
#include "prescient/promp/primitive_set.hpp"
#include "promp/training.hpp"
#include "support/shared_data.hpp"

namespace {
namespace fs = std::filesystem;
namespace pt = prescient::promp::training;
using prescient::codegen::CodegenError;

double rms(const Eigen::VectorXd& e) { return std::sqrt(e.squaredNorm() / double(e.size())); }

TEST(Ridge, IllConditionedBasisStaysAccurateWhereTheNaiveInverseDoesNot) {
  // 60 wide RBFs (std 0.5, centres 1/59 apart): Phi'Phi is numerically singular.
  const int rows = 300, m = 60;
  const Eigen::MatrixXd phi = pt::basisMatrix(rows, m, 0.5);
  Eigen::VectorXd xi(rows);
  for (int r = 0; r < rows; ++r) xi(r) = std::sin(6.0 * r / (rows - 1.0)) + 0.3 * r / (rows - 1.0);
  const double lambda = 1e-12;
  const Eigen::VectorXd w = pt::ridgeWeights(phi, xi, lambda);
  ASSERT_TRUE(w.allFinite());
  // Oracle: the ridge solution from the SVD of Phi, V diag(s / (s^2 + lambda)) U' xi.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(phi, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  const Eigen::VectorXd ref =
      svd.matrixV() * (sv.array() / (sv.array().square() + lambda)).matrix().asDiagonal() * (svd.matrixU().transpose() * xi);
  const double cond = sv(0) * sv(0) / (sv(m - 1) * sv(m - 1) + lambda);
  EXPECT_GT(cond, 1e12);
  const Eigen::MatrixXd normal = phi.transpose() * phi + lambda * Eigen::MatrixXd::Identity(m, m);
  const Eigen::VectorXd naive = normal.inverse() * (phi.transpose() * xi);  // what not to do
  const double err = (w - ref).norm() / ref.norm(), naiveErr = (naive - ref).norm() / ref.norm();
  std::printf("cond %.3g, relative weight error: QR %.3g, naive inverse %.3g; fit RMS QR %.3g naive %.3g\n", cond, err,
              naiveErr, rms(phi * w - xi), rms(phi * naive - xi));
  EXPECT_LT(err, 1e-3);
  EXPECT_GT(naiveErr, 100.0 * err);
  EXPECT_LE(rms(phi * w - xi), rms(phi * ref - xi) * 1.01 + 1e-12);
}

TEST(Ridge, RecoversExactWeightsAndStatisticsOfKnownDemos) {
  const int m = 12, d = 6;
  std::mt19937 rng(4);
  std::normal_distribution<double> g(0.0, 1.0);
  pt::Spec spec = pt::parseSpecText("set t\nsample_rate_hz 50\nbasis 12\ncov_floor 1e-6\nonset_speed 0.01\n"
                                    "trajectory x 0 m\ntrajectory y 1 m\ntrajectory z 2 m\nhand x y z\ntask a f1 f2\n",
                                    "mem.spec");
  std::vector<Eigen::MatrixXd> demos;
  std::vector<Eigen::MatrixXd> truth;  // m x 3 per demo
  std::vector<std::string> names;
  std::vector<double> durations;
  for (int i = 0; i < d; ++i) {
    const int rows = 100 + 15 * i;
    Eigen::MatrixXd w(m, 3);
    for (int c = 0; c < m; ++c)
      for (int n = 0; n < 3; ++n) w(c, n) = 0.5 * c / (m - 1.0) * (n + 1) + 0.02 * g(rng);
    const Eigen::MatrixXd phi = pt::basisMatrix(rows, m, spec.basis_width);
    demos.push_back(phi * w);
    truth.push_back(w);
    names.push_back("demo" + std::to_string(i));
    durations.push_back((rows - 1) / 50.0);
  }
  const pt::TrainedTask t = pt::trainTask("a", demos, spec, names);
  double mean = 0;
  for (double x : durations) mean += x / d;
  EXPECT_NEAR(t.mean_duration, mean, 1e-12);
  for (int i = 0; i < d; ++i) EXPECT_NEAR(t.alphas[std::size_t(i)], durations[std::size_t(i)] / mean, 1e-12);
  for (int n = 0; n < 3; ++n) {
    Eigen::VectorXd mu = Eigen::VectorXd::Zero(m);
    for (const auto& w : truth) mu += w.col(n) / d;
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(m, m);
    for (const auto& w : truth) cov += (w.col(n) - mu) * (w.col(n) - mu).transpose() / d;
    cov.diagonal().array() += 1e-6;
    EXPECT_LE((t.mean[std::size_t(n)] - mu).cwiseAbs().maxCoeff(), 1e-7);
    EXPECT_LE((t.cov[std::size_t(n)] - cov).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_EQ(t.cov[std::size_t(n)], t.cov[std::size_t(n)].transpose());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(t.cov[std::size_t(n)]).eigenvalues().minCoeff(), 0.0);
    Eigen::VectorXd b(m);
    prescient::promp::evaluateBasisDirect(0.4, spec.basis_width, b);
    EXPECT_NEAR(t.phase_std[std::size_t(n)](40), std::sqrt(b.dot(cov * b)), 1e-7);
  }
}

// Why the default width is the centre spacing 1/(m-1): on the real demos it
// reconstructs each hand coordinate within a few mm, while a quarter of it
// leaves ripples between the centres, and four times it makes the weights
// (the quantity the ProMP learns) oscillate far outside the data's range.
TEST(BasisWidth, DefaultIsJustifiedOnTheRealDemos) {
  PRESCIENT_REQUIRE_SHARED(dir, "demos/PutasideBox/p1.csv");
  const int m = 20;
  const double spacing = 1.0 / (m - 1);
  struct Result { double fit = 0, weightRatio = 0; };
  auto evaluate = [&](double width) {
    Result res;
    for (int i = 1; i <= 10; ++i) {
      const std::string name = "p" + std::to_string(i) + ".csv";
      const pt::Demo demo = pt::readDemo(fs::path(dir).parent_path().string() + "/" + name, name);
      for (int col : {70, 71, 72, 98, 99, 100}) {
        const Eigen::VectorXd xi = demo.rows.col(col);
        const Eigen::MatrixXd phi = pt::basisMatrix(int(xi.size()), m, width);
        const Eigen::VectorXd w = pt::ridgeWeights(phi, xi, 1e-12);
        res.fit = std::max(res.fit, rms(phi * w - xi));
        const double range = xi.maxCoeff() - xi.minCoeff();
        res.weightRatio = std::max(res.weightRatio, (w.array() - xi.mean()).abs().maxCoeff() / range);
      }
    }
    return res;
  };
  const Result narrow = evaluate(0.25 * spacing), chosen = evaluate(prescient::promp::defaultBasisWidth(m)),
               wide = evaluate(4.0 * spacing);
  EXPECT_NEAR(prescient::promp::defaultBasisWidth(m), spacing, 1e-15);
  EXPECT_LT(chosen.fit, 0.006) << "worst RMS reconstruction (m)";
  EXPECT_GT(narrow.fit, 2.0 * chosen.fit);
  EXPECT_LT(chosen.weightRatio, 2.0);
  EXPECT_GT(wide.weightRatio, 10.0 * chosen.weightRatio);
  std::printf("width 0.25d: fit %.4f m, weights %.1f x range; 1d: %.4f, %.1f; 4d: %.4f, %.1f\n", narrow.fit,
              narrow.weightRatio, chosen.fit, chosen.weightRatio, wide.fit, wide.weightRatio);
}

void expectSpecError(const std::string& text, const std::string& needle) {
  try {
    (void)pt::parseSpecText(text, "x.spec");
    ADD_FAILURE() << "no error for: " << text;
  } catch (const CodegenError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Spec, ErrorsNameFileAndLine) {
  const std::string head = "set s\nsample_rate_hz 60\nbasis 10\ntrajectory x 0 m\n";
  expectSpecError(head + "task a p1.csv\n", "x.spec:5: task 'a' needs at least 2 demonstrations");
  expectSpecError(head + "colour blue\n", "x.spec:5: unknown directive 'colour'");
  expectSpecError(head + "basis 1\n", "x.spec:5: basis must be at least 2");
  expectSpecError(head + "ridge nan\n", "x.spec:5: ridge: not a finite number");
  expectSpecError(head + "hand x y z\ntask a p p\n", "x.spec:5: hand coordinate 'y' is not a trajectory");
  expectSpecError("sample_rate_hz 60\nbasis 10\ntrajectory x 0 m\ntask a p q\n", "missing 'set'");
  const pt::Spec ok = pt::parseSpecText(head + "# comment\ntask a p q r  # trailing\n", "x.spec");
  EXPECT_EQ(ok.tasks.at(0).demos.size(), 3u);
  EXPECT_NEAR(ok.basis_width, 1.0 / 9.0, 1e-15);
  EXPECT_EQ(ok.max_observations, 120);
}

TEST(Spec, AlphaGridAndOnsetWindow) {
  const std::string head = "set s\nsample_rate_hz 60\nbasis 10\ntrajectory x 0 m\n";
  expectSpecError(head + "alpha_grid 1\n", "x.spec:5: alpha_grid needs at least 2 values");
  expectSpecError(head + "alpha_grid 5 1.5\n", "x.spec:5: alpha_grid margin must be in [0, 1)");
  expectSpecError(head + "alpha_grid\n", "x.spec:5: alpha_grid needs <n> [<margin>]");
  expectSpecError(head + "onset_window -0.1\n", "x.spec:5: onset_window must be in [0, 10] seconds");
  const pt::Spec ok = pt::parseSpecText(head + "alpha_grid 7 0.1\nonset_window 0.1\ntask a p q\n", "x.spec");
  EXPECT_EQ(ok.alpha_grid, 7);
  EXPECT_DOUBLE_EQ(ok.alpha_margin, 0.1);
  EXPECT_DOUBLE_EQ(ok.onset_window, 0.1);
}

// F13: every numeric field is range-checked (codegen/promp/README.md, "Ranges"),
// the set must be a usable identifier, and the emitted objects are bounded.
TEST(Spec, EveryNumericFieldIsRangeChecked) {
  const std::string head = "set s\nsample_rate_hz 60\nbasis 10\ntrajectory x 0 m\ntask a p q\n";
  // The reported inputs: 1e300 Hz made kMaxObservations = INT_MIN, 'set int' a keyword namespace,
  // 'horizon 10000000' a 1.6 GB object; all used to be accepted.
  expectSpecError("set s\nsample_rate_hz 1e300\nbasis 10\ntrajectory x 0 m\ntask a p q\n", "x.spec:2: sample_rate_hz must be in [1, 10000]");
  expectSpecError("set int\nsample_rate_hz 60\nbasis 10\ntrajectory x 0 m\ntask a p q\n", "x.spec:1: set name must be a C++ identifier that is not a keyword");
  expectSpecError(head + "horizon 10000000\n", "x.spec:6: horizon must be in [1, 100000]");
  // Each field: just outside its range fails on its line, the bound itself is accepted.
  struct Field {
    std::string directive, below, above, lowest, highest;
  };
  const std::vector<Field> fields = {
      {"sample_rate_hz", "0.5", "10001", "1", "10000"},
      {"basis", "1", "201", "2", "200"},
      {"basis_width", "0", "10.5", "1e-9", "10"},
      {"ridge", "-1", "2e6", "0", "1e6"},
      {"cov_floor", "0", "2e6", "1e-12", "1e6"},
      {"std_samples", "1", "10002", "2", "10001"},
      {"max_observations", "1", "100001", "2", "100000"},
      {"horizon", "0", "100001", "1", "100000"},
      {"onset_speed", "0", "2e6", "1e-9", "1e6"},
      {"onset_window", "-0.1", "10.5", "0", "10"},
      {"alpha_grid", "1", "1001", "2", "1000"},
      {"header", "-1", "1001", "0", "1000"},
  };
  for (const Field& f : fields) {
    expectSpecError(head + f.directive + " " + f.below + "\n", "x.spec:6: " + f.directive);
    expectSpecError(head + f.directive + " " + f.above + "\n", "x.spec:6: " + f.directive);
    for (const std::string& v : {f.lowest, f.highest}) {
      try {
        (void)pt::parseSpecText(head + f.directive + " " + v + "\n", "x.spec");
      } catch (const CodegenError& e) {
        ADD_FAILURE() << f.directive << " " << v << ": " << e.what();
      }
    }
  }
  expectSpecError("set s\nsample_rate_hz 60\nbasis 10\ntrajectory x 100001 m\ntask a p q\n", "x.spec:4: column must be in [0, 100000]");
  expectSpecError("set s\nsample_rate_hz 60\nbasis 10\ntrajectory x 0 m\"s\ntask a p q\n", "x.spec:4: unit must be printable ASCII");
  for (const char* bad : {"namespace", "3d", "a__b", "_Big", "new"})
    expectSpecError(std::string("set ") + bad + "\nsample_rate_hz 60\nbasis 10\ntrajectory x 0 m\ntask a p q\n", "x.spec:1: set name");
}

TEST(Spec, EmittedObjectsAreBounded) {
  // In range field by field, too large together: the engine (trajectories x horizon, ...)
  // and the primitive set (tasks x trajectories x basis^2) are each at most 16 MiB.
  std::string many = "set s\nsample_rate_hz 60\nbasis 20\nhorizon 100000\n";
  for (int i = 0; i < 20; ++i) many += "trajectory x" + std::to_string(i) + " " + std::to_string(i) + " m\n";
  expectSpecError(many + "task a p q\n", "the engine would take");
  std::string wide = "set s\nsample_rate_hz 60\nbasis 200\n";
  for (int i = 0; i < 60; ++i) wide += "trajectory x" + std::to_string(i) + " " + std::to_string(i) + " m\n";
  expectSpecError(wide + "task a p q\n", "the primitive set would take");
  // The committed Multiple Tasks sizes are far inside: 9 tasks, 20 trajectories, 25 basis functions.
  EXPECT_LT(pt::primitiveSetBytes(9, 20, 25, 10, 101), pt::kMaxTableBytes / 10);
  EXPECT_LT(pt::engineBytes(9, 20, 25, 10, 200, 100), pt::kMaxTableBytes / 10);
  // The byte count is that of the real aggregate.
  using Sizes = prescient::promp::PrimitiveSizes<3, 4, 5, 6, 7, 8, 9>;
  const double exact = double(sizeof(prescient::promp::PrimitiveSet<Sizes>));
  EXPECT_NEAR(pt::primitiveSetBytes(3, 4, 5, 6, 7), exact, 8.0) << "padding at most";
}

// F10: a non-finite number names the spec, the task, the trajectory and the entry.
TEST(Emit, NonFiniteNumbersNameFileAndElement) {
  pt::TrainedSet s;
  s.spec_path = "specs/a.spec";
  s.name = "a";
  s.basis = 2;
  s.basis_width = 1.0;
  s.sample_rate_hz = 50;
  s.std_samples = 2;
  s.max_observations = 2;
  s.horizon = 1;
  s.max_alphas = 2;
  s.trajectories = {{"x", 0, "m"}};
  pt::TrainedTask t;
  t.name = "reach";
  t.line = 7;
  t.mean_duration = 1.0;
  t.alphas = {0.9, 1.1};
  t.mean = {Eigen::Vector2d(0.1, 0.2)};
  t.cov = {Eigen::Matrix2d::Identity()};
  t.phase_std = {Eigen::Vector2d(0.1, 0.1)};
  s.tasks = {t};
  EXPECT_NO_THROW((void)pt::emitHeader(s, ""));
  auto error = [](const pt::TrainedSet& bad) -> std::string {
    try {
      (void)pt::emitHeader(bad, "");
    } catch (const CodegenError& e) {
      return e.what();
    }
    return "(no error)";
  };
  pt::TrainedSet a = s;
  a.tasks[0].mean[0](1) = std::nan("");
  EXPECT_EQ(error(a), "specs/a.spec:7: task 'reach' / trajectory 'x': mean_weights[1]: cannot emit a non-finite number (nan)");
  pt::TrainedSet b = s;
  b.tasks[0].cov[0](1, 0) = INFINITY;
  EXPECT_EQ(error(b), "specs/a.spec:7: task 'reach' / trajectory 'x': cov_weights (row-major)[2]: cannot emit a non-finite number (inf)");
  pt::TrainedSet c = s;
  c.tasks[0].alphas[1] = -INFINITY;
  EXPECT_EQ(error(c), "specs/a.spec:7: task 'reach': alphas[1]: cannot emit a non-finite number (-inf)");
  pt::TrainedSet d = s;
  d.sample_rate_hz = std::nan("");
  EXPECT_EQ(error(d), "specs/a.spec: sample_rate_hz: cannot emit a non-finite number (nan)");
  // Names that could not be emitted safely are refused by the emitter too.
  pt::TrainedSet e = s;
  e.trajectories[0].unit = "m\"; int injected; //";
  EXPECT_NE(error(e).find("specs/a.spec: trajectory"), std::string::npos) << error(e);
  pt::TrainedSet f = s;
  f.name = "int";
  EXPECT_NE(error(f).find("not a usable C++ identifier"), std::string::npos) << error(f);
}

TEST(Training, AlphaGridSpansTheDemosSpeedsWithTheMargin) {
  // Three demos of 2, 2.5 and 3 s: alphas 0.8, 1, 1.2; a 5-value grid with a
  // 10 % margin runs evenly from 0.72 to 1.32.
  pt::Spec spec = pt::parseSpecText("set t\nsample_rate_hz 50\nbasis 8\nonset_speed 0.01\nalpha_grid 5 0.1\n"
                                    "trajectory x 0 m\nhand x x x\ntask a f1 f2 f3\n",
                                    "mem.spec");
  std::vector<Eigen::MatrixXd> demos;
  for (int rows : {101, 126, 151}) {
    Eigen::MatrixXd y(rows, 1);
    for (int r = 0; r < rows; ++r) y(r, 0) = 0.5 * double(r) / double(rows - 1);  // steady, always above onset speed
    demos.push_back(y);
  }
  const pt::TrainedTask t = pt::trainTask("a", demos, spec, {"f1", "f2", "f3"});
  ASSERT_EQ(t.alphas.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(t.alphas[std::size_t(i)], 0.72 + 0.15 * i, 1e-12) << i;
}

TEST(Training, WindowedMotionRangeIgnoresNoiseAtRest) {
  // 1 s still with 0.1 mm noise, a 2 s ramp of 10 cm/s, 1 s still, at 100 Hz:
  // per-sample speeds of the noise exceed 2 cm/s, a 0.1 s window's do not.
  std::mt19937 rng(8);
  std::normal_distribution<double> g(0.0, 1e-4);
  Eigen::MatrixXd y(401, 3);
  for (int r = 0; r < 401; ++r) {
    const double t = r / 100.0, p = t < 1 ? 0 : (t < 3 ? 0.1 * (t - 1) : 0.2);
    for (int c = 0; c < 3; ++c) y(r, c) = p + g(rng);
  }
  const pt::MotionRange perSample = pt::motionRange(y, {0, 1, 2}, 100.0, 0.02, "d");
  const pt::MotionRange windowed = pt::motionRange(y, {0, 1, 2}, 100.0, 0.02, "d", 0.1);
  EXPECT_LT(perSample.first, 90) << "the noise is too weak to show anything";
  EXPECT_NEAR(windowed.first, 100, 10);  // the ramp starts at row 100
  EXPECT_NEAR(windowed.last, 300, 10);
}

// ---- the `prescient-codegen promp` command ---------------------------------

struct Cli : ::testing::Test {
  void SetUp() override {
    dir = fs::temp_directory_path() / ("promp_cli_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  void write(const std::string& name, const std::string& text) { std::ofstream(dir / name) << text; }
  std::string demo(int rows, double speed) {
    std::ostringstream o;
    o.precision(17);
    for (int r = 0; r < rows; ++r) {
      const double v = double(r) / (rows - 1);
      o << 0.1 + speed * v << "," << 0.2 * std::sin(3 * v) << "," << 1.0 - 0.5 * v * v << "," << r << "\n";
    }
    return o.str();
  }
  void writeGood() {
    write("a.spec", "set demo_set\nsample_rate_hz 50\nbasis 8\nstd_samples 11\nmax_observations 60\nhorizon 10\n"
                    "trajectory x 0 m\ntrajectory y 1 m\ntrajectory z 2 m\nhand x y z\ntask reach d1.csv d2.csv d3.csv\n");
    write("d1.csv", demo(120, 0.5));
    write("d2.csv", demo(140, 0.6));
    write("d3.csv", demo(100, 0.45));
  }
  int run(const std::string& args, std::string& err) {
    const std::string cmd = std::string(PRESCIENT_CODEGEN_EXE) + " promp " + args + " >" + (dir / "out.txt").string() +
                            " 2>" + (dir / "err.txt").string();
    const int rc = std::system(cmd.c_str());
    std::ifstream in(dir / "err.txt");
    std::stringstream ss;
    ss << in.rdbuf();
    err = ss.str();
    return rc;
  }
  void expectFailure(const std::string& needle) {
    std::string err;
    EXPECT_NE(run("--spec " + (dir / "a.spec").string() + " --out " + (dir / "gen").string(), err), 0);
    EXPECT_NE(err.find(needle), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_FALSE(fs::exists(dir / "gen")) << "nothing may be written";
  }
  fs::path dir;
};

TEST_F(Cli, WritesDeterministicPortableTables) {
  writeGood();
  std::string err;
  ASSERT_EQ(run("--spec " + (dir / "a.spec").string() + " --out " + (dir / "gen").string(), err), 0) << err;
  const std::string first = prescient::codegen::readFile((dir / "gen/promp_tables.hpp").string());
  fs::create_directories(dir / "elsewhere");
  for (const char* f : {"d1.csv", "d2.csv", "d3.csv"}) fs::copy(dir / f, dir / "elsewhere" / f);
  ASSERT_EQ(run("--spec " + (dir / "a.spec").string() + " --data-root " + (dir / "elsewhere").string() + " --out " +
                    (dir / "gen2").string(),
                err),
            0)
      << err;
  const std::string second = prescient::codegen::readFile((dir / "gen2/promp_tables.hpp").string());
  EXPECT_EQ(first, second) << "same inputs elsewhere must give the same bytes";
  EXPECT_EQ(first.find(dir.string()), std::string::npos) << "no absolute paths in the output";
  EXPECT_NE(first.find("// Input: d2.csv"), std::string::npos);
  EXPECT_NE(first.find("inline constexpr int kBasis = 8;"), std::string::npos);
  EXPECT_NE(first.find("inline constexpr int kMaxAlphas = 3;"), std::string::npos);
}

TEST_F(Cli, MissingDemonstration) {
  writeGood();
  fs::remove(dir / "d2.csv");
  expectFailure("a.spec:11: demonstration 'd2.csv' not found");
}

TEST_F(Cli, RaggedRow) {
  writeGood();
  write("d3.csv", demo(100, 0.45) + "1,2,3\n");
  expectFailure("d3.csv:101: ragged row: 3 columns, row 1 (line 1) has 4");
}

TEST_F(Cli, NaNValue) {
  writeGood();
  std::string d = demo(100, 0.45);
  d.replace(d.find('\n') + 1, 0, "0.1,nan,1,1\n");
  write("d1.csv", d);
  expectFailure("d1.csv:2: column 1: non-finite value 'nan'");
}

TEST_F(Cli, FewerThanTwoDemonstrations) {
  writeGood();
  write("a.spec", "set demo_set\nsample_rate_hz 50\nbasis 8\ntrajectory x 0 m\ntask reach d1.csv\n");
  expectFailure("a.spec:5: task 'reach' needs at least 2 demonstrations");
}

TEST_F(Cli, ColumnOutOfRange) {
  writeGood();
  write("a.spec", "set demo_set\nsample_rate_hz 50\nbasis 8\ntrajectory x 0 m\ntrajectory w 9 m\ntask reach d1.csv d2.csv\n");
  expectFailure("d1.csv:1: column 9 of trajectory 'w' is out of range (rows have 4 columns)");
}

TEST_F(Cli, OutOfRangeSpecFailsWithoutOutput) {
  writeGood();
  write("a.spec", "set demo_set\nsample_rate_hz 1e300\nbasis 8\ntrajectory x 0 m\ntask reach d1.csv d2.csv\n");
  expectFailure("a.spec:2: sample_rate_hz must be in [1, 10000], got 1e300");
  write("a.spec", "set int\nsample_rate_hz 50\nbasis 8\ntrajectory x 0 m\ntask reach d1.csv d2.csv\n");
  expectFailure("a.spec:1: set name must be a C++ identifier that is not a keyword or reserved: 'int'");
  write("a.spec", "set demo_set\nsample_rate_hz 50\nbasis 8\nhorizon 10000000\ntrajectory x 0 m\ntask reach d1.csv d2.csv\n");
  expectFailure("a.spec:4: horizon must be in [1, 100000], got 10000000");
}

TEST_F(Cli, KeepsPreviousOutputOnFailure) {
  writeGood();
  std::string err;
  ASSERT_EQ(run("--spec " + (dir / "a.spec").string() + " --out " + (dir / "gen").string(), err), 0) << err;
  const std::string before = prescient::codegen::readFile((dir / "gen/promp_tables.hpp").string());
  write("d1.csv", "1,2,3,4\n1,2\n");
  EXPECT_NE(run("--spec " + (dir / "a.spec").string() + " --out " + (dir / "gen").string(), err), 0);
  EXPECT_EQ(prescient::codegen::readFile((dir / "gen/promp_tables.hpp").string()), before);
}

TEST_F(Cli, RegeneratesTheCommittedPutasideBoxTablesByteForByte) {
  PRESCIENT_REQUIRE_SHARED(p1, "demos/PutasideBox/p1.csv");
  const std::string src = PRESCIENT_SOURCE_DIR;
  std::string err;
  ASSERT_EQ(run("--spec " + src + "/codegen/promp/specs/putaside_box.spec --data-root " +
                    fs::path(p1).parent_path().string() + " --out " + (dir / "gen").string(),
                err),
            0)
      << err;
  EXPECT_EQ(prescient::codegen::readFile((dir / "gen/promp_tables.hpp").string()),
            prescient::codegen::readFile(src + "/generated/prescient/putaside_box/promp_tables.hpp"))
      << "generated/prescient/putaside_box is stale: regenerate it (see codegen/promp/README.md)";
}

// The host's one CSV reader (host/common/csv.hpp): every message names the
// file, the line, the column (from 0) and its header name, and what is wrong.
std::string csvError(const std::string& text, int header_rows, std::size_t min_rows = 1) {
  prescient::codegen::CsvOptions o;
  o.header_rows = header_rows;
  o.min_rows = min_rows;
  try {
    (void)prescient::codegen::parseNumericCsv(text, "t.csv", o);
  } catch (const CodegenError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(NumericCsv, EveryErrorNamesFileLineColumnAndWhat) {
  EXPECT_EQ(csvError("a[m],b[m]\n1,2\n3,nan\n", 1), "t.csv:3: column 1 'b[m]': non-finite value 'nan'");
  EXPECT_EQ(csvError("1,2\n3, x\n", 0), "t.csv:2: column 1: not a number: 'x'");
  EXPECT_EQ(csvError("1,2\n3,0x10\n", 0), "t.csv:2: column 1: not a number: '0x10'");
  EXPECT_EQ(csvError("1,1e999\n", 0), "t.csv:1: column 1: out of the range of a double: '1e999'");
  EXPECT_EQ(csvError("1,2\n3,\n", 0), "t.csv:2: column 1: not a number: ''");
  EXPECT_EQ(csvError("1,2\n\n3,4\n", 0), "t.csv:2: empty row");
  EXPECT_EQ(csvError("1,2\n3\n", 0), "t.csv:2: ragged row: 1 columns, row 1 (line 1) has 2");
  EXPECT_EQ(csvError("", 1), "t.csv:1: empty file (no header)");
  EXPECT_EQ(csvError("x\n", 2), "t.csv:1: the file ends within its 2 header rows");
  EXPECT_EQ(csvError("1,2\n", 0, 2), "t.csv:1: 1 data rows, at least 2 needed");
  // N1 (fuzz_training_csv): a header with fewer names than the rows have columns.
  EXPECT_EQ(csvError("a\n1,2\n", 1), "t.csv:2: ragged row: 2 columns, the header (line 1) has 1");
}

TEST(NumericCsv, ReadsBlanksPlusSignsAndCarriageReturnsExactly) {
  const prescient::codegen::NumericCsv c =
      prescient::codegen::parseNumericCsv("free text\nx,y\r\n +1.5 ,-2e-3\r\n0.1,3\n", "t.csv", {2, 1, {}});
  ASSERT_EQ(c.rows(), 2u);
  ASSERT_EQ(c.columns, 2u);
  EXPECT_EQ(c.header, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(c.at(0, 0), 1.5);
  EXPECT_EQ(c.at(0, 1), -2e-3);
  EXPECT_EQ(c.at(1, 0), 0.1);  // round-trip exact (from_chars)
  EXPECT_EQ(c.lines, (std::vector<int>{3, 4}));
}

}  // namespace
