// Sheets and chords of a hex mesh: the dual surfaces and dual curves, with their
// classification (open/closed, self-intersecting, self-touching, orientable, Euler
// characteristic, boundary loops, genus) and the mesh's edge valences.
//
// Definitions (all purely topological):
//  * A sheet is a class of mesh edges under "opposite in a quad face". It is the dual
//    surface crossing those edges. It passes through every hex containing one of its
//    edges; inside a hex h it is the quad spanned by h's 4 edges parallel to one local
//    axis a, and we say h carries the sheet on axis a.
//  * A face is crossed by a sheet when two opposite edges of the face are in the sheet
//    (each face is crossed by exactly two sheets, or twice by one).
//  * A chord is a class of faces under "opposite in a hex": the dual curve through a
//    column of hexes. Inside hex h it runs along local axis a, through h's two faces
//    normal to a. A chord lies in the two sheets of the other two axes.
//
// The sheet surface (used for euler, boundary loops, orientability, genus) is the
// abstract 2-complex with
//    V = the sheet's edges,
//    E = the (face, opposite-edge pair) slots of the sheet: a face crossed twice by the
//        sheet counts twice,
//    F = the (hex, axis) slots of the sheet: a hex carrying the sheet on k axes
//        (a self-intersection) counts k times,
// i.e. the surface before it is immersed in the mesh. euler = V - E + F. Its boundary is
// made of the E-slots lying on boundary faces; boundary_loops counts the components of
// that boundary. For an orientable sheet genus = (2 - euler - boundary_loops) / 2.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/handles.hpp"
#include "hexdual/core/hex_mesh.hpp"

namespace hexdual {

struct SheetTag {};
struct ChordTag {};
using SheetId = Handle<SheetTag>;
using ChordId = Handle<ChordTag>;

/// Classification of one sheet. Sizes are those of the per-sheet lists.
struct Sheet {
  std::uint32_t n_edges = 0;  ///< mesh edges in the class (vertices of the sheet surface)
  std::uint32_t n_faces = 0;  ///< distinct mesh faces crossed
  std::uint32_t n_hexes = 0;  ///< distinct hexes crossed
  std::uint32_t n_quads = 0;  ///< (hex, axis) slots: > n_hexes exactly when self-intersecting
  std::uint32_t n_links = 0;  ///< (face, edge pair) slots: the surface's edges
  /// Has a boundary edge (equivalently: crosses a boundary face). closed() = !open.
  bool open = false;
  /// Some hex carries this sheet on two (or three) of its axes.
  bool self_intersecting = false;
  /// Two distinct edges of the sheet share a mesh vertex and are not edges of one
  /// common hex. (Two sheet edges in one hex at a common corner are a self-intersection,
  /// not a touching; two parallel edges of a hex never share a vertex.) In a grid every
  /// vertex meets at most one edge of each sheet.
  bool self_touching = false;
  /// The sheet surface admits a consistent normal: each sheet edge can be directed so
  /// that in every (hex, axis) slot the 4 parallel edges point the same way.
  bool orientable = true;
  /// Every sheet edge has a single fan of hexes around it (so the sheet surface is a
  /// 2-manifold with boundary). Detected as: a boundary edge with other than 2 boundary
  /// faces (several open fans), or an interior edge of valence != 4 whose fan walk does
  /// not reach all its hexes. Not detected: a second, closed fan at a boundary edge or at
  /// an interior edge of valence 4.
  bool manifold = true;
  std::int64_t euler = 0;            ///< V - E + F of the sheet surface (see the file comment)
  std::uint32_t boundary_loops = 0;  ///< components of the surface's boundary (0 when closed)
  /// Orientable: (2 - euler - boundary_loops) / 2. Non-orientable: -1 (see crosscaps).
  int genus = 0;
  /// Non-orientable: 2 - euler - boundary_loops (the number of cross-caps). Orientable: 0.
  int crosscaps = 0;

