// Shared machinery of the file formats (see io_common.hpp) and the public entry points
// of io.hpp: format selection, read_mesh and write_mesh.
#include "io_common.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <limits>

namespace hexdual::io {

std::string read_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw ParseError(path, 0, std::string("cannot open: ") + std::strerror(errno));
  std::string out;
  char buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) throw ParseError(path, 0, "read error (is it a directory?)");
  return out;
}

// ---- Reader ----

void Reader::skip_space() {
  while (pos_ < data_.size()) {
    const char c = data_[pos_];
    if (c == '\n') {
      ++line_;
      ++pos_;
    } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      ++pos_;
    } else if (comment_ != '\0' && c == comment_) {
      while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
    } else {
      break;
    }
  }
}

std::string_view Reader::next() {
  skip_space();
  token_line_ = line_;
  const std::size_t start = pos_;
  while (pos_ < data_.size()) {
    const char c = data_[pos_];
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') break;
    ++pos_;
  }
  return data_.substr(start, pos_ - start);
}

std::string_view Reader::peek() {
  const auto p = pos_;
  const auto l = line_;
  const auto tl = token_line_;
  const auto t = next();
  pos_ = p;
  line_ = l;
  token_line_ = tl;
  return t;
}

std::string_view Reader::expect_token(const char* what) {
  const auto t = next();
  if (t.empty()) fail(std::string("unexpected end of file, expected ") + what);
  return t;
}

void Reader::expect(std::string_view word) {
  const auto t = next();
  if (t != word)
    fail("expected '" + std::string(word) + "', found " + (t.empty() ? std::string("end of file") : "'" + std::string(t) + "'"));
}

std::string_view Reader::rest_of_line() {
  token_line_ = line_;
  const std::size_t start = pos_;
  while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
  std::string_view s = data_.substr(start, pos_ - start);
  if (pos_ < data_.size()) {
    ++pos_;
    ++line_;
  }
  if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
  return s;
}

std::int64_t Reader::next_int(const char* what) {
  const auto t = expect_token(what);
  std::int64_t v;
  if (!parse_int(t, v)) fail(std::string("expected an integer (") + what + "), found '" + std::string(t.substr(0, 40)) + "'");
  return v;
}

std::uint64_t Reader::next_count(const char* what) {
  const auto v = next_int(what);
  if (v < 0) fail(std::string("negative ") + what + " " + std::to_string(v));
  return static_cast<std::uint64_t>(v);
}

double Reader::next_double(const char* what) {
  const auto t = expect_token(what);
  double v;
  if (!parse_double(t, v)) fail(std::string("expected a number (") + what + "), found '" + std::string(t.substr(0, 40)) + "'");
  return v;
}

void Reader::check_fits(std::uint64_t count, std::uint64_t min_bytes, const char* what) const {
  const std::uint64_t rest = data_.size() - pos_;
  if (min_bytes == 0) min_bytes = 1;
  if (count > rest / min_bytes)
    fail(std::to_string(count) + " " + what + " cannot fit in the " + std::to_string(rest) +
         " bytes left after byte offset " + std::to_string(pos_) + " (truncated or corrupt count)");
}

void Reader::skip_to_next_line() {
  while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
  if (pos_ < data_.size()) {
    ++pos_;
    ++line_;
  }
}

std::string_view Reader::bytes(std::uint64_t n, const char* what) {
  if (n > data_.size() - pos_)
    throw ParseError(file_, token_line_,
                     std::string("binary ") + what + " at byte offset " + std::to_string(pos_) + " needs " +
                         std::to_string(n) + " bytes, only " + std::to_string(data_.size() - pos_) + " left (truncated)");
  const auto s = data_.substr(pos_, n);
  pos_ += n;
  return s;
}

bool parse_int(std::string_view s, std::int64_t& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && !s.empty();
}

