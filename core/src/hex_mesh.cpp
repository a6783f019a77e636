// Building the half-face kernel in linear time.
//
// 1. one pass over the cells validates their ids (SSE2 where available) and counts the
//    vertex -> hex incidences; a second fills the CSR (hex ids come out ascending);
// 2. one pass over the hexes, in order, does the rest for hex h:
//    - its edges: a slot that did not receive an id from a lower face neighbour (see
//      below) looks for the edge in the lower hexes at its endpoints, or opens a new id;
//    - its open faces (not matched by a lower hex) are matched with hexes above h: a
//      hex sharing face f holds its corner a = fc[0], so the walk down a's incidence
//      row (from its end to h) meets every candidate once. A candidate shares f only
//      if it also holds the diagonal corner cc = fc[2] with a-cc a face diagonal there
//      (one SSE2 compare of its 8 ids per corner), and the face's two other corners in
//      the reverse cycle. A match hands the face's 4 edge ids to the upper hex, which
//      therefore never searches for them. The first match ends the walk (see there
//      why a third hex on the face is still caught): in a grid's own numbering the
//      open faces are 1, 3 and 5, each matched at its first candidate;
//    - its faces' primary bits (the open ones); a face still open after the walk is on
//      the boundary.
//    Anything out of the ordinary for a valid conforming mesh (a face seen from three
//    hexes, a mirrored neighbour) abandons this pass for the general one below, which
//    is the original algorithm and raises the precise error, in its order. Both give
//    the same arrays: they test the same candidates for each face, and in both an edge
//    slot gets the id of its vertex pair, opened at the pair's lowest slot in slot
//    order (tests/core/test_hex_mesh_build.cpp checks both against a naive model of
//    the contract, tests/core/kernel_reference.hpp).
// The general pass:
//   - half-face matching: a face of hex h is looked for only in hexes h2 > h that
//     contain the two ends of its diagonal, so each pair is found once, by its lower hex;
//   - edges: a hex-local edge takes the id of the same edge in a lower hex if one exists
//     (found first through the face neighbours, else through the incidence of its
//     endpoints); otherwise the slot is primary and opens a new id.
#include "hexdual/core/hex_mesh.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>

#include "hexdual/core/detail/cell_match.hpp"
#include "hexdual/core/error.hpp"

