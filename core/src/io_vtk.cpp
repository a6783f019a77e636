// VTK legacy (.vtk) reader and writer: "# vtk DataFile Version 3.0 / 4.2 / 5.1",
// ASCII or BINARY (big-endian, as the legacy format specifies), DATASET
// UNSTRUCTURED_GRID with hexahedra (cell type 12). Version 5.1 stores cells as
// OFFSETS + CONNECTIVITY arrays instead of "count id id ..." rows. Files with other
// cells beside the hexes (quads, lines, tets, ...) are split by split_vtk_cells
// (io_mixed.hpp): quads become side sets, the rest is skipped or refused; cell data
// keeps the hexes' rows. Side sets are written back as quads after the hexes, with the
// int cell array "side_set" (0 on the hexes, the set's id on its quads; other cell
// arrays hold 0 there). An all-hex file (CELL_TYPES all 12, 5.1 OFFSETS 0, 8, 16, ...) is
// read streaming, its types and offsets checked as they come and never stored; the
// first other value switches to the stored arrays of the mixed path (read_unless_regular).
// POINT_DATA / CELL_DATA: SCALARS (any component count), VECTORS, NORMALS, TENSORS,
// GLOBAL_IDS, PEDIGREE_IDS and FIELD arrays become attributes (integer types int32,
// floating types float64); LOOKUP_TABLE, COLOR_SCALARS, TEXTURE_COORDINATES and
// METADATA blocks are skipped.
#include <algorithm>
#include <cmath>
#include <limits>

#include "io_common.hpp"
#include "io_mixed.hpp"

namespace hexdual::io {
namespace {

/// Reads the n values of `v`, storing none while value i is expected(i) -- what an all-hex
/// file's arrays hold (CELL_TYPES all 12, 5.1 OFFSETS 0, 8, 16, ...), streamed as the
/// cells are -- and, from the first that is not, all n into `out` (the earlier ones as
/// expected(i)) for the mixed-cell path. True (out empty) when every value was expected.
template <class Expected>
bool read_unless_regular(Values& v, std::uint64_t n, Expected expected, std::vector<std::int64_t>& out) {
  out.clear();
  constexpr std::size_t kChunk = 4096;
  std::int64_t buf[kChunk];
  bool regular = true;
  for (std::uint64_t seen = 0; seen < n;) {
    const std::size_t k = v.next(buf, static_cast<std::size_t>(std::min<std::uint64_t>(n - seen, kChunk)));
    if (k == 0) v.fail_at(seen, std::to_string(seen) + " values, expected " + std::to_string(n) + " (truncated?)");
    if (regular) {
      std::size_t j = 0;
      while (j < k && buf[j] == expected(seen + j)) ++j;
      if (j < k) {
        regular = false;
        out.reserve(static_cast<std::size_t>(n));
        for (std::uint64_t i = 0; i < seen; ++i) out.push_back(expected(i));
      }
    }
    if (!regular) out.insert(out.end(), buf, buf + k);
    seen += k;
  }
  return regular;
}

bool scalar_from_vtk(std::string_view t, Scalar& s) {
  if (t == "unsigned_char") s = Scalar::UInt8;
  else if (t == "char" || t == "vtktypeint8") s = Scalar::Int8;
  else if (t == "unsigned_short" || t == "vtktypeuint16") s = Scalar::UInt16;
  else if (t == "short" || t == "vtktypeint16") s = Scalar::Int16;
  else if (t == "unsigned_int" || t == "vtktypeuint32") s = Scalar::UInt32;
  else if (t == "int" || t == "vtktypeint32") s = Scalar::Int32;
  // VTK writes long as the platform's long: 8 bytes on the LP64 systems hexdual targets.
  else if (t == "unsigned_long" || t == "vtktypeuint64") s = Scalar::UInt64;
  else if (t == "long" || t == "vtktypeint64" || t == "vtkIdType") s = Scalar::Int64;
  else if (t == "float" || t == "vtktypefloat32") s = Scalar::Float32;
  else if (t == "double" || t == "vtktypefloat64") s = Scalar::Float64;
  else return false;
  return true;
}

class VtkReader {
 public:
  VtkReader(const std::string& path, const Input& in) : r_(path, in.data(), &in) {}

