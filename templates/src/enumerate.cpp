// The exhaustive search of thesis Appendix A over the 2^12 split-edge sets of a hex.
#include "hexdual/templates/enumerate.hpp"

#include <algorithm>
#include <map>
#include <numeric>

#include "hexdual/templates/library.hpp"
#include "hexdual/templates/template.hpp"

namespace hexdual::templates {

int trace_loops(EdgeMask m) {
  // Union-find over the split edges: each face pattern joins the split edges its traces
  // connect. Every split edge lies in two faces and gets one trace end from each, so the
  // traces form disjoint closed loops and the components are the loops.
  std::array<int, 12> parent{};
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  auto join = [&](int a, int b) { parent[static_cast<std::size_t>(find(a))] = find(b); };
  for (int f = 0; f < hex::kFaces; ++f) {
    const auto& fe = hex::kFaceEdges[f];
    switch (face_pattern(m, f)) {
      case FacePattern::All:
        join(fe[0], fe[2]);
        join(fe[1], fe[3]);
        break;
      case FacePattern::Opposite:
      case FacePattern::Adjacent: {
        int a = -1;
        for (int i = 0; i < 4; ++i)
          if (is_split(m, fe[static_cast<std::size_t>(i)])) {
            if (a < 0) a = fe[static_cast<std::size_t>(i)];
            else join(a, fe[static_cast<std::size_t>(i)]);
          }
        break;
      }
      default: break;
    }
  }
  int loops = 0;
  for (int e = 0; e < hex::kEdges; ++e) loops += (is_split(m, e) && find(e) == e) ? 1 : 0;
  return loops;
}

namespace {
std::string design_name_of(std::string_view name) {
  if (name == "face-pillow") return "face pillow";
  if (name == "edge-pillow") return "edge pillow";
  if (name == "vertex-pillow") return "vertex pillow";
  if (name == "two-slabs") return "two slabs";
  if (name == "one-to-six") return "slab + edge pillow (1 to 6)";
  if (name == "one-to-eight") return "full (1 to 8)";
  return std::string(name);
}
}  // namespace

Enumeration enumerate_patterns(std::span<const Template> library) {
  Enumeration out;
  std::map<EdgeMask, PatternClass> classes;
  for (unsigned m = 0; m <= kAllEdges; ++m) {
    ++out.masks;
    const SplitPattern p(static_cast<EdgeMask>(m));
    if (!p.faces_valid()) continue;
    ++out.valid_face_masks;
    const EdgeMask c = canonical(p.mask);
    auto [it, fresh] = classes.try_emplace(c);
    ++it->second.orbit_size;
    if (!fresh) continue;
    PatternClass& k = it->second;
    const SplitPattern rep(c);
    k.representative = c;
    k.split_edges = rep.n_split();
    k.face_counts = rep.face_counts();
    k.boundary_quads = rep.boundary_quads();
    k.even = rep.even_parity();
    k.trace_loops = trace_loops(c);
  }
  for (auto& [c, k] : classes) {
    if (c == 0) {
      // The unrefined hex fills the empty pattern; it is not one of the thesis's 10.
      k.design_name = "no refinement";
      k.filled = true;
      continue;
    }
    for (const NamedPattern& n : kDesignPatterns)
      if (canonical(n.mask) == c) {
        k.label = n.label;
        k.design_name = design_name_of(n.name);
      }
    for (const Template& t : library)
      if (t.family == "2-refinement" && canonical(t.pattern.mask) == c) {
        k.filled = true;
        k.template_name = t.name;
        break;
      }
  }
  for (auto& [c, k] : classes) {
    ++out.valid_face_classes;
    if (!k.even) ++out.odd_parity;
    if (k.even && c != 0) {
      ++out.acceptable;
      if (k.filled) ++out.filled;
    }
    out.classes.push_back(k);
  }
  std::stable_sort(out.classes.begin(), out.classes.end(), [](const PatternClass& a, const PatternClass& b) {
    return a.split_edges != b.split_edges ? a.split_edges < b.split_edges : a.representative < b.representative;
  });
  return out;
}

Enumeration enumerate_patterns() { return enumerate_patterns(default_library()); }

}  // namespace hexdual::templates
