// Benchmarks of 2-refinement (refine/refine.hpp) on box grids: the design's 64^3 grid with
// a centred 32^3 block and 128^3 with a centred 64^3 block, and one-, two- and
// three-directional refinement of 100^3 and 200^3 grids with a zone of about 1/8 of the
// cells (one-directional: the top n/8 layers; two-directional: a centred column of
// round(n/sqrt 8)^2 cells through the grid; three-directional: the centred (n/2)^3 block).
//
// Timed: refine() without reading or writing files: the lattice view of the grid, marking,
// closure, planning (6 family orders), plan validation, template instantiation with the
// kernel build of the result, the dual/ conformity check and the quality table. Counters:
// output hexes per second, the phases' seconds, and the process's peak resident memory
// (getrusage) after the runs, which includes the input grid.
//   ./build/tools/bench_refine --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <sys/resource.h>

#include "hexdual/core/grid.hpp"
#include "hexdual/refine/refine.hpp"

using namespace hexdual;
using namespace hexdual::refine;

namespace {

RegionSpec box_spec(int i0, int i1, int j0, int j1, int k0, int k1) {
  return parse_region("box:" + std::to_string(i0) + "-" + std::to_string(i1) + "," + std::to_string(j0) + "-" +
                      std::to_string(j1) + "," + std::to_string(k0) + "-" + std::to_string(k1));
}

void run(benchmark::State& state, int n, const RegionSpec& spec) {
  const HexMesh grid = box_grid({n, n, n}, {double(n), double(n), double(n)});
  RefineOptions o;
  o.regions = {spec};
  double plan = 0, inst = 0, check = 0;
  std::size_t out = 0;
  for (auto _ : state) {
    state.PauseTiming();
    HexMesh copy = grid;
    state.ResumeTiming();
    RefineResult r = hexdual::refine::refine_grid(std::move(copy), o);
    out = r.mesh.n_hexes();
    plan += r.iterations[1].seconds_plan;
    inst += r.iterations[1].seconds_instantiate;
    check += r.iterations[1].seconds_check;
    state.PauseTiming();
    { RefineResult drop = std::move(r); }
    state.ResumeTiming();
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["out_hexes"] = static_cast<double>(out);
  state.counters["out_hexes/s"] = benchmark::Counter(static_cast<double>(out), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["plan_s"] = plan / it;
  state.counters["inst_s"] = inst / it;
  state.counters["check_s"] = check / it;
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["peak_MiB"] = static_cast<double>(ru.ru_maxrss) / 1024.0;
}

void BM_RefineCentredBlock(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), q = n / 4;
  run(state, n, box_spec(q, n - q - 1, q, n - q - 1, q, n - q - 1));
}

void BM_RefineOneDirectional(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  run(state, n, parse_region("top:" + std::to_string(n / 8)));
}

void BM_RefineTwoDirectional(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int w = static_cast<int>(std::lround(n / std::sqrt(8.0)));
  const int lo = (n - w) / 2;
  run(state, n, box_spec(lo, lo + w - 1, lo, lo + w - 1, 0, n - 1));
}

void BM_RefineThreeDirectional(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), q = n / 4;
  run(state, n, box_spec(q, n - q - 1, q, n - q - 1, q, n - q - 1));
}

}  // namespace

BENCHMARK(BM_RefineCentredBlock)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RefineOneDirectional)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_RefineTwoDirectional)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_RefineThreeDirectional)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_MAIN();
