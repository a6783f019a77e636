// VTU (VTK XML UnstructuredGrid) reader and writer.
#include "io_common.hpp"

namespace hexdual::io {
HexMesh read_vtu(const std::string& path, std::string_view) { throw Error(path + ": VTU not implemented yet"); }
void write_vtu(const HexMesh&, Sink&, const WriteOptions&) { throw Error("VTU not implemented yet"); }
}  // namespace hexdual::io
