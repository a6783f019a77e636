// 2-refinement of any hex mesh: closure by dual neighbourhoods around the plan on the
// mesh's own sheets, then the templates placed and checked as on grids
// (unstructured_two.hpp).
#include "unstructured_two.hpp"

#include <algorithm>
#include <future>
#include <limits>
#include <set>
#include <unordered_map>

#include "hexdual/core/budget.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "hexdual/core/side_sets.hpp"

#include "carry.hpp"
#include "checks.hpp"
#include "dual_plan.hpp"
#include "levels.hpp"
#include "three_refinement.hpp"

namespace hexdual::refine {

namespace {

/// " (at a singular edge of valence V)" when hex h has an interior edge whose valence is not
/// 4, or a boundary edge whose valence is not 1 or 2 (empty otherwise).
std::string singular_near(const HexMesh& mesh, std::uint32_t h) {
  for (int le = 0; le < hex::kEdges; ++le) {
    const EdgeId e = mesh.edge(HexId(h), le);
    const std::size_t v = mesh.edge_valence(e);
    const bool boundary = mesh.is_boundary(e);
    if ((!boundary && v != 4) || (boundary && v > 2))
      return " (at a singular edge of valence " + std::to_string(v) + (boundary ? " on the boundary" : "") + ")";
  }
  return {};
}

[[noreturn]] void refuse(const HexMesh& mesh, const impl::DualProblem& p, const std::string& why) {
  throw RefineError("refine (2-refinement): " + why + ": " + p.where + singular_near(mesh, p.hex) + ": " + p.detail +
                    "; --method 3-refinement refines any hex mesh");
}

/// The input with the hex attributes every level writes (as start_refinement does for grids).
HexMesh prepared(HexMesh m) {
  AttributeSet& ha = m.hex_attributes();
  for (const char* name : {keys::level.name, keys::source_cell.name, keys::template_index.name})
    if (const Attribute* a = ha.find(name); a && (!a->is_int() || a->components != 1))
      throw Error("refine: hex attribute '" + std::string(name) + "' is not one int32 per hex (refinement writes it)");
  if (!ha.find(keys::level.name)) ha.add(keys::level, 0);
  auto src = ha.add(keys::source_cell, 0);
  for (std::size_t h = 0; h < src.size(); ++h) src[h] = static_cast<std::int32_t>(h);
  auto tmpl = ha.add(keys::template_index, 0);
  std::fill(tmpl.begin(), tmpl.end(), 0);
  return m;
}

}  // namespace

UnstructuredTwoPlan plan_unstructured_two(const HexMesh& mesh, std::span<const char> marked, const RefineOptions& options) {
  const std::size_t nh = mesh.n_hexes();
  if (marked.size() != nh)
    throw Error("refine: " + std::to_string(marked.size()) + " region flags for a mesh of " + std::to_string(nh) + " hexes");
  std::vector<char> U(nh, 0);
  std::size_t n_marked = 0;
  for (std::size_t h = 0; h < nh; ++h)
    if (marked[h]) {
      U[h] = 1;
      ++n_marked;
    }
  if (n_marked == 0) throw RefineError("refine: the region holds no hex");
  UnstructuredTwoPlan out;
  ClosureReport& closure = out.closure;
  closure.marked = n_marked;
  // Closure: plan, join the hexes the problems name, plan again.
  const std::size_t bound = impl::kMaxGrowth * n_marked + impl::kGrowthSlack;
  std::size_t in_r = n_marked;
  impl::DualPlan& plan = out.dual;
  impl::SheetJoins joins(mesh);  // U only grows: each round joins across its new hexes' faces
  std::vector<std::uint32_t> entered;  // the hexes the last round joined to its hull
  for (int round = 0;; ++round) {
    // The hull first: on a grid, a cell set no outside cell meets in two faces is a union
    // of boxes apart from each other (closure's "box" and "merge" rules, read on faces).
    // After the first round only around the hexes that entered (U was its hull before).
    const std::size_t hull = round == 0 ? impl::fill_notches(mesh, U) : impl::fill_notches(mesh, U, entered);
    if (hull > 0) {
      if (!options.closure)
        throw RefineError("refine (2-refinement): closure is off and " + std::to_string(hull) +
                          " hexes outside the region meet it in two or more faces (a notch no template fills); "
                          "--method 3-refinement refines any hex mesh");
      in_r += hull;
      closure.steps.push_back({ClosureRule::Box, static_cast<std::int64_t>(hull),
                                  std::to_string(hull) + " hexes meeting the region in two or more faces joined it"});
      if (in_r > bound)
        throw RefineError("refine (2-refinement): closure would grow the region past " + std::to_string(bound) +
                          " hexes filling its notches; --method 3-refinement refines any hex mesh");
    }
    plan = impl::plan_dual(mesh, U, {}, &joins);
    if (plan.problems.empty()) break;
    const impl::DualProblem& first = plan.problems.front();
    if (!options.closure) refuse(mesh, first, "closure is off and the region cannot be planned as it is");
    std::set<std::uint32_t> grow;
    bool pairing = false;
    for (const impl::DualProblem& p : plan.problems) {
      const std::vector<std::uint32_t>* take = &p.grow;
      if (p.rule == PlanRule::Pairing && !p.alternatives.empty()) {
        // The end after whose growth (and the hull) the pieces are nearest to pairing.
        std::vector<const std::vector<std::uint32_t>*> tries{&p.grow};
        for (const auto& alt : p.alternatives) tries.push_back(&alt);
        std::size_t fewest = std::numeric_limits<std::size_t>::max();
        for (const auto* t : tries) {
          std::vector<char> trial = U;
          for (std::uint32_t x : *t) trial[x] = 1;
          (void)impl::fill_notches(mesh, trial, *t);  // U is its hull here
          const std::size_t conflicts = impl::pairing_conflicts(mesh, trial);
          if (conflicts < fewest) {
            fewest = conflicts;
            take = t;
          }
          if (conflicts == 0) break;
        }
      }
      for (std::uint32_t x : *take)
        if (!U[x] && grow.insert(x).second && p.rule == PlanRule::Pairing) pairing = true;
    }
    if (grow.empty()) refuse(mesh, first, "the region cannot close");
    if (round + 1 >= impl::kMaxClosureRounds || in_r + grow.size() > bound)
      refuse(mesh, first,
             "closure would grow the region past " + std::to_string(bound) + " hexes (" + std::to_string(impl::kMaxGrowth) +
                 " x " + std::to_string(n_marked) + " marked + " + std::to_string(impl::kGrowthSlack) + ") or " +
                 std::to_string(impl::kMaxClosureRounds) + " rounds, near");
    for (std::uint32_t x : grow) U[x] = 1;
    entered.assign(grow.begin(), grow.end());
    in_r += grow.size();
    closure.steps.push_back({pairing ? ClosureRule::Pairing : ClosureRule::Template, static_cast<std::int64_t>(grow.size()),
                                std::to_string(grow.size()) + " hexes joined the region (" + first.where + ": " + first.detail +
                                    "), " + std::to_string(plan.problems.size()) + " problems"});
  }
  closure.refined = in_r;
  closure.added = static_cast<std::int64_t>(in_r) - static_cast<std::int64_t>(n_marked);
  // The plan as refine_grid reports it.
  RefinementPlan& rp = out.plan;
  rp.mask.assign(nh, 0);
  std::copy(plan.mask.begin(), plan.mask.end(), rp.mask.begin());
  rp.output_hexes = plan.output_hexes;
  rp.template_uses.assign(templates::default_library().size(), 0);
  const auto& table = refinement_table();
  for (EdgeMask m : plan.mask)
    if (m != 0) {
      ++rp.refined_hexes;
      ++rp.template_uses[table.find(m)->index];
    }
  return out;
}

RefinedCells place_unstructured_two(HexMesh&& mesh, const RefinementPlan& plan) {
  const std::size_t nh = mesh.n_hexes();
  // The memory budget (core/budget.hpp) before anything is built: closure can grow far.
  check_memory(sat_add(mesh_bytes(mesh.n_vertices(), nh), mesh_bytes(plan.output_hexes, plan.output_hexes, 2 * plan.output_hexes)),
               "refine: 2-refinement would make " + std::to_string(plan.output_hexes) + " hexes");
  // Instantiation through the grids' welding, on the input itself (moved in, not copied).
  LatticeMesh lm;
  lm.mesh = prepared(std::move(mesh));
  lm.base_dims = {1, 1, 1};
  lm.cell.assign(nh, Cell{kNoCell, kNoCell, kNoCell});
  lm.index_cells();
  RefinedCells cells = instantiate_cells(lm, plan, 1);
  std::fill(cells.cell.begin(), cells.cell.end(), Cell{kNoCell, kNoCell, kNoCell});  // no lattice here
  return cells;
}

RefineResult refine_unstructured_two(const HexMesh& mesh, std::span<const char> marked, const RefineOptions& options) {
  return refine_unstructured_two(HexMesh(mesh), marked, options);
}

RefineResult refine_unstructured_two(HexMesh&& mesh, std::span<const char> marked, const RefineOptions& options) {
  impl::Stopwatch clock;
  // The input's values (its quality table, and those of the hexes the result keeps as they
  // are) beside the planning, with a second thread (RefineOptions::threads).
  const std::launch beside = options.threads > 1 ? std::launch::async : std::launch::deferred;
  std::future<std::vector<double>> input_future = std::async(beside, [&mesh] { return scaled_jacobians(mesh); });
  UnstructuredTwoPlan planned = plan_unstructured_two(mesh, marked, options);
  RefineResult out;
  IterationReport input;
  const std::vector<double> input_values = input_future.get();
  input.quality = quality_table(input_values);
  out.iterations.push_back(std::move(input));
  const std::int64_t euler = impl::boundary_euler(mesh);
  IterationReport it;
  it.level = 1;
  it.closure = std::move(planned.closure);
  it.plan = std::move(planned.plan);
  it.seconds_plan = clock.lap();

  RefinedCells cells = place_unstructured_two(std::move(mesh), it.plan);
  const detail::BigVector<std::uint32_t> parent = std::move(cells.parent);
  const detail::BigVector<char> unchanged = std::move(cells.unchanged);
  LatticeMesh result = build_lattice_mesh(std::move(cells));  // side sets carried (instantiate_cells)
  it.seconds_instantiate = clock.lap();

  // The values beside the topology checks (both only read the result's mesh), as the grid
  // path does; a hex copied unchanged (same corners, same positions) has its parent's value.
  auto sj = result.mesh.hex_attributes().add(keys::scaled_jacobian, 0.0);
  const std::span<const double> values(sj.data(), sj.size());
  std::future<QualityTable> quality = std::async(beside, [&] {
    ScaledJacobianMemo memo;
    for (std::uint32_t h = 0; h < sj.size(); ++h)
      sj[h] = unchanged[h] ? input_values[parent[h]] : memo(result.mesh.hex_points(HexId(h)));
    return quality_table(values);
  });
  ConformityReport report = check_conformity_topology(result.mesh);
  it.quality = quality.get();
  record_validity(report, result.mesh, values);  // with the topology: check_conformity(mesh, values)
  it.check = impl::judged(std::move(report), euler, 1, options.allow_invalid, "refine (2-refinement)");
  it.seconds_check = clock.lap();
  out.iterations.push_back(std::move(it));
  out.mesh = std::move(result.mesh);
  return out;
}

}  // namespace hexdual::refine
