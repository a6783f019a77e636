// The 2-refinement planner on the mesh's sheets (refine/src/dual_plan.hpp) works on the
// region and its neighbourhood only (local arrays, a worklist for the hull): its results
// checked here against the rules' definitions evaluated over the whole mesh, on random
// regions of meshes with singular edges.
#include "refine_fixtures.hpp"

#include "hexdual/dual/sheet_ops.hpp"

#include "../../refine/src/dual_plan.hpp"
#include "../curved_meshes.hpp"

using namespace rfx;
using namespace hexdual::refine::impl;

namespace {

Vec3 centroid(const HexMesh& m, std::uint32_t h) {
  Vec3 c{0, 0, 0};
  for (const Vec3& q : m.hex_points(HexId(h))) c = c + 0.125 * q;
  return c;
}

/// The meshes: a pentagon prism (valence-5 centre line), a torus (valence-3 circles), a
/// grid with a block pillowed (valence 3 and 5).
std::vector<std::pair<std::string, HexMesh>> meshes() {
  std::vector<std::pair<std::string, HexMesh>> out;
  out.emplace_back("pentagon prism", curved_meshes::polygon_prism(5, 4, 6));
  out.emplace_back("torus", curved_meshes::torus(12, 2, 2));
  const HexMesh grid = box_grid({6, 6, 6}, {6, 6, 6});
  std::vector<HexId> block;
  for (int k = 1; k < 4; ++k)
    for (int j = 2; j < 4; ++j)
      for (int i = 2; i < 5; ++i) block.push_back(HexId(static_cast<std::uint32_t>(i + 6 * (j + 6 * k))));
  out.emplace_back("pillowed grid", pillow(grid, block).mesh);
  return out;
}

/// A random ball of hexes (by centroid) around a random hex, and that hex.
std::vector<char> random_ball(const HexMesh& m, std::mt19937& rng) {
  const auto c = std::uniform_int_distribution<std::uint32_t>(0, static_cast<std::uint32_t>(m.n_hexes() - 1))(rng);
  const HexPoints p = m.hex_points(HexId(c));
  const double radius = std::uniform_real_distribution<double>(0.4, 3.0)(rng) * norm(p[1] - p[0]);
  std::vector<char> U(m.n_hexes(), 0);
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h) U[h] = norm(centroid(m, h) - centroid(m, c)) <= radius ? 1 : 0;
  U[c] = 1;
  return U;
}

}  // namespace

TEST_CASE("fill_notches: the hull by its definition, every hex of the mesh scanned until none joins", "[refine][unstructured]") {
  std::mt19937 rng(31);
  for (const auto& [name, m] : meshes()) {
    for (int trial = 0; trial < 20 / kScale; ++trial) {
      INFO(name << ", trial " << trial);
      std::vector<char> U = random_ball(m, rng);
      // The definition: any hex outside U with two or more faces on U joins, until none does.
      std::vector<char> hull = U;
      std::size_t joined = 0;
      for (bool changed = true; changed;) {
        changed = false;
        for (std::uint32_t h = 0; h < m.n_hexes(); ++h) {
          if (hull[h]) continue;
          int on = 0;
          for (int f = 0; f < 6; ++f) {
            const HexId n = m.neighbour(HexId(h), f);
            on += n.is_valid() && hull[n.idx()] ? 1 : 0;
          }
          if (on >= 2) {
            hull[h] = 1;
            ++joined;
            changed = true;
          }
        }
      }
      CHECK(fill_notches(m, U) == joined);
      CHECK(U == hull);
    }
  }
}

TEST_CASE("fill_notches from the hexes that entered a hull: the hull of the whole region", "[refine][unstructured]") {
  // Closure's rounds: U is its hull, some hexes join (a second random ball, or a few hexes
  // next to U), and only the hull around them is redone; it must be the hull read from
  // every hex of the grown region (fill_notches(m, U), checked against the definition above).
  std::mt19937 rng(33);
  std::size_t grew = 0;
  for (const auto& [name, m] : meshes()) {
    for (int trial = 0; trial < 20 / kScale; ++trial) {
      INFO(name << ", trial " << trial);
      std::vector<char> U = random_ball(m, rng);
      (void)fill_notches(m, U);
      std::vector<std::uint32_t> entered;
      if (trial % 2 == 0) {
        const std::vector<char> more = random_ball(m, rng);
        for (std::uint32_t h = 0; h < m.n_hexes(); ++h)
          if (more[h] && !U[h]) entered.push_back(h);
      } else {
        for (std::uint32_t h = 0; h < m.n_hexes() && entered.size() < 3; ++h)
          for (int f = 0; f < 6; ++f)
            if (const HexId n = m.neighbour(HexId(h), f); !U[h] && n.is_valid() && U[n.idx()] && rng() % 4 == 0) {
              entered.push_back(h);
              break;
            }
      }
      for (const std::uint32_t h : entered) U[h] = 1;
      std::vector<char> full = U;
      const std::size_t joined = fill_notches(m, full);
      CHECK(fill_notches(m, U, entered) == joined);
      CHECK(U == full);
      grew += joined > 0 ? 1 : 0;
    }
  }
  CHECK(grew > 0);  // some growth made new notches (else the case tests nothing)
  // An entered hex outside the region is refused, naming it.
  const HexMesh m = curved_meshes::polygon_prism(5, 4, 6);  // meshes()' first, alone
  std::vector<char> U(m.n_hexes(), 0);
  const std::vector<std::uint32_t> stray{3};
  CHECK_THROWS_WITH(fill_notches(m, U, stray), "fill_notches: an entered hex 3 is not in the region");
}

