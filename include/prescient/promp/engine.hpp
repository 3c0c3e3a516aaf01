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
//                With lazy_alpha_sums (off by default) only the (task, alpha) sums
//                near the best are kept current; the others lag behind and are
//                caught up from the stored observations when a choice could
//                need them (see argminAlpha(): the same choices, bit for bit).
//                Worst case of one choice: every lagging sum caught up, K A x
//                its lag residuals; on the 41 Multiple Tasks test motions half
//                the S18 work in all, but a worse peak (docs/BENCHMARKS.md, "Tick cost").
//   onset:       two pushes; the onset window's other observations (at most
//                kRecent - 2) one per later observe(), all of them before a
//                (task, alpha) is chosen
//   a restart (new task or alpha^): N m copies (the prior's covariance is read
//                from the table by the first conditioning, not copied), then the
//                stored observations are conditioned catch_up_per_observation per
//                observe(), catch_up_per_idle per idle()
//   defer_choice: a provisional choice due in a call that computed two pushes
//                waits for the next call (the same sums, so the same choice):
//                no call computes two pushes and adopts a prior
//   at recognition (once): + N m copies, then as predicting
//   predicting:  + (1 + catch_up_per_observation) x (1 basis + N x ~1.5 m^2)  (S19-S23:
//                Sigma phi over the lower triangle twice, the downdate on it once)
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
    double onset_speed = 0.10;          ///< hand speed (m/s) whose first crossing starts a motion
    double onset_window_seconds = 0.0;   ///< speeds are displacements over this window (the trainer's onset_window); 0: since the previous observation
    double end_speed = 0.05;            ///< hand speed (m/s) below which the hand counts as still
    double end_still_seconds = 0.5;      ///< still this long (and phase >= 1 when predicting) ends the motion
    double recognition_seconds = 1.0;   ///< T_obs of S17/S18: observations up to t* = this, about n_obs
    double max_mean_distance = 0.10;     ///< S17 mean |y - Phi mu| per sample (units of y) above which no task is close enough
    double fallback_margin = 0.05;      ///< S29: Delta sigma = learned std + this margin (m)
    int catch_up_per_observation = 8;     ///< stored observations conditioned per observe() after recognition
    int catch_up_per_idle = -1;           ///< ... per idle() call; < 0: catch_up_per_observation
    Vector observation_std = Vector::Constant(0.02);  ///< sqrt(Sigma*_y) per trajectory (S20); 2 cm: best of 2 mm-5 cm on the PutasideBox leave-one-out
    // Extensions of the paper's single recognition at T_obs. The defaults are
    // the paper's method; controller::defaultPrompSettings() turns them on.
    double early_seconds = -1.0;          ///< >= 0: predict from this t* on with the provisional best (task, alpha), re-selected at every observation until recognition_seconds fixes the task; < 0: off
    double early_min_displacement = 0.01;  ///< ... once some hand is this far (m) from where it was at the onset
    double alpha_update_seconds = 0.0;     ///< after recognition alpha^ is re-estimated (S18 on the growing window) until this t*; 0: never
    double switch_hysteresis = 0.05;      ///< a new task or alpha must beat the current one's distance by this fraction
    bool normalised_distance = false;     ///< S17/S18 residuals in units of the learned per-phase std + observation_std, not raw units of y
    bool joint_alpha = false;             ///< (task, alpha) = argmin of the S18 distances over both, not the task by S17 first
    bool posterior_divergence = false;    ///< S29 against the conditioned prediction (its std) instead of the learned prior
    // Work, not results: the S18 sums far from the best are left behind and
    // caught up only when a choice could depend on them (the same choices and
    // the same sums, bit for bit, as false: tests/promp/test_engine.cpp and
    // tests/controller/controller_test.cpp compare both). Off by default: on
    // the 41 Multiple Tasks test motions it halves the S18 work (115k vs 212k
    // residuals) but a choice's forced catch-up raises the worst tick (261 vs
    // 180 residuals; docs/BENCHMARKS.md, "Tick cost").
    bool lazy_alpha_sums = false;
    double lazy_alpha_ratio = 1.5;  ///< a sum stays current while <= this x the best sum at the last choice
    // Work, not results: a provisional (task, alpha) choice due in an observe()
    // call that already computed two pushes' S17/S18 residuals (the first
    // choice right after the onset, the onset window's last observation and
    // this one) waits for the next call, which makes it from the same sums,
    // so the same choice, one call later. That call does the choice's
    // catch-up too when it is an idle() (then every sum and the posterior are
    // bit for bit those of the choice made at once, from the end of that
    // call on); an observe() or observeLate() that makes it skips its
    // catch-up batch instead (the adoption took its place). With
    // lazy_alpha_sums (no residuals computed ahead) more calls compute two
    // pushes, so its choices come later than the eager sums'. Off by default.
    bool defer_choice = false;
    int lazy_alpha_budget = 64;     ///< S18 residuals per observe() / idle() call: past it the current sums wait too (caught up by later calls, or by a choice that needs them)
    // Diagnostics of the HIL replay's oracle runs (hil/replay, --oracle; off
    // by default, never for a robot): what S17/S18 and the onset would decide
    // is given instead, to measure how much of the error is recognition and
    // time modulation and how much the conditioned prediction itself.
    int oracle_task = -1;        ///< >= 0: every (task, alpha) choice takes this task (no max_mean_distance gate)
    double oracle_alpha = 0.0;   ///< > 0 (with oracle_task): alpha^ = this (duration = this x mean duration; need not be in S_alpha)
    double oracle_start = -1.0;  ///< >= 0: t0 = this operator time (s) instead of the onset window's start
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
    bool phase_clamped = false;  ///< some queried phase was beyond 1 and clamped

    /// Column h (0 <= h < H) of the horizon, computed now if the query left it
    /// for later (Horizon::kOnDemand): one N x m matrix-vector product, once.
    typename HorizonBlock::ConstColXpr column(int h) noexcept {
      if (h < 0) h = 0;  // (never: callers index 0 .. H - 1)
      if (h > H - 1) h = H - 1;
      if (!ready[h]) {
        // (S24) per sample, as query(Horizon::kAll) computes it.
        horizon.col(h).noalias() = means_by_row * phi.col(h);
        ready[h] = true;
      }
      return static_cast<const HorizonBlock&>(horizon).col(h);
    }

    // The query's state for the horizon (filled by query()).
    Eigen::Matrix<double, N, M> means_by_row = Eigen::Matrix<double, N, M>::Zero();  ///< mu^', N x m column-major: each sample is m axpys over the N outputs
    Eigen::Matrix<double, M, H> phi = Eigen::Matrix<double, M, H>::Zero();         ///< column h: Phi at the phase of horizon column h
    bool ready[H] = {};  ///< horizon column h computed
  };

  struct Counters {
    std::uint32_t rejected_non_finite = 0;
    std::uint32_t ignored_stale = 0;
    std::uint32_t phase_clamped = 0;  ///< observations past phase 1: flagged, not conditioned
    std::uint32_t conditioned = 0;   ///< observations conditioned on (each over all N)
    std::uint32_t motions = 0;
    std::uint32_t recognised = 0;
    std::uint32_t unrecognised = 0;  ///< motions with no task close enough (stayed delayed)
    std::uint32_t fallbacks = 0;     ///< S29 divergences
    std::uint32_t reselections = 0;  ///< provisional task or alpha^ changed (conditioning restarted)
    std::uint32_t late = 0;          ///< late (out-of-order) observations used (S17/S18 sums, S19-S23)
    std::uint32_t late_ignored = 0;   ///< late observations from before the motion's start, or with no motion under way
    std::uint32_t alpha_residuals = 0;  ///< S18 residuals evaluated (work counter: lazy_alpha_sums saves these)
    std::uint32_t priors = 0;           ///< priors adopted (every (task, alpha) choice that restarted the conditioning; work counter)
  };

  /// Binds the tables (which must outlive the engine) and the settings; resets the state.
  [[nodiscard]] Status init(const Set& set, const Settings& settings) noexcept {
    initialised_ = false;
    if (!validSet(set) || !validSettings(settings)) return Status::kInvalidArgument;
    set_ = &set;
    settings_ = settings;
    residual_window_ = M > 1 && set.basis_width <= 1.0 / double(M - 1);
    for (int n = 0; n < N; ++n) obs_variance_(n) = settings.observation_std(n) * settings.observation_std(n);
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
    has_last_ = false;
    last_time_ = 0.0;
    last_y_.setZero();
    recent_head_ = -1;
    recent_count_ = 0;
  }

  /// One observation y(t - tau_f), stamped with the operator time (s).
  [[nodiscard]] Status observe(double operator_time, const Vector& y) noexcept {
    if (!initialised_) return Status::kNotInitialised;
    work_left_ = settings_.lazy_alpha_sums ? settings_.lazy_alpha_budget : INT32_MAX;
    pushes_computed_ = 0;
    const bool resolved = makeDeferredChoice();  // (defer_choice) its adoption takes this call's catch-up batch
    if (!std::isfinite(operator_time) || !y.allFinite()) {
      ++counters_.rejected_non_finite;
      return Status::kRejectedNonFinite;
    }
    if (has_last_ && !(operator_time > last_time_)) {
      ++counters_.ignored_stale;
      return Status::kIgnoredStale;
    }
    if (!has_last_) {
      has_last_ = true;
      last_time_ = operator_time;
      last_y_ = y;
      remember(operator_time, y);
      return Status::kOk;
    }
    const double dt = operator_time - last_time_;
    int from = -1;  // recent observation the speed is measured from
    const double speed = windowSpeed(operator_time, y, from);
    switch (mode_) {
      case Mode::kIdle:
        if (from >= 0 && speed > settings_.onset_speed) startMotion(operator_time, y, from);  // onset: t0 = the window's start
        break;
      case Mode::kRecognising: {
        const double t_star = operator_time - t0_;
        drainOnset(1);
        push(t_star, y);
        const bool still = updateStill(speed, dt);
        if (t_star >= settings_.recognition_seconds || obs_count_ == O) {
          recognise();
        } else if (settings_.early_seconds >= 0.0 && t_star >= settings_.early_seconds && onset_left_ == 0 && moved(y)) {
          if (settings_.defer_choice && pushes_computed_ >= 2) {
            choice_deferred_ = true;  // two pushes computed already: the next call chooses, from these sums
          } else if (reselect(true)) {  // provisional (task, alpha): predicting before T_obs
            mode_ = Mode::kPredicting;
            catchUp(settings_.catch_up_per_observation);
          }
        } else if (still) {
          mode_ = Mode::kIdle;
        }
        break;
      }
      case Mode::kPredicting: {
        const double t_star = operator_time - t0_;
        drainOnset(1);
        // Observations are stored while the task or alpha^ may still change
        // (a change re-conditions them all); afterwards only S17 runs on.
        const bool updating = obs_count_ < O && (!final_ || t_star < settings_.alpha_update_seconds);
        if (updating) push(t_star, y);
        else accumulateDistance(t_star, y);  // keep the S17 distance running
        if (final_ && diverged(t_star, y)) {  // (S29)
          ++counters_.fallbacks;
          mode_ = Mode::kDelayed;
          break;
        }
        bool restarted = false, caught_up = false;
        if (!final_ && (t_star >= settings_.recognition_seconds || obs_count_ == O)) {
          restarted = recognise();
          caught_up = restarted;  // recognise() ran this call's catch-up batch: one per call, as after a reselection
          if (mode_ != Mode::kPredicting) break;
        } else if (updating) {
          restarted = reselect(!final_);
        }
        if (!restarted) condition(t_star, y);  // a restart re-conditions every stored observation, this one included
        if (!caught_up && !resolved) catchUp(settings_.catch_up_per_observation);
        if (updateStill(speed, dt) && t_star >= duration_) mode_ = Mode::kIdle;
        break;
      }
      case Mode::kDelayed:
        if (updateStill(speed, dt)) mode_ = Mode::kIdle;
        break;
    }
    last_time_ = operator_time;
    last_y_ = y;
    remember(operator_time, y);
    computeOnsetAhead();
    return Status::kOk;
  }

  /// An observation older than the newest one (overtaken by jitter). Gaussian
  /// conditioning (S19-S23) commutes and the S17/S18 distances are sums, so
  /// it counts as if it had come in order: stored and added to the sums while
  /// (task, alpha) may change, conditioned on when predicting. It takes no
  /// part in the time-ordered decisions (onset, stillness, S29 divergence).
  /// Bounded work as observe() for one observation.
  [[nodiscard]] Status observeLate(double operator_time, const Vector& y) noexcept {
    if (!initialised_) return Status::kNotInitialised;
    work_left_ = settings_.lazy_alpha_sums ? settings_.lazy_alpha_budget : INT32_MAX;
    if (!std::isfinite(operator_time) || !y.allFinite()) {
      ++counters_.rejected_non_finite;
      return Status::kRejectedNonFinite;
    }
    if (has_last_ && operator_time > last_time_) return observe(operator_time, y);  // not late after all
    (void)makeDeferredChoice();  // (defer_choice) then as predicting: this observation conditioned, no catch-up
    const double t_star = operator_time - t0_;
    if ((mode_ != Mode::kRecognising && mode_ != Mode::kPredicting) || !(t_star >= 0.0)) {
      ++counters_.late_ignored;
      return Status::kIgnoredStale;
    }
    ++counters_.late;
    pushes_computed_ = 0;
    if (mode_ == Mode::kRecognising) {
      push(t_star, y);
      computeOnsetAhead();
      return Status::kOk;
    }
    const bool updating = obs_count_ < O && (!final_ || last_time_ - t0_ < settings_.alpha_update_seconds);
    if (updating) push(t_star, y);
    else accumulateDistance(t_star, y);
    condition(t_star, y);  // stored after the pending backlog: not in it, conditioned now
    return Status::kOk;
  }
  [[nodiscard]] Status observeLateNs(std::int64_t operator_time_ns, const Vector& y) noexcept {
    return observeLate(double(operator_time_ns) * 1e-9, y);
  }

  /// Spare work for a tick with no observation (the caller's choice, e.g. every
  /// other 10 ms tick at 50 Hz packets): one of the onset window's pending
  /// pushes and one catch-up batch, so observation ticks carry less. Changes
  /// when, never what, the engine computes (the sums and updates commute).
  void idle() noexcept {
    if (!initialised_) return;
    work_left_ = settings_.lazy_alpha_sums ? settings_.lazy_alpha_budget : INT32_MAX;
    pushes_computed_ = 0;
    const bool resolved = makeDeferredChoice();
    if (mode_ == Mode::kRecognising || mode_ == Mode::kPredicting) {
      drainOnset(1);
      computeOnsetAhead();
      advanceLagging();
    }
    if (resolved) catchUp(settings_.catch_up_per_observation);  // the batch the choice's own call would have run (defer_choice)
    if (mode_ == Mode::kPredicting) catchUp(settings_.catch_up_per_idle < 0 ? settings_.catch_up_per_observation : settings_.catch_up_per_idle);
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
      d += touchLines(&set_->mean_weights[task_][0][0], sizeof(set_->mean_weights[0]));
      d += touchLines(&set_->phase_std[task_][0][0], sizeof(set_->phase_std[0]));
    } else {
      d += touchLines(&set_->mean_weights[0][0][0], sizeof(set_->mean_weights));
      if (settings_.normalised_distance) d += touchLines(&set_->phase_std[0][0][0], sizeof(set_->phase_std));
    }
    return d;
  }
  /// The task whose prior the next (task, alpha) choice is the likeliest to
  /// adopt (its N m mean weights, copied, and N m^2 covariances, read by the
  /// first conditioning), -1 when no
  /// choice can come: while recognising, while an early prediction's task is
  /// provisional, and while alpha^ is still re-estimated (its own task). The
  /// task with the least S18 sum over (task, alpha) (joint_alpha) or S17 sum
  /// so far: a guess for prefetchPrior(), it decides nothing. K A compares.
  int likelyTask() const noexcept {
    if (!initialised_) return -1;
    if (mode_ == Mode::kPredicting && final_) return last_time_ - t0_ < settings_.alpha_update_seconds ? task_ : -1;
    if (mode_ != Mode::kRecognising && mode_ != Mode::kPredicting) return -1;
    if (settings_.oracle_task >= 0) return settings_.oracle_task;
    int bk = 0;
    if (settings_.joint_alpha) {
      int ba = 0;
      for (int k = 0; k < K; ++k)
        for (int a = 0; a < set_->alpha_count[k]; ++a)
          if (alpha_distance_[k][a] < alpha_distance_[bk][ba]) bk = k, ba = a;
    } else {
      for (int k = 1; k < K; ++k)
        if (distance_[k] < distance_[bk]) bk = k;
    }
    return bk;
  }

  /// Prefetches task k's prior tables (what adopt() copies, the means, and
  /// what the first conditioning after it reads, the covariances) and the
  /// posterior that conditioning writes, without waiting for them: one
  /// prefetch per 64-byte line (2 x (N m^2 + N m) doubles: 2 x 101 KB on the
  /// Multiple Tasks set), so the memory traffic overlaps the rest of the tick
  /// instead of stalling the choice's. Issue 15: the choice tick's cold data
  /// cost ~10 us of it (docs/BENCHMARKS.md, "Tick cost").
  /// Changes nothing; an invalid k prefetches nothing.
  void prefetchPrior(int k) const noexcept {
    if (!initialised_ || k < 0 || k >= K) return;
    prefetchLines(&set_->cov_weights[k][0][0], sizeof(set_->cov_weights[0]));
    prefetchLines(&set_->mean_weights[k][0][0], sizeof(set_->mean_weights[0]));
    // ... and what the conditionings after it write.
    prefetchLines<true>(&sigma_hat_[0], sizeof(sigma_hat_));
    prefetchLines<true>(&mu_hat_, sizeof(mu_hat_));
  }
  template <bool kWrite = false>
  static void prefetchLines(const void* p, std::size_t bytes) noexcept {
    const char* c = static_cast<const char*>(p);
    for (std::size_t i = 0; i < bytes; i += 64) __builtin_prefetch(c + i, kWrite ? 1 : 0, 2);
    // GCC 12 takes a function of nothing but prefetches for a (looping) const
    // one and drops its calls: the empty volatile asm is a side effect that keeps them.
    __asm__ volatile("");
  }

  static std::uint64_t touchLines(const void* p, std::size_t bytes) noexcept {
    const volatile unsigned char* c = static_cast<const unsigned char*>(p);
    std::uint64_t d = 0;
    for (std::size_t i = 0; i < bytes; i += 64) d += c[i];
    return d;
  }

  /// Same, with the operator time stamp in nanoseconds.
  [[nodiscard]] Status observeNs(std::int64_t operator_time_ns, const Vector& y) noexcept {
    return observe(double(operator_time_ns) * 1e-9, y);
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
    out.phase_clamped = false;
    if (mode_ != Mode::kPredicting) {
      out.predicted = false;
      out.phase = 0.0;
      out.command = last_y_;
      out.horizon = last_y_.replicate(1, H);
      for (int h = 0; h < H; ++h) out.ready[h] = true;
      return Status::kOk;
    }
    out.predicted = true;
    const double v = (time - t0_) / duration_;
    out.phase_clamped = v > 1.0;
    out.phase = v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
    evaluateBasis(v, set_->basis_width, phi_);
    out.command.noalias() = mu_hat_.transpose() * phi_;  // (S24) y = Phi(t) mu^
    const double v_end = (time + double(H) * step - t0_) / duration_;
    if (v_end > 1.0) out.phase_clamped = true;
    evaluateBasisSeries((time + step - t0_) / duration_, step / duration_, set_->basis_width, out.phi);
    out.means_by_row = mu_hat_.transpose();  // N x m column-major: each sample is m axpys over the N outputs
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
    return query(last_time_ + ahead, step, out, fill);
  }

  Mode mode() const noexcept { return mode_; }
  /// Recognised task k^ (S17), -1 before recognition.
  int task() const noexcept { return task_; }
  /// Time modulation alpha^ (S18): duration = alpha^ x mean duration; 0 before recognition.
  double alpha() const noexcept { return alpha_; }
  int alphaIndex() const noexcept { return alpha_index_; }
  /// S17 distance sum of task k over the observations of this motion so far.
  double distance(int k) const noexcept { return (k >= 0 && k < K) ? distance_[k] : 0.0; }
  /// That sum divided by (observations x N): mean |y - Phi mu| per sample.
  double meanDistance(int k) const noexcept {
    return distance_samples_ > 0 ? distance(k) / (double(distance_samples_) * N) : 0.0;
  }
  int observationsInMotion() const noexcept { return distance_samples_; }
  /// S18 distance sum of (task k, alpha index a) so far; with lazy_alpha_sums it
  /// may lag behind (alphaSumCurrent() false), then a lower bound of the sum.
  double alphaDistance(int k, int a) const noexcept { return (k >= 0 && k < K && a >= 0 && a < A) ? alpha_distance_[k][a] : 0.0; }
  bool alphaSumCurrent(int k, int a) const noexcept {
    return k >= 0 && k < K && a >= 0 && a < A && alpha_done_[k][a] >= alpha_pushes_;
  }
  /// Operator time of the motion's start t0 (s).
  double motionStart() const noexcept { return t0_; }
  /// Expected duration alpha^ x mean duration (s) of the recognised task.
  double motionDuration() const noexcept { return duration_; }
  double lastObservationTime() const noexcept { return last_time_; }
  /// Stored observations not yet conditioned after recognition.
  int backlog() const noexcept { return mode_ == Mode::kPredicting ? pending_next_ + 1 : 0; }
  /// True once the task is fixed (T_obs reached); false while an early prediction's task is provisional.
  bool taskFinal() const noexcept { return final_; }
  const Means& conditionedMeans() const noexcept { return mu_hat_; }
  /// Sigma^ of trajectory n (0 <= n < N), the full symmetric matrix (the
  /// engine keeps one triangle: a copy, for tests and host tools).
  Covariance conditionedCovariance(int n) const noexcept {
    if (n < 0) n = 0;
    if (n > N - 1) n = N - 1;
    return withCovariance(n, [](const auto& S) { return symmetricFromLower<M>(S); });
  }
  const Counters& counters() const noexcept { return counters_; }
  const Settings& settings() const noexcept { return settings_; }

 private:
  // The benchmarks reach observe()'s building blocks through this (bench/ and
  // tests/ only, engine_access.hpp there; not part of the API).
  friend struct EngineAccess;
  using TaskMeans = Eigen::Map<const Eigen::Matrix<double, N, M, Eigen::RowMajor>>;

  /// The chosen task's prior Sigma_w of trajectory n as a column-major map of
  /// the row-major table: the same matrix (validSet(): bitwise symmetric), whose
  /// lower triangle the conditioning reads.
  Eigen::Map<const Covariance> priorCovariance(int n) const noexcept {
    return Eigen::Map<const Covariance>(&set_->cov_weights[task_ < 0 ? 0 : task_][n][0]);
  }

  /// f(Sigma^ of trajectory n) as the conditioning reads it (its lower
  /// triangle): the chosen task's prior straight from the table while
  /// prior_pending_ (the first conditioning after adopt() has not written
  /// sigma_hat_ yet), else sigma_hat_[n]. f is instantiated for each storage,
  /// so each keeps its own fixed-size code.
  template <class F>
  decltype(auto) withCovariance(int n, F&& f) const noexcept {
    if (prior_pending_) return f(priorCovariance(n));
    return f(sigma_hat_[n]);
  }

  static bool validSet(const Set& s) noexcept {
    if (!(s.basis_width > 0.0) || !std::isfinite(s.basis_width)) return false;
    if (s.hand_count < 0 || 3 * s.hand_count > kMaxHandCoordinates) return false;
    for (int i = 0; i < 3 * s.hand_count; ++i)
      if (s.hand_dims[i] < 0 || s.hand_dims[i] >= N) return false;
    for (int k = 0; k < K; ++k) {
      if (!(s.mean_duration[k] > 0.0) || !std::isfinite(s.mean_duration[k])) return false;
      if (s.alpha_count[k] < 1 || s.alpha_count[k] > A) return false;
      for (int a = 0; a < s.alpha_count[k]; ++a)
        if (!(s.alphas[k][a] > 0.0) || !std::isfinite(s.alphas[k][a])) return false;
      // Sigma_w bitwise symmetric (the trainer writes it so): the engine reads one triangle.
      for (int n = 0; n < N; ++n)
        for (int i = 0; i < M; ++i)
          for (int j = 0; j < i; ++j)
            if (!(s.cov_weights[k][n][i * M + j] == s.cov_weights[k][n][j * M + i])) return false;
    }
    return true;
  }

  static bool validSettings(const Settings& s) noexcept {
    return s.onset_speed > 0.0 && s.end_speed >= 0.0 && s.end_still_seconds >= 0.0 && s.recognition_seconds > 0.0 &&
           s.max_mean_distance > 0.0 && s.fallback_margin >= 0.0 && s.catch_up_per_observation >= 0 && s.catch_up_per_idle >= -1 &&
           s.observation_std.allFinite() && (s.observation_std.array() > 0.0).all() && std::isfinite(s.early_seconds) &&
           s.onset_window_seconds >= 0.0 && s.onset_window_seconds <= 10.0 &&
           s.early_min_displacement >= 0.0 && s.alpha_update_seconds >= 0.0 && s.switch_hysteresis >= 0.0 &&
           s.switch_hysteresis < 1.0 && s.lazy_alpha_ratio >= 1.0 && std::isfinite(s.lazy_alpha_ratio) &&
           s.lazy_alpha_budget >= 0 && s.oracle_task < K && std::isfinite(s.oracle_alpha) && s.oracle_alpha >= 0.0 &&
           (s.oracle_alpha == 0.0 || s.oracle_task >= 0) && std::isfinite(s.oracle_start);
  }

  void resetMotion() noexcept {
    choice_deferred_ = false;
    obs_count_ = 0;
    ahead_slot_ = -1;
    onset_left_ = 0;
    onset_slot_ = 0;
    pending_next_ = -1;
    final_ = false;
    distance_samples_ = 0;
    alpha_pushes_ = 0;
    alpha_bound_ = HUGE_VAL;  // no choice yet: every sum current
    for (int k = 0; k < K; ++k) {
      distance_[k] = 0.0;
      for (int a = 0; a < A; ++a) {
        alpha_distance_[k][a] = 0.0;
        alpha_done_[k][a] = 0;
      }
    }
    task_ = -1;
    alpha_index_ = -1;
    alpha_ = 0.0;
    duration_ = 1.0;
    still_time_ = 0.0;
  }

  /// Hand displacement from `from` to y: the largest over the hands (all
  /// trajectories when the set names no hand).
  template <class F>
  double handDisplacement(const Vector& y, const Eigen::MatrixBase<F>& from) const noexcept {
    if (set_->hand_count == 0) return (y - from).norm();
    double best = 0.0;
    for (int h = 0; h < set_->hand_count; ++h) {
      double s2 = 0.0;
      for (int i = 0; i < 3; ++i) {
        const int d = set_->hand_dims[3 * h + i];
        s2 += (y(d) - from(d)) * (y(d) - from(d));
      }
      if (s2 > best) best = s2;
    }
    return std::sqrt(best);
  }

  /// Ring of the last kRecent accepted observations (for the windowed speed
  /// and to hand a motion its observations from the window's start).
  void remember(double t, const Vector& y) noexcept {
    recent_head_ = (recent_head_ + 1) % kRecent;
    recent_t_[recent_head_] = t;
    recent_y_.col(recent_head_) = y;
    if (recent_count_ < kRecent) ++recent_count_;
  }
  /// Ring slot of the i-th newest remembered observation (0: the newest).
  int recentSlot(int i) const noexcept { return (recent_head_ - i + kRecent) % kRecent; }

  /// Hand speed at (t, y) over the newest remembered observation at least
  /// onset_window_seconds older (the previous one when the window is 0); `from`
  /// gets its age index (-1 and speed 0 when none is old enough yet).
  double windowSpeed(double t, const Vector& y, int& from) const noexcept {
    from = -1;
    for (int i = 0; i < recent_count_; ++i) {
      const int slot = recentSlot(i);
      const double age = t - recent_t_[slot];
      if (age >= settings_.onset_window_seconds && age > 0.0) {
        from = i;
        return handDisplacement(y, recent_y_.col(slot)) / age;
      }
    }
    return 0.0;
  }

  bool updateStill(double speed, double dt) noexcept {
    still_time_ = speed < settings_.end_speed ? still_time_ + dt : 0.0;
    return still_time_ >= settings_.end_still_seconds;
  }

  /// Onset at (time, y), measured from the remembered observation `from`
  /// (age index): t0 is that observation's time, and it and every newer one
  /// are the motion's first observations.
  void startMotion(double time, const Vector& y, int from) noexcept {
    resetMotion();
    ++counters_.motions;
    t0_ = settings_.oracle_start >= 0.0 ? settings_.oracle_start : recent_t_[recentSlot(from)];
    mode_ = Mode::kRecognising;
    push(recent_t_[recentSlot(from)] - t0_, recent_y_.col(recentSlot(from)));
    // The window's other observations join one per later observe() (their sums
    // commute), so the onset costs two pushes, not the whole window at once.
    onset_left_ = from;
    onset_slot_ = from > 0 ? recentSlot(from - 1) : 0;
    push(time - t0_, y);
  }

  /// Pushes up to `count` of the onset window's observations not pushed yet (oldest first).
  void drainOnset(int count) noexcept {
    for (; count > 0 && onset_left_ > 0; --count, --onset_left_) {
      const bool ahead = ahead_slot_ == onset_slot_;
      ahead_slot_ = -1;
      push(recent_t_[onset_slot_] - t0_, recent_y_.col(onset_slot_), ahead);
      onset_slot_ = (onset_slot_ + 1) % kRecent;
    }
  }

  /// At the end of an observe(), observeLate() or idle() call that computed
  /// fewer than two pushes' residuals: the S17 and S18 residuals of the next
  /// onset-window observation to push, computed now and added to the sums by
  /// its push. The residuals depend only on (t*, y), so the sums get the same
  /// values in the same order, bit for bit; only the tick that computes them
  /// changes. The (task, alpha) choice that follows the window's last push
  /// then costs one push's residuals, not two, and no call computes more than
  /// two (the onset's). Not with lazy_alpha_sums (its budget decides per push
  /// which sums are updated).
  void computeOnsetAhead() noexcept {
    if (settings_.lazy_alpha_sums || pushes_computed_ >= 2 || onset_left_ == 0 || ahead_slot_ == onset_slot_) return;
    if (mode_ != Mode::kRecognising && mode_ != Mode::kPredicting) return;
    const double t_star = recent_t_[onset_slot_] - t0_;
    const Vector y = recent_y_.col(onset_slot_);  // the copy push() gets
    for (int k = 0; k < K; ++k) {
      ahead_distance_[k] = residual(k, t_star / set_->mean_duration[k], y);  // as accumulateDistance()
      for (int a = 0; a < set_->alpha_count[k]; ++a) ahead_alpha_[k][a] = alphaResidual(k, a, t_star, y);  // as push()
    }
    ahead_slot_ = onset_slot_;
  }

  /// (S17) + (S18): stores the observation and adds |y - Phi mu| to every task's
  /// distance at its mean duration and at every alpha of S_alpha_k.
  ///
  /// The sums add the observations in push order, which is also their storage
  /// order (obs_y_, obs_t_): sum (k, a) holds the first alpha_done_[k][a] pushes.
  /// A sum behind alpha_pushes_ is lazy: a lower bound of its eager value
  /// (every residual is >= 0), caught up from storage in the same order (so
  /// to the same bits) when argminAlpha() needs it. While a sum is current it
  /// stays current if it is the chosen pair's, or lazy_alpha_sums is off, or it
  /// is within lazy_alpha_ratio x the best sum at the last choice.
  /// `ahead`: its residuals were computed by computeOnsetAhead().
  void push(double t_star, const Vector& y, bool ahead = false) noexcept {
    const bool stored = obs_count_ < O;
    if (!ahead) ++pushes_computed_;
    if (stored) {
      obs_y_.col(obs_count_) = y;
      obs_t_[obs_count_] = t_star;
      ++obs_count_;
    }
    if (ahead) {
      for (int k = 0; k < K; ++k) distance_[k] += ahead_distance_[k];  // (S17)
      ++distance_samples_;
    } else {
      accumulateDistance(t_star, y);
    }
    // Once the task is fixed only its alpha^ can still change: its S18 sums alone.
    const int kFrom = final_ ? task_ : 0, kTo = final_ ? task_ + 1 : K;
    const int before = alpha_pushes_;
    ++alpha_pushes_;
    for (int k = kFrom; k < kTo; ++k)
      for (int a = 0; a < set_->alpha_count[k]; ++a) {
        if (!stored) catchUpAlpha(k, a, before);  // (never on the 41 motions: O is not reached) no storage to catch up from later
        else if (alpha_done_[k][a] != before) continue;  // lagging: stays lazy
        else if (settings_.lazy_alpha_sums && !(alpha_distance_[k][a] <= alpha_bound_) && !(k == task_ && a == alpha_index_))
          continue;  // far from the best: becomes lazy
        else if (work_left_ <= 0 && !(k == task_ && a == alpha_index_))
          continue;  // this call's budget is spent: waits for a later call (or a choice that needs it)
        alpha_distance_[k][a] += ahead ? ahead_alpha_[k][a] : alphaResidual(k, a, t_star, y);  // (S18)
        ++alpha_done_[k][a];
      }
    advanceLagging();
  }

  /// Rows of the S18 sums that can still matter: all tasks until the task is
  /// fixed, then its own.
  int alphaRowsFrom() const noexcept { return final_ ? task_ : 0; }
  int alphaRowsTo() const noexcept { return final_ ? task_ + 1 : K; }

  /// Spare work: up to `budget` residuals into the lagging sums that are
  /// below alpha_bound_ (those a later choice is the likeliest to need), the
  /// least first, so the catch-up a choice may force stays small. Changes
  /// when, never what, a sum adds (the same residuals in the same order).
  void advanceLagging() noexcept {
    if (!settings_.lazy_alpha_sums) return;
    const int kFrom = alphaRowsFrom(), kTo = alphaRowsTo();
    while (work_left_ > 0) {
      int bk = -1, ba = 0;
      for (int k = kFrom; k < kTo; ++k)
        for (int a = 0; a < set_->alpha_count[k]; ++a)
          if (alpha_done_[k][a] < alpha_pushes_ && alpha_done_[k][a] < obs_count_ && alpha_distance_[k][a] <= alpha_bound_ &&
              (bk < 0 || alpha_distance_[k][a] < alpha_distance_[bk][ba]))
            bk = k, ba = a;
      if (bk < 0) return;
      while (work_left_ > 0 && alpha_done_[bk][ba] < alpha_pushes_ && alpha_done_[bk][ba] < obs_count_ && alpha_distance_[bk][ba] <= alpha_bound_)
        catchUpAlpha(bk, ba, alpha_done_[bk][ba] + 1);
    }
  }

  /// (S18) residual of observation (t_star, y) at alpha index a of task k.
  template <class Y>
  double alphaResidual(int k, int a, double t_star, const Eigen::MatrixBase<Y>& y) noexcept {
    ++counters_.alpha_residuals;
    --work_left_;
    return residual(k, t_star / (set_->alphas[k][a] * set_->mean_duration[k]), y);
  }

  /// Adds the stored observations sum (k, a) is missing, up to push `up_to`
  /// (exclusive; always stored: an observation that cannot be stored first
  /// brings every sum up to date), in push order.
  void catchUpAlpha(int k, int a, int up_to) noexcept {
    if (up_to > obs_count_) up_to = obs_count_;  // (never: see above; keeps the storage index in range)
    for (int& i = alpha_done_[k][a]; i < up_to; ++i)
      alpha_distance_[k][a] += alphaResidual(k, a, obs_t_[i], obs_y_.col(i));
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
        for (int a = 0; a < set_->alpha_count[k]; ++a) {
          if (k == kFrom && a == 0) continue;
          if (alpha_distance_[k][a] < alpha_distance_[bk][ba]) {
            second = alpha_distance_[bk][ba];
            bk = k, ba = a;
          } else if (alpha_distance_[k][a] < second) {
            second = alpha_distance_[k][a];
          }
        }
      if (alpha_done_[bk][ba] >= alpha_pushes_) break;
      // Past `second` (or tied with it: then row order decides, so re-check) it may lose the lead.
      while (alpha_done_[bk][ba] < alpha_pushes_ && alpha_distance_[bk][ba] < second) catchUpAlpha(bk, ba, alpha_done_[bk][ba] + 1);
      if (alpha_done_[bk][ba] < alpha_pushes_ && alpha_distance_[bk][ba] == second) catchUpAlpha(bk, ba, alpha_done_[bk][ba] + 1);
    }
    alpha_bound_ = settings_.lazy_alpha_ratio * alpha_distance_[bk][ba];
  }

  void accumulateDistance(double t_star, const Vector& y) noexcept {
    for (int k = 0; k < K; ++k) distance_[k] += residual(k, t_star / set_->mean_duration[k], y);  // (S17)
    ++distance_samples_;
  }

  /// |y - Phi(v) mu_k| summed over the trajectories; with normalised_distance
  /// each term is divided by the learned std at phase v plus observation_std.
  /// The S17/S18 residuals are the engine's hot loop (K (1 + A) of them per
  /// push while recognising): phi and the prediction live in locals, not in
  /// members, so the compiler keeps them in registers instead of reloading
  /// them around every store (members may alias the tables' reads): ~40 %
  /// fewer instructions per residual, the same arithmetic (docs/BENCHMARKS.md, "Tick cost").
  double residual(int k, double v, const Vector& y) const noexcept {
    // pred = mu_k Phi: one fixed-size dot per trajectory over its contiguous
    // weights (the generic matrix-vector kernel costs ~3x more at 20 x 25),
    // over the kResidualWindow basis functions nearest v when the width
    // allows (evaluateBasisWindow(): the others are below 2.1e-16 of the
    // nearest; 17 of 25 terms, ~20 % fewer instructions per residual).
    const double* w = &set_->mean_weights[k][0][0];
    Vector pred;
    if constexpr (M >= kResidualWindow) {
      if (residual_window_) {
        Eigen::Matrix<double, kResidualWindow, 1> phi;
        const int lo = evaluateBasisWindow(v, set_->basis_width, M, phi);
        for (int n = 0; n < N; ++n) pred(n) = Eigen::Map<const Eigen::Matrix<double, kResidualWindow, 1>>(w + n * M + lo).dot(phi);
        return residualOf(k, v, y, pred);
      }
    }
    Weights phi;
    evaluateBasis(v, set_->basis_width, phi);
    for (int n = 0; n < N; ++n) pred(n) = Eigen::Map<const Weights>(w + n * M).dot(phi);
    return residualOf(k, v, y, pred);
  }
  /// sum_n |y - pred| (normalised_distance: each over its learned std + observation_std).
  double residualOf(int k, double v, const Vector& y, const Vector& pred) const noexcept {
    if (!settings_.normalised_distance) return (y - pred).cwiseAbs().sum();
    const PhaseSample p = phaseSample(v);
    const double* sd = set_->phase_std[k][0];
    const Vector& obs_std = settings_.observation_std;
    double sum = 0.0;
    for (int n = 0; n < N; ++n, sd += S)
      sum += std::abs(y(n) - pred(n)) / (((1.0 - p.f) * sd[p.j] + p.f * sd[p.j + 1]) + obs_std(n));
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
    const double* sd = set_->phase_std[k][n];
    return (1.0 - p.f) * sd[p.j] + p.f * sd[p.j + 1];
  }

  /// Some hand is at least early_min_displacement from where it was at the onset.
  bool moved(const Vector& y) const noexcept { return handDisplacement(y, obs_y_.col(0)) >= settings_.early_min_displacement; }

  /// (S17) + (S18) on the distances so far: the best task (when `task` is
  /// false, the current one) and its alpha.
  void bestPair(bool task, int& bk, int& ba) noexcept {
    if (settings_.oracle_task >= 0) {  // diagnostics: the given task; alpha given (its nearest index) or by S18
      bk = settings_.oracle_task;
      if (!(settings_.oracle_alpha > 0.0)) {
        argminAlpha(bk, bk + 1, bk, ba);
        return;
      }
      ba = 0;
      for (int a = 1; a < set_->alpha_count[bk]; ++a)
        if (std::abs(set_->alphas[bk][a] - settings_.oracle_alpha) < std::abs(set_->alphas[bk][ba] - settings_.oracle_alpha)) ba = a;
      return;
    }
    if (task && settings_.joint_alpha) {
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
    return settings_.joint_alpha ? alpha_distance_[k][a] : distance_[k];
  }

  /// The provisional choice the previous call deferred (defer_choice), made
  /// now, before this call changes any sum: the sums it sees are the ones
  /// that call left, so it is the choice that call would have made. Returns
  /// true when it adopted a (task, alpha) (then predicting; the caller
  /// decides the catch-up). The lazy sums' per-call budget starts afresh
  /// after it, as it would have in a call of its own.
  bool makeDeferredChoice() noexcept {
    if (!choice_deferred_) return false;
    choice_deferred_ = false;
    if (mode_ != Mode::kRecognising || !reselect(true)) return false;  // (mode: always recognising here)
    mode_ = Mode::kPredicting;
    work_left_ = settings_.lazy_alpha_sums ? settings_.lazy_alpha_budget : INT32_MAX;
    return true;
  }

  /// Re-selects (task, alpha) with hysteresis; on a change restarts the
  /// conditioning from the new prior. Returns true when it restarted. A
  /// candidate farther than max_mean_distance is never adopted.
  bool reselect(bool task) noexcept {
    if (task_ >= 0) catchUpAlpha(task_, alpha_index_, alpha_pushes_);  // (a no-op: the chosen pair's sum stays current)
    int k, a;
    bestPair(task, k, a);
    if (settings_.oracle_task < 0 && meanDistance(k) > settings_.max_mean_distance) return false;
    if (task_ >= 0) {
      const double keep = 1.0 - settings_.switch_hysteresis;
      if (k == task_ && a == alpha_index_) return false;
      if (k != task_ && !(taskDistance(k, a) < keep * taskDistance(task_, alpha_index_))) return false;
      if (k == task_ && !(alpha_distance_[k][a] < keep * alpha_distance_[k][alpha_index_])) return false;
      ++counters_.reselections;
    }
    adopt(k, a);
    return true;
  }

  /// Prior of (task k, alpha index a); every stored observation pending (catchUp()).
  void adopt(int k, int a) noexcept {
    ++counters_.priors;
    task_ = k;
    alpha_index_ = a;
    alpha_ = settings_.oracle_alpha > 0.0 ? settings_.oracle_alpha : set_->alphas[k][a];  // (diagnostics: given)
    duration_ = alpha_ * set_->mean_duration[k];
    for (int n = 0; n < N; ++n) mu_hat_.col(n) = Eigen::Map<const Weights>(&set_->mean_weights[k][n][0]);
    prior_pending_ = true;  // Sigma^ = the table's prior until the first conditioning writes sigma_hat_
    pending_next_ = obs_count_ - 1;
  }

  /// Recognition at T_obs (S17, S18): fixes the task. Returns true when the
  /// conditioning restarted (a new task or alpha).
  bool recognise() noexcept {
    drainOnset(onset_left_);  // every observation counts before a choice
    int best, best_a;
    bestPair(true, best, best_a);
    if (settings_.oracle_task < 0 && meanDistance(best) > settings_.max_mean_distance) {
      ++counters_.unrecognised;
      mode_ = Mode::kDelayed;  // no task close enough: stay delayed
      return false;
    }
    const bool restart = best != task_ || best_a != alpha_index_;
    if (restart) adopt(best, best_a);
    final_ = true;
    ++counters_.recognised;
    mode_ = Mode::kPredicting;
    if (restart) catchUp(settings_.catch_up_per_observation);
    return restart;
  }

  /// Conditions up to `count` pending stored observations, the
  /// newest first (the Gaussian updates commute, so the order only changes
  /// which ones count while the backlog lasts: the recent ones matter most).
  void catchUp(int count) noexcept {
    for (int i = 0; i < count && pending_next_ >= 0; ++i, --pending_next_)
      condition(obs_t_[pending_next_], obs_y_.col(pending_next_));
  }

  /// (S19)-(S23) on all N trajectories at t* (phase t*/(alpha^ T)).
  template <class Y>
  void condition(double t_star, const Eigen::MatrixBase<Y>& y) noexcept {
    const double v = t_star / duration_;
    if (v > 1.0) {  // past the motion's end: flagged, not conditioned
      ++counters_.phase_clamped;
      return;
    }
    evaluateBasis(v, set_->basis_width, phi_);  // (S19) Phi at t*
    bool ok = true;
    for (int n = 0; n < N; ++n) {
      Weights mu = mu_hat_.col(n);
      // The first conditioning after adopt() reads the prior from the table and writes the posterior.
      ok = withCovariance(n, [&](const auto& from) {
             return conditionLower<M>(mu, from, sigma_hat_[n], phi_, y(n), obs_variance_(n), s_);
           }) && ok;
      mu_hat_.col(n) = mu;
    }
    prior_pending_ = false;
    if (ok) ++counters_.conditioned;
  }

  /// (S29) |y - Phi mu_w| > learned std + margin on any hand coordinate; with
  /// posterior_divergence against the conditioned mean and its std instead.
  bool diverged(double t_star, const Vector& y) noexcept {
    double v = t_star / duration_;
    if (v > 1.0) v = 1.0;
    evaluateBasis(v, set_->basis_width, phi_);
    if (settings_.posterior_divergence) {
      for (int i = 0; i < 3 * set_->hand_count; ++i) {
        const int d = set_->hand_dims[i];
        withCovariance(d, [&](const auto& S) { lowerTimesPhi<M>(S, phi_, s_); });
        const double std = std::sqrt(phi_.dot(s_) > 0.0 ? phi_.dot(s_) : 0.0);
        if (std::abs(y(d) - mu_hat_.col(d).dot(phi_)) > std + settings_.fallback_margin) return true;
      }
      return false;
    }
    const PhaseSample p = phaseSample(v);
    for (int i = 0; i < 3 * set_->hand_count; ++i) {
      const int d = set_->hand_dims[i];
      const double mean = Eigen::Map<const Weights>(&set_->mean_weights[task_][d][0]).dot(phi_);
      if (std::abs(y(d) - mean) > learnedStd(task_, d, p) + settings_.fallback_margin) return true;
    }
    return false;
  }

  const Set* set_ = nullptr;
  Settings settings_{};
  Vector obs_variance_ = Vector::Ones();
  bool initialised_ = false;
  Mode mode_ = Mode::kIdle;
  Counters counters_{};

  bool has_last_ = false;
  double last_time_ = 0.0;
  Vector last_y_ = Vector::Zero();
  static constexpr int kRecent = 32;  ///< remembered observations: covers onset_window_seconds up to 32 observation periods
  double recent_t_[kRecent] = {};
  Eigen::Matrix<double, N, kRecent> recent_y_ = Eigen::Matrix<double, N, kRecent>::Zero();
  int recent_head_ = -1;
  int recent_count_ = 0;
  int onset_slot_ = 0;  ///< ring slot of the next onset-window observation to push
  int onset_left_ = 0;  ///< onset-window observations not pushed yet
  int ahead_slot_ = -1;  ///< ring slot whose residuals ahead_* hold (computeOnsetAhead()), -1: none
  int pushes_computed_ = 0;  ///< pushes this call whose residuals it computed
  static constexpr int kResidualWindow = 17;  ///< basis functions per S17/S18 residual (residual())
  bool residual_window_ = false;  ///< the basis width allows the window (init())
  double ahead_distance_[K] = {};
  double ahead_alpha_[K][A] = {};
  double t0_ = 0.0;
  double still_time_ = 0.0;

  Eigen::Matrix<double, N, O> obs_y_ = Eigen::Matrix<double, N, O>::Zero();
  double obs_t_[O] = {};
  int obs_count_ = 0;
  int pending_next_ = -1;  ///< stored observations [0, pending_next_] still to condition (newest first)
  bool final_ = false;    ///< task fixed (T_obs reached)
  bool choice_deferred_ = false;  ///< defer_choice: the previous call left its provisional choice to the next call

  double distance_[K] = {};
  double alpha_distance_[K][A] = {};
  int alpha_done_[K][A] = {};  ///< pushes included in alpha_distance_ (the first ones, in push order)
  int alpha_pushes_ = 0;       ///< pushes so far this motion
  int work_left_ = 0;          ///< S18 residuals left in this call's lazy_alpha_budget
  double alpha_bound_ = HUGE_VAL;  ///< sums above it are left lazy (lazy_alpha_ratio x the best at the last choice)
  int distance_samples_ = 0;

  int task_ = -1;
  int alpha_index_ = -1;
  double alpha_ = 0.0;
  double duration_ = 1.0;
  Means mu_hat_ = Means::Zero();
  Covariance sigma_hat_[N];     ///< Sigma^ per trajectory: the lower triangle (the strict upper one is never read)
  bool prior_pending_ = false;  ///< Sigma^ is still the chosen task's prior (adopt()): read from the table, sigma_hat_ not yet written

  Weights phi_ = Weights::Zero();
  Weights s_ = Weights::Zero();
};

}  // namespace prescient::promp
