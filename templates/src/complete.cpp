// Completing missing node positions from topology and block geometry (complete.hpp).
#include "hexdual/templates/complete.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <unordered_map>

#include "hexdual/core/error.hpp"
#include "hexdual/core/geometry.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "hexdual/templates/block.hpp"

namespace hexdual::templates {

namespace {

using Quad = std::array<std::uint32_t, 4>;

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t{a} << 32) | b;
}

constexpr double kInfinite = 1e12;

// The boundary surface with what the labelling needs.
struct Surface {
  std::vector<Quad> quads;
  struct Edge {
    std::uint32_t q0 = 0, q1 = 0;  // the two boundary quads at the edge
    std::uint32_t valence = 0;     // hexes at the edge
  };
  std::vector<Edge> edges;
  std::vector<std::vector<std::uint32_t>> quad_edges;   // per quad: its 4 edges
  std::vector<std::vector<std::uint32_t>> vertex_quads;  // per vertex
  std::vector<std::uint32_t> vertex_hexes;               // hexes at each vertex
  std::vector<std::uint32_t> boundary_vertices;
};

Surface build_surface(const HexMesh& mesh) {
  Surface s;
  const std::size_t nv = mesh.n_vertices();
  std::unordered_map<std::uint64_t, std::uint32_t> valence;
  s.vertex_hexes.assign(nv, 0);
  for (const HexId h : mesh.hexes()) {
    const HexCell& c = mesh.cell(h);
    for (int e = 0; e < hex::kEdges; ++e)
      ++valence[edge_key(c[static_cast<std::size_t>(hex::kEdgeCorners[e][0])], c[static_cast<std::size_t>(hex::kEdgeCorners[e][1])])];
    for (int k = 0; k < 8; ++k) ++s.vertex_hexes[c[static_cast<std::size_t>(k)]];
    for (int f = 0; f < hex::kFaces; ++f) {
      const HalfFaceId hf = half_face(h, f);
      if (!mesh.is_boundary(hf)) continue;
      const auto fv = mesh.face_vertices(hf);
      s.quads.push_back({fv[0].idx(), fv[1].idx(), fv[2].idx(), fv[3].idx()});
    }
  }
  std::unordered_map<std::uint64_t, std::uint32_t> edge_index;
  s.quad_edges.resize(s.quads.size());
  s.vertex_quads.resize(nv);
  for (std::uint32_t q = 0; q < s.quads.size(); ++q) {
    for (int i = 0; i < 4; ++i) {
      const std::uint32_t a = s.quads[q][static_cast<std::size_t>(i)], b = s.quads[q][static_cast<std::size_t>((i + 1) % 4)];
      const std::uint64_t k = edge_key(a, b);
      auto [it, fresh] = edge_index.emplace(k, static_cast<std::uint32_t>(s.edges.size()));
      if (fresh) {
        s.edges.push_back({q, std::numeric_limits<std::uint32_t>::max(), valence[k]});
      } else {
        Surface::Edge& e = s.edges[it->second];
        if (e.q1 != std::numeric_limits<std::uint32_t>::max())
          throw Error("complete_positions: boundary edge " + std::to_string(a) + "-" + std::to_string(b) +
                      " is in more than two boundary faces (the boundary is not a 2-manifold)");
        e.q1 = q;
      }
      s.quad_edges[q].push_back(it->second);
      s.vertex_quads[a].push_back(q);
    }
  }
  for (const Surface::Edge& e : s.edges)
    if (e.q1 == std::numeric_limits<std::uint32_t>::max())
      throw Error("complete_positions: a boundary edge of boundary face " + std::to_string(e.q0) +
                  " is in one boundary face only (the boundary is not closed)");
  for (std::uint32_t v = 0; v < nv; ++v)
    if (!s.vertex_quads[v].empty()) s.boundary_vertices.push_back(v);
  return s;
}

// The labelling score of complete.hpp step 2c (lower is better).
class Scorer {
 public:
  Scorer(const Surface& s, const std::vector<BlockPlane>& planes) : s_(s), planes_(planes) {}

