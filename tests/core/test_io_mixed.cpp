// Mixed files (issue 23 item 1): hexes with their boundary quads and other cells in every
// reader, side sets written back in every format. Truths: hand-written files whose quads
// are known faces; a box grid's boundary sides (4 quads each for 2x2x2), located by
// geometry; the kernel's own boundary count.

// GCC 12's false -Wrestrict in inlined std::string operator+ (bug 105651; io_common.hpp).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif
#include <algorithm>
#include <map>
#include <set>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "test_io_util.hpp"

using namespace hexdual;
using namespace iotest;

namespace {

/// The two-hex mesh (test_io_util.hpp) as MEDIT text: `extra` holds sections inserted
/// before End.
std::string two_hex_medit(const std::string& extra) {
  std::string t = "MeshVersionFormatted 2\nDimension 3\nVertices\n12\n";
  for (int i = 0; i < 12; ++i) {
    const Vec3 p = two_hex_point(i);
    t += std::to_string(int(p.x)) + " " + std::to_string(int(p.y)) + " " + std::to_string(int(p.z)) + " 0\n";
  }
  t += "Hexahedra\n2\n";
  for (const auto& h : kTwoHex) {
    for (int k = 0; k < 8; ++k) t += std::to_string(h[k] + 1) + " ";
    t += "0\n";
  }
  return t + extra + "End\n";
}

/// The 10 boundary faces of the two-hex mesh as "a b c d" (1-based) in kFaceCorners order
/// (outward), with the hex and local face each is.
struct Quad {
  std::array<std::uint32_t, 4> v;
  int hex, face;
};
std::vector<Quad> two_hex_boundary() {
  std::vector<Quad> out;
  for (int h = 0; h < 2; ++h)
    for (int f = 0; f < 6; ++f) {
      if ((h == 0 && f == 1) || (h == 1 && f == 0)) continue;  // the shared face (x+ of hex 0)
      Quad q{{}, h, f};
      for (int i = 0; i < 4; ++i) q.v[static_cast<std::size_t>(i)] = kTwoHex[h][hex::kFaceCorners[f][i]];
      out.push_back(q);
    }
  return out;
}

std::set<std::uint32_t> faces_of(const SideSet& s) {
  std::set<std::uint32_t> out;
  for (const HalfFaceId hf : s.faces) out.insert(hf.value);
  return out;
}

/// The 2x2x2 box grid with its 24 boundary faces in side sets 1..6 (x-, x+, y-, y+, z-,
/// z+), named "side1".."side6": found by geometry (the face's centroid on the side).
HexMesh tagged_grid() {
  HexMesh m = box_grid({2, 2, 2}, {2, 2, 2});
  for (int side = 0; side < 6; ++side) {
    SideSet s;
    s.id = side + 1;
    s.name = "side" + std::to_string(side + 1);
    for (std::size_t h = 0; h < m.n_hexes(); ++h)
      for (int f = 0; f < 6; ++f) {
        Vec3 c{0, 0, 0};
        for (int i = 0; i < 4; ++i) {
          const Vec3& p = m.points()[m.cells()[h][hex::kFaceCorners[f][i]]];
          c.x += p.x / 4, c.y += p.y / 4, c.z += p.z / 4;
        }
        const double coord = side / 2 == 0 ? c.x : side / 2 == 1 ? c.y : c.z;
        if (coord == (side % 2 == 0 ? 0.0 : 2.0)) s.faces.push_back(half_face(HexId(static_cast<std::uint32_t>(h)), f));
      }
    std::sort(s.faces.begin(), s.faces.end());
    m.side_sets().push_back(std::move(s));
  }
  return m;
}

}  // namespace

TEST_CASE("MEDIT Quads and Quadrilaterals become side sets by reference", "[core][io][mixed]") {
  const auto quads = two_hex_boundary();
  REQUIRE(quads.size() == 10);
  for (const char* kw : {"Quads", "Quadrilaterals"}) {
    INFO(kw);
    // The x- and x+ ends in reference 5, the rest in 7; two edges and a triangle skipped.
    std::string sec = std::string(kw) + "\n10\n";
    for (const Quad& q : quads) {
      const bool end = (q.hex == 0 && q.face == 0) || (q.hex == 1 && q.face == 1);
      for (auto v : q.v) sec += std::to_string(v + 1) + " ";
      sec += end ? "5\n" : "7\n";
    }
    sec += "Edges\n2\n1 2 0\n2 3 0\nTriangles\n1\n1 2 5 0\n";
    const std::string path = tmp("quads.mesh");
    write_text(path, two_hex_medit(sec));
    std::vector<std::string> notes;
    ReadOptions o;
    o.on_note = [&](const std::string&, const std::string& n) { notes.push_back(n); };
    const HexMesh m = read_mesh(path, o);
    check_two_hex(m);
    REQUIRE(m.side_sets().size() == 2);
    CHECK(m.side_sets()[0].id == 5);
    CHECK(faces_of(m.side_sets()[0]) == std::set<std::uint32_t>{0 * 6 + 0, 1 * 6 + 1});
    CHECK(m.side_sets()[1].id == 7);
    CHECK(m.side_sets()[1].faces.size() == 8);
    // Every boundary face of the kernel is in a set, and only those.
    std::size_t in_sets = 0;
    for (const SideSet& s : m.side_sets())
      for (const HalfFaceId hf : s.faces) {
        CHECK(m.is_boundary(hf));
        ++in_sets;
      }
    CHECK(in_sets == m.n_boundary_faces());
    REQUIRE(notes.size() == 2);
    CHECK(notes[0] == "skipped 2 lines and 1 triangle (not hexahedra or boundary quads)");
    CHECK(notes[1] == "10 quads became faces of 2 side sets");
  }
}

