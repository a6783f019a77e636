// Block templates: parsing, writing, validation, the compiled-in list (block.hpp).
#include "hexdual/templates/block.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "hexdual/core/error.hpp"
#include "hexdual/core/output.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/dual/conformity.hpp"

namespace hexdual::templates {

namespace detail {
struct EmbeddedTemplate {
  const char* file;
  const char* text;
};
extern const EmbeddedTemplate kEmbeddedBlockTemplates[];
extern const std::size_t kEmbeddedBlockTemplateCount;
}  // namespace detail

namespace {

constexpr std::string_view kBlockHeader = "hexdual-block-template";
bool name_ok(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
  });
}

std::string trimmed(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

template <class T>
bool read_numbers(const std::string& text, std::vector<T>& out, std::size_t expect) {
  std::istringstream is(text);
  out.clear();
  std::string tok;
  while (is >> tok) {
    T v{};
    const auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (ec != std::errc() || p != tok.data() + tok.size()) return false;
    out.push_back(v);
  }
  return expect == 0 || out.size() == expect;
}

HexMesh scaled_mesh(const BlockTemplate& t, double s) {
  std::vector<Vec3> p(t.points.size());
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = t.points[i] * s;
  return HexMesh(std::move(p), t.hexes);
}

}  // namespace

std::vector<ForcedFlatCorner> forced_flat_corners(const HexMesh& mesh, double tolerance) {
  std::vector<char> on_boundary(mesh.n_vertices(), 0);
  for (const HexId h : mesh.hexes())
    for (int f = 0; f < 6; ++f) {
      const HalfFaceId hf = half_face(h, f);
      if (mesh.is_boundary(hf))
        for (VertexId v : mesh.face_vertices(hf)) on_boundary[v.idx()] = 1;
    }
  std::vector<ForcedFlatCorner> out;
  for (const HexId h : mesh.hexes()) {
    const HexCell& c = mesh.cell(h);
    for (int k = 0; k < 8; ++k) {
      // The corner and its three neighbours in the hex, all boundary nodes in one axis plane.
      std::array<std::uint32_t, 4> q{c[static_cast<std::size_t>(k)], 0, 0, 0};
      for (int i = 0; i < 3; ++i) q[static_cast<std::size_t>(i + 1)] = c[static_cast<std::size_t>(hex::corner_along(k, i))];
      if (!std::all_of(q.begin(), q.end(), [&](std::uint32_t v) { return on_boundary[v] != 0; })) continue;
      for (int a = 0; a < 3; ++a) {
        const double x = mesh.points()[q[0]][a];
        if (std::all_of(q.begin(), q.end(), [&](std::uint32_t v) { return std::abs(mesh.points()[v][a] - x) <= tolerance; })) {
          out.push_back({h, k, a});
          break;
        }
      }
    }
  }
  return out;
}

std::vector<HexId> forced_flat_hexes(const HexMesh& mesh, double tolerance) {
  std::vector<HexId> out;
  for (const ForcedFlatCorner& fc : forced_flat_corners(mesh, tolerance))
    if (out.empty() || out.back() != fc.hex) out.push_back(fc.hex);
  return out;
}

HexMesh BlockTemplate::mesh() const { return scaled_mesh(*this, 1.0); }
HexMesh BlockTemplate::table_mesh() const { return scaled_mesh(*this, cell); }