  RawMesh read() {
    header();
    while (true) {
      const auto kw = r_.next();
      if (kw.empty()) break;
      if (kw == "POINTS") points();
      else if (kw == "CELLS") cells();
      else if (kw == "CELL_TYPES") cell_types();
      else if (kw == "POINT_DATA") data_section(true);
      else if (kw == "CELL_DATA") data_section(false);
      else if (kw == "FIELD") field(current_);  // dataset-level FIELD (before any *_DATA) is dropped
      else if (kw == "METADATA") metadata();
      else if (current_ && data_keyword(kw)) continue;
      else r_.fail("unexpected keyword '" + std::string(kw.substr(0, 40)) + "'");
    }
    if (!have_points_) r_.fail_here("no POINTS section");
    if (!have_cells_) r_.fail_here("no CELLS section");
    if (!have_types_) r_.fail_here("no CELL_TYPES section");
    if (split_) split_vtk_cells(r_.file(), types_line_, raw_, file_cells_);
    return std::move(raw_);
  }

 private:
  void header() {
    const auto l1 = r_.rest_of_line();
    constexpr std::string_view magic = "# vtk DataFile Version";
    if (l1.substr(0, magic.size()) != magic) r_.fail("not a VTK legacy file (expected '# vtk DataFile Version x.y')");
    auto ver = l1.substr(magic.size());
    while (!ver.empty() && ver.front() == ' ') ver.remove_prefix(1);
    double v = 0;
    const auto sp = ver.find(' ');
    if (!parse_double(ver.substr(0, sp), v) || v < 1.0 || v >= 6.0)
      r_.fail("unsupported VTK legacy version '" + std::string(ver.substr(0, 20)) + "'");
    v51_ = v >= 5.0;
    (void)r_.rest_of_line();  // title
    const auto fmt = r_.expect_token("ASCII or BINARY");
    if (fmt == "ASCII") binary_ = false;
    else if (fmt == "BINARY") binary_ = true;
    else r_.fail("expected ASCII or BINARY, found '" + std::string(fmt.substr(0, 40)) + "'");
    r_.expect("DATASET");
    const auto ds = r_.expect_token("dataset type");
    if (ds != "UNSTRUCTURED_GRID")
      r_.fail("dataset '" + std::string(ds.substr(0, 40)) + "' is not supported (only UNSTRUCTURED_GRID)");
  }

  Scalar type_token() {
    const auto t = r_.expect_token("data type");
    Scalar s;
    if (!scalar_from_vtk(t, s)) r_.fail("unsupported data type '" + std::string(t.substr(0, 40)) + "'");
    return s;
  }

  /// The next `count` values of type s: ASCII tokens, or big-endian bytes after the
  /// header line (the reader moves past them at once; the values are decoded from the
  /// mapped file as they are consumed).
  std::unique_ptr<Values> values(std::uint64_t count, Scalar s, const char* what) {
    if (binary_) {
      const std::size_t line = r_.token_line();
      r_.skip_to_next_line();
      const std::size_t w = scalar_size(s);
      if (count > r_.remaining() / w)
        throw ParseError(r_.file(), line,
                         std::string("binary ") + what + " at byte offset " + std::to_string(r_.pos()) + ": " +
                             std::to_string(count) + " values cannot fit in the " + std::to_string(r_.remaining()) +
                             " bytes left (truncated or corrupt count)");
      const std::size_t at = r_.pos();
      r_.seek(at + static_cast<std::size_t>(count * w));
      return binary_values(raw_bytes(r_.input(), r_.data(), at, count * w), s, true, r_.file(), line, what);
    }
    r_.check_fits(count, 2, what);
    return text_values(r_, s, count, what);
  }

