#pragma once
// The run-time ProMP engine: onset, recognition (S17), time modulation (S18),
// conditioning (S19-S23) and anticipation (S24-S26) on a generated primitive
// set, with divergence detection for the fall-back (S29). Fixed-size, no heap,
// no exceptions; the caller owns the engine (it is large: keep it static).
//
// Bounded work per observe() (K tasks, N trajectories, m basis, A = |S_alpha|):
//   always:      K basis evaluations + K N m multiply-adds            (S17 distance)
//   recognising: + K A basis evaluations + K A N m multiply-adds       (S18 distances)
//                (also while an early prediction's task is provisional; once the
//                task is fixed and alpha^ is still re-estimated: A of each)
//                With lazyAlphaSums (off by default) only the (task, alpha) sums
//                near the best are kept current; the others lag behind and are
//                caught up from the stored observations when a choice could
//                need them (see argminAlpha(): the same choices, bit for bit).
//                Worst case of one choice: every lagging sum caught up, K A x
//                its lag residuals; on the 41 Multiple Tasks test motions half
//                the S18 work in all, but a worse peak (docs/BENCHMARKS.md, "Tick cost").
//   onset:       two pushes; the onset window's other observations (at most
//                kRecent - 2) one per later observe(), all of them before a
//                (task, alpha) is chosen
//   a restart (new task or alpha^): N m^2 copies, then the stored observations
//                are conditioned catchUpPerObservation per observe()
//   at recognition (once): + N m^2 copies, then as predicting
//   predicting:  + (1 + catchUpPerObservation) x (1 basis + N x 4 m^2)  (S19-S23)
//                + 1 basis + 6 m for the divergence test                  (S29)
// query(): (1 + H) basis evaluations + (1 + H) N m multiply-adds; with
//   Horizon::kOnDemand (1 + H) basis evaluations + N m, and N m per horizon
//   column when it is first read.
#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "prescient/promp/basis.hpp"
#include "prescient/promp/conditioning.hpp"
#include "prescient/promp/primitive_set.hpp"
#include "prescient/promp/status.hpp"

namespace prescient::promp {

template <class Sizes>
class Engine {
 public:
  static constexpr int K = Sizes::kTasks;
  static constexpr int N = Sizes::kTrajectories;
  static constexpr int M = Sizes::kBasis;
  static constexpr int A = Sizes::kMaxAlphas;
  static constexpr int S = Sizes::kStdSamples;
  static constexpr int O = Sizes::kMaxObservations;
  static constexpr int H = Sizes::kHorizon;

  using Set = PrimitiveSet<Sizes>;
  using Vector = Eigen::Matrix<double, N, 1>;
  using Weights = Eigen::Matrix<double, M, 1>;
  using Covariance = Eigen::Matrix<double, M, M>;
  using Means = Eigen::Matrix<double, M, N>;  // column n: weights of trajectory n
  using HorizonBlock = Eigen::Matrix<double, N, H>;

  struct Settings {
    double onsetSpeed = 0.10;          ///< hand speed (m/s) whose first crossing starts a motion
    double onsetWindowSeconds = 0.0;   ///< speeds are displacements over this window (the trainer's onset_window); 0: since the previous observation
    double endSpeed = 0.05;            ///< hand speed (m/s) below which the hand counts as still
    double endStillSeconds = 0.5;      ///< still this long (and phase >= 1 when predicting) ends the motion
    double recognitionSeconds = 1.0;   ///< T_obs of S17/S18: observations up to t* = this, about n_obs
    double maxMeanDistance = 0.10;     ///< S17 mean |y - Phi mu| per sample (units of y) above which no task is close enough
    double fallbackMargin = 0.05;      ///< S29: Delta sigma = learned std + this margin (m)
    int catchUpPerObservation = 8;     ///< stored observations conditioned per observe() after recognition
    Vector observationStd = Vector::Constant(0.02);  ///< sqrt(Sigma*_y) per trajectory (S20); 2 cm: best of 2 mm-5 cm on the PutasideBox leave-one-out
    // Extensions of the paper's single recognition at T_obs. The defaults are
    // the paper's method; controller::defaultPrompSettings() turns them on.
    double earlySeconds = -1.0;          ///< >= 0: predict from this t* on with the provisional best (task, alpha), re-selected at every observation until recognitionSeconds fixes the task; < 0: off
    double earlyMinDisplacement = 0.01;  ///< ... once some hand is this far (m) from where it was at the onset
    double alphaUpdateSeconds = 0.0;     ///< after recognition alpha^ is re-estimated (S18 on the growing window) until this t*; 0: never
    double switchHysteresis = 0.05;      ///< a new task or alpha must beat the current one's distance by this fraction
    bool normalisedDistance = false;     ///< S17/S18 residuals in units of the learned per-phase std + observationStd, not raw units of y
    bool jointAlpha = false;             ///< (task, alpha) = argmin of the S18 distances over both, not the task by S17 first
    bool posteriorDivergence = false;    ///< S29 against the conditioned prediction (its std) instead of the learned prior
    // Work, not results: the S18 sums far from the best are left behind and
    // caught up only when a choice could depend on them (the same choices and
    // the same sums, bit for bit, as false: tests/promp/test_engine.cpp and
    // tests/controller/controller_test.cpp compare both). Off by default: on
    // the 41 Multiple Tasks test motions it halves the S18 work (115k vs 212k
    // residuals) but a choice's forced catch-up raises the worst tick (261 vs
    // 180 residuals; docs/BENCHMARKS.md, "Tick cost").
    bool lazyAlphaSums = false;
    double lazyAlphaRatio = 1.5;  ///< a sum stays current while <= this x the best sum at the last choice
    int lazyAlphaBudget = 64;     ///< S18 residuals per observe() / idle() call: past it the current sums wait too (caught up by later calls, or by a choice that needs them)
  };

