// Internal to refine/: the verdicts on a refinement result, the dual/ checks and validity
// (refine.hpp check_refined), shared by every method's level and by the smoothing after
// the last: what failed in words, and the RefineError when something did.
#pragma once

#include <cstdint>
#include <string>

#include "hexdual/dual/conformity.hpp"

namespace hexdual::refine::impl {

/// A structured block is a ball: its boundary is a sphere, Euler characteristic 2 (the
/// boundary every result of refine_grid must keep).
inline constexpr std::int64_t kBallEuler = 2;

/// The invalid hexes of a report (its validity lists, record_validity), as the errors
/// name them: "4 degenerate and 1 inverted hexes (first: hex 1021 degenerate, ...)". Only
/// called when there are some; reads the lists, not the hexes.
[[nodiscard]] std::string invalid_hexes_text(const ConformityReport& r);

/// What the dual/ checks of a report found wrong, "; "-separated (empty: nothing):
/// dangling chords, hanging nodes, boundary contacts, over-shared faces, a non-manifold
/// boundary, another Euler characteristic than the input's, or not conforming.
[[nodiscard]] std::string dual_failures(const ConformityReport& r, std::int64_t input_boundary_euler);

/// check_refined's verdict on a finished report (its validity recorded: record_validity):
/// r, or the RefineError listing what failed, "SUBJECT: level L result ..." (`subject`:
/// "refine", or "refine of FILE" naming the input, issue 26). Its invalid hexes
/// (r.invalid(): inverted, degenerate, undefined; the quality table's invalid() of the same
/// values) are no failure with allow_invalid.
[[nodiscard]] ConformityReport judged(ConformityReport r, std::int64_t input_boundary_euler, int level, bool allow_invalid,
                                      const std::string& subject = "refine");

}  // namespace hexdual::refine::impl
