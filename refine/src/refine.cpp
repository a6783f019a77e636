// The refinement driver (refine.hpp): refine_grid's levels behind the method switch
// (levels.hpp: 2-refinement's pipeline in two_refinement.cpp, the baselines in
// three_refinement.cpp and pillow_refinement.cpp), the baselines' checks, the smoothing
// after the last level, plan_grid, and the memory estimate.
#include "hexdual/refine/refine.hpp"

#include <algorithm>
#include <future>
#include <optional>

#include "hexdual/core/budget.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"

#include "checks.hpp"
#include "levels.hpp"
#include "three_refinement.hpp"
#include "unstructured_two.hpp"
#include "two_refinement.hpp"

namespace hexdual::refine {

LatticeMesh start_refinement(HexMesh grid, const std::string& what) {
  LatticeMesh lm = lattice_of_grid(std::move(grid), what);
  impl::add_refinement_attributes(lm.mesh, what);
  return lm;
}

std::string method_name(Method m) {
  switch (m) {
    case Method::TwoRefinement: return "2-refinement";
    case Method::ThreeRefinement: return "3-refinement";
    case Method::Pillow1: return "pillow1";
    case Method::Pillow2: return "pillow2";
  }
  return "?";
}

Method parse_method(const std::string& text) {
  for (Method m : {Method::TwoRefinement, Method::ThreeRefinement, Method::Pillow1, Method::Pillow2})
    if (text == method_name(m)) return m;
  throw Error("method '" + text + "': expected 2-refinement, 3-refinement, pillow1 or pillow2");
}

RefineEstimate estimate_refinement(const GridDims& dims, std::span<const RegionSpec> regions, int levels) {
  RefineEstimate e;
  std::uint64_t hexes = std::uint64_t(dims[0]) * std::uint64_t(dims[1]) * std::uint64_t(dims[2]);
  for (int L = 1; L <= levels; ++L) {
    const int r = L - 1;  // the resolution level L refines
    const std::uint64_t scale2 = std::uint64_t{1} << std::min(2 * r, 62), scale3 = std::uint64_t{1} << std::min(3 * r, 62);
    std::uint64_t refined = 0;
    for (const RegionSpec& s : regions) {
      std::uint64_t cells = 0;
      switch (s.kind) {
        case RegionSpec::Kind::Box: {
          std::uint64_t v = 1;
          for (int a = 0; a < 3; ++a) {
            const auto lo = std::clamp(s.lo[static_cast<std::size_t>(a)], 0, dims[a] - 1);
            const auto hi = std::clamp(s.hi[static_cast<std::size_t>(a)], 0, dims[a] - 1);
            v *= std::uint64_t(std::max(0, hi - lo + 1));
          }
          cells = sat_mul(v, scale3);
          break;
        }
        case RegionSpec::Kind::Top:
          cells = sat_mul(sat_mul(std::uint64_t(dims[0]) * std::uint64_t(dims[1]), scale2),
                          std::uint64_t(std::max(1, s.layers)));
          break;
        case RegionSpec::Kind::Cells:
          cells = sat_mul(std::min<std::uint64_t>(s.cells.ids.size(), std::uint64_t(dims[0]) * std::uint64_t(dims[1]) * std::uint64_t(dims[2])),
                          scale3);
          break;
        case RegionSpec::Kind::Field:
        case RegionSpec::Kind::Ball:
        case RegionSpec::Kind::Aabb:  // every cell, as an upper bound
          cells = sat_mul(std::uint64_t(dims[0]) * std::uint64_t(dims[1]) * std::uint64_t(dims[2]), scale3);
          break;
      }
      refined = sat_add(refined, cells);
    }
    const std::uint64_t before = hexes;
    hexes = sat_add(hexes, sat_mul(refined, 21));
    e.refined.push_back(refined);
    e.hexes.push_back(hexes);
    // The previous mesh, the new one and the plan (a mask and a placement per hex).
    e.bytes = std::max(e.bytes, sat_add(sat_add(mesh_bytes(before, before), mesh_bytes(hexes, hexes, hexes)), sat_mul(before, 16)));
  }
  return e;
}

void check_refinement_memory(const GridDims& dims, std::span<const RegionSpec> regions, int levels) {
  const RefineEstimate e = estimate_refinement(dims, regions, levels);
  if (fits_memory_limit(e.bytes)) return;
  // Name the first level past the limit: the one the user must not ask for.
  int worst = levels;
  for (int L = 1; L <= levels; ++L) {
    const RefineEstimate upto = estimate_refinement(dims, regions, L);
    if (!fits_memory_limit(upto.bytes)) {
      worst = L;
      break;
    }
  }
  const std::uint64_t h = e.hexes[static_cast<std::size_t>(worst - 1)];
  const std::uint64_t bytes = estimate_refinement(dims, regions, worst).bytes;
  check_memory(bytes, "refine: level " + std::to_string(worst) + " of " + std::to_string(levels) + " on the " +
                          std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]) +
                          " grid would make about " + (h == UINT64_MAX ? std::string("more than 10^19") : std::to_string(h)) +
                          " hexes");
}

