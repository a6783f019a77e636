// The CLI's dispatch: global options, the command lookup, and the exit codes (0 success,
// 1 bad input, 2 usage). main.cpp calls it; so does the fuzz target over argument vectors
// (tools/fuzz/fuzz_cli.cpp), in process.
#include <algorithm>
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "cli.hpp"
#include "hexdual/core/budget.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/progress.hpp"

namespace hexdual::cli {

namespace {

void usage(std::ostream& os) {
  os << "hexdual - dual topology of all-hex meshes and conforming adaptive 2-refinement\n\n"
        "usage: hexdual [--quiet] [--max-memory SIZE] [--hexes-only] COMMAND [ARGS] (hexdual COMMAND --help\n"
        "for each)\n"
        "--quiet (anywhere on the line): no progress lines on stderr (they are shown only on a\n"
        "terminal, for long reads, writes and dual computations), nor notes on what a read skipped\n"
        "--hexes-only (anywhere on the line): read only the hexes of files that hold other 3-D cells\n"
        "(tetrahedra, prisms, pyramids), which are otherwise refused; a note says what was dropped\n"
        "--max-memory SIZE (anywhere on the line; 6G, 512M, ...): refuse, before allocating, any\n"
        "file, grid or refinement that would need more (default: HEXDUAL_MAX_MEMORY, else 3/4 of\n"
        "physical memory)\n\ncommands:\n";
  auto cmds = commands();
  std::sort(cmds.begin(), cmds.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& c : cmds) {
    os << "  " << c.name;
    for (std::size_t i = c.name.size(); i < 16; ++i) os << ' ';
    os << c.summary << '\n';
  }
}

}  // namespace

std::vector<std::string>& read_notes() {
  static std::vector<std::string> notes;
  return notes;
}

int dispatch(int argc, char** argv) {
  // --quiet and --max-memory are global: every command accepts them, before or after its name.
  std::vector<char*> args;
  bool quiet = false;
  default_read_options().hexes_only = false;  // dispatch may run more than once in a process (the fuzzer)
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (i > 0 && a == "--quiet") {
      quiet = true;
      continue;
    }
    if (i > 0 && a == "--hexes-only") {
      default_read_options().hexes_only = true;
      continue;
    }
    if (i > 0 && (a == "--max-memory" || a.rfind("--max-memory=", 0) == 0)) {
      std::string value;
      if (a == "--max-memory") {
        if (i + 1 >= argc) {
          std::cerr << "hexdual: option --max-memory needs a value (a size such as 6G or 512M)\n";
          return 2;
        }
        value = argv[++i];
      } else {
        value = a.substr(13);
      }
      const auto bytes = parse_memory_size(value);
      if (!bytes) {
        std::cerr << "hexdual: --max-memory: " << quote(value) << " is not a size (such as 6G, 512M, 1.5G or bytes)\n";
        return 2;
      }
      set_memory_limit(*bytes);
      continue;
    }
    args.push_back(argv[i]);
  }
  if (quiet) Progress::set_quiet(true);

  argc = static_cast<int>(args.size());
  args.push_back(nullptr);
  argv = args.data();
  if (argc < 2) {
    usage(std::cerr);
    return 2;
  }
  const std::string name = argv[1];
  // What a read skipped or turned into side sets: one line each on stderr, and kept for
  // the reports that list them (info).
  read_notes().clear();
  default_read_options().on_note = [quiet, name](const std::string& file, const std::string& note) {
    read_notes().push_back(file + ": " + note);
    if (!quiet) std::cerr << "hexdual " << name << ": " << file << ": " << note << '\n';
  };
  if (name == "--help" || name == "-h" || name == "help") {
    usage(std::cout);
    return 0;
  }
  if (name == "--version") {
    std::cout << "hexdual 0.1.0\n";
    return 0;
  }
  const auto& cmds = commands();
  // "templates list" style commands register as "templates"; they read argv[2] themselves.
  const auto it = std::find_if(cmds.begin(), cmds.end(), [&](const auto& c) { return c.name == name; });
  if (it == cmds.end()) {
    std::cerr << "hexdual: unknown command " << quote(name) << '\n';
    usage(std::cerr);
    return 2;
  }
  // Messages are one line: what a command quotes is escaped where it is quoted
  // (hexdual::quote); a newline that still reaches here is escaped too.
  auto one_line = [](const char* what) {
    std::string s;
    for (const char* p = what; *p; ++p) {
      const auto c = static_cast<unsigned char>(*p);
      if (c == '\n') s += "\\n";
      else if (c == '\r') s += "\\r";
      else if (c < 0x20 && c != '\t') s += "?";
      else s += static_cast<char>(c);
    }
    return s;
  };
  // An output to standard output ("-") carries the file: the command's report goes to
  // stderr instead, so that `hexdual convert in.vtu - --format vtk > out.vtk` is the mesh.
  struct ReportToStderr {
    std::streambuf* saved = nullptr;
    ~ReportToStderr() {
      if (saved) std::cout.rdbuf(saved);
    }
  } report;
  for (int i = 2; i < argc; ++i)
    if (!report.saved && std::string(argv[i]) == "-") report.saved = std::cout.rdbuf(std::cerr.rdbuf());
  try {
    return it->run(argc - 1, argv + 1);
  } catch (const UsageError& e) {
    std::cerr << "hexdual " << name << ": " << one_line(e.what()) << " (see hexdual " << name << " --help)\n";
    return 2;
  } catch (const FormatError& e) {  // a format name or a file name's extension: the user's words
    std::cerr << "hexdual " << name << ": " << one_line(e.what()) << " (see hexdual " << name << " --help)\n";
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "hexdual " << name << ": out of memory (the estimate of what this needs was below the limit, "
                 "" << format_bytes(memory_limit()) << "; lower it with --max-memory to be refused before allocating)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "hexdual " << name << ": " << one_line(e.what()) << '\n';
    return 1;
  }
}

}  // namespace hexdual::cli
