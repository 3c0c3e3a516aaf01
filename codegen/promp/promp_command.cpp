// prescient-codegen promp --spec <file> --out <dir> [--data-root <dir>]
// Trains the ProMPs of a spec (see training.hpp / README.md) and writes
// <dir>/promp_tables.hpp, all or nothing.
#include <filesystem>
#include <iostream>

#include "common/output.hpp"
#include "common/sha256.hpp"
#include "common/subcommand.hpp"
#include "promp/training.hpp"

namespace {

int run(const std::vector<std::string>& args) {
  using prescient::codegen::CodegenError;
  std::string spec, out, data_root;
  for (std::size_t i = 0; i < args.size(); ++i) {
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw CodegenError("promp: " + args[i] + " needs a value");
      return args[++i];
    };
    if (args[i] == "--spec") spec = value();
    else if (args[i] == "--out") out = value();
    else if (args[i] == "--data-root") data_root = value();
    else if (args[i] == "--help" || args[i] == "-h") {
      std::cout << "usage: prescient-codegen promp --spec <file> --out <dir> [--data-root <dir>]\n";
      return 0;
    } else {
      throw CodegenError("promp: unknown argument '" + args[i] + "'");
    }
  }
  if (spec.empty() || out.empty()) throw CodegenError("promp: --spec and --out are required");
  namespace pt = prescient::promp::training;
  const pt::Spec s = pt::parseSpec(spec);
  const auto loaded = pt::loadDemos(s, data_root);
  const pt::TrainedSet set = pt::trainSet(s, loaded);
  std::vector<prescient::codegen::InputFile> inputs;
  inputs.push_back({std::filesystem::path(spec).filename().string(), prescient::codegen::sha256File(spec)});
  for (const auto& t : loaded)
    for (const auto& d : t.demos) inputs.push_back({d.name, d.sha256});
  const std::string header = pt::emitHeader(set, prescient::codegen::banner("prescient-codegen promp", inputs));
  prescient::codegen::writeOutputAtomically(out, {{"promp_tables.hpp", header}});
  std::cout << "promp: wrote " << out << "/promp_tables.hpp (" << set.tasks.size() << " task(s), "
            << set.trajectories.size() << " trajectories, " << set.basis << " basis functions)\n";
  return 0;
}

const prescient::tools::Subcommand kPromp{"promp", "train ProMPs from demonstrations into generated/<set>/", &run};

}  // namespace
