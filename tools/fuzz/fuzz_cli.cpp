// Fuzz target: the command line, in process (hexdual::cli::dispatch, what main() calls).
// The input is an argument vector: arguments separated by NUL bytes (at most 16, each at
// most 64 bytes), after the program name. Guards, so that a run can only do what a user
// could do in an empty folder:
// - each call runs in a private temporary folder (made once, with a small grid, a DEM
//   and a thesis node table as inputs; the working folder is restored after the call,
//   libFuzzer's corpus paths are relative to it), and any argument with a '/' is dropped: every path
//   the CLI opens or writes is a name in that folder ("-" is standard output, which goes
//   nowhere: std::cout and std::cerr are silenced during the call, the sanitizers' reports
//   are not, they write to the file descriptor);
// - --max-memory is dropped and the memory budget set to 64 MiB before each call, so
//   every reader, grid and refinement refuses what would need more (budget.hpp);
// - after each call every file but the inputs is removed.
// The contract checked: dispatch returns 0, 1 or 2 and nothing escapes (an exception or a
// sanitizer report is a crash).
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "fuzz_input.hpp"
#include "hexdual/core/budget.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/output.hpp"
#include "hexdual/core/progress.hpp"

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kInputs = {"g.vtu", "a.asc", "t.txt", "g.msh"};

std::string g_dir;   // the private folder
int g_home = -1;     // the folder libFuzzer runs in (its corpus paths are relative to it)

void setup() {
  if (!g_dir.empty()) return;
  g_dir = (access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp") + std::string("/hexdual-fuzz-cli-XXXXXX");
  g_home = ::open(".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (g_home < 0 || !mkdtemp(g_dir.data()) || chdir(g_dir.c_str()) != 0) __builtin_trap();
  hexdual::Progress::set_quiet(true);
  const hexdual::HexMesh g = hexdual::box_grid({2, 2, 2}, {2, 2, 2});
  hexdual::write_mesh(g, "g.vtu");
  hexdual::write_mesh(g, "g.msh");
  hexdual::write_output_file("a.asc", "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n1 2 3\n4 5 6\n");
  hexdual::write_output_file("t.txt", "nodes 8\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0 0 1\n6 1 0 1\n7 1 1 1\n8 nan nan nan\n"
                                      "hexes 1\n1 1 2 3 4 5 6 7 8\n");
  if (fchdir(g_home) != 0) __builtin_trap();
}

void clean() {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(".", ec)) {
    const std::string name = e.path().filename().string();
    if (std::find(kInputs.begin(), kInputs.end(), name) == kInputs.end()) fs::remove_all(e.path(), ec);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  setup();
  std::vector<std::string> args{"hexdual"};
  std::string cur;
  for (std::size_t i = 0; i <= size && args.size() <= 16; ++i) {
    if (i == size || data[i] == 0) {
      if (cur.find('/') == std::string::npos && cur.rfind("--max-memory", 0) != 0) args.push_back(cur);
      cur.clear();
    } else if (cur.size() < 64) {
      cur += static_cast<char>(data[i]);
    }
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  hexdual::set_memory_limit(std::uint64_t{64} << 20);
  if (chdir(g_dir.c_str()) != 0) __builtin_trap();
  std::ostringstream sink;
  auto* out = std::cout.rdbuf(sink.rdbuf());
  auto* err = std::cerr.rdbuf(sink.rdbuf());
  const int rc = hexdual::cli::dispatch(static_cast<int>(args.size()), argv.data());
  std::cout.rdbuf(out);
  std::cerr.rdbuf(err);
  clean();
  if (fchdir(g_home) != 0) __builtin_trap();
  hexdual::fuzz::require(rc == 0 || rc == 1 || rc == 2);
  return 0;
}
