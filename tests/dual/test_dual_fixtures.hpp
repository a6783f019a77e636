// Hand-built meshes for the dual/ tests: grids (built here, independently of core's grid
// builder), random renumbering, a pillowed hex, a twisted ring (self-intersecting sheet),
// a spiral band (self-touching sheet) and a reader for the thesis's node tables.
#pragma once

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <queue>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/hex_tables.hpp"

namespace fixtures {

using hexdual::HexCell;
using hexdual::HexMesh;
using hexdual::Vec3;

struct Cells {
  std::vector<Vec3> points;
  std::vector<HexCell> cells;
  [[nodiscard]] HexMesh mesh() const { return HexMesh(points, cells); }
};

/// nx x ny x nz unit cells; vertex (i,j,k) = i + (nx+1)(j + (ny+1)k), hex i-fastest.
inline Cells grid_cells(int nx, int ny, int nz, Vec3 origin = {}) {
  Cells g;
  auto vid = [&](int i, int j, int k) {
    return static_cast<std::uint32_t>(i + (nx + 1) * (j + (ny + 1) * k));
  };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) g.points.push_back(origin + Vec3{double(i), double(j), double(k)});
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        HexCell c{};
        for (int q = 0; q < 8; ++q) {
          const auto& cc = hexdual::hex::kCornerCoords[q];
          c[q] = vid(i + cc[0], j + cc[1], k + cc[2]);
        }
        g.cells.push_back(c);
      }
  return g;
}

inline HexMesh grid(int nx, int ny, int nz) { return grid_cells(nx, ny, nz).mesh(); }

/// Appends b's vertices and hexes to a (disjoint union).
inline Cells disjoint_union(Cells a, const Cells& b) {
  const auto off = static_cast<std::uint32_t>(a.points.size());
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  for (HexCell c : b.cells) {
    for (auto& v : c) v += off;
    a.cells.push_back(c);
  }
  return a;
}

/// Random permutation of the hexes and of the vertices, and a random one of the 24
/// orientation-preserving cube symmetries applied to each hex's corner order.
inline Cells renumber(const Cells& in, std::mt19937& rng) {
  Cells out;
  std::vector<std::uint32_t> vperm(in.points.size()), hperm(in.cells.size());
  for (std::size_t i = 0; i < vperm.size(); ++i) vperm[i] = static_cast<std::uint32_t>(i);
  for (std::size_t i = 0; i < hperm.size(); ++i) hperm[i] = static_cast<std::uint32_t>(i);
  std::shuffle(vperm.begin(), vperm.end(), rng);
  std::shuffle(hperm.begin(), hperm.end(), rng);
  out.points.resize(in.points.size());
  for (std::size_t v = 0; v < vperm.size(); ++v) out.points[vperm[v]] = in.points[v];
  std::vector<int> rotations;
  for (int s = 0; s < hexdual::hex::kSymmetries; ++s)
    if (hexdual::hex::kCubeSymmetries[s].preserves_orientation) rotations.push_back(s);
  std::uniform_int_distribution<std::size_t> pick(0, rotations.size() - 1);
  out.cells.resize(in.cells.size());
  for (std::size_t h = 0; h < hperm.size(); ++h) {
    const auto& sym = hexdual::hex::kCubeSymmetries[rotations[pick(rng)]];
    HexCell c{};
    for (int q = 0; q < 8; ++q) c[sym.corner[q]] = vperm[in.cells[h][q]];
    out.cells[hperm[h]] = c;
  }
  return out;
}

