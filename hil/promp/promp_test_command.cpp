// prescient-hil promp-test --dataset <name> [--data <datasets dir>] [--obs-std <y units>] [--recognition-seconds <s>]
// Table S1-style prediction errors (no obs / after recognition / 1/4 / 1/2 of
// the motion) and the S30 1 s / 2 s ahead errors of a dataset's ProMPs —
// trained on its training split — on its TEST split, over both hands (mm).
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "common/subcommand.hpp"
#include "prescient/multiple_tasks/promp_tables.hpp"
#include "promp/loo.hpp"
#include "replay/replay.hpp"

namespace {

namespace pe = prescient::hil::promp_eval;
using prescient::codegen::CodegenError;

template <class Sizes>
pe::Report evaluate(const pe::pt::Spec& spec, const std::vector<pe::pt::LoadedTask>& train, const std::vector<pe::pt::LoadedTask>& test,
                    double obs_std, double recognition_seconds) {
  typename prescient::promp::Engine<Sizes>::Settings settings;
  if (obs_std > 0) settings.observation_std.setConstant(obs_std);
  if (recognition_seconds > 0) settings.recognition_seconds = recognition_seconds;
  settings.onset_speed = spec.onset_speed;
  settings.onset_window_seconds = spec.onset_window;
  settings.catch_up_per_observation = Sizes::kMaxObservations;
  settings.fallback_margin = 1e9;  // the tables measure the ProMP itself
  return pe::runTestSplit<Sizes>(spec, train, test, settings, spec.hand_dims);
}

int run(const std::vector<std::string>& args) {
  std::string dataset = "multiple_tasks", dir = PRESCIENT_DATASETS_DIR;
  double obs_std = 0, recognition_seconds = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw CodegenError("promp-test: " + args[i] + " needs a value");
      return args[++i];
    };
    if (args[i] == "--dataset") dataset = value();
    else if (args[i] == "--data") dir = value();
    else if (args[i] == "--obs-std") obs_std = std::stod(value());
    else if (args[i] == "--recognition-seconds") recognition_seconds = std::stod(value());
    else throw CodegenError("promp-test: unknown argument '" + args[i] + "' (usage: promp-test --dataset <name> [--data <dir>])");
  }
  const pe::pt::Spec spec = pe::pt::parseSpec(dir + "/" + dataset + ".spec");
  const auto train = pe::pt::loadDemos(spec, dir);
  // The test split, grouped by task, from the datasets' manifest.
  std::map<std::string, pe::pt::LoadedTask> by_task;
  for (const prescient::hil::DemoInfo& info : prescient::hil::readManifest(dir, dataset, "test")) {
    auto& t = by_task[info.task];
    t.name = info.task;
    t.demos.push_back(pe::pt::readDemo(dir + "/" + info.file, info.file, spec.header_rows));
  }
  std::vector<pe::pt::LoadedTask> test;
  for (auto& [name, t] : by_task) test.push_back(std::move(t));
  const pe::Report r = dataset == "multiple_tasks" ? evaluate<prescient::generated::multiple_tasks::Sizes>(spec, train, test, obs_std, recognition_seconds)
                                                   : evaluate<prescient::hil::SmallSizes>(spec, train, test, obs_std, recognition_seconds);
  std::printf("Dataset '%s': ProMPs trained on the training split, evaluated on the %zu test motions (both hands)\n", dataset.c_str(),
              r.folds.size());
  std::cout << pe::formatReport(r, 1000.0, "mm");
  return 0;
}

const prescient::tools::Subcommand kPrompTest{"promp-test", "Table S1 / S30 errors of a dataset's ProMPs on its test split", &run};

}  // namespace
