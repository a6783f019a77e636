// hexdual: command-line entry point. Dispatches to the registered subcommands.
#include <algorithm>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "hexdual/core/progress.hpp"

namespace {

void usage(std::ostream& os) {
  os << "hexdual - dual topology of all-hex meshes and conforming adaptive 2-refinement\n\n"
        "usage: hexdual [--quiet] COMMAND [ARGS] (hexdual COMMAND --help for each)\n"
        "--quiet (anywhere on the line): no progress lines on stderr (they are shown only on a\n"
        "terminal, for long reads, writes and dual computations)\n\ncommands:\n";
  auto cmds = hexdual::cli::commands();
  std::sort(cmds.begin(), cmds.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& c : cmds) {
    os << "  " << c.name;
    for (std::size_t i = c.name.size(); i < 16; ++i) os << ' ';
    os << c.summary << '\n';
  }
}

}  // namespace

int main(int argc, char** argv) {
  // --quiet is global: every command accepts it, before or after its name.
  std::vector<char*> args(argv, argv + argc);
  std::erase_if(args, [](const char* a) { return std::string(a) == "--quiet"; });
  if (static_cast<int>(args.size()) != argc) hexdual::Progress::set_quiet(true);
  argc = static_cast<int>(args.size());
  args.push_back(nullptr);
  argv = args.data();
  if (argc < 2) {
    usage(std::cerr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    usage(std::cout);
    return 0;
  }
  if (name == "--version") {
    std::cout << "hexdual 0.1.0\n";
    return 0;
  }
  const auto& cmds = hexdual::cli::commands();
  // "templates list" style commands register as "templates"; they read argv[2] themselves.
  const auto it = std::find_if(cmds.begin(), cmds.end(), [&](const auto& c) { return c.name == name; });
  if (it == cmds.end()) {
    std::cerr << "hexdual: unknown command '" << name << "'\n";
    usage(std::cerr);
    return 2;
  }
  try {
    return it->run(argc - 1, argv + 1);
  } catch (const hexdual::cli::UsageError& e) {
    std::cerr << "hexdual " << name << ": " << e.what() << " (see hexdual " << name << " --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hexdual " << name << ": " << e.what() << '\n';
    return 1;
  }
}