  void points() {
    if (have_points_) r_.fail("second POINTS section");
    const auto n = r_.next_count("number of points");
    r_.check_points(n);
    const Scalar s = type_token();
    r_.check_fits(n, 6, "points");  // at least "0 0 0\n" (ASCII) or 12 bytes (binary) each
    // Progress in points and cells; a hex mesh has about as many of each.
    if (r_.data().size() >= kProgressBytes) progress_ = std::make_unique<Progress>("reading " + r_.file(), 2 * n);
    const auto v = values(3 * n, s, "POINTS");
    read_points(*v, n, raw_.points, progress_.get());
    have_points_ = true;
  }

  void cells() {
    if (have_cells_) r_.fail("second CELLS section");
    if (!have_points_) r_.fail("CELLS before POINTS");
    const auto a = r_.next_count("number of cells");
    const auto b = r_.next_count("cell list size");
    const std::uint64_t np = raw_.points.size();
    if (v51_) {
      // CELLS noffsets nconnectivity, then OFFSETS and CONNECTIVITY arrays.
      if (a == 0) r_.fail("CELLS needs at least one offset");
      r_.check_hexes(a - 1);
      r_.expect("OFFSETS");
      const Scalar os = type_token();
      if (scalar_is_float(os)) r_.fail("OFFSETS must be an integer array");
      bool all_hex_sized = true;
      std::int64_t last_offset = static_cast<std::int64_t>(8 * (a - 1));
      bool regular = true;  // 0, 8, 16, ...: nothing stored
      {
        const auto off = values(a, os, "OFFSETS");
        regular = read_unless_regular(*off, a, [](std::uint64_t i) { return static_cast<std::int64_t>(8 * i); },
                                      file_cells_.offsets);
      }
      if (!regular) {
        if (file_cells_.offsets[0] != 0) r_.fail("OFFSETS must start at 0");
        last_offset = file_cells_.offsets.back();
        for (std::uint64_t i = 1; i < a; ++i) {
          // Compared before subtracting: from offsets[0] = 0 up, non-decreasing values are
          // non-negative, so their difference cannot overflow.
          if (file_cells_.offsets[i] < file_cells_.offsets[i - 1]) r_.fail("OFFSETS decrease at cell " + std::to_string(i - 1));
          if (file_cells_.offsets[i] - file_cells_.offsets[i - 1] != 8) all_hex_sized = false;
        }
      }
      r_.expect("CONNECTIVITY");
      if (last_offset != static_cast<std::int64_t>(b))
        r_.fail("last offset " + std::to_string(last_offset) + " does not match the connectivity size " + std::to_string(b));
      const Scalar cs = type_token();
      if (scalar_is_float(cs)) r_.fail("CONNECTIVITY must be an integer array");
      const auto conn = values(b, cs, "CONNECTIVITY");
      if (all_hex_sized) {
        file_cells_.offsets = {};
        read_cells(*conn, a - 1, np, 0, 0, false, 0, raw_.cells, progress_.get());
      } else {
        // Cells of several sizes: the generic arrays, split once the types are known.
        read_all(*conn, b, file_cells_.connectivity);
        generic_ = true;
      }
      n_cells_ = a - 1;
    } else {
      // CELLS ncells size, then rows "8 i0 ... i7" (or, mixed, "k i0 ... ik-1").
      r_.check_hexes(a);
      if (b == 9 * a) {
        const auto list = values(b, Scalar::Int32, "CELLS");
        read_cells(*list, a, np, 0, 1, true, 8, raw_.cells, progress_.get());
      } else {
        r_.check_fits(a, 4, "cells");
        const auto list = values(b, Scalar::Int32, "CELLS");
        std::vector<std::int64_t> rows;
        read_all(*list, b, rows);
        file_cells_.offsets.assign(1, 0);
        file_cells_.offsets.reserve(a + 1);
        file_cells_.connectivity.reserve(b >= a ? b - a : 0);
        std::size_t at = 0;
        for (std::uint64_t c = 0; c < a; ++c) {
          const std::int64_t k = at < rows.size() ? rows[at] : -1;
          if (k < 0 || static_cast<std::uint64_t>(k) > rows.size() - at - 1)
            r_.fail("CELLS: cell " + std::to_string(c) + " announces " + std::to_string(k) + " points, which the " +
                    std::to_string(b) + " values of the list cannot hold");
          file_cells_.connectivity.insert(file_cells_.connectivity.end(), rows.begin() + static_cast<std::ptrdiff_t>(at + 1),
                                          rows.begin() + static_cast<std::ptrdiff_t>(at + 1 + static_cast<std::size_t>(k)));
          at += 1 + static_cast<std::size_t>(k);
          file_cells_.offsets.push_back(static_cast<std::int64_t>(file_cells_.connectivity.size()));
        }
        if (at != rows.size())
          r_.fail("CELLS size " + std::to_string(b) + " is more than its " + std::to_string(a) + " cells hold");
        generic_ = true;
      }
      n_cells_ = a;
    }
    have_cells_ = true;
  }

