// Format selection, every format x encoding round trip, atomic writes (a failed write
// leaves neither the target nor a temporary behind), base64, and `hexdual convert` end
// to end through the CLI binary.
#include <sys/stat.h>

#include <cstdlib>

#include "../../core/src/io_common.hpp"  // write_atomically and base64 are internal; tested here
#include "test_io_util.hpp"

using namespace iotest;

namespace {
std::size_t files_in(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = scratch() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST_CASE("format from extension and from name", "[core][io]") {
  CHECK(format_from_path("a/b.vtk") == MeshFormat::VtkLegacy);
  CHECK(format_from_path("B.VTU") == MeshFormat::Vtu);
  CHECK(format_from_path("x.mesh") == MeshFormat::Medit);
  CHECK(format_from_path("x.msh") == MeshFormat::Gmsh41);
  CHECK(format_from_path("x.ovm") == MeshFormat::Ovm);
  CHECK_THROWS_AS(format_from_path("x.stl"), Error);
  CHECK_THROWS_AS(format_from_path("dir.vtk/noext"), Error);
  CHECK(format_from_name("vtk") == MeshFormat::VtkLegacy);
  CHECK(format_from_name("vtu") == MeshFormat::Vtu);
  CHECK(format_from_name("mesh") == MeshFormat::Medit);
  CHECK(format_from_name("msh2") == MeshFormat::Gmsh22);
  CHECK(format_from_name("msh4") == MeshFormat::Gmsh41);
  CHECK(format_from_name("msh") == MeshFormat::Gmsh41);
  CHECK(format_from_name("ovm") == MeshFormat::Ovm);
  CHECK_THROWS_AS(format_from_name("stl"), Error);
}

TEST_CASE("every format and encoding round-trips points, cells and data", "[core][io]") {
  const HexMesh m = attributed_lattice(3, 3, 3);
  struct Case {
    std::string ext;
    WriteOptions o;
    bool data_as_double;  // data that comes back as float64 (none now: Gmsh keeps int32 as NAME:int32)
    bool has_data;        // MEDIT carries refs only
  };
  std::vector<Case> cases;
  for (const char* v : {"3.0", "4.2", "5.1"})
    for (bool b : {false, true}) {
      WriteOptions o;
      o.vtk_version = v;
      o.binary = b;
      cases.push_back({".vtk", o, false, true});
    }
  for (VtuBinary layout : {VtuBinary::AppendedRaw, VtuBinary::AppendedBase64, VtuBinary::Inline})
    for (int mode = 0; mode < 3; ++mode) {
      WriteOptions o;
      o.vtu_binary = layout;
      o.binary = mode > 0;
      o.compress = mode > 1;
      cases.push_back({".vtu", o, false, true});
    }
  for (MeshFormat f : {MeshFormat::Gmsh22, MeshFormat::Gmsh41}) {
    WriteOptions o;
    o.format = f;
    cases.push_back({".msh", o, false, true});
  }
  {
    WriteOptions o;
    o.binary = true;  // binary Gmsh 4.1
    cases.push_back({".msh", o, false, true});
  }
  cases.push_back({".mesh", {}, false, false});
  cases.push_back({".ovm", {}, false, true});
  int i = 0;
  for (const Case& c : cases) {
    INFO("case " << i << " " << c.ext << " binary=" << c.o.binary << " compress=" << c.o.compress);
    const std::string path = tmp("all" + std::to_string(i++) + c.ext);
    write_mesh(m, path, c.o);
    const HexMesh r = read_mesh(path);
    check_same_geometry(m, r);
    CHECK(min_volume(r) > 0);
    if (!c.has_data) continue;
    for (const char* a : {"material", "quality", "ijk"}) check_attribute(m.hex_attributes(), r.hex_attributes(), a, c.data_as_double);
    for (const char* a : {"temperature", "vid"}) check_attribute(m.vertex_attributes(), r.vertex_attributes(), a, c.data_as_double);
  }
}

TEST_CASE("attribute names with spaces survive the whitespace-separated formats", "[core][io]") {
  HexMesh m = attributed_lattice(1, 1, 1);
  auto a = m.hex_attributes().add<double>("name with spaces");
  a[0] = 2.5;
  for (const char* ext : {".vtk", ".vtu", ".ovm"}) {
    INFO(ext);
    const std::string path = tmp(std::string("names") + ext);
    write_mesh(m, path);
    const HexMesh r = read_mesh(path);
    CHECK(r.hex_attributes().get<double>("name with spaces")[0] == 2.5);
  }
}

TEST_CASE("failed writes leave no file behind", "[core][io][errors]") {
  const HexMesh m = attributed_lattice(2, 2, 2);
  SECTION("target is a directory") {
    const fs::path d = fresh_dir("target_dir");
    const fs::path target = d / "out.vtk";
    fs::create_directories(target);
    CHECK_THROWS_AS(write_mesh(m, target.string()), Error);
    CHECK(fs::is_directory(target));
    CHECK(files_in(d) == 1);
  }
  SECTION("directory does not exist") {
    const std::string target = (scratch() / "no_such_dir" / "out.vtu").string();
    try {
      write_mesh(m, target);
      FAIL("no error");
    } catch (const Error& e) {
      CHECK(std::string(e.what()).find(target) != std::string::npos);
    }
    CHECK(!fs::exists(target));
  }
  SECTION("directory not writable") {
    if (::geteuid() == 0) {
      WARN("running as root: permissions are not enforced, skipped");
    } else {
      const fs::path d = fresh_dir("readonly");
      fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec);
      CHECK_THROWS_AS(write_mesh(m, (d / "out.vtk").string()), Error);
      fs::permissions(d, fs::perms::owner_all);
      CHECK(files_in(d) == 0);
    }
  }
  SECTION("an error midway keeps the old file and removes the temporary") {
    const fs::path d = fresh_dir("midway");
    const std::string target = (d / "out.vtk").string();
    write_text(target, "old content");
    CHECK_THROWS_AS(io::write_atomically(target,
                                         [](io::Sink& out) {
                                           for (int k = 0; k < 300000; ++k) out << "partial data line\n";
                                           throw Error("simulated failure");
                                         }),
                    Error);
    CHECK(read_text(target) == "old content");
    CHECK(files_in(d) == 1);
  }
  SECTION("a bad VTK version is refused before anything is written") {
    const fs::path d = fresh_dir("badver");
    WriteOptions o;
    o.vtk_version = "6.0";
    CHECK_THROWS_AS(write_mesh(m, (d / "x.vtk").string(), o), Error);
    CHECK(files_in(d) == 0);
  }
}

TEST_CASE("read errors name the file, missing files too", "[core][io][errors]") {
  const std::string missing = tmp("does_not_exist.vtk");
  const std::string msg = expect_read_error(missing, false);
  CHECK(msg.find("cannot open") != std::string::npos);
  // A directory is not a mesh file.
  const fs::path d = fresh_dir("is_a_dir.vtu");
  (void)expect_read_error(d.string(), false);
  // Empty files of every format.
  for (const char* ext : {".vtk", ".vtu", ".mesh", ".msh", ".ovm"}) {
    const std::string p = tmp(std::string("empty") + ext);
    write_text(p, "");
    (void)expect_read_error(p, false);
  }
}

TEST_CASE("base64 encodes and decodes, including concatenated padded streams", "[core][io]") {
  const std::string a = "hexdual", b = "ab";
  std::string ea, eb;
  io::base64_encode(a, ea);
  io::base64_encode(b, eb);
  CHECK(ea == "aGV4ZHVhbA==");
  CHECK(eb == "YWI=");
  std::string out;
  const std::string joined = ea + "\n " + eb;
  io::base64_decode(joined, 0, 100, out);
  CHECK(out == a + b);
  out.clear();
  CHECK_THROWS_AS(io::base64_decode(std::string("aGV*"), 0, 3, out), Error);
}

TEST_CASE("hexdual convert end to end", "[core][io][cli]") {
  const std::string cli = HEXDUAL_CLI;
  const fs::path d = fresh_dir("convert");
  const std::string in = fixture("two_hex_41.msh");
  auto run = [&](const std::string& args) {
    const std::string cmd = "\"" + cli + "\" convert " + args + " > \"" + (d / "stdout.txt").string() + "\" 2> \"" +
                            (d / "stderr.txt").string() + "\"";
    return std::system(cmd.c_str());
  };
  const std::string out_vtu = (d / "a.vtu").string();
  REQUIRE(run("\"" + in + "\" \"" + out_vtu + "\" --compress") == 0);
  CHECK(read_text((d / "stdout.txt").string()) == "wrote " + out_vtu + ": 2 hexes, 12 vertices\n");
  check_two_hex(read_mesh(out_vtu));
  CHECK(read_text(out_vtu).find("vtkZLibDataCompressor") != std::string::npos);

  const std::string out_vtk = (d / "b.vtk").string();
  REQUIRE(run("\"" + out_vtu + "\" \"" + out_vtk + "\" --binary --vtk-version 5.1") == 0);
  CHECK(read_text(out_vtk).rfind("# vtk DataFile Version 5.1\nhexdual mesh\nBINARY\n", 0) == 0);
  const HexMesh b = read_mesh(out_vtk);
  check_two_hex(b);
  CHECK(b.hex_attributes().get<std::int32_t>("gmsh_physical")[1] == 200);

  // --format overrides the extension.
  const std::string out_odd = (d / "c.dat").string();
  REQUIRE(run("\"" + out_vtk + "\" \"" + out_odd + "\" --format ovm") == 0);
  check_two_hex(read_mesh(out_odd, MeshFormat::Ovm));

  REQUIRE(run("--help") == 0);
  CHECK(read_text((d / "stdout.txt").string()).find("usage: hexdual convert") != std::string::npos);

  // A bad input: non-zero exit, a one-line error naming the file, no output file.
  const std::string bad = (d / "bad.vtk").string();
  write_text(bad, "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n0 0 0\n");
  const std::string out_bad = (d / "never.vtu").string();
  CHECK(run("\"" + bad + "\" \"" + out_bad + "\"") != 0);
  CHECK(!fs::exists(out_bad));
  const std::string err = read_text((d / "stderr.txt").string());
  CHECK(err.find(bad + ":") != std::string::npos);
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);
  // Usage errors: unknown option, missing OUT, unknown format.
  CHECK(run("\"" + in + "\" \"" + out_bad + "\" --bogus") != 0);
  CHECK(run("\"" + in + "\"") != 0);
  CHECK(run("\"" + in + "\" \"" + (d / "x.stl").string() + "\"") != 0);
  CHECK(!fs::exists(out_bad));
}
