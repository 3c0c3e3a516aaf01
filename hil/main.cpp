// prescient-hil: host tools that run the real runtime (robot summary, replay,
// datasets, reports). See README.md.
#include "common/subcommand.hpp"

int main(int argc, char** argv) { return prescient::tools::runSubcommands("prescient-hil", argc, argv); }
