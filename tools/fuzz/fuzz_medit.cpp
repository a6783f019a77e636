// Fuzz target: the Medit reader (read_raw_mesh and read_mesh with MeshFormat::Medit).
#include "mesh_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return hexdual::fuzz::read_mesh_input(data, size, ".mesh", hexdual::MeshFormat::Medit);
}
