// Fuzz target: the Gmsh reader, 2.2 and 4.1 (the version comes from the file; MeshFormat::Gmsh41 only names the family).
#include "mesh_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return hexdual::fuzz::read_mesh_input(data, size, ".msh", hexdual::MeshFormat::Gmsh41);
}
