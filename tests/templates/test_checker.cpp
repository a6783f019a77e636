// The hand-built template checker: accepts the library (from files, under symmetries,
// on boxes of any size), rejects hand-made bad templates with the right reasons, reads
// the thesis's node tables topologically, and the CLI's exit codes and JSON keys.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "hexdual/core/io.hpp"
#include "hexdual/templates/checker.hpp"
#include "hexdual/templates/library.hpp"
#include "../dual/test_dual_fixtures.hpp"

using namespace hexdual;
using namespace hexdual::templates;

namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("hexdual_test_checker_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

bool has_reason(const TemplateReport& r, const std::string& text) {
  return std::any_of(r.reasons.begin(), r.reasons.end(), [&](const std::string& s) { return s.find(text) != std::string::npos; });
}

std::string all_reasons(const TemplateReport& r) {
  std::string s;
  for (const auto& x : r.reasons) s += x + "\n";
  return s;
}

const Template& lib_template(const std::string& name) {
  const Template* t = find_template(default_library(), name);
  REQUIRE(t != nullptr);
  return *t;
}

struct Cells {
  std::vector<Vec3> points;
  std::vector<HexCell> cells;
};

Cells cells_of(const Template& t) { return {t.unit_points(), t.hexes}; }

/// A structured grid of nx*ny*nz hexes of edge h (the dual tests' lattice builder, VTK
/// order, positive orientation).
Cells grid(int nx, int ny, int nz, double h) {
  fixtures::Cells g = fixtures::grid_cells(nx, ny, nz);
  for (Vec3& p : g.points) p = {h * p.x, h * p.y, h * p.z};
  return {std::move(g.points), std::move(g.cells)};
}

/// Index of the point at p (exact: the fixtures are on the half lattice).
std::uint32_t point_at(const Cells& c, Vec3 p) {
  for (std::size_t i = 0; i < c.points.size(); ++i)
    if (c.points[i] == p) return static_cast<std::uint32_t>(i);
  FAIL("no point there");
  return 0;
}

/// ASCII VTK legacy, written by hand so that cells the kernel refuses can be stored.
void write_raw_vtk(const Cells& c, const fs::path& path) {
  std::ofstream out(path);
  out << "# vtk DataFile Version 3.0\nraw cells\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS " << c.points.size()
      << " double\n";
  for (const Vec3& p : c.points) out << p.x << ' ' << p.y << ' ' << p.z << '\n';
  out << "CELLS " << c.cells.size() << ' ' << 9 * c.cells.size() << '\n';
  for (const HexCell& h : c.cells) {
    out << 8;
    for (std::uint32_t v : h) out << ' ' << v;
    out << '\n';
  }
  out << "CELL_TYPES " << c.cells.size() << '\n';
  for (std::size_t i = 0; i < c.cells.size(); ++i) out << "12\n";
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs the CLI, stdout to a file; returns the exit status.
int run_cli(const std::string& args, std::string& out) {
  const fs::path o = temp_dir() / "cli_out.txt";
  const std::string cmd = std::string("\"") + HEXDUAL_CLI + "\" " + args + " > \"" + o.string() + "\" 2>&1";
  const int rc = std::system(cmd.c_str());
  out = read_text(o);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST_CASE("checker accepts every library template written to VTK and MEDIT files", "[templates][checker]") {
  const auto lib = default_library();
  REQUIRE(!lib.empty());
  for (const Template& t : lib) {
    if (t.family != "2-refinement") continue;  // see the next test
    for (const char* ext : {".vtk", ".mesh", ".vtu"}) {
      INFO(t.name << ext);
      const fs::path path = temp_dir() / (t.name + ext);
      write_mesh(t.mesh(), path.string());
      const TemplateReport r = check_hand_template_file(path.string());
      INFO(all_reasons(r));
      CHECK(r.valid);
      CHECK(r.reasons.empty());
      REQUIRE(r.pattern.has_value());
      CHECK(*r.pattern == t.pattern);
      CHECK(r.equivalent_to == t.name);
      CHECK(find_symmetry(t.pattern.mask, r.pattern->mask) == r.symmetry);
      CHECK(r.parity_even);
      CHECK(r.faces_valid);
      CHECK(r.figure_quads == t.pattern.boundary_quads());
      CHECK(r.block_boundary_quads == static_cast<std::size_t>(t.pattern.boundary_quads()));
      CHECK(r.conformity.boundary_euler == 2);
      CHECK(r.inverted.empty());
      CHECK(r.quality.min >= 0.5773);
      CHECK(r.faces.size() == 6);
      for (const auto& f : r.faces) CHECK(f.matches_figure);
    }
  }
}

TEST_CASE("checker: 3-refinement library templates are valid meshes of their cube, not 2-refinement templates",
          "[templates][checker]") {
  std::size_t seen = 0;
  for (const Template& t : default_library()) {
    if (t.family == "2-refinement") continue;
    INFO(t.name);
    ++seen;
    const fs::path path = temp_dir() / (t.name + ".vtk");
    write_mesh(t.mesh(), path.string());
    const TemplateReport r = check_hand_template_file(path.string());
    INFO(all_reasons(r));
    CHECK(r.mesh_valid);
    CHECK_FALSE(r.valid);
    CHECK(has_reason(r, "not subdivided as Figure A-1"));
    CHECK(std::any_of(r.notes.begin(), r.notes.end(),
                      [](const std::string& n) { return n.find("not a 2-refinement template") != std::string::npos; }));
  }
  CHECK(seen >= 1);
}

TEST_CASE("checker: library templates under symmetries, placed into boxes", "[templates][checker]") {
  // A box that is not the unit cube: the default block is the bounding box as one cell.
  HexPoints box{};
  for (int c = 0; c < 8; ++c)
    box[c] = {2.0 + 3.0 * hex::kCornerCoords[c][0], -1.0 + 0.5 * hex::kCornerCoords[c][1], 7.0 * hex::kCornerCoords[c][2]};
  for (const Template& t : default_library()) {
    if (t.family != "2-refinement") continue;
    for (int s : {0, 5, 13, 29, 47}) {
      INFO(t.name << " symmetry " << s);
      const Piece p = instantiate(t, s, box);
      const TemplateReport r = check_hand_template(HexMesh(p.points, p.hexes));
      INFO(all_reasons(r));
      CHECK(r.valid);
      REQUIRE(r.pattern.has_value());
      CHECK(*r.pattern == apply_symmetry(s, t.pattern));
      CHECK(r.equivalent_to == t.name);
      CHECK(apply_symmetry(r.symmetry, t.pattern) == *r.pattern);
    }
  }
}

TEST_CASE("checker: the dual signature of the library templates", "[templates][checker]") {
  // Edge pillow: 3 hexes; one new sheet wrapped around edge 0 meets the two faces at
  // edge 0 (y-, z-) and the two x faces; the three axis sheets all cross the boundary.
  {
    const TemplateReport r = check_hand_template(lib_template("edge-pillow").mesh());
    REQUIRE(r.valid);
    CHECK(r.closed_sheets == 0);
    CHECK(r.sheets == 4);
    std::size_t ends = 0;
    for (const auto& s : r.sides) ends += s.quads;
    CHECK(ends == r.boundary_quads);
    // Every chord of a template is open and ends on two block sides.
    for (const auto& c : r.chord_list) {
      CHECK_FALSE(c.closed);
      CHECK(c.ends[0] >= 0);
      CHECK(c.ends[1] >= 0);
    }
    const auto wrapped = std::find_if(r.sheet_list.begin(), r.sheet_list.end(), [](const SheetSignature& s) {
      return s.sides == std::vector<int>{0, 1, 2, 4};
    });
    CHECK(wrapped != r.sheet_list.end());
    // y- carries 'opposite' (2 quads), z- 'opposite', x- and x+ 'adjacent' (3 quads).
    CHECK(r.sides[2].quads == 2);
    CHECK(r.sides[4].quads == 2);
    CHECK(r.sides[0].quads == 3);
    CHECK(r.sides[1].quads == 3);
    CHECK(r.sides[3].quads == 1);
    CHECK(r.sides[5].quads == 1);
  }
  // One-to-eight: 6 sheets (two per axis), each meets the 4 sides parallel to it; 12
  // chords, each between two opposite sides, 2 ends on each of the 24 quads.
  {
    const TemplateReport r = check_hand_template(lib_template("one-to-eight").mesh());
    REQUIRE(r.valid);
    CHECK(r.sheets == 6);
    CHECK(r.chords == 12);
    for (const auto& s : r.sheet_list) CHECK(s.sides.size() == 4);
    for (const auto& c : r.chord_list) CHECK((c.ends[0] ^ 1) == c.ends[1]);
    for (const auto& s : r.sides) {
      CHECK(s.quads == 4);
      CHECK(s.chords == 4);
      CHECK(s.sheets.size() == 4);
    }
  }
}

TEST_CASE("checker rejects a hole: one hex of the 1-to-8 removed", "[templates][checker]") {
  Cells c = cells_of(lib_template("one-to-eight"));
  c.cells.pop_back();
  const TemplateReport r = check_hand_template(c.points, c.cells);
  INFO(all_reasons(r));
  CHECK_FALSE(r.valid);
  CHECK(r.kernel_ok);
  CHECK(has_reason(r, "3 boundary face(s) inside the block (a hole)"));
  CHECK(has_reason(r, "the template does not fill its block"));
  CHECK(has_reason(r, "cover an area of 0.75 of 1 (a hole)"));
  // 24 - 3 quads on the block: an odd boundary (see the parity test below).
  CHECK(r.block_boundary_quads == 21);
  CHECK(has_reason(r, "odd number of boundary quads on the block's boundary (21)"));
  CHECK_FALSE(r.parity_even);
  // The mesh itself is still a ball: its boundary (with the cavity faces) has chi = 2.
  CHECK(r.conformity.boundary_euler == 2);
}

TEST_CASE("checker rejects a face used three times (a duplicated hex) as the kernel's refusal", "[templates][checker]") {
  Cells c = cells_of(lib_template("one-to-eight"));
  // The last hex again: its three interior faces are then used by three hexes. The
  // kernel meets one of those first, from a lower neighbour, and refuses the cells.
  c.cells.push_back(c.cells.back());
  const fs::path path = temp_dir() / "one_to_eight_duplicated_hex.vtk";
  write_raw_vtk(c, path);
  const TemplateReport r = check_hand_template_file(path.string());
  INFO(all_reasons(r));
  CHECK_FALSE(r.valid);
  CHECK_FALSE(r.kernel_ok);
  CHECK(has_reason(r, "the kernel refuses the cells"));
  CHECK(has_reason(r, "is used by more than two hexes"));

  // From raw cells the checker adds the raw conformity counts.
  const TemplateReport raw = check_hand_template(c.points, c.cells);
  CHECK(has_reason(raw, "is used by more than two hexes"));
  CHECK(raw.conformity.faces_over_shared == 3);
  REQUIRE(!raw.notes.empty());
  CHECK(raw.notes[0].find("3 face(s) used by three or more hexes") != std::string::npos);
}

TEST_CASE("checker rejects a mirrored hex (orientation conflict) and an inverted hex", "[templates][checker]") {
  SECTION("one hex's node order mirrored: the kernel refuses it") {
    Cells c = cells_of(lib_template("one-to-eight"));
    const HexCell h = c.cells[3];
    for (int i = 0; i < 8; ++i) c.cells[3][i] = h[hex::kMirrorX[i]];
    const TemplateReport r = check_hand_template(c.points, c.cells);
    INFO(all_reasons(r));
    CHECK_FALSE(r.valid);
    CHECK(has_reason(r, "the kernel refuses the cells"));
    CHECK(has_reason(r, "mirrored order"));
    CHECK(r.conformity.orientation_conflicts == 3);
  }
  SECTION("a single hex mirrored has no neighbour to conflict with: it is inverted") {
    Cells c = grid(1, 1, 1, 1.0);
    const HexCell h = c.cells[0];
    for (int i = 0; i < 8; ++i) c.cells[0][i] = h[hex::kMirrorX[i]];
    const TemplateReport r = check_hand_template(c.points, c.cells);
    INFO(all_reasons(r));
    CHECK(r.kernel_ok);
    CHECK(has_reason(r, "1 inverted hex(es) (scaled Jacobian < -1e-9): 0"));
    CHECK(has_reason(r, "hex volumes sum to -1"));
  }
  SECTION("the centre node of the 1-to-8 moved towards a corner") {
    Cells c = cells_of(lib_template("one-to-eight"));
    const std::uint32_t centre = point_at(c, {0.5, 0.5, 0.5});
    c.points[centre] = {0.1, 0.1, 0.1};
    const TemplateReport r = check_hand_template(c.points, c.cells);
    INFO(all_reasons(r));
    CHECK_FALSE(r.valid);
    REQUIRE(!r.inverted.empty());
    CHECK(has_reason(r, "inverted hex(es) (scaled Jacobian < -1e-9)"));
    // The hex at corner 0 is the one pushed inside out; the boundary is untouched, so
    // the signed volumes still sum to the cube's and the pattern is still the 1-to-8's.
    CHECK(!has_reason(r, "volumes sum"));
    REQUIRE(r.pattern.has_value());
    CHECK(r.pattern->mask == kAllEdges);
    CHECK(r.quality.inverted == r.inverted.size());
  }
}

TEST_CASE("checker rejects a block face with 3 split edges", "[templates][checker]") {
  // The 1-to-8 with the midpoint node of edge 0 moved to a quarter of the edge: edge 0 is
  // no longer split (its node is off the half lattice), so the two block faces at edge 0
  // (y- and z-) each have 3 split edges. A conforming quad mesh of a face needs an even
  // number of boundary segments, so 3 midpoint splits always come with such a stray node.
  Cells c = cells_of(lib_template("one-to-eight"));
  const std::uint32_t mid = point_at(c, {0.5, 0, 0});
  c.points[mid] = {0.25, 0, 0};
  const TemplateReport r = check_hand_template(c.points, c.cells);
  INFO(all_reasons(r));
  CHECK_FALSE(r.valid);
  CHECK(has_reason(r, "face y- of cell (0,0,0): 3 split edges"));
  CHECK(has_reason(r, "face z- of cell (0,0,0): 3 split edges"));
  CHECK_FALSE(r.faces_valid);
  REQUIRE(r.pattern.has_value());
  CHECK(r.pattern->mask == static_cast<EdgeMask>(kAllEdges & ~1u));
  CHECK(r.inverted.empty());
  CHECK(r.equivalent_to.empty());
  // The faces not at edge 0 are still exactly Figure A-1.
  for (const auto& f : r.faces) CHECK(f.matches_figure == (f.side != 2 && f.side != 4));
}

TEST_CASE("checker reports odd boundaries", "[templates][checker]") {
  // A hex mesh always has an even number of boundary quads (6 hexes = 2 interior faces +
  // boundary faces), so the kernel cannot hold a ball whose boundary is, say, the cube
  // with one face split in two. An odd count can only appear on the block's boundary
  // when some boundary face is not on it (the hole above: 21 of 24), and an odd Figure
  // A-1 count only for a pattern no hex mesh realises. Both are checked.
  SECTION("intended pattern of an odd class") {
    // z- all four split, the four sides 'adjacent', z+ none: 4 + 4*3 + 1 = 17 quads.
    const SplitPattern odd = pattern_from_bits("110011001001");
    REQUIRE(odd.faces_valid());
    REQUIRE(odd.boundary_quads() == 17);
    const Cells c = grid(1, 1, 1, 1.0);
    CheckOptions opt;
    opt.pattern = odd;
    const TemplateReport r = check_hand_template(HexMesh(c.points, c.cells), opt);
    INFO(all_reasons(r));
    CHECK_FALSE(r.valid);
    CHECK(has_reason(r, "intended pattern 110011001001 has an odd number of boundary quads (17) under Figure A-1"));
    CHECK(has_reason(r, "measured pattern 000000000000 differs from the intended 110011001001"));
  }
  SECTION("an odd count of quads on the block's boundary") {
    // The unit cube checked as a 2x1x1 block: 5 of its 6 quads lie on the block's
    // boundary (its x+ face is inside the block).
    const Cells c = grid(1, 1, 1, 1.0);
    CheckOptions opt;
    opt.block = {2, 1, 1};
    const TemplateReport r = check_hand_template(HexMesh(c.points, c.cells), opt);
    INFO(all_reasons(r));
    CHECK(r.block_boundary_quads == 5);
    CHECK(has_reason(r, "odd number of boundary quads on the block's boundary (5)"));
    CHECK_FALSE(r.parity_even);
  }
}

TEST_CASE("checker rejects a template that does not fill its block", "[templates][checker]") {
  const Cells c = grid(1, 1, 1, 1.0);
  CheckOptions opt;
  opt.block = {2, 1, 1};
  const TemplateReport r = check_hand_template(HexMesh(c.points, c.cells), opt);
  INFO(all_reasons(r));
  CHECK_FALSE(r.valid);
  CHECK(has_reason(r, "hex volumes sum to 1, short of the block's 2 (in coarse cells): the template does not fill its block"));
  CHECK(has_reason(r, "1 boundary face(s) inside the block (a hole)"));
  CHECK(has_reason(r, "side x+ of the block: boundary faces cover an area of 0 of 1"));
  CHECK(r.equivalent_to.empty());
  CHECK_FALSE(r.pattern.has_value());
}

TEST_CASE("checker on multi-cell blocks: coarse edge patterns", "[templates][checker]") {
  SECTION("two unrefined cells") {
    const Cells c = grid(2, 1, 1, 1.0);
    CheckOptions opt;
    opt.block = {2, 1, 1};
    opt.split_edges = std::vector<CoarseEdge>{};
    const TemplateReport r = check_hand_template(HexMesh(c.points, c.cells), opt);
    INFO(all_reasons(r));
    CHECK(r.valid);
    CHECK(r.measured_edges.empty());
    CHECK(r.faces.size() == 10);
    CHECK(r.block_boundary_quads == 10);
  }
  SECTION("a 2x1x1 block refined 1-to-8 in both cells (a half-size grid)") {
    const Cells c = grid(4, 2, 2, 0.5);
    CheckOptions opt;
    opt.block = {2, 1, 1};
    const TemplateReport r = check_hand_template(HexMesh(c.points, c.cells), opt);
    INFO(all_reasons(r));
    CHECK(r.valid);
    // Boundary coarse edges of a 2x1x1 box: 8 along x, 6 along y, 6 along z.
    CHECK(r.measured_edges.size() == 20);
    CHECK(r.figure_quads == 40);
    const std::string text = format_coarse_edges(r.measured_edges);
    CHECK(parse_coarse_edges(text) == r.measured_edges);
    // The same edge list as an intended pattern passes; one edge fewer does not.
    opt.split_edges = r.measured_edges;
    CHECK(check_hand_template(HexMesh(c.points, c.cells), opt).valid);
    opt.split_edges->pop_back();
    const TemplateReport bad = check_hand_template(HexMesh(c.points, c.cells), opt);
    CHECK(has_reason(bad, "split only in the mesh: " + to_string(r.measured_edges.back())));
  }
  SECTION("bad edge lists are errors") {
    CHECK_THROWS_AS(parse_coarse_edges("q@0,0,0"), Error);
    CHECK_THROWS_AS(parse_coarse_edges("x@0,0"), Error);
    const Cells c = grid(1, 1, 1, 1.0);
    CheckOptions opt;
    opt.split_edges = parse_coarse_edges("x@0,0,1;y@0,0,0");
    CHECK(opt.split_edges->size() == 2);
    CHECK_NOTHROW(check_hand_template(HexMesh(c.points, c.cells), opt));
    opt.block = {3, 3, 3};
    opt.split_edges = parse_coarse_edges("x@1,1,1");  // interior
    CHECK_THROWS_AS(check_hand_template(HexMesh(c.points, c.cells), opt), Error);
  }
}

TEST_CASE("checker on the thesis's concave templates: topology only", "[templates][checker][thesis]") {
  SECTION("two-concave (Appendix B): 21 hexes, nodes 1-42 without coordinates") {
    const TemplateReport r = check_hand_template_file(std::string(HEXDUAL_EXAMPLES) + "/thesis-two-concave-template.txt");
    INFO(all_reasons(r));
    CHECK(r.kernel_ok);
    CHECK_FALSE(r.valid);
    CHECK_FALSE(r.geometry_checked);
    CHECK(r.missing_positions == 42);
    CHECK(r.reasons == std::vector<std::string>{"positions missing for 42 nodes: geometric checks skipped"});
    CHECK(r.hexes == 21);
    CHECK(r.boundary_quads == 48);
    CHECK(r.conformity.boundary_euler == 2);
    CHECK(r.conformity.boundary_components == 1);
    CHECK(r.conformity.nonmanifold_boundary() == 0);
    CHECK(r.sheets == 8);
    CHECK(r.closed_sheets == 0);
    CHECK(r.chords == 24);
    CHECK(r.quality.elements == 0);
  }
  SECTION("three-concave (Appendix D): 200 hexes, 177 with all coordinates") {
    const TemplateReport r = check_hand_template_file(std::string(HEXDUAL_EXAMPLES) + "/thesis-three-concave-template.txt");
    INFO(all_reasons(r));
    CHECK(r.kernel_ok);
    CHECK_FALSE(r.valid);
    CHECK(r.missing_positions == 31);
    CHECK(has_reason(r, "positions missing for 31 nodes: geometric checks skipped"));
    CHECK(r.boundary_quads == 288);
    CHECK(r.conformity.boundary_euler == 2);
    CHECK(r.conformity.nonmanifold_boundary() == 0);
    CHECK(r.conformity.hanging_nodes == 0);
    CHECK(r.sheets == 24);
    CHECK(r.chords == 144);
    CHECK(r.quality.elements == 177);
    CHECK(r.inverted.empty());
    // The thesis's own table reports a minimum of 0.0000: these hexes have a flat corner.
    CHECK(r.flat.size() == 129);
    CHECK(has_reason(r, "129 flat hex(es)"));
  }
}

TEST_CASE("checker: a hex flat within 1e-9 makes a template invalid, and a zero-length edge is named", "[templates][checker][validity]") {
  SECTION("flat: positive, but within the tolerance") {
    // Corner 4 at (-1/2, -1/2, 5e-10): corner 0's term is 5e-10 / |(-1/2, -1/2, 5e-10)| =
    // 7.07e-10 > 0, which an exact "== 0" test let through.
    Cells c = grid(1, 1, 1, 1.0);
    c.points[4] = {-0.5, -0.5, 5e-10};
    const TemplateReport r = check_hand_template(c.points, c.cells);
    INFO(all_reasons(r));
    CHECK_FALSE(r.valid);
    CHECK(r.flat == std::vector<HexId>{HexId(0)});
    CHECK(r.inverted.empty());
    CHECK(has_reason(r, "1 flat hex(es) (scaled Jacobian 0 within 1e-9"));
    CHECK(r.quality.degenerate == 1);
  }
  SECTION("a zero-length edge") {
    Cells c = grid(1, 1, 1, 1.0);
    c.points[1] = c.points[0];
    const TemplateReport r = check_hand_template(c.points, c.cells);
    INFO(all_reasons(r));
    CHECK_FALSE(r.valid);
    CHECK(r.zero_length == std::vector<HexId>{HexId(0)});
    CHECK(r.flat.empty());
    CHECK(has_reason(r, "1 hex(es) with a zero-length edge (Verdict's 1e30): 0"));
    CHECK(r.conformity.collapsed_edges == 1);
  }
}

TEST_CASE("hexdual check-template end to end", "[templates][checker][cli]") {
  std::string out;
  CHECK(run_cli("check-template --help", out) == 0);
  CHECK(out.find("usage: hexdual check-template") != std::string::npos);
  CHECK(run_cli("check-template", out) == 2);

  const fs::path good = temp_dir() / "cli_one_to_six.vtk";
  write_mesh(lib_template("one-to-six").mesh(), good.string());
  REQUIRE(run_cli("check-template \"" + good.string() + "\" --json", out) == 0);
  for (const char* key : {"\"valid\":true", "\"reasons\":[]", "\"pattern\":\"" , "\"equivalent_to\":\"one-to-six\"",
                          "\"quality\":{", "\"signature\":{", "\"parity\":{", "\"hexes\":6", "\"inverted\":[]"})
    CHECK(out.find(key) != std::string::npos);
  CHECK(out.find("\"pattern\":\"" + to_bits(lib_template("one-to-six").pattern) + "\"") != std::string::npos);
  CHECK(run_cli("check-template \"" + good.string() + "\"", out) == 0);
  CHECK(out.find("VALID template") != std::string::npos);
  CHECK(out.find("equivalent to: one-to-six") != std::string::npos);

  // The intended pattern: right, then wrong.
  CHECK(run_cli("check-template \"" + good.string() + "\" --pattern " + to_bits(lib_template("one-to-six").pattern), out) == 0);
  CHECK(run_cli("check-template \"" + good.string() + "\" --pattern 111111111111 --json", out) == 1);
  CHECK(out.find("differs from the intended 111111111111") != std::string::npos);
  CHECK(run_cli("check-template \"" + good.string() + "\" --block 2,1,1 --pattern 111111111111", out) == 2);

  // Not filling a 2x1x1 block.
  CHECK(run_cli("check-template \"" + good.string() + "\" --block 2,1,1 --json", out) == 1);
  CHECK(out.find("\"valid\":false") != std::string::npos);
  CHECK(out.find("does not fill its block") != std::string::npos);
  CHECK(out.find("\"equivalent_to\":null") != std::string::npos);

  // --cell: the unit-cube 1-to-8 read as two cells of 0.5 x 1 x 1 is a valid 2x1x1 block
  // (no x edge split, every y and z boundary edge split).
  const fs::path eight = temp_dir() / "cli_one_to_eight.vtk";
  write_mesh(lib_template("one-to-eight").mesh(), eight.string());
  CHECK(run_cli("check-template \"" + eight.string() + "\" --block 2,1,1 --cell 0.5,1,1 --json", out) == 0);
  CHECK(out.find("\"block\":[2,1,1]") != std::string::npos);
  CHECK(out.find("\"pattern\":\"y@0,0,0;") != std::string::npos);
  CHECK(run_cli("check-template \"" + eight.string() + "\" --block 2,1,1 --cell 0.5,1,1 --pattern \"x@0,0,0\"", out) == 1);
  CHECK(out.find("only intended: x@0,0,0") != std::string::npos);

  // Refused by the kernel: a reason, not a crash.
  Cells c = cells_of(lib_template("one-to-eight"));
  c.cells.push_back(c.cells.back());
  const fs::path dup = temp_dir() / "cli_duplicated.vtk";
  write_raw_vtk(c, dup);
  CHECK(run_cli("check-template \"" + dup.string() + "\" --json", out) == 1);
  CHECK(out.find("the kernel refuses the cells") != std::string::npos);
  CHECK(out.find("\"kernel_ok\":false") != std::string::npos);
  CHECK(out.find("\"pattern\":null") != std::string::npos);

  // A thesis table: topological report.
  CHECK(run_cli(std::string("check-template \"") + HEXDUAL_EXAMPLES + "/thesis-two-concave-template.txt\"", out) == 1);
  CHECK(out.find("positions missing for 42 nodes: geometric checks skipped") != std::string::npos);
}
