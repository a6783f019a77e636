// Errors thrown by hexdual. Every message names where the problem is: the file and
// line for input errors, the entity (hex, face, vertex) for topology errors.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hexdual {

/// User text (a file's token, an argument, an attribute name) made safe to quote in a
/// one-line message: control characters and bytes >= 0x7f that are not valid UTF-8 as
/// \n, \t, \r or \xNN, a backslash as \\; longer than `max` bytes, cut with "...".
/// Every error that quotes user text goes through this (or quote()).
[[nodiscard]] std::string escape_text(std::string_view text, std::size_t max = 80);
/// escape_text between single quotes: 'text'.
[[nodiscard]] std::string quote(std::string_view text, std::size_t max = 80);
/// A number for a message: %g (1e+308, not the 309 digits of std::to_string).
[[nodiscard]] std::string short_number(double v);

/// Base of every hexdual error; what() is a complete one-line message.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file could not be read or parsed. what() is "FILE:LINE: message" (LINE omitted when 0).
class ParseError : public Error {
 public:
  ParseError(std::string file, std::size_t line, const std::string& message)
      : Error(format(file, line, message)), file_(std::move(file)), line_(line) {}
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] std::size_t line() const { return line_; }

 private:
  // Built with append(): GCC 12 warns falsely (-Wrestrict, bug 105329) on the inlined
  // operator+ chain when optimising.
  static std::string format(const std::string& file, std::size_t line, const std::string& message) {
    std::string s = file;
    if (line) s.append(":").append(std::to_string(line));
    s.append(": ").append(message);
    return s;
  }
  std::string file_;
  std::size_t line_;
};

/// The cells do not form a valid hex mesh. kind() says which rule broke;
/// hex() names the first offending hex (by its index in the input cell list).
class TopologyError : public Error {
 public:
  enum class Kind { NodeCount, IdOutOfRange, RepeatedNode, FaceOverShared, InconsistentOrientation, NotAHexMesh };
  TopologyError(Kind kind, std::uint32_t hex, const std::string& message)
      : Error(message), kind_(kind), hex_(hex) {}
  [[nodiscard]] Kind kind() const { return kind_; }
  [[nodiscard]] std::uint32_t hex() const { return hex_; }

 private:
  Kind kind_;
  std::uint32_t hex_;
};

}  // namespace hexdual
