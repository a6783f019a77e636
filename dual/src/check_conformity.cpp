// The conformity checker (conformity.hpp). Both entry points reduce the input to a face
// table (half-face -> face, uses per face) and run the same checks on it:
//   check_conformity: the table comes from the kernel's half-face adjacency;
//   check_cells: from hashing each half-face's 4 ids in a canonical cyclic order, so that
//     faces used three times and same-orientation pairs are counted instead of refused.
// The geometric part hashes boundary vertices into a uniform grid (cell = mean boundary
// edge length) and, for each boundary face, visits the vertices near it: those lying on
// it are hanging nodes or corners of fine faces, and the boundary faces around them are
// the candidates for its fine faces.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_map>

#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/dual/conformity.hpp"

#include "union_find.hpp"

namespace hexdual {

namespace {

/// Union-find with path halving; enough for the checker's component counts.
using UnionFind = detail::MinUnionFind;

// The per-entity arrays are huge-page storage (core/detail/huge_alloc.hpp): a check of
// a 4 M-hex refinement result needs ~0.4 GB of them, whose first touch on fresh pages
// costs more than the checks; released blocks are reused by the next check.
template <class T>
using Big = detail::BigVector<T>;

struct FaceTable {
  detail::BigBuffer<std::uint32_t> face_of_hf;  // per half-face (every slot written)
  Big<std::uint32_t> uses;                      // per face
  Big<std::uint32_t> first_hf;                  // per face
  Big<char> conflict;                           // per face: two uses with the same orientation
};

FaceTable faces_from_mesh(const HexMesh& m) {
  FaceTable t;
  t.face_of_hf.resize(m.n_half_faces());
  t.uses.assign(m.n_faces(), 0);
  t.first_hf.assign(m.n_faces(), kInvalidIndex);
  t.conflict.assign(m.n_faces(), 0);
  // Face ids are the ranks of the primary half-faces (the lower of a pair, or the only
  // one): in one ascending pass a primary takes the next id and the other half-face of a
  // pair copies its partner's, so no rank query is needed (m.face(hf) gives the same).
  std::uint32_t next = 0;
  for (std::uint32_t hf = 0; hf < m.n_half_faces(); ++hf) {
    const HalfFaceId o = m.opposite(HalfFaceId(hf));
    const std::uint32_t f = (!o.is_valid() || o.idx() > hf) ? next++ : t.face_of_hf[o.idx()];
    t.face_of_hf[hf] = f;
    if (t.uses[f]++ == 0) t.first_hf[f] = hf;
  }
  return t;
}

struct FaceKey {
  std::array<std::uint32_t, 4> v;
  friend bool operator==(const FaceKey&, const FaceKey&) = default;
};

std::uint64_t hash_key(const FaceKey& k) {
  std::uint64_t h = (static_cast<std::uint64_t>(k.v[0]) << 32 | k.v[1]) * 0x9e3779b97f4a7c15ull;
  h ^= (static_cast<std::uint64_t>(k.v[2]) << 32 | k.v[3]) * 0xc2b2ae3d27d4eb4full;
  h ^= h >> 31;
  h *= 0xff51afd7ed558ccdull;
  return h ^ (h >> 29);
}

/// The face's cycle started at its lowest id, run in the direction that makes the
/// second id lower than the fourth; `reversed` says whether that direction is the
/// opposite of the half-face's own.
FaceKey canonical_face(std::array<std::uint32_t, 4> q, bool& reversed) {
  int m = 0;
  for (int i = 1; i < 4; ++i)
    if (q[i] < q[m]) m = i;
  std::array<std::uint32_t, 4> r{q[m], q[(m + 1) % 4], q[(m + 2) % 4], q[(m + 3) % 4]};
  reversed = r[1] > r[3];
  if (reversed) std::swap(r[1], r[3]);
  return {r};
}

FaceTable faces_from_cells(std::span<const Vec3> points, std::span<const HexCell> cells) {
  const std::size_t nh = cells.size(), nv = points.size();
  for (std::size_t h = 0; h < nh; ++h) {
    for (int i = 0; i < 8; ++i) {
      if (cells[h][i] >= nv)
        throw TopologyError(TopologyError::Kind::IdOutOfRange, static_cast<std::uint32_t>(h),
                            "hex " + std::to_string(h) + ": vertex id " + std::to_string(cells[h][i]) +
                                " is out of range (" + std::to_string(nv) + " vertices)");
      for (int j = 0; j < i; ++j)
        if (cells[h][i] == cells[h][j])
          throw TopologyError(TopologyError::Kind::RepeatedNode, static_cast<std::uint32_t>(h),
                              "hex " + std::to_string(h) + ": vertex " + std::to_string(cells[h][i]) +
                                  " repeated at corners " + std::to_string(j) + " and " + std::to_string(i));
    }
  }
  FaceTable t;
  t.face_of_hf.resize(6 * nh);
  // Open addressing (linear probing) over face ids; a slot's key is recomputed from
  // the face's first half-face, so the table is 4 bytes a slot.
  std::size_t cap = 16;
  while (cap < 8 * nh) cap <<= 1;
  Big<std::uint32_t> table(cap, kInvalidIndex);
  Big<char> first_reversed;
  auto key_of = [&](std::size_t hf, bool& rev) {
    const HexCell& c = cells[hf / 6];
    const auto& fc = hex::kFaceCorners[hf % 6];
    return canonical_face({c[fc[0]], c[fc[1]], c[fc[2]], c[fc[3]]}, rev);
  };
  for (std::size_t hf = 0; hf < 6 * nh; ++hf) {
    bool rev = false;
    const FaceKey key = key_of(hf, rev);
    std::size_t at = static_cast<std::size_t>(hash_key(key)) & (cap - 1);
    std::uint32_t id = kInvalidIndex;
    while (table[at] != kInvalidIndex) {
      bool other_rev = false;
      if (key_of(t.first_hf[table[at]], other_rev) == key) {
        id = table[at];
        break;
      }
      at = (at + 1) & (cap - 1);
    }
    if (id == kInvalidIndex) {
      id = static_cast<std::uint32_t>(t.uses.size());
      table[at] = id;
      t.uses.push_back(0);
      t.first_hf.push_back(static_cast<std::uint32_t>(hf));
      t.conflict.push_back(0);
      first_reversed.push_back(rev ? 1 : 0);
    } else if ((first_reversed[id] != 0) == rev) {
      t.conflict[id] = 1;  // the same cycle seen from two hexes: one is mirrored
    }
    ++t.uses[id];
    t.face_of_hf[hf] = id;
  }
  return t;
}

// ---- geometry ----

std::array<Vec3, 4> quad_points(std::span<const Vec3> pts, const std::array<std::uint32_t, 4>& q) {
  return {pts[q[0]], pts[q[1]], pts[q[2]], pts[q[3]]};
}

Vec3 bilinear(const std::array<Vec3, 4>& q, double u, double v) {
  return (1 - u) * (1 - v) * q[0] + u * (1 - v) * q[1] + u * v * q[2] + (1 - u) * v * q[3];
}

struct QuadParam {
  double u = 0, v = 0, dist = HUGE_VAL;
};

/// The (u,v) of the point of the bilinear patch q nearest to p, by Gauss-Newton from the
/// centre (exact after one step for parallelograms), and the distance.
QuadParam locate_on_quad(const std::array<Vec3, 4>& q, Vec3 p) {
  double u = 0.5, v = 0.5;
  for (int it = 0; it < 12; ++it) {
    const Vec3 r = bilinear(q, u, v) - p;
    const Vec3 bu = (1 - v) * (q[1] - q[0]) + v * (q[2] - q[3]);
    const Vec3 bv = (1 - u) * (q[3] - q[0]) + u * (q[2] - q[1]);
    const double a = dot(bu, bu), b = dot(bu, bv), c = dot(bv, bv);
    const double det = a * c - b * b;
    if (!(std::fabs(det) > 1e-300)) break;
    const double gu = dot(bu, r), gv = dot(bv, r);
    const double du = -(c * gu - b * gv) / det, dv = -(a * gv - b * gu) / det;
    u = std::clamp(u + du, -0.5, 1.5);
    v = std::clamp(v + dv, -0.5, 1.5);
    if (std::fabs(du) + std::fabs(dv) < 1e-14) break;
  }
  return {u, v, norm(bilinear(q, u, v) - p)};
}

Vec3 quad_normal(const std::array<Vec3, 4>& q) { return cross(q[2] - q[0], q[3] - q[1]); }

constexpr double kParamEps = 1e-6;

/// Uniform hash grid over a set of points.
class PointGrid {
 public:
  PointGrid(std::span<const Vec3> pts, std::span<const std::uint32_t> ids, double cell) {
    for (std::uint32_t i : ids) bb_.add(pts[i]);
    if (bb_.empty()) return;
    double extent = 0;
    for (int a = 0; a < 3; ++a) extent = std::max(extent, bb_.max[a] - bb_.min[a]);
    h_ = cell > 0 ? cell : (extent > 0 ? extent : 1.0);
    if (extent / h_ > double(1 << 20)) h_ = extent / double(1 << 20);  // 21 bits per axis
    std::unordered_map<std::uint64_t, std::uint32_t> slot;
    slot.reserve(ids.size());
    std::vector<std::uint32_t> slot_of(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const auto [it, fresh] = slot.try_emplace(key(pts[ids[k]]), static_cast<std::uint32_t>(slot.size()));
      slot_of[k] = it->second;
    }
    off_.assign(slot.size() + 1, 0);
    for (std::uint32_t s : slot_of) ++off_[s + 1];
    std::partial_sum(off_.begin(), off_.end(), off_.begin());
    items_.resize(ids.size());
    std::vector<std::uint32_t> fill(off_.begin(), off_.end() - 1);
    for (std::size_t k = 0; k < ids.size(); ++k) items_[fill[slot_of[k]]++] = ids[k];
    slot_ = std::move(slot);
  }

