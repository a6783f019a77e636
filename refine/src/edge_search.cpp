// The edge search around three-concave templates (edge_search.hpp).
#include "edge_search.hpp"

#include <bit>

namespace hexdual::refine::impl {

EdgeSearch::EdgeSearch(const LatticeMesh& lm, std::span<const std::uint32_t> free_hexes, const std::vector<char>& variable_hex)
    : hexes_(free_hexes.begin(), free_hexes.end()) {
  slots_.reserve(hexes_.size());
  std::vector<std::vector<std::uint32_t>> refs;  // per slot: hex position * 16 + local edge
  for (std::size_t k = 0; k < hexes_.size(); ++k) {
    const std::uint32_t h = hexes_[k];
    std::array<std::uint32_t, 12> slots{};
    for (int e = 0; e < hex::kEdges; ++e) {
      const std::uint32_t id = lm.mesh.edge(HexId(h), e).idx();
      auto [it, fresh] = index_.try_emplace(id, static_cast<std::uint32_t>(edge_.size()));
      const std::uint32_t i = it->second;
      if (fresh) {
        edge_.push_back(id);
        first_.emplace_back(h, e);
        in_variable_hex_.push_back(0);
        refs.emplace_back();
      }
      if (variable_hex[h] && !in_variable_hex_[i]) {
        // The slots in the order the search decides them: as a hex near the blocks first
        // lists them (a farther hex may have listed the slot before).
        in_variable_hex_[i] = 1;
        var_order_.push_back(i);
      }
      refs[i].push_back(static_cast<std::uint32_t>(k * 16 + static_cast<std::size_t>(e)));
      slots[static_cast<std::size_t>(e)] = i;
    }
    slots_.push_back(slots);
  }
  ref_start_.assign(1, 0);
  for (const auto& r : refs) {
    refs_.insert(refs_.end(), r.begin(), r.end());
    ref_start_.push_back(static_cast<std::uint32_t>(refs_.size()));
  }
  value_.resize(edge_.size());
  known_.resize(edge_.size());
  fixed_.resize(edge_.size());
  state_.resize(hexes_.size());
}

bool EdgeSearch::solve(const std::vector<char>& planned, const std::vector<signed char>& fixed, std::size_t budget) {
  vars_.clear();
  for (std::uint32_t i = 0; i < edge_.size(); ++i) {
    fixed_[i] = fixed[i] >= 0 ? 1 : 0;
    value_[i] = fixed[i] >= 0 ? static_cast<char>(fixed[i]) : planned[i];
    known_[i] = fixed[i] >= 0 || !in_variable_hex_[i] ? 1 : 0;
  }
  for (std::uint32_t i : var_order_)
    if (!fixed_[i]) vars_.push_back(i);
  for (std::size_t k = 0; k < hexes_.size(); ++k) {
    std::uint32_t state = 0;
    for (int e = 0; e < hex::kEdges; ++e) {
      const std::uint32_t i = slots_[k][static_cast<std::size_t>(e)];
      if (known_[i]) state += (value_[i] ? 2u : 1u) * kPow3[static_cast<std::size_t>(e)];
    }
    state_[k] = state;
    if (!consistent(static_cast<std::uint32_t>(k))) return false;
  }
  std::size_t nodes = 0;
  return dfs(0, nodes, budget);
}

const std::vector<std::uint64_t>& EdgeSearch::consistent_table() {
  static const std::vector<std::uint64_t> bits = [] {
    constexpr std::uint32_t n = 531441;  // 3^12
    std::vector<std::uint64_t> t((n + 63) / 64, 0);
    std::array<std::uint32_t, 4096> sum{};  // per edge set: the sum of 3^e over it
    for (unsigned x = 1; x < 4096; ++x) {
      const int e = std::countr_zero(x);
      sum[x] = sum[x & (x - 1)] + kPow3[static_cast<std::size_t>(e)];
    }
    for (unsigned m = 0; m < 4096; ++m) {
      if (m != 0 && !refinement_table().find(static_cast<EdgeMask>(m))) continue;
      for (unsigned known = 0; known < 4096; ++known) {
        const std::uint32_t i = sum[known] + sum[known & m];
        t[i / 64] |= std::uint64_t{1} << (i % 64);
      }
    }
    return t;
  }();
  return bits;
}

bool EdgeSearch::dfs(std::size_t k, std::size_t& nodes, std::size_t budget) {
  if (k == vars_.size()) return true;
  if (++nodes > budget) return false;
  const std::uint32_t i = vars_[k];
  const char planned = value_[i];
  const std::uint32_t* r0 = refs_.data() + ref_start_[i];
  const std::uint32_t* r1 = refs_.data() + ref_start_[i + 1];
  for (int t = 0; t < 2; ++t) {
    const char v = t == 0 ? planned : static_cast<char>(1 - planned);
    value_[i] = v;
    known_[i] = 1;
    bool ok = true;
    const std::uint32_t weight = v ? 2u : 1u;
    for (const std::uint32_t* r = r0; r != r1; ++r) state_[*r >> 4] += weight * kPow3[*r & 15u];
    for (const std::uint32_t* r = r0; r != r1 && ok; ++r) ok = consistent(*r >> 4);
    if (ok && dfs(k + 1, nodes, budget)) return true;
    known_[i] = 0;
    for (const std::uint32_t* r = r0; r != r1; ++r) state_[*r >> 4] -= weight * kPow3[*r & 15u];
  }
  value_[i] = planned;
  return false;
}

}  // namespace hexdual::refine::impl
