// The pillowing baseline: counts derived by hand, and random boxes through the dual/ checks.
#include "refine_fixtures.hpp"

#include <random>

using namespace rfx;

namespace {

RefineResult pillowed(GridDims d, const char* region, Method m) {
  RefineOptions o;
  o.regions = specs({region});
  o.method = m;
  return refine_grid(box_grid(d, {double(d[0]), double(d[1]), double(d[2])}), o);
}

}  // namespace

TEST_CASE("pillowing baseline: hand counts", "[refine][pillow]") {
  // One cell, the whole grid: each axis a lone layer with both faces on the boundary, its
  // low face pillowed at half the thickness: 1 -> 2 -> 4 -> 8 cubes.
  const RefineResult one = pillowed({1, 1, 1}, "box:0-0,0-0,0-0", Method::Pillow1);
  CHECK(one.mesh.n_hexes() == 8);
  CHECK(one.iterations[1].quality.min == Approx(1.0));
  // 2x2x2, all of it: each axis one pair, pillowed on its two boundary faces along the
  // axis (each layer split in two): 8 x 8 = 64 cubes.
  CHECK(pillowed({2, 2, 2}, "box:0-1,0-1,0-1", Method::Pillow1).mesh.n_hexes() == 64);
  // 4x1x1, cells 0-1: x: the pair pillowed on x = 0 and x = 2: cells 0, 1 in two each, 6
  // hexes. y: the lone layer grown by one cell along x (cells 0-2, 5 hexes) pillowed on
  // its low y faces (5) and on cell 2's face x = 3 (1): 12. z: that set (11 hexes) on its
  // low z faces (11) and the face x = 3 (1): 24.
  CHECK(pillowed({4, 1, 1}, "box:0-1,0-0,0-0", Method::Pillow1).mesh.n_hexes() == 24);
}

TEST_CASE("pillowing baseline: a hand count for an L (one concave edge)", "[refine][pillow]") {
  // 4x4x1, region L = cells x 0-3, y 0-1 and x 0-1, y 2-3 (12 cells; (2-3, 2-3) left out,
  // the concave edge at x = y = 2). Layers pair from 0 along x and y (every cell
  // paired), z is one lone layer. 16 hexes, then (pillowed faces = new hexes):
  //   x 0-1: footprint y 0-3 (grown: all), set 8 cells; faces x = 0 (4) and x = 2 (4): +8 = 24
  //   x 2-3: footprint y 0-1 grown to y 0-2, set 6 cells; faces x = 2 (3), y = 3 (2),
  //          x = 4 (3): +8 = 32 (cell (2,2) now 3 hexes, (3,2) 3, (2,0) (2,1) (3,0) (3,1) 2)
  //   y 0-1: footprint x 0-3, set 16 hexes; faces y = 0 (8) and y = 2 (8): +16 = 48
  //   y 2-3: footprint x 0-1 grown to x 0-2, set 12 hexes (cells (0-1, 2-3): 8, (2,2): 3,
  //          (2,3): 1); faces y = 4 (4 + 1), y = 2 (2 + 2 + 2), x = 3 ((2,2): 2, (2,3): 1):
  //          +14 = 62 (per cell: 12 region cells x 4, (2,2) 7, (2,3) 3, (3,2) 3, (3,3) 1)
  //   z: footprint all but (3,3) (no region cell within one of it), set 61 hexes; their
  //          low z faces (61) and the faces towards (3,3) ((2,3): 1, (3,2): only its y
  //          pillow hex, 1): +63 = 125.
  // Every region cell: 4 x 2 = 8 hexes; closure adds nothing (the L stays an L).
  const RefineResult r = refine_grid(box_grid({4, 4, 1}, {4.0, 4.0, 1.0}), [] {
    RefineOptions o;
    o.regions = specs({"box:0-3,0-1,0-0", "box:0-1,2-3,0-0"});
    o.method = Method::Pillow1;
    return o;
  }());
  CHECK(r.mesh.n_hexes() == 125);
  CHECK(r.iterations[1].closure.refined == 12);
  CHECK(r.iterations[1].plan.refined_hexes == 5);  // pillows
  const auto src = r.mesh.hex_attributes().get<std::int32_t>("source_cell");
  std::vector<int> children(16, 0);
  for (std::uint32_t h = 0; h < r.mesh.n_hexes(); ++h) ++children[static_cast<std::size_t>(src[h])];
  // Cell x + 4 y: the footprint cells doubled by z, (3,2) and (2,3) one more each.
  const std::vector<int> expect = {8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 14, 7, 8, 8, 7, 1};
  CHECK(children == expect);
}

