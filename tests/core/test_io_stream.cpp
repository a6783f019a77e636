// The streaming I/O layer: base64 and zlib stages against the whole-string encoders and
// zlib itself, output patching, reading from memory, non-finite coordinates and
// oversized counts refused in every format, binary Gmsh 4.1 against files written by
// Gmsh 4.8.4, Gmsh integer data kept integral, the VTU element types written, progress
// silence off a terminal, and the CLI's global --quiet.
#include <filesystem>
#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <zlib.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <thread>

#include "../../core/src/io_common.hpp"  // the stream stages are internal; tested here
#include "test_io_util.hpp"

using namespace iotest;

namespace {

std::string pseudo_random_bytes(std::size_t n, unsigned seed) {
  std::string s(n, '\0');
  std::uint32_t x = seed * 2654435761u + 1;
  for (auto& c : s) {
    x = x * 1664525u + 1013904223u;
    // Runs of equal bytes, so that zlib has something to compress.
    c = static_cast<char>((x >> 28) < 3 ? 0 : (x >> 24));
  }
  return s;
}

/// Collects what a stage writes.
struct StringOut : io::ByteOut {
  std::string s;
  void write(const char* p, std::size_t n) override { s.append(p, n); }
  using io::ByteOut::write;
};

std::string read_all_bytes(io::ByteSource& src, std::size_t chunk) {
  std::string out;
  while (true) {
    const auto s = src.next(chunk);
    if (s.empty()) break;
    out.append(s);
  }
  return out;
}

}  // namespace

TEST_CASE("Base64Out streams the same text as base64_encode, whatever the write sizes", "[core][io][stream]") {
  for (std::size_t n : {0u, 1u, 2u, 3u, 4u, 100u, 65537u}) {
    const std::string bytes = pseudo_random_bytes(n, static_cast<unsigned>(n));
    std::string expect;
    io::base64_encode(bytes, expect);
    for (std::size_t piece : {1u, 2u, 5u, 4096u}) {
      StringOut sink;
      io::Base64Out enc(sink);
      for (std::size_t at = 0; at < n; at += piece) enc.write(bytes.data() + at, std::min(piece, n - at));
      enc.finish();
      INFO("n " << n << " piece " << piece);
      CHECK(sink.s == expect);
      CHECK(sink.s.size() == io::Base64Out::encoded_size(n));
    }
  }
}

TEST_CASE("Base64Decoder reads across concatenated padded streams in any piece sizes", "[core][io][stream]") {
  // VTK writes a compressed block's header and data as two base64 streams, each padded.
  const std::string a = pseudo_random_bytes(31, 1), b = pseudo_random_bytes(1000, 2);
  std::string text;
  io::base64_encode(a, text);
  text += "\n   ";
  io::base64_encode(b, text);
  text += "</DataArray>";
  for (std::size_t piece : {1u, 7u, 31u, 4096u}) {
    io::Base64Decoder dec(text, 0);
    std::string out;
    char buf[4096];
    while (true) {
      const std::size_t got = dec.read(buf, piece);
      out.append(buf, got);
      if (got < piece) break;
    }
    INFO("piece " << piece);
    CHECK(out == a + b);
    CHECK(text.substr(dec.pos(), 2) == "</");
  }
  // A base64 source of a given length, and its truncation.
  auto src = io::base64_bytes(io::Base64Decoder(text, 0), a.size() + b.size());
  CHECK(read_all_bytes(*src, 100) == a + b);
  auto longer = io::base64_bytes(io::Base64Decoder(text, 0), a.size() + b.size() + 1);
  CHECK_THROWS_AS(read_all_bytes(*longer, 100), Error);
}

