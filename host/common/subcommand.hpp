#pragma once
// Subcommand registry for the host tools (prescient-codegen, prescient-hil).
// A sub-folder defines `static const Subcommand kMine{"name", "help", &run};`
// in a source file compiled into the executable; main() dispatches on argv[1].
#include <string>
#include <vector>

namespace prescient::tools {

using SubcommandFn = int (*)(const std::vector<std::string>& args);

struct Subcommand {
  Subcommand(const char* name, const char* help, SubcommandFn fn);
};

struct SubcommandEntry {
  const char* name;
  const char* help;
  SubcommandFn fn;
};

/// All registered subcommands (host-side, built during static initialisation).
std::vector<SubcommandEntry>& subcommands();

/// Dispatches argv[1] to its subcommand; prints usage on no/unknown command.
/// Exceptions escaping a subcommand are printed as one "error: ..." line, exit 1.
int runSubcommands(const char* tool, int argc, char** argv);

}  // namespace prescient::tools