namespace hexdual {

namespace {

constexpr std::uint32_t kUnset = kInvalidIndex - 1;

std::string cell_str(const HexCell& c) {
  std::string s = "(";
  for (int i = 0; i < 8; ++i) s += (i ? " " : "") + std::to_string(c[i]);
  return s + ")";
}

/// Throws the TopologyError for the first bad id of cell h, if it has one.
void check_cell(const HexCell& c, std::size_t h, std::size_t nv) {
  for (int i = 0; i < 8; ++i) {
    if (c[i] >= nv)
      throw TopologyError(TopologyError::Kind::IdOutOfRange, static_cast<std::uint32_t>(h),
                          "hex " + std::to_string(h) + ": vertex id " + std::to_string(c[i]) + " at corner " +
                              std::to_string(i) + " is out of range (" + std::to_string(nv) + " vertices)");
    for (int j = 0; j < i; ++j)
      if (c[j] == c[i])
        throw TopologyError(TopologyError::Kind::RepeatedNode, static_cast<std::uint32_t>(h),
                            "hex " + std::to_string(h) + " " + cell_str(c) + ": vertex " + std::to_string(c[i]) +
                                " repeated at corners " + std::to_string(j) + " and " + std::to_string(i));
  }
}

/// kCornerInFace[f][c]: position of corner c in face f's corner list, or -1.
constexpr auto kCornerInFace = [] {
  std::array<std::array<std::int8_t, 8>, 6> t{};
  for (int f = 0; f < 6; ++f)
    for (int c = 0; c < 8; ++c) t[f][c] = static_cast<std::int8_t>(hex::corner_in_face(f, c));
  return t;
}();

/// kFaceEdgeMasks[s]: the local edges of the faces in the 6-bit set s.
constexpr auto kFaceEdgeMasks = [] {
  std::array<std::uint32_t, 64> t{};
  for (unsigned s = 0; s < 64; ++s)
    for (int f = 0; f < 6; ++f)
      if ((s >> f) & 1u)
        for (int i = 0; i < 4; ++i) t[s] |= 1u << hex::kFaceEdges[f][i];
  return t;
}();

/// A face (a b cc d) of one hex seen from a neighbour that holds a at corner pa and
/// cc at corner pc (kFaceByDiagonal[pa][pc]): the neighbour's face with that diagonal
/// (or -1), its corners that must hold d (after a in its own cycle: the cycles are
/// opposite) and b, and its local edge for each edge i = (i, i+1) of the face.
struct FaceByDiagonal {
  std::int8_t face = -1, after = 0, before = 0;
  std::array<std::int8_t, 4> edge{};
};
constexpr auto kFaceByDiagonal = [] {
  std::array<std::array<FaceByDiagonal, 8>, 8> t{};
  for (int pa = 0; pa < 8; ++pa)
    for (int pc = 0; pc < 8; ++pc) {
      const int f2 = hex::kDiagonalFace[pa][pc];
      if (f2 < 0) continue;
      const auto& fc = hex::kFaceCorners[f2];
      const int r = hex::corner_in_face(f2, pa);
      FaceByDiagonal& e = t[pa][pc];
      e.face = static_cast<std::int8_t>(f2);
      e.after = fc[(r + 1) & 3];
      e.before = fc[(r + 3) & 3];
      // Corner i of the face is at position r - i of the neighbour's cycle, so edge
      // (i, i+1) is its edge (r - i - 1) mod 4, joining positions r-i-1 and r-i.
      for (int i = 0; i < 4; ++i) e.edge[i] = hex::kFaceEdges[f2][(r - i + 7) & 3];
    }
  return t;
}();

/// The id of edge a-b in a hex below h that has it, or kInvalidIndex: merges the two
/// ascending incidence lists [ia, ia_end) and [ib, ib_end) below h.
std::uint32_t lower_edge_id(const HexCell* cells, const std::uint32_t* hex_edge, const std::uint32_t* ia,
                            const std::uint32_t* ia_end, const std::uint32_t* ib, const std::uint32_t* ib_end,
                            std::uint32_t a, std::uint32_t b, std::size_t h) {
  while (ia != ia_end && ib != ib_end && *ia < h && *ib < h) {
    if (*ia < *ib) {
      ++ia;
    } else if (*ib < *ia) {
      ++ib;
    } else {
      const std::uint32_t h2 = *ia;
      const HexCell& c2 = cells[h2];
      const int e2 = hex::kCornerPairEdge[corner_of(c2, a)][corner_of(c2, b)];
      if (e2 >= 0) return hex_edge[12 * std::size_t{h2} + static_cast<std::size_t>(e2)];
      ++ia;
      ++ib;
    }
  }
  return kInvalidIndex;
}

}  // namespace

HexMesh::HexMesh(std::vector<Vec3> points, std::vector<HexCell> cells)
    : points_(points.begin(), points.end()) {
  // Each source is released once copied: the copies' peak is one array, not both.
  std::vector<Vec3>().swap(points);
  cells_.assign(cells.begin(), cells.end());
  std::vector<HexCell>().swap(cells);
  finish_construction();
}

HexMesh::HexMesh(detail::BigVector<Vec3> points, detail::BigVector<HexCell> cells)
    : points_(std::move(points)), cells_(std::move(cells)) {
  finish_construction();
}

void HexMesh::finish_construction() {
  build();
  vertex_attrs_.resize(points_.size());
  hex_attrs_.resize(cells_.size());
  face_attrs_.resize(n_faces());
  edge_attrs_.resize(n_edges());
}

void HexMesh::build() {
  const std::size_t nh = cells_.size();
  const std::size_t nv = points_.size();
  if (nh >= (kInvalidIndex - 1) / 12)
    throw TopologyError(TopologyError::Kind::NotAHexMesh, 0, "too many hexes for 32-bit ids: " + std::to_string(nh));

  // 1. Validate ids and repeated nodes, and count the incidences of each vertex in
  // vertex_hex_offsets_[v + 1]. (With 2^32 or more vertices every 32-bit id is in
  // range; the quick test then flags the largest id and check_cell clears it.)
  vertex_hex_offsets_.assign(nv + 1, 0);
  std::uint32_t* off = vertex_hex_offsets_.data();
  const auto nv32 = static_cast<std::uint32_t>(std::min<std::size_t>(nv, kInvalidIndex));
  for (std::size_t h = 0; h < nh; ++h) {
    const HexCell& c = cells_[h];
    if (!detail::cell_ids_valid(c, nv32)) check_cell(c, h, nv);
    for (std::uint32_t v : c) ++off[std::size_t{v} + 1];
  }
  // Exclusive prefix sum: off[v + 1] = start of v's row. Filling the rows advances it
  // to the end of v's row, which is the start of v + 1's: the offsets are then final.
  std::uint32_t sum = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    const std::uint32_t n = off[v + 1];
    off[v + 1] = sum;
    sum += n;
  }
  vertex_hex_.resize(8 * nh);
  {
    std::uint32_t* vh = vertex_hex_.data();
    for (std::size_t h = 0; h < nh; ++h)
      for (std::uint32_t v : cells_[h]) vh[off[std::size_t{v} + 1]++] = static_cast<std::uint32_t>(h);
  }

