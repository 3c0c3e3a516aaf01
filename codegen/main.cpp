// prescient-codegen: turns the robot's URDF and trained ProMPs into the static
// C++ tables in generated/. See README.md, "Code generator".
#include "common/subcommand.hpp"

int main(int argc, char** argv) { return prescient::tools::runSubcommands("prescient-codegen", argc, argv); }
