// Building the half-face kernel in linear time.
//
// 1. vertex -> hex incidence by counting sort (hex ids come out ascending);
// 2. half-face matching: a face of hex h is looked for only in hexes h2 > h that
//    contain its first corner, so each pair is found once, by its lower hex;
// 3. edges: a hex-local edge takes the id of the same edge in a lower hex if one
//    exists (found first through the two face neighbours, else through the incidence
//    of one endpoint); otherwise the slot is primary and opens a new id.
#include "hexdual/core/hex_mesh.hpp"

#include <algorithm>
#include <numeric>
#include <string>

#include "hexdual/core/error.hpp"

namespace hexdual {

namespace {

constexpr std::uint32_t kUnset = kInvalidIndex - 1;

std::string cell_str(const HexCell& c) {
  std::string s = "(";
  for (int i = 0; i < 8; ++i) s += (i ? " " : "") + std::to_string(c[i]);
  return s + ")";
}

int corner_of(const HexCell& c, std::uint32_t v) {
  for (int i = 0; i < 8; ++i)
    if (c[i] == v) return i;
  return -1;
}

}  // namespace

HexMesh::HexMesh(std::vector<Vec3> points, std::vector<HexCell> cells)
    : points_(std::move(points)), cells_(std::move(cells)) {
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

  // Validate ids and repeated nodes.
  for (std::size_t h = 0; h < nh; ++h) {
    const HexCell& c = cells_[h];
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

  // 1. Vertex -> hex CSR.
  vertex_hex_offsets_.assign(nv + 1, 0);
  for (const HexCell& c : cells_)
    for (std::uint32_t v : c) ++vertex_hex_offsets_[v + 1];
  std::partial_sum(vertex_hex_offsets_.begin(), vertex_hex_offsets_.end(), vertex_hex_offsets_.begin());
  vertex_hex_.resize(8 * nh);
  {
    std::vector<std::uint32_t> fill(vertex_hex_offsets_.begin(), vertex_hex_offsets_.end() - 1);
    for (std::size_t h = 0; h < nh; ++h)
      for (std::uint32_t v : cells_[h]) vertex_hex_[fill[v]++] = static_cast<std::uint32_t>(h);
  }

  // 2. Half-face matching.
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
        const int pa = hex::corner_in_face(f2, ca);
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

  // 3. Edges. A hex first copies the edge ids of every face it shares with a lower
  // hex (the face's corners correspond in reverse cyclic order); an edge left open is
  // looked for in the lower hexes at one endpoint (neighbours across an edge only),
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
      std::uint32_t id = kInvalidIndex;
      // Lower hexes holding both endpoints: merge the two ascending incidence lists.
      const auto ia = vertex_hexes(VertexId(a)), ib = vertex_hexes(VertexId(b));
      for (auto pa_it = ia.begin(), pb_it = ib.begin();
           pa_it != ia.end() && pb_it != ib.end() && *pa_it < h && *pb_it < h;) {
        if (*pa_it < *pb_it) {
          ++pa_it;
        } else if (*pb_it < *pa_it) {
          ++pb_it;
        } else {
          const std::uint32_t h2 = *pa_it;
          const HexCell& c2 = cells_[h2];
          const int e2 = hex::kCornerPairEdge[corner_of(c2, a)][corner_of(c2, b)];
          if (e2 >= 0) {
            id = hex_edge_[12 * std::size_t{h2} + static_cast<std::size_t>(e2)];
            break;
          }
          ++pa_it;
          ++pb_it;
        }
      }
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

FaceId HexMesh::face(HalfFaceId hf) const {
  const std::uint32_t o = opposite_[hf.idx()];
  const std::uint32_t primary = (o == kInvalidIndex || o > hf.idx()) ? hf.idx() : o;
  return FaceId(face_primary_.rank(primary));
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
  std::vector<HexCell> cells;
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
  *this = std::move(next);
  return new_of_old;
}

std::vector<std::uint32_t> HexMesh::remove_unused_vertices() {
  std::vector<std::uint32_t> new_of_old(points_.size(), kInvalidIndex), old_of_new;
  for (const HexCell& c : cells_)
    for (std::uint32_t v : c) new_of_old[v] = 0;
  std::vector<Vec3> pts;
  for (std::size_t v = 0; v < points_.size(); ++v) {
    if (new_of_old[v] == kInvalidIndex) continue;
    new_of_old[v] = static_cast<std::uint32_t>(pts.size());
    old_of_new.push_back(static_cast<std::uint32_t>(v));
    pts.push_back(points_[v]);
  }
  std::vector<HexCell> cells = cells_;
  for (HexCell& c : cells)
    for (std::uint32_t& v : c) v = new_of_old[v];
  AttributeSet hexes = hex_attrs_, verts = vertex_attrs_;
  verts.gather(old_of_new);
  HexMesh next(std::move(pts), std::move(cells));
  next.hex_attrs_ = std::move(hexes);
  next.vertex_attrs_ = std::move(verts);
  *this = std::move(next);
  return new_of_old;
}

std::size_t HexMesh::memory_bytes() const {
  return points_.capacity() * sizeof(Vec3) + cells_.capacity() * sizeof(HexCell) + opposite_.capacity() * 4 +
         hex_edge_.capacity() * 4 + vertex_hex_offsets_.capacity() * 4 + vertex_hex_.capacity() * 4 +
         face_primary_.bytes() + edge_primary_.bytes();
}

}  // namespace hexdual
