// Template files: parsing, writing, validation; instantiation and welding.
#include "hexdual/templates/template.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "hexdual/core/error.hpp"
#include "hexdual/core/output.hpp"
#include "hexdual/core/quality.hpp"

namespace hexdual::templates {

namespace {

constexpr std::string_view kHeader = "hexdual-template";

LatticePoint lattice_corner(int c, int lattice) {
  return {hex::kCornerCoords[c][0] * lattice, hex::kCornerCoords[c][1] * lattice, hex::kCornerCoords[c][2] * lattice};
}

// A boundary quad as the sorted set of its 4 lattice points: the same quad in two
// meshes compares equal whatever its node numbering and starting corner.
using QuadKey = std::array<LatticePoint, 4>;
QuadKey quad_key(std::array<LatticePoint, 4> q) {
  std::sort(q.begin(), q.end());
  return q;
}

LatticePoint mid(const LatticePoint& a, const LatticePoint& b) {
  return {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
}

// The quads of Figure A-1's 2-D template for face f under mask m, on a lattice of even
// step: corners P_i, edge midpoints M_i (edge i joins P_i and P_i+1), centre C.
std::vector<QuadKey> reference_face_quads(EdgeMask m, int f, int lattice) {
  std::array<LatticePoint, 4> P{}, M{};
  for (int i = 0; i < 4; ++i) P[static_cast<std::size_t>(i)] = lattice_corner(hex::kFaceCorners[f][static_cast<std::size_t>(i)], lattice);
  for (int i = 0; i < 4; ++i) M[static_cast<std::size_t>(i)] = mid(P[static_cast<std::size_t>(i)], P[static_cast<std::size_t>((i + 1) % 4)]);
  const LatticePoint C = mid(P[0], P[2]);
  auto p = [&](int i) { return P[static_cast<std::size_t>(((i % 4) + 4) % 4)]; };
  auto mm = [&](int i) { return M[static_cast<std::size_t>(((i % 4) + 4) % 4)]; };
  auto split = [&](int i) { return is_split(m, hex::kFaceEdges[f][static_cast<std::size_t>(((i % 4) + 4) % 4)]); };
  std::vector<QuadKey> out;
  switch (face_pattern(m, f)) {
    case FacePattern::None: out.push_back(quad_key({p(0), p(1), p(2), p(3)})); break;
    case FacePattern::Opposite: {
      const int i = split(0) ? 0 : 1;  // edges i and i+2 split
      out.push_back(quad_key({p(i), mm(i), mm(i + 2), p(i + 3)}));
      out.push_back(quad_key({mm(i), p(i + 1), p(i + 2), mm(i + 2)}));
      break;
    }
    case FacePattern::Adjacent: {
      int i = 0;  // edges i and i+1 split; they share corner P_i+1
      while (!(split(i) && split(i + 1))) ++i;
      out.push_back(quad_key({p(i + 1), mm(i + 1), C, mm(i)}));
      out.push_back(quad_key({mm(i + 1), p(i + 2), p(i + 3), C}));
      out.push_back(quad_key({C, p(i + 3), p(i), mm(i)}));
      break;
    }
    case FacePattern::All:
      for (int i = 0; i < 4; ++i) out.push_back(quad_key({p(i), mm(i), C, mm(i - 1)}));
      break;
    case FacePattern::Invalid: break;
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Edge subdivision of a family: 2 for 2-refinement, 3 for 3-refinement, 0 if free.
int refinement_ratio(const std::string& family) {
  if (family == "2-refinement") return 2;
  if (family == "3-refinement") return 3;
  return 0;
}

bool valid_name(std::string_view s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
  });
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

// Reads whitespace-separated integers; false if the line has anything else or a count mismatch.
bool read_ints(const std::string& text, std::vector<long long>& out, std::size_t expect) {
  std::istringstream is(text);
  out.clear();
  std::string tok;
  while (is >> tok) {
    char* end = nullptr;
    const long long v = std::strtoll(tok.c_str(), &end, 10);
    if (tok.empty() || *end != '\0') return false;
    out.push_back(v);
  }
  return expect == 0 || out.size() == expect;
}

}  // namespace

Vec3 Template::point(std::size_t i) const {
  const double d = static_cast<double>(lattice);
  return {points[i][0] / d, points[i][1] / d, points[i][2] / d};
}

std::vector<Vec3> Template::unit_points() const {
  std::vector<Vec3> out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) out[i] = point(i);
  return out;
}

HexMesh Template::mesh() const { return HexMesh(unit_points(), hexes); }

SplitPattern measured_pattern(const Template& t) {
  EdgeMask m = 0;
  for (const LatticePoint& q : t.points) {
    // On edge e: the two coordinates other than the edge's axis are at 0 or lattice and
    // the axis coordinate strictly between.
    int on_side = 0, inner_axis = -1;
    for (int a = 0; a < 3; ++a) {
      if (q[static_cast<std::size_t>(a)] == 0 || q[static_cast<std::size_t>(a)] == t.lattice) ++on_side;
      else inner_axis = a;
    }
    if (on_side != 2 || inner_axis < 0) continue;
    int c[3];
    for (int a = 0; a < 3; ++a) c[a] = (a == inner_axis) ? 0 : (q[static_cast<std::size_t>(a)] == 0 ? 0 : 1);
    const int lo = hex::corner_at(c[0], c[1], c[2]);
    const int e = hex::kCornerEdges[lo][inner_axis];
    m = static_cast<EdgeMask>(m | (1u << e));
  }
  return SplitPattern(m);
}

namespace {

using Problems = std::vector<std::string>;

/// The points and hexes as lists: a lattice of 1..64, points in the cube and distinct,
/// hex corners among the points, every point used. False when a later check cannot run.
bool check_lists(const Template& t, Problems& bad) {
  auto problem = [&](std::string s) { bad.push_back(std::move(s)); };
  if (t.lattice < 1 || t.lattice > 64) {
    problem("lattice " + std::to_string(t.lattice) + " is not in 1..64");
    return false;
  }
  if (t.points.empty() || t.hexes.empty()) {
    problem("a template needs points and hexes");
    return false;
  }
  std::map<LatticePoint, std::size_t> seen;
  for (std::size_t i = 0; i < t.points.size(); ++i) {
    for (int a = 0; a < 3; ++a)
      if (t.points[i][static_cast<std::size_t>(a)] < 0 || t.points[i][static_cast<std::size_t>(a)] > t.lattice) {
        problem("point " + std::to_string(i) + " is outside the cube [0," + std::to_string(t.lattice) + "]^3");
        return false;
      }
    auto [it, fresh] = seen.emplace(t.points[i], i);
    if (!fresh) problem("points " + std::to_string(it->second) + " and " + std::to_string(i) + " coincide");
  }
  std::vector<char> used(t.points.size(), 0);
  for (std::size_t h = 0; h < t.hexes.size(); ++h)
    for (auto v : t.hexes[h]) {
      if (v >= t.points.size()) {
        problem("hex " + std::to_string(h) + " refers to point " + std::to_string(v) + " of " + std::to_string(t.points.size()));
        return false;
      }
      used[v] = 1;
    }
  for (std::size_t i = 0; i < used.size(); ++i)
    if (!used[i]) problem("point " + std::to_string(i) + " is used by no hex");
  return bad.empty();
}

/// Every hex valid (positive volume, scaled Jacobian above the flat tolerance), the
/// volumes summing to the cube's 1.
void check_hex_volumes(const HexMesh& mesh, Problems& bad) {
  auto problem = [&](std::string s) { bad.push_back(std::move(s)); };
  double volume = 0;
  for (const HexId h : mesh.hexes()) {
    const HexPoints hp = mesh.hex_points(h);
    const double v = hex_volume(hp);
    volume += v;
    // A corner with a non-positive Jacobian (e.g. three collinear nodes of a face) is as
    // unusable as an inverted hex.
    const double sj = scaled_jacobian(hp);
    if (!(v > 0) || !is_valid_hex(sj))
      problem("hex " + std::to_string(h.idx()) + " is inverted or degenerate (volume " + std::to_string(v) +
              ", scaled Jacobian " + std::to_string(sj) + ")");
  }
  if (std::fabs(volume - 1.0) > 1e-9) problem("the hexes' volume is " + std::to_string(volume) + ", not the cube's 1");

}

/// Every boundary face on one face of the cube, the quads of each cube face covering it
/// (exact on the lattice); returns each cube face's quads.
std::array<std::vector<QuadKey>, 6> check_boundary_faces(const Template& t, const HexMesh& mesh, Problems& bad) {
  auto problem = [&](std::string s) { bad.push_back(std::move(s)); };
  // Boundary faces: each on one face of the cube; per cube face, the quads found.
  std::array<std::vector<QuadKey>, 6> on_face;
  std::array<long long, 6> twice_area{};
  for (std::size_t hf = 0; hf < mesh.n_half_faces(); ++hf) {
    const HalfFaceId id(static_cast<std::uint32_t>(hf));
    if (!mesh.is_boundary(id)) continue;
    const auto fv = mesh.face_vertices(id);
    std::array<LatticePoint, 4> q{};
    for (int i = 0; i < 4; ++i) q[static_cast<std::size_t>(i)] = t.points[fv[static_cast<std::size_t>(i)].idx()];
    int face = -1;
    for (int f = 0; f < hex::kFaces && face < 0; ++f) {
      const int a = hex::face_axis(f), side = hex::face_side(f) * t.lattice;
      if (std::all_of(q.begin(), q.end(), [&](const LatticePoint& p) { return p[static_cast<std::size_t>(a)] == side; }))
        face = f;
    }
    if (face < 0) {
      problem("boundary face " + std::to_string(hf % 6) + " of hex " + std::to_string(hf / 6) +
              " is not on the cube's boundary (a hole or an unfilled part of the cube)");
      continue;
    }
    const int u = (hex::face_axis(face) + 1) % 3, v = (hex::face_axis(face) + 2) % 3;
    long long twice = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      const auto& p0 = q[i];
      const auto& p1 = q[(i + 1) % 4];
      twice += static_cast<long long>(p0[static_cast<std::size_t>(u)]) * p1[static_cast<std::size_t>(v)] -
               static_cast<long long>(p1[static_cast<std::size_t>(u)]) * p0[static_cast<std::size_t>(v)];
    }
    twice_area[static_cast<std::size_t>(face)] += std::llabs(twice);
    on_face[static_cast<std::size_t>(face)].push_back(quad_key(q));
  }
  // Covering: on each cube face the quads' areas add up to the face (exact on the
  // lattice: 2 * area of a planar quad by the shoelace formula in the face's plane).
  for (int f = 0; f < hex::kFaces; ++f) {
    const long long expect = 2LL * t.lattice * t.lattice;
    if (twice_area[static_cast<std::size_t>(f)] != expect)
      problem("the boundary quads on cube face " + std::to_string(f) + " cover " +
              std::to_string(twice_area[static_cast<std::size_t>(f)]) + "/" + std::to_string(expect) + " of it");
  }

