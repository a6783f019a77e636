// hexdual refine: conforming 2-refinement of a structured grid or of any hex mesh, or 3-refinement by node
// marking of any hex mesh (refine/refine.hpp refine()), the thesis-style quality table per
// iteration, or the plan alone (--plan).
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "side_set_cli.hpp"
#include "mesh_args.hpp"
#include "refine_pvtu_cli.hpp"
#include "reports.hpp"
#include "smooth_cli.hpp"
#include "validity_cli.hpp"
#include "hexdual/core/budget.hpp"
#include "hexdual/core/dem.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/progress.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/refine/refine.hpp"

namespace {

using namespace hexdual;
using namespace hexdual::refine;

constexpr const char* kHelp =
    "usage: hexdual refine (MESH | --grid NXxNYxNZ | --dem FILE.asc --columns CXxCY --layers N [--depth D])\n"
    "                      --region SPEC [--region SPEC ...] [--levels N] [--nesting grow|shrink]\n"
    "                      [--no-closure] [--no-concave] [--order xyz]\n"
    "                      [--method 2-refinement|3-refinement|pillow1|pillow2]\n"
    "                      [--smooth [--iterations N] [--threads N]] [--freeze-unrefined] [--allow-invalid]\n"
    "                      [--plan] -o OUT [--binary] [--format NAME] [--json] [--orient]\n"
    "       mpirun -np N hexdual refine (--grid ... | --dem ...) --region SPEC ... -o OUT.pvtu [--binary] [--json]\n"
    "\n"
    "Conforming 2-refinement (each refined hex split 1 to 8) of a structured grid, with a\n"
    "two-layer transition of the templates a-f (hexdual templates list), planned as sheet\n"
    "insertions and checked (0 dangling chords, every face in at most two hexes, a closed\n"
    "manifold boundary, every hex valid: no inverted and no degenerate hex, flat or with a\n"
    "zero-length edge) before anything is written. A result with invalid hexes is refused\n"
    "(exit 1, nothing written, the first hexes named) unless --allow-invalid is given: then\n"
    "it is written and the exit status is 3.\n"
    "\n"
    "The grid: MESH (a file holding one structured block), or a box grid of unit cells\n"
    "(--grid), or a terrain grid from an ESRI ASCII DEM (--dem, as `hexdual grid --dem`).\n"
    "Any other conforming hex mesh (MESH: unstructured, curved, with singular edges) gets the\n"
    "same 2-refinement planned on its own sheets (pieces, their pairing, U-turn rows, read with\n"
    "no lattice), one level: closure first joins every hex that meets the region in two or more\n"
    "faces (\"box\"), then the hexes each problem names (\"template\", \"pairing\"), to at most\n"
    "4x the marked hexes + 256; past that, or with --no-closure, it is refused naming the hex\n"
    "(and a singular edge's valence there) and --method 3-refinement, which works on any hex\n"
    "mesh by node marking: the nodes of the region's hexes are marked, an\n"
    "edge with both ends marked is split in thirds, a hex whose split edges are not none, one\n"
    "edge, one face's 4 or all 12 gets the fewest nodes marked that make it one (a face's 4th\n"
    "corner when 3 of its corners are its only marked ones, else all 8; closure rule \"nodes\",\n"
    "to a fixpoint), then every hex gets the full-27, face-13 or edge-5 template, placed by\n"
    "its trilinear map (boundary nodes stay on the input's boundary quads); side sets follow\n"
    "the faces.\n"
    "\n"
    "SPEC (several --region are united):\n"
    "  box:I0-I1,J0-J1,K0-K1   input cells I0..I1 x J0..J1 x K0..K1 (inclusive, 0-based)\n"
    "  top:N                   the N cell layers under the +z boundary (on a DEM: the terrain)\n"
    "  field:NAME              cells whose cell data NAME is not 0\n"
    "  ball:X,Y,Z,R            cells whose centroid (mean of the 8 corners) is in the closed ball\n"
    "  aabb:X0,Y0,Z0,X1,Y1,Z1  cells whose centroid is in the closed box\n"
    "  cells:ID,ID,...         input hexes by 0-based id; cells:@FILE one id per line (as --cells)\n"
    "box: and top: need a grid; on a grid ball/aabb use the finest cells' centroids, cells: their\n"
    "input cell.\n"
    "With --levels N the region is evaluated again on the finest cells of the latest level and\n"
    "refined again (top:N counts layers of the finest cells; a box is the region its input\n"
    "cells cover).\n"
    "\n"
    "Closure grows the marked cells until they can be refined, and reports what it added:\n"
    "each connected part to its bounding box (except a concave part, below), parts whose\n"
    "transitions would overlap merged,\n"
    "an odd number of layers along an axis grown by one unless it ends on the domain\n"
    "boundary; at later levels a box shrinks where its transition would leave the finest\n"
    "cells. --no-closure refuses such a region instead, naming the rule and the cells.\n"
    "A concave part (a union of boxes that runs through the whole grid along one axis, such\n"
    "as an L, a T or a cross in cross-section, e.g. top:2 with a column through the grid)\n"
    "is refined as it is: the thesis's two-concave template fills each concave edge's 2x2\n"
    "cells per layer. It needs 2x2 cells outside the region at each concave edge and its\n"
    "ends along each axis at planes of one parity. A box with a notch at a corner (a\n"
    "three-concave corner, as the thesis's Table E-1) gets the three-concave template in the\n"
    "notch, its legs repeated along concave edges of any even length (2, 4, 6, ...); a\n"
    "concave edge that ends inside the grid (an L, T or cross stopping short of the domain\n"
    "boundary) gets the template's arm. The three-concave template has hexes its own planes\n"
    "force flat; they are smoothed in the mesh at once (the template's nodes and one ring of\n"
    "hexes around move; \"concave zone ... smoothed\" in the report), and a zone the\n"
    "smoother cannot make valid grows to its bounding box (closure step \"valid\"); a\n"
    "placement that would leave such hexes on the domain boundary, or two templates face to\n"
    "face with the same flat corners, is refused before it is built. Otherwise a concave\n"
    "part grows to its bounding box and the report says why. --no-concave grows every part.\n"
    "--nesting grow|shrink  how --levels nest: grow (default) makes each level also refine what\n"
    "             the later levels' transitions need; shrink refines each level's region only\n"
    "             and lets a later box lose the layers whose transition would leave the\n"
    "             previous level's refined cells\n"
    "--method     2-refinement (default: the thesis's, templates a-f, two transition layers), or\n"
    "             a baseline it compares with, one level: 3-refinement (1 to 27, one layer of\n"
    "             the 13-hex face and 5-hex edge transitions, no pairing rule), pillow1 or\n"
    "             pillow2 (2-refinement by pillowing alone, the sheets turning in one or two\n"
    "             transition layers)\n"
    "--order xyz  the family order f1 f2 f3 (default: per zone, fewest hexes, then the best\n"
    "             template quality)\n"
    "--smooth     after the last level, smooth the result as hexdual smooth does (N rounds,\n"
    "             default 10; the minimum scaled Jacobian never goes down, boundary nodes stay\n"
    "             on the box's planes or the terrain) and check it again; prints the table before\n"
    "             and after; the last level's validity is judged after it. --threads N: the\n"
    "             smoother's threads (hexdual smooth --threads)\n"
    "--freeze-unrefined  the nodes of cells no level touched stay put (in --smooth and in the\n"
    "             concave zones' smoothing)\n"
    HEXDUAL_ALLOW_INVALID_HELP
    "--plan       print the plan (sheets per family: pieces, rows, U-turns, slabs; template\n"
    "             counts; on a mesh that is not a grid: the marked hexes, closure steps and\n"
    "             template counts) and build nothing; no -o needed\n"
    "--binary     binary payload where the format has one; --format NAME: vtk, vtu, mesh,\n"
    "             msh2, msh4, ovm (default from OUT's extension)\n"
    "Progress goes to stderr on a terminal for runs over half a second (hexdual --quiet: none).\n"
    "\n"
    "Prints the thesis's table per iteration (Iteration, # Elements, Ave, Std Dev, Min, Max of\n"
    "the scaled Jacobian; iteration 0 is the input), the closure report and the family orders.\n"
    "--json: {\"iterations\":[{\"elements\",\"ave\",\"std\",\"min\",\"max\",\"inverted\",\"degenerate\"}],\n"
    "\"closure_added\",\"levels\":[{\"level\",\"closure\":{...},\"zones\":[...],\"concave_smoothing\":[...],\n"
    "\"template_counts\":{...},\"check\":{...,\"inverted\",\"degenerate\"},\"seconds\"}],\"output\"};\n"
    "with --smooth also \"smooth\":{\"before\",\"after\",\"iterations\",\"moved\",...} and \"smoothed_check\".\n"
    "Cell data of OUT: level, source_cell, template (1-6 = a-f, 0 = unchanged), scaled_jacobian,\n"
    "and the input's cell data carried to the children (ijk as source_ijk).\n"
    "OUT.pvtu (a build with MPI and p4est): distributed over the ranks of mpirun (--levels > 1:\n"
    "every rank runs the levels before the last on the whole grid, the last in its cells); p4est\n"
    "shares the input cells out by the hexes each makes, every rank writes its piece OUT_RANK.vtu\n"
    "(cell data level, template, source_cell, rank, scaled_jacobian; point data global_node_id,\n"
    "the node's exact key, by which `hexdual convert OUT.pvtu ONE.vtu`, info and check glue the\n"
    "pieces) and rank 0 the index. Refused there: --method other than 2-refinement, --smooth,\n"
    "--freeze-unrefined, a region some level keeps concave (--no-concave), node keys past 2^53.\n"
    "Exit 1 with a one-line reason and no OUT for: a region outside the grid, an empty region,\n"
    "a malformed SPEC (or cells file: FILE:LINE), box:/top: on a mesh that is not a grid, a\n"
    "region 2-refinement cannot close on such a mesh, a region --no-closure refuses, a\n"
    "result with invalid hexes (without --allow-invalid). Exit 3: written with invalid hexes\n"
    "because --allow-invalid asked for it.\n"
    HEXDUAL_ORIENT_HELP;

constexpr const char* kAxis[3] = {"x", "y", "z"};

std::string with_commas(std::size_t v) {
  const std::string d = std::to_string(v);
  std::string n;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (i > 0 && (d.size() - i) % 3 == 0) n.push_back(',');
    n.push_back(d[i]);
  }
  return n;
}