  /// Calls fn(id) for every point in the cells overlapping [lo, hi].
  template <class Fn>
  void for_each_near(Vec3 lo, Vec3 hi, Fn&& fn) const {
    if (bb_.empty()) return;
    std::array<std::int64_t, 3> a{}, b{};
    for (int i = 0; i < 3; ++i) {
      a[i] = cell_coord(lo[i], i);
      b[i] = cell_coord(hi[i], i);
    }
    for (std::int64_t z = a[2]; z <= b[2]; ++z)
      for (std::int64_t y = a[1]; y <= b[1]; ++y)
        for (std::int64_t x = a[0]; x <= b[0]; ++x) {
          const auto it = slot_.find(pack(x, y, z));
          if (it == slot_.end()) continue;
          for (std::uint32_t k = off_[it->second]; k < off_[it->second + 1]; ++k) fn(items_[k]);
        }
  }

 private:
  [[nodiscard]] std::int64_t cell_coord(double c, int axis) const {
    const double t = std::floor((c - bb_.min[axis]) / h_);
    if (!(t >= 0)) return 0;  // also NaN: nodes without coordinates (thesis tables) go to cell 0
    return static_cast<std::int64_t>(std::min(t, double((1 << 21) - 1)));
  }
  static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::uint64_t>(x) | (static_cast<std::uint64_t>(y) << 21) | (static_cast<std::uint64_t>(z) << 42);
  }
  [[nodiscard]] std::uint64_t key(Vec3 p) const { return pack(cell_coord(p.x, 0), cell_coord(p.y, 1), cell_coord(p.z, 2)); }

