// Consistent orientation of raw hex cells (orient.hpp).
#include "hexdual/core/orient.hpp"

#include <cmath>

#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "io_common.hpp"

namespace hexdual {

namespace {

constexpr std::uint32_t kNone = 0xffffffffu;

// The local face whose corners are the bits of `mask`, or -1 (256 entries, built once).
constexpr std::array<std::int8_t, 256> make_face_by_mask() {
  std::array<std::int8_t, 256> t{};
  t.fill(-1);
  for (int f = 0; f < hex::kFaces; ++f) {
    int m = 0;
    for (int i = 0; i < 4; ++i) m |= 1 << hex::kFaceCorners[f][i];
    t[static_cast<std::size_t>(m)] = static_cast<std::int8_t>(f);
  }
  return t;
}
constexpr auto kFaceByMask = make_face_by_mask();

std::string cell_name(std::size_t h) { return "cell " + std::to_string(h); }

// Ids in range and 8 distinct vertices per cell.
void check_cells(std::size_t n_points, std::span<const HexCell> cells) {
  for (std::size_t h = 0; h < cells.size(); ++h) {
    const HexCell& c = cells[h];
    for (int i = 0; i < 8; ++i) {
      if (c[static_cast<std::size_t>(i)] >= n_points)
        throw TopologyError(TopologyError::Kind::IdOutOfRange, static_cast<std::uint32_t>(h),
                            cell_name(h) + " names vertex " + std::to_string(c[static_cast<std::size_t>(i)]) + " of " +
                                std::to_string(n_points));
      for (int j = 0; j < i; ++j)
        if (c[static_cast<std::size_t>(i)] == c[static_cast<std::size_t>(j)])
          throw TopologyError(TopologyError::Kind::RepeatedNode, static_cast<std::uint32_t>(h),
                              cell_name(h) + " has a repeated vertex " + std::to_string(c[static_cast<std::size_t>(i)]) +
                                  " (corners " + std::to_string(j) + " and " + std::to_string(i) +
                                  "): it cannot be oriented");
    }
  }
}

// Face matching. opposite[6h+f]: the half-face of the other cell on that face, or kNone;
// same[6h+f]: whether that cell sees the face's vertex cycle in the same direction (one of
// the two is mirrored relative to the other).
struct Faces {
  std::vector<std::uint32_t> opposite;
  std::vector<std::uint8_t> same;
};

Faces match_faces(std::size_t n_points, std::span<const HexCell> cells) {
  const std::size_t nh = cells.size();
  // Vertex -> cells (ascending), CSR.
  std::vector<std::uint32_t> off(n_points + 1, 0);
  for (const HexCell& c : cells)
    for (std::uint32_t v : c) ++off[std::size_t{v} + 1];
  for (std::size_t v = 0; v < n_points; ++v) off[v + 1] += off[v];
  std::vector<std::uint32_t> vc(off[n_points]);
  {
    std::vector<std::uint32_t> at(off.begin(), off.end() - 1);
    for (std::size_t h = 0; h < nh; ++h)
      for (std::uint32_t v : cells[h]) vc[at[v]++] = static_cast<std::uint32_t>(h);
  }
  Faces out;
  out.opposite.assign(6 * nh, kNone);
  out.same.assign(6 * nh, 0);
  for (std::size_t h = 0; h < nh; ++h) {
    const HexCell& c = cells[h];
    for (int f = 0; f < 6; ++f) {
      std::array<std::uint32_t, 4> q{};
      for (int i = 0; i < 4; ++i) q[static_cast<std::size_t>(i)] = c[static_cast<std::size_t>(hex::kFaceCorners[f][i])];
      const std::uint32_t lo = std::min(std::min(q[0], q[1]), std::min(q[2], q[3]));
      const std::size_t hf = 6 * h + static_cast<std::size_t>(f);
      // Every other cell on this face holds its lowest vertex: look among those above h
      // (a lower one has matched this half-face already, or found three cells on it).
      for (std::uint32_t k = off[lo]; k < off[std::size_t{lo} + 1]; ++k) {
        const std::uint32_t h2 = vc[k];
        if (h2 <= h) continue;
        const HexCell& c2 = cells[h2];
        std::array<int, 4> pos{};
        int mask = 0;
        bool all = true;
        for (int i = 0; i < 4 && all; ++i) {
          pos[static_cast<std::size_t>(i)] = corner_of(c2, q[static_cast<std::size_t>(i)]);
          all = pos[static_cast<std::size_t>(i)] >= 0;
          if (all) mask |= 1 << pos[static_cast<std::size_t>(i)];
        }
        if (!all) continue;
        const int g = kFaceByMask[static_cast<std::size_t>(mask)];
        if (g < 0) continue;  // the four vertices are not a face of h2
        const int i0 = hex::corner_in_face(g, pos[0]);
        const int next = hex::kFaceCorners[g][(i0 + 1) & 3];
        const int prev = hex::kFaceCorners[g][(i0 + 3) & 3];
        bool same;
        if (next == pos[1] && prev == pos[3]) same = true;
        else if (next == pos[3] && prev == pos[1]) same = false;
        else continue;  // the same four vertices in a crossed cycle: not one face
        const std::size_t hf2 = 6 * std::size_t{h2} + static_cast<std::size_t>(g);
        if (out.opposite[hf] != kNone || out.opposite[hf2] != kNone) {
          const std::size_t other = out.opposite[hf] != kNone ? out.opposite[hf] / 6 : out.opposite[hf2] / 6;
          throw TopologyError(TopologyError::Kind::FaceOverShared, static_cast<std::uint32_t>(h),
                              "face (" + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) +
                                  " " + std::to_string(q[3]) + ") is used by three or more cells (cells " +
                                  std::to_string(h) + ", " + std::to_string(other) + " and " + std::to_string(h2) +
                                  "): it cannot be oriented");
        }
        out.opposite[hf] = static_cast<std::uint32_t>(hf2);
        out.opposite[hf2] = static_cast<std::uint32_t>(hf);
        out.same[hf] = out.same[hf2] = same ? 1 : 0;
      }
    }
  }
  return out;
}

bool finite(const Vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

}  // namespace

HexCell mirrored(const HexCell& c) {
  HexCell m{};
  for (std::size_t i = 0; i < 8; ++i) m[i] = c[static_cast<std::size_t>(hex::kMirrorX[i])];
  return m;
}

OrientResult orient_cells(std::span<const Vec3> points, std::span<HexCell> cells, std::vector<SideSet>* side_sets) {
  const std::size_t nh = cells.size();
  check_cells(points.size(), cells);
  const Faces faces = match_faces(points.size(), cells);

  // Relative signs by a breadth-first walk per component.
  std::vector<std::int8_t> sign(nh, 0);
  std::vector<std::uint32_t> component(nh, 0);
  OrientResult r;
  r.cells = nh;
  std::vector<std::uint32_t> queue;
  queue.reserve(nh);
  for (std::size_t s = 0; s < nh; ++s) {
    if (sign[s] != 0) continue;
    const auto comp = static_cast<std::uint32_t>(r.components.size());
    r.components.push_back({static_cast<std::uint32_t>(s), 0, 0, false, 0.0});
    sign[s] = 1;
    component[s] = comp;
    queue.clear();
    queue.push_back(static_cast<std::uint32_t>(s));
    for (std::size_t qi = 0; qi < queue.size(); ++qi) {
      const std::uint32_t a = queue[qi];
      for (int f = 0; f < 6; ++f) {
        const std::size_t hf = 6 * std::size_t{a} + static_cast<std::size_t>(f);
        const std::uint32_t o = faces.opposite[hf];
        if (o == kNone) continue;
        const std::uint32_t b = o / 6;
        const auto want = static_cast<std::int8_t>(faces.same[hf] ? -sign[a] : sign[a]);
        if (sign[b] == 0) {
          sign[b] = want;
          component[b] = comp;
          queue.push_back(b);
        } else if (sign[b] != want) {
          throw TopologyError(TopologyError::Kind::InconsistentOrientation, b,
                              cell_name(b) + " cannot be oriented consistently with its neighbours (cell " +
                                  std::to_string(a) + " across its face " + std::to_string(o % 6) +
                                  " disagrees with the others): the cells of its component form a non-orientable "
                                  "complex (a ring of cells closed with a twist)");
        }
      }
    }
  }

  // Outward: the sign of each component's volume, with the relative flips applied.
  for (std::size_t h = 0; h < nh; ++h) {
    HexPoints p{};
    bool ok = true;
    for (std::size_t i = 0; i < 8; ++i) {
      p[static_cast<int>(i)] = points[cells[h][i]];
      ok = ok && finite(p[static_cast<int>(i)]);
    }
    OrientedComponent& oc = r.components[component[h]];
    ++oc.cells;
    if (ok) oc.volume += sign[h] * hex_volume(p);
  }
  for (OrientedComponent& oc : r.components)
    if (oc.volume < 0) {
      oc.turned = true;
      oc.volume = -oc.volume;
    }

  std::vector<std::uint8_t> flip(nh, 0);
  for (std::size_t h = 0; h < nh; ++h) {
    OrientedComponent& oc = r.components[component[h]];
    if ((sign[h] < 0) != oc.turned) {
      flip[h] = 1;
      cells[h] = mirrored(cells[h]);
      ++oc.flipped;
      ++r.flipped;
    }
  }
  if (side_sets && r.flipped) {
    for (SideSet& s : *side_sets)
      for (HalfFaceId& hf : s.faces) {
        const std::size_t h = hex_of(hf).idx();
        if (h < nh && flip[h]) hf = half_face(HexId(static_cast<std::uint32_t>(h)), hex::kMirrorFace[static_cast<std::size_t>(local_face_of(hf))]);
      }
    normalise(*side_sets);
  }
  return r;
}

OrientResult orient(RawMesh& raw) { return orient_cells(raw.points, raw.cells, &raw.side_sets); }

std::string orient_summary(const OrientResult& r) {
  return "flipped " + std::to_string(r.flipped) + " of " + std::to_string(r.cells) + " cells (" +
         std::to_string(r.components.size()) + (r.components.size() == 1 ? " component)" : " components)");
}

HexMesh assemble_oriented(const std::string& name, RawMesh raw, OrientResult* result) {
  OrientResult r;
  try {
    r = orient(raw);
  } catch (const TopologyError& e) {
    throw TopologyError(e.kind(), e.hex(), name + ": " + e.what());
  }
  HexMesh mesh = io::assemble(name, std::move(raw));
  if (result) *result = std::move(r);
  return mesh;
}

HexMesh read_mesh_oriented(const std::string& path, MeshFormat format, OrientResult* result) {
  return assemble_oriented(path, read_raw_mesh(path, format), result);
}

}  // namespace hexdual