  /// How query() fills the horizon.
  enum class Horizon : std::uint8_t {
    kAll,       ///< every column at once (H matrix-vector products)
    kOnDemand,  ///< none yet: column(h) computes column h the first time it is read, from the
                ///< query's snapshot of the conditioned means (the same arithmetic, so the same
                ///< bits as kAll); a caller that reads a few samples per query saves the rest
  };

  struct Prediction {
    Vector command;         ///< y at the queried time (S24-S26), or the delayed reference when not predicting
    HorizonBlock horizon;   ///< column h: y at queried time + (h + 1) * step (Horizon::kOnDemand: read it through column(h))
    double time = 0.0;      ///< operator time of `command` (s)
    double step = 0.0;      ///< horizon spacing (s)
    double phase = 0.0;     ///< phase of `command`, clamped to [0, 1]
    bool predicted = false; ///< false: command/horizon hold the last observation (delayed reference)
    bool phaseClamped = false;  ///< some queried phase was beyond 1 and clamped

    /// Column h (0 <= h < H) of the horizon, computed now if the query left it
    /// for later (Horizon::kOnDemand): one N x m matrix-vector product, once.
    typename HorizonBlock::ConstColXpr column(int h) noexcept {
      if (h < 0) h = 0;  // (never: callers index 0 .. H - 1)
      if (h > H - 1) h = H - 1;
      if (!ready[h]) {
        // (S24) per sample, as query(Horizon::kAll) computes it.
        horizon.col(h).noalias() = meansByRow * phi.col(h);
        ready[h] = true;
      }
      return static_cast<const HorizonBlock&>(horizon).col(h);
    }

    // The query's state for the horizon (filled by query()).
    Eigen::Matrix<double, N, M> meansByRow = Eigen::Matrix<double, N, M>::Zero();  ///< mu^', N x m column-major: each sample is m axpys over the N outputs
    Eigen::Matrix<double, M, H> phi = Eigen::Matrix<double, M, H>::Zero();         ///< column h: Phi at the phase of horizon column h
    bool ready[H] = {};  ///< horizon column h computed
  };

  struct Counters {
    std::uint32_t rejectedNonFinite = 0;
    std::uint32_t ignoredStale = 0;
    std::uint32_t phaseClamped = 0;  ///< observations past phase 1: flagged, not conditioned
    std::uint32_t conditioned = 0;   ///< observations conditioned on (each over all N)
    std::uint32_t motions = 0;
    std::uint32_t recognised = 0;
    std::uint32_t unrecognised = 0;  ///< motions with no task close enough (stayed delayed)
    std::uint32_t fallbacks = 0;     ///< S29 divergences
    std::uint32_t reselections = 0;  ///< provisional task or alpha^ changed (conditioning restarted)
    std::uint32_t late = 0;          ///< late (out-of-order) observations used (S17/S18 sums, S19-S23)
    std::uint32_t lateIgnored = 0;   ///< late observations from before the motion's start, or with no motion under way
    std::uint32_t alphaResiduals = 0;  ///< S18 residuals evaluated (work counter: lazyAlphaSums saves these)
  };

  /// Binds the tables (which must outlive the engine) and the settings; resets the state.
  [[nodiscard]] Status init(const Set& set, const Settings& settings) noexcept {
    initialised_ = false;
    if (!validSet(set) || !validSettings(settings)) return Status::kInvalidArgument;
    set_ = &set;
    settings_ = settings;
    for (int n = 0; n < N; ++n) obsVariance_(n) = settings.observationStd(n) * settings.observationStd(n);
    counters_ = Counters{};
    restartTimeline();
    initialised_ = true;
    return Status::kOk;
  }

  /// The operator's time line changed (the link started a new epoch: a clock
  /// step it did not correct): the motion under way and the recent
  /// observations are forgotten; the next observation starts afresh (onset
  /// detection, S17-S18). Counters are kept.
  void restartTimeline() noexcept {
    resetMotion();
    mode_ = Mode::kIdle;
    hasLast_ = false;
    lastTime_ = 0.0;
    lastY_.setZero();
    recentHead_ = -1;
    recentCount_ = 0;
  }

