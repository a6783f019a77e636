// Box and structured grids, and recognising a mesh as one structured block.
//
// Recognition keeps, per hex, a "frame": for each corner g of the block-local unit cube
// (VTK numbering, g = corner_at(x,y,z)) the hex-local corner sitting there. The start is
// a vertex used by exactly one hex (in a block, only the 8 box corners are); stepping
// to a neighbour across the face on the +axis side carries the frame over through the
// 4 shared vertices. Every hex reached in raster order gets a cell (i,j,k), and the mesh
// is a block iff the lattice points (i+x, j+y, k+z) and the mesh vertices then match
// one to one: then the cells are exactly the box grid's cells, so its face and edge
// structure (interior edges of valence 4, boundary edges 2, the 12 box edges 1) follows.
#include "hexdual/core/grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "hexdual/core/budget.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_tables.hpp"

namespace hexdual {

namespace {

constexpr std::uint32_t kUnset = kInvalidIndex;

void check_dims(const GridDims& dims) {
  for (int a = 0; a < 3; ++a)
    if (dims[a] < 1)
      throw Error("grid: cell counts must be >= 1, got " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) +
                  "x" + std::to_string(dims[2]));
  const double nv = double(dims[0] + 1) * double(dims[1] + 1) * double(dims[2] + 1);
  if (nv >= double(kInvalidIndex - 1))
    throw Error("grid: " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]) +
                " has too many vertices for 32-bit ids");
  // The memory budget (budget.hpp): the kernel and its "ijk" (12 bytes a hex), and the
  // point and cell lists it is built from, before any of them is allocated.
  const auto nvu = static_cast<std::uint64_t>(nv);
  const std::uint64_t nh = std::uint64_t(dims[0]) * std::uint64_t(dims[1]) * std::uint64_t(dims[2]);
  check_memory(sat_add(mesh_bytes(nvu, nh), sat_add(sat_mul(nh, 12 + kBytesPerCell), sat_mul(nvu, kBytesPerPoint))),
               "grid: " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]) + " is " +
                   std::to_string(nh) + " hexes and " + std::to_string(nvu) + " points");
}

// Unit step along block axis a as a unit-cube corner.
constexpr int axis_corner(int a) { return hex::corner_at(a == 0, a == 1, a == 2); }

// Corner c with its coordinate along `axis` toggled (corner ids are not bit-coded).
constexpr int toggle(int c, int axis) {
  int q[3] = {hex::kCornerCoords[c][0], hex::kCornerCoords[c][1], hex::kCornerCoords[c][2]};
  q[axis] = 1 - q[axis];
  return hex::corner_at(q[0], q[1], q[2]);
}

using Frame = std::array<std::int8_t, 8>;

int local_corner(const HexCell& c, std::uint32_t v) {
  for (int i = 0; i < 8; ++i)
    if (c[i] == v) return i;
  return -1;
}

// The hex across the +axis side of (h, frame) and its frame; false at the boundary or
// when the shared face does not carry the frame over consistently.
bool step(const HexMesh& m, HexId h, const Frame& f, int axis, HexId& next, Frame& nf) {
  const int c0 = f[0], c1 = f[axis_corner(axis)];
  int la = -1;
  for (int a = 0; a < 3; ++a)
    if (hex::kCornerCoords[c0][a] != hex::kCornerCoords[c1][a]) la = a;
  const int face = hex::face_of(la, hex::kCornerCoords[c1][la]);
  const HalfFaceId across = m.opposite(half_face(h, face));
  if (!across.is_valid()) return false;
  next = hex_of(across);
  const int nface = local_face_of(across);
  const int nl = hex::face_axis(nface);
  const HexCell& here = m.cell(h);
  const HexCell& there = m.cell(next);
  for (int g = 0; g < 8; ++g) {
    if (hex::kCornerCoords[g][axis] != 0) continue;
    const int lc = local_corner(there, here[f[toggle(g, axis)]]);
    if (lc < 0 || hex::kCornerCoords[lc][nl] != hex::face_side(nface)) return false;
    nf[g] = static_cast<std::int8_t>(lc);
    nf[toggle(g, axis)] = static_cast<std::int8_t>(toggle(lc, nl));
  }
  return true;
}

