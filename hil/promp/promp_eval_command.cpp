// prescient-hil promp-eval --spec <spec> [--data-root <dir>] [--obs-std <m>]
// Leave-one-out evaluation of the PutasideBox ProMP set through the runtime
// engine: prints the Table S1-style RMS table and the S30 1 s / 2 s table.
#include <cstdio>
#include <iostream>

#include "common/subcommand.hpp"
#include "promp/loo.hpp"
#include "prescient/putaside_box/promp_tables.hpp"

namespace {

int run(const std::vector<std::string>& args) {
  using prescient::codegen::CodegenError;
  namespace gen = prescient::generated::putaside_box;
  namespace pe = prescient::hil::promp_eval;
  std::string spec = "codegen/promp/specs/putaside_box.spec", data_root;
  using Engine = prescient::promp::Engine<gen::Sizes>;
  Engine::Settings settings;
  double cov_floor = 0.0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw CodegenError("promp-eval: " + args[i] + " needs a value");
      return args[++i];
    };
    if (args[i] == "--spec") spec = value();
    else if (args[i] == "--data-root") data_root = value();
    else if (args[i] == "--obs-std") settings.observation_std.setConstant(std::stod(value()));
    else if (args[i] == "--fallback-margin") settings.fallback_margin = std::stod(value());
    else if (args[i] == "--recognition-seconds") settings.recognition_seconds = std::stod(value());
    else if (args[i] == "--cov-floor") cov_floor = std::stod(value());
    else if (args[i] == "--help" || args[i] == "-h") {
      std::cout << "usage: prescient-hil promp-eval [--spec <file>] [--data-root <dir>] [--obs-std <m>]\n"
                   "         [--fallback-margin <m>] [--recognition-seconds <s>] [--cov-floor <units^2>]\n";
      return 0;
    } else {
      throw CodegenError("promp-eval: unknown argument '" + args[i] + "'");
    }
  }
  pe::pt::Spec s = pe::pt::parseSpec(spec);
  if (cov_floor > 0.0) s.cov_floor = cov_floor;
  settings.onset_speed = s.onset_speed;
  settings.onset_window_seconds = s.onset_window;
  settings.catch_up_per_observation = gen::kMaxObservations;  // condition the whole window at recognition
  const auto loaded = pe::pt::loadDemos(s, data_root);
  // The tables measure the ProMP itself, so the S29 fall-back (which replaces
  // the prediction by the delayed reference) is off for them; a second run
  // with the configured margin counts the folds that would have fallen back.
  Engine::Settings noFallback = settings;
  noFallback.fallback_margin = 1e9;
  const pe::Report r = pe::runLeaveOneOut<gen::Sizes>(s, loaded, noFallback);
  std::cout << pe::formatReport(r, 1000.0, "mm");
  const pe::Report withFallback = pe::runLeaveOneOut<gen::Sizes>(s, loaded, settings);
  int folds = 0;
  for (const auto& f : withFallback.folds) folds += f.fallbacks > 0 ? 1 : 0;
  std::printf("\nWith the S29 fall-back (margin %.3f): %d of %zu folds fall back; S30 mean error then %.1f / %.1f mm "
              "(%.0f s / %.0f s ahead).\n",
              settings.fallback_margin, folds, withFallback.folds.size(), withFallback.mean.ahead[0] * 1000.0,
              withFallback.mean.ahead[1] * 1000.0, withFallback.aheadSeconds[0], withFallback.aheadSeconds[1]);
  return 0;
}

const prescient::tools::Subcommand kPrompEval{"promp-eval", "leave-one-out ProMP tables (Table S1, S30) on the demos",
                                              &run};

}  // namespace
