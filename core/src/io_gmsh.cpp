// Gmsh .msh reader and writer.
#include "io_common.hpp"

namespace hexdual::io {
HexMesh read_gmsh(const std::string& path, std::string_view) { throw Error(path + ": Gmsh not implemented yet"); }
void write_gmsh(const HexMesh&, Sink&, bool) { throw Error("Gmsh not implemented yet"); }
}  // namespace hexdual::io