  BoundingBox bb_;
  double h_ = 1;
  std::unordered_map<std::uint64_t, std::uint32_t> slot_;
  std::vector<std::uint32_t> off_, items_;
};

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

/// True when the link edges (previous corner, next corner) of the boundary faces at a
/// vertex form exactly one cycle: the faces make one closed fan.
bool link_is_one_cycle(std::span<const std::array<std::uint32_t, 2>> link) {
  const std::size_t k = link.size();
  if (k < 3) return false;
  // Every link node must meet exactly two link edges.
  std::vector<std::pair<std::uint32_t, int>> deg;
  for (const auto& e : link)
    for (std::uint32_t n : e) {
      auto it = std::find_if(deg.begin(), deg.end(), [&](const auto& d) { return d.first == n; });
      if (it == deg.end()) deg.push_back({n, 1});
      else ++it->second;
    }
  for (const auto& d : deg)
    if (d.second != 2) return false;
  // And the edges must be connected: walk the cycle from edge 0.
  std::vector<char> used(k, 0);
  used[0] = 1;
  std::uint32_t at = link[0][1];
  std::size_t steps = 1;
  while (at != link[0][0]) {
    std::size_t next = k;
    for (std::size_t i = 0; i < k; ++i)
      if (!used[i] && (link[i][0] == at || link[i][1] == at)) {
        next = i;
        break;
      }
    if (next == k) return false;
    used[next] = 1;
    at = link[next][0] == at ? link[next][1] : link[next][0];
    ++steps;
  }
  return steps == k;
}

/// Two positions Verdict would call one: the squared distance at or below kVerdictDblMin.
bool same_position(const Vec3& a, const Vec3& b) {
  const Vec3 d = a - b;
  return dot(d, d) <= kVerdictDblMin;
}

/// Appends the pairs of distinct corners of hex h (points p, vertex ids c) at one position.
/// Two points can be one only if their projections on a direction are within the
/// direction's length times their distance: the test on the 8 projections rejects almost
/// every hex at the cost of 28 subtractions. The direction is oblique so that lattice
/// hexes, whose corners share coordinates, project to distinct values.
void collapsed_pairs(const HexPoints& p, const HexCell& c, std::uint32_t h, std::vector<CollapsedEdge>& out) {
  constexpr Vec3 w{1.0, 0.7548776662466927, 0.5698402909980532};  // 1, 1/r, 1/r^2 (r: the plastic number)
  static const double tol = 2.0 * norm(w) * std::sqrt(kVerdictDblMin);
  std::array<double, 8> x{};
  for (std::size_t i = 0; i < 8; ++i) x[i] = dot(w, p[static_cast<int>(i)]);
  bool near = false;
  for (std::size_t i = 1; i < 8; ++i)
    for (std::size_t j = 0; j < i; ++j) near |= std::fabs(x[i] - x[j]) <= tol;
  if (!near) return;
  for (int i = 1; i < 8; ++i)
    for (int j = 0; j < i; ++j) {
      if (c[i] == c[j] || !same_position(p[i], p[j])) continue;
      const bool edge = hex::kCornerPairEdge[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] >= 0;
      out.push_back({{VertexId(std::min(c[i], c[j])), VertexId(std::max(c[i], c[j]))}, HexId(h), edge});
    }
}

/// Each pair once, with its lowest hex (the pairs were appended in ascending hex order),
/// ascending by pair.
void unique_pairs(std::vector<CollapsedEdge>& v) {
  std::stable_sort(v.begin(), v.end(), [](const CollapsedEdge& a, const CollapsedEdge& b) { return a.vertices < b.vertices; });
  v.erase(std::unique(v.begin(), v.end(), [](const CollapsedEdge& a, const CollapsedEdge& b) { return a.vertices == b.vertices; }),
          v.end());
}

HexPoints points_of(std::span<const Vec3> pts, const HexCell& c) {
  HexPoints p;
  for (int i = 0; i < 8; ++i) p[i] = pts[c[static_cast<std::size_t>(i)]];
  return p;
}

/// The hexes' validity (hex_validity) from `sj` (one per hex) when given, else computed
/// here; with `collapsed`, also the collapsed edges (on the points loaded for the values).
void find_validity(ConformityReport& r, std::span<const Vec3> pts, std::span<const HexCell> cells,
                   std::span<const double> sj, bool collapsed) {
  r.inverted_list.clear();
  r.degenerate_list.clear();
  r.undefined_list.clear();
  std::vector<CollapsedEdge> pairs;
  const std::size_t nh = sj.empty() ? cells.size() : sj.size();
  for (std::size_t h = 0; h < nh; ++h) {
    double value = 0;
    if (!sj.empty()) {
      value = sj[h];
      if (collapsed) collapsed_pairs(points_of(pts, cells[h]), cells[h], static_cast<std::uint32_t>(h), pairs);
    } else {
      const HexPoints p = points_of(pts, cells[h]);
      value = scaled_jacobian(p);
      if (collapsed) collapsed_pairs(p, cells[h], static_cast<std::uint32_t>(h), pairs);
    }
    const HexId id(static_cast<std::uint32_t>(h));
    switch (hex_validity(value)) {
      case HexValidity::Valid: break;
      case HexValidity::Inverted: r.inverted_list.push_back(id); break;
      case HexValidity::Degenerate: r.degenerate_list.push_back(id); break;
      case HexValidity::Undefined: r.undefined_list.push_back(id); break;
    }
  }
  r.inverted = r.inverted_list.size();
  r.degenerate = r.degenerate_list.size();
  r.undefined = r.undefined_list.size();
  if (collapsed) {
    unique_pairs(pairs);
    r.collapsed_edge_list = std::move(pairs);
    r.collapsed_edges = r.collapsed_edge_list.size();
  }
}

/// The contract's "conforming" from the counts.
bool conforming_of(const ConformityReport& r) {
  return r.faces_over_shared == 0 && r.orientation_conflicts == 0 && r.nonmanifold_edges == 0 &&
         r.nonmanifold_vertices == 0 && r.interface_faces == 0 && r.hanging_nodes == 0 && r.boundary_contacts == 0;
}

/// Takes the collapsed edges' vertices out of the hanging nodes and boundary contacts
/// (they are reported as the collapsed edge).
void exclude_collapsed(ConformityReport& r) {
  if (r.collapsed_edge_list.empty()) return;
  std::vector<VertexId> ends;
  for (const CollapsedEdge& e : r.collapsed_edge_list) ends.insert(ends.end(), e.vertices.begin(), e.vertices.end());
  std::sort(ends.begin(), ends.end());
  const auto is_end = [&](VertexId v) { return std::binary_search(ends.begin(), ends.end(), v); };
  std::erase_if(r.hanging_node_list, is_end);
  std::erase_if(r.boundary_contact_list, is_end);
  r.hanging_nodes = r.hanging_node_list.size();
  r.boundary_contacts = r.boundary_contact_list.size();
  r.conforming = conforming_of(r);
}

/// The checks of run_checks, as steps over one set of cells: each step reads the
/// surface the ones before it built and fills its part of the report `r_`.
class ConformityCheck {
 public:
  ConformityCheck(std::span<const Vec3> pts, std::span<const HexCell> cells, const FaceTable& ft)
      : pts_(pts), cells_(cells), ft_(ft), nv_(pts.size()) {
    r_.hexes = cells.size();
    r_.vertices = pts.size();
  }

