// The refinement driver: levels of mark -> close -> plan -> validate -> instantiate ->
// check, and the checks of a result.
#include "hexdual/refine/refine.hpp"

#include <chrono>

#include "hexdual/core/error.hpp"

namespace hexdual::refine {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The input as a lattice mesh with the attributes refinement keeps per hex.
LatticeMesh start(HexMesh grid, const std::string& what) {
  LatticeMesh lm = lattice_of_grid(std::move(grid), what);
  AttributeSet& ha = lm.mesh.hex_attributes();
  for (const char* name : {"level", "source_cell", "template"}) {
    if (const Attribute* a = ha.find(name); a && (!a->is_int() || a->components != 1))
      throw Error(what + ": hex attribute '" + std::string(name) + "' is not one int32 per hex (refinement writes it)");
  }
  auto level = ha.add<std::int32_t>("level", 1, 0);
  (void)level;
  auto src = ha.add<std::int32_t>("source_cell", 1, 0);
  for (std::size_t h = 0; h < src.size(); ++h) src[h] = static_cast<std::int32_t>(h);
  auto tmpl = ha.add<std::int32_t>("template", 1, 0);
  std::fill(tmpl.begin(), tmpl.end(), 0);
  return lm;
}

std::string problems_text(const std::vector<PlanProblem>& problems) {
  std::string s;
  const std::size_t shown = std::min<std::size_t>(problems.size(), 8);
  for (std::size_t i = 0; i < shown; ++i)
    s += "\n  " + problems[i].rule + ": " + problems[i].where + ": " + problems[i].detail;
  if (problems.size() > shown) s += "\n  ... and " + std::to_string(problems.size() - shown) + " more";
  return s;
}

}  // namespace

ConformityReport check_refined(const HexMesh& result, std::int64_t input_boundary_euler, int level) {
  ConformityReport r = check_conformity(result);
  std::string bad;
  auto add = [&](const std::string& s) { bad += (bad.empty() ? "" : "; ") + s; };
  if (r.dangling_chords) {
    add(std::to_string(r.dangling_chords) + " dangling chords (first end: half-face " +
        std::to_string(r.dangling_chord_ends.front().idx()) + ")");
  }
  if (r.hanging_nodes) add(std::to_string(r.hanging_nodes) + " hanging nodes (first: vertex " + std::to_string(r.hanging_node_list.front().idx()) + ")");
  if (r.faces_over_shared) add(std::to_string(r.faces_over_shared) + " faces used by more than two hexes");
  if (r.nonmanifold_boundary()) add(std::to_string(r.nonmanifold_boundary()) + " non-manifold boundary edges/vertices");
  if (r.boundary_euler != input_boundary_euler)
    add("boundary Euler characteristic " + std::to_string(r.boundary_euler) + " instead of the input's " +
        std::to_string(input_boundary_euler));
  if (r.inverted) add(std::to_string(r.inverted) + " inverted hexes (first: hex " + std::to_string(r.inverted_list.front().idx()) + ")");
  if (!r.conforming && bad.empty()) add("not conforming");
  if (!bad.empty()) throw RefineError("refine: level " + std::to_string(level) + " result fails the dual checks: " + bad);
  return r;
}

RefineResult refine(HexMesh grid, const RefineOptions& options, const std::string& what) {
  if (options.levels < 1) throw Error("refine: levels must be >= 1");
  if (options.regions.empty()) throw Error("refine: no region given");
  auto progress = [&](const std::string& phase, double f) {
    if (options.progress) options.progress(phase, f);
  };
  LatticeMesh lm = start(std::move(grid), what);
  // A structured block is a ball: its boundary is a sphere, Euler characteristic 2.
  constexpr std::int64_t kBallEuler = 2;
  RefineResult out;
  IterationReport first;
  first.quality = quality_table(lm.mesh);
  out.iterations.push_back(std::move(first));
  for (int level = 1; level <= options.levels; ++level) {
    const double base = double(level - 1) / options.levels, step = 1.0 / options.levels;
    IterationReport it;
    it.level = level;
    auto t0 = std::chrono::steady_clock::now();
    progress("level " + std::to_string(level) + ": planning", base);
    const std::vector<char> marked = mark_region(lm, options.regions);
    const std::vector<CellBox> boxes = close_region(lm, marked, options.closure, it.closure);
    it.plan = plan_refinement(lm, boxes, options.plan);
    const auto problems = validate_plan(lm, it.plan);
    if (!problems.empty())
      throw RefineError("refine: the level " + std::to_string(level) + " plan is not sound:" + problems_text(problems));
    it.seconds_plan = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    progress("level " + std::to_string(level) + ": instantiating templates", base + 0.3 * step);
    lm = instantiate_plan(lm, it.plan, level);
    it.seconds_instantiate = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    progress("level " + std::to_string(level) + ": checking the result", base + 0.7 * step);
    it.check = check_refined(lm.mesh, kBallEuler, level);
    it.quality = quality_table(lm.mesh);
    it.seconds_check = seconds_since(t0);
    it.plan.mask.clear();
    it.plan.mask.shrink_to_fit();
    out.iterations.push_back(std::move(it));
  }
  progress("done", 1.0);
  out.mesh = std::move(lm.mesh);
  return out;
}

PlanOnly plan_only(HexMesh grid, const RefineOptions& options, const std::string& what) {
  if (options.regions.empty()) throw Error("refine: no region given");
  LatticeMesh lm = start(std::move(grid), what);
  PlanOnly out;
  const std::vector<char> marked = mark_region(lm, options.regions);
  const std::vector<CellBox> boxes = close_region(lm, marked, options.closure, out.closure);
  out.plan = plan_refinement(lm, boxes, options.plan);
  out.problems = validate_plan(lm, out.plan);
  return out;
}

}  // namespace hexdual::refine