std::vector<std::string> check_block_template(const BlockTemplate& t) {
  std::vector<std::string> bad;
  for (int a = 0; a < 3; ++a)
    if (t.block[static_cast<std::size_t>(a)] < 1) bad.push_back("block dimension " + std::to_string(a) + " is below 1");
  if (!(t.cell > 0) || !std::isfinite(t.cell)) bad.push_back("cell must be a positive number");
  if (t.points.empty() || t.hexes.empty()) bad.push_back("no points or no hexes");
  if (!bad.empty()) return bad;
  constexpr double tol = 1e-9;
  for (std::size_t i = 0; i < t.points.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const double x = t.points[i][a];
      if (!std::isfinite(x) || x < -tol || x > t.block[static_cast<std::size_t>(a)] + tol) {
        bad.push_back("point " + std::to_string(i) + " is outside the block [0," + std::to_string(t.block[0]) + "]x[0," +
                      std::to_string(t.block[1]) + "]x[0," + std::to_string(t.block[2]) + "]");
        break;
      }
    }
  for (std::uint32_t k : t.known)
    if (k >= t.points.size()) bad.push_back("known point " + std::to_string(k) + " is out of range");
  std::vector<char> used(t.points.size(), 0);
  for (const HexCell& c : t.hexes)
    for (std::uint32_t v : c) {
      if (v >= t.points.size()) {
        bad.push_back("a hex uses point " + std::to_string(v) + ", out of range");
        return bad;
      }
      used[v] = 1;
    }
  for (std::size_t i = 0; i < used.size(); ++i)
    if (!used[i]) {
      bad.push_back("point " + std::to_string(i) + " is used by no hex");
      break;
    }
  if (!bad.empty()) return bad;
  HexMesh mesh;
  try {
    mesh = t.mesh();
  } catch (const Error& e) {
    bad.push_back(std::string("the kernel refuses the cells: ") + e.what());
    return bad;
  }
  const std::vector<double> sj = scaled_jacobians(mesh);
  std::size_t inverted = 0;
  for (double v : sj) {
    // Flat hexes are allowed here (see the header); inverted, zero-length and undefined ones are not.
    const HexValidity k = hex_validity(v);
    if (k == HexValidity::Inverted || k == HexValidity::Undefined || v >= kVerdictDblMax) ++inverted;
  }
  if (inverted) bad.push_back(std::to_string(inverted) + " hex(es) inverted or degenerate");
  // Boundary faces in axis planes at multiples of 1/2 block units: a block template meets
  // its neighbours on the coarse grid's (half) lattice planes.
  std::size_t off_plane = 0;
  for (const HexId h : mesh.hexes())
    for (int f = 0; f < 6; ++f) {
      const HalfFaceId hf = half_face(h, f);
      if (!mesh.is_boundary(hf)) continue;
      const auto fv = mesh.face_vertices(hf);
      bool in_plane = false;
      for (int a = 0; a < 3 && !in_plane; ++a) {
        const double x = mesh.point(fv[0])[a];
        const double half = std::round(2 * x) / 2;
        in_plane = std::abs(x - half) <= 1e-6 &&
                   std::all_of(fv.begin(), fv.end(), [&](VertexId v) { return std::abs(mesh.point(v)[a] - half) <= 1e-6; });
      }
      if (!in_plane) ++off_plane;
    }
  if (off_plane) bad.push_back(std::to_string(off_plane) + " boundary face(s) not in an axis plane at a multiple of 1/2");
  const ConformityReport cr = check_conformity(mesh, sj);
  if (cr.faces_over_shared || cr.orientation_conflicts) bad.push_back("faces over-shared or orientations in conflict");
  if (cr.nonmanifold_edges || cr.nonmanifold_vertices || cr.boundary_components != 1 || cr.boundary_euler != 2)
    bad.push_back("the boundary is not one closed 2-manifold with Euler characteristic 2 (components " +
                  std::to_string(cr.boundary_components) + ", Euler characteristic " + std::to_string(cr.boundary_euler) + ")");
  if (cr.hanging_nodes) bad.push_back(std::to_string(cr.hanging_nodes) + " hanging node(s)");
  return bad;
}

