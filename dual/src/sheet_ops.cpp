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
#include <limits>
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

// ---------------------------------------------------------------- validity

Vec3 unit(Vec3 v) {
  const double n = norm(v);
  return n > 0 ? (1.0 / n) * v : v;
}

/// Unpillowed domain-boundary faces at a pillow copy whose normals are within ~45 degrees
/// count as one boundary surface (flat or curved). Two planes meet at 90 degrees at a box or
/// polycube feature; neighbouring faces of a coarse curved boundary differ by 30-35 (the
/// 3-cell ball of tests/curved_meshes.hpp). The old 0.999 (2.6 degrees) for the boundary
/// split a curved boundary into several "planes", pushing copies onto the line or point
/// where they meet: the ellipsoid's inverted and degenerate pillows. 0.9 (25 degrees)
/// still did so on the ball, shells and torus (13, 15 and 59 of 200 random pillows refused).
constexpr double kSameSurfaceCos = 0.7;
/// Pillowed faces at a copy whose inward normals are within ~25 degrees are one direction
/// of the interior thickness solve.
constexpr double kSameDirectionCos = 0.9;
/// The interior thickness solve is kept when its offset and the proposals' mean agree:
/// lengths within a factor kAgreeRatio and directions within 60 degrees. Where they do not,
/// the solve has read a sheared hex's edge nearly along its face (a tiny thickness: on the
/// published polycube meshes, pillow hexes of 1/1000 of a cell, inverted) or a saddle of
/// the set (opposite normals: an offset many cells long), and the mean is used.
constexpr double kAgreeRatio = 4, kAgreeCos = 0.5;
/// A boundary face is flat when its corners are within this (relative to its diagonal)
/// of one plane, and two faces are in one plane when their normals agree to it.
constexpr double kFlatFace = 1e-9;

/// The local repair (enforce_validity) starts where an operation made a hex invalid or
/// nearly flat: below kRepairFlat (pillowing's back-off threshold, BackOffOptions::flat)
/// and below its input hex. Once started it mends, around those hexes, every hex below
/// kRepairBelow (and below its input hex): stopping at "valid" left hexes at 0.001 (random
/// pillows of boundary cells of the published curved meshes: worst 0.0002-0.0046 with
/// validity alone, 0.05 with these). A result with no hex below kRepairFlat that the
/// operation made is left as placed.
constexpr double kRepairFlat = 0.05, kRepairBelow = 0.2;
/// Each stage's smoothing: 4 rounds, the quality passes on the hexes below 0.3 (as refine's
/// pillow baseline repairs). Smoothing's defaults (10 rounds, below 0.8) cost 4 times as
/// much on 800 random pillows of the curved test meshes for the same refusals (13 and 12)
/// and minima (0.0002-0.066 against 0.021-0.066).
constexpr int kRepairRounds = 4;
constexpr double kRepairOptimiseBelow = 0.3;

