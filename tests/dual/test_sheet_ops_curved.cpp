// Sheet operations on curved meshes: the four published meshes of tests/data/published
// (README there: an ellipsoid, two polycube meshes, an octree mesh) and the projected
// ones of tests/curved_meshes.hpp (a ball, a thin and a thick spherical shell, a torus, a
// bent L). Every result of pillow, dice, extract_sheet and collapse_chord is checked by
// the dual/ checker (conforming, no dangling chord) and must have every hex valid
// (quality.hpp's hex_validity), with the hex count the operation's own count predicts
// (counted here from the input: pillowed faces, sheet hexes, chord length); refusals are
// counted by reason, printed, and the geometric ones (InvalidHexes) bounded. Then the
// reproductions: pillows and a chord collapse that the placement alone leaves degenerate
// or inverted come out valid, and a collapse that would make a doublet is refused naming
// it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "../curved_meshes.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/core/smooth.hpp"
#include "hexdual/dual/conformity.hpp"
#include "hexdual/dual/dual.hpp"
#include "hexdual/dual/sheet_ops.hpp"

using namespace hexdual;

namespace {

#ifdef HEXDUAL_TEST_SANITIZED
constexpr int kScale = 3;  // a third of the trials under the sanitizers
#else
constexpr int kScale = 1;
#endif
// The bounds on the share of refusals are over the full sample (a third of it is too few
// draws: 2 of 18 chord collapses, say, against 5 of 72).
constexpr bool kFullSample = kScale == 1;

HexMesh published(const std::string& name) { return read_mesh(std::string(HEXDUAL_TEST_DATA) + "/published/" + name); }

struct Input {
  std::string name;
  HexMesh mesh;
  DualStructure dual;
};

/// The curved inputs, each checked valid once (an operation's validity rule is about the
/// hexes it makes invalid: these have none to begin with).
const std::vector<Input>& curved_inputs() {
  static const std::vector<Input> inputs = [] {
    std::vector<std::pair<std::string, HexMesh>> meshes;
    for (const char* f : {"ellipsoid.mesh", "rockerarm.mesh", "double_hinge.mesh", "bone_octree.vtk"})
      meshes.emplace_back(f, published(f));
    meshes.emplace_back("ball(3,2)", curved_meshes::ball(3, 2));
    meshes.emplace_back("thin shell(4,1)", curved_meshes::shell(4, 1, 1.0, 1.15));
    meshes.emplace_back("shell(3,2)", curved_meshes::shell(3, 2, 1.0, 1.3));
    meshes.emplace_back("torus(12,2,1)", curved_meshes::torus(12, 2, 1));
    meshes.emplace_back("bent L(6,5,3)", curved_meshes::polycube_l(6, 5, 3, 3, 2));
    std::vector<Input> out;
    for (auto& [name, m] : meshes) {
      DualStructure d = compute_dual(m);
      out.push_back({name, std::move(m), std::move(d)});
    }
    return out;
  }();
  return inputs;
}

const char* reason_name(SheetOpError::Reason r) {
  using R = SheetOpError::Reason;
  switch (r) {
    case R::NonManifoldEdge: return "non-manifold edge";
    case R::NonManifoldVertex: return "non-manifold vertex";
    case R::NothingToPillow: return "nothing to pillow";
    case R::SelfIntersecting: return "self-intersecting";
    case R::SelfTouching: return "self-touching";
    case R::ChordSelfIntersecting: return "chord self-intersecting";
    case R::ChordTwisted: return "chord twisted";
    case R::InvalidResult: return "invalid result (topology)";
    case R::InvalidHexes: return "invalid hexes";
    default: return "other";
  }
}

/// What one operation did over all inputs.
struct Tally {
  int attempts = 0, done = 0, repaired_results = 0;
  int doublets = 0, unmended = 0;  // InvalidHexes refusals: a doublet, or hexes the repair left
  std::map<std::string, int> refused;
  double worst = 1;
  [[nodiscard]] std::string text(const char* op) const {
    std::ostringstream s;
    s << op << " on curved meshes: " << attempts << " attempts, " << done << " results (" << repaired_results
      << " repaired locally; min scaled Jacobian " << worst << "), refused:";
    for (const auto& [why, n] : refused) s << ' ' << n << ' ' << why << ';';
    s << " of the invalid-hexes refusals " << doublets << " doublets, " << unmended << " left by the repair";
    return s.str();
  }
};

/// Runs `op(options)` (an operation on one input, refusals counted by reason) and checks
/// its result with `check`. A refusal for hexes the repair left (not a doublet) is looked
/// at again: the result allow_invalid returns has no more invalid hexes than the placement
/// alone (repair off), and smooth() of the whole result (every node free, boundary nodes
/// sliding, the CLI's --smooth) does not make it valid either: the local repair gives up
/// only where smoothing does (not under the sanitizers: too slow there).
template <class Op, class Check>
void attempt(Tally& t, Op&& op, Check&& check) {
  ++t.attempts;
  try {
    check(op(SheetOpOptions{}));
  } catch (const SheetOpError& e) {
    ++t.refused[reason_name(e.reason())];
    if (e.reason() != SheetOpError::Reason::InvalidHexes) return;
    if (std::string(e.what()).find("doublet") != std::string::npos) {
      ++t.doublets;
      return;
    }
    ++t.unmended;
    SheetOpOptions allow;
    allow.allow_invalid = true;
    SheetOpResult left = op(allow);
    allow.repair = false;
    const SheetOpResult alone = op(allow);
    CHECK(left.invalid_hexes > 0);
    CHECK(left.invalid_hexes == quality_table(left.mesh).invalid());
    CHECK(left.invalid_hexes <= alone.invalid_hexes);
    if (kFullSample) {  // a whole published mesh smoothed: minutes under the sanitizers
      (void)smooth(left.mesh);
      CHECK(quality_table(left.mesh).invalid() > 0);
    }
  }
}

/// The dual/ checks and the validity rule on a result.
void check_result(const SheetOpResult& r, Tally& t) {
  const QualityTable q = quality_table(r.mesh);
  CHECK(q.invalid() == 0);
  CHECK(r.invalid_hexes == 0);
  const ConformityReport c = check_conformity(r.mesh);
  CHECK(c.conforming);
  CHECK(c.dangling_chords == 0);
  t.worst = std::min(t.worst, q.min);
  t.repaired_results += r.repaired_hexes > 0 ? 1 : 0;
  ++t.done;
}

/// A face-connected set of up to `size` hexes grown from a hex with a boundary face.
std::vector<HexId> boundary_set(const HexMesh& m, std::mt19937& rng, int size) {
  std::vector<std::uint32_t> touching;
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h)
    for (int f = 0; f < 6; ++f)
      if (m.is_boundary(half_face(HexId(h), f))) {
        touching.push_back(h);
        break;
      }
  std::set<std::uint32_t> set{touching[rng() % touching.size()]};
  for (int guard = 0; guard < 100 && static_cast<int>(set.size()) < size; ++guard) {
    auto it = set.begin();
    std::advance(it, static_cast<long>(rng() % set.size()));
    const HexId n = m.neighbour(HexId(*it), static_cast<int>(rng() % 6));
    if (n.is_valid()) set.insert(n.idx());
  }
  std::vector<HexId> out;
  for (std::uint32_t h : set) out.push_back(HexId(h));
  return out;
}