namespace {

using Quad = std::array<std::uint32_t, 4>;  // a hex face's corners, in cyclic order
constexpr double kTol = 1e-9;

Quad face_quad(const HexCell& h, int f) {
  Quad q{};
  for (std::size_t i = 0; i < 4; ++i) q[i] = h[static_cast<std::size_t>(hex::kFaceCorners[static_cast<std::size_t>(f)][i])];
  return q;
}
Quad sorted(Quad q) {
  std::sort(q.begin(), q.end());
  return q;
}

/// Every face of t's hexes once: by its sorted corners, one cyclic listing of them and the
/// hexes it belongs to (one: a boundary face, two: an inner one).
struct FaceUse {
  Quad cyclic{};
  std::vector<std::size_t> hexes;
};
std::map<Quad, FaceUse> face_uses(const BlockTemplate& t) {
  std::map<Quad, FaceUse> faces;
  for (std::size_t h = 0; h < t.hexes.size(); ++h)
    for (int f = 0; f < hex::kFaces; ++f) {
      const Quad q = face_quad(t.hexes[h], f);
      FaceUse& u = faces[sorted(q)];
      u.cyclic = q;
      u.hexes.push_back(h);
    }
  return faces;
}

/// The centroid of hex h of t (block units).
Vec3 centroid(const BlockTemplate& t, std::size_t h) {
  Vec3 c{};
  for (auto v : t.hexes[h]) c = c + t.points[v] * 0.125;
  return c;
}

/// Node-for-node map from face `a` (quads over points pa) onto face `b` (over pb), b being
/// a moved by `shift` along `axis`. The faces' perimeter nodes (on edges of one quad of the
/// face) are matched by position; every other node by the perimeter nodes of the quads
/// around it (named by their partners), which must tell it apart. Every quad of a must map
/// onto a quad of b. Throws Error (prefixed by `what`) when the faces differ.
std::map<std::uint32_t, std::uint32_t> match_faces(const std::vector<Vec3>& pa, const std::vector<Quad>& a, const std::vector<Vec3>& pb,
                                                   const std::vector<Quad>& b, int axis, double shift, const std::string& what) {
  if (a.empty() || a.size() != b.size())
    throw Error(what + ": the faces to weld have " + std::to_string(a.size()) + " and " + std::to_string(b.size()) + " quads");
  auto perimeter = [](const std::vector<Quad>& qs) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
    for (const Quad& q : qs)
      for (std::size_t i = 0; i < 4; ++i) ++edges[std::minmax(q[i], q[(i + 1) % 4])];
    std::set<std::uint32_t> out;
    for (const auto& [e, n] : edges)
      if (n == 1) out.insert({e.first, e.second});
    return out;
  };
  const std::set<std::uint32_t> rim_a = perimeter(a), rim_b = perimeter(b);
  std::map<std::uint32_t, std::uint32_t> to_b;
  for (auto v : rim_a) {
    Vec3 want = pa[v];
    want[axis] += shift;
    for (auto w : rim_b)
      if (std::abs(pb[w].x - want.x) < kTol && std::abs(pb[w].y - want.y) < kTol && std::abs(pb[w].z - want.z) < kTol) to_b[v] = w;
    if (!to_b.count(v)) throw Error(what + ": node " + std::to_string(v) + " on the rim of one face has no partner on the other");
  }
  auto signature = [&](std::uint32_t v, const std::vector<Quad>& qs, const std::set<std::uint32_t>& rim, bool side_a) {
    std::vector<std::uint32_t> sig;
    for (const Quad& q : qs)
      if (std::find(q.begin(), q.end(), v) != q.end())
        for (auto w : q)
          if (rim.count(w)) sig.push_back(side_a ? to_b.at(w) : w);
    std::sort(sig.begin(), sig.end());
    sig.erase(std::unique(sig.begin(), sig.end()), sig.end());
    return sig;
  };
  std::set<std::uint32_t> nodes_a, nodes_b;
  for (const Quad& q : a) nodes_a.insert(q.begin(), q.end());
  for (const Quad& q : b) nodes_b.insert(q.begin(), q.end());
  std::map<std::vector<std::uint32_t>, std::uint32_t> inner_b;
  for (auto w : nodes_b)
    if (!rim_b.count(w) && !inner_b.emplace(signature(w, b, rim_b, false), w).second)
      throw Error(what + ": two inner nodes of a face look alike");
  for (auto v : nodes_a) {
    if (rim_a.count(v)) continue;
    const auto it = inner_b.find(signature(v, a, rim_a, true));
    if (it == inner_b.end()) throw Error(what + ": inner node " + std::to_string(v) + " of one face has no partner on the other");
    to_b[v] = it->second;
  }
  std::set<Quad> set_b;
  for (const Quad& q : b) set_b.insert(sorted(q));
  for (const Quad& q : a) {
    Quad m{};
    for (std::size_t i = 0; i < 4; ++i) m[i] = to_b.at(q[i]);
    if (!set_b.count(sorted(m))) throw Error(what + ": the two faces are not the same quad mesh");
  }
  return to_b;
}

/// The boundary quads of t whose corners all lie near the plane x_axis = at (within a
/// quarter of a coarse cell: a face cut out of a template's inside need not be flat, and
/// a quad on a face across the plane reaches at least half a cell away).
std::vector<Quad> plane_face(const BlockTemplate& t, int axis, double at) {
  std::vector<Quad> out;
  for (const auto& [key, use] : face_uses(t)) {
    if (use.hexes.size() != 1) continue;
    bool on = true;
    for (auto v : use.cyclic) on = on && std::abs(t.points[v][axis] - at) < 0.25;
    if (on) out.push_back(use.cyclic);
  }
  return out;
}

