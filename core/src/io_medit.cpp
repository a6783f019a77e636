// MEDIT .mesh reader and writer.
#include "io_common.hpp"

namespace hexdual::io {
HexMesh read_medit(const std::string& path, std::string_view) { throw Error(path + ": MEDIT not implemented yet"); }
void write_medit(const HexMesh&, Sink&) { throw Error("MEDIT not implemented yet"); }
}  // namespace hexdual::io