namespace impl {

LevelRun::LevelRun(const RefineOptions& o, const std::string& what)
    : options(o), beside(o.threads > 1 ? std::launch::async : std::launch::deferred), subject("refine of " + escape_text(what, 200)) {}

MeshQuality::MeshQuality(const LatticeMesh& input, bool compute_input, std::launch beside) {
  if (compute_input) input_ = std::async(beside, [&input] { return scaled_jacobians(input.mesh); });
}

void MeshQuality::settle() {
  if (!input_.valid()) return;
  values = input_.get();
  input_table = quality_table(values);
}

}  // namespace impl

namespace {

/// The check of a baseline's level (levels.hpp), every baseline alike: the result's size,
/// its scaled Jacobians (into its "scaled_jacobian" attribute, and quality.values) and
/// their table, the dual/ checks and the validity judged (checks.hpp).
void check_baseline_level(const impl::LevelRun& run, LatticeMesh& lm, int level, impl::MeshQuality& quality,
                          IterationReport& it, impl::Stopwatch& clock) {
  it.plan.output_hexes = lm.mesh.n_hexes();
  it.seconds_instantiate = clock.lap();
  auto sj = lm.mesh.hex_attributes().add(keys::scaled_jacobian, 0.0);
  const std::vector<double> values = scaled_jacobians(lm.mesh);
  std::copy(values.begin(), values.end(), sj.begin());
  it.quality = quality_table(values);
  it.check = impl::judged(check_conformity(lm.mesh, values), impl::kBallEuler, level, run.allow_invalid_at(level), run.subject);
  it.seconds_check = clock.lap();
  quality.values = values;
}

/// After the last level (RefineOptions::smooth): the result smoothed (core smooth(); with
/// freeze_unrefined the nodes of hexes no level touched frozen), its stored scaled
/// Jacobians updated, and checked again: the last level's invalid hexes are judged here.
void smooth_result(const impl::LevelRun& run, HexMesh& mesh, RefineResult& out, std::int64_t input_euler = impl::kBallEuler) {
  const RefineOptions& options = run.options;
  run.progress("smoothing", 0.95);
  SmoothOptions so = *options.smooth;
  so.frozen.clear();
  if (options.freeze_unrefined) so.frozen = unrefined_vertices(mesh);
  out.smoothing = smooth(mesh, so);
  // Positions moved: the stored quality and the inverted-hex check follow them.
  std::vector<double> values = scaled_jacobians(mesh);
  auto sj = mesh.hex_attributes().get(keys::scaled_jacobian);
  std::copy(values.begin(), values.end(), sj.begin());
  out.smoothed_check =
      impl::judged(check_conformity(mesh, values), input_euler, options.levels, options.allow_invalid, run.subject);
}

}  // namespace

RefineResult refine_grid(HexMesh grid, const RefineOptions& options, const std::string& what) {
  if (options.levels < 1) throw Error("refine: levels must be >= 1");
  if (options.method != Method::TwoRefinement && options.levels != 1)
    throw Error("refine: the " + method_name(options.method) + " baseline is done for one level");
  if (options.regions.empty()) throw Error("refine: no region given");
  require_finite_points(grid, what);
  const impl::LevelRun run(options, what);
  LatticeMesh lm = start_refinement(std::move(grid), what);
  // The memory budget, before any level is planned (hexdual/core/budget.hpp).
  check_refinement_memory({lm.base_dims[0], lm.base_dims[1], lm.base_dims[2]}, options.regions, options.levels);
  RefineResult out;
  IterationReport first;
  first.quality.elements = lm.mesh.n_hexes();
  out.iterations.push_back(std::move(first));
  impl::MeshQuality quality(lm, options.input_quality, run.beside);
  const auto nest = options.nest_by_growing ? impl::nesting_boxes(lm, options.regions, options.levels)
                                            : std::vector<std::vector<CellBox>>(static_cast<std::size_t>(options.levels) + 1);
  for (int level = 1; level <= options.levels; ++level) {
    IterationReport it;
    it.level = level;
    impl::Stopwatch clock;
    run.progress("level " + std::to_string(level) + ": planning", double(level - 1) / options.levels);
    LatticeMesh next;
    switch (options.method) {
      case Method::TwoRefinement:
        next = impl::two_refinement_level(run, lm, level, nest[static_cast<std::size_t>(level)], quality, it, clock);
        break;
      case Method::ThreeRefinement: next = impl::three_refinement_level(run, lm, level, it, clock); break;
      case Method::Pillow1:
      case Method::Pillow2: next = impl::pillowing_level(run, lm, level, it, clock); break;
    }
    quality.settle();  // (before lm, which the input's values read, is replaced)
    lm = std::move(next);
    if (options.method != Method::TwoRefinement) check_baseline_level(run, lm, level, quality, it, clock);
    out.iterations.push_back(std::move(it));
  }
  if (quality.input_table) out.iterations[0].quality = *quality.input_table;
  if (options.smooth) smooth_result(run, lm.mesh, out);
  run.progress("done", 1.0);
  out.mesh = std::move(lm.mesh);
  return out;
}

