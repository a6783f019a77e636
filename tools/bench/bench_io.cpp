// Mesh file reading and writing.
//
//   ./build/tools/bench_io read FILE     one cold read in this fresh process: prints
//                                        "read_s build_s hexes mesh_bytes" (read_raw_mesh,
//                                        then the kernel build; the mesh's own bytes:
//                                        kernel, points and attributes), as
//                                        tools/bench/io_bench.py runs it next to VTK's reader
//   ./build/tools/bench_io [--benchmark_...]   warm, in-memory: read and write a 100^3
//                                        grid as binary VTU (appended raw) from/to a file
//                                        in /tmp, many iterations
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"

using namespace hexdual;

namespace {

std::string scratch(const char* name) { return "/tmp/hexdual_bench_io_" + std::to_string(::getpid()) + "_" + name; }

void BM_WriteVtu(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const HexMesh m = box_grid({n, n, n});
  const std::string path = scratch("w.vtu");
  WriteOptions o;
  o.binary = true;
  for (auto _ : state) write_mesh(m, path, o);
  std::remove(path.c_str());
  state.counters["hexes/s"] = benchmark::Counter(static_cast<double>(m.n_hexes()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_ReadVtu(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::string path = scratch("r.vtu");
  WriteOptions o;
  o.binary = true;
  write_mesh(box_grid({n, n, n}), path, o);
  std::size_t hexes = 0;
  for (auto _ : state) {
    RawMesh r = read_raw_mesh(path);
    hexes = r.cells.size();
    benchmark::DoNotOptimize(r.points.data());
  }
  std::remove(path.c_str());
  state.counters["hexes/s"] = benchmark::Counter(static_cast<double>(hexes), benchmark::Counter::kIsIterationInvariantRate);
}

BENCHMARK(BM_WriteVtu)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadVtu)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "read") == 0) {
    using Clock = std::chrono::steady_clock;
    try {
      const auto t0 = Clock::now();
      RawMesh raw = read_raw_mesh(argv[2]);
      const auto t1 = Clock::now();
      std::size_t attr_bytes = 0;
      for (const auto* v : {&raw.point_data, &raw.cell_data})
        for (const Attribute& a : *v) attr_bytes += a.size() * (a.is_int() ? 4 : 8);
      const HexMesh mesh(std::move(raw.points), std::move(raw.cells));
      const auto t2 = Clock::now();
      std::printf("%.6f %.6f %zu %zu\n", std::chrono::duration<double>(t1 - t0).count(),
                  std::chrono::duration<double>(t2 - t1).count(), mesh.n_hexes(), mesh.memory_bytes() + attr_bytes);
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_io: %s\n", e.what());
      return 1;
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
