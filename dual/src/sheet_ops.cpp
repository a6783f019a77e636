// Sheet operations (sheet_ops.hpp): pillowing, dicing, sheet extraction, chord collapse.
//
// Each operation writes a new cell list (and new points), builds a fresh HexMesh from it
// (the kernel's validation is the final check: a refused build is an InvalidResult),
// carries the attributes by origin maps, and recomputes the dual of the result.
// Pillowing and dicing only add vertices and hexes; extraction and chord collapse merge
// vertex pairs (a union-find over vertices) and delete hexes, sharing one routine.
#include "hexdual/dual/sheet_ops.hpp"

#include "union_find.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_map>

#include "hexdual/core/quality.hpp"
#include "hexdual/core/smooth.hpp"
#include "hexdual/dual/conformity.hpp"

namespace hexdual {

namespace {

using Reason = SheetOpError::Reason;

/// Vertex merging: the shared min-root union-find plus the size of each class.
class VertexUnion {
 public:
  explicit VertexUnion(std::size_t n) : uf_(n), size_(n, 1) {}
  std::uint32_t find(std::uint32_t x) { return uf_.find(x); }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    size_[uf_.unite_root(a, b)] = size_[a] + size_[b];
  }
  std::uint32_t size(std::uint32_t x) { return size_[find(x)]; }

 private:
  detail::MinUnionFind uf_;
  std::vector<std::uint32_t> size_;
};

std::string hf_name(HalfFaceId hf) {
  return "face " + std::to_string(local_face_of(hf)) + " of hex " + std::to_string(hex_of(hf).idx());
}

/// Builds the result mesh, carries attributes and computes its dual. `vertex_origin`
/// and `hex_origin` give, for each new entity, the old one whose attributes it takes.
SheetOpResult assemble(const HexMesh& in, const std::string& op, std::vector<Vec3> pts, std::vector<HexCell> cells,
                       const std::vector<std::uint32_t>& vertex_origin, const std::vector<std::uint32_t>& hex_origin,
                       bool check_boundary) {
  if (cells.empty()) throw SheetOpError(Reason::InvalidResult, op + ": the result would have no hexes");
  SheetOpResult r;
  try {
    r.mesh = HexMesh(std::move(pts), std::move(cells));
  } catch (const TopologyError& e) {
    throw SheetOpError(Reason::InvalidResult, op + ": the result would not be a valid mesh: " + e.what());
  }
  if (check_boundary) {
    const ConformityReport after = check_conformity(r.mesh);
    if (after.nonmanifold_boundary() > 0 && check_conformity(in).nonmanifold_boundary() == 0)
      throw SheetOpError(Reason::InvalidResult,
                         op + ": the result's boundary would be non-manifold (" + std::to_string(after.nonmanifold_edges) +
                             " edges, " + std::to_string(after.nonmanifold_vertices) + " vertices)");
  }
  AttributeSet va = in.vertex_attributes();
  va.gather(vertex_origin);
  r.mesh.vertex_attributes() = std::move(va);
  AttributeSet ha = in.hex_attributes();
  ha.gather(hex_origin);
  r.mesh.hex_attributes() = std::move(ha);
  r.origin_of_new = hex_origin;
  return r;
}

/// The result's dual, once its hex and vertex maps are set: updated from the input's
/// dual when the caller gave it (only the touched sheets and chords are recomputed),
/// computed whole otherwise.
void finish_dual(SheetOpResult& r, const HexMesh& in, const DualStructure* in_dual) {
  if (in_dual == nullptr) {
    r.dual = compute_dual(r.mesh);
    return;
  }
  DualUpdate u = update_dual(*in_dual, in, r.mesh, MeshChange{r.new_hex_of_old, r.new_vertex_of_old});
  r.dual = std::move(u.dual);
  r.updated_sheets = std::move(u.updated_sheets);
  r.updated_chords = std::move(u.updated_chords);
}

Vec3 unit(Vec3 v) {
  const double n = norm(v);
  return n > 0 ? (1.0 / n) * v : v;
}

/// Fills the old -> new sheet and chord maps through the surviving hexes.
void map_dual(const DualStructure& old, SheetOpResult& r) {
  r.new_sheet_of_old.assign(old.n_sheets(), kInvalidIndex);
  r.new_chord_of_old.assign(old.n_chords(), kInvalidIndex);
  for (std::uint32_t h = 0; h < r.new_hex_of_old.size(); ++h) {
    const std::uint32_t n = r.new_hex_of_old[h];
    if (n == kInvalidIndex) continue;
    for (int a = 0; a < 3; ++a) {
      r.new_sheet_of_old[old.sheet_of(HexId(h), a).idx()] = r.dual.sheet_of(HexId(n), a).idx();
      r.new_chord_of_old[old.chord_of(HexId(h), a).idx()] = r.dual.chord_of(HexId(n), a).idx();
    }
  }
}

/// Deletes `dead` hexes and merges the vertex classes of `uf` (each at its centroid);
/// used by extraction and chord collapse.
SheetOpResult collapse(const HexMesh& mesh, const std::string& op, VertexUnion& uf, const std::vector<char>& dead) {
  const std::size_t nv = mesh.n_vertices(), nh = mesh.n_hexes();
  std::vector<char> used(nv, 0);
  for (std::size_t h = 0; h < nh; ++h)
    if (!dead[h])
      for (std::uint32_t v : mesh.cells()[h]) used[uf.find(v)] = 1;
  std::vector<Vec3> sum(nv, Vec3{});
  for (std::uint32_t v = 0; v < nv; ++v) sum[uf.find(v)] += mesh.point(VertexId(v));
  SheetOpResult proto;
  proto.new_vertex_of_old.assign(nv, kInvalidIndex);
  std::vector<Vec3> pts;
  std::vector<std::uint32_t> vertex_origin;
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (uf.find(v) != v || !used[v]) continue;
    proto.new_vertex_of_old[v] = static_cast<std::uint32_t>(pts.size());
    pts.push_back((1.0 / double(uf.size(v))) * sum[v]);
    vertex_origin.push_back(v);
  }
  for (std::uint32_t v = 0; v < nv; ++v)
    if (used[uf.find(v)]) proto.new_vertex_of_old[v] = proto.new_vertex_of_old[uf.find(v)];
  std::vector<HexCell> cells;
  std::vector<std::uint32_t> hex_origin;
  proto.new_hex_of_old.assign(nh, kInvalidIndex);
  for (std::size_t h = 0; h < nh; ++h) {
    if (dead[h]) continue;
    HexCell c = mesh.cells()[h];
    for (auto& v : c) v = proto.new_vertex_of_old[v];
    proto.new_hex_of_old[h] = static_cast<std::uint32_t>(cells.size());
    hex_origin.push_back(static_cast<std::uint32_t>(h));
    cells.push_back(c);
  }
  SheetOpResult r = assemble(mesh, op, std::move(pts), std::move(cells), vertex_origin, hex_origin, true);
  r.new_hex_of_old = std::move(proto.new_hex_of_old);
  r.new_vertex_of_old = std::move(proto.new_vertex_of_old);
  return r;
}

