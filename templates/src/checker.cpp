// The hand-built template checker (checker.hpp): the block's geometry, the boundary
// pattern against Figure A-1 on the half lattice, the dual signature, quality and the
// equivalent library template of a user's mesh.
#include "hexdual/templates/checker.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "hexdual/core/budget.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/node_table.hpp"
#include "hexdual/dual/dual.hpp"
#include "hexdual/templates/library.hpp"

namespace hexdual::templates {

namespace {

constexpr std::array<const char*, 6> kSideNames{"x-", "x+", "y-", "y+", "z-", "z+"};
constexpr double kRelTol = 1e-9;

bool finite(const Vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

template <class T, class F>
std::string join(const std::vector<T>& v, F&& fn, std::size_t max = 12) {
  std::string out;
  for (std::size_t i = 0; i < v.size() && i < max; ++i) {
    if (i) out += ' ';
    out += fn(v[i]);
  }
  if (v.size() > max) out += " ... (" + std::to_string(v.size()) + " in all)";
  return out;
}

std::string cell_str(const std::array<int, 3>& c) {
  std::string s(1, '(');
  for (int a = 0; a < 3; ++a) {
    if (a) s += ',';
    s += std::to_string(c[a]);
  }
  s += ')';
  return s;
}

// Half-lattice points (twice the block coordinates, integers) packed into one key; the
// block is small, so 21 bits per axis with an offset is plenty.
std::uint64_t pack(const std::array<std::int64_t, 3>& k) {
  constexpr std::int64_t off = 1 << 20;
  return static_cast<std::uint64_t>(k[0] + off) | (static_cast<std::uint64_t>(k[1] + off) << 21) |
         (static_cast<std::uint64_t>(k[2] + off) << 42);
}

using QuadKey = std::array<std::uint64_t, 4>;

QuadKey sorted(QuadKey q) {
  std::sort(q.begin(), q.end());
  return q;
}

// Figure A-1 subdivisions of the face [0,2]^2 (half units) for the split edges
// s_u0 (along u at v=0), s_u1 (along u at v=2), s_v0 (along v at u=0), s_v1 (along v at u=2).
std::vector<std::array<std::array<int, 2>, 4>> figure_quads(bool su0, bool su1, bool sv0, bool sv1) {
  using Q = std::array<std::array<int, 2>, 4>;
  const int n = int(su0) + int(su1) + int(sv0) + int(sv1);
  if (n == 0) return {Q{{{0, 0}, {2, 0}, {2, 2}, {0, 2}}}};
  if (n == 4)
    return {Q{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}, Q{{{1, 0}, {2, 0}, {2, 1}, {1, 1}}},
            Q{{{0, 1}, {1, 1}, {1, 2}, {0, 2}}}, Q{{{1, 1}, {2, 1}, {2, 2}, {1, 2}}}};
  if (n != 2) return {};
  if (su0 && su1) return {Q{{{0, 0}, {1, 0}, {1, 2}, {0, 2}}}, Q{{{1, 0}, {2, 0}, {2, 2}, {1, 2}}}};
  if (sv0 && sv1) return {Q{{{0, 0}, {2, 0}, {2, 1}, {0, 1}}}, Q{{{0, 1}, {2, 1}, {2, 2}, {0, 2}}}};
  // Adjacent: drawn for the corner (0,0) between the edges u0 and v0, then reflected so
  // that the corner is the one the two split edges share.
  const bool flip_u = sv1, flip_v = su1;
  std::vector<Q> qs{Q{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}, Q{{{1, 0}, {2, 0}, {2, 2}, {1, 1}}},
                    Q{{{0, 1}, {1, 1}, {2, 2}, {0, 2}}}};
  for (Q& q : qs)
    for (auto& p : q) {
      if (flip_u) p[0] = 2 - p[0];
      if (flip_v) p[1] = 2 - p[1];
    }
  return qs;
}

// Deterministic points in general position for vertices without coordinates, far from
// the known ones, so that the conformity checker's geometric searches find nothing there.
Vec3 placeholder(std::size_t v, const BoundingBox& known) {
  // splitmix64 per coordinate: a linear sequence (v * irrational mod 1) would put
  // consecutive nodes on one line, which the hanging-node search would then see.
  auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  };
  auto unit = [&](std::uint64_t salt) {
    return static_cast<double>(mix(3 * static_cast<std::uint64_t>(v) + salt) >> 11) * 0x1.0p-53;
  };
  Vec3 base{0, 0, 0};
  double scale = 1;
  if (!known.empty()) {
    base = known.max;
    scale = std::max({known.max.x - known.min.x, known.max.y - known.min.y, known.max.z - known.min.z, 1.0});
  }
  return base + Vec3{scale * (10 + 100 * unit(0)), scale * (10 + 100 * unit(1)), scale * (10 + 100 * unit(2))};
}

bool on_block_boundary(const CoarseEdge& e, const std::array<int, 3>& n) {
  if (e.axis < 0 || e.axis > 2) return false;
  for (int a = 0; a < 3; ++a) {
    const int hi = n[a] - (a == e.axis ? 1 : 0);
    if (e.start[a] < 0 || e.start[a] > hi) return false;
  }
  for (int a = 0; a < 3; ++a)
    if (a != e.axis && (e.start[a] == 0 || e.start[a] == n[a])) return true;
  return false;
}

void add_conformity_reasons(const ConformityReport& c, TemplateReport& r) {
  if (c.nonmanifold_boundary() > 0)
    r.reasons.push_back("the boundary is not a 2-manifold: " + std::to_string(c.nonmanifold_edges) +
                        " non-manifold edge(s), " + std::to_string(c.nonmanifold_vertices) + " non-manifold vertex(es)");
  if (c.boundary_components != 1 || c.boundary_euler != 2)
    r.reasons.push_back("the boundary is not one closed sphere: Euler characteristic " +
                        std::to_string(c.boundary_euler) + " (2 expected), " + std::to_string(c.boundary_components) +
                        " component(s)");
  if (c.interface_faces > 0)
    r.reasons.push_back(std::to_string(c.interface_faces) + " boundary face(s) on non-conforming interfaces inside the mesh");
  if (c.hanging_nodes > 0)
    r.reasons.push_back(std::to_string(c.hanging_nodes) + " hanging node(s): " +
                        join(c.hanging_node_list, [](VertexId v) { return std::to_string(v.idx()); }));
  if (c.dangling_chords > 0) r.reasons.push_back(std::to_string(c.dangling_chords) + " dangling chord(s)");
}

}  // namespace

// ---- coarse edges ----

std::string to_string(const CoarseEdge& e) {
  return std::string(1, "xyz"[std::clamp(e.axis, 0, 2)]) + "@" + std::to_string(e.start[0]) + "," +
         std::to_string(e.start[1]) + "," + std::to_string(e.start[2]);
}

std::vector<CoarseEdge> parse_coarse_edges(const std::string& text) {
  std::vector<CoarseEdge> out;
  std::string item;
  auto flush = [&] {
    if (item.empty()) return;
    CoarseEdge e;
    const char a = item[0];
    e.axis = a == 'x' || a == 'X' ? 0 : a == 'y' || a == 'Y' ? 1 : a == 'z' || a == 'Z' ? 2 : -1;
    bool ok = e.axis >= 0 && item.size() > 2 && item[1] == '@';
    if (ok) {
      std::istringstream is(item.substr(2));
      char c1 = 0, c2 = 0;
      ok = static_cast<bool>(is >> e.start[0] >> c1 >> e.start[1] >> c2 >> e.start[2]) && c1 == ',' && c2 == ',';
      std::string rest;
      if (ok && (is >> rest)) ok = false;
    }
    if (!ok) throw Error("bad coarse edge '" + item + "': expected AXIS@I,J,K such as x@0,1,0");
    out.push_back(e);
    item.clear();
  };
  for (char ch : text) {
    if (ch == ';' || std::isspace(static_cast<unsigned char>(ch))) flush();
    else item += ch;
  }
  flush();
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string format_coarse_edges(std::span<const CoarseEdge> edges) {
  std::vector<CoarseEdge> v(edges.begin(), edges.end());
  std::sort(v.begin(), v.end());
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += ';';
    out += to_string(v[i]);
  }
  return out;
}

std::vector<CoarseEdge> coarse_edges_of(SplitPattern p) {
  std::vector<CoarseEdge> out;
  for (int e = 0; e < hex::kEdges; ++e) {
    if (!p.split(e)) continue;
    const auto& c = hex::kCornerCoords[hex::kEdgeCorners[e][0]];
    out.push_back({hex::edge_axis(e), {c[0], c[1], c[2]}});
  }
  std::sort(out.begin(), out.end());
  return out;
}

const char* side_name(int side) { return side >= 0 && side < 6 ? kSideNames[static_cast<std::size_t>(side)] : "inside"; }

// ---- the checker ----

namespace {

// The checker's steps (check_hand_template below runs them in order). Each step reads
// what the steps before it left in the check's members and adds to the report `r`:
// reasons (which make a template invalid), notes, counts and lists. Contract of the whole:
// checker.hpp.
class HandTemplateCheck {
 public:
  HandTemplateCheck(const HexMesh& mesh, const CheckOptions& opt)
      : mesh_(mesh), opt_(opt), n_(opt.block), tol_(opt.tolerance),
        one_cell_(n_[0] == 1 && n_[1] == 1 && n_[2] == 1) {}