  if (!build_faces_and_edges_fast()) build_faces_and_edges_general();
}

bool HexMesh::build_faces_and_edges_fast() {
  const std::size_t nh = cells_.size();
  opposite_.assign(6 * nh, kUnset);
  hex_edge_.resize(12 * nh);  // every slot is written below (BigBuffer: no fill)
  face_primary_.assign(6 * nh);
  edge_primary_.assign(12 * nh);
  const HexCell* cells = cells_.data();
  const std::uint32_t* vh = vertex_hex_.data();
  const std::uint32_t* off = vertex_hex_offsets_.data();
  std::uint32_t* opposite = opposite_.data();
  std::uint32_t* hex_edge = hex_edge_.data();
  std::uint32_t next_edge = 0;
  std::size_t n_boundary = 0;
  for (std::uint32_t h = 0; h < nh; ++h) {
    const HexCell& c = cells[h];
    const std::size_t hf0 = 6 * std::size_t{h};
    std::uint32_t* opp = opposite + hf0;
    std::uint32_t* ids = hex_edge + 12 * std::size_t{h};
    // The faces matched by lower hexes, which also handed over their edges' ids.
    const unsigned open = detail::equal_mask6(opp, kUnset);

    // Edges not received: an id from a lower hex at both endpoints, or a new one.
    std::uint32_t new_edges = 0;
    for (std::uint32_t todo = ~kFaceEdgeMasks[open ^ 0x3fu] & 0xfffu; todo != 0; todo &= todo - 1) {
      const int e = std::countr_zero(todo);
      const std::uint32_t a = c[hex::kEdgeCorners[e][0]], b = c[hex::kEdgeCorners[e][1]];
      const std::uint32_t *ia = vh + off[a], *ib = vh + off[b];
      std::uint32_t id = kInvalidIndex;
      // Both rows start with their lowest hex; one at or above h settles it.
      if (*ia < h && *ib < h) id = lower_edge_id(cells, hex_edge, ia, vh + off[a + 1], ib, vh + off[b + 1], a, b, h);
      if (id == kInvalidIndex) {
        id = next_edge++;
        new_edges |= 1u << e;
      }
      ids[e] = id;
    }
    edge_primary_.set_bits(12 * std::size_t{h}, new_edges);

    // Open faces: matched with hexes above h. A face still open after that is on the
    // boundary (hexes above h look only above themselves); the open faces are exactly
    // h's primary half-faces (the lower of a pair, or a boundary face).
    for (unsigned rest = open; rest != 0; rest &= rest - 1) {
      const int f = std::countr_zero(rest);
      const auto& fc = hex::kFaceCorners[f];
      const std::uint32_t a = c[fc[0]];
      const detail::Id1 id_a(a), id_cc(c[fc[2]]);
      // A hex sharing the face holds a: walk a's row from its top down to h (which is
      // in it).
      const std::uint32_t* p = vh + off[std::size_t{a} + 1];
      std::uint32_t match = kInvalidIndex;
      for (std::uint32_t h2; (h2 = *--p) > h;) {
        const HexCell& c2 = cells[h2];
        const std::uint32_t at_cc = detail::corner_mask(c2, id_cc);
        if (at_cc == 0) continue;
        const FaceByDiagonal& t =
            kFaceByDiagonal[std::countr_zero(detail::corner_mask(c2, id_a))][std::countr_zero(at_cc)];
        if (t.face < 0) continue;  // a-cc is an edge or a body diagonal in h2
        // The face of h2 with diagonal a-cc must hold d after a (the two hexes see the
        // face's cycle in opposite directions) and b before it: else it is another
        // face, or h2 is mirrored (which the general pass reports).
        const std::uint32_t n1 = c2[t.after], n3 = c2[t.before];
        const std::uint32_t b = c[fc[1]], d = c[fc[3]];
        if (n1 != d || n3 != b) {
          if (n1 == b && n3 == d) return false;
          continue;
        }
        const std::size_t hf2 = 6 * std::size_t{h2} + static_cast<std::size_t>(t.face);
        // Taken already by a lower hex: three hexes on one face.
        if (opposite[hf2] != kUnset) return false;
        match = static_cast<std::uint32_t>(hf2);
        opposite[hf2] = static_cast<std::uint32_t>(hf0 + static_cast<std::size_t>(f));
        std::uint32_t* ids2 = hex_edge + 12 * std::size_t{h2};
        const auto& fe = hex::kFaceEdges[f];
        ids2[t.edge[0]] = ids[fe[0]];
        ids2[t.edge[1]] = ids[fe[1]];
        ids2[t.edge[2]] = ids[fe[2]];
        ids2[t.edge[3]] = ids[fe[3]];
        // The walk stops at its first match h2, the highest hex on the face. Another
        // hex on it lies between h and h2 and meets h2 first in its own walk: taken, or
        // mirrored (two hexes on the face from the same side). So a face of three or
        // more hexes still abandons this pass, and in a grid's own numbering the walks
        // of faces 1, 3, 5 visit 1 candidate each instead of 1, 2 and 4.
        break;
      }
      opp[f] = match;
      if (match == kInvalidIndex) ++n_boundary;
    }
    face_primary_.set_bits(hf0, open);
  }
  face_primary_.finish();
  edge_primary_.finish();
  n_boundary_faces_ = n_boundary;
  return true;
}

