// Fuzz target: the Ovm reader (read_raw_mesh and read_mesh with MeshFormat::Ovm).
#include "mesh_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return hexdual::fuzz::read_mesh_input(data, size, ".ovm", hexdual::MeshFormat::Ovm);
}
