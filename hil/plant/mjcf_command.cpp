// `prescient-hil mjcf [--urdf <model.urdf>] --out <dir>`
// The URDF -> MJCF step of the physics plant: writes <dir>/model.xml (the
// MuJoCo model the replay's --plant mujoco simulates) and <dir>/plant_model.md
// (every physics parameter and every replaced URDF inertia).
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/output.hpp"
#include "common/subcommand.hpp"
#include "plant/mujoco_plant.hpp"

namespace prescient::hil::plant {
namespace {

int runMjcf(const std::vector<std::string>& args) {
  std::string urdf = PRESCIENT_NANCY_URDF, out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw codegen::CodegenError("option " + args[i] + " needs a value");
      return args[++i];
    };
    if (args[i] == "--urdf") urdf = value();
    else if (args[i] == "--out") out = value();
    else throw codegen::CodegenError("unknown option '" + args[i] + "'");
  }
  if (out.empty()) throw codegen::CodegenError("mjcf: --out <dir> is required");
  const Mjcf m = buildMjcf(nancyMjcfOptions(urdf));
  std::filesystem::create_directories(out);
  for (const auto& [name, text] : {std::pair<std::string, std::string>{"model.xml", m.xml}, {"plant_model.md", m.report()}}) {
    std::ofstream f(std::filesystem::path(out) / name);
    f << text;
    if (!f) throw codegen::CodegenError(out + "/" + name + ": cannot write");
  }
  std::printf("wrote %s/{model.xml, plant_model.md}: %zu joints, %zu inertias replaced\n", out.c_str(), m.drives.size(), m.fixes.size());
  return 0;
}

const tools::Subcommand kMjcf{"mjcf", "build the MuJoCo model of the robot from its URDF (the --plant mujoco model)", &runMjcf};

}  // namespace
}  // namespace prescient::hil::plant
