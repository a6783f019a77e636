// Consistent orientation of hex cells: the repair of files that store some cells mirrored
// (inside out), which the kernel refuses (TopologyError InconsistentOrientation) because
// two neighbours then see their shared face with the same orientation.
//
// It works on raw cells (RawMesh, io.hpp), before the kernel sees them. Per connected
// component (cells joined through shared faces), a breadth-first walk from the
// component's lowest cell gives every cell a sign relative to it: a neighbour that sees
// the shared face's vertex cycle in the same direction gets the opposite sign. Cells of
// sign -1 are mirrored, so that every shared face is then seen oppositely by its two
// cells; then, if the component's signed volume (the sum of its hexes' volumes,
// geometry.hpp hex_volume, over the hexes whose coordinates are all finite) is negative,
// the whole component is mirrored, so that it points outward (positive volumes, faces
// counter-clockwise seen from outside as hex_tables.hpp numbers them). A component of
// volume exactly 0 (flat, or no finite coordinates) keeps the first cell's orientation.
//
// A mirror is the fixed vertex permutation hex::kMirrorX (corner i takes old corner
// kMirrorX[i]: 0<->1, 3<->2, 4<->5, 7<->6), which swaps local faces 0 and 1 (x- and x+)
// and keeps the others (kMirrorFace). Side sets naming a mirrored cell's faces are
// remapped with it, so that each half-face still names the same four vertices. Point and
// cell data are untouched (cells keep their ids).
//
// Refused (TopologyError, naming the cell by its index in the input, nothing changed):
//   a vertex id out of range (IdOutOfRange), a cell with a repeated vertex (RepeatedNode),
//   a face (a set of four vertices forming a face of each cell) used by three or more
//   cells (FaceOverShared, naming them), and a component that cannot be oriented
//   consistently: a non-orientable cell complex, e.g. a ring of hexes closed with a twist
//   (InconsistentOrientation, naming a cell where the walk meets a contradiction).
// Two cells holding the same four vertices in cycles that are neither equal nor reversed
// share no face (they are not made neighbours; the kernel decides about them).
//
// O(n) time and memory: a vertex-to-cells index, then each face matched among the cells
// of its lowest vertex.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/side_sets.hpp"

namespace hexdual {

namespace hex {
namespace detail {
constexpr std::array<std::int8_t, 6> make_mirror_face() {
  std::array<std::int8_t, 6> t{};
  for (int f = 0; f < kFaces; ++f) {
    int mask = 0;
    for (int i = 0; i < 4; ++i) mask |= 1 << kMirrorX[static_cast<std::size_t>(kFaceCorners[f][i])];
    for (int g = 0; g < kFaces; ++g) {
      int m = 0;
      for (int i = 0; i < 4; ++i) m |= 1 << kFaceCorners[g][i];
      if (m == mask) t[f] = static_cast<std::int8_t>(g);
    }
  }
  return t;
}
}  // namespace detail
/// kMirrorFace[f]: the local face of a cell mirrored by kMirrorX that holds the vertices
/// of local face f before the mirror (an involution: 0<->1, the others fixed).
inline constexpr auto kMirrorFace = detail::make_mirror_face();
}  // namespace hex

/// A cell's vertices mirrored by hex::kMirrorX (its volume changes sign).
[[nodiscard]] HexCell mirrored(const HexCell& c);

/// One connected component (through shared faces) of the oriented cells.
struct OrientedComponent {
  std::uint32_t first_cell = 0;  ///< its lowest cell id (the walk's start)
  std::size_t cells = 0;
  std::size_t flipped = 0;  ///< its cells whose vertex order was mirrored
  bool turned = false;      ///< mirrored as a whole because its volume was negative
  double volume = 0;        ///< its signed volume after orientation (>= 0 unless NaN)
};

struct OrientResult {
  std::size_t cells = 0;
  std::size_t flipped = 0;  ///< cells whose vertex order was mirrored, over all components
  std::vector<OrientedComponent> components;  ///< ascending first_cell
};

/// Orients `cells` in place (and the side sets over their half-faces, when given) as the
/// file's header says. Postconditions: every face shared by two cells is seen with
/// opposite vertex cycles from them; every component's volume is >= 0 (or NaN); a cell
/// is changed only by one mirror (hex::kMirrorX). Throws TopologyError as above, with
/// nothing changed.
OrientResult orient_cells(std::span<const Vec3> points, std::span<HexCell> cells,
                          std::vector<SideSet>* side_sets = nullptr);

/// orient_cells on a RawMesh's cells and side sets.
OrientResult orient(RawMesh& raw);

/// "flipped 500 of 875 cells (1 component)" for messages.
[[nodiscard]] std::string orient_summary(const OrientResult& r);

/// read_raw_mesh, orient, then build the mesh as read_mesh does; `result` receives what
/// orient did. Errors: read_mesh's, and orient's TopologyError prefixed with the file.
[[nodiscard]] HexMesh read_mesh_oriented(const std::string& path, MeshFormat format, OrientResult* result = nullptr);
/// The same from a RawMesh (`name` stands for its file in errors).
[[nodiscard]] HexMesh assemble_oriented(const std::string& name, RawMesh raw, OrientResult* result = nullptr);

}  // namespace hexdual
