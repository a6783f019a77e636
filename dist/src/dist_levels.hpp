// Internal to dist/: what refine_to_pvtu's one-level path (refine_dist.cpp) and its path
// for --levels > 1 (dist_levels.cpp) share, and the latter.
#pragma once

#include <mpi.h>

#include <chrono>
#include <cstdint>
#include <span>
#include <string>

#include "hexdual/dist/piece.hpp"
#include "hexdual/dist/refine_dist.hpp"

namespace hexdual::dist::impl {

/// This process's peak resident set (getrusage), in bytes.
[[nodiscard]] std::uint64_t peak_rss();
/// Seconds since t0.
[[nodiscard]] double since(std::chrono::steady_clock::time_point t0);
/// Rank-consistent failure: every rank learns whether any failed, and the first failing
/// rank's message, then throws it (or returns when none failed). Collective.
void agree(MPI_Comm comm, int rank, int ranks, const std::string& failure, std::uint64_t& bytes);

/// The run from a rank's piece on (rep.partition set, the piece of its owned cells, keys on
/// the lattice of `key_scale` points per cell and axis, piece.hpp lattice_key): the
/// distributed check (check.hpp), the cell and point data with the scaled Jacobians, the
/// invalid hexes refused unless options.allow_invalid, the pieces and the index written,
/// all or nothing. `t`: when the piece's making started (seconds_instantiate). Collective.
[[nodiscard]] DistRefineReport finish_piece(MPI_Comm comm, DistRefineReport rep, Piece piece, const GridDims& dims,
                                            std::uint64_t key_scale, const refine::RefineOptions& options,
                                            const std::string& out_pvtu, const WriteOptions& piece_options,
                                            std::chrono::steady_clock::time_point t0, std::chrono::steady_clock::time_point t);

/// Before anything is built: RefineError when even the coarsest lattice `levels` levels
/// can make (2^levels points per cell and axis: the URZ cells of the last level) has
/// 2^53 keys or more on a grid of `dims` cells (global_node_id, Float64, would not be exact).
void refuse_key_overflow(const GridDims& dims, int levels);

/// --levels > 1 (refine_dist.hpp): `grid` is a structured grid of `dims` cells whose hex h
/// is the grid's cell cell_of[h] (a grid_hex id) and lists its corners along the grid's
/// axes (a box grid, or refine::start_refinement's mesh). Every rank runs the levels
/// before the last and plans the last as one process does (refine::plan_last_level: the
/// same meshes and masks on every rank, the same arithmetic on the same input), each
/// node's position in the grid's index space carried as a vertex attribute (exact: the
/// trilinear map at the half lattice of a parent is a mean of 2, 4 or 8 dyadic numbers).
/// p4est partitions the cells by the last level's output hexes; each rank instantiates
/// the last level's templates in its owned cells' hexes only, each node placed as
/// refine's instantiation places it (half_lattice.hpp, from its parent's corners) and
/// keyed by its index-space position times 2^D, D the finest denominator of any rank's
/// nodes (MPI_Allreduce). Refuses (RefineError, every rank alike, nothing written) a
/// level that keeps a concave zone and keys of 2^53 or more. Memory: what the owned
/// cells' hexes need is copied out and the replicated mesh and plan freed, their kept
/// huge-page blocks handed back (core/memory.hpp release_retained_memory), before the
/// piece is made, so a rank's peak is the larger of the replicated levels' and its
/// piece's, not their sum.
[[nodiscard]] DistRefineReport refine_levels(MPI_Comm comm, DistRefineReport rep, HexMesh grid, const GridDims& dims,
                                             std::span<const std::uint32_t> cell_of, const refine::RefineOptions& options,
                                             const std::string& out_pvtu, const WriteOptions& piece_options,
                                             const std::string& what, std::chrono::steady_clock::time_point t0);

}  // namespace hexdual::dist::impl
