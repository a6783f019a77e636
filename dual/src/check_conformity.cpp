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

/// All checks; the hexes' validity (computed here) only with `validity`.
ConformityReport run_checks(std::span<const Vec3> pts, std::span<const HexCell> cells, const FaceTable& ft,
                            bool validity = true) {
  ConformityReport r;
  const std::size_t nh = cells.size(), nv = pts.size(), nf = ft.uses.size();
  r.hexes = nh;
  r.vertices = nv;

  // ---- face sharing ----
  for (std::uint32_t f = 0; f < nf; ++f) {
    if (ft.uses[f] >= 3) r.over_shared_list.push_back(HalfFaceId(ft.first_hf[f]));
    else if (ft.uses[f] == 2 && ft.conflict[f]) r.orientation_conflict_list.push_back(HalfFaceId(ft.first_hf[f]));
  }
  std::sort(r.over_shared_list.begin(), r.over_shared_list.end());
  std::sort(r.orientation_conflict_list.begin(), r.orientation_conflict_list.end());
  r.faces_over_shared = r.over_shared_list.size();
  r.orientation_conflicts = r.orientation_conflict_list.size();

  // ---- the hexes' validity and collapsed edges ----
  if (validity) find_validity(r, pts, cells, {}, true);

  // ---- the boundary surface ----
  std::vector<std::uint32_t> bf;  // boundary half-faces, ascending
  for (std::uint32_t hf = 0; hf < 6 * nh; ++hf)
    if (ft.uses[ft.face_of_hf[hf]] == 1) bf.push_back(hf);
  r.boundary_faces = bf.size();
  auto corners = [&](std::uint32_t hf) {
    const HexCell& c = cells[hf / 6];
    const auto& fc = hex::kFaceCorners[hf % 6];
    return std::array<std::uint32_t, 4>{c[fc[0]], c[fc[1]], c[fc[2]], c[fc[3]]};
  };

  // vertex -> boundary faces (CSR), used for links and candidates
  Big<std::uint32_t> vb_off(nv + 1, 0);
  for (std::uint32_t hf : bf)
    for (std::uint32_t v : corners(hf)) ++vb_off[v + 1];
  std::partial_sum(vb_off.begin(), vb_off.end(), vb_off.begin());
  std::vector<std::uint32_t> vb(vb_off[nv]);  // boundary-face indices into bf
  std::vector<std::array<std::uint32_t, 2>> link(vb_off[nv]);
  {
    std::vector<std::uint32_t> fill(vb_off.begin(), vb_off.end() - 1);
    for (std::uint32_t i = 0; i < bf.size(); ++i) {
      const auto q = corners(bf[i]);
      for (int k = 0; k < 4; ++k) {
        const std::uint32_t slot = fill[q[k]]++;
        vb[slot] = i;
        link[slot] = {q[(k + 3) % 4], q[(k + 1) % 4]};
      }
    }
  }
  std::vector<std::uint32_t> bverts;
  for (std::uint32_t v = 0; v < nv; ++v)
    if (vb_off[v + 1] > vb_off[v]) bverts.push_back(v);

  struct EdgeUse {
    std::uint32_t all = 0, domain = 0;
  };
  std::unordered_map<std::uint64_t, EdgeUse> bedges;
  bedges.reserve(2 * bf.size());
  double edge_len_sum = 0;
  for (std::uint32_t hf : bf) {
    const auto q = corners(hf);
    for (int k = 0; k < 4; ++k) {
      EdgeUse& e = bedges[edge_key(q[k], q[(k + 1) % 4])];
      if (e.all++ == 0) edge_len_sum += norm(pts[q[k]] - pts[q[(k + 1) % 4]]);
    }
  }
  for (const auto& [key, use] : bedges)
    if (use.all != 2)
      r.nonmanifold_edge_list.push_back(
          {VertexId(static_cast<std::uint32_t>(key >> 32)), VertexId(static_cast<std::uint32_t>(key & 0xffffffffu))});
  std::sort(r.nonmanifold_edge_list.begin(), r.nonmanifold_edge_list.end(),
            [](const auto& a, const auto& b) { return a[0] != b[0] ? a[0] < b[0] : a[1] < b[1]; });
  r.nonmanifold_edges = r.nonmanifold_edge_list.size();
  for (std::uint32_t v : bverts)
    if (!link_is_one_cycle(std::span(link).subspan(vb_off[v], vb_off[v + 1] - vb_off[v])))
      r.nonmanifold_vertex_list.push_back(VertexId(v));
  r.nonmanifold_vertices = r.nonmanifold_vertex_list.size();

  r.boundary_euler = static_cast<std::int64_t>(bverts.size()) - static_cast<std::int64_t>(bedges.size()) +
                     static_cast<std::int64_t>(bf.size());
  {
    UnionFind uf(nv);
    for (std::uint32_t hf : bf) {
      const auto q = corners(hf);
      for (int k = 1; k < 4; ++k) uf.unite(q[0], q[k]);
    }
    for (std::uint32_t v : bverts) r.boundary_components += uf.find(v) == v ? 1 : 0;
  }

  // ---- non-conforming interfaces ----
  std::vector<char> interface(bf.size(), 0), matched(bf.size(), 0), unmatched(bf.size(), 0);
  Big<char> hanging(nv, 0);  // bit 0: a hanging node on some face, bit 1: a boundary contact
  const double cell = bedges.empty() ? 0.0 : edge_len_sum / static_cast<double>(bedges.size());
  const PointGrid grid(pts, bverts, cell);
  std::vector<std::uint32_t> cand_vertices, cand_faces;
  std::vector<std::uint32_t> fine;
  std::vector<std::array<double, 8>> fine_uv;
  for (std::uint32_t i = 0; i < bf.size(); ++i) {
    const auto ids = corners(bf[i]);
    const auto q = quad_points(pts, ids);
    double longest = 0;
    Vec3 lo = q[0], hi = q[0];
    for (int k = 0; k < 4; ++k) {
      longest = std::max(longest, norm(q[(k + 1) % 4] - q[k]));
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], q[k][a]);
        hi[a] = std::max(hi[a], q[k][a]);
      }
    }
    const double tol = 1e-6 * longest;
    for (int a = 0; a < 3; ++a) {
      lo[a] -= tol;
      hi[a] += tol;
    }
    const Vec3 nF = quad_normal(q);
    // Where a vertex w lies on F: -1 not on it, 0 a corner position, 1 an edge, 2 inside.
    auto where = [&](std::uint32_t w, double& u, double& v) {
      for (int k = 0; k < 4; ++k)
        if (ids[k] == w || same_position(q[k], pts[w])) {  // a corner, or at a corner's position
          u = (k == 1 || k == 2) ? 1 : 0;
          v = (k >= 2) ? 1 : 0;
          return 0;
        }
      const QuadParam p = locate_on_quad(q, pts[w]);
      u = p.u;
      v = p.v;
      if (!(p.dist <= tol) || u < -kParamEps || u > 1 + kParamEps || v < -kParamEps || v > 1 + kParamEps) return -1;
      const bool on_u = std::fabs(u) <= kParamEps || std::fabs(u - 1) <= kParamEps;
      const bool on_v = std::fabs(v) <= kParamEps || std::fabs(v - 1) <= kParamEps;
      return on_u && on_v ? 0 : (on_u || on_v ? 1 : 2);
    };
    cand_vertices.clear();
    std::vector<std::uint32_t> inside_vertices;
    grid.for_each_near(lo, hi, [&](std::uint32_t w) {
      if (w == ids[0] || w == ids[1] || w == ids[2] || w == ids[3]) return;
      // The patch lies in its corners' box, so a vertex outside the box grown by the
      // tolerance cannot be on it: the cheap test spares the Newton solve.
      const Vec3& pw = pts[w];
      if (pw.x < lo.x || pw.x > hi.x || pw.y < lo.y || pw.y > hi.y || pw.z < lo.z || pw.z > hi.z) return;
      double u = 0, v = 0;
      const int at = where(w, u, v);
      if (at < 0) return;
      if (at >= 1) {
        // A hanging node has a boundary face facing F (a fine face of an interface, or a
        // side of a partial overlap); a vertex none of whose faces faces F is where the
        // boundary touches (or crosses) itself.
        bool facing = false;
        for (std::uint32_t s = vb_off[w]; s < vb_off[w + 1] && !facing; ++s)
          facing = vb[s] != i && dot(nF, quad_normal(quad_points(pts, corners(bf[vb[s]])))) < 0;
        hanging[w] |= facing ? 1 : 2;
      }
      if (at == 2) inside_vertices.push_back(w);
      cand_vertices.push_back(w);
    });
    if (cand_vertices.empty()) continue;
    cand_faces.clear();
    for (std::uint32_t w : cand_vertices)
      for (std::uint32_t s = vb_off[w]; s < vb_off[w + 1]; ++s)
        if (vb[s] != i) cand_faces.push_back(vb[s]);
    std::sort(cand_faces.begin(), cand_faces.end());
    cand_faces.erase(std::unique(cand_faces.begin(), cand_faces.end()), cand_faces.end());
    fine.clear();
    fine_uv.clear();
    bool partial = false;
    for (std::uint32_t g : cand_faces) {
      const auto gids = corners(bf[g]);
      if (dot(nF, quad_normal(quad_points(pts, gids))) >= 0) continue;  // not facing F
      std::array<double, 8> uv{};
      bool all_on = true, touches_inside = false;
      for (int k = 0; k < 4; ++k) {
        if (where(gids[k], uv[2 * k], uv[2 * k + 1]) < 0) all_on = false;
        if (std::find(inside_vertices.begin(), inside_vertices.end(), gids[k]) != inside_vertices.end())
          touches_inside = true;
      }
      if (all_on) {
        fine.push_back(g);
        fine_uv.push_back(uv);
      } else if (touches_inside) {
        partial = true;
        interface[g] = 1;
        unmatched[g] = 1;
      }
    }
    if (partial) {
      interface[i] = 1;
      unmatched[i] = 1;
    }
    if (fine.empty()) continue;
    // Classify the pattern: k*k fine faces, each one cell of the k x k (u,v) lattice.
    const int k = fine.size() == 1 ? 1 : fine.size() == 4 ? 2 : fine.size() == 9 ? 3 : 0;
    bool ok = k > 0;
    std::vector<char> cell_used(static_cast<std::size_t>(k * k), 0);
    for (std::size_t g = 0; ok && g < fine.size(); ++g) {
      std::array<int, 8> c{};
      for (int j = 0; j < 8; ++j) {
        const double x = fine_uv[g][j] * k;
        c[j] = static_cast<int>(std::lround(x));
        if (std::fabs(x - c[j]) > 1e-4) ok = false;
      }
      if (!ok) break;
      const int iu = std::min({c[0], c[2], c[4], c[6]}), iv = std::min({c[1], c[3], c[5], c[7]});
      int mask = 0;
      for (int j = 0; j < 4; ++j) {
        const int du = c[2 * j] - iu, dv = c[2 * j + 1] - iv;
        if (du < 0 || du > 1 || dv < 0 || dv > 1) ok = false;
        else mask |= 1 << (du + 2 * dv);
      }
      if (!ok || mask != 15 || iu < 0 || iv < 0 || iu >= k || iv >= k) {
        ok = false;
        break;
      }
      char& used = cell_used[static_cast<std::size_t>(iu + k * iv)];
      if (used) ok = false;
      used = 1;
    }
    interface[i] = 1;
    for (std::uint32_t g : fine) interface[g] = 1;
    if (ok) {
      matched[i] = 1;
      for (std::uint32_t g : fine) matched[g] = 1;
    }
    if (k == 1 && ok && bf[fine[0]] < bf[i]) continue;  // a coincident pair is recorded once
    FacePairing p;
    p.coarse = HalfFaceId(bf[i]);
    p.pattern = ok ? k : 0;
    for (std::uint32_t g : fine) p.fine.push_back(HalfFaceId(bf[g]));
    std::sort(p.fine.begin(), p.fine.end());
    if (p.pattern == 1) ++r.coincident_pairs;
    if (p.pattern == 2) ++r.patterns_2x2;
    if (p.pattern == 3) ++r.patterns_3x3;
    r.pairings.push_back(std::move(p));
  }
  for (std::uint32_t i = 0; i < bf.size(); ++i) {
    r.interface_faces += interface[i] ? 1 : 0;
    if (interface[i] && (unmatched[i] || !matched[i])) r.unmatched_list.push_back(HalfFaceId(bf[i]));
  }
  r.unmatched_faces = r.unmatched_list.size();
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (hanging[v] & 1) r.hanging_node_list.push_back(VertexId(v));
    else if (hanging[v]) r.boundary_contact_list.push_back(VertexId(v));
  }
  r.hanging_nodes = r.hanging_node_list.size();
  r.boundary_contacts = r.boundary_contact_list.size();

  // ---- the domain boundary: boundary faces that are not interfaces ----
  {
    Big<char> dv(nv, 0);
    UnionFind uf(nv);
    std::int64_t faces = 0;
    for (std::uint32_t i = 0; i < bf.size(); ++i) {
      if (interface[i]) continue;
      ++faces;
      const auto q = corners(bf[i]);
      for (int k = 0; k < 4; ++k) {
        dv[q[k]] = 1;
        uf.unite(q[0], q[k]);
        ++bedges[edge_key(q[k], q[(k + 1) % 4])].domain;
      }
    }
    std::int64_t verts = 0, edges = 0;
    for (std::uint32_t v = 0; v < nv; ++v)
      if (dv[v]) {
        ++verts;
        r.domain_boundary_components += uf.find(v) == v ? 1 : 0;
      }
    for (const auto& [key, use] : bedges) edges += use.domain > 0 ? 1 : 0;
    r.domain_boundary_euler = verts - edges + faces;
  }

  // ---- chords and the dangling ones ----
  {
    UnionFind uf(nf);
    for (std::size_t h = 0; h < nh; ++h)
      for (int a = 0; a < 3; ++a) uf.unite(ft.face_of_hf[6 * h + 2 * a], ft.face_of_hf[6 * h + 2 * a + 1]);
    Big<char> dangling(nf, 0);
    for (std::uint32_t f = 0; f < nf; ++f) r.chords += uf.find(f) == f ? 1 : 0;
    for (std::uint32_t i = 0; i < bf.size(); ++i) {
      if (!interface[i]) continue;
      const std::uint32_t root = uf.find(ft.face_of_hf[bf[i]]);
      if (dangling[root]) continue;
      dangling[root] = 1;
      r.dangling_chord_ends.push_back(HalfFaceId(bf[i]));
    }
    r.dangling_chords = r.dangling_chord_ends.size();
  }

  r.conforming = conforming_of(r);
  exclude_collapsed(r);
  return r;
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
