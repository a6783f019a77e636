// smooth_nodes (smooth.hpp): smooth() on the submesh of the hexes around the free nodes.
#include <string>
#include <vector>

#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/smooth.hpp"

namespace hexdual {

SmoothReport smooth_nodes(HexMesh& mesh, std::span<const std::uint32_t> free, const SmoothOptions& options) {
  if (!options.frozen.empty()) throw Error("smooth_nodes: options.frozen must be empty (the free nodes say what moves)");
  const std::size_t nv = mesh.n_vertices();
  for (std::uint32_t v : free)
    if (v >= nv) throw Error("smooth_nodes: vertex " + std::to_string(v) + " out of range (" + std::to_string(nv) + " vertices)");
  if (free.empty()) return {};
  // The hexes with a free node, and their vertices renumbered in order of first use.
  std::vector<char> is_free(nv, 0), hex_taken(mesh.n_hexes(), 0);
  for (std::uint32_t v : free) is_free[v] = 1;
  std::vector<std::uint32_t> local(nv, kInvalidIndex), global;
  std::vector<HexCell> cells;
  for (std::uint32_t v : free)
    for (std::uint32_t h : mesh.vertex_hexes(VertexId(v))) {
      if (hex_taken[h]) continue;
      hex_taken[h] = 1;
      HexCell c = mesh.cell(HexId(h));
      for (auto& w : c) {
        if (local[w] == kInvalidIndex) {
          local[w] = static_cast<std::uint32_t>(global.size());
          global.push_back(w);
        }
        w = local[w];
      }
      cells.push_back(c);
    }
  std::vector<Vec3> pts;
  pts.reserve(global.size());
  for (std::uint32_t w : global) pts.push_back(mesh.point(VertexId(w)));
  HexMesh sub(std::move(pts), std::move(cells));  // a subset of a valid mesh's hexes: valid
  SmoothOptions o = options;
  o.frozen.assign(global.size(), 1);
  for (std::size_t i = 0; i < global.size(); ++i) o.frozen[i] = is_free[global[i]] ? 0 : 1;
  const SmoothReport report = smooth(sub, o);
  const auto out = mesh.points_mutable();
  for (std::size_t i = 0; i < global.size(); ++i)
    if (is_free[global[i]]) out[global[i]] = sub.point(VertexId(static_cast<std::uint32_t>(i)));
  return report;
}

}  // namespace hexdual
