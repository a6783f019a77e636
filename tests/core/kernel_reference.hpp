// An independent, deliberately naive model of HexMesh's build, for the build tests.
//
// It derives the kernel's arrays from the contract in hex_mesh.hpp with ordered maps
// keyed by vertex sets instead of incidence walks: a face is a set of 4 vertices whose
// two half-faces are each other's reverse cycle, an edge an unordered vertex pair, and
// ids are ranks of the lowest slot (face: lower half-face; edge: lowest 12*hex+edge).
// Errors follow the order the kernel promises (hex.hpp's preconditions, checked hex by
// hex, corner by corner, then face by face of the lowest hex holding the face, its
// partners in ascending order), with the messages spelled out here.
// It is slow (log factors, allocations): only for small and medium meshes.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_mesh.hpp"

namespace hexdual::testing {

struct RefError {
  TopologyError::Kind kind;
  std::uint32_t hex;
  std::string message;
};

struct RefKernel {
  std::optional<RefError> error;
  std::vector<std::uint32_t> opposite;       // per half-face, kInvalidIndex on the boundary
  std::vector<std::uint32_t> face_of;        // per half-face
  std::vector<std::uint32_t> face_primary;   // per face: its primary half-face
  std::vector<std::uint32_t> hex_edge;       // per slot 12*hex+edge
  std::vector<std::uint32_t> edge_anchor;    // per edge: its lowest slot
  std::vector<std::vector<std::uint32_t>> vertex_hexes;
  std::size_t n_boundary = 0;
};

// Messages are built with append(): GCC 12 warns falsely (-Wrestrict, bug 105329) on
// inlined operator+ chains when optimising.
inline void ref_append(std::string& s, const std::string& x) { s.append(x); }
inline void ref_append(std::string& s, const char* x) { s.append(x); }
template <class T>
  requires std::is_integral_v<T>
inline void ref_append(std::string& s, T x) {
  s.append(std::to_string(x));
}
template <class... A>
std::string ref_cat(const A&... a) {
  std::string s;
  (ref_append(s, a), ...);
  return s;
}

inline std::string ref_face_str(std::array<std::uint32_t, 4> q) { return ref_cat("(", q[0], " ", q[1], " ", q[2], " ", q[3], ")"); }

inline RefKernel reference_kernel(std::size_t nv, const std::vector<HexCell>& cells) {
  RefKernel r;
  const std::size_t nh = cells.size();
  for (std::size_t h = 0; h < nh; ++h) {
    const HexCell& c = cells[h];
    for (int i = 0; i < 8; ++i) {
      if (c[i] >= nv) {
        r.error = RefError{TopologyError::Kind::IdOutOfRange, static_cast<std::uint32_t>(h),
                           ref_cat("hex ", h, ": vertex id ", c[i], " at corner ", i, " is out of range (", nv,
                                   " vertices)")};
        return r;
      }
      for (int j = 0; j < i; ++j)
        if (c[j] == c[i]) {
          const std::string cs = ref_cat("(", c[0], " ", c[1], " ", c[2], " ", c[3], " ", c[4], " ", c[5], " ",
                                         c[6], " ", c[7], ")");
          r.error = RefError{TopologyError::Kind::RepeatedNode, static_cast<std::uint32_t>(h),
                             ref_cat("hex ", h, " ", cs, ": vertex ", c[i], " repeated at corners ", j, " and ", i)};
          return r;
        }
    }
  }
  r.vertex_hexes.assign(nv, {});
  for (std::size_t h = 0; h < nh; ++h)
    for (std::uint32_t v : cells[h]) r.vertex_hexes[v].push_back(static_cast<std::uint32_t>(h));

  auto quad = [&](std::size_t hf) {
    std::array<std::uint32_t, 4> q{};
    for (int i = 0; i < 4; ++i) q[i] = cells[hf / 6][hex::kFaceCorners[hf % 6][i]];
    return q;
  };
  // Half-faces by vertex set, ascending (so by hex).
  std::map<std::array<std::uint32_t, 4>, std::vector<std::uint32_t>> by_set;
  for (std::size_t hf = 0; hf < 6 * nh; ++hf) {
    auto k = quad(hf);
    std::sort(k.begin(), k.end());
    by_set[k].push_back(static_cast<std::uint32_t>(hf));
  }
  // +1: q2 is q's reverse cycle; -1: the same cycle; 0: same set, other arrangement
  // (q's first diagonal is an edge of q2: not the same face).
  auto relation = [](std::array<std::uint32_t, 4> q, std::array<std::uint32_t, 4> q2) {
    int p = 0;
    while (q2[p] != q[0]) ++p;
    if (q2[(p + 2) & 3] != q[2]) return 0;
    return q2[(p + 1) & 3] == q[1] ? -1 : +1;
  };
  constexpr std::uint32_t unset = kInvalidIndex - 1;
  r.opposite.assign(6 * nh, unset);
  for (std::size_t hf = 0; hf < 6 * nh; ++hf) {
    if (r.opposite[hf] != unset) continue;
    const auto q = quad(hf);
    auto k = q;
    std::sort(k.begin(), k.end());
    std::uint32_t found = kInvalidIndex;
    for (std::uint32_t hf2 : by_set[k]) {
      if (hf2 / 6 <= hf / 6) continue;
      const int rel = relation(q, quad(hf2));
      if (rel == 0) continue;
      const auto h = static_cast<std::uint32_t>(hf / 6);
      if (rel < 0) {
        r.error = RefError{TopologyError::Kind::InconsistentOrientation, h,
                           ref_cat("hexes ", h, " and ", hf2 / 6, " share face ", ref_face_str(q),
                                   " with the same orientation: one of them has its nodes in mirrored order")};
        return r;
      }
      if (found != kInvalidIndex || r.opposite[hf2] != unset) {
        r.error = RefError{TopologyError::Kind::FaceOverShared, h,
                           ref_cat("face ", ref_face_str(q), " is used by more than two hexes (hex ", h, ", hex ",
                                   hf2 / 6, " and another)")};
        return r;
      }
      found = hf2;
    }
    r.opposite[hf] = found;
    if (found != kInvalidIndex) r.opposite[found] = static_cast<std::uint32_t>(hf);
  }
  r.face_of.assign(6 * nh, kInvalidIndex);
  for (std::size_t hf = 0; hf < 6 * nh; ++hf) {
    const std::uint32_t o = r.opposite[hf];
    if (o == kInvalidIndex) ++r.n_boundary;
    if (o == kInvalidIndex || o > hf) {
      r.face_of[hf] = static_cast<std::uint32_t>(r.face_primary.size());
      r.face_primary.push_back(static_cast<std::uint32_t>(hf));
    }
  }
  for (std::size_t hf = 0; hf < 6 * nh; ++hf)
    if (r.face_of[hf] == kInvalidIndex) r.face_of[hf] = r.face_of[r.opposite[hf]];

  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edge_id;
  r.hex_edge.resize(12 * nh);
  for (std::size_t s = 0; s < 12 * nh; ++s) {
    const HexCell& c = cells[s / 12];
    std::uint32_t a = c[hex::kEdgeCorners[s % 12][0]], b = c[hex::kEdgeCorners[s % 12][1]];
    if (a > b) std::swap(a, b);
    const auto [it, fresh] = edge_id.try_emplace({a, b}, static_cast<std::uint32_t>(r.edge_anchor.size()));
    if (fresh) r.edge_anchor.push_back(static_cast<std::uint32_t>(s));
    r.hex_edge[s] = it->second;
  }
  return r;
}

/// Number of hexes at each edge of the reference (its valences).
inline std::map<std::size_t, std::size_t> reference_valence_histogram(const RefKernel& r) {
  std::vector<std::size_t> n(r.edge_anchor.size(), 0);
  for (std::uint32_t e : r.hex_edge) ++n[e];
  std::map<std::size_t, std::size_t> hist;
  for (std::size_t v : n) ++hist[v];
  return hist;
}

}  // namespace hexdual::testing