/// Faces between the set and hexes outside it: the pillow hexes pillow() adds.
std::size_t pillowed_faces(const HexMesh& m, const std::vector<HexId>& set) {
  std::vector<char> in(m.n_hexes(), 0);
  for (HexId h : set) in[h.idx()] = 1;
  std::size_t n = 0;
  for (HexId h : set)
    for (int f = 0; f < 6; ++f) {
      const HexId o = m.neighbour(h, f);
      n += o.is_valid() && !in[o.idx()] ? 1 : 0;
    }
  return n;
}

/// Faces the two hexes share, from their corner lists.
int shared_faces(const HexMesh& m, HexId a, HexId b) {
  int shared = 0;
  for (const auto& fa : hex::kFaceCorners) {
    std::set<std::uint32_t> qa;
    for (auto c : fa) qa.insert(m.cell(a)[static_cast<std::size_t>(c)]);
    for (const auto& fb : hex::kFaceCorners) {
      std::set<std::uint32_t> qb;
      for (auto c : fb) qb.insert(m.cell(b)[static_cast<std::size_t>(c)]);
      shared += qa == qb ? 1 : 0;
    }
  }
  return shared;
}

}  // namespace

TEST_CASE("curved: the inputs are valid", "[dual][sheet_ops][curved]") {
  for (const Input& in : curved_inputs()) {
    INFO(in.name);
    CHECK(quality_table(in.mesh).invalid() == 0);
    CHECK(check_conformity(in.mesh).conforming);
  }
}