  /// One observation y(t - tau_f), stamped with the operator time (s).
  [[nodiscard]] Status observe(double operatorTime, const Vector& y) noexcept {
    if (!initialised_) return Status::kNotInitialised;
    workLeft_ = settings_.lazyAlphaSums ? settings_.lazyAlphaBudget : INT32_MAX;
    if (!std::isfinite(operatorTime) || !y.allFinite()) {
      ++counters_.rejectedNonFinite;
      return Status::kRejectedNonFinite;
    }
    if (hasLast_ && !(operatorTime > lastTime_)) {
      ++counters_.ignoredStale;
      return Status::kIgnoredStale;
    }
    if (!hasLast_) {
      hasLast_ = true;
      lastTime_ = operatorTime;
      lastY_ = y;
      remember(operatorTime, y);
      return Status::kOk;
    }
    const double dt = operatorTime - lastTime_;
    int from = -1;  // recent observation the speed is measured from
    const double speed = windowSpeed(operatorTime, y, from);
    switch (mode_) {
      case Mode::kIdle:
        if (from >= 0 && speed > settings_.onsetSpeed) startMotion(operatorTime, y, from);  // onset: t0 = the window's start
        break;
      case Mode::kRecognising: {
        const double tStar = operatorTime - t0_;
        drainOnset(1);
        push(tStar, y);
        const bool still = updateStill(speed, dt);
        if (tStar >= settings_.recognitionSeconds || obsCount_ == O) {
          recognise();
        } else if (settings_.earlySeconds >= 0.0 && tStar >= settings_.earlySeconds && onsetLeft_ == 0 && moved(y)) {
          if (reselect(true)) {  // provisional (task, alpha): predicting before T_obs
            mode_ = Mode::kPredicting;
            catchUp();
          }
        } else if (still) {
          mode_ = Mode::kIdle;
        }
        break;
      }
      case Mode::kPredicting: {
        const double tStar = operatorTime - t0_;
        drainOnset(1);
        // Observations are stored while the task or alpha^ may still change
        // (a change re-conditions them all); afterwards only S17 runs on.
        const bool updating = obsCount_ < O && (!final_ || tStar < settings_.alphaUpdateSeconds);
        if (updating) push(tStar, y);
        else accumulateDistance(tStar, y);  // keep the S17 distance running
        if (final_ && diverged(tStar, y)) {  // (S29)
          ++counters_.fallbacks;
          mode_ = Mode::kDelayed;
          break;
        }
        bool restarted = false;
        if (!final_ && (tStar >= settings_.recognitionSeconds || obsCount_ == O)) {
          restarted = recognise();
          if (mode_ != Mode::kPredicting) break;
        } else if (updating) {
          restarted = reselect(!final_);
        }
        if (!restarted) condition(tStar, y);  // a restart re-conditions every stored observation, this one included
        catchUp();
        if (updateStill(speed, dt) && tStar >= duration_) mode_ = Mode::kIdle;
        break;
      }
      case Mode::kDelayed:
        if (updateStill(speed, dt)) mode_ = Mode::kIdle;
        break;
    }
    lastTime_ = operatorTime;
    lastY_ = y;
    remember(operatorTime, y);
    return Status::kOk;
  }

  /// An observation older than the newest one (overtaken by jitter). Gaussian
  /// conditioning (S19-S23) commutes and the S17/S18 distances are sums, so
  /// it counts as if it had come in order: stored and added to the sums while
  /// (task, alpha) may change, conditioned on when predicting. It takes no
  /// part in the time-ordered decisions (onset, stillness, S29 divergence).
  /// Bounded work as observe() for one observation.
  [[nodiscard]] Status observeLate(double operatorTime, const Vector& y) noexcept {
    if (!initialised_) return Status::kNotInitialised;
    workLeft_ = settings_.lazyAlphaSums ? settings_.lazyAlphaBudget : INT32_MAX;
    if (!std::isfinite(operatorTime) || !y.allFinite()) {
      ++counters_.rejectedNonFinite;
      return Status::kRejectedNonFinite;
    }
    if (hasLast_ && operatorTime > lastTime_) return observe(operatorTime, y);  // not late after all
    const double tStar = operatorTime - t0_;
    if ((mode_ != Mode::kRecognising && mode_ != Mode::kPredicting) || !(tStar >= 0.0)) {
      ++counters_.lateIgnored;
      return Status::kIgnoredStale;
    }
    ++counters_.late;
    if (mode_ == Mode::kRecognising) {
      push(tStar, y);
      return Status::kOk;
    }
    const bool updating = obsCount_ < O && (!final_ || lastTime_ - t0_ < settings_.alphaUpdateSeconds);
    if (updating) push(tStar, y);
    else accumulateDistance(tStar, y);
    condition(tStar, y);  // stored after the pending backlog: not in it, conditioned now
    return Status::kOk;
  }
  [[nodiscard]] Status observeLateNs(std::int64_t operatorTimeNs, const Vector& y) noexcept {
    return observeLate(double(operatorTimeNs) * 1e-9, y);
  }

  /// Spare work for a tick with no observation (the caller's choice, e.g. every
  /// other 10 ms tick at 50 Hz packets): one of the onset window's pending
  /// pushes and one catch-up batch, so observation ticks carry less. Changes
  /// when, never what, the engine computes (the sums and updates commute).
  void idle() noexcept {
    if (!initialised_) return;
    workLeft_ = settings_.lazyAlphaSums ? settings_.lazyAlphaBudget : INT32_MAX;
    if (mode_ == Mode::kRecognising || mode_ == Mode::kPredicting) {
      drainOnset(1);
      advanceLagging();
    }
    if (mode_ == Mode::kPredicting) catchUp();
  }

  /// Reads (one load per 64-byte line) the tables and state the next
  /// observe()/query() will use, so they are in the cache when it comes: for
  /// idle time before a tick (a real-time loop's wake-up ahead of its
  /// deadline). Changes nothing; returns a digest only so the loads stay.
  /// Recognising: every task's mean weights and learned std; predicting: the
  /// task's, and the conditioned posterior; always the engine object itself.
  std::uint64_t warm() const noexcept {
    std::uint64_t d = touchLines(this, sizeof(*this));
    if (!initialised_) return d;
    if (mode_ == Mode::kPredicting && task_ >= 0) {
      d += touchLines(&set_->meanWeights[task_][0][0], sizeof(set_->meanWeights[0]));
      d += touchLines(&set_->phaseStd[task_][0][0], sizeof(set_->phaseStd[0]));
    } else {
      d += touchLines(&set_->meanWeights[0][0][0], sizeof(set_->meanWeights));
      if (settings_.normalisedDistance) d += touchLines(&set_->phaseStd[0][0][0], sizeof(set_->phaseStd));
    }
    return d;
  }
  static std::uint64_t touchLines(const void* p, std::size_t bytes) noexcept {
    const volatile unsigned char* c = static_cast<const unsigned char*>(p);
    std::uint64_t d = 0;
    for (std::size_t i = 0; i < bytes; i += 64) d += c[i];
    return d;
  }

