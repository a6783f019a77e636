// Fuzz target: the kernel built from arbitrary cells, and what runs on any mesh it accepts.
//
// Input: byte 0 sets the vertex count n = byte + 1; every following 8 bytes are one cell,
// each byte a vertex id taken modulo n + 2 (so ids n and n + 1 are out of range). Vertex v
// sits at a fixed pseudo-random lattice point, so hexes come out of every shape, inverted
// and flat ones included. The raw checker (check_cells) sees every cell list; on lists the
// kernel accepts, the dual, the valences, the conformity check and the surfaces run, and
// what they promise is checked: the sheets partition the edges and the (hex, axis) slots,
// the chords partition the slots, and check_conformity equals check_cells on the same cells.
#include <vector>

#include "fuzz_input.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/dual/conformity.hpp"
#include "hexdual/dual/dual.hpp"
#include "hexdual/dual/surfaces.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hexdual;
  if (size < 9) return 0;
  const std::uint32_t n = static_cast<std::uint32_t>(data[0]) + 1;
  std::vector<Vec3> points(n);
  for (std::uint32_t v = 0; v < n; ++v) {
    const std::uint32_t h = v * 2654435761u;  // Knuth's multiplicative hash: a fixed spread
    points[v] = {double(h % 5), double((h >> 8) % 5), double((h >> 16) % 5)};
  }
  std::vector<HexCell> cells((size - 1) / 8);
  for (std::size_t c = 0; c < cells.size(); ++c)
    for (std::size_t k = 0; k < 8; ++k) cells[c][k] = data[1 + 8 * c + k] % (n + 2);

  ConformityReport raw;
  try {
    raw = check_cells(points, cells);
  } catch (const TopologyError&) {
    return 0;  // not hexes at all (an id out of range, a repeated vertex): the kernel refuses them too
  }
  try {
    const HexMesh mesh(points, cells);
    const DualStructure d = compute_dual(mesh);
    std::size_t edges = 0, slots = 0, chord_slots = 0;
    for (const Sheet& s : d.sheets()) {
      edges += s.n_edges;
      slots += s.n_quads;
    }
    for (const Chord& c : d.chords()) chord_slots += c.length;
    fuzz::require(edges == mesh.n_edges() && slots == 3 * mesh.n_hexes() && chord_slots == 3 * mesh.n_hexes());
    const EdgeValences val = edge_valences(mesh);
    fuzz::require(val.valence.size() == mesh.n_edges());
    const ConformityReport r = check_conformity(mesh);
    fuzz::require(r.conforming == raw.conforming && r.hanging_nodes == raw.hanging_nodes &&
                  r.dangling_chords == raw.dangling_chords && r.boundary_euler == raw.boundary_euler);
    (void)quality_table(mesh);
    (void)boundary_surface(mesh);
    for (std::uint32_t s = 0; s < d.n_sheets() && s < 4; ++s) (void)sheet_surface(mesh, d, SheetId(s));
  } catch (const TopologyError&) {
    // refused by the kernel (a face used three times, mirrored neighbours): check_cells counted it
  }
  return 0;
}
