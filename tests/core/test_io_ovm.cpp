// OpenVolumeMesh reader/writer: the hand-written fixture, the orientation convention
// (half-faces of a cell point inward; OVM's add_cell vertex order versus VTK's), the
// writer's half-faces checked geometrically by an independent mini-parser, round trips
// and malformed input.
#include <map>
#include <sstream>

#include "test_io_util.hpp"

using namespace iotest;

namespace {

/// An OVM file for one unit-cube hex whose half-faces are built from the OVM vertex list
/// o (indices of VTK-ordered cube corners) as OVM's HexahedralMeshTopologyKernel::add_cell
/// does: XF (o3 o2 o1 o0), XB (o7 o6 o5 o4), YF (o1 o2 o6 o7), YB (o4 o5 o3 o0),
/// ZF (o1 o7 o4 o0), ZB (o2 o3 o5 o6).
std::string ovm_from_add_cell(const std::array<int, 8>& o) {
  const int cyc[6][4] = {{o[3], o[2], o[1], o[0]}, {o[7], o[6], o[5], o[4]}, {o[1], o[2], o[6], o[7]},
                         {o[4], o[5], o[3], o[0]}, {o[1], o[7], o[4], o[0]}, {o[2], o[3], o[5], o[6]}};
  std::vector<std::pair<int, int>> edges;
  auto he = [&](int a, int b) {
    for (std::size_t e = 0; e < edges.size(); ++e) {
      if (edges[e] == std::make_pair(a, b)) return int(2 * e);
      if (edges[e] == std::make_pair(b, a)) return int(2 * e + 1);
    }
    edges.push_back({a, b});
    return int(2 * edges.size() - 2);
  };
  std::ostringstream faces;
  for (auto& c : cyc) {
    faces << 4;
    for (int i = 0; i < 4; ++i) faces << ' ' << he(c[i], c[(i + 1) % 4]);
    faces << '\n';
  }
  std::ostringstream s;
  s << "OVM ASCII\nVertices\n8\n";
  for (const auto& c : hex::kCornerCoords) s << int(c[0]) << ' ' << int(c[1]) << ' ' << int(c[2]) << '\n';
  s << "Edges\n" << edges.size() << '\n';
  for (auto [a, b] : edges) s << a << ' ' << b << '\n';
  s << "Faces\n6\n" << faces.str() << "Polyhedra\n1\n6 0 2 4 6 8 10\n";
  return s.str();
}

/// Minimal independent OVM parse of a file hexdual wrote: for every polyhedron and each
/// of its half-faces, the right-hand normal must point into the cell (towards its centre).
void check_inward(const std::string& text) {
  std::istringstream in(text);
  std::string w;
  std::size_t n;
  in >> w >> w >> w >> n;
  std::vector<Vec3> p(n);
  for (auto& q : p) in >> q.x >> q.y >> q.z;
  in >> w >> n;
  std::vector<std::pair<std::size_t, std::size_t>> e(n);
  for (auto& x : e) in >> x.first >> x.second;
  in >> w >> n;
  std::vector<std::vector<std::size_t>> f(n);
  for (auto& face : f) {
    std::size_t d, h;
    in >> d;
    for (std::size_t i = 0; i < d; ++i) {
      in >> h;
      face.push_back(h % 2 ? e[h / 2].second : e[h / 2].first);
    }
  }
  in >> w >> n;
  REQUIRE(w == "Polyhedra");
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t d;
    in >> d;
    REQUIRE(d == 6);
    std::vector<std::vector<std::size_t>> hfs;
    Vec3 centre;
    for (int i = 0; i < 6; ++i) {
      std::size_t hf;
      in >> hf;
      auto cyc = f[hf / 2];
      if (hf % 2) std::reverse(cyc.begin(), cyc.end());
      for (auto v : cyc) centre += (1.0 / 24.0) * p[v];
      hfs.push_back(cyc);
    }
    for (const auto& cyc : hfs) {
      Vec3 fc, nrm;
      for (std::size_t i = 0; i < 4; ++i) {
        fc += 0.25 * p[cyc[i]];
        nrm += cross(p[cyc[i]], p[cyc[(i + 1) % 4]]);  // Newell's normal, right-hand rule
      }
      CHECK(dot(nrm, centre - fc) > 0);
    }
  }
}

}  // namespace

TEST_CASE("OVM fixture: hexes rebuilt from half-faces, positive volume, properties", "[core][io][ovm]") {
  const HexMesh m = read_mesh(fixture("two_hex.ovm"));
  check_two_hex(m);  // includes positive volume
  const auto mat = m.hex_attributes().get<std::int32_t>("material");
  CHECK(mat[0] == 7);
  CHECK(mat[1] == -3);
  const auto h = m.vertex_attributes().get<double>("height");
  for (int i = 0; i < 12; ++i) CHECK(h[i] == two_hex_point(i).z);
  CHECK(!m.hex_attributes().has("face marker"));
}

