// refine_levels (dist_levels.hpp): --levels > 1, the levels before the last run as one
// process runs them on every rank, the last instantiated in each rank's owned cells only,
// its nodes named by exact keys from their index-space positions.
#include "dist_levels.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "hexdual/core/memory.hpp"
#include "hexdual/refine/half_lattice.hpp"

#include "placed_cells.hpp"

namespace hexdual::dist::impl {

namespace {

/// The vertex attribute carrying each node's position in the grid's index space through
/// the levels (instantiate's trilinear interpolation of vertex attributes); the pieces'
/// point data is global_node_id alone, so it is never written.
constexpr const char* kIndexAttribute = "hexdual_dist_index_position";

/// The binary digits after the point of x, a dyadic rational (61: more than 60).
int fraction_bits(double x) {
  int d = 0;
  while (d <= 60 && x != std::floor(x)) {
    x *= 2;
    ++d;
  }
  return d;
}

/// The refusal of keys that Float64 would not hold exactly.
refine::RefineError key_overflow(const GridDims& dims, int levels, int bits) {
  return refine::RefineError("refine: -o .pvtu (distributed): the node keys of the " + std::to_string(dims[0]) + "x" +
                             std::to_string(dims[1]) + "x" + std::to_string(dims[2]) + " grid at --levels " + std::to_string(levels) +
                             " (2^" + std::to_string(bits) +
                             " points per cell and axis) would pass 2^53, which global_node_id (Float64) holds exactly; refused");
}


/// The hexes of the owned cells of the mesh the last level refines, with what the piece
/// needs of them, copied out of the replicated mesh and plan so that those are freed before
/// the piece is made. Hexes in cell order (owned ascending), ascending in each cell, as
/// the replicated mesh numbers them; vertex, edge and face ids renumbered compactly in
/// first-use order (the welding needs only which hexes share one).
struct OwnedHexes {
  std::vector<std::uint32_t> cell;                       // per hex: its grid cell (grid_hex id)
  std::vector<EdgeMask> mask;                            // per hex: its last-level split mask
  std::vector<std::int32_t> level, tmpl;                 // per hex: its cell data (kept when unsplit)
  std::vector<HexCell> corners;                          // per hex: its corners (compact vertex ids)
  std::vector<std::array<std::uint32_t, 12>> edges;      // per split hex (mask != 0): its edges (compact)
  std::vector<std::array<std::uint32_t, 6>> faces;       // per split hex: its faces (compact)
  std::vector<Vec3> points, index;                       // per vertex: its point and index-space position
  std::uint32_t n_edges = 0, n_faces = 0;
};

OwnedHexes take_owned(const HexMesh& mesh, std::span<const std::uint32_t> cell_of, std::span<const std::int32_t> source,
                      std::span<const std::int32_t> level, std::span<const std::int32_t> tmpl, std::span<const EdgeMask> mask,
                      std::span<const double> index, std::span<const std::uint32_t> owned) {
  OwnedHexes out;
  // Each owned cell's place in `owned` (+1; 0: not owned), its hexes counted, then listed.
  std::vector<std::uint32_t> first(cell_of.size(), 0);
  for (std::size_t j = 0; j < owned.size(); ++j) first[owned[j]] = static_cast<std::uint32_t>(j + 1);
  std::vector<std::uint32_t> count(owned.size() + 1, 0);
  for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h)
    if (const std::uint32_t j = first[cell_of[static_cast<std::size_t>(source[h])]]) ++count[j];
  for (std::size_t j = 0; j < owned.size(); ++j) count[j + 1] += count[j];
  std::vector<std::uint32_t> hexes(count.back());
  for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h)
    if (const std::uint32_t j = first[cell_of[static_cast<std::size_t>(source[h])]]) hexes[count[j - 1]++] = h;
  std::vector<std::uint32_t>().swap(first);
  std::vector<std::uint32_t>().swap(count);
  std::vector<std::uint32_t> vertex_of(mesh.n_vertices(), kInvalidIndex), edge_of(mesh.n_edges(), kInvalidIndex),
      face_of(mesh.n_faces(), kInvalidIndex);
  auto compact = [](std::vector<std::uint32_t>& map, std::uint32_t id, std::uint32_t& next) {
    if (map[id] == kInvalidIndex) map[id] = next++;
    return map[id];
  };
  std::size_t n_split = 0;
  for (const std::uint32_t h : hexes) n_split += mask[h] != 0;
  out.cell.reserve(hexes.size());
  out.mask.reserve(hexes.size());
  out.level.reserve(hexes.size());
  out.tmpl.reserve(hexes.size());
  out.corners.reserve(hexes.size());
  out.edges.reserve(n_split);
  out.faces.reserve(n_split);
  std::uint32_t n_vertices = 0;
  for (const std::uint32_t h : hexes) {
    const HexId hid(h);
    out.cell.push_back(cell_of[static_cast<std::size_t>(source[h])]);
    out.mask.push_back(mask[h]);
    out.level.push_back(level[h]);
    out.tmpl.push_back(tmpl[h]);
    const HexCell& c = mesh.cell(hid);
    HexCell cc{};
    for (std::size_t k = 0; k < 8; ++k) cc[k] = compact(vertex_of, c[k], n_vertices);
    out.corners.push_back(cc);
    if (!mask[h]) continue;
    std::array<std::uint32_t, 12> e{};
    for (int k = 0; k < 12; ++k) e[static_cast<std::size_t>(k)] = compact(edge_of, mesh.edge(hid, k).idx(), out.n_edges);
    out.edges.push_back(e);
    std::array<std::uint32_t, 6> f{};
    for (int k = 0; k < 6; ++k) f[static_cast<std::size_t>(k)] = compact(face_of, mesh.face(hid, k).idx(), out.n_faces);
    out.faces.push_back(f);
  }
  std::vector<std::uint32_t>().swap(edge_of);
  std::vector<std::uint32_t>().swap(face_of);
  out.points.resize(n_vertices);
  out.index.resize(n_vertices);
  for (std::uint32_t v = 0; v < mesh.n_vertices(); ++v) {
    const std::uint32_t w = vertex_of[v];
    if (w == kInvalidIndex) continue;
    out.points[w] = mesh.point(VertexId(v));
    const double* q = index.data() + 3 * std::size_t{v};
    out.index[w] = Vec3{q[0], q[1], q[2]};
  }
  return out;
}
}  // namespace

