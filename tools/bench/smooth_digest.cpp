// Prints a digest of smooth()'s output (core/smooth.hpp) on fixed cases, one line per case:
// a 64-bit FNV-1a hash of every output coordinate's bits, the distinct nodes moved, the
// rounds run and the minimum and average scaled Jacobian after. Two builds whose lines are
// equal smooth these cases bit for bit alike: the check a speed-up that must not change a
// result is held to (tools/dev/smooth_digest.sh runs this and the documentation's commands
// with two builds and compares them).
//   build/tools/smooth_digest            every case (about a minute on one core)
//   build/tools/smooth_digest --quick    the small cases only (a few seconds)
// Run from the repository's root (the terrain case reads tools/examples/jacksboro_fault_dem.asc;
// --dem FILE names another).
// Cases: the benchmark's three inputs (tools/bench/bench_smooth.cpp: a perturbed grid, a
// ball, a pillowed grid) at 20^3 and at its 10^5-hex size, 1 and 10 rounds, 1 and 2
// threads; tests/core/test_smooth.cpp's 300 random tangled meshes with their random options
// (frozen masks, fixed boundaries, no Laplacian, few evaluations), one hash over all; a
// terrain grid of the bundled DEM with its nodes displaced vertically (surface nodes);
// every option of SmoothOptions away from its default once.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "hexdual/core/dem.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/core/smooth.hpp"
#include "hexdual/dual/sheet_ops.hpp"

namespace {

using namespace hexdual;

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  void add(const HexMesh& m) {
    for (const Vec3& p : m.points()) add(&p, sizeof p);
  }
};

void print(const std::string& name, std::uint64_t hash, const SmoothReport& r) {
  std::printf("%-34s %016llx moved %zu rounds %d min %.17g ave %.17g\n", name.c_str(),
              static_cast<unsigned long long>(hash), r.moved, r.iterations, r.after.min, r.after.ave);
  std::fflush(stdout);
}

void run(const std::string& name, const HexMesh& in, const SmoothOptions& o) {
  HexMesh m = in;
  const SmoothReport r = smooth(m, o);
  Fnv f;
  f.add(m);
  print(name, f.h, r);
}

// The benchmark's inputs (bench_smooth.cpp, the same construction and seed).
void perturb_interior(HexMesh& m, int n, double amp, std::mt19937& rng) {
  const GridDims d{n, n, n};
  std::uniform_real_distribution<double> u(-amp, amp);
  auto pts = m.points_mutable();
  for (int k = 1; k < n; ++k)
    for (int j = 1; j < n; ++j)
      for (int i = 1; i < n; ++i) {
        Vec3& p = pts[grid_vertex(d, i, j, k)];
        p = p + Vec3{u(rng), u(rng), u(rng)};
      }
}

HexMesh bench_case(int which, int n) {
  std::mt19937 rng(12345);
  HexMesh m = box_grid({n, n, n}, {double(n), double(n), double(n)});
  if (which == 0) {
    perturb_interior(m, n, 0.2, rng);
    return m;
  }
  if (which == 1) {
    const double h = n / 2.0;
    for (Vec3& p : m.points_mutable()) {
      const Vec3 c{p.x - h, p.y - h, p.z - h};
      const double inf = std::max({std::fabs(c.x), std::fabs(c.y), std::fabs(c.z)}), two = std::sqrt(dot(c, c));
      p = two > 0 ? (inf / two) * c : c;
    }
    perturb_interior(m, n, 0.1, rng);
    return m;
  }
  perturb_interior(m, n, 0.1, rng);
  const GridDims d{n, n, n};
  std::vector<HexId> block;
  for (int k = n / 4; k < n / 4 + n / 2; ++k)
    for (int j = n / 4; j < n / 4 + n / 2; ++j)
      for (int i = n / 4; i < n / 4 + n / 2; ++i) block.push_back(HexId(static_cast<std::uint32_t>(grid_hex(d, i, j, k))));
  return pillow(m, block).mesh;
}

// tests/core/test_smooth.cpp's ball: the box's points scaled from max-norm to Euclidean.
HexMesh ball_grid(const GridDims& d) {
  HexMesh m = box_grid(d, {double(d[0]), double(d[1]), double(d[2])});
  for (Vec3& p : m.points_mutable()) {
    const Vec3 c{(p.x - d[0] / 2.0) / d[0], (p.y - d[1] / 2.0) / d[1], (p.z - d[2] / 2.0) / d[2]};
    const double inf = std::max({std::fabs(c.x), std::fabs(c.y), std::fabs(c.z)}), two = std::sqrt(dot(c, c));
    p = two > 0 ? (inf / two) * c : c;
  }
  return m;
}

