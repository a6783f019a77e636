// The lattice view: cell boxes, the cell -> hex index, and the view of a structured grid.
#include "hexdual/refine/lattice.hpp"

#include <algorithm>
#include <array>
#include <optional>

#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "hexdual/core/side_sets.hpp"

namespace hexdual::refine {

CellBox CellBox::clipped(const GridDims& dims) const {
  CellBox b = *this;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = std::max(b.lo[a], 0);
    b.hi[a] = std::min(b.hi[a], dims[a] - 1);
  }
  return b;
}

bool CellBox::intersects(const CellBox& o) const {
  if (empty() || o.empty()) return false;
  for (int a = 0; a < 3; ++a)
    if (hi[a] < o.lo[a] || o.hi[a] < lo[a]) return false;
  return true;
}

CellBox CellBox::joined(const CellBox& o) const {
  if (empty()) return o;
  if (o.empty()) return *this;
  CellBox b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = std::min(lo[a], o.lo[a]);
    b.hi[a] = std::max(hi[a], o.hi[a]);
  }
  return b;
}

std::string CellBox::str() const {
  std::string s;
  for (int a = 0; a < 3; ++a) {
    if (a) s += ',';
    s += std::to_string(lo[a]) + "-" + std::to_string(hi[a]);
  }
  return s;
}

namespace {
std::uint64_t cell_key(const Cell& c) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c[0])) << 42) ^
         (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c[1])) << 21) ^ static_cast<std::uint64_t>(static_cast<std::uint32_t>(c[2]));
}
}  // namespace

void LatticeMesh::index_cells() {
  bounds_ = CellBox{};
  n_cells_ = 0;
  for (const Cell& c : cell) {
    if (c[0] == kNoCell) continue;
    if (n_cells_++ == 0) bounds_ = CellBox{c, c};
    for (int a = 0; a < 3; ++a) {
      bounds_.lo[a] = std::min(bounds_.lo[a], c[a]);
      bounds_.hi[a] = std::max(bounds_.hi[a], c[a]);
    }
  }
  dense_.clear();
  sparse_.clear();
  if (n_cells_ == 0) return;
  const std::uint64_t vol = static_cast<std::uint64_t>(bounds_.volume());
  // Dense when the box is not much larger than the cells in it (one zone, or a grid);
  // far-apart zones of a deep level use the hash map instead of a huge mostly-empty box.
  if (vol <= 8 * static_cast<std::uint64_t>(n_cells_) + (std::uint64_t{1} << 22)) {
    dense_.assign(vol, kInvalidIndex);
    for (std::uint32_t h = 0; h < cell.size(); ++h) {
      const Cell& c = cell[h];
      if (c[0] == kNoCell) continue;
      dense_[bounds_.offset(c)] = h;
    }
  } else {
    sparse_.reserve(n_cells_);
    for (std::uint32_t h = 0; h < cell.size(); ++h)
      if (cell[h][0] != kNoCell) sparse_.emplace(cell_key(cell[h]), h);
  }
}

HexId LatticeMesh::sparse_hex_at(const Cell& c) const {
  const auto it = sparse_.find(cell_key(c));
  return it == sparse_.end() ? HexId() : HexId(it->second);
}

LatticeMesh lattice_of_grid(HexMesh grid, const std::string& what) {
  if (grid.n_hexes() == 0) throw Error(what + ": the mesh has no hexes");
  if (const auto d = numbered_as_grid(grid)) {
    // Numbered as structured_grid numbers it (a generated grid, or one `hexdual grid`
    // wrote): hex h is cell ijk(h), its corners already along the axes. No block copy
    // (36 bytes per hex written and compared) is needed.
    LatticeMesh lm;
    lm.base_dims = *d;
    lm.resolution = 0;
    const auto& ijk = grid.hex_attributes().get<std::int32_t>(keys::ijk.name);
    lm.cell.resize(grid.n_hexes());
    for (std::size_t h = 0; h < grid.n_hexes(); ++h) lm.cell[h] = {ijk[3 * h], ijk[3 * h + 1], ijk[3 * h + 2]};
    lm.mesh = std::move(grid);
    lm.index_cells();
    return lm;
  }
  const auto block = structured_block(grid);
  if (!block)
    throw Error(what + ": not a structured grid (refinement needs one structured block: every hex a cell of an "
                       "nx x ny x nz lattice, every interior edge in 4 hexes)");
  LatticeMesh lm;
  lm.base_dims = block->dims;
  lm.resolution = 0;
  lm.cell.assign(grid.n_hexes(), Cell{kNoCell, kNoCell, kNoCell});
  bool canonical = true;
  const GridDims& d = block->dims;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i) {
        const std::uint32_t id = grid_hex(d, i, j, k);
        const std::uint32_t h = block->hex[id];
        lm.cell[h] = {i, j, k};
        if (grid.cell(HexId(h)) != block->corners[id]) canonical = false;
      }
  if (canonical) {
    lm.mesh = std::move(grid);
  } else {
    // Same hexes and ids, corners listed along the grid's axes.
    detail::BigVector<HexCell> cells(grid.n_hexes());
    for (std::size_t id = 0; id < block->hex.size(); ++id) cells[block->hex[id]] = block->corners[id];
    detail::BigVector<Vec3> pts(grid.points().begin(), grid.points().end());
    HexMesh m(std::move(pts), std::move(cells));
    m.hex_attributes() = grid.hex_attributes();
    m.vertex_attributes() = grid.vertex_attributes();
    // Side sets name a hex's local face, which the new corner order renumbers: each face
    // is found again by its four vertices. Node sets keep their vertex ids.
    m.node_sets() = grid.node_sets();
    m.side_sets() = grid.side_sets();
    for (SideSet& set : m.side_sets())
      for (HalfFaceId& hf : set.faces) {
        const HexId h = hex_of(hf);
        std::array<VertexId, 4> old = grid.face_vertices(hf);
        std::sort(old.begin(), old.end());
        for (int f = 0; f < hex::kFaces; ++f) {
          std::array<VertexId, 4> now = m.face_vertices(half_face(h, f));
          std::sort(now.begin(), now.end());
          if (now == old) {
            hf = half_face(h, f);
            break;
          }
        }
      }
    lm.mesh = std::move(m);
  }
  lm.index_cells();
  return lm;
}

}  // namespace hexdual::refine