  TemplateReport run() {
    check_block_size();
    r_.kernel_ok = true;
    r_.block = n_;
    r_.hexes = mesh_.n_hexes();
    r_.vertices = mesh_.n_vertices();
    r_.boundary_quads = mesh_.n_boundary_faces();
    read_intended_pattern();
    if (mesh_.n_hexes() == 0) {
      r_.reasons.push_back("the mesh has no hexes");
      return finish();
    }
    find_used_positions();
    check_conformity_on_placeholders();
    check_hex_validity();
    const DualStructure dual = compute_dual(mesh_);
    record_dual(dual);
    collect_boundary_faces();
    if (r_.missing_positions > 0) {
      note_topology_only();
      return finish();
    }
    r_.geometry_checked = true;
    if (!fit_block()) {
      r_.geometry_checked = false;
      return finish();
    }
    check_volume();
    key_half_lattice();
    assign_faces_to_sides();
    r_.mesh_valid = r_.reasons.empty();
    check_coarse_faces(dual);
    record_chord_end_sides(dual);
    record_measured_pattern();
    check_parity();
    compare_with_intended();
    find_equivalent_template();
    if (r_.mesh_valid && !off_lattice_.empty())
      r_.notes.push_back("a valid hex mesh of the block, but " + std::to_string(off_lattice_.size()) +
                         " of its boundary nodes are off the half lattice: not a 2-refinement template (Figure A-1 "
                         "patterns are those of 2-refinement; 3-refinement transitions are outside them)");
    return finish();
  }