void HexMesh::build_faces_and_edges_general() {
  const std::size_t nh = cells_.size();
  // Half-face matching.
  opposite_.assign(6 * nh, kUnset);
  for (std::size_t h = 0; h < nh; ++h) {
    const HexCell& c = cells_[h];
    for (int f = 0; f < 6; ++f) {
      const std::size_t hf = 6 * h + static_cast<std::size_t>(f);
      // Matched already by a lower hex. A third hex on the same face is caught when
      // that lower hex scans: it finds two partners above it.
      if (opposite_[hf] != kUnset) continue;
      const std::uint32_t a = c[hex::kFaceCorners[f][0]], b = c[hex::kFaceCorners[f][1]];
      const std::uint32_t cc = c[hex::kFaceCorners[f][2]], d = c[hex::kFaceCorners[f][3]];
      std::uint32_t found = kInvalidIndex;
      // A hex sharing this face contains both ends of its diagonal a-cc: intersect
      // the two ascending incidence lists above h (usually one candidate remains).
      const auto ia = vertex_hexes(VertexId(a)), ic = vertex_hexes(VertexId(cc));
      // The lists are short (8 in a grid): a linear skip beats a binary search.
      auto pa_it = ia.begin(), pc_it = ic.begin();
      while (pa_it != ia.end() && *pa_it <= h) ++pa_it;
      while (pc_it != ic.end() && *pc_it <= h) ++pc_it;
      while (pa_it != ia.end() && pc_it != ic.end()) {
        if (*pa_it < *pc_it) {
          ++pa_it;
          continue;
        }
        if (*pc_it < *pa_it) {
          ++pc_it;
          continue;
        }
        const std::uint32_t h2 = *pa_it;
        ++pa_it;
        ++pc_it;
        const HexCell& c2 = cells_[h2];
        const int ca = corner_of(c2, a), ccc = corner_of(c2, cc);
        const int f2 = hex::kDiagonalFace[ca][ccc];
        if (f2 < 0) continue;  // a-cc is an edge or a body diagonal there
        const auto& fc = hex::kFaceCorners[f2];
        const int pa = kCornerInFace[f2][ca];
        const std::uint32_t n1 = c2[fc[(pa + 1) & 3]], n3 = c2[fc[(pa + 3) & 3]];
        if (!((n1 == b && n3 == d) || (n1 == d && n3 == b))) continue;
        const std::size_t hf2 = 6 * static_cast<std::size_t>(h2) + static_cast<std::size_t>(f2);
        if (n1 == b)  // same cyclic order seen from both hexes: one of them is turned inside out
          throw TopologyError(TopologyError::Kind::InconsistentOrientation, static_cast<std::uint32_t>(h),
                              "hexes " + std::to_string(h) + " and " + std::to_string(h2) + " share face (" +
                                  std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(cc) + " " +
                                  std::to_string(d) +
                                  ") with the same orientation: one of them has its nodes in mirrored order");
        if (found != kInvalidIndex || opposite_[hf2] != kUnset)
          throw TopologyError(TopologyError::Kind::FaceOverShared, static_cast<std::uint32_t>(h),
                              "face (" + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(cc) + " " +
                                  std::to_string(d) + ") is used by more than two hexes (hex " + std::to_string(h) +
                                  ", hex " + std::to_string(h2) + " and another)");
        found = static_cast<std::uint32_t>(hf2);
      }
      opposite_[hf] = found;
      if (found != kInvalidIndex) opposite_[found] = static_cast<std::uint32_t>(hf);
    }
  }
  face_primary_.assign(6 * nh);
  n_boundary_faces_ = 0;
  for (std::size_t hf = 0; hf < 6 * nh; ++hf) {
    const std::uint32_t o = opposite_[hf];
    if (o == kInvalidIndex) ++n_boundary_faces_;
    if (o == kInvalidIndex || o > hf) face_primary_.set(hf);
  }
  face_primary_.finish();

  // Edges. A hex first copies the edge ids of every face it shares with a lower
  // hex (the face's corners correspond in reverse cyclic order); an edge left open is
  // looked for in the lower hexes at its endpoints (neighbours across an edge only),
  // and opens a new id when no lower hex has it.
  hex_edge_.assign(12 * nh, kInvalidIndex);
  edge_primary_.assign(12 * nh);
  std::uint32_t next_edge = 0;
  for (std::size_t h = 0; h < nh; ++h) {
    const HexCell& c = cells_[h];
    std::uint32_t* ids = hex_edge_.data() + 12 * h;
    for (int f = 0; f < 6; ++f) {
      const std::uint32_t o = opposite_[6 * h + static_cast<std::size_t>(f)];
      if (o == kInvalidIndex || o / 6 >= h) continue;
      const HexCell& c2 = cells_[o / 6];
      const auto& fc2 = hex::kFaceCorners[o % 6];
      const auto& fe2 = hex::kFaceEdges[o % 6];
      const std::uint32_t* ids2 = hex_edge_.data() + 12 * std::size_t{o / 6};
      const std::uint32_t v0 = c[hex::kFaceCorners[f][0]];
      int p = 0;
      while (c2[fc2[p]] != v0) ++p;
      // Edge i of face f joins corners i, i+1; in the neighbour's face the same two
      // vertices are at p-i and p-i-1 (reverse order), i.e. its edge (p-i-1) mod 4.
      for (int i = 0; i < 4; ++i) ids[hex::kFaceEdges[f][i]] = ids2[fe2[(p - i + 7) & 3]];
    }
    for (int e = 0; e < 12; ++e) {
      if (ids[e] != kInvalidIndex) continue;
      const std::uint32_t a = c[hex::kEdgeCorners[e][0]], b = c[hex::kEdgeCorners[e][1]];
      const auto ia = vertex_hexes(VertexId(a)), ib = vertex_hexes(VertexId(b));
      std::uint32_t id = lower_edge_id(cells_.data(), hex_edge_.data(), ia.data(), ia.data() + ia.size(), ib.data(),
                                       ib.data() + ib.size(), a, b, h);
      if (id == kInvalidIndex) {
        id = next_edge++;
        edge_primary_.set(12 * h + static_cast<std::size_t>(e));
      }
      ids[e] = id;
    }
  }
  edge_primary_.finish();
}

