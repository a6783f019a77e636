// The refinement driver: levels of mark -> close -> plan -> validate -> instantiate ->
// check, and the checks of a result.
#include "hexdual/refine/refine.hpp"

#include <algorithm>
#include <chrono>
#include <future>
#include <optional>

#include "hexdual/core/budget.hpp"
#include "hexdual/core/error.hpp"

#include "zone_smoothing.hpp"

namespace hexdual::refine {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

LatticeMesh start_refinement(HexMesh grid, const std::string& what) {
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

namespace {

/// Marks the cells of the nesting boxes (levels still to come need them refined);
/// returns how many were not marked already. With closure off, refuses instead.
std::int64_t add_nesting(const LatticeMesh& lm, const std::vector<CellBox>& boxes, std::vector<char>& marked, bool allow,
                         int level) {
  std::int64_t added = 0;
  for (const CellBox& b : boxes)
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
      for (int j = b.lo[1]; j <= b.hi[1]; ++j)
        for (int i = b.lo[0]; i <= b.hi[0]; ++i) {
          const HexId h = lm.hex_at({i, j, k});
          if (!h.is_valid() || marked[h.idx()]) continue;
          if (!allow)
            throw RefineError("closure rule 'nesting': level " + std::to_string(level) + " must also refine cell " +
                              std::to_string(i) + "," + std::to_string(j) + "," + std::to_string(k) + " (box " + b.str() +
                              ") so that the next level's transition lies in refined cells; refused (--no-closure)");
          marked[h.idx()] = 1;
          ++added;
        }
  return added;
}

std::string problems_text(const std::vector<PlanProblem>& problems) {
  std::string s;
  const std::size_t shown = std::min<std::size_t>(problems.size(), 8);
  for (std::size_t i = 0; i < shown; ++i)
    s += "\n  " + problems[i].rule + ": " + problems[i].where + ": " + problems[i].detail;
  if (problems.size() > shown) s += "\n  ... and " + std::to_string(problems.size() - shown) + " more";
  return s;
}

/// Closure, planning and validation of one 2-refinement level. Concave prisms stay as
/// they are (close_region_concave) unless their plan has a problem: then, with closure
/// on, that component goes back to closure as a box and everything is planned again
/// (the report says why); with closure off the problem is the error.
struct Planned {
  ClosureReport closure;
  RefinementPlan plan;
  std::vector<PlanProblem> problems;
  /// Per zone of the plan: the component (bounding box of the marked cells) a concave
  /// zone was closed from; unset for a box zone.
  std::vector<std::optional<CellBox>> component;
};
/// Components that must not be kept concave (their concave plan's result was not valid),
/// each with the closure step that says why.
struct Refused {
  std::vector<CellBox> components;
  std::vector<ClosureStep> steps;
};
Planned close_and_plan(const LatticeMesh& lm, std::span<const char> marked, const RefineOptions& options,
                       const Refused& refused = {}) {
  Planned out;
  if (!options.concave) {
    const std::vector<CellBox> boxes = close_region(lm, marked, options.closure, out.closure);
    out.plan = plan_refinement(lm, boxes, options.plan);
    out.problems = validate_plan(lm, out.plan);
    out.component.assign(out.plan.zones.size(), std::nullopt);
    return out;
  }
  std::vector<CellBox> not_concave = refused.components;
  std::vector<ClosureStep> why = refused.steps;
  for (;;) {
    out.closure = ClosureReport{};
    const ConcaveClosure cc = close_region_concave(lm, marked, options.closure, out.closure, not_concave);
    out.plan = plan_refinement(lm, cc.boxes, cc.concave, options.plan);
    out.problems = validate_plan(lm, out.plan);
    out.component.assign(cc.boxes.size(), std::nullopt);
    for (const ConcaveRegion& reg : cc.concave) out.component.emplace_back(reg.component);
    bool retry = false;
    for (const PlanProblem& p : out.problems) {
      const std::string prefix = "concave zone ";
      if (p.rule != "concave" || p.where.rfind(prefix, 0) != 0) continue;
      const std::size_t zi = std::stoul(p.where.substr(prefix.size()));
      const ConcaveRegion& reg = cc.concave.at(zi - cc.boxes.size());
      CellBox bounds = reg.parts.front();
      for (const CellBox& b : reg.parts) bounds = bounds.joined(b);
      if (!options.closure)
        throw RefineError("closure rule 'concave': the concave region " + bounds.str() + " cannot be refined as it is (" +
                          p.detail + "); refused (--no-closure: it would grow to its bounding box)");
      if (std::find(not_concave.begin(), not_concave.end(), reg.component) != not_concave.end()) continue;
      not_concave.push_back(reg.component);
      why.push_back({"concave", 0, "cells " + bounds.str() + ": not kept concave (" + p.detail + ")"});
      retry = true;
    }
    if (!retry) break;
  }
  out.closure.steps.insert(out.closure.steps.end(), why.begin(), why.end());
  return out;
}

/// The specs' regions as boxes of the lattice of resolution r over the input grid: a
/// box and top:N exactly, a field as the bounding boxes of its input cells' components.
std::vector<CellBox> spec_boxes(const LatticeMesh& input, std::span<const RegionSpec> specs, int r) {
  std::vector<CellBox> out;
  const GridDims D{input.base_dims[0] << r, input.base_dims[1] << r, input.base_dims[2] << r};
  for (const RegionSpec& s : specs) {
    switch (s.kind) {
      case RegionSpec::Kind::Box:
        out.push_back({{s.lo[0] << r, s.lo[1] << r, s.lo[2] << r},
                       {((s.hi[0] + 1) << r) - 1, ((s.hi[1] + 1) << r) - 1, ((s.hi[2] + 1) << r) - 1}});
        break;
      case RegionSpec::Kind::Top:
        out.push_back({{0, 0, std::max(0, D[2] - s.layers)}, {D[0] - 1, D[1] - 1, D[2] - 1}});
        break;
      case RegionSpec::Kind::Field: {
        const RegionSpec one[1] = {s};
        for (const CellBox& b : component_boxes(input, mark_region(input, one)))
          out.push_back({{b.lo[0] << r, b.lo[1] << r, b.lo[2] << r},
                         {((b.hi[0] + 1) << r) - 1, ((b.hi[1] + 1) << r) - 1, ((b.hi[2] + 1) << r) - 1}});
        break;
      }
    }
  }
  return out;
}

/// For each level L < levels, the URZ boxes (resolution L-1) it must refine so that every
/// later level's transition lies in refined cells: planned from the last level down, each
/// level's boxes are its own region and the parents of the next level's boxes grown by one
/// layer, closed by the merge and pairing rules. nest[L] for L = 1 .. levels-1.
std::vector<std::vector<CellBox>> nesting_boxes(const LatticeMesh& input, std::span<const RegionSpec> specs, int levels) {
  std::vector<std::vector<CellBox>> nest(static_cast<std::size_t>(levels) + 1);
  if (levels < 2) return nest;
  ClosureReport scratch;
  auto dims = [&](int r) {
    return GridDims{input.base_dims[0] << r, input.base_dims[1] << r, input.base_dims[2] << r};
  };
  std::vector<CellBox> upper = close_boxes(dims(levels - 1), spec_boxes(input, specs, levels - 1), scratch);
  for (int L = levels - 1; L >= 1; --L) {
    const int r = L - 1;
    std::vector<CellBox> demand = spec_boxes(input, specs, r);
    for (const CellBox& b : upper) {
      const CellBox g = b.grown(1).clipped(dims(r + 1));
      demand.push_back({{g.lo[0] / 2, g.lo[1] / 2, g.lo[2] / 2}, {g.hi[0] / 2, g.hi[1] / 2, g.hi[2] / 2}});
    }
    upper = close_boxes(dims(r), std::move(demand), scratch);
    nest[static_cast<std::size_t>(L)] = upper;
  }
  return nest;
}

}  // namespace

namespace {

/// The invalid hexes of a report (its validity lists, record_validity), as the errors
/// name them: "4 degenerate and 1 inverted hexes (first: hex 1021 degenerate, ...)". Only
/// called when there are some; reads the lists, not the hexes.
std::string invalid_hexes_text(const ConformityReport& r) {
  std::vector<std::pair<std::uint32_t, HexValidity>> first;
  auto take = [&](const std::vector<HexId>& list, HexValidity v) {
    for (std::size_t i = 0; i < list.size() && i < 5; ++i) first.emplace_back(list[i].idx(), v);
  };
  take(r.degenerate_list, HexValidity::Degenerate);
  take(r.inverted_list, HexValidity::Inverted);
  take(r.undefined_list, HexValidity::Undefined);
  std::sort(first.begin(), first.end());
  if (first.size() > 5) first.resize(5);
  std::vector<std::string> parts;
  if (r.degenerate) parts.push_back(std::to_string(r.degenerate) + " degenerate");
  if (r.inverted) parts.push_back(std::to_string(r.inverted) + " inverted");
  if (r.undefined) parts.push_back(std::to_string(r.undefined) + " undefined");
  std::string s;
  for (std::size_t i = 0; i < parts.size(); ++i) s += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
  s += r.invalid() == 1 ? " hex (first: " : " hexes (first: ";
  for (std::size_t i = 0; i < first.size(); ++i)
    s += (i ? ", hex " : "hex ") + std::to_string(first[i].first) + " " + validity_name(first[i].second);
  return s + (r.invalid() > first.size() ? ", ...)" : ")");
}

/// What the dual/ checks of a report found wrong, "; "-separated (empty: nothing).
std::string dual_failures(const ConformityReport& r, std::int64_t input_boundary_euler) {
  std::string bad;
  auto add = [&](const std::string& s) { bad += (bad.empty() ? "" : "; ") + s; };
  if (r.dangling_chords) {
    add(std::to_string(r.dangling_chords) + " dangling chords (first end: half-face " +
        std::to_string(r.dangling_chord_ends.front().idx()) + ")");
  }
  if (r.hanging_nodes) add(std::to_string(r.hanging_nodes) + " hanging nodes (first: vertex " + std::to_string(r.hanging_node_list.front().idx()) + ")");
  if (r.boundary_contacts)
    add(std::to_string(r.boundary_contacts) + " boundary contacts (first: vertex " +
        std::to_string(r.boundary_contact_list.front().idx()) + ")");
  if (r.faces_over_shared) add(std::to_string(r.faces_over_shared) + " faces used by more than two hexes");
  if (r.nonmanifold_boundary()) add(std::to_string(r.nonmanifold_boundary()) + " non-manifold boundary edges/vertices");
  if (r.boundary_euler != input_boundary_euler)
    add("boundary Euler characteristic " + std::to_string(r.boundary_euler) + " instead of the input's " +
        std::to_string(input_boundary_euler));
  if (!r.conforming && bad.empty()) add("not conforming");
  return bad;
}

/// check_refined's verdict on a finished report (its validity recorded: record_validity):
/// r, or the RefineError listing what failed. Its invalid hexes (r.invalid(): inverted,
/// degenerate, undefined; the quality table's invalid() of the same values) are no failure
/// with allow_invalid.
ConformityReport judged(ConformityReport r, std::int64_t input_boundary_euler, int level, bool allow_invalid) {
  const std::string bad = dual_failures(r, input_boundary_euler);
  if (!bad.empty())
    throw RefineError("refine: level " + std::to_string(level) + " result fails the dual checks (a bug of the planner or "
                      "of a template, not of the input: please report it with the command): " + bad +
                      (r.invalid() > 0 ? "; " + invalid_hexes_text(r) : std::string()));
  if (r.invalid() > 0 && !allow_invalid)
    throw RefineError("refine: level " + std::to_string(level) + " result has " + invalid_hexes_text(r) +
                      "; nothing returned (allow_invalid returns it anyway)");
  return r;
}

/// What fails in a pillowed cell set `result` of `input` (empty: nothing): the dual/
/// checks, and the invalid hexes but those the input had in cells no pillow reached
/// (level 0: their nodes are the input's, unless a repair moved them).
std::string pillowing_failures(const LatticeMesh& input, const HexMesh& result, std::int64_t input_boundary_euler) {
  ConformityReport r = check_conformity(result, scaled_jacobians(result));
  std::string bad = dual_failures(r, input_boundary_euler);
  const auto level = result.hex_attributes().get<std::int32_t>("level");
  const auto source = result.hex_attributes().get<std::int32_t>("source_cell");
  const auto inputs_own = [&](HexId h) {
    return level[h.idx()] == 0 &&
           !is_valid_hex(scaled_jacobian(input.mesh.hex_points(HexId(static_cast<std::uint32_t>(source[h.idx()])))));
  };
  std::erase_if(r.inverted_list, inputs_own);
  std::erase_if(r.degenerate_list, inputs_own);
  std::erase_if(r.undefined_list, inputs_own);
  r.inverted = r.inverted_list.size();
  r.degenerate = r.degenerate_list.size();
  r.undefined = r.undefined_list.size();
  if (r.invalid() > 0) bad += (bad.empty() ? "" : "; ") + invalid_hexes_text(r);
  return bad;
}

}  // namespace

ConformityReport check_refined(const HexMesh& result, std::span<const double> scaled_jacobians,
                               std::int64_t input_boundary_euler, int level, bool allow_invalid) {
  return judged(check_conformity(result, scaled_jacobians), input_boundary_euler, level, allow_invalid);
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
        case RegionSpec::Kind::Field:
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

namespace {
RefineResult refine_levels(HexMesh grid, const RefineOptions& options, const std::string& what);
}

RefineResult refine_grid(HexMesh grid, const RefineOptions& options, const std::string& what) {
  // A result that fails the checks names the input it came from (issue 26).
  try {
    return refine_levels(std::move(grid), options, what);
  } catch (const RefineError& e) {
    const std::string msg = e.what();
    if (msg.rfind("refine: level ", 0) != 0) throw;
    throw RefineError("refine of " + escape_text(what, 200) + msg.substr(6));
  }
}

namespace {

RefineResult refine_levels(HexMesh grid, const RefineOptions& options, const std::string& what) {
  if (options.levels < 1) throw Error("refine: levels must be >= 1");
  if (options.method != Method::TwoRefinement && options.levels != 1)
    throw Error("refine: the " + method_name(options.method) + " baseline is done for one level");
  if (options.regions.empty()) throw Error("refine: no region given");
  require_finite_points(grid, what);
  auto progress = [&](const std::string& phase, double f) {
    if (options.progress) options.progress(phase, f);
  };
  // Passes that only read what the next steps also only read run beside them: on a
  // second thread with threads > 1 (std::async), else on this one when their result is
  // needed (deferred). Each computes the same values either way.
  const std::launch beside = options.threads > 1 ? std::launch::async : std::launch::deferred;
  LatticeMesh lm = start_refinement(std::move(grid), what);
  // The memory budget, before any level is planned (hexdual/core/budget.hpp).
  check_refinement_memory({lm.base_dims[0], lm.base_dims[1], lm.base_dims[2]}, options.regions, options.levels);
  // A structured block is a ball: its boundary is a sphere, Euler characteristic 2.
  constexpr std::int64_t kBallEuler = 2;
  // Invalid hexes are judged on the result: the last level's after `smooth` when asked.
  auto allow_invalid_at = [&](int level) { return options.allow_invalid || (options.smooth && level == options.levels); };
  RefineResult out;
  IterationReport first;
  first.quality.elements = lm.mesh.n_hexes();
  out.iterations.push_back(std::move(first));
  // The scaled Jacobian of every hex of the current mesh: an unchanged hex keeps its value
  // from level to level, so each level computes it for its new hexes only.
  std::vector<double> sj_now;
  // The input's values, computed while level 1 is planned and instantiated (all of which
  // read lm); settled before lm is replaced. Declared after lm: destroyed (and waited
  // for) first when an exception leaves.
  std::future<std::vector<double>> input_sj;
  if (options.input_quality) input_sj = std::async(beside, [&lm] { return scaled_jacobians(lm.mesh); });
  auto settle_input_quality = [&] {
    if (!input_sj.valid()) return;
    sj_now = input_sj.get();
    out.iterations[0].quality = quality_table(sj_now);
  };
  const auto nest = options.nest_by_growing ? nesting_boxes(lm, options.regions, options.levels)
                                            : std::vector<std::vector<CellBox>>(static_cast<std::size_t>(options.levels) + 1);
  for (int level = 1; level <= options.levels; ++level) {
    const double base = double(level - 1) / options.levels, step = 1.0 / options.levels;
    IterationReport it;
    it.level = level;
    auto t0 = std::chrono::steady_clock::now();
    progress("level " + std::to_string(level) + ": planning", base);
    if (options.method != Method::TwoRefinement) {
      const std::vector<char> marked3 = mark_region(lm, options.regions);
      it.plan.resolution = lm.resolution;
      it.plan.dims = lm.dims();
      if (options.method == Method::ThreeRefinement) {
        // 3-refinement has no pairing rule and needs boxes.
        const std::vector<CellBox> boxes = close_region(lm, marked3, options.closure, it.closure, false);
        for (const CellBox& b : boxes) {
          Zone z;
          z.urz = b;
          it.plan.zones.push_back(z);
        }
        it.seconds_plan = seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        LatticeMesh next = refine_three(lm, boxes, level, it.plan.template_uses);
        settle_input_quality();
        lm = std::move(next);
      } else {
        // Pillowing refines any pair-closed cell set: a concave union stays concave (no
        // zones: the plan's zone list is empty for these methods).
        const int layers = options.method == Method::Pillow1 ? 1 : 2;
        const std::vector<char> region = close_for_pillowing(lm, marked3, options.closure, it.closure);
        it.seconds_plan = seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        std::size_t pillows = 0;
        LatticeMesh pillowed = refine_by_pillowing(lm, region, layers, level, pillows);
        // The cell-set result can still fail the checks (random unions of 2-4 boxes on
        // grids up to 10^3: about 1 in 100, inverted or flat hexes the repair does not
        // undo); then closure's boxes, whose pillows have no concave edge, are pillowed
        // instead, and the closure report says so. The input's own invalid hexes, in
        // cells no pillow reached, are no fault of the cell set (they are judged below).
        if (const std::string why = pillowing_failures(lm, pillowed.mesh, kBallEuler); !why.empty()) {
          const std::size_t cells = it.closure.refined;
          // With --no-closure this refuses unless the marked cells already are closure's
          // boxes (then the same cells are pillowed, zone by zone): the refusal says why
          // boxes were needed.
          std::vector<CellBox> boxes;
          try {
            boxes = close_region(lm, marked3, options.closure, it.closure, true);
          } catch (const RefineError& refusal) {
            throw RefineError(std::string(refusal.what()) + "; closure's boxes were needed because the pillowed cell set (" +
                              std::to_string(cells) + " cells) fails the checks: " + why);
          }
          it.closure.steps.push_back({"box", static_cast<std::int64_t>(it.closure.refined) - static_cast<std::int64_t>(cells),
                                      "the pillowed cell set (" + std::to_string(cells) + " cells) failed the checks (" + why +
                                          "): closure's boxes instead"});
          pillowed = refine_by_pillowing(lm, boxes, layers, level, pillows);
        }
        settle_input_quality();
        lm = std::move(pillowed);
        it.plan.template_uses.assign(templates::default_library().size(), 0);
        it.plan.refined_hexes = pillows;  // the number of pillow operations
      }
      it.plan.output_hexes = lm.mesh.n_hexes();
      it.seconds_instantiate = seconds_since(t0);
      t0 = std::chrono::steady_clock::now();
      auto sj = lm.mesh.hex_attributes().add<double>("scaled_jacobian", 1, 0.0);
      const std::vector<double> values = scaled_jacobians(lm.mesh);
      std::copy(values.begin(), values.end(), sj.begin());
      it.quality = quality_table(values);
      it.check = judged(check_conformity(lm.mesh, values), kBallEuler, level, allow_invalid_at(level));
      it.seconds_check = seconds_since(t0);
      out.iterations.push_back(std::move(it));
      sj_now = values;
      continue;
    }
    std::vector<char> marked = mark_region(lm, options.regions);
    const std::int64_t nested = add_nesting(lm, nest[static_cast<std::size_t>(level)], marked, options.closure, level);
    // A concave zone whose templates the smoother cannot make valid is planned again as
    // its bounding box (closure step "valid"), the other zones as they were. A level with
    // concave zones whose result fails the checks otherwise is planned again with every
    // part grown to its bounding box (the report says so). With closure off either is the
    // error (or, for invalid hexes with allow_invalid, the result).
    Refused refused;
    std::optional<std::string> concave_failed;
    for (;;) {
      RefineOptions opt = options;
      if (concave_failed) opt.concave = false;
      Planned planned = close_and_plan(lm, marked, opt, refused);
      it.closure = std::move(planned.closure);
      if (concave_failed)
        it.closure.steps.push_back({"concave", 0, "the concave zones' result failed the checks (" + *concave_failed +
                                                      "): every part grown to its bounding box instead"});
      if (nested > 0) {
        it.closure.marked -= static_cast<std::size_t>(nested);
        it.closure.added += nested;
        std::string list;
        for (const CellBox& b : nest[static_cast<std::size_t>(level)]) {
          if (!list.empty()) list.append(" ");
          list.append(b.str());
        }
        it.closure.steps.insert(it.closure.steps.begin(),
                                {"nesting", nested, "cells " + list + ": the later levels' transitions need them refined"});
      }
      it.plan = std::move(planned.plan);
      const auto& problems = planned.problems;
      if (!problems.empty())
        throw RefineError("refine: the level " + std::to_string(level) + " plan is not sound:" + problems_text(problems));
      it.seconds_plan = seconds_since(t0);
      t0 = std::chrono::steady_clock::now();
      progress("level " + std::to_string(level) + ": instantiating templates", base + 0.3 * step);
      RefinedCells cells = instantiate_cells(lm, it.plan, level);
      const detail::BigVector<std::uint32_t> parent = std::move(cells.parent);
      const detail::BigVector<char> unchanged = std::move(cells.unchanged);
      LatticeMesh next = build_lattice_mesh(std::move(cells));
      settle_input_quality();
      it.seconds_instantiate = seconds_since(t0);
      t0 = std::chrono::steady_clock::now();
      progress("level " + std::to_string(level) + ": checking the result", base + 0.7 * step);
      // The new hexes' values and the quality table beside the topology checks (both read
      // next.mesh only; the values go straight into the result's attribute, as a second
      // array of their size on fresh pages would cost about as much as they do); the
      // validity is recorded from the values after (record_validity without the mesh:
      // its collapsed-edge scan reads every hex's points again, +12 ms of CPU on the
      // 536,576 hexes of bench_refine's CentredBlock/64/1, 14%, and +15 ms of wall time
      // on the second thread. A template's child has two corners at one point only where
      // its parent's trilinear map folds, or it is an input cell copied unchanged with
      // that fault; `hexdual check` names collapsed edges).
      const std::span<double> values = next.mesh.hex_attributes().add<double>("scaled_jacobian", 1, 0.0);
      auto measure_values = [&] {
        ScaledJacobianMemo memo;  // the children of equal parents repeat (box grids)
        for (std::uint32_t h = 0; h < values.size(); ++h)
          values[h] = (unchanged[h] && !sj_now.empty()) ? sj_now[parent[h]] : memo(next.mesh.hex_points(HexId(h)));
      };
      std::future<QualityTable> quality;
      it.concave_smoothing.clear();
      if (!it.plan.blocks.empty()) {
        // Concave zones: their templates' flat (or, on sheared cells, folded) hexes are
        // smoothed in the mesh before the checks, zone by zone; a zone left invalid falls
        // back to its bounding box. The values are needed first, so no second thread.
        measure_values();
        it.concave_smoothing = impl::smooth_concave_zones(next.mesh, values, it.plan, parent, options.freeze_unrefined);
        bool again = false;
        for (const ZoneSmoothing& zs : it.concave_smoothing) {
          if (zs.invalid == 0 || !options.closure) continue;
          const std::optional<CellBox>& comp = planned.component.at(zs.zone);
          if (!comp) continue;
          std::string ids;
          for (std::uint32_t h : zs.first_invalid) ids += (ids.empty() ? "" : ", ") + std::to_string(h);
          refused.components.push_back(*comp);
          refused.steps.push_back({"valid", 0, "cells " + it.plan.zones[zs.zone].urz.str() + ": the concave zone's templates left " +
                                                   std::to_string(zs.invalid) + " invalid hexes after smoothing (first: hex " + ids +
                                                   "): grown to its bounding box instead"});
          again = true;
        }
        if (again) continue;
        std::promise<QualityTable> done;
        done.set_value(quality_table(std::span<const double>(values)));
        quality = done.get_future();
      } else {
        quality = std::async(beside, [&] {
          measure_values();
          return quality_table(std::span<const double>(values));
        });
      }
      ConformityReport report = check_conformity_topology(next.mesh);
      it.quality = quality.get();
      record_validity(report, values);
      const bool concave = std::any_of(it.plan.zones.begin(), it.plan.zones.end(), [](const Zone& z) { return !z.parts.empty(); });
      if (const std::string bad = dual_failures(report, kBallEuler); !bad.empty() && concave && !concave_failed) {
        const std::string e = "refine: level " + std::to_string(level) + " result fails the dual checks: " + bad;
        if (!options.closure)
          throw RefineError("closure rule 'concave': " + e + "; refused (--no-closure: the concave zones would grow to their bounding boxes)");
        concave_failed = e;
        continue;
      }
      it.check = judged(std::move(report), kBallEuler, level, allow_invalid_at(level));
      if (level < options.levels) sj_now.assign(values.begin(), values.end());  // the next level's unchanged hexes
      lm = std::move(next);
      break;
    }
    it.seconds_check = seconds_since(t0);
    it.plan.mask.clear();
    it.plan.mask.shrink_to_fit();
    out.iterations.push_back(std::move(it));
  }
  if (options.smooth) {
    progress("smoothing", 0.95);
    SmoothOptions so = *options.smooth;
    so.frozen.clear();
    if (options.freeze_unrefined) so.frozen = unrefined_vertices(lm.mesh);
    out.smoothing = smooth(lm.mesh, so);
    // Positions moved: the stored quality and the inverted-hex check follow them.
    std::vector<double> values = scaled_jacobians(lm.mesh);
    auto sj = lm.mesh.hex_attributes().get<double>("scaled_jacobian");
    std::copy(values.begin(), values.end(), sj.begin());
    out.smoothed_check = judged(check_conformity(lm.mesh, values), kBallEuler, options.levels, options.allow_invalid);
  }
  progress("done", 1.0);
  out.mesh = std::move(lm.mesh);
  return out;
}

}  // namespace

PlanOnly plan_grid(HexMesh grid, const RefineOptions& options, const std::string& what) {
  if (options.regions.empty()) throw Error("refine: no region given");
  require_finite_points(grid, what);
  LatticeMesh lm = start_refinement(std::move(grid), what);
  check_refinement_memory({lm.base_dims[0], lm.base_dims[1], lm.base_dims[2]}, options.regions, options.levels);
  PlanOnly out;
  out.estimate = estimate_refinement({lm.base_dims[0], lm.base_dims[1], lm.base_dims[2]}, options.regions, options.levels);
  const std::vector<char> marked = mark_region(lm, options.regions);
  Planned planned = close_and_plan(lm, marked, options);
  out.closure = std::move(planned.closure);
  out.plan = std::move(planned.plan);
  out.problems = std::move(planned.problems);
  return out;
}

}  // namespace hexdual::refine
