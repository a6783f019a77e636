// OpenVolumeMesh .ovm (ASCII) reader and writer.
//
// The format (OpenVolumeMesh's FileManager): "OVM ASCII", then Vertices (x y z),
// Edges (vertex pairs), Faces (valence + half-edge ids, half-edge = 2*edge + o, o = 1
// runs the edge backwards), Polyhedra (valence + half-face ids, half-face = 2*face + o,
// o = 1 is the face with its half-edge cycle reversed), then optional persistent
// properties: a line `vprop|cprop|... TYPE "name"` followed by one value per entity.
//
// Orientation (what we found, and how):
// * OVM's HexahedralMeshTopologyKernel::add_cell(vertices) builds a hex's half-faces
//   XF,XB,YF,YB,ZF,ZB from its 8 vertices o0..o7 as (o3 o2 o1 o0), (o7 o6 o5 o4),
//   (o1 o2 o6 o7), (o4 o5 o3 o0), (o1 o7 o4 o0), (o2 o3 o5 o6). Substituting the design's
//   VTK[i] = OVM[0,1,2,3,4,7,6,5] (docs/design.md#local-tables) maps these six cycles exactly onto VTK's six
//   faces (z-, z+, x+, x-, y-, y+), which confirms that correspondence of the vertex
//   order, and every cycle comes out in VTK's *outward* orientation.
// * OVM's cell half-faces point *inward*, though: NormalAttrib computes a vertex normal
//   as the sum of the normals ((p2-p1) x (p3-p2), right-hand rule) of the *boundary*
//   half-faces, those with no incident cell, i.e. the opposites of the cells' half-faces
//   on the boundary; these are outward only if the cells' own half-faces are inward. The
//   OVM writer in meshio (by an OVM developer) agrees: for a VTK-ordered hex it emits
//   the half-face (v0 v1 v2 v3), whose right-hand normal points into the hex.
// * Together: an OVM vertex list taken with VTK[i] = OVM[0,1,2,3,4,7,6,5] gives a hex
//   of NEGATIVE volume (a mirror image). The orientation-preserving correspondence is
//   VTK[i] = OVM[0,3,2,1,4,5,6,7] (mirror the first face), and that is what the writer
//   uses: the half-faces of each hex go out inward in OVM's XF,XB,YF,YB,ZF,ZB order,
//   i.e. VTK faces z-, z+, y+, y-, x-, x+.
// Reading does not depend on a vertex order: each polyhedron's 8 vertices are rebuilt
// from its six half-faces, taking them as inward: the first half-face's cycle is VTK
// 0,1,2,3 and each side face gives the vertices above. The test checks that the
// hand-written fixture (inward half-faces) reads with positive volume and that the
// rebuilt hexes match the six half-faces exactly; a file with outward half-faces would
// read as consistently inverted hexes, which quality reports.
#include <algorithm>
#include <cctype>
#include <limits>

#include "io_common.hpp"

namespace hexdual::io {
namespace {

std::string lower(std::string_view s) {
  std::string u(s);
  for (char& c : u) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return u;
}

/// OVM's order of a hex's half-faces as VTK local faces (XF, XB, YF, YB, ZF, ZB).
constexpr int kOvmFaceOrder[6] = {4, 5, 3, 2, 0, 1};

class OvmReader {
 public:
  OvmReader(const std::string& path, const Input& in) : r_(path, in.data(), &in) { r_.set_comment_char('#'); }

