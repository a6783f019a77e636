// Small value handles for the entities of a hex mesh.
//
// A handle is a 32-bit index with a tag type, so that a HexId cannot be passed
// where a FaceId is expected (OpenMesh's idea, without its virtual base). The
// invalid handle is all ones; handles compare and hash like their index.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <iterator>
#include <limits>

namespace hexdual {

inline constexpr std::uint32_t kInvalidIndex = std::numeric_limits<std::uint32_t>::max();

template <class Tag>
struct Handle {
  std::uint32_t value = kInvalidIndex;

  constexpr Handle() = default;
  constexpr explicit Handle(std::uint32_t v) : value(v) {}

  [[nodiscard]] constexpr std::uint32_t idx() const { return value; }
  [[nodiscard]] constexpr bool is_valid() const { return value != kInvalidIndex; }
  constexpr explicit operator bool() const { return is_valid(); }

  friend constexpr bool operator==(Handle a, Handle b) = default;
  friend constexpr auto operator<=>(Handle a, Handle b) = default;
};

struct VertexTag {};
struct EdgeTag {};
struct FaceTag {};
struct HexTag {};
struct HalfFaceTag {};

using VertexId = Handle<VertexTag>;
using EdgeId = Handle<EdgeTag>;
using FaceId = Handle<FaceTag>;
using HexId = Handle<HexTag>;
/// A half-face is one side of a face, seen from one hex: id = 6 * hex + local face.
using HalfFaceId = Handle<HalfFaceTag>;

[[nodiscard]] constexpr HalfFaceId half_face(HexId h, int local_face) {
  return HalfFaceId(h.value * 6u + static_cast<std::uint32_t>(local_face));
}
[[nodiscard]] constexpr HexId hex_of(HalfFaceId hf) { return HexId(hf.value / 6u); }
[[nodiscard]] constexpr int local_face_of(HalfFaceId hf) { return static_cast<int>(hf.value % 6u); }

/// The ids 0 .. n-1 of one kind of entity as handles, for range-for:
/// `for (HexId h : mesh.hexes())`, `for (VertexId v : mesh.vertices())` (OpenMesh's
/// mesh.vertices(), without its skipping of deleted entities: a HexMesh has none).
/// No storage: the iterator is the index itself, so the loop compiles to the index loop
/// (checked by disassembly at -O2, docs/design.md#kernel).
template <class H>
class IdRange {
 public:
  class iterator {
   public:
    using value_type = H;
    using difference_type = std::ptrdiff_t;
    using iterator_concept = std::forward_iterator_tag;
    constexpr iterator() = default;
    constexpr explicit iterator(std::uint32_t i) : i_(i) {}
    constexpr H operator*() const { return H(i_); }
    constexpr iterator& operator++() {
      ++i_;
      return *this;
    }
    constexpr iterator operator++(int) {
      iterator old = *this;
      ++i_;
      return old;
    }
    friend constexpr bool operator==(iterator a, iterator b) = default;

   private:
    std::uint32_t i_ = 0;
  };

  constexpr IdRange() = default;
  /// Ids 0 .. n-1; n is at most 2^32 - 1 (every count a mesh holds).
  constexpr explicit IdRange(std::size_t n) : n_(static_cast<std::uint32_t>(n)) {}
  [[nodiscard]] constexpr iterator begin() const { return iterator(0); }
  [[nodiscard]] constexpr iterator end() const { return iterator(n_); }
  [[nodiscard]] constexpr std::size_t size() const { return n_; }
  [[nodiscard]] constexpr bool empty() const { return n_ == 0; }

 private:
  std::uint32_t n_ = 0;
};

}  // namespace hexdual

template <class Tag>
struct std::hash<hexdual::Handle<Tag>> {
  std::size_t operator()(hexdual::Handle<Tag> h) const noexcept { return std::hash<std::uint32_t>{}(h.value); }
};