TEST_CASE("ZlibOut blocks inflate back through zlib_blocks, and zlib itself agrees", "[core][io][stream]") {
  for (const std::size_t n : std::vector<std::size_t>{0, 1, io::ZlibOut::kBlock, 3 * io::ZlibOut::kBlock + 17}) {
    const std::string bytes = pseudo_random_bytes(n, 7);
    StringOut sink;
    io::ZlibOut z(sink);
    for (std::size_t at = 0; at < n; at += 1000) z.write(bytes.data() + at, std::min<std::size_t>(1000, n - at));
    z.finish();
    const auto& sizes = z.block_sizes();
    INFO("n " << n);
    REQUIRE(sizes.size() == (n + io::ZlibOut::kBlock - 1) / io::ZlibOut::kBlock);
    // Each block on its own is a zlib stream that zlib's uncompress() reads.
    std::size_t at = 0;
    for (std::size_t b = 0; b < sizes.size(); ++b) {
      std::string out(io::ZlibOut::kBlock, '\0');
      uLongf len = static_cast<uLongf>(out.size());
      REQUIRE(uncompress(reinterpret_cast<Bytef*>(out.data()), &len, reinterpret_cast<const Bytef*>(sink.s.data() + at),
                         static_cast<uLong>(sizes[b])) == Z_OK);
      CHECK(out.substr(0, len) == bytes.substr(b * io::ZlibOut::kBlock, len));
      at += sizes[b];
    }
    CHECK(at == sink.s.size());
    const std::uint64_t last = n == 0 ? 0 : n - (sizes.size() - 1) * io::ZlibOut::kBlock;
    const io::Input in = io::Input::buffer(sink.s);
    auto src = io::zlib_blocks(io::raw_bytes(&in, sink.s, 0, sink.s.size()), sizes, io::ZlibOut::kBlock, last);
    CHECK(src->size() == n);
    CHECK(read_all_bytes(*src, 777) == bytes);
  }
  // A corrupted block is an error, not garbage.
  const std::string bytes = pseudo_random_bytes(5000, 3);
  StringOut sink;
  io::ZlibOut z(sink);
  z.write(bytes.data(), bytes.size());
  z.finish();
  sink.s[sink.s.size() / 2] = static_cast<char>(sink.s[sink.s.size() / 2] ^ 0x5a);
  auto src = io::zlib_blocks(io::raw_bytes(nullptr, sink.s, 0, sink.s.size()), z.block_sizes(), io::ZlibOut::kBlock, 5000);
  CHECK_THROWS_AS(read_all_bytes(*src, 100000), Error);
}

TEST_CASE("Sink patches bytes already written out and bytes still buffered", "[core][io][stream]") {
  const std::string path = tmp("patch.bin");
  io::write_atomically(path, [](io::Sink& out) {
    out << "AAAA";
    const std::string big(io::Sink::kBuffer + 12345, 'x');
    out << big;  // the first bytes are now in the file
    out << "tail";
    out.patch(0, "BB");                           // in the file
    out.patch(out.tell() - 4, "TA");              // in the buffer
    out.patch(io::Sink::kBuffer + 4, "yy");       // in the file, after the large block
    CHECK_THROWS_AS(out.patch(out.tell() - 1, "zz"), Error);  // past the end
  });
  const std::string text = read_text(path);
  REQUIRE(text.size() == 4 + io::Sink::kBuffer + 12345 + 4);
  CHECK(text.substr(0, 6) == "BBAAxx");
  CHECK(text.substr(io::Sink::kBuffer + 4, 3) == "yyx");
  CHECK(text.substr(text.size() - 5) == "xTAil");
}

TEST_CASE("a write that fails midway (file size limit) leaves the old file and no temporary", "[core][io][stream]") {
  // The writers stream: by the time the limit is hit, megabytes are already in the
  // temporary file. RLIMIT_FSIZE makes write() fail with EFBIG there (SIGXFSZ ignored).
  const HexMesh m = attributed_lattice(30, 30, 30);  // ~2.5 MB as binary VTU
  const fs::path d = scratch() / "fsize";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string target = (d / "out.vtu").string();
  write_text(target, "old content");
  rlimit old{};
  REQUIRE(::getrlimit(RLIMIT_FSIZE, &old) == 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = 1 << 20;
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &small) == 0);
  std::string msg;
  WriteOptions o;
  o.binary = true;
  try {
    write_mesh(m, target, o);
  } catch (const Error& e) {
    msg = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  INFO(msg);
  CHECK(msg.find(target) != std::string::npos);
  CHECK(msg.find("write failed") != std::string::npos);
  CHECK(read_text(target) == "old content");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++files;
  CHECK(files == 1);
}