  ConformityReport run(bool validity) {
    check_face_sharing();
    if (validity) find_validity(r_, pts_, cells_, {}, true);
    build_boundary_surface();
    check_boundary_manifold();
    find_interfaces();
    record_interfaces();
    check_domain_boundary();
    find_dangling_chords();
    r_.conforming = conforming_of(r_);
    exclude_collapsed(r_);
    return std::move(r_);
  }

 private:
  struct EdgeUse {
    std::uint32_t all = 0, domain = 0;
  };

  /// The corners of half-face hf, counter-clockwise seen from outside its hex.
  [[nodiscard]] std::array<std::uint32_t, 4> corners(std::uint32_t hf) const {
    const HexCell& c = cells_[hf / 6];
    const auto& fc = hex::kFaceCorners[hf % 6];
    return std::array<std::uint32_t, 4>{c[fc[0]], c[fc[1]], c[fc[2]], c[fc[3]]};
  }

  /// Faces used by three or more hexes, and faces two hexes see with one orientation:
  /// their lists (by their first half-face, ascending) and counts.
  void check_face_sharing() {
    const std::size_t nf = ft_.uses.size();
    for (std::uint32_t f = 0; f < nf; ++f) {
      if (ft_.uses[f] >= 3) r_.over_shared_list.push_back(HalfFaceId(ft_.first_hf[f]));
      else if (ft_.uses[f] == 2 && ft_.conflict[f]) r_.orientation_conflict_list.push_back(HalfFaceId(ft_.first_hf[f]));
    }
    std::sort(r_.over_shared_list.begin(), r_.over_shared_list.end());
    std::sort(r_.orientation_conflict_list.begin(), r_.orientation_conflict_list.end());
    r_.faces_over_shared = r_.over_shared_list.size();
    r_.orientation_conflicts = r_.orientation_conflict_list.size();
  }

