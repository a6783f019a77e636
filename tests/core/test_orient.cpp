// orient_cells (core/orient.hpp): mirrored cells made consistent per component and
// outward, the refusals, side sets remapped; and mirrored versions of the published
// meshes, whose number of mirrored cells is known because the test mirrors them.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/orient.hpp"
#include "hexdual/core/quality.hpp"

using namespace hexdual;

namespace {

RawMesh raw_of(const HexMesh& m) {
  RawMesh r;
  r.points.assign(m.points().begin(), m.points().end());
  r.cells.assign(m.cells().begin(), m.cells().end());
  return r;
}

// A mirror other than orient's own (kMirrorX mirrors in x): the bottom and top faces
// swapped, so that undoing it with kMirrorX gives the cell back only up to a rotation.
HexCell mirror_z(const HexCell& c) { return {c[4], c[5], c[6], c[7], c[0], c[1], c[2], c[3]}; }

// Whether b is a with its corners relabelled by an orientation-preserving symmetry of the
// cube (the same hex, the same way out).
bool same_up_to_rotation(const HexCell& a, const HexCell& b) {
  for (const auto& s : hex::kCubeSymmetries) {
    if (!s.preserves_orientation) continue;
    bool eq = true;
    for (int i = 0; i < 8 && eq; ++i) eq = b[static_cast<std::size_t>(i)] == a[static_cast<std::size_t>(s.corner[static_cast<std::size_t>(i)])];
    if (eq) return true;
  }
  return false;
}

// A ring of n hexes around the z axis (cross-section a unit square in the r-z plane),
// closed either straight or with a twist: the last hex's top face meets the first
// hex's bottom face mirrored (a solid Klein bottle, which no orientation makes consistent).
RawMesh ring(int n, bool twist) {
  RawMesh r;
  const double pi = std::acos(-1.0);
  for (int i = 0; i < n; ++i) {
    const double t = 2 * pi * i / n, c = std::cos(t), s = std::sin(t);
    // section corners (r, z): (2,0) (2,1) (3,1) (3,0), so that the hex's local x, y, z are
    // z, r and the sweep direction: right-handed (z x r = theta), positive volumes
    for (const auto& [rad, z] : {std::pair{2.0, 0.0}, {2.0, 1.0}, {3.0, 1.0}, {3.0, 0.0}}) r.points.push_back({rad * c, rad * s, z});
  }
  for (int i = 0; i < n; ++i) {
    const auto a = static_cast<std::uint32_t>(4 * i);
    auto b = static_cast<std::uint32_t>(4 * ((i + 1) % n));
    HexCell cell{a, a + 1, a + 2, a + 3, b, b + 1, b + 2, b + 3};
    if (twist && i == n - 1) cell = {a, a + 1, a + 2, a + 3, b + 1, b, b + 3, b + 2};
    r.cells.push_back(cell);
  }
  return r;
}

std::string data(const std::string& name) { return std::string(HEXDUAL_TEST_DATA) + "/" + name; }

}  // namespace

TEST_CASE("orient: mirror tables", "[core][orient]") {
  // x- and x+ swap under the x mirror, the other faces stay: each holds the same corners.
  CHECK(hex::kMirrorFace == std::array<std::int8_t, 6>{1, 0, 2, 3, 4, 5});
  const HexCell c{10, 11, 12, 13, 14, 15, 16, 17};
  const HexCell m = mirrored(c);
  for (int f = 0; f < 6; ++f) {
    std::vector<std::uint32_t> before, after;
    for (int i = 0; i < 4; ++i) {
      before.push_back(c[static_cast<std::size_t>(hex::kFaceCorners[f][i])]);
      after.push_back(m[static_cast<std::size_t>(hex::kFaceCorners[hex::kMirrorFace[static_cast<std::size_t>(f)]][i])]);
    }
    std::sort(before.begin(), before.end());
    std::sort(after.begin(), after.end());
    CHECK(before == after);
  }
  CHECK(mirrored(m) == c);
}

TEST_CASE("orient: a 2x1x1 grid with hex 1 mirrored flips that hex only", "[core][orient]") {
  const HexMesh grid = box_grid({2, 1, 1});
  RawMesh raw = raw_of(grid);
  raw.cells[1] = mirrored(raw.cells[1]);
  CHECK_THROWS_AS(HexMesh(raw.points, raw.cells), TopologyError);  // the kernel refuses it
  const OrientResult r = orient(raw);
  CHECK(r.cells == 2);
  CHECK(r.flipped == 1);
  REQUIRE(r.components.size() == 1);
  CHECK(r.components[0].flipped == 1);
  CHECK_FALSE(r.components[0].turned);
  CHECK(r.components[0].volume == Approx(1.0));  // the unit box
  CHECK(raw.cells[0] == grid.cells()[0]);
  CHECK(raw.cells[1] == grid.cells()[1]);  // mirrored twice by kMirrorX: itself
}

