// The writer every report record is written through (records.hpp, reports.cpp), so that
// one description of a record serves both front ends: the CLI's JSON text (Json, cli.hpp)
// and the Python module's dicts (tools/python/py_records.cpp). A record is a function that
// calls, in order, key() and value() / begin_object() / begin_array() ... on a writer: the
// keys are written once, in one place, and the two writers cannot disagree on them.
//
// The calls form one JSON value: inside an object every value is preceded by key(); an
// array's elements have none. Numbers: value(long long) for every integer (the record casts
// unsigned counts, all below 2^63), value(double) for every real (a non-finite one is JSON's
// null), integers() for an array of integers (Python may make it a NumPy array).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace hexdual::cli {

class RecordWriter {
 public:
  virtual ~RecordWriter() = default;
  virtual RecordWriter& begin_object() = 0;
  virtual RecordWriter& end_object() = 0;
  virtual RecordWriter& begin_array() = 0;
  virtual RecordWriter& end_array() = 0;
  virtual RecordWriter& key(const std::string& k) = 0;
  virtual RecordWriter& value(const std::string& s) = 0;
  virtual RecordWriter& value(double d) = 0;
  virtual RecordWriter& value(long long i) = 0;
  virtual RecordWriter& value(bool b) = 0;
  virtual RecordWriter& null() = 0;
  /// An array of integers: [a, b, ...] in JSON.
  virtual RecordWriter& integers(std::span<const std::int64_t> v) {
    begin_array();
    for (std::int64_t x : v) value(static_cast<long long>(x));
    return end_array();
  }

  RecordWriter& value(const char* s) { return value(std::string(s)); }
  RecordWriter& value(int i) { return value(static_cast<long long>(i)); }
  RecordWriter& value(unsigned i) { return value(static_cast<long long>(i)); }
  RecordWriter& value(long i) { return value(static_cast<long long>(i)); }
  RecordWriter& value(std::size_t i) { return value(static_cast<long long>(i)); }
};

}  // namespace hexdual::cli
