// The names of the attributes that more than one place reads or writes, each once, with
// its element type and width (docs/design.md#attributes): a key instead of a string
// literal, so that a reader and a writer cannot spell one name two ways, and a typed
// accessor (AttributeSet::add / get / find / has / remove with a key) that cannot ask for
// the wrong type or width.
//
// Who writes what: core's grids write `ijk`; refinement (refine/) writes `level`,
// `source_cell`, `template` and `scaled_jacobian`, and renames `ijk` to `source_ijk`;
// `hexdual quality -o`, `store_scaled_jacobian` and the template exports write
// `scaled_jacobian`; the file formats give `medit_ref` (MEDIT) and `gmsh_physical` /
// `gmsh_entity` (Gmsh element tags), `exodus_block` (Exodus II element block ids).
// Who reads: structured-grid recognition reads `ijk`;
// `unrefined_vertices` (smooth.hpp, `--freeze-unrefined`) reads `level`, which refine/
// owns: smoothing itself takes only a frozen-vertex mask.
#pragma once

#include <cstdint>
#include <string>

namespace hexdual {

/// The name of an attribute with T values (int32 or float64), Components per entity.
template <class T, int Components>
struct AttributeKey {
  using value_type = T;
  static constexpr int components = Components;
  const char* name;
  [[nodiscard]] std::string str() const { return name; }
};

namespace keys {
/// Every grid's cell (i, j, k) (grid.hpp), 3 int32 per hex.
inline constexpr AttributeKey<std::int32_t, 3> ijk{"ijk"};
/// A refined mesh's input grid cell (i, j, k), `ijk` renamed (the result is no grid).
inline constexpr AttributeKey<std::int32_t, 3> source_ijk{"source_ijk"};
/// Refinement level of each hex: 0 for an input cell refinement left untouched.
inline constexpr AttributeKey<std::int32_t, 1> level{"level"};
/// The input cell (its id) each refined hex lies in.
inline constexpr AttributeKey<std::int32_t, 1> source_cell{"source_cell"};
/// The template that made each hex: 1 + its index in the library, 0 for none.
inline constexpr AttributeKey<std::int32_t, 1> template_index{"template"};
/// The scaled Jacobian of each hex (quality.hpp).
inline constexpr AttributeKey<double, 1> scaled_jacobian{"scaled_jacobian"};
/// A piece of a distributed refinement (dist/piece.hpp): each point's exact global key,
/// by which the pieces of a .pvtu are glued (io.hpp). Int32 while the keys fit, else
/// float64 (exact below 2^53): read it by name.
inline constexpr AttributeKey<std::int32_t, 1> global_node_id{"global_node_id"};
/// The MPI rank that made each hex (a distributed refinement's pieces).
inline constexpr AttributeKey<std::int32_t, 1> rank{"rank"};
/// MEDIT's reference number of each vertex and hex.
inline constexpr AttributeKey<std::int32_t, 1> medit_ref{"medit_ref"};
/// Gmsh's physical and elementary (entity) tags of each hex.
inline constexpr AttributeKey<std::int32_t, 1> gmsh_physical{"gmsh_physical"};
inline constexpr AttributeKey<std::int32_t, 1> gmsh_entity{"gmsh_entity"};
/// The Exodus II element block (its id) each hex is in.
inline constexpr AttributeKey<std::int32_t, 1> exodus_block{"exodus_block"};
}  // namespace keys

}  // namespace hexdual