// ---------------------------------------------------------------- pillowing

/// Pillow placement is local and exact on box cells, but where the set is one cell thick
/// at a concave edge the hex inside the bend comes out flat at shrink 1/3 (its copies at
/// the concave edge and at its own pillowed faces line up), and sheared cells (terrain
/// block corners) can come out near flat or inverted. The hexes to watch for that: those
/// using copies (vertex nv + k is the copy of an original), i.e. the set hexes that were
/// positive in the input (an inverted input hex stays inverted whatever the copies do)
/// and the pillow hexes (`cells` from index nh on). Smoothing's back_off_flat moves the
/// copies of the flat ones back towards their originals (core/smooth.hpp).
std::vector<std::uint32_t> hexes_to_watch(const HexMesh& mesh, const std::vector<HexCell>& cells, std::size_t nh) {
  const std::size_t nv = mesh.n_vertices();
  std::vector<std::uint32_t> watch;
  for (std::uint32_t h = 0; h < cells.size(); ++h) {
    const bool uses_copy = std::any_of(cells[h].begin(), cells[h].end(), [&](std::uint32_t v) { return v >= nv; });
    if (uses_copy && (h >= nh || scaled_jacobian(mesh.hex_points(HexId(h))) > 0)) watch.push_back(h);
  }
  return watch;
}

