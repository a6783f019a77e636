// ESRI ASCII grid reader and terrain-conforming hex grids (see dem.hpp for the format
// and the projection used for geographic grids).
#include "hexdual/core/dem.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <tuple>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "hexdual/core/budget.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"

namespace hexdual {

namespace {

[[noreturn]] void fail(const std::string& file, std::size_t line, const std::string& msg) {
  throw ParseError(file, line, msg);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t s = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > s) out.push_back(line.substr(s, i - s));
  }
  return out;
}

// A finite number, the whole token (from_chars: locale-independent, no leading '+').
bool parse_number(std::string_view t, double& v) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return ec == std::errc() && end == t.data() + t.size() && std::isfinite(v);
}

bool starts_like_number(std::string_view t) {
  const char c = t.front();
  return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.';
}

// Geographic from the .prj beside the file: WKT with a geographic CRS and no projection
// (a PROJCS embeds its GEOGCS, so that alone does not make it geographic).
std::optional<bool> prj_says_geographic(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  const std::string stem = (dot != std::string::npos && (slash == std::string::npos || dot > slash)) ? path.substr(0, dot) : path;
  for (const char* ext : {".prj", ".PRJ"}) {
    std::ifstream in(stem + ext);
    if (!in) continue;
    std::stringstream ss;
    ss << in.rdbuf();
    std::string wkt = ss.str();
    for (char& c : wkt) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (wkt.find("PROJCS") != std::string::npos || wkt.find("PROJCRS") != std::string::npos) return false;
    if (wkt.find("GEOGCS") != std::string::npos || wkt.find("GEOGCRS") != std::string::npos) return true;
    return false;
  }
  return std::nullopt;
}

// Breadth-first fill of the NODATA cells: each ring of unknown cells next to known ones
// takes the mean of its known 4-neighbours, then counts as known for the next ring.
std::size_t fill_nodata(EsriGrid& g, std::vector<std::uint8_t>& known) {
  const int nc = g.ncols, nr = g.nrows;
  auto idx = [&](int c, int r) { return static_cast<std::size_t>(c) + static_cast<std::size_t>(nc) * static_cast<std::size_t>(r); };
  std::vector<std::size_t> ring;
  std::vector<std::uint8_t> queued(known);
  std::size_t filled = 0;
  for (int r = 0; r < nr; ++r)
    for (int c = 0; c < nc; ++c)
      if (known[idx(c, r)]) ring.push_back(idx(c, r));
  const int dc[4] = {1, -1, 0, 0}, dr[4] = {0, 0, 1, -1};
  while (!ring.empty()) {
    std::vector<std::size_t> next;
    for (std::size_t cell : ring) {
      const int c = static_cast<int>(cell % static_cast<std::size_t>(nc)), r = static_cast<int>(cell / static_cast<std::size_t>(nc));
      for (int d = 0; d < 4; ++d) {
        const int c2 = c + dc[d], r2 = r + dr[d];
        if (c2 < 0 || r2 < 0 || c2 >= nc || r2 >= nr || queued[idx(c2, r2)]) continue;
        queued[idx(c2, r2)] = 1;
        next.push_back(idx(c2, r2));
      }
    }
    for (std::size_t cell : next) {
      const int c = static_cast<int>(cell % static_cast<std::size_t>(nc)), r = static_cast<int>(cell / static_cast<std::size_t>(nc));
      double sum = 0;
      int n = 0;
      for (int d = 0; d < 4; ++d) {
        const int c2 = c + dc[d], r2 = r + dr[d];
        if (c2 < 0 || r2 < 0 || c2 >= nc || r2 >= nr || !known[idx(c2, r2)]) continue;
        sum += g.z[idx(c2, r2)];
        ++n;
      }
      g.z[cell] = sum / n;  // n >= 1: the cell was queued from a known neighbour
    }
    for (std::size_t cell : next) known[cell] = 1;
    filled += next.size();
    ring = std::move(next);
  }
  return filled;
}

