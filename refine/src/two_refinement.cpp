// One level of 2-refinement (two_refinement.hpp): its stages, the concave fallback, and
// two_refinement_level, which runs them.
#include "two_refinement.hpp"

#include <algorithm>

#include "hexdual/core/error.hpp"

#include "checks.hpp"
#include "zone_smoothing.hpp"

namespace hexdual::refine::impl {

namespace {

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
      case RegionSpec::Kind::Field:
      case RegionSpec::Kind::Ball:
      case RegionSpec::Kind::Aabb:
      case RegionSpec::Kind::Cells: {
        // A finer cell's centroid lies within half an input cell's diagonal of its input
        // cell's centroid: ball and aabb grown by that select every input cell a later
        // level's cells may come from.
        RegionSpec grown = s;
        if (s.kind == RegionSpec::Kind::Ball || s.kind == RegionSpec::Kind::Aabb) {
          double reach = 0;
          for (const HexId h : input.mesh.hexes()) {
            const HexPoints p = input.mesh.hex_points(h);
            reach = std::max(reach, 0.5 * norm(p[6] - p[0]));
          }
          grown.radius += reach;
          grown.min = grown.min - Vec3{reach, reach, reach};
          grown.max = grown.max + Vec3{reach, reach, reach};
        }
        const RegionSpec one[1] = {grown};
        for (const CellBox& b : component_boxes(input, mark_region(input, one)))
          out.push_back({{b.lo[0] << r, b.lo[1] << r, b.lo[2] << r},
                         {((b.hi[0] + 1) << r) - 1, ((b.hi[1] + 1) << r) - 1, ((b.hi[2] + 1) << r) - 1}});
        break;
      }
    }
  }
  return out;
}

/// Marks the cells of the nesting boxes (levels still to come need them refined);
/// returns how many were not marked already. With closure off, refuses instead.
std::int64_t add_nesting(const LatticeMesh& lm, std::span<const CellBox> boxes, std::vector<char>& marked, bool allow,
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

/// The nesting step of a level's closure report, first: the cells only the nesting boxes
/// marked are counted as added, not as marked.
void record_nesting(ClosureReport& closure, std::int64_t nested, std::span<const CellBox> nest) {
  if (nested <= 0) return;
  closure.marked -= static_cast<std::size_t>(nested);
  closure.added += nested;
  std::string list;
  for (const CellBox& b : nest) {
    if (!list.empty()) list.append(" ");
    list.append(b.str());
  }
  closure.steps.insert(closure.steps.begin(),
                       {ClosureRule::Nesting, nested, "cells " + list + ": the later levels' transitions need them refined"});
}

std::string problems_text(const std::vector<PlanProblem>& problems) {
  std::string s;
  const std::size_t shown = std::min<std::size_t>(problems.size(), 8);
  for (std::size_t i = 0; i < shown; ++i)
    s += "\n  " + std::string(rule_name(problems[i].rule)) + ": " + problems[i].where + ": " + problems[i].detail;
  if (problems.size() > shown) s += "\n  ... and " + std::to_string(problems.size() - shown) + " more";
  return s;
}

}  // namespace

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

Marked mark_level(const LatticeMesh& lm, const RefineOptions& options, std::span<const CellBox> nest, int level) {
  Marked out;
  out.cells = mark_region(lm, options.regions);
  out.nested = add_nesting(lm, nest, out.cells, options.closure, level);
  return out;
}

