// Smoothing (smooth.hpp): a guarded Laplacian pass and a compass-search pass that
// improves the lexicographic objective of smooth.hpp (minimum scaled Jacobian, then the
// number of the node's terms at it) around each node of the worst hexes, with boundary
// nodes kept on their input boundary; and pillowing's back-off of flat copies.
//
// The per-hex scores (scaled Jacobian, degenerate = -3) are cached and refreshed around
// every kept move, so a node's current local minimum costs one pass over its incident
// hexes; trial positions are scored with an early exit as soon as the trial cannot win:
// one incident hex falls below the minimum it may not go under, or, tied with it, it has
// as many terms at that minimum as the position it must beat.
#include "hexdual/core/smooth.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/hex_tables.hpp"

namespace hexdual {

namespace {

constexpr double kDegenerateScore = -3;

/// The smoother's quality of a hex from its terms: their minimum (the scaled Jacobian),
/// with a degenerate hex (Verdict's 1e30) and a non-finite term below every real value.
/// The cached scores and the quality pass's trials both come from here, so they agree.
double score_of(const ScaledJacobianTerms& t) {
  if (t.degenerate) return kDegenerateScore;
  double s = HUGE_VAL;
  for (const double x : t.term) {
    if (std::isnan(x)) return kDegenerateScore;
    s = std::min(s, x);
  }
  return s;
}

bool finite(Vec3 p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

double score(const HexPoints& p) {
  for (const Vec3& q : p)
    if (!finite(q)) return kDegenerateScore;
  return score_of(scaled_jacobian_terms(p));
}

/// Terms of the scaled Jacobian within this of a node's local minimum count as at it (flat
/// corners of templates come out as 0 or as rounding noise of either sign).
constexpr double kTie = 1e-9;

/// The quality pass's objective at a node, compared lexicographically (smooth.hpp): the
/// minimum score of its incident hexes (higher is better), then how many of the terms it
/// moves are within kTie of that minimum (fewer is better).
struct Objective {
  double min = HUGE_VAL;
  std::size_t at_min = 0;
};

/// a strictly better than b.
bool better(const Objective& a, const Objective& b) {
  if (a.min != b.min) return a.min > b.min;
  return a.at_min < b.at_min;
}

Vec3 unit(Vec3 v) {
  const double n = norm(v);
  return n > 0 ? (1.0 / n) * v : v;
}

/// Two unit vectors spanning the plane normal to the unit vector n. For an axis normal
/// they are exact axes (so sliding in x = 0 keeps x exactly 0).
std::array<Vec3, 2> tangent_basis(Vec3 n) {
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (std::fabs(n[i]) < std::fabs(n[axis])) axis = i;
  Vec3 e{};
  e[axis] = 1;
  const Vec3 t1 = unit(cross(n, e));
  return {t1, cross(n, t1)};
}

Vec3 bilinear(const std::array<Vec3, 4>& q, double u, double v) {
  return (1 - u) * (1 - v) * q[0] + u * (1 - v) * q[1] + u * v * q[2] + (1 - u) * v * q[3];
}

/// A point of the bilinear patch q (corners in face order) close to p: Gauss-Newton on
/// (u, v), clamped to the unit square. The result is always a point of the patch.
Vec3 closest_on_bilinear(const std::array<Vec3, 4>& q, Vec3 p) {
  double u = 0.5, v = 0.5;
  for (int it = 0; it < 24; ++it) {
    const Vec3 r = bilinear(q, u, v) - p;
    const Vec3 su = (1 - v) * (q[1] - q[0]) + v * (q[2] - q[3]);
    const Vec3 sv = (1 - u) * (q[3] - q[0]) + u * (q[2] - q[1]);
    const double a = dot(su, su), b = dot(su, sv), c = dot(sv, sv);
    const double g1 = dot(su, r), g2 = dot(sv, r);
    const double det = a * c - b * b;
    if (!(det > 1e-300)) break;
    const double un = std::clamp(u - (c * g1 - b * g2) / det, 0.0, 1.0);
    const double vn = std::clamp(v - (a * g2 - b * g1) / det, 0.0, 1.0);
    const bool done = std::fabs(un - u) + std::fabs(vn - v) < 1e-15;
    u = un;
    v = vn;
    if (done) break;
  }
  return bilinear(q, u, v);
}

/// A small deterministic generator (splitmix64) for the search's random rotations, seeded
/// by the node and the pass, so that a run is reproducible.
class Random {
 public:
  Random(std::uint32_t a, std::uint32_t b) : s_((std::uint64_t(a) << 32) ^ b ^ 0x9e3779b97f4a7c15ull) {}
  double uniform() {  // in [0, 1)
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t s_;
};

enum class Kind : std::uint8_t { Free, Frozen, Plane, Line, Surface, Fixed };

/// A sliding boundary node's constraint, from the input positions.
struct Slide {
  Vec3 origin;                  ///< input position
  Vec3 n;                       ///< plane: unit normal; surface: mean normal of its faces
  Vec3 t1, t2;                  ///< plane, surface: tangent basis; line: t1 = direction
  double tmin = 0, tmax = 0;    ///< line: the parameters of its two line neighbours
  std::uint32_t line_nb[2] = {kInvalidIndex, kInvalidIndex};
  double size = 0;              ///< the longest diagonal of its boundary faces
  std::uint32_t patch_begin = 0, patch_end = 0;  ///< its boundary half-faces in patch_
};

class Smoother {
 public:
  Smoother(HexMesh& mesh, const SmoothOptions& o)
      : mesh_(mesh), o_(o), pts_(mesh.points_mutable()), cells_(mesh.cells()) {}

  SmoothReport run() {
    SmoothReport rep;
    rep.before = quality_table(mesh_);
    const std::size_t nv = mesh_.n_vertices(), nh = mesh_.n_hexes();
    q_.resize(nh);
    for (std::size_t h = 0; h < nh; ++h) q_[h] = score(mesh_.hex_points(HexId(static_cast<std::uint32_t>(h))));
    rep.min_score_before = nh ? *std::min_element(q_.begin(), q_.end()) : 0.0;
    classify(rep);
    moved_.assign(nv, 0);
    stamp_.assign(nv, 0);
    for (int it = 0; it < o_.iterations; ++it) {
      std::size_t moves = 0;
      if (o_.laplacian) moves += laplacian_pass();
      for (int pass = 0; pass < o_.quality_passes; ++pass) {
        const std::size_t m = quality_pass();
        moves += m;
        if (m == 0) break;
      }
      ++rep.iterations;
      if (moves == 0) break;
    }
    rep.moved = static_cast<std::size_t>(std::count(moved_.begin(), moved_.end(), 1));
    rep.after = quality_table(mesh_);
    rep.min_score_after = nh ? *std::min_element(q_.begin(), q_.end()) : 0.0;
    return rep;
  }

 private:
  // ---------------------------------------------------------------- classification

  /// The boundary half-faces at v (each boundary face at v once: it has one hex).
  void boundary_faces_at(std::uint32_t v, std::vector<HalfFaceId>& out) const {
    out.clear();
    for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v))) {
      const int cv = corner_of(cells_[h], v);
      for (int a = 0; a < 3; ++a) {
        const HalfFaceId hf = half_face(HexId(h), hex::kCornerFaces[cv][a]);
        if (mesh_.is_boundary(hf)) out.push_back(hf);
      }
    }
  }

