// The body of the mesh-reader targets: read the input as one format; on success the mesh
// is valid, so its counts must agree with what the raw reader saw.
#pragma once

#include "fuzz_input.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/io.hpp"

namespace hexdual::fuzz {

inline int read_mesh_input(const std::uint8_t* data, std::size_t size, const char* ext, MeshFormat format) {
  const std::string path = input_file(data, size, ext);
  try {
    const RawMesh raw = read_raw_mesh(path, format);
    const HexMesh mesh = read_mesh(path, format);
    require(mesh.n_hexes() == raw.cells.size() && mesh.n_vertices() == raw.points.size());
    for (const Attribute& a : mesh.hex_attributes().all()) require(a.entities() == mesh.n_hexes());
    for (const Attribute& a : mesh.vertex_attributes().all()) require(a.entities() == mesh.n_vertices());
  } catch (const Error&) {
    // refused with a message: what a reader must do with bad input
  }
  return 0;
}

}  // namespace hexdual::fuzz
