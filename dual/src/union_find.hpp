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
  using Storage = BigBuffer<std::uint32_t>;  // iota fills it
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
    if (parent_[x] == ra) return ra;  // the common case in a mesh pass: x hangs from ra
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
  /// unite(), with two shortcuts that need no find: x and y already share their parent,
  /// or y is a root above x's parent (y is then hung under x's parent: a valid link, as
  /// every element of y's class is >= y). In a mesh pass these are the common cases:
  /// a link already made from the other side, and an element seen for the first time.
  void unite_near(std::uint32_t x, std::uint32_t y) {
    const std::uint32_t px = parent_[x], py = parent_[y];
    if (px == py) return;
    if (py == y && px < y) {
      parent_[y] = px;
      return;
    }
    unite_root(find(px), py);
  }
  Storage& parents() { return parent_; }
  /// Hints that x's parent will be needed soon (the loads of a union pass are random).
  void prefetch(std::uint32_t x) const { __builtin_prefetch(parent_.data() + x); }

 private:
  Storage parent_;
};

}  // namespace hexdual::detail
