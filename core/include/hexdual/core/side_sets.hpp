// Side sets and node sets: the named groups of faces and of vertices that meshers write
// beside the hexes (Exodus II side sets and node sets, Gmsh physical groups of quads,
// MEDIT references of quadrilaterals, VTK quads with a cell-data id), held by the mesh.
//
// A side set's faces are half-faces (6 * hex + local face, hex_tables.hpp), so a face is
// named from one hex: on the boundary its only side; inside, the side the file names
// (Exodus (element, side) pairs) or the one whose orientation matches the file's quad.
// Ids are the file's (Exodus set id, Gmsh physical tag, MEDIT reference, VTK cell-data
// value); names may be empty. What a format cannot carry is said by attribute_losses.
//
// Invariants the mesh keeps (HexMesh::replace_hexes, remove_unused_vertices): every
// half-face of a side set belongs to an existing hex, every vertex of a node set exists;
// within a set they are ascending and distinct. Editing renumbers them with the hexes and
// vertices they name and drops those of removed hexes and vertices (the set itself stays,
// possibly empty, so that its id and name survive).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hexdual/core/handles.hpp"

namespace hexdual {

struct SideSet {
  std::int32_t id = 0;
  std::string name;
  /// Ascending, distinct.
  std::vector<HalfFaceId> faces;
  friend bool operator==(const SideSet&, const SideSet&) = default;
};

struct NodeSet {
  std::int32_t id = 0;
  std::string name;
  /// Ascending, distinct.
  std::vector<VertexId> vertices;
  friend bool operator==(const NodeSet&, const NodeSet&) = default;
};

/// The name of an Exodus II element block: what the hexes whose int32 attribute
/// "exodus_block" (attribute_keys.hpp) is `id` are called. The mesh keeps these beside the
/// attribute (HexMesh::block_names) so that a file read and written again keeps its block
/// names; a name whose id no hex has is kept but not written. Only Exodus II carries them.
struct BlockName {
  std::int32_t id = 0;
  std::string name;
  friend bool operator==(const BlockName&, const BlockName&) = default;
};

/// Sorts and deduplicates each set's members (readers collect them in file order).
void normalise(std::vector<SideSet>& sets);
void normalise(std::vector<NodeSet>& sets);

}  // namespace hexdual
