// Fuzz target: the refine region SPEC parser, and on what it accepts the whole level on a
// small box grid (5 x 4 x 3 cells): marking, closure, planning, plan validation,
// instantiation and the dual/ checks. Input: up to three SPECs, one per line (a union).
// The contract: parse_region / mark_region / close_region refuse with hexdual::Error; a
// region they accept is refined into a mesh that passes check_refined (else a crash).
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_input.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/refine/refine.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hexdual;
  using namespace hexdual::refine;
  if (size > 512) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<RegionSpec> specs;
  try {
    std::size_t start = 0;
    while (start <= text.size() && specs.size() < 3) {
      const auto nl = text.find('\n', start);
      const std::string_view line = text.substr(start, nl == std::string_view::npos ? std::string_view::npos : nl - start);
      specs.push_back(parse_region(line));
      if (nl == std::string_view::npos) break;
      start = nl + 1;
    }
  } catch (const Error&) {
    return 0;
  }
  static const HexMesh grid = box_grid({5, 4, 3}, {5, 4, 3});
  // The input grid carries a field for field: specs.
  LatticeMesh lm = start_refinement(grid);
  auto f = lm.mesh.hex_attributes().add<std::int32_t>("f", 1, 0);
  for (std::size_t h = 0; h < f.size(); ++h) f[h] = static_cast<std::int32_t>(h % 7 == 0);
  try {
    const auto marked = mark_region(lm, specs);
    ClosureReport report;
    const auto zones = close_region(lm, marked, true, report);
    const RefinementPlan plan = plan_refinement(lm, zones);
    fuzz::require(validate_plan(lm, plan).empty());
    const LatticeMesh out = instantiate_plan(lm, plan, 1);
    const std::vector<double> sj = scaled_jacobians(out.mesh);
    (void)check_refined(out.mesh, sj, 2, 1);  // throws RefineError (a crash here) if it fails
  } catch (const RefineError&) {
    fuzz::require(false);  // closure (allowed to grow) refines every region it accepts
  } catch (const Error&) {
  }
  return 0;
}
