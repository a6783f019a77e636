// Fuzz target: the DEM header. The first 8 bytes choose the grid's size (ncols, nrows 1-8),
// the terrain grid's columns and layers (1-4, 1-3) and the elevations (each from a table of
// extremes: 0, +-1, +-1e308, 1e-300, NODATA, 123.5); the next 16 are two doubles, the point
// where the DEM is sampled (NaN and inf included); the rest is more header text (cellsize,
// corners, NODATA_value, junk). read_esri_ascii either returns a grid or throws Error;
// sample() returns a finite value or throws; terrain_grid either builds a mesh whose every
// coordinate is finite or throws (issue 26: an overflowing extent crashed in EsriGrid::at).
#include <cmath>
#include <cstring>

#include "fuzz_input.hpp"
#include "hexdual/core/dem.hpp"
#include "hexdual/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hexdual;
  if (size < 24) return 0;
  const int nc = 1 + data[0] % 8, nr = 1 + data[1] % 8, cx = 1 + data[2] % 4, cy = 1 + data[3] % 4, layers = 1 + data[4] % 3;
  double sx, sy;
  std::memcpy(&sx, data + 8, 8);
  std::memcpy(&sy, data + 16, 8);
  static const char* const values[] = {"0", "1", "-1", "1e308", "-1e308", "1e-300", "-9999", "123.5"};
  std::string text = "ncols " + std::to_string(nc) + "\nnrows " + std::to_string(nr) + "\n";
  text.append(reinterpret_cast<const char*>(data + 24), size - 24);
  text += "\n";
  for (int r = 0; r < nr; ++r) {
    for (int c = 0; c < nc; ++c) text += std::string(c ? " " : "") + values[(data[5 + (r * nc + c) % 3] >> (c % 3)) % 8];
    text += "\n";
  }
  const std::string path = fuzz::input_file(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), ".asc");
  try {
    const EsriGrid g = read_esri_ascii(path);
    fuzz::require(g.z.size() == static_cast<std::size_t>(g.ncols) * static_cast<std::size_t>(g.nrows));
    try {
      (void)g.sample(sx, sy);
    } catch (const Error&) {
      fuzz::require(std::isnan(sx) || std::isnan(sy));
    }
    TerrainOptions o;
    o.columns_x = cx;
    o.columns_y = cy;
    o.layers = layers;
    if (data[6] & 1) o.depth = (data[6] & 2) ? 1e308 : 10.0;
    const TerrainGrid t = terrain_grid(g, o);
    fuzz::require(t.mesh.n_hexes() == static_cast<std::size_t>(cx * cy * layers));
    for (const Vec3& p : t.mesh.points()) fuzz::require(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
  } catch (const Error&) {
  }
  return 0;
}
