// Digital elevation models as ESRI ASCII grids (.asc, the format ArcGIS exports) and
// terrain-conforming hex grids built on them (the analogue of the thesis's Y-Mount
// geology model: columns of hexes from the surface down to a flat base).
//
// ESRI ASCII grid: a header of "key value" lines, keys case-insensitive in any order:
//   ncols N, nrows M, xllcorner|xllcenter X, yllcorner|yllcenter Y, cellsize S,
//   NODATA_value V (optional, default -9999)
// then M rows of N values, north to south, one row per line. NODATA cells are filled
// from their nearest valid neighbours (breadth-first over 4-neighbours, each filled cell
// the mean of its already-known neighbours).
//
// Geographic grids (a .prj beside the file whose WKT is GEOGCS without PROJCS; or, without
// a .prj, x in [-180, 180], y in [-90, 90] and cellsize < 1) are in degrees: the terrain
// grid converts them to metres with a local equirectangular projection at the grid's
// centre latitude phi0, on the WGS84 ellipsoid:
//   metres per degree of latitude  = M(phi0) * pi/180, M = a(1-e^2)/(1-e^2 sin^2 phi0)^(3/2)
//   metres per degree of longitude = N(phi0) cos(phi0) * pi/180, N = a/sqrt(1-e^2 sin^2 phi0)
// with x, y measured from the grid's south-west corner. Projected grids keep their own
// coordinates (assumed metres, as is the elevation).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "hexdual/core/hex_mesh.hpp"

namespace hexdual {

struct EsriGrid {
  std::string path;
  int ncols = 0, nrows = 0;
  double xll = 0, yll = 0;  ///< the lower-left corner of the lower-left cell (xllcenter converted)
  double cellsize = 0;
  double nodata = -9999;
  /// Elevations, row r from the south (r = 0 is the last row of the file): z[c + ncols * r].
  std::vector<double> z;
  std::size_t nodata_filled = 0;  ///< NODATA cells that were filled from neighbours
  bool geographic = false;        ///< degrees (see the header comment)
  std::string geographic_reason;  ///< "prj GEOGCS", "header ranges", or empty

  [[nodiscard]] double at(int col, int row_from_south) const {
    return z[static_cast<std::size_t>(col) + static_cast<std::size_t>(ncols) * static_cast<std::size_t>(row_from_south)];
  }
  [[nodiscard]] double min_elevation() const;
  [[nodiscard]] double max_elevation() const;
  /// Bilinear interpolation of the cell-centre values at (x, y) in the header's units;
  /// clamped to the outermost cell centres (constant in the outer half cell).
  [[nodiscard]] double sample(double x, double y) const;
};

/// Reads an ESRI ASCII grid. Throws ParseError naming the file and line for a missing,
/// repeated, unknown or malformed header key, a non-number, a short row, too many values
/// or rows, too few rows; and (line 0) when every cell is NODATA.
[[nodiscard]] EsriGrid read_esri_ascii(const std::string& path);

struct TerrainOptions {
  int columns_x = 0, columns_y = 0;  ///< hex columns along x (west-east) and y (south-north)
  int layers = 0;                    ///< hexes per column
  /// Depth of the flat base below the DEM's minimum elevation. Default: the surface
  /// relief (max - min), so that the thickest column is at most twice the thinnest; for
  /// a flat DEM, 10% of the larger horizontal extent.
  std::optional<double> depth;
};

struct TerrainGrid {
  HexMesh mesh;  ///< structured, hex attribute "ijk" (k = 0 at the base)
  bool geographic = false;
  double metres_per_degree_x = 1, metres_per_degree_y = 1;  ///< 1 when not geographic
  double centre_latitude = 0;                               ///< degrees, when geographic
  double zmin = 0, zmax = 0;                                ///< DEM elevation range
  double base = 0;                                          ///< z of the flat base
  double depth = 0;                                         ///< zmin - base
  double extent_x = 0, extent_y = 0;                        ///< horizontal size (metres if converted)
};

/// Resamples the DEM to (columns_x+1) x (columns_y+1) surface nodes spread evenly over
/// the grid's full extent (bilinear on cell centres), and builds `layers` hexes per
/// column between the surface and the base, with uniform vertical spacing per column.
/// Throws Error on bad options.
[[nodiscard]] TerrainGrid terrain_grid(const EsriGrid& dem, const TerrainOptions& options);

/// WGS84 metres per degree of latitude and longitude at latitude phi (degrees).
[[nodiscard]] std::array<double, 2> metres_per_degree(double latitude_degrees);

}  // namespace hexdual
