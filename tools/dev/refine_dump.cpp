// refine_dump: refine_grid's (and plan_grid's) results on the refine/ property tests'
// random cases, as text: per case its input, then either the refusal's message or the
// result's digest (FNV-1a hashes of the points, the cells and every attribute, bit for
// bit) and every field of its reports but the timings (closure steps, the plan's zones,
// families, rows and blocks, the quality tables, the checks, the concave zones'
// smoothing). Two builds refine the same cases to the same bytes exactly when their dumps
// are equal (diff them). The cases are those of tests/refine (random_cases.hpp, the tests'
// seeds); this is no test: it checks nothing, it records.
//
//   refine_dump [--cases N] [--family NAME] > dump.txt
//
// --cases N: the first N cases of each family (default 200; the tests run up to 2,000);
// --family: only that one (region, dem, prism, notch, arm, union, pillow, three).
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "hexdual/core/dem.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/refine/refine.hpp"
#include "random_cases.hpp"

using namespace hexdual;
using namespace hexdual::refine;

namespace {

std::uint64_t fnv(const void* data, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}
template <class Range>
std::uint64_t hash_of(const Range& r) {
  return fnv(r.data(), r.size() * sizeof(*r.data()));
}

std::string num(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}
std::string cell(const Cell& c) { return std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]); }
template <class T>
std::string list(const T& v) {
  std::string s;
  for (const auto& x : v) {
    if (!s.empty()) s += ' ';
    s += std::to_string(x);
  }
  return s;
}
/// A closure or plan rule as its text: a string, or (an enum) its name (ADL: rule_name).
template <class R>
std::string rule_text(const R& r) {
  if constexpr (std::is_convertible_v<R, std::string>) return r;
  else return std::string(rule_name(r));
}

void put(const std::string& s) { std::fwrite(s.data(), 1, s.size(), stdout), std::fputc('\n', stdout); }

void dump_attributes(const char* what, const AttributeSet& as) {
  for (const Attribute& a : as.all()) {
    const std::uint64_t h = std::visit([](const auto& v) { return hash_of(v); }, a.values);
    char b[64];
    std::snprintf(b, sizeof b, "%016" PRIx64, h);
    put(std::string("  ") + what + " " + a.name + " " + (a.is_int() ? "int" : "float") + " x" + std::to_string(a.components) +
        " " + b);
  }
}

void dump_mesh(const HexMesh& m) {
  char b[96];
  std::snprintf(b, sizeof b, "  mesh %zu vertices %zu hexes points %016" PRIx64 " cells %016" PRIx64, m.n_vertices(), m.n_hexes(),
                hash_of(m.points()), hash_of(m.cells()));
  put(b);
  dump_attributes("hex", m.hex_attributes());
  dump_attributes("vertex", m.vertex_attributes());
}

void dump_quality(const std::string& what, const QualityTable& q) {
  put("  " + what + " elements " + std::to_string(q.elements) + " scored " + std::to_string(q.scored) + " ave " + num(q.ave) +
      " std " + num(q.std) + " min " + num(q.min) + " max " + num(q.max) + " inverted " + std::to_string(q.inverted) +
      " degenerate " + std::to_string(q.degenerate) + " zero_length " + std::to_string(q.zero_length) + " undefined " +
      std::to_string(q.undefined));
}

