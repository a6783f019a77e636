// HexMesh's build (core/src/hex_mesh.cpp: a fast single pass that falls back to the
// general pass on anything unusual) against the naive model of kernel_reference.hpp:
// every array the kernel exposes must be identical, and bad input must raise the same
// TopologyError kind, hex and message. The model's messages are also pinned to literal
// strings on hand-made cases, so a change of wording in both would still be caught.
#include <catch2/catch.hpp>

#include <algorithm>
#include <numeric>
#include <random>

#include "hexdual/core/detail/cell_match.hpp"
#include "hexdual/core/detail/rank_select.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "kernel_reference.hpp"

using namespace hexdual;
using hexdual::testing::RefKernel;
using hexdual::testing::reference_kernel;

namespace {

struct Cells {
  std::size_t nv = 0;
  std::vector<HexCell> cells;
};

/// An nx*ny*nz lattice numbered i + (nx+1)*(j + (ny+1)*k), cells in i-fastest order.
Cells grid(int nx, int ny, int nz) {
  Cells g;
  g.nv = static_cast<std::size_t>((nx + 1) * (ny + 1) * (nz + 1));
  auto id = [&](int i, int j, int k) { return static_cast<std::uint32_t>(i + (nx + 1) * (j + (ny + 1) * k)); };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        g.cells.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                           id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  return g;
}

/// The cell with its corners renamed by cube symmetry s (a proper one keeps it
/// right-handed: the same hex, another local numbering).
HexCell apply_symmetry(const HexCell& c, int s) {
  HexCell r{};
  for (int i = 0; i < 8; ++i) r[i] = c[hex::kCubeSymmetries[s].corner[i]];
  return r;
}

std::vector<int> proper_symmetries() {
  std::vector<int> s;
  for (int i = 0; i < hex::kSymmetries; ++i)
    if (hex::kCubeSymmetries[i].preserves_orientation) s.push_back(i);
  return s;
}

void renumber_vertices(Cells& g, std::mt19937& rng) {
  std::vector<std::uint32_t> perm(g.nv);
  std::iota(perm.begin(), perm.end(), 0u);
  std::shuffle(perm.begin(), perm.end(), rng);
  for (HexCell& c : g.cells)
    for (std::uint32_t& v : c) v = perm[v];
}

void rotate_cells(Cells& g, std::mt19937& rng) {
  static const std::vector<int> proper = proper_symmetries();
  std::uniform_int_distribution<std::size_t> pick(0, proper.size() - 1);
  for (HexCell& c : g.cells) c = apply_symmetry(c, proper[pick(rng)]);
}

/// Number of differing entries (and the first), for a compact failure message.
struct Diff {
  std::size_t n = 0;
  std::string first;
  void add(const std::string& what, std::size_t i, std::uint64_t got, std::uint64_t want) {
    if (n++ == 0) first = what + "[" + std::to_string(i) + "] = " + std::to_string(got) + ", expected " + std::to_string(want);
  }
};

/// Builds the kernel from g and compares everything with the model: the arrays when g
/// is valid, the error otherwise.
void check_build(const Cells& g) {
  const RefKernel r = reference_kernel(g.nv, g.cells);
  std::vector<Vec3> pts(g.nv, Vec3{0, 0, 0});
  if (r.error) {
    INFO("expected: " << r.error->message);
    try {
      const HexMesh m(pts, g.cells);
      FAIL("no TopologyError");
    } catch (const TopologyError& e) {
      CHECK(e.kind() == r.error->kind);
      CHECK(e.hex() == r.error->hex);
      CHECK(std::string(e.what()) == r.error->message);
    }
    return;
  }
  const HexMesh m(pts, g.cells);
  const std::size_t nh = g.cells.size();
  REQUIRE(m.n_hexes() == nh);
  REQUIRE(m.n_faces() == r.face_primary.size());
  REQUIRE(m.n_edges() == r.edge_anchor.size());
  CHECK(m.n_boundary_faces() == r.n_boundary);
  Diff d;
  for (std::uint32_t hf = 0; hf < 6 * nh; ++hf) {
    if (m.opposite(HalfFaceId(hf)).idx() != r.opposite[hf]) d.add("opposite", hf, m.opposite(HalfFaceId(hf)).idx(), r.opposite[hf]);
    if (m.face(HalfFaceId(hf)).idx() != r.face_of[hf]) d.add("face", hf, m.face(HalfFaceId(hf)).idx(), r.face_of[hf]);
  }
  for (std::uint32_t f = 0; f < r.face_primary.size(); ++f)
    if (m.face_half_face(FaceId(f)).idx() != r.face_primary[f])
      d.add("face_half_face", f, m.face_half_face(FaceId(f)).idx(), r.face_primary[f]);
  for (std::uint32_t h = 0; h < nh; ++h)
    for (int e = 0; e < 12; ++e)
      if (m.edge(HexId(h), e).idx() != r.hex_edge[12 * h + static_cast<std::uint32_t>(e)])
        d.add("edge", 12 * h + static_cast<std::uint32_t>(e), m.edge(HexId(h), e).idx(), r.hex_edge[12 * h + static_cast<std::uint32_t>(e)]);
  for (std::uint32_t e = 0; e < r.edge_anchor.size(); ++e) {
    const HexEdge a = m.edge_anchor(EdgeId(e));
    const std::size_t slot = 12 * std::size_t{a.hex.idx()} + static_cast<std::size_t>(a.local_edge);
    if (slot != r.edge_anchor[e]) d.add("edge_anchor", e, slot, r.edge_anchor[e]);
  }
  for (std::uint32_t v = 0; v < g.nv; ++v) {
    const auto vh = m.vertex_hexes(VertexId(v));
    if (!std::equal(vh.begin(), vh.end(), r.vertex_hexes[v].begin(), r.vertex_hexes[v].end()))
      d.add("vertex_hexes size", v, vh.size(), r.vertex_hexes[v].size());
  }
  INFO("first difference: " << d.first);
  CHECK(d.n == 0);
}

/// A new hex on face f of cell c, its top at new vertices nv..nv+3: its face 4
/// (corners 0 3 2 1) is then c's face in reverse, as a proper neighbour's is.
HexCell glued_on(const HexCell& c, int f, std::size_t nv) {
  HexCell extra{};
  for (int i = 0; i < 4; ++i) {
    extra[i] = c[hex::kFaceCorners[f][i]];
    extra[i + 4] = static_cast<std::uint32_t>(nv + static_cast<std::size_t>(i));
  }
  return extra;
}

TopologyError build_error(const Cells& g) {
  try {
    const HexMesh m(std::vector<Vec3>(g.nv), g.cells);
  } catch (const TopologyError& e) {
    return e;
  }
  FAIL("no TopologyError");
  return TopologyError(TopologyError::Kind::NotAHexMesh, 0, "");
}

}  // namespace