TEST_CASE("property: pillow boundary-touching sets of curved meshes", "[dual][sheet_ops][curved][property]") {
  // Random face-connected sets of 1 to 8 hexes grown from a hex on the boundary (so they
  // meet the curved boundary, often at corners and features; on the thin shell every set
  // spans its whole thickness), pillowed at shrink 1/3 with the input's dual updated.
  std::mt19937 rng(20261224);
  Tally t;
  for (const Input& in : curved_inputs()) {
    const int trials = (in.mesh.n_hexes() > 2000 ? 14 : 10) / kScale;
    for (int trial = 0; trial < trials; ++trial) {
      const std::vector<HexId> set = boundary_set(in.mesh, rng, 1 + static_cast<int>(rng() % 8));
      INFO(in.name << ", set of " << set.size() << " from hex " << set.front().idx());
      const auto op = [&](const SheetOpOptions& so) {
        PillowOptions po;
        po.allow_invalid = so.allow_invalid;
        po.repair = so.repair;
        return pillow(in.mesh, in.dual, set, po);
      };
      attempt(t, op, [&](const SheetOpResult& r) {
        check_result(r, t);
        CHECK(r.mesh.n_hexes() == in.mesh.n_hexes() + pillowed_faces(in.mesh, set));
        CHECK(!r.new_sheets.empty());
        CHECK(r.dual.n_sheets() == in.dual.n_sheets() + r.new_sheets.size());
      });
    }
  }
  WARN(t.text("pillow"));
  CHECK(t.done >= t.attempts * 3 / 4);
  CHECK(t.repaired_results > 0);  // the repair was needed and did its work
  if (kFullSample) CHECK(t.unmended * 20 <= t.attempts);  // at most 5% refused for hexes the repair left
}

TEST_CASE("property: dice and extract sheets of curved meshes", "[dual][sheet_ops][curved][property]") {
  std::mt19937 rng(20261225);
  Tally dice_t, extract_t;
  for (const Input& in : curved_inputs()) {
    const int trials = 6 / kScale;
    for (int trial = 0; trial < trials; ++trial) {
      const SheetId s(static_cast<std::uint32_t>(rng() % in.dual.n_sheets()));
      const std::size_t sheet_hexes = in.dual.sheet_hexes(s).size();
      INFO(in.name << ", sheet " << s.idx() << " of " << sheet_hexes << " hexes");
      attempt(
          dice_t, [&](const SheetOpOptions& so) { return dice(in.mesh, in.dual, s, so); },
          [&](const SheetOpResult& r) {
            check_result(r, dice_t);
            CHECK(r.mesh.n_hexes() == in.mesh.n_hexes() + sheet_hexes);
            CHECK(r.dual.n_sheets() == in.dual.n_sheets() + 1);
          });
      attempt(
          extract_t, [&](const SheetOpOptions& so) { return extract_sheet(in.mesh, in.dual, s, so); },
          [&](const SheetOpResult& r) {
            check_result(r, extract_t);
            CHECK(r.mesh.n_hexes() == in.mesh.n_hexes() - sheet_hexes);
          });
    }
  }
  WARN(dice_t.text("dice"));
  WARN(extract_t.text("extract-sheet"));
  CHECK(dice_t.done >= dice_t.attempts * 3 / 4);
  CHECK(extract_t.done >= extract_t.attempts / 2);
  CHECK(dice_t.unmended == 0);
  if (kFullSample) CHECK(extract_t.unmended * 10 <= extract_t.attempts);
}