SheetOpResult pillow_faces_impl(const HexMesh& mesh, const DualStructure* dual, std::span<const HexId> set,
                                std::span<const HalfFaceId> faces, const PillowOptions& options) {
  const std::string op = "pillow";
  const std::size_t nh = mesh.n_hexes(), nv = mesh.n_vertices();
  if (!(options.shrink > 0 && options.shrink < 1))
    throw SheetOpError(Reason::BadParameter, op + ": shrink must be in (0, 1), got " + std::to_string(options.shrink));
  if (set.empty()) throw SheetOpError(Reason::EmptySet, op + ": the shrink set is empty");
  std::vector<char> in_set(nh, 0);
  for (HexId h : set) {
    if (h.idx() >= nh)
      throw SheetOpError(Reason::HexOutOfRange, op + ": hex " + std::to_string(h.idx()) + " is out of range (" +
                                                    std::to_string(nh) + " hexes)");
    in_set[h.idx()] = 1;
  }
  std::vector<char> is_p(6 * nh, 0);
  std::vector<HalfFaceId> P;
  for (HalfFaceId hf : faces) {
    if (hf.idx() >= 6 * nh || !in_set[hex_of(hf).idx()])
      throw SheetOpError(Reason::FaceNotOnSetBoundary,
                         op + ": half-face " + std::to_string(hf.idx()) + " is not a face of a hex of the set");
    const HalfFaceId o = mesh.opposite(hf);
    if (o.is_valid() && in_set[hex_of(o).idx()])
      throw SheetOpError(Reason::FaceNotOnSetBoundary,
                         op + ": " + hf_name(hf) + " lies between two hexes of the set (" +
                             std::to_string(hex_of(o).idx()) + ") and cannot be pillowed");
    if (!is_p[hf.idx()]) P.push_back(hf);
    is_p[hf.idx()] = 1;
  }
  if (P.empty()) throw SheetOpError(Reason::NothingToPillow, op + ": no face to pillow");
  std::sort(P.begin(), P.end());

  // Copies of the pillowed vertices, numbered after the old vertices in order of first use.
  std::vector<std::uint32_t> copy_of(nv, kInvalidIndex);
  std::vector<std::uint32_t> pillowed;  // originals, by copy index
  for (HalfFaceId hf : P)
    for (VertexId v : mesh.face_vertices(hf))
      if (copy_of[v.idx()] == kInvalidIndex) {
        copy_of[v.idx()] = static_cast<std::uint32_t>(nv + pillowed.size());
        pillowed.push_back(v.idx());
      }

  // A set face towards the outside that keeps an original while its hex takes the copy
  // would tear the mesh open.
  for (std::size_t h = 0; h < nh; ++h) {
    if (!in_set[h]) continue;
    for (int f = 0; f < 6; ++f) {
      const HalfFaceId hf = half_face(HexId(static_cast<std::uint32_t>(h)), f);
      const HalfFaceId o = mesh.opposite(hf);
      if (is_p[hf.idx()] || !o.is_valid() || in_set[hex_of(o).idx()]) continue;
      for (VertexId v : mesh.face_vertices(hf))
        if (copy_of[v.idx()] != kInvalidIndex)
          throw SheetOpError(Reason::UncoveredFace,
                             op + ": " + hf_name(hf) + " (towards hex " + std::to_string(hex_of(o).idx()) +
                                 ", outside the set) contains the pillowed vertex " + std::to_string(v.idx()) +
                                 " but is not pillowed");
    }
  }

  // Manifold sheet: <= 2 pillowed faces per edge, one fan per vertex.
  std::unordered_map<std::uint32_t, std::uint32_t> p_edges;
  for (HalfFaceId hf : P)
    for (int i = 0; i < 4; ++i) ++p_edges[mesh.edge(hex_of(hf), hex::kFaceEdges[local_face_of(hf)][i]).idx()];
  for (const auto& [e, n] : p_edges)
    if (n > 2) {
      const auto ev = mesh.edge_vertices(EdgeId(e));
      throw SheetOpError(Reason::NonManifoldEdge,
                         op + ": " + std::to_string(n) + " pillowed faces meet at edge (" + std::to_string(ev[0].idx()) +
                             " " + std::to_string(ev[1].idx()) +
                             "): the sheet would be non-manifold there (hexes of the set sharing only that edge)");
    }
  {
    // Per pillowed vertex, its pillowed faces and the two edges each has at the vertex.
    std::vector<std::uint32_t> off(pillowed.size() + 1, 0);
    for (HalfFaceId hf : P)
      for (VertexId v : mesh.face_vertices(hf)) ++off[copy_of[v.idx()] - nv + 1];
    std::partial_sum(off.begin(), off.end(), off.begin());
    struct Slot {
      std::uint32_t face, e1, e2;
    };
    std::vector<Slot> slots(off.back());
    std::vector<std::uint32_t> fill(off.begin(), off.end() - 1);
    for (std::uint32_t p = 0; p < P.size(); ++p) {
      const int f = local_face_of(P[p]);
      const auto vs = mesh.face_vertices(P[p]);
      for (int i = 0; i < 4; ++i) {
        const std::uint32_t e1 = mesh.edge(hex_of(P[p]), hex::kFaceEdges[f][i]).idx();
        const std::uint32_t e2 = mesh.edge(hex_of(P[p]), hex::kFaceEdges[f][(i + 3) % 4]).idx();
        slots[fill[copy_of[vs[i].idx()] - nv]++] = {p, e1, e2};
      }
    }
    for (std::uint32_t k = 0; k < pillowed.size(); ++k) {
      const std::span<const Slot> s(slots.data() + off[k], off[k + 1] - off[k]);
      std::vector<std::uint32_t> comp(s.size());
      std::iota(comp.begin(), comp.end(), 0u);
      // Tiny fans: relabel to a fixpoint instead of a union-find.
      for (bool changed = true; changed;) {
        changed = false;
        for (std::size_t a = 0; a < s.size(); ++a)
          for (std::size_t b = 0; b < s.size(); ++b) {
            const bool touch = s[a].e1 == s[b].e1 || s[a].e1 == s[b].e2 || s[a].e2 == s[b].e1 || s[a].e2 == s[b].e2;
            if (touch && comp[b] < comp[a]) {
              comp[a] = comp[b];
              changed = true;
            }
          }
      }
      std::size_t fans = 0;
      for (std::size_t i = 0; i < comp.size(); ++i) fans += comp[i] == i ? 1 : 0;
      if (fans > 1)
        throw SheetOpError(Reason::NonManifoldVertex,
                           op + ": the pillowed faces at vertex " + std::to_string(pillowed[k]) + " form " +
                               std::to_string(fans) +
                               " fans: the sheet would be non-manifold there (hexes of the set, or hexes outside it, "
                               "meeting only at that vertex)");
    }
  }

  // Positions of the copies: v' = v + shrink * d, d the offset that moves v away from
  // each pillowed plane at v by the thickness of the set there (see pillow_faces in the
  // header).
  struct PillowedAt {
    Vec3 inward;  ///< unit inward normal of a pillowed face at v
    Vec3 edge;    ///< its hex's edge from v that leaves the face (v to the far corner)
  };
  std::vector<std::vector<PillowedAt>> p_faces(pillowed.size());
  for (HalfFaceId hf : P) {
    const auto fv = mesh.face_vertices(hf);
    const Vec3 inward = unit(cross(mesh.point(fv[3]) - mesh.point(fv[1]), mesh.point(fv[2]) - mesh.point(fv[0])));
    const HexCell& c = mesh.cell(hex_of(hf));
    const int axis = hex::face_axis(local_face_of(hf));
    for (VertexId v : fv) {
      const Vec3 edge = mesh.point(VertexId(c[hex::corner_along(corner_of(c, v.idx()), axis)])) - mesh.point(v);
      p_faces[copy_of[v.idx()] - nv].push_back({inward, edge});
    }
  }
  std::vector<Vec3> pts(mesh.points().begin(), mesh.points().end());
  for (std::uint32_t k = 0; k < pillowed.size(); ++k) {
    const VertexId v(pillowed[k]);
    const Vec3 pv = mesh.point(v);
    Vec3 centroid{};
    double edge_sum = 0;
    int n_set = 0, n_edges = 0;
    std::vector<Vec3> boundary_normals;  // unpillowed domain-boundary faces of the set at v
    for (std::uint32_t h : mesh.vertex_hexes(v)) {
      if (!in_set[h]) continue;
      const HexCell& c = mesh.cells()[h];
      const int cv = corner_of(c, v.idx());
      Vec3 hc{};
      for (std::uint32_t w : c) hc += mesh.point(VertexId(w));
      centroid += 0.125 * hc;
      ++n_set;
      for (int axis = 0; axis < 3; ++axis) {
        edge_sum += norm(mesh.point(VertexId(c[hex::corner_along(cv, axis)])) - pv);
        ++n_edges;
        const HalfFaceId hf = half_face(HexId(h), hex::kCornerFaces[cv][axis]);
        if (mesh.is_boundary(hf) && !is_p[hf.idx()]) {
          const auto fv = mesh.face_vertices(hf);
          const Vec3 n = unit(cross(mesh.point(fv[2]) - mesh.point(fv[0]), mesh.point(fv[3]) - mesh.point(fv[1])));
          if (std::none_of(boundary_normals.begin(), boundary_normals.end(),
                           [&](Vec3 m) { return std::fabs(dot(m, n)) > 0.999; }))
            boundary_normals.push_back(n);
        }
      }
    }
    const double h = n_edges > 0 ? edge_sum / n_edges : 0.0;
    // Cluster the pillowed faces' normals into at most 3 directions (averaging those
    // within ~25 degrees), then solve d . m_j = h_j for each direction m_j in their span,
    // h_j the thickness of the set along m_j at v: the thinnest, over the pillowed faces
    // of cluster j at v, of their hex's edge leaving the face at v, projected on m_j (on
    // a grid, the cell's edge length along that axis). A single length h for all
    // directions inverts flat cells (terrain layers 90 m thick under 750 m wide columns
    // were crossed by a 1/3 * 500 m move) and misplaces unequal ones (the 1/2 x 1 x 1
    // halves of a diced unit hex, pillowed at shrink 1/2, had their copies at 7/12, not
    // 1/2: 1/2 * 5/6 with h = 5/6 the mean of 1/2, 1, 1). Only the hexes owning the
    // faces count: at a concave edge another set hex at v has no extent along m_j.
    std::vector<Vec3> dirs, sums;
    std::vector<std::size_t> cluster(p_faces[k].size());
    for (std::size_t i = 0; i < p_faces[k].size(); ++i) {
      const Vec3 n = p_faces[k][i].inward;
      std::size_t j = 0;
      while (j < dirs.size() && dot(dirs[j], n) < 0.9) ++j;
      if (j == dirs.size()) {
        dirs.push_back(n);
        sums.push_back(n);
      } else {
        sums[j] += n;
        dirs[j] = unit(sums[j]);
      }
      cluster[i] = j;
    }
    Vec3 d{};
    bool solved = false;
    if (dirs.size() >= 1 && dirs.size() <= 3) {
      // Gram system G a = h 1, d = sum a_j m_j (Cramer's rule on at most 3x3).
      const std::size_t n = dirs.size();
      double g[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = 0; b < n; ++b) g[a][b] = dot(dirs[a], dirs[b]);
      double hj[3] = {h, h, h};
      for (std::size_t a = 0; a < n; ++a) {
        double thinnest = HUGE_VAL;
        for (std::size_t i = 0; i < p_faces[k].size(); ++i)
          if (cluster[i] == a) thinnest = std::fmin(thinnest, dot(p_faces[k][i].edge, dirs[a]));
        if (thinnest > 0 && thinnest < HUGE_VAL) hj[a] = thinnest;  // else an inverted input hex: h
      }
      auto det3 = [](const double m[3][3]) {
        return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
      };
      const double det = det3(g);
      if (std::fabs(det) > 1e-6) {
        for (std::size_t j = 0; j < n; ++j) {
          double m[3][3];
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
              m[a][b] = (static_cast<std::size_t>(b) == j) ? (static_cast<std::size_t>(a) < n ? hj[a] : 0.0) : g[a][b];
          d += (det3(m) / det) * dirs[j];
        }
        solved = true;
      }
    }
    if (!solved && n_set > 0) d = 2.0 * ((1.0 / n_set) * centroid - pv);
    if (boundary_normals.size() == 1) {
      d = d - dot(d, boundary_normals[0]) * boundary_normals[0];
    } else if (boundary_normals.size() >= 2) {
      const Vec3 t = unit(cross(boundary_normals[0], boundary_normals[1]));
      d = boundary_normals.size() == 2 ? dot(d, t) * t : Vec3{};
    }
    pts.push_back(pv + options.shrink * d);
  }

  std::vector<HexCell> cells(mesh.cells().begin(), mesh.cells().end());
  for (std::size_t h = 0; h < nh; ++h)
    if (in_set[h])
      for (auto& v : cells[h])
        if (copy_of[v] != kInvalidIndex) v = copy_of[v];
  std::vector<std::uint32_t> hex_origin(nh);
  std::iota(hex_origin.begin(), hex_origin.end(), 0u);
  for (HalfFaceId hf : P) {
    const auto vs = mesh.face_vertices(hf);
    cells.push_back({copy_of[vs[0].idx()], copy_of[vs[1].idx()], copy_of[vs[2].idx()], copy_of[vs[3].idx()],
                     vs[0].idx(), vs[1].idx(), vs[2].idx(), vs[3].idx()});
    hex_origin.push_back(hex_of(hf).idx());
  }
  const std::vector<std::uint32_t> watch = hexes_to_watch(mesh, cells, nh);
  std::vector<std::uint32_t> vertex_origin(nv);
  std::iota(vertex_origin.begin(), vertex_origin.end(), 0u);
  vertex_origin.insert(vertex_origin.end(), pillowed.begin(), pillowed.end());

  SheetOpResult r = assemble(mesh, op, std::move(pts), std::move(cells), vertex_origin, hex_origin, false);
  // The topology is built; the one place that moves nodes takes over the placement repair.
  std::vector<std::uint32_t> copies(pillowed.size());
  std::iota(copies.begin(), copies.end(), static_cast<std::uint32_t>(nv));
  std::vector<Vec3> anchors;
  anchors.reserve(pillowed.size());
  for (std::uint32_t v : pillowed) anchors.push_back(mesh.point(VertexId(v)));
  back_off_flat(r.mesh, copies, anchors, watch);
  r.new_hex_of_old.resize(nh);
  std::iota(r.new_hex_of_old.begin(), r.new_hex_of_old.end(), 0u);
  r.new_vertex_of_old.resize(nv);
  std::iota(r.new_vertex_of_old.begin(), r.new_vertex_of_old.end(), 0u);
  for (std::size_t i = 0; i < P.size(); ++i) r.created.push_back(HexId(static_cast<std::uint32_t>(nh + i)));
  finish_dual(r, mesh, dual);
  // The new sheets: the edges joining originals and copies, axis 2 of every pillow hex
  // (one sheet per component of the pillowed surface).
  for (HexId h : r.created) r.new_sheets.push_back(r.dual.sheet_of(h, 2));
  std::sort(r.new_sheets.begin(), r.new_sheets.end());
  r.new_sheets.erase(std::unique(r.new_sheets.begin(), r.new_sheets.end()), r.new_sheets.end());
  if (dual != nullptr) map_dual(*dual, r);
  return r;
}

