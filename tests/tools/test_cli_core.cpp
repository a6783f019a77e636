// The CLI's core commands run as a user runs them: hexdual grid, info and quality, their
// exit codes, JSON keys and values, and that a failing command leaves no output file.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Result {
  int rc = -1;
  std::string out, err;
};

const fs::path& dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("hexdual_cli_core_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Result hexdual(const std::string& args) {
  const fs::path out = dir() / "stdout.txt", err = dir() / "stderr.txt";
  const std::string cmd = "cd '" + dir().string() + "' && '" + std::string(HEXDUAL_CLI) + "' " + args + " > '" +
                          out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  Result r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// The number after "key": in a one-line JSON object (first occurrence).
double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  if (at == std::string::npos) FAIL("no key " << key << " in " << json);
  return std::stod(json.substr(at + key.size() + 3));
}
bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

const std::string jacksboro = std::string(HEXDUAL_EXAMPLES) + "/jacksboro_fault_dem.asc";
const std::string three_concave = std::string(HEXDUAL_EXAMPLES) + "/thesis-three-concave-template.txt";
const std::string dem_dir = std::string(HEXDUAL_TEST_DATA) + "/dem/";

}  // namespace

TEST_CASE("cli: grid --box, info and quality", "[tools][cli]") {
  const Result g = hexdual("grid --box 4x3x2 -o box.vtk");
  REQUIRE(g.rc == 0);
  CHECK(has(g.out, "24 hexes, 60 vertices"));
  CHECK(g.out.find('\n') == g.out.size() - 1);  // one line
  REQUIRE(fs::exists(dir() / "box.vtk"));

  const Result i = hexdual("info box.vtk --json");
  REQUIRE(i.rc == 0);
  CHECK(json_number(i.out, "hexes") == 24);
  CHECK(json_number(i.out, "vertices") == 60);
  CHECK(json_number(i.out, "faces") == 5 * 3 * 2 + 4 * 4 * 2 + 4 * 3 * 3);
  CHECK(json_number(i.out, "edges") == 4 * 4 * 3 + 5 * 3 * 3 + 5 * 4 * 2);
  CHECK(json_number(i.out, "boundary_faces") == 2 * (12 + 6 + 8));
  CHECK(has(i.out, "\"bbox\":[[0,0,0],[4,3,2]]"));
  CHECK(has(i.out, "\"structured\":[4,3,2]"));

  const Result q = hexdual("quality box.vtk --json --histogram");
  REQUIRE(q.rc == 0);
  CHECK(json_number(q.out, "elements") == 24);
  CHECK(json_number(q.out, "ave") == Approx(1));
  CHECK(json_number(q.out, "std") == Approx(0).margin(1e-12));
  CHECK(json_number(q.out, "min") == Approx(1));
  CHECK(json_number(q.out, "max") == Approx(1));
  CHECK(json_number(q.out, "inverted") == 0);
  CHECK(has(q.out, "\"counts\":["));

  const Result human = hexdual("quality box.vtk");
  REQUIRE(human.rc == 0);
  CHECK(has(human.out, "# Elements  Ave       Std Dev    Min       Max"));
  CHECK(has(human.out, "1.0000"));
}

TEST_CASE("cli: grid options --extent --origin --spacing --quality", "[tools][cli]") {
  REQUIRE(hexdual("grid --box 1x5x2 --extent 1,5,2 --origin 1,1,1 -o a.vtu").rc == 0);
  const Result i = hexdual("info a.vtu --json");
  CHECK(has(i.out, "\"structured\":[1,5,2]"));
  CHECK(has(i.out, "\"bbox\":[[1,1,1],[2,6,3]]"));
  REQUIRE(hexdual("grid --box 2x2x2 --spacing 0.5,0.5,2 --quality -o s.vtk").rc == 0);
  const std::string vtk = slurp(dir() / "s.vtk");
  CHECK(has(vtk, "scaled_jacobian"));
  CHECK(has(vtk, "ijk"));
  CHECK(has(hexdual("info s.vtk --json").out, "\"bbox\":[[0,0,0],[1,1,4]]"));
}

