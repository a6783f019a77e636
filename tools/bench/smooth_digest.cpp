// Prints a digest of smooth()'s output (core/smooth.hpp) on fixed cases, one line per case:
// a 64-bit FNV-1a hash of every output coordinate's bits, the distinct nodes moved, the
// rounds run and the minimum and average scaled Jacobian after. Two builds whose lines are
// equal smooth these cases bit for bit alike: the check a speed-up that must not change a
// result is held to (tools/dev/smooth_digest.sh runs this and the documentation's commands
// with two builds and compares them).
//   build/tools/smooth_digest            every case (about a minute on one core)
//   build/tools/smooth_digest --quick    the small cases only (a few seconds)
// Cases: the benchmark's three inputs (smooth_cases.hpp: a perturbed grid, a ball, a
// pillowed grid) at 20^3 and at its 10^5-hex size, 1 and 10 rounds, 1 and 2 threads, and its
// curved case (rockerarm.mesh split 1-to-8 once: surface nodes on a CAD part), 1 round; 300
// random tangled meshes with random options (frozen masks, fixed boundaries, no Laplacian,
// few evaluations), one hash over all; every option of SmoothOptions away from its default
// once. (Terrain, surface nodes on a DEM: the script's command-line cases.)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/core/smooth.hpp"
#include "smooth_cases.hpp"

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

// Random tangled meshes with random options (as tests/core/test_smooth.cpp's property
// test draws them: box grids of 3..6 cells per axis displaced by up to 0.25..0.5 of a cell,
// or by 0.05..0.3 with one node pushed through its neighbours, or balls displaced by
// 0.2..0.45; frozen masks, fixed boundaries, no Laplacian, few evaluations): one hash over 300.
void tangled_meshes() {
  std::mt19937 rng(20261224);
  Fnv f;
  SmoothReport last;
  std::size_t moved = 0;
  const auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  const auto integer = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  for (int trial = 0; trial < 300; ++trial) {
    const int kind = trial % 3;
    const GridDims d{integer(3, 6), integer(3, 6), integer(3, 6)};
    HexMesh m = box_grid(d, {double(d[0]), double(d[1]), double(d[2])});
    if (kind == 2) bench::map_to_ball(m, {d[0] / 2.0, d[1] / 2.0, d[2] / 2.0});
    const double lo[3] = {0.25, 0.05, 0.2}, hi[3] = {0.5, 0.3, 0.45};
    bench::perturb_interior(m, d, uniform(lo[kind], hi[kind]), rng);
    if (kind == 1) {  // one node pushed through its neighbours (each draw in its own statement: a fixed order)
      const int i = integer(1, d[0] - 1), j = integer(1, d[1] - 1), k = integer(1, d[2] - 1);
      const Vec3 push{uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)};
      m.points_mutable()[grid_vertex(d, i, j, k)] += push;
    }
    SmoothOptions o;
    o.iterations = integer(1, 6);
    o.laplacian = rng() % 4 != 0;
    o.boundary = rng() % 5 == 0 ? BoundaryMode::Fixed : BoundaryMode::Slide;
    o.search_evaluations = integer(8, 64);
    o.quality_passes = integer(1, 3);
    if (rng() % 3 == 0) {
      o.frozen.assign(m.n_vertices(), 0);
      for (char& c : o.frozen) c = integer(0, 9) == 0 ? 1 : 0;
    }
    last = smooth(m, o);
    moved += last.moved;
    f.add(m);
  }
  last.moved = moved;
  print("tangled x300", f.h, last);
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      quick = true;
    } else {
      std::fprintf(stderr, "usage: smooth_digest [--quick]\n");
      return 2;
    }
  }
  const char* names[3] = {"grid", "ball", "pillowed"};
  for (int which = 0; which < 3; ++which) {
    const HexMesh in = bench::smoothing_case(which, 20);
    for (const int rounds : {1, 10})
      for (const int threads : {1, 2}) {
        SmoothOptions o;
        o.iterations = rounds;
        o.threads = threads;
        run(std::string(names[which]) + " 20^3 r" + std::to_string(rounds) + " t" + std::to_string(threads), in, o);
      }
  }
  {
    const HexMesh in = bench::smoothing_case(0, 12);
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
    run("ball 12^3 feature 10", bench::smoothing_case(1, 12), o);
  }
  tangled_meshes();
  if (quick) return 0;
  const int side[3] = {46, 46, 44};
  for (int which = 0; which < 3; ++which) {
    const HexMesh in = bench::smoothing_case(which, side[which]);
    for (const int rounds : {1, 10}) {
      if (which == 1 && rounds == 10) continue;  // 12 s a run: one round says enough
      SmoothOptions o;
      o.iterations = rounds;
      o.threads = 1;
      run(std::string(names[which]) + " " + std::to_string(side[which]) + "^3 r" + std::to_string(rounds), in, o);
    }
  }
  {  // the benchmark's curved case at size 0 (rockerarm.mesh split once, 84,800 hexes), 1 and 2 threads
    const HexMesh in = bench::smoothing_case(3, 1);
    for (const int threads : {1, 2}) {
      SmoothOptions o;
      o.iterations = 1;
      o.threads = threads;
      run("rockerarm split r1 t" + std::to_string(threads), in, o);
    }
  }
  return 0;
}
