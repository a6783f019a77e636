// HexMesh: the hex-only half-face topology kernel, its points and its attributes.
//
// Storage (flat arrays, no per-entity allocation):
//   hex -> 8 vertex ids (VTK order)                     32 B / hex
//   half-face -> opposite half-face or kInvalidIndex    24 B / hex
//   hex-local edge -> edge id                           48 B / hex
//   vertex -> hexes, CSR (offsets + ascending hex ids) ~36 B / hex
//   faces and edges: rank/select bit vectors            ~3 B / hex
// A face is identified with its primary half-face (the lower id of its two, or its
// only one on the boundary); an edge with its primary hex-local slot 12*hex+edge (the
// lowest over the hexes sharing it). Ids are ranks of primary slots, so face and edge
// ids grow with the lowest hex using them.
//
// Half-faces are implicit: id = 6*hex + local face (hex_tables.hpp). The ordered
// cycle of faces and hexes around an edge is walked by edge_fan() across half-face
// adjacency, as OpenMesh circulates a vertex with its halfedges.
//
// Editing (replace_hexes, remove_unused_vertices) rebuilds the derived topology in
// linear time; hex and vertex attributes, side sets and node sets are carried, face and
// edge attributes are dropped since those entities are renumbered.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hexdual/core/attributes.hpp"
#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/detail/rank_select.hpp"
#include "hexdual/core/geometry.hpp"
#include "hexdual/core/handles.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "hexdual/core/side_sets.hpp"

namespace hexdual {

/// One hex as 8 vertex indices in VTK order.
using HexCell = std::array<std::uint32_t, 8>;

/// The corner (0-7) at which cell c holds vertex v, or -1.
[[nodiscard]] constexpr int corner_of(const HexCell& c, std::uint32_t v) {
  for (int i = 0; i < 8; ++i)
    if (c[static_cast<std::size_t>(i)] == v) return i;
  return -1;
}

/// One hex-local edge: hex and local edge 0..11.
struct HexEdge {
  HexId hex;
  int local_edge = -1;
  friend bool operator==(HexEdge, HexEdge) = default;
};

/// One step of the walk around an edge: the hex, the edge's local id in it, and the
/// half-face of that hex through which the walk leaves it (towards the next hex).
struct FanStep {
  HexId hex;
  int local_edge = -1;
  HalfFaceId exit;
};

class HexMesh {
 public:
  HexMesh() = default;

  /// Builds the topology from points and cells in O(n).
  /// Preconditions checked, each failure a TopologyError naming the hex:
  ///   every vertex id < points.size(); the 8 ids of a hex distinct; no face used by
  ///   more than two hexes; two hexes sharing a face see it with opposite orientation.
  /// Inverted hexes are accepted (quality reports them).
  HexMesh(std::vector<Vec3> points, std::vector<HexCell> cells);
  /// The same from huge-page arrays, which become the mesh's own without a copy (the
  /// std::vector form copies into such arrays: a big mesh's points and cells on fresh
  /// 4 KiB pages cost more to touch than to build, huge_alloc.hpp).
  HexMesh(detail::BigVector<Vec3> points, detail::BigVector<HexCell> cells);

  // ---- counts ----
  [[nodiscard]] std::size_t n_vertices() const { return points_.size(); }
  [[nodiscard]] std::size_t n_hexes() const { return cells_.size(); }
  [[nodiscard]] std::size_t n_half_faces() const { return 6 * cells_.size(); }
  [[nodiscard]] std::size_t n_faces() const { return face_primary_.count(); }
  [[nodiscard]] std::size_t n_edges() const { return edge_primary_.count(); }
  [[nodiscard]] std::size_t n_boundary_faces() const { return n_boundary_faces_; }

  // ---- ranges of ids: for (HexId h : mesh.hexes()) ... (handles.hpp: no storage) ----
  [[nodiscard]] IdRange<HexId> hexes() const { return IdRange<HexId>(cells_.size()); }
  [[nodiscard]] IdRange<VertexId> vertices() const { return IdRange<VertexId>(points_.size()); }
  [[nodiscard]] IdRange<FaceId> faces() const { return IdRange<FaceId>(n_faces()); }
  [[nodiscard]] IdRange<EdgeId> edges() const { return IdRange<EdgeId>(n_edges()); }