 private:
  /// The block's dims are >= 1 and its report (one record per coarse boundary face, about
  /// 256 bytes with its lists) within the memory budget (core/budget.hpp); a 12-bit
  /// pattern only for a 1x1x1 block. Throws Error otherwise.
  void check_block_size() const {
    for (int a = 0; a < 3; ++a)
      if (n_[a] < 1) throw Error("block dimensions must be >= 1");
    const std::uint64_t x = std::uint64_t(n_[0]), y = std::uint64_t(n_[1]), z = std::uint64_t(n_[2]);
    const std::uint64_t faces = sat_mul(2, sat_add(sat_add(sat_mul(x, y), sat_mul(y, z)), sat_mul(x, z)));
    check_memory(sat_mul(faces, 256), "check-template: the " + std::to_string(x) + "x" + std::to_string(y) + "x" +
                                          std::to_string(z) + " block has " + std::to_string(faces) +
                                          " coarse boundary faces, each reported");
    if (opt_.pattern && !one_cell_)
      throw Error("a 12-bit pattern describes a 1x1x1 block; give a larger block's split edges as AXIS@I,J,K;...");
  }

  /// intended_: the split coarse edges the options name (pattern and/or split_edges, which
  /// must agree, each on the block's boundary, else Error); intended_reasons_: what is
  /// wrong with the intended pattern itself (reported after the mesh's own reasons).
  void read_intended_pattern() {
    if (opt_.pattern) {
      intended_ = coarse_edges_of(*opt_.pattern);
      const SplitPattern p = *opt_.pattern;
      for (int f = 0; f < hex::kFaces; ++f)
        if (p.face(f) == FacePattern::Invalid)
          intended_reasons_.push_back("intended pattern " + to_bits(p) + ": face " + side_name(f) + " has " +
                                      std::to_string(std::popcount(static_cast<unsigned>(face_mask(p.mask, f)))) +
                                      " split edges (0, 2 or 4 allowed)");
      if (p.faces_valid() && !p.even_parity())
        intended_reasons_.push_back("intended pattern " + to_bits(p) + " has an odd number of boundary quads (" +
                                    std::to_string(p.boundary_quads()) + ") under Figure A-1: no hex mesh can fill it");
    }
    if (opt_.split_edges) {
      for (const CoarseEdge& e : *opt_.split_edges)
        if (!on_block_boundary(e, n_)) throw Error("coarse edge " + to_string(e) + " is not on the block's boundary");
      auto v = *opt_.split_edges;
      std::sort(v.begin(), v.end());
      v.erase(std::unique(v.begin(), v.end()), v.end());
      if (intended_ && *intended_ != v) throw Error("--pattern and the split edge list disagree");
      intended_ = std::move(v);
    }
  }

  /// The report as it stands, with the intended pattern's reasons last; valid iff no reason.
  TemplateReport finish() {
    r_.reasons.insert(r_.reasons.end(), intended_reasons_.begin(), intended_reasons_.end());
    r_.valid = r_.reasons.empty();
    return std::move(r_);
  }

  /// used_: the vertices some hex uses; bb_: the box of their known positions;
  /// r.missing_positions: the used vertices without a finite position.
  void find_used_positions() {
    used_.assign(mesh_.n_vertices(), 0);
    for (const HexCell& c : mesh_.cells())
      for (std::uint32_t v : c) used_[v] = 1;
    for (const VertexId v : mesh_.vertices()) {
      if (!used_[v.idx()]) continue;
      if (finite(mesh_.point(v))) bb_.add(mesh_.point(v));
      else ++r_.missing_positions;
    }
  }

