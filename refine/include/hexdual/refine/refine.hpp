// 2-refinement of structured grids: mark -> close -> plan -> validate the plan ->
// instantiate the templates -> validate the mesh, once per level.
//
// Instantiation replaces each planned hex by its oriented template (PlacementTable by
// the hex's mask), placed by the hex's trilinear map, so refined cells follow a DEM
// grid's sheared columns and nodes on the boundary stay on its faces. Shared nodes are
// welded by an exact key, never by distance: a template node at a corner of its parent
// is that corner's vertex, at an edge midpoint the parent mesh's edge, at a face centre
// its face, at the centre the parent hex. Hex attributes of the result:
//   level        0 for an input cell left unchanged; L for every hex a template of level L made
//   source_cell  the input cell (hex id of the input grid) the hex lies in
//   template     0 for an unchanged hex, else 1 + the index in templates::default_library()
//                of the template that made it (a-f: 1-6, as `hexdual templates list` orders them)
//   scaled_jacobian  the hex's Verdict scaled Jacobian (refine_grid() stores it; it is computed
//                once for the quality table and the validity check)
// and every hex attribute of the input carried from parent to children (the input grid's
// "ijk" becomes "source_ijk": the refined mesh is no longer a grid). Side sets follow their
// faces (a named face of a refined hex becomes its children's faces on it) and node sets
// are kept, except through a level whose plan has block templates (concave zones): there
// both are dropped.
//
// The result of every level is checked with the dual/ conformity checker: 0 dangling
// chords, every face used at most twice, a closed 2-manifold boundary with the input's
// Euler characteristic, and every hex valid (core/quality.hpp hex_validity: no inverted,
// no degenerate hex, flat or zero-length). A result that fails is a RefineError, never an
// output; with RefineOptions::allow_invalid a result whose only fault is invalid hexes is
// returned, with them counted (the CLI's --allow-invalid, exit 3).
//
// Valid by default: the three-concave template has hexes its own block planes force flat
// (templates/block.hpp forced_flat_hexes), which inside a mesh lie on interior planes.
// Every level smooths those zones in the mesh (the nodes of their block hexes and one ring
// of hexes around; IterationReport::concave_smoothing), and a zone the smoother cannot
// make valid is planned again as closure's bounding box (closure step "valid").
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hexdual/core/quality.hpp"
#include "hexdual/core/side_sets.hpp"
#include "hexdual/dual/conformity.hpp"
#include "hexdual/core/smooth.hpp"
#include "hexdual/refine/plan.hpp"
#include "hexdual/refine/region.hpp"

