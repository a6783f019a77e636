// Internal to refine/: the split-edge bookkeeping of planning (Marker) and small helpers
// shared by the box planner (plan.cpp) and the union planner (concave.cpp).
#pragma once

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/refine/plan.hpp"

namespace hexdual::refine::impl {

inline constexpr const char* kAxisName[3] = {"x", "y", "z"};

/// The border axes of family f (the new sheets normal to axis f): the other two, ascending.
inline std::array<int, 2> border_axes(int f) {
  const int a = (f + 1) % 3, b = (f + 2) % 3;
  return {std::min(a, b), std::max(a, b)};
}

inline std::string cell_str(const Cell& c) {
  return std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]);
}

/// Minimum scaled Jacobian of each library template on the unit cube (index = library
/// index, templates::Placement::index).
inline const std::vector<double>& template_quality() {
  static const std::vector<double> q = [] {
    std::vector<double> out;
    for (const templates::Template& t : templates::default_library()) out.push_back(quality_table(t.mesh()).min);
    return out;
  }();
  return q;
}

/// Split-edge bookkeeping shared by the zones of one plan.
class Marker {
 public:
  Marker(const LatticeMesh& lm, std::vector<PlanProblem>* conflicts)
      : lm_(lm), owner_(lm.mesh.n_edges(), 0), vstamp_(lm.mesh.n_vertices(), 0), hstamp_(lm.mesh.n_hexes(), 0),
        conflicts_(conflicts) {}

  /// Where conflicting marks are reported from now on (nullptr: not reported, for trial
  /// marks that are undone).
  void report_conflicts_to(std::vector<PlanProblem>* conflicts) { conflicts_ = conflicts; }

  static std::uint32_t token(std::size_t zone, int axis) { return static_cast<std::uint32_t>(zone * 4 + static_cast<std::size_t>(axis) + 1); }

  /// Marks local edge e of hex h as split by `owner`.
  void mark(HexId h, int e, std::uint32_t owner) {
    const std::uint32_t id = lm_.mesh.edge(h, e).idx();
    std::uint32_t& o = owner_[id];
    if (o == 0) {
      o = owner;
      touched_.push_back(id);
      first_hex_.push_back(h.idx());
      first_corner_.push_back(static_cast<std::uint8_t>(hex::kEdgeCorners[e][0]));
    } else if (o != owner && conflicts_) {
      const auto ev = lm_.mesh.edge_vertices(EdgeId(id));
      conflict_edges_.emplace_back(conflicts_->size(), id);
      const Cell& c = lm_.cell[h.idx()];
      conflicts_->push_back(PlanProblem{PlanRule::TwoFamilies, zone_of(owner),
                                        c[0] == kNoCell ? std::vector<Cell>{} : std::vector<Cell>{c},
                                        "edge " + std::to_string(id) + " (vertices " + std::to_string(ev[0].idx()) +
                                            "-" + std::to_string(ev[1].idx()) + ", local edge " + std::to_string(e) +
                                            " of hex " + std::to_string(h.idx()) + where(h) + ")",
                                        "split by family " + name(o) + " and by family " + name(owner)});
    }
  }
  /// (index in the conflict list, edge id) of every conflict this marker reported.
  [[nodiscard]] const std::vector<std::pair<std::size_t, std::uint32_t>>& conflict_edges() const { return conflict_edges_; }
  /// Sets local edge e of hex h split (owned by `owner`) or not, whatever marked it before
  /// (around a three-concave template its faces and a search decide those edges).
  void force(HexId h, int e, bool split, std::uint32_t owner) {
    const std::uint32_t id = lm_.mesh.edge(h, e).idx();
    if (!split) owner_[id] = 0;
    else if (owner_[id] == 0) mark(h, e, owner);
  }
  /// The token that split local edge e of hex h, 0 if none.
  [[nodiscard]] std::uint32_t owner(HexId h, int e) const { return owner_[lm_.mesh.edge(h, e).idx()]; }
  [[nodiscard]] bool split(HexId h, int e) const { return owner(h, e) != 0; }
  /// The zone a token belongs to (token() inverted).
  static std::size_t zone_of(std::uint32_t token) { return (token - 1) / 4; }

  /// Clears every mark made since `from` (touched-list position).
  void unmark(std::size_t from) {
    for (std::size_t i = from; i < touched_.size(); ++i) owner_[touched_[i]] = 0;
    touched_.resize(from);
    first_hex_.resize(from);
    first_corner_.resize(from);
  }
  [[nodiscard]] std::size_t n_touched() const { return touched_.size(); }
  [[nodiscard]] std::uint32_t touched_hex(std::size_t i) const { return first_hex_[i]; }
  [[nodiscard]] std::uint32_t touched_edge(std::size_t i) const { return touched_[i]; }
  /// An end vertex of touched edge i (every hex holding the edge holds it).
  [[nodiscard]] VertexId touched_vertex(std::size_t i) const { return lm_.mesh.vertex(HexId(first_hex_[i]), first_corner_[i]); }

  std::uint32_t new_stamp() { return ++stamp_; }
  detail::BigVector<std::uint32_t>& vstamp() { return vstamp_; }
  detail::BigVector<std::uint32_t>& hstamp() { return hstamp_; }

  std::string where(HexId h) const {
    const Cell& c = lm_.cell[h.idx()];
    return c[0] == kNoCell ? std::string() : ", cell " + cell_str(c);
  }
  static std::string name(std::uint32_t owner) {
    const std::uint32_t t = owner - 1;
    return std::string(kAxisName[t % 4]) + " of zone " + std::to_string(t / 4);
  }

 private:
  const LatticeMesh& lm_;
  // Per mesh entity, so allocated with huge pages (first touches of fresh 4 KiB pages
  // cost as much as the planning itself on a virtual machine).
  detail::BigVector<std::uint32_t> owner_;
  std::vector<std::uint32_t> touched_;
  std::vector<std::uint32_t> first_hex_;      // a hex holding each touched edge
  std::vector<std::uint8_t> first_corner_;    // and the corner of that hex at one of its ends
  detail::BigVector<std::uint32_t> vstamp_, hstamp_;
  std::uint32_t stamp_ = 0;
  std::vector<PlanProblem>* conflicts_;
  std::vector<std::pair<std::size_t, std::uint32_t>> conflict_edges_;
};

}  // namespace hexdual::refine::impl
