// The input grid's cells shared out among the ranks by p4est: a forest of octrees whose
// trees are the cells (p8est_connectivity_new_brick, one level-0 octant per tree), cut
// along p4est's space-filling curve by a weight per cell (p8est_partition with a weight
// callback: the output hexes the cell's template makes), with the ghost layer of every
// rank (p8est_ghost_new, P8EST_CONNECT_FULL: the cells of other ranks sharing a face, an
// edge or a corner with an owned one). p4est owns the curve, the cut and the exchange of
// octants; nothing of it is written here again.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <span>
#include <vector>

#include "hexdual/core/grid.hpp"
#include "hexdual/refine/lattice.hpp"

namespace hexdual::dist {

/// Cell (i,j,k) of each tree of p8est_connectivity_new_brick(nx, ny, nz, 0, 0, 0), read
/// from the connectivity's vertices (a tree's corner 0 lies at (i, j, k)): the brick
/// numbers its trees along a space-filling curve, not in grid_hex order. Needs no MPI.
[[nodiscard]] std::vector<refine::Cell> brick_tree_cells(const GridDims& dims);

/// One rank's share of the cells.
struct CellPartition {
  std::vector<std::uint32_t> owned;        ///< grid_hex ids of the cells this rank owns, ascending
  std::vector<std::uint32_t> ghosts;       ///< grid_hex ids of its ghost cells, ascending
  std::vector<int> ghost_owner;            ///< per ghost: the rank owning it
  std::uint64_t owned_weight = 0;          ///< the sum of the owned cells' weights
  std::int64_t shipped = 0;                ///< octants p8est_partition moved between ranks (all ranks)
};

/// Collective over `comm`. `weight` is per cell in grid_hex order, the same on every rank,
/// each >= 1 and < 2^31 (Error otherwise, on every rank alike, before any communication).
/// Postconditions: the owned sets of the ranks are disjoint, their union is every cell,
/// each rank's is one stretch of the brick's curve, and the ranks' weights differ by at
/// most the largest cell weight from the total / ranks (p4est's partition); ghosts are the
/// cells outside the owned set sharing at least a corner with it.
[[nodiscard]] CellPartition partition_cells(MPI_Comm comm, const GridDims& dims, std::span<const std::uint32_t> weight);

}  // namespace hexdual::dist