TEST_CASE("pillowing baseline: random boxes, one and two transition layers, pass the checks", "[refine][pillow][property]") {
  std::mt19937 rng(5);
  for (int t = 0; t < 40; ++t) {
    const RandomBox rb = random_box(rng, 8);
    const GridDims d = rb.dims;
    const std::string& box = rb.spec;
    const Method m = t % 2 ? Method::Pillow2 : Method::Pillow1;
    INFO(d[0] << "x" << d[1] << "x" << d[2] << " " << box << " " << method_name(m));
    const RefineResult r = pillowed(d, box.c_str(), m);  // the dual/ checks run inside
    CHECK(total_volume(r.mesh) == Approx(d[0] * d[1] * d[2]).epsilon(1e-12));
    CHECK(r.iterations[1].quality.invalid() == 0);  // core's validity: no inverted, no flat hex
    CHECK(quality_table(scaled_jacobians(r.mesh)).invalid() == 0);
  }
}

TEST_CASE("pillowing a cell set: every region cell into 8, boxes as zone by zone, a set not pair-closed refused", "[refine][pillow]") {
  const GridDims d{6, 5, 4};
  const LatticeMesh lm = start_refinement(box_grid(d, {6.0, 5.0, 4.0}));
  const CellBox box{{1, 1, 0}, {4, 2, 1}};  // 4 x 2 x 2, on the low z boundary
  std::vector<char> region(lm.mesh.n_hexes(), 0);
  std::size_t n_region = 0;
  for (std::uint32_t h = 0; h < region.size(); ++h)
    if (box.contains(lm.cell[h])) region[h] = 1, ++n_region;
  REQUIRE(n_region == 16);
  std::size_t pillows_set = 0, pillows_box = 0;
  const LatticeMesh by_set = refine_by_pillowing(lm, region, 1, 1, pillows_set);
  const CellBox zones[] = {box};
  const LatticeMesh by_box = refine_by_pillowing(lm, zones, 1, 1, pillows_box);
  // One pillow per pair of layers and axis: 2 along x, 1 along y, 1 along z.
  CHECK(pillows_set == 4);
  CHECK(pillows_box == pillows_set);
  CHECK(by_set.mesh.n_hexes() == by_box.mesh.n_hexes());
  // Each region cell holds 8 hexes of an eighth of its volume (unit cells: cubes of 1/8).
  const auto src = by_set.mesh.hex_attributes().get<std::int32_t>("source_cell");
  std::vector<int> children(lm.mesh.n_hexes(), 0);
  for (std::uint32_t h = 0; h < by_set.mesh.n_hexes(); ++h) {
    ++children[static_cast<std::size_t>(src[h])];
    if (region[static_cast<std::size_t>(src[h])])
      CHECK(scaled_jacobian(by_set.mesh.hex_points(HexId(h))) == Approx(1.0));
  }
  for (std::uint32_t h = 0; h < region.size(); ++h)
    if (region[h]) CHECK(children[h] == 8);
  CHECK(total_volume(by_set.mesh) == Approx(120.0).epsilon(1e-12));
  // A lone layer inside the domain has no partner along x: refused.
  std::vector<char> odd(lm.mesh.n_hexes(), 0);
  for (std::uint32_t h = 0; h < odd.size(); ++h) {
    const Cell& c = lm.cell[h];
    odd[h] = c[0] >= 1 && c[0] <= 3 && c[1] >= 1 && c[1] <= 2 && c[2] <= 1;  // 3 layers along x
  }
  std::size_t unused = 0;
  CHECK_THROWS_WITH(refine_by_pillowing(lm, odd, 1, 1, unused), Catch::Contains("not pair-closed along x"));
}

