// One-hex refinement patterns: which of a hex's 12 edges are split, the 2-D pattern
// this puts on each face (thesis Figure A-1), and the action of the 48 cube symmetries.
//
// A pattern is the contract between a template and its neighbours: two hexes sharing a
// face conform exactly when they split the same edges of that face (every new node is
// on the half lattice, so the same split edges give the same face subdivision).
//
// Everything here is constexpr and uses the kernel's local tables (hex_tables.hpp).
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <string>
#include <string_view>

#include "hexdual/core/hex_tables.hpp"

namespace hexdual::templates {

/// Bit e set <=> local edge e (hex_tables.hpp numbering) is split at its midpoint.
using EdgeMask = std::uint16_t;
inline constexpr EdgeMask kAllEdges = 0x0FFF;

/// The 2-D 2-refinement pattern of one quad face (thesis Figure A-1).
enum class FacePattern : std::uint8_t {
  None,      ///< no edge split: 1 quad
  Opposite,  ///< two opposite edges split: 2 quads
  Adjacent,  ///< two edges sharing a corner split: 3 quads around the face centre
  All,       ///< all four split: 4 quads
  Invalid,   ///< 1 or 3 edges split: no quad mesh of the face refines it conformingly
};

[[nodiscard]] constexpr std::string_view to_string(FacePattern p) {
  switch (p) {
    case FacePattern::None: return "none";
    case FacePattern::Opposite: return "opposite";
    case FacePattern::Adjacent: return "adjacent";
    case FacePattern::All: return "all";
    case FacePattern::Invalid: break;
  }
  return "invalid";
}

/// Boundary quads a face pattern yields (0 for Invalid).
[[nodiscard]] constexpr int face_quads(FacePattern p) {
  switch (p) {
    case FacePattern::None: return 1;
    case FacePattern::Opposite: return 2;
    case FacePattern::Adjacent: return 3;
    case FacePattern::All: return 4;
    case FacePattern::Invalid: break;
  }
  return 0;
}

[[nodiscard]] constexpr bool is_split(EdgeMask m, int e) { return ((m >> e) & 1u) != 0; }

/// The 2-D pattern that mask m puts on local face f.
[[nodiscard]] constexpr FacePattern face_pattern(EdgeMask m, int f) {
  const auto& fe = hex::kFaceEdges[f];
  const bool s0 = is_split(m, fe[0]), s1 = is_split(m, fe[1]), s2 = is_split(m, fe[2]), s3 = is_split(m, fe[3]);
  const int n = int(s0) + int(s1) + int(s2) + int(s3);
  if (n == 0) return FacePattern::None;
  if (n == 4) return FacePattern::All;
  if (n != 2) return FacePattern::Invalid;
  // kFaceEdges lists the edges around the face, so edges i and i+2 are opposite.
  return (s0 == s2) ? FacePattern::Opposite : FacePattern::Adjacent;
}

/// The split edges of face f as a mask (bit e for each of its edges in m).
[[nodiscard]] constexpr EdgeMask face_mask(EdgeMask m, int f) {
  EdgeMask out = 0;
  for (int i = 0; i < 4; ++i) out = static_cast<EdgeMask>(out | (m & (1u << hex::kFaceEdges[f][i])));
  return out;
}

/// A one-hex split pattern with its derived per-face data.
struct SplitPattern {
  EdgeMask mask = 0;

  constexpr SplitPattern() = default;
  constexpr explicit SplitPattern(EdgeMask m) : mask(static_cast<EdgeMask>(m & kAllEdges)) {}

  [[nodiscard]] constexpr bool split(int e) const { return is_split(mask, e); }
  [[nodiscard]] constexpr int n_split() const { return std::popcount(static_cast<unsigned>(mask)); }
  [[nodiscard]] constexpr FacePattern face(int f) const { return face_pattern(mask, f); }
  /// Every face carries one of the four 2-D patterns.
  [[nodiscard]] constexpr bool faces_valid() const {
    for (int f = 0; f < hex::kFaces; ++f)
      if (face(f) == FacePattern::Invalid) return false;
    return true;
  }
  /// Sum of face_quads over the six faces (meaningful when faces_valid()).
  [[nodiscard]] constexpr int boundary_quads() const {
    int q = 0;
    for (int f = 0; f < hex::kFaces; ++f) q += face_quads(face(f));
    return q;
  }
  /// A quad mesh of the sphere bounds a hex mesh of the ball only if it has an even
  /// number of quads (each hex has 6 faces, each interior face counts twice).
  [[nodiscard]] constexpr bool even_parity() const { return boundary_quads() % 2 == 0; }
  /// Valid faces and even parity: the surface mesh is acceptable (thesis Appendix A).
  [[nodiscard]] constexpr bool acceptable() const { return faces_valid() && even_parity(); }
  /// How many faces carry each pattern, indexed by FacePattern (None..All).
  [[nodiscard]] constexpr std::array<int, 4> face_counts() const {
    std::array<int, 4> c{};
    for (int f = 0; f < hex::kFaces; ++f)
      if (face(f) != FacePattern::Invalid) ++c[static_cast<std::size_t>(face(f))];
    return c;
  }

