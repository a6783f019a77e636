// DictWriter: the report records (tools/cli/reports.hpp) written as Python objects
// instead of JSON text, so that the module's dicts and the CLI's --json come from one
// description of each record (hexdual_py.hpp states the two number modes).
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "hexdual_py.hpp"

namespace hexdual::python {

DictWriter::DictWriter(Numbers numbers) : numbers_(numbers) {}

void DictWriter::put(py::object v) {
  if (stack_.empty()) {
    result_ = std::move(v);
    return;
  }
  py::object& top = stack_.back();
  if (py::isinstance<py::dict>(top)) {
    top.cast<py::dict>()[py::str(key_)] = std::move(v);
  } else {
    top.cast<py::list>().append(std::move(v));
  }
}

// A container remembers the key it goes under in its parent (key_ is overwritten by the
// container's own keys before it is closed).
cli::RecordWriter& DictWriter::begin_object() {
  stack_.push_back(py::dict());
  keys_.push_back(key_);
  return *this;
}
cli::RecordWriter& DictWriter::begin_array() {
  stack_.push_back(py::list());
  keys_.push_back(key_);
  return *this;
}
cli::RecordWriter& DictWriter::end_object() {
  py::object done = std::move(stack_.back());
  stack_.pop_back();
  key_ = std::move(keys_.back());
  keys_.pop_back();
  put(std::move(done));
  return *this;
}
cli::RecordWriter& DictWriter::end_array() { return end_object(); }
cli::RecordWriter& DictWriter::key(const std::string& k) {
  key_ = k;
  return *this;
}
cli::RecordWriter& DictWriter::value(const std::string& s) {
  put(py::str(s));
  return *this;
}
cli::RecordWriter& DictWriter::value(long long i) {
  put(py::int_(i));
  return *this;
}
cli::RecordWriter& DictWriter::value(bool b) {
  put(py::bool_(b));
  return *this;
}
cli::RecordWriter& DictWriter::null() {
  put(py::none());
  return *this;
}
cli::RecordWriter& DictWriter::value(double d) {
  if (numbers_ == Numbers::Exact) {
    put(py::float_(d));
    return *this;
  }
  // As json.loads reads the CLI's text (cli::Json::value(double)): null when not finite,
  // else the 10 significant digits printed, an int when that text has no '.' or exponent.
  if (!std::isfinite(d)) return null();
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", d);
  if (std::strpbrk(buf, ".eE") == nullptr) {
    put(py::int_(std::strtoll(buf, nullptr, 10)));
  } else {
    put(py::float_(std::strtod(buf, nullptr)));
  }
  return *this;
}
cli::RecordWriter& DictWriter::integers(std::span<const std::int64_t> v) {
  if (numbers_ == Numbers::AsJson) return cli::RecordWriter::integers(v);
  put(take(std::vector<std::int64_t>(v.begin(), v.end())));
  return *this;
}

py::object DictWriter::result() { return std::move(result_); }

}  // namespace hexdual::python
