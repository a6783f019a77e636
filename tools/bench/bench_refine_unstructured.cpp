// Benchmark of 2-refinement of a hex mesh that is not a grid (issue 24): refine() as a
// mesher calls it, on a prism over a pentagon split into 5 quads around its centre
// (tests/curved_meshes.hpp polygon_prism: 5 n^2 hexes per layer, cells of about
// 1.4 / n x 1.4 / n x 1.6 / n, interior edges of valence 5 along the whole centre line),
// the region the ball centred on the centre line at mid-height holding 1/8 of the hexes
// (by centroid; its radius the 1/8 quantile of the centroids' distances). n = 45, 100
// layers: 1,012,500 hexes, 126,560 marked. The ball holds a stretch of the valence-5 line,
// so the plan is on the mesh's own sheets (five blocks' sheets meeting there), not a grid's.
// Closure (hull, then the plan's problems) grows R to about 3.3 x the marked hexes.
//
// BM_RefineUnstructuredBall/n/layers: refine() with one thread, after one untimed run (the
// memory it released kept for reuse, core/memory.hpp), without reading or writing files: the grid test (is_structured_grid), marking, closure and planning, the templates
// placed and welded, the kernel of the result, scaled Jacobians and quality tables (of the
// input too), the dual/ checks. Counters (mesh_refine_counters.hpp): in_hexes, marked, refined (R after closure),
// growth (refined / marked), steps (closure steps), out_hexes, out_hexes/s (of the whole
// call, per CPU second of the thread, as Google Benchmark rates are), plan_s / inst_s /
// check_s (the level's stage seconds, wall; plan_s includes the input's quality),
// peak_MiB (getrusage).
// BM_RefineUnstructuredBallToCells/n/layers: the refinement proper, as the grid's
// BM_Refine*ToCells rows (bench_refine.cpp) count it: what refine() runs for such a mesh up
// to the welded points and cells (the grid test, marking, closure and planning, the
// templates placed and welded: plan_unstructured_two then place_unstructured_two), no
// kernel of the result, no checks, no quality values; one untimed run first. Counters:
// out_hexes, out_hexes/s (per CPU second), refined, steps, user_s / sys_s (the thread's),
// peak_MiB. Issue 24's >= 5 M output hexes/s is this row's.
//   ./build/tools/bench_refine_unstructured --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <sys/resource.h>
#include <string>

#include "hexdual/core/io.hpp"
#include "hexdual/refine/refine.hpp"

#include "../../refine/src/unstructured_two.hpp"  // internal: the path's stages (ToCells)
#include "../../tests/curved_meshes.hpp"
#include "mesh_refine_counters.hpp"

using namespace hexdual;