  std::array<Vec3, 4> input_quad(HalfFaceId hf) const {
    const auto fv = mesh_.face_vertices(hf);
    return {input_[fv[0].idx()], input_[fv[1].idx()], input_[fv[2].idx()], input_[fv[3].idx()]};
  }

  void classify(SmoothReport& rep) {
    const std::size_t nv = mesh_.n_vertices();
    input_.assign(pts_.begin(), pts_.end());
    kind_.assign(nv, Kind::Free);
    slide_of_.assign(nv, kInvalidIndex);
    const double cos_feature = std::cos(o_.feature_angle_degrees * std::numbers::pi / 180);
    std::vector<HalfFaceId> bf;
    struct FaceInfo {
      Vec3 n;
      double area2;  // |cross of the diagonals|
      bool planar;
      int cluster;
    };
    std::vector<FaceInfo> info;
    struct Nb {
      std::uint32_t w;
      int faces[2];
      int count;
    };
    std::vector<Nb> nbs;
    std::vector<std::pair<Vec3, Vec3>> clusters;  // (normal, a point of the plane)
    for (std::uint32_t v = 0; v < nv; ++v) {
      if (!o_.frozen.empty() && o_.frozen[v]) {
        kind_[v] = Kind::Frozen;
        ++rep.frozen;
        continue;
      }
      if (mesh_.vertex_hexes(VertexId(v)).empty()) {
        kind_[v] = Kind::Fixed;  // unused vertex: nothing to smooth
        continue;
      }
      boundary_faces_at(v, bf);
      if (bf.empty()) continue;  // interior: free
      if (o_.boundary == BoundaryMode::Fixed) {
        kind_[v] = Kind::Fixed;
        ++rep.boundary.fixed;
        continue;
      }
      // Per face: normal, planarity; per boundary neighbour: the faces at edge (v, w).
      info.clear();
      nbs.clear();
      double size = 0;
      bool ok = true, all_planar = true;
      for (std::size_t i = 0; i < bf.size(); ++i) {
        const auto q = input_quad(bf[i]);
        const Vec3 c = cross(q[2] - q[0], q[3] - q[1]);
        const double d0 = norm(q[2] - q[0]), d1 = norm(q[3] - q[1]);
        const double l = std::max(d0, d1);
        size = std::max(size, l);
        if (!(norm(c) > 1e-12 * l * l)) ok = false;  // a degenerate face
        const Vec3 n = unit(c);
        const Vec3 centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
        bool planar = true;
        for (const Vec3& p : q) planar = planar && std::fabs(dot(p - centre, n)) <= 1e-9 * l;
        all_planar = all_planar && planar;
        info.push_back({n, norm(c), planar, -1});
        const auto fv = mesh_.face_vertices(bf[i]);
        int at = 0;
        while (at < 4 && fv[at].idx() != v) ++at;
        for (const std::uint32_t w : {fv[(at + 1) % 4].idx(), fv[(at + 3) % 4].idx()}) {
          auto it = std::find_if(nbs.begin(), nbs.end(), [&](const Nb& b) { return b.w == w; });
          if (it == nbs.end()) {
            nbs.push_back({w, {static_cast<int>(i), -1}, 1});
          } else {
            if (it->count < 2) it->faces[1] = static_cast<int>(i);
            ++it->count;
          }
        }
      }
      for (const Nb& b : nbs) ok = ok && b.count == 2;  // a manifold boundary point
      Kind k = Kind::Fixed;
      Slide s;
      s.origin = input_[v];
      s.size = size;
      if (ok && all_planar) {
        clusters.clear();
        for (std::size_t i = 0; i < info.size(); ++i) {
          FaceInfo& f = info[i];
          const Vec3 p0 = input_quad(bf[i])[0];
          for (std::size_t c = 0; c < clusters.size() && f.cluster < 0; ++c)
            if (dot(f.n, clusters[c].first) > 1 - 1e-12 && std::fabs(dot(p0 - clusters[c].second, clusters[c].first)) <= 1e-9 * size)
              f.cluster = static_cast<int>(c);
          if (f.cluster < 0) {
            f.cluster = static_cast<int>(clusters.size());
            clusters.push_back({f.n, p0});
          }
        }
        if (clusters.size() == 1) {
          k = Kind::Plane;
          s.n = clusters[0].first;
          const auto t = tangent_basis(s.n);
          s.t1 = t[0];
          s.t2 = t[1];
        } else if (clusters.size() == 2) {
          const Vec3 c = cross(clusters[0].first, clusters[1].first);
          int found = 0;
          for (const Nb& b : nbs)
            if (info[static_cast<std::size_t>(b.faces[0])].cluster != info[static_cast<std::size_t>(b.faces[1])].cluster) {
              if (found < 2) s.line_nb[found] = b.w;
              ++found;
            }
          if (found == 2 && norm(c) > 1e-6) {
            s.t1 = unit(c);
            double t0 = dot(input_[s.line_nb[0]] - s.origin, s.t1), t1 = dot(input_[s.line_nb[1]] - s.origin, s.t1);
            if (t0 > t1) {
              std::swap(t0, t1);
              std::swap(s.line_nb[0], s.line_nb[1]);
            }
            if (t0 < 0 && t1 > 0) {
              k = Kind::Line;
              s.tmin = t0;
              s.tmax = t1;
            }
          }
        }
      }
      if (ok && k == Kind::Fixed) {
        // Curved or faceted: a surface node unless a feature edge meets it.
        bool smooth_here = true;
        for (const Nb& b : nbs)
          smooth_here = smooth_here && dot(info[static_cast<std::size_t>(b.faces[0])].n,
                                           info[static_cast<std::size_t>(b.faces[1])].n) >= cos_feature;
        if (smooth_here) {
          Vec3 n{};
          for (const FaceInfo& f : info) n += f.area2 * f.n;
          if (norm(n) > 0) {
            k = Kind::Surface;
            s.n = unit(n);
            const auto t = tangent_basis(s.n);
            s.t1 = t[0];
            s.t2 = t[1];
          }
        }
      }
      kind_[v] = k;
      switch (k) {
        case Kind::Plane: ++rep.boundary.plane; break;
        case Kind::Line: ++rep.boundary.line; break;
        case Kind::Surface: ++rep.boundary.surface; break;
        default: ++rep.boundary.fixed; break;
      }
      if (k == Kind::Fixed) continue;
      s.patch_begin = static_cast<std::uint32_t>(patch_.size());
      if (k != Kind::Line) patch_.insert(patch_.end(), bf.begin(), bf.end());
      s.patch_end = static_cast<std::uint32_t>(patch_.size());
      slide_of_[v] = static_cast<std::uint32_t>(slides_.size());
      slides_.push_back(s);
    }
  }