HexPoints HexMesh::hex_points(HexId h) const {
  HexPoints p;
  const HexCell& c = cells_[h.idx()];
  for (int i = 0; i < 8; ++i) p[i] = points_[c[i]];
  return p;
}

std::array<VertexId, 4> HexMesh::face_vertices(HalfFaceId hf) const {
  const HexCell& c = cells_[hex_of(hf).idx()];
  const auto& fc = hex::kFaceCorners[local_face_of(hf)];
  return {VertexId(c[fc[0]]), VertexId(c[fc[1]]), VertexId(c[fc[2]]), VertexId(c[fc[3]])};
}

std::array<VertexId, 2> HexMesh::edge_vertices(EdgeId e) const {
  const HexEdge a = edge_anchor(e);
  const HexCell& c = cells_[a.hex.idx()];
  return {VertexId(c[hex::kEdgeCorners[a.local_edge][0]]), VertexId(c[hex::kEdgeCorners[a.local_edge][1]])};
}

std::vector<FanStep> HexMesh::edge_fan(EdgeId e) const {
  const HexEdge start = edge_anchor(e);
  // Not a structured binding: clang before 16 (the fuzz build's) cannot capture one in a lambda.
  const std::array<VertexId, 2> ends = edge_vertices(e);
  const VertexId va = ends[0], vb = ends[1];
  // Step across half-face `exit` of the current hex; returns the next slot and the
  // local face through which it was entered, or an invalid hex at the boundary.
  auto cross = [&](HalfFaceId exit, int& entered_face) -> HexEdge {
    const std::uint32_t o = opposite_[exit.idx()];
    if (o == kInvalidIndex) return {};
    const HexCell& c2 = cells_[o / 6];
    entered_face = static_cast<int>(o % 6);
    return {HexId(o / 6), hex::edge_between(corner_of(c2, va.idx()), corner_of(c2, vb.idx()))};
  };
  auto other_face = [](int local_edge, int face) {
    return hex::kEdgeFaces[local_edge][0] == face ? hex::kEdgeFaces[local_edge][1] : hex::kEdgeFaces[local_edge][0];
  };
  // Walk backwards (leaving through face 0) to the boundary, or around the cycle.
  HexEdge first = start;
  int first_entry = hex::kEdgeFaces[start.local_edge][1];  // the face "behind" the walk direction
  {
    HexEdge cur = start;
    int leave = hex::kEdgeFaces[start.local_edge][0];
    for (std::size_t guard = 0; guard <= n_hexes(); ++guard) {
      int entered = -1;
      const HexEdge nxt = cross(half_face(cur.hex, leave), entered);
      if (!nxt.hex.is_valid()) {
        first = cur;
        first_entry = leave;  // forward walk leaves through the other face
        break;
      }
      if (nxt == start) break;  // closed cycle: start where we began
      cur = nxt;
      leave = other_face(cur.local_edge, entered);
    }
  }
  std::vector<FanStep> fan;
  HexEdge cur = first;
  int leave = other_face(first.local_edge, first_entry);
  for (std::size_t guard = 0; guard <= n_hexes(); ++guard) {
    fan.push_back({cur.hex, cur.local_edge, half_face(cur.hex, leave)});
    int entered = -1;
    const HexEdge nxt = cross(half_face(cur.hex, leave), entered);
    if (!nxt.hex.is_valid() || nxt == first) break;
    cur = nxt;
    leave = other_face(cur.local_edge, entered);
  }
  return fan;
}