TEST_CASE("orient: a grid stored all mirrored is turned outward as a whole", "[core][orient]") {
  const HexMesh grid = box_grid({3, 2, 2}, {3, 2, 2});
  RawMesh raw = raw_of(grid);
  for (HexCell& c : raw.cells) c = mirror_z(c);
  // Consistent among themselves (the kernel takes it) but every hex inside out.
  const HexMesh inside_out(raw.points, raw.cells);
  const auto before = scaled_jacobians(inside_out);
  CHECK(std::all_of(before.begin(), before.end(), [](double q) { return q < 0; }));
  const OrientResult r = orient(raw);
  CHECK(r.flipped == 12);
  REQUIRE(r.components.size() == 1);
  CHECK(r.components[0].turned);
  CHECK(r.components[0].volume == Approx(12.0));
  for (std::size_t h = 0; h < raw.cells.size(); ++h) CHECK(same_up_to_rotation(grid.cells()[h], raw.cells[h]));
  const HexMesh fixed(raw.points, raw.cells);
  const auto after = scaled_jacobians(fixed);
  CHECK(*std::min_element(after.begin(), after.end()) == Approx(1.0));
}

TEST_CASE("orient: two components, one of them mirrored", "[core][orient]") {
  // Two unit cubes apart: the second stored inside out; each component on its own.
  RawMesh raw = raw_of(box_grid({1, 1, 1}));
  const RawMesh other = raw_of(box_grid({1, 1, 1}, {1, 1, 1}, {5, 0, 0}));
  for (const Vec3& p : other.points) raw.points.push_back(p);
  HexCell c = other.cells[0];
  for (auto& v : c) v += 8;
  raw.cells.push_back(mirror_z(c));
  const OrientResult r = orient(raw);
  CHECK(r.flipped == 1);
  REQUIRE(r.components.size() == 2);
  CHECK(r.components[0].first_cell == 0);
  CHECK(r.components[0].flipped == 0);
  CHECK_FALSE(r.components[0].turned);
  CHECK(r.components[1].first_cell == 1);
  CHECK(r.components[1].flipped == 1);
  CHECK(r.components[1].turned);
  CHECK(same_up_to_rotation(c, raw.cells[1]));
  CHECK(orient_summary(r) == "flipped 1 of 2 cells (2 components)");
}

TEST_CASE("orient: a straight ring orients, a twisted ring is refused naming a cell", "[core][orient]") {
  RawMesh straight = ring(6, false);
  straight.cells[3] = mirrored(straight.cells[3]);
  const OrientResult r = orient(straight);
  CHECK(r.flipped == 1);
  CHECK(r.components.size() == 1);
  CHECK_FALSE(r.components[0].turned);
  const HexMesh built(straight.points, straight.cells);
  const auto q = scaled_jacobians(built);
  CHECK(*std::min_element(q.begin(), q.end()) > 0);

  RawMesh twisted = ring(6, true);
  const auto cells_before = twisted.cells;
  try {
    (void)orient(twisted);
    FAIL("a twisted ring was oriented");
  } catch (const TopologyError& e) {
    CHECK(e.kind() == TopologyError::Kind::InconsistentOrientation);
    CHECK(e.hex() < 6);
    CHECK(std::string(e.what()).find("cell " + std::to_string(e.hex()) + " cannot be oriented") != std::string::npos);
    CHECK(std::string(e.what()).find("non-orientable") != std::string::npos);
  }
  CHECK(twisted.cells == cells_before);  // nothing changed
}

TEST_CASE("orient: a face of three cells and a repeated vertex are refused", "[core][orient]") {
  RawMesh three = raw_of(box_grid({1, 1, 2}));  // hexes 0 and 1 share the face z = 1
  const std::size_t np = three.points.size();
  for (const Vec3& p : {Vec3{0, 0, 1}, Vec3{1, 0, 1}, Vec3{1, 1, 1}, Vec3{0, 1, 1}}) three.points.push_back({p.x + 0.5, p.y, 0.5});
  // A third hex below the face z = 1 (from the side of hex 0 again).
  const HexCell top = three.cells[0];
  const auto n = static_cast<std::uint32_t>(np);
  three.cells.push_back({n, n + 1, n + 2, n + 3, top[4], top[5], top[6], top[7]});
  try {
    (void)orient(three);
    FAIL("three cells on a face were oriented");
  } catch (const TopologyError& e) {
    CHECK(e.kind() == TopologyError::Kind::FaceOverShared);
    const std::string what = e.what();
    CHECK(what.find("cells 0, 1 and 2") != std::string::npos);
  }

  RawMesh repeated = raw_of(box_grid({2, 1, 1}));
  repeated.cells[1][6] = repeated.cells[1][5];
  try {
    (void)orient(repeated);
    FAIL("a cell with a repeated vertex was oriented");
  } catch (const TopologyError& e) {
    CHECK(e.kind() == TopologyError::Kind::RepeatedNode);
    CHECK(e.hex() == 1);
    CHECK(std::string(e.what()).find("cell 1 has a repeated vertex") != std::string::npos);
  }

  RawMesh out_of_range = raw_of(box_grid({1, 1, 1}));
  out_of_range.cells[0][3] = 99;
  CHECK_THROWS_AS(orient(out_of_range), TopologyError);
}

