// The Verdict scaled Jacobian of a hex and the per-mesh quality summaries.
//
// What Verdict does (read in sandialabs/verdict, V_HexMetric.cpp, hex_scaled_jacobian,
// and verdict.h; reproduced here from that reading, not copied):
//  - it evaluates the centre first, with the principal axes X1, X2, X3 (sums of the four
//    edge vectors of each direction), then the 8 corners with the edge triples of the
//    design (corner 0: 1,3,4; corner 1: 2,0,5; ... corner 7: 6,4,3);
//  - at every one of those 9 points, if any of the three vectors has a squared length
//    <= VERDICT_DBL_MIN (1e-30), the whole function returns VERDICT_DBL_MAX (1e30) at once:
//    a zero-length vector does not just spoil its own term, it makes the hex report 1e30;
//  - otherwise it returns the minimum of det / (|a||b||c|), clamped only to
//    [-VERDICT_DBL_MAX, VERDICT_DBL_MAX]; there is no clamp to [-1, 1] (Hadamard's
//    inequality bounds each term by 1 in magnitude anyway).
// We follow that exactly. A flat corner (three non-zero coplanar vectors) gives 0; two
// coincident nodes give 1e30. Both are Degenerate by hex_validity (quality.hpp), and the
// quality table leaves the 1e30 sentinel out of its statistics (it is not a quality).
#include "hexdual/core/quality.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "hexdual/core/hex_mesh.hpp"
#include "scaled_jacobian_terms.hpp"

namespace hexdual {

ScaledJacobianTerms scaled_jacobian_terms(const HexPoints& p) {
  ScaledJacobianTerms t;
  if (!sj::centre_term(p, t.term[0])) {
    t.degenerate = true;
    return t;
  }
  for (int c = 0; c < 8; ++c) {
    if (!sj::corner_term(p, c, t.term[static_cast<std::size_t>(c) + 1])) {
      t.degenerate = true;
      return t;
    }
  }
  return t;
}

double scaled_jacobian(const HexPoints& p) {
  for (const Vec3& q : p)
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) return std::nan("");
  const ScaledJacobianTerms t = scaled_jacobian_terms(p);
  if (t.degenerate) return kVerdictDblMax;
  double best = kVerdictDblMax;
  for (const double term : t.term) best = std::min(best, term);
  return std::clamp(best, -kVerdictDblMax, kVerdictDblMax);
}

// The memo's argument that a hit is exact. scaled_jacobian(p) reads p only through the
// differences q - r of the two corners of each of the 12 edges, in both directions (the
// corner vectors, and X1, X2, X3 as sums of the forward ones). The key is the 12 forward
// differences. A backward difference is the exact negation of the forward one (IEEE
// rounding is symmetric) unless it is zero, where its sign depends on the signs of the
// zero coordinates; without -0.0 among the coordinates x - x is +0.0 both ways. So a hex
// without -0.0 coordinates and with finite forward differences (then its coordinates are
// finite too: inf - x and NaN - x are never finite) gets the same bits as any other such
// hex with the same key. Hexes that are not such are computed directly.

namespace {

constexpr std::size_t kMemoSlots = 1024;
constexpr std::uint64_t kEmptyKey = 0xfff8000000000000ull;  // a NaN: no finite difference has these bits
constexpr std::uint64_t kMinusZero = 0x8000000000000000ull;
constexpr std::uint64_t kExponent = 0x7ff0000000000000ull;

}  // namespace

ScaledJacobianMemo::ScaledJacobianMemo() : table_(kMemoSlots) {
  for (Entry& e : table_) e.key[0] = kEmptyKey;
}

double ScaledJacobianMemo::operator()(const HexPoints& p) {
  if (!on_) return scaled_jacobian(p);
  std::uint64_t pb[24];
  std::memcpy(pb, p.data(), sizeof pb);
  // (x - 1) & ~x has its top bit set exactly when x is 0: the loop has no branch and no
  // 64-bit compare (which SSE2 lacks), so it vectorises.
  std::uint64_t zero = 0;
  for (std::uint64_t b : pb) {
    const std::uint64_t x = b ^ kMinusZero;
    zero |= (x - 1) & ~x;
  }
  if (zero >> 63) return scaled_jacobian(p);
  const Vec3 d[12] = {p[1] - p[0], p[2] - p[3], p[5] - p[4], p[6] - p[7], p[3] - p[0], p[2] - p[1],
                      p[7] - p[4], p[6] - p[5], p[4] - p[0], p[5] - p[1], p[6] - p[2], p[7] - p[3]};
  std::array<std::uint64_t, 36> key;
  std::memcpy(key.data(), d, sizeof key);
  // Four independent multiply chains (a short dependency chain), then mixed.
  std::uint64_t h0 = 0, h1 = 0, h2 = 0, h3 = 0;
  for (std::size_t i = 0; i < 36; i += 4) {
    h0 = (h0 ^ key[i]) * 0x9e3779b97f4a7c15ull;
    h1 = (h1 ^ key[i + 1]) * 0xc2b2ae3d27d4eb4full;
    h2 = (h2 ^ key[i + 2]) * 0x165667b19e3779f9ull;
    h3 = (h3 ^ key[i + 3]) * 0xff51afd7ed558ccdull;
  }
  std::uint64_t h = h0 ^ (h1 >> 17) ^ (h2 >> 31) ^ (h3 >> 43);
  h ^= h >> 29;
  Entry& e = table_[static_cast<std::size_t>(h * 0x9e3779b97f4a7c15ull >> 54) & (kMemoSlots - 1)];
  // Every 4096 lookups: fewer than 1 in 16 hits means the hexes do not repeat.
  if ((++lookups_ & 4095) == 0 && hits_ * 16 < lookups_) on_ = false;
  if (e.key == key) {
    ++hits_;
    return e.value;
  }
  const double v = scaled_jacobian(p);
  bool finite = true;
  for (std::uint64_t b : key) finite &= (b & kExponent) != kExponent;
  if (finite) {
    e.key = key;
    e.value = v;
  }
  return v;
}

