// Smoothing (smooth.hpp): a guarded Laplacian pass and a compass-search pass that
// improves the lexicographic objective of smooth.hpp (minimum scaled Jacobian, then the
// number of the node's terms at it) around each node of the worst hexes, with boundary
// nodes kept on their input boundary; and pillowing's back-off of flat copies.
//
// How it is fast (every piece changes the cost, none the rule a move is kept by):
//  - Cached terms: every hex's score (scaled Jacobian, degenerate = -3) and its 8 corner
//    terms are kept and refreshed from the values a kept trial computed. A node moves 5 of
//    a hex's 9 terms (the centre's, its corner's and its 3 edge neighbours'); the other 4
//    come from the cache, so a trial computes 5 terms per incident hex, not 9, and a kept
//    move computes nothing again. The terms come from scaled_jacobian_terms.hpp, the
//    definitions quality.cpp uses, so a cached score is bitwise scaled_jacobian().
//  - Early exit, term by term: a trial fails as soon as one term falls below the minimum
//    it may not go under (or a valid hex's term reaches the flat tolerance). The compass
//    search computes the terms lowest first (those most likely to fail).
//  - Exact skips: a node's pass is a function of the positions of the nodes of its hexes
//    (its search's random rotations are seeded by the node and its own move count). A node
//    whose last Laplacian trial or search found nothing, and none of whose hexes changed
//    since, would find nothing again: it is skipped. A search also stops (or is not
//    started) when no position can beat the current one: the minimum lies at a term the
//    node does not move and none of its own terms is at it.
//  - Colours: the movable nodes are coloured so that no two nodes of one colour share a
//    hex (greedy, in id order: 8 colours on a grid). A pass visits the colours in turn; the
//    nodes of one colour read and write disjoint hexes, so they are visited in parallel and
//    the result is the same, bit for bit, for any number of threads.
#include "hexdual/core/smooth.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <numbers>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "scaled_jacobian_terms.hpp"

