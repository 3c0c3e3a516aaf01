// The replay's inputs (replay.hpp): a dataset split from its manifest, and the
// one-task ProMP sets trained in memory.
#include <fstream>
#include <sstream>

#include "common/output.hpp"
#include "promp/tables.hpp"
#include "promp/training.hpp"
#include "replay/replay.hpp"

namespace prescient::hil {

// Trains a one-task family in memory and fills the runtime tables.
std::unique_ptr<promp::PrimitiveSet<SmallSizes>> trainOneTaskSet(const std::string& dir, const std::string& dataset,
                                                                 std::vector<std::string>& names) {
  namespace pt = promp::training;
  const pt::Spec spec = pt::parseSpec(dir + "/" + dataset + ".spec");
  const pt::TrainedSet t = pt::trainSet(spec, pt::loadDemos(spec, dir));
  using S = SmallSizes;  // fillSet checks the table sizes; the engine's are checked here
  if (static_cast<int>(t.tasks.size()) != S::kTasks || t.basis != S::kBasis || static_cast<int>(t.trajectories.size()) != S::kTrajectories ||
      t.std_samples != S::kStdSamples || t.max_observations != S::kMaxObservations || t.horizon != S::kHorizon || t.max_alphas > S::kMaxAlphas)
    throw codegen::CodegenError(dir + "/" + dataset + ".spec: the replay's in-memory set needs 1 task, m = 25, 20 trajectories");
  auto set = std::make_unique<promp::PrimitiveSet<SmallSizes>>();
  pt::fillSet(t, *set);
  names = {t.tasks[0].name};
  return set;
}

std::vector<DemoInfo> readManifest(const std::string& dir, const std::string& dataset, const std::string& split) {
  const std::string manifest = dir + "/manifest.csv";
  std::ifstream in(manifest);
  if (!in) throw codegen::CodegenError(manifest + ": not found (build the 'datasets' target, or pass --data)");
  std::string line;
  std::getline(in, line);
  std::vector<DemoInfo> out;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    if (f.size() < 7 || f[0] != dataset || f[1] != split) continue;
    out.push_back(DemoInfo{f[0], f[1], f[2], f[3], std::stoi(f[4]), f[5], std::stod(f[6])});
  }
  if (out.empty()) throw codegen::CodegenError(manifest + ": no " + split + " motions of dataset '" + dataset + "'");
  return out;
}

std::vector<std::pair<DemoInfo, Demonstration>> loadDatasetSplit(const std::string& dir, const std::string& dataset, const std::string& split) {
  std::vector<std::pair<DemoInfo, Demonstration>> out;
  for (const DemoInfo& info : readManifest(dir, dataset, split)) {
    Demonstration d = readDemo(dir + "/" + info.file);
    d.name = info.file;  // relative: the motion's network seed must not depend on where the datasets are
    out.push_back({info, std::move(d)});
  }
  return out;
}

}  // namespace prescient::hil
