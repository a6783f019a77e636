// Fuzz target: the ESRI ASCII grid reader (read_esri_ascii), and on a grid it accepts a
// small terrain grid built on it (resampling whatever elevations the file holds).
#include "fuzz_input.hpp"
#include "hexdual/core/dem.hpp"
#include "hexdual/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hexdual;
  const std::string path = fuzz::input_file(data, size, ".asc");
  try {
    const EsriGrid g = read_esri_ascii(path);
    fuzz::require(g.ncols > 0 && g.nrows > 0 && g.z.size() == static_cast<std::size_t>(g.ncols) * static_cast<std::size_t>(g.nrows));
    TerrainOptions o;
    o.columns_x = 3;
    o.columns_y = 2;
    o.layers = 2;
    const TerrainGrid t = terrain_grid(g, o);
    fuzz::require(t.mesh.n_hexes() == 12);
  } catch (const Error&) {
  }
  return 0;
}