  /// bf_: the boundary half-faces (faces used once), ascending; vertex -> boundary faces
  /// (CSR vb_off_ / vb_, indices into bf_) with each corner's link edge (link_); bverts_:
  /// the vertices on the boundary, ascending; bedges_: the boundary edges with their use
  /// counts; edge_len_sum_: their lengths summed.
  void build_boundary_surface() {
    const std::size_t nh = cells_.size();
    for (std::uint32_t hf = 0; hf < 6 * nh; ++hf)
      if (ft_.uses[ft_.face_of_hf[hf]] == 1) bf_.push_back(hf);
    r_.boundary_faces = bf_.size();
    vb_off_.assign(nv_ + 1, 0);
    for (std::uint32_t hf : bf_)
      for (std::uint32_t v : corners(hf)) ++vb_off_[v + 1];
    std::partial_sum(vb_off_.begin(), vb_off_.end(), vb_off_.begin());
    vb_.resize(vb_off_[nv_]);
    link_.resize(vb_off_[nv_]);
    std::vector<std::uint32_t> fill(vb_off_.begin(), vb_off_.end() - 1);
    for (std::uint32_t i = 0; i < bf_.size(); ++i) {
      const auto q = corners(bf_[i]);
      for (int k = 0; k < 4; ++k) {
        const std::uint32_t slot = fill[q[k]]++;
        vb_[slot] = i;
        link_[slot] = {q[(k + 3) % 4], q[(k + 1) % 4]};
      }
    }
    for (std::uint32_t v = 0; v < nv_; ++v)
      if (vb_off_[v + 1] > vb_off_[v]) bverts_.push_back(v);
    bedges_.reserve(2 * bf_.size());
    for (std::uint32_t hf : bf_) {
      const auto q = corners(hf);
      for (int k = 0; k < 4; ++k) {
        EdgeUse& e = bedges_[edge_key(q[k], q[(k + 1) % 4])];
        if (e.all++ == 0) edge_len_sum_ += norm(pts_[q[k]] - pts_[q[(k + 1) % 4]]);
      }
    }
  }

  /// The boundary's non-manifold edges (not in exactly two boundary faces) and vertices
  /// (whose link is not one cycle), its Euler characteristic and components.
  void check_boundary_manifold() {
    for (const auto& [key, use] : bedges_)
      if (use.all != 2)
        r_.nonmanifold_edge_list.push_back(
            {VertexId(static_cast<std::uint32_t>(key >> 32)), VertexId(static_cast<std::uint32_t>(key & 0xffffffffu))});
    std::sort(r_.nonmanifold_edge_list.begin(), r_.nonmanifold_edge_list.end(),
              [](const auto& a, const auto& b) { return a[0] != b[0] ? a[0] < b[0] : a[1] < b[1]; });
    r_.nonmanifold_edges = r_.nonmanifold_edge_list.size();
    for (std::uint32_t v : bverts_)
      if (!link_is_one_cycle(std::span(link_).subspan(vb_off_[v], vb_off_[v + 1] - vb_off_[v])))
        r_.nonmanifold_vertex_list.push_back(VertexId(v));
    r_.nonmanifold_vertices = r_.nonmanifold_vertex_list.size();
    r_.boundary_euler = static_cast<std::int64_t>(bverts_.size()) - static_cast<std::int64_t>(bedges_.size()) +
                        static_cast<std::int64_t>(bf_.size());
    UnionFind uf(nv_);
    for (std::uint32_t hf : bf_) {
      const auto q = corners(hf);
      for (int k = 1; k < 4; ++k) uf.unite(q[0], q[k]);
    }
    for (std::uint32_t v : bverts_) r_.boundary_components += uf.find(v) == v ? 1 : 0;
  }

