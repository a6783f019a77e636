// hexdual dual end to end: a grid written with write_mesh, the JSON report's keys and
// counts, and --export-sheets.
#include <unistd.h>
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "hexdual/core/io.hpp"
#include "test_dual_fixtures.hpp"

namespace {

std::string run(const std::string& cmd, int& status) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  status = pclose(p);
  return out;
}

}  // namespace

TEST_CASE("hexdual dual reports sheets and chords", "[dual][cli]") {
  const auto dir = std::filesystem::temp_directory_path() / ("hexdual-test-dual-cli-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string mesh = (dir / "grid.vtk").string();
  hexdual::write_mesh(fixtures::grid(2, 3, 4), mesh);
  int status = -1;
  const std::string json = run(std::string(HEXDUAL_CLI) + " dual " + mesh + " --json", status);
  CHECK(status == 0);
  CHECK(json.find("\"sheets\":9,") != std::string::npos);
  CHECK(json.find("\"chords\":26,") != std::string::npos);
  for (const char* key : {"\"sheet_list\"", "\"chord_list\"", "\"edges\"", "\"hexes\"", "\"closed\"", "\"self_intersecting\"",
                          "\"self_touching\"", "\"orientable\"", "\"euler\"", "\"boundary_loops\""})
    CHECK(json.find(key) != std::string::npos);
  const std::string out = (dir / "sheets").string();
  const std::string table = run(std::string(HEXDUAL_CLI) + " dual " + mesh + " --export-sheets " + out, status);
  CHECK(status == 0);
  CHECK(table.find("9 sheets") != std::string::npos);
  CHECK(std::filesystem::exists(dir / "sheets" / "sheet_0.obj"));
  CHECK(std::filesystem::exists(dir / "sheets" / "sheet_8.obj"));
  CHECK(std::filesystem::exists(dir / "sheets" / "boundary.obj"));
  CHECK(std::filesystem::exists(dir / "sheets" / "sheets.vtk"));
  run(std::string(HEXDUAL_CLI) + " dual " + mesh + " --sheet-format xyz 2>/dev/null", status);
  CHECK(status != 0);
  std::filesystem::remove_all(dir);
}
