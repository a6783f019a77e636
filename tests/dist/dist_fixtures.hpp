// tests/dist: the random cases and the mesh records the distributed refinement is compared by.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "hexdual/core/grid.hpp"
#include "hexdual/dist/piece.hpp"
#include "hexdual/refine/refine.hpp"

#include "../refine/random_cases.hpp"

namespace dfx {

using namespace hexdual;

/// A grid of unit cells (`hexdual refine --grid`'s) and its refinement options: one or two
/// random boxes (two: concave closure off, so that their union closes to boxes).
struct Case {
  GridDims dims{};
  refine::RefineOptions options;
  std::string text;
};

/// Cells per axis drawn from min_dims .. max_dims (default 1 .. 7).
inline Case random_case(std::mt19937& rng, const GridDims& min_dims = {1, 1, 1}, const GridDims& max_dims = {7, 7, 7}) {
  auto pick = [&](int l, int h) { return std::uniform_int_distribution<int>(l, h)(rng); };
  Case c;
  c.dims = {pick(min_dims[0], max_dims[0]), pick(min_dims[1], max_dims[1]), pick(min_dims[2], max_dims[2])};
  const int boxes = pick(0, 3) == 0 ? 2 : 1;
  c.text = std::to_string(c.dims[0]) + "x" + std::to_string(c.dims[1]) + "x" + std::to_string(c.dims[2]);
  for (int b = 0; b < boxes; ++b) {
    std::string s = "box:";
    for (std::size_t a = 0; a < 3; ++a) {
      const int lo = pick(0, c.dims[a] - 1), hi = pick(lo, c.dims[a] - 1);
      if (a) s += ',';
      s.append(std::to_string(lo)).append("-").append(std::to_string(hi));
    }
    c.options.regions.push_back(refine::parse_region(s));
    c.text += " " + s;
  }
  c.options.concave = boxes == 1;
  c.options.threads = 1;
  return c;
}

inline HexMesh unit_grid(const GridDims& d) { return box_grid(d, {double(d[0]), double(d[1]), double(d[2])}); }

/// The unit grid with every node moved (seeded: the same on every rank): positions whose
/// sums round, so that only the same arithmetic on the same corners gives the same bits.
using rfx::perturbed_grid;

/// The half-lattice key of a point of a refined unit grid, from its coordinates alone
/// (every node of one level lies at a multiple of 1/2: exact in binary), independent of
/// how the pieces named it. -1 for a point off the half lattice.
inline std::int64_t key_of_position(const GridDims& d, const Vec3& p) {
  std::int64_t q[3];
  for (int a = 0; a < 3; ++a) {
    const double h = 2 * p[a];
    if (h != std::floor(h)) return -1;
    q[a] = static_cast<std::int64_t>(h);
  }
  return static_cast<std::int64_t>(dist::half_lattice_key(d, q[0], q[1], q[2]));
}

/// A random case of several levels: levels 1 to 3 (sides up to 10, 8 and 5 cells: a few
/// thousand output hexes at most), one or two boxes or (one case in four) top:N, N = 1..3
/// (finest layers, at every level).
inline Case random_levels_case(std::mt19937& rng) {
  auto pick = [&](int l, int h) { return std::uniform_int_distribution<int>(l, h)(rng); };
  const int levels = pick(1, 3);
  const int side = levels == 1 ? 10 : levels == 2 ? 8 : 5;
  Case c = random_case(rng, {2, 2, 2}, {side, side, side});
  if (pick(0, 3) == 0) {
    const std::string top = "top:" + std::to_string(pick(1, 3));
    c.options.regions = {refine::parse_region(top)};
    c.options.concave = true;
    c.text = c.text.substr(0, c.text.find(' ')) + " " + top;
  }
  c.options.levels = levels;
  c.text += " --levels " + std::to_string(levels);
  return c;
}

/// The scale 2^D of a refined unit grid's points: D the most binary digits after the point
/// of any coordinate (at least 1: the half lattice), so that every point times 2^D is an
/// integer lattice point. From the coordinates alone, not from how anything named them.
inline std::uint64_t finest_scale(const HexMesh& m) {
  int bits = 1;
  for (const Vec3& p : m.points())
    for (int a = 0; a < 3; ++a) {
      double x = p[a];
      int d = 0;
      while (x != std::floor(x) && d < 60) x *= 2, ++d;
      bits = std::max(bits, d);
    }
  return std::uint64_t{1} << bits;
}

/// Every point's key on the lattice of `scale` points per unit cell (dist::lattice_key of
/// its coordinates times scale; -1 off that lattice).
inline std::vector<std::int64_t> scaled_position_keys(const GridDims& d, const HexMesh& m, std::uint64_t scale) {
  std::vector<std::int64_t> key(m.n_vertices());
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    std::int64_t q[3];
    bool on = true;
    for (int a = 0; a < 3; ++a) {
      const double h = double(scale) * m.points()[v][a];
      on = on && h == std::floor(h);
      q[a] = static_cast<std::int64_t>(h);
    }
    key[v] = on ? static_cast<std::int64_t>(dist::lattice_key(d, scale, q[0], q[1], q[2])) : -1;
  }
  return key;
}

/// A mesh as records sortable into one canonical order: per hex its corners' keys in
/// order and its level, template and source cell; per point its key and coordinates.
struct Records {
  std::vector<std::tuple<std::array<std::int64_t, 8>, int, int, int>> hexes;
  std::vector<std::tuple<std::int64_t, double, double, double>> points;
  std::size_t off_lattice = 0;
};

/// Every point's key from its position (a refined unit grid's).
inline std::vector<std::int64_t> position_keys(const GridDims& d, const HexMesh& m) {
  std::vector<std::int64_t> key(m.n_vertices());
  for (std::size_t v = 0; v < m.n_vertices(); ++v) key[v] = key_of_position(d, m.points()[v]);
  return key;
}

/// Every point's key as the rank of its coordinates among the mesh's distinct points
/// (sorted x, y, z): two meshes with the same points bit for bit get the same keys.
inline std::vector<std::int64_t> coordinate_keys(const HexMesh& m) {
  std::vector<std::array<double, 3>> sorted;
  for (const Vec3& p : m.points()) sorted.push_back({p.x, p.y, p.z});
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  std::vector<std::int64_t> key;
  for (const Vec3& p : m.points())
    key.push_back(std::lower_bound(sorted.begin(), sorted.end(), std::array<double, 3>{p.x, p.y, p.z}) - sorted.begin());
  return key;
}

/// The records of m with the keys `key` of its points.
inline Records records(const HexMesh& m, const std::vector<std::int64_t>& key) {
  Records r;
  const auto& lv = m.hex_attributes().get<std::int32_t>(keys::level.name);
  const auto& tp = m.hex_attributes().get<std::int32_t>(keys::template_index.name);
  const auto& sc = m.hex_attributes().get<std::int32_t>(keys::source_cell.name);
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const Vec3 p = m.points()[v];
    r.off_lattice += key[v] < 0;
    r.points.emplace_back(key[v], p.x, p.y, p.z);
  }
  for (std::size_t h = 0; h < m.n_hexes(); ++h) {
    std::array<std::int64_t, 8> k{};
    const HexCell& c = m.cell(HexId(static_cast<std::uint32_t>(h)));
    for (std::size_t i = 0; i < 8; ++i) k[i] = key[c[i]];
    r.hexes.emplace_back(k, lv[h], tp[h], sc[h]);
  }
  std::sort(r.hexes.begin(), r.hexes.end());
  std::sort(r.points.begin(), r.points.end());
  return r;
}

}  // namespace dfx