Planned ConcaveFallback::close_and_plan(const LatticeMesh& lm, std::span<const char> marked,
                                        const RefineOptions& options) const {
  Planned out;
  if (!options.concave || checks_failed_) {
    const std::vector<CellBox> boxes = close_region(lm, marked, options.closure, out.closure);
    out.plan = plan_refinement(lm, boxes, options.plan);
    out.problems = validate_plan(lm, out.plan);
    out.component.assign(out.plan.zones.size(), std::nullopt);
    return out;
  }
  std::vector<CellBox> not_concave = refused_;
  std::vector<ClosureStep> why = steps_;
  for (;;) {
    out.closure = ClosureReport{};
    const ConcaveClosure cc = close_region_concave(lm, marked, options.closure, out.closure, not_concave);
    out.plan = plan_refinement(lm, cc.boxes, cc.concave, options.plan);
    out.problems = validate_plan(lm, out.plan);
    out.component.assign(cc.boxes.size(), std::nullopt);
    for (const ConcaveRegion& reg : cc.concave) out.component.emplace_back(reg.component);
    bool retry = false;
    for (const PlanProblem& p : out.problems) {
      if (p.rule != PlanRule::Concave || !p.zone) continue;
      const ConcaveRegion& reg = cc.concave.at(*p.zone - cc.boxes.size());
      CellBox bounds = reg.parts.front();
      for (const CellBox& b : reg.parts) bounds = bounds.joined(b);
      if (!closure_)
        throw RefineError("closure rule 'concave': the concave region " + bounds.str() + " cannot be refined as it is (" +
                          p.detail + "); refused (--no-closure: it would grow to its bounding box)");
      if (std::find(not_concave.begin(), not_concave.end(), reg.component) != not_concave.end()) continue;
      not_concave.push_back(reg.component);
      why.push_back({ClosureRule::Concave, 0, "cells " + bounds.str() + ": not kept concave (" + p.detail + ")"});
      retry = true;
    }
    if (!retry) break;
  }
  out.closure.steps.insert(out.closure.steps.end(), why.begin(), why.end());
  return out;
}

bool ConcaveFallback::refuse_invalid_zones(const std::vector<ZoneSmoothing>& smoothed, const RefinementPlan& plan,
                                           const std::vector<std::optional<CellBox>>& component) {
  bool again = false;
  for (const ZoneSmoothing& zs : smoothed) {
    if (zs.invalid == 0 || !closure_) continue;
    const std::optional<CellBox>& comp = component.at(zs.zone);
    if (!comp) continue;
    std::string ids;
    for (std::uint32_t h : zs.first_invalid) ids += (ids.empty() ? "" : ", ") + std::to_string(h);
    refused_.push_back(*comp);
    steps_.push_back({ClosureRule::Valid, 0,
                      "cells " + plan.zones[zs.zone].urz.str() + ": the concave zone's templates left " +
                          std::to_string(zs.invalid) + " invalid hexes after smoothing (first: hex " + ids +
                          "): grown to its bounding box instead"});
    again = true;
  }
  return again;
}

bool ConcaveFallback::refuse_failed_checks(const ConformityReport& report, const RefinementPlan& plan, int level) {
  const std::string bad = dual_failures(report, kBallEuler);
  const bool concave = std::any_of(plan.zones.begin(), plan.zones.end(), [](const Zone& z) { return !z.parts.empty(); });
  if (bad.empty() || !concave || checks_failed_) return false;
  const std::string e = "refine: level " + std::to_string(level) + " result fails the dual checks: " + bad;
  if (!closure_)
    throw RefineError("closure rule 'concave': " + e + "; refused (--no-closure: the concave zones would grow to their bounding boxes)");
  checks_failed_ = e;
  return true;
}

void ConcaveFallback::report(ClosureReport& closure) const {
  if (checks_failed_)
    closure.steps.push_back({ClosureRule::Concave, 0, "the concave zones' result failed the checks (" + *checks_failed_ +
                                                          "): every part grown to its bounding box instead"});
}

Built instantiate_level(const LatticeMesh& lm, const RefinementPlan& plan, int level) {
  RefinedCells cells = instantiate_cells(lm, plan, level);
  Built out;
  out.parent = std::move(cells.parent);
  out.unchanged = std::move(cells.unchanged);
  out.result = build_lattice_mesh(std::move(cells));
  return out;
}