namespace {

#ifdef HEXDUAL_TEST_SANITIZED
constexpr int kUnions = 24;  // sanitizer builds run a fraction of the random cases (speed)
#else
constexpr int kUnions = 120;
#endif

/// A random union of 2-4 boxes on a grid of d cells: kind 0 boxes anywhere; 1 an L (a box
/// minus a block at one of its edges: a concave edge); 2 a T (a box with a narrower one on
/// a side: two concave edges); 3 a box minus a block at a corner (three concave edges
/// meeting in a concave corner). Kinds 1-3 need 2 cells along each axis (d >= 2); m is
/// then in (lo, hi].
std::vector<std::string> random_union(std::mt19937& rng, const GridDims& d, int kind) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  std::vector<std::string> out;
  if (kind == 0) {
    const int n = pick(2, 4);
    for (int i = 0; i < n; ++i) {
      Cell lo{}, hi{};
      for (int a = 0; a < 3; ++a) {
        lo[a] = pick(0, d[a] - 1);
        hi[a] = pick(lo[a], std::min(d[a] - 1, lo[a] + 4));
      }
      out.push_back(box_text(lo, hi));
    }
    return out;
  }
  // The big box [lo, hi] and the split m (lo < m <= hi): the block removed is c >= m
  // along the chosen axes.
  // Along an axis of 4 or more cells, in 3 of 4 regions the parts are whole layer pairs
  // (even lo, even part sizes), so closure keeps the notch; else anywhere (closure may fill it).
  Cell lo{}, hi{}, m{};
  const bool aligned = pick(0, 3) != 0;
  for (int a = 0; a < 3; ++a) {
    const auto A = static_cast<std::size_t>(a);
    if (aligned && d[A] >= 4) {
      const int pairs = d[A] / 2;
      const int l = pick(0, pairs - 2), h = pick(l + 1, pairs - 1);
      lo[A] = 2 * l;
      m[A] = 2 * pick(l + 1, h);
      hi[A] = 2 * h + 1;
    } else {
      lo[A] = pick(0, d[A] - 2);
      hi[A] = pick(lo[A] + 1, d[A] - 1);
      m[A] = pick(lo[A] + 1, hi[A]);
    }
  }
  const int a = pick(0, 2), b = (a + 1 + pick(0, 1)) % 3, c = 3 - a - b;
  const auto A = static_cast<std::size_t>(a), B = static_cast<std::size_t>(b);
  if (kind == 1) {  // L: {c_a < m_a} and {c_a >= m_a, c_b < m_b}
    Cell h1 = hi, l2 = lo, h2 = hi;
    h1[A] = m[A] - 1;
    l2[A] = m[A];
    h2[B] = m[B] - 1;
    out = {box_text(lo, h1), box_text(l2, h2)};
  } else if (kind == 2) {  // T: the box {c_b < m_b}, and on its side a part of it along a
    Cell h1 = hi, l2 = lo, h2 = hi;
    h1[B] = m[B] - 1;
    l2[B] = m[B];
    l2[A] = pick(lo[A], hi[A]);
    h2[A] = pick(l2[A], hi[A]);
    out = {box_text(lo, h1), box_text(l2, h2)};
  } else {  // the box minus its corner block {c >= m}: three boxes
    const auto C = static_cast<std::size_t>(c);
    Cell h1 = hi, l2 = lo, h2 = hi, l3 = lo, h3 = hi;
    h1[A] = m[A] - 1;
    l2[A] = m[A], h2[B] = m[B] - 1;
    l3[A] = m[A], l3[B] = m[B], h3[C] = m[C] - 1;
    out = {box_text(lo, h1), box_text(l2, h2), box_text(l3, h3)};
  }
  return out;
}

}  // namespace

