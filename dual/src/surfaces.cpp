// Surface views of sheets and of the mesh boundary in OpenMesh, and their export.
//
// Both views are first built as a "soup" of quads over integer vertex keys; the soup is
// checked for vertex manifoldness (one fan of faces per key) before OpenMesh sees it,
// and a key with several fans becomes one OpenMesh vertex per fan. Orientation is
// settled before that: a sheet's quads are oriented by a parity union-find over its
// edges, or doubled into the orientation double cover when that fails.
#include <OpenMesh/Core/IO/MeshIO.hh>  // before any mesh type, as OpenMesh I/O requires

#include "hexdual/dual/surfaces.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numeric>
#include <sstream>

#include "hexdual/core/error.hpp"
#include "hexdual/core/output.hpp"

namespace hexdual {

namespace {

struct Soup {
  std::vector<Vec3> pos;                          // per key
  std::vector<std::array<std::uint32_t, 4>> faces;  // keys, in the face's orientation
};

struct BuildResult {
  std::vector<std::uint32_t> key_of_vertex;  // OpenMesh vertex index -> key
  std::vector<int> face_of_quad;             // soup face -> OpenMesh face index or -1
  std::size_t split = 0, failed = 0;
};

std::uint32_t find_root(std::vector<std::uint32_t>& p, std::uint32_t x) {
  while (p[x] != x) x = p[x] = p[p[x]];
  return x;
}

/// Builds m from the soup. Pre: keys < soup.pos.size(). Corners (4 per face) are united
/// across every edge shared by exactly two faces traversing it oppositely; the classes
/// of corners at one key are its fans, each one OpenMesh vertex.
BuildResult build_surface(const Soup& soup, SurfaceMesh& m) {
  BuildResult r;
  const std::size_t nf = soup.faces.size();
  std::vector<std::uint32_t> parent(4 * nf);
  std::iota(parent.begin(), parent.end(), 0u);
  struct Side {
    std::uint64_t key;
    std::uint32_t face;
    std::uint8_t pos;
  };
  std::vector<Side> sides;
  sides.reserve(4 * nf);
  for (std::uint32_t i = 0; i < nf; ++i)
    for (std::uint8_t j = 0; j < 4; ++j) {
      const std::uint32_t u = soup.faces[i][j], w = soup.faces[i][(j + 1) % 4];
      sides.push_back({(std::uint64_t{std::min(u, w)} << 32) | std::max(u, w), i, j});
    }
  std::sort(sides.begin(), sides.end(), [](const Side& a, const Side& b) { return a.key < b.key; });
  for (std::size_t i = 0; i < sides.size();) {
    std::size_t j = i;
    while (j < sides.size() && sides[j].key == sides[i].key) ++j;
    if (j - i == 2) {
      const Side& a = sides[i];
      const Side& b = sides[i + 1];
      const auto& fa = soup.faces[a.face];
      const auto& fb = soup.faces[b.face];
      const int a0 = a.pos, a1 = (a.pos + 1) % 4, b0 = b.pos, b1 = (b.pos + 1) % 4;
      // Opposite traversal: a goes p->q, b goes q->p.
      if (fa[a0] == fb[b1] && fa[a1] == fb[b0]) {
        parent[find_root(parent, 4 * a.face + static_cast<std::uint32_t>(a0))] = find_root(parent, 4 * b.face + static_cast<std::uint32_t>(b1));
        parent[find_root(parent, 4 * a.face + static_cast<std::uint32_t>(a1))] = find_root(parent, 4 * b.face + static_cast<std::uint32_t>(b0));
      }
    }
    i = j;
  }
  // One vertex per (key, fan).
  std::vector<std::uint32_t> vertex_of_root(4 * nf, kInvalidIndex);
  std::vector<std::uint32_t> fans_of_key(soup.pos.size(), 0);
  std::vector<SurfaceMesh::VertexHandle> vh;
  for (std::uint32_t c = 0; c < 4 * nf; ++c) {
    const std::uint32_t root = find_root(parent, c);
    if (vertex_of_root[root] != kInvalidIndex) continue;
    const std::uint32_t key = soup.faces[c / 4][c % 4];
    vertex_of_root[root] = static_cast<std::uint32_t>(vh.size());
    const Vec3 p = soup.pos[key];
    vh.push_back(m.add_vertex(SurfaceMesh::Point(p.x, p.y, p.z)));
    r.key_of_vertex.push_back(key);
    if (fans_of_key[key]++ > 0) ++r.split;
  }
  r.face_of_quad.assign(nf, -1);
  for (std::uint32_t i = 0; i < nf; ++i) {
    std::array<SurfaceMesh::VertexHandle, 4> q;
    for (std::uint32_t j = 0; j < 4; ++j) q[j] = vh[vertex_of_root[find_root(parent, 4 * i + j)]];
    const auto fh = m.add_face(q[0], q[1], q[2], q[3]);
    if (fh.is_valid()) r.face_of_quad[i] = fh.idx();
    else ++r.failed;
  }
  return r;
}

/// The 4 local edges of axis a in counter-clockwise order seen from +a (so the quad's
/// right-hand normal is +a): (b,c) = (0,0),(1,0),(1,1),(0,1) with b = a+1, c = a+2 mod 3.
std::array<int, 4> quad_edges(int a) {
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  std::array<int, 4> out{};
  constexpr int cb[4] = {0, 1, 1, 0}, cc[4] = {0, 0, 1, 1};
  for (int i = 0; i < 4; ++i) out[i] = 4 * a + (b < c ? cb[i] + 2 * cc[i] : cc[i] + 2 * cb[i]);
  return out;
}

struct Slot {
  HexId hex;
  int axis;
};

std::vector<Slot> sheet_slots(const DualStructure& d, SheetId s) {
  std::vector<Slot> out;
  for (HexId h : d.sheet_hexes(s))
    for (int a = 0; a < 3; ++a)
      if (d.sheet_of(h, a) == s) out.push_back({h, a});
  return out;
}

Vec3 midpoint(const HexMesh& mesh, EdgeId e) {
  const auto [a, b] = mesh.edge_vertices(e);
  return 0.5 * (mesh.point(a) + mesh.point(b));
}

std::string lower_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? std::string() : path.substr(dot + 1);
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

struct CellArray {
  std::string name;
  std::vector<std::int32_t> values;
};

/// VTK legacy ASCII polydata: points, polygons, int cell and point arrays.
void write_vtk_polydata(const std::string& path, const std::string& title, const std::vector<Vec3>& points,
                        const std::vector<std::vector<std::uint32_t>>& polys, const std::vector<CellArray>& cell_data,
                        const std::vector<CellArray>& point_data) {
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y) || !std::isfinite(points[i].z))
      throw Error(path + ": point " + std::to_string(i) + " has a non-finite coordinate: not written");
  std::ostringstream out;
  out << "# vtk DataFile Version 3.0\n" << title << "\nASCII\nDATASET POLYDATA\n";
  out.precision(17);
  out << "POINTS " << points.size() << " double\n";
  for (const Vec3& p : points) out << p.x << ' ' << p.y << ' ' << p.z << '\n';
  std::size_t size = 0;
  for (const auto& poly : polys) size += poly.size() + 1;
  out << "POLYGONS " << polys.size() << ' ' << size << '\n';
  for (const auto& poly : polys) {
    out << poly.size();
    for (std::uint32_t v : poly) out << ' ' << v;
    out << '\n';
  }
  auto arrays = [&](const char* kind, std::size_t n, const std::vector<CellArray>& data) {
    if (data.empty()) return;
    out << kind << ' ' << n << '\n';
    for (const CellArray& a : data) {
      out << "SCALARS " << a.name << " int 1\nLOOKUP_TABLE default\n";
      for (std::int32_t v : a.values) out << v << '\n';
    }
  };
  arrays("CELL_DATA", polys.size(), cell_data);
  arrays("POINT_DATA", points.size(), point_data);
  write_output_file(path, out.str());  // hexdual/core/output.hpp: temporary + rename, links followed
}