  void cell_types() {
    if (!have_cells_) r_.fail("CELL_TYPES before CELLS");
    types_line_ = r_.token_line();
    const auto n = r_.next_count("number of cell types");
    if (n != n_cells_) r_.fail("CELL_TYPES has " + std::to_string(n) + " entries for " + std::to_string(n_cells_) + " cells");
    const auto t = values(n, Scalar::Int32, "CELL_TYPES");
    const bool all_hexes = read_unless_regular(*t, n, [](std::uint64_t) { return std::int64_t{12}; }, file_cells_.types);
    if (generic_ && all_hexes) file_cells_.types.assign(n, 12);  // cells of other sizes: split_vtk_cells names them
    if (!generic_ && !all_hexes) {
      // 8-point cells that are not all hexes (voxels, quadratic quads): the generic arrays.
      file_cells_.offsets.resize(n + 1);
      file_cells_.connectivity.resize(8 * n);
      for (std::size_t c = 0; c <= n; ++c) file_cells_.offsets[c] = static_cast<std::int64_t>(8 * c);
      for (std::size_t c = 0; c < n; ++c)
        for (int k = 0; k < 8; ++k) file_cells_.connectivity[8 * c + static_cast<std::size_t>(k)] = raw_.cells[c][k];
      raw_.cells = {};
    }
    split_ = generic_ || !all_hexes;
    if (!split_) file_cells_.types = {};
    have_types_ = true;
  }

  void data_section(bool point) {
    const auto n = r_.next_count("number of values");
    const std::size_t want = point ? raw_.points.size() : n_cells_;
    if ((point && !have_points_) || (!point && !have_cells_))
      r_.fail(std::string(point ? "POINT_DATA before POINTS" : "CELL_DATA before CELLS"));
    if (n != want)
      r_.fail(std::string(point ? "POINT_DATA" : "CELL_DATA") + " has " + std::to_string(n) + " entries for " +
              std::to_string(want) + (point ? " points" : " cells"));
    current_ = point ? &raw_.point_data : &raw_.cell_data;
    current_n_ = n;
  }

  /// An attribute array of n x comps values (dropped when `into` is null).
  void add(std::vector<Attribute>* into, std::string name, int comps, Scalar s, std::uint64_t n, const char* what) {
    const auto v = values(n * static_cast<std::uint64_t>(comps), s, what);
    if (!into) {
      skip_values(*v, n * static_cast<std::uint64_t>(comps));
      return;
    }
    Attribute a = read_attribute(*v, unescape_name(name), comps, n, !scalar_is_float(s));
    std::erase_if(*into, [&](const Attribute& x) { return x.name == a.name; });
    into->push_back(std::move(a));
  }

  void skip(std::uint64_t n, Scalar s, const char* what) {
    const auto v = values(n, s, what);
    skip_values(*v, n);
  }

