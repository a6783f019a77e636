// See array_convert.hpp.
#include "array_convert.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "hexdual/core/budget.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/handles.hpp"

namespace hexdual::python {

namespace {

std::string shape_text(const ArrayView& a) {
  std::string s = "(";
  for (std::size_t i = 0; i < a.shape.size(); ++i) s += (i ? ", " : "") + std::to_string(a.shape[i]);
  return s + (a.shape.size() == 1 ? ",)" : ")");
}

void check_kind(const ArrayView& a, const char* what, bool integers_only) {
  const bool ok_int = (a.kind == 'i' || a.kind == 'u') && (a.itemsize == 1 || a.itemsize == 2 || a.itemsize == 4 || a.itemsize == 8);
  const bool ok_bool = a.kind == 'b' && a.itemsize == 1;
  const bool ok_float = a.kind == 'f' && (a.itemsize == 4 || a.itemsize == 8);
  if (ok_int || ok_bool || (ok_float && !integers_only)) return;
  throw ArgumentError(true, std::string(what) + " must be an array of " + (integers_only ? "integers" : "numbers") +
                                ", not of dtype kind '" + escape_text(std::string(1, a.kind)) + "' (" +
                                std::to_string(a.itemsize) + " bytes)");
}

template <class T>
T load(const char* p, bool swapped) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swapped)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

const char* at(const ArrayView& a, std::int64_t i, std::int64_t j = 0) {
  std::int64_t off = i * a.strides[0];
  if (a.shape.size() == 2) off += j * a.strides[1];
  return a.data + off;
}

double as_double(const ArrayView& a, const char* p) {
  switch (a.kind) {
    case 'f': return a.itemsize == 4 ? double(load<float>(p, a.swapped)) : load<double>(p, a.swapped);
    case 'b': return *p ? 1.0 : 0.0;
    case 'i':
      switch (a.itemsize) {
        case 1: return double(load<std::int8_t>(p, false));
        case 2: return double(load<std::int16_t>(p, a.swapped));
        case 4: return double(load<std::int32_t>(p, a.swapped));
        default: return double(load<std::int64_t>(p, a.swapped));
      }
    default:
      switch (a.itemsize) {
        case 1: return double(load<std::uint8_t>(p, false));
        case 2: return double(load<std::uint16_t>(p, a.swapped));
        case 4: return double(load<std::uint32_t>(p, a.swapped));
        default: return double(load<std::uint64_t>(p, a.swapped));
      }
  }
}

// An integer element; `ok` false when it does not fit in int64 (a uint64 above 2^63).
std::int64_t as_int(const ArrayView& a, const char* p, bool& ok) {
  ok = true;
  if (a.kind == 'b') return *p ? 1 : 0;
  if (a.kind == 'i') {
    switch (a.itemsize) {
      case 1: return load<std::int8_t>(p, false);
      case 2: return load<std::int16_t>(p, a.swapped);
      case 4: return load<std::int32_t>(p, a.swapped);
      default: return load<std::int64_t>(p, a.swapped);
    }
  }
  switch (a.itemsize) {
    case 1: return load<std::uint8_t>(p, false);
    case 2: return load<std::uint16_t>(p, a.swapped);
    case 4: return load<std::uint32_t>(p, a.swapped);
    default: {
      const auto v = load<std::uint64_t>(p, a.swapped);
      ok = v <= std::uint64_t(std::numeric_limits<std::int64_t>::max());
      return ok ? static_cast<std::int64_t>(v) : 0;
    }
  }
}

std::size_t rows_of(const ArrayView& a) { return a.shape.empty() ? 1 : static_cast<std::size_t>(a.shape[0]); }

}  // namespace

std::vector<Vec3> points_from_view(const ArrayView& a, const char* what, bool finite) {
  if (a.shape.size() != 2 || a.shape[1] != 3)
    throw ArgumentError(false, std::string(what) + " must be an (n, 3) array, not of shape " + shape_text(a));
  check_kind(a, what, false);
  const std::size_t n = rows_of(a);
  check_memory(sat_mul(n, kBytesPerPoint), std::string(what) + ": " + std::to_string(n) + " points");
  std::vector<Vec3> out(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const double v = as_double(a, at(a, std::int64_t(i), c));
      if (finite && !std::isfinite(v))
        throw ArgumentError(false, std::string(what) + ": point " + std::to_string(i) + " has a non-finite coordinate");
      out[i][c] = v;
    }
  return out;
}