TEST_CASE("property: collapse chords of curved meshes", "[dual][sheet_ops][curved][property]") {
  std::mt19937 rng(20261226);
  Tally t;
  for (const Input& in : curved_inputs()) {
    const int trials = 8 / kScale;
    for (int trial = 0; trial < trials; ++trial) {
      const ChordId c(static_cast<std::uint32_t>(rng() % in.dual.n_chords()));
      const int diagonal = static_cast<int>(rng() % 2);
      INFO(in.name << ", chord " << c.idx() << " diagonal " << diagonal);
      attempt(
          t, [&](const SheetOpOptions& so) { return collapse_chord(in.mesh, in.dual, c, diagonal, so); },
          [&](const SheetOpResult& r) {
            check_result(r, t);
            CHECK(r.mesh.n_hexes() == in.mesh.n_hexes() - in.dual.chord(c).length);
          });
    }
  }
  WARN(t.text("collapse-chord"));
  CHECK(t.done >= t.attempts / 2);
  // 5 of 72 (placements no smoothing mends: a chord around the ball, shell or torus).
  if (kFullSample) CHECK(t.unmended * 10 <= t.attempts);
}

TEST_CASE("curved: pillows the placement left degenerate or inverted come out valid", "[dual][sheet_ops][curved]") {
  // Boundary cells found with the placement before this repair (hexdual pillow at commit
  // 435a309): on the ellipsoid 4 cells giving 1 inverted hex (min -0.1589, the input's
  // 0.5738) and 4 giving 4 degenerate ones (a copy left on its original: a zero-length
  // edge); on the rockerarm polycube 4 cells giving 4 degenerate and 4 giving 1 inverted
  // and 2 degenerate, on the double_hinge polycube and the octree mesh 4 giving 3
  // inverted; on thin shells of curved_meshes.hpp (radii 1 and 1.15), one cell thick, 8
  // cells giving 5 and 9 degenerate, and two cells thick, 8 cells giving 1 inverted (min
  // -0.0680) and 6 degenerate. Now every hex is valid, with one new hex per pillowed face,
  // and the repair's own count agrees with the placement alone (repair off): what it
  // reports repaired is what the placement left invalid.
  struct Case {
    const char* file;  // a published mesh, or "thin shell" with `layers` cells across
    std::vector<std::uint32_t> cells;
    int layers = 0;
  };
  for (const Case& k : {Case{"ellipsoid.mesh", {289, 2336, 2338, 2340}}, Case{"ellipsoid.mesh", {2620, 2909, 2910, 2911}},
                        Case{"rockerarm.mesh", {10565, 10581, 10582, 10597}}, Case{"rockerarm.mesh", {2325, 8134, 8138, 8139}},
                        Case{"double_hinge.mesh", {1244, 1270, 1532, 1533}}, Case{"bone_octree.vtk", {2744, 2747, 2748, 7423}},
                        Case{"thin shell", {33, 34, 35, 39, 42, 43, 82, 83}, 1}, Case{"thin shell", {16, 20, 24, 25, 28, 33, 35, 79}, 1},
                        Case{"thin shell", {96, 100, 101, 104, 105, 117, 121, 129}, 2}}) {
    INFO(k.file << " cells " << k.cells[0] << "," << k.cells[1] << "," << k.cells[2] << "," << k.cells[3] << ",...");
    const HexMesh m = k.layers > 0 ? curved_meshes::shell(4, k.layers, 1.0, 1.15) : published(k.file);
    std::vector<HexId> set;
    for (std::uint32_t h : k.cells) set.push_back(HexId(h));
    const SheetOpResult r = pillow(m, set);
    CHECK(quality_table(r.mesh).invalid() == 0);
    CHECK(check_conformity(r.mesh).conforming);
    CHECK(r.mesh.n_hexes() == m.n_hexes() + pillowed_faces(m, set));
    PillowOptions raw;
    raw.repair = false;
    raw.allow_invalid = true;
    const SheetOpResult alone = pillow(m, set, raw);
    CHECK(alone.invalid_hexes == quality_table(alone.mesh).invalid());
    CHECK(r.repaired_hexes == alone.invalid_hexes);
    CHECK(alone.repair_moved_nodes == 0);
    // Without the repair and without allow_invalid, an invalid placement is refused.
    if (alone.invalid_hexes > 0) {
      raw.allow_invalid = false;
      try {
        (void)pillow(m, set, raw);
        FAIL("not refused");
      } catch (const SheetOpError& e) {
        CHECK(e.reason() == SheetOpError::Reason::InvalidHexes);
        CHECK(std::string(e.what()).find("no repair was asked") != std::string::npos);
      }
    }
  }
}