namespace hexdual {

namespace {

constexpr double kDegenerateScore = -3;

/// Terms of the scaled Jacobian within this of a node's local minimum count as at it (flat
/// corners of templates come out as 0 or as rounding noise of either sign).
constexpr double kTie = 1e-9;

/// The band above a node's local minimum whose terms the objective's third part counts
/// (smooth.hpp: the deficit). Chosen by measurement (smooth.hpp).
constexpr double kNearMin = 0.03;

/// The closing phase (smooth.hpp): at most this many Laplacian passes, each trying steps of
/// 1, 1/2, ..., 1/32 of the way to the mean.
constexpr int kClosingLaplacianPasses = 10;
constexpr int kClosingLaplacianSteps = 6;

/// A term's value for the smoother: sj::term_value with kDegenerateScore where a vector has
/// zero length (Verdict's 1e30 for the whole hex) or the term is NaN. A hex's score is the
/// minimum of its 9 values: its scaled Jacobian, with a degenerate hex below every real
/// value (terms lie in [-1, 1]).
inline double term_value(double ax, double ay, double az, double bx, double by, double bz, double cx, double cy,
                         double cz) {
  return sj::term_value(ax, ay, az, bx, by, bz, cx, cy, cz, kDegenerateScore);
}

bool finite(Vec3 p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

/// The moved terms of one incident hex, in the order of the star's arrays: the centre's,
/// then the moved corners' (kCornerSplit[c].moved).
constexpr std::size_t kMovedTerms = 5;

/// For a node at corner c: the corners whose terms it moves (c and its three edge
/// neighbours) and the four it does not (the face diagonals' and the opposite one).
struct CornerSplit {
  std::array<std::uint8_t, 4> moved{}, fixed{};
};
constexpr std::array<CornerSplit, 8> make_corner_splits() {
  std::array<CornerSplit, 8> s{};
  for (int c = 0; c < 8; ++c) {
    bool is_moved[8] = {};
    is_moved[c] = true;
    for (int a = 0; a < 3; ++a) is_moved[hex::corner_along(c, a)] = true;
    s[static_cast<std::size_t>(c)].moved[0] = static_cast<std::uint8_t>(c);
    for (int a = 0; a < 3; ++a) s[static_cast<std::size_t>(c)].moved[static_cast<std::size_t>(a) + 1] = static_cast<std::uint8_t>(hex::corner_along(c, a));
    int f = 0;
    for (int k = 0; k < 8; ++k)
      if (!is_moved[k]) s[static_cast<std::size_t>(c)].fixed[static_cast<std::size_t>(f++)] = static_cast<std::uint8_t>(k);
  }
  return s;
}
constexpr auto kCornerSplit = make_corner_splits();

/// Term i's vectors into vec[0..8][i].
inline void put_vectors(double* const* vec, std::size_t i, const std::array<Vec3, 3>& v) {
  vec[0][i] = v[0].x, vec[1][i] = v[0].y, vec[2][i] = v[0].z, vec[3][i] = v[1].x, vec[4][i] = v[1].y, vec[5][i] = v[1].z;
  vec[6][i] = v[2].x, vec[7][i] = v[2].y, vec[8][i] = v[2].z;
}

void moved_vectors(const HexPoints& hp, int cv, double* const* vec, std::size_t at) {
  put_vectors(vec, at, sj::centre_axes(hp));
  const CornerSplit& split = kCornerSplit[static_cast<std::size_t>(cv)];
  for (std::size_t k = 0; k < 4; ++k) put_vectors(vec, at + 1 + k, sj::corner_vectors(hp, split.moved[k]));
}

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__) && !defined(HEXDUAL_NO_CLONES)
// Also an AVX2 build of the loop, chosen at load time where the processor has it: the same
// operations on four lanes instead of two (no FMA: the bits are the same).
__attribute__((target_clones("avx2", "default")))
#endif
void terms_of_vectors(double* const* vec, std::size_t count, double* out) {
  const double *ax = vec[0], *ay = vec[1], *az = vec[2], *bx = vec[3], *by = vec[4], *bz = vec[5], *cx = vec[6],
               *cy = vec[7], *cz = vec[8];
  for (std::size_t i = 0; i < count; ++i) out[i] = term_value(ax[i], ay[i], az[i], bx[i], by[i], bz[i], cx[i], cy[i], cz[i]);
}





/// The quality pass's objective at a node, compared lexicographically (smooth.hpp): the
/// minimum score of its incident hexes (higher is better), then how many of the terms it
/// moves are within kTie of that minimum (fewer is better), then their deficit: the sum
/// over the terms it moves of how far each lies below the minimum + kNearMin (lower is
/// better).
struct Objective {
  double min = HUGE_VAL;
  std::size_t at_min = 0;
  double deficit = 0;
};

/// a strictly better than b.
bool better(const Objective& a, const Objective& b) {
  if (a.min != b.min) return a.min > b.min;
  if (a.at_min != b.at_min) return a.at_min < b.at_min;
  return a.deficit < b.deficit;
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

/// A fixed set of threads that run the items of one job in chunks (the calling thread
/// takes part). Which thread runs an item is not fixed; the smoother's items do not depend
/// on each other within a job, so that does not change a result.
class Workers {
 public:
  explicit Workers(int threads) {
    for (int i = 1; i < threads; ++i) threads_.emplace_back([this, i] { loop(i); });
  }
  ~Workers() {
    {
      const std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
      ++generation_;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  Workers(const Workers&) = delete;
  Workers& operator=(const Workers&) = delete;

  [[nodiscard]] int size() const { return static_cast<int>(threads_.size()) + 1; }

  /// Calls body(begin, end, worker) over [0, count) in chunks of `chunk`, on every thread
  /// (worker in [0, size())), and returns when all are done. Small jobs run here.
  void run(std::size_t count, std::size_t chunk, const std::function<void(std::size_t, std::size_t, int)>& body) {
    if (threads_.empty() || count <= chunk) {
      if (count) body(0, count, 0);
      return;
    }
    {
      const std::lock_guard<std::mutex> lock(m_);
      body_ = &body;
      count_ = count;
      chunk_ = chunk;
      next_.store(0, std::memory_order_relaxed);
      pending_ = threads_.size();
      ++generation_;
    }
    wake_.notify_all();
    work(0);
    std::unique_lock<std::mutex> lock(m_);
    finished_.wait(lock, [this] { return pending_ == 0; });
    body_ = nullptr;
  }

 private:
  void loop(int id) {
    std::uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(m_);
        wake_.wait(lock, [&] { return generation_ != seen; });
        seen = generation_;
        if (stop_) return;
      }
      work(id);
      {
        const std::lock_guard<std::mutex> lock(m_);
        if (--pending_ == 0) finished_.notify_one();
      }
    }
  }
  void work(int id) {
    for (;;) {
      const std::size_t b = next_.fetch_add(chunk_, std::memory_order_relaxed);
      if (b >= count_) return;
      (*body_)(b, std::min(b + chunk_, count_), id);
    }
  }

  std::vector<std::thread> threads_;
  std::mutex m_;
  std::condition_variable wake_, finished_;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  const std::function<void(std::size_t, std::size_t, int)>* body_ = nullptr;
  std::size_t count_ = 0, chunk_ = 1, pending_ = 0;
  std::atomic<std::size_t> next_{0};
};

class Smoother {
 public:
  Smoother(HexMesh& mesh, const SmoothOptions& o)
      : mesh_(mesh), o_(o), pts_(mesh.points_mutable()), cells_(mesh.cells()) {}

  SmoothReport run() {
    SmoothReport rep;
    const std::size_t nv = mesh_.n_vertices(), nh = mesh_.n_hexes();
    classify(rep);
    std::size_t movable_nodes = 0;
    for (std::uint32_t v = 0; v < nv; ++v) movable_nodes += movable(v) ? 1 : 0;
    const int threads = std::clamp(o_.threads, 1, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    // Threads pay for themselves from a few thousand nodes on; the result is the same.
    if (threads > 1 && movable_nodes >= 4096) workers_.emplace(threads);
    scratch_.resize(static_cast<std::size_t>(workers_ ? workers_->size() : 1));

    q_.resize(nh);
    terms_.resize(8 * nh);
    parallel(nh, 1024, [&](std::size_t b, std::size_t e, int w) { score_hexes(b, e, scratch_[static_cast<std::size_t>(w)].vectors); });
    rep.before = table();
    rep.min_score_before = nh ? *std::min_element(q_.begin(), q_.end()) : 0.0;
    build_neighbours();
    build_colours();
    moved_.assign(nv, 0);
    moves_of_.assign(nv, 0);
    lap_failed_at_.assign(nv, 0);
    search_failed_at_.assign(nv, 0);
    hex_changed_at_.assign(nh, 0);
    // Progress: the rounds take the first 85% (each a half for its Laplacian pass and a half
    // for its quality passes), the closing phase the rest.
    const double round_part = (o_.laplacian ? 0.85 : 1.0) / std::max(1, o_.iterations);
    for (int it = 0; it < o_.iterations; ++it) {
      std::size_t moves = 0;
      const double at = it * round_part;
      if (o_.laplacian) moves += sweep(&Smoother::laplacian_move, at, 0.5 * round_part);
      for (int pass = 0; pass < o_.quality_passes; ++pass) {
        const double part = 0.5 * round_part / o_.quality_passes;
        const std::size_t m = sweep(&Smoother::quality_move, at + 0.5 * round_part + pass * part, part);
        moves += m;
        if (m == 0) break;
      }
      ++rep.iterations;
      if (o_.progress) o_.progress((it + 1) * round_part);
      if (moves == 0) break;
    }
    // The closing phase: guarded Laplacian passes with finer steps, until one moves nothing.
    // Their rule keeps every local minimum, so they raise the average only (the quality
    // passes lower it where they trade a hex's slack for its worst neighbour's).
    if (o_.laplacian && rep.iterations > 0) {
      laplacian_steps_ = kClosingLaplacianSteps;
      std::fill(lap_failed_at_.begin(), lap_failed_at_.end(), 0u);  // another rule: no skip from before
      const int passes = std::min(kClosingLaplacianPasses, rep.iterations);
      const double from = rep.iterations * round_part, part = (1.0 - from) / passes;
      for (int pass = 0; pass < passes; ++pass)
        if (sweep(&Smoother::laplacian_move, from + pass * part, part) == 0) break;
    }
    if (o_.progress) o_.progress(1.0);
    rep.moved = static_cast<std::size_t>(std::count(moved_.begin(), moved_.end(), 1));
    rep.after = table();
    rep.min_score_after = nh ? *std::min_element(q_.begin(), q_.end()) : 0.0;
    return rep;
  }

 private:
  void parallel(std::size_t count, std::size_t chunk, const std::function<void(std::size_t, std::size_t, int)>& body) {
    if (workers_) {
      workers_->run(count, chunk, body);
    } else if (count) {
      body(0, count, 0);
    }
  }

  /// Scores hex h from its points: q_[h] and its corner terms in terms_.
  /// Scores hexes [b, e) from their points: q_[h] and the corner terms in terms_. The 9
  /// terms' vectors of a block of hexes go into `buffer`, then one loop computes them all.
  void score_hexes(std::size_t b, std::size_t e, std::vector<double>& buffer) {
    constexpr std::size_t kBlock = 256;
    buffer.resize(9 * 9 * kBlock + 9 * kBlock);
    double* vec[9];
    for (std::size_t i = 0; i < 9; ++i) vec[i] = buffer.data() + i * 9 * kBlock;
    double* out = buffer.data() + 81 * kBlock;
    for (std::size_t b0 = b; b0 < e; b0 += kBlock) {
      const std::size_t e0 = std::min(e, b0 + kBlock);
      for (std::size_t h = b0; h < e0; ++h) {
        const HexPoints p = mesh_.hex_points(HexId(static_cast<std::uint32_t>(h)));
        const std::size_t at = 9 * (h - b0);
        put_vectors(vec, at, sj::centre_axes(p));
        for (int c = 0; c < 8; ++c) put_vectors(vec, at + 1 + static_cast<std::size_t>(c), sj::corner_vectors(p, c));
      }
      terms_of_vectors(vec, 9 * (e0 - b0), out);
      for (std::size_t h = b0; h < e0; ++h) {
        const double* t = out + 9 * (h - b0);
        double s = t[0];
        for (std::size_t c = 0; c < 8; ++c) {
          terms_[8 * h + c] = t[1 + c];
          s = std::min(s, t[1 + c]);
        }
        q_[h] = s;
      }
    }
  }

  /// The quality table of the current positions: the cached scores are the scaled
  /// Jacobians, but for the degenerate ones (-3), whose value is recomputed (1e30).
  QualityTable table() const {
    std::vector<double> sj(q_.begin(), q_.end());
    for (const HexId h : mesh_.hexes())
      if (sj[h.idx()] == kDegenerateScore) sj[h.idx()] = scaled_jacobian(mesh_.hex_points(h));
    return quality_table(sj);
  }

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
    // The vertices of boundary faces, marked in one pass over the half-faces (most nodes
    // are interior: they need no look at their faces).
    std::vector<char> on_boundary(nv, 0);
    for (std::uint32_t hf = 0; hf < mesh_.n_half_faces(); ++hf)
      if (mesh_.is_boundary(HalfFaceId(hf)))
        for (const VertexId w : mesh_.face_vertices(HalfFaceId(hf))) on_boundary[w.idx()] = 1;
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
      if (!on_boundary[v]) continue;  // interior: free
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
      const auto q = input_quad(patch_[i]);
      // A patch lies in the box of its corners: one whose box is no nearer than the best
      // point found cannot have a nearer point (skipping it changes nothing).
      double box = 0;
      for (int a = 0; a < 3; ++a) {
        const double lo = std::min(std::min(q[0][a], q[1][a]), std::min(q[2][a], q[3][a]));
        const double hi = std::max(std::max(q[0][a], q[1][a]), std::max(q[2][a], q[3][a]));
        const double out = std::max(std::max(lo - p[a], p[a] - hi), 0.0);
        box += out * out;
      }
      if (box >= best_d) continue;
      const Vec3 c = closest_on_bilinear(q, p);
      const double d = dot(c - p, c - p);
      if (d < best_d) {
        best_d = d;
        best = c;
      }
    }
    return best;
  }

  /// Whether a point p of a plane node's plane lies in the union of its input boundary
  /// faces (to tol = 1e-9 of their size). A convex face decides by its edges: p inside all
  /// four, or outside by at most 1e-3 tol (rounding: then p is within about that of the
  /// face), is in; p more than tol outside one edge of every face is out (no nearer than tol
  /// to any). Otherwise, and for a face that is not convex, the closest point of the
  /// bilinear patches decides (within tol). Targets on the faces' edges (a grid's lines) are
  /// the common case, so the edge test carries the rounding slack.
  [[nodiscard]] bool in_plane_patch(const Slide& s, Vec3 p) const {
    const double tol = 1e-9 * s.size;
    bool undecided = false;
    for (std::uint32_t i = s.patch_begin; i < s.patch_end; ++i) {
      const auto q = input_quad(patch_[i]);
      double inside = HUGE_VAL;  // the least signed distance to an edge line (inside > 0)
      bool convex = true;
      for (std::size_t e = 0; e < 4; ++e) {
        const Vec3 a = q[e], b = q[(e + 1) % 4], c = q[(e + 2) % 4];
        const Vec3 edge = b - a;
        const double len = norm(edge);
        convex = convex && len > 0 && dot(s.n, cross(edge, c - b)) > 0;
        if (len > 0) inside = std::min(inside, dot(s.n, cross(edge, p - a)) / len);
      }
      if (!convex) {
        undecided = true;
        continue;
      }
      if (inside >= -1e-3 * tol) return true;
      if (inside >= -tol) undecided = true;
    }
    if (!undecided) return false;
    return norm(project_on_patch(s, p) - p) <= tol;
  }

  /// Puts a proposed position of v on v's boundary; false if it cannot go there.
  bool constrain(std::uint32_t v, Vec3& p) const {
    switch (kind_[v]) {
      case Kind::Free: return true;
      case Kind::Plane: {
        const Slide& s = slides_[slide_of_[v]];
        p = p - dot(p - s.origin, s.n) * s.n;
        return in_plane_patch(s, p);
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

  // ---------------------------------------------------------------- neighbours, colours

  /// The neighbours Laplacian averages (ascending, each once), per movable node: for an
  /// interior node, its edge neighbours; for a plane or surface node, its neighbours along
  /// boundary edges; for a line node, its two line neighbours.
  void build_neighbours() {
    const std::size_t nv = pts_.size();
    nb_begin_.assign(nv + 1, 0);
    nb_.clear();
    nb_.reserve(7 * nv);
    std::vector<std::uint32_t> out, seen(nv, kInvalidIndex);  // seen[w] == v: w listed for v
    // Each once (seen), then ascending: an insertion sort of a handful.
    const auto add_sorted = [&] {
      for (std::size_t i = 1; i < out.size(); ++i)
        for (std::size_t k = i; k > 0 && out[k - 1] > out[k]; --k) std::swap(out[k - 1], out[k]);
      nb_.insert(nb_.end(), out.begin(), out.end());
    };
    const auto push = [&](std::uint32_t v, std::uint32_t w) {
      if (seen[w] == v) return;
      seen[w] = v;
      out.push_back(w);
    };
    for (std::uint32_t v = 0; v < nv; ++v) {
      nb_begin_[v] = static_cast<std::uint32_t>(nb_.size());
      if (!movable(v)) continue;
      out.clear();
      const Kind k = kind_[v];
      if (k == Kind::Line) {
        const Slide& s = slides_[slide_of_[v]];
        nb_.insert(nb_.end(), std::begin(s.line_nb), std::end(s.line_nb));
        continue;
      }
      if (k == Kind::Free) {
        for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v))) {
          const HexCell& c = cells_[h];
          const int cv = corner_of(c, v);
          for (int a = 0; a < 3; ++a) push(v, c[hex::corner_along(cv, a)]);
        }
      } else {
        const Slide& s = slides_[slide_of_[v]];
        for (std::uint32_t i = s.patch_begin; i < s.patch_end; ++i) {
          const auto fv = mesh_.face_vertices(patch_[i]);
          int at = 0;
          while (at < 4 && fv[at].idx() != v) ++at;
          push(v, fv[(at + 1) % 4].idx());
          push(v, fv[(at + 3) % 4].idx());
        }
      }
      add_sorted();
    }
    nb_begin_[nv] = static_cast<std::uint32_t>(nb_.size());
  }

  /// Greedy colouring of the movable nodes in id order: each takes the lowest colour no
  /// movable node of its hexes has yet. colour_nodes_ lists them by colour, ascending.
  void build_colours() {
    const std::size_t nv = pts_.size();
    constexpr std::uint32_t kNone = kInvalidIndex;
    std::vector<std::uint32_t> colour(nv, kNone), used;  // used[c] == v + 1: taken at v
    std::uint32_t colours = 0;
    for (std::uint32_t v = 0; v < nv; ++v) {
      if (!movable(v)) continue;
      for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v)))
        for (std::uint32_t w : cells_[h])
          if (colour[w] != kNone) used[colour[w]] = v + 1;
      std::uint32_t c = 0;
      while (c < colours && used[c] == v + 1) ++c;
      if (c == colours) {
        ++colours;
        used.push_back(0);
      }
      colour[v] = c;
    }
    colour_begin_.assign(colours + 1, 0);
    for (std::uint32_t v = 0; v < nv; ++v)
      if (colour[v] != kNone) ++colour_begin_[colour[v] + 1];
    for (std::uint32_t c = 0; c < colours; ++c) colour_begin_[c + 1] += colour_begin_[c];
    colour_nodes_.resize(colour_begin_[colours]);
    std::vector<std::uint32_t> at(colour_begin_.begin(), colour_begin_.end() - 1);
    for (std::uint32_t v = 0; v < nv; ++v)
      if (colour[v] != kNone) colour_nodes_[at[colour[v]]++] = v;
  }

  // ---------------------------------------------------------------- the star of a node

  /// A node's incident hexes for one visit, with the cached values a trial needs, and the
  /// trial's values. One per thread. The terms v moves are laid out per hex j as
  /// kMovedTerms values at 5j: the centre's, then corner cv's (v's corner), then those of
  /// cv's edge neighbours along axes 0, 1, 2.
  struct Star {
    std::uint32_t v = 0;
    std::size_t n = 0;
    std::vector<std::uint32_t> hex;
    std::vector<std::uint8_t> corner;  // v's corner in each
    std::vector<HexPoints> hexpts;     // each hex's points; v's slot is set per trial
    std::vector<double> fixed_min;     // min of the 4 cached terms v does not move
    std::vector<char> valid;           // valid at v's current position (may not become invalid)
    std::vector<double> score, terms;  // current: scores, and the moved terms (kMovedTerms per hex)
    std::vector<double> trial_score, trial_terms;  // of the last trial
    std::vector<std::uint16_t> order;  // the order the search computes the moved terms in
    std::vector<double> vectors;       // the moved terms' vectors (moved_vectors), batched trials
    std::vector<Vec3> dirs;
    double min = HUGE_VAL, sum = 0;    // current minimum and sum of the scores
  };

  /// Fills the star of v from the mesh and the caches; with_terms: also the current moved
  /// terms (the search's objective needs them; the Laplacian's rule only the scores).
  void load(Star& s, std::uint32_t v, bool with_terms) const {
    const auto hs = mesh_.vertex_hexes(VertexId(v));
    const std::size_t n = hs.size();
    s.v = v;
    s.n = n;
    s.hex.assign(hs.begin(), hs.end());
    s.corner.resize(n);
    s.hexpts.resize(n);
    s.fixed_min.resize(n);
    s.valid.resize(n);
    s.score.resize(n);
    s.trial_score.resize(n);
    s.terms.resize(kMovedTerms * n);
    s.trial_terms.resize(kMovedTerms * n);
    s.min = HUGE_VAL;
    s.sum = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const std::uint32_t h = s.hex[j];
      const HexCell& c = cells_[h];
      const int cv = corner_of(c, v);
      s.corner[j] = static_cast<std::uint8_t>(cv);
      for (int i = 0; i < 8; ++i) s.hexpts[j][static_cast<std::size_t>(i)] = pts_[c[i]];
      const double* t = &terms_[8 * std::size_t(h)];
      const CornerSplit& split = kCornerSplit[static_cast<std::size_t>(cv)];
      s.fixed_min[j] = std::min(std::min(t[split.fixed[0]], t[split.fixed[1]]), std::min(t[split.fixed[2]], t[split.fixed[3]]));
      s.score[j] = q_[h];
      s.valid[j] = is_valid_hex(q_[h]) ? 1 : 0;
      s.min = std::min(s.min, q_[h]);
      s.sum += q_[h];
      if (with_terms) {
        double* m = &s.terms[kMovedTerms * j];
        const auto x = sj::centre_axes(s.hexpts[j]);
        m[0] = term_value(x[0].x, x[0].y, x[0].z, x[1].x, x[1].y, x[1].z, x[2].x, x[2].y, x[2].z);
        for (std::size_t a = 0; a < 4; ++a) m[a + 1] = t[split.moved[a]];
      }
    }
  }

  /// One moved term (index in the per-hex layout) with v at p.
  static double term_at(Star& s, std::size_t idx, Vec3 p) {
    const std::size_t j = idx / kMovedTerms, k = idx % kMovedTerms;
    HexPoints& hp = s.hexpts[j];
    hp[s.corner[j]] = p;
    const auto v = k == 0 ? sj::centre_axes(hp) : sj::corner_vectors(hp, kCornerSplit[s.corner[j]].moved[k - 1]);
    return term_value(v[0].x, v[0].y, v[0].z, v[1].x, v[1].y, v[1].z, v[2].x, v[2].y, v[2].z);
  }

  /// Whether a trial's term may stand: not below `floor`, and above the flat tolerance in a
  /// hex that is valid now.
  static bool acceptable(const Star& s, std::size_t j, double t, double floor) {
    return !(t < floor || (s.valid[j] && !(t > kFlatTolerance)));
  }

  static void finish_trial(Star& s) {
    for (std::size_t j = 0; j < s.n; ++j) {
      const double* m = &s.trial_terms[kMovedTerms * j];
      s.trial_score[j] = std::min(std::min(std::min(s.fixed_min[j], m[0]), std::min(m[1], m[2])), std::min(m[3], m[4]));
    }
  }

  /// All moved terms of the star with v at p: their vectors, then one loop over them
  /// (vectorised), into s.trial_terms, and the scores into s.trial_score. Returns false if a
  /// term is below `floor`, or at or below the flat tolerance in a hex that is valid now.
  static bool try_position(Star& s, Vec3 p, double floor) {
    const std::size_t n = s.n, total = kMovedTerms * n;
    s.vectors.resize(9 * total);
    double* vec[9];
    for (std::size_t i = 0; i < 9; ++i) vec[i] = s.vectors.data() + i * total;
    for (std::size_t j = 0; j < n; ++j) {
      s.hexpts[j][s.corner[j]] = p;
      moved_vectors(s.hexpts[j], s.corner[j], vec, kMovedTerms * j);
    }
    terms_of_vectors(vec, total, s.trial_terms.data());
    bool ok = true;
    for (std::size_t j = 0; j < n; ++j) {
      const double* m = &s.trial_terms[kMovedTerms * j];
      const double low = std::min(std::min(std::min(m[0], m[1]), std::min(m[2], m[3])), m[4]);
      ok = ok && acceptable(s, j, low, floor);
    }
    if (!ok) return false;
    finish_trial(s);
    return true;
  }

  /// The same, one term at a time in s.order, stopping at the first that fails (then the
  /// trial's values are incomplete): the compass search's trials mostly fail at once.
  static bool try_position_ordered(Star& s, Vec3 p, double floor) {
    const std::size_t total = kMovedTerms * s.n;
    for (std::size_t i = 0; i < total; ++i) {
      const std::size_t idx = s.order[i];
      const double t = term_at(s, idx, p);
      s.trial_terms[idx] = t;
      if (!acceptable(s, idx / kMovedTerms, t, floor)) return false;
    }
    finish_trial(s);
    return true;
  }

  /// The objective (smooth.hpp) from scores and moved terms: the minimum score, how many
  /// moved terms lie within kTie of it (a degenerate hex counts once, at its score), and
  /// the moved terms' deficit below the minimum + kNearMin (a degenerate hex: none).
  [[nodiscard]] Objective objective(const Star& s, const std::vector<double>& score, const std::vector<double>& terms) const {
    Objective o;
    for (std::size_t j = 0; j < s.n; ++j) o.min = std::min(o.min, score[j]);
    const double band = o.min + kTie;
    for (std::size_t j = 0; j < s.n; ++j) {
      if (score[j] == kDegenerateScore) {
        o.at_min += kDegenerateScore <= band ? 1 : 0;
        continue;
      }
      for (std::size_t k = 0; k < kMovedTerms; ++k) {
        const double t = terms[kMovedTerms * j + k];
        o.at_min += t <= band ? 1 : 0;
        o.deficit += std::max(0.0, o.min + kNearMin - t);
      }
    }
    return o;
  }

  /// Moves v to p, with the values computed there (scores and moved terms per hex).
  void commit(const Star& s, Vec3 p, const std::vector<double>& score, const std::vector<double>& terms, std::uint32_t now) {
    pts_[s.v] = p;
    moved_[s.v] = 1;
    ++moves_of_[s.v];
    for (std::size_t j = 0; j < s.n; ++j) {
      const std::uint32_t h = s.hex[j];
      q_[h] = score[j];
      double* t = &terms_[8 * std::size_t(h)];
      const CornerSplit& split = kCornerSplit[s.corner[j]];
      for (std::size_t a = 0; a < 4; ++a) t[split.moved[a]] = terms[kMovedTerms * j + a + 1];
      hex_changed_at_[h] = now;
    }
  }

  /// Whether no hex of v changed since `stamp` (a step at which v's visit found nothing).
  [[nodiscard]] bool unchanged_since(std::uint32_t v, std::uint32_t stamp) const {
    if (stamp == 0) return false;
    for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v)))
      if (hex_changed_at_[h] >= stamp) return false;
    return true;
  }

  // ---------------------------------------------------------------- passes

  /// One pass: each colour in turn, its nodes in parallel, `move` on each; returns the
  /// number of moves. Progress runs from `from` over `part` of the whole.
  std::size_t sweep(bool (Smoother::*move)(Star&, std::uint32_t, std::uint32_t), double from, double part) {
    std::vector<std::size_t> moves(scratch_.size(), 0);
    const std::size_t colours = colour_begin_.empty() ? 0 : colour_begin_.size() - 1;
    for (std::size_t c = 0; c < colours; ++c) {
      const std::uint32_t now = ++now_;
      const std::uint32_t* nodes = colour_nodes_.data() + colour_begin_[c];
      parallel(colour_begin_[c + 1] - colour_begin_[c], 64, [&](std::size_t b, std::size_t e, int w) {
        Star& s = scratch_[static_cast<std::size_t>(w)];
        std::size_t m = 0;
        for (std::size_t i = b; i < e; ++i) m += (this->*move)(s, nodes[i], now) ? 1 : 0;
        moves[static_cast<std::size_t>(w)] += m;
      });
      if (o_.progress) o_.progress(from + part * static_cast<double>(c + 1) / static_cast<double>(colours));
    }
    std::size_t total = 0;
    for (std::size_t m : moves) total += m;
    return total;
  }

  /// The Laplacian move of v (smooth.hpp): to the mean of its neighbours, or a half or a
  /// quarter of the way, the first that lowers neither the minimum nor the sum of its
  /// hexes' scores and leaves every valid hex valid.
  bool laplacian_move(Star& s, std::uint32_t v, std::uint32_t now) {
    const std::uint32_t nb0 = nb_begin_[v], nb1 = nb_begin_[v + 1];
    if (nb0 == nb1 || unchanged_since(v, lap_failed_at_[v])) return false;
    Vec3 target{};
    for (std::uint32_t i = nb0; i < nb1; ++i) target += pts_[nb_[i]];
    target = (1.0 / static_cast<double>(nb1 - nb0)) * target;
    const Vec3 p0 = pts_[v];
    bool loaded = false;
    double t = 1;
    for (int k = 0; k < laplacian_steps_; ++k, t *= 0.5) {
      Vec3 p = p0 + t * (target - p0);
      if (!constrain(v, p) || p == p0 || !finite(p)) continue;
      if (!loaded) {
        load(s, v, false);
        loaded = true;
      }
      if (!try_position(s, p, s.min)) continue;
      double sum = 0;
      for (std::size_t j = 0; j < s.n; ++j) sum += s.trial_score[j];
      if (sum >= s.sum) {
        commit(s, p, s.trial_score, s.trial_terms, now);
        return true;
      }
    }
    lap_failed_at_[v] = now;
    return false;
  }

  /// The compass directions of v, each as long as the mean edge at v: the coordinate
  /// axes and the cube diagonals (14) for an interior node, the two tangents and their
  /// diagonals (8) for a plane or surface node, the line's two directions for a line node.
  void directions(const Star& s, std::vector<Vec3>& out) const {
    out.clear();
    const Vec3 p0 = pts_[s.v];
    double len = 0;
    for (std::size_t j = 0; j < s.n; ++j)
      for (int a = 0; a < 3; ++a) len += norm(s.hexpts[j][static_cast<std::size_t>(hex::corner_along(s.corner[j], a))] - p0);
    len /= static_cast<double>(3 * s.n);
    if (!(len > 0)) return;
    const Kind k = kind_[s.v];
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
    const Slide& sl = slides_[slide_of_[s.v]];
    out.push_back(len * sl.t1);
    out.push_back(-len * sl.t1);
    if (k == Kind::Line) return;
    out.push_back(len * sl.t2);
    out.push_back(-len * sl.t2);
    const double r = len / std::sqrt(2.0);
    for (int m = 0; m < 4; ++m) out.push_back(((m & 1) ? r : -r) * sl.t1 + ((m & 2) ? r : -r) * sl.t2);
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

  /// The moved terms lowest first: the order in which a trial is most likely to fail early.
  static void sort_order(Star& s, bool fresh) {
    const std::size_t total = kMovedTerms * s.n;
    if (fresh) {
      s.order.resize(total);
      for (std::size_t i = 0; i < total; ++i) s.order[i] = static_cast<std::uint16_t>(i);
    }
    // Insertion sort: after a kept trial the order is nearly right already.
    const auto before = [&](std::uint16_t a, std::uint16_t b) {
      return s.terms[a] < s.terms[b] || (s.terms[a] == s.terms[b] && a < b);
    };
    for (std::size_t i = 1; i < total; ++i) {
      const std::uint16_t x = s.order[i];
      std::size_t k = i;
      for (; k > 0 && before(x, s.order[k - 1]); --k) s.order[k] = s.order[k - 1];
      s.order[k] = x;
    }
  }

  /// No position of v beats objective f: every trial's minimum is at most the lowest
  /// term v does not move, so if that is f.min and none of v's own terms is at it or
  /// within kNearMin above it (the objective's second and third parts are already 0),
  /// nothing can be better.
  [[nodiscard]] static bool cannot_improve(const Star& s, const Objective& f) {
    if (f.at_min != 0 || f.deficit != 0) return false;
    double bound = HUGE_VAL;
    for (std::size_t j = 0; j < s.n; ++j) bound = std::min(bound, s.fixed_min[j]);
    return bound <= f.min;
  }

  /// The quality move of v (smooth.hpp): if one of its hexes is below optimise_below, a
  /// compass search from its position for a better objective: polls the directions (from
  /// the last successful one) at a fraction of their length, 1/4 at first, doubled (up to
  /// 1/2) after a success and halved after a failed poll, down to 1e-4; commits the best
  /// position found within search_evaluations trials. A trial is kept only if it beats the
  /// objective and leaves every valid hex valid.
  bool quality_move(Star& s, std::uint32_t v, std::uint32_t now) {
    bool below = false;
    for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v))) below = below || q_[h] < o_.optimise_below;
    if (!below || unchanged_since(v, search_failed_at_[v])) return false;
    load(s, v, true);
    Objective f = objective(s, s.score, s.terms);
    if (cannot_improve(s, f)) {
      search_failed_at_[v] = now;
      return false;
    }
    directions(s, s.dirs);
    if (s.dirs.empty()) {
      search_failed_at_[v] = now;
      return false;
    }
    sort_order(s, true);
    const Vec3 start = pts_[v];
    Vec3 p = start;
    double step = 0.25;
    int evals = 0;
    std::size_t first = 0;
    Random rng(v, moves_of_[v]);
    std::vector<Vec3>& dirs = s.dirs;
    while (evals < o_.search_evaluations && step > 1e-4) {
      bool improved = false;
      for (std::size_t i = 0; i < dirs.size() && evals < o_.search_evaluations; ++i) {
        const std::size_t d = (first + i) % dirs.size();
        Vec3 c = p + step * dirs[d];
        if (!constrain(v, c) || c == p) continue;
        ++evals;
        if (!finite(c) || !try_position_ordered(s, c, f.min)) continue;
        const Objective fc = objective(s, s.trial_score, s.trial_terms);
        if (better(fc, f)) {
          p = c;
          f = fc;
          std::swap(s.score, s.trial_score);
          std::swap(s.terms, s.trial_terms);
          for (std::size_t j = 0; j < s.n; ++j) s.valid[j] = is_valid_hex(s.score[j]) ? 1 : 0;
          sort_order(s, false);
          first = d;
          improved = true;
          break;
        }
      }
      if (improved && cannot_improve(s, f)) break;
      step = improved ? std::min(2 * step, 0.5) : 0.5 * step;
      if (!improved) rotate(v, dirs, rng);
    }
    if (p == start) {
      search_failed_at_[v] = now;
      return false;
    }
    commit(s, p, s.score, s.terms, now);
    return true;
  }

  HexMesh& mesh_;
  const SmoothOptions& o_;
  std::span<Vec3> pts_;
  std::span<const HexCell> cells_;
  std::vector<Vec3> input_;
  std::vector<Kind> kind_;
  std::vector<std::uint32_t> slide_of_;
  std::vector<Slide> slides_;
  std::vector<HalfFaceId> patch_;
  // Per hex: the score (scaled Jacobian, degenerate -3), its 8 corner terms, and the step
  // at which it last changed.
  std::vector<double> q_, terms_;
  std::vector<std::uint32_t> hex_changed_at_;
  // Per vertex: the Laplacian's neighbours (CSR), whether it moved, how often (its search's
  // seed), and the steps at which its last Laplacian trial and search found nothing.
  std::vector<std::uint32_t> nb_begin_, nb_;
  std::vector<char> moved_;
  std::vector<std::uint32_t> moves_of_, lap_failed_at_, search_failed_at_;
  // The movable nodes by colour (CSR): no two of one colour share a hex.
  std::vector<std::uint32_t> colour_begin_, colour_nodes_;
  std::uint32_t now_ = 0;  // the step (one colour of one pass) being run; 0 = none yet
  int laplacian_steps_ = 3;  // the Laplacian's step lengths: 1, 1/2, ... of the way
  std::optional<Workers> workers_;
  std::vector<Star> scratch_;  // per worker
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
  if (options.threads < 1) throw Error("smooth: threads must be >= 1, got " + std::to_string(options.threads));
  const auto pts = mesh.points();
  for (std::size_t v = 0; v < pts.size(); ++v)
    if (!std::isfinite(pts[v].x) || !std::isfinite(pts[v].y) || !std::isfinite(pts[v].z))
      throw Error("smooth: vertex " + std::to_string(v) + " has a non-finite coordinate");
  Smoother s(mesh, options);
  return s.run();
}

std::vector<char> unrefined_vertices(const HexMesh& mesh) {
  const Attribute* a = mesh.hex_attributes().find(keys::level);
  if (a == nullptr)
    throw Error("the mesh has no hex attribute 'level' (written by refinement: 0 = an untouched input cell)");
  if (a->components != 1) throw Error("hex attribute 'level' has " + std::to_string(a->components) + " components, expected 1");
  std::vector<char> frozen(mesh.n_vertices(), 0);
  for (const HexId h : mesh.hexes()) {
    const bool zero = a->is_int() ? std::get<0>(a->values)[h.idx()] == 0 : std::get<1>(a->values)[h.idx()] == 0.0;
    if (zero)
      for (std::uint32_t v : mesh.cell(h)) frozen[v] = 1;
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