bool parse_double(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  if (r.ec == std::errc::result_out_of_range) return false;
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// ---- scalars ----

std::size_t scalar_size(Scalar s) {
  switch (s) {
    case Scalar::Int8: case Scalar::UInt8: return 1;
    case Scalar::Int16: case Scalar::UInt16: return 2;
    case Scalar::Int32: case Scalar::UInt32: case Scalar::Float32: return 4;
    case Scalar::Int64: case Scalar::UInt64: case Scalar::Float64: return 8;
  }
  return 1;
}

bool scalar_is_float(Scalar s) { return s == Scalar::Float32 || s == Scalar::Float64; }

template <class Out>
static void decode_as(const char* p, std::size_t count, Scalar s, bool be, std::vector<Out>& out) {
  const std::size_t w = scalar_size(s);
  out.reserve(out.size() + count);
  for (std::size_t i = 0; i < count; ++i, p += w) {
    switch (s) {
      case Scalar::Int8: out.push_back(static_cast<Out>(static_cast<std::int8_t>(*p))); break;
      case Scalar::UInt8: out.push_back(static_cast<Out>(static_cast<std::uint8_t>(*p))); break;
      case Scalar::Int16: out.push_back(static_cast<Out>(load<std::int16_t>(p, be))); break;
      case Scalar::UInt16: out.push_back(static_cast<Out>(load<std::uint16_t>(p, be))); break;
      case Scalar::Int32: out.push_back(static_cast<Out>(load<std::int32_t>(p, be))); break;
      case Scalar::UInt32: out.push_back(static_cast<Out>(load<std::uint32_t>(p, be))); break;
      case Scalar::Int64: out.push_back(static_cast<Out>(load<std::int64_t>(p, be))); break;
      case Scalar::UInt64: {
        // Values beyond int64 are clamped to a value every index check refuses.
        const auto u = load<std::uint64_t>(p, be);
        out.push_back(u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())
                          ? static_cast<Out>(std::numeric_limits<std::int64_t>::max())
                          : static_cast<Out>(u));
        break;
      }
      case Scalar::Float32: {
        const double d = load<float>(p, be);
        if constexpr (std::is_integral_v<Out>) {
          out.push_back(std::isfinite(d) && std::fabs(d) < 9e18 ? static_cast<Out>(d) : std::numeric_limits<Out>::max());
        } else {
          out.push_back(d);
        }
        break;
      }
      case Scalar::Float64: {
        const double d = load<double>(p, be);
        if constexpr (std::is_integral_v<Out>) {
          out.push_back(std::isfinite(d) && std::fabs(d) < 9e18 ? static_cast<Out>(d) : std::numeric_limits<Out>::max());
        } else {
          out.push_back(d);
        }
        break;
      }
    }
  }
}

void decode_scalars(const char* p, std::size_t count, Scalar s, bool big_endian, std::vector<double>& out) {
  decode_as(p, count, s, big_endian, out);
}

void decode_ints(const char* p, std::size_t count, Scalar s, bool big_endian, std::vector<std::int64_t>& out) {
  decode_as(p, count, s, big_endian, out);
}

// ---- base64 ----

static constexpr char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