SheetOpResult pillow_impl(const HexMesh& mesh, const DualStructure* dual, std::span<const HexId> set,
                          const PillowOptions& options) {
  const std::size_t nh = mesh.n_hexes();
  if (set.empty()) throw SheetOpError(Reason::EmptySet, "pillow: the shrink set is empty");
  std::vector<char> in_set(nh, 0);
  for (HexId h : set) {
    if (h.idx() >= nh)
      throw SheetOpError(Reason::HexOutOfRange, "pillow: hex " + std::to_string(h.idx()) + " is out of range (" +
                                                    std::to_string(nh) + " hexes)");
    in_set[h.idx()] = 1;
  }
  std::vector<HexId> hexes;
  std::vector<HalfFaceId> faces;
  for (std::uint32_t h = 0; h < nh; ++h) {
    if (!in_set[h]) continue;
    hexes.push_back(HexId(h));
    for (int f = 0; f < 6; ++f) {
      const HalfFaceId hf = half_face(HexId(h), f);
      const HalfFaceId o = mesh.opposite(hf);
      if (o.is_valid() ? !in_set[hex_of(o).idx()] : options.pillow_domain_boundary) faces.push_back(hf);
    }
  }
  if (faces.empty())
    throw SheetOpError(Reason::NothingToPillow,
                       "pillow: the shrink set has no face towards the rest of the mesh (it is the whole mesh, or a "
                       "component of it); use pillow_domain_boundary to pillow its boundary");
  return pillow_faces_impl(mesh, dual, hexes, faces, options);
}

}  // namespace

