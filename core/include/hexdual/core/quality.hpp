// Element quality: the scaled Jacobian of a hex exactly as Verdict defines it, and the
// per-mesh summaries the thesis reports (# Elements, Ave, Std Dev, Min, Max), a histogram,
// and the per-hex values as a hex attribute for output files.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hexdual/core/geometry.hpp"
#include "hexdual/core/handles.hpp"

namespace hexdual {

class HexMesh;

/// Verdict's VERDICT_DBL_MAX: the value returned for a hex with a zero-length vector.
inline constexpr double kVerdictDblMax = 1.0e30;
/// Verdict's VERDICT_DBL_MIN: a squared vector length at or below it counts as zero.
inline constexpr double kVerdictDblMin = 1.0e-30;

/// The scaled Jacobian of a hex (corners in VTK order): the minimum over the centre and
/// the 8 corners of a.(b x c) / (|a||b||c|). 1 for a cube, 0 for a flat corner, negative
/// when inverted; kVerdictDblMax if any of the 27 vectors has zero length (as Verdict);
/// NaN if a coordinate is not finite.
[[nodiscard]] double scaled_jacobian(const HexPoints& p);

/// The 9 terms whose minimum is the scaled Jacobian: term[0] at the centre (the principal
/// axes), term[1 + c] at corner c (VTK order). Corner c's term depends only on corner c
/// and its three edge neighbours, the centre's on all 8. `degenerate` when one of the 27
/// vectors has zero length (scaled_jacobian then returns kVerdictDblMax; the terms from
/// that one on are not computed). The coordinates must be finite (scaled_jacobian checks).
struct ScaledJacobianTerms {
  std::array<double, 9> term{};
  bool degenerate = false;
};
[[nodiscard]] ScaledJacobianTerms scaled_jacobian_terms(const HexPoints& p);

/// scaled_jacobian with a memo, for many hexes of few shapes. The value is a function of
/// the hex's 12 edge vectors (each the difference of its two corners, as scaled_jacobian
/// computes them), so a hex whose edge vectors are bitwise those of an earlier one takes
/// that one's value: on a box grid every cell, and the same child of the same template
/// in every parent cell, is computed once. The result is always bitwise the value of
/// scaled_jacobian(p). A direct-mapped table (a new shape evicts the one in its slot);
/// when hits stay rare (sheared DEM columns: every hex its own shape) it stops looking.
class ScaledJacobianMemo {
 public:
  ScaledJacobianMemo();
  [[nodiscard]] double operator()(const HexPoints& p);

