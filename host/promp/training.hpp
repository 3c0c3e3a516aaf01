#pragma once
// Host-side ProMP training (S13-S16): spec parsing, demonstration CSVs,
// ridge regression of the weights, weight statistics, and the emitter of
// generated/<set>/promp_tables.hpp. Throws codegen::CodegenError with one line
// naming the file and line on bad input.
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace prescient::promp::training {

struct TrajectorySpec {
  std::string name;
  int column = 0;    // 0-based column in the demonstration CSV
  std::string unit;  // "m", "deg", ...
};

struct TaskSpec {
  std::string name;
  std::vector<std::string> demos;  // as written in the spec (relative)
  int line = 0;                    // spec line, for messages
};

/// The training spec. Line-based text format, one directive per line, '#'
/// starts a comment (see codegen/promp/README.md):
///   set <identifier>               output namespace / folder name
///   sample_rate_hz <hz>            demonstration sample rate
///   basis <m>                      number of RBFs (S13)
///   basis_width <w>|default        RBF std in phase units (default 1/(m-1))
///   ridge <lambda>                 S15 regulariser (default 1e-12)
///   cov_floor <eps>                added to Sigma_w's diagonal (default 1e-6, units^2)
///   std_samples <S>                phases at which the learned std is tabulated (default 101)
///   max_observations <O>           engine capacity for the S17/S18 window (default 2 x rate)
///   horizon <H>                    engine horizon (default 100)
///   onset_speed <v>                hand speed (units/s) that starts/ends a demo's motion (default 0.1)
///   alpha_grid <n> [<margin>]      S_alpha_k (S18): n values evenly from (1 - margin) min to
///                                  (1 + margin) max of the demos' alphas, instead of the demos'
///                                  alphas themselves (default: those; a task with few demos
///                                  otherwise only knows a few speeds)
///   onset_window <s>               the speed is |p(r) - p(r - w)| / w over this window (seconds;
///                                  default 0: one sample). A window keeps sensor noise from
///                                  triggering the onset; the runtime must use the same one.
///   header <rows>                  header lines at the top of every demo (default 0); with 1,
///                                  each trajectory's column header must be <name>[<unit>]
///   trajectory <name> <column> <unit>   one per trajectory, in order (N of them)
///   hand <x-name> <y-name> <z-name>     a hand's coordinates (at most 2 hands)
///   task <name> <demo.csv> <demo.csv> ...   at least 2 demos; paths relative to the
///                                           spec's folder or to --data-root
struct Spec {
  std::string path;  // the spec file as opened
  std::string name;
  double sample_rate_hz = 0.0;
  int basis = 0;
  double basis_width = 0.0;  // 0: default
  double ridge = 1e-12;
  double cov_floor = 1e-6;
  int std_samples = 101;
  int max_observations = 0;  // 0: default
  int horizon = 100;
  int header_rows = 0;  // 'header <rows>': header lines to skip (hil/common/demo_csv.hpp files have 1)
  double onset_speed = 0.1;
  double onset_window = 0.0;  ///< seconds; 0: one sample
  int alpha_grid = 0;         ///< > 0: S_alpha is this many values spanning the demos' alphas (+ margin); 0: the demos' alphas
  double alpha_margin = 0.0;
  std::vector<TrajectorySpec> trajectories;
  std::vector<int> hand_dims;  // groups of 3 trajectory indices
  std::vector<TaskSpec> tasks;
};

Spec parseSpec(const std::string& path);
Spec parseSpecText(const std::string& text, const std::string& path);

/// A demonstration CSV (no header, comma-separated, all rows the same width,
/// every field a finite number).
struct Demo {
  std::string name;  // portable name (as in the spec)
  std::string sha256;
  Eigen::MatrixXd rows;  // rows x columns
};
Demo readDemo(const std::string& path, const std::string& name, int header_rows = 0,
              std::vector<std::string>* header = nullptr);

/// First and last row of the motion. With a window of w = max(1, round(window
/// x rate)) rows the hand speed over rows [r, r + w] is |p(r + w) - p(r)| x
/// rate / w (max over hands); the motion runs from the start r of the first
/// window faster than onset_speed to the end r + w of the last one. Throws when never.
struct MotionRange {
  int first = 0;
  int last = 0;
};
MotionRange motionRange(const Eigen::MatrixXd& y, const std::vector<int>& hand_dims, double rate,
                        double onset_speed, const std::string& what, double window = 0.0);

/// The trajectories (columns) of a demo, rows x N. Throws naming the demo when a column is out of range.
Eigen::MatrixXd selectTrajectories(const Demo& d, const Spec& spec);

/// Phi (R x m) for phases v_r = r / (R - 1) (S13).
Eigen::MatrixXd basisMatrix(int rows, int m, double width);

/// (S15) w = argmin |Phi w - xi|^2 + lambda |w|^2, by QR of [Phi; sqrt(lambda) I]
/// (the normal matrix Phi'Phi + lambda I is never formed nor inverted).
Eigen::VectorXd ridgeWeights(const Eigen::MatrixXd& phi, const Eigen::VectorXd& xi, double lambda);

struct TrainedTask {
  std::string name;
  int line = 0;                         // the spec's 'task' line (0: unknown), for messages
  double mean_duration = 0.0;            // s
  std::vector<double> alphas;           // per demo: duration / mean duration
  std::vector<Eigen::VectorXd> mean;    // per trajectory, m
  std::vector<Eigen::MatrixXd> cov;     // per trajectory, m x m
  std::vector<Eigen::VectorXd> phase_std;  // per trajectory, S
};

struct TrainedSet {
  std::string spec_path;  // the spec (for messages; may be empty)
  std::string name;
  int basis = 0;
  double basis_width = 0.0;
  double sample_rate_hz = 0.0;
  int std_samples = 0;
  int max_observations = 0;
  int horizon = 0;
  int max_alphas = 0;
  std::vector<TrajectorySpec> trajectories;
  std::vector<int> hand_dims;
  std::vector<TrainedTask> tasks;
};

/// Trains one task from its demonstrations (each rows x N, already selected).
TrainedTask trainTask(const std::string& name, const std::vector<Eigen::MatrixXd>& demos, const Spec& spec,
                      const std::vector<std::string>& demo_names);

/// Loads every demo of the spec (relative to data_root, or the spec's folder
/// when empty) and trains all tasks. `inputs` receives the hashed input list.
struct LoadedTask {
  std::string name;
  std::vector<Demo> demos;
};
std::vector<LoadedTask> loadDemos(const Spec& spec, const std::string& data_root);
TrainedSet trainSet(const Spec& spec, const std::vector<LoadedTask>& loaded);

/// The header generated/<set>/promp_tables.hpp, deterministic bytes. Throws
/// CodegenError naming the spec, the task, the trajectory and the table entry
/// of a non-finite number, and for a name that could not be emitted safely.
std::string emitHeader(const TrainedSet& set, const std::string& banner_text);

/// Bounds of the spec (codegen/promp/README.md, "Ranges"): the generated
/// kSet and the engine's size-dependent storage must each fit in this many bytes.
inline constexpr double kMaxTableBytes = 16.0 * 1024 * 1024;
/// Bytes of promp::PrimitiveSet<Sizes> and of the promp::Engine<Sizes> arrays
/// whose size depends on the spec (observations, horizon, covariances); a
/// lower bound of sizeof(Engine), which also holds a few fixed-size members.
double primitiveSetBytes(int tasks, int trajectories, int basis, int max_alphas, int std_samples);
double engineBytes(int tasks, int trajectories, int basis, int max_alphas, int max_observations, int horizon);

}  // namespace prescient::promp::training
