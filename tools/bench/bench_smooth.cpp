// Benchmarks of smoothing (core/smooth.hpp) at about 10^5 and 2*10^6 hexes, on one and two
// threads, in hex-iterations per second (hexes times the rounds run, over the wall time of
// the whole smooth() call: classification, colouring, the rounds and the closing phase).
// Cases (each built once, with a fixed seed; every benchmark iteration smooths a copy):
//   case 0  grid:     an n^3 unit grid, every interior node displaced by up to 0.2 of a
//                     cell along each axis (about 29% of the hexes below the quality pass's 0.8);
//   case 1  ball:     an n^3 grid mapped onto a ball (each point scaled from the cube's
//                     max-norm to the Euclidean norm: a curved boundary, whose nodes slide on
//                     it, and the squashed hexes under the cube's corners), interior nodes
//                     displaced by up to 0.1 of a cell;
//   case 2  pillowed: the grid of case 0 at 0.1 of a cell, its central (n/2)^3 block of cells
//                     pillowed (dual/: a sheet of new hexes around the block, as pillow does);
//   case 3  curved:   tests/data/published/rockerarm.mesh (cinolib's CAD part, curved
//                     boundary: its nodes slide on the input's bilinear patches) split 1-to-8
//                     once (size 0, 84,800 hexes) or twice (size 1, 678,400): the mesh the
//                     issue's 22 us per hex-iteration came from (a refined published mesh).
// size 0 is about 10^5 hexes (n = 46, ball 46, pillowed 44), size 1 about 2*10^6 (n = 126, 126,
// 122). `rounds` is SmoothOptions::iterations: 1 (the first round, the most expensive: later
// rounds skip the nodes whose hexes did not change) or 10 (the default, 10^5 only).
// Counters: hexes, below (fraction of hexes below 0.8 before), rounds (run), hex-it/s, the
// quality reached (min and average scaled Jacobian before and after), and the seconds per phase
// (SmoothReport::wall, w_*, and the calling thread's CPU time, c_*: setup, lap, qual, close, fin).
//   ./build/tools/bench_smooth --benchmark_counters_tabular=true
//   ./build/tools/bench_smooth --benchmark_filter='size:0' --benchmark_counters_tabular=true
// The file builds against a smoother without SmoothOptions::threads too (the previous one:
// threads 2 then runs one thread; the counter "threads" says what ran).
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/core/smooth.hpp"
#include "smooth_cases.hpp"

namespace {

using namespace hexdual;

// [size][case]: the grid's side, or (case 3) the number of 1-to-8 splits.
constexpr int kSide[2][4] = {{46, 46, 44, 1}, {126, 126, 122, 2}};

const HexMesh& input(int which, int size) {
  static std::map<std::pair<int, int>, HexMesh> cache;
  const auto key = std::make_pair(which, size);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, bench::smoothing_case(which, kSide[size][which])).first;
  return it->second;
}

/// SmoothOptions::threads where the smoother has it (this file also builds the previous
/// smoother's benchmark, for comparisons in one session).
template <class Options>
int set_threads(Options& o, int threads) {
  if constexpr (requires { o.threads; }) {
    o.threads = threads;
    return threads;
  } else {
    return 1;
  }
}

void BM_Smooth(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0)), size = static_cast<int>(state.range(1));
  const HexMesh& in = input(which, size);
  SmoothOptions o;
  o.iterations = static_cast<int>(state.range(3));
  const int threads = set_threads(o, static_cast<int>(state.range(2)));
  const QualityTable q0 = quality_table(in);
  double below = 0;
  for (const double q : scaled_jacobians(in)) below += q < 0.8 ? 1 : 0;
  double hex_rounds = 0;
  SmoothReport last;
  for (auto _ : state) {
    state.PauseTiming();
    HexMesh m = in;
    state.ResumeTiming();
    last = smooth(m, o);
    benchmark::DoNotOptimize(last.moved);
    state.PauseTiming();
    hex_rounds += static_cast<double>(in.n_hexes()) * last.iterations;
    { HexMesh drop = std::move(m); }
    state.ResumeTiming();
  }
  const auto hexes = static_cast<double>(in.n_hexes());
  state.counters["hexes"] = hexes;
  state.counters["below"] = below / hexes;
  state.counters["threads"] = threads;
  state.counters["rounds"] = last.iterations;
  state.counters["hex-it/s"] = benchmark::Counter(hex_rounds, benchmark::Counter::kIsRate);
  state.counters["min0"] = q0.min;
  state.counters["ave0"] = q0.ave;
  state.counters["min1"] = last.after.min;
  state.counters["ave1"] = last.after.ave;
  // Where the time went (SmoothReport::wall and cpu, where the smoother has them): seconds of
  // wall time per phase (w_) and of the calling thread's CPU time (c_), of the last iteration.
  if constexpr (requires { last.wall; }) {
    const auto phases = [&](const char* prefix, const auto& t) {
      const std::string p = prefix;
      state.counters[p + "setup"] = t.setup;
      state.counters[p + "lap"] = t.laplacian;
      state.counters[p + "qual"] = t.quality;
      state.counters[p + "close"] = t.closing;
      state.counters[p + "fin"] = t.finish;
    };
    phases("w_", last.wall);
    phases("c_", last.cpu);
  }
}

}  // namespace

// case (0 grid, 1 ball, 2 pillowed, 3 curved), size (0: ~10^5, 1: ~2*10^6), threads, rounds.
BENCHMARK(BM_Smooth)
    ->ArgNames({"case", "size", "threads", "rounds"})
    ->ArgsProduct({{0, 1, 2, 3}, {0}, {1, 2}, {1, 10}})
    ->ArgsProduct({{0, 1, 2, 3}, {1}, {1, 2}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_MAIN();