const char* validity_name(HexValidity v) noexcept {
  switch (v) {
    case HexValidity::Valid: return "valid";
    case HexValidity::Degenerate: return "degenerate";
    case HexValidity::Inverted: return "inverted";
    case HexValidity::Undefined: return "undefined";
  }
  return "?";
}

QualityTable quality_table(std::span<const double> values) {
  QualityTable t;
  // Two passes (mean, then squared deviations) keep the variance accurate when all
  // values are close to each other, as on a near-uniform grid.
  const auto scored = [](double v) { return !std::isnan(v) && v < kVerdictDblMax; };
  double sum = 0;
  for (double v : values) {
    switch (hex_validity(v)) {
      case HexValidity::Undefined: ++t.undefined; continue;
      case HexValidity::Inverted: ++t.inverted; break;
      case HexValidity::Degenerate: ++t.degenerate; break;
      case HexValidity::Valid: break;
    }
    ++t.elements;
    if (!scored(v)) {
      ++t.zero_length;
      continue;
    }
    if (t.scored == 0) t.min = t.max = v;
    t.min = std::min(t.min, v);
    t.max = std::max(t.max, v);
    ++t.scored;
    sum += v;
  }
  if (t.scored == 0) return t;
  t.ave = sum / static_cast<double>(t.scored);
  if (t.scored > 1) {
    double ss = 0;
    for (double v : values)
      if (scored(v)) ss += (v - t.ave) * (v - t.ave);
    t.std = std::sqrt(ss / static_cast<double>(t.scored - 1));
  }
  return t;
}

std::vector<double> scaled_jacobians(const HexMesh& mesh) {
  std::vector<double> q(mesh.n_hexes());
  if (q.size() < kMemoSlots) {  // too few hexes to pay for the memo's table
    for (const HexId h : mesh.hexes()) q[h.idx()] = scaled_jacobian(mesh.hex_points(h));
    return q;
  }
  ScaledJacobianMemo memo;
  for (const HexId h : mesh.hexes()) q[h.idx()] = memo(mesh.hex_points(h));
  return q;
}

QualityTable quality_table(const HexMesh& mesh) { return quality_table(scaled_jacobians(mesh)); }

QualityTable quality_table(const HexMesh& mesh, std::span<const HexId> subset) {
  std::vector<double> q;
  q.reserve(subset.size());
  for (HexId h : subset) {
    if (h.idx() >= mesh.n_hexes()) throw Error("quality_table: hex " + std::to_string(h.idx()) + " out of range");
    q.push_back(scaled_jacobian(mesh.hex_points(h)));
  }
  return quality_table(q);
}

QualityHistogram quality_histogram(std::span<const double> values, int bins, double lo, double hi) {
  if (bins < 1 || !(hi > lo)) throw Error("quality_histogram: need bins >= 1 and lo < hi");
  QualityHistogram h;
  h.lo = lo;
  h.hi = hi;
  h.counts.assign(static_cast<std::size_t>(bins), 0);
  const double width = (hi - lo) / bins;
  for (double v : values) {
    if (std::isnan(v)) continue;
    if (v < lo) {
      ++h.below;
    } else if (v > hi) {
      ++h.above;
    } else {
      auto b = static_cast<std::size_t>((v - lo) / width);
      if (b >= h.counts.size()) b = h.counts.size() - 1;  // v == hi, or rounding at the top
      ++h.counts[b];
    }
  }
  return h;
}

std::span<double> store_scaled_jacobian(HexMesh& mesh) {
  const std::vector<double> q = scaled_jacobians(mesh);
  auto values = mesh.hex_attributes().add(keys::scaled_jacobian);
  std::copy(q.begin(), q.end(), values.begin());
  return values;
}

std::string format_quality_table(const QualityTable& t) {
  // Elements with thousands separators as the thesis prints them ("4,320").
  const std::string digits = std::to_string(t.elements);
  std::string n;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) n.push_back(',');
    n.push_back(digits[i]);
  }
  char line[160];
  std::snprintf(line, sizeof line, "%-12s%-10.4f%-11.2E%-10.4f%.4f", n.c_str(), t.ave, t.std, t.min, t.max);
  std::string out = "# Elements  Ave       Std Dev    Min       Max\n";
  out += line;
  out += '\n';
  return out;
}

std::string format_histogram(const QualityHistogram& h) {
  std::string out;
  std::size_t peak = 1;
  for (std::size_t c : h.counts) peak = std::max(peak, c);
  const double width = (h.hi - h.lo) / static_cast<double>(h.counts.size());
  char line[128];
  if (h.below) {
    std::snprintf(line, sizeof line, "       < %5.2f  %8zu\n", h.lo, h.below);
    out += line;
  }
  for (std::size_t b = 0; b < h.counts.size(); ++b) {
    const double a = h.lo + width * static_cast<double>(b);
    const bool last = b + 1 == h.counts.size();
    std::snprintf(line, sizeof line, "[%5.2f, %5.2f%c  %8zu  ", a, a + width, last ? ']' : ')', h.counts[b]);
    out += line;
    out += std::string(h.counts[b] * 40 / peak, '#');
    out += '\n';
  }
  if (h.above) {
    std::snprintf(line, sizeof line, "       > %5.2f  %8zu\n", h.hi, h.above);
    out += line;
  }
  return out;
}

}  // namespace hexdual
