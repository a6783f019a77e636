// Marking: which cells to refine. A region is a union of specs, each evaluated on the
// cells of the finest lattice (lattice.hpp), so that with repeated levels the same specs
// select the finest cells again:
//
//   box:I0-I1,J0-J1,K0-K1   the cells lying in input cells I0..I1 x J0..J1 x K0..K1
//                           (inclusive ranges of input-grid cell indices; at resolution r
//                           the lattice cells i with i >> r in I0..I1, and so on)
//   top:N                   the N cell layers of the finest lattice under the +z boundary
//                           (on a DEM grid: under the terrain); at resolution r the cells
//                           with k >= nz * 2^r - N
//   field:NAME              the cells whose hex attribute NAME (int32 or float64, one
//                           component) is not 0; refined hexes inherit their parent's value
//   field:NAME[C]           the same with component C (0-based) of a multi-component
//                           attribute (field:ijk[2]: the cells whose k is not 0); a
//                           multi-component attribute without [C] is refused, never read
//                           by its first component
//   ball:X,Y,Z,R            the cells whose centroid (the mean of their 8 corners) lies in
//                           the closed ball of centre (X,Y,Z) and radius R >= 0
//   aabb:X0,Y0,Z0,X1,Y1,Z1  the cells whose centroid lies in the closed box [X0,X1] x
//                           [Y0,Y1] x [Z0,Z1] (X0 <= X1, Y0 <= Y1, Z0 <= Z1)
//   cells:ID,ID,...         the input hexes of those 0-based ids, or cells:@FILE with one
//                           id per line ('#' comments allowed): the CLI's --cells parser
//                           (core/hex_ids.hpp), so both read the same lists
//
// On a grid every spec is evaluated on the finest lattice's cells: ball and aabb by
// those cells' centroids, cells: through their source_cell (the input hex they lie in),
// as box: is. On any other hex mesh (mark_cells) ball, aabb, cells and field select its
// hexes directly; box and top, which need a grid's indices, are refused there.
//
// Contract: parse_region refuses a malformed spec with an Error naming the spec and the
// fault; mark_region refuses a box outside the grid, a missing field, and a union that
// selects no cell of the finest lattice, each with an Error naming the spec.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hexdual/core/geometry.hpp"
#include "hexdual/core/hex_ids.hpp"
#include "hexdual/refine/lattice.hpp"

namespace hexdual::refine {

struct RegionSpec {
  enum class Kind { Box, Top, Field, Ball, Aabb, Cells };
  Kind kind = Kind::Box;
  Cell lo{}, hi{};      ///< Box: inclusive input-cell ranges
  int layers = 0;       ///< Top
  std::string field;    ///< Field
  int component = -1;   ///< Field: the component C of field:NAME[C], -1 when not given
  Vec3 centre{};        ///< Ball
  double radius = 0;    ///< Ball
  Vec3 min{}, max{};    ///< Aabb: the closed box's corners
  HexIdList cells;      ///< Cells: the ids (with their lines when read from a file)
  std::string text;     ///< the spec as given, for messages
};

/// Parses one SPEC. Throws Error("region 'SPEC': ...") when malformed: unknown kind,
/// wrong number of ranges, a range whose end is below its start, a negative index, a
/// non-number, a layer count < 1, an empty field name; for ball and aabb a wrong count of
/// numbers, a non-finite number, a negative radius, a box whose max is below its min; for
/// cells an id that is not a non-negative integer (naming FILE:LINE for cells:@FILE, whose
/// file is read here) or a file that cannot be read.
[[nodiscard]] RegionSpec parse_region(std::string_view spec);

/// The marked cells: one flag per hex of `lm.mesh`, set for cells of the finest lattice
/// selected by any of the specs. cells: ids are input hex ids (below the base grid's cell
/// count; Error naming FILE:LINE or the spec otherwise).
[[nodiscard]] std::vector<char> mark_region(const LatticeMesh& lm, std::span<const RegionSpec> specs);

/// The same on a lattice view that holds an input grid's cells but no hexes (`cells.cell`
/// the cells, resolution 0, the mesh empty: window_plan.hpp's grid_closure), each cell's
/// corners from `corners` (ball:, aabb: by their centroids, summed as for a mesh's hexes:
/// the same bits for the same points), cells: by grid_hex id. field: is refused (Error
/// naming the spec: such a grid has no attributes). One flag per entry of cells.cell.
[[nodiscard]] std::vector<char> mark_region(const LatticeMesh& cells, std::span<const RegionSpec> specs,
                                            const CellCorners& corners);

/// The marked hexes of any hex mesh: one flag per hex, set for the hexes ball, aabb,
/// cells (hex ids of `mesh`) or field select. Error naming the spec for box and top (they
/// need a structured grid: use refine_grid's marking), a cells id out of range (FILE:LINE
/// for a file), a missing field, and a union that selects no hex.
[[nodiscard]] std::vector<char> mark_cells(const HexMesh& mesh, std::span<const RegionSpec> specs);

}  // namespace hexdual::refine