TEST_CASE("read_mesh_buffer reads what read_mesh reads", "[core][io][stream]") {
  for (const char* name : {"two_hex_ascii.vtu", "two_hex_appended_zlib.vtu", "two_hex_42.vtk", "two_hex_51.vtk", "two_hex.mesh",
                           "two_hex_22.msh", "two_hex_41.msh", "two_hex.ovm", "gmsh484_box_bin41.msh"}) {
    INFO(name);
    const std::string text = read_text(fixture(name));
    const HexMesh a = read_mesh(fixture(name));
    const HexMesh b = read_mesh_buffer(text, MeshFormat::Auto, name);
    check_same_geometry(a, b);
    CHECK(a.hex_attributes().all().size() == b.hex_attributes().all().size());
  }
  // Errors name the given name.
  try {
    (void)read_mesh_buffer("# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n0 0 0\n",
                           MeshFormat::Auto, "memory.vtk");
    FAIL("no error");
  } catch (const ParseError& e) {
    CHECK(std::string(e.what()).rfind("memory.vtk:", 0) == 0);
  }
}

// The format writers without write_mesh's refusal of non-finite coordinates: files that
// hexdual never writes, but another program may, for the readers' side of the test below.
static void write_unchecked(const HexMesh& m, const std::string& path, const WriteOptions& o) {
  const MeshFormat f = o.format == MeshFormat::Auto ? format_from_path(path) : o.format;
  io::write_atomically(path, [&](io::Sink& s) {
    switch (f) {
      case MeshFormat::VtkLegacy: io::write_vtk(m, s, o); break;
      case MeshFormat::Vtu: io::write_vtu(m, s, o); break;
      case MeshFormat::Medit: io::write_medit(m, s); break;
      case MeshFormat::Gmsh22: io::write_gmsh(m, s, false, false); break;
      case MeshFormat::Gmsh41: io::write_gmsh(m, s, true, o.binary); break;
      case MeshFormat::Ovm: io::write_ovm(m, s); break;
      case MeshFormat::Exodus: break;  // written by path (io_exodus.cpp), not through a Sink
      case MeshFormat::Auto: break;
    }
  });
}

TEST_CASE("non-finite coordinates are refused in every format, naming the point", "[core][io][errors]") {
  struct Case {
    std::string ext;
    WriteOptions o;
    bool text;  // a line number is expected
  };
  std::vector<Case> cases;
  for (bool b : {false, true}) {
    WriteOptions o;
    o.binary = b;
    cases.push_back({".vtk", o, !b});
    o.vtk_version = "5.1";
    cases.push_back({".vtk", o, !b});
  }
  for (int mode = 0; mode < 4; ++mode) {
    WriteOptions o;
    o.binary = mode > 0;
    o.compress = mode == 2;
    if (mode == 3) o.vtu_binary = VtuBinary::Inline;
    cases.push_back({".vtu", o, mode == 0});
  }
  for (bool b : {false, true}) {
    WriteOptions o;
    o.binary = b;
    cases.push_back({".msh", o, true});  // binary Gmsh names the section's line and the byte offset
  }
  {
    WriteOptions o;
    o.format = MeshFormat::Gmsh22;
    cases.push_back({".msh", o, true});
  }
  cases.push_back({".mesh", {}, true});
  cases.push_back({".ovm", {}, true});
  int i = 0;
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), HUGE_VAL, -HUGE_VAL})
    for (const Case& c : cases) {
      HexMesh m = attributed_lattice(2, 2, 2);
      m.points_mutable()[13].y = bad;  // the centre point of the 3x3x3 lattice
      const std::string path = tmp("nonfinite" + std::to_string(i++) + c.ext);
      // hexdual's writer refuses it (issue 26: no non-finite coordinate is ever written),
      // leaving no file; another program's file is refused by the reader.
      std::filesystem::remove(path);
      try {
        write_mesh(m, path, c.o);
        FAIL("write_mesh wrote a non-finite coordinate to " << path);
      } catch (const Error& e) {
        CHECK(std::string(e.what()).find("point 13 has a non-finite coordinate") != std::string::npos);
      }
      CHECK_FALSE(std::filesystem::exists(path));
      write_unchecked(m, path, c.o);
      INFO(path << " binary=" << c.o.binary << " compress=" << c.o.compress);
      const std::string msg = expect_read_error(path, c.text);
      INFO(msg);
      CHECK(msg.find("point 13 ") != std::string::npos);
      CHECK(msg.find("non-finite") != std::string::npos);
    }
}