std::size_t HexMesh::edge_valence(EdgeId e) const {
  const auto [va, vb] = edge_vertices(e);
  std::size_t n = 0;
  for (std::uint32_t h : vertex_hexes(va)) {
    const HexCell& c = cells_[h];
    const int cb = corner_of(c, vb.idx());
    if (cb >= 0 && hex::edge_between(corner_of(c, va.idx()), cb) >= 0) ++n;
  }
  return n;
}

bool HexMesh::is_boundary(EdgeId e) const {
  const auto fan = edge_fan(e);
  if (fan.size() != edge_valence(e)) return true;  // several fans: faces open to the outside
  return is_boundary(fan.back().exit);
}

VertexId HexMesh::add_vertex(Vec3 p) {
  points_.push_back(p);
  vertex_attrs_.resize(points_.size());
  // The CSR needs an (empty) row for the new vertex.
  vertex_hex_offsets_.push_back(vertex_hex_offsets_.empty() ? 0 : vertex_hex_offsets_.back());
  if (vertex_hex_offsets_.size() == 1) vertex_hex_offsets_.push_back(0);
  return VertexId(static_cast<std::uint32_t>(points_.size() - 1));
}

std::vector<std::uint32_t> HexMesh::replace_hexes(std::span<const HexId> remove, std::span<const HexCell> add) {
  const std::size_t nh = cells_.size();
  std::vector<char> removed(nh, 0);
  for (HexId h : remove) {
    if (h.idx() >= nh) throw Error("replace_hexes: hex " + std::to_string(h.idx()) + " does not exist");
    removed[h.idx()] = 1;
  }
  std::vector<std::uint32_t> new_of_old(nh, kInvalidIndex), old_of_new;
  old_of_new.reserve(nh + add.size());
  detail::BigVector<HexCell> cells;
  cells.reserve(nh - remove.size() + add.size());
  for (std::size_t h = 0; h < nh; ++h) {
    if (removed[h]) continue;
    new_of_old[h] = static_cast<std::uint32_t>(cells.size());
    old_of_new.push_back(static_cast<std::uint32_t>(h));
    cells.push_back(cells_[h]);
  }
  cells.insert(cells.end(), add.begin(), add.end());
  HexMesh next(points_, std::move(cells));  // validates; throws before *this changes
  next.vertex_attrs_ = vertex_attrs_;
  next.hex_attrs_ = hex_attrs_;
  next.hex_attrs_.gather(old_of_new);
  next.hex_attrs_.resize(next.n_hexes());
  // Kept hexes keep their order, so renumbered faces stay ascending.
  next.side_sets_ = std::move(side_sets_);
  for (SideSet& s : next.side_sets_) {
    std::size_t n = 0;
    for (const HalfFaceId hf : s.faces) {
      const std::uint32_t h = new_of_old[hex_of(hf).idx()];
      if (h != kInvalidIndex) s.faces[n++] = half_face(HexId(h), local_face_of(hf));
    }
    s.faces.resize(n);
  }
  next.node_sets_ = std::move(node_sets_);
  next.block_names_ = std::move(block_names_);
  *this = std::move(next);
  return new_of_old;
}