  /// One attribute keyword inside POINT_DATA / CELL_DATA; false if kw is not one.
  bool data_keyword(std::string_view kw) {
    if (kw == "SCALARS" || kw == "GLOBAL_IDS" || kw == "PEDIGREE_IDS") {
      const std::string name(r_.expect_token("array name"));
      const Scalar s = type_token();
      std::int64_t comps = 1;
      // The component count is optional and on the same line.
      if (kw == "SCALARS" && r_.more_on_line()) comps = r_.next_int("number of components");
      if (comps < 1 || comps > 1024) r_.fail("bad number of components " + std::to_string(comps));
      if (kw == "SCALARS" && r_.peek() == "LOOKUP_TABLE") {
        (void)r_.next();
        (void)r_.expect_token("lookup table name");
      }
      add(current_, name, static_cast<int>(comps), s, current_n_, "SCALARS");
      return true;
    }
    if (kw == "VECTORS" || kw == "NORMALS" || kw == "TENSORS") {
      const std::string name(r_.expect_token("array name"));
      const Scalar s = type_token();
      const int comps = kw == "TENSORS" ? 9 : 3;
      add(current_, name, comps, s, current_n_, "data array");
      return true;
    }
    if (kw == "FIELD") {
      field(current_);
      return true;
    }
    if (kw == "LOOKUP_TABLE") {
      (void)r_.expect_token("lookup table name");
      const auto n = r_.next_count("lookup table size");
      skip(r_.product(4, n, "LOOKUP_TABLE size"), binary_ ? Scalar::UInt8 : Scalar::Float32, "LOOKUP_TABLE");
      return true;
    }
    if (kw == "COLOR_SCALARS") {
      (void)r_.expect_token("array name");
      const auto k = r_.next_count("number of values");
      skip(r_.product(current_n_, k, "COLOR_SCALARS size"), binary_ ? Scalar::UInt8 : Scalar::Float32, "COLOR_SCALARS");
      return true;
    }
    if (kw == "TEXTURE_COORDINATES") {
      (void)r_.expect_token("array name");
      const auto k = r_.next_count("dimension");
      const Scalar s = type_token();
      skip(r_.product(current_n_, k, "TEXTURE_COORDINATES size"), s, "TEXTURE_COORDINATES");
      return true;
    }
    return false;
  }

  /// FIELD name n, then n arrays "name components tuples type" with their values.
  /// At dataset level (into == nullptr) the arrays are read and dropped.
  void field(std::vector<Attribute>* into) {
    (void)r_.expect_token("field name");
    const auto n = r_.next_count("number of arrays");
    r_.check_fits(n, 8, "FIELD arrays");
    for (std::uint64_t i = 0; i < n; ++i) {
      if (r_.peek() == "METADATA") {
        (void)r_.next();
        metadata();
      }
      const std::string name(r_.expect_token("array name"));
      const auto comps = r_.next_count("number of components");
      const auto tuples = r_.next_count("number of tuples");
      const Scalar s = type_token();
      if (comps < 1 || comps > 1024) r_.fail("bad number of components " + std::to_string(comps));
      if (into && tuples != current_n_)
        r_.fail("field array '" + name + "' has " + std::to_string(tuples) + " tuples, expected " +
                std::to_string(current_n_));
      if (tuples > std::numeric_limits<std::uint64_t>::max() / comps) r_.fail("field array too large");
      add(into, name, static_cast<int>(comps), s, tuples, "FIELD array");
    }
  }

  /// VTK 5.1 METADATA blocks (INFORMATION / COMPONENT_NAMES) end at an empty line.
  void metadata() {
    r_.skip_line();
    while (r_.remaining() > 0) {
      const auto l = r_.rest_of_line();
      if (l.find_first_not_of(" \t\r") == std::string_view::npos) break;
    }
  }

