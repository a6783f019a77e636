// Refines a box grid through the installed headers and libraries (hexdual::refine), with
// the templates compiled into the library: the design's 568 hexes for a centred 2x2x2
// block of 6x6x6 with the family order x, y, z.
#include <hexdual/core/grid.hpp>
#include <hexdual/refine/refine.hpp>

#include <cstdio>

int main() {
  hexdual::refine::RefineOptions o;
  o.regions = {hexdual::refine::parse_region("box:2-3,2-3,2-3")};
  o.plan.order = std::array<int, 3>{0, 1, 2};
  const auto r = hexdual::refine::refine_grid(hexdual::box_grid({6, 6, 6}), o);
  for (const auto& it : r.iterations)
    std::printf("consumer refine: %zu hexes, min scaled Jacobian %.4f\n", it.quality.elements, it.quality.min);
  return r.mesh.n_hexes() == 568 && r.mesh.hex_attributes().has("template") ? 0 : 1;
}
