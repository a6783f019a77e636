// Internal to refine/: 2-refinement (templates a-f) of a conforming hex mesh that is not a
// structured grid, refine()'s path for Method::TwoRefinement on such a mesh (issue 24
// item 2). Its implementation is unstructured_two.cpp.
#pragma once

#include <string>

#include "hexdual/refine/refine.hpp"

namespace hexdual::refine::impl {

/// Refines `mesh` (conforming, not a structured grid; regions evaluated by mark_cells) by
/// 2-refinement, with the report refine_grid gives; RefineError when it cannot, naming
/// what to use instead (--method 3-refinement).
[[nodiscard]] RefineResult refine_unstructured_two(HexMesh mesh, const RefineOptions& options, const std::string& what);

/// The RefineError refine_unstructured_two throws where 2-refinement is not available.
[[nodiscard]] RefineError unstructured_two_refusal(const std::string& what);

}  // namespace hexdual::refine::impl