  /// Same, with the operator time stamp in nanoseconds.
  [[nodiscard]] Status observeNs(std::int64_t operatorTimeNs, const Vector& y) noexcept {
    return observe(double(operatorTimeNs) * 1e-9, y);
  }

  /// Fills `out` with y at operator time `time` and the H samples after it,
  /// `step` seconds apart (S24-S26: time = t* + tau_f + tau_b^ in operator time).
  /// When not predicting, every sample is the last observation (delayed reference).
  /// With Horizon::kOnDemand the horizon's columns are computed when read
  /// (Prediction::column()), the same values.
  [[nodiscard]] Status query(double time, double step, Prediction& out, Horizon fill = Horizon::kAll) noexcept {
    if (!initialised_) return Status::kNotInitialised;
    if (!std::isfinite(time) || !std::isfinite(step) || step < 0.0) return Status::kInvalidArgument;
    out.time = time;
    out.step = step;
    out.phaseClamped = false;
    if (mode_ != Mode::kPredicting) {
      out.predicted = false;
      out.phase = 0.0;
      out.command = lastY_;
      out.horizon = lastY_.replicate(1, H);
      for (int h = 0; h < H; ++h) out.ready[h] = true;
      return Status::kOk;
    }
    out.predicted = true;
    const double v = (time - t0_) / duration_;
    out.phaseClamped = v > 1.0;
    out.phase = v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
    evaluateBasis(v, set_->basisWidth, phi_);
    out.command.noalias() = muHat_.transpose() * phi_;  // (S24) y = Phi(t) mu^
    const double vEnd = (time + double(H) * step - t0_) / duration_;
    if (vEnd > 1.0) out.phaseClamped = true;
    evaluateBasisSeries((time + step - t0_) / duration_, step / duration_, set_->basisWidth, out.phi);
    out.meansByRow = muHat_.transpose();  // N x m column-major: each sample is m axpys over the N outputs
    for (int h = 0; h < H; ++h) out.ready[h] = false;
    // (S24) per sample (Prediction::column()). Not one (N x m)(m x H) product:
    // Eigen's GEMM path allocates its blocking buffers on the stack with alloca
    // (unbounded stack, refused by toolchain/stack-usage.sh) and is no cheaper here.
    if (fill == Horizon::kAll)
      for (int h = 0; h < H; ++h) (void)out.column(h);
    return Status::kOk;
  }

  /// query() at the last observation's time + `ahead`.
  [[nodiscard]] Status queryAhead(double ahead, double step, Prediction& out, Horizon fill = Horizon::kAll) noexcept {
    return query(lastTime_ + ahead, step, out, fill);
  }

  Mode mode() const noexcept { return mode_; }
  /// Recognised task k^ (S17), -1 before recognition.
  int task() const noexcept { return task_; }
  /// Time modulation alpha^ (S18): duration = alpha^ x mean duration; 0 before recognition.
  double alpha() const noexcept { return alpha_; }
  int alphaIndex() const noexcept { return alphaIndex_; }
  /// S17 distance sum of task k over the observations of this motion so far.
  double distance(int k) const noexcept { return (k >= 0 && k < K) ? distance_[k] : 0.0; }
  /// That sum divided by (observations x N): mean |y - Phi mu| per sample.
  double meanDistance(int k) const noexcept {
    return distanceSamples_ > 0 ? distance(k) / (double(distanceSamples_) * N) : 0.0;
  }
  int observationsInMotion() const noexcept { return distanceSamples_; }
  /// S18 distance sum of (task k, alpha index a) so far; with lazyAlphaSums it
  /// may lag behind (alphaSumCurrent() false), then a lower bound of the sum.
  double alphaDistance(int k, int a) const noexcept { return (k >= 0 && k < K && a >= 0 && a < A) ? alphaDistance_[k][a] : 0.0; }
  bool alphaSumCurrent(int k, int a) const noexcept {
    return k >= 0 && k < K && a >= 0 && a < A && alphaDone_[k][a] >= alphaPushes_;
  }
  /// Operator time of the motion's start t0 (s).
  double motionStart() const noexcept { return t0_; }
  /// Expected duration alpha^ x mean duration (s) of the recognised task.
  double motionDuration() const noexcept { return duration_; }
  double lastObservationTime() const noexcept { return lastTime_; }
  /// Stored observations not yet conditioned after recognition.
  int backlog() const noexcept { return mode_ == Mode::kPredicting ? pendingNext_ + 1 : 0; }
  /// True once the task is fixed (T_obs reached); false while an early prediction's task is provisional.
  bool taskFinal() const noexcept { return final_; }
  const Means& conditionedMeans() const noexcept { return muHat_; }
  const Covariance& conditionedCovariance(int n) const noexcept { return sigmaHat_[n]; }
  const Counters& counters() const noexcept { return counters_; }
  const Settings& settings() const noexcept { return settings_; }

 private:
  // The benchmarks reach observe()'s building blocks through this (bench/ and
  // tests/ only, engine_access.hpp there; not part of the API).
  friend struct EngineAccess;
  using TaskMeans = Eigen::Map<const Eigen::Matrix<double, N, M, Eigen::RowMajor>>;