SheetOpResult pillow_faces(const HexMesh& mesh, std::span<const HexId> set, std::span<const HalfFaceId> faces,
                           const PillowOptions& options) {
  return pillow_faces_impl(mesh, nullptr, set, faces, options);
}

SheetOpResult pillow_faces(const HexMesh& mesh, const DualStructure& dual, std::span<const HexId> set,
                           std::span<const HalfFaceId> faces, const PillowOptions& options) {
  return pillow_faces_impl(mesh, &dual, set, faces, options);
}

SheetOpResult pillow(const HexMesh& mesh, std::span<const HexId> set, const PillowOptions& options) {
  return pillow_impl(mesh, nullptr, set, options);
}

SheetOpResult pillow(const HexMesh& mesh, const DualStructure& dual, std::span<const HexId> set,
                     const PillowOptions& options) {
  return pillow_impl(mesh, &dual, set, options);
}

// ---------------------------------------------------------------- dicing

SheetOpResult dice(const HexMesh& mesh, const DualStructure& dual, SheetId s) {
  const std::string op = "dice";
  if (s.idx() >= dual.n_sheets())
    throw SheetOpError(Reason::SheetOutOfRange, op + ": sheet " + std::to_string(s.idx()) + " is out of range (" +
                                                    std::to_string(dual.n_sheets()) + " sheets)");
  if (dual.sheet(s).self_intersecting)
    throw SheetOpError(Reason::SelfIntersecting,
                       op + ": sheet " + std::to_string(s.idx()) +
                           " is self-intersecting (a hex carries it on two axes and would have to be split four ways)");
  const std::size_t nh = mesh.n_hexes(), nv = mesh.n_vertices();
  std::vector<Vec3> pts(mesh.points().begin(), mesh.points().end());
  std::vector<std::uint32_t> vertex_origin(nv);
  std::iota(vertex_origin.begin(), vertex_origin.end(), 0u);
  std::unordered_map<std::uint32_t, std::uint32_t> mid;
  for (EdgeId e : dual.sheet_edges(s)) {
    const auto [a, b] = mesh.edge_vertices(e);
    mid[e.idx()] = static_cast<std::uint32_t>(pts.size());
    pts.push_back(0.5 * (mesh.point(a) + mesh.point(b)));
    vertex_origin.push_back(std::min(a.idx(), b.idx()));
  }
  std::vector<HexCell> cells(mesh.cells().begin(), mesh.cells().end());
  std::vector<std::uint32_t> hex_origin(nh);
  std::iota(hex_origin.begin(), hex_origin.end(), 0u);
  SheetOpResult proto;
  HexId first_lower, first_upper;
  int first_axis = 0;
  for (HexId h : dual.sheet_hexes(s)) {
    int axis = 0;
    while (axis < 3 && dual.sheet_of(h, axis) != s) ++axis;
    const HexCell old = mesh.cell(h);
    HexCell lower = old, upper = old;
    for (int c = 0; c < 8; ++c) {
      const std::uint32_t m = mid.at(mesh.edge(h, hex::kCornerEdges[c][axis]).idx());
      (hex::kCornerCoords[c][axis] == 0 ? upper : lower)[c] = m;
    }
    cells[h.idx()] = lower;
    if (!first_upper.is_valid()) {
      first_lower = h;
      first_upper = HexId(static_cast<std::uint32_t>(cells.size()));
      first_axis = axis;
    }
    proto.created.push_back(HexId(static_cast<std::uint32_t>(cells.size())));
    cells.push_back(upper);
    hex_origin.push_back(h.idx());
  }
  SheetOpResult r = assemble(mesh, op, std::move(pts), std::move(cells), vertex_origin, hex_origin, false);
  r.created = std::move(proto.created);
  r.new_hex_of_old.resize(nh);
  std::iota(r.new_hex_of_old.begin(), r.new_hex_of_old.end(), 0u);
  r.new_vertex_of_old.resize(nv);
  std::iota(r.new_vertex_of_old.begin(), r.new_vertex_of_old.end(), 0u);
  finish_dual(r, mesh, &dual);
  if (first_lower.is_valid()) {
    const SheetId a = r.dual.sheet_of(first_lower, first_axis), b = r.dual.sheet_of(first_upper, first_axis);
    r.new_sheets.push_back(a);
    if (b != a) r.new_sheets.push_back(b);  // equal only for a non-orientable sheet (its double cover)
  }
  map_dual(dual, r);
  return r;
}

