// Running the built hexdual CLI from a test: its exit code and everything it printed
// (stdout and stderr), a fresh scratch folder, and a substring test.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace cli_test {

struct Run {
  int code = -1;     ///< exit code (-1 if the process did not exit normally)
  std::string out;   ///< stdout and stderr together
};

/// Runs `hexdual ARGS` in a shell, its output captured in `dir`/stdout.txt.
inline Run run(const std::string& args, const std::filesystem::path& dir) {
  const std::filesystem::path out = dir / "stdout.txt";
  const std::string cmd = std::string(HEXDUAL_CLI) + " " + args + " > " + out.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  r.out = ss.str();
  return r;
}

/// An empty folder under the temporary directory, named after the test and the process
/// (two test runs at once, e.g. in two clones, must not share it).
inline std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("hexdual_cli_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace cli_test