BlockTemplate header_of(const BlockTemplate& t, const std::string& source) {
  BlockTemplate out;
  out.name = t.name;
  out.family = t.family;
  out.label = t.label;
  out.description = t.description;
  out.sources = t.sources;
  out.sources.push_back(source);
  out.block = t.block;
  out.cell = t.cell;
  return out;
}

}  // namespace

BlockTemplate repeat_slab(const BlockTemplate& t, int axis, int lo, int hi, int copies) {
  if (axis < 0 || axis > 2 || lo >= hi || copies < 0)
    throw Error("repeat_slab: axis 0-2, lo < hi and copies >= 0 are required");
  const auto A = static_cast<std::size_t>(axis);
  const double width = hi - lo;
  // Each hex's side of the slab: -1 below, 0 in it, +1 beyond.
  std::vector<int> side(t.hexes.size());
  for (std::size_t h = 0; h < t.hexes.size(); ++h) {
    const double c = centroid(t, h)[axis];
    side[h] = c < lo ? -1 : c > hi ? 1 : 0;
  }
  // The quads between the slab and each side.
  std::vector<Quad> near_q, far_q;  // the slab's faces toward lo and toward hi
  for (const auto& [key, use] : face_uses(t)) {
    const auto& hs = use.hexes;
    if (hs.size() != 2) continue;
    const int a = std::min(side[hs[0]], side[hs[1]]), b = std::max(side[hs[0]], side[hs[1]]);
    if (a == -1 && b == 0) near_q.push_back(use.cyclic);
    if (a == 0 && b == 1) far_q.push_back(use.cyclic);
    if (a == -1 && b == 1) throw Error("repeat_slab: a hex below the slab touches one beyond it");
  }
  const std::map<std::uint32_t, std::uint32_t> to_far = match_faces(t.points, near_q, t.points, far_q, axis, width, "repeat_slab");
  std::map<std::uint32_t, std::uint32_t> to_near;
  for (const auto& [v, w] : to_far) to_near[w] = v;

  BlockTemplate out = header_of(t, "slab " + std::to_string(lo) + "-" + std::to_string(hi) + " along " + "xyz"[axis] + " repeated " +
                                       std::to_string(copies) + " times (repeat_slab)");
  out.block[A] += (copies - 1) * (hi - lo);
  // (point, copy) -> new id; copy -1: below the slab, `copies`: beyond it.
  std::map<std::pair<std::uint32_t, int>, std::uint32_t> ids;
  auto id = [&](std::uint32_t v, int copy) {
    const auto [it, fresh] = ids.emplace(std::pair{v, copy}, static_cast<std::uint32_t>(out.points.size()));
    if (fresh) {
      Vec3 p = t.points[v];
      if (copy >= 0) p[axis] += width * std::min(copy, copies - 1);  // beyond: after the last copy (or -1: none)
      out.points.push_back(p);
    }
    return it->second;
  };
  for (std::size_t h = 0; h < t.hexes.size(); ++h)
    if (side[h] < 0) {
      HexCell c{};
      for (std::size_t k = 0; k < 8; ++k) c[k] = id(t.hexes[h][k], -1);
      out.hexes.push_back(c);
    }
  for (int j = 0; j < copies; ++j)
    for (std::size_t h = 0; h < t.hexes.size(); ++h)
      if (side[h] == 0) {
        HexCell c{};
        for (std::size_t k = 0; k < 8; ++k) {
          const std::uint32_t v = t.hexes[h][k];
          if (to_far.count(v)) c[k] = j == 0 ? id(v, -1) : id(to_far.at(v), j - 1);
          else c[k] = id(v, j);
        }
        out.hexes.push_back(c);
      }
  for (std::size_t h = 0; h < t.hexes.size(); ++h)
    if (side[h] > 0) {
      HexCell c{};
      for (std::size_t k = 0; k < 8; ++k) {
        const std::uint32_t v = t.hexes[h][k];
        if (to_near.count(v) && copies > 0) {
          c[k] = id(v, copies - 1);
        } else if (to_near.count(v)) {
          // No copy: the face where the part beyond meets the part below takes the part
          // beyond's positions (moved by the slab's width), as a copy's far face would.
          c[k] = id(to_near.at(v), -1);
          Vec3 p = t.points[v];
          p[axis] -= width;
          out.points[c[k]] = p;
        } else {
          c[k] = id(v, copies);
        }
      }
      out.hexes.push_back(c);
    }
  return out;
}