  /// r.conformity: the conformity report (its topology always; its geometric parts on
  /// placeholder positions, far from the known ones, where positions are missing).
  void check_conformity_on_placeholders() {
    if (r_.missing_positions == 0) {
      r_.conformity = check_conformity(mesh_);
    } else {
      std::vector<Vec3> pts(mesh_.points().begin(), mesh_.points().end());
      for (std::size_t v = 0; v < pts.size(); ++v)
        if (!finite(pts[v])) pts[v] = placeholder(v, bb_);
      r_.conformity =
          check_conformity(HexMesh(std::move(pts), std::vector<HexCell>(mesh_.cells().begin(), mesh_.cells().end())));
    }
    add_conformity_reasons(r_.conformity, r_);
  }

  /// r.quality over the hexes with positions (NaN stays out), and the invalid hexes by
  /// kind (inverted, flat, zero-length), each kind a reason.
  void check_hex_validity() {
    const std::vector<double> sj = scaled_jacobians(mesh_);
    r_.quality = quality_table(sj);
    r_.min_scaled_jacobian = r_.quality.min;
    for (const HexId h : mesh_.hexes()) {
      switch (hex_validity(sj[h.idx()])) {
        case HexValidity::Valid:
        case HexValidity::Undefined: break;  // no positions: reported with the missing positions
        case HexValidity::Inverted: r_.inverted.push_back(h); break;
        case HexValidity::Degenerate: (sj[h.idx()] >= kVerdictDblMax ? r_.zero_length : r_.flat).push_back(h); break;
      }
    }
    auto hex_list = [](const std::vector<HexId>& v) { return join(v, [](HexId h) { return std::to_string(h.idx()); }); };
    if (!r_.inverted.empty())
      r_.reasons.push_back(std::to_string(r_.inverted.size()) + " inverted hex(es) (scaled Jacobian < -1e-9): " +
                           hex_list(r_.inverted));
    if (!r_.flat.empty())
      r_.reasons.push_back(std::to_string(r_.flat.size()) +
                           " flat hex(es) (scaled Jacobian 0 within 1e-9: a corner with coplanar edges): " +
                           hex_list(r_.flat));
    if (!r_.zero_length.empty())
      r_.reasons.push_back(std::to_string(r_.zero_length.size()) + " hex(es) with a zero-length edge (Verdict's 1e30): " +
                           hex_list(r_.zero_length));
  }

  /// r's sheet and chord signatures (sides and ends are filled by the face steps).
  void record_dual(const DualStructure& dual) {
    r_.sheets = dual.n_sheets();
    r_.chords = dual.n_chords();
    for (std::size_t s = 0; s < dual.n_sheets(); ++s) {
      const Sheet& sh = dual.sheets()[s];
      if (!sh.open) ++r_.closed_sheets;
      r_.sheet_list.push_back({static_cast<std::uint32_t>(s), sh.open, sh.self_intersecting, sh.n_hexes, {}});
    }
    for (std::size_t c = 0; c < dual.n_chords(); ++c) {
      const Chord& ch = dual.chords()[c];
      if (ch.closed) ++r_.closed_chords;
      r_.chord_list.push_back({static_cast<std::uint32_t>(c), ch.closed, ch.length, {-1, -1}});
    }
  }

  /// bfaces_: the boundary half-faces, ascending; r.parity_even from their count (refined
  /// once the block's sides are known).
  void collect_boundary_faces() {
    for (const HexId h : mesh_.hexes())
      for (int f = 0; f < hex::kFaces; ++f)
        if (mesh_.is_boundary(half_face(h, f))) bfaces_.push_back(half_face(h, f));
    r_.parity_even = bfaces_.size() % 2 == 0;
  }

  /// With positions missing the geometric checks are skipped: a reason, and a note of
  /// what the topology alone gives.
  void note_topology_only() {
    r_.reasons.push_back("positions missing for " + std::to_string(r_.missing_positions) +
                         " nodes: geometric checks skipped");
    r_.notes.push_back("topology only: " + std::to_string(bfaces_.size()) + " boundary quads (" +
                       (r_.parity_even ? "even" : "odd") + "), " + std::to_string(r_.sheets) + " sheets (" +
                       std::to_string(r_.closed_sheets) + " closed), " + std::to_string(r_.chords) + " chords (" +
                       std::to_string(r_.closed_chords) + " closed); quality over the " +
                       std::to_string(r_.quality.elements) + " hexes with positions");
    if (intended_) r_.notes.push_back("the intended pattern cannot be compared without positions");
  }