TEST_CASE("pillowing unions of boxes: concave edges and corners kept, every region cell into 8, the checks pass",
          "[refine][pillow][property]") {
  std::mt19937 rng(11);
  int concave_kept = 0, fallbacks = 0;
  for (int t = 0; t < kUnions; ++t) {
    auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    const int kind = t % 4;
    const GridDims d{pick(2, 10), pick(2, 10), pick(2, 10)};
    const std::vector<std::string> boxes = random_union(rng, d, kind);
    const Method m = (t / 4) % 2 ? Method::Pillow2 : Method::Pillow1;
    std::string text;
    for (const std::string& b : boxes) text += " " + b;
    INFO(d[0] << "x" << d[1] << "x" << d[2] << text << " " << method_name(m));
    RefineOptions o;
    for (const std::string& b : boxes) o.regions.push_back(parse_region(b));
    o.method = m;
    const HexMesh grid = box_grid(d, {double(d[0]), double(d[1]), double(d[2])});
    // The region after closure, computed here from the same marking.
    const LatticeMesh lm = start_refinement(grid);
    const std::vector<char> marked = mark_region(lm, o.regions);
    ClosureReport cr;
    const std::vector<char> region = close_for_pillowing(lm, marked, true, cr);
    const RefineResult r = refine_grid(grid, o);  // the dual/ checks run inside (a failure throws)
    CHECK(r.iterations[1].check.conforming);
    CHECK(r.iterations[1].check.dangling_chords == 0);
    CHECK(r.iterations[1].quality.invalid() == 0);  // core's validity: no inverted, no flat hex
    CHECK(quality_table(scaled_jacobians(r.mesh)).invalid() == 0);
    CHECK(total_volume(r.mesh) == Approx(double(d[0]) * d[1] * d[2]).epsilon(1e-9));
    // refine_grid falls back to closure's boxes when the cell set fails the checks.
    const auto& steps = r.iterations[1].closure.steps;
    const bool fell_back = !steps.empty() && steps.back().rule == "box";
    if (fell_back) {
      ++fallbacks;
      UNSCOPED_INFO("case " << t << " (" << d[0] << "x" << d[1] << "x" << d[2] << text << " " << method_name(m)
                                 << ") fell back: " << steps.back().detail);
      continue;
    }
    CHECK(r.iterations[1].closure.refined == cr.refined);
    std::vector<std::size_t> children(lm.mesh.n_hexes(), 0);
    const auto src = r.mesh.hex_attributes().get<std::int32_t>("source_cell");
    for (std::uint32_t h = 0; h < r.mesh.n_hexes(); ++h) ++children[static_cast<std::size_t>(src[h])];
    std::size_t bad = 0, n_region = 0, bbox_lo[3] = {99, 99, 99}, bbox_hi[3] = {0, 0, 0};
    for (std::uint32_t h = 0; h < region.size(); ++h) {
      if (marked[h] && !region[h]) ++bad;  // closure only adds
      if (!region[h]) continue;
      ++n_region;
      if (children[h] != 8) ++bad;
      for (int a = 0; a < 3; ++a) {
        const auto c = static_cast<std::size_t>(lm.cell[h][static_cast<std::size_t>(a)]);
        bbox_lo[a] = std::min(bbox_lo[a], c);
        bbox_hi[a] = std::max(bbox_hi[a], c);
      }
    }
    CHECK(bad == 0);
    // A concave region that stayed concave (closure did not fill its bounding box).
    if (kind != 0 &&
        n_region < (bbox_hi[0] - bbox_lo[0] + 1) * (bbox_hi[1] - bbox_lo[1] + 1) * (bbox_hi[2] - bbox_lo[2] + 1))
      ++concave_kept;
  }
  // Most L, T and corner regions keep their concave edges (those not aligned to layer
  // pairs may be filled by pairing: a notch one layer thick inside the domain).
  CHECK(concave_kept >= kUnions / 3);
  // The fallback is rare (measured: cases 5 and 21 of these 120, both inside the first
  // 24, the sanitizer builds' share; 96 and 112 too before boundary faces were given
  // their side by plane).
  CHECK(fallbacks <= kUnions / 10 + 1);
}

TEST_CASE("closure for pillowing: partner layers added per axis, an L kept, refused without closure", "[refine][pillow]") {
  const LatticeMesh lm = start_refinement(box_grid({8, 8, 8}, {8.0, 8.0, 8.0}));
  // Cells x 1-3: pairing from 0 adds layer 0, from 1 adds layer 4; 4 cells either way
  // (2 x 2 along y, z), the tie goes to 0.
  const std::vector<char> odd = mark_region(lm, specs({"box:1-3,0-1,0-1"}));
  ClosureReport cr;
  const std::vector<char> closed = close_for_pillowing(lm, odd, true, cr);
  CHECK(cr.marked == 12);
  CHECK(cr.refined == 16);
  REQUIRE(cr.steps.size() == 1);
  CHECK(cr.steps[0].rule == "pairing");
  CHECK(cr.steps[0].added == 4);
  CHECK(closed[lm.hex_at({0, 1, 1}).idx()]);
  CHECK_FALSE(closed[lm.hex_at({4, 1, 1}).idx()]);
  CHECK_THROWS_WITH(close_for_pillowing(lm, odd, false, cr),
                    Catch::Contains("cell 1,0,0 has no partner layer along x"));
  // An L of whole layer pairs (0-3 x 0-3 x 0-1 minus 2-3 x 2-3 x 0-1) needs nothing: 24
  // cells, not the 32 of its bounding box.
  const std::vector<char> ell = mark_region(lm, specs({"box:0-3,0-1,0-1", "box:0-1,2-3,0-1"}));
  const std::vector<char> ell_closed = close_for_pillowing(lm, ell, false, cr);
  CHECK(cr.refined == 24);
  CHECK(cr.steps.empty());
  CHECK(ell_closed == ell);
  // At the domain boundary a lone layer needs no partner: x 0-2 pairs from 1 (0 alone).
  (void)close_for_pillowing(lm, mark_region(lm, specs({"box:0-2,0-1,0-1"})), false, cr);
  CHECK(cr.refined == 12);
}
