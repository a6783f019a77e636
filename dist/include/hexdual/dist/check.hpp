// The distributed conformity check of a refinement's pieces (issue 25 item 4): each rank
// checks its own piece, and the faces on the partition boundary are matched with the
// neighbouring ranks' by the nodes' global ids (lattice keys, piece.hpp: the half lattice
// after one level, the lattice of 2^D points per cell after several).
//
// The piece's arrays (no kernel: a HexMesh's topology would cost ~100 B per hex more than
// the piece) are checked one input cell at a time: the faces of the cell's hexes, by their
// sorted keys, pair inside the cell (a face of three hexes is a problem); each face left
// alone must lie on a face of the cell (every node on the cell's plane there), and there
// on the domain boundary, or match a face of the owned cell across (the two cells' faces
// on their shared cell face, sorted and compared), or lie on the partition boundary: the
// cell across is a ghost, and the face goes to its owner, which sends back its own faces
// on the cell faces it shares with this rank; the two lists must hold the same faces. Each
// rank reports its own faces that find no partner, naming its rank and the other's. Work:
// a sort of each cell's faces (tens; a one-hex cell with its own corners needs none), the
// lone faces on a cell's upper cell faces kept until the cell across is visited (cells in
// ascending order: one layer of the grid at most), and a sort of the faces on the partition
// boundary; memory beyond the piece: a run per cell (12 B), that layer's faces and the
// partition boundary's.
//
// Plain MPI for the exchange (MPI_Alltoall of the counts, MPI_Alltoallv of the faces):
// p4est's ghost exchange (p8est_ghost_exchange_data) sends a fixed-size payload per ghost
// octant to the ranks that see it as a ghost, while here each rank sends a different
// number of faces per cell face, only across the faces its cells share with ghosts.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/dist/partition.hpp"
#include "hexdual/dist/piece.hpp"

namespace hexdual::dist {

struct PieceCheck {
  std::uint64_t interior_faces = 0;  ///< faces of two hexes of this rank's piece
  std::uint64_t shared_faces = 0;    ///< this rank's faces matched on another rank's piece
  std::uint64_t boundary_faces = 0;  ///< this rank's faces on the domain boundary
  std::vector<std::string> problems; ///< this rank's, at most kMaxProblems, each naming the rank(s)
  std::uint64_t problem_count = 0;   ///< this rank's problems (all, not only those listed)
  std::uint64_t all_problems = 0;    ///< every rank's (MPI_Allreduce)
  std::uint64_t bytes_sent = 0;      ///< bytes this rank passed to MPI
};
inline constexpr std::size_t kMaxProblems = 8;

/// Collective over `comm`. `cells` are this rank's piece of a grid of `dims` cells
/// (make_piece's cells, or any subset of them in a test) over points whose half-lattice
/// keys are `keys`, `source_cell` per hex its input cell (grid_hex id, owned by this rank);
/// `partition` is this rank's (owned cells, ghosts and their owners).
/// Preconditions (Error otherwise): the hexes of one cell are together, the cells in
/// ascending order (make_piece's order), each owned; every point id is below keys.size().
/// Postcondition: all_problems == 0 exactly when every face of every piece is a face of
/// two of its hexes, on the domain boundary, or matched by the same keys on the rank
/// owning the cell across. Problem texts, e.g. "rank 1: face (keys 12 13 25 26) of cell
/// 3,0,1 has no match on rank 0 (cell 2,0,1)". interior_faces counts the faces of two
/// hexes of this rank's piece (a HexMesh of the piece: n_faces() - n_boundary_faces()).
/// `scale`: the keys' lattice (piece.hpp lattice_key): 2, the half lattice of one level,
/// or the 2^D of several levels (a power of two >= 2, Error otherwise); a node's offset in
/// its cell is then 0..scale per axis and a cell face the plane at 0 or scale.
[[nodiscard]] PieceCheck check_pieces(MPI_Comm comm, const GridDims& dims, std::span<const HexCell> cells,
                                      std::span<const std::uint64_t> keys, std::span<const std::int32_t> source_cell,
                                      const CellPartition& partition, std::uint64_t scale = 2);
/// The same for a piece held as a mesh (its cells; keys.size() must be its point count).
[[nodiscard]] PieceCheck check_pieces(MPI_Comm comm, const GridDims& dims, const HexMesh& piece, std::span<const std::uint64_t> keys,
                                      std::span<const std::int32_t> source_cell, const CellPartition& partition,
                                      std::uint64_t scale = 2);

}  // namespace hexdual::dist