  RawMesh read() {
    const auto magic = r_.expect_token("OVM header");
    if (lower(magic) != "ovm") r_.fail("not an OpenVolumeMesh file (expected 'OVM ASCII')");
    const auto kind = lower(r_.expect_token("ASCII or BINARY"));
    if (kind == "binary") r_.fail("binary OVM files are not supported");
    if (kind != "ascii") r_.fail("expected 'OVM ASCII'");
    section("vertices");
    const auto nv = r_.next_count("number of vertices");
    r_.check_points(nv);
    r_.check_fits(nv, 6, "vertices");
    reserve_memory(r_, nv, 0, 0);  // the memory budget, with the kernel to come
    resize_huge(raw_.points, nv);
    for (std::size_t i = 0; i < nv; ++i) {
      raw_.points[i] = {r_.next_coord(i), r_.next_coord(i), r_.next_coord(i)};
      if ((i & 4095) == 4095) r_.release();
    }

    section("edges");
    const auto ne = r_.next_count("number of edges");
    r_.check_fits(ne, 4, "edges");
    edges_.resize(ne);
    for (std::size_t e = 0; e < ne; ++e) {
      for (int k = 0; k < 2; ++k) {
        const auto v = r_.next_int("edge vertex");
        if (v < 0 || v >= static_cast<std::int64_t>(nv))
          r_.fail("edge " + std::to_string(e) + " refers to vertex " + std::to_string(v) + ", out of range [0, " + std::to_string(nv) + ")");
        edges_[e][k] = static_cast<std::uint32_t>(v);
      }
      if (edges_[e][0] == edges_[e][1]) r_.fail("edge " + std::to_string(e) + " joins a vertex to itself");
    }

    section("faces");
    const auto nf = r_.next_count("number of faces");
    r_.check_fits(nf, 4, "faces");
    face_offsets_.assign(1, 0);
    face_offsets_.reserve(nf + 1);
    for (std::size_t f = 0; f < nf; ++f) {
      const auto d = r_.next_count("face valence");
      r_.check_fits(d, 2, "half-edges");
      if (d < 3) r_.fail("face " + std::to_string(f) + " has valence " + std::to_string(d));
      const std::size_t first = face_vertices_.size();
      std::uint32_t prev_to = 0;
      for (std::size_t i = 0; i < d; ++i) {
        const auto he = r_.next_int("half-edge");
        if (he < 0 || static_cast<std::uint64_t>(he) >= 2 * ne)
          r_.fail("face " + std::to_string(f) + " refers to half-edge " + std::to_string(he) + ", out of range [0, " + std::to_string(2 * ne) + ")");
        const auto& e = edges_[static_cast<std::size_t>(he / 2)];
        const std::uint32_t from = e[he & 1], to = e[1 - (he & 1)];
        if (i > 0 && from != prev_to) r_.fail("face " + std::to_string(f) + ": half-edges do not form a cycle");
        face_vertices_.push_back(from);
        prev_to = to;
      }
      if (prev_to != face_vertices_[first]) r_.fail("face " + std::to_string(f) + ": half-edges do not close the cycle");
      face_offsets_.push_back(face_vertices_.size());
    }

    section("polyhedra");
    const auto nc = r_.next_count("number of polyhedra");
    r_.check_hexes(nc);
    r_.check_fits(nc, 14, "polyhedra");
    reserve_memory(r_, 0, nc, 0);
    resize_huge(raw_.cells, nc);
    for (std::size_t c = 0; c < nc; ++c) {
      const auto d = r_.next_count("polyhedron valence");
      if (d != 6) r_.fail("polyhedron " + std::to_string(c) + " has " + std::to_string(d) + " half-faces; only hexahedra (6) are supported");
      std::array<std::array<std::uint32_t, 4>, 6> cyc{};
      for (int i = 0; i < 6; ++i) {
        const auto hf = r_.next_int("half-face");
        if (hf < 0 || static_cast<std::uint64_t>(hf) >= 2 * nf)
          r_.fail("polyhedron " + std::to_string(c) + " refers to half-face " + std::to_string(hf) + ", out of range [0, " + std::to_string(2 * nf) + ")");
        const auto f = static_cast<std::size_t>(hf / 2);
        if (face_offsets_[f + 1] - face_offsets_[f] != 4)
          r_.fail("polyhedron " + std::to_string(c) + " uses face " + std::to_string(f) + ", which is not a quadrilateral");
        const auto* v = &face_vertices_[face_offsets_[f]];
        // The opposite half-face runs the cycle backwards; keep the first vertex first.
        cyc[i] = (hf & 1) ? std::array<std::uint32_t, 4>{v[0], v[3], v[2], v[1]} : std::array<std::uint32_t, 4>{v[0], v[1], v[2], v[3]};
      }
      if (!rebuild(cyc, raw_.cells[c]))
        r_.fail("polyhedron " + std::to_string(c) + " is not a consistently oriented hexahedron");
    }
    properties();
    return std::move(raw_);
  }

 private:
  void section(const char* name) {
    const auto t = r_.expect_token(name);
    if (lower(t) != name) r_.fail(std::string("expected section '") + name + "', found '" + std::string(t.substr(0, 40)) + "'");
  }

