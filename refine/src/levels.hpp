// Internal to refine/: one refinement level per method, behind refine_grid's method switch
// (refine.cpp), and what every level shares with the driver. 2-refinement's level is the
// pipeline mark -> close -> plan -> validate -> instantiate -> check
// (two_refinement.hpp, docs/design.md#levels); the baselines (3-refinement, pillowing:
// docs/design.md#baselines) are one level each, in files of their own
// (three_refinement.cpp, pillow_refinement.cpp), checked by the driver.
#pragma once

#include <chrono>
#include <functional>
#include <future>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hexdual/refine/refine.hpp"

namespace hexdual::refine::impl {

/// Wall-clock laps of a level's phases (IterationReport::seconds_*).
class Stopwatch {
 public:
  /// Seconds since the last lap (or the start), and a new lap from now.
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - t0_).count();
    t0_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

/// What one refine_grid call's levels share: its options, how passes that only read run
/// beside the work that needs them, the name its errors give the input, progress.
struct LevelRun {
  const RefineOptions& options;
  /// Passes that only read what the next steps also only read run beside them: on a
  /// second thread with threads > 1 (std::async), else on this one when their result is
  /// needed (deferred). Each computes the same values either way.
  std::launch beside;
  /// "refine of WHAT": a result that fails the checks names the input it came from
  /// (issue 26; checks.hpp judged).
  std::string subject;

  LevelRun(const RefineOptions& o, const std::string& what);
  void progress(const std::string& phase, double fraction) const {
    if (options.progress) options.progress(phase, fraction);
  }
  /// Invalid hexes are judged on the result: the last level's after `smooth` when asked,
  /// so a level before it returns them (allow_invalid) and the smoothed mesh is judged.
  [[nodiscard]] bool allow_invalid_at(int level) const {
    return options.allow_invalid || (options.smooth && level == options.levels);
  }
};

/// The scaled Jacobian of every hex of the current mesh, level to level: an unchanged hex
/// keeps its value, so each level computes it for its new hexes only. The input's values
/// are computed beside level 1's planning and instantiation (they only read the input)
/// and settled before the input is replaced. Declared after the mesh it reads: destroyed,
/// and so waited for, first when an exception leaves.
class MeshQuality {
 public:
  /// With `compute_input` false the input has no values (every hex of level 1 measured)
  /// and no table.
  MeshQuality(const LatticeMesh& input, bool compute_input, std::launch beside);
  /// Waits for the input's values (once; later calls do nothing): `values` gets them and
  /// `input_table` (iteration 0's quality) their table. Must be called before the input
  /// changes.
  void settle();
  /// The current mesh's values, one per hex (empty: unknown, all measured).
  std::vector<double> values;
  std::optional<QualityTable> input_table;

 private:
  std::future<std::vector<double>> input_;
};

/// One level of 2-refinement on lm (two_refinement.hpp): the level's report in `it`
/// (closure, plan, check, concave smoothing, quality, seconds), the refined mesh returned;
/// quality.values become the result's (for the next level) when a level follows.
/// `nest`: the boxes later levels need refined at this one (nesting_boxes). Throws
/// RefineError for a region closure refuses, a plan with a problem, a result that fails
/// the checks (after the concave fallback, two_refinement.hpp ConcaveFallback).
[[nodiscard]] LatticeMesh two_refinement_level(const LevelRun& run, const LatticeMesh& lm, int level,
                                               std::span<const CellBox> nest, MeshQuality& quality, IterationReport& it,
                                               Stopwatch& clock);

/// One level of the 3-refinement baseline on lm (an input grid, three_refinement.cpp):
/// closure without the pairing rule (it.closure), the zones and template uses (it.plan),
/// it.seconds_plan; the refined mesh, not checked yet (refine.cpp checks every baseline's
/// result alike). Throws RefineError as closure and refine_three do.
[[nodiscard]] LatticeMesh three_refinement_level(const LevelRun& run, const LatticeMesh& lm, int level, IterationReport& it,
                                                 Stopwatch& clock);

/// One level of the pillowing baseline (pillow1, pillow2) on lm (pillow_refinement.cpp):
/// the pair-closed cell set (it.closure, close_for_pillowing) pillowed; a cell set whose
/// result fails the checks (pillowing_failures) pillowed again as closure's boxes, the
/// closure report saying so (step "box"). it.plan gets the template uses (none) and
/// refined_hexes = the pillow operations; it.seconds_plan. The result is not checked yet.
[[nodiscard]] LatticeMesh pillowing_level(const LevelRun& run, const LatticeMesh& lm, int level, IterationReport& it,
                                          Stopwatch& clock);

}  // namespace hexdual::refine::impl
