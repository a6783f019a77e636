// Fuzz target: the Python module's conversions (tools/python/array_convert.hpp), without
// Python: the fuzz build has no interpreter, and the conversions were split from pybind
// so that this target runs exactly the code Mesh(points, cells, cell_data=),
// set_cell_data and the id lists run on a NumPy array's dtype, shape, strides and bytes.
// The input makes up such arrays: a dtype (kind from "biufOUSc?", item size 1-16, byte
// order), 0-3 dimensions of 0-9, strides (negative and zero, as broadcast arrays have),
// all inside the input's own bytes as NumPy guarantees; then the points and cells become a
// HexMesh and the attribute is inserted, as Mesh() does. Every call returns or throws
// ArgumentError / hexdual::Error (MemoryLimitError included); nothing else.
#include <cstring>
#include <vector>

#include "array_convert.hpp"
#include "fuzz_input.hpp"
#include "hexdual/core/budget.hpp"
#include "hexdual/core/error.hpp"

namespace {

using hexdual::python::ArrayView;

// An array over `bytes`, laid out by 8 header bytes at h; false when its elements would
// leave the buffer (NumPy never makes such an array).
bool make_view(const std::uint8_t* h, const std::vector<char>& bytes, ArrayView& a) {
  static const char kinds[] = "biufOUSc?";
  a.kind = kinds[h[0] % 9];
  a.itemsize = 1 + h[1] % 16;
  a.swapped = h[1] & 0x80;
  const int nd = h[2] % 4;
  a.shape.clear();
  a.strides.clear();
  std::int64_t lo = 0, hi = 0;  // byte range of the elements, from the base offset
  for (int d = 0; d < nd; ++d) {
    const std::int64_t n = d == nd - 1 ? (h[3 + d] % 10) : (h[3 + d] % 10);
    std::int64_t stride = static_cast<std::int8_t>(h[6 + (d % 2)]);
    if (h[3 + d] & 0x80) stride = 0;  // broadcast
    else if (stride == 0) stride = static_cast<std::int64_t>(a.itemsize);
    a.shape.push_back(n);
    a.strides.push_back(stride);
    if (n > 0) (stride < 0 ? lo : hi) += stride * (n - 1);
  }
  // Shapes the converters expect, more often than chance gives them.
  if (nd == 2 && (h[5] & 3) == 1) a.shape[1] = 3;
  if (nd == 2 && (h[5] & 3) == 2) a.shape[1] = 8;
  lo = 0;
  hi = 0;
  for (std::size_t d = 0; d < a.shape.size(); ++d)
    if (a.shape[d] > 0) (a.strides[d] < 0 ? lo : hi) += a.strides[d] * (a.shape[d] - 1);
  const std::int64_t need = hi - lo + static_cast<std::int64_t>(a.itemsize);
  if (need > static_cast<std::int64_t>(bytes.size())) return false;
  a.data = bytes.data() - lo;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hexdual;
  if (size < 24) return 0;
  hexdual::set_memory_limit(std::uint64_t{64} << 20);
  const std::vector<char> bytes(data + 24, data + size);
  if (bytes.empty()) return 0;
  ArrayView pv, cv, av;
  try {
    std::vector<Vec3> points;
    std::vector<HexCell> cells;
    if (make_view(data, bytes, pv)) points = python::points_from_view(pv, "points", (data[0] & 0x40) != 0);
    if (make_view(data + 8, bytes, cv)) cells = python::cells_from_view(cv, "cells");
    if (make_view(data + 16, bytes, av)) {
      (void)python::ids_from_view(av, "cells");
      HexMesh mesh(std::move(points), std::move(cells));
      mesh.hex_attributes().insert(python::attribute_from_view("a\nb", av, mesh.n_hexes()));
    }
  } catch (const python::ArgumentError&) {
  } catch (const Error&) {
  }
  return 0;
}