  /// The block: r.origin (the box's minimum) and r.cell (the option's, else the box for
  /// one cell, else cubes of edge max(extent / n)); q_: every vertex in block units. False
  /// (with a reason) when the mesh is flat along an axis; a reason when it reaches beyond
  /// the block.
  bool fit_block() {
    const Vec3 ext = bb_.max - bb_.min;
    for (int a = 0; a < 3; ++a)
      if (!(ext[a] > 0)) {
        r_.reasons.push_back(std::string("the mesh is flat along ") + "xyz"[a] + ": no block to fill");
        return false;
      }
    r_.origin = bb_.min;
    if (opt_.cell) {
      r_.cell = *opt_.cell;
      for (int a = 0; a < 3; ++a)
        if (!(r_.cell[a] > 0)) throw Error("cell sizes must be > 0");
    } else if (one_cell_) {
      r_.cell = ext;
    } else {
      double h = 0;
      for (int a = 0; a < 3; ++a) h = std::max(h, ext[a] / n_[a]);
      r_.cell = {h, h, h};
    }
    q_.resize(mesh_.n_vertices());
    for (std::size_t v = 0; v < q_.size(); ++v)
      for (int a = 0; a < 3; ++a) q_[v][a] = (mesh_.points()[v][a] - r_.origin[a]) / r_.cell[a];
    for (int a = 0; a < 3; ++a)
      if (bb_.max[a] > r_.origin[a] + r_.cell[a] * n_[a] * (1 + kRelTol) + tol_ * r_.cell[a])
        r_.reasons.push_back(std::string("the mesh reaches beyond the block along ") + "xyz"[a]);
    return true;
  }

  /// r.volume (block units) against the block's: a reason when they differ.
  void check_volume() {
    r_.block_volume = static_cast<double>(n_[0]) * n_[1] * n_[2];
    for (const HexId h : mesh_.hexes()) {
      HexPoints p{};
      for (int c = 0; c < 8; ++c) p[c] = q_[mesh_.cell(h)[c]];
      r_.volume += hex_volume(p);
    }
    if (std::abs(r_.volume - r_.block_volume) > kRelTol * r_.block_volume) {
      if (r_.volume < r_.block_volume)
        r_.reasons.push_back("hex volumes sum to " + fmt(r_.volume) + ", short of the block's " + fmt(r_.block_volume) +
                             " (in coarse cells): the template does not fill its block");
      else
        r_.reasons.push_back("hex volumes sum to " + fmt(r_.volume) + ", more than the block's " + fmt(r_.block_volume) +
                             " (in coarse cells): hexes overlap or leave the block");
    }
  }

  /// key_of_: the half-lattice key of every used vertex on the half lattice (within 2 tol);
  /// lattice_: key -> vertex.
  void key_half_lattice() {
    key_of_.resize(q_.size());
    for (std::size_t v = 0; v < q_.size(); ++v) {
      if (!used_[v]) continue;
      std::array<std::int64_t, 3> k{};
      bool on = true;
      for (int a = 0; a < 3; ++a) {
        const double t = 2 * q_[v][a];
        const double rt = std::round(t);
        if (std::abs(t - rt) > 2 * tol_ || std::abs(rt) > double(1 << 19)) on = false;
        k[a] = static_cast<std::int64_t>(rt);
      }
      if (!on) continue;
      key_of_[v] = pack(k);
      lattice_.emplace(*key_of_[v], static_cast<std::uint32_t>(v));
    }
  }

  /// Every boundary face onto its block side (side_of_hf_) and coarse face (buckets_), or
  /// into r.interior_boundary_faces (a hole: a reason); each side's covered area against
  /// the side's (a reason when they differ).
  void assign_faces_to_sides() {
    side_of_hf_.assign(mesh_.n_half_faces(), -1);
    std::array<double, 6> area{};
    for (HalfFaceId hf : bfaces_) {
      const auto fv = mesh_.face_vertices(hf);
      int side = -1;
      for (int a = 0; a < 3 && side < 0; ++a)
        for (int s = 0; s < 2 && side < 0; ++s) {
          const double target = s ? n_[a] : 0;
          bool all = true;
          for (VertexId v : fv) all = all && std::abs(q_[v.idx()][a] - target) <= tol_;
          if (all) side = hex::face_of(a, s);
        }
      if (side < 0) {
        r_.interior_boundary_faces.push_back(hf);
        continue;
      }
      side_of_hf_[hf.idx()] = side;
      ++r_.block_boundary_quads;
      const Vec3 d1 = q_[fv[2].idx()] - q_[fv[0].idx()], d2 = q_[fv[3].idx()] - q_[fv[1].idx()];
      area[static_cast<std::size_t>(side)] += 0.5 * norm(cross(d1, d2));
      const int a = hex::face_axis(side);
      Vec3 cen{};
      for (VertexId v : fv) cen += 0.25 * q_[v.idx()];
      std::array<int, 3> cell{};
      for (int b = 0; b < 3; ++b)
        cell[b] = b == a ? (hex::face_side(side) ? n_[a] - 1 : 0)
                         : std::clamp(static_cast<int>(std::floor(cen[b])), 0, n_[b] - 1);
      buckets_[{side, cell}].push_back(hf);
    }
    if (!r_.interior_boundary_faces.empty())
      r_.reasons.push_back(std::to_string(r_.interior_boundary_faces.size()) +
                           " boundary face(s) inside the block (a hole): " +
                           join(r_.interior_boundary_faces, [](HalfFaceId hf) {
                             return "hex " + std::to_string(hex_of(hf).idx()) + " face " + side_name(local_face_of(hf));
                           }));
    for (int s = 0; s < 6; ++s) {
      const int a = hex::face_axis(s);
      const double want = static_cast<double>(n_[(a + 1) % 3]) * n_[(a + 2) % 3];
      if (std::abs(area[static_cast<std::size_t>(s)] - want) > kRelTol * want)
        r_.reasons.push_back(std::string("side ") + side_name(s) + " of the block: boundary faces cover an area of " +
                             fmt(area[static_cast<std::size_t>(s)]) + " of " + fmt(want) +
                             (area[static_cast<std::size_t>(s)] < want ? " (a hole)" : " (faces overlap)"));
    }
  }

