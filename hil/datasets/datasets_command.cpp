// `prescient-hil datasets --out <dir> [--seed S]`: writes the three synthetic
// datasets (Multiple Tasks, Obstacles, Goals), a manifest and ProMP specs.
#include <cstdio>
#include <map>

#include "common/output.hpp"
#include "common/subcommand.hpp"
#include "datasets/datasets.hpp"

namespace prescient::hil {
namespace {

int runDatasets(const std::vector<std::string>& args) {
  DatasetOptions o;
  std::string out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw codegen::CodegenError("option " + args[i] + " needs a value");
      return args[++i];
    };
    if (args[i] == "--out") out = value();
    else if (args[i] == "--seed") o.seed = std::stoull(value());
    else if (args[i] == "--xsens") o.xsens_dir = value();
    else throw codegen::CodegenError("unknown option '" + args[i] + "'");
  }
  if (out.empty()) throw codegen::CodegenError("usage: prescient-hil datasets --out <dir> [--seed S] [--xsens <PutasideBox dir>]");
  const auto demos = generateDatasets(o);
  writeDatasets(out, demos);
  std::printf("%s", formatDatasetsReport(demos).c_str());
  std::printf("wrote %zu demonstrations to %s\n", demos.size(), out.c_str());
  return 0;
}

const tools::Subcommand kDatasets{"datasets", "generate the Multiple Tasks / Obstacles / Goals datasets (seeded)", &runDatasets};

}  // namespace
}  // namespace prescient::hil