  double operator()(const std::vector<int>& label) const {
    double score = 0;
    for (const Surface::Edge& e : s_.edges) {
      const int a = label[e.q0], b = label[e.q1];
      if (a == b) {
        if (e.valence == 1) score += 4;
      } else if (planes_[static_cast<std::size_t>(a)].axis == planes_[static_cast<std::size_t>(b)].axis) {
        return kInfinite;  // two parallel planes meet at an edge
      } else if (e.valence == 2) {
        score += 1;
      }
    }
    std::vector<std::array<int, 3>>& on = planes_of_;
    on.assign(s_.vertex_hexes.size(), {-1, -1, -1});
    std::set<std::array<int, 3>> corners;
    for (std::uint32_t v : s_.boundary_vertices) {
      std::array<int, 3>& value_of = on[v];
      int axes = 0;
      for (std::uint32_t q : s_.vertex_quads[v]) {
        const int l = label[q];
        const auto a = static_cast<std::size_t>(planes_[static_cast<std::size_t>(l)].axis);
        if (value_of[a] < 0) {
          value_of[a] = l;
          ++axes;
        } else if (value_of[a] != l) {
          return kInfinite;  // parallel planes at a vertex
        }
      }
      if (axes == 3 && !corners.insert(value_of).second) return kInfinite;  // two nodes at one corner
      const std::uint32_t nh = s_.vertex_hexes[v];
      const int expected = nh == 1 ? 3 : (nh == 2 ? 2 : 1);
      score += 2.0 * std::abs(axes - expected);
    }
    // A quad whose four nodes share two planes (all on one box edge) is degenerate.
    for (const Quad& q : s_.quads) {
      int shared = 0;
      for (std::size_t k = 0; k < 3; ++k) {
        const int l = on[q[0]][k];
        if (l >= 0 && on[q[1]][k] == l && on[q[2]][k] == l && on[q[3]][k] == l) ++shared;
      }
      if (shared >= 2) return kInfinite;
    }
    // One connected region per plane.
    std::vector<int> seen(label.size(), 0);
    std::vector<int> regions(planes_.size(), 0);
    std::vector<std::uint32_t> stack;
    for (std::uint32_t q = 0; q < label.size(); ++q) {
      if (seen[q]) continue;
      ++regions[static_cast<std::size_t>(label[q])];
      seen[q] = 1;
      stack.assign(1, q);
      while (!stack.empty()) {
        const std::uint32_t x = stack.back();
        stack.pop_back();
        for (std::uint32_t ei : s_.quad_edges[x]) {
          const Surface::Edge& e = s_.edges[ei];
          const std::uint32_t y = e.q0 == x ? e.q1 : e.q0;
          if (!seen[y] && label[y] == label[x]) {
            seen[y] = 1;
            stack.push_back(y);
          }
        }
      }
    }
    for (int r : regions)
      if (r > 1) score += 100.0 * (r - 1);
    return score;
  }

 private:
  const Surface& s_;
  const std::vector<BlockPlane>& planes_;
  mutable std::vector<std::array<int, 3>> planes_of_;  // per vertex: its plane per axis (-1: none)
};

// Enumerates every combination of the units' candidates (odometer order: deterministic)
// and keeps the best labelling; ties keep the first.
double search(std::vector<int>& label, const std::vector<std::vector<std::uint32_t>>& units,
              const std::vector<std::vector<int>>& candidates, const Scorer& score, std::size_t max_labellings) {
  double combos = 1;
  for (const auto& c : candidates) combos *= static_cast<double>(c.size());
  if (combos > static_cast<double>(max_labellings))
    throw Error("complete_positions: the boundary planes are too ambiguous: " + std::to_string(units.size()) +
                " undecided groups of boundary faces, " + std::to_string(combos) + " labellings (limit " +
                std::to_string(max_labellings) + ")");
  std::vector<std::size_t> pick(units.size(), 0);
  std::vector<int> best = label;
  double best_score = std::numeric_limits<double>::infinity();
  for (;;) {
    for (std::size_t u = 0; u < units.size(); ++u)
      for (std::uint32_t q : units[u]) label[q] = candidates[u][pick[u]];
    const double s = score(label);
    if (s < best_score) {
      best_score = s;
      best = label;
    }
    std::size_t u = 0;
    for (; u < units.size(); ++u) {
      if (++pick[u] < candidates[u].size()) break;
      pick[u] = 0;
    }
    if (u == units.size()) break;
  }
  label = best;
  return best_score;
}

