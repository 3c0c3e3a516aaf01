#pragma once
// The read-only tables of a set of ProMPs (one set = K tasks, each N
// independent 1-D ProMPs over m basis functions), as the trainer writes them
// into generated/<set>/promp_tables.hpp. Plain aggregate: the generated header
// makes it an `inline constexpr` object (no static constructors); tests fill
// one of any size at run time.

namespace prescient::promp {

/// Compile-time capacities of a primitive set and of the engine that runs it.
template <int Tasks, int Trajectories, int Basis, int MaxAlphas, int StdSamples, int MaxObservations,
          int Horizon>
struct PrimitiveSizes {
  static constexpr int kTasks = Tasks;                 ///< K
  static constexpr int kTrajectories = Trajectories;   ///< N (1-D ProMPs per task)
  static constexpr int kBasis = Basis;                 ///< m
  static constexpr int kMaxAlphas = MaxAlphas;         ///< capacity of each S_alpha_k (demos per task)
  static constexpr int kStdSamples = StdSamples;       ///< phases at which the learned std is tabulated
  static constexpr int kMaxObservations = MaxObservations;  ///< observations kept for S17/S18 (~1 s)
  static constexpr int kHorizon = Horizon;             ///< H samples after the command
  static_assert(Tasks >= 1 && Trajectories >= 1 && Basis >= 2 && MaxAlphas >= 1, "bad sizes");
  static_assert(StdSamples >= 2 && MaxObservations >= 2 && Horizon >= 1, "bad sizes");
};

/// Hand coordinates (x, y, z triples) used for onset detection and fall-back (S29).
inline constexpr int kMaxHandCoordinates = 6;

template <class Sizes>
struct PrimitiveSet {
  static constexpr int K = Sizes::kTasks;
  static constexpr int N = Sizes::kTrajectories;
  static constexpr int M = Sizes::kBasis;
  static constexpr int A = Sizes::kMaxAlphas;
  static constexpr int S = Sizes::kStdSamples;

  double basis_width;                      ///< RBF standard deviation in phase units (S13)
  int hand_count;                          ///< number of hands (0..2)
  int hand_dims[kMaxHandCoordinates];      ///< trajectory index of hand h's x, y, z at [3h..3h+2]
  double mean_duration[K];                 ///< mean demonstration duration (s)
  int alpha_count[K];                      ///< |S_alpha_k|
  double alphas[K][A];                    ///< S_alpha_k: demo duration / mean duration (S18)
  double mean_weights[K][N][M];            ///< mu_w (S16)
  double cov_weights[K][N][M * M];         ///< Sigma_w (S16), row-major, symmetric positive definite
  double phase_std[K][N][S];               ///< learned std of y_n at phase j/(S-1): sqrt(phi' Sigma_w phi)
};

}  // namespace prescient::promp