  static bool validSet(const Set& s) noexcept {
    if (!(s.basisWidth > 0.0) || !std::isfinite(s.basisWidth)) return false;
    if (s.handCount < 0 || 3 * s.handCount > kMaxHandCoordinates) return false;
    for (int i = 0; i < 3 * s.handCount; ++i)
      if (s.handDims[i] < 0 || s.handDims[i] >= N) return false;
    for (int k = 0; k < K; ++k) {
      if (!(s.meanDuration[k] > 0.0) || !std::isfinite(s.meanDuration[k])) return false;
      if (s.alphaCount[k] < 1 || s.alphaCount[k] > A) return false;
      for (int a = 0; a < s.alphaCount[k]; ++a)
        if (!(s.alphas[k][a] > 0.0) || !std::isfinite(s.alphas[k][a])) return false;
    }
    return true;
  }

  static bool validSettings(const Settings& s) noexcept {
    return s.onsetSpeed > 0.0 && s.endSpeed >= 0.0 && s.endStillSeconds >= 0.0 && s.recognitionSeconds > 0.0 &&
           s.maxMeanDistance > 0.0 && s.fallbackMargin >= 0.0 && s.catchUpPerObservation >= 0 &&
           s.observationStd.allFinite() && (s.observationStd.array() > 0.0).all() && std::isfinite(s.earlySeconds) &&
           s.onsetWindowSeconds >= 0.0 && s.onsetWindowSeconds <= 10.0 &&
           s.earlyMinDisplacement >= 0.0 && s.alphaUpdateSeconds >= 0.0 && s.switchHysteresis >= 0.0 &&
           s.switchHysteresis < 1.0 && s.lazyAlphaRatio >= 1.0 && std::isfinite(s.lazyAlphaRatio) &&
           s.lazyAlphaBudget >= 0;
  }

  void resetMotion() noexcept {
    obsCount_ = 0;
    onsetLeft_ = 0;
    onsetSlot_ = 0;
    pendingNext_ = -1;
    final_ = false;
    distanceSamples_ = 0;
    alphaPushes_ = 0;
    alphaBound_ = HUGE_VAL;  // no choice yet: every sum current
    for (int k = 0; k < K; ++k) {
      distance_[k] = 0.0;
      for (int a = 0; a < A; ++a) {
        alphaDistance_[k][a] = 0.0;
        alphaDone_[k][a] = 0;
      }
    }
    task_ = -1;
    alphaIndex_ = -1;
    alpha_ = 0.0;
    duration_ = 1.0;
    stillTime_ = 0.0;
  }

  /// Hand displacement from `from` to y: the largest over the hands (all
  /// trajectories when the set names no hand).
  template <class F>
  double handDisplacement(const Vector& y, const Eigen::MatrixBase<F>& from) const noexcept {
    if (set_->handCount == 0) return (y - from).norm();
    double best = 0.0;
    for (int h = 0; h < set_->handCount; ++h) {
      double s2 = 0.0;
      for (int i = 0; i < 3; ++i) {
        const int d = set_->handDims[3 * h + i];
        s2 += (y(d) - from(d)) * (y(d) - from(d));
      }
      if (s2 > best) best = s2;
    }
    return std::sqrt(best);
  }

  /// Ring of the last kRecent accepted observations (for the windowed speed
  /// and to hand a motion its observations from the window's start).
  void remember(double t, const Vector& y) noexcept {
    recentHead_ = (recentHead_ + 1) % kRecent;
    recentT_[recentHead_] = t;
    recentY_.col(recentHead_) = y;
    if (recentCount_ < kRecent) ++recentCount_;
  }
  /// Ring slot of the i-th newest remembered observation (0: the newest).
  int recentSlot(int i) const noexcept { return (recentHead_ - i + kRecent) % kRecent; }

  /// Hand speed at (t, y) over the newest remembered observation at least
  /// onsetWindowSeconds older (the previous one when the window is 0); `from`
  /// gets its age index (-1 and speed 0 when none is old enough yet).
  double windowSpeed(double t, const Vector& y, int& from) const noexcept {
    from = -1;
    for (int i = 0; i < recentCount_; ++i) {
      const int slot = recentSlot(i);
      const double age = t - recentT_[slot];
      if (age >= settings_.onsetWindowSeconds && age > 0.0) {
        from = i;
        return handDisplacement(y, recentY_.col(slot)) / age;
      }
    }
    return 0.0;
  }

  bool updateStill(double speed, double dt) noexcept {
    stillTime_ = speed < settings_.endSpeed ? stillTime_ + dt : 0.0;
    return stillTime_ >= settings_.endStillSeconds;
  }

  /// Onset at (time, y), measured from the remembered observation `from`
  /// (age index): t0 is that observation's time, and it and every newer one
  /// are the motion's first observations.
  void startMotion(double time, const Vector& y, int from) noexcept {
    resetMotion();
    ++counters_.motions;
    t0_ = recentT_[recentSlot(from)];
    mode_ = Mode::kRecognising;
    push(0.0, recentY_.col(recentSlot(from)));
    // The window's other observations join one per later observe() (their sums
    // commute), so the onset costs two pushes, not the whole window at once.
    onsetLeft_ = from;
    onsetSlot_ = from > 0 ? recentSlot(from - 1) : 0;
    push(time - t0_, y);
  }

  /// Pushes up to `count` of the onset window's observations not pushed yet (oldest first).
  void drainOnset(int count) noexcept {
    for (; count > 0 && onsetLeft_ > 0; --count, --onsetLeft_) {
      push(recentT_[onsetSlot_] - t0_, recentY_.col(onsetSlot_));
      onsetSlot_ = (onsetSlot_ + 1) % kRecent;
    }
  }