  // ---------------------------------------------------------------- constraints

  /// The closest point found on the node's input boundary faces.
  Vec3 project_on_patch(const Slide& s, Vec3 p) const {
    Vec3 best = s.origin;
    double best_d = HUGE_VAL;
    for (std::uint32_t i = s.patch_begin; i < s.patch_end; ++i) {
      const Vec3 c = closest_on_bilinear(input_quad(patch_[i]), p);
      const double d = dot(c - p, c - p);
      if (d < best_d) {
        best_d = d;
        best = c;
      }
    }
    return best;
  }

  /// Puts a proposed position of v on v's boundary; false if it cannot go there.
  bool constrain(std::uint32_t v, Vec3& p) const {
    switch (kind_[v]) {
      case Kind::Free: return true;
      case Kind::Plane: {
        const Slide& s = slides_[slide_of_[v]];
        p = p - dot(p - s.origin, s.n) * s.n;
        const Vec3 c = project_on_patch(s, p);
        return norm(c - p) <= 1e-9 * s.size;  // inside its input faces
      }
      case Kind::Line: {
        const Slide& s = slides_[slide_of_[v]];
        const double t = dot(p - s.origin, s.t1);
        if (!(t > s.tmin && t < s.tmax)) return false;
        p = s.origin + t * s.t1;
        return true;
      }
      case Kind::Surface: p = project_on_patch(slides_[slide_of_[v]], p); return true;
      default: return false;
    }
  }

