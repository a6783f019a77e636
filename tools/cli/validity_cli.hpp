// The rule of every command that writes a mesh (refine, pillow, dice, extract-sheet,
// collapse-chord, smooth, templates complete, ...): it writes a valid mesh, or it refuses
// and writes nothing, naming the invalid hexes, or, asked with --allow-invalid, it writes
// the mesh anyway and exits with its own status, 3. "Valid" is core's one notion
// (quality.hpp: hex_validity): every hex's scaled Jacobian defined and > kFlatTolerance,
// so a flat or zero-length hex is refused like an inverted one.
//
//   exit 0  written, every hex valid
//   exit 1  refused (nothing written): "the result has 4 degenerate and 1 inverted hexes
//           (first: 1021 degenerate, ...); nothing written (--allow-invalid writes it anyway)"
//   exit 3  written with invalid hexes because --allow-invalid was given (a warning on
//           stderr names them the same way)
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "cli.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/core/validity_text.hpp"

/// The option's --help lines, the same in every command that writes a mesh (a string
/// literal, so that a command's help text can be one literal with it).
#define HEXDUAL_ALLOW_INVALID_HELP                                                           \
  "--allow-invalid  write the result even if a hex is inverted, degenerate (flat within 1e-9,\n" \
  "                 or a zero-length edge) or undefined (a coordinate not finite), and exit\n"  \
  "                 3. Without it such a result is refused: exit 1, nothing written, the\n"     \
  "                 count and the first hexes named.\n"

namespace hexdual::cli {

/// Exit status of a command that wrote invalid hexes because --allow-invalid asked it to.
inline constexpr int kExitWroteInvalid = 3;

/// The hexes that are not valid, by kind, and the first few of them (ascending ids).
struct InvalidHexes {
  std::size_t inverted = 0, degenerate = 0, undefined = 0;
  std::vector<std::pair<std::uint32_t, HexValidity>> first;
  [[nodiscard]] std::size_t total() const { return inverted + degenerate + undefined; }
};

/// Classifies every value (one scaled Jacobian per hex, by hex id); keeps the first `keep`.
[[nodiscard]] inline InvalidHexes find_invalid_hexes(std::span<const double> scaled_jacobians, std::size_t keep = 5) {
  InvalidHexes r;
  for (std::size_t h = 0; h < scaled_jacobians.size(); ++h) {
    const HexValidity v = hex_validity(scaled_jacobians[h]);
    if (v == HexValidity::Valid) continue;
    if (v == HexValidity::Inverted) ++r.inverted;
    if (v == HexValidity::Degenerate) ++r.degenerate;
    if (v == HexValidity::Undefined) ++r.undefined;
    if (r.first.size() < keep) r.first.emplace_back(static_cast<std::uint32_t>(h), v);
  }
  return r;
}

/// "4 degenerate and 1 inverted hexes (first: 1021 degenerate, 1022 degenerate, ...)".
[[nodiscard]] inline std::string describe_invalid_hexes(const InvalidHexes& r) {
  std::string out = invalid_counts_phrase(r.inverted, r.degenerate, r.undefined) + " (first:";
  for (std::size_t i = 0; i < r.first.size(); ++i)
    out += (i ? ", " : " ") + std::to_string(r.first[i].first) + " " + validity_name(r.first[i].second);
  if (r.total() > r.first.size()) out += ", ...";
  return out + ")";
}

/// Decides before writing. Every hex valid: returns 0. Otherwise, with `allow_invalid`:
/// prints "hexdual COMMAND: warning: writing ... (--allow-invalid)" on stderr and returns
/// kExitWroteInvalid, the status the command must exit with once it has written; without
/// it: throws Error "the result has ...; nothing written (--allow-invalid writes it
/// anyway[; HINT])", so that nothing is written and the command exits 1.
int check_before_write(std::span<const double> scaled_jacobians, bool allow_invalid, const std::string& command,
                       const std::string& hint = "");

/// The same for a mesh: its scaled Jacobians (scaled_jacobians) and --allow-invalid from `args`.
int check_before_write(const HexMesh& mesh, const Args& args, const std::string& command, const std::string& hint = "");

}  // namespace hexdual::cli