/// Writes m with OpenMesh I/O, or as VTK with the given arrays.
void write_any(const SurfaceMesh& m, const std::string& path, const std::string& title,
               const std::vector<CellArray>& cells, const std::vector<CellArray>& points) {
  const std::string ext = lower_extension(path);
  if (ext == "vtk") {
    std::vector<Vec3> pts;
    for (const auto v : m.vertices()) {
      const auto& p = m.point(v);
      pts.push_back({p[0], p[1], p[2]});
    }
    std::vector<std::vector<std::uint32_t>> polys;
    for (const auto f : m.faces()) {
      std::vector<std::uint32_t> poly;
      for (const auto v : m.fv_range(f)) poly.push_back(static_cast<std::uint32_t>(v.idx()));
      polys.push_back(std::move(poly));
    }
    write_vtk_polydata(path, title, pts, polys, cells, points);
    return;
  }
  if (ext != "obj" && ext != "ply" && ext != "off" && ext != "om")
    throw Error(path + ": unknown surface format '." + ext + "' (use .obj, .ply, .off, .om or .vtk)");
  for (const auto v : m.vertices()) {
    const auto& p = m.point(v);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw Error(path + ": point " + std::to_string(v.idx()) + " has a non-finite coordinate: not written");
  }
  // Into memory, then through the safe writer (a sheet surface is small): OpenMesh would
  // open and truncate the path itself.
  std::ostringstream bytes(std::ios::out | std::ios::binary);
  OpenMesh::IO::Options opt;
  if (ext == "om") opt += OpenMesh::IO::Options::Binary;
  if (!OpenMesh::IO::write_mesh(m, bytes, ext, opt)) throw Error(path + ": OpenMesh could not write the surface");
  write_output_file(path, bytes.str());
}