struct Block {
  GridDims dims{};
  std::vector<std::int32_t> ijk;  // 3 per hex
  // How the walk's block axes became the coordinate-matched ones: walk axis a is final
  // axis perm[a], reversed when flip[a]; walk_dims are the walk's own cell counts.
  GridDims walk_dims{};
  std::array<int, 3> perm{0, 1, 2};
  std::array<bool, 3> flip{false, false, false};
  std::vector<std::uint32_t> cell_hex;  // walk cell (grid_hex of walk_dims) -> hex
  std::vector<std::uint32_t> lattice;   // walk lattice point -> vertex
};

/// Matches the block directions of a walked block (b.walk_dims, b.lattice, b.ijk in walk
/// order) to the coordinate axes: the block's edge from the start along direction a goes
/// to the coordinate axis it is most aligned with, reversed if it points down that axis
/// (b.dims, b.perm, b.flip, b.ijk in those axes). Without usable coordinates (a zero or
/// non-finite edge) the walk's order stays.
void align_to_axes(const HexMesh& m, Block& b) {
  const GridDims dims = b.walk_dims;
  const std::size_t nh = m.n_hexes();
  std::array<Vec3, 3> d{};
  const Vec3 o = m.point(VertexId(b.lattice[0]));
  for (int a = 0; a < 3; ++a) {
    GridDims end{0, 0, 0};
    end[a] = dims[a];
    d[a] = m.point(VertexId(b.lattice[grid_vertex(dims, end[0], end[1], end[2])])) - o;
    const double len = norm(d[a]);
    if (!(len > 0) || !std::isfinite(len)) return;
    d[a] = (1.0 / len) * d[a];
  }
  std::array<int, 3> perm{0, 1, 2}, best{0, 1, 2};
  double best_score = -1;
  do {
    const double s = std::fabs(d[0][perm[0]]) + std::fabs(d[1][perm[1]]) + std::fabs(d[2][perm[2]]);
    if (s > best_score + 1e-12) {
      best_score = s;
      best = perm;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  GridDims nd{};
  for (int a = 0; a < 3; ++a) nd[best[a]] = dims[a];
  for (std::size_t h = 0; h < nh; ++h) {
    std::int32_t old[3] = {b.ijk[3 * h], b.ijk[3 * h + 1], b.ijk[3 * h + 2]};
    for (int a = 0; a < 3; ++a)
      b.ijk[3 * h + std::size_t(best[a])] = d[a][best[a]] < 0 ? dims[a] - 1 - old[a] : old[a];
  }
  b.dims = nd;
  b.perm = best;
  for (int a = 0; a < 3; ++a) b.flip[a] = d[a][best[a]] < 0;
}

std::optional<Block> walk_block(const HexMesh& m) {
  const std::size_t nh = m.n_hexes();
  if (nh == 0) return std::nullopt;
  // Start at a vertex with one hex.
  HexId h0;
  int c0 = -1;
  for (std::uint32_t v = 0; v < m.n_vertices() && c0 < 0; ++v) {
    const auto hs = m.vertex_hexes(VertexId(v));
    if (hs.size() != 1) continue;
    h0 = HexId(hs[0]);
    c0 = local_corner(m.cell(h0), v);
  }
  if (c0 < 0) return std::nullopt;
  Frame f0{};
  for (int g = 0; g < 8; ++g) {
    const auto& gc = hex::kCornerCoords[g];
    const auto& cc = hex::kCornerCoords[c0];
    f0[g] = static_cast<std::int8_t>(hex::corner_at(gc[0] ^ cc[0], gc[1] ^ cc[1], gc[2] ^ cc[2]));
  }

  // Cell counts: walk from the start along each axis to the boundary.
  GridDims dims{};
  for (int a = 0; a < 3; ++a) {
    HexId h = h0, nx;
    Frame f = f0, nfr{};
    std::size_t n = 1;
    while (step(m, h, f, a, nx, nfr)) {
      if (++n > nh) return std::nullopt;  // a closed loop of hexes: not a block
      h = nx;
      f = nfr;
    }
    dims[a] = static_cast<int>(n);
  }
  if (std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]) != nh) return std::nullopt;

  // Raster order: each cell from its -i neighbour, row starts from -j, planes from -k.
  std::vector<std::uint32_t> cell_hex(nh, kUnset);
  std::vector<Frame> frames(nh);
  std::vector<std::uint8_t> seen(nh, 0);
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const std::uint32_t id = grid_hex(dims, i, j, k);
        HexId h;
        Frame f{};
        if (id == 0) {
          h = h0;
          f = f0;
        } else {
          const int axis = i > 0 ? 0 : (j > 0 ? 1 : 2);
          const std::uint32_t from = axis == 0 ? id - 1 : (axis == 1 ? grid_hex(dims, 0, j - 1, k) : grid_hex(dims, 0, 0, k - 1));
          if (!step(m, HexId(cell_hex[from]), frames[from], axis, h, f)) return std::nullopt;
        }
        if (seen[h.idx()]) return std::nullopt;
        seen[h.idx()] = 1;
        cell_hex[id] = h.idx();
        frames[id] = f;
      }

  // The lattice points and the mesh vertices must match one to one.
  const std::size_t nlat = std::size_t(dims[0] + 1) * std::size_t(dims[1] + 1) * std::size_t(dims[2] + 1);
  std::vector<std::uint32_t> lattice(nlat, kUnset), owner(m.n_vertices(), kUnset);
  Block b;
  b.dims = dims;
  b.ijk.assign(3 * nh, 0);
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const std::uint32_t id = grid_hex(dims, i, j, k);
        const HexCell& c = m.cell(HexId(cell_hex[id]));
        for (int g = 0; g < 8; ++g) {
          const auto& gc = hex::kCornerCoords[g];
          const std::uint32_t lp = grid_vertex(dims, i + gc[0], j + gc[1], k + gc[2]);
          const std::uint32_t v = c[frames[id][g]];
          if (lattice[lp] == kUnset) lattice[lp] = v;
          if (owner[v] == kUnset) owner[v] = lp;
          if (lattice[lp] != v || owner[v] != lp) return std::nullopt;
        }
        std::int32_t* out = &b.ijk[3 * std::size_t(cell_hex[id])];
        out[0] = i;
        out[1] = j;
        out[2] = k;
      }

  b.walk_dims = dims;
  b.cell_hex = std::move(cell_hex);
  b.lattice = std::move(lattice);
  align_to_axes(m, b);
  return b;
}

