// Shared pieces of the Python module: NumPy conversions (views without copies where the
// layout allows), JSON reports as dicts, and the per-layer registration functions.
//
// Layout contracts the views rely on (checked by static_asserts in convert.cpp):
// Vec3 is three packed doubles, HexCell eight packed uint32, and the id handles one uint32.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "hexdual/core/attributes.hpp"
#include "hexdual/core/geometry.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "record_writer.hpp"

namespace py = pybind11;

namespace hexdual::python {

/// A read-only (or writable) NumPy view of `count` rows of `cols` T at `data`, keeping
/// `owner` alive while the array lives. cols == 0 gives a 1-D array.
template <class T>
py::array view(const T* data, std::size_t count, std::size_t cols, py::handle owner, bool writable = false) {
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(count)};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(sizeof(T) * (cols ? cols : 1))};
  if (cols) {
    shape.push_back(static_cast<py::ssize_t>(cols));
    strides.push_back(static_cast<py::ssize_t>(sizeof(T)));
  }
  py::array a(py::dtype::of<T>(), shape, strides, data, owner);
  if (!writable) a.attr("setflags")(py::arg("write") = false);
  return a;
}

/// A NumPy array that takes over `v` (no copy): rows of `cols` values (0: 1-D).
template <class T, class A>
py::array take(std::vector<T, A>&& v, std::size_t cols = 0) {
  auto* heap = new std::vector<T, A>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T, A>*>(p); });
  const std::size_t n = cols ? heap->size() / cols : heap->size();
  return view<T>(heap->data(), n, cols, owner, true);
}

/// Ids (EdgeId, HexId, ... or plain uint32) as a new uint32 array.
template <class H>
py::array ids(std::span<const H> v) {
  std::vector<std::uint32_t> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    if constexpr (std::is_same_v<H, std::uint32_t>) out[i] = v[i];
    else out[i] = v[i].idx();
  }
  return take(std::move(out));
}
template <class H>
py::array ids(const std::vector<H>& v) {
  return ids(std::span<const H>(v));
}

/// Points from an (n,3) array of finite numbers (copied into the kernel's layout; read
/// through any strides, within the memory budget: array_convert.hpp).
std::vector<Vec3> points_from(const py::handle& points);
/// The same with NaN and inf allowed (for check_cells, which reports on raw tables).
std::vector<Vec3> points_from_allowing_nan(const py::handle& points);
/// Cells from an (m,8) array of non-negative integers below 2^32 (copied).
std::vector<HexCell> cells_from(const py::handle& cells);
/// Hex ids (or other uint32 ids) from a sequence or 1-D array of non-negative integers.
std::vector<std::uint32_t> index_list(const py::handle& values, const char* what);
/// One attribute from an array of n or (n,k) numbers: integer dtypes become int32 (range
/// checked), others float64.
Attribute attribute_from(const std::string& name, const py::handle& values, std::size_t entities);
/// An attribute as a new NumPy array: (n,) for one component, (n,k) otherwise.
py::array attribute_array(const Attribute& a);
/// All attributes of a set (or a list) as a dict name -> array.
py::dict attribute_dict(std::span<const Attribute> attrs);

/// h as a T, or TypeError "ARG must be EXPECTED, not TYPE" (pybind's own cast error names
/// neither the argument nor the type a user would write).
template <class T>
T arg_cast(const py::handle& h, const char* arg, const char* expected) {
  // Containers are not converted from other types (pybind would build a dict from a list).
  if constexpr (std::is_same_v<T, py::dict>) {
    if (!py::isinstance<py::dict>(h))
      throw py::type_error(std::string(arg) + " must be " + expected + ", not " +
                           py::str(py::type::handle_of(h).attr("__name__")).cast<std::string>());
  }
  try {
    return h.cast<T>();
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(arg) + " must be " + expected + ", not " +
                         py::str(py::type::handle_of(h).attr("__name__")).cast<std::string>());
  }
}

/// A report record (tools/cli/reports.hpp) written as Python objects: objects as dicts,
/// arrays as lists, strings, bools, None. Numbers by mode:
///  * AsJson: exactly what json.loads gives for the CLI's --json text of the record (a real
///    to the 10 digits printed, an int when printed without '.' or exponent, None when not
///    finite): the reports that the module promises equal to the CLI's (check, dual,
///    refine, plan, templates, info);
///  * Exact: reals as they are (NaN stays NaN) and integers() as a NumPy int64 array: the
///    records the module has always given at full precision (quality_table,
///    quality_histogram, Dual.sheet / chord).
class DictWriter final : public cli::RecordWriter {
 public:
  enum class Numbers { AsJson, Exact };
  explicit DictWriter(Numbers numbers);
  using cli::RecordWriter::value;
  cli::RecordWriter& begin_object() override;
  cli::RecordWriter& end_object() override;
  cli::RecordWriter& begin_array() override;
  cli::RecordWriter& end_array() override;
  cli::RecordWriter& key(const std::string& k) override;
  cli::RecordWriter& value(const std::string& s) override;
  cli::RecordWriter& value(double d) override;
  cli::RecordWriter& value(long long i) override;
  cli::RecordWriter& value(bool b) override;
  cli::RecordWriter& null() override;
  cli::RecordWriter& integers(std::span<const std::int64_t> v) override;
  /// The value written (once the outermost object or array is closed).
  [[nodiscard]] py::object result();

 private:
  void put(py::object v);
  Numbers numbers_;
  std::vector<py::object> stack_;
  std::vector<std::string> keys_;  // per open container: its key in the parent
  std::string key_;
  py::object result_;
};

/// The record that `write(writer)` writes, as Python objects (DictWriter).
template <class F>
py::object record(DictWriter::Numbers numbers, F&& write) {
  DictWriter w(numbers);
  write(w);
  return w.result();
}
/// The same for a report the CLI prints: equal to json.loads of its --json text.
template <class F>
py::object report(F&& write) {
  return record(DictWriter::Numbers::AsJson, std::forward<F>(write));
}

/// Registers hexdual.Error and its subclasses and translates the C++ exceptions to them.
void register_errors(py::module_& m);

}  // namespace hexdual::python
