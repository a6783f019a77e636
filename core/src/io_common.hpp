// Internal helpers shared by the file-format readers and writers (io_*.cpp):
// whole-file input with a line-counting tokenizer, bounds checks against the file
// size, big/little-endian scalars, base64, atomic output, number formatting, and the
// assembly of a HexMesh with its attributes from parsed arrays.
#pragma once

// GCC 12 reports a false -Wrestrict inside std::string's operator+ once it is inlined
// into the error-message code below (GCC bug 105651); it is not a real overlap.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include <bit>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "hexdual/core/attributes.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/io.hpp"

namespace hexdual::io {

/// The whole content of `path`; ParseError (line 0) if it cannot be read.
std::string read_file(const std::string& path);

/// A cursor over a text (or mixed text/binary) buffer that counts lines, so every
/// error can name "FILE:LINE". Tokens are whitespace-separated.
class Reader {
 public:
  Reader(std::string file, std::string_view data) : file_(std::move(file)), data_(data) {}

  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] std::string_view data() const { return data_; }
  [[nodiscard]] std::size_t pos() const { return pos_; }
  [[nodiscard]] std::size_t line() const { return line_; }
  /// Line of the last token returned by next().
  [[nodiscard]] std::size_t token_line() const { return token_line_; }
  [[nodiscard]] std::size_t remaining() const { return data_.size() - pos_; }
  [[nodiscard]] bool at_end() {
    skip_space();
    return pos_ >= data_.size();
  }

  [[noreturn]] void fail(const std::string& message) const { throw ParseError(file_, token_line_, message); }
  [[noreturn]] void fail_here(const std::string& message) const { throw ParseError(file_, line_, message); }

  /// Skips whitespace (and, if set, comment lines starting with comment_char).
  void skip_space();
  /// The next token; an empty view at the end of the data.
  std::string_view next();
  /// The next token, which must exist; `what` names it in the error.
  std::string_view expect_token(const char* what);
  /// The next token must equal `word` (case-sensitive).
  void expect(std::string_view word);
  /// The next token without consuming it.
  std::string_view peek();
  /// The rest of the current line (without the newline), consumed including the newline.
  std::string_view rest_of_line();
  /// True if a token follows on the current line.
  [[nodiscard]] bool more_on_line() const {
    for (std::size_t p = pos_; p < data_.size() && data_[p] != '\n'; ++p)
      if (data_[p] != ' ' && data_[p] != '\t' && data_[p] != '\r') return true;
    return false;
  }
  /// Skips the rest of the current line.
  void skip_line() { (void)rest_of_line(); }

  std::int64_t next_int(const char* what);
  std::uint64_t next_count(const char* what);
  double next_double(const char* what);

  /// A count of items that each take at least `min_bytes` of the remaining input:
  /// refuses counts the file cannot hold before anything is allocated.
  void check_fits(std::uint64_t count, std::uint64_t min_bytes, const char* what) const;

  /// Binary: after a header line, skips to just past its newline.
  void skip_to_next_line();
  /// Binary: `n` bytes from the current position (bounds-checked), advancing past them.
  std::string_view bytes(std::uint64_t n, const char* what);

  void set_comment_char(char c) { comment_ = c; }
  void seek(std::size_t pos) { pos_ = pos; }
  void seek(std::size_t pos, std::size_t line) {
    pos_ = pos;
    line_ = token_line_ = line;
  }

 private:
  std::string file_;
  std::string_view data_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  std::size_t token_line_ = 1;
  char comment_ = '\0';
};

/// Parses a whole token as a number; false if it is not one.
bool parse_int(std::string_view s, std::int64_t& out);
bool parse_double(std::string_view s, double& out);

// ---- binary scalars ----
template <class T>
T load(const char* p, bool big_endian) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if ((std::endian::native == std::endian::big) != big_endian) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    std::memcpy(&v, b, sizeof(T));
  }
  return v;
}

