// Benchmarks of the dual after a sheet operation on a 100^3 grid: updating the input's
// dual (update_dual, what sheet operations do when given it) against recomputing it
// (compute_dual of the result), with and without classification. The edits:
//   pillow   a 2x2x2 block at the centre: local, touches the 6 of 300 sheets through it
//            (+1 new);
//   extract  the pillow sheet again: touches the 12 sheets of the hexes at its merged
//            vertices (4 layers per axis);
//   dice     a grid sheet: global, every hex of one layer: 202 of the result's 301 sheets
//            are recomputed (the two halves and the 200 sheets crossing the layer).
// Counter "hexes/s" is hexes of the result processed per second of one core.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <vector>

#include "hexdual/core/grid.hpp"
#include "hexdual/dual/dual.hpp"
#include "hexdual/dual/sheet_ops.hpp"

namespace {

using namespace hexdual;

struct Edit {
  HexMesh before;
  DualStructure dual_before;  // classified
  DualStructure plain_before; // unclassified
  SheetOpResult after;
};

constexpr int kN = 100;

std::uint32_t cell(int i, int j, int k) { return static_cast<std::uint32_t>(i + kN * (j + kN * k)); }

/// The 2x2x2 block at the centre of the grid.
std::vector<HexId> centre_block() {
  std::vector<HexId> set;
  for (int k = 49; k < 51; ++k)
    for (int j = 49; j < 51; ++j)
      for (int i = 49; i < 51; ++i) set.push_back(HexId(cell(i, j, k)));
  return set;
}

/// The three edits, built once.
const Edit& edit(int which) {
  static std::map<int, std::unique_ptr<Edit>> cache;
  auto& p = cache[which];
  if (p) return *p;
  p = std::make_unique<Edit>();
  HexMesh grid = box_grid({kN, kN, kN}, {double(kN), double(kN), double(kN)});
  if (which == 1) {  // extract: the input is the pillowed grid
    SheetOpResult r = pillow(grid, centre_block());
    grid = std::move(r.mesh);
  }
  p->before = std::move(grid);
  p->dual_before = compute_dual(p->before);
  p->plain_before = compute_dual(p->before, DualOptions{.classify = false});
  if (which == 0) {
    p->after = pillow(p->before, p->dual_before, centre_block());
  } else if (which == 1) {
    // The pillow sheet is the only closed one.
    SheetId s;
    for (std::uint32_t i = 0; i < p->dual_before.n_sheets(); ++i)
      if (p->dual_before.sheet(SheetId(i)).closed()) s = SheetId(i);
    p->after = extract_sheet(p->before, p->dual_before, s);
  } else {
    p->after = dice(p->before, p->dual_before, p->dual_before.sheet_of(HexId(cell(50, 50, 50)), 2));
  }
  return *p;
}

void counters(benchmark::State& state, const Edit& e, std::size_t updated) {
  state.counters["hexes"] = static_cast<double>(e.after.mesh.n_hexes());
  state.counters["sheets"] = static_cast<double>(e.after.dual.n_sheets());
  state.counters["recomputed"] = static_cast<double>(updated);
  state.counters["hexes/s"] = benchmark::Counter(
      static_cast<double>(e.after.mesh.n_hexes()) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Update(benchmark::State& state) {
  const Edit& e = edit(static_cast<int>(state.range(0)));
  const bool classify = state.range(1) != 0;
  const MeshChange change{e.after.new_hex_of_old, e.after.new_vertex_of_old};
  std::size_t updated = 0;
  for (auto _ : state) {
    DualUpdate u = update_dual(classify ? e.dual_before : e.plain_before, e.before, e.after.mesh, change,
                               DualOptions{.classify = classify});
    updated = u.updated_sheets.size();
    benchmark::DoNotOptimize(u);
  }
  counters(state, e, updated);
}

void BM_Rebuild(benchmark::State& state) {
  const Edit& e = edit(static_cast<int>(state.range(0)));
  const bool classify = state.range(1) != 0;
  for (auto _ : state) {
    DualStructure d = compute_dual(e.after.mesh, DualOptions{.classify = classify});
    benchmark::DoNotOptimize(d);
  }
  counters(state, e, e.after.dual.n_sheets());
}

// Args: {edit: 0 pillow, 1 extract, 2 dice; classify}
#define HEXDUAL_EDIT_ARGS ArgNames({"edit", "classify"})->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMillisecond)
BENCHMARK(BM_Update)->HEXDUAL_EDIT_ARGS;
BENCHMARK(BM_Rebuild)->HEXDUAL_EDIT_ARGS;

}  // namespace

BENCHMARK_MAIN();
