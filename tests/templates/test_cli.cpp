// The hexdual templates command: enumerate, list and export, through the built CLI.
#include <catch2/catch.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>

#include "hexdual/core/io.hpp"
#include "hexdual/templates/template.hpp"

namespace {

struct Run {
  int status = -1;
  std::string out;
};

Run run(const std::string& args) {
  Run r;
  const std::string cmd = std::string(HEXDUAL_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("templates enumerate --json gives the Appendix A numbers", "[templates][cli]") {
  const Run r = run("templates enumerate --json");
  REQUIRE(r.status == 0);
  CHECK(has(r.out, "\"valid_face_classes\":14"));
  CHECK(has(r.out, "\"odd_parity\":3"));
  CHECK(has(r.out, "\"acceptable\":10"));
  CHECK(has(r.out, "\"filled\":6"));
  CHECK(has(r.out, "\"classes\":["));
  CHECK(has(r.out, "\"template\":\"vertex-pillow\""));
  const Run t = run("templates enumerate");
  CHECK(t.status == 0);
  CHECK(has(t.out, "14 classes"));
}

TEST_CASE("templates list --json names every template with its quality", "[templates][cli]") {
  const Run r = run("templates list --json");
  REQUIRE(r.status == 0);
  CHECK(has(r.out, "{\"templates\":["));
  for (const char* name : {"face-pillow", "edge-pillow", "vertex-pillow", "two-slabs", "one-to-six", "one-to-eight",
                           "full-27", "face-13"})
    CHECK(has(r.out, std::string("\"name\":\"") + name + "\""));
  CHECK(has(r.out, "\"family\":\"2-refinement\""));
  CHECK(has(r.out, "\"family\":\"3-refinement\""));
  for (const char* key : {"\"hexes\":", "\"vertices\":", "\"pattern\":", "\"min\":", "\"ave\":"}) CHECK(has(r.out, key));
}

TEST_CASE("templates export writes a mesh or a template file", "[templates][cli]") {
  const std::string vtk = "cli-export-test.vtk";
  Run r = run("templates export vertex-pillow -o " + vtk);
  REQUIRE(r.status == 0);
  const hexdual::HexMesh m = hexdual::read_mesh(vtk);
  CHECK(m.n_hexes() == 4);
  CHECK(m.n_vertices() == 15);
  std::remove(vtk.c_str());
  const std::string tmpl = "cli-export-test.tmpl";
  r = run("templates export one-to-six -o " + tmpl);
  REQUIRE(r.status == 0);
  CHECK(hexdual::templates::load_template(tmpl).hexes.size() == 6);
  std::remove(tmpl.c_str());
}

TEST_CASE("templates: usage errors", "[templates][cli]") {
  CHECK(run("templates").status == 2);
  CHECK(run("templates frobnicate").status == 2);
  CHECK(run("templates export").status == 2);
  const Run r = run("templates export no-such -o x.vtk");
  CHECK(r.status == 1);
  CHECK(has(r.out, "no template named 'no-such'"));
  CHECK(run("templates --help").status == 0);
  CHECK(run("templates list --bogus").status == 2);
}
