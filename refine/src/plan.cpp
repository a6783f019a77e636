// Planning: the new sheets of each zone, family by family, marked as split edges, and
// from them every hex's split mask (plan.hpp gives the rule).
//
// Edges are marked in one array over the mesh's edge ids, each with its owner (zone and
// family), so that an edge split by two families is found where it happens. Only the
// transition shell is marked: the URZ's own edges are all split by definition, and only
// its surface edges are needed by the hexes around it. So planning costs time in the
// surface of the URZ, not its volume, and trying the six family orders is cheap.
#include <algorithm>
#include <cstring>
#include <limits>
#include <optional>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>

#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/refine/plan.hpp"

#include "box_zone.hpp"
#include "concave.hpp"
#include "marker.hpp"

namespace hexdual::refine {

const templates::PlacementTable& refinement_table() {
  static const templates::PlacementTable table(templates::default_library(), "2-refinement");
  return table;
}

const templates::Placement* RefinementPlan::placement(HexId h) const {
  const EdgeMask m = mask[h.idx()];
  return m == 0 ? nullptr : refinement_table().find(m);
}

std::string_view rule_name(PlanRule rule) {
  switch (rule) {
    case PlanRule::Template: return "template";
    case PlanRule::TwoFamilies: return "two families";
    case PlanRule::Dangling: return "dangling";
    case PlanRule::Pairing: return "pairing";
    case PlanRule::Concave: return "concave";
  }
  return "?";
}

std::string order_name(const std::array<int, 3>& order) {
  std::string s;
  for (int a : order) s += "xyz"[a];
  return s;
}

std::array<int, 3> parse_order(const std::string& text) {
  std::array<int, 3> o{};
  bool seen[3] = {false, false, false};
  if (text.size() != 3) throw Error("order '" + text + "': expected a permutation of x, y, z such as xyz or zxy");
  for (int i = 0; i < 3; ++i) {
    const char c = text[static_cast<std::size_t>(i)];
    if (c < 'x' || c > 'z' || seen[c - 'x'])
      throw Error("order '" + text + "': expected a permutation of x, y, z such as xyz or zxy");
    seen[c - 'x'] = true;
    o[static_cast<std::size_t>(i)] = c - 'x';
  }
  return o;
}

namespace {

using impl::cell_str;
using impl::GlobalMarks;
using impl::kAxisName;
using impl::Marker;
using impl::NearMarks;
using impl::near_of;
using impl::plan_zone;
using impl::ZoneNear;
using impl::ZoneResult;

/// The lowest scaled Jacobian of the templates placed in the shell's hexes (their
/// geometry: on a sheared or flat cell it is lower than on the unit cube). A placement's
/// quality depends only on the mask and the hex's shape (its corners relative to corner
/// 0), so the values are kept per (mask, shape): on a grid of equal cells each mask is
/// placed once.
class PlacedQuality {
 public:
  explicit PlacedQuality(const LatticeMesh& lm) : lm_(lm) {}
  /// From now on the shapes of the cells of `box` (a zone's near box, all lattice cells)
  /// are found once and kept per cell: the zone's six trial shells and its final one lie
  /// there, and finding a shape (8 corner points, compared or hashed) costs more than the
  /// rest of the lookup.
  void start_zone(const CellBox& box) {
    if (box == box_ && !cell_shape_.empty()) return;  // (the final marking of the zone last tried)
    box_ = box;
    cell_shape_.assign(static_cast<std::size_t>(box.volume()), kUnknown);
  }
  double operator()(const std::vector<std::pair<std::uint32_t, EdgeMask>>& shell) {
    const auto& table = refinement_table();
    double q = 1;
    for (const auto& [h, m] : shell) {
      const templates::Placement* p = table.find(m);
      if (!p) continue;
      const std::uint32_t shape = shape_of(HexId(h));
      // Neighbouring hexes of a grid mostly have the same shape: the values of the last
      // shape are kept per mask, so those hexes need no hash lookup.
      if (shape != last_shape_) {
        last_shape_ = shape;
        ++generation_;
      }
      if (last_gen_[m] == generation_) {
        q = std::min(q, last_value_[m]);
        continue;
      }
      const std::uint64_t key = (std::uint64_t{shape} << 16) | m;
      auto it = memo_.find(key);
      if (it == memo_.end()) it = memo_.emplace(key, impl::placed_quality(lm_.mesh.hex_points(HexId(h)), *p)).first;
      last_gen_[m] = generation_;
      last_value_[m] = it->second;
      q = std::min(q, it->second);
    }
    return q;
  }