std::vector<HexCell> cells_from_view(const ArrayView& a, const char* what) {
  if (a.shape.size() != 2 || a.shape[1] != 8)
    throw ArgumentError(false, std::string(what) + " must be an (m, 8) array of vertex ids, not of shape " + shape_text(a));
  const std::size_t n = rows_of(a);
  if (n > 0) check_kind(a, what, true);
  check_memory(sat_mul(n, kBytesPerCell), std::string(what) + ": " + std::to_string(n) + " cells");
  std::vector<HexCell> out(n);
  for (std::size_t h = 0; h < n; ++h)
    for (int c = 0; c < 8; ++c) {
      bool ok = true;
      const std::int64_t id = as_int(a, at(a, std::int64_t(h), c), ok);
      if (!ok || id < 0 || id >= static_cast<std::int64_t>(kInvalidIndex))
        throw ArgumentError(false, std::string(what) + ": cell " + std::to_string(h) + " corner " + std::to_string(c) +
                                       ": vertex id " + (ok ? std::to_string(id) : std::string("above 2^63")) +
                                       " is not in [0, 2^32-1)");
      out[h][static_cast<std::size_t>(c)] = static_cast<std::uint32_t>(id);
    }
  return out;
}

std::vector<std::uint32_t> ids_from_view(const ArrayView& a, const char* what) {
  if (a.shape.size() > 1) throw ArgumentError(false, std::string(what) + " must be a 1-D list of ids, not of shape " + shape_text(a));
  const std::size_t n = rows_of(a);
  if (n > 0) check_kind(a, what, true);
  check_memory(sat_mul(n, 4), std::string(what) + ": " + std::to_string(n) + " ids");
  std::vector<std::uint32_t> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    bool ok = true;
    const std::int64_t id = as_int(a, a.shape.empty() ? a.data : at(a, std::int64_t(i)), ok);
    if (!ok || id < 0 || id >= static_cast<std::int64_t>(kInvalidIndex))
      throw ArgumentError(false, std::string(what) + ": " + (ok ? std::to_string(id) : std::string("a value above 2^63")) +
                                     " is not an id");
    out[i] = static_cast<std::uint32_t>(id);
  }
  return out;
}

Attribute attribute_from_view(const std::string& name, const ArrayView& a, std::size_t entities) {
  const std::string what = "attribute " + quote(name);
  if (a.shape.empty() || a.shape.size() > 2 || static_cast<std::size_t>(a.shape[0]) != entities)
    throw ArgumentError(false, what + " must have " + std::to_string(entities) + " rows (one per entity), not shape " +
                                   shape_text(a));
  check_kind(a, what.c_str(), false);
  Attribute out;
  out.name = name;
  const std::int64_t k = a.shape.size() == 2 ? a.shape[1] : 1;
  if (k < 1 || k > std::numeric_limits<int>::max()) throw ArgumentError(false, what + " has no components");
  out.components = static_cast<int>(k);
  const std::size_t total = entities * static_cast<std::size_t>(k);
  check_memory(sat_mul(total, 8), what + ": " + std::to_string(total) + " values");
  if (a.kind != 'f') {
    AttributeValues<std::int32_t> ints(total);
    for (std::size_t i = 0; i < entities; ++i)
      for (std::int64_t c = 0; c < k; ++c) {
        bool ok = true;
        const std::int64_t x = as_int(a, at(a, std::int64_t(i), c), ok);
        if (!ok || x < std::numeric_limits<std::int32_t>::min() || x > std::numeric_limits<std::int32_t>::max())
          throw ArgumentError(false, what + ": a value does not fit in int32 (row " + std::to_string(i) + ")");
        ints[i * static_cast<std::size_t>(k) + static_cast<std::size_t>(c)] = static_cast<std::int32_t>(x);
      }
    out.values = std::move(ints);
  } else {
    AttributeValues<double> d(total);
    for (std::size_t i = 0; i < entities; ++i)
      for (std::int64_t c = 0; c < k; ++c) d[i * static_cast<std::size_t>(k) + static_cast<std::size_t>(c)] = as_double(a, at(a, std::int64_t(i), c));
    out.values = std::move(d);
  }
  return out;
}

}  // namespace hexdual::python