/// The validity rule of every operation (sheet_ops.hpp, "Validity"): the hexes of `r` that
/// the operation made invalid (not Valid by hex_validity, from a Valid input hex) are
/// repaired by local smoothing where it can, and if some remain, the operation is refused
/// (InvalidHexes) unless `allow_invalid`. Only the hexes with a vertex in `movable` (the
/// vertices the operation created or placed: copies, midpoints, merged vertices) can
/// differ from their input hex, so only those are looked at.
///
/// The repair works on the hexes to mend: the invalid ones and, sharing a vertex with one
/// of the hexes that started it, those below kRepairBelow (and below their input hex); in
/// three widening stages, each smooth_nodes() (core/smooth.hpp) and each only while hexes
/// to mend remain: (1) the movable vertices of those hexes; (2) the movable vertices of
/// every hex sharing a vertex with one; (3) every vertex of those hexes, the input's too (a
/// merged vertex on a curved boundary, or a copy at a saddle of the set, may have no valid
/// position while its neighbours stay: then they move, each staying on its boundary as
/// smooth() keeps it). Smoothing lowers no local minimum, but it may trade a valid
/// neighbour of a bad hex for a better worst hex, so every hex around a freed node is
/// looked at again.
void enforce_validity(const HexMesh& in, SheetOpResult& r, std::span<const std::uint32_t> movable,
                      const std::string& op, bool allow_invalid, bool repair) {
  HexMesh& m = r.mesh;
  const std::size_t nh = m.n_hexes(), nv = m.n_vertices();
  std::vector<char> looked(nh, 0);
  std::vector<std::uint32_t> candidates;  // the hexes that may differ from their input hex
  auto look_at = [&](std::uint32_t v) {
    for (std::uint32_t h : m.vertex_hexes(VertexId(v)))
      if (!looked[h]) looked[h] = 1, candidates.push_back(h);
  };
  for (std::uint32_t v : movable) look_at(v);
  // Per result hex, the scaled Jacobian of its input hex (NaN: not computed yet).
  std::vector<double> input_sj(nh, std::numeric_limits<double>::quiet_NaN());
  auto input_quality = [&](std::uint32_t h) {
    if (std::isnan(input_sj[h])) input_sj[h] = scaled_jacobian(in.hex_points(HexId(r.origin_of_new[h])));
    return input_sj[h];
  };
  // Made invalid: not Valid from a Valid input hex. Below `aim`: also Valid ones below
  // both `aim` and their input hex.
  auto made_invalid = [&](std::uint32_t h) {
    return !is_valid_hex(scaled_jacobian(m.hex_points(HexId(h)))) && is_valid_hex(input_quality(h));
  };
  auto made_below = [&](std::uint32_t h, double aim) {
    const double q = scaled_jacobian(m.hex_points(HexId(h)));
    if (!is_valid_hex(input_quality(h))) return false;
    return !is_valid_hex(q) || (q < aim && q < input_quality(h));
  };
  auto invalid_hexes = [&] {
    std::vector<std::uint32_t> out;
    for (std::uint32_t h : candidates)
      if (made_invalid(h)) out.push_back(h);
    std::sort(out.begin(), out.end());
    return out;
  };
  const std::size_t before = invalid_hexes().size();
  std::vector<std::uint32_t> start;  // what starts the repair
  for (std::uint32_t h : candidates)
    if (made_below(h, kRepairFlat)) start.push_back(h);
  if (start.empty()) return;
  // A doublet (two hexes sharing two faces: an interior edge with 2 hexes) has a dihedral
  // angle of at least 180 degrees at that edge whatever the nodes do: no repair mends it.
  auto doublet = [&](std::uint32_t h) -> std::string {
    for (int e = 0; e < hex::kEdges; ++e) {
      const EdgeId id = m.edge(HexId(h), e);
      if (m.is_boundary(id) || m.edge_valence(id) != 2) continue;
      const auto ev = m.edge_vertices(id);
      std::uint32_t other = h;
      for (const FanStep& f : m.edge_fan(id))
        if (f.hex.idx() != h) other = f.hex.idx();
      return "hexes " + std::to_string(std::min(h, other)) + " and " + std::to_string(std::max(h, other)) +
             " would share two faces (interior edge (" + std::to_string(ev[0].idx()) + " " +
             std::to_string(ev[1].idx()) + ") with 2 hexes: a doublet, which no node placement makes valid)";
    }
    return {};
  };
  if (!allow_invalid)
    for (std::uint32_t h : start)
      if (const std::string why = doublet(h); !why.empty())
        throw SheetOpError(Reason::InvalidHexes, op + ": " + why + "; nothing done (allow_invalid returns it)");
  // The placement alone, kept while the repair runs: where the repair cannot make every
  // hex valid and leaves more invalid ones than the placement did (smoothing raises the
  // worst hex of a neighbourhood, which may tip others below 0), the placement is
  // returned instead (allow_invalid): the fewer hexes to look at or to smooth.
  std::vector<Vec3> placement;
  if (repair) {
    placement.assign(m.points().begin(), m.points().end());
    std::vector<char> near(nh, 0);  // sharing a vertex with a hex that started it
    for (std::uint32_t h : start)
      for (std::uint32_t v : m.cell(HexId(h)))
        for (std::uint32_t g : m.vertex_hexes(VertexId(v))) near[g] = 1;
    auto to_mend = [&] {
      std::vector<std::uint32_t> out;
      for (std::uint32_t h : candidates)
        if (made_invalid(h) || (near[h] && made_below(h, kRepairBelow))) out.push_back(h);
      return out;
    };
    std::vector<char> is_movable(nv, 0), moved(nv, 0), is_free(nv, 0), taken(nh, 0);
    for (std::uint32_t v : movable) is_movable[v] = 1;
    std::vector<std::uint32_t> mend = to_mend();
    for (int stage = 1; stage <= 3 && !mend.empty(); ++stage) {
      std::vector<std::uint32_t> hexes = mend;  // from stage 2 on, with those sharing a vertex
      for (std::uint32_t h : hexes) taken[h] = 1;
      if (stage >= 2)
        for (std::uint32_t h : mend)
          for (std::uint32_t v : m.cell(HexId(h)))
            for (std::uint32_t g : m.vertex_hexes(VertexId(v)))
              if (!taken[g]) taken[g] = 1, hexes.push_back(g);
      std::vector<std::uint32_t> free;
      for (std::uint32_t h : hexes) {
        taken[h] = 0;
        for (std::uint32_t v : m.cell(HexId(h)))
          if (!is_free[v] && (stage == 3 || is_movable[v])) is_free[v] = 1, free.push_back(v);
      }
      std::vector<Vec3> old;
      old.reserve(free.size());
      for (std::uint32_t v : free) old.push_back(m.point(VertexId(v)));
      SmoothOptions so;
      so.iterations = kRepairRounds;
      so.optimise_below = kRepairOptimiseBelow;
      (void)smooth_nodes(m, free, so);
      for (std::size_t i = 0; i < free.size(); ++i) {
        is_free[free[i]] = 0;
        if (!(m.point(VertexId(free[i])) == old[i])) moved[free[i]] = 1;
        look_at(free[i]);
      }
      mend = to_mend();
    }
    r.repair_moved_nodes = static_cast<std::size_t>(std::count(moved.begin(), moved.end(), 1));
  }
  std::vector<std::uint32_t> bad = invalid_hexes();
  if (repair && bad.size() > before) {
    std::copy(placement.begin(), placement.end(), m.points_mutable().begin());
    r.repair_moved_nodes = 0;
    bad = invalid_hexes();
  }
  r.repaired_hexes = before - std::min(before, bad.size());
  r.invalid_hexes = bad.size();
  std::string why;  // a doublet among them, which no placement mends
  for (std::size_t i = 0; i < bad.size() && why.empty(); ++i) why = doublet(bad[i]);
  r.doublet = why;
  if (bad.empty() || allow_invalid) return;
  std::size_t inverted = 0, degenerate = 0, undefined = 0;
  std::string first;
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const HexValidity v = hex_validity(scaled_jacobian(m.hex_points(HexId(bad[i]))));
    inverted += v == HexValidity::Inverted ? 1 : 0;
    degenerate += v == HexValidity::Degenerate ? 1 : 0;
    undefined += v == HexValidity::Undefined ? 1 : 0;
    if (i < 5) first += (i ? ", " : "") + std::to_string(bad[i]) + " " + validity_name(v);
  }
  std::string counts;
  for (const auto& [n, name] : {std::pair{degenerate, "degenerate"}, {inverted, "inverted"}, {undefined, "undefined"}})
    if (n) counts += (counts.empty() ? "" : " and ") + std::to_string(n) + " " + name;
  throw SheetOpError(Reason::InvalidHexes,
                     op + ": the result would have " + counts + (bad.size() == 1 ? " hex" : " hexes") + " (first: " +
                         first + (bad.size() > 5 ? ", ..." : "") + ") that " +
                         (repair ? "the local repair could not make valid" : "no repair was asked to mend") +
                         (why.empty() ? "" : ": " + why) + "; nothing done (allow_invalid returns it)");
}

