// What a command that replaces hexes does to the side sets of its input: HexMesh's
// editing (replace_hexes) keeps the side-set faces of the hexes it keeps and drops those
// of the hexes it removes. The commands warn on stderr, one line, when faces were dropped.
#pragma once

#include <cstddef>
#include <iostream>
#include <string>

#include "hexdual/core/hex_mesh.hpp"

namespace hexdual::cli {

[[nodiscard]] inline std::size_t side_set_faces(const HexMesh& m) {
  std::size_t n = 0;
  for (const SideSet& s : m.side_sets()) n += s.faces.size();
  return n;
}

/// The warning, when `out` holds fewer side-set faces than `in` held `in_faces`.
inline void warn_side_set_losses(std::size_t in_faces, const HexMesh& out, const std::string& command) {
  const std::size_t kept = side_set_faces(out);
  if (kept >= in_faces) return;
  std::cerr << "hexdual " << command << ": warning: " << in_faces - kept << " of the input's " << in_faces
            << " side-set faces were dropped with the hexes they belong to\n";
}

}  // namespace hexdual::cli
