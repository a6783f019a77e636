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
// |scaled Jacobian| at or below this is a flat hex (a forced flat corner computes to a few
// ulps either side of 0).
constexpr double kFlat = 1e-12;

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

std::vector<HexId> forced_flat_hexes(const HexMesh& mesh, double tolerance) {
  std::vector<char> on_boundary(mesh.n_vertices(), 0);
  for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h)
    for (int f = 0; f < 6; ++f) {
      const HalfFaceId hf = half_face(HexId(h), f);
      if (mesh.is_boundary(hf))
        for (VertexId v : mesh.face_vertices(hf)) on_boundary[v.idx()] = 1;
    }
  std::vector<HexId> out;
  for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h) {
    const HexCell& c = mesh.cell(HexId(h));
    bool forced = false;
    for (int k = 0; k < 8 && !forced; ++k) {
      // The corner and its three neighbours in the hex, all boundary nodes in one axis plane.
      std::array<std::uint32_t, 4> q{c[static_cast<std::size_t>(k)], 0, 0, 0};
      for (int i = 0; i < 3; ++i) {
        const int e = hex::kCornerEdges[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)];
        const int o = hex::kEdgeCorners[static_cast<std::size_t>(e)][0] == k ? hex::kEdgeCorners[static_cast<std::size_t>(e)][1]
                                                                               : hex::kEdgeCorners[static_cast<std::size_t>(e)][0];
        q[static_cast<std::size_t>(i + 1)] = c[static_cast<std::size_t>(o)];
      }
      if (!std::all_of(q.begin(), q.end(), [&](std::uint32_t v) { return on_boundary[v] != 0; })) continue;
      for (int a = 0; a < 3 && !forced; ++a) {
        const double x = mesh.points()[q[0]][a];
        forced = std::all_of(q.begin(), q.end(), [&](std::uint32_t v) { return std::abs(mesh.points()[v][a] - x) <= tolerance; });
      }
    }
    if (forced) out.push_back(HexId(h));
  }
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
  for (double v : sj)
    if (!(v >= -kFlat) || v > 1.5) ++inverted;  // NaN, negative or degenerate (Verdict's 1e30)
  if (inverted) bad.push_back(std::to_string(inverted) + " hex(es) inverted or degenerate");
  // Boundary faces in axis planes at multiples of 1/2 block units: a block template meets
  // its neighbours on the coarse grid's (half) lattice planes.
  std::size_t off_plane = 0;
  for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h)
    for (int f = 0; f < 6; ++f) {
      const HalfFaceId hf = half_face(HexId(h), f);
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

BlockTemplate repeat_slab(const BlockTemplate& t, int axis, int lo, int hi, int copies) {
  if (axis < 0 || axis > 2 || lo >= hi || copies < 0)
    throw Error("repeat_slab: axis 0-2, lo < hi and copies >= 0 are required");
  const auto A = static_cast<std::size_t>(axis);
  const double width = hi - lo;
  constexpr double kTol = 1e-9;
  // Each hex's side of the slab: -1 below, 0 in it, +1 beyond.
  std::vector<int> side(t.hexes.size());
  for (std::size_t h = 0; h < t.hexes.size(); ++h) {
    double c = 0;
    for (auto v : t.hexes[h]) c += t.points[v][axis] * 0.125;
    side[h] = c < lo ? -1 : c > hi ? 1 : 0;
  }
  // The quads between the slab and each side, and the template's boundary nodes.
  std::map<std::array<std::uint32_t, 4>, std::vector<std::size_t>> faces;
  for (std::size_t h = 0; h < t.hexes.size(); ++h)
    for (int f = 0; f < hex::kFaces; ++f) {
      std::array<std::uint32_t, 4> q{};
      for (int i = 0; i < 4; ++i) q[static_cast<std::size_t>(i)] = t.hexes[h][static_cast<std::size_t>(hex::kFaceCorners[static_cast<std::size_t>(f)][static_cast<std::size_t>(i)])];
      std::sort(q.begin(), q.end());
      faces[q].push_back(h);
    }
  std::vector<char> outer(t.points.size(), 0);
  std::vector<std::array<std::uint32_t, 4>> near_q, far_q;  // slab faces toward lo and hi
  for (const auto& [q, hs] : faces) {
    if (hs.size() == 1)
      for (auto v : q) outer[v] = 1;
    if (hs.size() != 2) continue;
    const int a = side[hs[0]], b = side[hs[1]];
    if (std::min(a, b) == -1 && std::max(a, b) == 0) near_q.push_back(q);
    if (std::min(a, b) == 0 && std::max(a, b) == 1) far_q.push_back(q);
    if (std::min(a, b) == -1 && std::max(a, b) == 1) throw Error("repeat_slab: a hex below the slab touches one beyond it");
  }
  if (near_q.empty() || near_q.size() != far_q.size())
    throw Error("repeat_slab: the slab's two faces have " + std::to_string(near_q.size()) + " and " + std::to_string(far_q.size()) + " quads");
  std::set<std::uint32_t> near_n, far_n;
  for (const auto& q : near_q) near_n.insert(q.begin(), q.end());
  for (const auto& q : far_q) far_n.insert(q.begin(), q.end());
  // to_far: near-face node -> the far-face node it welds to. Outer nodes by position.
  std::map<std::uint32_t, std::uint32_t> to_far;
  for (auto v : near_n) {
    if (!outer[v]) continue;
    Vec3 want = t.points[v];
    want[axis] += width;
    for (auto w : far_n)
      if (outer[w] && std::abs(t.points[w].x - want.x) < kTol && std::abs(t.points[w].y - want.y) < kTol &&
          std::abs(t.points[w].z - want.z) < kTol)
        to_far[v] = w;
    if (!to_far.count(v)) throw Error("repeat_slab: node " + std::to_string(v) + " on the slab's near face has no partner on its far face");
  }
  // Inner nodes of the faces: by the outer nodes of the quads around them (near nodes
  // named by their partners, so that both faces speak of the same set).
  auto signature = [&](std::uint32_t v, const std::vector<std::array<std::uint32_t, 4>>& qs, bool near) {
    std::vector<std::uint32_t> sig;
    for (const auto& q : qs)
      if (std::find(q.begin(), q.end(), v) != q.end())
        for (auto w : q)
          if (outer[w]) sig.push_back(near ? to_far.at(w) : w);
    std::sort(sig.begin(), sig.end());
    sig.erase(std::unique(sig.begin(), sig.end()), sig.end());
    return sig;
  };
  std::map<std::vector<std::uint32_t>, std::uint32_t> far_inner;
  for (auto w : far_n)
    if (!outer[w] && !far_inner.emplace(signature(w, far_q, false), w).second)
      throw Error("repeat_slab: two inner nodes of the slab's far face look alike");
  for (auto v : near_n) {
    if (outer[v]) continue;
    const auto it = far_inner.find(signature(v, near_q, true));
    if (it == far_inner.end()) throw Error("repeat_slab: inner node " + std::to_string(v) + " of the slab's near face has no partner");
    to_far[v] = it->second;
  }
  std::set<std::array<std::uint32_t, 4>> far_set(far_q.begin(), far_q.end());
  for (const auto& q : near_q) {
    std::array<std::uint32_t, 4> m{};
    for (std::size_t i = 0; i < 4; ++i) m[i] = to_far.at(q[i]);
    std::sort(m.begin(), m.end());
    if (!far_set.count(m)) throw Error("repeat_slab: the slab's two faces are not the same quad mesh");
  }
  std::map<std::uint32_t, std::uint32_t> to_near;
  for (const auto& [v, w] : to_far) to_near[w] = v;

  BlockTemplate out;
  out.name = t.name;
  out.family = t.family;
  out.label = t.label;
  out.description = t.description;
  out.sources = t.sources;
  out.sources.push_back("slab " + std::to_string(lo) + "-" + std::to_string(hi) + " along " + "xyz"[axis] + " repeated " +
                        std::to_string(copies) + " times (repeat_slab)");
  out.block = t.block;
  out.block[A] += (copies - 1) * (hi - lo);
  out.cell = t.cell;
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
          if (near_n.count(v)) c[k] = j == 0 ? id(v, -1) : id(to_far.at(v), j - 1);
          else c[k] = id(v, j);
        }
        out.hexes.push_back(c);
      }
  for (std::size_t h = 0; h < t.hexes.size(); ++h)
    if (side[h] > 0) {
      HexCell c{};
      for (std::size_t k = 0; k < 8; ++k) {
        const std::uint32_t v = t.hexes[h][k];
        if (far_n.count(v)) c[k] = copies > 0 ? id(v, copies - 1) : id(to_near.at(v), -1);
        else c[k] = id(v, copies);
      }
      out.hexes.push_back(c);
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
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot write " + tmp);
    out << format_block_template(t);
    if (!out.flush()) throw Error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw Error("cannot rename " + tmp + " to " + path);
  }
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
