// Surface views with OpenMesh: a sheet as a polygonal surface (vertex = an edge of the
// sheet at its midpoint, face = a (hex, axis) slot as the quad over its 4 parallel
// edges), the boundary quad surface of a hex mesh, and their export (OBJ, PLY, OFF, OM
// through OpenMesh I/O; VTK legacy polydata with ids as cell data).
//
// A halfedge structure holds only oriented 2-manifolds, so the faces are checked before
// any add_face:
//  * orientation: a sheet's quads are oriented consistently when the sheet is orientable;
//    a non-orientable sheet is held as its orientable double cover (every quad twice,
//    once per orientation, glued where orientations agree) and flagged double_cover;
//  * vertex manifoldness: the faces around each vertex must form one fan (connected
//    through shared edges); a vertex with several fans (a non-manifold sheet or boundary)
//    is split into one vertex per fan, and flagged (manifold = false, split_vertices).
// After these checks every add_face succeeds (failed_faces stays 0).
#pragma once

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <cstdint>
#include <span>
#include <string>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/dual/dual.hpp"

namespace hexdual {

/// OpenMesh traits with double-precision points (OpenMesh's default is float).
struct SurfaceTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using SurfaceMesh = OpenMesh::PolyMesh_ArrayKernelT<SurfaceTraits>;

/// Names of the OpenMesh properties the views carry (so they can be found by name).
inline constexpr const char* kPropEdge = "hexdual:edge";      ///< sheet vertex -> mesh EdgeId
inline constexpr const char* kPropVertex = "hexdual:vertex";  ///< boundary vertex -> mesh VertexId
inline constexpr const char* kPropHex = "hexdual:hex";        ///< face -> mesh HexId
inline constexpr const char* kPropAxis = "hexdual:axis";      ///< sheet face -> local axis of the slot
inline constexpr const char* kPropCopy = "hexdual:copy";      ///< sheet face -> 0/1 (copy in a double cover)
inline constexpr const char* kPropFace = "hexdual:face";      ///< boundary face -> mesh FaceId

/// One sheet as an OpenMesh surface.
struct SheetSurface {
  SheetId sheet;
  SurfaceMesh mesh;
  bool orientable = true;     ///< the sheet's quads can be oriented consistently
  bool double_cover = false;  ///< mesh holds the orientable double cover (non-orientable sheet)
  bool manifold = true;       ///< no vertex had to be split
  std::size_t split_vertices = 0;  ///< extra vertices made by splitting non-manifold ones
  std::size_t failed_faces = 0;    ///< add_face refusals (0 unless a check is missing)
  OpenMesh::VPropHandleT<std::int32_t> edge;  ///< kPropEdge
  OpenMesh::FPropHandleT<std::int32_t> hex;   ///< kPropHex
  OpenMesh::FPropHandleT<std::int32_t> axis;  ///< kPropAxis
  OpenMesh::FPropHandleT<std::int32_t> copy;  ///< kPropCopy
};

/// The boundary quad surface of a hex mesh (faces oriented outwards).
struct BoundarySurface {
  SurfaceMesh mesh;
  bool manifold = true;
  std::size_t split_vertices = 0;
  std::size_t failed_faces = 0;
  OpenMesh::VPropHandleT<std::int32_t> vertex;  ///< kPropVertex
  OpenMesh::FPropHandleT<std::int32_t> face;    ///< kPropFace
  OpenMesh::FPropHandleT<std::int32_t> hex;     ///< kPropHex
};

/// The surface of sheet s: one vertex per sheet edge (at the edge's midpoint) and one
/// quad per (hex, axis) slot carrying s, oriented consistently when orientable (the
/// normal of a quad is then the direction of its 4 edges), else the double cover.
/// Pre: d = compute_dual(mesh). O(size of the sheet * log).
[[nodiscard]] SheetSurface sheet_surface(const HexMesh& mesh, const DualStructure& d, SheetId s);

/// The boundary faces of the mesh, each as seen from its hex (outward normal).
[[nodiscard]] BoundarySurface boundary_surface(const HexMesh& mesh);

/// Euler characteristic V - E + F of an OpenMesh surface.
[[nodiscard]] std::int64_t euler_characteristic(const SurfaceMesh& m);
/// Number of boundary loops of an OpenMesh surface.
[[nodiscard]] std::size_t boundary_loops(const SurfaceMesh& m);

/// Writes a surface. The format comes from the extension: .obj .ply .off .om through
/// OpenMesh I/O, .vtk as VTK legacy ASCII polydata with the surface's ids as cell data
/// (sheet: sheet_id, hex_id, axis, copy; boundary: face_id, hex_id) and its source ids as
/// point data. Throws Error naming the file on failure.
void write_surface(const SheetSurface& s, const std::string& path);
void write_surface(const BoundarySurface& b, const std::string& path);

/// All the given sheets' quads in one VTK legacy polydata file: a point per sheet edge
/// (at its midpoint; an edge belongs to one sheet), a quad per (hex, axis) slot, cell data
/// sheet_id, hex_id and axis: one file to colour by sheet in ParaView.
void write_sheets_vtk(const HexMesh& mesh, const DualStructure& d, std::span<const SheetId> sheets,
                      const std::string& path);

}  // namespace hexdual