TEST_CASE("OVM orientation: add_cell's vertex order maps to VTK as [0,3,2,1,4,5,6,7], not [0,1,2,3,4,7,6,5]",
          "[core][io][ovm]") {
  const std::string path = tmp("addcell.ovm");
  // The orientation-preserving correspondence: OVM list = VTK[0,3,2,1,4,5,6,7].
  write_text(path, ovm_from_add_cell({0, 3, 2, 1, 4, 5, 6, 7}));
  HexMesh m = read_mesh(path);
  REQUIRE(m.n_hexes() == 1);
  CHECK(hex_volume(m.hex_points(HexId(0))) == Approx(1.0));
  // XF lists (o3 o2 o1 o0) = VTK (1 2 3 0): the same hex, its corners turned about z.
  CHECK(m.cells()[0] == HexCell{1, 2, 3, 0, 5, 6, 7, 4});
  // The design's VTK[i] = OVM[0,1,2,3,4,7,6,5] (docs/design.md#local-tables) gives the mirror image: its half-faces
  // are VTK's faces with outward normals, i.e. an inverted hex under OVM's inward rule.
  write_text(path, ovm_from_add_cell({0, 1, 2, 3, 4, 7, 6, 5}));
  m = read_mesh(path);
  CHECK(hex_volume(m.hex_points(HexId(0))) == Approx(-1.0));
}

TEST_CASE("OVM writer: de-duplicated faces, inward half-faces, exact round trip", "[core][io][ovm]") {
  const HexMesh m = attributed_lattice(3, 2, 2);
  const std::string path = tmp("rt.ovm");
  write_mesh(m, path);
  const std::string text = read_text(path);
  CHECK(text.find("Faces\n" + std::to_string(m.n_faces()) + "\n") != std::string::npos);
  CHECK(text.find("Edges\n" + std::to_string(m.n_edges()) + "\n") != std::string::npos);
  check_inward(text);
  const HexMesh r = read_mesh(path);
  check_same_geometry(m, r);
  for (const char* a : {"material", "quality", "ijk"}) check_attribute(m.hex_attributes(), r.hex_attributes(), a);
  for (const char* a : {"temperature", "vid"}) check_attribute(m.vertex_attributes(), r.vertex_attributes(), a);
  CHECK(min_volume(r) > 0);
}

TEST_CASE("OVM round trip of a rotated hex keeps the mesh valid and positive", "[core][io][ovm]") {
  // Hexes whose corner 0 is not at their z- face's lowest id: the reader may rotate the
  // corner order, but the hex, its faces and its orientation are kept.
  std::vector<Vec3> pts;
  for (int i = 0; i < 12; ++i) pts.push_back(two_hex_point(i));
  // The second hex is given with a symmetry of the cube applied (orientation-preserving).
  const auto& s = hex::kCubeSymmetries[8 * 3 + 5];
  REQUIRE(s.preserves_orientation);
  HexCell b{}, b0{1, 2, 5, 4, 7, 8, 11, 10};
  for (int c = 0; c < 8; ++c) b[s.corner[c]] = b0[c];
  HexMesh m(std::move(pts), {HexCell{0, 1, 4, 3, 6, 7, 10, 9}, b});
  REQUIRE(hex_volume(m.hex_points(HexId(1))) > 0);
  const std::string path = tmp("rot.ovm");
  write_mesh(m, path);
  const HexMesh r = read_mesh(path);
  REQUIRE(r.n_hexes() == 2);
  CHECK(r.n_faces() == m.n_faces());
  CHECK(min_volume(r) == Approx(1.0));
  for (int h = 0; h < 2; ++h) {
    auto x = m.cells()[h], y = r.cells()[h];
    std::sort(x.begin(), x.end());
    std::sort(y.begin(), y.end());
    CHECK(x == y);
  }
}

TEST_CASE("OVM malformed and truncated input fails cleanly", "[core][io][ovm][errors]") {
  const std::string t = read_text(fixture("two_hex.ovm"));
  truncation_sweep(t, ".ovm");
  auto bad = [&](const std::string& from, const std::string& to, const std::string& expect) {
    expect_corruption_error(t, from, to, tmp("bad.ovm"), expect);
  };
  bad("6 12 14 17 19 10 20", "6 12 14 17 19 10 22", "out of range");
  bad("6 12 14 17 19 10 20", "6 12 14 17 19 10 21", "not a consistently oriented hexahedron");
  bad("6 12 14 17 19 10 20", "6 12 14 17 19 10 12", "not a consistently oriented hexahedron");
  bad("6 12 14 17 19 10 20", "5 12 14 17 19 10", "only hexahedra");
  bad("4 32 26 39 21", "4 32 26 39 20", "cycle");
  bad("4 32 26 39 21", "4 32 26 39 41", "out of range");
  bad("5 11\n", "5 12\n", "out of range");
  bad("Polyhedra\n2\n", "Polyhedra\n300000000\n", "cannot fit");
  bad("Faces\n11", "Facez\n11", "faces");
  bad("OVM ASCII", "OVM BINARY", "binary");
  bad("cprop int", "xprop int", "property entity");
}