std::vector<std::uint32_t> HexMesh::remove_unused_vertices() {
  std::vector<std::uint32_t> new_of_old(points_.size(), kInvalidIndex), old_of_new;
  for (const HexCell& c : cells_)
    for (std::uint32_t v : c) new_of_old[v] = 0;
  detail::BigVector<Vec3> pts;
  for (std::size_t v = 0; v < points_.size(); ++v) {
    if (new_of_old[v] == kInvalidIndex) continue;
    new_of_old[v] = static_cast<std::uint32_t>(pts.size());
    old_of_new.push_back(static_cast<std::uint32_t>(v));
    pts.push_back(points_[v]);
  }
  detail::BigVector<HexCell> cells = cells_;
  for (HexCell& c : cells)
    for (std::uint32_t& v : c) v = new_of_old[v];
  AttributeSet hexes = hex_attrs_, verts = vertex_attrs_;
  verts.gather(old_of_new);
  HexMesh next(std::move(pts), std::move(cells));
  next.hex_attrs_ = std::move(hexes);
  next.vertex_attrs_ = std::move(verts);
  next.side_sets_ = std::move(side_sets_);
  next.node_sets_ = std::move(node_sets_);
  next.block_names_ = std::move(block_names_);
  for (NodeSet& s : next.node_sets_) {  // kept vertices keep their order: still ascending
    std::size_t n = 0;
    for (const VertexId v : s.vertices)
      if (new_of_old[v.idx()] != kInvalidIndex) s.vertices[n++] = VertexId(new_of_old[v.idx()]);
    s.vertices.resize(n);
  }
  *this = std::move(next);
  return new_of_old;
}