BlockTemplate extract_block(const BlockTemplate& t, std::array<int, 3> lo, std::array<int, 3> hi) {
  for (std::size_t a = 0; a < 3; ++a)
    if (lo[a] >= hi[a]) throw Error("extract_block: an empty box");
  BlockTemplate out = header_of(t, "the hexes in " + std::to_string(lo[0]) + "-" + std::to_string(hi[0]) + "," + std::to_string(lo[1]) + "-" +
                                       std::to_string(hi[1]) + "," + std::to_string(lo[2]) + "-" + std::to_string(hi[2]) + " (extract_block)");
  for (std::size_t a = 0; a < 3; ++a) out.block[a] = hi[a] - lo[a];
  // Per hex: -1 inside the box, else the plane it lies beyond (2 * axis + 0 below, + 1 above).
  std::vector<int> beyond(t.hexes.size(), -1);
  for (std::size_t h = 0; h < t.hexes.size(); ++h) {
    const Vec3 c = centroid(t, h);
    for (int a = 0; a < 3 && beyond[h] < 0; ++a) {
      if (c[a] < lo[static_cast<std::size_t>(a)]) beyond[h] = 2 * a;
      if (c[a] > hi[static_cast<std::size_t>(a)]) beyond[h] = 2 * a + 1;
    }
  }
  std::map<std::uint32_t, std::uint32_t> ids;
  for (std::size_t h = 0; h < t.hexes.size(); ++h) {
    if (beyond[h] >= 0) continue;
    HexCell n{};
    for (std::size_t k = 0; k < 8; ++k) {
      const auto [it, fresh] = ids.emplace(t.hexes[h][k], static_cast<std::uint32_t>(out.points.size()));
      if (fresh) out.points.push_back(t.points[t.hexes[h][k]] - Vec3{double(lo[0]), double(lo[1]), double(lo[2])});
      n[k] = it->second;
    }
    out.hexes.push_back(n);
  }
  if (out.hexes.empty()) throw Error("extract_block: no hex of '" + t.name + "' lies in the box");
  // A face the box cuts through t's inside (between a hex in it and one beyond a plane)
  // need not be flat: its nodes go onto that plane (they lie within a few hundredths of
  // it in the three-concave template).
  for (const auto& [q, use] : face_uses(t)) {
    const auto& hs = use.hexes;
    if (hs.size() != 2 || (beyond[hs[0]] < 0) == (beyond[hs[1]] < 0)) continue;
    const int plane = std::max(beyond[hs[0]], beyond[hs[1]]);
    const int a = plane / 2;
    const double at = plane % 2 == 0 ? 0.0 : double(out.block[static_cast<std::size_t>(a)]);
    for (auto v : q) out.points[ids.at(v)][a] = at;
  }
  return out;
}

BlockTemplate mirror_block(const BlockTemplate& t, int axis) {
  if (axis < 0 || axis > 2) throw Error("mirror_block: axis 0-2 is required");
  BlockTemplate out = header_of(t, std::string("mirrored along ") + "xyz"[axis] + " (mirror_block)");
  out.points = t.points;
  for (Vec3& p : out.points) p[axis] = t.block[static_cast<std::size_t>(axis)] - p[axis];
  // A reflection turns a hex inside out; listing its top face first turns it back.
  for (const HexCell& h : t.hexes) out.hexes.push_back({h[4], h[5], h[6], h[7], h[0], h[1], h[2], h[3]});
  return out;
}