 private:
  struct Entry {
    std::array<std::uint64_t, 36> key;  // the bits of the 12 forward edge vectors (quality.cpp)
    double value;
  };
  std::vector<Entry> table_;
  std::size_t lookups_ = 0, hits_ = 0;
  bool on_ = true;
};

// ---- Validity: the one notion every layer, the CLI and Python use ----
//
// A hex is usable only if its Jacobian is positive everywhere. From the scaled Jacobian
// (the minimum of the 9 normalised determinants above):
//   Inverted    value < -kFlatTolerance: some corner's (or the centre's) Jacobian is negative;
//   Degenerate  |value| <= kFlatTolerance (a flat corner: three coplanar edge vectors, or a
//               hex squashed to a plane) or Verdict's 1e30 (a zero-length edge or axis: two
//               corners at one point);
//   Undefined   NaN (a coordinate missing or not finite);
//   Valid       otherwise (value > kFlatTolerance).
// A flat hex is as unusable as an inverted one (a solver divides by its Jacobian), so
// "valid" means strictly positive beyond the tolerance, and every command that writes a
// mesh treats Degenerate, Inverted and Undefined alike as invalid.
//
// Why 1e-9: a term is det(a, b, c) / (|a||b||c|), a dimensionless sine-like ratio. Its
// rounding noise is about 2^-52 times the coordinates' magnitude over the edge lengths:
// 2e-10 for a 1 m hex at 10^6 m from the origin (UTM coordinates), far less on meshes
// near the origin. A true zero (a corner made flat by construction) therefore computes to
// within 1e-9, and 1e-9 is far below any hex a mesher keeps (a corner angle of 6e-8
// degrees). Values in (0, 1e-9] are flat hexes that rounding made positive.

/// Scaled Jacobians of magnitude at or below this count as zero (see above).
inline constexpr double kFlatTolerance = 1e-9;

enum class HexValidity : std::uint8_t { Valid, Degenerate, Inverted, Undefined };

/// The validity of a hex from its scaled Jacobian (scaled_jacobian's value).
[[nodiscard]] constexpr HexValidity hex_validity(double scaled_jacobian_value) noexcept {
  const double v = scaled_jacobian_value;
  if (v != v) return HexValidity::Undefined;
  if (v >= kVerdictDblMax) return HexValidity::Degenerate;
  if (v < -kFlatTolerance) return HexValidity::Inverted;
  if (v <= kFlatTolerance) return HexValidity::Degenerate;
  return HexValidity::Valid;
}
[[nodiscard]] constexpr bool is_valid_hex(double scaled_jacobian_value) noexcept {
  return hex_validity(scaled_jacobian_value) == HexValidity::Valid;
}
/// "valid", "degenerate", "inverted", "undefined".
[[nodiscard]] const char* validity_name(HexValidity v) noexcept;

/// The thesis's quality table over a set of hexes, with the validity counts.
/// The statistics (ave, std, min, max) run over the hexes whose scaled Jacobian is a
/// number: Verdict's 1e30 of a zero-length vector is a sentinel, not a quality, and NaN
/// is no value; both are left out (`left_out()`), and counted.
struct QualityTable {
  std::size_t elements = 0;     ///< hexes with a value (NaN excluded), zero-length ones included
  std::size_t scored = 0;       ///< hexes in ave/std/min/max: elements - zero_length
  double ave = 0;
  double std = 0;  ///< sample standard deviation (n - 1) of the scored; 0 for fewer than 2
  double min = 0;  ///< over the scored (0 when none is scored)
  double max = 0;
  std::size_t inverted = 0;     ///< HexValidity::Inverted
  std::size_t degenerate = 0;   ///< HexValidity::Degenerate: flat and zero-length together
  std::size_t zero_length = 0;  ///< of the degenerate, those at Verdict's 1e30 (not scored)
  std::size_t undefined = 0;    ///< NaN values (hexes with missing coordinates): not in the statistics

  /// Hexes not in the statistics: the zero-length ones and the undefined ones.
  [[nodiscard]] std::size_t left_out() const { return zero_length + undefined; }
  /// Hexes that are not Valid (inverted, degenerate or undefined).
  [[nodiscard]] std::size_t invalid() const { return inverted + degenerate + undefined; }
};

/// Summary of given values (one per hex).
[[nodiscard]] QualityTable quality_table(std::span<const double> values);
/// Scaled Jacobian of every hex of the mesh, by hex id (through ScaledJacobianMemo).
[[nodiscard]] std::vector<double> scaled_jacobians(const HexMesh& mesh);
[[nodiscard]] QualityTable quality_table(const HexMesh& mesh);
/// Over a subset of hexes only (e.g. those whose nodes all have coordinates).
[[nodiscard]] QualityTable quality_table(const HexMesh& mesh, std::span<const HexId> subset);

/// Counts of values in equal bins over [lo, hi]; values outside go to below/above
/// (a value equal to hi falls in the last bin).
struct QualityHistogram {
  double lo = -1, hi = 1;
  std::vector<std::size_t> counts;
  std::size_t below = 0, above = 0;
};
[[nodiscard]] QualityHistogram quality_histogram(std::span<const double> values, int bins = 20, double lo = -1,
                                                 double hi = 1);

/// Adds (or overwrites) the hex attribute "scaled_jacobian" (1 float64 per hex) and
/// returns the values.
std::span<double> store_scaled_jacobian(HexMesh& mesh);

/// The table in the thesis's columns, header line and value line:
///   "# Elements  Ave     Std Dev   Min     Max"
///   "200         0.1708  2.92E-01  0.0000  0.9221"
[[nodiscard]] std::string format_quality_table(const QualityTable& t);
/// One line per bin: "[-1.00, -0.90)  count  bar".
[[nodiscard]] std::string format_histogram(const QualityHistogram& h);

}  // namespace hexdual