/// The header lines of an ESRI ASCII grid before its first data row: key (lower case) ->
/// (value, line), with the first data row when it was read (`line`, at `lineno`).
struct EsriHeader {
  std::map<std::string, std::pair<std::string, std::size_t>> header;
  std::string line;
  std::size_t lineno = 0;
  bool have_row = false;
};

/// Reads the header lines: each a known key (ncols, nrows, xllcorner/xllcenter,
/// yllcorner/yllcenter, cellsize, nodata_value; any case) and one value, each key once;
/// ParseError at the line otherwise.
EsriHeader read_header(std::istream& in, const std::string& path) {
  EsriHeader h;
  auto& header = h.header;
  std::string& line = h.line;
  std::size_t& lineno = h.lineno;
  bool& have_row = h.have_row;
  static const std::vector<std::string> known_keys = {"ncols",     "nrows",     "xllcorner", "xllcenter",
                                                      "yllcorner", "yllcenter", "cellsize",  "nodata_value"};
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto tok = split(line);
    if (tok.empty()) continue;
    if (starts_like_number(tok[0])) {
      have_row = true;
      break;
    }
    const std::string key = lower(std::string(tok[0]));
    if (std::find(known_keys.begin(), known_keys.end(), key) == known_keys.end())
      fail(path, lineno, "unknown header key '" + std::string(tok[0]) + "'");
    if (tok.size() != 2) fail(path, lineno, "header line must be '" + std::string(tok[0]) + " VALUE'");
    if (header.count(key)) fail(path, lineno, "header key '" + std::string(tok[0]) + "' given twice");
    header[key] = {std::string(tok[1]), lineno};
  }
  return h;
}

/// The grid's numbers from its header (g.ncols, nrows, cellsize, xll, yll, nodata), checked
/// (ParseError at the key's line, or at the first data line for a missing key): required
/// keys present, corner or centre given once, counts positive and not too large, the
/// extent finite, the cells within the file's size and the memory budget.
void apply_header(EsriGrid& g, const EsriHeader& h, const std::string& path) {
  const auto& header = h.header;
  const std::size_t data_line = h.have_row ? h.lineno : h.lineno + 1;
  auto number = [&](const std::string& key) {
    const auto& [text, at] = header.at(key);
    double v = 0;
    if (!parse_number(text, v)) fail(path, at, key + ": '" + text + "' is not a number");
    return v;
  };
  auto positive_int = [&](const std::string& key) {
    const auto& [text, at] = header.at(key);
    long v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size() || v < 1 || v > 1'000'000)
      fail(path, at, key + " must be a positive integer, got '" + text + "'");
    return static_cast<int>(v);
  };
  for (const char* key : {"ncols", "nrows", "cellsize"})
    if (!header.count(key)) fail(path, data_line, std::string("missing header key '") + key + "'");
  for (const char* axis : {"x", "y"}) {
    const std::string corner = std::string(axis) + "llcorner", centre = std::string(axis) + "llcenter";
    if (header.count(corner) && header.count(centre))
      fail(path, header.at(centre).second, "both " + corner + " and " + centre + " given");
    if (!header.count(corner) && !header.count(centre))
      fail(path, data_line, "missing header key '" + corner + "' (or '" + centre + "')");
  }
  g.ncols = positive_int("ncols");
  g.nrows = positive_int("nrows");
  g.cellsize = number("cellsize");
  if (!(g.cellsize > 0)) fail(path, header.at("cellsize").second, "cellsize must be positive");
  g.xll = header.count("xllcorner") ? number("xllcorner") : number("xllcenter") - 0.5 * g.cellsize;
  g.yll = header.count("yllcorner") ? number("yllcorner") : number("yllcenter") - 0.5 * g.cellsize;
  if (header.count("nodata_value")) g.nodata = number("nodata_value");
  if (std::size_t(g.ncols) * std::size_t(g.nrows) > 200'000'000)
    fail(path, header.at("ncols").second, "grid too large");
  // The grid's corners must be numbers: cellsize 1e308 x ncols 2 is inf, and every sample
  // of it would be NaN.
  for (const auto& [key, n, lo] : {std::tuple{"ncols", g.ncols, g.xll}, std::tuple{"nrows", g.nrows, g.yll}})
    if (!std::isfinite(lo + n * g.cellsize) || !std::isfinite(n * g.cellsize))
      fail(path, header.at("cellsize").second,
           "cellsize " + header.at("cellsize").first + " x " + key + " " + std::to_string(n) + " overflows the grid's extent");
  // What the cells declare, checked before they are allocated: each value takes at
  // least 2 bytes of the file ("1 "), and z, the valid and queued masks take 10 bytes a
  // cell (budget.hpp).
  const std::uint64_t cells = std::uint64_t(g.ncols) * std::uint64_t(g.nrows);
  {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (!ec && std::filesystem::is_regular_file(path, ec) && cells > size / 2)
      fail(path, header.at("ncols").second,
           "ncols x nrows = " + std::to_string(cells) + " values cannot fit in the " + std::to_string(size) +
               " bytes of the file (truncated or corrupt header)");
  }
  if (!fits_memory_limit(sat_mul(cells, 10)))
    fail(path, header.at("ncols").second,
         memory_limit_message("the header declares " + std::to_string(g.ncols) + " x " + std::to_string(g.nrows) + " cells",
                              sat_mul(cells, 10)));

}

