// OpenVolumeMesh .ovm reader and writer.
#include "io_common.hpp"

namespace hexdual::io {
HexMesh read_ovm(const std::string& path, std::string_view) { throw Error(path + ": OVM not implemented yet"); }
void write_ovm(const HexMesh&, Sink&) { throw Error("OVM not implemented yet"); }
}  // namespace hexdual::io
