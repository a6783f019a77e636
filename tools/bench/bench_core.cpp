// Benchmarks of the core kernel: building the half-face structure from a cell list.
//
// Reports hexes/s and bytes per hex (topology + incidences, and with points). The
// grid's cells are made once per size outside the timed loop; each iteration copies
// them (untimed) and builds a fresh HexMesh (timed).
//   ./build/tools/bench_core --benchmark_counters_tabular=true
// 60^3 is the size to count instructions on (docs/performance.md):
//   valgrind --tool=callgrind --toggle-collect='hexdual::HexMesh::HexMesh*' ./build/tools/bench_core --benchmark_filter=BM_BuildKernel/60
// collects the 6 timed builds only (the copies are outside the constructor): Ir / 1,296,000.
#include <benchmark/benchmark.h>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/orient.hpp"

using namespace hexdual;

namespace {

struct Lattice {
  std::vector<Vec3> points;
  std::vector<HexCell> cells;
};

Lattice lattice(int n) {
  Lattice l;
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) l.points.push_back({double(i), double(j), double(k)});
  auto id = [&](int i, int j, int k) { return static_cast<std::uint32_t>(i + (n + 1) * (j + (n + 1) * k)); };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        l.cells.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                           id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  return l;
}

void BM_BuildKernel(benchmark::State& state) {
  const Lattice l = lattice(static_cast<int>(state.range(0)));
  std::size_t bytes = 0, topo = 0;
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<Vec3> pts = l.points;
    std::vector<HexCell> cells = l.cells;
    state.ResumeTiming();
    HexMesh m(std::move(pts), std::move(cells));
    benchmark::DoNotOptimize(m.n_edges());
    bytes = m.memory_bytes();
    topo = bytes - m.points().size() * sizeof(Vec3);
    state.PauseTiming();
    { HexMesh drop = std::move(m); }
    state.ResumeTiming();
  }
  const auto n = static_cast<double>(l.cells.size());
  state.counters["hexes"] = n;
  state.counters["hexes/s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["B/hex"] = static_cast<double>(bytes) / n;
  state.counters["topo_B/hex"] = static_cast<double>(topo) / n;
}

// orient_cells (core/orient.hpp) on the lattice with every other cell mirrored (a
// checkerboard, so that every shared face is a conflict and half the cells flip): what
// `hexdual orient` and --orient add to a read, beside the kernel build above.
void BM_OrientCells(benchmark::State& state) {
  Lattice l = lattice(static_cast<int>(state.range(0)));
  for (std::size_t h = 0; h < l.cells.size(); h += 2) l.cells[h] = mirrored(l.cells[h]);
  std::size_t flipped = 0;
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<HexCell> cells = l.cells;
    state.ResumeTiming();
    flipped = orient_cells(l.points, cells).flipped;
    benchmark::DoNotOptimize(cells.data());
  }
  const auto n = static_cast<double>(l.cells.size());
  state.counters["hexes"] = n;
  state.counters["flipped"] = static_cast<double>(flipped);
  state.counters["hexes/s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_BuildKernel)->Arg(60)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->Iterations(6);
BENCHMARK(BM_OrientCells)->Arg(60)->Arg(100)->Unit(benchmark::kMillisecond)->Iterations(4);
BENCHMARK_MAIN();