// The 300 tangled meshes of the property test, with its random options; one hash over all.
void tangled_meshes() {
  std::mt19937 rng(20261224);
  Fnv f;
  SmoothReport last;
  std::size_t moved = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int kind = trial % 3;
    std::uniform_int_distribution<int> dim(3, 6);
    const GridDims d{dim(rng), dim(rng), dim(rng)};
    HexMesh m = kind == 2 ? ball_grid(d) : box_grid(d, {double(d[0]), double(d[1]), double(d[2])});
    const double lo[3] = {0.25, 0.05, 0.2}, hi[3] = {0.5, 0.3, 0.45};
    const double amp = std::uniform_real_distribution<double>(lo[kind], hi[kind])(rng);
    const double cell = kind == 2 ? 1.0 / std::max({d[0], d[1], d[2]}) : 1.0;
    std::uniform_real_distribution<double> u(-amp * cell, amp * cell);
    auto pts = m.points_mutable();
    for (int k = 1; k < d[2]; ++k)
      for (int j = 1; j < d[1]; ++j)
        for (int i = 1; i < d[0]; ++i) pts[grid_vertex(d, i, j, k)] += Vec3{u(rng), u(rng), u(rng)};
    if (kind == 1) {
      std::uniform_real_distribution<double> push(-1.0, 1.0);
      const std::uint32_t v = grid_vertex(d, std::uniform_int_distribution<int>(1, d[0] - 1)(rng),
                                          std::uniform_int_distribution<int>(1, d[1] - 1)(rng),
                                          std::uniform_int_distribution<int>(1, d[2] - 1)(rng));
      pts[v] += Vec3{push(rng), push(rng), push(rng)};
    }
    SmoothOptions o;
    o.iterations = std::uniform_int_distribution<int>(1, 6)(rng);
    o.laplacian = rng() % 4 != 0;
    o.boundary = rng() % 5 == 0 ? BoundaryMode::Fixed : BoundaryMode::Slide;
    o.search_evaluations = std::uniform_int_distribution<int>(8, 64)(rng);
    o.quality_passes = std::uniform_int_distribution<int>(1, 3)(rng);
    if (rng() % 3 == 0) {
      o.frozen.assign(m.n_vertices(), 0);
      for (char& c : o.frozen) c = std::uniform_int_distribution<int>(0, 9)(rng) == 0 ? 1 : 0;
    }
    last = smooth(m, o);
    moved += last.moved;
    f.add(m);
  }
  last.moved = moved;
  print("tangled x300", f.h, last);
}

// A 12x10x4 terrain grid of the bundled DEM, its inner layers displaced vertically.
HexMesh terrain(const char* dem_path) {
  const EsriGrid dem = read_esri_ascii(dem_path);
  TerrainOptions to;
  to.columns_x = 12;
  to.columns_y = 10;
  to.layers = 4;
  HexMesh m = terrain_grid(dem, to).mesh;
  const GridDims d{12, 10, 4};
  std::mt19937 rng(5);
  auto pts = m.points_mutable();
  for (int k = 1; k < d[2]; ++k)
    for (int j = 0; j <= d[1]; ++j)
      for (int i = 0; i <= d[0]; ++i) {
        const std::uint32_t v = grid_vertex(d, i, j, k);
        const double layer = pts[grid_vertex(d, i, j, k + 1)].z - pts[grid_vertex(d, i, j, k - 1)].z;
        pts[v].z += std::uniform_real_distribution<double>(-0.15, 0.15)(rng) * layer;
      }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  const char* dem = "tools/examples/jacksboro_fault_dem.asc";  // from the repository's root
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      quick = true;
    } else if (std::strcmp(argv[i], "--dem") == 0 && i + 1 < argc) {
      dem = argv[++i];
    } else {
      std::fprintf(stderr, "usage: smooth_digest [--quick] [--dem FILE.asc]\n");
      return 2;
    }
  }
  const char* names[3] = {"grid", "ball", "pillowed"};
  for (int which = 0; which < 3; ++which) {
    const HexMesh in = bench_case(which, 20);
    for (const int rounds : {1, 10})
      for (const int threads : {1, 2}) {
        SmoothOptions o;
        o.iterations = rounds;
        o.threads = threads;
        run(std::string(names[which]) + " 20^3 r" + std::to_string(rounds) + " t" + std::to_string(threads), in, o);
      }
  }
  {
    const HexMesh in = bench_case(0, 12);
    SmoothOptions o;
    o.frozen.assign(in.n_vertices(), 0);
    for (std::size_t v = 0; v < o.frozen.size(); v += 3) o.frozen[v] = 1;
    run("grid 12^3 frozen", in, o);
    o = {};
    o.boundary = BoundaryMode::Fixed;
    run("grid 12^3 fixed boundary", in, o);
    o = {};
    o.laplacian = false;
    run("grid 12^3 no laplacian", in, o);
    o = {};
    o.optimise_below = 0.95;
    o.search_evaluations = 16;
    o.quality_passes = 1;
    run("grid 12^3 below 0.95, 16 evals", in, o);
    o = {};
    o.feature_angle_degrees = 10;
    run("ball 12^3 feature 10", bench_case(1, 12), o);
  }
  tangled_meshes();
  run("terrain 12x10x4", terrain(dem), SmoothOptions{});
  if (quick) return 0;
  const int side[3] = {46, 46, 44};
  for (int which = 0; which < 3; ++which) {
    const HexMesh in = bench_case(which, side[which]);
    for (const int rounds : {1, 10}) {
      if (which == 1 && rounds == 10) continue;  // 12 s a run: one round says enough
      SmoothOptions o;
      o.iterations = rounds;
      o.threads = 1;
      run(std::string(names[which]) + " " + std::to_string(side[which]) + "^3 r" + std::to_string(rounds), in, o);
    }
  }
  return 0;
}
