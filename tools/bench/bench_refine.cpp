// Benchmarks of 2-refinement (refine/refine.hpp) on box grids: the design's 64^3 grid with
// a centred 32^3 block and 128^3 with a centred 64^3 block, and one-, two- and
// three-directional refinement of 100^3 and 200^3 grids with a zone of about 1/8 of the
// cells (one-directional: the top n/8 layers; two-directional: a centred column of
// round(n/sqrt 8)^2 cells through the grid; three-directional: the centred (n/2)^3 block).
//
// BM_Refine*: refine_grid() without reading or writing files: the lattice view of the
// grid, marking, closure, planning (6 family orders), plan validation, template
// instantiation with the kernel build of the result, the dual/ conformity check and the
// quality table (of the input too when the second argument is 1), its quality passes on a
// second thread (BM_RefineCentredBlock1T: all on one). BM_Refine*ToCells: the
// refinement proper, up to the welded points and cells (no kernel, no checks). Counters:
// output hexes per second, the phases' seconds, and the process's peak resident memory
// (getrusage) after the runs, which includes the input grid; the ToCells rows also the
// thread's user and system seconds (system: the kernel zeroing fresh pages) and the rate
// per user second. BM_RefineUnstructuredCentredBlock: the 64^3 case through the path for
// any hex mesh (refine_unstructured_two), the same result as BM_RefineCentredBlock/64/1.
// Released big arrays are kept for reuse (core/memory.hpp): by default
// up to the peak in use, which holds every row's working set; HEXDUAL_RETAIN_MIB=2048,
// the fixed 2 GiB that was the default until 2026-12-22, holds those up to 128^3 only:
//   ./build/tools/bench_refine --benchmark_counters_tabular=true
//   HEXDUAL_RETAIN_MIB=2048 ./build/tools/bench_refine --benchmark_counters_tabular=true --benchmark_filter=ToCells
#include <benchmark/benchmark.h>

#include <cmath>
#include <sys/resource.h>

#include "hexdual/core/grid.hpp"
#include "hexdual/refine/refine.hpp"

#include "../../refine/src/unstructured_two.hpp"  // internal until its entry points are merged

using namespace hexdual;
using namespace hexdual::refine;

namespace {

RegionSpec box_spec(int i0, int i1, int j0, int j1, int k0, int k1) {
  return parse_region("box:" + std::to_string(i0) + "-" + std::to_string(i1) + "," + std::to_string(j0) + "-" +
                      std::to_string(j1) + "," + std::to_string(k0) + "-" + std::to_string(k1));
}

/// Level 1's stage times summed over the benchmark's iterations, reported per iteration
/// as the counters plan_s, inst_s and check_s.
struct StageSeconds {
  double plan = 0, inst = 0, check = 0;
  void add(const IterationReport& level) {
    plan += level.seconds_plan;
    inst += level.seconds_instantiate;
    check += level.seconds_check;
  }
  void report(benchmark::State& state) const {
    const double it = static_cast<double>(state.iterations());
    state.counters["plan_s"] = plan / it;
    state.counters["inst_s"] = inst / it;
    state.counters["check_s"] = check / it;
  }
};

void report(benchmark::State& state, std::size_t out) {
  state.counters["out_hexes"] = static_cast<double>(out);
  state.counters["out_hexes/s"] = benchmark::Counter(static_cast<double>(out), benchmark::Counter::kIsIterationInvariantRate);
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["peak_MiB"] = static_cast<double>(ru.ru_maxrss) / 1024.0;
}

/// The benchmark thread's user and system CPU seconds over the timed parts of a loop
/// (getrusage RUSAGE_THREAD): system time is the kernel faulting in and zeroing fresh
/// pages, which on a virtual machine can cost more than the work itself. Counters
/// user_s / sys_s per iteration, and out_hexes/user_s: the rate of the work alone.
class ThreadTimes {
 public:
  void start() { begin_ = now(); }
  void stop() {
    const auto [u, s] = now();
    user_ += u - begin_.first;
    sys_ += s - begin_.second;
  }
  void report(benchmark::State& state, std::size_t out) const {
    const double it = static_cast<double>(state.iterations());
    state.counters["user_s"] = user_ / it;
    state.counters["sys_s"] = sys_ / it;
    if (user_ > 0) state.counters["out/user_s"] = static_cast<double>(out) * it / user_;
  }