  /// One boundary face F (bf_[i]) seen from the vertices near it.
  struct FaceView {
    std::array<std::uint32_t, 4> ids;
    std::array<Vec3, 4> q;
    Vec3 lo, hi, normal;
    double tol = 0;
  };

  [[nodiscard]] FaceView view_of(std::uint32_t i) const {
    FaceView f;
    f.ids = corners(bf_[i]);
    f.q = quad_points(pts_, f.ids);
    double longest = 0;
    f.lo = f.q[0];
    f.hi = f.q[0];
    for (int k = 0; k < 4; ++k) {
      longest = std::max(longest, norm(f.q[(k + 1) % 4] - f.q[k]));
      for (int a = 0; a < 3; ++a) {
        f.lo[a] = std::min(f.lo[a], f.q[k][a]);
        f.hi[a] = std::max(f.hi[a], f.q[k][a]);
      }
    }
    f.tol = 1e-6 * longest;
    for (int a = 0; a < 3; ++a) {
      f.lo[a] -= f.tol;
      f.hi[a] += f.tol;
    }
    f.normal = quad_normal(f.q);
    return f;
  }

  /// Where vertex w lies on F: -1 not on it, 0 a corner position, 1 an edge, 2 inside;
  /// (u, v) its parameters on F.
  int where(const FaceView& f, std::uint32_t w, double& u, double& v) const {
    for (int k = 0; k < 4; ++k)
      if (f.ids[k] == w || same_position(f.q[k], pts_[w])) {  // a corner, or at a corner's position
        u = (k == 1 || k == 2) ? 1 : 0;
        v = (k >= 2) ? 1 : 0;
        return 0;
      }
    const QuadParam p = locate_on_quad(f.q, pts_[w]);
    u = p.u;
    v = p.v;
    if (!(p.dist <= f.tol) || u < -kParamEps || u > 1 + kParamEps || v < -kParamEps || v > 1 + kParamEps) return -1;
    const bool on_u = std::fabs(u) <= kParamEps || std::fabs(u - 1) <= kParamEps;
    const bool on_v = std::fabs(v) <= kParamEps || std::fabs(v - 1) <= kParamEps;
    return on_u && on_v ? 0 : (on_u || on_v ? 1 : 2);
  }

  /// The k x k pattern (k = 1, 2, 3) that the fine faces' (u, v) corners make on F, each
  /// fine face one cell of the lattice; 0 when they make none.
  [[nodiscard]] static int fine_pattern(const std::vector<std::array<double, 8>>& fine_uv) {
    const std::size_t n = fine_uv.size();
    const int k = n == 1 ? 1 : n == 4 ? 2 : n == 9 ? 3 : 0;
    if (k == 0) return 0;
    std::vector<char> cell_used(static_cast<std::size_t>(k * k), 0);
    for (const auto& uv : fine_uv) {
      std::array<int, 8> c{};
      for (int j = 0; j < 8; ++j) {
        const double x = uv[j] * k;
        c[j] = static_cast<int>(std::lround(x));
        if (std::fabs(x - c[j]) > 1e-4) return 0;
      }
      const int iu = std::min({c[0], c[2], c[4], c[6]}), iv = std::min({c[1], c[3], c[5], c[7]});
      int mask = 0;
      for (int j = 0; j < 4; ++j) {
        const int du = c[2 * j] - iu, dv = c[2 * j + 1] - iv;
        if (du < 0 || du > 1 || dv < 0 || dv > 1) return 0;
        mask |= 1 << (du + 2 * dv);
      }
      if (mask != 15 || iu < 0 || iv < 0 || iu >= k || iv >= k) return 0;
      char& used = cell_used[static_cast<std::size_t>(iu + k * iv)];
      if (used) return 0;
      used = 1;
    }
    return k;
  }