template <class Handle>
std::vector<std::int32_t> face_values(const SurfaceMesh& m, Handle h) {
  std::vector<std::int32_t> v;
  for (const auto f : m.faces()) v.push_back(m.property(h, f));
  return v;
}
template <class Handle>
std::vector<std::int32_t> vertex_values(const SurfaceMesh& m, Handle h) {
  std::vector<std::int32_t> v;
  for (const auto x : m.vertices()) v.push_back(m.property(h, x));
  return v;
}

std::int32_t to_i32(std::uint32_t x) { return static_cast<std::int32_t>(x); }

}  // namespace

SheetSurface sheet_surface(const HexMesh& mesh, const DualStructure& d, SheetId s) {
  SheetSurface out;
  out.sheet = s;
  const auto edges = d.sheet_edges(s);
  auto local = [&](EdgeId e) {
    return static_cast<std::uint32_t>(std::lower_bound(edges.begin(), edges.end(), e) - edges.begin());
  };
  const std::vector<Slot> slots = sheet_slots(d, s);
  // Per slot: its 4 local edge ids (CCW about +a) and whether each runs against its
  // global direction (lower vertex id to higher).
  struct Quad {
    std::array<std::uint32_t, 4> e;
    std::array<std::uint8_t, 4> flip;
  };
  std::vector<Quad> quads;
  quads.reserve(slots.size());
  for (const Slot& sl : slots) {
    Quad q{};
    const auto le = quad_edges(sl.axis);
    const HexCell& c = mesh.cell(sl.hex);
    for (int i = 0; i < 4; ++i) {
      q.e[i] = local(mesh.edge(sl.hex, le[i]));
      q.flip[i] = static_cast<std::uint8_t>(c[hex::kEdgeCorners[le[i]][0]] > c[hex::kEdgeCorners[le[i]][1]]);
    }
    quads.push_back(q);
  }
  // Parity union-find: dir(e) ^ dir(e') must equal flip ^ flip' inside every quad.
  std::vector<std::uint32_t> parent(edges.size());
  std::vector<std::uint8_t> parity(edges.size(), 0);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x, std::uint8_t& p) {
    p = 0;
    while (parent[x] != x) {
      p ^= parity[x];
      x = parent[x];
    }
    return x;
  };
  for (const Quad& q : quads)
    for (int i = 1; i < 4; ++i) {
      std::uint8_t p0 = 0, p1 = 0;
      const std::uint32_t r0 = find(q.e[0], p0), r1 = find(q.e[i], p1);
      const std::uint8_t rel = q.flip[0] ^ q.flip[i];
      if (r0 == r1) {
        if ((p0 ^ p1) != rel) out.orientable = false;
      } else {
        parent[r1] = r0;
        parity[r1] = static_cast<std::uint8_t>(p0 ^ p1 ^ rel);
      }
    }
  // The soup: orientable -> one quad per slot, flipped where its orientation t = 1;
  // else the double cover, keys (edge, induced direction), each slot once per copy.
  Soup soup;
  std::vector<std::pair<std::uint32_t, int>> origin;  // soup face -> (slot, copy)
  if (out.orientable) {
    for (std::uint32_t e = 0; e < edges.size(); ++e) soup.pos.push_back(midpoint(mesh, edges[e]));
    for (std::uint32_t i = 0; i < quads.size(); ++i) {
      const Quad& q = quads[i];
      std::uint8_t p = 0;
      find(q.e[0], p);
      const bool t = (p ^ q.flip[0]) != 0;
      soup.faces.push_back(t ? std::array{q.e[3], q.e[2], q.e[1], q.e[0]} : q.e);
      origin.emplace_back(i, 0);
    }
  } else {
    out.double_cover = true;
    for (std::uint32_t e = 0; e < edges.size(); ++e) {
      soup.pos.push_back(midpoint(mesh, edges[e]));
      soup.pos.push_back(midpoint(mesh, edges[e]));
    }
    for (std::uint32_t i = 0; i < quads.size(); ++i)
      for (int k = 0; k < 2; ++k) {
        const Quad& q = quads[i];
        std::array<std::uint32_t, 4> keys{};
        for (int j = 0; j < 4; ++j) keys[j] = 2 * q.e[j] + static_cast<std::uint32_t>(k ^ q.flip[j]);
        soup.faces.push_back(k ? std::array{keys[3], keys[2], keys[1], keys[0]} : keys);
        origin.emplace_back(i, k);
      }
  }
  const BuildResult r = build_surface(soup, out.mesh);
  out.split_vertices = r.split;
  out.manifold = r.split == 0;
  out.failed_faces = r.failed;
  auto& m = out.mesh;
  m.add_property(out.edge, kPropEdge);
  m.add_property(out.hex, kPropHex);
  m.add_property(out.axis, kPropAxis);
  m.add_property(out.copy, kPropCopy);
  for (std::size_t v = 0; v < r.key_of_vertex.size(); ++v) {
    const std::uint32_t key = r.key_of_vertex[v];
    m.property(out.edge, SurfaceMesh::VertexHandle(static_cast<int>(v))) = to_i32(edges[out.double_cover ? key / 2 : key].idx());
  }
  for (std::size_t i = 0; i < soup.faces.size(); ++i) {
    if (r.face_of_quad[i] < 0) continue;
    const SurfaceMesh::FaceHandle fh(r.face_of_quad[i]);
    const Slot& sl = slots[origin[i].first];
    m.property(out.hex, fh) = to_i32(sl.hex.idx());
    m.property(out.axis, fh) = sl.axis;
    m.property(out.copy, fh) = origin[i].second;
  }
  return out;
}

