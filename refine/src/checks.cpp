// The verdicts on a refinement result (checks.hpp), and check_refined.
#include "checks.hpp"

#include <algorithm>
#include <utility>
#include <vector>

#include "hexdual/core/quality.hpp"
#include "hexdual/core/validity_text.hpp"
#include "hexdual/refine/refine.hpp"

namespace hexdual::refine {

namespace impl {

std::string invalid_hexes_text(const ConformityReport& r) {
  std::vector<std::pair<std::uint32_t, HexValidity>> first;
  auto take = [&](const std::vector<HexId>& list, HexValidity v) {
    for (std::size_t i = 0; i < list.size() && i < 5; ++i) first.emplace_back(list[i].idx(), v);
  };
  take(r.degenerate_list, HexValidity::Degenerate);
  take(r.inverted_list, HexValidity::Inverted);
  take(r.undefined_list, HexValidity::Undefined);
  std::sort(first.begin(), first.end());
  if (first.size() > 5) first.resize(5);
  std::string s = invalid_counts_phrase(r.inverted, r.degenerate, r.undefined) + " (first: ";
  for (std::size_t i = 0; i < first.size(); ++i)
    s += (i ? ", hex " : "hex ") + std::to_string(first[i].first) + " " + validity_name(first[i].second);
  return s + (r.invalid() > first.size() ? ", ...)" : ")");
}

std::string dual_failures(const ConformityReport& r, std::int64_t input_boundary_euler) {
  std::string bad;
  auto add = [&](const std::string& s) { bad += (bad.empty() ? "" : "; ") + s; };
  if (r.dangling_chords) {
    add(std::to_string(r.dangling_chords) + " dangling chords (first end: half-face " +
        std::to_string(r.dangling_chord_ends.front().idx()) + ")");
  }
  if (r.hanging_nodes) add(std::to_string(r.hanging_nodes) + " hanging nodes (first: vertex " + std::to_string(r.hanging_node_list.front().idx()) + ")");
  if (r.boundary_contacts)
    add(std::to_string(r.boundary_contacts) + " boundary contacts (first: vertex " +
        std::to_string(r.boundary_contact_list.front().idx()) + ")");
  if (r.faces_over_shared) add(std::to_string(r.faces_over_shared) + " faces used by more than two hexes");
  if (r.nonmanifold_boundary()) add(std::to_string(r.nonmanifold_boundary()) + " non-manifold boundary edges/vertices");
  if (r.boundary_euler != input_boundary_euler)
    add("boundary Euler characteristic " + std::to_string(r.boundary_euler) + " instead of the input's " +
        std::to_string(input_boundary_euler));
  if (!r.conforming && bad.empty()) add("not conforming");
  return bad;
}

ConformityReport judged(ConformityReport r, std::int64_t input_boundary_euler, int level, bool allow_invalid,
                        const std::string& subject) {
  const std::string bad = dual_failures(r, input_boundary_euler);
  if (!bad.empty())
    throw RefineError(subject + ": level " + std::to_string(level) + " result fails the dual checks (a bug of the planner or "
                      "of a template, not of the input: please report it with the command): " + bad +
                      (r.invalid() > 0 ? "; " + invalid_hexes_text(r) : std::string()));
  if (r.invalid() > 0 && !allow_invalid)
    throw RefineError(subject + ": level " + std::to_string(level) + " result has " + invalid_hexes_text(r) +
                      "; nothing returned (allow_invalid returns it anyway)");
  return r;
}

}  // namespace impl

ConformityReport check_refined(const HexMesh& result, std::span<const double> scaled_jacobians,
                               std::int64_t input_boundary_euler, int level, bool allow_invalid) {
  return impl::judged(check_conformity(result, scaled_jacobians), input_boundary_euler, level, allow_invalid);
}

}  // namespace hexdual::refine