  /// Non-conforming interfaces: for every boundary face F, the boundary vertices on it
  /// (on an edge or inside: a hanging node when one of its faces faces F, else a boundary
  /// contact, into hanging_) and the boundary faces facing F with all corners on it (its
  /// fine faces): a 1x1, 2x2 or 3x3 pattern is a pairing (matched_), anything else an
  /// unmatched interface; a facing face that only touches F's inside is a partial overlap.
  void find_interfaces() {
    interface_.assign(bf_.size(), 0);
    matched_.assign(bf_.size(), 0);
    unmatched_.assign(bf_.size(), 0);
    hanging_.assign(nv_, 0);
    const double cell = bedges_.empty() ? 0.0 : edge_len_sum_ / static_cast<double>(bedges_.size());
    const PointGrid grid(pts_, bverts_, cell);
    std::vector<std::uint32_t> cand_vertices, cand_faces, fine, inside_vertices;
    std::vector<std::array<double, 8>> fine_uv;
    for (std::uint32_t i = 0; i < bf_.size(); ++i) {
      const FaceView f = view_of(i);
      cand_vertices.clear();
      inside_vertices.clear();
      grid.for_each_near(f.lo, f.hi, [&](std::uint32_t w) {
        if (w == f.ids[0] || w == f.ids[1] || w == f.ids[2] || w == f.ids[3]) return;
        // The patch lies in its corners' box, so a vertex outside the box grown by the
        // tolerance cannot be on it: the cheap test spares the Newton solve.
        const Vec3& pw = pts_[w];
        if (pw.x < f.lo.x || pw.x > f.hi.x || pw.y < f.lo.y || pw.y > f.hi.y || pw.z < f.lo.z || pw.z > f.hi.z) return;
        double u = 0, v = 0;
        const int at = where(f, w, u, v);
        if (at < 0) return;
        if (at >= 1) {
          // A hanging node has a boundary face facing F (a fine face of an interface, or a
          // side of a partial overlap); a vertex none of whose faces faces F is where the
          // boundary touches (or crosses) itself.
          bool facing = false;
          for (std::uint32_t s = vb_off_[w]; s < vb_off_[w + 1] && !facing; ++s)
            facing = vb_[s] != i && dot(f.normal, quad_normal(quad_points(pts_, corners(bf_[vb_[s]])))) < 0;
          hanging_[w] |= facing ? 1 : 2;
        }
        if (at == 2) inside_vertices.push_back(w);
        cand_vertices.push_back(w);
      });
      if (cand_vertices.empty()) continue;
      cand_faces.clear();
      for (std::uint32_t w : cand_vertices)
        for (std::uint32_t s = vb_off_[w]; s < vb_off_[w + 1]; ++s)
          if (vb_[s] != i) cand_faces.push_back(vb_[s]);
      std::sort(cand_faces.begin(), cand_faces.end());
      cand_faces.erase(std::unique(cand_faces.begin(), cand_faces.end()), cand_faces.end());
      fine.clear();
      fine_uv.clear();
      bool partial = false;
      for (std::uint32_t g : cand_faces) {
        const auto gids = corners(bf_[g]);
        if (dot(f.normal, quad_normal(quad_points(pts_, gids))) >= 0) continue;  // not facing F
        std::array<double, 8> uv{};
        bool all_on = true, touches_inside = false;
        for (int k = 0; k < 4; ++k) {
          if (where(f, gids[k], uv[2 * k], uv[2 * k + 1]) < 0) all_on = false;
          if (std::find(inside_vertices.begin(), inside_vertices.end(), gids[k]) != inside_vertices.end())
            touches_inside = true;
        }
        if (all_on) {
          fine.push_back(g);
          fine_uv.push_back(uv);
        } else if (touches_inside) {
          partial = true;
          interface_[g] = 1;
          unmatched_[g] = 1;
        }
      }
      if (partial) {
        interface_[i] = 1;
        unmatched_[i] = 1;
      }
      if (fine.empty()) continue;
      record_pairing(i, fine, fine_pattern(fine_uv));
    }
  }

  /// F (bf_[i]) and its fine faces are an interface; with a pattern k > 0 they are matched
  /// and their pairing recorded (a coincident pair once, by its lower half-face).
  void record_pairing(std::uint32_t i, const std::vector<std::uint32_t>& fine, int k) {
    interface_[i] = 1;
    for (std::uint32_t g : fine) interface_[g] = 1;
    if (k > 0) {
      matched_[i] = 1;
      for (std::uint32_t g : fine) matched_[g] = 1;
    }
    if (k == 1 && bf_[fine[0]] < bf_[i]) return;  // a coincident pair is recorded once
    FacePairing p;
    p.coarse = HalfFaceId(bf_[i]);
    p.pattern = k;
    for (std::uint32_t g : fine) p.fine.push_back(HalfFaceId(bf_[g]));
    std::sort(p.fine.begin(), p.fine.end());
    if (p.pattern == 1) ++r_.coincident_pairs;
    if (p.pattern == 2) ++r_.patterns_2x2;
    if (p.pattern == 3) ++r_.patterns_3x3;
    r_.pairings.push_back(std::move(p));
  }

  /// The counts and lists of the interfaces: interface faces, the unmatched ones, hanging
  /// nodes and boundary contacts (ascending).
  void record_interfaces() {
    for (std::uint32_t i = 0; i < bf_.size(); ++i) {
      r_.interface_faces += interface_[i] ? 1 : 0;
      if (interface_[i] && (unmatched_[i] || !matched_[i])) r_.unmatched_list.push_back(HalfFaceId(bf_[i]));
    }
    r_.unmatched_faces = r_.unmatched_list.size();
    for (std::uint32_t v = 0; v < nv_; ++v) {
      if (hanging_[v] & 1) r_.hanging_node_list.push_back(VertexId(v));
      else if (hanging_[v]) r_.boundary_contact_list.push_back(VertexId(v));
    }
    r_.hanging_nodes = r_.hanging_node_list.size();
    r_.boundary_contacts = r_.boundary_contact_list.size();
  }