BoundarySurface boundary_surface(const HexMesh& mesh) {
  BoundarySurface out;
  Soup soup;
  std::vector<std::uint32_t> key_of_vertex(mesh.n_vertices(), kInvalidIndex), vertex_of_key;
  std::vector<HalfFaceId> hfs;
  for (std::uint32_t hf = 0; hf < mesh.n_half_faces(); ++hf) {
    const HalfFaceId hid(hf);
    if (!mesh.is_boundary(hid)) continue;
    std::array<std::uint32_t, 4> keys{};
    const auto fv = mesh.face_vertices(hid);
    for (int i = 0; i < 4; ++i) {
      std::uint32_t& k = key_of_vertex[fv[i].idx()];
      if (k == kInvalidIndex) {
        k = static_cast<std::uint32_t>(vertex_of_key.size());
        vertex_of_key.push_back(fv[i].idx());
        soup.pos.push_back(mesh.point(fv[i]));
      }
      keys[i] = k;
    }
    soup.faces.push_back(keys);
    hfs.push_back(hid);
  }
  const BuildResult r = build_surface(soup, out.mesh);
  out.split_vertices = r.split;
  out.manifold = r.split == 0;
  out.failed_faces = r.failed;
  auto& m = out.mesh;
  m.add_property(out.vertex, kPropVertex);
  m.add_property(out.face, kPropFace);
  m.add_property(out.hex, kPropHex);
  for (std::size_t v = 0; v < r.key_of_vertex.size(); ++v)
    m.property(out.vertex, SurfaceMesh::VertexHandle(static_cast<int>(v))) = to_i32(vertex_of_key[r.key_of_vertex[v]]);
  for (std::size_t i = 0; i < hfs.size(); ++i) {
    if (r.face_of_quad[i] < 0) continue;
    const SurfaceMesh::FaceHandle fh(r.face_of_quad[i]);
    m.property(out.face, fh) = to_i32(mesh.face(hfs[i]).idx());
    m.property(out.hex, fh) = to_i32(hex_of(hfs[i]).idx());
  }
  return out;
}

