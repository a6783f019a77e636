// Benchmarks of smoothing (core/smooth.hpp): the cost of one round on perturbed n^3 unit
// grids, n = 20, 40, 80 (8,000 to 512,000 hexes), to show it linear in the mesh size.
// Every interior node is displaced by up to 0.2 of a cell along each axis (a fixed seed:
// the same fraction of hexes, about a fifth, falls below the quality pass's 0.8 at every
// size). Each iteration copies the mesh (untimed) and runs smooth() with iterations = 1:
//   mode 0  the whole round (Laplacian pass + quality passes);
//   mode 1  the Laplacian pass alone;
//   mode 2  the quality passes alone.
// Counters: hexes/s and ns/hex of one round on one core; "below" is the fraction of hexes
// below 0.8 before the round.
//   ./build/tools/bench_smooth --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <map>
#include <random>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/core/smooth.hpp"

namespace {

using namespace hexdual;

const HexMesh& perturbed(int n) {
  static std::map<int, HexMesh> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  const GridDims d{n, n, n};
  HexMesh m = box_grid(d, {double(n), double(n), double(n)});
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  auto pts = m.points_mutable();
  for (int k = 1; k < n; ++k)
    for (int j = 1; j < n; ++j)
      for (int i = 1; i < n; ++i) {
        Vec3& p = pts[grid_vertex(d, i, j, k)];
        p = p + Vec3{u(rng), u(rng), u(rng)};
      }
  return cache.emplace(n, std::move(m)).first->second;
}

void BM_SmoothRound(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int mode = static_cast<int>(state.range(1));
  const HexMesh& input = perturbed(n);
  SmoothOptions o;
  o.iterations = 1;
  o.laplacian = mode != 2;
  if (mode == 1) o.optimise_below = -10;  // no hex below: the quality passes do nothing
  double below = 0;
  for (const double q : scaled_jacobians(input)) below += q < 0.8 ? 1 : 0;
  for (auto _ : state) {
    state.PauseTiming();
    HexMesh m = input;
    state.ResumeTiming();
    const SmoothReport r = smooth(m, o);
    benchmark::DoNotOptimize(r.moved);
    state.PauseTiming();
    { HexMesh drop = std::move(m); }
    state.ResumeTiming();
  }
  const auto hexes = static_cast<double>(input.n_hexes());
  state.counters["hexes"] = hexes;
  state.counters["below"] = below / hexes;
  state.counters["hexes/s"] = benchmark::Counter(hexes, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["ns/hex"] =
      benchmark::Counter(hexes * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_SmoothRound)
    ->ArgsProduct({{20, 40, 80}, {0, 1, 2}})
    ->ArgNames({"n", "mode"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_MAIN();