// Step 4a (complete.hpp): moves `nodes` (in their free coordinates: `fixed` holds the
// coordinates their block planes fix, NaN where free) by a compass search to raise the
// minimum scaled Jacobian over their hexes that are not forced flat, never letting a
// forced flat hex go below 0. core smooth() cannot do this: it keeps a move only if the
// minimum of the node's hexes rises (or stays, with fewer of the node's terms at it),
// and a forced flat neighbour pins that minimum at 0 (its flat corner and the corner's
// three neighbours only slide in their block plane).
// Deterministic: fixed directions, nodes in the given order.
void lift_against_flat(HexMesh& mesh, const std::vector<std::uint32_t>& nodes,
                       const std::vector<std::array<double, 3>>& fixed, const std::vector<std::vector<std::uint32_t>>& nb) {
  std::span<Vec3> P = mesh.points_mutable();
  const std::vector<HexId> forced = forced_flat_hexes(mesh);
  std::vector<char> is_forced(mesh.n_hexes(), 0);
  for (HexId h : forced) is_forced[h.idx()] = 1;
  auto objective = [&](std::uint32_t v, bool& ok) {
    double m = 2;
    ok = true;
    for (std::uint32_t h : mesh.vertex_hexes(VertexId(v))) {
      const double q = scaled_jacobian(mesh.hex_points(HexId(h)));
      if (is_forced[h]) {
        if (!(q >= -1e-12)) ok = false;
      } else {
        m = std::min(m, q > 1.5 ? -3.0 : q);
      }
    }
    return m;
  };
  for (int round = 0; round < 50; ++round) {
    bool any = false;
    for (std::uint32_t v : nodes) {
      int free_axes = 0;
      for (int a = 0; a < 3; ++a) free_axes += std::isnan(fixed[v][static_cast<std::size_t>(a)]) ? 1 : 0;
      if (free_axes == 0 || nb[v].empty()) continue;
      double len = 0;
      for (std::uint32_t u : nb[v]) len += norm(P[u] - P[v]);
      len /= static_cast<double>(nb[v].size());
      bool ok = false;
      double best = objective(v, ok);
      if (!ok || best >= 0.2) continue;  // only the bad ones: smooth() does the rest
      std::vector<Vec3> dirs;
      for (int a = 0; a < 3; ++a)
        for (int b = a; b < 3; ++b)
          for (int sa = -1; sa <= 1; sa += 2)
            for (int sb = -1; sb <= 1; sb += 2) {
              if (a == b && sb < 0) continue;
              if (!std::isnan(fixed[v][static_cast<std::size_t>(a)]) || !std::isnan(fixed[v][static_cast<std::size_t>(b)])) continue;
              Vec3 d{0, 0, 0};
              d[a] += sa;
              if (b != a) d[b] += sb;
              dirs.push_back(d * (1.0 / norm(d)));
            }
      for (double step = 0.25 * len; step > 1e-10 * len; step *= 0.5) {
        bool improved = true;
        while (improved) {
          improved = false;
          for (const Vec3& d : dirs) {
            const Vec3 old = P[v];
            P[v] = old + d * step;
            bool fine = false;
            const double q = objective(v, fine);
            if (fine && q > best + 1e-12) {
              best = q;
              improved = any = true;
            } else {
              P[v] = old;
            }
          }
        }
      }
    }
    if (!any) break;
  }
}

// Step 0 (complete.hpp): the images of the unknown vertices under one axis permutation of
// the block, found by the topology. `perm` maps a point p to q with q[a] = p[perm[a]].
// Seeds: known vertices whose permuted position is a known vertex's (within `tol`); then,
// hex by hex, a hex with 3 to 7 corners mapped is matched to the one hex holding their
// images under the one corner correspondence (of the 48 cube symmetries) that agrees with
// them and sends its other corners to vertices not yet an image; repeated until nothing
// changes. Returns per vertex its image (-1: none).
std::vector<std::int64_t> symmetric_images(const HexMesh& mesh, std::span<const char> known, std::array<int, 3> perm,
                                           double tol) {
  const std::size_t nv = mesh.n_vertices();
  const auto P = mesh.points();
  auto key = [&](const Vec3& p) {
    return std::array<long long, 3>{std::llround(p.x / tol), std::llround(p.y / tol), std::llround(p.z / tol)};
  };
  std::map<std::array<long long, 3>, std::uint32_t> at;
  for (std::uint32_t v = 0; v < nv; ++v)
    if (known[v]) at.emplace(key(P[v]), v);
  std::vector<std::int64_t> image(nv, -1);
  std::vector<char> used(nv, 0);
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (!known[v]) continue;
    const Vec3 q{P[v][perm[0]], P[v][perm[1]], P[v][perm[2]]};
    const auto it = at.find(key(q));
    if (it != at.end() && !used[it->second]) {
      image[v] = it->second;
      used[it->second] = 1;
    }
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (const HexId h : mesh.hexes()) {
      const HexCell& hx = mesh.cell(h);
      int mapped = 0, first = -1;
      for (int i = 0; i < 8; ++i)
        if (image[hx[static_cast<std::size_t>(i)]] >= 0) {
          ++mapped;
          if (first < 0) first = i;
        }
      if (mapped < 3 || mapped == 8) continue;
      int solutions = 0;
      std::uint32_t sol_hex = 0;
      int sol_sym = -1;
      const auto img0 = static_cast<std::uint32_t>(image[hx[static_cast<std::size_t>(first)]]);
      for (std::uint32_t c : mesh.vertex_hexes(VertexId(img0))) {
        const HexCell& hy = mesh.cell(HexId(c));
        for (int sidx = 0; sidx < hex::kSymmetries; ++sidx) {
          const auto& corner = hex::kCubeSymmetries[static_cast<std::size_t>(sidx)].corner;
          bool ok = true;
          for (int i = 0; i < 8 && ok; ++i) {
            const std::uint32_t y = hy[static_cast<std::size_t>(corner[static_cast<std::size_t>(i)])];
            const std::int64_t m = image[hx[static_cast<std::size_t>(i)]];
            ok = m >= 0 ? m == static_cast<std::int64_t>(y) : !used[y];
          }
          if (ok) {
            ++solutions;
            sol_hex = c;
            sol_sym = sidx;
          }
        }
      }
      if (solutions != 1) continue;
      const HexCell& hy = mesh.cell(HexId(sol_hex));
      const auto& corner = hex::kCubeSymmetries[static_cast<std::size_t>(sol_sym)].corner;
      for (int i = 0; i < 8; ++i) {
        const std::uint32_t x = hx[static_cast<std::size_t>(i)];
        if (image[x] >= 0) continue;
        const std::uint32_t y = hy[static_cast<std::size_t>(corner[static_cast<std::size_t>(i)])];
        image[x] = y;
        used[y] = 1;
        changed = true;
      }
    }
  }
  return image;
}