  /// (S17) + (S18): stores the observation and adds |y - Phi mu| to every task's
  /// distance at its mean duration and at every alpha of S_alpha_k.
  ///
  /// The sums add the observations in push order, which is also their storage
  /// order (obsY_, obsT_): sum (k, a) holds the first alphaDone_[k][a] pushes.
  /// A sum behind alphaPushes_ is lazy: a lower bound of its eager value
  /// (every residual is >= 0), caught up from storage in the same order (so
  /// to the same bits) when argminAlpha() needs it. While a sum is current it
  /// stays current if it is the chosen pair's, or lazyAlphaSums is off, or it
  /// is within lazyAlphaRatio x the best sum at the last choice.
  void push(double tStar, const Vector& y) noexcept {
    const bool stored = obsCount_ < O;
    if (stored) {
      obsY_.col(obsCount_) = y;
      obsT_[obsCount_] = tStar;
      ++obsCount_;
    }
    accumulateDistance(tStar, y);
    // Once the task is fixed only its alpha^ can still change: its S18 sums alone.
    const int kFrom = final_ ? task_ : 0, kTo = final_ ? task_ + 1 : K;
    const int before = alphaPushes_;
    ++alphaPushes_;
    for (int k = kFrom; k < kTo; ++k)
      for (int a = 0; a < set_->alphaCount[k]; ++a) {
        if (!stored) catchUpAlpha(k, a, before);  // (never on the 41 motions: O is not reached) no storage to catch up from later
        else if (alphaDone_[k][a] != before) continue;  // lagging: stays lazy
        else if (settings_.lazyAlphaSums && !(alphaDistance_[k][a] <= alphaBound_) && !(k == task_ && a == alphaIndex_))
          continue;  // far from the best: becomes lazy
        else if (workLeft_ <= 0 && !(k == task_ && a == alphaIndex_))
          continue;  // this call's budget is spent: waits for a later call (or a choice that needs it)
        alphaDistance_[k][a] += alphaResidual(k, a, tStar, y);  // (S18)
        ++alphaDone_[k][a];
      }
    advanceLagging();
  }

  /// Rows of the S18 sums that can still matter: all tasks until the task is
  /// fixed, then its own.
  int alphaRowsFrom() const noexcept { return final_ ? task_ : 0; }
  int alphaRowsTo() const noexcept { return final_ ? task_ + 1 : K; }

  /// Spare work: up to `budget` residuals into the lagging sums that are
  /// below alphaBound_ (those a later choice is the likeliest to need), the
  /// least first, so the catch-up a choice may force stays small. Changes
  /// when, never what, a sum adds (the same residuals in the same order).
  void advanceLagging() noexcept {
    if (!settings_.lazyAlphaSums) return;
    const int kFrom = alphaRowsFrom(), kTo = alphaRowsTo();
    while (workLeft_ > 0) {
      int bk = -1, ba = 0;
      for (int k = kFrom; k < kTo; ++k)
        for (int a = 0; a < set_->alphaCount[k]; ++a)
          if (alphaDone_[k][a] < alphaPushes_ && alphaDone_[k][a] < obsCount_ && alphaDistance_[k][a] <= alphaBound_ &&
              (bk < 0 || alphaDistance_[k][a] < alphaDistance_[bk][ba]))
            bk = k, ba = a;
      if (bk < 0) return;
      while (workLeft_ > 0 && alphaDone_[bk][ba] < alphaPushes_ && alphaDone_[bk][ba] < obsCount_ && alphaDistance_[bk][ba] <= alphaBound_)
        catchUpAlpha(bk, ba, alphaDone_[bk][ba] + 1);
    }
  }

  /// (S18) residual of observation (tStar, y) at alpha index a of task k.
  template <class Y>
  double alphaResidual(int k, int a, double tStar, const Eigen::MatrixBase<Y>& y) noexcept {
    ++counters_.alphaResiduals;
    --workLeft_;
    return residual(k, tStar / (set_->alphas[k][a] * set_->meanDuration[k]), y);
  }

  /// Adds the stored observations sum (k, a) is missing, up to push `upTo`
  /// (exclusive; always stored: an observation that cannot be stored first
  /// brings every sum up to date), in push order.
  void catchUpAlpha(int k, int a, int upTo) noexcept {
    if (upTo > obsCount_) upTo = obsCount_;  // (never: see above; keeps the storage index in range)
    for (int& i = alphaDone_[k][a]; i < upTo; ++i)
      alphaDistance_[k][a] += alphaResidual(k, a, obsT_[i], obsY_.col(i));
  }

  /// (S18) the first (k, a) in row order with the least sum over tasks
  /// [kFrom, kTo): exactly the eager argmin. The least sum is caught up while
  /// it is a lagging one; once the least is current, every other sum is >= it
  /// (a lagging sum only grows) and every earlier one is > it, so no other
  /// pair can win or tie ahead of it. Sets the bound of the current sums.
  /// A lagging least is only caught up until it is no longer the least (a
  /// partial catch-up often settles it). Each pass either makes a sum current
  /// or leaves it above another's value, so the passes are bounded by the
  /// residuals the sums lack (at most K A O).
  void argminAlpha(int kFrom, int kTo, int& bk, int& ba) noexcept {
    for (long pass = 0; pass <= long(K) * A * (O + 1); ++pass) {
      bk = kFrom;
      ba = 0;
      double second = HUGE_VAL;  // least value but the least's (first in row order on ties)
      for (int k = kFrom; k < kTo; ++k)
        for (int a = 0; a < set_->alphaCount[k]; ++a) {
          if (k == kFrom && a == 0) continue;
          if (alphaDistance_[k][a] < alphaDistance_[bk][ba]) {
            second = alphaDistance_[bk][ba];
            bk = k, ba = a;
          } else if (alphaDistance_[k][a] < second) {
            second = alphaDistance_[k][a];
          }
        }
      if (alphaDone_[bk][ba] >= alphaPushes_) break;
      // Past `second` (or tied with it: then row order decides, so re-check) it may lose the lead.
      while (alphaDone_[bk][ba] < alphaPushes_ && alphaDistance_[bk][ba] < second) catchUpAlpha(bk, ba, alphaDone_[bk][ba] + 1);
      if (alphaDone_[bk][ba] < alphaPushes_ && alphaDistance_[bk][ba] == second) catchUpAlpha(bk, ba, alphaDone_[bk][ba] + 1);
    }
    alphaBound_ = settings_.lazyAlphaRatio * alphaDistance_[bk][ba];
  }