/// A 3x3x3 grid whose centre hex is pillowed: the centre cube is replaced by a smaller
/// inner cube (8 new vertices at 1/3 and 2/3 of it) and 6 hexes, each between one face
/// of the old centre hex and the matching face of the inner cube. 27 - 1 + 7 = 33 hexes.
/// The new sheet is the one through the 8 edges joining old and new corners: closed,
/// crossing the 6 surrounding hexes and the 12 faces between them (a sphere).
inline Cells pillowed_centre() {
  Cells g = grid_cells(3, 3, 3);
  const std::size_t centre = 13;  // cell (1,1,1)
  const HexCell outer = g.cells[centre];
  g.cells.erase(g.cells.begin() + static_cast<long>(centre));
  HexCell inner{};
  for (int q = 0; q < 8; ++q) {
    const auto& cc = hexdual::hex::kCornerCoords[q];
    inner[q] = static_cast<std::uint32_t>(g.points.size());
    g.points.push_back(Vec3{1 + (1 + cc[0]) / 3.0, 1 + (1 + cc[1]) / 3.0, 1 + (1 + cc[2]) / 3.0});
  }
  g.cells.push_back(inner);
  // Hex on face f: its bottom is the inner face, its top the old face, both listed
  // counter-clockwise seen from outside the cube so that bottom-to-top is outward.
  for (int f = 0; f < 6; ++f) {
    HexCell c{};
    for (int i = 0; i < 4; ++i) {
      c[i] = inner[hexdual::hex::kFaceCorners[f][i]];
      c[i + 4] = outer[hexdual::hex::kFaceCorners[f][i]];
    }
    g.cells.push_back(c);
  }
  return g;
}

/// A ring of n hexes around the z axis whose square cross-section turns by 90 degrees
/// on the way round, so the last hex is glued to the first with the section's corners
/// shifted by one. The two sheets of the section's sides (sides 0,2 and sides 1,3 of
/// each section) are joined by the twist into ONE sheet that every hex carries on two
/// axes: a self-intersecting sheet. It is a Moebius band (V = 4n section sides, E = 2n
/// links through the sections + 4n through the boundary side faces, F = 2n quads,
/// euler 0, one boundary loop of 4n links, non-orientable). The other n sheets are the
/// single-hex disks of the n tangential edge quadruples; the closed chord runs round the
/// ring and the 2n others cross one hex each.
inline Cells twisted_ring(int n, int quarter_turns = 1) {
  Cells g;
  const double R = 3;
  // Corners listed clockwise in the (radial, z) plane, so that a section's corner order
  // seen along the direction of travel makes right-handed hexes; sections turn by
  // -quarter_turns * 90 degrees in total, which maps corner k of the last section onto
  // corner k + quarter_turns of the first.
  const double su[4] = {-1, -1, 1, 1}, sw[4] = {-1, 1, 1, -1};
  for (int i = 0; i < n; ++i) {
    const double th = 2 * std::numbers::pi * i / n;
    const double phi = -quarter_turns * (std::numbers::pi / 2) * i / n;
    for (int k = 0; k < 4; ++k) {
      const double u = std::cos(phi) * su[k] - std::sin(phi) * sw[k];
      const double w = std::sin(phi) * su[k] + std::cos(phi) * sw[k];
      g.points.push_back(Vec3{(R + u) * std::cos(th), (R + u) * std::sin(th), w});
    }
  }
  auto s = [&](int i, int k) {
    if (i == n) return static_cast<std::uint32_t>((k + quarter_turns) % 4);
    return static_cast<std::uint32_t>(4 * i + k);
  };
  for (int i = 0; i < n; ++i)
    g.cells.push_back({s(i, 0), s(i, 1), s(i, 2), s(i, 3), s(i + 1, 0), s(i + 1, 1), s(i + 1, 2), s(i + 1, 3)});
  return g;
}

/// A planar spiral band of `quads` quads, `per_turn` per turn, extruded one layer in z.
/// Base vertex k sits at angle 2*pi*k/per_turn and radius 1 + k/per_turn; base quad k is
/// (k, k+per_turn, k+per_turn+1, k+1): consecutive turns share their rails, so the band
/// fills an annulus with a spiral seam and is a manifold. Its rungs (k, k+per_turn) form
/// one chord winding round; the rung (k, k+per_turn) ends where the rung (k+per_turn,
/// k+2*per_turn) starts, and no quad holds both: the sheet of the rungs (the rungs at
/// z = 0 and z = 1) is self-touching along the seam. The other sheets are: the vertical
/// edges (one sheet), and per_turn rail sheets (quads k = r mod per_turn).
inline Cells spiral_band(int per_turn, int quads) {
  Cells g;
  const int nv = quads + per_turn + 1;
  for (int z = 0; z < 2; ++z)
    for (int k = 0; k < nv; ++k) {
      const double th = 2 * std::numbers::pi * k / per_turn, r = 1 + double(k) / per_turn;
      g.points.push_back(Vec3{r * std::cos(th), r * std::sin(th), double(z)});
    }
  const auto up = static_cast<std::uint32_t>(nv);
  for (int k = 0; k < quads; ++k) {
    const auto a = static_cast<std::uint32_t>(k), b = static_cast<std::uint32_t>(k + per_turn);
    g.cells.push_back({a, b, b + 1, a + 1, a + up, b + up, b + 1 + up, a + 1 + up});
  }
  return g;
}