  /// The domain boundary (the boundary faces that are not interfaces): its Euler
  /// characteristic and components.
  void check_domain_boundary() {
    Big<char> dv(nv_, 0);
    UnionFind uf(nv_);
    std::int64_t faces = 0;
    for (std::uint32_t i = 0; i < bf_.size(); ++i) {
      if (interface_[i]) continue;
      ++faces;
      const auto q = corners(bf_[i]);
      for (int k = 0; k < 4; ++k) {
        dv[q[k]] = 1;
        uf.unite(q[0], q[k]);
        ++bedges_[edge_key(q[k], q[(k + 1) % 4])].domain;
      }
    }
    std::int64_t verts = 0, edges = 0;
    for (std::uint32_t v = 0; v < nv_; ++v)
      if (dv[v]) {
        ++verts;
        r_.domain_boundary_components += uf.find(v) == v ? 1 : 0;
      }
    for (const auto& [key, use] : bedges_) edges += use.domain > 0 ? 1 : 0;
    r_.domain_boundary_euler = verts - edges + faces;
  }

  /// The chords (classes of faces under "opposite in a hex"), and the dangling ones: those
  /// with an end on an interface face, each once, by its first such face.
  void find_dangling_chords() {
    const std::size_t nf = ft_.uses.size(), nh = cells_.size();
    UnionFind uf(nf);
    for (std::size_t h = 0; h < nh; ++h)
      for (int a = 0; a < 3; ++a) uf.unite(ft_.face_of_hf[6 * h + 2 * a], ft_.face_of_hf[6 * h + 2 * a + 1]);
    Big<char> dangling(nf, 0);
    for (std::uint32_t f = 0; f < nf; ++f) r_.chords += uf.find(f) == f ? 1 : 0;
    for (std::uint32_t i = 0; i < bf_.size(); ++i) {
      if (!interface_[i]) continue;
      const std::uint32_t root = uf.find(ft_.face_of_hf[bf_[i]]);
      if (dangling[root]) continue;
      dangling[root] = 1;
      r_.dangling_chord_ends.push_back(HalfFaceId(bf_[i]));
    }
    r_.dangling_chords = r_.dangling_chord_ends.size();
  }

  std::span<const Vec3> pts_;
  std::span<const HexCell> cells_;
  const FaceTable& ft_;
  const std::size_t nv_;
  ConformityReport r_;
  std::vector<std::uint32_t> bf_;      // boundary half-faces, ascending
  Big<std::uint32_t> vb_off_;          // vertex -> boundary faces (CSR offsets)
  std::vector<std::uint32_t> vb_;      // boundary-face indices into bf_
  std::vector<std::array<std::uint32_t, 2>> link_;
  std::vector<std::uint32_t> bverts_;
  std::unordered_map<std::uint64_t, EdgeUse> bedges_;
  double edge_len_sum_ = 0;
  std::vector<char> interface_, matched_, unmatched_;
  Big<char> hanging_;  // bit 0: a hanging node on some face, bit 1: a boundary contact
};

/// All checks; the hexes' validity (computed here) only with `validity`.
ConformityReport run_checks(std::span<const Vec3> pts, std::span<const HexCell> cells, const FaceTable& ft,
                            bool validity = true) {
  return ConformityCheck(pts, cells, ft).run(validity);
}

}  // namespace

ConformityReport check_conformity(const HexMesh& mesh) {
  return run_checks(mesh.points(), mesh.cells(), faces_from_mesh(mesh));
}

ConformityReport check_conformity(const HexMesh& mesh, std::span<const double> scaled_jacobians) {
  ConformityReport r = check_conformity_topology(mesh);
  record_validity(r, mesh, scaled_jacobians);
  return r;
}

ConformityReport check_conformity_topology(const HexMesh& mesh) {
  return run_checks(mesh.points(), mesh.cells(), faces_from_mesh(mesh), false);
}

void record_validity(ConformityReport& r, std::span<const double> scaled_jacobians) {
  if (scaled_jacobians.size() != r.hexes)
    throw Error("check_conformity: " + std::to_string(scaled_jacobians.size()) + " scaled Jacobians for " +
                std::to_string(r.hexes) + " hexes");
  find_validity(r, {}, {}, scaled_jacobians, false);
}

void record_validity(ConformityReport& r, const HexMesh& mesh, std::span<const double> scaled_jacobians) {
  if (scaled_jacobians.size() != r.hexes || mesh.n_hexes() != r.hexes)
    throw Error("check_conformity: " + std::to_string(scaled_jacobians.size()) + " scaled Jacobians and " +
                std::to_string(mesh.n_hexes()) + " hexes for a report of " + std::to_string(r.hexes) + " hexes");
  find_validity(r, mesh.points(), mesh.cells(), scaled_jacobians, true);
  exclude_collapsed(r);
}

ConformityReport check_cells(std::span<const Vec3> points, std::span<const HexCell> cells) {
  return run_checks(points, cells, faces_from_cells(points, cells));
}

}  // namespace hexdual