  void accumulateDistance(double tStar, const Vector& y) noexcept {
    for (int k = 0; k < K; ++k) distance_[k] += residual(k, tStar / set_->meanDuration[k], y);  // (S17)
    ++distanceSamples_;
  }

  /// |y - Phi(v) mu_k| summed over the trajectories; with normalisedDistance
  /// each term is divided by the learned std at phase v plus observationStd.
  /// The S17/S18 residuals are the engine's hot loop (K (1 + A) of them per
  /// push while recognising): phi and the prediction live in locals, not in
  /// members, so the compiler keeps them in registers instead of reloading
  /// them around every store (members may alias the tables' reads): ~40 %
  /// fewer instructions per residual, the same arithmetic (docs/BENCHMARKS.md, "Tick cost").
  double residual(int k, double v, const Vector& y) const noexcept {
    Weights phi;
    evaluateBasis(v, set_->basisWidth, phi);
    // pred = mu_k Phi: one fixed-size dot per trajectory over its contiguous
    // weights (the generic matrix-vector kernel costs ~3x more at 20 x 25).
    const double* w = &set_->meanWeights[k][0][0];
    Vector pred;
    for (int n = 0; n < N; ++n) pred(n) = Eigen::Map<const Weights>(w + n * M).dot(phi);
    if (!settings_.normalisedDistance) return (y - pred).cwiseAbs().sum();
    const PhaseSample p = phaseSample(v);
    const double* sd = set_->phaseStd[k][0];
    const Vector& obsStd = settings_.observationStd;
    double sum = 0.0;
    for (int n = 0; n < N; ++n, sd += S)
      sum += std::abs(y(n) - pred(n)) / (((1.0 - p.f) * sd[p.j] + p.f * sd[p.j + 1]) + obsStd(n));
    return sum;
  }

  /// Where phase v (clamped to [0, 1]) falls between the S learned-std samples.
  struct PhaseSample {
    int j;
    double f;
  };
  static PhaseSample phaseSample(double v) noexcept {
    const double x = (v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v)) * double(S - 1);
    int j = int(x);
    if (j > S - 2) j = S - 2;
    return {j, x - double(j)};
  }
  /// Learned std of trajectory n of task k at that phase (linear between samples).
  double learnedStd(int k, int n, PhaseSample p) const noexcept {
    const double* sd = set_->phaseStd[k][n];
    return (1.0 - p.f) * sd[p.j] + p.f * sd[p.j + 1];
  }

  /// Some hand is at least earlyMinDisplacement from where it was at the onset.
  bool moved(const Vector& y) const noexcept { return handDisplacement(y, obsY_.col(0)) >= settings_.earlyMinDisplacement; }

  /// (S17) + (S18) on the distances so far: the best task (when `task` is
  /// false, the current one) and its alpha.
  void bestPair(bool task, int& bk, int& ba) noexcept {
    if (task && settings_.jointAlpha) {
      argminAlpha(0, K, bk, ba);
      return;
    }
    bk = task ? 0 : task_;
    if (task)
      for (int k = 0; k < K; ++k)
        if (distance_[k] < distance_[bk]) bk = k;  // (S17) k^ = argmin_k
    argminAlpha(bk, bk + 1, bk, ba);  // (S18) alpha^ = argmin
  }

  double taskDistance(int k, int a) const noexcept {
    if (k < 0 || k >= K || a < 0 || a >= A) return 0.0;  // (never: k, a come from bestPair; keeps GCC's bounds analysis quiet for K = 1)
    return settings_.jointAlpha ? alphaDistance_[k][a] : distance_[k];
  }

  /// Re-selects (task, alpha) with hysteresis; on a change restarts the
  /// conditioning from the new prior. Returns true when it restarted. A
  /// candidate farther than maxMeanDistance is never adopted.
  bool reselect(bool task) noexcept {
    if (task_ >= 0) catchUpAlpha(task_, alphaIndex_, alphaPushes_);  // (a no-op: the chosen pair's sum stays current)
    int k, a;
    bestPair(task, k, a);
    if (meanDistance(k) > settings_.maxMeanDistance) return false;
    if (task_ >= 0) {
      const double keep = 1.0 - settings_.switchHysteresis;
      if (k == task_ && a == alphaIndex_) return false;
      if (k != task_ && !(taskDistance(k, a) < keep * taskDistance(task_, alphaIndex_))) return false;
      if (k == task_ && !(alphaDistance_[k][a] < keep * alphaDistance_[k][alphaIndex_])) return false;
      ++counters_.reselections;
    }
    adopt(k, a);
    return true;
  }

  /// Prior of (task k, alpha index a); every stored observation pending (catchUp()).
  void adopt(int k, int a) noexcept {
    task_ = k;
    alphaIndex_ = a;
    alpha_ = set_->alphas[k][a];
    duration_ = alpha_ * set_->meanDuration[k];
    for (int n = 0; n < N; ++n) {
      muHat_.col(n) = Eigen::Map<const Weights>(&set_->meanWeights[k][n][0]);
      sigmaHat_[n] = Eigen::Map<const Eigen::Matrix<double, M, M, Eigen::RowMajor>>(&set_->covWeights[k][n][0]);
    }
    pendingNext_ = obsCount_ - 1;
  }