 private:
  static std::pair<double, double> now() {
    rusage ru{};
    getrusage(RUSAGE_THREAD, &ru);
    auto sec = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
    return {sec(ru.ru_utime), sec(ru.ru_stime)};
  }
  std::pair<double, double> begin_{};
  double user_ = 0, sys_ = 0;
};

/// The whole of refine_grid (state.range(1) = 1: with the input's quality table) on
/// `threads` threads (RefineOptions::threads).
void run(benchmark::State& state, int n, const RegionSpec& spec, int threads = RefineOptions{}.threads) {
  const HexMesh grid = box_grid({n, n, n}, {double(n), double(n), double(n)});
  RefineOptions o;
  o.regions = {spec};
  o.input_quality = state.range(1) != 0;
  o.threads = threads;
  StageSeconds seconds;
  std::size_t out = 0;
  for (auto _ : state) {
    state.PauseTiming();
    HexMesh copy = grid;
    state.ResumeTiming();
    RefineResult r = hexdual::refine::refine_grid(std::move(copy), o);
    out = r.mesh.n_hexes();
    seconds.add(r.iterations[1]);
    state.PauseTiming();
    { RefineResult drop = std::move(r); }
    state.ResumeTiming();
  }
  seconds.report(state);
  report(state, out);
}

/// Refinement proper: lattice view, marking, closure, planning (6 orders), validation and
/// the templates placed and welded into points and cells; no kernel build, no checks.
void run_to_cells(benchmark::State& state, int n, const RegionSpec& spec) {
  const HexMesh grid = box_grid({n, n, n}, {double(n), double(n), double(n)});
  const RegionSpec specs[1] = {spec};
  auto refine_to_cells = [&](HexMesh copy) {
    const LatticeMesh lm = start_refinement(std::move(copy));
    const auto marked = mark_region(lm, specs);
    ClosureReport cr;
    const auto zones = close_region(lm, marked, true, cr);
    const RefinementPlan plan = plan_refinement(lm, zones);
    if (!validate_plan(lm, plan).empty()) state.SkipWithError("plan not sound");
    return instantiate_cells(lm, plan, 1);
  };
  // One untimed run first: the iterations then find the blocks it released warm when the
  // retention (core/memory.hpp) holds the working set, as in a program that refines mesh
  // after mesh; with HEXDUAL_RETAIN_MIB=2048 the 200^3 rows still touch fresh pages.
  { RefinedCells warm = refine_to_cells(grid); }
  std::size_t out = 0;
  ThreadTimes times;
  for (auto _ : state) {
    state.PauseTiming();
    HexMesh copy = grid;
    times.start();
    state.ResumeTiming();
    RefinedCells cells = refine_to_cells(std::move(copy));
    out = cells.cells.size();
    state.PauseTiming();
    times.stop();
    { RefinedCells drop = std::move(cells); }
    state.ResumeTiming();
  }
  times.report(state, out);
  report(state, out);
}

RegionSpec centred_block(int n) {
  const int q = n / 4;
  return box_spec(q, n - q - 1, q, n - q - 1, q, n - q - 1);
}
RegionSpec top_layers(int n) { return parse_region("top:" + std::to_string(n / 8)); }
RegionSpec column(int n) {
  const int w = static_cast<int>(std::lround(n / std::sqrt(8.0)));
  const int lo = (n - w) / 2;
  return box_spec(lo, lo + w - 1, lo, lo + w - 1, 0, n - 1);
}

// The design's cases: 64^3 with a centred 32^3 block, 128^3 with a centred 64^3 block.
void BM_RefineCentredBlock(benchmark::State& state) { run(state, static_cast<int>(state.range(0)), centred_block(static_cast<int>(state.range(0)))); }
void BM_RefineCentredBlock1T(benchmark::State& state) { run(state, static_cast<int>(state.range(0)), centred_block(static_cast<int>(state.range(0))), 1); }
void BM_RefineCentredBlockToCells(benchmark::State& state) { run_to_cells(state, static_cast<int>(state.range(0)), centred_block(static_cast<int>(state.range(0)))); }
// Zones of 1/8 of the cells: one-directional (top n/8 layers), two-directional (a centred
// column of round(n/sqrt 8)^2 cells through the grid), three-directional (the centred
// (n/2)^3 block).
void BM_RefineOneDirectional(benchmark::State& state) { run(state, static_cast<int>(state.range(0)), top_layers(static_cast<int>(state.range(0)))); }
void BM_RefineTwoDirectional(benchmark::State& state) { run(state, static_cast<int>(state.range(0)), column(static_cast<int>(state.range(0)))); }
void BM_RefineThreeDirectional(benchmark::State& state) { run(state, static_cast<int>(state.range(0)), centred_block(static_cast<int>(state.range(0)))); }
void BM_RefineOneDirectionalToCells(benchmark::State& state) { run_to_cells(state, static_cast<int>(state.range(0)), top_layers(static_cast<int>(state.range(0)))); }
void BM_RefineTwoDirectionalToCells(benchmark::State& state) { run_to_cells(state, static_cast<int>(state.range(0)), column(static_cast<int>(state.range(0)))); }
void BM_RefineThreeDirectionalToCells(benchmark::State& state) { run_to_cells(state, static_cast<int>(state.range(0)), centred_block(static_cast<int>(state.range(0)))); }

// The general path on the same case: the 64^3 grid as any hex mesh, its centred 32^3
// block marked, through refine_unstructured_two (the plan on the mesh's sheets, the
// closure, the grids' instantiation, the checks). Against BM_RefineCentredBlock/64/1
// (the same result: the masks are the grid planner's, and the input quality is computed
// here too).
void BM_RefineUnstructuredCentredBlock(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), q = n / 4;
  const HexMesh grid = box_grid({n, n, n}, {double(n), double(n), double(n)});
  std::vector<char> marked(grid.n_hexes(), 0);
  for (int k = q; k < n - q; ++k)
    for (int j = q; j < n - q; ++j)
      for (int i = q; i < n - q; ++i) marked[static_cast<std::size_t>(i + n * (j + n * k))] = 1;
  StageSeconds seconds;
  std::size_t out = 0;
  for (auto _ : state) {
    RefineResult r = refine_unstructured_two(grid, marked, RefineOptions{});
    out = r.mesh.n_hexes();
    seconds.add(r.iterations[1]);
    state.PauseTiming();
    { RefineResult drop = std::move(r); }
    state.ResumeTiming();
  }
  seconds.report(state);
  report(state, out);
}

}  // namespace

BENCHMARK(BM_RefineUnstructuredCentredBlock)->Arg(64)->Unit(benchmark::kMillisecond)->Iterations(2);

// Args: grid size n, and for the whole refine_grid whether the input's quality table is
// computed (1, as the CLI does) or not (0).
BENCHMARK(BM_RefineCentredBlock)->Args({64, 1})->Args({64, 0})->Args({128, 1})->Args({128, 0})->Unit(benchmark::kMillisecond)->Iterations(3);
// The same on one thread (RefineOptions::threads = 1; the rows above use the default 2).
BENCHMARK(BM_RefineCentredBlock1T)->Args({64, 1})->Args({128, 1})->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RefineCentredBlockToCells)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RefineOneDirectional)->Args({100, 0})->Args({200, 0})->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_RefineTwoDirectional)->Args({100, 0})->Args({200, 0})->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_RefineThreeDirectional)->Args({100, 0})->Args({200, 0})->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_RefineOneDirectionalToCells)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_RefineTwoDirectionalToCells)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_RefineThreeDirectionalToCells)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_MAIN();