  friend constexpr bool operator==(SplitPattern, SplitPattern) = default;
};

/// The pattern as 12 characters '0'/'1', character e for local edge e.
[[nodiscard]] std::string to_bits(SplitPattern p);
/// Parses to_bits' form; throws hexdual::Error unless it is exactly 12 '0'/'1' characters.
[[nodiscard]] SplitPattern pattern_from_bits(std::string_view bits);

// ---- symmetries acting on patterns ----

/// The image of mask m under symmetry s: edge e split in m <=> edge kCubeSymmetries[s].edge[e]
/// split in the result (the symmetry carries the split node with the edge).
[[nodiscard]] constexpr EdgeMask apply_symmetry(int s, EdgeMask m) {
  EdgeMask out = 0;
  for (int e = 0; e < hex::kEdges; ++e)
    if (is_split(m, e)) out = static_cast<EdgeMask>(out | (1u << hex::kCubeSymmetries[s].edge[e]));
  return out;
}
[[nodiscard]] constexpr SplitPattern apply_symmetry(int s, SplitPattern p) { return SplitPattern(apply_symmetry(s, p.mask)); }

/// The symmetry index whose corner map is `corner`, or -1.
[[nodiscard]] constexpr int symmetry_index(const std::array<std::int8_t, 8>& corner) {
  for (int s = 0; s < hex::kSymmetries; ++s)
    if (hex::kCubeSymmetries[s].corner == corner) return s;
  return -1;
}

/// The symmetry "a after b": apply_symmetry(compose(a, b), m) == apply_symmetry(a, apply_symmetry(b, m)).
[[nodiscard]] constexpr int compose(int a, int b) {
  std::array<std::int8_t, 8> c{};
  for (int i = 0; i < hex::kCorners; ++i) c[i] = hex::kCubeSymmetries[a].corner[hex::kCubeSymmetries[b].corner[i]];
  return symmetry_index(c);
}

/// The inverse symmetry: compose(s, inverse(s)) == 0 (the identity).
[[nodiscard]] constexpr int inverse(int s) {
  std::array<std::int8_t, 8> c{};
  for (int i = 0; i < hex::kCorners; ++i) c[hex::kCubeSymmetries[s].corner[i]] = static_cast<std::int8_t>(i);
  return symmetry_index(c);
}

/// Canonical form: the least mask over the orbit of m under the 48 symmetries.
[[nodiscard]] constexpr EdgeMask canonical(EdgeMask m) {
  EdgeMask best = m;
  for (int s = 1; s < hex::kSymmetries; ++s) {
    const EdgeMask t = apply_symmetry(s, m);
    if (t < best) best = t;
  }
  return best;
}
[[nodiscard]] constexpr SplitPattern canonical(SplitPattern p) { return SplitPattern(canonical(p.mask)); }

/// The lowest-index symmetry taking m to canonical(m).
[[nodiscard]] constexpr int canonicalizing_symmetry(EdgeMask m) {
  const EdgeMask c = canonical(m);
  for (int s = 0; s < hex::kSymmetries; ++s)
    if (apply_symmetry(s, m) == c) return s;
  return -1;  // unreachable: the identity's orbit contains c
}

/// Number of distinct masks in the orbit of m.
[[nodiscard]] constexpr int orbit_size(EdgeMask m) {
  // Orbit-stabiliser: |orbit| = 48 / |stabiliser|.
  int fixed = 0;
  for (int s = 0; s < hex::kSymmetries; ++s) fixed += apply_symmetry(s, m) == m ? 1 : 0;
  return hex::kSymmetries / fixed;
}

/// A symmetry taking `from` to `to`, or -1 if they are not in one orbit. Orientation
/// preserving symmetries are preferred (no mirroring of the cells is needed then).
[[nodiscard]] constexpr int find_symmetry(EdgeMask from, EdgeMask to) {
  int mirrored = -1;
  for (int s = 0; s < hex::kSymmetries; ++s) {
    if (apply_symmetry(s, from) != to) continue;
    if (hex::kCubeSymmetries[s].preserves_orientation) return s;
    if (mirrored < 0) mirrored = s;
  }
  return mirrored;
}

// ---- the design's named patterns (docs/design.md#templates, the table of a-f) ----

/// Face pillow / slab: the 4 edges parallel to axis `axis`.
[[nodiscard]] constexpr EdgeMask parallel_edges(int axis) { return static_cast<EdgeMask>(0xFu << (4 * axis)); }

/// Edge pillow around edge e: at each end of e, the two other edges there (4 edges, e excluded).
[[nodiscard]] constexpr EdgeMask edges_touching(int e) {
  EdgeMask m = 0;
  for (int k = 0; k < 2; ++k) {
    const int c = hex::kEdgeCorners[e][k];
    for (int a = 0; a < 3; ++a)
      if (a != hex::edge_axis(e)) m = static_cast<EdgeMask>(m | (1u << hex::kCornerEdges[c][a]));
  }
  return m;
}

/// Vertex pillow around corner c: the 3 edges at c.
[[nodiscard]] constexpr EdgeMask corner_edges(int c) {
  EdgeMask m = 0;
  for (int a = 0; a < 3; ++a) m = static_cast<EdgeMask>(m | (1u << hex::kCornerEdges[c][a]));
  return m;
}

/// The thesis's Figure 3-1 templates a-f as the design reads them, each in one
/// representative placement (edge 0 / corner 0 / axis x where a choice is needed).
struct NamedPattern {
  std::string_view label;  ///< "a".."f"
  std::string_view name;   ///< library template name
  EdgeMask mask;
  int hexes;               ///< hex count of the design's table
};

inline constexpr std::array<NamedPattern, 6> kDesignPatterns{{
    {"a", "face-pillow", parallel_edges(0), 2},
    {"b", "edge-pillow", edges_touching(0), 3},
    {"c", "vertex-pillow", corner_edges(0), 4},
    {"d", "two-slabs", static_cast<EdgeMask>(parallel_edges(0) | parallel_edges(1)), 4},
    {"e", "one-to-six", static_cast<EdgeMask>(parallel_edges(0) | edges_touching(0)), 6},
    {"f", "one-to-eight", kAllEdges, 8},
}};

}  // namespace hexdual::templates