void base64_encode(std::string_view bytes, std::string& out) {
  out.reserve(out.size() + (bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  const auto u = [&](std::size_t k) { return static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[k])); };
  for (; i + 3 <= bytes.size(); i += 3) {
    const std::uint32_t v = (u(i) << 16) | (u(i + 1) << 8) | u(i + 2);
    out.push_back(kB64[(v >> 18) & 63]);
    out.push_back(kB64[(v >> 12) & 63]);
    out.push_back(kB64[(v >> 6) & 63]);
    out.push_back(kB64[v & 63]);
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t v = u(i) << 16;
    if (rest == 2) v |= u(i + 1) << 8;
    out.push_back(kB64[(v >> 18) & 63]);
    out.push_back(kB64[(v >> 12) & 63]);
    out.push_back(rest == 2 ? kB64[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
}

static int b64_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  if (c == '=') return 64;
  return -1;
}

std::size_t base64_decode(std::string_view text, std::size_t pos, std::size_t want, std::string& out) {
  while (out.size() < want) {
    int q[4];
    int got = 0;
    while (got < 4 && pos < text.size()) {
      const char c = text[pos];
      if (c == ' ' || c == '\n' || c == '\r' || c == '\t') {
        ++pos;
        continue;
      }
      const int v = b64_value(c);
      if (v < 0) {
        if (got == 0) return pos;  // the end of the encoded text (e.g. '<')
        throw Error("invalid base64 character at byte offset " + std::to_string(pos));
      }
      q[got++] = v;
      ++pos;
    }
    if (got == 0) break;
    if (got < 4) throw Error("truncated base64 group at byte offset " + std::to_string(pos));
    if (q[0] == 64 || q[1] == 64 || (q[2] == 64 && q[3] != 64))
      throw Error("misplaced base64 padding before byte offset " + std::to_string(pos));
    const std::uint32_t v = (static_cast<std::uint32_t>(q[0]) << 18) | (static_cast<std::uint32_t>(q[1]) << 12) |
                            (static_cast<std::uint32_t>(q[2] & 63) << 6) | static_cast<std::uint32_t>(q[3] & 63);
    out.push_back(static_cast<char>((v >> 16) & 0xff));
    if (q[2] != 64) out.push_back(static_cast<char>((v >> 8) & 0xff));
    if (q[3] != 64) out.push_back(static_cast<char>(v & 0xff));
  }
  return pos;
}

// ---- output ----

void append_double(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

Sink& Sink::operator<<(double v) {
  append_double(buf_, v);
  if (buf_.size() >= (1u << 20)) flush();
  return *this;
}

Sink& Sink::operator<<(std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  buf_.append(buf, r.ptr);
  if (buf_.size() >= (1u << 20)) flush();
  return *this;
}

void Sink::flush() {
  if (!buf_.empty() && std::fwrite(buf_.data(), 1, buf_.size(), f_) != buf_.size())
    throw Error(std::string("write failed: ") + std::strerror(errno));
  buf_.clear();
}

void write_atomically(const std::string& path, const std::function<void(Sink&)>& body) {
  static std::atomic<unsigned> counter{0};
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  // "x": never clobber an existing file of that name.
  std::FILE* f = std::fopen(tmp.c_str(), "wbx");
  if (!f) throw Error(path + ": cannot create a temporary file beside it: " + std::strerror(errno));
  try {
    Sink sink(f);
    body(sink);
    sink.flush();
    if (std::fflush(f) != 0) throw Error(std::string("write failed: ") + std::strerror(errno));
    const int rc = std::fclose(f);
    f = nullptr;
    if (rc != 0) throw Error(std::string("write failed: ") + std::strerror(errno));
    if (std::rename(tmp.c_str(), path.c_str()) != 0) throw Error(std::string("cannot rename into place: ") + std::strerror(errno));
  } catch (const std::exception& e) {
    if (f) std::fclose(f);
    std::remove(tmp.c_str());
    const std::string msg = e.what();
    if (msg.rfind(path, 0) == 0) throw;
    throw Error(path + ": " + msg);
  }
}

// ---- assembly ----

HexMesh assemble(const std::string& file, RawMesh raw) {
  const std::size_t np = raw.points.size(), nc = raw.cells.size();
  for (const auto& a : raw.point_data)
    if (a.size() != np * static_cast<std::size_t>(a.components))
      throw ParseError(file, 0, "point data '" + a.name + "' has " + std::to_string(a.size()) + " values for " +
                                    std::to_string(np) + " points");
  for (const auto& a : raw.cell_data)
    if (a.size() != nc * static_cast<std::size_t>(a.components))
      throw ParseError(file, 0, "cell data '" + a.name + "' has " + std::to_string(a.size()) + " values for " +
                                    std::to_string(nc) + " cells");
  HexMesh mesh;
  try {
    mesh = HexMesh(std::move(raw.points), std::move(raw.cells));
  } catch (const TopologyError& e) {
    throw TopologyError(e.kind(), e.hex(), file + ": " + e.what());
  } catch (const ParseError&) {
    throw;
  } catch (const Error& e) {
    throw Error(file + ": " + e.what());
  }
  for (auto& a : raw.point_data) mesh.vertex_attributes().insert(std::move(a));
  for (auto& a : raw.cell_data) mesh.hex_attributes().insert(std::move(a));
  return mesh;
}

bool to_int32(const std::vector<double>& v, std::vector<std::int32_t>& out) {
  out.clear();
  out.reserve(v.size());
  for (double d : v) {
    if (!(d >= -2147483648.0 && d <= 2147483647.0) || d != std::floor(d)) return false;
    out.push_back(static_cast<std::int32_t>(d));
  }
  return true;
}

std::string escape_name(const std::string& name) {
  std::string out;
  for (char c : name) {
    if (c == ' ') out += "%20";
    else if (c == '\t' || c == '\n' || c == '\r') out += '_';
    else out += c;
  }
  return out.empty() ? std::string("unnamed") : out;
}

std::string unescape_name(std::string_view name) {
  std::string out;
  for (std::size_t i = 0; i < name.size(); ++i) {
    if (name[i] == '%' && i + 2 < name.size() && name[i + 1] == '2' && name[i + 2] == '0') {
      out += ' ';
      i += 2;
    } else {
      out += name[i];
    }
  }
  return out;
}

}  // namespace hexdual::io

namespace hexdual {

static std::string lower_ext(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string e = path.substr(dot + 1);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

MeshFormat format_from_path(const std::string& path) {
  const std::string e = lower_ext(path);
  if (e == "vtk") return MeshFormat::VtkLegacy;
  if (e == "vtu") return MeshFormat::Vtu;
  if (e == "mesh") return MeshFormat::Medit;
  if (e == "msh") return MeshFormat::Gmsh41;
  if (e == "ovm") return MeshFormat::Ovm;
  throw Error(path + ": unknown mesh file extension '" + e + "' (use .vtk .vtu .mesh .msh .ovm or give a format)");
}

MeshFormat format_from_name(const std::string& name) {
  std::string n = name;
  for (char& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (n == "vtk" || n == "vtk-legacy" || n == "legacy") return MeshFormat::VtkLegacy;
  if (n == "vtu") return MeshFormat::Vtu;
  if (n == "mesh" || n == "medit") return MeshFormat::Medit;
  if (n == "msh2" || n == "gmsh2" || n == "gmsh22" || n == "msh22") return MeshFormat::Gmsh22;
  if (n == "msh" || n == "msh4" || n == "gmsh" || n == "gmsh4" || n == "gmsh41" || n == "msh41") return MeshFormat::Gmsh41;
  if (n == "ovm" || n == "openvolumemesh") return MeshFormat::Ovm;
  throw Error("unknown mesh format '" + name + "' (vtk, vtu, mesh, msh2, msh4, ovm)");
}

RawMesh read_raw_mesh(const std::string& path, MeshFormat format) {
  if (format == MeshFormat::Auto) format = format_from_path(path);
  const std::string data = io::read_file(path);
  switch (format) {
    case MeshFormat::VtkLegacy: return io::read_vtk(path, data);
    case MeshFormat::Vtu: return io::read_vtu(path, data);
    case MeshFormat::Medit: return io::read_medit(path, data);
    case MeshFormat::Gmsh22:
    case MeshFormat::Gmsh41: return io::read_gmsh(path, data);
    case MeshFormat::Ovm: return io::read_ovm(path, data);
    case MeshFormat::Auto: break;
  }
  throw Error(path + ": no format");
}

HexMesh read_mesh(const std::string& path, MeshFormat format) {
  return io::assemble(path, read_raw_mesh(path, format));
}

void write_mesh(const HexMesh& mesh, const std::string& path, const WriteOptions& options) {
  MeshFormat format = options.format == MeshFormat::Auto ? format_from_path(path) : options.format;
  if (format == MeshFormat::VtkLegacy && options.vtk_version != "3.0" && options.vtk_version != "4.2" &&
      options.vtk_version != "5.1")
    throw Error(path + ": VTK legacy version must be 3.0, 4.2 or 5.1, not '" + options.vtk_version + "'");
  io::write_atomically(path, [&](io::Sink& out) {
    switch (format) {
      case MeshFormat::VtkLegacy: io::write_vtk(mesh, out, options); break;
      case MeshFormat::Vtu: io::write_vtu(mesh, out, options); break;
      case MeshFormat::Medit: io::write_medit(mesh, out); break;
      case MeshFormat::Gmsh22: io::write_gmsh(mesh, out, false); break;
      case MeshFormat::Gmsh41: io::write_gmsh(mesh, out, true); break;
      case MeshFormat::Ovm: io::write_ovm(mesh, out); break;
      case MeshFormat::Auto: break;
    }
  });
}

}  // namespace hexdual