TEST_CASE("a quad on an interior face names the half-face whose cycle is its own", "[core][io][mixed]") {
  // The shared face, once as hex 0's x+ (outward from hex 0), once reversed (hex 1's x-).
  std::string sec = "Quadrilaterals\n2\n";
  std::array<std::uint32_t, 4> f0;
  for (int i = 0; i < 4; ++i) f0[static_cast<std::size_t>(i)] = kTwoHex[0][hex::kFaceCorners[1][i]];
  sec += std::to_string(f0[0] + 1) + " " + std::to_string(f0[1] + 1) + " " + std::to_string(f0[2] + 1) + " " +
         std::to_string(f0[3] + 1) + " 1\n";
  sec += std::to_string(f0[3] + 1) + " " + std::to_string(f0[2] + 1) + " " + std::to_string(f0[1] + 1) + " " +
         std::to_string(f0[0] + 1) + " 2\n";
  const std::string path = tmp("interior.mesh");
  write_text(path, two_hex_medit(sec));
  const HexMesh m = read_mesh(path);
  REQUIRE(m.side_sets().size() == 2);
  CHECK(faces_of(m.side_sets()[0]) == std::set<std::uint32_t>{0 * 6 + 1});
  CHECK(faces_of(m.side_sets()[1]) == std::set<std::uint32_t>{1 * 6 + 0});
}

TEST_CASE("mixed-file refusals: a stray quad, other 3-D cells, and --hexes-only", "[core][io][mixed][errors]") {
  // A quad on points of no common face (1 2 12 11: across both hexes).
  const std::string stray = tmp("stray.mesh");
  write_text(stray, two_hex_medit("Quadrilaterals\n1\n1 2 12 11 3\n"));
  std::string msg = expect_read_error(stray, false);
  CHECK(msg.find("quadrilateral 1, a quad on points 0 1 11 10 (0-based), matches no face of the hexahedra") != std::string::npos);

  // A tetrahedron and two pyramids beside the hexes (their points: any 4 and 5 of the 12).
  const std::string tets = tmp("tets.mesh");
  write_text(tets, two_hex_medit("Tetrahedra\n1\n1 2 4 7 0\nPyramids\n2\n1 2 5 4 7 0\n2 3 6 5 8 0\n"));
  msg = expect_read_error(tets, true);
  CHECK(msg.find("1 tetrahedron and 2 pyramids beside 2 hexahedra: hexdual reads all-hex meshes (--hexes-only keeps the hexes)") !=
        std::string::npos);
  ReadOptions o;
  o.hexes_only = true;
  std::vector<std::string> notes;
  o.on_note = [&](const std::string&, const std::string& n) { notes.push_back(n); };
  const HexMesh m = read_mesh(tets, o);
  check_two_hex(m);
  CHECK(notes == std::vector<std::string>{"dropped 1 tetrahedron and 2 pyramids (--hexes-only)"});

  // Under --hexes-only a quad of a dropped cell matches no face: dropped too, and counted.
  write_text(stray, two_hex_medit("Tetrahedra\n1\n1 2 4 7 0\nQuadrilaterals\n1\n1 2 12 11 3\n"));
  notes.clear();
  const HexMesh m2 = read_mesh(stray, o);
  CHECK(m2.side_sets().empty());
  CHECK(notes.back() == "dropped 1 quads that match no face of the hexahedra kept (--hexes-only)");
}