  [[nodiscard]] bool closed() const { return !open; }
  friend bool operator==(const Sheet&, const Sheet&) = default;
};

/// Classification of one chord.
struct Chord {
  /// Number of hex steps of the chord (a hex passed twice counts twice).
  std::uint32_t length = 0;
  /// Closes on itself; an open chord starts and ends on boundary half-faces.
  bool closed = false;
  /// Passes some hex twice (on two different axes).
  bool self_intersecting = false;
  /// The two sheets the chord lies in (equal where a sheet meets itself along the chord),
  /// lower id first.
  std::array<SheetId, 2> sheets{};
  friend bool operator==(const Chord&, const Chord&) = default;
};

struct DualOptions {
  /// Compute the classification (Sheet/Chord flags other than sizes, open and
  /// chord closed/self_intersecting/sheets, which are always computed). Off: only the
  /// extraction (labels and lists), which is what refinement needs most of the time.
  bool classify = true;
  /// update_dual only: when the slots to relabel (those of the touched sheets) are more
  /// than this fraction of all (hex, axis) slots, the labels are computed whole, as
  /// compute_dual does (cheaper then); the classification of untouched sheets is still
  /// carried over. The result is the same either way.
  double update_relabel_above = 0.25;
};

/// Sheets and chords of one mesh. Valid as long as the mesh's topology is not edited
/// (it holds no reference to the mesh); after an edit, update_dual gives the new mesh's
/// dual from this one.
///
/// Numbering: sheets in increasing order of their lowest edge id; chords in increasing
/// order of their lowest (hex, axis) slot 3*hex+axis. An open chord's walk starts at its
/// boundary end in the lowest slot; a closed chord's at its lowest slot, entering
/// through that hex's lower face of the axis.
/// Lists: sheet_edges/faces/hexes are ascending; chord_entries is the walk order.
class DualStructure {
 public:
  [[nodiscard]] std::size_t n_sheets() const { return sheets_.size(); }
  [[nodiscard]] std::size_t n_chords() const { return chords_.size(); }
  [[nodiscard]] std::size_t n_hexes() const { return hex_sheet_.size() / 3; }

  [[nodiscard]] const Sheet& sheet(SheetId s) const { return sheets_[s.idx()]; }
  [[nodiscard]] const Chord& chord(ChordId c) const { return chords_[c.idx()]; }
  [[nodiscard]] std::span<const Sheet> sheets() const { return sheets_; }
  [[nodiscard]] std::span<const Chord> chords() const { return chords_; }

  // ---- per hex: 3 sheets and 3 chords ----
  /// The sheet of h's 4 edges parallel to local axis (0 x, 1 y, 2 z; hex_tables.hpp).
  [[nodiscard]] SheetId sheet_of(HexId h, int axis) const { return SheetId(hex_sheet_[3 * h.idx() + static_cast<std::uint32_t>(axis)]); }
  /// The chord through h's two faces normal to axis.
  [[nodiscard]] ChordId chord_of(HexId h, int axis) const { return ChordId(hex_chord_[3 * h.idx() + static_cast<std::uint32_t>(axis)]); }
  /// The sheet of an edge.
  [[nodiscard]] SheetId sheet_of(EdgeId e) const { return SheetId(edge_sheet_[e.idx()]); }
  /// The chord through a half-face (the same for both half-faces of an interior face).
  [[nodiscard]] ChordId chord_of(HalfFaceId hf) const {
    return chord_of(hex_of(hf), hex::face_axis(local_face_of(hf)));
  }
  /// The two sheets crossing a half-face's face: those of the two axes tangent to it,
  /// in increasing axis order (may be equal).
  [[nodiscard]] std::array<SheetId, 2> sheets_of(HalfFaceId hf) const;
  /// The arrays behind sheet_of and chord_of, for views without copies (the Python
  /// module's hex_sheets, hex_chords, edge_sheets): 3 ids per hex, entry 3*h+axis; one per edge.
  [[nodiscard]] std::span<const std::uint32_t> hex_sheet_ids() const { return {hex_sheet_.data(), hex_sheet_.size()}; }
  [[nodiscard]] std::span<const std::uint32_t> hex_chord_ids() const { return {hex_chord_.data(), hex_chord_.size()}; }
  [[nodiscard]] std::span<const std::uint32_t> edge_sheet_ids() const { return {edge_sheet_.data(), edge_sheet_.size()}; }

