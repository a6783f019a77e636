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
//
// Contract: parse_region refuses a malformed spec with an Error naming the spec and the
// fault; mark_region refuses a box outside the grid, a missing field, and a union that
// selects no cell of the finest lattice, each with an Error naming the spec.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hexdual/refine/lattice.hpp"

namespace hexdual::refine {

struct RegionSpec {
  enum class Kind { Box, Top, Field };
  Kind kind = Kind::Box;
  Cell lo{}, hi{};      ///< Box: inclusive input-cell ranges
  int layers = 0;       ///< Top
  std::string field;    ///< Field
  int component = -1;   ///< Field: the component C of field:NAME[C], -1 when not given
  std::string text;     ///< the spec as given, for messages
};

/// Parses one SPEC. Throws Error("region 'SPEC': ...") when malformed: unknown kind,
/// wrong number of ranges, a range whose end is below its start, a negative index, a
/// non-number, a layer count < 1, an empty field name.
[[nodiscard]] RegionSpec parse_region(std::string_view spec);

/// The marked cells: one flag per hex of `lm.mesh`, set for cells of the finest lattice
/// selected by any of the specs.
[[nodiscard]] std::vector<char> mark_region(const LatticeMesh& lm, std::span<const RegionSpec> specs);

}  // namespace hexdual::refine
