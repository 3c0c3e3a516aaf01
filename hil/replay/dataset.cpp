// The replay's inputs (replay.hpp): a dataset split from its manifest, and the
// one-task ProMP sets trained in memory.
#include <fstream>
#include <sstream>

#include "common/output.hpp"
#include "promp/training.hpp"
#include "replay/replay.hpp"

namespace prescient::hil {

// Trains a one-task family in memory and fills the runtime tables.
std::unique_ptr<promp::PrimitiveSet<SmallSizes>> trainOneTaskSet(const std::string& dir, const std::string& dataset,
                                                                 std::vector<std::string>& names) {
  namespace pt = promp::training;
  const pt::Spec spec = pt::parseSpec(dir + "/" + dataset + ".spec");
  const pt::TrainedSet t = pt::trainSet(spec, pt::loadDemos(spec, dir));
  if (t.tasks.size() != 1 || t.basis != 25 || static_cast<int>(t.trajectories.size()) != controller::kChannels ||
      t.stdSamples != 101 || t.maxObservations != 200 || t.horizon != 100 || t.maxAlphas > 10)
    throw codegen::CodegenError(dir + "/" + dataset + ".spec: the replay's in-memory set needs 1 task, m = 25, 20 trajectories");
  auto set = std::make_unique<promp::PrimitiveSet<SmallSizes>>();
  set->basisWidth = t.basisWidth;
  set->handCount = static_cast<int>(t.handDims.size() / 3);
  for (std::size_t i = 0; i < t.handDims.size(); ++i) set->handDims[i] = t.handDims[i];
  const pt::TrainedTask& k = t.tasks[0];
  set->meanDuration[0] = k.meanDuration;
  set->alphaCount[0] = static_cast<int>(k.alphas.size());
  for (std::size_t a = 0; a < k.alphas.size(); ++a) set->alphas[0][a] = k.alphas[a];
  for (int n = 0; n < controller::kChannels; ++n) {
    for (int m = 0; m < 25; ++m) set->meanWeights[0][n][m] = k.mean[static_cast<std::size_t>(n)][m];
    for (int i = 0; i < 25; ++i)
      for (int j = 0; j < 25; ++j) set->covWeights[0][n][i * 25 + j] = k.cov[static_cast<std::size_t>(n)](i, j);
    for (int s = 0; s < 101; ++s) set->phaseStd[0][n][s] = k.phaseStd[static_cast<std::size_t>(n)][s];
  }
  names = {k.name};
  return set;
}

std::vector<std::pair<DemoInfo, Demonstration>> loadDatasetSplit(const std::string& dir, const std::string& dataset, const std::string& split) {
  const std::string manifest = dir + "/manifest.csv";
  std::ifstream in(manifest);
  if (!in) throw codegen::CodegenError(manifest + ": not found (build the 'datasets' target, or pass --data)");
  std::string line;
  std::getline(in, line);
  std::vector<std::pair<DemoInfo, Demonstration>> out;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    if (f.size() < 7 || f[0] != dataset || f[1] != split) continue;
    DemoInfo info{f[0], f[1], f[2], f[3], std::stoi(f[4]), f[5], std::stod(f[6])};
    Demonstration d = readDemo(dir + "/" + info.file);
    d.name = info.file;  // relative: the motion's network seed must not depend on where the datasets are
    out.push_back({info, std::move(d)});
  }
  if (out.empty()) throw codegen::CodegenError(manifest + ": no " + split + " motions of dataset '" + dataset + "'");
  return out;
}

}  // namespace prescient::hil