std::size_t HexMesh::memory_bytes() const {
  return points_.capacity() * sizeof(Vec3) + cells_.capacity() * sizeof(HexCell) + opposite_.capacity() * 4 +
         hex_edge_.capacity() * 4 + vertex_hex_offsets_.capacity() * 4 + vertex_hex_.capacity() * 4 +
         face_primary_.bytes() + edge_primary_.bytes();
}

}  // namespace hexdual

namespace hexdual {

void require_finite_points(const HexMesh& mesh, const std::string& what) {
  const auto pts = mesh.points();
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (!std::isfinite(pts[i].x) || !std::isfinite(pts[i].y) || !std::isfinite(pts[i].z)) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "(%g, %g, %g)", pts[i].x, pts[i].y, pts[i].z);
      throw Error(escape_text(what, 200) + ": point " + std::to_string(i) + " has a non-finite coordinate " + buf);
    }
}

}  // namespace hexdual

namespace hexdual {

void normalise(std::vector<SideSet>& sets) {
  for (SideSet& s : sets) {
    std::sort(s.faces.begin(), s.faces.end());
    s.faces.erase(std::unique(s.faces.begin(), s.faces.end()), s.faces.end());
  }
}

void normalise(std::vector<NodeSet>& sets) {
  for (NodeSet& s : sets) {
    std::sort(s.vertices.begin(), s.vertices.end());
    s.vertices.erase(std::unique(s.vertices.begin(), s.vertices.end()), s.vertices.end());
  }
}

}  // namespace hexdual