TEST_CASE("build: box grids equal the model", "[core][mesh][build]") {
  for (auto [nx, ny, nz] : {std::array{1, 1, 1}, {2, 1, 1}, {1, 1, 7}, {3, 4, 5}, {6, 6, 6}, {17, 3, 2}}) {
    INFO(nx << "x" << ny << "x" << nz);
    check_build(grid(nx, ny, nz));
  }
  // And the model itself on a grid it must get right by counting (so it can fail).
  const RefKernel r = reference_kernel(grid(3, 4, 5).nv, grid(3, 4, 5).cells);
  CHECK(r.face_primary.size() == std::size_t(4 * 4 * 5 + 3 * 5 * 5 + 3 * 4 * 6));
  CHECK(r.edge_anchor.size() == std::size_t(3 * 5 * 6 + 4 * 4 * 6 + 4 * 5 * 5));
  CHECK(r.n_boundary == std::size_t(2 * (3 * 4 + 4 * 5 + 3 * 5)));
}

TEST_CASE("build: renumbered vertices and shuffled hexes and rotated local numbering", "[core][mesh][build]") {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 20; ++trial) {
    Cells g = grid(4 + trial % 3, 3, 5 - trial % 2);
    if (trial % 2 == 0) renumber_vertices(g, rng);
    if (trial % 3 != 2) std::shuffle(g.cells.begin(), g.cells.end(), rng);
    if (trial % 4 != 3) rotate_cells(g, rng);
    INFO("trial " << trial);
    check_build(g);
  }
  // Each of the 24 proper symmetries applied to every cell of a grid at once.
  for (int s : proper_symmetries()) {
    Cells g = grid(3, 3, 3);
    for (HexCell& c : g.cells) c = apply_symmetry(c, s);
    INFO("symmetry " << s);
    check_build(g);
  }
  CHECK(proper_symmetries().size() == 24);
}