TEST_CASE("VTK and VTU mixed cells: quads by cell data id, hexes keep their rows", "[core][io][mixed][vtk]") {
  // 2 hexes, a line, 10 quads and a vertex, the ids in "gmsh:physical" (meshio's name):
  // hexes 7 and 8, the line 9, the quads 100 + local face, the vertex 9.
  const auto quads = two_hex_boundary();
  std::string pts;
  for (int i = 0; i < 12; ++i) {
    const Vec3 p = two_hex_point(i);
    pts += std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
  }
  std::string cells, types, ids, conn, offs;
  std::size_t size = 0, off = 0;
  for (const auto& h : kTwoHex) {
    cells += "8";
    for (auto v : h) cells += " " + std::to_string(v), conn += std::to_string(v) + " ";
    cells += "\n", types += "12\n", size += 9, off += 8, offs += std::to_string(off) + " ";
  }
  ids = "7\n8\n";
  cells += "2 0 1\n", types += "3\n", ids += "9\n", size += 3, conn += "0 1 ", off += 2, offs += std::to_string(off) + " ";
  for (const Quad& q : quads) {
    cells += "4";
    for (auto v : q.v) cells += " " + std::to_string(v), conn += std::to_string(v) + " ";
    cells += "\n", types += "9\n", ids += std::to_string(100 + q.face) + "\n", size += 5, off += 4;
    offs += std::to_string(off) + " ";
  }
  cells += "1 5\n", types += "1\n", ids += "9\n", size += 2, conn += "5 ", off += 1, offs += std::to_string(off) + " ";
  const std::size_t n = 2 + 1 + quads.size() + 1;
  const std::string vtk = "# vtk DataFile Version 4.2\nmixed\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 12 double\n" + pts +
                          "CELLS " + std::to_string(n) + " " + std::to_string(size) + "\n" + cells + "CELL_TYPES " +
                          std::to_string(n) + "\n" + types + "CELL_DATA " + std::to_string(n) +
                          "\nSCALARS gmsh:physical int 1\nLOOKUP_TABLE default\n" + ids;
  std::string typ = types, idv = ids;
  std::replace(typ.begin(), typ.end(), '\n', ' ');
  std::replace(idv.begin(), idv.end(), '\n', ' ');
  const std::string vtu = "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\">\n<UnstructuredGrid>\n"
                          "<Piece NumberOfPoints=\"12\" NumberOfCells=\"" + std::to_string(n) + "\">\n"
                          "<CellData><DataArray type=\"Int32\" Name=\"gmsh:physical\" format=\"ascii\">" + idv +
                          "</DataArray></CellData>\n<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">" +
                          pts + "</DataArray></Points>\n<Cells><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">" +
                          conn + "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">" + offs +
                          "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">" + typ +
                          "</DataArray></Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  for (const auto& [name, text] : {std::pair{"mixed.vtk", vtk}, std::pair{"mixed.vtu", vtu}}) {
    INFO(name);
    const std::string path = tmp(name);
    write_text(path, text);
    std::vector<std::string> notes;
    ReadOptions o;
    o.on_note = [&](const std::string&, const std::string& note) { notes.push_back(note); };
    const HexMesh m = read_mesh(path, o);
    check_two_hex(m);
    const auto phys = m.hex_attributes().get<std::int32_t>("gmsh:physical");
    REQUIRE(phys.size() == 2);
    CHECK(phys[0] == 7);
    CHECK(phys[1] == 8);
    // Side set 100 + f holds the boundary faces of local face f: 2 for y-, y+, z-, z+; 1 for x-, x+.
    REQUIRE(m.side_sets().size() == 6);
    for (int f = 0; f < 6; ++f) {
      const SideSet& s = m.side_sets()[static_cast<std::size_t>(f)];
      CHECK(s.id == 100 + f);
      std::set<std::uint32_t> want;
      for (const Quad& q : quads)
        if (q.face == f) want.insert(static_cast<std::uint32_t>(6 * q.hex + f));
      CHECK(faces_of(s) == want);
    }
    CHECK(notes == std::vector<std::string>{"skipped 1 point and 1 line (not hexahedra or boundary quads)",
                                            "10 quads became faces of 6 side sets"});
    // A tetrahedron among them: refused with its count, at the types' line.
    std::string bad = text;
    const std::string from = std::string(name) == "mixed.vtk" ? "\n12\n12\n3\n" : ">12 12 3 ";
    const std::string to = std::string(name) == "mixed.vtk" ? "\n12\n12\n10\n" : ">12 12 10 ";
    REQUIRE(bad.find(from) != std::string::npos);
    bad.replace(bad.find(from), from.size(), to);
    // A 2-point tetrahedron is malformed; give it 4 points.
    if (std::string(name) == "mixed.vtk") {
      bad.replace(bad.find("2 0 1\n"), 6, "4 0 1 3 6\n");
      const std::string header = "CELLS 14 " + std::to_string(size);
      bad.replace(bad.find(header), header.size(), "CELLS 14 " + std::to_string(size + 2));
    } else {
      std::string hexconn;
      for (const auto& h : kTwoHex)
        for (auto v : h) hexconn += std::to_string(v) + " ";
      const std::string line_conn = ">" + hexconn + "0 1 ";
      REQUIRE(bad.find(line_conn) != std::string::npos);
      bad.replace(bad.find(line_conn), line_conn.size(), ">" + hexconn + "0 1 3 6 ");
      std::string o2;
      std::size_t at = bad.find("Name=\"offsets\" format=\"ascii\">") + 30, end = bad.find("</DataArray>", at);
      std::string list = bad.substr(at, end - at);
      std::vector<long> v;
      for (std::size_t p = 0; p < list.size();) {
        std::size_t q = list.find(' ', p);
        if (q == std::string::npos) q = list.size();
        if (q > p) v.push_back(std::stol(list.substr(p, q - p)));
        p = q + 1;
      }
      for (std::size_t i = 2; i < v.size(); ++i) v[i] += 2;
      for (long x : v) o2 += std::to_string(x) + " ";
      bad.replace(at, end - at, o2);
    }
    write_text(path, bad);
    const std::string msg = expect_read_error(path, true);
    INFO(msg);
    CHECK(msg.find("1 tetrahedron beside 2 hexahedra") != std::string::npos);
  }
}

