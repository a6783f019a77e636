// Fuzz target: the VTU reader (ASCII, inline base64, appended raw / base64, zlib) (read_raw_mesh and read_mesh with MeshFormat::Vtu).
#include "mesh_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return hexdual::fuzz::read_mesh_input(data, size, ".vtu", hexdual::MeshFormat::Vtu);
}