namespace {

/// The prism of n x n quads per block and `layers` layers, and the ball spec holding 1/8 of
/// its hexes around the centre line's midpoint.
struct BallCase {
  HexMesh mesh;
  refine::RegionSpec ball;
  std::string spec;  // its text
};

BallCase ball_case(int n, int layers) {
  BallCase c{curved_meshes::polygon_prism(5, n, layers, 1.6 / n), {}, {}};
  const Vec3 centre{0, 0, 0.8 * layers / n};
  std::vector<double> distance;
  distance.reserve(c.mesh.n_hexes());
  for (const HexId h : c.mesh.hexes()) {
    Vec3 g{0, 0, 0};
    for (const Vec3& p : c.mesh.hex_points(h)) g = g + 0.125 * p;
    distance.push_back(norm(g - centre));
  }
  const auto k = static_cast<std::ptrdiff_t>(distance.size() / 8);
  std::nth_element(distance.begin(), distance.begin() + k, distance.end());
  c.spec = "ball:0,0," + std::to_string(centre.z) + "," + std::to_string(distance[static_cast<std::size_t>(k)]);
  c.ball = refine::parse_region(c.spec);
  return c;
}

/// The case of (n, layers), built once per process (repetitions reuse it).
const BallCase& cached_case(int n, int layers) {
  static std::map<std::pair<int, int>, BallCase> cases;
  auto it = cases.find({n, layers});
  if (it == cases.end()) it = cases.emplace(std::pair{n, layers}, ball_case(n, layers)).first;
  return it->second;
}

void BM_RefineUnstructuredBall(benchmark::State& state) {
  const BallCase& c = cached_case(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  refine::RefineOptions o;
  o.regions = {c.ball};
  o.threads = 1;
  // One untimed run first: the iterations then find the blocks it released warm (core/
  // memory.hpp), as in a mesher that refines mesh after mesh; the cold one-shot is the
  // CLI's (docs/performance.md).
  { const refine::RefineResult warm = refine::refine(HexMesh(c.mesh), o); }
  bench::MeshRefineCounters counters;
  for (auto _ : state) {
    state.PauseTiming();
    HexMesh copy = c.mesh;
    state.ResumeTiming();
    refine::RefineResult r = refine::refine(std::move(copy), o);
    counters.add(r);
    state.PauseTiming();
    { refine::RefineResult drop = std::move(r); }
    state.ResumeTiming();
  }
  counters.report(state, c.mesh.n_hexes());
}

/// The thread's user and system CPU seconds (getrusage RUSAGE_THREAD).
std::pair<double, double> thread_times() {
  rusage ru{};
  getrusage(RUSAGE_THREAD, &ru);
  auto sec = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return {sec(ru.ru_utime), sec(ru.ru_stime)};
}

void BM_RefineUnstructuredBallToCells(benchmark::State& state) {
  const BallCase& c = cached_case(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  refine::RefineOptions o;
  o.regions = {c.ball};
  o.threads = 1;
  refine::ClosureReport closure;
  // refine()'s path for a mesh that is not a grid (refine.cpp: refine_mesh_two ->
  // refine_unstructured_two), up to its welded cells.
  auto to_cells = [&](HexMesh mesh) {
    if (refine::is_structured_grid(mesh)) state.SkipWithError("the case is a grid");
    const std::vector<char> marked = refine::mark_cells(mesh, o.regions);
    refine::UnstructuredTwoPlan planned = refine::plan_unstructured_two(mesh, marked, o);
    closure = std::move(planned.closure);
    return refine::place_unstructured_two(std::move(mesh), planned.plan);
  };
  { const refine::RefinedCells warm = to_cells(c.mesh); }
  std::size_t out = 0;
  double user = 0, sys = 0;
  for (auto _ : state) {
    state.PauseTiming();
    HexMesh copy = c.mesh;
    const auto [u0, s0] = thread_times();
    state.ResumeTiming();
    refine::RefinedCells cells = to_cells(std::move(copy));
    out = cells.cells.size();
    state.PauseTiming();
    const auto [u1, s1] = thread_times();
    user += u1 - u0;
    sys += s1 - s0;
    { refine::RefinedCells drop = std::move(cells); }
    state.ResumeTiming();
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["in_hexes"] = static_cast<double>(c.mesh.n_hexes());
  state.counters["refined"] = static_cast<double>(closure.refined);
  state.counters["steps"] = static_cast<double>(closure.steps.size());
  state.counters["out_hexes"] = static_cast<double>(out);
  state.counters["out_hexes/s"] = benchmark::Counter(static_cast<double>(out), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["user_s"] = user / it;
  state.counters["sys_s"] = sys / it;
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["peak_MiB"] = static_cast<double>(ru.ru_maxrss) / 1024.0;
}

}  // namespace

// Args: n (quads per block side), layers. 20 x 44: 88,000 hexes (a quick row).
BENCHMARK(BM_RefineUnstructuredBall)->Args({20, 44})->Args({45, 100})->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_RefineUnstructuredBallToCells)->Args({20, 44})->Args({45, 100})->Unit(benchmark::kMillisecond)->Iterations(3);
// --write=FILE: writes the 45 x 100 case to FILE (binary where the format has it) and
// prints the --region spec, for the one-shot `hexdual refine FILE --region SPEC` on it.
int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--write=", 0) != 0) continue;
    const BallCase& c = cached_case(45, 100);
    WriteOptions w;
    w.binary = true;
    write_mesh(c.mesh, arg.substr(8), w);
    std::printf("%s\n", c.spec.c_str());
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