  return on_face;
}

/// Each refined edge subdivided uniformly into the family's ratio (2-refinement: at its
/// midpoint; 3-refinement: at its thirds) and nowhere else, so that neighbours meet node
/// to node. Other families only need their nodes on the lattice.
void check_edge_subdivision(const Template& t, Problems& bad) {
  auto problem = [&](std::string s) { bad.push_back(std::move(s)); };
  const int ratio = refinement_ratio(t.family);
  if (ratio > 0) {
    if (t.lattice % ratio != 0) {
      problem("family " + t.family + " needs a lattice divisible by " + std::to_string(ratio));
    } else {
      std::map<int, std::set<int>> on_edge;  // edge -> lattice positions of its inner nodes
      for (const LatticePoint& q : t.points) {
        Template one;
        one.lattice = t.lattice;
        one.points = {q};
        const SplitPattern m = measured_pattern(one);
        for (int e = 0; e < hex::kEdges; ++e)
          if (m.split(e)) on_edge[e].insert(q[static_cast<std::size_t>(hex::edge_axis(e))]);
      }
      for (const auto& [e, positions] : on_edge) {
        std::set<int> expect;
        for (int k = 1; k < ratio; ++k) expect.insert(k * t.lattice / ratio);
        if (positions != expect)
          problem("edge " + std::to_string(e) + " is not split into " + std::to_string(ratio) +
                  " equal parts as family " + t.family + " requires");
      }
    }
  }

}

/// A 2-refinement template: on the half lattice, its pattern's faces valid (0, 2 or 4
/// split edges), of even parity, each cube face subdivided as Figure A-1.
void check_two_refinement(const Template& t, const std::array<std::vector<QuadKey>, 6>& on_face, Problems& bad) {
  auto problem = [&](std::string s) { bad.push_back(std::move(s)); };
  if (t.family == "2-refinement") {
    if (t.lattice != 2) problem("a 2-refinement template lives on the half lattice (lattice 2)");
    if (!t.pattern.faces_valid()) {
      for (int f = 0; f < hex::kFaces; ++f)
        if (t.pattern.face(f) == FacePattern::Invalid)
          problem("face " + std::to_string(f) + " has 1 or 3 split edges: not a 2-D 2-refinement pattern");
    } else if (!t.pattern.even_parity()) {
      problem("the pattern has an odd number of boundary quads (" + std::to_string(t.pattern.boundary_quads()) +
              "): no hex mesh of the cube has it");
    } else if (t.lattice == 2) {
      for (int f = 0; f < hex::kFaces; ++f) {
        auto got = on_face[static_cast<std::size_t>(f)];
        std::sort(got.begin(), got.end());
        if (got != reference_face_quads(t.pattern.mask, f, t.lattice))
          problem("cube face " + std::to_string(f) + " is not subdivided as the 2-D '" +
                  std::string(to_string(t.pattern.face(f))) + "' pattern of Figure A-1");
      }
    }
  }
}

}  // namespace

std::vector<std::string> check_template(const Template& t) {
  Problems bad;
  auto problem = [&](std::string s) { bad.push_back(std::move(s)); };
  if (!check_lists(t, bad)) return bad;
  HexMesh mesh;
  try {
    mesh = t.mesh();
  } catch (const TopologyError& e) {
    problem(std::string("not a valid hex mesh: ") + e.what());
    return bad;
  }
  check_hex_volumes(mesh, bad);
  const std::array<std::vector<QuadKey>, 6> on_face = check_boundary_faces(t, mesh, bad);
  const SplitPattern measured = measured_pattern(t);
  if (measured != t.pattern)
    problem("declared pattern " + to_bits(t.pattern) + " but the mesh splits " + to_bits(measured));
  check_edge_subdivision(t, bad);
  check_two_refinement(t, on_face, bad);
  for (int e : t.directional_edges)
    if (e < 0 || e >= hex::kEdges) problem("directional edge " + std::to_string(e) + " is not a local edge 0..11");
  for (int c : t.directional_nodes)
    if (c < 0 || c >= hex::kCorners) problem("directional node " + std::to_string(c) + " is not a local corner 0..7");
  return bad;
}

Template parse_template(std::string_view text, const std::string& source) {
  Template t;
  std::istringstream in{std::string(text)};
  std::string raw;
  std::size_t line_no = 0;
  bool header = false;
  std::set<std::string> keys_seen;
  std::size_t pattern_line = 0, hexes_line = 0;
  bool have_pattern = false, have_lattice = false;
  std::vector<long long> ints;
  auto fail = [&](const std::string& msg) { throw ParseError(source, line_no, msg); };
  auto next_data_line = [&](std::string& out) {
    while (std::getline(in, raw)) {
      ++line_no;
      const auto hash = raw.find('#');
      out = trim(hash == std::string::npos ? raw : raw.substr(0, hash));
      if (!out.empty()) return true;
    }
    return false;
  };
  std::string line;
  while (next_data_line(line)) {
    const auto sp = line.find_first_of(" \t");
    const std::string key = line.substr(0, sp);
    const std::string rest = sp == std::string::npos ? std::string() : trim(line.substr(sp));
    if (!header) {
      if (key != kHeader) fail("not a hexdual template: the first line must be 'hexdual-template 1'");
      if (!read_ints(rest, ints, 1)) fail("the header needs a version number");
      if (ints[0] != kTemplateFormatVersion) fail("template format version " + rest + " is not supported (this is version 1)");
      header = true;
      continue;
    }
    if (key != "sheet" && !keys_seen.insert(key).second) fail("'" + key + "' given twice");
    if (key == "name") {
      if (!valid_name(rest)) fail("name '" + rest + "' must be letters, digits, '-' or '_'");
      t.name = rest;
    } else if (key == "family") {
      if (!valid_name(rest)) fail("family '" + rest + "' must be letters, digits, '-' or '_'");
      t.family = rest;
    } else if (key == "label") {
      t.label = rest;
    } else if (key == "description") {
      t.description = rest;
    } else if (key == "sheet") {
      if (rest.empty()) fail("'sheet' needs a description");
      t.sheets.push_back(rest);
    } else if (key == "pattern") {
      try {
        t.pattern = pattern_from_bits(rest);
      } catch (const Error& e) {
        fail(e.what());
      }
      have_pattern = true;
      pattern_line = line_no;
    } else if (key == "lattice") {
      if (!read_ints(rest, ints, 1) || ints[0] < 1 || ints[0] > 64) fail("lattice must be one integer in 1..64");
      t.lattice = static_cast<int>(ints[0]);
      have_lattice = true;
    } else if (key == "directional-edges" || key == "directional-nodes") {
      if (!read_ints(rest, ints, 0)) fail("'" + key + "' takes integers");
      const long long top = key == "directional-edges" ? hex::kEdges : hex::kCorners;
      auto& dst = key == "directional-edges" ? t.directional_edges : t.directional_nodes;
      for (long long v : ints) {
        if (v < 0 || v >= top) fail("'" + key + "': " + std::to_string(v) + " is out of range 0.." + std::to_string(top - 1));
        dst.push_back(static_cast<int>(v));
      }
    } else if (key == "points") {
      if (!have_lattice) fail("'lattice' must come before 'points'");
      if (!read_ints(rest, ints, 1) || ints[0] < 1 || ints[0] > 1'000'000) fail("'points' needs a count in 1..1000000");
      const auto n = static_cast<std::size_t>(ints[0]);
      for (std::size_t i = 0; i < n; ++i) {
        if (!next_data_line(line)) fail("end of file after " + std::to_string(i) + " of " + std::to_string(n) + " points");
        if (!read_ints(line, ints, 3)) fail("point " + std::to_string(i) + ": expected 3 integers");
        for (long long v : ints)
          if (v < 0 || v > t.lattice) fail("point " + std::to_string(i) + ": coordinate " + std::to_string(v) + " outside 0.." + std::to_string(t.lattice));
        t.points.push_back({static_cast<std::int32_t>(ints[0]), static_cast<std::int32_t>(ints[1]), static_cast<std::int32_t>(ints[2])});
      }
    } else if (key == "hexes") {
      if (t.points.empty()) fail("'points' must come before 'hexes'");
      if (!read_ints(rest, ints, 1) || ints[0] < 1 || ints[0] > 1'000'000) fail("'hexes' needs a count in 1..1000000");
      hexes_line = line_no;
      const auto n = static_cast<std::size_t>(ints[0]);
      for (std::size_t i = 0; i < n; ++i) {
        if (!next_data_line(line)) fail("end of file after " + std::to_string(i) + " of " + std::to_string(n) + " hexes");
        if (!read_ints(line, ints, 8)) fail("hex " + std::to_string(i) + ": expected 8 point ids");
        HexCell c{};
        for (int k = 0; k < 8; ++k) {
          const long long v = ints[static_cast<std::size_t>(k)];
          if (v < 0 || static_cast<std::size_t>(v) >= t.points.size())
            fail("hex " + std::to_string(i) + ": point id " + std::to_string(v) + " out of range 0.." + std::to_string(t.points.size() - 1));
          c[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(v);
        }
        t.hexes.push_back(c);
      }
    } else {
      fail("unknown item '" + key + "'");
    }
  }
  if (!header) throw ParseError(source, 0, "empty file: not a hexdual template");
  for (const char* need : {"name", "family", "pattern", "lattice", "points", "hexes"})
    if (!keys_seen.count(need)) throw ParseError(source, line_no, std::string("missing '") + need + "'");
  (void)have_pattern;
  const auto problems = check_template(t);
  if (!problems.empty()) {
    // Problems with the declared pattern point at its line, the others at the hexes.
    const std::string& first = problems.front();
    const bool about_pattern = first.rfind("declared pattern", 0) == 0 || first.rfind("face ", 0) == 0 ||
                               first.rfind("cube face", 0) == 0 || first.rfind("the pattern", 0) == 0;
    throw ParseError(source, about_pattern ? pattern_line : hexes_line, "template '" + t.name + "': " + problems.front() +
                     (problems.size() > 1 ? " (and " + std::to_string(problems.size() - 1) + " more)" : ""));
  }
  return t;
}

Template load_template(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, "cannot open template file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_template(ss.str(), path);
}

std::string format_template(const Template& t) {
  std::ostringstream os;
  os << kHeader << ' ' << kTemplateFormatVersion << '\n';
  os << "name " << t.name << '\n' << "family " << t.family << '\n';
  if (!t.label.empty()) os << "label " << t.label << '\n';
  if (!t.description.empty()) os << "description " << t.description << '\n';
  os << "pattern " << to_bits(t.pattern) << '\n' << "lattice " << t.lattice << '\n';
  if (!t.directional_edges.empty()) {
    os << "directional-edges";
    for (int e : t.directional_edges) os << ' ' << e;
    os << '\n';
  }
  if (!t.directional_nodes.empty()) {
    os << "directional-nodes";
    for (int c : t.directional_nodes) os << ' ' << c;
    os << '\n';
  }
  for (const auto& s : t.sheets) os << "sheet " << s << '\n';
  os << "points " << t.points.size() << '\n';
  for (const auto& p : t.points) os << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  os << "hexes " << t.hexes.size() << '\n';
  for (const auto& c : t.hexes) {
    for (int k = 0; k < 8; ++k) os << (k ? " " : "") << c[static_cast<std::size_t>(k)];
    os << '\n';
  }
  return os.str();
}

void save_template(const Template& t, const std::string& path) {
  // hexdual/core/output.hpp: a temporary file renamed into place, links followed, FIFOs
  // and devices written directly, the temporary removed on SIGINT / SIGTERM.
  write_output_file(path, format_template(t));
}

// ---- instantiation ----

Piece instantiate(const Template& t, int symmetry, const HexPoints& corners) {
  if (symmetry < 0 || symmetry >= hex::kSymmetries) throw Error("symmetry " + std::to_string(symmetry) + " is not in 0..47");
  const hex::CubeSymmetry& s = hex::kCubeSymmetries[static_cast<std::size_t>(symmetry)];
  Piece out;
  out.lattice = t.lattice;
  out.symmetry = symmetry;
  out.pattern = apply_symmetry(symmetry, t.pattern);
  out.local.resize(t.points.size());
  out.points.resize(t.points.size());
  const double d = static_cast<double>(t.lattice);
  for (std::size_t i = 0; i < t.points.size(); ++i) {
    LatticePoint q{};
    for (std::size_t a = 0; a < 3; ++a) {
      const std::int32_t v = t.points[i][static_cast<std::size_t>(s.perm[a])];
      q[a] = s.flip[a] ? t.lattice - v : v;
    }
    out.local[i] = q;
    out.points[i] = trilinear(corners, Vec3{q[0] / d, q[1] / d, q[2] / d});
  }
  for (int e : t.directional_edges) out.directional_edges.push_back(s.edge[static_cast<std::size_t>(e)]);
  for (int c : t.directional_nodes) out.directional_nodes.push_back(s.corner[static_cast<std::size_t>(c)]);
  out.hexes.reserve(t.hexes.size());
  for (const HexCell& c : t.hexes) {
    if (s.preserves_orientation) {
      out.hexes.push_back(c);
    } else {
      // A reflection turns a right-handed corner order left-handed; mirroring the corner
      // order in x restores it without changing the hex.
      HexCell m{};
      for (std::size_t k = 0; k < 8; ++k) m[k] = c[static_cast<std::size_t>(hex::kMirrorX[k])];
      out.hexes.push_back(m);
    }
  }
  return out;
}

Piece instantiate(const Template& t, SplitPattern target, const HexPoints& corners) {
  const int s = find_symmetry(t.pattern.mask, target.mask);
  if (s < 0)
    throw Error("template '" + t.name + "' (pattern " + to_bits(t.pattern) + ") cannot be placed on pattern " +
                to_bits(target) + ": no cube symmetry maps one to the other");
  return instantiate(t, s, corners);
}

// ---- welding ----

namespace {
constexpr std::int64_t kKeyBias = std::int64_t{1} << 20;  // keys hold 21 bits per axis
}

std::uint32_t PieceWelder::node(const LatticePoint& global, const Vec3& p) {
  std::uint64_t key = 0;
  for (std::size_t a = 0; a < 3; ++a) {
    const std::int64_t v = std::int64_t{global[a]} + kKeyBias;
    if (v < 0 || v >= 2 * kKeyBias) throw Error("PieceWelder: lattice coordinate " + std::to_string(global[a]) + " out of range");
    key = (key << 21) | static_cast<std::uint64_t>(v);
  }
  auto [it, fresh] = index_.try_emplace(key, static_cast<std::uint32_t>(points_.size()));
  if (fresh) points_.push_back(p);
  return it->second;
}

void PieceWelder::add(const Piece& piece, std::array<std::int32_t, 3> cell) {
  if (piece.lattice != lattice_)
    throw Error("PieceWelder: piece on lattice " + std::to_string(piece.lattice) + ", welder on " + std::to_string(lattice_));
  std::vector<std::uint32_t> ids(piece.local.size());
  for (std::size_t i = 0; i < piece.local.size(); ++i) {
    LatticePoint g{};
    for (std::size_t a = 0; a < 3; ++a) g[a] = cell[a] * lattice_ + piece.local[i][a];
    ids[i] = node(g, piece.points[i]);
  }
  for (const HexCell& c : piece.hexes) {
    HexCell w{};
    for (std::size_t k = 0; k < 8; ++k) w[k] = ids[c[k]];
    cells_.push_back(w);
  }
}

void PieceWelder::add_hex(const HexPoints& corners, std::array<std::int32_t, 3> cell) {
  HexCell w{};
  for (int c = 0; c < hex::kCorners; ++c) {
    LatticePoint g{};
    for (std::size_t a = 0; a < 3; ++a) g[a] = (cell[a] + hex::kCornerCoords[c][a]) * lattice_;
    w[static_cast<std::size_t>(c)] = node(g, corners[static_cast<std::size_t>(c)]);
  }
  cells_.push_back(w);
}

HexMesh PieceWelder::build() const { return HexMesh(points_, cells_); }

}  // namespace hexdual::templates