BlockTemplate glue_blocks(const BlockTemplate& a, const BlockTemplate& b, int axis) {
  if (axis < 0 || axis > 2) throw Error("glue_blocks: axis 0-2 is required");
  const auto A = static_cast<std::size_t>(axis);
  for (std::size_t o = 0; o < 3; ++o)
    if (o != A && a.block[o] != b.block[o]) throw Error("glue_blocks: the blocks differ across the axis");
  const double at = a.block[A];
  const std::map<std::uint32_t, std::uint32_t> b_to_a =
      match_faces(b.points, plane_face(b, axis, 0.0), a.points, plane_face(a, axis, at), axis, at, "glue_blocks");
  BlockTemplate out = header_of(a, "'" + b.name + "' glued on along " + "xyz"[axis] + " (glue_blocks)");
  out.block[A] += b.block[A];
  out.points = a.points;
  out.hexes = a.hexes;
  std::vector<std::uint32_t> id(b.points.size());
  for (std::uint32_t v = 0; v < b.points.size(); ++v) {
    if (const auto it = b_to_a.find(v); it != b_to_a.end()) {
      id[v] = it->second;
      continue;
    }
    id[v] = static_cast<std::uint32_t>(out.points.size());
    Vec3 p = b.points[v];
    p[axis] += at;
    out.points.push_back(p);
  }
  for (const HexCell& h : b.hexes) {
    HexCell n{};
    for (std::size_t k = 0; k < 8; ++k) n[k] = id[h[k]];
    out.hexes.push_back(n);
  }
  return out;
}

BlockTemplate parse_block_template(std::string_view text, const std::string& source) {
  BlockTemplate t;
  std::istringstream in{std::string(text)};
  std::string raw, line;
  std::size_t line_no = 0, hexes_line = 0;
  bool header = false;
  std::set<std::string> seen;
  auto fail = [&](const std::string& msg) { throw ParseError(source, line_no, msg); };
  auto next = [&](std::string& out) {
    while (std::getline(in, raw)) {
      ++line_no;
      const auto hash = raw.find('#');
      out = trimmed(hash == std::string::npos ? raw : raw.substr(0, hash));
      if (!out.empty()) return true;
    }
    return false;
  };
  std::vector<long long> ints;
  std::vector<double> reals;
  while (next(line)) {
    const auto sp = line.find_first_of(" \t");
    const std::string key = line.substr(0, sp);
    const std::string rest = sp == std::string::npos ? std::string() : trimmed(line.substr(sp));
    if (!header) {
      if (key != kBlockHeader) fail("not a hexdual block template: the first line must be 'hexdual-block-template 1'");
      if (!read_numbers(rest, ints, 1) || ints[0] != kBlockTemplateFormatVersion)
        fail("block template format version '" + rest + "' is not supported (this is version 1)");
      header = true;
      continue;
    }
    if (key != "source" && !seen.insert(key).second) fail("'" + key + "' given twice");
    if (key == "name" || key == "family") {
      if (!name_ok(rest)) fail(key + " '" + rest + "' must be letters, digits, '-' or '_'");
      (key == "name" ? t.name : t.family) = rest;
    } else if (key == "label") {
      t.label = rest;
    } else if (key == "description") {
      t.description = rest;
    } else if (key == "source") {
      t.sources.push_back(rest);
    } else if (key == "block") {
      if (!read_numbers(rest, ints, 3) || *std::min_element(ints.begin(), ints.end()) < 1 ||
          *std::max_element(ints.begin(), ints.end()) > 1000)
        fail("'block' needs three integers in 1..1000");
      t.block = {static_cast<int>(ints[0]), static_cast<int>(ints[1]), static_cast<int>(ints[2])};
    } else if (key == "cell") {
      if (!read_numbers(rest, reals, 1) || !(reals[0] > 0) || !std::isfinite(reals[0])) fail("'cell' needs one positive number");
      t.cell = reals[0];
    } else if (key == "known") {
      if (!read_numbers(rest, ints, 0)) fail("'known' takes point ids");
      for (long long v : ints) {
        if (v < 0) fail("'known': negative point id");
        t.known.push_back(static_cast<std::uint32_t>(v));
      }
      if (!std::is_sorted(t.known.begin(), t.known.end())) fail("'known' ids must be ascending");
    } else if (key == "points") {
      if (!read_numbers(rest, ints, 1) || ints[0] < 1 || ints[0] > 1'000'000) fail("'points' needs a count in 1..1000000");
      const auto n = static_cast<std::size_t>(ints[0]);
      for (std::size_t i = 0; i < n; ++i) {
        if (!next(line)) fail("end of file after " + std::to_string(i) + " of " + std::to_string(n) + " points");
        if (!read_numbers(line, reals, 3)) fail("point " + std::to_string(i) + ": expected 3 numbers");
        t.points.push_back({reals[0], reals[1], reals[2]});
      }
    } else if (key == "hexes") {
      if (t.points.empty()) fail("'points' must come before 'hexes'");
      if (!read_numbers(rest, ints, 1) || ints[0] < 1 || ints[0] > 1'000'000) fail("'hexes' needs a count in 1..1000000");
      hexes_line = line_no;
      const auto n = static_cast<std::size_t>(ints[0]);
      for (std::size_t i = 0; i < n; ++i) {
        if (!next(line)) fail("end of file after " + std::to_string(i) + " of " + std::to_string(n) + " hexes");
        if (!read_numbers(line, ints, 8)) fail("hex " + std::to_string(i) + ": expected 8 point ids");
        HexCell c{};
        for (std::size_t k = 0; k < 8; ++k) {
          if (ints[k] < 0 || static_cast<std::size_t>(ints[k]) >= t.points.size())
            fail("hex " + std::to_string(i) + ": point id " + std::to_string(ints[k]) + " out of range");
          c[k] = static_cast<std::uint32_t>(ints[k]);
        }
        t.hexes.push_back(c);
      }
    } else {
      fail("unknown item '" + key + "'");
    }
  }
  if (!header) throw ParseError(source, 0, "empty file: not a hexdual block template");
  for (const char* need : {"name", "family", "block", "cell", "points", "hexes"})
    if (!seen.count(need)) throw ParseError(source, line_no, std::string("missing '") + need + "'");
  const auto problems = check_block_template(t);
  if (!problems.empty())
    throw ParseError(source, hexes_line, "block template '" + t.name + "': " + problems.front() +
                     (problems.size() > 1 ? " (and " + std::to_string(problems.size() - 1) + " more)" : ""));
  return t;
}

