#pragma once
// Leave-one-out evaluation of a ProMP set on its own demonstrations, through
// the real runtime engine: for each demonstration, train on the others, replay
// it observation by observation, and measure Table S1-style RMS errors of the
// predicted motion and the S30 1 s / 2 s ahead errors against the delayed
// baseline. Host code (std containers, exceptions).
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "common/output.hpp"
#include "prescient/promp/engine.hpp"
#include "promp/tables.hpp"
#include "promp/training.hpp"

namespace prescient::hil::promp_eval {

namespace pt = prescient::promp::training;

using pt::fillSet;  // host/promp/tables.hpp

struct FoldResult {
  std::string task;
  std::string demo;
  double rms[4] = {0, 0, 0, 0};  ///< no obs, after recognition, after 1/4, after 1/2 (units of y)
  double ahead[2] = {0, 0};      ///< S30 mean |pred - truth| at aheadSeconds[i]
  double delayed[2] = {0, 0};    ///< same for the delayed reference (truth shifted)
  double alphaHat = 0, alphaTrue = 0;
  double recognitionTime = 0;    ///< t* at recognition (s)
  bool recognised = false;
  int fallbacks = 0;
};

struct Report {
  std::string set;
  double sample_rate_hz = 0;
  double aheadSeconds[2] = {1.0, 2.0};
  std::vector<FoldResult> folds;
  FoldResult mean;  ///< fold average
};

/// Fills rep.mean with the average over rep.folds (fall-backs summed).
inline void averageFolds(Report& rep) {
  FoldResult& m = rep.mean;
  m = FoldResult{};
  m.task = "mean";
  m.demo = "";
  const double nf = double(rep.folds.size());
  for (const FoldResult& fr : rep.folds) {
    for (int i = 0; i < 4; ++i) m.rms[i] += fr.rms[i] / nf;
    for (int i = 0; i < 2; ++i) {
      m.ahead[i] += fr.ahead[i] / nf;
      m.delayed[i] += fr.delayed[i] / nf;
    }
    m.alphaHat += fr.alphaHat / nf;
    m.alphaTrue += fr.alphaTrue / nf;
    m.recognitionTime += fr.recognitionTime / nf;
    m.fallbacks += fr.fallbacks;
  }
}

/// One test demonstration through the engine bound to `set` (already filled
/// from `trained`): Table S1 snapshots and S30 errors. `dims` selects the
/// trajectories the errors are taken over (empty: all N).
template <class Sizes>
FoldResult evaluateDemo(const pt::Spec& spec, const pt::TrainedSet& trained, std::size_t k, const std::string& taskName,
                        const pt::Demo& test, const typename promp::Engine<Sizes>::Settings& settings,
                        const promp::PrimitiveSet<Sizes>& set, promp::Engine<Sizes>& engineRef,
                        typename promp::Engine<Sizes>::Prediction& predRef, const double (&aheadSeconds)[2],
                        const std::vector<int>& dims) {
  using Engine = promp::Engine<Sizes>;
  using Vector = typename Engine::Vector;
  constexpr int N = Sizes::kTrajectories;
  const double rate = spec.sample_rate_hz;
  Engine* engine = &engineRef;
  typename Engine::Prediction* pred = &predRef;
  (void)set;
      const Eigen::MatrixXd y = pt::selectTrajectories(test, spec);
      const pt::MotionRange mr = pt::motionRange(y, spec.hand_dims, rate, spec.onset_speed, test.name, spec.onset_window);
      const double t0 = mr.first / rate;
      const double duration = (mr.last - mr.first) / rate;
      FoldResult fr;
      fr.task = taskName;
      fr.demo = test.name;
      fr.alphaTrue = duration / trained.tasks[k].mean_duration;
      auto row = [&](int r) { return Vector(y.row(r).transpose()); };
      auto rmsOver = [&](auto&& predictAt) {
        double s2 = 0;
        int cnt = 0;
        for (int r = mr.first; r <= mr.last; ++r) {
          const Vector e = predictAt(r / rate) - row(r);
          if (dims.empty()) {
            s2 += e.squaredNorm();
            cnt += N;
          } else {
            for (int d : dims) s2 += e(d) * e(d);
            cnt += int(dims.size());
          }
        }
        return std::sqrt(s2 / cnt);
      };
      {  // "no obs": the prior mean at the mean duration, from the true start
        const auto& task = trained.tasks[k];
        fr.rms[0] = rmsOver([&](double t) {
          Eigen::VectorXd phi(Sizes::kBasis);
          promp::evaluateBasis((t - t0) / task.mean_duration, trained.basis_width, phi);
          Vector out;
          for (int n = 0; n < N; ++n) out(n) = task.mean[std::size_t(n)].dot(phi);
          return out;
        });
      }
      auto check = [](promp::Status st, const char* what) {
        if (st != promp::Status::kOk) throw codegen::CodegenError(std::string(what) + " failed (" + promp::toString(st) + ")");
      };
      check(engine->init(set, settings), "engine init");
      auto engineAt = [&](double t) {
        check(engine->query(t, 0.0, *pred), "query");
        return Vector(pred->command);
      };
      int stage = 1;
      const int aheadRows[2] = {int(std::lround(aheadSeconds[0] * rate)), int(std::lround(aheadSeconds[1] * rate))};
      double aheadSum[2] = {0, 0}, delayedSum[2] = {0, 0};
      int aheadCount[2] = {0, 0};
      for (int r = 0; r < int(y.rows()); ++r) {
        const double t = r / rate;
        check(engine->observe(t, row(r)), "observe");
        if (!fr.recognised && engine->mode() == promp::Mode::kPredicting) {
          fr.recognised = true;
          fr.alphaHat = engine->alpha();
          fr.recognitionTime = t - engine->motionStart();
        }
        const double t_star = t - t0;
        // Snapshot at recognition (T_obs: the task is fixed, or none was close enough).
        if (stage == 1 && engine->counters().recognised + engine->counters().unrecognised > 0) {
          fr.rms[1] = rmsOver(engineAt);
          stage = 2;
        }
        if (stage == 2 && t_star >= 0.25 * duration) {
          fr.rms[2] = rmsOver(engineAt);
          stage = 3;
        }
        if (stage == 3 && t_star >= 0.5 * duration) {
          fr.rms[3] = rmsOver(engineAt);
          stage = 4;
        }
        if (r >= mr.first && r <= mr.last) {
          for (int i = 0; i < 2; ++i) {  // (S30) mean |pred - truth| over the motion
            if (r + aheadRows[i] > mr.last) continue;
            const Vector truth = row(r + aheadRows[i]);
            const Vector ep = (engineAt(t + aheadSeconds[i]) - truth).cwiseAbs(), ed = (row(r) - truth).cwiseAbs();
            if (dims.empty()) {
              aheadSum[i] += ep.sum();
              delayedSum[i] += ed.sum();
              aheadCount[i] += N;
            } else {
              for (int d : dims) {
                aheadSum[i] += ep(d);
                delayedSum[i] += ed(d);
              }
              aheadCount[i] += int(dims.size());
            }
          }
        }
      }
      for (int i = 0; i < 2; ++i) {
        fr.ahead[i] = aheadCount[i] ? aheadSum[i] / aheadCount[i] : 0.0;
        fr.delayed[i] = aheadCount[i] ? delayedSum[i] / aheadCount[i] : 0.0;
      }
      fr.fallbacks = int(engine->counters().fallbacks);
  return fr;
}

/// Runs all folds (every demo of every task). `settings` are the engine's.
template <class Sizes>
Report runLeaveOneOut(const pt::Spec& spec, const std::vector<pt::LoadedTask>& loaded,
                      const typename promp::Engine<Sizes>::Settings& settings) {
  using Engine = promp::Engine<Sizes>;
  Report rep;
  rep.set = spec.name;
  rep.sample_rate_hz = spec.sample_rate_hz;
  auto set = std::make_unique<promp::PrimitiveSet<Sizes>>();
  auto engine = std::make_unique<Engine>();
  auto pred = std::make_unique<typename Engine::Prediction>();
  for (std::size_t k = 0; k < loaded.size(); ++k) {
    for (std::size_t f = 0; f < loaded[k].demos.size(); ++f) {
      std::vector<pt::LoadedTask> train = loaded;
      train[k].demos.erase(train[k].demos.begin() + long(f));
      if (train[k].demos.size() < 2) throw codegen::CodegenError(spec.path + ": leave-one-out needs 3+ demos per task");
      const pt::TrainedSet trained = pt::trainSet(spec, train);
      fillSet(trained, *set);
      const pt::Demo& test = loaded[k].demos[f];
      FoldResult fr = evaluateDemo<Sizes>(spec, trained, k, loaded[k].name, test, settings, *set, *engine, *pred, rep.aheadSeconds, {});
      rep.folds.push_back(fr);
    }
  }
  averageFolds(rep);
  return rep;
}

/// Trains on all of `train` once and evaluates every demo of `test` (tasks
/// matched by name), errors over `dims` (empty: all trajectories).
template <class Sizes>
Report runTestSplit(const pt::Spec& spec, const std::vector<pt::LoadedTask>& train, const std::vector<pt::LoadedTask>& test,
                    const typename promp::Engine<Sizes>::Settings& settings, const std::vector<int>& dims) {
  using Engine = promp::Engine<Sizes>;
  Report rep;
  rep.set = spec.name;
  rep.sample_rate_hz = spec.sample_rate_hz;
  const pt::TrainedSet trained = pt::trainSet(spec, train);
  auto set = std::make_unique<promp::PrimitiveSet<Sizes>>();
  fillSet(trained, *set);
  auto engine = std::make_unique<Engine>();
  auto pred = std::make_unique<typename Engine::Prediction>();
  for (const pt::LoadedTask& t : test) {
    std::size_t k = trained.tasks.size();
    for (std::size_t i = 0; i < trained.tasks.size(); ++i)
      if (trained.tasks[i].name == t.name) k = i;
    if (k == trained.tasks.size()) throw codegen::CodegenError(spec.path + ": test task '" + t.name + "' has no trained primitive");
    for (const pt::Demo& d : t.demos)
      rep.folds.push_back(evaluateDemo<Sizes>(spec, trained, k, t.name, d, settings, *set, *engine, *pred, rep.aheadSeconds, dims));
  }
  averageFolds(rep);
  return rep;
}

/// The two tables as text (errors in mm when `scale` = 1000 for metres).
std::string formatReport(const Report& r, double scale, const std::string& unit);

}  // namespace prescient::hil::promp_eval
