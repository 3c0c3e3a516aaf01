#pragma once
// `prescient-qp --sequence FILE`: replays a QP-sequence file (docs/QP_SEQUENCE.md) through the
// runtime's solver, warm-started from QP to QP (reset where the motion changes), as the IK
// runs it, and prints the time per solve (median/p99/max), iterations (median/p99.9/max),
// heap allocations inside solve() and the largest KKT residuals.
#include <cstdint>
#include <string>

namespace prescient::qp::host {

struct SequenceOptions {
  std::uint64_t count = ~std::uint64_t{0};  // replay at most this many QPs (from the first)
  int repeat = 1;                           // passes over the sequence (timings pooled)
  bool cold = false;                        // no warm start
  int max_iterations = -1;                  // < 0: the file's (the recorder's), else default
};

/// Returns the exit code (0: every QP optimal, 3: some not optimal). Throws QpsError.
int replaySequence(const std::string& path, const SequenceOptions& options);

}  // namespace prescient::qp::host