std::int64_t euler_characteristic(const SurfaceMesh& m) {
  return static_cast<std::int64_t>(m.n_vertices()) - static_cast<std::int64_t>(m.n_edges()) +
         static_cast<std::int64_t>(m.n_faces());
}

std::size_t boundary_loops(const SurfaceMesh& m) {
  std::vector<char> seen(m.n_halfedges(), 0);
  std::size_t loops = 0;
  for (const auto h : m.halfedges()) {
    if (!m.is_boundary(h) || seen[static_cast<std::size_t>(h.idx())]) continue;
    ++loops;
    for (auto x = h; !seen[static_cast<std::size_t>(x.idx())]; x = m.next_halfedge_handle(x))
      seen[static_cast<std::size_t>(x.idx())] = 1;
  }
  return loops;
}

void write_surface(const SheetSurface& s, const std::string& path) {
  const auto& m = s.mesh;
  std::vector<std::int32_t> sheet(m.n_faces(), to_i32(s.sheet.idx()));
  write_any(m, path, "hexdual sheet " + std::to_string(s.sheet.idx()),
            {{"sheet_id", sheet}, {"hex_id", face_values(m, s.hex)}, {"axis", face_values(m, s.axis)},
             {"copy", face_values(m, s.copy)}},
            {{"edge_id", vertex_values(m, s.edge)}});
}

void write_surface(const BoundarySurface& b, const std::string& path) {
  const auto& m = b.mesh;
  write_any(m, path, "hexdual boundary", {{"face_id", face_values(m, b.face)}, {"hex_id", face_values(m, b.hex)}},
            {{"vertex_id", vertex_values(m, b.vertex)}});
}

void write_sheets_vtk(const HexMesh& mesh, const DualStructure& d, std::span<const SheetId> sheets,
                      const std::string& path) {
  std::vector<Vec3> points;
  std::vector<std::vector<std::uint32_t>> polys;
  CellArray sid{"sheet_id", {}}, hid{"hex_id", {}}, axis{"axis", {}}, eid{"edge_id", {}};
  for (SheetId s : sheets) {
    const auto edges = d.sheet_edges(s);
    const auto base = static_cast<std::uint32_t>(points.size());
    for (EdgeId e : edges) {
      points.push_back(midpoint(mesh, e));
      eid.values.push_back(to_i32(e.idx()));
    }
    for (const Slot& sl : sheet_slots(d, s)) {
      std::vector<std::uint32_t> poly;
      for (int le : quad_edges(sl.axis)) {
        const EdgeId e = mesh.edge(sl.hex, le);
        poly.push_back(base + static_cast<std::uint32_t>(std::lower_bound(edges.begin(), edges.end(), e) - edges.begin()));
      }
      polys.push_back(std::move(poly));
      sid.values.push_back(to_i32(s.idx()));
      hid.values.push_back(to_i32(sl.hex.idx()));
      axis.values.push_back(sl.axis);
    }
  }
  write_vtk_polydata(path, "hexdual sheets", points, polys, {sid, hid, axis}, {eid});
}

}  // namespace hexdual
