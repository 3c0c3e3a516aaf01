#pragma once
// A trained ProMP set (training.hpp) as the runtime's tables
// (prescient/promp/primitive_set.hpp), in memory: what the emitter writes to
// generated/<set>/promp_tables.hpp, for the host tools that train and run in
// one process (the replay's one-task sets, the leave-one-out evaluation).
#include <string>

#include "common/output.hpp"
#include "prescient/promp/primitive_set.hpp"
#include "promp/training.hpp"

namespace prescient::promp::training {

/// Copies a trained set into the engine's table type; throws when the sizes differ.
template <class Sizes>
void fillSet(const TrainedSet& t, PrimitiveSet<Sizes>& s) {
  using codegen::CodegenError;
  if (int(t.tasks.size()) != Sizes::kTasks || int(t.trajectories.size()) != Sizes::kTrajectories ||
      t.basis != Sizes::kBasis || t.std_samples != Sizes::kStdSamples || t.max_alphas > Sizes::kMaxAlphas) {
    throw CodegenError("trained set '" + t.name + "' does not fit the compiled sizes (K " + std::to_string(t.tasks.size()) +
                       ", N " + std::to_string(t.trajectories.size()) + ", m " + std::to_string(t.basis) + ")");
  }
  s = PrimitiveSet<Sizes>{};
  s.basis_width = t.basis_width;
  s.hand_count = int(t.hand_dims.size() / 3);
  for (std::size_t i = 0; i < t.hand_dims.size(); ++i) s.hand_dims[i] = t.hand_dims[i];
  for (int k = 0; k < Sizes::kTasks; ++k) {
    const TrainedTask& task = t.tasks[std::size_t(k)];
    s.mean_duration[k] = task.mean_duration;
    s.alpha_count[k] = int(task.alphas.size());
    for (std::size_t a = 0; a < task.alphas.size(); ++a) s.alphas[k][a] = task.alphas[a];
    for (int n = 0; n < Sizes::kTrajectories; ++n) {
      for (int c = 0; c < Sizes::kBasis; ++c) {
        s.mean_weights[k][n][c] = task.mean[std::size_t(n)](c);
        for (int d = 0; d < Sizes::kBasis; ++d) s.cov_weights[k][n][c * Sizes::kBasis + d] = task.cov[std::size_t(n)](c, d);
      }
      for (int j = 0; j < Sizes::kStdSamples; ++j) s.phase_std[k][n][j] = task.phase_std[std::size_t(n)](j);
    }
  }
}

}  // namespace prescient::promp::training