/// The dims of a mesh numbered as structured_grid numbers it: hex attribute "ijk", vertex
/// ids grid_vertex(ijk + corner), corners along the grid's axes (what `hexdual grid`
/// writes and reads back). Then the mesh is that grid and the walk can be skipped.
/// Checked in O(n); nullopt otherwise.
std::optional<GridDims> box_numbering(const HexMesh& m) {
  const Attribute* a = m.hex_attributes().find(keys::ijk);
  if (!a || !a->is_int() || a->components != 3 || m.n_hexes() == 0) return std::nullopt;
  const auto& ijk = std::get<AttributeValues<std::int32_t>>(a->values);
  GridDims d{0, 0, 0};
  for (std::size_t i = 0; i < ijk.size(); ++i) {
    if (ijk[i] < 0) return std::nullopt;
    d[i % 3] = std::max(d[i % 3], ijk[i] + 1);
  }
  const std::size_t nh = m.n_hexes();
  if (std::size_t(d[0]) * std::size_t(d[1]) * std::size_t(d[2]) != nh ||
      std::size_t(d[0] + 1) * std::size_t(d[1] + 1) * std::size_t(d[2] + 1) != m.n_vertices())
    return std::nullopt;
  detail::BigVector<char> seen(nh, 0);  // huge pages: fresh 4 KiB pages cost more than the check
  // Corner q of cell (i,j,k) is vertex grid_vertex(i,j,k) + offset[q].
  std::array<std::uint32_t, 8> offset{};
  for (int q = 0; q < 8; ++q)
    offset[static_cast<std::size_t>(q)] = grid_vertex(d, hex::kCornerCoords[q][0], hex::kCornerCoords[q][1], hex::kCornerCoords[q][2]);
  for (std::size_t h = 0; h < nh; ++h) {
    const int i = ijk[3 * h], j = ijk[3 * h + 1], k = ijk[3 * h + 2];
    const std::uint32_t id = grid_hex(d, i, j, k);
    if (seen[id]) return std::nullopt;
    seen[id] = 1;
    const HexCell& c = m.cell(HexId(static_cast<std::uint32_t>(h)));
    const std::uint32_t base = grid_vertex(d, i, j, k);
    bool same = true;
    for (std::size_t q = 0; q < 8; ++q) same &= c[q] == base + offset[q];
    if (!same) return std::nullopt;
  }
  return d;
}

}  // namespace