  /// Every coarse face of every side (check_coarse_face), and each side's signature:
  /// quads, chords and sheets ending on it; each sheet's sides.
  void check_coarse_faces(const DualStructure& dual) {
    r_.faces_valid = true;
    r_.sides.resize(6);
    for (int s = 0; s < 6; ++s) {
      const int a = hex::face_axis(s), b = (a + 1) % 3, c = (a + 2) % 3;
      std::set<std::uint32_t> side_chords, side_sheets;
      SideSignature& sig = r_.sides[static_cast<std::size_t>(s)];
      sig.side = s;
      for (int u = 0; u < n_[b]; ++u)
        for (int v = 0; v < n_[c]; ++v) {
          BlockFaceReport fr = check_coarse_face(dual, s, u, v, side_chords, side_sheets);
          sig.quads += fr.quads;
          r_.faces.push_back(std::move(fr));
        }
      sig.chords = side_chords.size();
      sig.sheets.assign(side_sheets.begin(), side_sheets.end());
      for (std::uint32_t sh : side_sheets) r_.sheet_list[sh].sides.push_back(s);
    }
  }

  /// The coarse face (u, v) of side s: its split edges (into measured_), its pattern, its
  /// mesh quads against the Figure A-1 subdivision of that pattern (a reason when the
  /// pattern is invalid or the quads differ), its nodes off the half lattice (into
  /// off_lattice_), and the chords and sheets ending on it (also into the side's sets).
  BlockFaceReport check_coarse_face(const DualStructure& dual, int s, int u, int v, std::set<std::uint32_t>& side_chords,
                                    std::set<std::uint32_t>& side_sheets) {
    const int a = hex::face_axis(s), b = (a + 1) % 3, c = (a + 2) % 3;
    const int level = hex::face_side(s) ? n_[a] : 0;
    BlockFaceReport fr;
    fr.side = s;
    fr.cell[a] = hex::face_side(s) ? n_[a] - 1 : 0;
    fr.cell[b] = u;
    fr.cell[c] = v;
    // Half-lattice key of face-local (i, j) in [0,2]^2.
    auto key = [&](int i, int j) {
      std::array<std::int64_t, 3> k{};
      k[a] = 2 * level;
      k[b] = 2 * u + i;
      k[c] = 2 * v + j;
      return pack(k);
    };
    auto edge = [&](int axis, int ob, int oc) {
      CoarseEdge e;
      e.axis = axis;
      e.start[a] = level;
      e.start[b] = u + ob;
      e.start[c] = v + oc;
      return e;
    };
    const bool su0 = lattice_.count(key(1, 0)) > 0, su1 = lattice_.count(key(1, 2)) > 0;
    const bool sv0 = lattice_.count(key(0, 1)) > 0, sv1 = lattice_.count(key(2, 1)) > 0;
    if (su0) measured_.insert(edge(b, 0, 0));
    if (su1) measured_.insert(edge(b, 0, 1));
    if (sv0) measured_.insert(edge(c, 0, 0));
    if (sv1) measured_.insert(edge(c, 1, 0));
    fr.split_edges = int(su0) + int(su1) + int(sv0) + int(sv1);
    if (fr.split_edges == 0) fr.pattern = FacePattern::None;
    else if (fr.split_edges == 4) fr.pattern = FacePattern::All;
    else if (fr.split_edges != 2) fr.pattern = FacePattern::Invalid;
    else fr.pattern = (su0 && su1) || (sv0 && sv1) ? FacePattern::Opposite : FacePattern::Adjacent;

    std::vector<QuadKey> want;
    for (const auto& quad : figure_quads(su0, su1, sv0, sv1))
      want.push_back(sorted({key(quad[0][0], quad[0][1]), key(quad[1][0], quad[1][1]), key(quad[2][0], quad[2][1]),
                             key(quad[3][0], quad[3][1])}));
    std::vector<QuadKey> have;
    std::set<std::uint32_t> chords, sheets, off;
    const auto it = buckets_.find({s, fr.cell});
    if (it != buckets_.end())
      for (HalfFaceId hf : it->second) {
        ++fr.quads;
        chords.insert(dual.chord_of(hf).idx());
        for (SheetId sh : dual.sheets_of(hf)) sheets.insert(sh.idx());
        QuadKey k{};
        bool ok = true;
        const auto fv = mesh_.face_vertices(hf);
        for (int i = 0; i < 4; ++i) {
          const std::uint32_t w = fv[static_cast<std::size_t>(i)].idx();
          if (!key_of_[w]) {
            ok = false;
            off.insert(w);
          } else {
            k[static_cast<std::size_t>(i)] = *key_of_[w];
          }
        }
        if (ok) have.push_back(sorted(k));
      }
    fr.off_lattice_nodes = off.size();
    off_lattice_.insert(off.begin(), off.end());
    std::sort(want.begin(), want.end());
    std::sort(have.begin(), have.end());
    fr.matches_figure = fr.pattern != FacePattern::Invalid && off.empty() && want == have;
    fr.chords = chords.size();
    fr.sheets.assign(sheets.begin(), sheets.end());
    side_chords.insert(chords.begin(), chords.end());
    side_sheets.insert(sheets.begin(), sheets.end());

    const std::string where = std::string("face ") + side_name(s) + " of cell " + cell_str(fr.cell);
    if (fr.pattern == FacePattern::Invalid) {
      r_.faces_valid = false;
      r_.reasons.push_back(where + ": " + std::to_string(fr.split_edges) + " split edges (Figure A-1 allows 0, 2 or 4)" +
                           (off.empty() ? std::string()
                                        : "; " + std::to_string(off.size()) + " node(s) there off the half lattice"));
    } else {
      r_.figure_quads += face_quads(fr.pattern);
      if (!fr.matches_figure) {
        std::string why = std::to_string(fr.quads) + " mesh quad(s) there";
        if (!off.empty()) why += ", " + std::to_string(off.size()) + " node(s) off the half lattice";
        r_.reasons.push_back(where + ": '" + std::string(to_string(fr.pattern)) + "' pattern (" +
                             std::to_string(fr.split_edges) + " split edges) but not subdivided as Figure A-1 (" +
                             std::to_string(face_quads(fr.pattern)) + " quads expected; " + why + ")");
      }
    }
    return fr;
  }

