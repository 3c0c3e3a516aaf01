#include "common/subcommand.hpp"

#include <cstdio>
#include <cstring>
#include <exception>

namespace prescient::tools {

std::vector<SubcommandEntry>& subcommands() {
  static std::vector<SubcommandEntry> all;
  return all;
}

Subcommand::Subcommand(const char* name, const char* help, SubcommandFn fn) {
  subcommands().push_back({name, help, fn});
}

int runSubcommands(const char* tool, int argc, char** argv) {
  auto usage = [&] {
    std::fprintf(stderr, "usage: %s <command> [options]\ncommands:\n", tool);
    for (const auto& s : subcommands()) std::fprintf(stderr, "  %-10s %s\n", s.name, s.help);
  };
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    usage();
    return argc < 2 ? 2 : 0;
  }
  for (const auto& s : subcommands()) {
    if (std::strcmp(argv[1], s.name) == 0) {
      std::vector<std::string> args(argv + 2, argv + argc);
      try {
        return s.fn(args);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
      }
    }
  }
  std::fprintf(stderr, "error: unknown command '%s'\n", argv[1]);
  usage();
  return 2;
}

}  // namespace prescient::tools
