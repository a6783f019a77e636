// DualBuilder: the phases that fill a DualStructure, shared by compute_dual (dual.cpp,
// every phase over the whole mesh) and update_dual (dual_update.cpp, which makes the
// labels itself and classifies only the touched sheets). Internal to dual/.
//
// Phase contracts, in order:
//   sheet_labels()  edge_sheet_ (sheets numbered by lowest edge), sheet_edge_off_ counts
//                   (per sheet at s+1, not summed), sheets_ sized, hex_sheet_.
//   sheet_counts()  from hex_sheet_: n_quads, open, self_intersecting, sheet_hex_off_
//                   counts (distinct hexes per sheet at s+1, not summed), blinks, doubles;
//                   with a subset, of its sheets only (the caller sets the others').
//   sheet_lists()   prefix sums, n_edges/n_links/n_faces/n_hexes/euler, the three lists.
//   chord_labels()  hex_chord_ (chords numbered by lowest slot), chord_off_ summed,
//                   chords_ sized.
//   chord_walks()   starts, closed/self_intersecting, ordered entries, length, sheets;
//                   carried-over chords' entries copied from the old dual when given.
//   classify(sub)   orientable, manifold, self_touching, boundary_loops, genus,
//                   crosscaps of the sheets of `sub` (all sheets when sub is null).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "hexdual/dual/dual.hpp"

namespace hexdual {

/// The two axes tangent to a face normal to `axis`, ascending.
constexpr std::array<int, 2> tangent_axes(int axis) {
  return axis == 0 ? std::array<int, 2>{1, 2} : (axis == 1 ? std::array<int, 2>{0, 2} : std::array<int, 2>{0, 1});
}

/// A set of sheets to classify: a flag per sheet, the distinct hexes crossing any of
/// them, and their edges (each edge once).
struct SheetSubset {
  std::vector<char> member;
  std::vector<std::uint32_t> hexes, edges;
};

/// The chords update_dual carries over: per new chord its old id (kInvalidIndex: walk
/// it). copy() writes the old walk, hexes mapped, when it starts where the new walk
/// would (always, unless the hex map reorders the chord's hexes). The copy has no
/// dependent loads: after a 2x2x2 pillow in 100^3, update_dual took 65-68 ms with it and
/// 69-74 ms walking every chord (same instruction count).
struct ChordCarry {
  const DualStructure& old;
  std::span<const std::uint32_t> new_hex_of_old;
  std::vector<std::uint32_t> old_chord;
  bool copy(std::uint32_t c, std::uint32_t start, HalfFaceId* out) const {
    const std::uint32_t oc = old_chord[c];
    if (oc == kInvalidIndex) return false;
    const auto walk = old.chord_entries(ChordId(oc));
    const auto mapped = [&](HalfFaceId hf) {
      return HalfFaceId(6 * new_hex_of_old[hex_of(hf).idx()] + static_cast<std::uint32_t>(local_face_of(hf)));
    };
    if (mapped(walk.front()).idx() != start) return false;
    for (HalfFaceId hf : walk) *out++ = mapped(hf);
    return true;
  }
};

struct DualBuilder {
  const HexMesh& mesh;
  DualStructure d;
  std::vector<std::uint64_t> blinks, doubles;           // per sheet: boundary links, faces crossed twice

  explicit DualBuilder(const HexMesh& m) : mesh(m) {}
  void set_fingerprint() { d.mesh_fingerprint_ = mesh_fingerprint(mesh); }

  void sheet_labels();
  void sheet_counts(const SheetSubset* sub = nullptr);
  void sheet_lists();
  void chord_labels();
  void chord_walks(const ChordCarry* carry = nullptr);
  void classify(const SheetSubset* sub = nullptr);

  /// update_dual (dual_update.cpp): fills d for `mesh` from the old mesh's dual.
  DualUpdate update(const DualStructure& old, const HexMesh& old_mesh, const MeshChange& change,
                    const DualOptions& options);
};

}  // namespace hexdual
