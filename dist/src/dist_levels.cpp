// refine_levels (dist_levels.hpp): --levels > 1 distributed by running the one-process
// levels on every rank and keeping each rank's owned cells' hexes, named by exact keys.
#include "dist_levels.hpp"

#include <algorithm>
#include <cmath>

#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_tables.hpp"

namespace hexdual::dist::impl {

namespace {

/// The vertex attribute carrying each node's position in the grid's index space through
/// the levels (instantiate's trilinear interpolation of vertex attributes); removed from
/// the result before anything is written.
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
  return refine::RefineError("refine: -o .pvtu (distributed): the node keys of the " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) +
                     "x" + std::to_string(dims[2]) + " grid at --levels " + std::to_string(levels) + " (2^" + std::to_string(bits) +
                     " points per cell and axis) would pass 2^53, which global_node_id (Float64) holds exactly; refused");
}

}  // namespace

void refuse_key_overflow(const GridDims& dims, int levels) {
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
  // The levels, as one process runs them (the same result on every rank).
  RefineOptions one = options;
  one.input_quality = false;  // (iteration 0's table: not reported here)
  one.progress = nullptr;
  RefineResult result = refine_grid(std::move(grid), one, what);
  rep.template_uses.assign(templates::default_library().size(), 0);
  for (std::size_t it = 1; it < result.iterations.size(); ++it) {
    const IterationReport& level = result.iterations[it];
    for (const Zone& z : level.plan.zones)
      if (!z.parts.empty())
        throw RefineError("refine: -o .pvtu (distributed) refines box zones only; level " + std::to_string(level.level) +
                          " keeps the concave zone " + z.urz.str() + " (--no-concave grows it to its bounding box)");
    for (std::size_t t = 0; t < level.plan.template_uses.size() && t < rep.template_uses.size(); ++t)
      rep.template_uses[t] += level.plan.template_uses[t];
  }
  rep.closure = result.iterations.back().closure;
  HexMesh& mesh = result.mesh;
  const std::span<const double> index = mesh.vertex_attributes().get<double>(kIndexAttribute);
  // The keys' lattice: 2^D points per cell and axis, D the finest denominator present
  // (at least the half lattice's), the same on every rank (the same result).
  int bits = 1;
  for (const double x : index) bits = std::max(bits, fraction_bits(x));
  const std::uint64_t scale = bits <= 60 ? std::uint64_t{1} << bits : 0;
  if (scale == 0 || lattice_keys(dims, scale) > kFloat64Keys) throw key_overflow(dims, options.levels, bits);
  // Each hex's grid cell, and the cells' weights for p4est: their output hexes.
  const std::span<const std::int32_t> source = mesh.hex_attributes().get<std::int32_t>(keys::source_cell.name);
  const std::size_t n_cells = cell_of.size();
  std::vector<std::uint32_t> first(n_cells + 1, 0);
  for (const std::int32_t s : source) ++first[cell_of[static_cast<std::size_t>(s)] + 1];
  {
    std::vector<std::uint32_t> weight(n_cells);
    for (std::size_t g = 0; g < n_cells; ++g) weight[g] = first[g + 1];
    rep.seconds_plan = since(t0);
    rep.peak_rss_plan = peak_rss();
    auto t = std::chrono::steady_clock::now();
    rep.partition = partition_cells(comm, dims, weight);
    rep.seconds_partition = since(t);
    rep.peak_rss_partition = peak_rss();
  }
  const auto t = std::chrono::steady_clock::now();
  for (std::size_t g = 0; g < n_cells; ++g) first[g + 1] += first[g];
  std::vector<std::uint32_t> by_cell(mesh.n_hexes());  // hex ids, grouped by cell, ascending in each
  {
    std::vector<std::uint32_t> at(first.begin(), first.end() - 1);
    for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h) by_cell[at[cell_of[static_cast<std::size_t>(source[h])]]++] = h;
  }
  // The piece: the owned cells' hexes in cell order, their points in order of first use.
  Piece piece;
  const std::span<const std::int32_t> level = mesh.hex_attributes().get<std::int32_t>(keys::level.name);
  const std::span<const std::int32_t> tmpl = mesh.hex_attributes().get<std::int32_t>(keys::template_index.name);
  std::vector<std::uint32_t> point_of(mesh.n_vertices(), kInvalidIndex);
  const auto S = static_cast<double>(scale);
  for (const std::uint32_t g : rep.partition.owned)
    for (std::uint32_t i = first[g]; i < first[g + 1]; ++i) {
      const std::uint32_t h = by_cell[i];
      HexCell out{};
      const HexCell& c = mesh.cell(HexId(h));
      for (std::size_t k = 0; k < 8; ++k) {
        std::uint32_t& p = point_of[c[k]];
        if (p == kInvalidIndex) {
          p = static_cast<std::uint32_t>(piece.points.size());
          piece.points.push_back(mesh.points()[c[k]]);
          const double* q = index.data() + 3 * std::size_t{c[k]};
          piece.keys.push_back(lattice_key(dims, scale, static_cast<std::int64_t>(q[0] * S), static_cast<std::int64_t>(q[1] * S),
                                           static_cast<std::int64_t>(q[2] * S)));
        }
        out[k] = p;
      }
      piece.cells.push_back(out);
      piece.level.push_back(level[h]);
      piece.template_id.push_back(tmpl[h]);
      piece.source_cell.push_back(static_cast<std::int32_t>(g));
    }
  result = RefineResult{};  // (the whole result freed before the piece's data is made)
  return finish_piece(comm, std::move(rep), std::move(piece), dims, scale, options, out_pvtu, piece_options, t0, t);
}

}  // namespace hexdual::dist::impl