void dump_check(const std::string& what, const ConformityReport& r) {
  std::vector<std::uint32_t> inv, deg, und;
  for (HexId h : r.inverted_list) inv.push_back(h.idx());
  for (HexId h : r.degenerate_list) deg.push_back(h.idx());
  for (HexId h : r.undefined_list) und.push_back(h.idx());
  put("  " + what + " conforming " + std::to_string(r.conforming) + " hexes " + std::to_string(r.hexes) + " vertices " +
      std::to_string(r.vertices) + " boundary_faces " + std::to_string(r.boundary_faces) + " over_shared " +
      std::to_string(r.faces_over_shared) + " nonmanifold " + std::to_string(r.nonmanifold_edges) + "/" +
      std::to_string(r.nonmanifold_vertices) + " euler " + std::to_string(r.boundary_euler) + " components " +
      std::to_string(r.boundary_components) + " domain " + std::to_string(r.domain_boundary_euler) + "/" +
      std::to_string(r.domain_boundary_components) + " inverted " + std::to_string(r.inverted) + " degenerate " +
      std::to_string(r.degenerate) + " undefined " + std::to_string(r.undefined) + " collapsed " +
      std::to_string(r.collapsed_edges) + " interface " + std::to_string(r.interface_faces) + " hanging " +
      std::to_string(r.hanging_nodes) + " contacts " + std::to_string(r.boundary_contacts) + " chords " +
      std::to_string(r.chords) + " dangling " + std::to_string(r.dangling_chords) + " lists [" + list(inv) + "] [" +
      list(deg) + "] [" + list(und) + "]");
}

void dump_closure(const ClosureReport& c) {
  put("  closure marked " + std::to_string(c.marked) + " refined " + std::to_string(c.refined) + " added " +
      std::to_string(c.added));
  for (const ClosureStep& s : c.steps) put("  step " + rule_text(s.rule) + " " + std::to_string(s.added) + " " + s.detail);
}

void dump_plan(const RefinementPlan& p, bool with_mask) {
  put("  plan resolution " + std::to_string(p.resolution) + " dims " + list(p.dims) + " refined " +
      std::to_string(p.refined_hexes) + " output " + std::to_string(p.output_hexes) + " uses " + list(p.template_uses) +
      " block_uses " + list(p.block_uses));
  if (with_mask) {
    char b[64];
    std::snprintf(b, sizeof b, "  mask %zu %016" PRIx64 " block_of %016" PRIx64, p.mask.size(), hash_of(p.mask), hash_of(p.block_of));
    put(b);
  }
  for (const Zone& z : p.zones) {
    std::string parts;
    for (const CellBox& b : z.parts) parts += " " + b.str();
    put("  zone " + z.urz.str() + " parts" + parts + " axis " + std::to_string(z.concave_axis) + " edges " +
        std::to_string(z.concave_edges) + " corners " + std::to_string(z.three_concave_corners) + " order " +
        order_name(z.order) + " output " + std::to_string(z.output_hexes) + " min " + num(z.min_template_quality));
    for (const Zone::Tried& t : z.tried)
      put("   tried " + order_name(t.order) + " " + std::to_string(t.hexes) + " " + num(t.min_quality));
    for (const SheetFamily& f : z.families) {
      put("   family " + std::to_string(f.axis) + " rank " + std::to_string(f.rank) + " region " + f.region.str() + " grown " +
          list(f.grown) + " pieces " + list(f.pieces) + " slab " + std::to_string(f.slab_cells) + " uturn " +
          std::to_string(f.uturn_hexes) + " on " + list(f.on));
      for (const Row& r : f.rows)
        put("    row " + std::to_string(r.plane) + " " + std::to_string(r.on_domain_boundary) + " " + std::to_string(r.faces) +
            " " + std::to_string(r.closed) + " " + std::to_string(r.nodes));
    }
  }
  for (const PlanProblem& q : p.conflicts) put("  conflict " + rule_text(q.rule) + " | " + q.where + " | " + q.detail);
  for (const BlockPlacement& b : p.blocks)
    put("  block " + std::to_string(b.library_index) + " " + std::to_string(b.tmpl->hexes.size()) + " axis " + list(b.axis) +
        " sign " + list(b.sign) + " origin " + cell(b.origin) + " zone " + std::to_string(b.zone) + " edge " +
        std::to_string(b.edge) + " hexes " + list(b.hexes));
}