  /// Recognition at T_obs (S17, S18): fixes the task. Returns true when the
  /// conditioning restarted (a new task or alpha).
  bool recognise() noexcept {
    drainOnset(onsetLeft_);  // every observation counts before a choice
    int best, bestA;
    bestPair(true, best, bestA);
    if (meanDistance(best) > settings_.maxMeanDistance) {
      ++counters_.unrecognised;
      mode_ = Mode::kDelayed;  // no task close enough: stay delayed
      return false;
    }
    const bool restart = best != task_ || bestA != alphaIndex_;
    if (restart) adopt(best, bestA);
    final_ = true;
    ++counters_.recognised;
    mode_ = Mode::kPredicting;
    if (restart) catchUp();
    return restart;
  }

  /// Conditions up to catchUpPerObservation pending stored observations, the
  /// newest first (the Gaussian updates commute, so the order only changes
  /// which ones count while the backlog lasts: the recent ones matter most).
  void catchUp() noexcept {
    for (int i = 0; i < settings_.catchUpPerObservation && pendingNext_ >= 0; ++i, --pendingNext_)
      condition(obsT_[pendingNext_], obsY_.col(pendingNext_));
  }

  /// (S19)-(S23) on all N trajectories at t* (phase t*/(alpha^ T)).
  template <class Y>
  void condition(double tStar, const Eigen::MatrixBase<Y>& y) noexcept {
    const double v = tStar / duration_;
    if (v > 1.0) {  // past the motion's end: flagged, not conditioned
      ++counters_.phaseClamped;
      return;
    }
    evaluateBasis(v, set_->basisWidth, phi_);  // (S19) Phi at t*
    bool ok = true;
    for (int n = 0; n < N; ++n) {
      Weights mu = muHat_.col(n);
      ok = conditionScalar<M>(mu, sigmaHat_[n], phi_, y(n), obsVariance_(n), s_) && ok;
      muHat_.col(n) = mu;
    }
    if (ok) ++counters_.conditioned;
  }

  /// (S29) |y - Phi mu_w| > learned std + margin on any hand coordinate; with
  /// posteriorDivergence against the conditioned mean and its std instead.
  bool diverged(double tStar, const Vector& y) noexcept {
    double v = tStar / duration_;
    if (v > 1.0) v = 1.0;
    evaluateBasis(v, set_->basisWidth, phi_);
    if (settings_.posteriorDivergence) {
      for (int i = 0; i < 3 * set_->handCount; ++i) {
        const int d = set_->handDims[i];
        sigmaTimesPhi<M>(sigmaHat_[d], phi_, s_);
        const double std = std::sqrt(phi_.dot(s_) > 0.0 ? phi_.dot(s_) : 0.0);
        if (std::abs(y(d) - muHat_.col(d).dot(phi_)) > std + settings_.fallbackMargin) return true;
      }
      return false;
    }
    const PhaseSample p = phaseSample(v);
    for (int i = 0; i < 3 * set_->handCount; ++i) {
      const int d = set_->handDims[i];
      const double mean = Eigen::Map<const Weights>(&set_->meanWeights[task_][d][0]).dot(phi_);
      if (std::abs(y(d) - mean) > learnedStd(task_, d, p) + settings_.fallbackMargin) return true;
    }
    return false;
  }

  const Set* set_ = nullptr;
  Settings settings_{};
  Vector obsVariance_ = Vector::Ones();
  bool initialised_ = false;
  Mode mode_ = Mode::kIdle;
  Counters counters_{};

  bool hasLast_ = false;
  double lastTime_ = 0.0;
  Vector lastY_ = Vector::Zero();
  static constexpr int kRecent = 32;  ///< remembered observations: covers onsetWindowSeconds up to 32 observation periods
  double recentT_[kRecent] = {};
  Eigen::Matrix<double, N, kRecent> recentY_ = Eigen::Matrix<double, N, kRecent>::Zero();
  int recentHead_ = -1;
  int recentCount_ = 0;
  int onsetSlot_ = 0;  ///< ring slot of the next onset-window observation to push
  int onsetLeft_ = 0;  ///< onset-window observations not pushed yet
  double t0_ = 0.0;
  double stillTime_ = 0.0;

  Eigen::Matrix<double, N, O> obsY_ = Eigen::Matrix<double, N, O>::Zero();
  double obsT_[O] = {};
  int obsCount_ = 0;
  int pendingNext_ = -1;  ///< stored observations [0, pendingNext_] still to condition (newest first)
  bool final_ = false;    ///< task fixed (T_obs reached)

  double distance_[K] = {};
  double alphaDistance_[K][A] = {};
  int alphaDone_[K][A] = {};  ///< pushes included in alphaDistance_ (the first ones, in push order)
  int alphaPushes_ = 0;       ///< pushes so far this motion
  int workLeft_ = 0;          ///< S18 residuals left in this call's lazyAlphaBudget
  double alphaBound_ = HUGE_VAL;  ///< sums above it are left lazy (lazyAlphaRatio x the best at the last choice)
  int distanceSamples_ = 0;

  int task_ = -1;
  int alphaIndex_ = -1;
  double alpha_ = 0.0;
  double duration_ = 1.0;
  Means muHat_ = Means::Zero();
  Covariance sigmaHat_[N];

  Weights phi_ = Weights::Zero();
  Weights s_ = Weights::Zero();
};

}  // namespace prescient::promp