  /// The VTK-ordered hex of six inward half-face cycles, or false if they do not bound one.
  static bool rebuild(const std::array<std::array<std::uint32_t, 4>, 6>& cyc, HexCell& out) {
    const auto& bottom = cyc[0];
    std::array<std::uint32_t, 4> top{};
    std::array<bool, 4> set{};
    for (int i = 0; i < 4; ++i) {
      const std::uint32_t a = bottom[i], b = bottom[(i + 1) % 4];
      bool found = false;
      // The side face across edge a->b runs it as b->a; the two vertices after are
      // those above a and above b.
      for (int s = 1; s < 6 && !found; ++s)
        for (int j = 0; j < 4; ++j)
          if (cyc[s][j] == b && cyc[s][(j + 1) % 4] == a) {
            const std::uint32_t ta = cyc[s][(j + 2) % 4], tb = cyc[s][(j + 3) % 4];
            const int ib = (i + 1) % 4;
            if ((set[i] && top[i] != ta) || (set[ib] && top[ib] != tb)) return false;
            top[i] = ta;
            top[ib] = tb;
            set[i] = set[ib] = true;
            found = true;
            break;
          }
      if (!found) return false;
    }
    for (int i = 0; i < 4; ++i) {
      out[i] = bottom[i];
      out[i + 4] = top[i];
    }
    for (int i = 0; i < 8; ++i)
      for (int j = i + 1; j < 8; ++j)
        if (out[i] == out[j]) return false;
    // Each VTK face, inward, must be one of the six cycles (up to rotation), once.
    std::array<bool, 6> used{};
    for (int f = 0; f < 6; ++f) {
      const auto& k = hex::kFaceCorners[f];
      const std::uint32_t want[4] = {out[k[0]], out[k[3]], out[k[2]], out[k[1]]};
      bool match = false;
      for (int s = 0; s < 6 && !match; ++s) {
        if (used[s]) continue;
        for (int rot = 0; rot < 4 && !match; ++rot) {
          bool eq = true;
          for (int q = 0; q < 4; ++q) eq = eq && cyc[s][(q + rot) % 4] == want[q];
          if (eq) match = used[s] = true;
        }
      }
      if (!match) return false;
    }
    return true;
  }

  /// Persistent properties: vertex and cell properties of numeric types become
  /// attributes; everything else is skipped by its entity count (one value per line).
  void properties() {
    while (!r_.at_end()) {
      const auto ent = lower(r_.expect_token("property entity"));
      const std::size_t header_line = r_.token_line();
      const auto rest = r_.rest_of_line();
      const auto q0 = rest.find('"'), q1 = rest.rfind('"');
      if (q0 == std::string_view::npos || q1 == q0)
        throw ParseError(r_.file(), header_line, "property header needs a quoted name");
      std::string type = lower(rest.substr(0, q0));
      while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.pop_back();
      while (!type.empty() && (type.front() == ' ' || type.front() == '\t')) type.erase(type.begin());
      const std::string name(rest.substr(q0 + 1, q1 - q0 - 1));
      std::uint64_t n = 0;
      std::vector<Attribute>* into = nullptr;
      if (ent == "vprop") n = raw_.points.size(), into = &raw_.point_data;
      else if (ent == "cprop") n = raw_.cells.size(), into = &raw_.cell_data;
      else if (ent == "eprop") n = edges_.size();
      else if (ent == "heprop") n = 2 * edges_.size();
      else if (ent == "fprop") n = face_offsets_.size() - 1;
      else if (ent == "hfprop") n = 2 * (face_offsets_.size() - 1);
      else if (ent == "mprop") n = 1;
      else throw ParseError(r_.file(), header_line, "unknown property entity '" + ent + "'");
      int comps = 0;
      bool is_int = false;
      if (type == "int" || type == "unsigned int" || type == "short" || type == "long" || type == "unsigned long") comps = 1, is_int = true;
      else if (type == "float" || type == "double") comps = 1;
      else if (type.size() >= 5 && type.rfind("vec", 0) == 0 && type[3] >= '2' && type[3] <= '4') {
        const std::string suffix = type.substr(4);
        if (suffix == "i" || suffix == "ui") comps = type[3] - '0', is_int = true;
        else if (suffix == "f" || suffix == "d") comps = type[3] - '0';
      }
      r_.check_fits(n, 2, "property values");
      if (!into || comps == 0) {
        for (std::uint64_t i = 0; i < n; ++i) (void)r_.rest_of_line();
        continue;
      }
      reserve_memory(r_, 0, 0, sat_mul(n, static_cast<std::uint64_t>(comps)));
      AttributeValues<double> v;
      v.reserve(n * static_cast<std::size_t>(comps));
      for (std::uint64_t i = 0; i < n * static_cast<std::uint64_t>(comps); ++i) v.push_back(r_.next_double("property value"));
      Attribute a;
      a.name = name;
      a.components = comps;
      AttributeValues<std::int32_t> iv;
      if (is_int && to_int32(v, iv)) a.values = std::move(iv);
      else a.values = std::move(v);
      std::erase_if(*into, [&](const Attribute& x) { return x.name == a.name; });
      into->push_back(std::move(a));
    }
  }