void dump_result(const RefineResult& r) {
  dump_mesh(r.mesh);
  for (const IterationReport& it : r.iterations) {
    put(" level " + std::to_string(it.level));
    dump_quality("quality", it.quality);
    dump_closure(it.closure);
    dump_plan(it.plan, false);
    dump_check("check", it.check);
    for (const ZoneSmoothing& z : it.concave_smoothing)
      put("  smoothed zone " + std::to_string(z.zone) + " blocks " + std::to_string(z.block_hexes) + " hexes " +
          std::to_string(z.hexes) + " moved " + std::to_string(z.moved) + " " + num(z.min_before) + " " + num(z.min_after) +
          " invalid " + std::to_string(z.invalid) + " [" + list(z.first_invalid) + "]");
  }
  if (r.smoothing) {
    dump_quality("smoothed before", r.smoothing->before);
    dump_quality("smoothed after", r.smoothing->after);
    put("  smoothing iterations " + std::to_string(r.smoothing->iterations) + " moved " + std::to_string(r.smoothing->moved) +
        " frozen " + std::to_string(r.smoothing->frozen) + " score " + num(r.smoothing->min_score_before) + " " +
        num(r.smoothing->min_score_after));
    dump_check("smoothed check", r.smoothed_check);
  }
}

/// One case: refine_grid (and, with `plan`, plan_grid) on `grid`, its refusal or digest.
void run(const std::string& name, const HexMesh& grid, const std::vector<std::string>& texts, RefineOptions o, bool plan = false) {
  std::string head = "case " + name + " grid " + std::to_string(grid.n_hexes()) + " hexes, method " + method_name(o.method) +
                     ", levels " + std::to_string(o.levels) + (o.closure ? "" : ", no closure") +
                     (o.nest_by_growing ? "" : ", nesting shrink") + (o.concave ? "" : ", no concave") +
                     (o.smooth ? ", smooth" : "") + (o.freeze_unrefined ? ", frozen" : "") + ":";
  for (const std::string& t : texts) {
    head += " " + t;
    o.regions.push_back(parse_region(t));
  }
  put(head);
  try {
    dump_result(refine_grid(grid, o));
  } catch (const RefineError& e) {
    put(std::string(" refused: ") + e.what());
  } catch (const Error& e) {
    put(std::string(" error: ") + e.what());
  }
  if (!plan) return;
  try {
    const PlanOnly p = plan_grid(grid, o);
    put(" plan_grid");
    dump_closure(p.closure);
    dump_plan(p.plan, true);
    for (const PlanProblem& q : p.problems) put("  problem " + rule_text(q.rule) + " | " + q.where + " | " + q.detail);
    put("  estimate " + list(p.estimate.refined) + " / " + list(p.estimate.hexes) + " / " + std::to_string(p.estimate.bytes));
  } catch (const RefineError& e) {
    put(std::string(" plan refused: ") + e.what());
  }
}

HexMesh unit_grid(const GridDims& d) { return box_grid(d, {double(d[0]), double(d[1]), double(d[2])}); }

}  // namespace