LastLevelPlan plan_last_level(HexMesh grid, const RefineOptions& options, const std::string& what) {
  if (options.levels < 1) throw Error("refine: levels must be >= 1");
  if (options.method != Method::TwoRefinement) throw Error("refine: plan_last_level is 2-refinement's");
  if (options.regions.empty()) throw Error("refine: no region given");
  require_finite_points(grid, what);
  const impl::LevelRun run(options, what);
  LastLevelPlan out;
  out.mesh = start_refinement(std::move(grid), what);
  // The memory budget of the levels it builds (not the last: the caller builds that, in
  // pieces).
  if (options.levels > 1)
    check_refinement_memory({out.mesh.base_dims[0], out.mesh.base_dims[1], out.mesh.base_dims[2]}, options.regions, options.levels - 1);
  IterationReport first;
  first.quality.elements = out.mesh.mesh.n_hexes();
  out.iterations.push_back(std::move(first));
  impl::MeshQuality quality(out.mesh, options.input_quality, run.beside);
  const auto nest = options.nest_by_growing ? impl::nesting_boxes(out.mesh, options.regions, options.levels)
                                            : std::vector<std::vector<CellBox>>(static_cast<std::size_t>(options.levels) + 1);
  for (int level = 1; level < options.levels; ++level) {  // as refine_grid's loop
    IterationReport it;
    it.level = level;
    impl::Stopwatch clock;
    LatticeMesh next = impl::two_refinement_level(run, out.mesh, level, nest[static_cast<std::size_t>(level)], quality, it, clock);
    quality.settle();
    out.mesh = std::move(next);
    out.iterations.push_back(std::move(it));
  }
  quality.settle();
  if (quality.input_table) out.iterations[0].quality = *quality.input_table;
  // The last level as two_refinement_level plans it (its first attempt).
  IterationReport it;
  it.level = options.levels;
  impl::Stopwatch clock;
  const impl::Marked marked = impl::mark_level(out.mesh, options, nest[static_cast<std::size_t>(options.levels)], options.levels);
  impl::Planned planned = impl::ConcaveFallback(options.closure).close_and_plan(out.mesh, marked.cells, options);
  if (!planned.problems.empty()) {
    const PlanProblem& p = planned.problems.front();
    throw RefineError("refine: the level " + std::to_string(options.levels) + " plan is not sound:\n  " +
                      std::string(rule_name(p.rule)) + ": " + p.where + ": " + p.detail +
                      (planned.problems.size() > 1 ? "\n  ... and " + std::to_string(planned.problems.size() - 1) + " more" : ""));
  }
  it.closure = std::move(planned.closure);
  out.plan = std::move(planned.plan);
  it.plan.resolution = out.plan.resolution;
  it.plan.dims = out.plan.dims;
  it.plan.zones = out.plan.zones;
  it.plan.refined_hexes = out.plan.refined_hexes;
  it.plan.output_hexes = out.plan.output_hexes;
  it.plan.template_uses = out.plan.template_uses;
  it.seconds_plan = clock.lap();
  out.iterations.push_back(std::move(it));
  return out;
}