  [[nodiscard]] bool movable(std::uint32_t v) const {
    const Kind k = kind_[v];
    return k == Kind::Free || k == Kind::Plane || k == Kind::Line || k == Kind::Surface;
  }

  // ---------------------------------------------------------------- scores

  /// The minimum and the sum of the scores of v's incident hexes with v at p (no early exit).
  std::pair<double, double> local_min_sum(std::uint32_t v, Vec3 p) const {
    double m = HUGE_VAL, sum = 0;
    for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v))) {
      const HexCell& c = cells_[h];
      HexPoints hp;
      for (int i = 0; i < 8; ++i) hp[i] = c[i] == v ? p : pts_[c[i]];
      const double q = score(hp);
      m = std::min(m, q);
      sum += q;
    }
    return {m, sum};
  }

  /// The quality pass's objective at v with v at p: the minimum of the incident hexes'
  /// scores (score_of their 9 terms), and how many of the terms v moves (in each hex the
  /// centre's and those of v's corner and its three edge neighbours; a degenerate hex: one,
  /// at its score) are within kTie of it. With `ref` (the objective to beat) it stops as
  /// soon as the trial cannot beat it, returning an objective that does not: once a hex
  /// scores below ref->min, or, at ref->min (then the final minimum is ref->min or lower,
  /// and the band fixed), once as many terms are in the band as ref's.
  Objective objective(std::uint32_t v, Vec3 p, const Objective* ref) {
    Objective o;
    moved_terms_.clear();
    std::size_t counted = 0, tied = 0;
    const bool p_finite = finite(p);  // the other nodes are (checked at the start, kept since)
    for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v))) {
      const HexCell& c = cells_[h];
      HexPoints hp;
      for (int i = 0; i < 8; ++i) hp[i] = c[i] == v ? p : pts_[c[i]];
      const ScaledJacobianTerms t = scaled_jacobian_terms(hp);
      const double s = p_finite ? score_of(t) : kDegenerateScore;
      o.min = std::min(o.min, s);
      if (ref && o.min < ref->min) return o;
      if (s == kDegenerateScore) {
        moved_terms_.push_back(s);
      } else {
        const int cv = corner_of(c, v);
        moved_terms_.push_back(t.term[0]);
        moved_terms_.push_back(t.term[static_cast<std::size_t>(cv) + 1]);
        for (int a = 0; a < 3; ++a)
          moved_terms_.push_back(t.term[static_cast<std::size_t>(hex::corner_along(cv, a)) + 1]);
      }
      if (ref && o.min == ref->min) {
        const double band = ref->min + kTie;
        for (; counted < moved_terms_.size(); ++counted) tied += moved_terms_[counted] <= band ? 1 : 0;
        if (tied >= ref->at_min) {
          o.at_min = tied;
          return o;
        }
      }
    }
    const double band = o.min + kTie;
    for (const double x : moved_terms_) o.at_min += x <= band ? 1 : 0;
    return o;
  }

  [[nodiscard]] double current_sum(std::uint32_t v) const {
    double sum = 0;
    for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v))) sum += q_[h];
    return sum;
  }

  [[nodiscard]] double current_min(std::uint32_t v) const {
    double m = HUGE_VAL;
    for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v))) m = std::min(m, q_[h]);
    return m;
  }

  void commit(std::uint32_t v, Vec3 p) {
    pts_[v] = p;
    moved_[v] = 1;
    for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v))) q_[h] = score(mesh_.hex_points(HexId(h)));
  }

  // ---------------------------------------------------------------- Laplacian

  /// The neighbours Laplacian averages: for an interior node, its edge neighbours; for a
  /// plane or surface node, its neighbours along boundary edges; for a line node, its two
  /// line neighbours.
  void neighbours(std::uint32_t v, std::vector<std::uint32_t>& out) const {
    out.clear();
    const Kind k = kind_[v];
    if (k == Kind::Line) {
      const Slide& s = slides_[slide_of_[v]];
      out.assign(std::begin(s.line_nb), std::end(s.line_nb));
      return;
    }
    if (k == Kind::Free) {
      for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v))) {
        const HexCell& c = cells_[h];
        const int cv = corner_of(c, v);
        for (int a = 0; a < 3; ++a) out.push_back(c[hex::corner_along(cv, a)]);
      }
    } else {
      const Slide& s = slides_[slide_of_[v]];
      for (std::uint32_t i = s.patch_begin; i < s.patch_end; ++i) {
        const auto fv = mesh_.face_vertices(patch_[i]);
        int at = 0;
        while (at < 4 && fv[at].idx() != v) ++at;
        out.push_back(fv[(at + 1) % 4].idx());
        out.push_back(fv[(at + 3) % 4].idx());
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }

  std::size_t laplacian_pass() {
    std::size_t moves = 0;
    std::vector<std::uint32_t> nb;
    for (std::uint32_t v = 0; v < pts_.size(); ++v) {
      if (!movable(v)) continue;
      neighbours(v, nb);
      if (nb.empty()) continue;
      Vec3 target{};
      for (std::uint32_t w : nb) target += pts_[w];
      target = (1.0 / static_cast<double>(nb.size())) * target;
      const Vec3 p0 = pts_[v];
      const double old = current_min(v), old_sum = current_sum(v);
      for (const double t : {1.0, 0.5, 0.25}) {
        Vec3 p = p0 + t * (target - p0);
        if (!constrain(v, p) || p == p0) continue;
        const auto [m, sum] = local_min_sum(v, p);
        if (m >= old && sum >= old_sum) {
          commit(v, p);
          ++moves;
          break;
        }
      }
    }
    return moves;
  }

  // ---------------------------------------------------------------- quality pass

  /// The compass directions of v, each as long as the mean edge at v: the coordinate
  /// axes and the cube diagonals (14) for an interior node, the two tangents and their
  /// diagonals (8) for a plane or surface node, the line's two directions for a line node.
  void directions(std::uint32_t v, std::vector<Vec3>& out, std::vector<std::uint32_t>& nb) const {
    out.clear();
    nb.clear();
    for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v))) {
      const HexCell& c = cells_[h];
      const int cv = corner_of(c, v);
      for (int a = 0; a < 3; ++a) nb.push_back(c[hex::corner_along(cv, a)]);
    }
    double len = 0;
    for (std::uint32_t w : nb) len += norm(pts_[w] - pts_[v]);
    len /= static_cast<double>(nb.size());
    if (!(len > 0)) return;
    const Kind k = kind_[v];
    if (k == Kind::Free) {
      for (int a = 0; a < 3; ++a) {
        Vec3 e{};
        e[a] = len;
        out.push_back(e);
        out.push_back(-1.0 * e);
      }
      const double r = len / std::sqrt(3.0);
      for (int m = 0; m < 8; ++m) out.push_back({(m & 1) ? r : -r, (m & 2) ? r : -r, (m & 4) ? r : -r});
      return;
    }
    const Slide& s = slides_[slide_of_[v]];
    out.push_back(len * s.t1);
    out.push_back(-len * s.t1);
    if (k == Kind::Line) return;
    out.push_back(len * s.t2);
    out.push_back(-len * s.t2);
    const double r = len / std::sqrt(2.0);
    for (int m = 0; m < 4; ++m) out.push_back(((m & 1) ? r : -r) * s.t1 + ((m & 2) ? r : -r) * s.t2);
  }

  /// Turns the direction set by a random rotation: about a random axis for an interior
  /// node, about the normal for a plane or surface node (a line node keeps its two).
  void rotate(std::uint32_t v, std::vector<Vec3>& dirs, Random& rng) const {
    const Kind k = kind_[v];
    if (k == Kind::Line) return;
    const double angle = 2 * std::numbers::pi * rng.uniform();
    Vec3 axis;
    if (k == Kind::Free) {
      // A uniform random axis: z uniform in [-1, 1], azimuth uniform.
      const double z = 2 * rng.uniform() - 1, phi = 2 * std::numbers::pi * rng.uniform(), r = std::sqrt(1 - z * z);
      axis = {r * std::cos(phi), r * std::sin(phi), z};
    } else {
      axis = slides_[slide_of_[v]].n;
    }
    const double c = std::cos(angle), sn = std::sin(angle);
    for (Vec3& d : dirs) d = c * d + sn * cross(axis, d) + (1 - c) * dot(axis, d) * axis;  // Rodrigues
  }

  /// Compass search from v's position for a better objective (smooth.hpp): polls the directions
  /// (from the last successful one) at a fraction of their length, 1/4 at first, doubled
  /// (up to 1/2) after a success and halved after a failed poll, down to 1e-4; commits the
  /// best position found within search_evaluations trials.
  bool search(std::uint32_t v, std::vector<Vec3>& dirs, std::vector<std::uint32_t>& nb) {
    directions(v, dirs, nb);
    if (dirs.empty()) return false;
    const Vec3 start = pts_[v];
    Vec3 p = start;
    Objective f = objective(v, p, nullptr);
    double step = 0.25;
    int evals = 0;
    std::size_t first = 0;
    Random rng(v, epoch_);
    while (evals < o_.search_evaluations && step > 1e-4) {
      bool improved = false;
      for (std::size_t i = 0; i < dirs.size() && evals < o_.search_evaluations; ++i) {
        const std::size_t d = (first + i) % dirs.size();
        Vec3 c = p + step * dirs[d];
        if (!constrain(v, c) || c == p) continue;
        ++evals;
        const Objective fc = objective(v, c, &f);
        if (better(fc, f)) {
          p = c;
          f = fc;
          first = d;
          improved = true;
          break;
        }
      }
      step = improved ? std::min(2 * step, 0.5) : 0.5 * step;
      if (!improved) rotate(v, dirs, rng);
    }
    if (p == start) return false;
    commit(v, p);
    return true;
  }

  std::size_t quality_pass() {
    // The hexes below optimise_below, worst first: a counting sort on 256 score buckets
    // over [-3, optimise_below) (linear), hex id order inside a bucket.
    constexpr int kBuckets = 256;
    const double lo = kDegenerateScore, hi = o_.optimise_below;
    if (!(hi > lo)) return 0;
    std::vector<std::uint32_t> count(kBuckets + 1, 0);
    auto bucket = [&](double s) {
      return std::clamp(static_cast<int>((s - lo) / (hi - lo) * kBuckets), 0, kBuckets - 1);
    };
    std::size_t n = 0;
    for (double s : q_)
      if (s < hi) {
        ++count[static_cast<std::size_t>(bucket(s)) + 1];
        ++n;
      }
    if (n == 0) return 0;
    for (int b = 0; b < kBuckets; ++b) count[static_cast<std::size_t>(b) + 1] += count[static_cast<std::size_t>(b)];
    std::vector<std::uint32_t> order(n);
    for (std::uint32_t h = 0; h < q_.size(); ++h)
      if (q_[h] < hi) order[count[static_cast<std::size_t>(bucket(q_[h]))]++] = h;
    ++epoch_;
    std::size_t moves = 0;
    std::vector<Vec3> dirs;
    std::vector<std::uint32_t> nb;
    for (std::uint32_t h : order) {
      if (!(q_[h] < hi)) continue;  // raised meanwhile by a neighbour's move
      for (std::uint32_t v : cells_[h]) {
        if (!movable(v) || stamp_[v] == epoch_) continue;
        stamp_[v] = epoch_;
        if (search(v, dirs, nb)) ++moves;
      }
    }
    return moves;
  }

  HexMesh& mesh_;
  const SmoothOptions& o_;
  std::span<Vec3> pts_;
  std::span<const HexCell> cells_;
  std::vector<Vec3> input_;
  std::vector<double> q_;
  std::vector<Kind> kind_;
  std::vector<std::uint32_t> slide_of_;
  std::vector<Slide> slides_;
  std::vector<HalfFaceId> patch_;
  std::vector<char> moved_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t epoch_ = 0;
  std::vector<double> moved_terms_;  // objective()'s scratch
};

}  // namespace

