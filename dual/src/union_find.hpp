// The flat union-find the dual layer uses everywhere (sheets, chords, boundary
// components, vertex merges): path halving, and the root of a class is its lowest id,
// so a class is named by its first member and labels come out in ascending order.
// Internal to dual/ (not installed).
#pragma once

#include <cstdint>
#include <numeric>
#include <vector>

#include "hexdual/dual/dual.hpp"

namespace hexdual::detail {

class MinUnionFind {
 public:
  using Storage = std::vector<std::uint32_t, NoInitAllocator<std::uint32_t>>;  // iota fills it
  explicit MinUnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  /// Unites the classes of the root ra and of x; returns the new root.
  std::uint32_t unite_root(std::uint32_t ra, std::uint32_t x) {
    const std::uint32_t rb = find(x);
    if (ra == rb) return ra;
    if (ra < rb) {
      parent_[rb] = ra;
      return ra;
    }
    parent_[ra] = rb;
    return rb;
  }
  /// Unites the classes of a and b; returns the new root.
  std::uint32_t unite(std::uint32_t a, std::uint32_t b) { return unite_root(find(a), b); }
  Storage& parents() { return parent_; }
  /// Hints that x's parent will be needed soon (the loads of a union pass are random).
  void prefetch(std::uint32_t x) const { __builtin_prefetch(parent_.data() + x); }

 private:
  Storage parent_;
};

}  // namespace hexdual::detail