template <class T>
void store(std::string& out, T v, bool big_endian) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if ((std::endian::native == std::endian::big) != big_endian)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

/// Scalar types of the formats' binary and text arrays.
enum class Scalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };
[[nodiscard]] std::size_t scalar_size(Scalar s);
[[nodiscard]] bool scalar_is_float(Scalar s);
/// Decodes `count` values of type s at p as doubles (exact for every int32 and float).
void decode_scalars(const char* p, std::size_t count, Scalar s, bool big_endian, std::vector<double>& out);
/// Decodes integers exactly (floats are truncated; callers refuse float index arrays).
void decode_ints(const char* p, std::size_t count, Scalar s, bool big_endian, std::vector<std::int64_t>& out);

// ---- base64 ----
/// Appends the base64 encoding of `bytes` to out (with padding).
void base64_encode(std::string_view bytes, std::string& out);
/// Decodes base64 starting at text[pos], skipping whitespace, until `want` bytes are
/// in out (or the text ends). Padding may occur between concatenated encoded blocks,
/// as VTK writes the block header and the data as separate streams. Returns the text
/// position after the last group used; throws Error on an invalid character.
std::size_t base64_decode(std::string_view text, std::size_t pos, std::size_t want, std::string& out);

// ---- output ----
/// Buffered output for the writers.
class Sink {
 public:
  explicit Sink(std::FILE* f) : f_(f) { buf_.reserve(1 << 20); }
  Sink& operator<<(std::string_view s) {
    buf_.append(s);
    if (buf_.size() >= (1u << 20)) flush();
    return *this;
  }
  Sink& operator<<(char c) {
    buf_.push_back(c);
    return *this;
  }
  Sink& operator<<(double v);
  Sink& operator<<(std::int64_t v);
  Sink& operator<<(std::uint64_t v) { return *this << static_cast<std::int64_t>(v); }
  Sink& operator<<(std::int32_t v) { return *this << static_cast<std::int64_t>(v); }
  Sink& operator<<(std::uint32_t v) { return *this << static_cast<std::int64_t>(v); }
  void raw(std::string_view s) { *this << s; }
  void flush();

 private:
  std::FILE* f_;
  std::string buf_;
};

/// Shortest text that reads back to exactly v (round-trip exact, like %.17g but shorter).
void append_double(std::string& out, double v);

/// Writes a file atomically: `body` writes into a temporary file beside `path`, which is
/// renamed to `path` when body returns; on any error the temporary is removed, the
/// target is untouched, and the error is rethrown (as Error naming path).
void write_atomically(const std::string& path, const std::function<void(Sink&)>& body);

// ---- mesh assembly ----
/// Builds the mesh; kernel TopologyErrors are rethrown with the file name prefixed,
/// attribute size mismatches as ParseError.
HexMesh assemble(const std::string& file, RawMesh raw);

/// Converts integral doubles to an int32 attribute (false if one is not an int32).
bool to_int32(const std::vector<double>& v, std::vector<std::int32_t>& out);

/// Spaces in names cannot appear in whitespace-separated formats: written as %20.
std::string escape_name(const std::string& name);
std::string unescape_name(std::string_view name);

// ---- the formats ----
RawMesh read_vtk(const std::string& path, std::string_view data);
void write_vtk(const HexMesh& mesh, Sink& out, const WriteOptions& options);
RawMesh read_vtu(const std::string& path, std::string_view data);
void write_vtu(const HexMesh& mesh, Sink& out, const WriteOptions& options);
RawMesh read_medit(const std::string& path, std::string_view data);
void write_medit(const HexMesh& mesh, Sink& out);
RawMesh read_gmsh(const std::string& path, std::string_view data);
void write_gmsh(const HexMesh& mesh, Sink& out, bool v41);
RawMesh read_ovm(const std::string& path, std::string_view data);
void write_ovm(const HexMesh& mesh, Sink& out);

}  // namespace hexdual::io
