// OpenMesh surface views of sheets and of the boundary: counts against the dual's
// classification, orientation and double covers, vertex splitting, export and re-import.
#include <unistd.h>
#include <OpenMesh/Core/IO/MeshIO.hh>

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hexdual/dual/dual.hpp"
#include "hexdual/dual/surfaces.hpp"
#include "test_dual_fixtures.hpp"

using namespace hexdual;

namespace {

std::filesystem::path temp_dir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("hexdual-test-surfaces-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("grid sheets as OpenMesh surfaces are disks", "[surfaces]") {
  const HexMesh m = fixtures::grid(2, 3, 4);
  const DualStructure d = compute_dual(m);
  for (std::uint32_t s = 0; s < d.n_sheets(); ++s) {
    const SheetSurface surf = sheet_surface(m, d, SheetId(s));
    CHECK(surf.orientable);
    CHECK(surf.manifold);
    CHECK_FALSE(surf.double_cover);
    CHECK(surf.failed_faces == 0);
    CHECK(surf.mesh.n_vertices() == d.sheet(SheetId(s)).n_edges);
    CHECK(surf.mesh.n_faces() == d.sheet(SheetId(s)).n_quads);
    CHECK(surf.mesh.n_edges() == d.sheet(SheetId(s)).n_links);
    CHECK(euler_characteristic(surf.mesh) == 1);
    CHECK(boundary_loops(surf.mesh) == 1);
    // Properties lead back to the mesh: each vertex is an edge of the sheet, at its midpoint.
    for (const auto v : surf.mesh.vertices()) {
      const EdgeId e(static_cast<std::uint32_t>(surf.mesh.property(surf.edge, v)));
      CHECK(d.sheet_of(e) == SheetId(s));
      const auto [a, b] = m.edge_vertices(e);
      const Vec3 mid = 0.5 * (m.point(a) + m.point(b));
      CHECK(surf.mesh.point(v)[0] == Approx(mid.x));
    }
    for (const auto f : surf.mesh.faces()) {
      const HexId h(static_cast<std::uint32_t>(surf.mesh.property(surf.hex, f)));
      CHECK(d.sheet_of(h, surf.mesh.property(surf.axis, f)) == SheetId(s));
    }
  }
}

TEST_CASE("the pillow sheet is a closed sphere surface", "[surfaces]") {
  const HexMesh m = fixtures::pillowed_centre().mesh();
  const DualStructure d = compute_dual(m);
  std::size_t closed = 0;
  for (std::uint32_t s = 0; s < d.n_sheets(); ++s) {
    if (!d.sheet(SheetId(s)).closed()) continue;
    ++closed;
    const SheetSurface surf = sheet_surface(m, d, SheetId(s));
    CHECK(surf.orientable);
    CHECK(surf.failed_faces == 0);
    CHECK(surf.mesh.n_vertices() == 8);
    CHECK(surf.mesh.n_faces() == 6);
    CHECK(euler_characteristic(surf.mesh) == 2);
    CHECK(boundary_loops(surf.mesh) == 0);
  }
  CHECK(closed == 1);
}

TEST_CASE("non-orientable sheets are held as their double cover", "[surfaces]") {
  // Half-twisted ring: two Moebius sheets; the double cover of a Moebius band is an
  // annulus (euler 0, two boundary loops) with twice its quads.
  const HexMesh m = fixtures::twisted_ring(4, 2).mesh();
  const DualStructure d = compute_dual(m);
  std::size_t moebius = 0;
  for (std::uint32_t s = 0; s < d.n_sheets(); ++s) {
    const Sheet& sh = d.sheet(SheetId(s));
    const SheetSurface surf = sheet_surface(m, d, SheetId(s));
    CHECK(surf.orientable == sh.orientable);
    CHECK(surf.failed_faces == 0);
    if (sh.orientable) continue;
    ++moebius;
    CHECK(surf.double_cover);
    CHECK(surf.mesh.n_faces() == 2 * sh.n_quads);
    CHECK(euler_characteristic(surf.mesh) == 2 * sh.euler);
    CHECK(boundary_loops(surf.mesh) == 2);
  }
  CHECK(moebius == 2);
  // The self-intersecting sheet of the quarter-twisted ring is a Moebius band too.
  const HexMesh q = fixtures::twisted_ring(4, 1).mesh();
  const DualStructure dq = compute_dual(q);
  for (std::uint32_t s = 0; s < dq.n_sheets(); ++s) {
    if (!dq.sheet(SheetId(s)).self_intersecting) continue;
    const SheetSurface surf = sheet_surface(q, dq, SheetId(s));
    CHECK(surf.double_cover);
    CHECK(surf.failed_faces == 0);
    CHECK(euler_characteristic(surf.mesh) == 0);
  }
}

TEST_CASE("a pinched mesh gives a non-manifold sheet whose vertex is split", "[surfaces]") {
  // A 1x3 strip of quads extruded one layer, with base vertex (0,1) glued to (3,0): the
  // vertical edge there has two fans of hexes (one hex each), so the sheet of the
  // vertical edges is not a manifold at that edge.
  std::vector<Vec3> pts;
  std::vector<std::uint32_t> base_id(8);
  std::uint32_t n = 0;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 4; ++i) {
      if (i == 3 && j == 0) continue;
      base_id[static_cast<std::size_t>(i + 4 * j)] = n++;
      pts.push_back(Vec3{double(i), double(j), 0});
    }
  base_id[3] = base_id[4];
  for (std::uint32_t v = 0; v < n; ++v) pts.push_back(pts[v] + Vec3{0, 0, 1});
  std::vector<HexCell> cells;
  for (int i = 0; i < 3; ++i) {
    const std::uint32_t a = base_id[static_cast<std::size_t>(i)], b = base_id[static_cast<std::size_t>(i + 1)];
    const std::uint32_t c = base_id[static_cast<std::size_t>(i + 5)], e = base_id[static_cast<std::size_t>(i + 4)];
    cells.push_back({a, b, c, e, a + n, b + n, c + n, e + n});
  }
  const HexMesh m(pts, cells);
  const DualStructure d = compute_dual(m);
  std::size_t nonmanifold = 0;
  for (std::uint32_t s = 0; s < d.n_sheets(); ++s) {
    const SheetSurface surf = sheet_surface(m, d, SheetId(s));
    CHECK(surf.failed_faces == 0);
    CHECK(surf.manifold == d.sheet(SheetId(s)).manifold);
    if (!d.sheet(SheetId(s)).manifold) {
      ++nonmanifold;
      CHECK(surf.split_vertices == 1);
    }
  }
  CHECK(nonmanifold == 1);
  // The boundary surface is pinched along the glued edge too: its two vertices split.
  const BoundarySurface b = boundary_surface(m);
  CHECK(b.failed_faces == 0);
  CHECK_FALSE(b.manifold);
  CHECK(b.split_vertices == 2);
}