/// Deletes `dead` hexes and merges the vertex classes of `uf` (each at its centroid);
/// used by extraction and chord collapse.
SheetOpResult collapse(const HexMesh& mesh, const std::string& op, VertexUnion& uf, const std::vector<char>& dead,
                       const SheetOpOptions& options) {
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
  // The merged vertices are the ones placed (at their class's centroid).
  std::vector<std::uint32_t> merged;
  for (std::uint32_t v = 0; v < nv; ++v)
    if (uf.find(v) == v && used[v] && uf.size(v) > 1) merged.push_back(r.new_vertex_of_old[v]);
  enforce_validity(mesh, r, merged, op, options.allow_invalid, options.repair);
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
    if (uses_copy && (h >= nh || is_valid_hex(scaled_jacobian(mesh.hex_points(HexId(h)))))) watch.push_back(h);
  }
  return watch;
}

/// The positions of the copies of `pillowed` (pillow_faces in the header, "Placement").
/// `in_set` flags the set's hexes, `is_p` the pillowed half-faces.
std::vector<Vec3> place_copies(const HexMesh& mesh, const std::vector<char>& in_set, const std::vector<char>& is_p,
                               const std::vector<std::uint32_t>& pillowed, double shrink) {
  std::vector<Vec3> out;
  out.reserve(pillowed.size());
  struct PillowedAt {
    Vec3 inward;  ///< unit inward normal of a pillowed face at v
    Vec3 edge;    ///< its hex's edge from v that leaves the face (v to the far corner)
  };
  std::vector<PillowedAt> at_v;
  struct Surface {
    Vec3 normal;  ///< of its first face at v
    bool flat;    ///< every face of it at v planar and in one plane
  };
  std::vector<Surface> surfaces;  // the unpillowed domain-boundary faces of set hexes at v
  std::vector<Vec3> dirs, sums;
  std::vector<std::size_t> cluster;
  for (const std::uint32_t vi : pillowed) {
    const VertexId v(vi);
    const Vec3 pv = mesh.point(v);
    at_v.clear();
    surfaces.clear();
    // Every set hex at v: its proposal (trilinear map at v's corner moved by `shrink` along
    // its pillowed axes), its pillowed faces at v, and the boundary surfaces at v.
    Vec3 proposal_sum{};
    int proposals = 0;
    for (std::uint32_t h : mesh.vertex_hexes(v)) {
      if (!in_set[h]) continue;
      const HexCell& c = mesh.cells()[h];
      const int cv = corner_of(c, vi);
      Vec3 uvw{};
      for (int a = 0; a < 3; ++a) {
        const HalfFaceId hf = half_face(HexId(h), hex::kCornerFaces[cv][a]);
        const double corner = hex::kCornerCoords[cv][a];
        const bool pillowed_face = is_p[hf.idx()] != 0;
        uvw[a] = !pillowed_face ? corner : (corner == 0 ? shrink : 1 - shrink);
        if (pillowed_face) {
          const auto fv = mesh.face_vertices(hf);
          const Vec3 inward = unit(cross(mesh.point(fv[3]) - mesh.point(fv[1]), mesh.point(fv[2]) - mesh.point(fv[0])));
          at_v.push_back({inward, mesh.point(VertexId(c[hex::corner_along(cv, a)])) - pv});
          continue;
        }
        if (!mesh.is_boundary(hf)) continue;
        const auto fv = mesh.face_vertices(hf);
        const Vec3 q[4] = {mesh.point(fv[0]), mesh.point(fv[1]), mesh.point(fv[2]), mesh.point(fv[3])};
        const Vec3 n = unit(cross(q[2] - q[0], q[3] - q[1]));
        const double size = std::fmax(norm(q[2] - q[0]), norm(q[3] - q[1]));
        bool planar = true;
        for (const Vec3& x : q) planar = planar && std::fabs(dot(x - q[0], n)) <= kFlatFace * size;
        std::size_t j = 0;
        while (j < surfaces.size() && std::fabs(dot(surfaces[j].normal, n)) <= kSameSurfaceCos) ++j;
        if (j == surfaces.size())
          surfaces.push_back({n, planar});
        else
          surfaces[j].flat = surfaces[j].flat && planar && norm(cross(surfaces[j].normal, n)) <= kFlatFace;
      }
      proposal_sum += trilinear(mesh.hex_points(HexId(h)), uvw);
      ++proposals;
    }
    // proposals >= 1: v is on a pillowed face of a set hex.
    Vec3 d = (1.0 / proposals) * proposal_sum - pv;
    if (surfaces.empty()) {
      // Interior: the thickness solve (exact on lattices, concave edges and corners
      // included), unless it has no solution or strays from the proposals' mean.
      // Cluster the pillowed faces' inward normals into directions m_j (within ~25
      // degrees) and solve d . m_j = h_j in their span, h_j the thinnest over cluster j of
      // its faces' hex edge leaving the face at v, projected on m_j.
      dirs.clear();
      sums.clear();
      cluster.assign(at_v.size(), 0);
      for (std::size_t i = 0; i < at_v.size(); ++i) {
        const Vec3 n = at_v[i].inward;
        std::size_t j = 0;
        while (j < dirs.size() && dot(dirs[j], n) < kSameDirectionCos) ++j;
        if (j == dirs.size()) {
          dirs.push_back(n);
          sums.push_back(n);
        } else {
          sums[j] += n;
          dirs[j] = unit(sums[j]);
        }
        cluster[i] = j;
      }
      if (dirs.size() <= 3) {
        const std::size_t n = dirs.size();
        double g[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        for (std::size_t a = 0; a < n; ++a)
          for (std::size_t b = 0; b < n; ++b) g[a][b] = dot(dirs[a], dirs[b]);
        double hj[3] = {0, 0, 0};
        bool thick = true;
        for (std::size_t a = 0; a < n; ++a) {
          double thinnest = HUGE_VAL;
          for (std::size_t i = 0; i < at_v.size(); ++i)
            if (cluster[i] == a) thinnest = std::fmin(thinnest, dot(at_v[i].edge, dirs[a]));
          thick = thick && thinnest > 0 && thinnest < HUGE_VAL;  // not where an input hex is inverted
          hj[a] = shrink * thinnest;
        }
        auto det3 = [](const double m[3][3]) {
          return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                 m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        };
        const double det = det3(g);
        if (thick && std::fabs(det) > 1e-6) {
          Vec3 solved{};
          for (std::size_t j = 0; j < n; ++j) {  // Cramer's rule
            double m[3][3];
            for (std::size_t a = 0; a < 3; ++a)
              for (std::size_t b = 0; b < 3; ++b) m[a][b] = b == j ? (a < n ? hj[a] : 0.0) : g[a][b];
            solved += (det3(m) / det) * dirs[j];
          }
          const double ls = norm(solved), lp = norm(d);
          if (ls <= kAgreeRatio * lp && lp <= kAgreeRatio * ls && dot(solved, d) > kAgreeCos * ls * lp) d = solved;
        }
      }
    } else if (std::all_of(surfaces.begin(), surfaces.end(), [](const Surface& f) { return f.flat; })) {
      // A flat domain boundary: the copy stays on it exactly (in the plane, on the line of
      // two, at v on three or more).
      if (surfaces.size() == 1) {
        d = d - dot(d, surfaces[0].normal) * surfaces[0].normal;
      } else if (surfaces.size() == 2) {
        const Vec3 t = unit(cross(surfaces[0].normal, surfaces[1].normal));
        d = dot(d, t) * t;
      } else {
        d = Vec3{};
      }
    }
    out.push_back(pv + d);
  }
  return out;
}

/// The shrink set as a mask and the faces to pillow, ascending and distinct. Refuses a
/// bad shrink factor, an empty set, a hex out of range, a face not on the set's boundary.
struct PillowInput {
  std::vector<char> in_set;  // per hex
  std::vector<char> is_p;    // per half-face: pillowed
  std::vector<HalfFaceId> P;
};
PillowInput pillow_input(const HexMesh& mesh, std::span<const HexId> set, std::span<const HalfFaceId> faces,
                         const PillowOptions& options, const std::string& op) {
  const std::size_t nh = mesh.n_hexes();
  if (!(options.shrink > 0 && options.shrink < 1))
    throw SheetOpError(Reason::BadParameter, op + ": shrink must be in (0, 1), got " + std::to_string(options.shrink));
  if (set.empty()) throw SheetOpError(Reason::EmptySet, op + ": the shrink set is empty");
  PillowInput in;
  std::vector<char>& in_set = in.in_set;
  std::vector<char>& is_p = in.is_p;
  std::vector<HalfFaceId>& P = in.P;
  in_set.assign(nh, 0);
  for (HexId h : set) {
    if (h.idx() >= nh)
      throw SheetOpError(Reason::HexOutOfRange, op + ": hex " + std::to_string(h.idx()) + " is out of range (" +
                                                    std::to_string(nh) + " hexes)");
    in_set[h.idx()] = 1;
  }
  is_p.assign(6 * nh, 0);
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
  return in;
}

/// The copies of the pillowed faces' vertices: copy_of[v] (kInvalidIndex if none),
/// numbered nv, nv + 1, ... in order of first use; `pillowed` lists the originals by copy.
struct PillowCopies {
  std::vector<std::uint32_t> copy_of;
  std::vector<std::uint32_t> pillowed;
};
PillowCopies pillow_copies(const HexMesh& mesh, std::span<const HalfFaceId> P) {
  const std::size_t nv = mesh.n_vertices();
  PillowCopies c{std::vector<std::uint32_t>(nv, kInvalidIndex), {}};
  for (HalfFaceId hf : P)
    for (VertexId v : mesh.face_vertices(hf))
      if (c.copy_of[v.idx()] == kInvalidIndex) {
        c.copy_of[v.idx()] = static_cast<std::uint32_t>(nv + c.pillowed.size());
        c.pillowed.push_back(v.idx());
      }
  return c;
}

/// Refuses a set face towards the outside that keeps an original while its hex takes the
/// copy: it would tear the mesh open.
void refuse_torn_faces(const HexMesh& mesh, const PillowInput& in, const PillowCopies& c, const std::string& op) {
  const std::vector<char>& in_set = in.in_set;
  const std::vector<char>& is_p = in.is_p;
  const std::vector<std::uint32_t>& copy_of = c.copy_of;
  const std::size_t nh = mesh.n_hexes();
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
}

/// Refuses a pillowed surface that is not a manifold: more than 2 pillowed faces at an
/// edge, or pillowed faces at a vertex forming more than one fan.
void refuse_non_manifold_sheet(const HexMesh& mesh, std::span<const HalfFaceId> P, const PillowCopies& c,
                               const std::string& op) {
  const std::size_t nv = mesh.n_vertices();
  const std::vector<std::uint32_t>& copy_of = c.copy_of;
  const std::vector<std::uint32_t>& pillowed = c.pillowed;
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
}

SheetOpResult pillow_faces_impl(const HexMesh& mesh, const DualStructure* dual, std::span<const HexId> set,
                                std::span<const HalfFaceId> faces, const PillowOptions& options) {
  const std::string op = "pillow";
  const std::size_t nh = mesh.n_hexes(), nv = mesh.n_vertices();
  const PillowInput input = pillow_input(mesh, set, faces, options, op);
  const std::vector<char>& in_set = input.in_set;
  const std::vector<char>& is_p = input.is_p;
  const std::vector<HalfFaceId>& P = input.P;
  const PillowCopies copies_of = pillow_copies(mesh, P);
  const std::vector<std::uint32_t>& copy_of = copies_of.copy_of;
  const std::vector<std::uint32_t>& pillowed = copies_of.pillowed;
  refuse_torn_faces(mesh, input, copies_of, op);
  refuse_non_manifold_sheet(mesh, P, copies_of, op);

  std::vector<Vec3> pts(mesh.points().begin(), mesh.points().end());
  const std::vector<Vec3> copies_at = place_copies(mesh, in_set, is_p, pillowed, options.shrink);
  pts.insert(pts.end(), copies_at.begin(), copies_at.end());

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
  enforce_validity(mesh, r, copies, op, options.allow_invalid, options.repair);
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

SheetOpResult dice(const HexMesh& mesh, const DualStructure& dual, SheetId s, const SheetOpOptions& options) {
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
  const std::size_t n_points = pts.size();
  SheetOpResult r = assemble(mesh, op, std::move(pts), std::move(cells), vertex_origin, hex_origin, false);
  std::vector<std::uint32_t> midpoints(n_points - nv);
  std::iota(midpoints.begin(), midpoints.end(), static_cast<std::uint32_t>(nv));
  enforce_validity(mesh, r, midpoints, op, options.allow_invalid, options.repair);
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

SheetOpResult dice(const HexMesh& mesh, SheetId s, const SheetOpOptions& options) {
  return dice(mesh, compute_dual(mesh), s, options);
}

// ---------------------------------------------------------------- extraction

SheetOpResult extract_sheet(const HexMesh& mesh, const DualStructure& dual, SheetId s, const SheetOpOptions& options) {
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
  SheetOpResult r = collapse(mesh, op, uf, dead, options);
  finish_dual(r, mesh, &dual);
  map_dual(dual, r);
  return r;
}

SheetOpResult extract_sheet(const HexMesh& mesh, SheetId s, const SheetOpOptions& options) {
  return extract_sheet(mesh, compute_dual(mesh), s, options);
}

// ---------------------------------------------------------------- chord collapse

SheetOpResult collapse_chord(const HexMesh& mesh, const DualStructure& dual, ChordId c, int diagonal,
                             const SheetOpOptions& options) {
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
  SheetOpResult r = collapse(mesh, op, uf, dead, options);
  finish_dual(r, mesh, &dual);
  map_dual(dual, r);
  return r;
}

SheetOpResult collapse_chord(const HexMesh& mesh, ChordId c, int diagonal, const SheetOpOptions& options) {
  return collapse_chord(mesh, compute_dual(mesh), c, diagonal, options);
}

}  // namespace hexdual
