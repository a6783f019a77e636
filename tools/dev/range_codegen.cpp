// Pairs of functions that do the same work with an index loop (the count read once, as a
// 32-bit id) and with core's ranges (HexMesh::hexes(), vertices(), grid_cells());
// check_range_codegen.sh compiles this at -O2 and compares each pair's instructions. Not
// part of any build. (Against a loop that rereads n_hexes() each step, as much of the
// tree's was, the range loop is shorter: the compiler cannot hoist that size_t compare.)
#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_mesh.hpp"

using namespace hexdual;

double hexes_index(const HexMesh& m) {
  double s = 0;
  const auto n = static_cast<std::uint32_t>(m.n_hexes());
  for (std::uint32_t h = 0; h < n; ++h) s += m.point(m.vertex(HexId(h), 6)).x;
  return s;
}
double hexes_range(const HexMesh& m) {
  double s = 0;
  for (HexId h : m.hexes()) s += m.point(m.vertex(h, 6)).x;
  return s;
}

std::size_t vertices_index(const HexMesh& m) {
  std::size_t s = 0;
  const auto n = static_cast<std::uint32_t>(m.n_vertices());
  for (std::uint32_t v = 0; v < n; ++v) s += m.vertex_hexes(VertexId(v)).size();
  return s;
}
std::size_t vertices_range(const HexMesh& m) {
  std::size_t s = 0;
  for (VertexId v : m.vertices()) s += m.vertex_hexes(v).size();
  return s;
}

std::uint64_t cells_index(const GridDims& d, const std::uint32_t* a) {
  std::uint64_t s = 0;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i) s += a[grid_hex(d, i, j, k)] * static_cast<std::uint64_t>(i + j + k);
  return s;
}
std::uint64_t cells_range(const GridDims& d, const std::uint32_t* a) {
  std::uint64_t s = 0;
  for (const auto& [i, j, k] : grid_cells(d)) s += a[grid_hex(d, i, j, k)] * static_cast<std::uint64_t>(i + j + k);
  return s;
}
