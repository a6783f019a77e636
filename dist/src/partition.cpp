// partition_cells and brick_tree_cells (partition.hpp) over p4est's p8est.
#include "hexdual/dist/partition.hpp"

#include <p8est.h>
#include <p8est_extended.h>
#include <p8est_ghost.h>

#include <algorithm>
#include <memory>
#include <mutex>

#include "hexdual/core/error.hpp"

namespace hexdual::dist {

namespace {

/// p4est and libsc log to stdout by default: silenced once per process (errors come back
/// as our exceptions; a p4est abort still prints its own reason).
void quiet_p4est() {
  static std::once_flag once;
  std::call_once(once, [] {
    sc_set_log_defaults(nullptr, nullptr, SC_LP_SILENT);
    p4est_init(nullptr, SC_LP_SILENT);
  });
}

struct ConnectivityDeleter {
  void operator()(p8est_connectivity_t* c) const { p8est_connectivity_destroy(c); }
};
struct ForestDeleter {
  void operator()(p8est_t* p) const { p8est_destroy(p); }
};
struct GhostDeleter {
  void operator()(p8est_ghost_t* g) const { p8est_ghost_destroy(g); }
};
using Connectivity = std::unique_ptr<p8est_connectivity_t, ConnectivityDeleter>;

Connectivity brick(const GridDims& dims) {
  for (int a = 0; a < 3; ++a)
    if (dims[static_cast<std::size_t>(a)] < 1) throw Error("dist: a grid of " + std::to_string(dims[0]) + "x" +
                                                           std::to_string(dims[1]) + "x" + std::to_string(dims[2]) + " cells has none");
  quiet_p4est();
  return Connectivity(p8est_connectivity_new_brick(dims[0], dims[1], dims[2], 0, 0, 0));
}

std::vector<refine::Cell> tree_cells(const p8est_connectivity_t& conn, const GridDims& dims) {
  std::vector<refine::Cell> out(static_cast<std::size_t>(conn.num_trees));
  for (p4est_topidx_t t = 0; t < conn.num_trees; ++t) {
    const p4est_topidx_t v = conn.tree_to_vertex[P8EST_CHILDREN * t];
    refine::Cell c{};
    for (std::size_t a = 0; a < 3; ++a) {
      const double x = conn.vertices[3 * v + static_cast<p4est_topidx_t>(a)];
      c[a] = static_cast<std::int32_t>(x);
      if (double(c[a]) != x || c[a] < 0 || c[a] >= dims[a])
        throw Error("dist: brick tree " + std::to_string(t) + " does not start at a cell corner of the grid");
    }
    out[static_cast<std::size_t>(t)] = c;
  }
  return out;
}

struct WeightData {
  std::vector<int> of_tree;
};

int tree_weight(p8est_t* forest, p4est_topidx_t which_tree, p8est_quadrant_t*) {
  return static_cast<const WeightData*>(forest->user_pointer)->of_tree[static_cast<std::size_t>(which_tree)];
}

}  // namespace

std::vector<refine::Cell> brick_tree_cells(const GridDims& dims) {
  const Connectivity conn = brick(dims);
  return tree_cells(*conn, dims);
}

CellPartition partition_cells(MPI_Comm comm, const GridDims& dims, std::span<const std::uint32_t> weight) {
  const std::uint64_t n = std::uint64_t(dims[0]) * std::uint64_t(dims[1]) * std::uint64_t(dims[2]);
  if (weight.size() != n)
    throw Error("dist: " + std::to_string(weight.size()) + " cell weights for " + std::to_string(n) + " cells");
  for (std::size_t i = 0; i < weight.size(); ++i)
    if (weight[i] < 1 || weight[i] > 0x7FFFFFFFu)
      throw Error("dist: cell " + std::to_string(i) + " has weight " + std::to_string(weight[i]) + " (expected 1 .. 2^31 - 1)");
  const Connectivity conn = brick(dims);
  const std::vector<refine::Cell> cells = tree_cells(*conn, dims);
  WeightData wd;
  wd.of_tree.resize(cells.size());
  std::vector<std::uint32_t> hex_of_tree(cells.size());
  for (std::size_t t = 0; t < cells.size(); ++t) {
    hex_of_tree[t] = grid_hex(dims, cells[t][0], cells[t][1], cells[t][2]);
    wd.of_tree[t] = static_cast<int>(weight[hex_of_tree[t]]);
  }
  // One level-0 octant per tree: each input cell is one octant, owned by one rank.
  std::unique_ptr<p8est_t, ForestDeleter> forest(p8est_new_ext(comm, conn.get(), 0, 0, 1, 0, nullptr, &wd));
  CellPartition out;
  out.shipped = static_cast<std::int64_t>(p8est_partition_ext(forest.get(), 0, tree_weight));
  for (p4est_topidx_t t = forest->first_local_tree; t >= 0 && t <= forest->last_local_tree; ++t) {
    const auto* tree = static_cast<const p8est_tree_t*>(sc_array_index(forest->trees, static_cast<std::size_t>(t)));
    if (tree->quadrants.elem_count == 0) continue;
    out.owned.push_back(hex_of_tree[static_cast<std::size_t>(t)]);
    out.owned_weight += static_cast<std::uint64_t>(wd.of_tree[static_cast<std::size_t>(t)]);
  }
  std::sort(out.owned.begin(), out.owned.end());
  // One rank has no ghosts; p8est_ghost_new would still visit every tree (7 s for the
  // 2M trees of 128^3 here: tools/bench/dist_scaling.py).
  if (forest->mpisize == 1) return out;
  std::unique_ptr<p8est_ghost_t, GhostDeleter> ghost(p8est_ghost_new(forest.get(), P8EST_CONNECT_FULL));
  std::vector<std::pair<std::uint32_t, int>> g;
  for (int r = 0; r < ghost->mpisize; ++r)
    for (p4est_locidx_t i = ghost->proc_offsets[r]; i < ghost->proc_offsets[r + 1]; ++i) {
      const auto* q = static_cast<const p8est_quadrant_t*>(sc_array_index(&ghost->ghosts, static_cast<std::size_t>(i)));
      g.emplace_back(hex_of_tree[static_cast<std::size_t>(q->p.piggy3.which_tree)], r);
    }
  std::sort(g.begin(), g.end());
  for (const auto& [h, r] : g) {
    out.ghosts.push_back(h);
    out.ghost_owner.push_back(r);
  }
  return out;
}

}  // namespace hexdual::dist