TEST_CASE("curved: pillowing a ball keeps its boundary on the sphere", "[dual][sheet_ops][curved]") {
  // The input's boundary faces are bilinear patches whose corners are on the unit sphere,
  // so they lie in the closed unit ball, their deepest points (near their centres) at the
  // radius `deepest` measured below. A boundary node of the result is a copy on those
  // patches (where the set hexes' proposals agree), the mean of such proposals (where
  // they do not: within a chord of the patches), or a node the repair slid on them:
  // never outside the sphere, and never deeper than `deepest` by more than 0.01 (a
  // copy pushed off the boundary, inward or out, is what the old placement did).
  const HexMesh ball = curved_meshes::ball(3, 2);
  double deepest = 1;
  for (std::uint32_t h = 0; h < ball.n_hexes(); ++h)
    for (int f = 0; f < 6; ++f)
      if (ball.is_boundary(half_face(HexId(h), f))) {
        const auto fv = ball.face_vertices(half_face(HexId(h), f));
        for (double u = 0; u <= 1; u += 0.125)
          for (double v = 0; v <= 1; v += 0.125)
            deepest = std::min(deepest, norm((1 - u) * (1 - v) * ball.point(fv[0]) + u * (1 - v) * ball.point(fv[1]) +
                                             u * v * ball.point(fv[2]) + (1 - u) * v * ball.point(fv[3])));
      }
  REQUIRE(deepest > 0.85);
  REQUIRE(deepest < 0.95);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 8; ++trial) {
    const std::vector<HexId> set = boundary_set(ball, rng, 1 + static_cast<int>(rng() % 6));
    SheetOpResult r;
    try {
      r = pillow(ball, set);
    } catch (const SheetOpError& e) {
      CHECK(e.reason() != SheetOpError::Reason::InvalidHexes);
      continue;
    }
    for (std::uint32_t h = 0; h < r.mesh.n_hexes(); ++h)
      for (int f = 0; f < 6; ++f)
        if (r.mesh.is_boundary(half_face(HexId(h), f)))
          for (VertexId v : r.mesh.face_vertices(half_face(HexId(h), f))) {
            const double radius = norm(r.mesh.point(v));
            CHECK(radius <= 1 + 1e-12);
            CHECK(radius > deepest - 0.01);
          }
  }
}

