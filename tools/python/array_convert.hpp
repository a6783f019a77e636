// The Python module's array conversions, without Python: a NumPy array is described by
// its dtype (kind, item size, byte order), shape, strides and data pointer (ArrayView), and
// read element by element through its strides, whatever its layout (views, negative and
// zero strides of broadcast arrays: nothing is copied before the budget allows it). Only
// numbers are accepted: kinds b (bool), i, u (1, 2, 4, 8 bytes), f (4, 8 bytes), in either
// byte order; strings, objects and the rest are refused with ArgumentError(type) naming
// the argument. convert.cpp builds the ArrayView from the NumPy array; the fuzz target
// tools/fuzz/fuzz_py_convert.cpp calls these functions on arrays it makes up, because the
// fuzz build has no Python.
//
// Precondition: every element the shape and strides address lies in memory readable from
// `data` (NumPy guarantees it for its arrays). Postcondition: the results are new arrays,
// sized after the memory budget (hexdual/core/budget.hpp) allows them (MemoryLimitError).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "hexdual/core/attributes.hpp"
#include "hexdual/core/geometry.hpp"
#include "hexdual/core/hex_mesh.hpp"

namespace hexdual::python {

struct ArrayView {
  char kind = 'f';          ///< NumPy dtype kind: b, i, u, f (others are refused)
  std::size_t itemsize = 8; ///< bytes per element
  bool swapped = false;     ///< byte order opposite to the machine's
  std::vector<std::int64_t> shape, strides;  ///< strides in bytes
  const char* data = nullptr;
};

/// A refused argument: `type` for TypeError (wrong kind), else ValueError (shape, range).
class ArgumentError : public std::runtime_error {
 public:
  ArgumentError(bool type, const std::string& message) : std::runtime_error(message), type_(type) {}
  [[nodiscard]] bool type() const { return type_; }

 private:
  bool type_;
};

/// Points from an (n, 3) array of numbers; non-finite values refused when `finite`.
std::vector<Vec3> points_from_view(const ArrayView& a, const char* what, bool finite);
/// Cells from an (m, 8) array of integers in [0, 2^32 - 1).
std::vector<HexCell> cells_from_view(const ArrayView& a, const char* what);
/// Ids from a 0-D or 1-D array of integers in [0, 2^32 - 1).
std::vector<std::uint32_t> ids_from_view(const ArrayView& a, const char* what);
/// An attribute of `entities` rows: (n,) or (n, k); integers become int32 (range checked).
Attribute attribute_from_view(const std::string& name, const ArrayView& a, std::size_t entities);

}  // namespace hexdual::python