  // ---- hexes and vertices ----
  [[nodiscard]] const HexCell& cell(HexId h) const { return cells_[h.idx()]; }
  [[nodiscard]] std::span<const HexCell> cells() const { return cells_; }
  [[nodiscard]] VertexId vertex(HexId h, int corner) const { return VertexId(cells_[h.idx()][corner]); }
  [[nodiscard]] const Vec3& point(VertexId v) const { return points_[v.idx()]; }
  [[nodiscard]] std::span<const Vec3> points() const { return points_; }
  /// Positions may be edited freely (smoothing); topology is not affected.
  [[nodiscard]] std::span<Vec3> points_mutable() { return points_; }
  [[nodiscard]] HexPoints hex_points(HexId h) const;
  /// Hexes incident to v, ascending.
  [[nodiscard]] std::span<const std::uint32_t> vertex_hexes(VertexId v) const {
    return {vertex_hex_.data() + vertex_hex_offsets_[v.idx()], vertex_hex_.data() + vertex_hex_offsets_[v.idx() + 1]};
  }

  // ---- half-faces and faces ----
  /// The half-face on the other side, or an invalid id on the boundary.
  [[nodiscard]] HalfFaceId opposite(HalfFaceId hf) const { return HalfFaceId(opposite_[hf.idx()]); }
  [[nodiscard]] bool is_boundary(HalfFaceId hf) const { return opposite_[hf.idx()] == kInvalidIndex; }
  /// The hex across local face f of h, or invalid.
  [[nodiscard]] HexId neighbour(HexId h, int f) const {
    const auto o = opposite_[6 * h.idx() + static_cast<std::uint32_t>(f)];
    return o == kInvalidIndex ? HexId() : HexId(o / 6u);
  }
  [[nodiscard]] FaceId face(HalfFaceId hf) const {
    // Inline: refinement looks up a face per template node on a face (millions).
    const std::uint32_t o = opposite_[hf.idx()];
    const std::uint32_t primary = (o == kInvalidIndex || o > hf.idx()) ? hf.idx() : o;
    return FaceId(face_primary_.rank(primary));
  }
  [[nodiscard]] FaceId face(HexId h, int f) const { return face(half_face(h, f)); }
  /// The primary half-face of a face (for a boundary face, its only one).
  [[nodiscard]] HalfFaceId face_half_face(FaceId f) const {
    return HalfFaceId(static_cast<std::uint32_t>(face_primary_.select(f.idx())));
  }
  [[nodiscard]] bool is_boundary(FaceId f) const { return is_boundary(face_half_face(f)); }
  /// The 4 vertices of a half-face, counter-clockwise seen from outside its hex.
  [[nodiscard]] std::array<VertexId, 4> face_vertices(HalfFaceId hf) const;

  // ---- edges ----
  [[nodiscard]] EdgeId edge(HexId h, int local_edge) const { return EdgeId(hex_edge_[12 * h.idx() + static_cast<std::uint32_t>(local_edge)]); }
  /// The lowest hex-local slot of the edge.
  [[nodiscard]] HexEdge edge_anchor(EdgeId e) const {
    const auto s = edge_primary_.select(e.idx());
    return {HexId(static_cast<std::uint32_t>(s / 12)), static_cast<int>(s % 12)};
  }
  [[nodiscard]] std::array<VertexId, 2> edge_vertices(EdgeId e) const;
  /// The hexes around an edge in radial order, reached across shared faces from the
  /// anchor. For a boundary edge the walk starts at one boundary face and the last
  /// step's exit is the other; for an interior edge it is a cycle. An edge whose hexes
  /// form several fans (non-manifold) yields only the anchor's fan: compare
  /// fan size with edge_valence().
  [[nodiscard]] std::vector<FanStep> edge_fan(EdgeId e) const;
  /// Number of hexes that contain the edge (all fans).
  [[nodiscard]] std::size_t edge_valence(EdgeId e) const;
  /// True if some face at the edge is a boundary face.
  [[nodiscard]] bool is_boundary(EdgeId e) const;

