// Internal to refine/: one level of 2-refinement as a pipeline, one function per stage
// (docs/design.md#levels):
//
//   mark         the cells the region specs select, and those later levels need (nesting)
//   close, plan, validate
//                closure (boxes; concave unions kept as they are), the plan of every zone
//                and its validation (plan.hpp), one stage because a concave zone whose plan
//                has a problem goes back to closure
//   instantiate  the templates placed and welded, the kernel built (refine.hpp)
//   check        the new hexes' scaled Jacobians, the concave zones' templates smoothed in
//                the mesh, the dual/ checks and the validity (checks.hpp)
//
// two_refinement_level (levels.hpp) runs them in that order. A concave zone that cannot be
// built as it is goes back to closure as its bounding box: the ConcaveFallback policy,
// asked by the stage that finds it (planning, the smoothing, the checks), decides and
// records why; the level is then built again from closure.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hexdual/refine/refine.hpp"

#include "levels.hpp"

namespace hexdual::refine::impl {

/// For each level L < levels, the URZ boxes (resolution L-1) it must refine so that every
/// later level's transition lies in refined cells: planned from the last level down, each
/// level's boxes are its own region and the parents of the next level's boxes grown by one
/// layer, closed by the merge and pairing rules. nest[L] for L = 1 .. levels-1 (nest[0]
/// and nest[levels] empty).
[[nodiscard]] std::vector<std::vector<CellBox>> nesting_boxes(const LatticeMesh& input, std::span<const RegionSpec> specs,
                                                              int levels);

/// Stage mark: one flag per hex of lm, set for the finest lattice's cells the specs select
/// (mark_region) or a nesting box holds; `nested` counts the cells only the nesting boxes
/// added. With closure off a cell the nesting adds is refused (RefineError, rule
/// "nesting"): the region must already hold what later levels need.
struct Marked {
  std::vector<char> cells;
  std::int64_t nested = 0;
};
[[nodiscard]] Marked mark_level(const LatticeMesh& lm, const RefineOptions& options, std::span<const CellBox> nest, int level);

/// The stage close, plan, validate as it came out: closure's report, the plan, its
/// problems (validate_plan), and per zone of the plan the component (bounding box of the
/// marked cells) a concave zone was closed from (unset for a box zone).
struct Planned {
  ClosureReport closure;
  RefinementPlan plan;
  std::vector<PlanProblem> problems;
  std::vector<std::optional<CellBox>> component;
};

/// The concave fallback: a concave zone that cannot be built as it is is refined as
/// closure's bounding box of its component instead, and the closure report says why. One
/// policy for the three stages that can find it, each asking it in turn:
///   planning  its plan has a problem (rule concave): that component is closed as a box
///             (step "concave", "not kept concave (why)") and the level planned again;
///   smoothing its templates are still invalid after their smoothing in the mesh: that
///             component is closed as a box (step "valid") and the level built again;
///   checks    the level's result fails the dual checks with concave zones in it: every
///             part grows to its bounding box (concave off, step "concave") and the level
///             is built again.
/// With closure off there is no fallback: the plan's problem and the failed checks are the
/// error (RefineError, rule "concave"), and invalid hexes are judged as any (allow_invalid).
/// One per level; what it refused stays refused for the level's later attempts.
class ConcaveFallback {
 public:
  explicit ConcaveFallback(bool closure) : closure_(closure) {}

  /// The stage close, plan, validate: closure (close_region_concave with the components
  /// refused so far closed as boxes; close_region alone when `options.concave` is off or
  /// the checks failed), plan_refinement and validate_plan, repeated while a concave
  /// zone's plan has a problem (planning's fallback; those steps are appended to the
  /// closure report, after the earlier stages' "valid" ones). Postcondition: no problem of
  /// rule concave is left (with closure on); other problems are returned, not thrown.
  [[nodiscard]] Planned close_and_plan(const LatticeMesh& lm, std::span<const char> marked, const RefineOptions& options) const;

  /// Smoothing's fallback: the zones of `smoothed` left with invalid hexes refuse their
  /// components (`component`: Planned::component). True: build the level again.
  bool refuse_invalid_zones(const std::vector<ZoneSmoothing>& smoothed, const RefinementPlan& plan,
                            const std::vector<std::optional<CellBox>>& component);

  /// The checks' fallback: `report` fails the dual checks and the plan has concave zones
  /// (and this is the first time): concave zones are off from now on. True: build the level
  /// again. Closure off: RefineError naming what failed.
  bool refuse_failed_checks(const ConformityReport& report, const RefinementPlan& plan, int level);

  /// The step the checks' fallback adds to the level's closure report (none before it).
  void report(ClosureReport& closure) const;

 private:
  bool closure_;
  std::vector<CellBox> refused_;            // components closed as boxes (smoothing's fallback)
  std::vector<ClosureStep> steps_;          // and why ("valid")
  std::optional<std::string> checks_failed_;  // the checks' fallback: what failed
};

/// Stage instantiate: the refined cells (instantiate_cells) and the kernel built from
/// them, with per output hex its parent in lm and whether it is that hex unchanged.
/// Precondition: the plan is sound (validate_plan empty).
struct Built {
  LatticeMesh result;
  detail::BigVector<std::uint32_t> parent;
  detail::BigVector<char> unchanged;
};
[[nodiscard]] Built instantiate_level(const LatticeMesh& lm, const RefinementPlan& plan, int level);

/// Stage check, its first part: the result's scaled Jacobians, in its "scaled_jacobian"
/// attribute (added here): an unchanged hex's from `previous` (the values of the mesh the
/// plan was made on; empty: all computed), the others measured (ScaledJacobianMemo).
class ResultValues {
 public:
  ResultValues(Built& built, const std::vector<double>& previous);
  /// Fills the values (reads the result's points; writes only the attribute).
  void measure();
  [[nodiscard]] bool measured() const { return measured_; }
  [[nodiscard]] std::span<double> values() const { return values_; }

 private:
  Built& built_;
  const std::vector<double>& previous_;
  std::span<double> values_;
  bool measured_ = false;
};

/// Stage check, the concave zones: their templates' flat (or, on sheared cells, folded)
/// hexes smoothed in the mesh (zone_smoothing.hpp), zone by zone, the values measured
/// first and updated. Empty without blocks.
[[nodiscard]] std::vector<ZoneSmoothing> smooth_concave_templates(Built& built, ResultValues& values,
                                                                  const RefinementPlan& plan, bool freeze_unrefined);

/// Stage check, the checks: the topology (check_conformity_topology) and the quality table
/// of the values, measured beside it (`beside`) unless they are already; the validity recorded
/// from the values (record_validity without the mesh: the collapsed-edge scan reads every
/// hex's points again, 14% of CentredBlock/64/1's CPU; `hexdual check` names collapsed
/// edges). Nothing judged yet (checks.hpp judged).
struct Checked {
  ConformityReport report;
  QualityTable quality;
};
[[nodiscard]] Checked check_level(const Built& built, ResultValues& values, std::launch beside);

}  // namespace hexdual::refine::impl