namespace {

/// What refine() and plan_mesh() check first on a mesh that is not a grid.
void require_mesh_request(const HexMesh& mesh, const RefineOptions& options, const std::string& what) {
  if (options.regions.empty()) throw Error("refine: no region given");
  if (mesh.n_hexes() == 0) throw Error(what + ": the mesh has no hexes");
  require_finite_points(mesh, what);
  if (options.method == Method::Pillow1 || options.method == Method::Pillow2)
    throw Error("refine of " + escape_text(what, 200) + ": " + method_name(options.method) +
                " needs a structured grid; on this mesh use --method 3-refinement");
  if (options.method == Method::ThreeRefinement && options.levels != 1)
    throw Error("refine: the 3-refinement baseline is done for one level");
  if (options.levels != 1)
    throw Error("refine: 2-refinement of " + escape_text(what, 200) +
                " (not a structured grid) is done for one level; repeat the command for another");
}

/// The template counts of 3-refinement by `split` edges (refined_hexes, output_hexes,
/// template_uses), without building anything.
RefinementPlan three_refinement_counts(const HexMesh& mesh, std::span<const char> split) {
  RefinementPlan plan;
  plan.template_uses.assign(templates::default_library().size(), 0);
  for (const HexId h : mesh.hexes()) {
    EdgeMask m = 0;
    for (int e = 0; e < hex::kEdges; ++e)
      if (split[mesh.edge(h, e).idx()]) m = static_cast<EdgeMask>(m | (1u << e));
    const templates::Placement* p = m ? impl::three_placement(m) : nullptr;
    if (!p) {
      ++plan.output_hexes;  // copied (or refused by three_refined_mesh, naming the hex)
      continue;
    }
    ++plan.template_uses[p->index];
    ++plan.refined_hexes;
    plan.output_hexes += p->hexes.size();
  }
  return plan;
}

/// 3-refinement by node marking of a mesh that is not a grid: mark (mark_cells), close
/// (close_node_marking), instantiate (three_refined_mesh), check (against the input's
/// boundary Euler characteristic), smooth when asked.
RefineResult refine_mesh_three(HexMesh mesh, const RefineOptions& options, const std::string& what) {
  const impl::LevelRun run(options, what);
  impl::add_refinement_attributes(mesh, what);
  const std::int64_t euler = impl::boundary_euler(mesh);
  RefineResult out;
  IterationReport first;
  first.quality.elements = mesh.n_hexes();
  std::vector<double> input_values;
  if (options.input_quality) {
    input_values = scaled_jacobians(mesh);
    first.quality = quality_table(input_values);
  }
  out.iterations.push_back(std::move(first));
  IterationReport it;
  it.level = 1;
  impl::Stopwatch clock;
  run.progress("level 1: marking nodes", 0.0);
  const std::vector<char> marked = mark_cells(mesh, options.regions);
  // Closure marks the fewest nodes; where a transition template then comes out invalid
  // (placed in a distorted hex), the closure is redone marking all 8 nodes of every forced
  // hex (rule "valid"): more hexes refined whole, as before the fewest-nodes rule.
  HexMesh refined;
  std::vector<double> values;
  ConformityReport check;
  std::size_t invalid_with_fewest = 0;  // the first pass's invalid hexes, for the "valid" step's text
  for (const bool fewest : {true, false}) {
    ClosureReport closure;
    std::size_t faces_completed = 0;
    const std::vector<char> split = impl::close_node_marking(mesh, marked, options.closure, closure, fewest, &faces_completed);
    // The memory budget (core/budget.hpp) before anything is built: closure can grow far.
    const std::uint64_t out_hexes = three_refinement_counts(mesh, split).output_hexes;
    check_memory(sat_add(mesh_bytes(mesh.n_vertices(), mesh.n_hexes()), mesh_bytes(out_hexes, out_hexes, 2 * out_hexes)),
                 "refine: 3-refinement of " + escape_text(what, 200) + " would make " + std::to_string(out_hexes) +
                     " hexes (closure added " + std::to_string(closure.added) + " fully refined hexes)");
    it.seconds_plan += clock.lap();
    run.progress("level 1: instantiating", 0.3);
    it.plan.template_uses.clear();
    refined = impl::three_refined_mesh(mesh, split, 1, it.plan.template_uses, run.subject + " (3-refinement)");
    it.seconds_instantiate += clock.lap();
    run.progress("level 1: checking", 0.6);
    values = scaled_jacobians(refined);
    check = check_conformity(refined, values);
    it.seconds_check += clock.lap();
    if (!fewest) {
      ClosureStep step;
      step.rule = ClosureRule::Valid;
      step.added = static_cast<std::int64_t>(closure.refined) - static_cast<std::int64_t>(it.closure.refined);
      step.detail = std::to_string(invalid_with_fewest) +
                    " hexes of transition templates came out invalid: closure redone marking all 8 nodes of every "
                    "forced hex";
      closure.steps.insert(closure.steps.begin(), std::move(step));
    }
    it.closure = std::move(closure);
    invalid_with_fewest = check.invalid();
    // Redone only if a face's 4th corner was marked (else all 8 gives the same marks).
    if (check.invalid() == 0 || !options.closure || faces_completed == 0) break;
  }
  for (const std::size_t u : it.plan.template_uses) it.plan.refined_hexes += u;
  it.plan.output_hexes = refined.n_hexes();
  auto sj = refined.hex_attributes().add(keys::scaled_jacobian, 0.0);
  std::copy(values.begin(), values.end(), sj.begin());
  it.quality = quality_table(values);
  it.check = impl::judged(std::move(check), euler, 1, run.allow_invalid_at(1), run.subject);
  it.seconds_check += clock.lap();
  out.iterations.push_back(std::move(it));
  if (options.smooth) smooth_result(run, refined, out, euler);
  run.progress("done", 1.0);
  out.mesh = std::move(refined);
  return out;
}

/// 2-refinement of a mesh that is not a grid (unstructured_two.hpp), one level
/// (require_mesh_request), then the smoothing asked for: with --smooth the level is judged
/// smoothed (LevelRun).
RefineResult refine_mesh_two(HexMesh mesh, const RefineOptions& options, const std::string& what) {
  const impl::LevelRun run(options, what);
  run.progress("level 1: planning", 0.0);
  const std::vector<char> marked = mark_cells(mesh, options.regions);
  RefineOptions level = options;
  level.allow_invalid = run.allow_invalid_at(1);
  const std::int64_t euler = options.smooth ? impl::boundary_euler(mesh) : 0;
  RefineResult out = refine_unstructured_two(std::move(mesh), marked, level);  // the input is built on
  if (options.smooth) smooth_result(run, out.mesh, out, euler);
  run.progress("done", 1.0);
  return out;
}

}  // namespace