/// complete_positions' steps (complete.hpp gives the contract of the whole). Each reads
/// what the steps before it left in the members and adds to the report rep_.
class Completion {
 public:
  Completion(HexMesh& mesh, std::span<const char> known_in, const CompletionOptions& options)
      : mesh_(mesh), nv_(mesh.n_vertices()), P_(mesh.points_mutable()), opt_(options), tol_(options.tolerance),
        known_(known_in) {}

  CompletionReport run() {
    check_known();
    given_.assign(known_.begin(), known_.end());
    if (opt_.use_symmetry) copy_by_symmetry();
    known_ = given_;
    n_known_ = static_cast<std::size_t>(std::count(given_.begin(), given_.end(), 1));
    s_ = build_surface(mesh_);
    rep_.boundary_quads = s_.quads;
    find_block_planes();
    label_by_known_nodes();
    propagate_labels();
    search_patches();
    rep_.quad_plane = label_;
    fix_plane_coordinates();
    find_neighbours();
    place_by_laplacian();
    rep_.laplacian = quality_table(mesh_);
    // 4a. Untangle the completed nodes against the hexes the block's planes force flat.
    lift_against_flat(mesh_, unknown_, fixed_, nb_);
    // 4b. Smooth with the known nodes frozen.
    SmoothOptions so = opt_.smooth;
    so.frozen.assign(nv_, 0);
    for (std::size_t v = 0; v < nv_; ++v) so.frozen[v] = known_[v] ? 1 : 0;
    rep_.untangle = smooth(mesh_, so);
    if (opt_.smooth_all) smooth_every_node();
    return std::move(rep_);
  }

 private:
  double coord(std::size_t v, int a) const { return a == 0 ? P_[v].x : (a == 1 ? P_[v].y : P_[v].z); }
  void set_coord(std::size_t v, int a, double x) { (a == 0 ? P_[v].x : (a == 1 ? P_[v].y : P_[v].z)) = x; }

  /// `known` has one entry per vertex, some vertex is known, every known position finite
  /// (Error otherwise).
  void check_known() {
    if (known_.size() != nv_)
      throw Error("complete_positions: 'known' has " + std::to_string(known_.size()) + " entries for " +
                  std::to_string(nv_) + " vertices");
    for (std::size_t v = 0; v < nv_; ++v) {
      if (!known_[v]) continue;
      ++n_known_;
      if (!std::isfinite(P_[v].x) || !std::isfinite(P_[v].y) || !std::isfinite(P_[v].z))
        throw Error("complete_positions: known vertex " + std::to_string(v) + " has a non-finite coordinate");
    }
    if (n_known_ == 0) throw Error("complete_positions: no vertex has a known position");
  }

