// The template library: templates/data/*.tmpl, compiled in (embedded_templates.cpp,
// generated at build time) or read from $HEXDUAL_TEMPLATE_DIR; parsed once.
#include "hexdual/templates/library.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "hexdual/core/error.hpp"

#ifndef HEXDUAL_TEMPLATE_DIR
#define HEXDUAL_TEMPLATE_DIR "templates/data"
#endif

namespace hexdual::templates {

namespace detail {
struct EmbeddedTemplate {
  const char* file;
  const char* text;
};
extern const EmbeddedTemplate kEmbeddedTemplates[];
extern const std::size_t kEmbeddedTemplateCount;
}  // namespace detail

std::string template_dir() {
  if (const char* env = std::getenv("HEXDUAL_TEMPLATE_DIR"); env && *env) return env;
  return HEXDUAL_TEMPLATE_DIR;
}

std::vector<Template> load_library(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir + ": template directory not found (set HEXDUAL_TEMPLATE_DIR)");
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == ".tmpl") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  std::vector<Template> out;
  for (const auto& f : files) {
    Template t = load_template(f);
    for (const Template& o : out)
      if (o.name == t.name) throw Error(f + ": template name '" + t.name + "' is used twice in " + dir);
    out.push_back(std::move(t));
  }
  return out;
}

std::vector<Template> embedded_library() {
  std::vector<Template> out;
  for (std::size_t i = 0; i < detail::kEmbeddedTemplateCount; ++i) {
    const auto& e = detail::kEmbeddedTemplates[i];
    Template t = parse_template(e.text, std::string("templates/data/") + e.file + " (compiled in)");
    for (const Template& o : out)
      if (o.name == t.name) throw Error(std::string(e.file) + ": template name '" + t.name + "' is used twice");
    out.push_back(std::move(t));
  }
  return out;
}

std::span<const Template> default_library() {
  static std::once_flag once;
  static std::vector<Template> lib;
  std::call_once(once, [] {
    const char* env = std::getenv("HEXDUAL_TEMPLATE_DIR");
    lib = (env && *env) ? load_library(env) : embedded_library();
  });
  return lib;
}

const Template* find_template(std::span<const Template> library, const std::string& name) {
  for (const Template& t : library)
    if (t.name == name) return &t;
  return nullptr;
}

const Template* find_template_for(std::span<const Template> library, SplitPattern target, const std::string& family) {
  const EdgeMask c = canonical(target.mask);
  for (const Template& t : library)
    if (t.family == family && canonical(t.pattern.mask) == c) return &t;
  return nullptr;
}

PlacementTable::PlacementTable(std::span<const Template> library, const std::string& family) {
  index_.fill(-1);
  HexPoints unit{};
  for (int c = 0; c < hex::kCorners; ++c)
    unit[static_cast<std::size_t>(c)] = {double(hex::kCornerCoords[c][0]), double(hex::kCornerCoords[c][1]),
                                         double(hex::kCornerCoords[c][2])};
  for (std::size_t index = 0; index < library.size(); ++index) {
    const Template& t = library[index];
    if (t.family != family) continue;
    // Orientation-preserving symmetries first, so that a mask reached by both gets a
    // placement without mirrored cells.
    for (int pass = 0; pass < 2; ++pass)
      for (int s = 0; s < hex::kSymmetries; ++s) {
        if (hex::kCubeSymmetries[static_cast<std::size_t>(s)].preserves_orientation != (pass == 0)) continue;
        const EdgeMask m = apply_symmetry(s, t.pattern.mask);
        if (index_[m] >= 0) continue;
        Piece piece = instantiate(t, s, unit);
        Placement p;
        p.tmpl = &t;
        p.index = index;
        p.symmetry = s;
        p.pattern = piece.pattern;
        p.local = std::move(piece.local);
        p.uvw = std::move(piece.points);  // the unit cube's trilinear map is the identity
        p.hexes = std::move(piece.hexes);
        p.directional_edges = std::move(piece.directional_edges);
        p.directional_nodes = std::move(piece.directional_nodes);
        index_[m] = static_cast<int>(placements_.size());
        placements_.push_back(std::move(p));
      }
  }
}

void PlacementTable::place(const Placement& p, const HexPoints& corners, std::span<Vec3> out) {
  if (out.size() != p.uvw.size()) throw Error("PlacementTable::place: output has the wrong size");
  for (std::size_t i = 0; i < p.uvw.size(); ++i) out[i] = trilinear(corners, p.uvw[i]);
}

}  // namespace hexdual::templates