  /// Each open chord's two ends: the block sides its end faces lie on (-1: inside).
  void record_chord_end_sides(const DualStructure& dual) {
    for (ChordSignature& cs : r_.chord_list) {
      if (cs.closed) continue;
      const auto ends = dual.chord_ends(ChordId(cs.id));
      for (int k = 0; k < 2; ++k)
        if (ends[static_cast<std::size_t>(k)].is_valid())
          cs.ends[static_cast<std::size_t>(k)] = side_of_hf_[ends[static_cast<std::size_t>(k)].idx()];
    }
  }

  /// r.measured_edges, and for one cell r.pattern (the 12-bit mask of the split edges).
  void record_measured_pattern() {
    r_.measured_edges.assign(measured_.begin(), measured_.end());
    if (!one_cell_) return;
    EdgeMask m = 0;
    for (int e = 0; e < hex::kEdges; ++e) {
      const auto& c0 = hex::kCornerCoords[hex::kEdgeCorners[e][0]];
      if (measured_.count(CoarseEdge{hex::edge_axis(e), {c0[0], c0[1], c0[2]}})) m = static_cast<EdgeMask>(m | (1u << e));
    }
    r_.pattern = SplitPattern(m);
  }

  /// Parity: the quads on the block's sides, and the pattern's Figure A-1 count, even.
  void check_parity() {
    r_.parity_even = r_.block_boundary_quads % 2 == 0 && (!r_.faces_valid || r_.figure_quads % 2 == 0);
    if (r_.block_boundary_quads % 2 != 0)
      r_.reasons.push_back("odd number of boundary quads on the block's boundary (" +
                           std::to_string(r_.block_boundary_quads) + "): no hex mesh of the block has such a boundary");
    if (r_.faces_valid && r_.figure_quads % 2 != 0)
      r_.reasons.push_back("the measured pattern has an odd number of boundary quads under Figure A-1 (" +
                           std::to_string(r_.figure_quads) + "): no hex mesh can fill it");
  }

  /// A reason naming the edges split only in the mesh and only in the intended pattern,
  /// when the two differ.
  void compare_with_intended() {
    if (!intended_ || *intended_ == r_.measured_edges) return;
    const std::string measured_text = r_.pattern ? to_bits(*r_.pattern) : format_coarse_edges(r_.measured_edges);
    std::vector<CoarseEdge> only_mesh, only_intended;
    std::set_difference(r_.measured_edges.begin(), r_.measured_edges.end(), intended_->begin(), intended_->end(),
                        std::back_inserter(only_mesh));
    std::set_difference(intended_->begin(), intended_->end(), r_.measured_edges.begin(), r_.measured_edges.end(),
                        std::back_inserter(only_intended));
    const std::string intended_text = opt_.pattern ? to_bits(*opt_.pattern) : format_coarse_edges(*intended_);
    r_.reasons.push_back("measured pattern " + (measured_text.empty() ? std::string("(none)") : measured_text) +
                         " differs from the intended " + (intended_text.empty() ? std::string("(none)") : intended_text) +
                         " (split only in the mesh: " + (only_mesh.empty() ? "-" : format_coarse_edges(only_mesh)) +
                         "; only intended: " + (only_intended.empty() ? "-" : format_coarse_edges(only_intended)) + ")");
  }

