#pragma once
// The run-time ProMP engine: onset, recognition (S17), time modulation (S18),
// conditioning (S19-S23) and anticipation (S24-S26) on a generated primitive
// set, with divergence detection for the fall-back (S29). Fixed-size, no heap,
// no exceptions; the caller owns the engine (it is large: keep it static).
//
// Bounded work per observe() (K tasks, N trajectories, m basis, A = |S_alpha|):
//   always:      K basis evaluations + K N m multiply-adds            (S17 distance)
//   recognising: + K A basis evaluations + K A N m multiply-adds       (S18 distances)
//   at recognition (once): + N m^2 copies, then as predicting
//   predicting:  + (1 + catchUpPerObservation) x (1 basis + N x 4 m^2)  (S19-S23)
//                + 1 basis + 6 m for the divergence test                  (S29)
// query(): (1 + H) basis evaluations + (1 + H) N m multiply-adds.
#include <Eigen/Core>
#include <cmath>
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
    double endSpeed = 0.05;            ///< hand speed (m/s) below which the hand counts as still
    double endStillSeconds = 0.5;      ///< still this long (and phase >= 1 when predicting) ends the motion
    double recognitionSeconds = 1.0;   ///< T_obs of S17/S18: observations up to t* = this, about n_obs
    double maxMeanDistance = 0.10;     ///< S17 mean |y - Phi mu| per sample (units of y) above which no task is close enough
    double fallbackMargin = 0.05;      ///< S29: Delta sigma = learned std + this margin (m)
    int catchUpPerObservation = 8;     ///< stored observations conditioned per observe() after recognition
    Vector observationStd = Vector::Constant(0.02);  ///< sqrt(Sigma*_y) per trajectory (S20); 2 cm: best of 2 mm-5 cm on the PutasideBox leave-one-out
  };

  struct Prediction {
    Vector command;         ///< y at the queried time (S24-S26), or the delayed reference when not predicting
    HorizonBlock horizon;   ///< column h: y at queried time + (h + 1) * step
    double time = 0.0;      ///< operator time of `command` (s)
    double step = 0.0;      ///< horizon spacing (s)
    double phase = 0.0;     ///< phase of `command`, clamped to [0, 1]
    bool predicted = false; ///< false: command/horizon hold the last observation (delayed reference)
    bool phaseClamped = false;  ///< some queried phase was beyond 1 and clamped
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
  };

  /// Binds the tables (which must outlive the engine) and the settings; resets the state.
  [[nodiscard]] Status init(const Set& set, const Settings& settings) noexcept {
    initialised_ = false;
    if (!validSet(set) || !validSettings(settings)) return Status::kInvalidArgument;
    set_ = &set;
    settings_ = settings;
    for (int n = 0; n < N; ++n) obsVariance_(n) = settings.observationStd(n) * settings.observationStd(n);
    counters_ = Counters{};
    resetMotion();
    mode_ = Mode::kIdle;
    hasLast_ = false;
    lastTime_ = 0.0;
    lastY_.setZero();
    initialised_ = true;
    return Status::kOk;
  }

  /// One observation y(t - tau_f), stamped with the operator time (s).
  [[nodiscard]] Status observe(double operatorTime, const Vector& y) noexcept {
    if (!initialised_) return Status::kNotInitialised;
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
      return Status::kOk;
    }
    const double dt = operatorTime - lastTime_;
    const double speed = handSpeed(y) / dt;
    switch (mode_) {
      case Mode::kIdle:
        if (speed > settings_.onsetSpeed) startMotion(operatorTime, y);  // onset: t0 = previous sample
        break;
      case Mode::kRecognising: {
        const double tStar = operatorTime - t0_;
        push(tStar, y);
        if (tStar >= settings_.recognitionSeconds || obsCount_ == O) {
          recognise();
        } else if (updateStill(speed, dt)) {
          mode_ = Mode::kIdle;
        }
        break;
      }
      case Mode::kPredicting: {
        const double tStar = operatorTime - t0_;
        accumulateDistance(tStar, y);  // keep the S17 distance running
        if (diverged(tStar, y)) {      // (S29)
          ++counters_.fallbacks;
          mode_ = Mode::kDelayed;
          break;
        }
        condition(tStar, y);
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
    return Status::kOk;
  }

  /// Same, with the operator time stamp in nanoseconds.
  [[nodiscard]] Status observeNs(std::int64_t operatorTimeNs, const Vector& y) noexcept {
    return observe(double(operatorTimeNs) * 1e-9, y);
  }

  /// Fills `out` with y at operator time `time` and the H samples after it,
  /// `step` seconds apart (S24-S26: time = t* + tau_f + tau_b^ in operator time).
  /// When not predicting, every sample is the last observation (delayed reference).
  [[nodiscard]] Status query(double time, double step, Prediction& out) noexcept {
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
    evaluateBasisSeries((time + step - t0_) / duration_, step / duration_, set_->basisWidth, phiH_);
    meansByRow_ = muHat_.transpose();  // N x m column-major: each sample is m axpys over the N outputs
    for (int h = 0; h < H; ++h) out.horizon.col(h).noalias() = meansByRow_ * phiH_.col(h);  // (S24) per sample
    return Status::kOk;
  }

  /// query() at the last observation's time + `ahead`.
  [[nodiscard]] Status queryAhead(double ahead, double step, Prediction& out) noexcept {
    return query(lastTime_ + ahead, step, out);
  }

  /// Building blocks of observe(), public for benchmarks and tests only (they
  /// change the state without the state machine's checks):
  /// the S17 distance update of all K tasks for one observation at t* ...
  void stepRecognitionDistance(double tStar, const Vector& y) noexcept { accumulateDistance(tStar, y); }
  /// ... and the S19-S23 conditioning of all N trajectories (needs a recognised task).
  void stepCondition(double tStar, const Vector& y) noexcept {
    if (mode_ == Mode::kPredicting) condition(tStar, y);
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
  /// Operator time of the motion's start t0 (s).
  double motionStart() const noexcept { return t0_; }
  /// Expected duration alpha^ x mean duration (s) of the recognised task.
  double motionDuration() const noexcept { return duration_; }
  double lastObservationTime() const noexcept { return lastTime_; }
  /// Stored observations not yet conditioned after recognition.
  int backlog() const noexcept { return mode_ == Mode::kPredicting ? obsCount_ - backlogNext_ : 0; }
  const Means& conditionedMeans() const noexcept { return muHat_; }
  const Covariance& conditionedCovariance(int n) const noexcept { return sigmaHat_[n]; }
  const Counters& counters() const noexcept { return counters_; }
  const Settings& settings() const noexcept { return settings_; }

 private:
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
           s.observationStd.allFinite() && (s.observationStd.array() > 0.0).all();
  }

  void resetMotion() noexcept {
    obsCount_ = 0;
    backlogNext_ = 0;
    distanceSamples_ = 0;
    for (int k = 0; k < K; ++k) {
      distance_[k] = 0.0;
      for (int a = 0; a < A; ++a) alphaDistance_[k][a] = 0.0;
    }
    task_ = -1;
    alphaIndex_ = -1;
    alpha_ = 0.0;
    duration_ = 1.0;
    stillTime_ = 0.0;
  }

  /// Hand displacement since the last observation: the largest over the hands
  /// (all trajectories when the set names no hand).
  double handSpeed(const Vector& y) const noexcept {
    if (set_->handCount == 0) return (y - lastY_).norm();
    double best = 0.0;
    for (int h = 0; h < set_->handCount; ++h) {
      double s2 = 0.0;
      for (int i = 0; i < 3; ++i) {
        const int d = set_->handDims[3 * h + i];
        s2 += (y(d) - lastY_(d)) * (y(d) - lastY_(d));
      }
      if (s2 > best) best = s2;
    }
    return std::sqrt(best);
  }

  bool updateStill(double speed, double dt) noexcept {
    stillTime_ = speed < settings_.endSpeed ? stillTime_ + dt : 0.0;
    return stillTime_ >= settings_.endStillSeconds;
  }

  void startMotion(double time, const Vector& y) noexcept {
    resetMotion();
    ++counters_.motions;
    t0_ = lastTime_;
    mode_ = Mode::kRecognising;
    push(0.0, lastY_);
    push(time - t0_, y);
  }

  /// (S17) + (S18): stores the observation and adds |y - Phi mu| to every task's
  /// distance at its mean duration and at every alpha of S_alpha_k.
  void push(double tStar, const Vector& y) noexcept {
    if (obsCount_ < O) {
      obsY_.col(obsCount_) = y;
      obsT_[obsCount_] = tStar;
      ++obsCount_;
    }
    accumulateDistance(tStar, y);
    for (int k = 0; k < K; ++k) {
      const TaskMeans mu(&set_->meanWeights[k][0][0]);
      for (int a = 0; a < set_->alphaCount[k]; ++a) {
        evaluateBasis(tStar / (set_->alphas[k][a] * set_->meanDuration[k]), set_->basisWidth, phi_);
        pred_.noalias() = mu * phi_;
        alphaDistance_[k][a] += (y - pred_).cwiseAbs().sum();  // (S18)
      }
    }
  }

  void accumulateDistance(double tStar, const Vector& y) noexcept {
    for (int k = 0; k < K; ++k) {
      evaluateBasis(tStar / set_->meanDuration[k], set_->basisWidth, phi_);
      const TaskMeans mu(&set_->meanWeights[k][0][0]);
      pred_.noalias() = mu * phi_;
      distance_[k] += (y - pred_).cwiseAbs().sum();  // (S17)
    }
    ++distanceSamples_;
  }

  void recognise() noexcept {
    int best = 0;
    for (int k = 1; k < K; ++k)
      if (distance_[k] < distance_[best]) best = k;  // (S17) k^ = argmin_k
    if (meanDistance(best) > settings_.maxMeanDistance) {
      ++counters_.unrecognised;
      mode_ = Mode::kDelayed;  // no task close enough: stay delayed
      return;
    }
    task_ = best;
    int bestA = 0;
    for (int a = 1; a < set_->alphaCount[best]; ++a)
      if (alphaDistance_[best][a] < alphaDistance_[best][bestA]) bestA = a;  // (S18) alpha^ = argmin
    alphaIndex_ = bestA;
    alpha_ = set_->alphas[best][bestA];
    duration_ = alpha_ * set_->meanDuration[best];
    for (int n = 0; n < N; ++n) {
      muHat_.col(n) = Eigen::Map<const Weights>(&set_->meanWeights[best][n][0]);
      sigmaHat_[n] = Eigen::Map<const Eigen::Matrix<double, M, M, Eigen::RowMajor>>(&set_->covWeights[best][n][0]);
    }
    backlogNext_ = 0;
    ++counters_.recognised;
    mode_ = Mode::kPredicting;
    catchUp();
  }

  void catchUp() noexcept {
    for (int i = 0; i < settings_.catchUpPerObservation && backlogNext_ < obsCount_; ++i, ++backlogNext_)
      condition(obsT_[backlogNext_], obsY_.col(backlogNext_));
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

  /// (S29) |y - Phi mu_w| > learned std + margin on any hand coordinate.
  bool diverged(double tStar, const Vector& y) noexcept {
    double v = tStar / duration_;
    if (v > 1.0) v = 1.0;
    evaluateBasis(v, set_->basisWidth, phi_);
    const double x = v * double(S - 1);
    int j = int(x);
    if (j > S - 2) j = S - 2;
    const double f = x - double(j);
    for (int i = 0; i < 3 * set_->handCount; ++i) {
      const int d = set_->handDims[i];
      const double mean = Eigen::Map<const Weights>(&set_->meanWeights[task_][d][0]).dot(phi_);
      const double* sd = set_->phaseStd[task_][d];
      const double std = (1.0 - f) * sd[j] + f * sd[j + 1];
      if (std::abs(y(d) - mean) > std + settings_.fallbackMargin) return true;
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
  double t0_ = 0.0;
  double stillTime_ = 0.0;

  Eigen::Matrix<double, N, O> obsY_ = Eigen::Matrix<double, N, O>::Zero();
  double obsT_[O] = {};
  int obsCount_ = 0;
  int backlogNext_ = 0;

  double distance_[K] = {};
  double alphaDistance_[K][A] = {};
  int distanceSamples_ = 0;

  int task_ = -1;
  int alphaIndex_ = -1;
  double alpha_ = 0.0;
  double duration_ = 1.0;
  Means muHat_ = Means::Zero();
  Eigen::Matrix<double, N, M> meansByRow_ = Eigen::Matrix<double, N, M>::Zero();
  Covariance sigmaHat_[N];

  Weights phi_ = Weights::Zero();
  Weights s_ = Weights::Zero();
  Vector pred_ = Vector::Zero();
  Eigen::Matrix<double, M, H> phiH_ = Eigen::Matrix<double, M, H>::Zero();
};

}  // namespace prescient::promp