TEST_CASE("orient: degenerate inputs", "[core][orient]") {
  RawMesh empty;
  const OrientResult r = orient(empty);
  CHECK(r.cells == 0);
  CHECK(r.flipped == 0);
  CHECK(r.components.empty());
  // A flat hex (volume 0): its orientation is kept.
  RawMesh flat = raw_of(box_grid({1, 1, 1}));
  for (Vec3& p : flat.points) p.z = 0;
  const auto before = flat.cells;
  const OrientResult rf = orient(flat);
  CHECK(rf.flipped == 0);
  CHECK(flat.cells == before);
  // No finite coordinate: volume NaN is not negative, the orientation is kept.
  RawMesh nan = raw_of(box_grid({1, 1, 1}));
  nan.cells[0] = mirror_z(nan.cells[0]);
  for (Vec3& p : nan.points) p.x = std::nan("");
  CHECK(orient(nan).flipped == 0);
}

TEST_CASE("orient: side sets name the same vertices after a flip", "[core][orient]") {
  const HexMesh grid = box_grid({2, 1, 1});
  RawMesh raw = raw_of(grid);
  raw.cells[1] = mirrored(raw.cells[1]);
  // Every face of the mirrored hex 1, and hex 0's x- face.
  SideSet s{7, "all of hex 1", {}};
  for (int f = 0; f < 6; ++f) s.faces.push_back(half_face(HexId(1), f));
  s.faces.push_back(half_face(HexId(0), 0));
  raw.side_sets.push_back(s);
  auto vertex_set = [](const std::vector<HexCell>& cells, HalfFaceId hf) {
    std::vector<std::uint32_t> v;
    for (int i = 0; i < 4; ++i)
      v.push_back(cells[hex_of(hf).idx()][static_cast<std::size_t>(hex::kFaceCorners[local_face_of(hf)][i])]);
    std::sort(v.begin(), v.end());
    return v;
  };
  std::vector<std::vector<std::uint32_t>> before, after;
  for (HalfFaceId hf : raw.side_sets[0].faces) before.push_back(vertex_set(raw.cells, hf));
  REQUIRE(orient(raw).flipped == 1);
  for (HalfFaceId hf : raw.side_sets[0].faces) after.push_back(vertex_set(raw.cells, hf));
  std::sort(before.begin(), before.end());
  std::sort(after.begin(), after.end());
  CHECK(before == after);
  CHECK(raw.side_sets[0].id == 7);
  CHECK(std::is_sorted(raw.side_sets[0].faces.begin(), raw.side_sets[0].faces.end()));
  // The assembled mesh keeps them.
  const HexMesh m = assemble_oriented("two.vtk", raw);
  REQUIRE(m.side_sets().size() == 1);
  CHECK(m.side_sets()[0].faces.size() == 7);
}

TEST_CASE("orient: published meshes with a seeded random subset of cells mirrored", "[core][orient][published]") {
  // The number mirrored is the truth: orient must flip exactly those cells back (each
  // up to a rotation: kMirrorX undoes a z mirror), and the result must be the published
  // mesh's quality, hex by hex.
  for (const char* name : {"published/ellipsoid.mesh", "published/double_hinge.mesh", "published/bone_octree.vtk"}) {
    INFO(name);
    const HexMesh original = read_mesh(data(name));
    RawMesh raw = raw_of(original);
    {
      RawMesh as_is = raw;
      CHECK(orient(as_is).flipped == 0);  // published consistent and outward
    }
    std::mt19937 rng(23);
    std::size_t mirrored_count = 0;
    // About 4/7 of the cells, as in the 500 of 875.
    for (HexCell& c : raw.cells)
      if (rng() % 7 < 4) {
        c = mirror_z(c);
        ++mirrored_count;
      }
    REQUIRE(mirrored_count > 0);
    CHECK_THROWS_AS(HexMesh(raw.points, raw.cells), TopologyError);
    const OrientResult r = orient(raw);
    CHECK(r.flipped == mirrored_count);
    CHECK(r.components.size() == 1);
    std::size_t rotated = 0;
    for (std::size_t h = 0; h < raw.cells.size(); ++h) rotated += same_up_to_rotation(original.cells()[h], raw.cells[h]) ? 1 : 0;
    CHECK(rotated == raw.cells.size());
    const HexMesh fixed(raw.points, raw.cells);
    const auto q0 = scaled_jacobians(original), q1 = scaled_jacobians(fixed);
    REQUIRE(q0.size() == q1.size());
    std::size_t differ = 0;
    for (std::size_t h = 0; h < q0.size(); ++h) differ += std::fabs(q0[h] - q1[h]) > 1e-12 ? 1 : 0;
    CHECK(differ == 0);
  }
}