SheetOpResult dice(const HexMesh& mesh, SheetId s) { return dice(mesh, compute_dual(mesh), s); }

// ---------------------------------------------------------------- extraction

SheetOpResult extract_sheet(const HexMesh& mesh, const DualStructure& dual, SheetId s) {
  const std::string op = "extract-sheet";
  if (s.idx() >= dual.n_sheets())
    throw SheetOpError(Reason::SheetOutOfRange, op + ": sheet " + std::to_string(s.idx()) + " is out of range (" +
                                                    std::to_string(dual.n_sheets()) + " sheets)");
  const Sheet& info = dual.sheet(s);
  if (info.self_intersecting)
    throw SheetOpError(Reason::SelfIntersecting,
                       op + ": sheet " + std::to_string(s.idx()) +
                           " is self-intersecting (a hex carries it on two axes): its layer cannot be collapsed");
  if (info.self_touching)
    throw SheetOpError(Reason::SelfTouching, op + ": sheet " + std::to_string(s.idx()) +
                                                 " is self-touching (two of its edges share a vertex outside a common "
                                                 "hex): collapsing it would merge more than two vertices");
  VertexUnion uf(mesh.n_vertices());
  for (EdgeId e : dual.sheet_edges(s)) {
    const auto [a, b] = mesh.edge_vertices(e);
    uf.unite(a.idx(), b.idx());
  }
  for (EdgeId e : dual.sheet_edges(s)) {
    const auto a = mesh.edge_vertices(e)[0];
    if (uf.size(a.idx()) != 2)
      throw SheetOpError(Reason::SelfTouching, op + ": sheet " + std::to_string(s.idx()) + " edges chain through vertex " +
                                                   std::to_string(a.idx()) + ": collapsing would merge " +
                                                   std::to_string(uf.size(a.idx())) + " vertices");
  }
  std::vector<char> dead(mesh.n_hexes(), 0);
  for (HexId h : dual.sheet_hexes(s)) dead[h.idx()] = 1;
  SheetOpResult r = collapse(mesh, op, uf, dead);
  finish_dual(r, mesh, &dual);
  map_dual(dual, r);
  return r;
}