  /// For one cell with valid faces: the library template of the same pattern class and
  /// the symmetry that maps it there (r.equivalent_to, r.symmetry, a note), or a note why
  /// none.
  void find_equivalent_template() {
    if (!one_cell_) {
      r_.notes.push_back("the library holds one-cell templates: no equivalence for a " + std::to_string(n_[0]) + "x" +
                         std::to_string(n_[1]) + "x" + std::to_string(n_[2]) + " block");
      return;
    }
    if (!r_.pattern || !r_.faces_valid) return;
    const std::span<const Template> lib = opt_.library ? *opt_.library : default_library();
    if (r_.pattern->mask == 0) {
      r_.notes.push_back("no edge is split: the pattern of an unrefined hex");
    } else if (const Template* t = find_template_for(lib, *r_.pattern)) {
      r_.equivalent_to = t->name;
      r_.symmetry = find_symmetry(t->pattern.mask, r_.pattern->mask);
      r_.notes.push_back("equivalent to library template " + t->name + (t->label.empty() ? "" : " (" + t->label + ")") +
                         " under cube symmetry " + std::to_string(r_.symmetry));
    } else {
      r_.notes.push_back("no library template has this pattern's class (canonical " + to_bits(canonical(*r_.pattern)) +
                         ")");
    }
  }

  const HexMesh& mesh_;
  const CheckOptions& opt_;
  const std::array<int, 3>& n_;
  const double tol_;
  const bool one_cell_;
  TemplateReport r_;
  std::optional<std::vector<CoarseEdge>> intended_;
  std::vector<std::string> intended_reasons_;
  std::vector<char> used_;
  BoundingBox bb_;
  std::vector<HalfFaceId> bfaces_;
  std::vector<Vec3> q_;                                       // vertices in block units
  std::unordered_map<std::uint64_t, std::uint32_t> lattice_;  // half-lattice key -> vertex
  std::vector<std::optional<std::uint64_t>> key_of_;
  std::map<std::pair<int, std::array<int, 3>>, std::vector<HalfFaceId>> buckets_;  // (side, cell) -> faces
  std::vector<int> side_of_hf_;
  std::set<CoarseEdge> measured_;
  std::set<std::uint32_t> off_lattice_;
};

}  // namespace

TemplateReport check_hand_template(const HexMesh& mesh, const CheckOptions& opt) {
  return HandTemplateCheck(mesh, opt).run();
}

TemplateReport check_hand_template(std::span<const Vec3> points, std::span<const HexCell> cells,
                                   const CheckOptions& options) {
  try {
    const HexMesh mesh(std::vector<Vec3>(points.begin(), points.end()), std::vector<HexCell>(cells.begin(), cells.end()));
    return check_hand_template(mesh, options);
  } catch (const TopologyError& e) {
    TemplateReport r;
    r.block = options.block;
    r.hexes = cells.size();
    r.vertices = points.size();
    r.reasons.push_back(std::string("the kernel refuses the cells: ") + e.what());
    try {
      r.conformity = check_cells(points, cells);
      r.notes.push_back("as raw cells: " + std::to_string(r.conformity.faces_over_shared) +
                        " face(s) used by three or more hexes, " + std::to_string(r.conformity.orientation_conflicts) +
                        " orientation conflict(s) between neighbours");
    } catch (const TopologyError&) {
      // Not hexes at all (an id out of range, a repeated node): the kernel's reason says so.
    }
    return r;
  }
}

TemplateReport check_hand_template_file(const std::string& path, const CheckOptions& options) {
  try {
    const AnyMesh in = read_any_mesh(path);
    TemplateReport r = check_hand_template(in.mesh, options);
    if (in.table && (in.table->flipped_hexes || in.table->flipped_globally))
      r.notes.push_back("node table: " + std::to_string(in.table->flipped_hexes) +
                        " hex(es) mirrored to agree with their neighbours" +
                        (in.table->flipped_globally ? ", then the whole mesh mirrored" : ""));
    return r;
  } catch (const TopologyError& e) {
    if (is_node_table_path(path)) {
      TemplateReport r;
      r.block = options.block;
      r.reasons.push_back(std::string("the kernel refuses the cells: ") + e.what());
      return r;
    }
    // Read the cells again without building them, so the report can count what the
    // kernel refused (over-shared faces, orientation conflicts) and name it.
    const RawMesh raw = read_raw_mesh(path);
    return check_hand_template(std::span<const Vec3>(raw.points), std::span<const HexCell>(raw.cells), options);
  }
}

}  // namespace hexdual::templates
