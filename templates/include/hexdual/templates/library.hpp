// The template library: the stored templates of templates/data (the six 2-refinement
// templates a-f of thesis Figure 3-1 and the 3-refinement baseline), found by name or by
// pattern.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hexdual/templates/template.hpp"

namespace hexdual::templates {

/// The template directory of this source tree (templates/data), or $HEXDUAL_TEMPLATE_DIR
/// if set: where the library's files are edited. default_library() does not need it.
[[nodiscard]] std::string template_dir();

/// Every *.tmpl of `dir`, sorted by file name; throws ParseError on a bad file, Error on a
/// missing directory or a name used twice.
[[nodiscard]] std::vector<Template> load_library(const std::string& dir);

/// The templates compiled into the library (templates/data/*.tmpl at build time), in file
/// name order; parse errors name the file.
[[nodiscard]] std::vector<Template> embedded_library();

/// load_library($HEXDUAL_TEMPLATE_DIR) if that is set, else embedded_library(); read once
/// (thread-safe). So an installed hexdual needs no template files at run time.
[[nodiscard]] std::span<const Template> default_library();

/// The template named `name` in `library`, or nullptr.
[[nodiscard]] const Template* find_template(std::span<const Template> library, const std::string& name);

/// A template of `family` whose pattern is in the orbit of `target`, or nullptr.
[[nodiscard]] const Template* find_template_for(std::span<const Template> library, SplitPattern target,
                                                const std::string& family = "2-refinement");

/// A template placed in a hex's local frame for one split mask: what instantiate()
/// computes, minus the trilinear map.
struct Placement {
  const Template* tmpl = nullptr;
  std::size_t index = 0;             ///< tmpl's index in the library the table was made from (its id)
  int symmetry = -1;
  SplitPattern pattern;
  std::vector<LatticePoint> local;   ///< lattice coordinates in the target frame
  std::vector<Vec3> uvw;             ///< the same in [0,1]^3, for the trilinear map
  std::vector<HexCell> hexes;        ///< positive orientation (mirrored when needed)
  std::vector<int> directional_edges;
  std::vector<int> directional_nodes;
};

/// Every split mask one template of a family fills, placed once up front, so that a
/// refinement looks a hex's template up by its 12-bit mask in O(1) with no symmetry
/// search. The templates must outlive the table (default_library() does).
class PlacementTable {
 public:
  explicit PlacementTable(std::span<const Template> library, const std::string& family = "2-refinement");
  /// The placement for mask m, or nullptr if no template of the family fills it.
  [[nodiscard]] const Placement* find(EdgeMask m) const {
    const int i = index_[m & kAllEdges];
    return i < 0 ? nullptr : &placements_[static_cast<std::size_t>(i)];
  }
  /// Masks with a placement.
  [[nodiscard]] std::size_t size() const { return placements_.size(); }
  /// The placement's points mapped by the trilinear map of `corners` (out.size() ==
  /// p.uvw.size()).
  static void place(const Placement& p, const HexPoints& corners, std::span<Vec3> out);

 private:
  std::array<int, 4096> index_{};
  std::vector<Placement> placements_;
};

}  // namespace hexdual::templates