  Reader r_;
  RawMesh raw_;
  std::vector<std::array<std::uint32_t, 2>> edges_;
  std::vector<std::size_t> face_offsets_;
  std::vector<std::uint32_t> face_vertices_;
};

void write_props(Sink& out, const char* ent, const AttributeSet& set) {
  for (const Attribute& a : set.all()) {
    // OVM properties are scalars or 2-4 vectors.
    if (a.components < 1 || a.components > 4) continue;
    std::string type;
    if (a.components == 1) type = a.is_int() ? "int" : "double";
    else type = "vec" + std::to_string(a.components) + (a.is_int() ? "i" : "d");
    out << ent << ' ' << type << " \"";
    for (char c : a.name) out << (c == '"' || c == '\n' ? '_' : c);
    out << "\"\n";
    const auto k = static_cast<std::size_t>(a.components);
    std::visit(
        [&](const auto& v) {
          for (std::size_t i = 0; i < v.size(); ++i) out << v[i] << ((i + 1) % k == 0 ? '\n' : ' ');
        },
        a.values);
  }
}

}  // namespace

RawMesh read_ovm(const std::string& path, const Input& in) { return OvmReader(path, in).read(); }

void write_ovm(const HexMesh& mesh, Sink& out) {
  const std::size_t nh = mesh.n_hexes(), nf = mesh.n_faces(), ne = mesh.n_edges();
  // Each face is stored as the inward cycle seen from one "owner" hex: the first hex
  // whose z- face (OVM's XF, read back as VTK corners 0..3) it is, else its primary
  // half-face's hex. A hex that owns its z- face then reads back with the same corner
  // order; the half-face of the other hex is the reversed one (2*face + 1).
  std::vector<std::uint32_t> owner(nf, kInvalidIndex);  // half-face id 6*hex+local
  for (const HexId h : mesh.hexes()) {
    const auto f = mesh.face(h, 4).idx();
    if (owner[f] == kInvalidIndex) owner[f] = half_face(h, 4).idx();
  }
  for (std::uint32_t f = 0; f < nf; ++f)
    if (owner[f] == kInvalidIndex) owner[f] = mesh.face_half_face(FaceId(f)).idx();

  out << "OVM ASCII\nVertices\n" << static_cast<std::uint64_t>(mesh.n_vertices()) << '\n';
  for (const Vec3& p : mesh.points()) out << p.x << ' ' << p.y << ' ' << p.z << '\n';
  out << "Edges\n" << static_cast<std::uint64_t>(ne) << '\n';
  for (std::uint32_t e = 0; e < ne; ++e) {
    const auto v = mesh.edge_vertices(EdgeId(e));
    out << v[0].idx() << ' ' << v[1].idx() << '\n';
  }
  out << "Faces\n" << static_cast<std::uint64_t>(nf) << '\n';
  for (std::uint32_t f = 0; f < nf; ++f) {
    const HexId h(owner[f] / 6);
    const int lf = static_cast<int>(owner[f] % 6);
    const auto& k = hex::kFaceCorners[lf];
    const int cyc[4] = {k[0], k[3], k[2], k[1]};  // inward
    out << "4";
    for (int i = 0; i < 4; ++i) {
      const int a = cyc[i], b = cyc[(i + 1) % 4];
      const EdgeId e = mesh.edge(h, hex::edge_between(a, b));
      const bool forward = mesh.edge_vertices(e)[0] == mesh.vertex(h, a);
      out << ' ' << 2 * e.idx() + (forward ? 0u : 1u);
    }
    out << '\n';
  }
  out << "Polyhedra\n" << static_cast<std::uint64_t>(nh) << '\n';
  for (const HexId h : mesh.hexes()) {
    out << "6";
    for (int lf : kOvmFaceOrder) {
      const HalfFaceId hf = half_face(h, lf);
      const auto f = mesh.face(hf).idx();
      out << ' ' << 2 * f + (owner[f] == hf.idx() ? 0u : 1u);
    }
    out << '\n';
  }
  write_props(out, "vprop", mesh.vertex_attributes());
  write_props(out, "cprop", mesh.hex_attributes());
}

}  // namespace hexdual::io