BlockTemplate load_block_template(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, "cannot open block template file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_block_template(ss.str(), path);
}

std::string format_block_template(const BlockTemplate& t) {
  std::ostringstream os;
  os << kBlockHeader << ' ' << kBlockTemplateFormatVersion << '\n';
  os << "name " << t.name << '\n' << "family " << t.family << '\n';
  if (!t.label.empty()) os << "label " << t.label << '\n';
  if (!t.description.empty()) os << "description " << t.description << '\n';
  for (const auto& s : t.sources) os << "source " << s << '\n';
  os << "block " << t.block[0] << ' ' << t.block[1] << ' ' << t.block[2] << '\n';
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.17g", t.cell);
  os << "cell " << buf << '\n';
  if (!t.known.empty()) {
    os << "known";
    for (std::uint32_t k : t.known) os << ' ' << k;
    os << '\n';
  }
  os << "points " << t.points.size() << '\n';
  for (const Vec3& p : t.points) {
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", p.x, p.y, p.z);
    os << buf << '\n';
  }
  os << "hexes " << t.hexes.size() << '\n';
  for (const HexCell& c : t.hexes) {
    for (std::size_t k = 0; k < 8; ++k) os << (k ? " " : "") << c[k];
    os << '\n';
  }
  return os.str();
}

void save_block_template(const BlockTemplate& t, const std::string& path) {
  // hexdual/core/output.hpp: a temporary file renamed into place, links followed, FIFOs
  // and devices written directly, the temporary removed on SIGINT / SIGTERM.
  write_output_file(path, format_block_template(t));
}

std::vector<BlockTemplate> load_block_library(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<BlockTemplate> out;
  if (!fs::is_directory(dir, ec)) return out;
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == ".tmpl") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    BlockTemplate t = load_block_template(f);
    for (const BlockTemplate& o : out)
      if (o.name == t.name) throw Error(f + ": block template name '" + t.name + "' is used twice in " + dir);
    out.push_back(std::move(t));
  }
  return out;
}

std::span<const BlockTemplate> block_library() {
  static std::once_flag once;
  static std::vector<BlockTemplate> lib;
  std::call_once(once, [] {
    const char* env = std::getenv("HEXDUAL_TEMPLATE_DIR");
    if (env && *env) {
      lib = load_block_library(std::string(env) + "/blocks");
      return;
    }
    for (std::size_t i = 0; i < detail::kEmbeddedBlockTemplateCount; ++i) {
      const auto& e = detail::kEmbeddedBlockTemplates[i];
      lib.push_back(parse_block_template(e.text, std::string("templates/data/blocks/") + e.file + " (compiled in)"));
    }
  });
  return lib;
}

const BlockTemplate* find_block_template(std::span<const BlockTemplate> library, const std::string& name) {
  for (const BlockTemplate& t : library)
    if (t.name == name) return &t;
  return nullptr;
}

}  // namespace hexdual::templates