SmoothReport smooth(HexMesh& mesh, const SmoothOptions& options) {
  if (!options.frozen.empty() && options.frozen.size() != mesh.n_vertices())
    throw Error("smooth: the frozen mask has " + std::to_string(options.frozen.size()) + " entries, the mesh " +
                std::to_string(mesh.n_vertices()) + " vertices");
  if (options.iterations < 0) throw Error("smooth: iterations must be >= 0, got " + std::to_string(options.iterations));
  if (options.search_evaluations < 1)
    throw Error("smooth: search_evaluations must be >= 1, got " + std::to_string(options.search_evaluations));
  if (options.quality_passes < 1)
    throw Error("smooth: quality_passes must be >= 1, got " + std::to_string(options.quality_passes));
  if (!(options.feature_angle_degrees > 0 && options.feature_angle_degrees < 180))
    throw Error("smooth: feature_angle_degrees must be in (0, 180)");
  if (std::isnan(options.optimise_below)) throw Error("smooth: optimise_below is NaN");
  const auto pts = mesh.points();
  for (std::size_t v = 0; v < pts.size(); ++v)
    if (!std::isfinite(pts[v].x) || !std::isfinite(pts[v].y) || !std::isfinite(pts[v].z))
      throw Error("smooth: vertex " + std::to_string(v) + " has a non-finite coordinate");
  Smoother s(mesh, options);
  return s.run();
}

