// Helpers shared by the file-format tests: a small attributed mesh, a scratch
// directory, mesh comparison, file writing and "this must fail cleanly" checks.
#pragma once

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <unistd.h>

#include "hexdual/core/error.hpp"
#include "hexdual/core/geometry.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/io.hpp"

namespace iotest {

using namespace hexdual;
namespace fs = std::filesystem;

/// A fresh directory per test process, removed when the process exits.
inline const fs::path& scratch() {
  struct Dir {
    fs::path path;
    Dir() : path(fs::temp_directory_path() / ("hexdual_io_test_" + std::to_string(::getpid()))) { fs::create_directories(path); }
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

inline std::string tmp(const std::string& name) { return (scratch() / name).string(); }

/// nx*ny*nz lattice with non-integral coordinates (so ASCII round trips test exactness),
/// int and double hex data (1 and 3 components) and int and double point data.
inline HexMesh attributed_lattice(int nx, int ny, int nz) {
  std::vector<Vec3> pts;
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) pts.push_back({i * 0.1 + 1e-3 * j, j / 3.0, k * 1.7 + 1.0 / 7.0 * i});
  auto id = [&](int i, int j, int k) { return static_cast<std::uint32_t>(i + (nx + 1) * (j + (ny + 1) * k)); };
  std::vector<HexCell> cells;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        cells.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                         id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  HexMesh m(std::move(pts), std::move(cells));
  auto mat = m.hex_attributes().add<std::int32_t>("material");
  auto q = m.hex_attributes().add<double>("quality");
  auto ijk = m.hex_attributes().add<std::int32_t>("ijk", 3);
  for (std::size_t h = 0; h < m.n_hexes(); ++h) {
    mat[h] = static_cast<std::int32_t>(h % 3) - 1;
    q[h] = 1.0 / (static_cast<double>(h) + 3.0);
    for (int c = 0; c < 3; ++c) ijk[3 * h + c] = static_cast<std::int32_t>(h * 10 + c);
  }
  auto temp = m.vertex_attributes().add<double>("temperature");
  auto vid = m.vertex_attributes().add<std::int32_t>("vid");
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    temp[v] = std::sqrt(static_cast<double>(v) + 0.5);
    vid[v] = static_cast<std::int32_t>(v * 7) - 100;
  }
  return m;
}

inline void check_same_geometry(const HexMesh& a, const HexMesh& b) {
  REQUIRE(a.n_vertices() == b.n_vertices());
  REQUIRE(a.n_hexes() == b.n_hexes());
  for (std::size_t i = 0; i < a.n_vertices(); ++i) {
    const auto& p = a.points()[i];
    const auto& q = b.points()[i];
    CHECK(p.x == q.x);
    CHECK(p.y == q.y);
    CHECK(p.z == q.z);
  }
  for (std::size_t h = 0; h < a.n_hexes(); ++h) CHECK(a.cells()[h] == b.cells()[h]);
}

/// b has attribute `name` with the same values as a's (as doubles if `as_double`).
inline void check_attribute(const AttributeSet& a, const AttributeSet& b, const std::string& name, bool as_double = false) {
  const Attribute* x = a.find(name);
  const Attribute* y = b.find(name);
  REQUIRE(x != nullptr);
  INFO("attribute " << name);
  REQUIRE(y != nullptr);
  CHECK(x->components == y->components);
  if (!as_double) {
    CHECK(x->is_int() == y->is_int());
    CHECK(x->values == y->values);
    return;
  }
  REQUIRE(!y->is_int());
  const auto& yd = std::get<AttributeValues<double>>(y->values);
  REQUIRE(yd.size() == x->size());
  for (std::size_t i = 0; i < yd.size(); ++i) {
    const double xv = x->is_int() ? static_cast<double>(std::get<AttributeValues<std::int32_t>>(x->values)[i])
                                  : std::get<AttributeValues<double>>(x->values)[i];
    CHECK(xv == yd[i]);
  }
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

inline std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

inline std::string fixture(const std::string& name) { return std::string(HEXDUAL_TEST_DATA) + "/io/" + name; }

/// Reading must throw a hexdual::Error whose message names the file (and ":LINE:" when
/// line_expected), never crash.
inline std::string expect_read_error(const std::string& path, bool line_expected, MeshFormat f = MeshFormat::Auto) {
  try {
    (void)read_mesh(path, f);
  } catch (const ParseError& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find(path) != std::string::npos);
    if (line_expected) CHECK(e.line() > 0);
    return msg;
  } catch (const Error& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find(path) != std::string::npos);
    return msg;
  }
  FAIL("no error reading " << path);
  return {};
}

/// Replaces the first `from` in `text` by `to`, writes it to `path`, and checks that
/// reading fails with an error naming "path:" (a line) and containing `expect`.
inline void expect_corruption_error(std::string text, const std::string& from, const std::string& to,
                                    const std::string& path, const std::string& expect) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  write_text(path, text);
  const std::string msg = expect_read_error(path, true);
  INFO(msg);
  CHECK(msg.find(path + ":") != std::string::npos);
  CHECK(msg.find(expect) != std::string::npos);
}

/// Cuts `text` at many offsets and checks each prefix fails cleanly (or, rarely, parses:
/// a prefix that is a complete file is allowed, e.g. cut inside a trailing section).
inline void truncation_sweep(const std::string& text, const std::string& ext, MeshFormat f = MeshFormat::Auto,
                             std::size_t step = 1) {
  const std::string path = tmp("cut" + ext);
  for (std::size_t cut = 0; cut < text.size(); cut += step) {
    write_text(path, text.substr(0, cut));
    try {
      (void)read_mesh(path, f);
    } catch (const Error& e) {
      const std::string msg = e.what();
      INFO("cut at " << cut << ": " << msg);
      CHECK(msg.find(path) != std::string::npos);
    }
  }
  std::remove(path.c_str());
}

inline double min_volume(const HexMesh& m) {
  double v = HUGE_VAL;
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h) v = std::min(v, hex_volume(m.hex_points(HexId(h))));
  return v;
}

/// The 2-hex fixture used by every format: points on a 3x2x2 lattice, x fastest.
inline const std::uint32_t kTwoHex[2][8] = {{0, 1, 4, 3, 6, 7, 10, 9}, {1, 2, 5, 4, 7, 8, 11, 10}};
inline Vec3 two_hex_point(int i) { return {double(i % 3), double((i / 3) % 2), double(i / 6)}; }

/// Checks counts, coordinates, connectivity and orientation of the 2-hex fixture.
inline void check_two_hex(const HexMesh& m) {
  REQUIRE(m.n_hexes() == 2);
  REQUIRE(m.n_vertices() == 12);
  for (int i = 0; i < 12; ++i) CHECK(m.points()[i] == two_hex_point(i));
  for (int h = 0; h < 2; ++h)
    for (int k = 0; k < 8; ++k) CHECK(m.cells()[h][k] == kTwoHex[h][k]);
  CHECK(min_volume(m) == Approx(1.0));
  CHECK(m.n_faces() == 11);
}


}  // namespace iotest