/// The data rows, north to south, one per line (ncols values each, nrows rows): g.z with
/// row 0 the southernmost; returns which cells hold data (not NODATA). ParseError at the
/// line for a short or long row, a non-number, too many or too few rows.
std::vector<std::uint8_t> read_rows(std::istream& in, EsriGrid& g, EsriHeader& h, const std::string& path) {
  std::string& line = h.line;
  std::size_t& lineno = h.lineno;
  const bool have_row = h.have_row;
  const std::size_t nc = std::size_t(g.ncols);
  g.z.assign(nc * std::size_t(g.nrows), 0);
  std::vector<std::uint8_t> valid(g.z.size(), 1);
  int rows = 0;
  std::size_t last_line = lineno;
  auto take_row = [&](std::string_view text, std::size_t at) {
    const auto tok = split(text);
    if (tok.empty()) return;
    if (rows >= g.nrows)
      fail(path, at, "too many values: more than nrows = " + std::to_string(g.nrows) + " rows");
    if (tok.size() < nc)
      fail(path, at, "short row " + std::to_string(rows + 1) + ": " + std::to_string(tok.size()) +
                                     " values, ncols = " + std::to_string(g.ncols));
    if (tok.size() > nc)
      fail(path, at, "too many values in row " + std::to_string(rows + 1) + ": " +
                                     std::to_string(tok.size()) + ", ncols = " + std::to_string(g.ncols));
    const std::size_t r = std::size_t(g.nrows - 1 - rows);  // the file goes north to south
    for (std::size_t c = 0; c < nc; ++c) {
      double v = 0;
      if (!parse_number(tok[c], v))
        fail(path, at, std::string(1, '\'').append(tok[c]).append("' is not a number (row ") +
                           std::to_string(rows + 1) + ", column " + std::to_string(c + 1) + ")");
      g.z[c + nc * r] = v;
      if (v == g.nodata) valid[c + nc * r] = 0;
    }
    ++rows;
  };
  if (have_row) take_row(line, lineno);
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    take_row(line, lineno);
    last_line = lineno;
  }
  if (rows < g.nrows)
    fail(path, std::max(last_line, lineno),
                     "only " + std::to_string(rows) + " of nrows = " + std::to_string(g.nrows) + " rows");

  return valid;
}

