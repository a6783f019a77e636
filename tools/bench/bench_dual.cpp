// Benchmarks of the dual extraction: sheets + chords of box grids (100^3, 200^3) and of a
// refined (non-grid) mesh, with and without classification, and the sheet union-find
// pass itself with the hand-rolled min-root union-find against boost::disjoint_sets (the
// choice dual.cpp made); and the conformity checker (check_conformity, which refine runs
// on every result) on the same grids and the refined mesh.
// Counter "hexes/s" is hexes processed per second of one core.
#include <benchmark/benchmark.h>

#include <boost/pending/disjoint_sets.hpp>
#include <map>
#include <memory>
#include <numeric>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/dual/conformity.hpp"
#include "hexdual/dual/dual.hpp"
#include "hexdual/dual/sheet_ops.hpp"

namespace {

using namespace hexdual;

/// An n^3 unit grid (own lattice builder: vertex i + (n+1)(j + (n+1)k), hex i-fastest).
std::unique_ptr<HexMesh> make_grid(int n) {
  const auto m = static_cast<std::uint32_t>(n) + 1;
  std::vector<Vec3> pts;
  pts.reserve(std::size_t{m} * m * m);
  for (std::uint32_t k = 0; k < m; ++k)
    for (std::uint32_t j = 0; j < m; ++j)
      for (std::uint32_t i = 0; i < m; ++i) pts.push_back({double(i), double(j), double(k)});
  std::vector<HexCell> cells;
  cells.reserve(std::size_t(n) * std::size_t(n) * std::size_t(n));
  for (std::uint32_t k = 0; k + 1 < m; ++k)
    for (std::uint32_t j = 0; j + 1 < m; ++j)
      for (std::uint32_t i = 0; i + 1 < m; ++i) {
        HexCell c{};
        for (int q = 0; q < 8; ++q) {
          const auto& cc = hex::kCornerCoords[q];
          c[q] = (i + std::uint32_t(cc[0])) + m * ((j + std::uint32_t(cc[1])) + m * (k + std::uint32_t(cc[2])));
        }
        cells.push_back(c);
      }
  return std::make_unique<HexMesh>(std::move(pts), std::move(cells));
}

/// Grids are expensive to build: keep one per size for the whole run.
const HexMesh& grid(int n) {
  static std::map<int, std::unique_ptr<HexMesh>> cache;
  auto& p = cache[n];
  if (!p) p = make_grid(n);
  return *p;
}

/// An n^3 grid refined by sheet insertion: the central (n/2)^3 box of hexes is pillowed
/// (a closed sheet around it, singular edges of valence 3 and 5 along the box's edges and
/// corners), that new sheet is diced into two parallel closed sheets, and then the grid
/// sheet of x-edges through the centre is diced (crossing both pillow layers). The new
/// hexes are appended after the grid's, so the hex order is no longer a lattice order.
/// n = 80: 512000 grid hexes + 9600 pillow + 9600 + 6720 diced = 537920 hexes.
std::unique_ptr<HexMesh> make_refined(int n) {
  const std::unique_ptr<HexMesh> g = make_grid(n);
  std::vector<HexId> box;
  const int lo = n / 4, hi = n - n / 4;
  for (int k = lo; k < hi; ++k)
    for (int j = lo; j < hi; ++j)
      for (int i = lo; i < hi; ++i) box.push_back(HexId(static_cast<std::uint32_t>(i + n * (j + n * k))));
  SheetOpResult p = pillow(*g, box);
  SheetOpResult d1 = dice(p.mesh, p.dual, p.new_sheets.at(0));
  const auto centre = static_cast<std::uint32_t>(n / 2 + n * (n / 2 + n * (n / 2)));
  const HexId c(d1.new_hex_of_old[p.new_hex_of_old[centre]]);
  SheetOpResult d2 = dice(d1.mesh, d1.dual, d1.dual.sheet_of(c, 0));
  return std::make_unique<HexMesh>(std::move(d2.mesh));
}

const HexMesh& refined(int n) {
  static std::map<int, std::unique_ptr<HexMesh>> cache;
  auto& p = cache[n];
  if (!p) p = make_refined(n);
  return *p;
}

void set_counters(benchmark::State& state, const HexMesh& m) {
  state.counters["hexes"] = static_cast<double>(m.n_hexes());
  state.counters["hexes/s"] =
      benchmark::Counter(static_cast<double>(m.n_hexes()) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

/// compute_dual of `m` per iteration, with or without classification.
void extract(benchmark::State& state, const HexMesh& m, bool classify) {
  std::size_t sheets = 0;
  for (auto _ : state) {
    DualStructure d = compute_dual(m, DualOptions{.classify = classify});
    sheets = d.n_sheets();
    benchmark::DoNotOptimize(d);
  }
  state.counters["sheets"] = static_cast<double>(sheets);
  set_counters(state, m);
}

void BM_Extract(benchmark::State& state) { extract(state, grid(static_cast<int>(state.range(0))), false); }
void BM_ExtractAndClassify(benchmark::State& state) { extract(state, grid(static_cast<int>(state.range(0))), true); }
void BM_ExtractRefined(benchmark::State& state) { extract(state, refined(static_cast<int>(state.range(0))), false); }
void BM_ExtractAndClassifyRefined(benchmark::State& state) {
  extract(state, refined(static_cast<int>(state.range(0))), true);
}

/// The sheet pass alone with boost::disjoint_sets (rank + path compression), to compare
/// with the hand-rolled min-root union-find inside compute_dual.
void BM_SheetUnionBoost(benchmark::State& state) {
  const HexMesh& m = grid(static_cast<int>(state.range(0)));
  const std::size_t ne = m.n_edges();
  for (auto _ : state) {
    std::vector<std::uint32_t> rank(ne, 0), parent(ne);
    std::iota(parent.begin(), parent.end(), 0u);
    boost::disjoint_sets<std::uint32_t*, std::uint32_t*> ds(rank.data(), parent.data());
    for (const HexId h : m.hexes())
      for (int a = 0; a < 3; ++a) {
        const std::uint32_t e0 = m.edge(h, 4 * a).idx();
        for (int j = 1; j < 4; ++j) ds.union_set(e0, m.edge(h, 4 * a + j).idx());
      }
    std::size_t roots = 0;
    for (std::uint32_t e = 0; e < ne; ++e) roots += ds.find_set(e) == e ? 1 : 0;
    benchmark::DoNotOptimize(roots);
  }
  set_counters(state, m);
}

/// The same pass with a flat min-root union-find and path halving (as in dual.cpp).
void BM_SheetUnionFlat(benchmark::State& state) {
  const HexMesh& m = grid(static_cast<int>(state.range(0)));
  const std::size_t ne = m.n_edges();
  for (auto _ : state) {
    std::vector<std::uint32_t> p(ne);
    std::iota(p.begin(), p.end(), 0u);
    auto find = [&](std::uint32_t x) {
      while (p[x] != x) x = p[x] = p[p[x]];
      return x;
    };
    for (const HexId h : m.hexes())
      for (int a = 0; a < 3; ++a) {
        std::uint32_t r = find(m.edge(h, 4 * a).idx());
        for (int j = 1; j < 4; ++j) {
          const std::uint32_t s = find(m.edge(h, 4 * a + j).idx());
          if (s < r) p[r] = s, r = s;
          else if (r < s) p[s] = r;
        }
      }
    std::uint32_t next = 0;
    for (std::size_t e = 0; e < ne; ++e) p[e] = p[e] == e ? next++ : p[p[e]];
    benchmark::DoNotOptimize(next);
  }
  set_counters(state, m);
}

}  // namespace

/// check_conformity of `m` per iteration (the hexes' validity computed inside).
void check(benchmark::State& state, const HexMesh& m) {
  std::size_t chords = 0;
  for (auto _ : state) {
    const ConformityReport r = check_conformity(m);
    chords = r.chords;
    benchmark::DoNotOptimize(r);
  }
  state.counters["chords"] = static_cast<double>(chords);
  set_counters(state, m);
}
/// refine's form: the topology, then the validity from values computed beforehand
/// (record_inverted is record_validity's former name, kept for refine/), no positions.
void BM_CheckTopologyThenValues(benchmark::State& state) {
  const HexMesh& m = grid(static_cast<int>(state.range(0)));
  const std::vector<double> sj = scaled_jacobians(m);
  for (auto _ : state) {
    ConformityReport r = check_conformity_topology(m);
    record_inverted(r, sj);
    benchmark::DoNotOptimize(r);
  }
  set_counters(state, m);
}
void BM_CheckConformity(benchmark::State& state) { check(state, grid(static_cast<int>(state.range(0)))); }
void BM_CheckConformityRefined(benchmark::State& state) { check(state, refined(static_cast<int>(state.range(0)))); }

BENCHMARK(BM_Extract)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExtractAndClassify)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExtractRefined)->Arg(80)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExtractAndClassifyRefined)->Arg(80)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SheetUnionFlat)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SheetUnionBoost)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CheckConformity)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CheckTopologyThenValues)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CheckConformityRefined)->Arg(80)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
