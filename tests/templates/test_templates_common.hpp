// Checks shared by the templates/ tests.
#pragma once

#include <catch2/catch.hpp>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/dual/conformity.hpp"

namespace templates_test {

/// The design's checks on every refinement result, for a template or a welded block of
/// templates filling a ball: conforming, no dangling chord, no hanging node, no inverted
/// hex, a closed boundary of Euler characteristic 2. Returns the report for more checks.
inline hexdual::ConformityReport check_refinement_result(const hexdual::HexMesh& mesh) {
  const hexdual::ConformityReport r = hexdual::check_conformity(mesh);
  CHECK(r.conforming);
  CHECK(r.dangling_chords == 0);
  CHECK(r.hanging_nodes == 0);
  CHECK(r.inverted == 0);
  CHECK(r.domain_boundary_euler == 2);
  return r;
}

}  // namespace templates_test
