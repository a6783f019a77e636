#include <bit>
#include <cmath>
#include <limits>
#include <type_traits>

#include "hexdual/core/error.hpp"
#include "hexdual/core/handles.hpp"
#include "array_convert.hpp"
#include "hexdual_py.hpp"

namespace hexdual::python {

static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>);
static_assert(sizeof(HexCell) == 8 * sizeof(std::uint32_t));
static_assert(sizeof(HexId) == sizeof(std::uint32_t) && std::is_standard_layout_v<HexId>);

namespace {

py::array as_numpy(const py::handle& h) { return py::module_::import("numpy").attr("asarray")(h); }


}  // namespace

namespace {

/// The NumPy array's layout for array_convert.hpp (no copy: np.asarray of an array is
/// the array). Strings, objects and other dtypes are refused there, by kind, as TypeError.
ArrayView view_of(const py::array& a) {
  ArrayView v;
  const py::dtype dt = a.dtype();
  v.kind = dt.kind();
  v.itemsize = static_cast<std::size_t>(dt.itemsize());
  const char order = dt.byteorder();
  const bool little = std::endian::native == std::endian::little;
  v.swapped = (order == '<' && !little) || (order == '>' && little);
  for (py::ssize_t d = 0; d < a.ndim(); ++d) {
    v.shape.push_back(static_cast<std::int64_t>(a.shape(d)));
    v.strides.push_back(static_cast<std::int64_t>(a.strides(d)));
  }
  v.data = static_cast<const char*>(a.data());
  return v;
}

template <class F>
auto converted(F&& f) {
  try {
    return f();
  } catch (const ArgumentError& e) {
    if (e.type()) throw py::type_error(e.what());
    throw py::value_error(e.what());
  }
}

py::array numpy_of(const py::handle& h, const char* what) {
  try {
    return as_numpy(h);
  } catch (const py::error_already_set& e) {
    throw py::type_error(std::string(what) + " must be an array of numbers (" + e.what() + ")");
  }
}

}  // namespace

std::vector<Vec3> points_from(const py::handle& points) {
  const py::array a = numpy_of(points, "points");
  return converted([&] { return points_from_view(view_of(a), "points", true); });
}

std::vector<Vec3> points_from_allowing_nan(const py::handle& points) {
  const py::array a = numpy_of(points, "points");
  return converted([&] { return points_from_view(view_of(a), "points", false); });
}

std::vector<HexCell> cells_from(const py::handle& cells) {
  const py::array a = numpy_of(cells, "cells");
  return converted([&] { return cells_from_view(view_of(a), "cells"); });
}

std::vector<std::uint32_t> index_list(const py::handle& values, const char* what) {
  const py::array a = numpy_of(values, what);
  return converted([&] { return ids_from_view(view_of(a), what); });
}

Attribute attribute_from(const std::string& name, const py::handle& values, std::size_t entities) {
  const py::array a = numpy_of(values, ("attribute " + quote(name)).c_str());
  return converted([&] { return attribute_from_view(name, view_of(a), entities); });
}

py::array attribute_array(const Attribute& a) {
  const std::size_t cols = a.components == 1 ? 0 : static_cast<std::size_t>(a.components);
  return std::visit([&](const auto& v) { return take(std::decay_t<decltype(v)>(v), cols); }, a.values);
}

py::dict attribute_dict(std::span<const Attribute> attrs) {
  py::dict d;
  for (const Attribute& a : attrs) d[py::str(a.name)] = attribute_array(a);
  return d;
}

}  // namespace hexdual::python
