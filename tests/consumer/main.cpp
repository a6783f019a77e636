// Builds a 2x2x2 block through the installed headers and checks the kernel's counts.
#include <hexdual/core/hex_mesh.hpp>

#include <cstdio>

int main() {
  using namespace hexdual;
  std::vector<Vec3> pts;
  for (int k = 0; k <= 2; ++k)
    for (int j = 0; j <= 2; ++j)
      for (int i = 0; i <= 2; ++i) pts.push_back({double(i), double(j), double(k)});
  auto id = [](int i, int j, int k) { return static_cast<std::uint32_t>(i + 3 * (j + 3 * k)); };
  std::vector<HexCell> cells;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i)
        cells.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                         id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  const HexMesh mesh(std::move(pts), std::move(cells));
  std::printf("consumer: %zu hexes, %zu faces, %zu edges\n", mesh.n_hexes(), mesh.n_faces(), mesh.n_edges());
  // The hexes around the block's central vertical edge (edge 11 of hex 0 runs from its
  // corner 2 at (1,1,0) to corner 6 at (1,1,1)): all four bottom hexes, in order.
  std::size_t around = 0;
  for (const FanStep& s : mesh.edge_fan(mesh.edge(HexId(0), 11))) {
    std::printf("hex %u\n", s.hex.idx());
    ++around;
  }
  // 2x2x2: faces 3*3*2*2 = 36, edges 3*2*3*3 = 54
  return (mesh.n_hexes() == 8 && mesh.n_faces() == 36 && mesh.n_edges() == 54 && around == 4) ? 0 : 1;
}
