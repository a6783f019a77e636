// Fuzz target: the VTK legacy reader (ASCII and binary, headers 3.0 / 4.2 / 5.1) (read_raw_mesh and read_mesh with MeshFormat::VtkLegacy).
#include "mesh_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return hexdual::fuzz::read_mesh_input(data, size, ".vtk", hexdual::MeshFormat::VtkLegacy);
}