TEST_CASE("plan_dual: output hexes are the template sizes of the masks, masks only on and around U", "[refine][unstructured]") {
  const auto& table = refinement_table();
  std::mt19937 rng(32);
  std::size_t sound = 0;
  for (const auto& [name, m] : meshes()) {
    for (int trial = 0; trial < 20 / kScale; ++trial) {
      INFO(name << ", trial " << trial);
      std::vector<char> U = random_ball(m, rng);
      (void)fill_notches(m, U);
      const DualPlan plan = plan_dual(m, U);
      if (plan.mask.empty()) {  // the pieces do not pair: no masks
        CHECK(plan.problems.front().rule == PlanRule::Pairing);
        continue;
      }
      REQUIRE(plan.mask.size() == m.n_hexes());
      // Counted over every hex: 1 unchanged, else its template's hexes (0: none fills it,
      // which the plan then names as a problem).
      std::size_t out = 0, unfilled = 0;
      for (std::uint32_t h = 0; h < m.n_hexes(); ++h) {
        const EdgeMask k = plan.mask[h];
        if (U[h]) CHECK(k == kAllEdges);
        if (k == 0) {
          ++out;
          continue;
        }
        const templates::Placement* p = table.find(k);
        out += p ? p->hexes.size() : 0;
        unfilled += p ? 0 : 1;
        // A hex outside U with a split edge shares a vertex with U or with a hex of the
        // first transition layer, which shares one with U: within two vertex rings of U.
        bool near = false;
        for (const std::uint32_t v : m.cell(HexId(h)))
          for (const std::uint32_t x : m.vertex_hexes(VertexId(v)))
            for (const std::uint32_t w : m.cell(HexId(x)))
              for (const std::uint32_t y : m.vertex_hexes(VertexId(w))) near = near || U[y];
        CHECK(near);
      }
      CHECK(plan.output_hexes == out);
      CHECK(validate_masks(plan.mask).size() == unfilled);
      if (plan.problems.empty()) ++sound;
    }
  }
  CHECK(sound > 0);
}

namespace {

/// Everything a plan reports, for comparing two plans.
void check_same_plan(const DualPlan& kept, const DualPlan& fresh) {
  CHECK(kept.mask == fresh.mask);
  CHECK(kept.pieces == fresh.pieces);
  CHECK(kept.side_layers == fresh.side_layers);
  CHECK(kept.stacks == fresh.stacks);
  CHECK(kept.classes == fresh.classes);
  CHECK(kept.slab_hexes == fresh.slab_hexes);
  CHECK(kept.row_nodes == fresh.row_nodes);
  CHECK(kept.output_hexes == fresh.output_hexes);
  REQUIRE(kept.problems.size() == fresh.problems.size());
  for (std::size_t i = 0; i < kept.problems.size(); ++i) {
    CHECK(kept.problems[i].where == fresh.problems[i].where);
    CHECK(kept.problems[i].detail == fresh.problems[i].detail);
    CHECK(kept.problems[i].grow == fresh.problems[i].grow);
    CHECK(kept.problems[i].alternatives == fresh.problems[i].alternatives);
  }
}

}  // namespace

TEST_CASE("plan_dual: sheet joins kept while the region grows (closure's rounds) give the fresh plan", "[refine][unstructured]") {
  std::mt19937 rng(2431);
  for (const auto& [name, m] : meshes()) {
    for (int trial = 0; trial < 6 / kScale + 1; ++trial) {
      INFO(name << ", trial " << trial);
      std::vector<char> U = random_ball(m, rng);
      SheetJoins joins(m);
      // Growth as closure makes it: the hull, then random hexes next to U (not in mesh order).
      for (int round = 0; round < 4; ++round) {
        INFO("round " << round);
        (void)fill_notches(m, U);
        check_same_plan(plan_dual(m, U, {}, &joins), plan_dual(m, U));
        std::vector<std::uint32_t> next;
        for (std::uint32_t h = 0; h < m.n_hexes(); ++h)
          if (U[h])
            for (int f = 0; f < 6; ++f)
              if (const HexId n = m.neighbour(HexId(h), f); n.is_valid() && !U[n.idx()] && rng() % 3 == 0) next.push_back(n.idx());
        for (std::uint32_t x : next) U[x] = 1;
      }
      // A region that lost hexes: the joins start afresh.
      std::vector<char> smaller = random_ball(m, rng);
      check_same_plan(plan_dual(m, smaller, {}, &joins), plan_dual(m, smaller));
    }
  }
}

TEST_CASE("plan_dual: sheet joins of another mesh are refused", "[refine][unstructured]") {
  const HexMesh a = box_grid({2, 2, 2}, {2, 2, 2}), b = box_grid({3, 2, 2}, {3, 2, 2});
  SheetJoins joins(a);
  const std::vector<char> U(b.n_hexes(), 1);
  CHECK_THROWS_WITH(plan_dual(b, U, {}, &joins), Catch::Contains("sheet joins are for another mesh"));
}
