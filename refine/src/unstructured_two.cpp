// 2-refinement of an unstructured mesh (unstructured_two.hpp): not implemented here yet;
// refused, naming the method that works on any hex mesh.
#include "unstructured_two.hpp"

#include "hexdual/core/error.hpp"

namespace hexdual::refine::impl {

RefineError unstructured_two_refusal(const std::string& what) {
  return RefineError("refine of " + escape_text(what, 200) +
                     ": 2-refinement of a mesh that is not a structured grid is not available: use --method "
                     "3-refinement (node marking, any hex mesh)");
}

RefineResult refine_unstructured_two(HexMesh mesh, const RefineOptions& options, const std::string& what) {
  (void)mesh;
  (void)options;
  throw unstructured_two_refusal(what);
}

}  // namespace hexdual::refine::impl