int main(int argc, char** argv) {
  int cases = 200;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--cases") == 0 && i + 1 < argc) cases = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--family") == 0 && i + 1 < argc) only = argv[++i];
    else {
      std::fprintf(stderr, "usage: refine_dump [--cases N] [--family region|dem|prism|notch|arm|union|pillow|three]\n");
      return 2;
    }
  }
  auto wanted = [&](const char* f) { return only.empty() || only == f; };
  using rfx::random_region_case;
  if (wanted("region")) {  // test_refine_property.cpp: random regions, closure off 1 in 5, 2-3 levels 1 in 10
    std::mt19937 rng(20261214);
    for (int t = 0; t < cases; ++t) {
      const rfx::RegionCase c = random_region_case(rng);
      RefineOptions o;
      o.levels = c.levels;
      o.closure = c.closure;
      run("region " + std::to_string(t), unit_grid(c.d), c.texts, o, true);
      if (c.levels > 1) {  // the other nesting, and the result smoothed
        o.nest_by_growing = false;
        run("region " + std::to_string(t), unit_grid(c.d), c.texts, o);
        o.nest_by_growing = true;
        o.smooth = SmoothOptions{};
        o.smooth->iterations = 2;
        o.freeze_unrefined = t % 2 == 0;
        run("region " + std::to_string(t), unit_grid(c.d), c.texts, o);
      }
    }
  }
  if (wanted("dem")) {  // test_refine_property.cpp: random regions under the Jacksboro DEM's terrain
    TerrainOptions to;
    to.columns_x = 12;
    to.columns_y = 10;
    to.layers = 5;
    to.depth = 3000;
    const TerrainGrid tg = terrain_grid(read_esri_ascii(std::string(HEXDUAL_EXAMPLES) + "/jacksboro_fault_dem.asc"), to);
    std::mt19937 rng(11);
    for (int t = 0; t < std::min(cases, 20); ++t) {
      const std::vector<std::string> texts = rfx::random_region(rng, {to.columns_x, to.columns_y, to.layers});
      RefineOptions o;
      o.levels = t % 5 == 0 ? 2 : 1;
      run("dem " + std::to_string(t), tg.mesh, texts, o, true);
    }
  }
  if (wanted("prism")) {  // test_concave_refine.cpp: concave prisms through the grid
    std::mt19937 rng(20261215);
    for (int t = 0; t < cases; ++t) {
      const rfx::PrismCase c = rfx::random_concave_prism(rng);
      RefineOptions o;
      o.input_quality = false;
      run("prism " + std::to_string(t), unit_grid(c.d), c.texts, o, true);
      if (t % 4 == 0) {
        o.closure = false;
        run("prism " + std::to_string(t), unit_grid(c.d), c.texts, o, true);
      }
    }
  }
  if (wanted("notch")) {  // test_concave_refine.cpp: unions with three-concave corners
    std::mt19937 rng(20261221);
    for (int t = 0; t < std::min(cases, 400); ++t) {
      const rfx::NotchCase c = rfx::random_notch_case(rng);
      RefineOptions o;
      o.input_quality = false;
      run("notch " + std::to_string(t), unit_grid(c.d), c.boxes(), o, true);
      if (t % 8 == 0) {
        o.closure = false;
        run("notch " + std::to_string(t), unit_grid(c.d), c.boxes(), o);
      }
    }
  }
  if (wanted("arm")) {  // test_concave_refine.cpp: concave prisms ending inside the grid
    std::mt19937 rng(20261222);
    for (int t = 0; t < cases; ++t) {
      const rfx::ArmPrismCase c = rfx::random_arm_prism(rng);
      RefineOptions o;
      o.input_quality = false;
      run("arm " + std::to_string(t), unit_grid(c.d), c.texts, o, true);
    }
  }
  if (wanted("union")) {  // test_pillow_refinement.cpp: pillowed unions of boxes
    std::mt19937 rng(11);
    for (int t = 0; t < std::min(cases, 120); ++t) {
      const rfx::UnionCase c = rfx::random_union_case(rng, t);
      RefineOptions o;
      o.method = c.method;
      run("union " + std::to_string(t), unit_grid(c.d), c.boxes, o);
      if (t % 4 == 1) {  // the same union by 2-refinement
        o.method = Method::TwoRefinement;
        run("union " + std::to_string(t), unit_grid(c.d), c.boxes, o);
      }
    }
  }
  if (wanted("pillow")) {  // test_pillow_refinement.cpp: pillowed random boxes
    std::mt19937 rng(5);
    for (int t = 0; t < std::min(cases, 40); ++t) {
      const rfx::RandomBox b = rfx::random_box(rng, 8);
      RefineOptions o;
      o.method = t % 2 ? Method::Pillow2 : Method::Pillow1;
      run("pillow " + std::to_string(t), unit_grid(b.dims), {b.spec}, o);
    }
  }
  if (wanted("three")) {  // test_three_refinement.cpp: 3-refinement of random boxes
    std::mt19937 rng(3);
    for (int t = 0; t < std::min(cases, 60); ++t) {
      const rfx::RandomBox b = rfx::random_box(rng, 9);
      RefineOptions o;
      o.method = Method::ThreeRefinement;
      run("three " + std::to_string(t), unit_grid(b.dims), {b.spec}, o);
      o.closure = false;
      run("three " + std::to_string(t), unit_grid(b.dims), {b.spec}, o);
    }
  }
  return 0;
}