/// Whether the grid is in degrees: as its .prj says (GEOGCS), else when its cells are
/// under a unit and its extent within longitude and latitude ranges.
void decide_geographic(EsriGrid& g, const std::string& path) {
  if (const auto prj = prj_says_geographic(path)) {
    g.geographic = *prj;
    if (*prj) g.geographic_reason = "prj GEOGCS";
  } else {
    const double x1 = g.xll + g.ncols * g.cellsize, y1 = g.yll + g.nrows * g.cellsize;
    g.geographic = g.cellsize < 1 && g.xll >= -180 && x1 <= 180 && g.yll >= -90 && y1 <= 90;
    if (g.geographic) g.geographic_reason = "header ranges";
  }
}

}  // namespace

EsriGrid read_esri_ascii(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, 0, "cannot open file");
  EsriGrid g;
  g.path = path;
  EsriHeader h = read_header(in, path);
  apply_header(g, h, path);
  std::vector<std::uint8_t> valid = read_rows(in, g, h, path);
  if (std::find(valid.begin(), valid.end(), 1) == valid.end()) fail(path, 0, "every cell is NODATA");
  g.nodata_filled = fill_nodata(g, valid);
  decide_geographic(g, path);
  return g;
}

double EsriGrid::min_elevation() const { return *std::min_element(z.begin(), z.end()); }
double EsriGrid::max_elevation() const { return *std::max_element(z.begin(), z.end()); }

double EsriGrid::sample(double x, double y) const {
  // A NaN would pass std::clamp and become an index (undefined behaviour).
  if (std::isnan(x) || std::isnan(y))
    throw Error(path + ": cannot sample the DEM at (" + short_number(x) + ", " + short_number(y) + "): not a number");
  // Continuous cell-centre coordinates: centre of cell (c, r) at (c, r).
  const double u = std::clamp((x - xll) / cellsize - 0.5, 0.0, double(ncols - 1));
  const double v = std::clamp((y - yll) / cellsize - 0.5, 0.0, double(nrows - 1));
  const int c0 = std::min(static_cast<int>(u), std::max(ncols - 2, 0));
  const int r0 = std::min(static_cast<int>(v), std::max(nrows - 2, 0));
  const int c1 = std::min(c0 + 1, ncols - 1), r1 = std::min(r0 + 1, nrows - 1);
  const double s = u - c0, t = v - r0;
  return (1 - s) * (1 - t) * at(c0, r0) + s * (1 - t) * at(c1, r0) + (1 - s) * t * at(c0, r1) + s * t * at(c1, r1);
}

std::array<double, 2> metres_per_degree(double latitude_degrees) {
  constexpr double a = 6378137.0;              // WGS84 semi-major axis
  constexpr double f = 1.0 / 298.257223563;    // WGS84 flattening
  constexpr double e2 = f * (2 - f);
  const double phi = latitude_degrees * std::numbers::pi / 180;
  const double w = 1 - e2 * std::sin(phi) * std::sin(phi);
  const double meridional = a * (1 - e2) / (w * std::sqrt(w));
  const double normal = a / std::sqrt(w);
  constexpr double rad = std::numbers::pi / 180;
  return {normal * std::cos(phi) * rad, meridional * rad};  // {per degree longitude, latitude}
}

