// Reader for the thesis's template tables (tools/examples/thesis-*-template.txt): the node
// and hex tables of Appendices B and D as text.
//
// Format: '#' comment lines and blank lines anywhere; "nodes N" then N lines "id x y z"
// (ids 1..N, each once, any order; a coordinate may be "nan" where the thesis does not
// give it); "hexes M" then M lines "id n1 ... n8" (ids 1..M, node ids 1-based).
//
// Node order. The tables say "nodes 1-4 one face, 5-8 the opposite face". Checked on both
// tables (tests/core/test_node_table.cpp): only the reading "1-2-3-4 cyclic, 5 above 1,
// 6 above 2, ..." (VTK's) makes the hexes share faces (three-concave: 456 shared faces
// and 288 boundary faces; the 7 other cyclic matchings of 5-8 to 1-4 give 103 to 257
// shared); with it every pair of neighbours already sees its shared face oppositely, and
// all 177 hexes of the three-concave table with coordinates have positive volume. So the
// printed order is VTK order with the right-handed orientation. The reader does not
// rely on that: it orients the hexes as orient.hpp does (orient_cells: any hex whose
// orientation disagrees with its neighbours mirrored, 0<->1, 2<->3, 4<->5, 6<->7, then
// each component mirrored as a whole if the summed volume of its hexes with coordinates
// is negative), and reports what it did.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/io.hpp"

namespace hexdual {

struct NodeTable {
  HexMesh mesh;                     ///< vertex i = node id i+1, hex j = hex id j+1
  std::vector<HexId> complete;      ///< hexes whose 8 nodes all have coordinates
  std::size_t nodes_without_coordinates = 0;
  std::size_t flipped_hexes = 0;    ///< hexes mirrored to agree with their component's first hex
  bool flipped_globally = false;    ///< a component mirrored as a whole for a positive volume
};

/// Reads a node table. Throws ParseError "FILE:LINE: ..." for malformed lines, missing,
/// repeated or out-of-range ids, wrong counts; and for hexes whose orientations cannot
/// be made consistent (a non-orientable arrangement) or any kernel build error, with
/// the hex's line.
[[nodiscard]] NodeTable read_node_table(const std::string& path);

/// True for a path the CLI reads as a node table (".txt").
[[nodiscard]] bool is_node_table_path(const std::string& path);

/// A MESH argument as the CLI and the Python module read it (read_any_mesh).
struct AnyMesh {
  HexMesh mesh;
  /// Set when the file was a node table: what read_node_table found besides the mesh
  /// (complete hexes, nodes without coordinates, flips); its own `mesh` is left empty,
  /// the mesh is `mesh` above.
  std::optional<NodeTable> table;
};

/// Reads a mesh file or a thesis node table: a node table when `format` is Auto and
/// is_node_table_path(path) (".txt"), else read_mesh(path, format). Postcondition: `mesh`
/// is a valid HexMesh (a node table's may hold NaN positions where the table gives none).
/// Errors are those of the reader used: ParseError naming the file and line, TopologyError
/// prefixed with the file, FormatError for an extension that names no format.
[[nodiscard]] AnyMesh read_any_mesh(const std::string& path, MeshFormat format = MeshFormat::Auto);

}  // namespace hexdual