TEST_CASE("side sets survive every format pair with their faces, ids and (Gmsh) names", "[core][io][mixed][roundtrip]") {
  const HexMesh m = tagged_grid();
  for (const SideSet& s : m.side_sets()) REQUIRE(s.faces.size() == 4);  // 4 quads per side of a 2x2x2 cube
  struct Fmt {
    const char* ext;
    MeshFormat format;
    bool binary;
    bool names;
  };
  const Fmt formats[] = {{"vtk", MeshFormat::VtkLegacy, false, false}, {"vtk", MeshFormat::VtkLegacy, true, false},
                         {"vtu", MeshFormat::Vtu, false, false},       {"vtu", MeshFormat::Vtu, true, false},
                         {"msh", MeshFormat::Gmsh22, false, true},     {"msh", MeshFormat::Gmsh41, false, true},
                         {"msh", MeshFormat::Gmsh41, true, true},      {"mesh", MeshFormat::Medit, false, false}};
  for (const Fmt& a : formats)
    for (const Fmt& b : formats) {
      INFO(a.ext << (a.binary ? " binary" : "") << " -> " << b.ext << (b.binary ? " binary" : ""));
      WriteOptions wa, wb;
      wa.format = a.format, wa.binary = a.binary, wb.format = b.format, wb.binary = b.binary;
      const std::string pa = tmp(std::string("rt_a.") + a.ext), pb = tmp(std::string("rt_b.") + b.ext);
      write_mesh(m, pa, wa);
      write_mesh(read_mesh(pa, a.format), pb, wb);
      const HexMesh r = read_mesh(pb, b.format);
      check_same_geometry(m, r);
      REQUIRE(r.side_sets().size() == m.side_sets().size());
      for (std::size_t i = 0; i < m.side_sets().size(); ++i) {
        CHECK(r.side_sets()[i].id == m.side_sets()[i].id);
        CHECK(r.side_sets()[i].faces == m.side_sets()[i].faces);
        CHECK(r.side_sets()[i].name == (a.names && b.names ? m.side_sets()[i].name : ""));
      }
      CHECK(!r.hex_attributes().find("side_set"));  // the id array is not a hex attribute
    }
  // What each format loses of the side sets: OVM all 6, MEDIT their names, Gmsh nothing.
  const auto side_set_losses = [&](MeshFormat f) {
    const auto l = attribute_losses(m, f);
    return std::count_if(l.begin(), l.end(), [](const std::string& x) { return x.rfind("side set ", 0) == 0; });
  };
  CHECK(side_set_losses(MeshFormat::Ovm) == 6);
  CHECK(side_set_losses(MeshFormat::Medit) == 6);
  CHECK(side_set_losses(MeshFormat::VtkLegacy) == 6);
  CHECK(side_set_losses(MeshFormat::Gmsh41) == 0);
}

TEST_CASE("rockerarm.mesh: its 4,076 Quadrilaterals are the boundary, all in side sets", "[core][io][mixed][published]") {
  const HexMesh m = read_mesh(std::string(HEXDUAL_TEST_DATA) + "/published/rockerarm.mesh");
  std::size_t faces = 0;
  for (const SideSet& s : m.side_sets())
    for (const HalfFaceId hf : s.faces) {
      CHECK(m.is_boundary(hf));
      ++faces;
    }
  CHECK(faces == 4076);
  CHECK(m.n_boundary_faces() == 4076);
}