TEST_CASE("counts beyond 32-bit ids, and numbers that overflow, are refused before allocating", "[core][io][errors]") {
  const std::string path = tmp("huge.vtk");
  // Each file is a few hundred bytes that announces billions of entities: the count is
  // refused when read, so nothing is sized from it (a 5*10^9-point array is 120 GB).
  const std::string vtk = read_text(fixture("two_hex_42.vtk"));
  expect_corruption_error(vtk, "POINTS 12 double", "POINTS 5000000000 double", path, "32-bit");
  expect_corruption_error(vtk, "POINTS 12 double", "POINTS 99999999999999999999 double", path, "overflows");
  expect_corruption_error(vtk, "CELLS 2 18", "CELLS 400000000 3600000000", path, "32-bit");
  expect_corruption_error(vtk, "CELLS 2 18", "CELLS 2 99999999999999999999", path, "overflows");
  const std::string vtk51 = read_text(fixture("two_hex_51.vtk"));
  expect_corruption_error(vtk51, "CELLS 3 16", "CELLS 400000001 3200000000", path, "32-bit");

  const std::string vtu_path = tmp("huge.vtu");
  const std::string vtu = read_text(fixture("two_hex_ascii.vtu"));
  expect_corruption_error(vtu, "NumberOfPoints=\"12\"", "NumberOfPoints=\"5000000000\"", vtu_path, "32-bit");
  expect_corruption_error(vtu, "NumberOfCells=\"2\"", "NumberOfCells=\"400000000\"", vtu_path, "32-bit");
  expect_corruption_error(vtu, "NumberOfPoints=\"12\"", "NumberOfPoints=\"99999999999999999999\"", vtu_path, "overflows");

  const std::string msh_path = tmp("huge.msh");
  const std::string v22 = read_text(fixture("two_hex_22.msh"));
  expect_corruption_error(v22, "$Nodes\n12\n", "$Nodes\n5000000000\n", msh_path, "32-bit");
  const std::string v41 = read_text(fixture("two_hex_41.msh"));
  expect_corruption_error(v41, "$Nodes\n2 12 5 977", "$Nodes\n2 5000000000 5 977", msh_path, "32-bit");
  expect_corruption_error(v41, "$Nodes\n2 12 5 977", "$Nodes\n2 99999999999999999999 5 977", msh_path, "overflows");

  const std::string mesh_path = tmp("huge.mesh");
  const std::string medit = read_text(fixture("two_hex.mesh"));
  expect_corruption_error(medit, "Vertices\n12\n", "Vertices\n5000000000\n", mesh_path, "32-bit");
  expect_corruption_error(medit, "Hexahedra\n2\n", "Hexahedra\n400000000\n", mesh_path, "32-bit");
  expect_corruption_error(medit, "Hexahedra\n2\n", "Hexahedra\n99999999999999999999\n", mesh_path, "overflows");

  const std::string ovm_path = tmp("huge.ovm");
  const std::string ovm = read_text(fixture("two_hex.ovm"));
  expect_corruption_error(ovm, "Vertices\n12\n", "Vertices\n5000000000\n", ovm_path, "32-bit");
  expect_corruption_error(ovm, "Polyhedra\n2\n", "Polyhedra\n400000000\n", ovm_path, "32-bit");

  // A value that does not fit the array's declared type is refused, never wrapped.
  HexMesh m = attributed_lattice(1, 1, 1);
  write_mesh(m, path);
  std::string text = read_text(path);
  expect_corruption_error(text, "SCALARS material int 1\nLOOKUP_TABLE default\n-1",
                          "SCALARS material unsigned_char 1\nLOOKUP_TABLE default\n300", path, "does not fit");
  expect_corruption_error(text, "SCALARS material int 1\nLOOKUP_TABLE default\n-1",
                          "SCALARS material int 1\nLOOKUP_TABLE default\n2147483648", path, "does not fit");
}