std::vector<char> unrefined_vertices(const HexMesh& mesh) {
  const Attribute* a = mesh.hex_attributes().find("level");
  if (a == nullptr)
    throw Error("the mesh has no hex attribute 'level' (written by refinement: 0 = an untouched input cell)");
  if (a->components != 1) throw Error("hex attribute 'level' has " + std::to_string(a->components) + " components, expected 1");
  std::vector<char> frozen(mesh.n_vertices(), 0);
  for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h) {
    const bool zero = a->is_int() ? std::get<0>(a->values)[h] == 0 : std::get<1>(a->values)[h] == 0.0;
    if (zero)
      for (std::uint32_t v : mesh.cell(HexId(h))) frozen[v] = 1;
  }
  return frozen;
}

int back_off_flat(HexMesh& mesh, std::span<const std::uint32_t> vertices, std::span<const Vec3> anchors,
                  std::span<const std::uint32_t> watched, const BackOffOptions& options) {
  if (vertices.size() != anchors.size())
    throw Error("back_off_flat: " + std::to_string(vertices.size()) + " vertices but " +
                std::to_string(anchors.size()) + " anchors");
  const std::size_t nv = mesh.n_vertices();
  std::vector<std::uint32_t> slot(nv, kInvalidIndex);  // vertex -> its index in `vertices`
  for (std::size_t k = 0; k < vertices.size(); ++k) {
    if (vertices[k] >= nv) throw Error("back_off_flat: vertex " + std::to_string(vertices[k]) + " out of range");
    slot[vertices[k]] = static_cast<std::uint32_t>(k);
  }
  for (std::uint32_t h : watched)
    if (h >= mesh.n_hexes()) throw Error("back_off_flat: hex " + std::to_string(h) + " out of range");
  const auto pts = mesh.points_mutable();
  const auto sj = [&](std::uint32_t h) { return scaled_jacobian(mesh.hex_points(HexId(h))); };
  std::vector<Vec3> saved(vertices.size());
  int kept = 0;
  for (int round = 0; round < options.max_rounds; ++round) {
    std::vector<char> back(vertices.size(), 0);
    double worst = HUGE_VAL;
    for (std::uint32_t h : watched) {
      const double q = sj(h);
      worst = std::fmin(worst, q);
      if (q < options.flat)
        for (std::uint32_t v : mesh.cell(HexId(h)))
          if (slot[v] != kInvalidIndex) back[slot[v]] = 1;
    }
    if (worst >= options.flat) break;
    for (std::size_t k = 0; k < vertices.size(); ++k) saved[k] = pts[vertices[k]];
    for (std::size_t k = 0; k < vertices.size(); ++k)
      if (back[k]) pts[vertices[k]] = 0.5 * (pts[vertices[k]] + anchors[k]);
    double after = HUGE_VAL;
    for (std::uint32_t h : watched) after = std::fmin(after, sj(h));
    if (after <= worst) {  // no better: keep the previous round's positions
      for (std::size_t k = 0; k < vertices.size(); ++k) pts[vertices[k]] = saved[k];
      break;
    }
    ++kept;
  }
  return kept;
}

}  // namespace hexdual