 private:
  using Shape = std::array<Vec3, 7>;  // corners 1..7 relative to corner 0
  struct ShapeHash {
    std::size_t operator()(const Shape& s) const {
      std::uint64_t h = 0;
      for (const Vec3& v : s)
        for (int a = 0; a < 3; ++a) {
          std::uint64_t bits = 0;
          const double x = v[a];
          std::memcpy(&bits, &x, sizeof bits);
          h = (h ^ bits) * 0x9e3779b97f4a7c15ull;
        }
      return static_cast<std::size_t>(h ^ (h >> 29));
    }
  };
  static constexpr std::uint32_t kUnknown = std::numeric_limits<std::uint32_t>::max();

  /// The id of hex h's shape (equal ids: equal shapes, exactly).
  std::uint32_t shape_of(HexId h) {
    std::uint32_t* slot = nullptr;
    const Cell& c = lm_.cell[h.idx()];
    if (c[0] != kNoCell && box_.contains(c)) {
      slot = &cell_shape_[box_.offset(c)];
      if (*slot != kUnknown) return *slot;
    }
    const HexPoints hp = lm_.mesh.hex_points(h);
    Shape s{};
    for (std::size_t k = 1; k < 8; ++k) s[k - 1] = hp[k] - hp[0];
    std::uint32_t id = last_found_;
    if (id == kUnknown || s != last_found_shape_) {
      id = shape_ids_.try_emplace(s, static_cast<std::uint32_t>(shape_ids_.size())).first->second;
      last_found_ = id;
      last_found_shape_ = s;
    }
    if (slot) *slot = id;
    return id;
  }