bool is_structured_grid(const HexMesh& mesh) {
  return mesh.n_hexes() > 0 && (numbered_as_grid(mesh) || recognise_structured(mesh));
}

RefineResult refine(HexMesh mesh, const RefineOptions& options, const std::string& what) {
  if (is_structured_grid(mesh)) return refine_grid(std::move(mesh), options, what);
  require_mesh_request(mesh, options, what);
  if (options.method == Method::TwoRefinement) return refine_mesh_two(std::move(mesh), options, what);
  return refine_mesh_three(std::move(mesh), options, what);
}

PlanOnly plan_mesh(HexMesh mesh, const RefineOptions& options, const std::string& what) {
  if (is_structured_grid(mesh)) {
    if (options.method != Method::TwoRefinement)
      throw Error("plan of " + escape_text(what, 200) + ": a grid's plan is its 2-refinement's; the " +
                  method_name(options.method) + " baseline of a grid is not planned");
    return plan_grid(std::move(mesh), options, what);
  }
  require_mesh_request(mesh, options, what);
  PlanOnly out;
  const std::vector<char> marked = mark_cells(mesh, options.regions);
  if (options.method == Method::TwoRefinement) {
    UnstructuredTwoPlan planned = plan_unstructured_two(mesh, marked, options);
    out.closure = std::move(planned.closure);
    out.plan = std::move(planned.plan);
    return out;
  }
  const std::vector<char> split = impl::close_node_marking(mesh, marked, options.closure, out.closure);
  out.plan = three_refinement_counts(mesh, split);
  return out;
}

PlanOnly plan_grid(HexMesh grid, const RefineOptions& options, const std::string& what) {
  if (options.regions.empty()) throw Error("refine: no region given");
  require_finite_points(grid, what);
  LatticeMesh lm = start_refinement(std::move(grid), what);
  check_refinement_memory({lm.base_dims[0], lm.base_dims[1], lm.base_dims[2]}, options.regions, options.levels);
  PlanOnly out;
  out.estimate = estimate_refinement({lm.base_dims[0], lm.base_dims[1], lm.base_dims[2]}, options.regions, options.levels);
  const std::vector<char> marked = mark_region(lm, options.regions);
  impl::Planned planned = impl::ConcaveFallback(options.closure).close_and_plan(lm, marked, options);
  out.closure = std::move(planned.closure);
  out.plan = std::move(planned.plan);
  out.problems = std::move(planned.problems);
  return out;
}

}  // namespace hexdual::refine