TEST_CASE("build: meshes with edges of valence other than 4 and non-manifold contacts", "[core][mesh][build]") {
  // Three hexes around a valence-3 edge: a triangle split into three quads, extruded.
  // Layer z=0: corners 0,1,2 of the triangle, edge midpoints 3 (0-1), 4 (1-2), 5 (2-0),
  // centre 6; layer z=1 is the same +7.
  Cells w;
  w.nv = 14;
  const std::array<std::array<std::uint32_t, 4>, 3> quads{{{0, 3, 6, 5}, {3, 1, 4, 6}, {6, 4, 2, 5}}};
  for (const auto& q : quads) w.cells.push_back({q[0], q[1], q[2], q[3], q[0] + 7, q[1] + 7, q[2] + 7, q[3] + 7});
  check_build(w);
  CHECK(testing::reference_valence_histogram(reference_kernel(w.nv, w.cells)).at(3) == 1);  // the axis 6-13
  // Five quads around a centre (valence 5), extruded twice.
  Cells p;
  p.nv = 3 * 11;
  for (std::uint32_t layer = 0; layer < 2; ++layer)
    for (std::uint32_t i = 0; i < 5; ++i) {
      // ring corners 0..4, ring midpoints 5..9, centre 10
      const std::uint32_t o = 11 * layer, u = o + 11;
      const std::uint32_t m0 = 5 + i, c = i == 4 ? 0 : i + 1, m1 = 5 + (i + 1) % 5;
      p.cells.push_back({o + 10, o + m0, o + c, o + m1, u + 10, u + m0, u + c, u + m1});
    }
  check_build(p);
  const auto hist = testing::reference_valence_histogram(reference_kernel(p.nv, p.cells));
  CHECK(hist.at(5) == 2);  // the two axis edges at the centre
  // Hexes touching only along an edge or at a vertex (valid input; edge ids are
  // shared by hexes with no face between them), found by deleting hexes of a grid.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    Cells g = grid(5, 5, 4);
    std::vector<HexCell> kept;
    for (const HexCell& c : g.cells)
      if (rng() % 3 != 0) kept.push_back(c);
    g.cells = kept;
    renumber_vertices(g, rng);
    rotate_cells(g, rng);
    std::shuffle(g.cells.begin(), g.cells.end(), rng);
    check_build(g);
  }
}