SheetOpResult extract_sheet(const HexMesh& mesh, SheetId s) { return extract_sheet(mesh, compute_dual(mesh), s); }

// ---------------------------------------------------------------- chord collapse

SheetOpResult collapse_chord(const HexMesh& mesh, const DualStructure& dual, ChordId c, int diagonal) {
  const std::string op = "collapse-chord";
  if (c.idx() >= dual.n_chords())
    throw SheetOpError(Reason::ChordOutOfRange, op + ": chord " + std::to_string(c.idx()) + " is out of range (" +
                                                    std::to_string(dual.n_chords()) + " chords)");
  if (diagonal != 0 && diagonal != 1)
    throw SheetOpError(Reason::BadParameter, op + ": diagonal must be 0 or 1");
  const Chord& info = dual.chord(c);
  if (info.self_intersecting)
    throw SheetOpError(Reason::ChordSelfIntersecting,
                       op + ": chord " + std::to_string(c.idx()) + " passes a hex twice and cannot be collapsed");
  const auto entries = dual.chord_entries(c);
  VertexUnion uf(mesh.n_vertices());
  std::vector<char> dead(mesh.n_hexes(), 0);
  const HexCell& c0 = mesh.cell(hex_of(entries[0]));
  const int f0 = local_face_of(entries[0]);
  std::uint32_t va = c0[hex::kFaceCorners[f0][diagonal]], vb = c0[hex::kFaceCorners[f0][diagonal + 2]];
  const std::uint32_t start_a = va, start_b = vb;
  for (HalfFaceId entry : entries) {
    const HexId h = hex_of(entry);
    const HexCell& cell = mesh.cell(h);
    const int axis = hex::face_axis(local_face_of(entry));
    const int ca = corner_of(cell, va), cb = corner_of(cell, vb);
    if (ca < 0 || cb < 0)  // cannot happen for a chord walk: its faces are shared
      throw SheetOpError(Reason::InvalidResult, op + ": chord walk lost its diagonal at hex " + std::to_string(h.idx()));
    uf.unite(va, vb);
    va = cell[hex::corner_along(ca, axis)];
    vb = cell[hex::corner_along(cb, axis)];
    uf.unite(va, vb);
    dead[h.idx()] = 1;
  }
  if (info.closed && !((va == start_a && vb == start_b) || (va == start_b && vb == start_a)))
    throw SheetOpError(Reason::ChordTwisted, op + ": closed chord " + std::to_string(c.idx()) +
                                                 " comes back to its first face with the other diagonal");
  for (HalfFaceId entry : entries)
    for (std::uint32_t v : mesh.cell(hex_of(entry)))
      if (uf.size(v) > 2)
        throw SheetOpError(Reason::SelfTouching, op + ": the collapsed diagonals of chord " + std::to_string(c.idx()) +
                                                     " touch at vertex " + std::to_string(v) + " (" +
                                                     std::to_string(uf.size(v)) + " vertices would merge)");
  SheetOpResult r = collapse(mesh, op, uf, dead);
  finish_dual(r, mesh, &dual);
  map_dual(dual, r);
  return r;
}

SheetOpResult collapse_chord(const HexMesh& mesh, ChordId c, int diagonal) {
  return collapse_chord(mesh, compute_dual(mesh), c, diagonal);
}

}  // namespace hexdual