  // ---- per sheet (CSR lists, ascending ids) ----
  [[nodiscard]] std::span<const EdgeId> sheet_edges(SheetId s) const { return csr(sheet_edge_off_, sheet_edges_, s.idx()); }
  [[nodiscard]] std::span<const FaceId> sheet_faces(SheetId s) const { return csr(sheet_face_off_, sheet_faces_, s.idx()); }
  [[nodiscard]] std::span<const HexId> sheet_hexes(SheetId s) const { return csr(sheet_hex_off_, sheet_hexes_, s.idx()); }

  // ---- per chord (ordered walk) ----
  /// The half-face through which the chord enters each hex of its walk, in order. The
  /// hex of step i is hex_of(entries[i]); it leaves through entries[i] ^ 1 (the opposite
  /// local face). For an open chord entries.front() and exit(back) are boundary
  /// half-faces; for a closed chord the walk is a cycle starting anywhere.
  [[nodiscard]] std::span<const HalfFaceId> chord_entries(ChordId c) const { return csr(chord_off_, chord_entries_, c.idx()); }
  /// The hexes of the chord in walk order (a hex passed twice appears twice).
  [[nodiscard]] std::vector<HexId> chord_hexes(ChordId c) const;
  /// The boundary half-faces where an open chord starts and ends (invalid when closed).
  [[nodiscard]] std::array<HalfFaceId, 2> chord_ends(ChordId c) const;

  /// Whether the classification fields were computed (DualOptions::classify).
  [[nodiscard]] bool classified() const { return classified_; }

  /// A fingerprint of the topology this dual was computed on (mesh_fingerprint): its
  /// vertex count and every hex's 8 ids.
  [[nodiscard]] std::uint64_t mesh_fingerprint() const { return mesh_fingerprint_; }
  /// True when `mesh` has that topology: the dual's ids index it. Linear in the hexes
  /// (one hash pass); every function that takes a mesh and its dual checks it, since a
  /// dual of another mesh with the same hex count would index out of range.
  [[nodiscard]] bool is_dual_of(const HexMesh& mesh) const;
  /// Throws Error ("WHO: the dual given is not the dual of this mesh ...") unless is_dual_of(mesh).
  void require_dual_of(const HexMesh& mesh, const char* who) const;

  [[nodiscard]] std::size_t memory_bytes() const;

  /// Same sheets, chords, records and lists, element by element (what update_dual
  /// promises against compute_dual).
  friend bool operator==(const DualStructure&, const DualStructure&) = default;

 private:
  friend struct DualBuilder;  // dual.cpp and dual_update.cpp fill the arrays
  std::uint64_t mesh_fingerprint_ = 0;

  // Big arrays use the kernel's huge-page allocator: on the VMs we measure on, first-touch
  // page faults of fresh 4 KiB pages cost more than the extraction itself.
  // Every array is fully written by compute_dual, so resize() leaves new elements
  // uninitialised (detail::BigBuffer, core/detail/huge_alloc.hpp) instead of zeroing them first.
  template <class T>
  using Big = detail::BigBuffer<T>;
  template <class T>
  static std::span<const T> csr(const Big<std::uint32_t>& off, const Big<T>& v, std::uint32_t i) {
    return {v.data() + off[i], v.data() + off[i + 1]};
  }

