// Mesh file reading and writing.
//
//   ./build/tools/bench_io read FILE     one cold read in this fresh process: prints
//                                        "read_s build_s hexes mesh_bytes read_cpu_s"
//                                        (read_raw_mesh, then the kernel build; the mesh's
//                                        own bytes: kernel, points and attributes; the
//                                        read's CPU time, user + system, which a loaded
//                                        machine does not inflate as it does wall time), as
//                                        tools/bench/io_bench.py and ascii_readers.py run it
//                                        next to VTK's and meshio's readers
//   ./build/tools/bench_io [--benchmark_...]   warm, in-memory: read and write a 100^3
//                                        grid as binary VTU (appended raw) from/to a file
//                                        in /tmp, many iterations; BM_ReadAscii/FORMAT:
//                                        read_raw_mesh_buffer of a 60^3 grid with 15-17
//                                        digit coordinates as ASCII MEDIT, VTK legacy, Gmsh
//                                        2.2 and 4.1 text held in memory (bytes/s: the
//                                        parsing, and the fresh arrays it fills)
#include <benchmark/benchmark.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"

using namespace hexdual;

namespace {

double process_cpu_seconds() {
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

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

/// A 60^3 grid over an odd box (coordinates of 15-17 digits, as real meshes have) as the
/// text of one ASCII format, with its MEDIT references as point and cell data.
std::string ascii_mesh(MeshFormat format) {
  const std::string path = scratch("ascii");
  HexMesh m = box_grid({60, 60, 60}, {1.1, 1.3, 0.7}, {0.3, -1.7, 2.9});
  m.hex_attributes() = {};
  WriteOptions o;
  o.format = MeshFormat::Medit;
  write_mesh(m, path, o);
  m = read_mesh(path, MeshFormat::Medit);  // with the references, as the other formats carry them
  o.format = format;
  write_mesh(m, path, o);
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  std::remove(path.c_str());
  return text.str();
}

void BM_ReadAscii(benchmark::State& state, MeshFormat format) {
  const std::string text = ascii_mesh(format);
  std::size_t hexes = 0;
  for (auto _ : state) {
    RawMesh r = read_raw_mesh_buffer(text, format, "bench");
    hexes = r.cells.size();
    benchmark::DoNotOptimize(r.points.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(text.size()));
  state.counters["hexes/s"] = benchmark::Counter(static_cast<double>(hexes), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["MB"] = static_cast<double>(text.size()) * 1e-6;
}

BENCHMARK(BM_WriteVtu)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadVtu)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadAscii, mesh, MeshFormat::Medit)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadAscii, vtk, MeshFormat::VtkLegacy)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadAscii, msh22, MeshFormat::Gmsh22)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadAscii, msh41, MeshFormat::Gmsh41)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "read") == 0) {
    using Clock = std::chrono::steady_clock;
    try {
      const double c0 = process_cpu_seconds();
      const auto t0 = Clock::now();
      RawMesh raw = read_raw_mesh(argv[2]);
      const auto t1 = Clock::now();
      const double read_cpu = process_cpu_seconds() - c0;
      std::size_t attr_bytes = 0;
      for (const auto* v : {&raw.point_data, &raw.cell_data})
        for (const Attribute& a : *v) attr_bytes += a.size() * (a.is_int() ? 4 : 8);
      const HexMesh mesh(std::move(raw.points), std::move(raw.cells));
      const auto t2 = Clock::now();
      std::printf("%.6f %.6f %zu %zu %.6f\n", std::chrono::duration<double>(t1 - t0).count(),
                  std::chrono::duration<double>(t2 - t1).count(), mesh.n_hexes(), mesh.memory_bytes() + attr_bytes, read_cpu);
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
