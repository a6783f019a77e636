#include <cmath>
#include <limits>
#include <type_traits>

#include "hexdual/core/error.hpp"
#include "hexdual/core/handles.hpp"
#include "hexdual_py.hpp"

namespace hexdual::python {

static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>);
static_assert(sizeof(HexCell) == 8 * sizeof(std::uint32_t));
static_assert(sizeof(HexId) == sizeof(std::uint32_t) && std::is_standard_layout_v<HexId>);

namespace {

py::array as_numpy(const py::handle& h) { return py::module_::import("numpy").attr("asarray")(h); }

bool is_integer(const py::array& a) {
  const char k = a.dtype().kind();
  return k == 'i' || k == 'u' || k == 'b';
}

}  // namespace

std::vector<Vec3> points_from(const py::handle& points) {
  const py::array a = as_numpy(points);
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error("points must be an (n, 3) array, not of shape " + py::str(a.attr("shape")).cast<std::string>());
  const char k = a.dtype().kind();
  if (k != 'f' && k != 'i' && k != 'u') throw py::type_error("points must be numbers");
  const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  std::vector<Vec3> out(static_cast<std::size_t>(d.shape(0)));
  if (!out.empty()) std::memcpy(static_cast<void*>(out.data()), d.data(), out.size() * sizeof(Vec3));
  return out;
}

std::vector<HexCell> cells_from(const py::handle& cells) {
  const py::array a = as_numpy(cells);
  if (a.ndim() != 2 || a.shape(1) != 8)
    throw py::value_error("cells must be an (m, 8) array of vertex ids, not of shape " +
                          py::str(a.attr("shape")).cast<std::string>());
  if (a.size() > 0 && !is_integer(a)) throw py::type_error("cells must be integers (vertex ids), not " + py::str(a.dtype()).cast<std::string>());
  std::vector<HexCell> out(static_cast<std::size_t>(a.shape(0)));
  if (a.dtype().is(py::dtype::of<std::uint32_t>())) {
    const auto u = py::array_t<std::uint32_t, py::array::c_style>::ensure(a);
    if (!out.empty()) std::memcpy(static_cast<void*>(out.data()), u.data(), out.size() * sizeof(HexCell));
    return out;
  }
  const auto v = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  const std::int64_t* p = v.data();
  for (std::size_t h = 0; h < out.size(); ++h)
    for (std::size_t c = 0; c < 8; ++c) {
      const std::int64_t id = p[8 * h + c];
      if (id < 0 || id >= static_cast<std::int64_t>(kInvalidIndex))
        throw py::value_error("cell " + std::to_string(h) + " corner " + std::to_string(c) + ": vertex id " +
                              std::to_string(id) + " is not in [0, 2^32-1)");
      out[h][c] = static_cast<std::uint32_t>(id);
    }
  return out;
}

std::vector<std::uint32_t> index_list(const py::handle& values, const char* what) {
  const py::array a = as_numpy(values);
  if (a.ndim() > 1) throw py::value_error(std::string(what) + " must be a 1-D list of ids");
  if (a.size() > 0 && !is_integer(a)) throw py::type_error(std::string(what) + " must be integer ids");
  const auto v = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a.attr("ravel")());
  std::vector<std::uint32_t> out(static_cast<std::size_t>(v.size()));
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::int64_t id = v.data()[i];
    if (id < 0 || id >= static_cast<std::int64_t>(kInvalidIndex))
      throw py::value_error(std::string(what) + ": " + std::to_string(id) + " is not an id");
    out[i] = static_cast<std::uint32_t>(id);
  }
  return out;
}

Attribute attribute_from(const std::string& name, const py::handle& values, std::size_t entities) {
  const py::array a = as_numpy(values);
  if (a.ndim() < 1 || a.ndim() > 2 || static_cast<std::size_t>(a.shape(0)) != entities)
    throw py::value_error("attribute '" + name + "' must have " + std::to_string(entities) + " rows (one per entity), not shape " +
                          py::str(a.attr("shape")).cast<std::string>());
  Attribute out;
  out.name = name;
  out.components = a.ndim() == 2 ? static_cast<int>(a.shape(1)) : 1;
  if (out.components < 1) throw py::value_error("attribute '" + name + "' has no components");
  if (is_integer(a)) {
    const auto v = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
    AttributeValues<std::int32_t> ints(static_cast<std::size_t>(v.size()));
    for (std::size_t i = 0; i < ints.size(); ++i) {
      const std::int64_t x = v.data()[i];
      if (x < std::numeric_limits<std::int32_t>::min() || x > std::numeric_limits<std::int32_t>::max())
        throw py::value_error("attribute '" + name + "': " + std::to_string(x) + " does not fit in int32");
      ints[i] = static_cast<std::int32_t>(x);
    }
    out.values = std::move(ints);
  } else {
    const auto v = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
    out.values = AttributeValues<double>(v.data(), v.data() + v.size());
  }
  return out;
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

py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

}  // namespace hexdual::python