/// The thesis's node tables, read here independently of core: '#' comments, "nodes N" and
/// N lines "id x y z", "hexes M" and M lines "id n1..n8" (1-based). Corners are taken in
/// VTK order (1-4 one face, 5 above 1); hexes whose shared faces disagree in orientation
/// with an already placed neighbour are mirrored (breadth-first from hex 0).
inline Cells read_thesis_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  Cells g;
  std::string line, word;
  std::size_t nn = 0, nh = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    ss >> word;
    if (word == "nodes") {
      ss >> nn;
      g.points.assign(nn, Vec3{});
      for (std::size_t i = 0; i < nn && std::getline(in, line);) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream ls(line);
        std::size_t id = 0;
        std::string x, y, z;
        ls >> id >> x >> y >> z;
        g.points.at(id - 1) = Vec3{std::strtod(x.c_str(), nullptr), std::strtod(y.c_str(), nullptr), std::strtod(z.c_str(), nullptr)};
        ++i;
      }
    } else if (word == "hexes") {
      ss >> nh;
      g.cells.assign(nh, HexCell{});
      for (std::size_t i = 0; i < nh && std::getline(in, line);) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream ls(line);
        std::size_t id = 0;
        ls >> id;
        for (int q = 0; q < 8; ++q) {
          std::uint32_t v = 0;
          ls >> v;
          g.cells.at(id - 1)[q] = v - 1;
        }
        ++i;
      }
    }
  }
  // Orientation: a face seen from its two hexes must have opposite cyclic orders.
  using Key = std::array<std::uint32_t, 4>;
  auto key = [](std::array<std::uint32_t, 4> f) {
    std::sort(f.begin(), f.end());
    return f;
  };
  auto face = [&](std::size_t h, int f) {
    std::array<std::uint32_t, 4> r{};
    for (int i = 0; i < 4; ++i) r[i] = g.cells[h][hexdual::hex::kFaceCorners[f][i]];
    return r;
  };
  std::map<Key, std::vector<std::size_t>> by_face;
  for (std::size_t h = 0; h < nh; ++h)
    for (int f = 0; f < 6; ++f) by_face[key(face(h, f))].push_back(h);
  auto same_direction = [](const std::array<std::uint32_t, 4>& a, const std::array<std::uint32_t, 4>& b) {
    int i = 0;
    while (b[i] != a[0]) ++i;
    return b[(i + 1) % 4] == a[1];
  };
  std::vector<int> done(nh, 0);
  for (std::size_t root = 0; root < nh; ++root) {
    if (done[root]) continue;
    done[root] = 1;
    std::queue<std::size_t> q;
    q.push(root);
    while (!q.empty()) {
      const std::size_t h = q.front();
      q.pop();
      for (int f = 0; f < 6; ++f) {
        const auto fa = face(h, f);
        for (std::size_t h2 : by_face[key(fa)]) {
          if (h2 == h || done[h2]) continue;
          for (int f2 = 0; f2 < 6; ++f2) {
            const auto fb = face(h2, f2);
            if (key(fb) != key(fa)) continue;
            if (same_direction(fa, fb)) {
              HexCell m{};
              for (int c = 0; c < 8; ++c) m[c] = g.cells[h2][hexdual::hex::kMirrorX[c]];
              g.cells[h2] = m;
            }
            break;
          }
          done[h2] = 1;
          q.push(h2);
        }
      }
    }
  }
  return g;
}

}  // namespace fixtures
