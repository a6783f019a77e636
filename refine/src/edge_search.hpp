// Internal to refine/: the edge search around three-concave templates and arms
// (concave_notch.cpp): the split edges near the blocks that let one-hex templates fill
// every hex there, with the blocks' faces fixed.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

#include "hexdual/refine/lattice.hpp"

#include "marker.hpp"

namespace hexdual::refine::impl {

/// Search for the split edges around three-concave templates: every hex outside U and the
/// blocks within three cells of a block must get a mask a one-hex template fills (or 0),
/// with the blocks' outer edges as the template splits them and U's edges split; the
/// edges within three cells start as planned and are flipped only where needed
/// (depth-first, the planned value tried first). solve returns false when no assignment
/// is found within the node budget; on success each() gives the values.
///
/// The structure (the hexes' edge slots, which slots are variables, in what order, and
/// the planned values) is built once per zone and order; solve is then called once per
/// tripod orientation with that orientation's fixed edges. Each hex keeps its state (per
/// edge: unknown, known not split, known split, as one base-3 number), updated as the
/// search sets and clears a slot, so a consistency test is one lookup in a table made once.
class EdgeSearch {
 public:
  EdgeSearch(const LatticeMesh& lm, std::span<const std::uint32_t> free_hexes, const std::vector<char>& variable_hex);

  /// The planned values (as marked in mk) of the slots.
  [[nodiscard]] std::vector<char> planned(const Marker& mk) const {
    std::vector<char> out(edge_.size());
    for (std::size_t i = 0; i < edge_.size(); ++i) out[i] = mk.split(HexId(first_[i].first), first_[i].second) ? 1 : 0;
    return out;
  }
  /// The slot of mesh edge `id`, if one of the hexes holds it.
  [[nodiscard]] std::optional<std::uint32_t> slot(std::uint32_t id) const {
    const auto it = index_.find(id);
    if (it == index_.end()) return std::nullopt;
    return it->second;
  }
  [[nodiscard]] std::uint32_t n_slots() const { return static_cast<std::uint32_t>(edge_.size()); }
  [[nodiscard]] std::uint32_t edge(std::uint32_t slot) const { return edge_[slot]; }

  /// One search from the planned values `planned` (planned(mk)), with `fixed` per slot
  /// (-1 free, 0 or 1 fixed to that value).
  bool solve(const std::vector<char>& planned, const std::vector<signed char>& fixed, std::size_t budget);

  /// The values of the last successful search, and setting them (a search repeated with
  /// the same inputs has the same outcome).
  [[nodiscard]] const std::vector<char>& values() const { return value_; }
  void set_values(const std::vector<char>& v) { value_ = v; }
  /// (hex, local edge, split) for every edge the search decided.
  template <class F>
  void each(F&& f) const {
    for (std::size_t k = 0; k < hexes_.size(); ++k)
      for (int e = 0; e < hex::kEdges; ++e) f(HexId(hexes_[k]), e, value_[slots_[k][static_cast<std::size_t>(e)]] != 0);
  }

 private:
  /// A hex's state in one search: per edge e, 3^e times 0 (unknown), 1 (known, not
  /// split) or 2 (known, split).
  static constexpr std::array<std::uint32_t, 12> kPow3{1, 3, 9, 27, 81, 243, 729, 2187, 6561, 19683, 59049, 177147};
  /// Bit `state`: some mask a one-hex template fills (or 0) has the known edges' values.
  /// 3^12 bits (65 KiB, so the search's lookups stay in cache), made once.
  static const std::vector<std::uint64_t>& consistent_table();

  [[nodiscard]] bool consistent(std::uint32_t k) const {
    const std::uint32_t i = state_[k];
    return (table_[i / 64] >> (i % 64) & 1u) != 0;
  }
  bool dfs(std::size_t k, std::size_t& nodes, std::size_t budget);

  const std::vector<std::uint64_t>& table_ = consistent_table();
  std::vector<std::uint32_t> hexes_;
  std::vector<std::array<std::uint32_t, 12>> slots_;  // per hex: its edges' slots
  std::unordered_map<std::uint32_t, std::uint32_t> index_;  // mesh edge -> slot
  std::vector<std::uint32_t> edge_;                   // per slot: the mesh edge
  std::vector<std::pair<std::uint32_t, int>> first_;  // per slot: the first (hex, local edge) holding it
  std::vector<char> in_variable_hex_;                 // per slot: held by a hex near the blocks
  std::vector<std::uint32_t> var_order_;              // slots held by hexes near the blocks, in search order
  std::vector<std::uint32_t> ref_start_, refs_;       // per slot: (hex position * 16 + local edge) of its hexes
  std::vector<char> value_, known_, fixed_;           // per slot, in one search
  std::vector<std::uint32_t> state_;                  // per hex, in one search (kPow3)
  std::vector<std::uint32_t> vars_;
};

}  // namespace hexdual::refine::impl