  Reader r_;
  RawMesh raw_;
  std::unique_ptr<Progress> progress_;
  bool binary_ = false, v51_ = false;
  bool have_points_ = false, have_cells_ = false, have_types_ = false;
  /// The file's cells, when not all hexes: generic_ once CELLS were not all 8 points,
  /// split_ once the types say the file is mixed.
  FileCells file_cells_;
  std::uint64_t n_cells_ = 0;
  std::size_t types_line_ = 0;
  bool generic_ = false, split_ = false;
  std::vector<Attribute>* current_ = nullptr;
  std::uint64_t current_n_ = 0;
};

class VtkWriter {
 public:
  VtkWriter(const HexMesh& mesh, Sink& out, const WriteOptions& o)
      : m_(mesh), out_(out), binary_(o.binary), v51_(o.vtk_version == "5.1"), version_(o.vtk_version),
        quads_(side_quads(mesh)) {}

  // Binary values are big-endian, as the legacy format specifies; everything streams
  // through the Sink's buffer.
  void write() {
    out_ << "# vtk DataFile Version " << version_ << "\nhexdual mesh\n" << (binary_ ? "BINARY\n" : "ASCII\n")
         << "DATASET UNSTRUCTURED_GRID\n";
    const auto n = static_cast<std::uint64_t>(m_.n_vertices());
    const auto c = static_cast<std::uint64_t>(m_.n_hexes());
    const auto nq = static_cast<std::uint64_t>(quads_.size());
    out_ << "POINTS " << n << " double\n";
    if (binary_) {
      {
        BinaryOut<double> b(out_, true);
        for (const Vec3& p : m_.points()) {
          b(p.x);
          b(p.y);
          b(p.z);
        }
      }
      out_ << '\n';
    } else {
      for (const Vec3& p : m_.points()) out_ << p.x << ' ' << p.y << ' ' << p.z << '\n';
    }
    if (v51_) {
      out_ << "CELLS " << c + nq + 1 << ' ' << 8 * c + 4 * nq << "\nOFFSETS vtktypeint64\n";
      if (binary_) {
        {
          BinaryOut<std::int64_t> b(out_, true);
          for (std::uint64_t i = 0; i <= c; ++i) b(static_cast<std::int64_t>(8 * i));
          for (std::uint64_t i = 1; i <= nq; ++i) b(static_cast<std::int64_t>(8 * c + 4 * i));
        }
        out_ << '\n';
      } else {
        for (std::uint64_t i = 0; i <= c; ++i) out_ << 8 * i << '\n';
        for (std::uint64_t i = 1; i <= nq; ++i) out_ << 8 * c + 4 * i << '\n';
      }
      out_ << "CONNECTIVITY vtktypeint64\n";
      if (binary_) {
        {
          BinaryOut<std::int64_t> b(out_, true);
          for (const HexCell& h : m_.cells())
            for (auto v : h) b(static_cast<std::int64_t>(v));
          for (const SideQuad& q : quads_)
            for (auto v : q.v) b(static_cast<std::int64_t>(v));
        }
        out_ << '\n';
      } else {
        for (const HexCell& h : m_.cells()) row(h);
        for (const SideQuad& q : quads_) out_ << q.v[0] << ' ' << q.v[1] << ' ' << q.v[2] << ' ' << q.v[3] << '\n';
      }
    } else {
      out_ << "CELLS " << c + nq << ' ' << 9 * c + 5 * nq << '\n';
      if (binary_) {
        {
          BinaryOut<std::int32_t> b(out_, true);
          for (const HexCell& h : m_.cells()) {
            b(8);
            for (auto v : h) b(static_cast<std::int32_t>(v));
          }
          for (const SideQuad& q : quads_) {
            b(4);
            for (auto v : q.v) b(static_cast<std::int32_t>(v));
          }
        }
        out_ << '\n';
      } else {
        for (const HexCell& h : m_.cells()) {
          out_ << "8 ";
          row(h);
        }
        for (const SideQuad& q : quads_) out_ << "4 " << q.v[0] << ' ' << q.v[1] << ' ' << q.v[2] << ' ' << q.v[3] << '\n';
      }
    }
    out_ << "CELL_TYPES " << c + nq << '\n';
    if (binary_) {
      {
        BinaryOut<std::int32_t> b(out_, true);
        for (std::uint64_t i = 0; i < c; ++i) b(12);
        for (std::uint64_t i = 0; i < nq; ++i) b(9);
      }
      out_ << '\n';
    } else {
      for (std::uint64_t i = 0; i < c; ++i) out_ << "12\n";
      for (std::uint64_t i = 0; i < nq; ++i) out_ << "9\n";
    }
    data("CELL_DATA", c, m_.hex_attributes(), nq);
    data("POINT_DATA", n, m_.vertex_attributes(), 0);
  }