// The values go straight into the result's attribute: a second array of their size on
// fresh pages would cost about as much as computing them.
ResultValues::ResultValues(Built& built, const std::vector<double>& previous)
    : built_(built), previous_(previous), values_(built.result.mesh.hex_attributes().add(keys::scaled_jacobian, 0.0)) {}

void ResultValues::measure() {
  ScaledJacobianMemo memo;  // the children of equal parents repeat (box grids)
  const HexMesh& mesh = built_.result.mesh;
  for (std::uint32_t h = 0; h < values_.size(); ++h)
    values_[h] = (built_.unchanged[h] && !previous_.empty()) ? previous_[built_.parent[h]] : memo(mesh.hex_points(HexId(h)));
  measured_ = true;
}

std::vector<ZoneSmoothing> smooth_concave_templates(Built& built, ResultValues& values, const RefinementPlan& plan,
                                                    bool freeze_unrefined) {
  if (plan.blocks.empty()) return {};
  // The values are needed first, so they are not measured beside the checks.
  values.measure();
  return smooth_concave_zones(built.result.mesh, values.values(), plan, built.parent, freeze_unrefined);
}

Checked check_level(const Built& built, ResultValues& values, std::launch beside) {
  // The values and their table beside the topology checks (both read the result's mesh
  // only), unless they are known already.
  std::future<QualityTable> quality;
  if (values.measured()) {
    std::promise<QualityTable> done;
    done.set_value(quality_table(std::span<const double>(values.values())));
    quality = done.get_future();
  } else {
    quality = std::async(beside, [&values] {
      values.measure();
      return quality_table(std::span<const double>(values.values()));
    });
  }
  Checked out;
  out.report = check_conformity_topology(built.result.mesh);
  out.quality = quality.get();
  record_validity(out.report, values.values());
  return out;
}

LatticeMesh two_refinement_level(const LevelRun& run, const LatticeMesh& lm, int level, std::span<const CellBox> nest,
                                 MeshQuality& quality, IterationReport& it, Stopwatch& clock) {
  const RefineOptions& options = run.options;
  const double base = double(level - 1) / options.levels, step = 1.0 / options.levels;
  const Marked marked = mark_level(lm, options, nest, level);
  ConcaveFallback fallback(options.closure);
  for (;;) {  // one attempt per fallback
    Planned planned = fallback.close_and_plan(lm, marked.cells, options);
    it.closure = std::move(planned.closure);
    fallback.report(it.closure);
    record_nesting(it.closure, marked.nested, nest);
    it.plan = std::move(planned.plan);
    if (!planned.problems.empty())
      throw RefineError("refine: the level " + std::to_string(level) + " plan is not sound:" + problems_text(planned.problems));
    it.seconds_plan = clock.lap();
    run.progress("level " + std::to_string(level) + ": instantiating templates", base + 0.3 * step);
    Built built = instantiate_level(lm, it.plan, level);
    quality.settle();
    it.seconds_instantiate = clock.lap();
    run.progress("level " + std::to_string(level) + ": checking the result", base + 0.7 * step);
    ResultValues values(built, quality.values);
    it.concave_smoothing = smooth_concave_templates(built, values, it.plan, options.freeze_unrefined);
    if (fallback.refuse_invalid_zones(it.concave_smoothing, it.plan, planned.component)) continue;
    Checked checked = check_level(built, values, run.beside);
    it.quality = checked.quality;
    if (fallback.refuse_failed_checks(checked.report, it.plan, level)) continue;
    it.check = judged(std::move(checked.report), kBallEuler, level, run.allow_invalid_at(level), run.subject);
    if (level < options.levels) quality.values.assign(values.values().begin(), values.values().end());  // the next level's unchanged hexes
    it.seconds_check = clock.lap();
    it.plan.mask.clear();
    it.plan.mask.shrink_to_fit();
    return std::move(built.result);
  }
}

}  // namespace hexdual::refine::impl
