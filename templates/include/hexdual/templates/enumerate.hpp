// The exhaustive search of thesis Appendix A: all 2^12 split-edge sets of one hex,
// those whose six faces all carry a 2-D pattern, their classes under the 48 cube
// symmetries, the parity of their boundary quad count, and which classes the library
// fills.
//
// How the numbers come out (checked by tests/templates/test_enumerate.cpp):
//   4096 masks -> 128 with valid faces (each face has an even number of split edges:
//   a 7-dimensional subspace of GF(2)^12) -> 14 classes, the empty mask (no refinement)
//   among them -> 3 classes with an odd quad count -> 11 even classes = the empty one +
//   the thesis's "10 acceptable surface meshes" -> 6 of them filled by a-f.
// The thesis's 14 ("valid faces") counts the empty class; its 10 does not.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "hexdual/templates/pattern.hpp"

namespace hexdual::templates {

struct Template;

struct PatternClass {
  EdgeMask representative = 0;   ///< canonical (least) mask of the class
  int orbit_size = 0;            ///< masks in the class
  int split_edges = 0;
  std::array<int, 4> face_counts{};  ///< faces with None, Opposite, Adjacent, All
  int boundary_quads = 0;
  bool even = false;
  /// Closed loops formed by the faces' traces (the new sheets' borders on the hex boundary:
  /// opposite = straight chord, adjacent = turning chord, all = two crossing chords).
  int trace_loops = 0;
  std::string label;         ///< thesis label "a".."f" for the design's named classes, else ""
  std::string design_name;   ///< the design's name (face pillow, ...), else ""
  bool filled = false;       ///< a library template of family 2-refinement has this pattern
  std::string template_name; ///< that template, else ""
};

struct Enumeration {
  int masks = 0;               ///< 4096
  int valid_face_masks = 0;    ///< masks whose 6 faces all carry a 2-D pattern
  int valid_face_classes = 0;  ///< their classes, the empty one included
  int odd_parity = 0;          ///< classes with an odd boundary quad count
  int acceptable = 0;          ///< even classes other than the empty one (thesis: 10)
  int filled = 0;              ///< acceptable classes filled by the library (thesis: 6)
  std::vector<PatternClass> classes;  ///< ordered by split edge count, then representative
};

/// Runs the search; `library` decides `filled` (templates of family "2-refinement").
[[nodiscard]] Enumeration enumerate_patterns(std::span<const Template> library);
/// Same, with the default library (library.hpp).
[[nodiscard]] Enumeration enumerate_patterns();

/// The number of closed trace loops of a mask with valid faces (see PatternClass).
[[nodiscard]] int trace_loops(EdgeMask m);

}  // namespace hexdual::templates