  /// 0. Copies by the block's symmetry: of the five axis permutations, the one whose
  /// images (symmetric_images) place the most unknown vertices at the permuted position of
  /// a known one with no hex of all-given positions inverted; those vertices count as
  /// known from here on (given_; the thesis's capstones are identical, Section 3.3).
  void copy_by_symmetry() {
    const std::array<std::array<int, 3>, 5> perms{{{1, 0, 2}, {0, 2, 1}, {2, 1, 0}, {1, 2, 0}, {2, 0, 1}}};
    std::size_t best_count = 0;
    std::vector<Vec3> best_pos;
    std::vector<char> best_given;
    for (const auto& perm : perms) {
      const std::vector<std::int64_t> image = symmetric_images(mesh_, known_, perm, tol_);
      std::vector<Vec3> pos(P_.begin(), P_.end());
      std::vector<char> g(known_.begin(), known_.end());
      std::size_t count = 0;
      for (std::size_t v = 0; v < nv_; ++v) {
        if (known_[v] || image[v] < 0 || !known_[static_cast<std::size_t>(image[v])]) continue;
        const Vec3 q = P_[static_cast<std::size_t>(image[v])];
        Vec3 p{};
        for (int a = 0; a < 3; ++a) p[perm[static_cast<std::size_t>(a)]] = q[a];
        pos[v] = p;
        g[v] = 1;
        ++count;
      }
      if (count <= best_count) continue;
      bool inverted = false;
      for (std::uint32_t h = 0; h < mesh_.n_hexes() && !inverted; ++h) {
        const HexCell& c = mesh_.cell(HexId(h));
        if (!std::all_of(c.begin(), c.end(), [&](std::uint32_t v) { return g[v] != 0; })) continue;
        HexPoints hp{};
        for (std::size_t k = 0; k < 8; ++k) hp[k] = pos[c[k]];
        inverted = scaled_jacobian(hp) < -opt_.tolerance;
      }
      if (inverted) continue;
      best_count = count;
      best_pos = std::move(pos);
      best_given = std::move(g);
      rep_.symmetry = perm;
    }
    if (best_count > 0) {
      for (std::size_t v = 0; v < nv_; ++v) P_[v] = best_pos[v];
      given_ = std::move(best_given);
      rep_.by_symmetry = best_count;
    }
  }