  const LatticeMesh& lm_;
  std::unordered_map<Shape, std::uint32_t, ShapeHash> shape_ids_;
  std::uint32_t last_found_ = kUnknown;  // the shape last looked up in shape_ids_
  Shape last_found_shape_{};
  CellBox box_;                         // the cells whose shape ids are kept
  std::vector<std::uint32_t> cell_shape_;
  std::unordered_map<std::uint64_t, double> memo_;  // (shape id, mask) -> minimum scaled Jacobian
  std::uint32_t last_shape_ = kUnknown;
  std::uint32_t generation_ = 1;  // last_value_[m] holds (mask m, last_shape_) when last_gen_[m] is this
  std::vector<std::uint32_t> last_gen_ = std::vector<std::uint32_t>(std::size_t{1} << hex::kEdges, 0);
  std::vector<double> last_value_ = std::vector<double>(std::size_t{1} << hex::kEdges, 0.0);
};

using impl::kOrders;

}  // namespace

RefinementPlan plan_refinement(const LatticeMesh& lm, std::span<const CellBox> zones, const PlanOptions& options) {
  return plan_refinement(lm, zones, {}, options);
}

namespace {

/// Every box zone lies in the domain and is made of cells of the finest lattice (Error
/// naming the zone and the cell otherwise).
void check_box_zones(const LatticeMesh& lm, std::span<const CellBox> zones) {
  const GridDims D = lm.dims();
  for (const CellBox& b : zones) {
    if (b.empty() || !(b.clipped(D) == b)) throw Error("plan: zone " + b.str() + " is outside the domain");
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
      for (int j = b.lo[1]; j <= b.hi[1]; ++j)
        for (int i = b.lo[0]; i <= b.hi[0]; ++i)
          if (!lm.hex_at({i, j, k}).is_valid())
            throw Error("plan: zone " + b.str() + " holds cell " + cell_str({i, j, k}) + ", not a cell of the finest lattice");
  }
}

/// Each box zone's family order and the orders it tried (Zone::tried).
struct BoxOrders {
  std::vector<std::array<int, 3>> chosen;
  std::vector<std::vector<Zone::Tried>> tried;
};

/// The family order of every box zone, each on its own (zones do not interact: closure
/// keeps their transition zones apart): options.order, else of the six orders the fewest
/// hexes, then the best minimum quality of the templates as placed in the zone's
/// transition hexes (computed only for the orders that tie), then the first. A trial marks
/// by lattice position (NearMarks) when the zone's neighbourhood is all lattice cells, else
/// on the plan's own marker, unreported and undone, while it holds no marks yet (a second
/// marker would cost three more arrays over the mesh's edges, vertices and hexes).
/// Postcondition: mk holds no mark and reports conflicts to `conflicts` again.
BoxOrders choose_box_orders(const LatticeMesh& lm, std::span<const CellBox> zones, const std::vector<ZoneNear>& near,
                            const PlanOptions& options, Marker& mk, PlacedQuality& placed_quality,
                            std::vector<PlanProblem>* conflicts) {
  BoxOrders out;
  out.chosen.resize(zones.size());
  out.tried.resize(zones.size());
  mk.report_conflicts_to(nullptr);
  GlobalMarks global{mk};
  for (std::size_t zi = 0; zi < zones.size(); ++zi) {
    if (options.order) {
      out.chosen[zi] = *options.order;
      continue;
    }
    std::vector<ZoneResult> results;
    std::size_t best_hexes = std::numeric_limits<std::size_t>::max();
    std::optional<NearMarks> local;
    if (near[zi].all_lattice) local.emplace(near[zi].box);
    placed_quality.start_zone(near[zi].all_lattice ? near[zi].box : CellBox{});
    for (const auto& o : kOrders) {
      if (local) {
        results.push_back(plan_zone(lm, zones[zi], near[zi], zi, o, mk, *local));
        local->clear();
      } else {
        const std::size_t mark0 = mk.n_touched();
        results.push_back(plan_zone(lm, zones[zi], near[zi], zi, o, mk, global));
        mk.unmark(mark0);
      }
      best_hexes = std::min(best_hexes, results.back().hexes);
    }
    double best_q = -std::numeric_limits<double>::infinity();
    out.chosen[zi] = kOrders[0];
    for (std::size_t k = 0; k < kOrders.size(); ++k) {
      ZoneResult& r = results[k];
      if (r.hexes == best_hexes && best_hexes != std::numeric_limits<std::size_t>::max()) {
        r.min_quality = std::min(r.min_quality, placed_quality(r.shell));
        if (r.min_quality > best_q + 1e-12) {
          best_q = r.min_quality;
          out.chosen[zi] = kOrders[k];
        }
      }
      out.tried[zi].push_back({kOrders[k], r.hexes, r.min_quality});
    }
  }
  mk.report_conflicts_to(conflicts);
  return out;
}

/// The box zones marked with their orders in the plan's marker: plan.zones (each with its
/// templates' minimum quality as placed and the orders it tried), a pairing problem per
/// family an odd interior box cannot pair, and the zones' transition hexes (every hex
/// outside a URZ holding an edge its zone split), returned.
std::vector<std::uint32_t> plan_box_zones(const LatticeMesh& lm, std::span<const CellBox> zones,
                                          const std::vector<ZoneNear>& near, BoxOrders& orders, Marker& mk,
                                          PlacedQuality& placed_quality, RefinementPlan& plan) {
  const GridDims D = plan.dims;
  std::vector<std::uint32_t> shells;
  GlobalMarks global{mk};
  for (std::size_t zi = 0; zi < zones.size(); ++zi) {
    ZoneResult r = plan_zone(lm, zones[zi], near[zi], zi, orders.chosen[zi], mk, global);
    placed_quality.start_zone(near[zi].all_lattice ? near[zi].box : CellBox{});
    r.zone.min_template_quality = std::min(r.zone.min_template_quality, placed_quality(r.shell));
    for (const auto& [h, m] : r.shell) shells.push_back(h);
    r.zone.tried = std::move(orders.tried[zi]);
    if (!r.pairing_ok) {
      for (const SheetFamily& f : r.zone.families) {
        const int n = static_cast<int>(f.pieces.size());
        if (n % 2 == 1 && zones[zi].lo[f.axis] > 0 && zones[zi].hi[f.axis] + 1 < D[f.axis])
          plan.conflicts.push_back(PlanProblem{
              PlanRule::Pairing,
              zi,
              {zones[zi].lo, zones[zi].hi},
              "zone " + zones[zi].str() + ", family " + kAxisName[f.axis],
              std::to_string(n) + " pieces and no end on the domain boundary: an odd cycle in the pairing graph"});
      }
    }
    plan.zones.push_back(std::move(r.zone));
  }
  return shells;
}

/// The concave zones after the boxes (concave.hpp; zone indices from `first_zone` on):
/// family e, the concave edges' axis, first: of the two orders that allow, the one with
/// fewer hexes, then the better template quality (a notch: of the six; options.order if
/// given). Appends to the plan their zones, their blocks and a plan problem per refusal.
/// Returns the edges the search around three-concave templates set.
std::unordered_set<std::uint32_t> plan_concave_zones(const LatticeMesh& lm, std::size_t first_zone,
                                                     std::span<const ConcaveRegion> concave, const PlanOptions& options,
                                                     Marker& mk, RefinementPlan& plan) {
  std::unordered_set<std::uint32_t> forced;
  std::uint32_t next_edge = 0;
  for (std::size_t ci = 0; ci < concave.size(); ++ci) {
    const ConcaveRegion& reg = concave[ci];
    const std::size_t zi = first_zone + ci;
    const int e = reg.axis, a = (e + 1) % 3, b = (e + 2) % 3;
    std::vector<std::array<int, 3>> orders{{e, std::min(a, b), std::max(a, b)}, {e, std::max(a, b), std::min(a, b)}};
    if (e < 0) orders.assign(kOrders.begin(), kOrders.end());  // a notch: any order
    if (options.order) orders = {*options.order};
    std::array<int, 3> best = orders.front();
    std::vector<Zone::Tried> tried_here;
    impl::NotchCache notch;  // a notch's order-independent work, done once for all orders
    if (orders.size() > 1) {
      Marker trial(lm, nullptr);
      std::size_t best_hexes = std::numeric_limits<std::size_t>::max();
      double best_q = -1;
      for (const auto& o : orders) {
        const std::size_t mark0 = trial.n_touched();
        const impl::ConcavePlan r = impl::plan_concave_zone(lm, reg, zi, o, trial, next_edge, &notch);
        trial.unmark(mark0);
        tried_here.push_back({o, r.hexes, r.min_quality});
        if (r.hexes < best_hexes || (r.hexes == best_hexes && r.min_quality > best_q + 1e-12)) {
          best_hexes = r.hexes;
          best_q = r.min_quality;
          best = o;
        }
      }
    }
    impl::ConcavePlan r = impl::plan_concave_zone(lm, reg, zi, best, mk, next_edge, &notch);
    next_edge += static_cast<std::uint32_t>(r.zone.concave_edges);
    r.zone.tried = std::move(tried_here);
    if (r.refusal)
      plan.conflicts.push_back(PlanProblem{PlanRule::Concave, zi, r.refusal->cells(),
                                           "concave zone " + std::to_string(zi), impl::describe(*r.refusal)});
    for (BlockPlacement& bp : r.blocks) {
      bp.zone = zi;
      plan.blocks.push_back(std::move(bp));
    }
    forced.insert(r.forced_edges.begin(), r.forced_edges.end());
    plan.zones.push_back(std::move(r.zone));
  }
  return forced;
}

/// The blocks' bookkeeping (plan.block_of, plan.block_uses), and the conflicts that are
/// theirs dropped: two families meet inside the blocks (that is why they are there), so
/// those edges are the template's business (or the search's: `forced`), not conflicts; an
/// edge on a hex outside the blocks stays one.
void index_blocks(const LatticeMesh& lm, const Marker& mk, const std::unordered_set<std::uint32_t>& forced,
                  RefinementPlan& plan) {
  if (plan.blocks.empty()) return;
  plan.block_of.assign(lm.mesh.n_hexes(), -1);
  plan.block_uses.assign(templates::block_library().size(), 0);
  for (std::size_t bi = 0; bi < plan.blocks.size(); ++bi) {
    for (std::uint32_t h : plan.blocks[bi].hexes) plan.block_of[h] = static_cast<std::int32_t>(bi);
    ++plan.block_uses[plan.blocks[bi].library_index];
  }
  std::vector<char> drop(plan.conflicts.size(), 0);
  for (const auto& [index, edge] : mk.conflict_edges()) {
    if (forced.count(edge)) {
      drop[index] = 1;  // the search around a three-concave template decided it
      continue;
    }
    const auto ev = lm.mesh.edge_vertices(EdgeId(edge));
    bool outside = false;
    for (std::uint32_t hh : lm.mesh.vertex_hexes(ev[0])) {
      if (plan.block_of[hh] >= 0) continue;
      for (int le = 0; le < hex::kEdges && !outside; ++le)
        if (lm.mesh.edge(HexId(hh), le).idx() == edge) outside = true;
    }
    if (!outside) drop[index] = 1;
  }
  std::vector<PlanProblem> kept;
  for (std::size_t i = 0; i < plan.conflicts.size(); ++i)
    if (!drop[i]) kept.push_back(std::move(plan.conflicts[i]));
  plan.conflicts = std::move(kept);
}

/// Every hex's mask: URZ cells all 12 edges; then every hex holding a split edge, from the
/// marks of all zones together (a block's cells keep mask 0: the block replaces them).
/// Those are the box zones' shells and the hexes around the concave zones' touched edges
/// (the marks from `concave_touched` on).
void set_masks(const LatticeMesh& lm, std::span<const CellBox> zones, std::span<const ConcaveRegion> concave,
               const std::vector<std::uint32_t>& box_shells, std::size_t concave_touched, Marker& mk, RefinementPlan& plan) {
  plan.mask.assign(lm.mesh.n_hexes(), 0);
  auto fill = [&](const CellBox& b) {
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
      for (int j = b.lo[1]; j <= b.hi[1]; ++j)
        for (int i = b.lo[0]; i <= b.hi[0]; ++i) plan.mask[lm.hex_at({i, j, k}).idx()] = kAllEdges;
  };
  for (const CellBox& b : zones) fill(b);
  for (const ConcaveRegion& reg : concave)
    for (const CellBox& b : reg.parts) fill(b);
  const std::uint32_t done = mk.new_stamp();
  auto& seen = mk.hstamp();
  auto set_mask = [&](std::uint32_t hh) {
    if (seen[hh] == done || plan.mask[hh] == kAllEdges) return;
    if (!plan.block_of.empty() && plan.block_of[hh] >= 0) return;
    seen[hh] = done;
    EdgeMask m = 0;
    for (int e = 0; e < hex::kEdges; ++e)
      if (mk.split(HexId(hh), e)) m = static_cast<EdgeMask>(m | (1u << e));
    plan.mask[hh] = m;
  };
  for (std::uint32_t hh : box_shells) set_mask(hh);
  for (std::size_t t = concave_touched; t < mk.n_touched(); ++t)
    for (std::uint32_t hh : lm.mesh.vertex_hexes(mk.touched_vertex(t))) set_mask(hh);
}

/// The plan's counts from its masks and blocks: refined hexes, output hexes, uses per
/// library template.
void count_plan(RefinementPlan& plan) {
  const auto& table = refinement_table();
  plan.template_uses.assign(templates::default_library().size(), 0);
  for (std::size_t h = 0; h < plan.mask.size(); ++h) {
    const EdgeMask m = plan.mask[h];
    if (m == 0) {
      if (plan.block_of.empty() || plan.block_of[h] < 0) ++plan.output_hexes;
      else ++plan.refined_hexes;
      continue;
    }
    ++plan.refined_hexes;
    if (const templates::Placement* p = table.find(m)) {
      plan.output_hexes += p->hexes.size();
      ++plan.template_uses[p->index];
    }
  }
  for (const BlockPlacement& bp : plan.blocks) plan.output_hexes += bp.tmpl->hexes.size();
}

}  // namespace

RefinementPlan plan_refinement(const LatticeMesh& lm, std::span<const CellBox> zones,
                               std::span<const ConcaveRegion> concave, const PlanOptions& options) {
  RefinementPlan plan;
  plan.resolution = lm.resolution;
  plan.dims = lm.dims();
  check_box_zones(lm, zones);
  Marker mk(lm, &plan.conflicts);
  PlacedQuality placed_quality(lm);
  std::vector<ZoneNear> near(zones.size());
  for (std::size_t zi = 0; zi < zones.size(); ++zi) near[zi] = near_of(lm, zones[zi]);
  BoxOrders orders = choose_box_orders(lm, zones, near, options, mk, placed_quality, &plan.conflicts);
  const std::vector<std::uint32_t> box_shells = plan_box_zones(lm, zones, near, orders, mk, placed_quality, plan);
  const std::size_t concave_touched = mk.n_touched();  // the concave zones' marks start here
  const std::unordered_set<std::uint32_t> forced = plan_concave_zones(lm, zones.size(), concave, options, mk, plan);
  index_blocks(lm, mk, forced, plan);
  set_masks(lm, zones, concave, box_shells, concave_touched, mk, plan);
  count_plan(plan);
  return plan;
}

std::vector<PlanProblem> validate_plan(const LatticeMesh& lm, const RefinementPlan& plan) {
  std::vector<PlanProblem> out = plan.conflicts;
  const auto& table = refinement_table();
  std::size_t unfillable = 0;
  for (std::size_t h = 0; h < plan.mask.size(); ++h) {
    const EdgeMask m = plan.mask[h];
    if (m == 0 || table.find(m)) continue;
    if (++unfillable > 20) continue;  // the first 20 are named, the rest counted
    const Cell& c = lm.cell[h];
    const bool lattice = c[0] != kNoCell;
    out.push_back(PlanProblem{
        PlanRule::Template, std::nullopt, lattice ? std::vector<Cell>{c} : std::vector<Cell>{},
        "hex " + std::to_string(h) + (lattice ? " (cell " + cell_str(c) + ")" : std::string()),
        "split mask " + templates::to_bits(templates::SplitPattern(m)) + " is filled by no library template"});
  }
  if (unfillable > 20)
    out.push_back(PlanProblem{PlanRule::Template,
                              std::nullopt,
                              {},
                              std::to_string(unfillable - 20) + " more hexes",
                              "masks filled by no library template"});
  // Every piece paired: each piece p of family f must have exactly one of its planes
  // (p, p + 1) on, and an on plane inside the domain must have pieces on both sides.
  const GridDims D = plan.dims;
  for (std::size_t zi = 0; zi < plan.zones.size(); ++zi) {
    const Zone& z = plan.zones[zi];
    for (const SheetFamily& f : z.families) {
      if (!z.parts.empty()) break;  // a concave zone: its pairing is checked as it is planned
      const int lo = z.urz.lo[f.axis];
      auto on = [&](int plane) {
        const int i = plane - lo;
        return i >= 0 && i < static_cast<int>(f.on.size()) && f.on[static_cast<std::size_t>(i)] != 0;
      };
      for (int p : f.pieces) {
        const int joins = int(on(p)) + int(on(p + 1));
        if (joins == 1) continue;
        Cell c = z.urz.lo;
        c[f.axis] = p;
        out.push_back(PlanProblem{PlanRule::Dangling,
                                  zi,
                                  {c},
                                  std::string("family ") + kAxisName[f.axis] + ", piece at plane " + std::to_string(p) +
                                      "+1/2, cell " + cell_str(c),
                                  joins == 0 ? "no row joins this piece to a partner or to the domain boundary"
                                             : "two rows claim this piece"});
      }
      for (const Row& r : f.rows) {
        const bool boundary = r.plane == 0 || r.plane == D[f.axis];
        const bool both = r.plane - 1 >= z.urz.lo[f.axis] && r.plane <= z.urz.hi[f.axis];
        if (!both && !boundary) {
          Cell c = z.urz.lo;
          c[f.axis] = std::min(std::max(r.plane, z.urz.lo[f.axis]), z.urz.hi[f.axis]);
          out.push_back(PlanProblem{
              PlanRule::Dangling,
              zi,
              {c},
              std::string("family ") + kAxisName[f.axis] + ", row " + std::to_string(r.plane) + ", cell " + cell_str(c),
              "the row lies at an end of the URZ inside the domain: its U-turn has one piece"});
        }
      }
    }
  }
  return out;
}

}  // namespace hexdual::refine