 private:
  void row(const HexCell& h) {
    for (int k = 0; k < 8; ++k) out_ << h[k] << (k == 7 ? '\n' : ' ');
  }

  /// The values of `a`, then `pad` rows of zeros (the side-set quads' rows of a hex array).
  void array_values(const Attribute& a, std::uint64_t pad) {
    const auto k = static_cast<std::size_t>(a.components);
    std::visit(
        [&](const auto& v) {
          using T = typename std::decay_t<decltype(v)>::value_type;
          if (binary_) {
            {
              BinaryOut<T> b(out_, true);
              for (const T x : v) b(x);
              for (std::uint64_t i = 0; i < pad * k; ++i) b(T{0});
            }
            out_ << '\n';
          } else {
            for (std::size_t i = 0; i < v.size(); ++i) out_ << v[i] << ((i + 1) % k == 0 ? '\n' : ' ');
            for (std::uint64_t i = 0; i < pad * k; ++i) out_ << ((i + 1) % k == 0 ? "0\n" : "0 ");
          }
        },
        a.values);
  }

  /// The side sets' ids: 0 on the hexes, the set's id on its quads.
  void side_set_ids() {
    out_ << "SCALARS " << kSideSetArray << " int 1\nLOOKUP_TABLE default\n";
    if (binary_) {
      {
        BinaryOut<std::int32_t> b(out_, true);
        for (std::size_t i = 0; i < m_.n_hexes(); ++i) b(0);
        for (const SideQuad& q : quads_) b(q.id);
      }
      out_ << '\n';
    } else {
      for (std::size_t i = 0; i < m_.n_hexes(); ++i) out_ << "0\n";
      for (const SideQuad& q : quads_) out_ << q.id << '\n';
    }
  }

  void data(const char* section, std::uint64_t n, const AttributeSet& set, std::uint64_t pad) {
    if ((set.empty() && pad == 0) || n == 0) return;
    out_ << section << ' ' << n + pad << '\n';
    if (pad) side_set_ids();
    std::vector<const Attribute*> wide;
    for (const Attribute& a : set.all()) {
      if (pad && a.name == kSideSetArray) continue;  // the side sets' own array (attribute_losses says so)
      // SCALARS allows 1..4 components; wider arrays go into a FIELD below.
      if (a.components > 4) {
        wide.push_back(&a);
        continue;
      }
      out_ << "SCALARS " << escape_name(a.name) << (a.is_int() ? " int " : " double ")
           << static_cast<std::int64_t>(a.components) << "\nLOOKUP_TABLE default\n";
      array_values(a, pad);
    }
    if (wide.empty()) return;
    out_ << "FIELD FieldData " << static_cast<std::uint64_t>(wide.size()) << '\n';
    for (const Attribute* a : wide) {
      out_ << escape_name(a->name) << ' ' << static_cast<std::int64_t>(a->components) << ' ' << n + pad
           << (a->is_int() ? " int\n" : " double\n");
      array_values(*a, pad);
    }
  }

  const HexMesh& m_;
  Sink& out_;
  bool binary_, v51_;
  std::string version_;
  std::vector<SideQuad> quads_;  // written after the hexes, as VTK quads (type 9)
};

}  // namespace

RawMesh read_vtk(const std::string& path, const Input& in) { return VtkReader(path, in).read(); }

void write_vtk(const HexMesh& mesh, Sink& out, const WriteOptions& options) { VtkWriter(mesh, out, options).write(); }

}  // namespace hexdual::io