  /// 1. Block planes (rep.planes, sorted by axis and value): the known nodes' bounding
  /// box, and the planes of fully known boundary quads.
  void find_block_planes() {
    auto add_plane = [&](int axis, double value) {
      for (const BlockPlane& p : rep_.planes)
        if (p.axis == axis && std::abs(p.value - value) <= tol_) return;
      rep_.planes.push_back({axis, value});
    };
    for (int a = 0; a < 3; ++a) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (std::size_t v = 0; v < nv_; ++v)
        if (known_[v]) {
          lo = std::min(lo, coord(v, a));
          hi = std::max(hi, coord(v, a));
        }
      add_plane(a, lo);
      add_plane(a, hi);
    }
    for (const Quad& q : s_.quads) {
      if (!std::all_of(q.begin(), q.end(), [&](std::uint32_t v) { return known_[v] != 0; })) continue;
      for (int a = 0; a < 3; ++a)
        if (std::all_of(q.begin(), q.end(), [&](std::uint32_t v) { return std::abs(coord(v, a) - coord(q[0], a)) <= tol_; }))
          add_plane(a, coord(q[0], a));
    }
    std::sort(rep_.planes.begin(), rep_.planes.end(),
              [](const BlockPlane& x, const BlockPlane& y) { return x.axis != y.axis ? x.axis < y.axis : x.value < y.value; });
  }

  /// 2a. Each boundary quad's candidate planes (those its known nodes lie on; Error when
  /// none), and the quads one candidate decides (label_).
  void label_by_known_nodes() {
    const std::size_t nq = s_.quads.size();
    cand_.assign(nq, {});
    label_.assign(nq, -1);
    for (std::size_t q = 0; q < nq; ++q) {
      for (std::size_t p = 0; p < rep_.planes.size(); ++p) {
        const BlockPlane& pl = rep_.planes[p];
        if (std::all_of(s_.quads[q].begin(), s_.quads[q].end(),
                        [&](std::uint32_t v) { return !known_[v] || std::abs(coord(v, pl.axis) - pl.value) <= tol_; }))
          cand_[q].push_back(static_cast<int>(p));
      }
      if (cand_[q].empty())
        throw Error("complete_positions: the known nodes of boundary face " + std::to_string(q) + " (vertices " +
                    std::to_string(s_.quads[q][0]) + " " + std::to_string(s_.quads[q][1]) + " " +
                    std::to_string(s_.quads[q][2]) + " " + std::to_string(s_.quads[q][3]) + ") lie on no block plane");
      if (cand_[q].size() == 1) {
        label_[q] = cand_[q][0];
        ++rep_.quads_by_known;
      }
    }
  }

  std::uint32_t other(std::uint32_t ei, std::uint32_t q) const {
    return s_.edges[ei].q0 == q ? s_.edges[ei].q1 : s_.edges[ei].q0;
  }

  /// A label fits a quad if no labelled quad at one of its vertices lies on a parallel
  /// plane (opposite sides of the block do not touch).
  bool fits(std::uint32_t q, int l) const {
    const BlockPlane& pl = rep_.planes[static_cast<std::size_t>(l)];
    for (std::uint32_t v : s_.quads[q])
      for (std::uint32_t o : s_.vertex_quads[v]) {
        if (label_[o] < 0 || label_[o] == l) continue;
        if (rep_.planes[static_cast<std::size_t>(label_[o])].axis == pl.axis) return false;
      }
    return true;
  }

  /// 2b. Unanimous propagation across non-convex edges, in rounds (a round's decisions
  /// use the previous round's labels, checked again as they are applied in quad order).
  void propagate_labels() {
    const auto nq = static_cast<std::uint32_t>(s_.quads.size());
    for (;;) {
      std::vector<std::pair<std::uint32_t, int>> decided;
      for (std::uint32_t q = 0; q < nq; ++q) {
        if (label_[q] >= 0) continue;
        std::set<int> votes;
        for (std::uint32_t ei : s_.quad_edges[q]) {
          const std::uint32_t o = other(ei, q);
          if (s_.edges[ei].valence != 1 && label_[o] >= 0) votes.insert(label_[o]);
        }
        if (votes.size() == 1 && std::find(cand_[q].begin(), cand_[q].end(), *votes.begin()) != cand_[q].end() &&
            fits(q, *votes.begin()))
          decided.emplace_back(q, *votes.begin());
      }
      std::size_t applied = 0;
      for (auto [q, l] : decided)
        if (fits(q, l)) {  // again: an earlier decision of this round may have ruled it out
          label_[q] = l;
          ++applied;
        }
      if (applied == 0) break;
      rep_.quads_propagated += applied;
    }
  }

  /// The connected patches (across non-convex edges) of the quads still unlabelled.
  std::vector<std::vector<std::uint32_t>> unlabelled_patches() const {
    const auto nq = static_cast<std::uint32_t>(s_.quads.size());
    std::vector<std::vector<std::uint32_t>> patches;
    std::vector<int> seen(nq, 0);
    for (std::uint32_t q = 0; q < nq; ++q) {
      if (label_[q] >= 0 || seen[q]) continue;
      std::vector<std::uint32_t> patch{q}, stack{q};
      seen[q] = 1;
      while (!stack.empty()) {
        const std::uint32_t x = stack.back();
        stack.pop_back();
        for (std::uint32_t ei : s_.quad_edges[x]) {
          const std::uint32_t y = other(ei, x);
          if (s_.edges[ei].valence != 1 && label_[y] < 0 && !seen[y]) {
            seen[y] = 1;
            patch.push_back(y);
            stack.push_back(y);
          }
        }
      }
      std::sort(patch.begin(), patch.end());
      patches.push_back(std::move(patch));
    }
    return patches;
  }

  /// 2c. Patches of what is left, scored as wholes (each on the planes all its quads
  /// allow), then quad by quad where small (search_quads). Error when no labelling is
  /// consistent.
  void search_patches() {
    const Scorer scorer(s_, rep_.planes);
    const std::vector<std::vector<std::uint32_t>> patches = unlabelled_patches();
    if (patches.empty()) return;
    rep_.quads_searched = 0;
    std::vector<std::vector<int>> patch_cand;
    for (const auto& patch : patches) {
      rep_.quads_searched += patch.size();
      std::vector<int> c = cand_[patch[0]];
      for (std::uint32_t q : patch) {
        std::vector<int> keep;
        std::set_intersection(c.begin(), c.end(), cand_[q].begin(), cand_[q].end(), std::back_inserter(keep));
        c = std::move(keep);
      }
      // A patch whose known nodes admit no common plane straddles a box edge: it is
      // decided quad by quad below; start it on its first quad's planes.
      if (c.empty()) c = cand_[patch[0]];
      patch_cand.push_back(std::move(c));
    }
    // Undecided quads start on their first candidate so that every labelling is complete.
    for (std::size_t i = 0; i < patches.size(); ++i)
      for (std::uint32_t q : patches[i]) label_[q] = patch_cand[i][0];
    rep_.labelling_score = search(label_, patches, patch_cand, scorer, opt_.max_labellings);
    search_quads(patches, patch_cand, scorer);
    if (rep_.labelling_score >= kInfinite)
      throw Error("complete_positions: no labelling of the boundary faces by block planes is consistent (" +
                  std::to_string(rep_.quads_searched) + " faces undecided after the known nodes)");
  }

  /// Quad by quad inside the small patches, jointly (a patch that straddles a box edge is
  /// decided here; patches next to each other are decided together), each quad on the
  /// planes its known nodes allow that its patch or its neighbours carry; kept when it
  /// scores better than the patches' labelling.
  void search_quads(const std::vector<std::vector<std::uint32_t>>& patches, const std::vector<std::vector<int>>& patch_cand,
                    const Scorer& scorer) {
    std::vector<std::vector<std::uint32_t>> units;
    std::vector<std::vector<int>> unit_cand;
    double combos = 1;
    for (std::size_t i = 0; i < patches.size(); ++i) {
      const auto& patch = patches[i];
      if (patch.size() > 12) {
        units.push_back(patch);
        unit_cand.push_back({label_[patch[0]]});
        continue;
      }
      for (std::uint32_t q : patch) {
        std::set<int> near(patch_cand[i].begin(), patch_cand[i].end());
        for (std::uint32_t v : s_.quads[q])
          for (std::uint32_t o : s_.vertex_quads[v]) near.insert(label_[o]);
        std::vector<int> c;
        for (int l : cand_[q])
          if (near.count(l)) c.push_back(l);
        if (c.empty()) c = cand_[q];
        combos *= static_cast<double>(c.size());
        units.push_back({q});
        unit_cand.push_back(std::move(c));
      }
    }
    if (combos > static_cast<double>(opt_.max_labellings)) return;
    std::vector<int> trial = label_;
    const double sc = search(trial, units, unit_cand, scorer, opt_.max_labellings);
    if (sc < rep_.labelling_score) {
      label_ = std::move(trial);
      rep_.labelling_score = sc;
    }
  }

  /// 3. The coordinates the labelled planes fix at every boundary vertex (fixed_, NaN
  /// where free; n_planes_ per vertex). Error for a vertex on two parallel planes or a
  /// known vertex off its plane.
  void fix_plane_coordinates() {
    fixed_.assign(nv_, {std::nan(""), std::nan(""), std::nan("")});
    n_planes_.assign(nv_, 0);
    for (std::uint32_t v : s_.boundary_vertices) {
      for (std::uint32_t q : s_.vertex_quads[v]) {
        const BlockPlane& pl = rep_.planes[static_cast<std::size_t>(label_[q])];
        double& slot = fixed_[v][static_cast<std::size_t>(pl.axis)];
        if (std::isnan(slot)) {
          slot = pl.value;
          ++n_planes_[v];
        } else if (slot != pl.value) {
          throw Error("complete_positions: vertex " + std::to_string(v) + " lies on two parallel block planes");
        }
      }
      if (known_[v])
        for (int a = 0; a < 3; ++a)
          if (!std::isnan(fixed_[v][static_cast<std::size_t>(a)]) &&
              std::abs(coord(v, a) - fixed_[v][static_cast<std::size_t>(a)]) > tol_)
            throw Error("complete_positions: known vertex " + std::to_string(v) +
                        " is off the block plane its boundary faces lie on");
    }
  }

  /// Neighbours: nb_ along hex edges, bnb_ along boundary edges, each sorted, once.
  void find_neighbours() {
    nb_.assign(nv_, {});
    bnb_.assign(nv_, {});
    std::set<std::uint64_t> seen;
    for (const HexId h : mesh_.hexes()) {
      const HexCell& c = mesh_.cell(h);
      for (int e = 0; e < hex::kEdges; ++e) {
        const std::uint32_t a = c[static_cast<std::size_t>(hex::kEdgeCorners[e][0])],
                            b = c[static_cast<std::size_t>(hex::kEdgeCorners[e][1])];
        if (!seen.insert(edge_key(a, b)).second) continue;
        nb_[a].push_back(b);
        nb_[b].push_back(a);
      }
    }
    for (const Quad& q : s_.quads)
      for (int i = 0; i < 4; ++i) {
        const std::uint32_t a = q[static_cast<std::size_t>(i)], b = q[static_cast<std::size_t>((i + 1) % 4)];
        if (a < b) {  // each boundary edge is in two quads, once in each direction
          bnb_[a].push_back(b);
          bnb_[b].push_back(a);
        }
      }
    for (auto& l : nb_) std::sort(l.begin(), l.end());
    for (auto& l : bnb_) {
      std::sort(l.begin(), l.end());
      l.erase(std::unique(l.begin(), l.end()), l.end());
    }
  }

  /// Every unknown used node (unknown_) starts at the known nodes' centroid with its plane
  /// coordinates, and gets its Laplacian stencil: all neighbours inside, boundary ones on a
  /// block face, those on the same box edge on an edge, none at a corner; then Laplacian
  /// sweeps until the largest move is below laplacian_tolerance of the diagonal.
  void place_by_laplacian() {
    std::vector<std::vector<std::uint32_t>> stencil(nv_);
    Vec3 centroid{0, 0, 0};
    for (std::size_t v = 0; v < nv_; ++v)
      if (known_[v]) centroid = centroid + P_[v];
    centroid = centroid * (1.0 / static_cast<double>(n_known_));
    for (std::uint32_t v = 0; v < nv_; ++v) {
      if (known_[v]) continue;
      if (nb_[v].empty()) continue;  // unused vertex: nothing to place it by
      unknown_.push_back(v);
      ++rep_.completed;
      ++rep_.completed_by_planes[static_cast<std::size_t>(n_planes_[v])];
      P_[v] = centroid;
      for (int a = 0; a < 3; ++a)
        if (!std::isnan(fixed_[v][static_cast<std::size_t>(a)])) set_coord(v, a, fixed_[v][static_cast<std::size_t>(a)]);
      if (n_planes_[v] == 0) {
        stencil[v] = nb_[v];
      } else if (n_planes_[v] == 1) {
        stencil[v] = bnb_[v];
      } else if (n_planes_[v] == 2) {
        // Neighbours on the same box edge: on both of its planes.
        for (std::uint32_t u : bnb_[v]) {
          bool same = true;
          for (int a = 0; a < 3; ++a) {
            const double fv = fixed_[v][static_cast<std::size_t>(a)];
            if (!std::isnan(fv) && !(fixed_[u][static_cast<std::size_t>(a)] == fv)) same = false;
          }
          if (same) stencil[v].push_back(u);
        }
        if (stencil[v].empty()) stencil[v] = bnb_[v];
      }
    }
    const BoundingBox bb = bounding_box(std::span<const Vec3>(P_.data(), P_.size()));
    const double diag = norm(bb.max - bb.min);
    for (int sweep = 0; sweep < opt_.laplacian_sweeps; ++sweep) {
      double moved = 0;
      for (std::uint32_t v : unknown_) {
        if (stencil[v].empty()) continue;  // a corner: placed by its planes
        Vec3 m{0, 0, 0};
        for (std::uint32_t u : stencil[v]) m = m + P_[u];
        m = m * (1.0 / static_cast<double>(stencil[v].size()));
        for (int a = 0; a < 3; ++a)
          if (!std::isnan(fixed_[v][static_cast<std::size_t>(a)]))
            (a == 0 ? m.x : (a == 1 ? m.y : m.z)) = fixed_[v][static_cast<std::size_t>(a)];
        moved = std::max(moved, norm(m - P_[v]));
        P_[v] = m;
      }
      if (moved <= opt_.laplacian_tolerance * diag) break;
    }
  }

  /// 5. Every node: the same untangling and smoothing with nothing frozen but the corners
  /// (rep.smoothed, its `before` the table before the untangling).
  void smooth_every_node() {
    std::vector<std::uint32_t> all;
    for (std::uint32_t v = 0; v < nv_; ++v)
      if (!nb_[v].empty()) all.push_back(v);
    const QualityTable before = quality_table(mesh_);
    lift_against_flat(mesh_, all, fixed_, nb_);
    SmoothOptions free = opt_.smooth;
    free.frozen.clear();
    rep_.smoothed = smooth(mesh_, free);
    rep_.smoothed.before = before;
  }

  HexMesh& mesh_;
  const std::size_t nv_;
  std::span<Vec3> P_;
  const CompletionOptions& opt_;
  const double tol_;
  std::span<const char> known_;  // the caller's, then given_ (symmetric copies included)
  std::vector<char> given_;
  std::size_t n_known_ = 0;
  Surface s_;
  CompletionReport rep_;
  std::vector<std::vector<int>> cand_;  // per boundary quad: the planes its known nodes allow
  std::vector<int> label_;              // per boundary quad: its plane, -1 while undecided
  std::vector<std::array<double, 3>> fixed_;
  std::vector<int> n_planes_;
  std::vector<std::vector<std::uint32_t>> nb_, bnb_;
  std::vector<std::uint32_t> unknown_;
};

}  // namespace

CompletionReport complete_positions(HexMesh& mesh, std::span<const char> known_in, const CompletionOptions& options) {
  return Completion(mesh, known_in, options).run();
}
}  // namespace hexdual::templates