TEST_CASE("cli: terrain grid on the Jacksboro DEM", "[tools][cli]") {
  const Result g = hexdual("grid --dem '" + jacksboro + "' --columns 40x34 --layers 10 -o terrain.vtu");
  REQUIRE(g.rc == 0);
  CHECK(has(g.out, "13600 hexes"));
  CHECK(has(g.out, "equirectangular"));
  CHECK(has(g.out, "m per degree of longitude"));
  const Result i = hexdual("info terrain.vtu --json");
  CHECK(json_number(i.out, "hexes") == 13600);
  CHECK(has(i.out, "\"structured\":[40,34,10]"));
  const Result q = hexdual("quality terrain.vtu --json");
  CHECK(json_number(q.out, "elements") == 13600);
  CHECK(json_number(q.out, "inverted") == 0);
  CHECK(json_number(q.out, "min") > 0.5);
  const Result j = hexdual("grid --dem '" + jacksboro + "' --columns 8x6 --layers 3 --depth 500 -o t2.vtk --json");
  REQUIRE(j.rc == 0);
  CHECK(json_number(j.out, "depth") == 500);
  CHECK(json_number(j.out, "base") == -264);
  CHECK(has(j.out, "\"geographic\":true"));
}

TEST_CASE("cli: thesis node tables are read by info and quality", "[tools][cli]") {
  const Result q = hexdual("quality '" + three_concave + "' --json");
  REQUIRE(q.rc == 0);
  CHECK(json_number(q.out, "elements") == 177);
  CHECK(json_number(q.out, "skipped") == 23);
  CHECK(json_number(q.out, "ave") == Approx(0.1596).margin(5e-4));
  CHECK(json_number(q.out, "max") == Approx(0.9198).margin(5e-4));
  const Result human = hexdual("quality '" + three_concave + "'");
  CHECK(has(human.out, "skipped: 23 of 200"));
  const Result i = hexdual("info '" + three_concave + "' --json");
  CHECK(json_number(i.out, "hexes") == 200);
  CHECK(json_number(i.out, "vertices") == 369);
  CHECK(json_number(i.out, "complete_hexes") == 177);
  CHECK(has(i.out, "\"structured\":null"));
}

TEST_CASE("cli: errors exit non-zero with one line and leave no output file", "[tools][cli]") {
  struct Case {
    std::string args, out, words;
    int rc;
  };
  const Case cases[] = {
      {"grid --dem '" + dem_dir + "letters.asc' --columns 2x2 --layers 2 -o f1.vtk", "f1.vtk", "letters.asc:7:", 1},
      {"grid --dem '" + dem_dir + "missing_key.asc' --columns 2x2 --layers 2 -o f2.vtk", "f2.vtk", "cellsize", 1},
      {"grid --box 0x1x1 -o f3.vtk", "f3.vtk", "--box", 2},
      {"grid --box 2x2x2 --extent 1,2 -o f4.vtk", "f4.vtk", "--extent", 2},
      {"grid --box 2x2x2 -o f5.nope", "f5.nope", "extension", 2},  // a name the user gave: usage (issue 26)
      {"grid --box 2x2x2 --dem x.asc -o f6.vtk", "f6.vtk", "exactly one", 2},
      {"grid --dem '" + jacksboro + "' --columns 4x4 -o f7.vtk", "f7.vtk", "--layers", 2},
      {"grid --box 2x2x2 --bogus 1 -o f8.vtk", "f8.vtk", "unknown option", 2},
      {"quality missing.vtk -o f9.vtk", "f9.vtk", "missing.vtk", 1},
  };
  for (const auto& c : cases) {
    INFO(c.args);
    const Result r = hexdual(c.args);
    CHECK(r.rc == c.rc);
    CHECK_FALSE(fs::exists(dir() / c.out));
    CHECK(has(r.err, c.words));
    CHECK(r.err.find('\n') == r.err.size() - 1);
  }
  CHECK(hexdual("info").rc == 2);
  CHECK(hexdual("info nothing.vtk").rc == 1);
  CHECK(hexdual("quality").rc == 2);
  for (const char* cmd : {"grid", "info", "quality"}) {
    const Result h = hexdual(std::string(cmd) + " --help");
    CHECK(h.rc == 0);
    CHECK(has(h.out, std::string("usage: hexdual ") + cmd));
  }
}