  // ---- attributes ----
  [[nodiscard]] AttributeSet& vertex_attributes() { return vertex_attrs_; }
  [[nodiscard]] const AttributeSet& vertex_attributes() const { return vertex_attrs_; }
  [[nodiscard]] AttributeSet& hex_attributes() { return hex_attrs_; }
  [[nodiscard]] const AttributeSet& hex_attributes() const { return hex_attrs_; }
  [[nodiscard]] AttributeSet& face_attributes() { return face_attrs_; }
  [[nodiscard]] AttributeSet& edge_attributes() { return edge_attrs_; }

  // ---- side sets and node sets (side_sets.hpp: the invariants editing keeps) ----
  [[nodiscard]] std::vector<SideSet>& side_sets() { return side_sets_; }
  [[nodiscard]] const std::vector<SideSet>& side_sets() const { return side_sets_; }
  [[nodiscard]] std::vector<NodeSet>& node_sets() { return node_sets_; }
  [[nodiscard]] const std::vector<NodeSet>& node_sets() const { return node_sets_; }
  /// The names of the "exodus_block" ids (side_sets.hpp: BlockName), ascending by id,
  /// distinct ids; editing keeps them as they are.
  [[nodiscard]] std::vector<BlockName>& block_names() { return block_names_; }
  [[nodiscard]] const std::vector<BlockName>& block_names() const { return block_names_; }

  // ---- editing ----
  /// Appends a vertex; it is unused until a hex refers to it.
  VertexId add_vertex(Vec3 p);
  /// Removes the hexes `remove` and appends `add` (their hex attributes are zero),
  /// then rebuilds the topology. Side-set faces of kept hexes follow them; those of
  /// removed hexes are dropped (the added hexes are in no side set). Returns old hex id -> new hex id (invalid if removed);
  /// the added hexes follow the kept ones in their given order.
  /// Throws TopologyError (and leaves the mesh unchanged) if the result is not valid.
  std::vector<std::uint32_t> replace_hexes(std::span<const HexId> remove, std::span<const HexCell> add);
  /// Drops vertices no hex uses (and from the node sets); returns old vertex id -> new
  /// (invalid if dropped).
  std::vector<std::uint32_t> remove_unused_vertices();

  /// Bytes held by the topology, points and incidences (attributes excluded).
  [[nodiscard]] std::size_t memory_bytes() const;

 private:
  void finish_construction();  // build(), then the attribute sets sized
  void build();
  // The face and edge numbering after the CSR: a fast pass for valid meshes that gives
  // up (false) on anything unusual, and the general pass that then redoes it and
  // raises the precise TopologyError (hex_mesh.cpp).
  bool build_faces_and_edges_fast();
  void build_faces_and_edges_general();

  detail::BigVector<Vec3> points_;
  detail::BigVector<HexCell> cells_;
  detail::BigVector<std::uint32_t> opposite_;   // 6 per hex
  detail::BigBuffer<std::uint32_t> hex_edge_;   // 12 per hex
  detail::BigVector<std::uint32_t> vertex_hex_offsets_;
  detail::BigBuffer<std::uint32_t> vertex_hex_;
  detail::RankSelectBits face_primary_;   // over half-faces
  detail::RankSelectBits edge_primary_;   // over hex-local edge slots
  std::size_t n_boundary_faces_ = 0;
  AttributeSet vertex_attrs_, hex_attrs_, face_attrs_, edge_attrs_;
  std::vector<SideSet> side_sets_;
  std::vector<NodeSet> node_sets_;
  std::vector<BlockName> block_names_;
};

/// Throws Error ("WHAT: point N has a non-finite coordinate (x, y, z)") when a point of
/// `mesh` is NaN or infinite: for the operations that compute with coordinates (refine,
/// pillow, smooth, ...), whose checks would otherwise pass on NaN (every comparison with
/// NaN is false). The kernel itself accepts them: the thesis's node tables leave missing
/// positions as NaN (node_table.hpp).
void require_finite_points(const HexMesh& mesh, const std::string& what);

}  // namespace hexdual