HexMesh structured_grid(const GridDims& dims, std::vector<Vec3> points) {
  check_dims(dims);
  const std::size_t nv = std::size_t(dims[0] + 1) * std::size_t(dims[1] + 1) * std::size_t(dims[2] + 1);
  if (points.size() != nv)
    throw Error("structured_grid: " + std::to_string(points.size()) + " points given, " + std::to_string(nv) +
                " needed");
  const std::size_t nh = std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]);
  std::vector<HexCell> cells(nh);
  std::vector<std::int32_t> ijk(3 * nh);
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const std::uint32_t h = grid_hex(dims, i, j, k);
        for (int c = 0; c < 8; ++c) {
          const auto& cc = hex::kCornerCoords[c];
          cells[h][c] = grid_vertex(dims, i + cc[0], j + cc[1], k + cc[2]);
        }
        ijk[3 * std::size_t(h)] = i;
        ijk[3 * std::size_t(h) + 1] = j;
        ijk[3 * std::size_t(h) + 2] = k;
      }
  HexMesh mesh(std::move(points), std::move(cells));
  auto attr = mesh.hex_attributes().add(keys::ijk);
  std::copy(ijk.begin(), ijk.end(), attr.begin());
  return mesh;
}

HexMesh box_grid_spacing(const GridDims& dims, Vec3 spacing, Vec3 origin) {
  check_dims(dims);
  for (int a = 0; a < 3; ++a)
    if (!(spacing[a] > 0) || !std::isfinite(spacing[a]) || !std::isfinite(origin[a]))
      throw Error("grid: spacing must be positive and finite, origin finite");
  // The far corner must be a number too: origin 1e308 + extent 1e308 is inf.
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(origin[a] + dims[a] * spacing[a]))
      throw Error(std::string("grid: origin ") + "xyz"[a] + " + extent " + "xyz"[a] + " (" + short_number(origin[a]) +
                  " + " + short_number(dims[a] * spacing[a]) + ") overflows a double");
  std::vector<Vec3> pts;
  pts.reserve(std::size_t(dims[0] + 1) * std::size_t(dims[1] + 1) * std::size_t(dims[2] + 1));
  for (int k = 0; k <= dims[2]; ++k)
    for (int j = 0; j <= dims[1]; ++j)
      for (int i = 0; i <= dims[0]; ++i)
        pts.push_back(box_grid_point(spacing, origin, i, j, k));
  return structured_grid(dims, std::move(pts));
}

HexMesh box_grid(const GridDims& dims, Vec3 extent, Vec3 origin) {
  check_dims(dims);
  for (int a = 0; a < 3; ++a)
    if (!(extent[a] > 0) || !std::isfinite(extent[a])) throw Error("grid: extent must be positive and finite");
  return box_grid_spacing(dims, box_grid_cell_size(dims, extent), origin);
}