TEST_CASE("binary Gmsh 4.1 written by Gmsh 4.8.4 reads as its ASCII twin", "[core][io][gmsh]") {
  // tests/data/io/gmsh484_box.geo meshed by Gmsh 4.8.4 (Debian 12):
  //   gmsh -3 gmsh484_box.geo -format msh41 -bin -o gmsh484_box_bin41.msh   (and without -bin)
  // A 2x2 transfinite quad surface extruded in 2 layers: 2*2*2 = 8 hexes, 3*3*3 = 27
  // nodes, with 0-2D elements on every entity, physical volume 7.
  const HexMesh b = read_mesh(fixture("gmsh484_box_bin41.msh"));
  const HexMesh a = read_mesh(fixture("gmsh484_box_ascii41.msh"));
  CHECK(b.n_hexes() == 8);
  CHECK(b.n_vertices() == 27);
  check_same_geometry(a, b);
  check_attribute(a.hex_attributes(), b.hex_attributes(), "gmsh_physical");
  check_attribute(a.hex_attributes(), b.hex_attributes(), "gmsh_entity");
  for (auto p : b.hex_attributes().get<std::int32_t>("gmsh_physical")) CHECK(p == 7);
  CHECK(min_volume(b) == Approx(1.0 / 8));  // unit cube in 8 equal hexes
  truncation_sweep(read_text(fixture("gmsh484_box_bin41.msh")), ".msh", MeshFormat::Auto, 7);
}

TEST_CASE("binary Gmsh 4.1 round trip, and Gmsh data keeps int32 attributes integral", "[core][io][gmsh]") {
  HexMesh m = attributed_lattice(3, 2, 2);
  // A float64 attribute whose values happen to be integers must stay float64.
  auto lv = m.hex_attributes().add<double>("level");
  for (std::size_t h = 0; h < m.n_hexes(); ++h) lv[h] = static_cast<double>(h % 2);
  for (MeshFormat f : {MeshFormat::Gmsh41, MeshFormat::Gmsh22})
    for (bool binary : {false, true}) {
      if (binary && f == MeshFormat::Gmsh22) {
        WriteOptions o;
        o.format = f;
        o.binary = true;
        CHECK_THROWS_AS(write_mesh(m, tmp("b22.msh"), o), Error);  // binary is written as 4.1 only
        continue;
      }
      WriteOptions o;
      o.format = f;
      o.binary = binary;
      const std::string path = tmp(std::string("int_") + (binary ? "b" : "a") + (f == MeshFormat::Gmsh41 ? "41" : "22") + ".msh");
      write_mesh(m, path, o);
      INFO(path);
      const std::string text = read_text(path);
      CHECK(text.rfind(std::string("$MeshFormat\n") + (f == MeshFormat::Gmsh41 ? "4.1" : "2.2") + (binary ? " 1 8\n" : " 0 8\n"), 0) == 0);
      CHECK(text.find("\"material:int32\"") != std::string::npos);
      const HexMesh r = read_mesh(path);
      check_same_geometry(m, r);
      for (const char* a : {"material", "quality", "level"}) check_attribute(m.hex_attributes(), r.hex_attributes(), a);
      for (const char* a : {"temperature", "vid"}) check_attribute(m.vertex_attributes(), r.vertex_attributes(), a);
      if (binary) truncation_sweep(text, ".msh", MeshFormat::Auto, 61);
    }
  // A view named like an int32 one whose values are not integers stays float64, unrenamed.
  const std::string path = tmp("notint.msh");
  std::string text = read_text(fixture("two_hex_41.msh"));
  const auto at = text.find("$ElementData\n1\n\"");
  REQUIRE(at != std::string::npos);
  const auto q = text.find('"', at + 16);
  text.insert(q, ":int32");
  write_text(path, text);
  const HexMesh r = read_mesh(path);
  const std::string name = text.substr(at + 16, q - at - 16) + ":int32";
  const Attribute* a = r.hex_attributes().find(name);
  REQUIRE(a != nullptr);
  CHECK(!a->is_int());
}