TEST_CASE("build: bad input gives the documented errors", "[core][mesh][build][errors]") {
  SECTION("out-of-range id") {
    Cells g = grid(2, 1, 1);
    g.cells[1][7] = 12;
    check_build(g);
    const TopologyError e = build_error(g);
    CHECK(e.kind() == TopologyError::Kind::IdOutOfRange);
    CHECK(std::string(e.what()) == "hex 1: vertex id 12 at corner 7 is out of range (12 vertices)");
  }
  SECTION("repeated node") {
    Cells g = grid(2, 1, 1);
    g.cells[1][6] = g.cells[1][2];
    check_build(g);
    const TopologyError e = build_error(g);
    CHECK(e.kind() == TopologyError::Kind::RepeatedNode);
    CHECK(e.hex() == 1);
    CHECK(std::string(e.what()) == "hex 1 (1 2 5 4 7 8 5 10): vertex 5 repeated at corners 2 and 6");
  }
  SECTION("a face shared by three hexes") {
    Cells g = grid(1, 1, 1);
    g.nv = 16;
    // The unit cube's top face is (4 5 7 6); two hexes stacked on it.
    g.cells.push_back({4, 5, 7, 6, 8, 9, 11, 10});
    g.cells.push_back({4, 5, 7, 6, 12, 13, 15, 14});
    check_build(g);
    const TopologyError e = build_error(g);
    CHECK(e.kind() == TopologyError::Kind::FaceOverShared);
    CHECK(e.hex() == 0);
    CHECK(std::string(e.what()) == "face (4 5 7 6) is used by more than two hexes (hex 0, hex 2 and another)");
  }
  SECTION("a mirrored neighbour") {
    // The hex stacked on the unit cube's top face (4 5 7 6), numbered as mirrored in x.
    Cells g = grid(1, 1, 1);
    g.nv = 12;
    const HexCell up{4, 5, 7, 6, 8, 9, 11, 10};
    HexCell mirrored{};
    for (int i = 0; i < 8; ++i) mirrored[i] = up[hex::kMirrorX[i]];
    g.cells.push_back(mirrored);
    check_build(g);
    const TopologyError e = build_error(g);
    CHECK(e.kind() == TopologyError::Kind::InconsistentOrientation);
    CHECK(e.hex() == 0);
    CHECK(std::string(e.what()) ==
          "hexes 0 and 1 share face (4 5 7 6) with the same orientation: one of them has its nodes in mirrored order");
  }
  SECTION("the same faults deep inside a larger, scrambled grid") {
    std::mt19937 rng(99);
    for (int fault = 0; fault < 4; ++fault)
      for (int trial = 0; trial < 6; ++trial) {
        Cells g = grid(5, 4, 4);
        renumber_vertices(g, rng);
        rotate_cells(g, rng);
        std::shuffle(g.cells.begin(), g.cells.end(), rng);
        const std::size_t h = rng() % g.cells.size();
        if (fault == 0) g.cells[h][rng() % 8] = static_cast<std::uint32_t>(g.nv + rng() % 3);
        if (fault == 1) {
          const std::size_t i = rng() % 8, j = (i + 1 + rng() % 7) % 8;
          g.cells[h][i] = g.cells[h][j];
        }
        if (fault == 2) {
          // A hex on an interior face of h (the first one from a random start): the
          // face then has three hexes.
          const std::size_t nv = g.nv;
          const std::vector<HexCell> cells = g.cells;
          for (int t = 0, f0 = static_cast<int>(rng() % 6); t < 6; ++t) {
            g.cells = cells;
            g.nv = nv + 4;
            g.cells.insert(g.cells.begin() + static_cast<std::ptrdiff_t>(rng() % cells.size()),
                           glued_on(cells[h], (f0 + t) % 6, nv));
            if (reference_kernel(g.nv, g.cells).error) break;
          }
        }
        if (fault == 3) {
          HexCell m{};
          for (int i = 0; i < 8; ++i) m[i] = g.cells[h][hex::kMirrorX[i]];
          g.cells[h] = m;
        }
        INFO("fault " << fault << " trial " << trial);
        check_build(g);
        // The faults must really be faults (else this section tests nothing).
        CHECK(reference_kernel(g.nv, g.cells).error.has_value());
      }
  }
}

