// Google Benchmark of range_codegen.cpp's pairs on a 100^3 grid (each pair alternated in
// one run): the index loops against HexMesh::hexes(), vertices() and grid_cells().
//   c++ -std=c++20 -O2 -DNDEBUG -Icore/include tools/dev/range_bench.cpp tools/dev/range_codegen.cpp \
//       build/core/libhexdual_core.a -lbenchmark -lpthread -o /tmp/range_bench && /tmp/range_bench
#include <benchmark/benchmark.h>

#include <vector>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_mesh.hpp"

using namespace hexdual;

double hexes_index(const HexMesh& m);
double hexes_range(const HexMesh& m);
std::size_t vertices_index(const HexMesh& m);
std::size_t vertices_range(const HexMesh& m);
std::uint64_t cells_index(const GridDims& d, const std::uint32_t* a);
std::uint64_t cells_range(const GridDims& d, const std::uint32_t* a);

namespace {
const HexMesh& mesh() {
  static const HexMesh m = box_grid({100, 100, 100});
  return m;
}
const std::vector<std::uint32_t>& values() {
  static const std::vector<std::uint32_t> v(1000000, 3);
  return v;
}
const GridDims kDims{100, 100, 100};
}  // namespace

#define PAIR(name, call)                                     \
  void BM_##name(benchmark::State& s) {                      \
    for (auto _ : s) benchmark::DoNotOptimize(call);         \
  }                                                          \
  BENCHMARK(BM_##name);
PAIR(HexesIndex, hexes_index(mesh()))
PAIR(HexesRange, hexes_range(mesh()))
PAIR(VerticesIndex, vertices_index(mesh()))
PAIR(VerticesRange, vertices_range(mesh()))
PAIR(CellsIndex, cells_index(kDims, values().data()))
PAIR(CellsRange, cells_range(kDims, values().data()))

BENCHMARK_MAIN();