TEST_CASE("curved: a chord collapse the merge leaves inverted is repaired, a doublet refused", "[dual][sheet_ops][curved]") {
  SECTION("double_hinge chord 141, diagonal 0: 1 inverted hex from the merge alone, valid after the repair") {
    const HexMesh m = published("double_hinge.mesh");
    const DualStructure d = compute_dual(m);
    SheetOpOptions raw;
    raw.repair = false;
    raw.allow_invalid = true;
    const SheetOpResult alone = collapse_chord(m, d, ChordId(141), 0, raw);
    CHECK(quality_table(alone.mesh).inverted == 1);
    const SheetOpResult r = collapse_chord(m, d, ChordId(141), 0);
    CHECK(quality_table(r.mesh).invalid() == 0);
    CHECK(r.repaired_hexes == 1);
    CHECK(r.repair_moved_nodes > 0);
    CHECK(r.mesh.n_hexes() == m.n_hexes() - d.chord(ChordId(141)).length);
    const ConformityReport c = check_conformity(r.mesh);
    CHECK(c.conforming);
    CHECK(c.dangling_chords == 0);
  }
  SECTION("rockerarm chord 15, diagonal 1: two hexes would share two faces") {
    const HexMesh m = published("rockerarm.mesh");
    const DualStructure d = compute_dual(m);
    std::string message;
    try {
      (void)collapse_chord(m, d, ChordId(15), 1);
      FAIL("not refused");
    } catch (const SheetOpError& e) {
      CHECK(e.reason() == SheetOpError::Reason::InvalidHexes);
      message = e.what();
    }
    INFO(message);
    CHECK(message.find("doublet") != std::string::npos);
    // The hexes it names share two faces in the result (allow_invalid returns it).
    unsigned a = 0, b = 0;
    REQUIRE(std::sscanf(message.c_str(), "collapse-chord: hexes %u and %u", &a, &b) == 2);
    SheetOpOptions allow;
    allow.allow_invalid = true;
    const SheetOpResult r = collapse_chord(m, d, ChordId(15), 1, allow);
    CHECK(shared_faces(r.mesh, HexId(a), HexId(b)) == 2);
    CHECK(r.invalid_hexes > 0);
  }
}

TEST_CASE("curved: a repair that cannot mend a doublet leaves no more invalid hexes than the placement", "[dual][sheet_ops][curved]") {
  // The two cases of test_sheet_ops_cli's validity rule, counted there on the written file
  // before this repair existed: the bone's sheet 10 collapsed to its edges' midpoints, 18
  // inverted; the ellipsoid's chord 69 collapsed, 44. Each glues two hexes along two faces.
  struct Case {
    const char* file;
    bool extract;
    std::uint32_t id;
    std::size_t alone;
  };
  for (const Case& k : {Case{"bone_octree.vtk", true, 10, 18}, Case{"ellipsoid.mesh", false, 69, 44}}) {
    INFO(k.file << (k.extract ? " sheet " : " chord ") << k.id);
    const HexMesh m = published(k.file);
    const DualStructure d = compute_dual(m);
    auto op = [&](const SheetOpOptions& o) {
      return k.extract ? extract_sheet(m, d, SheetId(k.id), o) : collapse_chord(m, d, ChordId(k.id), 0, o);
    };
    SheetOpOptions o;
    o.allow_invalid = true;
    o.repair = false;
    const SheetOpResult alone = op(o);
    CHECK(quality_table(alone.mesh).inverted == k.alone);
    CHECK(alone.invalid_hexes == k.alone);
    o.repair = true;
    const SheetOpResult left = op(o);
    CHECK(left.invalid_hexes == quality_table(left.mesh).invalid());
    CHECK(left.invalid_hexes > 0);
    CHECK(left.invalid_hexes <= alone.invalid_hexes);
    CHECK(left.repaired_hexes == alone.invalid_hexes - left.invalid_hexes);
    // The doublet it names: two hexes sharing two faces.
    REQUIRE(left.doublet.find("a doublet") != std::string::npos);
    unsigned a = 0, b = 0;
    REQUIRE(std::sscanf(left.doublet.c_str(), "hexes %u and %u", &a, &b) == 2);
    CHECK(shared_faces(left.mesh, HexId(a), HexId(b)) == 2);
    try {
      (void)op(SheetOpOptions{});
      FAIL("not refused");
    } catch (const SheetOpError& e) {
      CHECK(e.reason() == SheetOpError::Reason::InvalidHexes);
      CHECK(std::string(e.what()).find(left.doublet) != std::string::npos);
    }
  }
}