std::string table_row(int iteration, const QualityTable& t) {
  char line[200];
  std::snprintf(line, sizeof line, "%-11d%-12s%-10.4f%-11.2E%-10.4f%.4f", iteration, with_commas(t.elements).c_str(),
                t.ave, t.std, t.min, t.max);
  return line;
}

std::string closure_text(const ClosureReport& c) {
  std::string s = "closure: " + with_commas(c.marked) + " cells marked, " + with_commas(c.refined) + " refined (" +
                  (c.added >= 0 ? "+" : "") + std::to_string(c.added) + ")";
  if (c.steps.empty()) s += ": the region was already refinable";
  s += "\n";
  for (const ClosureStep& st : c.steps)
    s += "  " + std::string(rule_name(st.rule)) + ": " + (st.added >= 0 ? "+" : "") + std::to_string(st.added) + " cells, " + st.detail + "\n";
  return s;
}

std::string plan_text(const RefinementPlan& p, Method method = Method::TwoRefinement) {
  std::string s;
  for (const Zone& z : p.zones) {
    if (method == Method::ThreeRefinement) {
      s += "zone " + z.urz.str() + ": 3-refinement (1 to 27; 13-hex face and 5-hex edge transitions, one layer)\n";
      continue;
    }
    if (method == Method::Pillow1 || method == Method::Pillow2) {
      s += "zone " + z.urz.str() + ": refined by pillowing, " + (method == Method::Pillow1 ? "one transition layer" : "two transition layers") + "\n";
      continue;
    }
    char q[32];
    std::snprintf(q, sizeof q, "%.4f", z.min_template_quality);
    if (!z.parts.empty()) {
      s += "zone " + z.urz.str() + " (concave: the union of";
      for (const CellBox& b : z.parts) s.append(" ").append(b.str());
      if (z.concave_axis >= 0) {
        s.append(", ").append(std::to_string(z.concave_edges)).append(" concave edges along ");
        s.append(kAxis[z.concave_axis]).append(", two-concave templates along them)\n");
      } else {
        const std::size_t arms = z.concave_edges - 3 * z.three_concave_corners;
        if (z.three_concave_corners > 0)
          s.append(", ").append(std::to_string(z.three_concave_corners)).append(" three-concave corners, a three-concave template at each");
        if (arms > 0)
          s.append(", ").append(std::to_string(arms)).append(" concave edges without a three-concave corner, a three-concave template's arm along each");
        s.append(")\n");
      }
    }
    s += "zone " + z.urz.str() + ": family order " + order_name(z.order) + " (its templates make " +
         with_commas(z.output_hexes) + " hexes; the lowest scaled Jacobian of the transition templates as placed: " + q + ")\n";
    for (const SheetFamily& f : z.families) {
      s += std::string("  family ") + kAxis[f.axis] + " (priority " + std::to_string(f.rank) + "): " +
           std::to_string(f.pieces.size()) + " pieces, region " + f.region.str();
      if (f.slab_cells) s += " (" + with_commas(f.slab_cells) + " slab cells)";
      s += ", rows at";
      for (const Row& r : f.rows) {
        s.append(" ").append(std::to_string(r.plane));
        if (r.on_domain_boundary) s.append("(boundary)");
        if (r.closed) s.append("(closed)");
      }
      if (f.rows.empty()) s += " none";
      s += ", " + with_commas(f.uturn_hexes) + " U-turn hexes\n";
    }
  }
  const auto lib = templates::default_library();
  if (method == Method::Pillow1 || method == Method::Pillow2) return s + std::to_string(p.refined_hexes) + " pillows\n";
  s += "templates:";
  for (std::size_t i = 0; i < p.template_uses.size(); ++i)
    if (p.template_uses[i])
      s += " " + lib[i].name + (lib[i].label.empty() ? std::string() : " (" + lib[i].label + ")") + " x" +
           with_commas(p.template_uses[i]);
  const auto blocks = templates::block_library();
  for (std::size_t i = 0; i < p.block_uses.size(); ++i)
    if (p.block_uses[i])
      s += " " + blocks[i].name + (blocks[i].label.empty() ? std::string() : " (" + blocks[i].label + ")") + " x" +
           with_commas(p.block_uses[i]);
  s += "\n";
  return s;
}

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"no-closure", "no-concave", "plan", "binary", "smooth", "freeze-unrefined", "allow-invalid", "orient"});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({"grid", "dem", "columns", "layers", "depth", "region", "levels", "no-closure", "no-concave", "order", "plan", "o", "binary",
              "format", "nesting", "method", "smooth", "iterations", "freeze-unrefined", "threads", "allow-invalid", "orient"});
  const bool plan_mode = args.has("plan");
  const int sources = int(!args.positional().empty()) + int(args.has("grid")) + int(args.has("dem"));
  if (sources != 1 || args.positional().size() > 1) throw cli::UsageError("give exactly one of MESH, --grid and --dem");
  if (args.has("orient") && args.positional().empty())
    throw cli::UsageError("--orient is about a MESH file (--grid and --dem build their grids oriented)");
  RefineOptions o;
  for (const std::string& s : args.all("region")) o.regions.push_back(parse_region(s));
  if (o.regions.empty()) throw cli::UsageError("give at least one --region SPEC");
  if (auto l = args.get("levels")) {
    const auto v = cli::parse_dims(*l, 1, "--levels");
    if (v[0] > 12) throw cli::UsageError("--levels: at most 12");
    o.levels = static_cast<int>(v[0]);
  }
  o.closure = !args.has("no-closure");
  o.concave = !args.has("no-concave");
  if (auto m = args.get("method")) {
    try {
      o.method = parse_method(*m);
    } catch (const Error& e) {
      throw cli::UsageError(std::string("--method: ") + e.what());
    }
    if (o.method != Method::TwoRefinement && o.method != Method::ThreeRefinement && plan_mode)
      throw cli::UsageError("--plan plans 2-refinement, or 3-refinement of a mesh that is not a grid (the other baselines are not planned)");
    if (o.method == Method::ThreeRefinement && plan_mode && args.positional().empty())
      throw cli::UsageError("--plan plans 2-refinement on a grid (the 3-refinement baseline of a grid is not planned)");
  }
  if (auto n = args.get("nesting")) {
    if (*n != "grow" && *n != "shrink") throw cli::UsageError("--nesting: expected grow or shrink, got '" + *n + "'");
    o.nest_by_growing = *n == "grow";
  }
  if (auto ord = args.get("order")) o.plan.order = parse_order(*ord);
  if (plan_mode)
    for (const char* k : {"smooth", "freeze-unrefined", "allow-invalid"})
      if (args.has(k)) throw cli::UsageError(std::string("--") + k + " is about a built mesh; --plan builds none");
  if (args.has("smooth")) {
    SmoothOptions so;
    if (auto n = args.get("iterations")) so.iterations = cli::parse_iterations(*n);
    if (auto t = args.get("threads")) so.threads = cli::parse_threads(*t);
    o.smooth = so;
  } else {
    for (const char* k : {"iterations", "threads"})
      if (args.has(k)) throw cli::UsageError(std::string("--") + k + " needs --smooth");
  }
  o.freeze_unrefined = args.has("freeze-unrefined");
  // The library returns invalid results (allow_invalid), so that the decision and its
  // message are the one rule of the commands that write meshes (validity_cli.hpp).
  o.allow_invalid = true;
  std::string out;
  WriteOptions wo;
  if (!plan_mode) {
    out = args.require("o");
    if (cli::is_pvtu_path(out)) cli::require_pvtu_support(args);  // (before the grid is built)
    else wo = cli::output_options(args, out);
  }

  HexMesh grid;
  std::string what;
  std::size_t input_side_set_faces = 0;  // what the read mesh had (a generated grid has none)
  // -o .pvtu of a --grid or --dem grid: no rank builds the grid's HexMesh; each generates
  // the points it needs by their indices (dist/refine_dist.hpp). field: reads the grid's
  // attributes, so it builds the grid.
  const bool by_points = !plan_mode && cli::is_pvtu_path(out) &&
                         std::ranges::none_of(o.regions, [](const RegionSpec& r) { return r.kind == RegionSpec::Kind::Field; });
  // The levels the memory budget counts before the grid is built: -o .pvtu by points
  // builds the levels before the last whole on every rank, the last in pieces.
  const int budget_levels = by_points ? std::max(1, o.levels - 1) : o.levels;
  if (args.has("grid")) {
    for (const char* k : {"columns", "layers", "depth"})
      if (args.has(k)) throw cli::UsageError(std::string("--") + k + " belongs to --dem");
    const auto d = cli::parse_dims(*args.get("grid"), 3, "--grid");
    for (long v : d)
      if (v > 4096) throw cli::UsageError("--grid: cell counts must be at most 4096");
    // The memory budget before the grid is built (a 216^3 grid is 3 GB by itself).
    check_refinement_memory({int(d[0]), int(d[1]), int(d[2])}, o.regions, budget_levels);
    const GridDims dims{int(d[0]), int(d[1]), int(d[2])};
    const Vec3 extent{double(d[0]), double(d[1]), double(d[2])};
    if (by_points) {
      const Vec3 spacing = box_grid_cell_size(dims, extent);
      return cli::refine_pvtu(args, dims, [spacing](const Cell& c) {
        return cell_corners(c, [&](std::int64_t i, std::int64_t j, std::int64_t k) { return box_grid_point(spacing, {0, 0, 0}, i, j, k); });
      }, o, out);
    }
    grid = box_grid(dims, extent);
    what = "--grid " + *args.get("grid");
  } else if (args.has("dem")) {
    const auto c = cli::parse_dims(args.require("columns"), 2, "--columns");
    const auto l = cli::parse_dims(args.require("layers"), 1, "--layers");
    if (c[0] > 20000 || c[1] > 20000 || l[0] > 20000) throw cli::UsageError("--columns/--layers: at most 20000");
    TerrainOptions t;
    t.columns_x = int(c[0]);
    t.columns_y = int(c[1]);
    t.layers = int(l[0]);
    if (args.has("depth")) {
      const auto dv = cli::parse_numbers(*args.get("depth"), "--depth");
      if (dv.size() != 1 || !(dv[0] > 0)) throw cli::UsageError("--depth: expected one positive number");
      t.depth = dv[0];
    }
    check_refinement_memory({t.columns_x, t.columns_y, t.layers}, o.regions, budget_levels);
    if (by_points) {
      TerrainGrid record;
      const TerrainColumns cols = terrain_columns(read_esri_ascii(*args.get("dem")), t, record);
      return cli::refine_pvtu(args, cols.dims, [&cols](const Cell& cell) {
        return cell_corners(cell, [&](std::int64_t i, std::int64_t j, std::int64_t k) { return cols.point(i, j, k); });
      }, o, out);
    }
    grid = terrain_grid(read_esri_ascii(*args.get("dem")), t).mesh;
    what = *args.get("dem");
  } else {
    for (const char* k : {"columns", "layers", "depth"})
      if (args.has(k)) throw cli::UsageError(std::string("--") + k + " belongs to --dem");
    what = args.positional()[0];
    grid = cli::read_mesh_arg(args, what, MeshFormat::Auto, "refine");
    input_side_set_faces = cli::side_set_faces(grid);
  }

  if (!plan_mode && cli::is_pvtu_path(out)) return cli::refine_pvtu(args, std::move(grid), o, out, what);

  if (plan_mode) {
    if (o.method == Method::ThreeRefinement && is_structured_grid(grid))
      throw cli::UsageError("--plan plans 2-refinement on a grid (the 3-refinement baseline of a grid is not planned)");
    // Every level sized (estimate_refinement), level 1 planned exactly.
    const PlanOnly p = plan_mesh(std::move(grid), o, what);
    const RefineEstimate* est = &p.estimate;
    if (!args.has("json") && o.levels > 1) {
      for (int L = 1; L <= o.levels; ++L)
        std::cout << "level " << L << " of " << o.levels << " (estimated from the region specs): about "
                  << with_commas(est->refined[static_cast<std::size_t>(L - 1)]) << " cells refined, "
                  << with_commas(est->hexes[static_cast<std::size_t>(L - 1)]) << " hexes after it\n";
      std::cout << "peak memory estimated: " << format_bytes(est->bytes) << " (limit " << format_bytes(memory_limit())
                << ")\n";
    }
    if (args.has("json")) {
      std::cout << cli::refine_plan_json(p) << '\n';
    } else {
      std::cout << closure_text(p.closure) << plan_text(p.plan) << "refined hexes " << with_commas(p.plan.refined_hexes)
                << ", output hexes " << with_commas(p.plan.output_hexes) << "\n";
      if (p.problems.empty()) std::cout << "plan: sound (every mask has a template, every piece is paired)\n";
      for (const PlanProblem& q : p.problems) std::cout << "problem: " << rule_name(q.rule) << ": " << q.where << ": " << q.detail << '\n';
    }
    return p.problems.empty() ? 0 : 1;
  }

  // Progress on stderr (a terminal only, after half a second, not with --quiet): the
  // levels' phases as thousandths of the whole run.
  RefineResult r;
  {
    Progress progress("refining " + what, 1000);
    std::uint64_t shown = 0;
    o.progress = [&](const std::string&, double f) {
      const auto at = static_cast<std::uint64_t>(f * 1000);
      if (at > shown) progress.advance(at - shown), shown = at;
    };
    r = hexdual::refine::refine(std::move(grid), o, what);
  }
  const int status = cli::check_before_write(r.mesh.hex_attributes().get(keys::scaled_jacobian), args.has("allow-invalid"),
                                             "refine", o.smooth ? "" : "--smooth may repair it");
  cli::warn_side_set_losses(input_side_set_faces, r.mesh, "refine");
  write_mesh(r.mesh, out, wo);

  if (args.has("json")) {
    std::cout << cli::refine_json(r, out, o.method) << '\n';
  } else {
    for (std::size_t i = 1; i < r.iterations.size(); ++i) {
      const IterationReport& it = r.iterations[i];
      std::cout << "level " << it.level << ": " << closure_text(it.closure) << plan_text(it.plan, o.method);
      for (const ZoneSmoothing& zs : it.concave_smoothing) {
        char q[96];
        std::snprintf(q, sizeof q, "min %.4f -> %.4f", zs.min_before, zs.min_after);
        std::cout << "concave zone " << it.plan.zones[zs.zone].urz.str() << " smoothed in the mesh: " << with_commas(zs.hexes)
                  << " hexes (" << with_commas(zs.block_hexes) << " of its templates), " << with_commas(zs.moved) << " nodes moved, "
                  << q << (zs.invalid ? ", " + with_commas(zs.invalid) + " left invalid" : std::string()) << "\n";
      }
      std::cout << "check: conforming, 0 dangling chords, boundary Euler characteristic " << it.check.boundary_euler
                << ", " << it.quality.inverted << " inverted, " << it.quality.degenerate << " degenerate\n";
    }
    std::cout << "Iteration  # Elements  Ave       Std Dev    Min       Max\n";
    for (std::size_t i = 0; i < r.iterations.size(); ++i) std::cout << table_row(int(i), r.iterations[i].quality) << '\n';
    if (r.smoothing) {
      std::cout << "smoothed: " << r.smoothing->iterations << " iterations, " << with_commas(r.smoothing->moved) << " nodes moved"
                << (o.freeze_unrefined ? " (" + with_commas(r.smoothing->frozen) + " nodes of unrefined cells frozen)" : "")
                << "; scaled Jacobian\n"
                << cli::format_before_after(*r.smoothing) << "check after smoothing: conforming, 0 dangling chords, "
                << r.smoothing->after.inverted << " inverted, " << r.smoothing->after.degenerate << " degenerate\n";
    }
    std::cout << "wrote " << out << ": " << with_commas(r.mesh.n_hexes()) << " hexes, " << with_commas(r.mesh.n_vertices())
              << " vertices\n";
  }
  return status;
}

}  // namespace

HEXDUAL_COMMAND("refine", "conforming 2-refinement of a structured grid (one-, two-, three-directional, levels) or of any hex mesh; 3-refinement of any hex mesh", run);
