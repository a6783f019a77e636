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

}  // namespace

BENCHMARK(BM_BuildKernel)->Arg(60)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->Iterations(6);
BENCHMARK_MAIN();
