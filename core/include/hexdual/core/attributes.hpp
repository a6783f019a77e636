// Typed attribute arrays attached to one kind of entity (vertices, hexes, ...).
//
// An attribute is a named flat array of int32 or float64 values with a fixed number
// of components per entity (e.g. "ijk" has 3 int32 per hex). The mesh owns one
// AttributeSet per entity kind and keeps its arrays the size of that kind, so that
// editing (replace, compaction) carries the values along. File formats read and write
// them as point or cell data. The arrays are per entity, so as large as the mesh's own:
// they use the kernel's huge-page storage (detail/huge_alloc.hpp), whose released blocks
// are reused (core/memory.hpp) instead of fresh pages from the system each time.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "hexdual/core/attribute_keys.hpp"
#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/error.hpp"

namespace hexdual {

/// The value array of an attribute of element type T (int32 or float64).
template <class T>
using AttributeValues = detail::BigVector<T>;

struct Attribute {
  std::string name;
  int components = 1;
  std::variant<AttributeValues<std::int32_t>, AttributeValues<double>> values;

  [[nodiscard]] bool is_int() const { return values.index() == 0; }
  [[nodiscard]] std::size_t size() const {
    return std::visit([](const auto& v) { return v.size(); }, values);
  }
  [[nodiscard]] std::size_t entities() const { return size() / static_cast<std::size_t>(components); }
};

class AttributeSet {
 public:
  /// Adds (or returns the existing, if of the same type and width) attribute `name` with
  /// `components` values per entity, filled with `init`.
  template <class T>
  std::span<T> add(const std::string& name, int components = 1, T init = T{}) {
    static_assert(std::is_same_v<T, std::int32_t> || std::is_same_v<T, double>);
    if (Attribute* a = find(name)) {
      if (!std::holds_alternative<AttributeValues<T>>(a->values) || a->components != components)
        throw Error("attribute '" + name + "' exists with another type or width");
      return std::get<AttributeValues<T>>(a->values);
    }
    Attribute a;
    a.name = name;
    a.components = components;
    a.values = AttributeValues<T>(size_ * static_cast<std::size_t>(components), init);
    attrs_.push_back(std::move(a));
    return std::get<AttributeValues<T>>(attrs_.back().values);
  }

  /// Adds attribute `name` holding `values` (moved in: no copy, no fill), `components`
  /// values per entity. Precondition: no attribute `name` yet and values.size() ==
  /// size() * components; Error otherwise.
  template <class T>
  std::span<T> adopt(const std::string& name, int components, AttributeValues<T>&& values) {
    static_assert(std::is_same_v<T, std::int32_t> || std::is_same_v<T, double>);
    if (find(name)) throw Error("attribute '" + name + "' exists already");
    if (components < 1 || values.size() != size_ * static_cast<std::size_t>(components))
      throw Error("attribute '" + name + "': " + std::to_string(values.size()) + " values for " + std::to_string(size_) +
                  " entities of " + std::to_string(components) + " components");
    Attribute a;
    a.name = name;
    a.components = components;
    a.values = std::move(values);
    attrs_.push_back(std::move(a));
    return std::get<AttributeValues<T>>(attrs_.back().values);
  }

  /// The values of attribute `name`; throws if it is missing or of another type.
  template <class T>
  [[nodiscard]] std::span<T> get(const std::string& name) {
    Attribute* a = find(name);
    if (!a || !std::holds_alternative<AttributeValues<T>>(a->values))
      throw Error("no attribute '" + name + "' of the requested type");
    return std::get<AttributeValues<T>>(a->values);
  }
  template <class T>
  [[nodiscard]] std::span<const T> get(const std::string& name) const {
    return const_cast<AttributeSet*>(this)->get<T>(name);
  }

  // The same by key (attribute_keys.hpp): the key gives the type and the width, and get()
  // also throws when the attribute has another width.
  template <class T, int N>
  std::span<T> add(AttributeKey<T, N> key, T init = T{}) {
    return add<T>(key.name, N, init);
  }
  template <class T, int N>
  [[nodiscard]] std::span<T> get(AttributeKey<T, N> key) {
    const std::span<T> v = get<T>(key.name);
    if (find(key.name)->components != N)
      throw Error("attribute '" + key.str() + "' has " + std::to_string(find(key.name)->components) +
                  " components, expected " + std::to_string(N));
    return v;
  }
  template <class T, int N>
  [[nodiscard]] std::span<const T> get(AttributeKey<T, N> key) const {
    return const_cast<AttributeSet*>(this)->get(key);
  }
  template <class T, int N>
  [[nodiscard]] Attribute* find(AttributeKey<T, N> key) {
    return find(key.name);
  }
  template <class T, int N>
  [[nodiscard]] const Attribute* find(AttributeKey<T, N> key) const {
    return find(key.name);
  }
  template <class T, int N>
  [[nodiscard]] bool has(AttributeKey<T, N> key) const {
    return has(key.name);
  }
  template <class T, int N>
  void remove(AttributeKey<T, N> key) {
    remove(key.name);
  }

  [[nodiscard]] bool has(const std::string& name) const { return find(name) != nullptr; }
  void remove(const std::string& name) { std::erase_if(attrs_, [&](const Attribute& a) { return a.name == name; }); }
  /// Adds a whole attribute; its value count must be size() * components.
  void insert(Attribute a);

  [[nodiscard]] Attribute* find(const std::string& name);
  [[nodiscard]] const Attribute* find(const std::string& name) const;
  [[nodiscard]] std::span<const Attribute> all() const { return attrs_; }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] bool empty() const { return attrs_.empty(); }

  /// Grows or shrinks every array to n entities (new entries zero).
  void resize(std::size_t n);
  /// Keeps entity old_of_new[i] as entity i for every attribute (compaction, reordering).
  void gather(std::span<const std::uint32_t> old_of_new);
  void clear() { attrs_.clear(); }

 private:
  std::vector<Attribute> attrs_;
  std::size_t size_ = 0;
};

}  // namespace hexdual