TEST_CASE("build: random meshes valid and broken (property)", "[core][mesh][build][property]") {
  std::mt19937 rng(2026);
  std::size_t n_errors = 0, n_valid = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int nx = 1 + static_cast<int>(rng() % 6), ny = 1 + static_cast<int>(rng() % 5),
              nz = 1 + static_cast<int>(rng() % 5);
    Cells g = grid(nx, ny, nz);
    if (rng() % 3 == 0) {  // holes: edge-only and vertex-only contacts
      std::vector<HexCell> kept;
      for (const HexCell& c : g.cells)
        if (rng() % 4 != 0) kept.push_back(c);
      if (!kept.empty()) g.cells = kept;
    }
    if (rng() % 2) renumber_vertices(g, rng);
    if (rng() % 2) rotate_cells(g, rng);
    if (rng() % 2) std::shuffle(g.cells.begin(), g.cells.end(), rng);
    const std::size_t h = rng() % g.cells.size();
    switch (rng() % 8) {
      case 0:  // mirrored hex
        for (int i = 0; i < 8; i += 2) std::swap(g.cells[h][hex::kMirrorX[i]], g.cells[h][hex::kMirrorX[i + 1]]);
        break;
      case 1:  // duplicated hex (every face twice with one orientation)
        g.cells.push_back(g.cells[h]);
        break;
      case 2: {  // a hex glued onto a face (valid on the boundary, three on a face inside)
        g.cells.push_back(glued_on(g.cells[h], static_cast<int>(rng() % 6), g.nv));
        g.nv += 4;
        break;
      }
      case 3:
        g.cells[h][rng() % 8] = static_cast<std::uint32_t>(g.nv);
        break;
      default:
        break;
    }
    const bool bad = reference_kernel(g.nv, g.cells).error.has_value();
    (bad ? n_errors : n_valid)++;
    INFO("trial " << trial);
    check_build(g);
  }
  // Both kinds really occurred.
  CHECK(n_errors > 50);
  CHECK(n_valid > 100);
}

TEST_CASE("cell_match: the SSE2 searches agree with the portable ones", "[core][mesh][build]") {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20000; ++trial) {
    HexCell c{};
    // Small ids so that repeats and hits are common; sometimes huge ones (sign bit).
    for (std::uint32_t& v : c)
      v = trial % 3 == 0 ? static_cast<std::uint32_t>(rng()) | (rng() % 2 ? 0x80000000u : 0u)
                         : static_cast<std::uint32_t>(rng() % 12);
    const std::uint32_t n = trial % 5 == 0 ? static_cast<std::uint32_t>(rng()) : static_cast<std::uint32_t>(rng() % 14);
    CHECK(detail::cell_ids_valid(c, n) == detail::cell_ids_valid_portable(c, n));
    const std::uint32_t x = rng() % 2 ? c[rng() % 8] : static_cast<std::uint32_t>(rng() % 12);
    CHECK(detail::corner_mask(c, detail::Id1(x)) == detail::corner_mask_portable(c, x));
    std::array<std::uint32_t, 6> slots{};
    for (auto& s : slots) s = rng() % 2 ? x : static_cast<std::uint32_t>(rng() % 4);
    CHECK(detail::equal_mask6(slots.data(), x) == detail::equal_mask6_portable(slots.data(), x));
  }
  // Distinct ids in range pass, and each single fault fails (known truth, not just agreement).
  const HexCell ok{0, 1, 2, 3, 4, 5, 6, 7};
  CHECK(detail::cell_ids_valid(ok, 8));
  CHECK_FALSE(detail::cell_ids_valid(ok, 7));
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < i; ++j) {
      HexCell c = ok;
      c[i] = c[j];
      CHECK_FALSE(detail::cell_ids_valid(c, 8));
    }
}

TEST_CASE("rank_select: set_bits equals setting the bits one by one", "[core][mesh][build]") {
  std::mt19937 rng(11);
  for (std::size_t n : {12u, 64u, 70u, 127u, 128u, 1000u}) {
    for (unsigned width : {6u, 12u}) {
      detail::RankSelectBits a, b;
      a.assign(n);
      b.assign(n);
      for (std::size_t i = 0; i + width <= n; i += width) {
        const std::uint32_t v = static_cast<std::uint32_t>(rng()) & ((1u << width) - 1);
        a.set_bits(i, v);
        for (unsigned k = 0; k < width; ++k)
          if ((v >> k) & 1u) b.set(i + k);
      }
      a.finish();
      b.finish();
      REQUIRE(a.count() == b.count());
      for (std::size_t i = 0; i < n; ++i) CHECK(a.test(i) == b.test(i));
    }
  }
}