TerrainColumns terrain_columns(const EsriGrid& dem, const TerrainOptions& o, TerrainGrid& t) {
  if (o.columns_x < 1 || o.columns_y < 1) throw Error("terrain grid: columns must be >= 1");
  if (o.layers < 1) throw Error("terrain grid: layers must be >= 1");
  if (dem.z.empty()) throw Error("terrain grid: empty DEM");
  t = TerrainGrid{};
  t.geographic = dem.geographic;
  const double w = dem.ncols * dem.cellsize, h = dem.nrows * dem.cellsize;
  if (dem.geographic) {
    t.centre_latitude = dem.yll + 0.5 * h;
    const auto m = metres_per_degree(t.centre_latitude);
    t.metres_per_degree_x = m[0];
    t.metres_per_degree_y = m[1];
  }
  t.extent_x = w * t.metres_per_degree_x;
  t.extent_y = h * t.metres_per_degree_y;
  t.zmin = dem.min_elevation();
  t.zmax = dem.max_elevation();
  const double relief = t.zmax - t.zmin;
  t.depth = o.depth ? *o.depth : (relief > 0 ? relief : 0.1 * std::max(t.extent_x, t.extent_y));
  if (!std::isfinite(relief))
    throw Error(dem.path + ": elevations " + short_number(t.zmin) + ".." + short_number(t.zmax) +
                ": their range overflows a double");
  if (!(t.depth > 0) || !std::isfinite(t.depth)) throw Error("terrain grid: depth must be positive");
  t.base = t.zmin - t.depth;
  // Every node lies between the base and the surface: finite when base and relief are.
  if (!std::isfinite(t.base) || !std::isfinite(t.zmax - t.base))
    throw Error(dem.path + ": elevations " + short_number(t.zmin) + ".." + short_number(t.zmax) + " with depth " +
                short_number(t.depth) + " overflow a double (the columns' heights are not finite)");
  if (!std::isfinite(t.extent_x) || !std::isfinite(t.extent_y))
    throw Error(dem.path + ": the grid's extent in metres overflows a double");

  TerrainColumns cols;
  cols.dims = {o.columns_x, o.columns_y, o.layers};
  cols.base = t.base;
  const std::size_t nx = std::size_t(o.columns_x) + 1, ny = std::size_t(o.columns_y) + 1;
  check_memory(sat_mul(nx * ny, sizeof(double) + sizeof(Vec3)),
               "terrain grid: " + std::to_string(o.columns_x) + "x" + std::to_string(o.columns_y) + " columns");
  cols.surface.resize(nx * ny);
  cols.plan.resize(nx * ny);
  for (std::size_t q = 0; q < ny; ++q)
    for (std::size_t p = 0; p < nx; ++p) {
      // Exact end points so that the mesh spans the DEM's extent without rounding.
      // The fraction first: w * p overflows where w is near the largest double.
      const double x = p + 1 == nx ? dem.xll + w : dem.xll + w * (double(p) / o.columns_x);
      const double y = q + 1 == ny ? dem.yll + h : dem.yll + h * (double(q) / o.columns_y);
      cols.surface[p + nx * q] = dem.sample(x, y);
      cols.plan[p + nx * q] = dem.geographic ? Vec3{(x - dem.xll) * t.metres_per_degree_x, (y - dem.yll) * t.metres_per_degree_y, 0}
                                             : Vec3{x, y, 0};
    }
  return cols;
}

TerrainGrid terrain_grid(const EsriGrid& dem, const TerrainOptions& o) {
  if (o.columns_x < 1 || o.columns_y < 1) throw Error("terrain grid: columns must be >= 1");
  if (o.layers < 1) throw Error("terrain grid: layers must be >= 1");
  {
    // The memory budget (budget.hpp) before the surface is sampled: the plan and the
    // points here, then structured_grid's kernel (which checks its own part too).
    const std::uint64_t nv = (std::uint64_t(o.columns_x) + 1) * (std::uint64_t(o.columns_y) + 1) * (std::uint64_t(o.layers) + 1);
    const std::uint64_t nh = std::uint64_t(o.columns_x) * std::uint64_t(o.columns_y) * std::uint64_t(o.layers);
    check_memory(sat_add(mesh_bytes(nv, nh), sat_mul(nv, 2 * kBytesPerPoint)),
                 "terrain grid: " + std::to_string(o.columns_x) + "x" + std::to_string(o.columns_y) + "x" +
                     std::to_string(o.layers) + " is " + std::to_string(nh) + " hexes and " + std::to_string(nv) + " points");
  }
  TerrainGrid t;
  const TerrainColumns cols = terrain_columns(dem, o, t);
  std::vector<Vec3> pts;
  pts.reserve(cols.plan.size() * (std::size_t(o.layers) + 1));
  for (int k = 0; k <= o.layers; ++k)
    for (int j = 0; j <= o.columns_y; ++j)
      for (int i = 0; i <= o.columns_x; ++i) pts.push_back(cols.point(i, j, k));
  t.mesh = structured_grid(cols.dims, std::move(pts));
  return t;
}

}  // namespace hexdual