TEST_CASE("boundary surfaces are closed spheres", "[surfaces]") {
  const HexMesh grid = fixtures::grid(2, 3, 4);
  const HexMesh pillow = fixtures::pillowed_centre().mesh();
  const HexMesh three = fixtures::read_thesis_table(std::string(HEXDUAL_EXAMPLES) + "/thesis-three-concave-template.txt").mesh();
  const HexMesh two = fixtures::read_thesis_table(std::string(HEXDUAL_EXAMPLES) + "/thesis-two-concave-template.txt").mesh();
  for (const HexMesh* m : {&grid, &pillow, &three, &two}) {
    const BoundarySurface b = boundary_surface(*m);
    CHECK(b.manifold);
    CHECK(b.failed_faces == 0);
    CHECK(b.mesh.n_faces() == m->n_boundary_faces());
    CHECK(euler_characteristic(b.mesh) == 2);
    CHECK(boundary_loops(b.mesh) == 0);
    for (const auto f : b.mesh.faces()) {
      const FaceId fid(static_cast<std::uint32_t>(b.mesh.property(b.face, f)));
      CHECK(m->is_boundary(fid));
    }
  }
  // Outward orientation: the signed volume enclosed by the grid's boundary is positive.
  const BoundarySurface b = boundary_surface(grid);
  double vol = 0;
  for (const auto f : b.mesh.faces()) {
    std::vector<OpenMesh::Vec3d> p;
    for (const auto v : b.mesh.fv_range(f)) p.push_back(b.mesh.point(v));
    vol += OpenMesh::dot(p[0], OpenMesh::cross(p[1], p[2])) + OpenMesh::dot(p[0], OpenMesh::cross(p[2], p[3]));
  }
  CHECK(vol / 6 == Approx(24.0));
}

TEST_CASE("surfaces export through OpenMesh I/O and VTK", "[surfaces]") {
  const auto dir = temp_dir("export");
  const HexMesh m = fixtures::pillowed_centre().mesh();
  const DualStructure d = compute_dual(m);
  SheetId closed;
  for (std::uint32_t s = 0; s < d.n_sheets(); ++s)
    if (d.sheet(SheetId(s)).closed()) closed = SheetId(s);
  const SheetSurface surf = sheet_surface(m, d, closed);
  for (const char* ext : {"obj", "ply", "off"}) {
    const auto path = (dir / (std::string("sheet.") + ext)).string();
    write_surface(surf, path);
    SurfaceMesh back;
    REQUIRE(OpenMesh::IO::read_mesh(back, path));
    CHECK(back.n_vertices() == 8);
    CHECK(back.n_faces() == 6);
    CHECK(euler_characteristic(back) == 2);
  }
  write_surface(surf, (dir / "sheet.vtk").string());
  const std::string vtk = slurp(dir / "sheet.vtk");
  CHECK(vtk.find("DATASET POLYDATA") != std::string::npos);
  CHECK(vtk.find("POLYGONS 6 30") != std::string::npos);
  CHECK(vtk.find("SCALARS sheet_id int 1") != std::string::npos);
  write_surface(boundary_surface(m), (dir / "boundary.vtk").string());
  CHECK(slurp(dir / "boundary.vtk").find("POLYGONS 54 270") != std::string::npos);
  std::vector<SheetId> all;
  std::size_t quads = 0;
  for (std::uint32_t s = 0; s < d.n_sheets(); ++s) all.push_back(SheetId(s)), quads += d.sheet(SheetId(s)).n_quads;
  write_sheets_vtk(m, d, all, (dir / "sheets.vtk").string());
  CHECK(slurp(dir / "sheets.vtk").find("POLYGONS " + std::to_string(quads) + " " + std::to_string(5 * quads)) !=
        std::string::npos);
  CHECK_THROWS_AS(write_surface(surf, (dir / "sheet.xyz").string()), Error);
  std::filesystem::remove_all(dir);
}