  std::vector<Sheet> sheets_;
  std::vector<Chord> chords_;
  Big<std::uint32_t> hex_sheet_;  // 3 per hex
  Big<std::uint32_t> hex_chord_;  // 3 per hex
  Big<std::uint32_t> edge_sheet_;
  Big<std::uint32_t> sheet_edge_off_, sheet_face_off_, sheet_hex_off_, chord_off_;
  Big<EdgeId> sheet_edges_;
  Big<FaceId> sheet_faces_;
  Big<HexId> sheet_hexes_;
  Big<HalfFaceId> chord_entries_;
  bool classified_ = false;
};

/// Sheets and chords of a mesh in linear time.
/// Precondition: a valid HexMesh (any topology: boundary, non-manifold edges and
/// self-intersecting sheets are fine).
/// Postcondition: every edge has a sheet, every (hex, axis) a sheet and a chord, the
/// lists partition the edges and the (hex, axis) slots.
[[nodiscard]] DualStructure compute_dual(const HexMesh& mesh, const DualOptions& options = {});

/// How an edit turned one mesh into another, in the terms update_dual needs: where each
/// old hex and each old vertex went. A new hex that is nobody's image is new.
struct MeshChange {
  std::span<const std::uint32_t> new_hex_of_old;     ///< old hex -> new hex, kInvalidIndex when deleted
  std::span<const std::uint32_t> new_vertex_of_old;  ///< old vertex -> new vertex, kInvalidIndex when gone
};

/// The dual of an edited mesh and what the update had to recompute.
struct DualUpdate {
  DualStructure dual;
  /// Sheets of the result that were recomputed (ascending): those through a new, deleted
  /// or edited hex. Every other sheet was carried over from the old dual.
  std::vector<SheetId> updated_sheets;
  /// Chords of the result that were recomputed (ascending), likewise.
  std::vector<ChordId> updated_chords;
};

/// Updates the dual of `old_mesh` after an edit that produced `mesh`: only the sheets and
/// chords touched by the edit are recomputed (labels, and with options.classify their
/// classification); the others are carried over with their records.
///
/// A new hex is *clean* when it is the image of an old hex whose corners map, in order,
/// to its corners, each new corner the image of exactly one old vertex. Two clean hexes
/// share an edge (a face) in `mesh` exactly when their originals did, so a sheet (chord)
/// whose old class had no deleted or unclean hex and that no unclean hex joins is the
/// old one unchanged; every other class is found again by a walk from the unclean hexes
/// (an old class the walk reaches, e.g. where a new hex is glued on, is taken in whole).
///
/// Cost: the walk is proportional to the size of the touched sheets and chords; the rest
/// is linear passes without union-find (the kernel renumbers edges and faces, so every
/// list is rewritten) and the classification of the touched sheets only. Measured on a
/// 2x2x2 pillow in 100^3 (bench_dual_update): half of compute_dual's time with
/// classification, but more than compute_dual without it: for labels only, recompute.
/// Preconditions: `old_dual` is the dual of `old_mesh`; `change` maps its hexes (injective)
/// and vertices into `mesh`. Violations that are seen (sizes, ranges, a hex mapped twice)
/// throw hexdual::Error; unseen ones give a wrong dual.
/// Postcondition: result.dual == compute_dual(mesh, options), element by element. When
/// options.classify is set but old_dual is not classified, every sheet is classified.
[[nodiscard]] DualUpdate update_dual(const DualStructure& old_dual, const HexMesh& old_mesh, const HexMesh& mesh,
                                     const MeshChange& change, const DualOptions& options = {});

/// Edge valences of a mesh: how many hexes share each edge.
struct EdgeValences {
  /// Hexes at each edge, by edge id.
  std::vector<std::uint32_t> valence;
  /// True for an edge of a boundary face.
  std::vector<bool> boundary;
  /// interior_histogram[k] = interior edges of valence k (likewise boundary_histogram).
  std::vector<std::uint64_t> interior_histogram, boundary_histogram;
  /// Interior edges of valence != 4 and boundary edges of valence != 2, ascending.
  std::vector<EdgeId> singular;
};

/// Valence of every edge, the histograms and the singular edges, in linear time.
[[nodiscard]] EdgeValences edge_valences(const HexMesh& mesh);

/// FNV-1a over the vertex count and the hexes' vertex ids: equal for equal topologies
/// (a mesh read twice), different for another mesh with the same hex count but for a
/// 2^-64 chance.
[[nodiscard]] std::uint64_t mesh_fingerprint(const HexMesh& mesh);

}  // namespace hexdual