void refuse_key_overflow(const GridDims& dims, int levels) {
  // The last level's URZ children are cells of resolution `levels` (closure refuses a
  // level with nothing to refine), so its nodes need 2^levels points per cell at least.
  if (levels > 60 || lattice_keys(dims, std::uint64_t{1} << std::max(levels, 1)) > kFloat64Keys)
    throw key_overflow(dims, levels, levels);
}

DistRefineReport refine_levels(MPI_Comm comm, DistRefineReport rep, HexMesh grid, const GridDims& dims,
                               std::span<const std::uint32_t> cell_of, const refine::RefineOptions& options,
                               const std::string& out_pvtu, const WriteOptions& piece_options, const std::string& what,
                               std::chrono::steady_clock::time_point t0) {
  using namespace refine;
  refuse_key_overflow(dims, options.levels);
  if (cell_of.size() != grid.n_hexes())
    throw Error("dist: refine_levels: " + std::to_string(cell_of.size()) + " cells for a grid of " + std::to_string(grid.n_hexes()) +
                " hexes");
  // Each grid vertex's lattice index, from the hexes that use it (every hex lists its
  // corners along the grid's axes: corner k at its cell + kCornerCoords[k]).
  {
    if (grid.vertex_attributes().has(kIndexAttribute))
      throw Error(what + ": vertex attribute '" + std::string(kIndexAttribute) + "' is the distributed refinement's own");
    const auto nx = static_cast<std::uint32_t>(dims[0]), ny = static_cast<std::uint32_t>(dims[1]);
    std::span<double> index = grid.vertex_attributes().add<double>(kIndexAttribute, 3);
    for (std::uint32_t h = 0; h < grid.n_hexes(); ++h) {
      const std::uint32_t g = cell_of[h];
      const std::uint32_t c[3] = {g % nx, g / nx % ny, g / (nx * ny)};
      const HexCell& cell = grid.cell(HexId(h));
      for (std::size_t k = 0; k < 8; ++k)
        for (std::size_t a = 0; a < 3; ++a)
          index[3 * cell[k] + a] = static_cast<double>(c[a] + static_cast<std::uint32_t>(hex::kCornerCoords[k][a]));
    }
  }
  // The levels before the last, as one process runs them (the same meshes on every rank),
  // and the last level's plan.
  RefineOptions one = options;
  one.input_quality = false;  // (iteration 0's table: not reported here)
  one.progress = nullptr;
  LastLevelPlan last = plan_last_level(std::move(grid), one, what);
  // The blocks its temporaries left kept for reuse (core/memory.hpp) back to the system:
  // the weights and the owned hexes' copy below would fit few of them, and would add to
  // the peak beside them.
  release_retained_memory();
  rep.template_uses.assign(templates::default_library().size(), 0);
  for (std::size_t it = 1; it < last.iterations.size(); ++it) {
    const IterationReport& level = last.iterations[it];
    for (const Zone& z : level.plan.zones)
      if (!z.parts.empty())
        throw RefineError("refine: -o .pvtu (distributed) refines box zones only; level " + std::to_string(level.level) +
                          " keeps the concave zone " + z.urz.str() + " (--no-concave grows it to its bounding box)");
    for (std::size_t t = 0; t < level.plan.template_uses.size() && t < rep.template_uses.size(); ++t)
      rep.template_uses[t] += level.plan.template_uses[t];
  }
  if (!last.plan.blocks.empty()) throw RefineError("refine: -o .pvtu (distributed) refines box zones only (block templates)");
  rep.closure = last.iterations.back().closure;
  std::vector<IterationReport>().swap(last.iterations);  // (their summaries are taken; the rest is not needed)
  const HexMesh& before = last.mesh.mesh;  // the mesh the last level refines
  const std::span<const double> index = before.vertex_attributes().get<double>(kIndexAttribute);
  const std::span<const std::int32_t> source = before.hex_attributes().get<std::int32_t>(keys::source_cell.name);
  const std::span<const std::int32_t> level = before.hex_attributes().get<std::int32_t>(keys::level.name);
  const std::span<const std::int32_t> tmpl = before.hex_attributes().get<std::int32_t>(keys::template_index.name);
  const auto& mask = last.plan.mask;
  // The cells' weights for p4est: their output hexes.
  PlacedCells placed;
  const std::size_t n_cells = cell_of.size();
  {
    std::vector<std::uint32_t> weight(n_cells, 0);
    for (std::uint32_t h = 0; h < before.n_hexes(); ++h)
      weight[cell_of[static_cast<std::size_t>(source[h])]] += static_cast<std::uint32_t>(mask[h] ? placed(mask[h], h).hexes.size() : 1);
    rep.seconds_plan = since(t0);
    rep.peak_rss_plan = peak_rss();
    auto t = std::chrono::steady_clock::now();
    rep.partition = partition_cells(comm, dims, weight);
    rep.seconds_partition = since(t);
    rep.peak_rss_partition = peak_rss();
  }
  const auto t = std::chrono::steady_clock::now();
  // Its key first on the lattice of 2^B points per cell, B = the previous mesh's finest
  // denominator + 3 (a level adds at most 3 binary digits: the mean of 8 corners), then
  // on the finest lattice any rank's nodes need (MPI_Allreduce), which every rank agrees.
  int before_bits = 1;
  for (const double x : index) before_bits = std::max(before_bits, fraction_bits(x));
  const int bound_bits = before_bits + 3;
  if (bound_bits > 60 || lattice_keys(dims, std::uint64_t{1} << bound_bits) == UINT64_MAX)
    throw key_overflow(dims, options.levels, bound_bits);
  const std::uint64_t bound = std::uint64_t{1} << bound_bits;
  // What the owned cells' hexes need, out of the replicated mesh and plan, which are then
  // freed: the peak is the larger of the replicated levels and the piece, not their sum.
  OwnedHexes own = take_owned(before, cell_of, source, level, tmpl, mask, index, rep.partition.owned);
  last = LastLevelPlan{};
  // Their huge-page blocks are kept for reuse (core/memory.hpp), but the piece's arrays,
  // of other sizes, would not fit most of them: back to the system, or they add to the peak.
  release_retained_memory();
  // The piece: the owned cells' hexes' templates in cell order, a node made once (by the
  // first hex that uses it: its corner, edge or face, as instantiate welds them), placed
  // by the same arithmetic on the same corners (half_lattice.hpp), its index-space
  // position by the same on the corners' index positions (exact). Two passes, as
  // make_piece: the nodes numbered in first-use order and the arrays sized exactly (no
  // growth by doubling), then filled; a node is new when its id is the next point's.
  Piece piece;
  std::vector<std::uint32_t> node_of_vertex(own.points.size(), kInvalidIndex), node_of_edge(own.n_edges, kInvalidIndex),
      node_of_face(own.n_faces, kInvalidIndex), ids;
  // fn(i, s, pc) for each owned hex i (cell order), s its index among the split ones.
  auto for_owned_hexes = [&](auto&& fn) {
    std::size_t s = 0;
    for (std::size_t i = 0; i < own.cell.size(); ++i) {
      fn(i, s, placed(own.mask[i], static_cast<std::uint32_t>(i)));
      s += own.mask[i] != 0;
    }
  };
  auto slot_of = [&](std::size_t i, std::size_t s, refine::NodeRef r) -> std::uint32_t* {
    const auto local = static_cast<std::size_t>(r.local);
    switch (r.on) {
      case refine::On::Corner: return &node_of_vertex[own.corners[i][local]];
      case refine::On::Edge: return &node_of_edge[own.edges[s][local]];
      case refine::On::Face: return &node_of_face[own.faces[s][local]];
      case refine::On::Centre: break;
    }
    return nullptr;  // a hex's centre: its own node
  };
  std::uint32_t n_points = 0;
  std::size_t n_hexes = 0;
  for_owned_hexes([&](std::size_t i, std::size_t s, const PlacedCell& pc) {
    for (const refine::NodeRef r : pc.on) {
      std::uint32_t* slot = slot_of(i, s, r);
      if (!slot) {
        ++n_points;
      } else if (*slot == kInvalidIndex) {
        *slot = n_points++;
      }
    }
    n_hexes += pc.hexes.size();
  });
  piece.reserve(n_points, n_hexes);
  const std::int32_t last_level = options.levels;
  const auto B = static_cast<double>(bound);
  int bits = 1;
  for_owned_hexes([&](std::size_t i, std::size_t s, const PlacedCell& pc) {
    ids.resize(pc.on.size());
    HexPoints hp{}, ip{};
    bool have_points = false;
    for (std::size_t k = 0; k < pc.on.size(); ++k) {
      const refine::NodeRef r = pc.on[k];
      const std::uint32_t* slot = slot_of(i, s, r);
      const std::uint32_t id = slot ? *slot : static_cast<std::uint32_t>(piece.points.size());
      ids[k] = id;
      if (id != piece.points.size()) continue;
      if (!have_points) {
        for (std::size_t c = 0; c < 8; ++c) {
          hp[c] = own.points[own.corners[i][c]];
          ip[c] = own.index[own.corners[i][c]];
        }
        have_points = true;
      }
      piece.points.push_back(refine::node_position(hp, r));
      const Vec3 x = refine::node_position(ip, r);
      for (int a = 0; a < 3; ++a) bits = std::max(bits, fraction_bits(x[a]));
      piece.keys.push_back(lattice_key(dims, bound, static_cast<std::int64_t>(x[0] * B), static_cast<std::int64_t>(x[1] * B),
                                       static_cast<std::int64_t>(x[2] * B)));
    }
    const bool split = own.mask[i] != 0;
    for (const HexCell& tc : pc.hexes) {
      HexCell out{};
      for (std::size_t k = 0; k < 8; ++k) out[k] = ids[tc[k]];
      piece.cells.push_back(out);
      piece.level.push_back(split ? last_level : own.level[i]);
      piece.template_id.push_back(split ? pc.template_id : own.tmpl[i]);
      piece.source_cell.push_back(static_cast<std::int32_t>(own.cell[i]));
    }
  });
  own = OwnedHexes{};
  std::vector<std::uint32_t>().swap(node_of_vertex);
  std::vector<std::uint32_t>().swap(node_of_edge);
  std::vector<std::uint32_t>().swap(node_of_face);
  int all_bits = bits;
  MPI_Allreduce(&bits, &all_bits, 1, MPI_INT, MPI_MAX, comm);
  rep.bytes_sent += sizeof bits;
  if (all_bits > bound_bits) throw Error("dist: a node of the last level is finer than 2^" + std::to_string(bound_bits));  // (cannot be)
  const std::uint64_t scale = std::uint64_t{1} << all_bits;
  if (lattice_keys(dims, scale) > kFloat64Keys) throw key_overflow(dims, options.levels, all_bits);
  if (scale != bound) {  // the keys from the bound's lattice to the finest one needed (exact: a shift)
    const std::uint64_t bx = bound * static_cast<std::uint64_t>(dims[0]) + 1, bxy = bx * (bound * static_cast<std::uint64_t>(dims[1]) + 1);
    const int shift = bound_bits - all_bits;
    for (std::uint64_t& key : piece.keys) {
      const std::uint64_t z = key / bxy, y = key % bxy / bx, x = key % bx;
      key = lattice_key(dims, scale, static_cast<std::int64_t>(x >> shift), static_cast<std::int64_t>(y >> shift),
                        static_cast<std::int64_t>(z >> shift));
    }
  }
  return finish_piece(comm, std::move(rep), std::move(piece), dims, scale, options, out_pvtu, piece_options, t0, t);
}

}  // namespace hexdual::dist::impl
