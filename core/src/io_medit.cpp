// MEDIT .mesh (ASCII, as INRIA's libMeshb writes it) reader and writer.
//
// MeshVersionFormatted 1|2|3, Dimension 3, Vertices (x y z ref), Hexahedra (8 one-based
// vertex ids + ref), End. The hex refs become the hex attribute "medit_ref" and the
// vertex refs the vertex attribute "medit_ref". Quadrilaterals (also spelt Quads, as
// HexaLab writes them) become side sets, one per reference (io_mixed.hpp); Edges and
// Triangles are skipped and counted, other surface keywords (Corners, Ridges, Required*,
// Normals, ...) skipped by their counts; other 3-D elements (Tetrahedra, Prisms,
// Pyramids, ...) are refused with their counts, or dropped under --hexes-only. MEDIT's
// hex node order is VTK's. Written back: the side sets as Quadrilaterals, each with its
// set's id as reference (names are lost).
#include <cctype>
#include <limits>

#include "io_common.hpp"
#include "io_mixed.hpp"

namespace hexdual::io {
namespace {

std::string upper(std::string_view s) {
  std::string u(s);
  for (char& c : u) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return u;
}

/// Keywords skipped by count: number of integers and reals per entry.
struct Skip {
  const char* name;
  int ints, reals;
};
constexpr Skip kSkipped[] = {
    {"CORNERS", 1, 0},        {"RIDGES", 1, 0},          {"REQUIREDVERTICES", 1, 0},
    {"REQUIREDEDGES", 1, 0},  {"REQUIREDTRIANGLES", 1, 0}, {"REQUIREDQUADRILATERALS", 1, 0},
    {"NORMALS", 0, 3},        {"TANGENTS", 0, 3},        {"NORMALATVERTICES", 2, 0},
    {"NORMALATTRIANGLEVERTICES", 3, 0}, {"NORMALATQUADRILATERALVERTICES", 3, 0}, {"TANGENTATEDGES", 3, 0},
    {"TANGENTATVERTICES", 2, 0},
};
/// Elements counted (skipped, or refused as 3-D) with their entry size (ids + ref).
struct Counted {
  const char* name;
  int per;
  CellKind kind;
};
constexpr Counted kCounted[] = {
    {"EDGES", 3, CellKind::Line},          {"TRIANGLES", 4, CellKind::Triangle},
    {"TETRAHEDRA", 5, CellKind::Tetrahedron}, {"PRISMS", 7, CellKind::Prism},
    {"PYRAMIDS", 6, CellKind::Pyramid},     {"HEXAHEDRAQ2", 28, CellKind::Other3D},
    {"TETRAHEDRAP2", 11, CellKind::Tetrahedron}, {"HEXAHEDRA27", 28, CellKind::Other3D},
};

}  // namespace

RawMesh read_medit(const std::string& path, const Input& in) {
  Reader r(path, in.data(), &in);
  std::unique_ptr<Progress> progress;
  r.set_comment_char('#');
  RawMesh raw;
  AttributeValues<std::int32_t> vref, href;
  MixedCells mixed("quadrilateral");
  std::uint64_t n_quads = 0;  // numbered across Quadrilaterals sections, from 1
  bool have_version = false, have_vertices = false, have_hexes = false, ended = false;
  int dim = 0;
  while (!ended) {
    const auto tok = r.next();
    if (tok.empty()) break;
    const std::string kw = upper(tok);
    if (kw == "MESHVERSIONFORMATTED") {
      const auto v = r.next_int("mesh version");
      if (v < 1 || v > 4) r.fail("unsupported MeshVersionFormatted " + std::to_string(v));
      have_version = true;
    } else if (kw == "DIMENSION") {
      dim = static_cast<int>(r.next_int("dimension"));
      if (dim != 3) r.fail("Dimension " + std::to_string(dim) + ": only 3-D meshes are supported");
    } else if (kw == "VERTICES") {
      if (!have_version) r.fail("Vertices before MeshVersionFormatted");
      if (dim != 3) r.fail("Vertices before 'Dimension 3'");
      if (have_vertices) r.fail("second Vertices section");
      const auto n = r.next_count("number of vertices");
      r.check_points(n);
      r.check_fits(n, 8, "vertices");
      reserve_memory(r, n, 0, 0);  // the memory budget, with the kernel to come
      if (in.data().size() >= kProgressBytes) progress = std::make_unique<Progress>("reading " + path, 2 * n);
      resize_huge(raw.points, n);
      resize_huge(vref, n);
      for (std::size_t i = 0; i < n; ++i) {
        raw.points[i].x = r.next_coord(i);
        raw.points[i].y = r.next_coord(i);
        raw.points[i].z = r.next_coord(i);
        const auto ref = r.next_int("vertex reference");
        if (ref < std::numeric_limits<std::int32_t>::min() || ref > std::numeric_limits<std::int32_t>::max())
          r.fail("vertex reference out of the int32 range");
        vref[i] = static_cast<std::int32_t>(ref);
        if ((i & 4095) == 4095) {
          r.release();
          if (progress) progress->advance(4096);
        }
      }
      have_vertices = true;
    } else if (kw == "HEXAHEDRA") {
      if (!have_vertices) r.fail("Hexahedra before Vertices");
      if (have_hexes) r.fail("second Hexahedra section");
      const auto n = r.next_count("number of hexahedra");
      r.check_hexes(n);
      r.check_fits(n, 18, "hexahedra");
      reserve_memory(r, 0, n, 0);
      resize_huge(raw.cells, n);
      resize_huge(href, n);
      const auto nv = static_cast<std::int64_t>(raw.points.size());
      for (std::size_t h = 0; h < n; ++h) {
        for (int k = 0; k < 8; ++k) {
          const auto v = r.next_int("vertex index");
          if (v < 1 || v > nv)
            r.fail("hexahedron " + std::to_string(h + 1) + " refers to vertex " + std::to_string(v) + ", out of range [1, " +
                   std::to_string(nv) + "]");
          raw.cells[h][k] = static_cast<std::uint32_t>(v - 1);
        }
        const auto ref = r.next_int("hexahedron reference");
        if (ref < std::numeric_limits<std::int32_t>::min() || ref > std::numeric_limits<std::int32_t>::max())
          r.fail("hexahedron reference out of the int32 range");
        href[h] = static_cast<std::int32_t>(ref);
        if ((h & 4095) == 4095) {
          r.release();
          if (progress) progress->advance(4096);
        }
      }
      have_hexes = true;
    } else if (kw == "QUADRILATERALS" || kw == "QUADS") {
      if (!have_vertices) r.fail(std::string(tok) + " before Vertices");
      const auto n = r.next_count("number of quadrilaterals");
      r.check_fits(n, 10, "quadrilaterals");
      const auto nv = static_cast<std::int64_t>(raw.points.size());
      for (std::uint64_t q = 0; q < n; ++q) {
        std::array<std::uint32_t, 4> v;
        for (auto& x : v) {
          const auto id = r.next_int("vertex index");
          if (id < 1 || id > nv)
            r.fail("quadrilateral " + std::to_string(n_quads + q + 1) + " refers to vertex " + std::to_string(id) +
                   ", out of range [1, " + std::to_string(nv) + "]");
          x = static_cast<std::uint32_t>(id - 1);
        }
        const auto ref = r.next_int("quadrilateral reference");
        if (ref < std::numeric_limits<std::int32_t>::min() || ref > std::numeric_limits<std::int32_t>::max())
          r.fail("quadrilateral reference out of the int32 range");
        mixed.add_quad(v, static_cast<std::int32_t>(ref), n_quads + q + 1);
      }
      n_quads += n;
    } else if (kw == "END") {
      ended = true;
    } else {
      bool known = false;
      for (const Counted& c : kCounted) {
        if (kw != c.name) continue;
        known = true;
        const auto n = r.next_count("number of elements");
        r.check_fits(r.product(n, static_cast<std::uint64_t>(c.per), "entry count"), 2, "entries");
        for (std::uint64_t i = 0; i < n * static_cast<std::uint64_t>(c.per); ++i) (void)r.expect_token("entry value");
        mixed.count(c.kind, n, mixed.wants_line(c.kind) ? r.token_line() : 0);
      }
      for (const Skip& s : kSkipped) {
        if (kw != s.name) continue;
        known = true;
        const auto n = r.next_count("number of entries");
        const auto per = static_cast<std::uint64_t>(s.ints + s.reals);
        r.check_fits(r.product(n, per, "entry count"), 2, "entries");
        for (std::uint64_t i = 0; i < n * per; ++i) (void)r.expect_token("entry value");
      }
      if (!known) r.fail("unknown keyword '" + std::string(tok.substr(0, 40)) + "'");
    }
  }
  if (!have_version) r.fail_here("not a MEDIT file: no MeshVersionFormatted");
  if (!have_vertices) r.fail_here("no Vertices section");
  if (!have_hexes) r.fail_here("no Hexahedra section");
  if (!ended) r.fail_here("missing End (truncated file?)");
  Attribute va{keys::medit_ref.str(), 1, std::move(vref)};
  Attribute ha{keys::medit_ref.str(), 1, std::move(href)};
  raw.point_data.push_back(std::move(va));
  raw.cell_data.push_back(std::move(ha));
  mixed.finish(path, raw);
  return raw;
}

void write_medit(const HexMesh& mesh, Sink& out) {
  const auto ref_of = [](const AttributeSet& set) -> const AttributeValues<std::int32_t>* {
    const Attribute* a = set.find(keys::medit_ref);
    if (!a || !a->is_int() || a->components != 1) return nullptr;
    return &std::get<AttributeValues<std::int32_t>>(a->values);
  };
  const auto* vref = ref_of(mesh.vertex_attributes());
  const auto* href = ref_of(mesh.hex_attributes());
  out << "MeshVersionFormatted 2\n\nDimension 3\n\nVertices\n" << static_cast<std::uint64_t>(mesh.n_vertices()) << '\n';
  for (std::size_t i = 0; i < mesh.n_vertices(); ++i) {
    const Vec3& p = mesh.points()[i];
    out << p.x << ' ' << p.y << ' ' << p.z << ' ' << (vref ? (*vref)[i] : 0) << '\n';
  }
  out << "\nHexahedra\n" << static_cast<std::uint64_t>(mesh.n_hexes()) << '\n';
  for (std::size_t h = 0; h < mesh.n_hexes(); ++h) {
    for (auto v : mesh.cells()[h]) out << v + 1 << ' ';
    out << (href ? (*href)[h] : 0) << '\n';
  }
  const std::vector<SideQuad> quads = side_quads(mesh);
  if (!quads.empty()) {
    out << "\nQuadrilaterals\n" << static_cast<std::uint64_t>(quads.size()) << '\n';
    for (const SideQuad& q : quads) out << q.v[0] + 1 << ' ' << q.v[1] + 1 << ' ' << q.v[2] + 1 << ' ' << q.v[3] + 1 << ' ' << q.id << '\n';
  }
  out << "\nEnd\n";
}

}  // namespace hexdual::io
