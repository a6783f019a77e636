// read_raw_mesh: a file the kernel refuses is still read, so checkers can count what is
// wrong with it instead of failing on it.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>

#include "hexdual/core/error.hpp"
#include "hexdual/core/io.hpp"

using namespace hexdual;

TEST_CASE("read_raw_mesh returns the cells the kernel refuses", "[core][io]") {
  const std::string path = std::string(HEXDUAL_TEST_DATA) + "/io/face_used_three_times.vtu";
  CHECK_THROWS_AS(read_mesh(path), TopologyError);
  try {
    (void)read_mesh(path);
  } catch (const TopologyError& e) {
    CHECK(e.kind() == TopologyError::Kind::FaceOverShared);
    CHECK(std::string(e.what()).find("face_used_three_times.vtu") != std::string::npos);
  }
  const RawMesh raw = read_raw_mesh(path);
  CHECK(raw.points.size() == 16);
  REQUIRE(raw.cells.size() == 3);
  CHECK(raw.cells[2] == HexCell{4, 5, 6, 7, 12, 13, 14, 15});
  CHECK(raw.points[15].z == 3.0);
}

TEST_CASE("hexdual check counts the over-shared face of a refused VTU file", "[core][io][cli]") {
  const std::string path = std::string(HEXDUAL_TEST_DATA) + "/io/face_used_three_times.vtu";
  const std::string out = "raw_check.json";
  const int rc = std::system((std::string(HEXDUAL_CLI) + " check " + path + " --json > " + out).c_str());
  CHECK(rc != 0);  // not conforming
  std::FILE* f = std::fopen(out.c_str(), "r");
  REQUIRE(f);
  std::string json;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) json.append(buf, n);
  std::fclose(f);
  std::remove(out.c_str());
  CHECK(json.find("\"faces_over_shared\":1") != std::string::npos);
  CHECK(json.find("\"conforming\":false") != std::string::npos);
}
