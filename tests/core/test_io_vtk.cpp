// VTK legacy reader/writer: hand-written fixtures (5.1 offsets/connectivity, 4.2 rows,
// a big-endian BINARY file assembled byte by byte here), round trips, malformed input.
#include <algorithm>
#include <cstring>

#include "hexdual/core/grid.hpp"
#include "test_io_util.hpp"

using namespace iotest;

namespace {

// Big-endian packing written independently of the library's helpers.
void be32(std::string& s, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
}
void be64(std::string& s, std::uint64_t v) {
  for (int k = 7; k >= 0; --k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
}
void bef(std::string& s, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  be32(s, u);
}
void bed(std::string& s, double d) {
  std::uint64_t u;
  std::memcpy(&u, &d, 8);
  be64(s, u);
}

/// A 2-hex BINARY legacy file (version 3.0 rows, or 5.1 offsets/connectivity).
std::string binary_two_hex(bool v51) {
  std::string s = std::string("# vtk DataFile Version ") + (v51 ? "5.1" : "3.0") + "\nbinary by hand\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 12 float\n";
  for (int i = 0; i < 12; ++i) {
    const Vec3 p = two_hex_point(i);
    bef(s, float(p.x));
    bef(s, float(p.y));
    bef(s, float(p.z));
  }
  s += "\n";
  if (v51) {
    s += "CELLS 3 16\nOFFSETS vtktypeint64\n";
    for (int i = 0; i < 3; ++i) be64(s, std::uint64_t(8 * i));
    s += "\nCONNECTIVITY vtktypeint64\n";
    for (auto& c : kTwoHex)
      for (auto v : c) be64(s, v);
  } else {
    s += "CELLS 2 18\n";
    for (auto& c : kTwoHex) {
      be32(s, 8);
      for (auto v : c) be32(s, v);
    }
  }
  s += "\nCELL_TYPES 2\n";
  be32(s, 12);
  be32(s, 12);
  s += "\nCELL_DATA 2\nSCALARS material int 1\nLOOKUP_TABLE default\n";
  be32(s, 7);
  be32(s, std::uint32_t(-3));
  s += "\nSCALARS quality double 1\nLOOKUP_TABLE default\n";
  bed(s, 0.25);
  bed(s, 0.75);
  s += "\n";
  return s;
}

}  // namespace

TEST_CASE("VTK 5.1 ASCII fixture with OFFSETS/CONNECTIVITY", "[core][io][vtk]") {
  const HexMesh m = read_mesh(fixture("two_hex_51.vtk"));
  check_two_hex(m);
  const auto mat = m.hex_attributes().get<std::int32_t>("material");
  CHECK(mat[0] == 7);
  CHECK(mat[1] == -3);
  const auto q = m.hex_attributes().get<double>("quality");
  CHECK(q[0] == 0.25);
  CHECK(q[1] == 0.75);
  const Attribute* pair = m.hex_attributes().find("pair");
  REQUIRE(pair);
  CHECK(pair->components == 2);
  CHECK(std::get<AttributeValues<double>>(pair->values) == AttributeValues<double>{1.5, 2.5, 3.5, 4.5});
  const auto height = m.vertex_attributes().get<double>("height");
  CHECK(height[0] == 0.0);
  CHECK(height[11] == 1.0);
  const Attribute* disp = m.vertex_attributes().find("disp");
  REQUIRE(disp);
  CHECK(disp->components == 3);
  CHECK(std::get<AttributeValues<double>>(disp->values)[3 * 5] == 2.0);
}

TEST_CASE("VTK 4.2 ASCII fixture with CELLS rows and a dataset FIELD", "[core][io][vtk]") {
  const HexMesh m = read_mesh(fixture("two_hex_42.vtk"));
  check_two_hex(m);
  const auto level = m.hex_attributes().get<std::int32_t>("level");
  CHECK(level[1] == 1);
  const Attribute* rgb = m.hex_attributes().find("rgb");
  REQUIRE(rgb);
  CHECK(rgb->components == 3);
  CHECK(std::get<AttributeValues<double>>(rgb->values)[5] == 0.6);
}

TEST_CASE("VTK BINARY big-endian files assembled by hand", "[core][io][vtk]") {
  for (bool v51 : {false, true}) {
    INFO("5.1: " << v51);
    const std::string path = tmp(v51 ? "bin51.vtk" : "bin30.vtk");
    write_text(path, binary_two_hex(v51));
    const HexMesh m = read_mesh(path);
    check_two_hex(m);
    CHECK(m.hex_attributes().get<std::int32_t>("material")[1] == -3);
    CHECK(m.hex_attributes().get<double>("quality")[1] == 0.75);
  }
}

TEST_CASE("VTK legacy round trips: versions x ascii/binary", "[core][io][vtk]") {
  HexMesh m = attributed_lattice(3, 2, 2);
  // A wide attribute exercises the FIELD path of the writer.
  auto wide = m.hex_attributes().add<double>("tensor", 9);
  for (std::size_t i = 0; i < wide.size(); ++i) wide[i] = 0.1 * static_cast<double>(i);
  for (const char* version : {"3.0", "4.2", "5.1"}) {
    for (bool binary : {false, true}) {
      INFO(version << " binary=" << binary);
      WriteOptions o;
      o.vtk_version = version;
      o.binary = binary;
      const std::string path = tmp(std::string("rt_") + version + (binary ? "b" : "a") + ".vtk");
      write_mesh(m, path, o);
      CHECK(read_text(path).rfind(std::string("# vtk DataFile Version ") + version, 0) == 0);
      const HexMesh r = read_mesh(path);
      check_same_geometry(m, r);
      for (const char* a : {"material", "quality", "ijk", "tensor"}) check_attribute(m.hex_attributes(), r.hex_attributes(), a);
      for (const char* a : {"temperature", "vid"}) check_attribute(m.vertex_attributes(), r.vertex_attributes(), a);
    }
  }
}

TEST_CASE("VTK default write is 3.0 ASCII", "[core][io][vtk]") {
  const std::string path = tmp("default.vtk");
  write_mesh(attributed_lattice(1, 1, 1), path);
  const std::string t = read_text(path);
  CHECK(t.rfind("# vtk DataFile Version 3.0\n", 0) == 0);
  CHECK(t.find("\nASCII\n") != std::string::npos);
}

TEST_CASE("VTK malformed and truncated input fails cleanly", "[core][io][vtk][errors]") {
  const std::string ascii51 = read_text(fixture("two_hex_51.vtk"));
  const std::string ascii42 = read_text(fixture("two_hex_42.vtk"));
  truncation_sweep(ascii51, ".vtk");
  truncation_sweep(ascii42, ".vtk");
  truncation_sweep(binary_two_hex(false), ".vtk");
  truncation_sweep(binary_two_hex(true), ".vtk");

  const std::string path = tmp("bad.vtk");
  auto bad = [&](const std::string& text, const std::string& from, const std::string& to, const std::string& expect) {
    expect_corruption_error(text, from, to, path, expect);
  };
  bad(ascii42, "12 12\nCELL_DATA", "12 10\nCELL_DATA", "cell type 10");
  bad(ascii42, "8 1 2 5 4 7 8 11 10", "8 1 2 5 4 7 8 11 12", "out of range");
  bad(ascii42, "8 1 2 5 4 7 8 11 10", "8 1 2 5 4 7 8 11 -1", "out of range");
  bad(ascii42, "POINTS 12 double", "POINTS 1000000000 double", "cannot fit");
  bad(ascii42, "CELLS 2 18", "CELLS 2 17", "cannot hold");
  bad(ascii42, "8 1 2 5 4 7 8 11 10", "4 1 2 5 4 7 8 11 10", "only 8-node");
  bad(ascii42, "CELL_DATA 2", "CELL_DATA 3", "CELL_DATA");
  bad(ascii42, "DATASET UNSTRUCTURED_GRID", "DATASET STRUCTURED_POINTS", "UNSTRUCTURED_GRID");
  bad(ascii42, "ASCII", "TEXT", "ASCII or BINARY");
  bad(ascii42, "# vtk DataFile Version 4.2", "# vtk DataFile Version 9.0", "version");
  bad(ascii42, "0.4 0.5 0.6", "0.4 zz 0.6", "bad value");
  bad(ascii42, "CELL_TYPES 2\n12 12\n", "", "CELL_TYPES");
  bad(ascii51, "0 8 16", "0 8 15", "connectivity size");
  bad(ascii51, "CONNECTIVITY vtktypeint64", "CONNECTIVITY float", "integer");
  bad(binary_two_hex(false), "POINTS 12 float", "POINTS 4000000000 float", "byte offset");
  // Non-hex mesh topology from the kernel is reported with the file name.
  bad(ascii42, "8 1 2 5 4 7 8 11 10", "8 1 1 5 4 7 8 11 10", "");

  // Bad values are located on their own line (ASCII) or by byte offset (binary).
  auto line_of = [](const std::string& text, const std::string& what) {
    const auto at = text.find(what);
    return static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n')) + 1;
  };
  auto error_line = [&](std::string text, const std::string& from, const std::string& to) -> std::size_t {
    text.replace(text.find(from), from.size(), to);
    write_text(path, text);
    try {
      (void)read_mesh(path);
    } catch (const ParseError& e) {
      return e.line();
    }
    return 0;
  };
  CHECK(error_line(ascii42, "8 1 2 5 4 7 8 11 10", "8 1 2 5 4 7 8 11 12") == line_of(ascii42, "8 1 2 5 4 7 8 11 10"));
  CHECK(error_line(ascii51, "1 2 5 4 7 8 11 10", "1 2 5 4 7 8 11 12") == line_of(ascii51, "1 2 5 4 7 8 11 10"));
  // A cell whose type cannot have its point count (a wedge of 8) is located at CELL_TYPES.
  CHECK(error_line(ascii42, "12 12\nCELL_DATA", "12 13\nCELL_DATA") == line_of(ascii42, "CELL_TYPES"));
  {
    std::string b = binary_two_hex(false);
    const auto at = b.find("CELLS 2 18\n") + 11 + 4 * (9 + 8);  // last id of the second hex
    b[at + 3] = 99;
    write_text(path, b);
    const std::string msg = expect_read_error(path, true);
    CHECK(msg.find("byte offset " + std::to_string(at)) != std::string::npos);
  }
}

TEST_CASE("VTK: all-hex CELL_TYPES and 5.1 OFFSETS stream, the first other value switches to the mixed path",
          "[core][io][vtk][mixed]") {
  // 5200 hexes (more than the reader's 4096-value chunks), written by hexdual as 3.0 ASCII
  // (one type per line) and 5.1 (offsets 0, 8, 16, ... one per line).
  HexMesh grid = box_grid({20, 20, 13});
  grid.side_sets() = {SideSet{3, "", {half_face(HexId(5199), 5)}}};  // a quad after the hexes
  WriteOptions v51;
  v51.vtk_version = "5.1";
  write_mesh(grid, tmp("stream30.vtk"));
  write_mesh(grid, tmp("stream51.vtk"), v51);
  for (const char* f : {"stream30.vtk", "stream51.vtk"}) {
    INFO(f);
    // The quad (type 9, cell 5200, beyond the first chunk) makes the file mixed: the
    // streamed 12s are rebuilt, the quad matched to the face it was written from.
    const HexMesh m = read_mesh(tmp(f));
    REQUIRE(m.n_hexes() == 5200);
    REQUIRE(m.side_sets().size() == 1);
    CHECK(m.side_sets()[0].faces == std::vector<HalfFaceId>{half_face(HexId(5199), 5)});
    for (std::uint32_t h = 0; h < 5200; h += 517) CHECK(m.cell(HexId(h)) == grid.cell(HexId(h)));
  }
  // Without the side set: all hexes, nothing stored for the types.
  grid.side_sets().clear();
  write_mesh(grid, tmp("stream30.vtk"));
  CHECK(read_mesh(tmp("stream30.vtk")).n_hexes() == 5200);

  // A voxel (type 11) at cell 4500 of an all-8-point file: the types switch to stored
  // there, and the voxel's corners are VTK's x-then-y-then-z order, reordered (2<->3, 6<->7).
  std::string text = read_text(tmp("stream30.vtk"));
  const std::size_t types = text.find("CELL_TYPES 5200\n") + 16;
  REQUIRE(text.compare(types + 3 * 4500, 3, "12\n") == 0);
  text.replace(types + 3 * 4500, 3, "11\n");
  write_text(tmp("voxel.vtk"), text);
  const RawMesh raw = read_raw_mesh(tmp("voxel.vtk"));
  REQUIRE(raw.cells.size() == 5200);
  const HexCell& g = grid.cell(HexId(4500));
  CHECK(raw.cells[4500] == HexCell{g[0], g[1], g[3], g[2], g[4], g[5], g[7], g[6]});
  CHECK(raw.cells[4499] == grid.cell(HexId(4499)));
  CHECK(raw.cells[4501] == grid.cell(HexId(4501)));
  // Truncated inside the streamed types: an error naming the file and the count, never a mesh.
  write_text(tmp("cut_types.vtk"), text.substr(0, types + 3 * 4000));
  CHECK(expect_read_error(tmp("cut_types.vtk"), true).find("unexpected end of file in CELL_TYPES after 4000 values") !=
        std::string::npos);

  // 5.1 OFFSETS: regular ones need no storage; a bad one past the first chunk is found.
  write_mesh(grid, tmp("stream51.vtk"), v51);
  const std::string t51 = read_text(tmp("stream51.vtk"));
  const std::string at = "\n" + std::to_string(8 * 4500) + "\n";
  REQUIRE(t51.find(at) != std::string::npos);
  auto bad51 = [&](const std::string& to, const std::string& expect) {
    std::string s = t51;
    s.replace(s.find(at), at.size(), "\n" + to + "\n");
    write_text(tmp("bad51.vtk"), s);
    const std::string msg = expect_read_error(tmp("bad51.vtk"), true);
    INFO(msg);
    CHECK(msg.find(expect) != std::string::npos);
  };
  bad51(std::to_string(8 * 4500 - 9), "OFFSETS decrease at cell 4499");
  bad51(std::to_string(8 * 4500 + 1), "cell 4499 of VTK cell type 12 has 9 points");
  std::string first = t51;
  first.replace(first.find("OFFSETS vtktypeint64\n0\n"), 23, "OFFSETS vtktypeint64\n1\n");
  write_text(tmp("bad51.vtk"), first);
  CHECK(expect_read_error(tmp("bad51.vtk"), true).find("OFFSETS must start at 0") != std::string::npos);
}