namespace hexdual::refine {

/// The lattice view of a structured grid (lattice_of_grid) with the hex attributes every
/// level writes: level 0, source_cell = the hex's own id, template 0. Error naming `what`
/// for a mesh that is not a structured grid, or whose level / source_cell / template
/// attributes exist with another type.
[[nodiscard]] LatticeMesh start_refinement(HexMesh grid, const std::string& what = "the mesh");

/// The refined mesh as arrays, before the kernel is built: points (the input's vertices
/// first, in their order, then the new nodes; every point is used by a cell: the input
/// vertices a block template does not keep, inside its cells, are left out), cells, the
/// hex and vertex attributes, and per hex its cell of the new finest lattice (kNoCell
/// unless it is a child of a 1-to-8 template). The big arrays are
/// huge-page storage (core/detail/huge_alloc.hpp), which the kernel takes without a copy.
struct RefinedCells {
  GridDims base_dims{};
  int resolution = 0;
  detail::BigVector<Vec3> points;
  detail::BigVector<HexCell> cells;
  AttributeSet hex_attributes, vertex_attributes;
  detail::BigVector<Cell> cell;
  /// Per output hex: the input hex it lies in, and whether it is that hex copied unchanged
  /// (same corners, same positions: its quality need not be computed again).
  detail::BigVector<std::uint32_t> parent;
  detail::BigVector<char> unchanged;
  /// The input's side sets on the output hexes and its node sets, when the plan has no
  /// block templates (else empty: lost, as the CLI warns); see refine/src/carry.hpp.
  std::vector<SideSet> side_sets;
  std::vector<NodeSet> node_sets;
};
/// The first half of instantiate_plan: every planned hex's template placed and welded,
/// no topology built (for callers with their own mesh structure, and for measuring).
[[nodiscard]] RefinedCells instantiate_cells(const LatticeMesh& lm, const RefinementPlan& plan, int level);
/// The second half: the kernel built from the arrays (RefineError if the cells do not fit).
[[nodiscard]] LatticeMesh build_lattice_mesh(RefinedCells cells);

/// Replaces every hex of lm with a non-zero mask by its template. Preconditions:
/// validate_plan(lm, plan) is empty. The result's finest lattice has resolution + 1 and
/// consists of the cells of the 1-to-8 templates (URZ).
[[nodiscard]] LatticeMesh instantiate_plan(const LatticeMesh& lm, const RefinementPlan& plan, int level);

/// The dual/ checks of a refinement result against its input's boundary Euler
/// characteristic, and its validity; `scaled_jacobians` are the result's (one per hex),
/// from which the invalid hexes (hex_validity: ConformityReport::inverted, degenerate,
/// undefined, with their lists) are recorded (check_conformity(result, scaled_jacobians):
/// the collapsed edges too, reported, no failure by themselves). Throws RefineError
/// listing what failed (dangling chords, hanging nodes, boundary contacts, over-shared
/// faces, non-manifold boundary, Euler characteristic, invalid hexes by kind) with the
/// first offending entities. With `allow_invalid`, invalid hexes alone are no failure
/// (they are counted in the report).
ConformityReport check_refined(const HexMesh& result, std::span<const double> scaled_jacobians,
                               std::int64_t input_boundary_euler, int level, bool allow_invalid = false);

/// The 3-refinement baseline (thesis Figure 3-2): every cell of the zones split 1 to 27
/// (template full-27), cells sharing a face with a zone get the 13-hex face transition
/// (face-13), cells sharing only an edge the 5-hex edge transition (edge-5): one transition
/// layer, no pairing rule; nodes welded exactly by parent entity and position. `uses`
/// counts the hexes each library template went into. RefineError if a hex's split edges
/// fit no template (zones closer than closure allows).
[[nodiscard]] LatticeMesh refine_three(const LatticeMesh& lm, std::span<const CellBox> zones, int level,
                                       std::vector<std::size_t>& uses);

/// The pillowing baseline (thesis Section 2.2, Appendix E): a region of cells refined 1 to
/// 8 by sheet insertion alone. Axis by axis, each pair of neighbouring cell layers (a lone
/// layer only against the domain boundary): the region's cells in those layers, their
/// footprint grown by `layers` (1 or 2) cells along the other two axes, are pillowed with
/// the copies at the cells' midpoints: the new sheet splits those layers along the axis
/// and turns in the transition layers. Input: a grid (resolution 0) prepared by
/// start_refinement; `region` one flag per hex, pair-closed along every axis (each
/// region cell's partner layer is in it, for one parity per axis; Error otherwise).
/// Postconditions: every region cell is split into 8 hexes; the input cells the pillows
/// went through get `level`; no check is run (check_refined does that). After each
/// pillow the hexes below scaled Jacobian 0.3 in the cells pillows went through (none on
/// boxes; an input cell no pillow reached is left as it came, however poor) are repaired
/// by core's smoother, their nodes and their neighbours' only: at concave edges and corners
/// the copies placed at half thickness make the hex inside the bend flat, and the
/// back-off of flat copies leaves pillow hexes too thin for the next pillow's placement
/// (pillow_refinement.cpp). Unions of boxes then pass the checks but for about 1 in 100
/// (inverted hexes the repair does not undo); refine_grid falls back to closure's boxes
/// for those. `pillows` counts the operations.
[[nodiscard]] LatticeMesh refine_by_pillowing(const LatticeMesh& lm, std::span<const char> region, int layers, int level,
                                              std::size_t& pillows);
/// The same zone by zone (closure's boxes, transitions apart), each with its own parity.
[[nodiscard]] LatticeMesh refine_by_pillowing(const LatticeMesh& lm, std::span<const CellBox> zones, int layers, int level,
                                              std::size_t& pillows);

/// Refinement methods: the thesis's 2-refinement (templates a-f, two transition layers)
/// and the baselines it compares with: 3-refinement, and refinement by pillowing with one
/// or two transition layers.
enum class Method { TwoRefinement, ThreeRefinement, Pillow1, Pillow2 };
[[nodiscard]] std::string method_name(Method m);
/// "2-refinement", "3-refinement", "pillow1" or "pillow2"; Error otherwise.
[[nodiscard]] Method parse_method(const std::string& text);

struct RefineOptions {
  Method method = Method::TwoRefinement;  ///< the baselines: one level only
  std::vector<RegionSpec> regions;
  int levels = 1;              ///< refinement iterations; each evaluates the regions again
  bool closure = true;         ///< false: refuse a region closure would change
  /// 2-refinement: keep concave prisms (close_region_concave) and refine them with the
  /// two-concave template; false: every component grows to its bounding box.
  bool concave = true;
  bool input_quality = true;   ///< compute iteration 0's quality table (the input's)
  /// How levels nest. Grow (true): each level refines, besides its region, what the later
  /// levels' transitions need, so every later level refines its whole region. Shrink
  /// (false): each level refines its region only, and a later level's box loses the layers
  /// whose transition would leave the previous level's refined cells (closure rule "fine
  /// cells").
  bool nest_by_growing = true;
  PlanOptions plan;
  /// After the last level: smooth the result (core/smooth.hpp; the thesis smooths its
  /// concave and pillowed results), then check it again. `smooth->frozen` is ignored.
  std::optional<SmoothOptions> smooth;
  /// The nodes of the hexes no level touched (level 0) do not move: neither in `smooth`
  /// nor in the concave zones' smoothing of every level.
  bool freeze_unrefined = false;
  /// Threads: 1 runs everything on the calling thread; 2 (or more) runs the quality
  /// passes on a second thread, beside the work that needs no quality (the input's beside
  /// planning, instantiation and the kernel build of level 1; each level's new hexes
  /// beside the topology checks). The result is the same either way.
  int threads = 2;
  /// The result must be valid (every hex's scaled Jacobian > kFlatTolerance, hex_validity)
  /// or refine_grid throws RefineError naming the invalid hexes (after the concave zones'
  /// smoothing and fallback, and after `smooth` when it is asked: the last level is judged
  /// smoothed). true: a result whose only fault is invalid hexes is returned, counted in
  /// the reports (inverted, degenerate); the topology checks still throw.
  bool allow_invalid = false;
  /// Called with a phase name and a fraction in [0, 1] (progress reporting).
  std::function<void(const std::string&, double)> progress;
};

/// A concave zone whose templates were smoothed in the mesh (the file comment): its
/// block hexes had a scaled Jacobian below 0.2 as placed (the three-concave template's
/// forced-flat hexes: always).
struct ZoneSmoothing {
  std::size_t zone = 0;             ///< index in the level's RefinementPlan::zones
  std::size_t block_hexes = 0;      ///< its blocks' hexes
  std::size_t hexes = 0;            ///< hexes whose nodes could move (the blocks and a ring around)
  std::size_t moved = 0;            ///< nodes moved
  double min_before = 0, min_after = 0;  ///< lowest scaled Jacobian of those hexes
  std::size_t invalid = 0;          ///< of those hexes, the ones left invalid (the zone then falls back)
  std::vector<std::uint32_t> first_invalid;  ///< up to 5 of them (hex ids of that attempt's mesh)
};

/// One refinement iteration's record.
struct IterationReport {
  int level = 0;
  QualityTable quality;        ///< of the mesh after this level (iteration 0: the input)
  ClosureReport closure;
  RefinementPlan plan;         ///< masks dropped after instantiation (summary kept)
  ConformityReport check;
  /// The concave zones smoothed in the mesh, in the attempt kept (zones that fell back to
  /// their bounding boxes are named in closure.steps, rule "valid").
  std::vector<ZoneSmoothing> concave_smoothing;
  double seconds_plan = 0, seconds_instantiate = 0, seconds_check = 0;
};

struct RefineResult {
  HexMesh mesh;
  std::vector<IterationReport> iterations;  ///< [0] is the input
  /// With RefineOptions::smooth: the smoothing report (before = the last iteration's
  /// quality) and the dual/ check of the smoothed mesh (its scaled_jacobian attribute is
  /// the smoothed one).
  std::optional<SmoothReport> smoothing;
  ConformityReport smoothed_check;
};

/// Refines `grid` (one structured block; Error naming `what` otherwise) `levels` times.
[[nodiscard]] RefineResult refine_grid(HexMesh grid, const RefineOptions& options, const std::string& what = "the mesh");

/// What a refinement of a grid of `dims` cells will need, per level, estimated from the
/// region specs alone (no mesh is built): level L refines the specs' boxes at its
/// resolution (box: its cells' descendants, 8^(L-1) per input cell; top:N: N layers of the
/// level's finest cells, 4^(L-1) per top cell; a field: every cell, as an upper bound), and
/// adds about 21 hexes per refined cell (7 children more, and the transition: the 4x4x4
/// corner block of Figure 3-10 adds 172 for 8 cells). `bytes` is the most memory any level
/// holds at once: the previous level's mesh and the new one (kernel, points, attributes)
/// and its plan. Over-estimates (a box's transition grows as its surface, not its volume)
/// but never by more than about 3 on the thesis's cases; refine_grid, plan_grid and the
/// CLI (before building its --grid / --dem input) refuse a request whose estimate is past
/// the memory limit (hexdual/core/budget.hpp), naming the level and its size.
struct RefineEstimate {
  std::vector<std::uint64_t> refined;  ///< per level 1..N: cells refined (index 0: level 1)
  std::vector<std::uint64_t> hexes;    ///< per level: hexes after it
  std::uint64_t bytes = 0;
};
[[nodiscard]] RefineEstimate estimate_refinement(const GridDims& dims, std::span<const RegionSpec> regions, int levels);
/// Throws MemoryLimitError ("refine: level L of --levels N would make about H hexes, which
/// need about X; the limit is Y ...") when estimate_refinement is past the limit.
void check_refinement_memory(const GridDims& dims, std::span<const RegionSpec> regions, int levels);

/// Plans the first level only (no mesh is built): closure, plan and its validation; and
/// sizes every level of options.levels (estimate_refinement). MemoryLimitError when the
/// estimate is past the limit. The concave zones' fallback after their smoothing in the
/// mesh (closure step "valid") needs the mesh: a zone kept here may still grow to its
/// bounding box in refine_grid.
struct PlanOnly {
  ClosureReport closure;
  RefinementPlan plan;
  std::vector<PlanProblem> problems;
  RefineEstimate estimate;
};
[[nodiscard]] PlanOnly plan_grid(HexMesh grid, const RefineOptions& options, const std::string& what = "the mesh");

/// refine_grid's 2-refinement up to the last level's plan, for a caller that instantiates
/// that level itself, piece by piece (dist/: each rank its own cells' hexes): levels
/// 1 .. options.levels - 1 run as refine_grid runs them (the same meshes), then the last
/// level is marked, closed and planned as refine_grid plans it (the same zones, orders
/// and masks) but not instantiated. iterations: [0] the input, then each level before the
/// last as refine_grid reports it, then the last level's closure and plan (masks kept).
/// Preconditions as refine_grid, method 2-refinement (Error otherwise); throws as
/// refine_grid for the levels before the last (the memory budget: of those levels only)
/// and for the last's closure and plan (a
/// plan with problems: RefineError). The concave fallback of the last level after its
/// instantiation (closure step "valid", refine_grid's checks) is not run: a caller that
/// cannot take the plan's block templates refuses them.
struct LastLevelPlan {
  LatticeMesh mesh;  ///< after levels - 1 levels (the input grid's lattice view when levels = 1)
  RefinementPlan plan;
  std::vector<IterationReport> iterations;
};
[[nodiscard]] LastLevelPlan plan_last_level(HexMesh grid, const RefineOptions& options, const std::string& what = "the mesh");

/// Whether refine() takes the grid path: the mesh is one structured block (numbered as a
/// grid, or recognised as one: core/grid.hpp recognise_structured; O(n)).
[[nodiscard]] bool is_structured_grid(const HexMesh& mesh);

/// Refines any conforming hex mesh (issue 24). A structured grid goes to refine_grid
/// unchanged (every method, levels, box:/top: specs). Any other mesh (its regions marked
/// by mark_cells: ball, aabb, cells, field):
///  * Method::ThreeRefinement, one level: 3-refinement by node marking. The nodes of the
///    marked hexes are marked; an edge is split in thirds when both its ends are; a hex
///    whose split edges are not none, one edge, the 4 edges of one face or all 12 gets the
///    fewest nodes marked that make them one (a face's 4th corner when 3 of its corners
///    are the hex's only marked ones, else all 8), to a fixpoint (closure rule "nodes", one step per round; with
///    closure false refused instead). Each hex then gets the "3-refinement" template of its
///    mask (full-27, face-13, edge-5), placed by its trilinear map (a new node on a face of
///    the input lies on that face's bilinear patch, so boundary nodes stay on the input's
///    boundary quads; volume is kept exactly where faces are planar), welded by exact keys
///    on the parent entity. Singular edges (valence 3, 5, 6 ...) need nothing special: the
///    templates meet face by face, and a face's pattern depends on its split edges only.
///    Hex attributes as on grids (level, source_cell = the input hex, template, scaled_
///    jacobian, the input's carried); a side-set face of a refined hex becomes its
///    children's faces on it (9 for a face split in full), node sets are kept.
///    The result is checked as on grids (dual/ checks, the input's boundary Euler
///    characteristic, validity: RefineError unless allow_invalid); `smooth` and
///    freeze_unrefined work as on grids. iterations[1].plan: template_uses, refined_hexes,
///    output_hexes (no zones).
///  * Method::TwoRefinement, one level: 2-refinement planned on the mesh's own sheets and
///    closed by dual neighbourhoods (refine/src/unstructured_two.hpp: its contract, the
///    closure's bound; RefineError naming the hex and --method 3-refinement where it cannot
///    close), with `smooth` and freeze_unrefined as on grids (the level judged smoothed).
///  * pillow1, pillow2: Error (they need a grid).
/// Errors: as mark_cells (box: and top: refused on such a mesh), an empty mesh, non-finite
/// points, levels != 1.
[[nodiscard]] RefineResult refine(HexMesh mesh, const RefineOptions& options, const std::string& what = "the mesh");

/// The plan of refine() without building: plan_grid on a grid (Error for another method
/// than 2-refinement: the grid baselines are not planned); on any other mesh the closure
/// and the template counts of 2-refinement (plan.mask too) or of 3-refinement's node
/// marking (plan.template_uses, refined_hexes, output_hexes; no zones, no estimate).
[[nodiscard]] PlanOnly plan_mesh(HexMesh mesh, const RefineOptions& options, const std::string& what = "the mesh");

}  // namespace hexdual::refine
