// check_before_write: the validity rule of the commands that write meshes (validity_cli.hpp).
#include "validity_cli.hpp"

#include <iostream>

namespace hexdual::cli {

int check_before_write(std::span<const double> scaled_jacobians, bool allow_invalid, const std::string& command,
                       const std::string& hint) {
  const InvalidHexes bad = find_invalid_hexes(scaled_jacobians);
  if (bad.total() == 0) return 0;
  const std::string what = describe_invalid_hexes(bad);
  if (allow_invalid) {
    std::cerr << "hexdual " << command << ": warning: writing a mesh with " << what << " (--allow-invalid)\n";
    return kExitWroteInvalid;
  }
  throw Error("the result has " + what + "; nothing written (--allow-invalid writes it anyway" +
              (hint.empty() ? std::string() : "; " + hint) + ")");
}

int check_before_write(const HexMesh& mesh, const Args& args, const std::string& command, const std::string& hint) {
  return check_before_write(scaled_jacobians(mesh), args.has("allow-invalid"), command, hint);
}

}  // namespace hexdual::cli