std::optional<GridDims> numbered_as_grid(const HexMesh& mesh) { return box_numbering(mesh); }

std::optional<GridDims> recognise_structured(const HexMesh& mesh) {
  if (auto d = box_numbering(mesh)) return d;
  auto b = walk_block(mesh);
  if (!b) return std::nullopt;
  return b->dims;
}

std::optional<StructuredBlock> structured_block(const HexMesh& mesh) {
  if (auto d = box_numbering(mesh)) {
    StructuredBlock out;
    out.dims = *d;
    const auto& ijk = mesh.hex_attributes().get(keys::ijk);
    out.hex.resize(mesh.n_hexes());
    out.corners.resize(mesh.n_hexes());
    for (const HexId h : mesh.hexes()) {
      const std::uint32_t id = grid_hex(*d, ijk[3 * h.idx()], ijk[3 * h.idx() + 1], ijk[3 * h.idx() + 2]);
      out.hex[id] = h.idx();
      out.corners[id] = mesh.cell(h);
    }
    return out;
  }
  auto b = walk_block(mesh);
  if (!b) return std::nullopt;
  StructuredBlock out;
  const GridDims& d = b->dims;
  const std::size_t n = std::size_t(d[0]) * std::size_t(d[1]) * std::size_t(d[2]);
  // Corners of final cell (i,j,k): final corner offset q' is walk offset q with
  // q[a] = flip[a] ? 1 - q'[perm[a]] : q'[perm[a]], likewise for the cell index.
  auto build = [&](const std::array<bool, 3>& flip) {
    out.dims = d;
    out.hex.assign(n, kUnset);
    out.corners.assign(n, HexCell{});
    for (int k = 0; k < d[2]; ++k)
      for (int j = 0; j < d[1]; ++j)
        for (int i = 0; i < d[0]; ++i) {
          const int fin[3] = {i, j, k};
          int walk[3];
          for (int a = 0; a < 3; ++a) {
            const int v = fin[b->perm[a]];
            walk[a] = flip[a] ? b->walk_dims[a] - 1 - v : v;
          }
          const std::uint32_t id = grid_hex(d, i, j, k);
          out.hex[id] = b->cell_hex[grid_hex(b->walk_dims, walk[0], walk[1], walk[2])];
          for (int c = 0; c < 8; ++c) {
            int q[3];
            for (int a = 0; a < 3; ++a) {
              const int v = hex::kCornerCoords[c][b->perm[a]];
              q[a] = walk[a] + (flip[a] ? 1 - v : v);
            }
            out.corners[id][c] = b->lattice[grid_vertex(b->walk_dims, q[0], q[1], q[2])];
          }
        }
  };
  build(b->flip);
  // The corner lists must keep the hexes' own orientation (a walk without usable
  // coordinates, or a mirrored block, can give a left-handed frame): compare with hex
  // 0's own corners and, if mirrored, reverse the first walk axis.
  const HexCell& own = mesh.cell(HexId(out.hex[0]));
  std::array<std::int8_t, 8> map{};
  for (int c = 0; c < 8; ++c) map[c] = static_cast<std::int8_t>(local_corner(own, out.corners[0][c]));
  bool preserving = true;
  for (const auto& s : hex::kCubeSymmetries)
    if (s.corner == map) preserving = s.preserves_orientation;
  if (!preserving) {
    auto flip = b->flip;
    flip[0] = !flip[0];
    build(flip);
  }
  return out;
}

std::optional<GridDims> assign_structured_ijk(HexMesh& mesh) {
  auto b = walk_block(mesh);
  if (!b) return std::nullopt;
  mesh.hex_attributes().remove(keys::ijk);
  auto attr = mesh.hex_attributes().add(keys::ijk);
  std::copy(b->ijk.begin(), b->ijk.end(), attr.begin());
  return b->dims;
}

}  // namespace hexdual