TEST_CASE("VTU is written with Int32 connectivity and offsets, UInt8 types, patched offsets", "[core][io][vtu]") {
  // 20^3 hexes: connectivity is 256,000 bytes, eight zlib blocks of 32 KiB.
  const HexMesh m = attributed_lattice(20, 20, 20);
  for (VtuBinary layout : {VtuBinary::AppendedRaw, VtuBinary::AppendedBase64, VtuBinary::Inline})
    for (bool compress : {false, true}) {
      WriteOptions o;
      o.binary = true;
      o.compress = compress;
      o.vtu_binary = layout;
      const std::string path = tmp("types" + std::to_string(static_cast<int>(layout)) + (compress ? "z" : "") + ".vtu");
      write_mesh(m, path, o);
      INFO(path);
      const std::string text = read_text(path);
      CHECK(text.find("type=\"Int32\" Name=\"connectivity\"") != std::string::npos);
      CHECK(text.find("type=\"Int32\" Name=\"offsets\"") != std::string::npos);
      CHECK(text.find("type=\"UInt8\" Name=\"types\"") != std::string::npos);
      if (layout != VtuBinary::Inline) {
        // Offsets strictly increase from 0, in the order of the arrays.
        std::vector<long long> offsets;
        for (auto p = text.find("offset=\""); p != std::string::npos; p = text.find("offset=\"", p + 1))
          offsets.push_back(std::atoll(text.c_str() + p + 8));
        REQUIRE(offsets.size() == 9);  // 3 + 2 attributes, Points, 3 cell arrays
        CHECK(offsets[0] == 0);
        for (std::size_t k = 1; k < offsets.size(); ++k) CHECK(offsets[k] > offsets[k - 1]);
      }
      const HexMesh r = read_mesh(path);
      check_same_geometry(m, r);
      for (const char* a : {"material", "quality", "ijk"}) check_attribute(m.hex_attributes(), r.hex_attributes(), a);
      for (const char* a : {"temperature", "vid"}) check_attribute(m.vertex_attributes(), r.vertex_attributes(), a);
    }
}

TEST_CASE("Progress draws nothing when stderr is not a terminal, or when quiet", "[core][progress]") {
  const std::string path = tmp("stderr.txt");
  std::fflush(stderr);
  const int saved = ::dup(2);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  REQUIRE(fd >= 0);
  ::dup2(fd, 2);
  ::close(fd);
  const bool enabled = Progress::enabled();
  {
    Progress p("reading something big", 1000);
    p.advance(1);
    std::this_thread::sleep_for(std::chrono::milliseconds(600));  // past the half-second delay
    for (int i = 0; i < 999; ++i) p.advance(1);
    Progress unknown("computing", 0);
  }
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  CHECK(!enabled);
  CHECK(read_text(path).empty());
  Progress::set_quiet(true);
  CHECK(!Progress::enabled());
  CHECK(Progress::quiet());
  Progress::set_quiet(false);
}

TEST_CASE("every command accepts the global --quiet, before or after its name", "[core][io][cli]") {
  const std::string cli = HEXDUAL_CLI;
  const std::string in = fixture("two_hex_41.msh");
  const std::string out = tmp("quiet.txt");
  for (const std::string& args : {"--quiet info \"" + in + "\"", "info \"" + in + "\" --quiet", "info --quiet \"" + in + "\" --json"}) {
    INFO(args);
    const std::string cmd = "\"" + cli + "\" " + args + " > \"" + out + "\" 2>&1";
    CHECK(std::system(cmd.c_str()) == 0);
    const bool text_report = read_text(out).find("12 vertices") != std::string::npos;
    CHECK(text_report == (args.find("--json") == std::string::npos));
  }
  CHECK(std::system(("\"" + cli + "\" --quiet > \"" + out + "\" 2>&1").c_str()) != 0);  // no command
}
